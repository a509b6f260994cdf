//! The DFA against the independent LTLf evaluator on random formulas and traces.

use auvplan::ltl::eval::holds;
use auvplan::ltl::{Limits, compile_formula, compile_over, parse};
use proptest::prelude::*;

const NAMES: [&str; 4] = ["a", "b", "c", "d"];

/// Formulas of depth up to 5 over up to 4 propositions, in text (so the parser and
/// its aliases are exercised too).
fn formula() -> impl Strategy<Value = String> {
    let leaf = prop_oneof![
        Just("true".to_string()),
        Just("false".to_string()),
        (0..4usize).prop_map(|i| NAMES[i].to_string()),
    ];
    leaf.prop_recursive(5, 48, 2, |inner| {
        let unary = ["!", "X ", "WX ", "F ", "G ", "[]", "<>"];
        let binary = ["&", "|", "->", "<->", "U", "R", "W", "M", "&&", "||"];
        prop_oneof![
            (0..unary.len(), inner.clone()).prop_map(move |(k, a)| format!("{}({a})", unary[k])),
            (0..binary.len(), inner.clone(), inner)
                .prop_map(move |(k, a, b)| format!("({a}) {} ({b})", binary[k])),
        ]
    })
}

fn traces() -> impl Strategy<Value = Vec<Vec<u64>>> {
    prop::collection::vec(prop::collection::vec(0u64..16, 1..=8), 16)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 3000, ..ProptestConfig::default() })]

    #[test]
    fn dfa_acceptance_equals_the_evaluator(text in formula(), traces in traces()) {
        let f = parse(&text).unwrap();
        let bits = f.bind(&NAMES).unwrap();
        let dfa = compile_formula(&f, &NAMES, &Limits::default()).unwrap();
        let mut compact = dfa.clone();
        compact.compact_guards().unwrap();
        prop_assert!(compact.num_edges() <= dfa.num_edges());
        let all: Vec<u64> = (0..16).collect();
        let dense = compile_over(&f, &NAMES, &all, &Limits::default()).unwrap();
        prop_assert_eq!(dense.num_states(), dfa.num_states());
        // Letters with at most one proposition: what disjoint areas produce.
        let single = [0, 1, 2, 4, 8];
        let world = compile_over(&f, &NAMES, &single, &Limits::default()).unwrap();
        prop_assert!(world.num_states() <= dfa.num_states());
        for t in &traces {
            let want = holds(&f, &bits, t);
            prop_assert_eq!(dfa.accepts(t), want, "{} on {:?}", text, t);
            prop_assert_eq!(compact.accepts(t), want, "{} on {:?} (compact guards)", text, t);
            prop_assert_eq!(dense.accepts(t), Some(want), "{} on {:?} (dense)", text, t);
            let tw: Vec<u64> = t.iter().map(|l| if l.count_ones() > 1 { l & l.wrapping_neg() } else { *l }).collect();
            prop_assert_eq!(world.accepts(&tw), Some(holds(&f, &bits, &tw)), "{} on {:?} (world)", text, tw);
        }
        // Guards are deterministic and complete: every letter's matching edges agree
        // on one target.
        for (i, st) in dfa.states().iter().chain(compact.states()).enumerate() {
            for l in 0..16u64 {
                let mut to = st.edges.iter().filter(|e| e.guard.contains(l)).map(|e| e.to);
                let first = to.next();
                prop_assert!(first.is_some(), "{}: state {} has no edge for {}", text, i, l);
                prop_assert!(to.all(|t| Some(t) == first), "{}: state {} ambiguous on {}", text, i, l);
            }
        }
        // The minimal DFA has at most one dead state, and it is dead exactly when
        // acceptance is unreachable.
        prop_assert!(dfa.states().iter().filter(|s| s.dead).count() <= 1);
        prop_assert_eq!(dfa.is_satisfiable(), dfa.states().iter().any(|s| s.accepting));
    }

    #[test]
    fn dfa_over_any_alphabet_equals_the_evaluator(
        text in formula(),
        subset in 0u16..=u16::MAX,
        traces in traces(),
    ) {
        // Any alphabet containing the empty letter.
        let letters: Vec<u64> = (0..16u64).filter(|&l| l == 0 || subset >> l & 1 == 1).collect();
        let f = parse(&text).unwrap();
        let bits = f.bind(&NAMES).unwrap();
        let d = compile_over(&f, &NAMES, &letters, &Limits::default()).unwrap();
        let full = compile_formula(&f, &NAMES, &Limits::default()).unwrap();
        prop_assert!(d.num_states() <= full.num_states());
        prop_assert_eq!(d.is_satisfiable(), (0..d.num_states() as u32).any(|s| d.is_accepting(s)));
        for t in &traces {
            let t: Vec<u64> = t.iter().map(|&k| letters[k as usize % letters.len()]).collect();
            prop_assert_eq!(d.accepts(&t), Some(holds(&f, &bits, &t)), "{} on {:?} over {:?}", text, t, letters);
        }
    }

    #[test]
    fn parser_never_panics(text in "[a-dXFGUWRM!&|()<>\\[\\]\\- 01tru]{0,40}") {
        let _ = parse(&text);
    }

    #[test]
    fn parser_never_panics_on_any_text(text in ".{0,60}") {
        if let Err(e) = parse(&text) {
            prop_assert!(e.to_string().contains("column"));
        }
    }
}
