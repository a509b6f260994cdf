//! Shared helpers for auvplan's cross-crate tests.

use auvplan_core::dfa::{DfaParts, FLAG_ACCEPTING};
use auvplan_core::error::Section;
use auvplan_core::le::Sink;
use auvplan_core::tables::{self, CapacityId};

/// A `Vec`-backed sink.
#[derive(Debug, Default)]
pub struct VecSink(pub Vec<u8>);

impl Sink for VecSink {
    fn put(&mut self, bytes: &[u8]) -> Result<(), auvplan_core::le::Full> {
        self.0.extend_from_slice(bytes);
        Ok(())
    }
}

/// A tables file holding only the DFA of `spec` over the full alphabet of `props`.
pub fn dfa_only_tables(spec: &str, props: &[&str]) -> Vec<u8> {
    assert_eq!(spec, "F a & F b", "hand-built until the LTL compiler lands");
    let letters = [0b00, 0b01, 0b10, 0b11];
    let next = [0, 1, 2, 3, 1, 1, 3, 3, 2, 3, 2, 3, 3, 3, 3, 3];
    let parts = DfaParts {
        initial: 0,
        names: props,
        letters: &letters,
        flags: &[0, 0, 0, FLAG_ACCEPTING],
        distance: &[1, 1, 1, 0],
        next: &next,
    };
    let mut body = VecSink::default();
    parts.emit(&mut body).unwrap();
    let mut out = VecSink::default();
    tables::emit(
        &mut out,
        &[
            (CapacityId::Props, props.len() as u32),
            (CapacityId::DfaStates, 4),
            (CapacityId::Letters, 4),
            (CapacityId::DfaTransitions, 16),
        ],
        &[(Section::Dfa, &body.0)],
    )
    .unwrap();
    out.0
}
