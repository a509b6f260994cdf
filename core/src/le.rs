//! Checked little-endian views over table bytes, a field-naming reader, and a writer.
//!
//! Large arrays (grids, transition tables) stay in the uploaded bytes and are read
//! through [`LeView`]s, so decoding never copies a big table onto the stack. Small
//! structured parts go through postcard.

use core::marker::PhantomData;

use serde::{Deserialize, Serialize};

use crate::error::{DecodeError, DecodeErrorKind, Section};

/// A fixed-width little-endian scalar that can be read from table bytes.
pub trait LeScalar: Copy + 'static {
    const SIZE: usize;
    fn from_le(bytes: &[u8]) -> Option<Self>;
    fn to_le(self, out: &mut [u8]);
}

macro_rules! le_scalar {
    ($($t:ty),*) => {$(
        impl LeScalar for $t {
            const SIZE: usize = core::mem::size_of::<$t>();
            #[inline]
            fn from_le(bytes: &[u8]) -> Option<Self> {
                let arr: [u8; core::mem::size_of::<$t>()] = bytes.try_into().ok()?;
                Some(<$t>::from_le_bytes(arr))
            }
            #[inline]
            fn to_le(self, out: &mut [u8]) {
                for (o, b) in out.iter_mut().zip(self.to_le_bytes()) {
                    *o = b;
                }
            }
        }
    )*};
}
le_scalar!(u8, u16, u32, u64, i16, i32, f32);

/// A borrowed array of `T` stored little-endian; length checked at construction.
#[derive(Clone, Copy)]
pub struct LeView<'a, T: LeScalar> {
    bytes: &'a [u8],
    _t: PhantomData<T>,
}

impl<T: LeScalar> core::fmt::Debug for LeView<'_, T> {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(f, "LeView(len={})", self.len())
    }
}

impl<'a, T: LeScalar> LeView<'a, T> {
    /// A view over `bytes`, which must hold a whole number of `T`.
    pub fn new(bytes: &'a [u8]) -> Option<Self> {
        if !bytes.len().is_multiple_of(T::SIZE) {
            return None;
        }
        Some(LeView {
            bytes,
            _t: PhantomData,
        })
    }

    /// An empty view.
    pub const fn empty() -> Self {
        LeView {
            bytes: &[],
            _t: PhantomData,
        }
    }

    #[inline]
    pub fn len(&self) -> usize {
        self.bytes.len() / T::SIZE
    }

    #[inline]
    pub fn is_empty(&self) -> bool {
        self.bytes.is_empty()
    }

    /// Element `i`, or `None` past the end.
    #[inline]
    pub fn get(&self, i: usize) -> Option<T> {
        let start = i.checked_mul(T::SIZE)?;
        let end = start.checked_add(T::SIZE)?;
        T::from_le(self.bytes.get(start..end)?)
    }

    pub fn iter(&self) -> impl Iterator<Item = T> + 'a {
        self.bytes.chunks_exact(T::SIZE).filter_map(T::from_le)
    }

    /// The raw bytes behind the view.
    pub fn as_bytes(&self) -> &'a [u8] {
        self.bytes
    }

    /// The elements `start..end`; `None` when out of range.
    pub fn sub(&self, start: usize, end: usize) -> Option<Self> {
        let bytes = self
            .bytes
            .get(start.checked_mul(T::SIZE)?..end.checked_mul(T::SIZE)?)?;
        Some(LeView {
            bytes,
            _t: PhantomData,
        })
    }
}

impl<T: LeScalar + PartialOrd> LeView<'_, T> {
    /// Index of `key` in a strictly increasing view, by binary search.
    pub fn binary_search(&self, key: T) -> Option<usize> {
        let (mut lo, mut hi) = (0usize, self.len());
        while lo < hi {
            let mid = lo + (hi - lo) / 2;
            let v = self.get(mid)?;
            if v == key {
                return Some(mid);
            } else if v < key {
                lo = mid + 1;
            } else {
                hi = mid;
            }
        }
        None
    }
}

/// A cursor over one section's bytes that names the field of every error.
#[derive(Debug)]
pub struct Reader<'a> {
    bytes: &'a [u8],
    pos: usize,
    section: Section,
}

impl<'a> Reader<'a> {
    pub fn new(section: Section, bytes: &'a [u8]) -> Self {
        Reader {
            bytes,
            pos: 0,
            section,
        }
    }

