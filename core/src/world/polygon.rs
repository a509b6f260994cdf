//! Simple polygons in the (x, y) plane, with a fixed vertex capacity: the footprints of
//! polygon areas, and of obstacles extruded over a depth range (prisms).
//!
//! A prism is the product of a polygon and a depth interval, so the squared distance
//! from a point to it is the sum of the squared (x, y) distance to the polygon and the
//! squared depth distance to the interval. Along a segment each edge's share of that
//! sum is a convex piecewise quadratic, which makes the segment distance exact with
//! the same knot-and-vertex method as the boxes' ([`super::segment`]).
//!
//! Membership is even-odd (crossing number): a point on an edge may fall either side,
//! as it may for any floating-point test; the margins keep real decisions off edges.

use serde::{Deserialize, Serialize};

use crate::capacity::MAX_POLYGON_VERTICES;

/// A simple polygon of 3 to [`MAX_POLYGON_VERTICES`] vertices, stored inline (it is
/// `Copy` and needs no allocator). Vertex order may be either way round.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Polygon {
    n: u8,
    xy_m: [[f32; 2]; MAX_POLYGON_VERTICES],
}

/// Why a vertex list is not a polygon the core takes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PolygonError {
    /// Fewer than 3 vertices.
    TooFew { n: usize },
    /// More than [`MAX_POLYGON_VERTICES`].
    TooMany { n: usize },
    /// Vertex `index` has a NaN or infinite coordinate.
    NotFinite { index: usize },
    /// Edges `a` and `b` (edge `i` runs from vertex `i` to `i + 1`) cross or touch,
    /// or the polygon has no area.
    NotSimple { a: usize, b: usize },
}

impl core::fmt::Display for PolygonError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match *self {
            PolygonError::TooFew { n } => write!(f, "{n} vertices; a polygon needs at least 3"),
            PolygonError::TooMany { n } => write!(
                f,
                "{n} vertices; at most {MAX_POLYGON_VERTICES} fit (simplify the outline)"
            ),
            PolygonError::NotFinite { index } => {
                write!(f, "vertex {index} is not a finite number")
            }
            PolygonError::NotSimple { a, b } if a == b => {
                write!(f, "the outline encloses no area")
            }
            PolygonError::NotSimple { a, b } => write!(
                f,
                "edges {a} and {b} cross or touch; the outline must be a simple polygon"
            ),
        }
    }
}

#[inline]
fn cross(o: [f32; 2], a: [f32; 2], b: [f32; 2]) -> f32 {
    (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])
}

/// Whether closed segments `p1 p2` and `q1 q2` meet.
fn segments_meet(p1: [f32; 2], p2: [f32; 2], q1: [f32; 2], q2: [f32; 2]) -> bool {
    let d1 = cross(q1, q2, p1);
    let d2 = cross(q1, q2, p2);
    let d3 = cross(p1, p2, q1);
    let d4 = cross(p1, p2, q2);
    if ((d1 > 0.0 && d2 < 0.0) || (d1 < 0.0 && d2 > 0.0))
        && ((d3 > 0.0 && d4 < 0.0) || (d3 < 0.0 && d4 > 0.0))
    {
        return true;
    }
    let on = |a: [f32; 2], b: [f32; 2], p: [f32; 2], d: f32| {
        d == 0.0
            && p[0] >= a[0].min(b[0])
            && p[0] <= a[0].max(b[0])
            && p[1] >= a[1].min(b[1])
            && p[1] <= a[1].max(b[1])
    };
    on(q1, q2, p1, d1) || on(q1, q2, p2, d2) || on(p1, p2, q1, d3) || on(p1, p2, q2, d4)
}

/// Squared distance from `p` to the segment `a b`.
#[inline]
fn point_segment_distance2(p: [f32; 2], a: [f32; 2], b: [f32; 2]) -> f32 {
    let e = [b[0] - a[0], b[1] - a[1]];
    let w = [p[0] - a[0], p[1] - a[1]];
    let ee = e[0] * e[0] + e[1] * e[1];
    // max/min, not clamp: no panic path for the link-time proof.
    #[allow(clippy::manual_clamp)]
    let s = if ee > 0.0 {
        ((w[0] * e[0] + w[1] * e[1]) / ee).max(0.0).min(1.0)
    } else {
        0.0
    };
    let q = [w[0] - s * e[0], w[1] - s * e[1]];
    q[0] * q[0] + q[1] * q[1]
}

