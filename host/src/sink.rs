//! The host's growable sink for emitting core table sections.

use auvplan_core::le::{Full, Sink};

/// A `Vec<u8>` as a core [`Sink`]: never full.
#[derive(Debug, Default, Clone)]
pub struct VecSink(pub Vec<u8>);

impl Sink for VecSink {
    fn put(&mut self, bytes: &[u8]) -> Result<(), Full> {
        self.0.extend_from_slice(bytes);
        Ok(())
    }
}
