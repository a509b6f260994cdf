//! Any bytes, with or without a valid CRC, must decode to an error or to tables that
//! can be stepped without a panic.
#![no_main]

use auvplan_core::tables::{Tables, crc32};
use libfuzzer_sys::fuzz_target;

fn exercise(bytes: &[u8]) {
    if let Ok(t) = Tables::decode(bytes) {
        let dfa = t.dfa;
        let mut z = dfa.initial();
        for (i, b) in bytes.iter().enumerate().take(64) {
            let letter = dfa.letter(*b as usize % dfa.num_letters()).unwrap_or(0);
            z = dfa.step(z, letter).unwrap_or(z);
            let _ = (dfa.is_accepting(z), dfa.distance(z), dfa.prop_name(i));
        }
    }
}

fuzz_target!(|data: &[u8]| {
    exercise(data);
    // Most random inputs stop at the CRC; fix it up so the structural checks are fuzzed.
    if data.len() >= 4 {
        let mut fixed = data.to_vec();
        let n = fixed.len() - 4;
        let crc = crc32(&fixed[..n]);
        fixed[n..].copy_from_slice(&crc.to_le_bytes());
        exercise(&fixed);
    }
});