/// Squared distance of `z` outside `[lo, hi]` (0 inside).
#[inline]
fn interval_distance2(z: f32, lo: f32, hi: f32) -> f32 {
    let e = (lo - z).max(z - hi);
    if e > 0.0 { e * e } else { 0.0 }
}

impl Polygon {
    /// A polygon from its vertices, checked: 3 to [`MAX_POLYGON_VERTICES`] finite
    /// vertices, no two edges meeting except neighbours at their shared vertex, and a
    /// non-zero area.
    pub fn new(xy_m: &[[f32; 2]]) -> Result<Polygon, PolygonError> {
        let n = xy_m.len();
        if n < 3 {
            return Err(PolygonError::TooFew { n });
        }
        if n > MAX_POLYGON_VERTICES {
            return Err(PolygonError::TooMany { n });
        }
        let mut p = Polygon {
            n: n as u8,
            xy_m: [[0.0; 2]; MAX_POLYGON_VERTICES],
        };
        for (i, (slot, v)) in p.xy_m.iter_mut().zip(xy_m).enumerate() {
            if !(v[0].is_finite() && v[1].is_finite()) {
                return Err(PolygonError::NotFinite { index: i });
            }
            *slot = *v;
        }
        p.check_simple()?;
        Ok(p)
    }

    /// A polygon from vertices already checked (a decoded world's): no test, extra
    /// vertices past the capacity dropped.
    pub(crate) fn from_trusted(xy_m: &[[f32; 2]]) -> Polygon {
        let mut p = Polygon {
            n: xy_m.len().min(MAX_POLYGON_VERTICES) as u8,
            xy_m: [[0.0; 2]; MAX_POLYGON_VERTICES],
        };
        for (slot, v) in p.xy_m.iter_mut().zip(xy_m) {
            *slot = *v;
        }
        p
    }

    /// The polygon's vertices, in order.
    #[inline]
    pub fn vertices(&self) -> &[[f32; 2]] {
        self.xy_m.get(..self.n as usize).unwrap_or(&[])
    }

