//! Any bytes, with or without a valid CRC, must decode to an error or to tables that
//! can be stepped without a panic; whole mission tables must keep the promises of
//! their cross-checks.
#![no_main]

use auvplan_core::tables::{Tables, crc32};
use libfuzzer_sys::fuzz_target;

fn exercise(bytes: &[u8]) {
    if let Ok(t) = Tables::decode(bytes) {
        // Decode validated the automaton's section: it is the DFA or the composite.
        let aut = t.automaton.tracked().expect("a decoded automaton section");
        let mut z = aut.initial();
        for (i, b) in bytes.iter().enumerate().take(64) {
            let label = match aut.dfa() {
                Some(d) => d.letter(*b as usize % d.num_letters()).unwrap_or(0),
                None => u64::from(*b),
            };
            z = aut.step(z, label).unwrap_or(z);
            let _ = (
                aut.is_accepting(z),
                aut.is_dead(z),
                aut.distance(z),
                aut.prop_name(i),
            );
        }
        // A whole mission's tables: the cross-checks promise that every region's label
        // steps the automaton (the DFA from any state), and that the areas are the
        // propositions.
        if let Ok(m) = t.mission() {
            let aut = m.automaton.tracked().expect("a decoded automaton section");
            assert_eq!(m.world.num_areas(), aut.num_props());
            let dec = &m.decomposition;
            for r in 0..dec.num_regions() {
                let label = dec.label(r as u16).expect("region in range");
                let z = match aut.dfa() {
                    Some(d) => (r % d.num_states()) as u64,
                    None => aut.initial(),
                };
                aut.step(z, label)
                    .expect("region label outside the automaton's alphabet");
                for (nb, len) in dec.neighbors(r as u16) {
                    assert!((nb as usize) < dec.num_regions() && len > 0.0);
                }
            }
            let b = m.world.bounds();
            for (i, k) in bytes.iter().take(16).enumerate() {
                let f = *k as f32 / 255.0;
                let x = b.x_m[0] + (b.x_m[1] - b.x_m[0]) * f;
                let y = b.y_m[0] + (b.y_m[1] - b.y_m[0]) * (1.0 - f) + i as f32;
                if let Some(r) = dec.region_at(x, y) {
                    assert!((r as usize) < dec.num_regions());
                }
            }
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
