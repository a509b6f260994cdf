//! Exact distances from a straight segment to the obstacle shapes, and the altitude
//! band along a segment over the bilinear seafloor. The vehicle flies the line between
//! two propagation states, so a plan is judged on that line, not on samples of it.
//!
//! Plain `[f32; 3]` arithmetic rather than nalgebra: the few dot products here read as
//! clearly written out, and they keep the core free of a dependency whose indexing
//! would have to be proven panic-free at link time.

use super::{Obstacle, box_signed_distance};

#[inline]
fn dot(a: [f32; 3], b: [f32; 3]) -> f32 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

#[inline]
fn along(a: [f32; 3], d: [f32; 3], t: f32) -> [f32; 3] {
    [a[0] + d[0] * t, a[1] + d[1] * t, a[2] + d[2] * t]
}

/// Squared Euclidean distance from `p` to the closed box (0 inside or on it).
#[inline]
fn box_distance2(min: [f32; 3], max: [f32; 3], p: [f32; 3]) -> f32 {
    let mut s = 0.0f32;
    for ((lo, hi), v) in min.into_iter().zip(max).zip(p) {
        let e = (lo - v).max(v - hi);
        if e > 0.0 {
            s += e * e;
        }
    }
    s
}

/// The parameter interval `[t_in, t_out]` of `a + t d`, `t` in `[0, 1]`, inside the
/// closed box (slab test), or `None` when the segment misses it.
fn box_slab(min: [f32; 3], max: [f32; 3], a: [f32; 3], d: [f32; 3]) -> Option<(f32, f32)> {
    let (mut t0, mut t1) = (0.0f32, 1.0f32);
    for (((lo, hi), o), v) in min.into_iter().zip(max).zip(a).zip(d) {
        if v == 0.0 {
            if o < lo || o > hi {
                return None;
            }
            continue;
        }
        let (ta, tb) = ((lo - o) / v, (hi - o) / v);
        t0 = t0.max(ta.min(tb));
        t1 = t1.min(ta.max(tb));
        if !(t0 <= t1) {
            return None;
        }
    }
    Some((t0, t1))
}

/// Smallest Euclidean distance from the segment `a -> b` to the closed box: 0 when
/// they meet. The squared distance along the segment is convex and quadratic between
/// the (at most six) parameters where a coordinate crosses a face plane, so its
/// minimum is the least of each piece's clamped vertex.
pub fn segment_box_distance_m(min: [f32; 3], max: [f32; 3], a: [f32; 3], b: [f32; 3]) -> f32 {
    let d = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
    if box_slab(min, max, a, d).is_some() {
        return 0.0;
    }
    // 0, the face crossings inside (0, 1) (at most six), and 1.
    let mut knots = [0.0f32; 8];
    let mut n = 1usize;
    let mut push = |t: f32| {
        if let Some(slot) = knots.get_mut(n) {
            *slot = t;
            n += 1;
        }
    };
    for (((lo, hi), o), v) in min.into_iter().zip(max).zip(a).zip(d) {
        if v == 0.0 {
            continue;
        }
        for face in [lo, hi] {
            let t = (face - o) / v;
            if t > 0.0 && t < 1.0 {
                push(t);
            }
        }
    }
    push(1.0);
    let knots = knots.get_mut(..n).unwrap_or(&mut []);
    sort_small(knots);
    let mut best = f32::INFINITY;
    for w in knots.windows(2) {
        let (t0, t1) = (
            w.first().copied().unwrap_or(0.0),
            w.last().copied().unwrap_or(1.0),
        );
        // Which side of each slab the piece is on is fixed inside it: read it at the
        // middle, and minimise the sum of the outside axes' squared excesses.
        let m = along(a, d, 0.5 * (t0 + t1));
        let (mut ss, mut cs) = (0.0f32, 0.0f32);
        for ((((lo, hi), o), v), mk) in min.into_iter().zip(max).zip(a).zip(d).zip(m) {
            let (c, s) = if mk < lo {
                (lo - o, -v)
            } else if mk > hi {
                (o - hi, v)
            } else {
                continue;
            };
            ss += s * s;
            cs += c * s;
        }
        let t = if ss > 0.0 {
            // max/min, not clamp: no panic path for the link-time proof.
            (-cs / ss).max(t0).min(t1)
        } else {
            t0
        };
        best = best
            .min(box_distance2(min, max, along(a, d, t)))
            .min(box_distance2(min, max, along(a, d, t0)))
            .min(box_distance2(min, max, along(a, d, t1)));
    }
    crate::math::sqrtf(best)
}