    /// Edges `(from, to)`; the last closes the outline.
    #[inline]
    pub fn edges(&self) -> impl Iterator<Item = ([f32; 2], [f32; 2])> + '_ {
        let v = self.vertices();
        let first = v.first().copied().unwrap_or([0.0; 2]);
        v.iter()
            .zip(v.iter().skip(1).copied().chain(core::iter::once(first)))
            .map(|(a, b)| (*a, b))
    }

    /// Signed area, m^2 (positive counter-clockwise).
    pub fn signed_area_m2(&self) -> f32 {
        0.5 * self
            .edges()
            .map(|(a, b)| a[0] * b[1] - b[0] * a[1])
            .sum::<f32>()
    }

    fn check_simple(&self) -> Result<(), PolygonError> {
        if !(self.signed_area_m2().abs() > 0.0) {
            return Err(PolygonError::NotSimple { a: 0, b: 0 });
        }
        let n = self.n as usize;
        for (i, (a1, a2)) in self.edges().enumerate() {
            for (j, (b1, b2)) in self.edges().enumerate().skip(i + 1) {
                // Neighbours share a vertex; they may only meet there (checked by
                // the collinear fold-back test below).
                let neighbours = j == i + 1 || (i == 0 && j == n - 1);
                if neighbours {
                    // Folding back onto the previous edge: the far end lies on it.
                    let (shared, other_a, other_b) = if j == i + 1 {
                        (a2, a1, b2)
                    } else {
                        (a1, a2, b1)
                    };
                    if cross(shared, other_a, other_b) == 0.0 {
                        let da = [other_a[0] - shared[0], other_a[1] - shared[1]];
                        let db = [other_b[0] - shared[0], other_b[1] - shared[1]];
                        if da[0] * db[0] + da[1] * db[1] > 0.0 {
                            return Err(PolygonError::NotSimple { a: i, b: j });
                        }
                    }
                    continue;
                }
                if segments_meet(a1, a2, b1, b2) {
                    return Err(PolygonError::NotSimple { a: i, b: j });
                }
            }
        }
        Ok(())
    }

    /// The (x, y) bounding box: `([x_min, y_min], [x_max, y_max])`.
    pub fn bbox(&self) -> ([f32; 2], [f32; 2]) {
        self.vertices().iter().fold(
            ([f32::INFINITY; 2], [f32::NEG_INFINITY; 2]),
            |(lo, hi), v| {
                (
                    [lo[0].min(v[0]), lo[1].min(v[1])],
                    [hi[0].max(v[0]), hi[1].max(v[1])],
                )
            },
        )
    }

    /// Whether (x, y) is inside (even-odd rule).
    #[inline]
    pub fn contains(&self, x_m: f32, y_m: f32) -> bool {
        let mut inside = false;
        for (a, b) in self.edges() {
            if (a[1] > y_m) != (b[1] > y_m) {
                let x_cross = a[0] + (y_m - a[1]) / (b[1] - a[1]) * (b[0] - a[0]);
                if x_m < x_cross {
                    inside = !inside;
                }
            }
        }
        inside
    }

    /// Distance from (x, y) to the outline, m.
    pub fn boundary_distance_m(&self, x_m: f32, y_m: f32) -> f32 {
        let p = [x_m, y_m];
        let d2 = self
            .edges()
            .map(|(a, b)| point_segment_distance2(p, a, b))
            .fold(f32::INFINITY, f32::min);
        crate::math::sqrtf(d2)
    }

    /// Signed distance from (x, y) to the outline: negative inside.
    pub fn signed_distance_m(&self, x_m: f32, y_m: f32) -> f32 {
        let d = self.boundary_distance_m(x_m, y_m);
        if self.contains(x_m, y_m) { -d } else { d }
    }

    /// Whether (x, y) is inside and at least `inset_m` from the outline.
    #[inline]
    pub fn contains_inset(&self, x_m: f32, y_m: f32, inset_m: f32) -> bool {
        self.contains(x_m, y_m) && (inset_m <= 0.0 || self.boundary_distance_m(x_m, y_m) >= inset_m)
    }

    /// Whether the closed rectangle `[x0, x1] x [y0, y1]` and the polygon share a
    /// point.
    pub fn meets_rect(&self, x0: f32, y0: f32, x1: f32, y1: f32) -> bool {
        if self.contains(0.5 * (x0 + x1), 0.5 * (y0 + y1)) {
            return true;
        }
        let inside = |v: [f32; 2]| x0 <= v[0] && v[0] <= x1 && y0 <= v[1] && v[1] <= y1;
        if self.vertices().iter().any(|v| inside(*v)) {
            return true;
        }
        let corners = [[x0, y0], [x1, y0], [x1, y1], [x0, y1]];
        if corners.iter().any(|c| self.contains(c[0], c[1])) {
            return true;
        }
        let sides = [
            (corners[0], corners[1]),
            (corners[1], corners[2]),
            (corners[2], corners[3]),
            (corners[3], corners[0]),
        ];
        self.edges()
            .any(|(a, b)| sides.iter().any(|(c, d)| segments_meet(a, b, *c, *d)))
    }

    /// Signed distance from `p` = (x, y, depth) to the prism of this footprint over
    /// depths `[lo, hi]`: Euclidean outside, minus the distance to the nearest face
    /// inside.
    pub fn prism_signed_distance_m(&self, depth_m: [f32; 2], p: [f32; 3]) -> f32 {
        let dxy = self.boundary_distance_m(p[0], p[1]);
        let inside_xy = self.contains(p[0], p[1]);
        // > 0 outside the depth interval, <= 0 inside (minus the nearer face's distance).
        let dz = (depth_m[0] - p[2]).max(p[2] - depth_m[1]);
        match (inside_xy, dz > 0.0) {
            (true, false) => -(dxy.min(-dz)),
            (true, true) => dz,
            (false, false) => dxy,
            (false, true) => crate::math::sqrtf(dxy * dxy + dz * dz),
        }
    }

    /// Smallest signed distance from the segment `a -> b` to the prism of this
    /// footprint over `depth_m`: exact outside; when the segment enters the prism, the
    /// signed distance at the middle of the first piece inside (negative).
    pub fn segment_prism_distance_m(&self, depth_m: [f32; 2], a: [f32; 3], b: [f32; 3]) -> f32 {
        let d = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
        let at = |t: f32| [a[0] + d[0] * t, a[1] + d[1] * t, a[2] + d[2] * t];
        let (lo, hi) = (depth_m[0], depth_m[1]);
        // The parameters where the (x, y) track crosses an edge cut [0, 1] into pieces
        // that are wholly inside or wholly outside the footprint.
        let mut knots = [0.0f32; MAX_POLYGON_VERTICES + 2];
        let mut n = 1usize;
        for (p, q) in self.edges() {
            let e = [q[0] - p[0], q[1] - p[1]];
            let den = d[0] * e[1] - d[1] * e[0];
            if den == 0.0 {
                continue;
            }
            let w = [p[0] - a[0], p[1] - a[1]];
            let t = (w[0] * e[1] - w[1] * e[0]) / den;
            let s = (w[0] * d[1] - w[1] * d[0]) / den;
            if t > 0.0
                && t < 1.0
                && (0.0..=1.0).contains(&s)
                && let Some(slot) = knots.get_mut(n)
            {
                *slot = t;
                n += 1;
            }
        }
        if let Some(slot) = knots.get_mut(n) {
            *slot = 1.0;
            n += 1;
        }
        let knots = knots.get_mut(..n).unwrap_or(&mut []);
        super::segment::sort_small(knots);
        // Inside the footprint the distance is the depth distance alone.
        let mut best2 = f32::INFINITY;
        for w in knots.windows(2) {
            let (t0, t1) = (
                w.first().copied().unwrap_or(0.0),
                w.last().copied().unwrap_or(1.0),
            );
            let m = at(0.5 * (t0 + t1));
            if !self.contains(m[0], m[1]) {
                continue;
            }
            // Where z(t) is within [lo, hi] on this piece, the segment is inside.
            let (z0, z1) = (a[2] + d[2] * t0, a[2] + d[2] * t1);
            let (zmin, zmax) = (z0.min(z1), z0.max(z1));
            if zmax >= lo && zmin <= hi {
                let (s0, s1) = if d[2] == 0.0 {
                    (t0, t1)
                } else {
                    let (ta, tb) = ((lo - a[2]) / d[2], (hi - a[2]) / d[2]);
                    (ta.min(tb).max(t0), ta.max(tb).min(t1))
                };
                let mid = at(0.5 * (s0 + s1));
                return self.prism_signed_distance_m(depth_m, mid).min(0.0);
            }
            best2 = best2
                .min(interval_distance2(z0, lo, hi))
                .min(interval_distance2(z1, lo, hi));
        }
        // Outside: each edge's vertical wall, as a convex piecewise quadratic in t.
        for (p, q) in self.edges() {
            let e = [q[0] - p[0], q[1] - p[1]];
            let ee = e[0] * e[0] + e[1] * e[1];
            let mut k = [0.0f32; 6];
            let mut m = 1usize;
            let mut push = |t: f32| {
                if t > 0.0
                    && t < 1.0
                    && let Some(slot) = k.get_mut(m)
                {
                    *slot = t;
                    m += 1;
                }
            };
            // Projection parameter s(t) = alpha + beta t crosses 0 and 1.
            let alpha = ((a[0] - p[0]) * e[0] + (a[1] - p[1]) * e[1]) / ee.max(f32::MIN_POSITIVE);
            let beta = (d[0] * e[0] + d[1] * e[1]) / ee.max(f32::MIN_POSITIVE);
            if beta != 0.0 {
                push(-alpha / beta);
                push((1.0 - alpha) / beta);
            }
            if d[2] != 0.0 {
                push((lo - a[2]) / d[2]);
                push((hi - a[2]) / d[2]);
            }
            if let Some(slot) = k.get_mut(m) {
                *slot = 1.0;
                m += 1;
            }
            let k = k.get_mut(..m).unwrap_or(&mut []);
            super::segment::sort_small(k);
            let f = |t: f32| {
                let s = at(t);
                point_segment_distance2([s[0], s[1]], p, q) + interval_distance2(s[2], lo, hi)
            };
            for w in k.windows(2) {
                let (t0, t1) = (
                    w.first().copied().unwrap_or(0.0),
                    w.last().copied().unwrap_or(1.0),
                );
                // Exactly quadratic on the piece: its least value from three samples.
                let (lo2, _) = super::segment::quad_range(f(t0), f(0.5 * (t0 + t1)), f(t1));
                best2 = best2.min(lo2.max(0.0));
            }
        }
        crate::math::sqrtf(best2)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An L: the 20 x 20 square without its north-east 10 x 10 quarter.
    fn ell() -> Polygon {
        Polygon::new(&[
            [0.0, 0.0],
            [20.0, 0.0],
            [20.0, 10.0],
            [10.0, 10.0],
            [10.0, 20.0],
            [0.0, 20.0],
        ])
        .unwrap()
    }

    #[test]
    fn membership_and_distance_of_a_concave_outline() {
        let l = ell();
        assert!(l.contains(5.0, 5.0));
        assert!(l.contains(15.0, 5.0));
        assert!(l.contains(5.0, 15.0));
        assert!(!l.contains(15.0, 15.0), "the missing quarter");
        assert!(!l.contains(-1.0, 5.0));
        assert!((l.boundary_distance_m(15.0, 15.0) - 5.0).abs() < 1e-5);
        assert!((l.signed_distance_m(5.0, 5.0) + 5.0).abs() < 1e-5);
        assert!(l.contains_inset(5.0, 5.0, 4.9));
        assert!(!l.contains_inset(5.0, 5.0, 5.1));
        assert!((l.signed_area_m2().abs() - 300.0).abs() < 1e-3);
        assert!(!l.meets_rect(12.0, 12.0, 30.0, 30.0));
        assert!(l.meets_rect(9.0, 12.0, 30.0, 30.0));
        assert!(l.meets_rect(-5.0, -5.0, 30.0, 30.0), "rectangle holds all");
        assert!(
            l.meets_rect(1.0, 1.0, 2.0, 2.0),
            "polygon holds the rectangle"
        );
    }

    #[test]
    fn bad_outlines_are_named() {
        assert_eq!(
            Polygon::new(&[[0.0, 0.0], [1.0, 0.0]]),
            Err(PolygonError::TooFew { n: 2 })
        );
        let many = [[0.0f32, 0.0]; MAX_POLYGON_VERTICES + 1];
        assert_eq!(
            Polygon::new(&many),
            Err(PolygonError::TooMany {
                n: MAX_POLYGON_VERTICES + 1
            })
        );
        // A bow tie: edges 0 and 2 cross.
        let bow = Polygon::new(&[[0.0, 0.0], [10.0, 10.0], [10.0, 0.0], [0.0, 5.0]]);
        assert_eq!(bow, Err(PolygonError::NotSimple { a: 0, b: 2 }));
        let flat = Polygon::new(&[[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]]);
        assert!(matches!(flat, Err(PolygonError::NotSimple { .. })));
        let nan = Polygon::new(&[[0.0, 0.0], [f32::NAN, 0.0], [2.0, 2.0]]);
        assert_eq!(nan, Err(PolygonError::NotFinite { index: 1 }));
    }

    /// Dense sampling of the point distance along the segment.
    fn sampled(l: &Polygon, depth: [f32; 2], a: [f32; 3], b: [f32; 3]) -> f32 {
        (0..=4000)
            .map(|i| {
                let t = i as f32 / 4000.0;
                let p = [
                    a[0] + (b[0] - a[0]) * t,
                    a[1] + (b[1] - a[1]) * t,
                    a[2] + (b[2] - a[2]) * t,
                ];
                l.prism_signed_distance_m(depth, p)
            })
            .fold(f32::INFINITY, f32::min)
    }

    #[test]
    fn segment_prism_distance_matches_dense_sampling() {
        let l = ell();
        let depth = [10.0, 30.0];
        // A deterministic spread of segments around and through the L.
        let mut s = 0x9e37_79b9u32;
        let mut r = || {
            s ^= s << 13;
            s ^= s >> 17;
            s ^= s << 5;
            (s as f32 / u32::MAX as f32) * 60.0 - 20.0
        };
        for _ in 0..400 {
            let a = [r(), r(), r() + 20.0];
            let b = [r(), r(), r() + 20.0];
            let exact = l.segment_prism_distance_m(depth, a, b);
            let dense = sampled(&l, depth, a, b);
            if dense > 0.0 {
                assert!(
                    (exact - dense).abs() < 0.05 + 0.002 * dense.abs(),
                    "{a:?} -> {b:?}: exact {exact}, sampled {dense}"
                );
                assert!(exact <= dense + 1e-3, "never above the sampled minimum");
            } else {
                assert!(
                    exact <= 0.0,
                    "{a:?} -> {b:?} enters: {exact}, sampled {dense}"
                );
            }
        }
    }

    #[test]
    fn a_corner_cut_through_the_notch_is_seen() {
        let l = ell();
        // One end in the missing quarter, one east of the L, both clear; the line
        // between them cuts through the L's southern arm.
        let (a, b) = ([15.0, 12.0, 20.0], [25.0, 2.0, 20.0]);
        assert!(l.prism_signed_distance_m([10.0, 30.0], a) > 0.0);
        assert!(l.prism_signed_distance_m([10.0, 30.0], b) > 0.0);
        assert!(l.segment_prism_distance_m([10.0, 30.0], a, b) <= 0.0);
        // Over the top of the prism: clear by 2 m.
        let (a, b) = ([15.0, 12.0, 8.0], [25.0, 2.0, 8.0]);
        assert!((l.segment_prism_distance_m([10.0, 30.0], a, b) - 2.0).abs() < 1e-4);
    }
}
