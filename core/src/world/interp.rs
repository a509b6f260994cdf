//! Interpolation helpers shared by the seafloor and current grids.
//!
//! Every lookup clamps: a coordinate before the first sample reads the first, past the
//! last reads the last, and NaN reads the first, so queries are total.

use crate::le::{LeScalar, LeView};

/// Two neighbouring sample indices and the weight of the upper one, in `[0, 1]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Bracket {
    pub lo: usize,
    pub hi: usize,
    pub w: f32,
}

impl Bracket {
    pub const FIRST: Bracket = Bracket {
        lo: 0,
        hi: 0,
        w: 0.0,
    };
}

/// A regular axis: `n` samples at `origin + i * step` (`step > 0`, validated).
#[inline]
pub(crate) fn regular(v: f32, origin: f32, step: f32, n: usize) -> Bracket {
    if n <= 1 {
        return Bracket::FIRST;
    }
    let last = (n - 1) as f32;
    let f = (v - origin) / step;
    // `!(f > 0)` also catches NaN.
    let f = if !(f > 0.0) {
        0.0
    } else if f < last {
        f
    } else {
        last
    };
    let lo = (f as usize).min(n - 2);
    let w = (f - lo as f32).clamp(0.0, 1.0);
    Bracket { lo, hi: lo + 1, w }
}

/// A strictly increasing, irregular axis (depth levels, time slices), by binary search.
#[inline]
pub(crate) fn irregular(v: f32, axis: &LeView<'_, f32>) -> Bracket {
    let n = axis.len();
    if n <= 1 {
        return Bracket::FIRST;
    }
    let first = axis.get(0).unwrap_or(0.0);
    let last = axis.get(n - 1).unwrap_or(0.0);
    if !(v > first) {
        return Bracket::FIRST;
    }
    if v >= last {
        return Bracket {
            lo: n - 2,
            hi: n - 1,
            w: 1.0,
        };
    }
    // Invariant: axis[lo] <= v < axis[hi].
    let (mut lo, mut hi) = (0usize, n - 1);
    while hi - lo > 1 {
        let mid = lo + (hi - lo) / 2;
        if axis.get(mid).unwrap_or(f32::INFINITY) <= v {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let a = axis.get(lo).unwrap_or(0.0);
    let b = axis.get(hi).unwrap_or(1.0);
    let w = ((v - a) / (b - a)).clamp(0.0, 1.0);
    Bracket { lo, hi, w }
}

/// A stored grid sample: f32 (seafloor) or a raw i16 current component.
pub(crate) trait Sample: LeScalar {
    fn to_f32(self) -> f32;
    /// Two consecutive little-endian samples.
    fn pair_from(bytes: &[u8]) -> Option<(f32, f32)>;
}

impl Sample for f32 {
    #[inline]
    fn to_f32(self) -> f32 {
        self
    }
    #[inline]
    fn pair_from(bytes: &[u8]) -> Option<(f32, f32)> {
        match *bytes {
            [a0, a1, a2, a3, b0, b1, b2, b3] => Some((
                f32::from_le_bytes([a0, a1, a2, a3]),
                f32::from_le_bytes([b0, b1, b2, b3]),
            )),
            _ => None,
        }
    }
}

impl Sample for i16 {
    #[inline]
    fn to_f32(self) -> f32 {
        self as f32
    }
    #[inline]
    fn pair_from(bytes: &[u8]) -> Option<(f32, f32)> {
        match *bytes {
            [a0, a1, b0, b1] => Some((
                i16::from_le_bytes([a0, a1]) as f32,
                i16::from_le_bytes([b0, b1]) as f32,
            )),
            _ => None,
        }
    }
}

/// Samples `idx` and `idx + 1` of a view in one bounds check (0 past the end; decode
/// guarantees every index used here exists).
#[inline(always)]
fn pair<T: Sample>(values: &LeView<'_, T>, idx: usize) -> (f32, f32) {
    let off = idx.wrapping_mul(T::SIZE);
    match values
        .as_bytes()
        .get(off..off.wrapping_add(2 * T::SIZE))
        .and_then(T::pair_from)
    {
        Some(p) => p,
        None => (values.get(idx).map_or(0.0, T::to_f32), 0.0),
    }
}

/// Bilinear interpolation of the `nx`-wide row-major plane starting at `base`.
#[inline(always)]
pub(crate) fn bilinear<T: Sample>(
    values: &LeView<'_, T>,
    base: usize,
    nx: usize,
    bx: Bracket,
    by: Bracket,
) -> f32 {
    let row = |j: usize| {
        let idx = base + j * nx + bx.lo;
        if bx.w == 0.0 {
            values.get(idx).map_or(0.0, T::to_f32)
        } else {
            // bx.hi == bx.lo + 1 whenever the weight is non-zero.
            let (a, b) = pair(values, idx);
            a + (b - a) * bx.w
        }
    };
    let r0 = row(by.lo);
    if by.w == 0.0 {
        r0
    } else {
        r0 + (row(by.hi) - r0) * by.w
    }
}

/// [`bilinear`] for raw current components, without branches: a weight of 0 times a
/// finite neighbour (every `i16` is) adds exactly 0, so both rows and both columns are
/// always read (a neighbour past the end reads 0 and is weighted 0).
#[inline(always)]
pub(crate) fn bilinear_raw(
    values: &LeView<'_, i16>,
    base: usize,
    nx: usize,
    bx: Bracket,
    by: Bracket,
) -> f32 {
    let (a, b) = pair(values, base + by.lo * nx + bx.lo);
    let (c, d) = pair(values, base + by.hi * nx + bx.lo);
    let r0 = a + (b - a) * bx.w;
    let r1 = c + (d - c) * bx.w;
    r0 + (r1 - r0) * by.w
}

#[inline]
pub(crate) fn lerp(a: f32, b: f32, w: f32) -> f32 {
    a + (b - a) * w
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::le::{SinkExt, SliceSink};

    #[test]
    fn regular_clamps_and_brackets() {
        for v in [-5.0, f32::NAN, f32::NEG_INFINITY] {
            let b = regular(v, 0.0, 10.0, 3);
            assert_eq!((b.lo, b.w), (0, 0.0));
        }
        let b = regular(15.0, 0.0, 10.0, 3);
        assert_eq!((b.lo, b.hi), (1, 2));
        assert!((b.w - 0.5).abs() < 1e-6);
        let b = regular(1e9, 0.0, 10.0, 3);
        assert_eq!((b.lo, b.hi, b.w), (1, 2, 1.0));
        assert_eq!(regular(7.0, 0.0, 10.0, 1), Bracket::FIRST);
    }

    #[test]
    fn irregular_brackets() {
        let mut buf = [0u8; 16];
        let mut s = SliceSink::new(&mut buf);
        s.array([0.0f32, 10.0, 50.0, 100.0]).unwrap();
        let v = LeView::<f32>::new(&buf).unwrap();
        assert_eq!(irregular(-1.0, &v), Bracket::FIRST);
        let b = irregular(30.0, &v);
        assert_eq!((b.lo, b.hi), (1, 2));
        assert!((b.w - 0.5).abs() < 1e-6);
        let b = irregular(10.0, &v);
        assert_eq!((b.lo, b.w), (1, 0.0));
        let b = irregular(500.0, &v);
        assert_eq!((b.lo, b.hi, b.w), (2, 3, 1.0));
    }
}