/// Insertion sort of a few values (NaN last), written with slice patterns so that no
/// bounds check or comparator panic is left for the link-time panic proof.
pub(crate) fn sort_small(v: &mut [f32]) {
    for i in 1..v.len() {
        let mut j = i;
        while j > 0 {
            match v.get_mut(j - 1..=j) {
                Some([a, b]) if a.total_cmp(b).is_gt() => core::mem::swap(a, b),
                _ => break,
            }
            j -= 1;
        }
    }
}

/// Smallest signed distance from the segment `a -> b` to the obstacle's surface
/// (negative when it passes inside), exact for spheres; for boxes and prisms exact
/// outside and, when the segment enters, the signed distance at the middle of a chord
/// inside (negative, which is all that a margin test needs).
pub fn segment_obstacle_distance_m(o: &Obstacle, a: [f32; 3], b: [f32; 3]) -> f32 {
    let d = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
    match *o {
        Obstacle::Sphere { center_m, radius_m } => {
            let ac = [center_m[0] - a[0], center_m[1] - a[1], center_m[2] - a[2]];
            let dd = dot(d, d);
            let t = if dd > 0.0 {
                (dot(ac, d) / dd).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let p = along(a, d, t);
            let q = [p[0] - center_m[0], p[1] - center_m[1], p[2] - center_m[2]];
            crate::math::sqrtf(dot(q, q)) - radius_m
        }
        Obstacle::Box { min_m, max_m } => match box_slab(min_m, max_m, a, d) {
            Some((t0, t1)) => box_signed_distance(min_m, max_m, along(a, d, 0.5 * (t0 + t1))),
            None => segment_box_distance_m(min_m, max_m, a, b),
        },
        Obstacle::Prism {
            min_m,
            max_m,
            ref footprint,
        } => footprint.segment_prism_distance_m([min_m[2], max_m[2]], a, b),
    }
}

/// Whether the segment's bounding box is at least `margin_m` from the box `lo..hi`
/// on some axis: then the segment is at least that far from what the box holds (an
/// exact reject).
#[inline]
pub(crate) fn far_apart_box(
    lo: [f32; 3],
    hi: [f32; 3],
    a: [f32; 3],
    b: [f32; 3],
    margin_m: f32,
) -> bool {
    lo.into_iter()
        .zip(hi)
        .zip(a)
        .zip(b)
        .any(|(((lo, hi), a), b)| lo - a.max(b) >= margin_m || a.min(b) - hi >= margin_m)
}

/// Least and greatest value on `s` in `[0, 1]` of the quadratic through `(0, h0)`,
/// `(0.5, hm)`, `(1, h1)`.
#[inline]
pub(crate) fn quad_range(h0: f32, hm: f32, h1: f32) -> (f32, f32) {
    let (lo, hi) = (h0.min(h1), h0.max(h1));
    let qa = 2.0 * h0 - 4.0 * hm + 2.0 * h1;
    let qb = -3.0 * h0 + 4.0 * hm - h1;
    // Curvature at the rounding level of the three values is a straight line: its
    // "vertex" would only be rounding noise below the ends.
    if qa.abs() > 8.0 * f32::EPSILON * (h0.abs() + hm.abs() + h1.abs()) {
        let s = -qb / (2.0 * qa);
        if s > 0.0 && s < 1.0 {
            let v = h0 + s * (qb + s * qa);
            return (lo.min(v), hi.max(v));
        }
    }
    (lo, hi)
}

/// The first `s` in `[0, 1]` where the quadratic through `(0, h0)`, `(0.5, hm)`,
/// `(1, h1)` is at most `level`, if any.
pub(crate) fn quad_first_at_most(h0: f32, hm: f32, h1: f32, level: f32) -> Option<f32> {
    if h0 <= level {
        return Some(0.0);
    }
    let qa = 2.0 * h0 - 4.0 * hm + 2.0 * h1;
    let qb = -3.0 * h0 + 4.0 * hm - h1;
    let qc = h0 - level;
    // qc > 0: the first crossing downwards is the smaller root in [0, 1].
    let mut best: Option<f32> = None;
    if qa.abs() <= f32::EPSILON * (qb.abs() + qc.abs()) {
        if qb < 0.0 {
            best = Some(-qc / qb);
        }
    } else {
        let disc = qb * qb - 4.0 * qa * qc;
        if disc >= 0.0 {
            let r = crate::math::sqrtf(disc);
            for s in [(-qb - r) / (2.0 * qa), (-qb + r) / (2.0 * qa)] {
                if (0.0..=1.0).contains(&s) && best.is_none_or(|b| s < b) {
                    best = Some(s);
                }
            }
        }
    }
    match best {
        Some(s) if s <= 1.0 => Some(s.max(0.0)),
        _ => (h1 <= level).then_some(1.0),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Brute force: the least distance over a fine sampling of the segment.
    fn sampled(o: &Obstacle, a: [f32; 3], b: [f32; 3]) -> f32 {
        let d = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
        (0..=20_000)
            .map(|i| o.signed_distance_m(along(a, d, i as f32 / 20_000.0)))
            .fold(f32::INFINITY, f32::min)
    }

    #[test]
    fn segment_distances_match_dense_sampling() {
        let boxo = Obstacle::Box {
            min_m: [10.0, 20.0, 5.0],
            max_m: [30.0, 25.0, 40.0],
        };
        let sph = Obstacle::Sphere {
            center_m: [0.0, 0.0, 10.0],
            radius_m: 4.0,
        };
        let mut seed = 12345u32;
        let mut r = |lo: f32, hi: f32| {
            seed = seed.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
            lo + (hi - lo) * ((seed >> 8) as f32 / (1u32 << 24) as f32)
        };
        for _ in 0..300 {
            let a = [r(-20.0, 50.0), r(-20.0, 50.0), r(-5.0, 50.0)];
            let b = [r(-20.0, 50.0), r(-20.0, 50.0), r(-5.0, 50.0)];
            for o in [boxo, sph] {
                let exact = segment_obstacle_distance_m(&o, a, b);
                let s = sampled(&o, a, b);
                if s > 0.0 {
                    // Outside: exact is the true minimum, samples can only be above it.
                    assert!(
                        exact <= s + 1e-3 && exact >= s - 0.02,
                        "{o:?} {a:?} {b:?}: {exact} vs {s}"
                    );
                } else {
                    assert!(exact <= 1e-3, "{o:?} {a:?} {b:?}: {exact} vs {s}");
                }
            }
        }
    }

    #[test]
    fn corner_cut_between_clear_ends_is_found() {
        // Both ends 1 m off the box's faces, the chord cuts its corner.
        let o = Obstacle::Box {
            min_m: [0.0, 0.0, 0.0],
            max_m: [10.0, 10.0, 10.0],
        };
        let a = [11.0, 8.0, 5.0];
        let b = [8.0, 11.0, 5.0];
        assert!(o.signed_distance_m(a) >= 1.0 && o.signed_distance_m(b) >= 1.0);
        assert!(segment_obstacle_distance_m(&o, a, b) < 0.0);
        // Passing the corner diagonally outside: distance to the edge (10, 10, z).
        let a = [12.0, 10.0, 5.0];
        let b = [10.0, 12.0, 5.0];
        let d = segment_obstacle_distance_m(&o, a, b);
        assert!((d - core::f32::consts::SQRT_2).abs() < 1e-4, "{d}");
    }

    #[test]
    fn quadratic_helpers() {
        // h(s) = (s - 0.5)^2 * 4: 1 at the ends, 0 in the middle.
        assert_eq!(quad_range(1.0, 0.0, 1.0), (0.0, 1.0));
        let s = quad_first_at_most(1.0, 0.0, 1.0, 0.25).unwrap();
        assert!((s - 0.25).abs() < 1e-5, "{s}");
        assert_eq!(quad_first_at_most(2.0, 1.5, 1.0, 0.5), None);
        assert_eq!(quad_first_at_most(0.2, 1.5, 1.0, 0.5), Some(0.0));
        let s = quad_first_at_most(2.0, 1.5, 1.0, 1.25).unwrap();
        assert!((s - 0.75).abs() < 1e-5, "{s}");
    }
}
