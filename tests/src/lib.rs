//! Shared helpers for auvplan's cross-crate tests.

use auvplan::ltl::{self, Limits, VecSink};
use auvplan_core::capacity::Capacity;
use auvplan_core::error::Section;
use auvplan_core::tables;

/// A tables file holding only the minimal DFA of `spec` over every letter of `props`.
pub fn dfa_only_tables(spec: &str, props: &[&str]) -> Vec<u8> {
    let f = ltl::parse(spec).expect("spec parses");
    let letters: Vec<u64> = (0..1u64 << props.len()).collect();
    let dfa = ltl::compile_over(&f, props, &letters, &Limits::default()).expect("compiles");
    let dense = dfa.dense_parts().expect("fits the core");
    let body = dense.emit_section();
    let states = dense.flags().len() as u32;
    let mut out = VecSink::default();
    tables::emit(
        &mut out,
        &[
            (Capacity::Props, props.len() as u32),
            (Capacity::DfaStates, states),
            (Capacity::Letters, letters.len() as u32),
            (Capacity::DfaTransitions, states * letters.len() as u32),
        ],
        &[(Section::Dfa, &body)],
    )
    .expect("a Vec never fills");
    out.0
}