    pub fn section(&self) -> Section {
        self.section
    }

    /// An error in this reader's section.
    pub fn err(&self, field: &'static str, kind: DecodeErrorKind) -> DecodeError {
        DecodeError::new(self.section, field, kind)
    }

    pub fn remaining(&self) -> usize {
        self.bytes.len().saturating_sub(self.pos)
    }

    /// The next `n` bytes.
    pub fn bytes(&mut self, field: &'static str, n: usize) -> Result<&'a [u8], DecodeError> {
        let avail = self.remaining();
        let out = self
            .pos
            .checked_add(n)
            .and_then(|end| self.bytes.get(self.pos..end))
            .ok_or(self.err(
                field,
                DecodeErrorKind::Truncated {
                    needed: n as u64,
                    available: avail as u64,
                },
            ))?;
        self.pos += n;
        Ok(out)
    }

    pub fn scalar<T: LeScalar>(&mut self, field: &'static str) -> Result<T, DecodeError> {
        let b = self.bytes(field, T::SIZE)?;
        T::from_le(b).ok_or(self.err(field, DecodeErrorKind::Malformed))
    }

    /// A finite `f32`.
    pub fn f32(&mut self, field: &'static str) -> Result<f32, DecodeError> {
        let v: f32 = self.scalar(field)?;
        if v.is_finite() {
            Ok(v)
        } else {
            Err(self.err(field, DecodeErrorKind::NotFinite))
        }
    }

    /// An array of `n` elements, with `n` checked against `capacity` first.
    pub fn array<T: LeScalar>(
        &mut self,
        field: &'static str,
        n: usize,
        capacity: usize,
    ) -> Result<LeView<'a, T>, DecodeError> {
        if n > capacity {
            return Err(self.err(
                field,
                DecodeErrorKind::ExceedsCapacity {
                    value: n as u64,
                    capacity: capacity as u64,
                },
            ));
        }
        let len = n
            .checked_mul(T::SIZE)
            .ok_or(self.err(field, DecodeErrorKind::Malformed))?;
        let b = self.bytes(field, len)?;
        LeView::new(b).ok_or(self.err(field, DecodeErrorKind::Malformed))
    }

    /// An array of `n` finite `f32`.
    pub fn f32_array(
        &mut self,
        field: &'static str,
        n: usize,
        capacity: usize,
    ) -> Result<LeView<'a, f32>, DecodeError> {
        let v = self.array::<f32>(field, n, capacity)?;
        if let Some(i) = v.iter().position(|x| !x.is_finite()) {
            return Err(self.err(field, DecodeErrorKind::NotFinite).at(i));
        }
        Ok(v)
    }

    /// A postcard-encoded value (small structured parts only).
    pub fn postcard<T: Deserialize<'a>>(&mut self, field: &'static str) -> Result<T, DecodeError> {
        let rest = self.bytes.get(self.pos..).unwrap_or(&[]);
        let (v, tail) = postcard::take_from_bytes::<T>(rest)
            .map_err(|_| self.err(field, DecodeErrorKind::Malformed))?;
        self.pos = self.bytes.len() - tail.len();
        Ok(v)
    }

    /// A length-prefixed identifier of at most `max_len` bytes, borrowed.
    pub fn name(&mut self, field: &'static str, max_len: usize) -> Result<&'a str, DecodeError> {
        let n: u8 = self.scalar(field)?;
        if n as usize > max_len {
            return Err(self.err(
                field,
                DecodeErrorKind::ExceedsCapacity {
                    value: n as u64,
                    capacity: max_len as u64,
                },
            ));
        }
        let b = self.bytes(field, n as usize)?;
        if !is_identifier(b) {
            return Err(self.err(field, DecodeErrorKind::BadName));
        }
        core::str::from_utf8(b).map_err(|_| self.err(field, DecodeErrorKind::BadName))
    }

    /// Succeeds only when every byte was consumed.
    pub fn finish(&self) -> Result<(), DecodeError> {
        match self.remaining() {
            0 => Ok(()),
            n => Err(self.err("(end)", DecodeErrorKind::TrailingBytes { count: n as u64 })),
        }
    }
}

