//! Any bytes must decode to an error or to a composite automaton whose tuple steps on
//! any label without a panic, with acceptance, deadness and the distance bound
//! agreeing: an accepting tuple is at distance 0, a dead one has none, and a tuple
//! from a step is always a state of the automaton.
#![no_main]

use auvplan_core::composite::Composite;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(c) = Composite::decode(data) else {
        return;
    };
    let mut t = c.initial();
    assert!(c.is_state(t));
    // Labels from the input's own bytes, cycling.
    for (i, w) in data.chunks(8).cycle().take(256).enumerate() {
        let mut b = [0u8; 8];
        for (d, s) in b.iter_mut().zip(w) {
            *d = *s;
        }
        let label = u64::from_le_bytes(b) >> (i % 64);
        if !c.knows(label) {
            assert!(c.step(t, label).is_err());
            continue;
        }
        t = c.step(t, label).expect("a known label steps");
        assert!(c.is_state(t), "{t:?}");
        if c.is_accepting(t) {
            assert_eq!(c.distance_bound(t), Some(0));
            assert_eq!(c.open_parts(t), 0);
        }
        if c.is_dead(t) {
            assert_eq!(c.distance_bound(t), None);
        }
    }
});
