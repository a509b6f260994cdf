//! Mutated tables files whose CRC is recomputed after the mutation: the CRC no longer
//! protects them, so structural validation must. Each is rejected with a reason naming
//! the section and field, or accepted and then used without a panic.

use auvplan_core::tables::{Tables, crc32};
use proptest::prelude::*;

fn fix_crc(bytes: &mut [u8]) {
    if bytes.len() >= 4 {
        let n = bytes.len() - 4;
        let crc = crc32(&bytes[..n]);
        bytes[n..].copy_from_slice(&crc.to_le_bytes());
    }
}

fn exercise(t: &Tables<'_>, trace: &[u64]) {
    let dfa = t.dfa().unwrap();
    let mut z = dfa.initial();
    for &l in trace {
        let letter = dfa.letter(l as usize % dfa.num_letters()).unwrap();
        z = dfa
            .step(z, letter)
            .expect("a validated DFA steps on its own letters");
        let _ = (dfa.is_accepting(z), dfa.is_dead(z), dfa.distance(z));
    }
}

#[derive(Debug, Clone)]
enum Mutation {
    Set(usize, u8),
    Xor(usize, u8),
    Insert(usize, u8),
    Remove(usize),
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        (any::<usize>(), any::<u8>()).prop_map(|(i, b)| Mutation::Set(i, b)),
        (any::<usize>(), 1u8..).prop_map(|(i, b)| Mutation::Xor(i, b)),
        (any::<usize>(), any::<u8>()).prop_map(|(i, b)| Mutation::Insert(i, b)),
        any::<usize>().prop_map(Mutation::Remove),
    ]
}

fn apply(bytes: &mut Vec<u8>, m: &Mutation) {
    // Keep the trailing CRC slot: mutate the payload only.
    let payload = bytes.len().saturating_sub(4).max(1);
    match *m {
        Mutation::Set(i, b) => bytes[i % payload] = b,
        Mutation::Xor(i, b) => bytes[i % payload] ^= b,
        Mutation::Insert(i, b) => bytes.insert(i % payload, b),
        Mutation::Remove(i) => {
            bytes.remove(i % payload);
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(4000))]
    #[test]
    fn mutated_tables_are_rejected_by_field_or_used_safely(
        muts in proptest::collection::vec(mutation(), 1..4),
        trace in proptest::collection::vec(any::<u64>(), 0..32),
    ) {
        let mut bytes = auvplan_tests::dfa_only_tables("F a & F b", &["a", "b"]);
        let original = bytes.clone();
        for m in &muts {
            apply(&mut bytes, m);
        }
        fix_crc(&mut bytes);
        match Tables::decode(&bytes) {
            Ok(t) => exercise(&t, &trace),
            Err(e) => {
                let msg = e.to_string();
                prop_assert!(msg.contains(" section, field `"), "{msg}");
                prop_assert!(!e.field.is_empty());
                // A real change must not be mistaken for corruption of the checksum.
                if bytes != original {
                    prop_assert!(!msg.contains("CRC32 mismatch"), "{msg}");
                }
            }
        }
    }
}

#[test]
fn every_single_byte_corruption_is_rejected() {
    let bytes = auvplan_tests::dfa_only_tables("F a & F b", &["a", "b"]);
    for i in 0..bytes.len() {
        for flip in 1..=255u8 {
            let mut b = bytes.clone();
            b[i] ^= flip;
            assert!(
                Tables::decode(&b).is_err(),
                "byte {i} ^ {flip:#04x} accepted"
            );
        }
    }
}