/// `[a-z_][a-z0-9_]*`, the proposition-name grammar.
pub fn is_identifier(b: &[u8]) -> bool {
    match b.split_first() {
        Some((first, rest)) => {
            (first.is_ascii_lowercase() || *first == b'_')
                && rest
                    .iter()
                    .all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || *c == b'_')
        }
        None => false,
    }
}

/// The output buffer was too small.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Full;

/// Where emitted table bytes go: a fixed slice on the vehicle, a `Vec` on the host.
pub trait Sink {
    fn put(&mut self, bytes: &[u8]) -> Result<(), Full>;
}

/// A sink writing into a caller-provided slice.
#[derive(Debug)]
pub struct SliceSink<'a> {
    pub buf: &'a mut [u8],
    pub len: usize,
}

impl<'a> SliceSink<'a> {
    pub fn new(buf: &'a mut [u8]) -> Self {
        SliceSink { buf, len: 0 }
    }
}

impl Sink for SliceSink<'_> {
    fn put(&mut self, bytes: &[u8]) -> Result<(), Full> {
        let end = self.len.checked_add(bytes.len()).ok_or(Full)?;
        self.buf
            .get_mut(self.len..end)
            .ok_or(Full)?
            .copy_from_slice(bytes);
        self.len = end;
        Ok(())
    }
}

/// A sink that only counts, for sizing a buffer before emitting.
#[derive(Debug, Default)]
pub struct CountingSink {
    pub len: usize,
}

impl Sink for CountingSink {
    fn put(&mut self, bytes: &[u8]) -> Result<(), Full> {
        self.len = self.len.checked_add(bytes.len()).ok_or(Full)?;
        Ok(())
    }
}

/// Emit helpers, the mirror of [`Reader`].
pub trait SinkExt: Sink {
    fn scalar<T: LeScalar>(&mut self, v: T) -> Result<(), Full> {
        let mut b = [0u8; 8];
        let out = b.get_mut(..T::SIZE).ok_or(Full)?;
        v.to_le(out);
        self.put(out)
    }
    fn array<T: LeScalar>(&mut self, vs: impl IntoIterator<Item = T>) -> Result<(), Full> {
        for v in vs {
            self.scalar(v)?;
        }
        Ok(())
    }
    fn name(&mut self, s: &str) -> Result<(), Full> {
        let n = u8::try_from(s.len()).map_err(|_| Full)?;
        self.scalar(n)?;
        self.put(s.as_bytes())
    }
    fn postcard<T: Serialize>(&mut self, v: &T) -> Result<(), Full> {
        // Structured parts are small by design; 512 bytes bounds them.
        let mut buf = [0u8; 512];
        let used = postcard::to_slice(v, &mut buf).map_err(|_| Full)?;
        self.put(used)
    }
}

impl<S: Sink + ?Sized> SinkExt for S {}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn view_reads_le_and_stops_at_end() {
        let b = [1u8, 0, 2, 0, 3, 0];
        let v = LeView::<u16>::new(&b).unwrap();
        assert_eq!(v.len(), 3);
        assert_eq!(v.get(2), Some(3));
        assert_eq!(v.get(3), None);
        assert_eq!(v.get(usize::MAX), None);
        assert!(LeView::<u16>::new(&b[..5]).is_none());
    }

    #[test]
    fn reader_names_truncated_field() {
        let b = [1u8, 2];
        let mut r = Reader::new(Section::Dfa, &b);
        let e = r.scalar::<u32>("num_states").unwrap_err();
        assert_eq!(e.field, "num_states");
        assert!(matches!(
            e.kind,
            DecodeErrorKind::Truncated {
                needed: 4,
                available: 2
            }
        ));
    }

    #[test]
    fn binary_search_finds_letters() {
        let mut buf = [0u8; 32];
        let mut s = SliceSink::new(&mut buf);
        s.array([0u64, 1, 4, 9]).unwrap();
        let v = LeView::<u64>::new(&buf).unwrap();
        assert_eq!(v.binary_search(4), Some(2));
        assert_eq!(v.binary_search(5), None);
        assert_eq!(v.binary_search(0), Some(0));
    }

    #[test]
    fn identifiers() {
        assert!(is_identifier(b"a1"));
        assert!(is_identifier(b"_x"));
        assert!(!is_identifier(b"1a"));
        assert!(!is_identifier(b"A"));
        assert!(!is_identifier(b""));
    }
}
