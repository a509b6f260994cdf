//! The tables buffers, allocated once at start: the running mission's and the
//! staging one an upload is validated in.

/// A tables buffer, allocated once at its full capacity.
#[derive(Debug)]
pub struct TablesBuf {
    buf: Box<[u8]>,
    len: usize,
}

impl TablesBuf {
    pub fn new(capacity: usize) -> Self {
        TablesBuf {
            buf: vec![0u8; capacity].into_boxed_slice(),
            len: 0,
        }
    }
    pub fn bytes(&self) -> &[u8] {
        self.buf.get(..self.len).unwrap_or(&[])
    }
    pub fn capacity(&self) -> usize {
        self.buf.len()
    }
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }
    pub fn clear(&mut self) {
        self.len = 0;
    }
    /// Copies `src` in; `false` (and nothing copied) when it does not fit.
    pub fn fill(&mut self, src: &[u8]) -> bool {
        match self.buf.get_mut(..src.len()) {
            Some(d) => {
                d.copy_from_slice(src);
                self.len = src.len();
                true
            }
            None => false,
        }
    }
    /// The whole buffer for a reader that reports the length it wrote.
    pub fn raw_mut(&mut self) -> &mut [u8] {
        &mut self.buf
    }
    pub fn set_len(&mut self, len: usize) {
        self.len = len.min(self.buf.len());
    }
}

/// The two tables buffers: the running mission's, and the one an upload is copied into
/// and validated in, so a bad upload never touches the running mission.
#[derive(Debug)]
pub struct Buffers {
    pub active: TablesBuf,
    pub staging: TablesBuf,
}

impl Buffers {
    pub fn new(max_tables_bytes: usize) -> Self {
        Buffers {
            active: TablesBuf::new(max_tables_bytes),
            staging: TablesBuf::new(max_tables_bytes),
        }
    }
    /// Makes the validated staging tables the active ones.
    pub fn promote(&mut self) {
        core::mem::swap(&mut self.active, &mut self.staging);
        self.staging.clear();
    }
    pub fn bytes(&self) -> usize {
        self.active.capacity() + self.staging.capacity()
    }
}
