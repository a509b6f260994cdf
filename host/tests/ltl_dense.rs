//! The dense table through the core's DFA section: emit, decode, and step random
//! traces identically.

use auvplan::ltl::{Limits, LtlError, compile_over, parse, world_alphabet};
use auvplan_core::capacity::MAX_DFA_STATES;
use auvplan_core::dfa::Dfa as CoreDfa;
use proptest::prelude::*;

fn roundtrip(text: &str, names: &[&str], letters: &[u64], traces: &[Vec<usize>]) {
    let f = parse(text).unwrap();
    let host = compile_over(&f, names, letters, &Limits::default()).unwrap();
    let dense = host.dense_parts().unwrap();
    let bytes = dense.emit_section();
    let core = CoreDfa::decode(&bytes).unwrap_or_else(|e| panic!("{text}: {e:?}"));
    assert_eq!(core.num_states(), host.num_states());
    assert_eq!(core.num_letters(), letters.len());
    assert_eq!(core.initial(), 0);
    for (i, n) in names.iter().enumerate() {
        assert_eq!(core.prop_name(i), Some(*n));
    }
    for s in 0..host.num_states() as u32 {
        assert_eq!(core.is_accepting(s as u16), host.is_accepting(s));
        assert_eq!(core.is_dead(s as u16), host.is_dead(s));
        assert_eq!(core.distance(s as u16).map(u32::from), host.distance(s));
    }
    for t in traces {
        let (mut zc, mut zh) = (core.initial(), host.initial());
        for &k in t {
            let l = letters[k % letters.len()];
            zc = core.step(zc, l).unwrap();
            zh = host.step(zh, l).unwrap();
            assert_eq!(u32::from(zc), zh);
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    #[test]
    fn dense_section_steps_like_the_host(traces in prop::collection::vec(prop::collection::vec(0usize..64, 1..20), 32)) {
        let all: Vec<u64> = (0..8).collect();
        roundtrip("F a & F b & F c", &["a", "b", "c"], &all, &traces);
        roundtrip("!c U (a & X (b M c))", &["a", "b", "c"], &all, &traces);
        roundtrip("F a & G !a", &["a"], &[0, 1], &traces);
        roundtrip("G (a -> F b) & F c", &["a", "b", "c"], &[0, 1, 2, 4, 5], &traces);
    }
}

#[test]
fn ordered_mission_over_forty_disjoint_areas_fits() {
    let n = 40;
    let boxes: Vec<_> = (0..n)
        .map(|i| {
            let x = i as f64 * 100.0;
            ([x, 0.0, 0.0], [x + 50.0, 50.0, 10.0])
        })
        .collect();
    let letters = world_alphabet(&boxes).unwrap();
    let names: Vec<String> = (1..=n).map(|i| format!("p{i}")).collect();
    let names: Vec<&str> = names.iter().map(String::as_str).collect();
    let b = format!(
        "({})",
        (1..=n)
            .map(|i| format!("!p{i}"))
            .collect::<Vec<_>>()
            .join(" & ")
    );
    let mut inner = format!("p{n}");
    for i in (1..n).rev() {
        inner = format!("p{i} & ((p{i} | {b}) U ({inner}))");
    }
    let text = format!("{b} U ({inner})");
    let traces: Vec<Vec<usize>> = vec![(0..=n).collect(), (0..3 * n).rev().collect()];
    roundtrip(&text, &names, &letters, &traces);
}

#[test]
fn too_many_states_for_the_core_names_the_limit() {
    // Coverage of 13 areas over disjoint letters: 2^13 = 8192 states fits exactly;
    // 14 areas do not.
    let n = 14;
    let names: Vec<String> = (0..n).map(|i| format!("p{i}")).collect();
    let names: Vec<&str> = names.iter().map(String::as_str).collect();
    let text = names
        .iter()
        .map(|p| format!("F {p}"))
        .collect::<Vec<_>>()
        .join(" & ");
    let letters: Vec<u64> = std::iter::once(0)
        .chain((0..n).map(|i| 1u64 << i))
        .collect();
    let d = compile_over(&parse(&text).unwrap(), &names, &letters, &Limits::default()).unwrap();
    assert_eq!(d.num_states(), 1 << n);
    match d.dense_parts() {
        Err(e @ LtlError::Capacity { limit, .. }) => {
            assert_eq!(limit, MAX_DFA_STATES);
            assert!(e.to_string().contains("MAX_DFA_STATES"), "{e}");
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn bad_alphabets_are_errors() {
    let f = parse("F a").unwrap();
    for letters in [&[1u64][..], &[0, 2, 1], &[0, 0], &[0, 4]] {
        let e = compile_over(&f, &["a", "b"], letters, &Limits::default()).unwrap_err();
        assert!(matches!(e, LtlError::Alphabet { .. }), "{letters:?}: {e:?}");
    }
}
