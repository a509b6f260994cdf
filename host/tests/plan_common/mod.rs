//! The planner tests' and benchmark's seeded missions: one generator, in
//! `auvplan::mission::generate::seeded`.
#![allow(unused_imports)]

pub use auvplan::mission::generate::seeded::{Spec, ompl, paper, spec_text};

/// Signed distance to a polygon outline in f64 (negative inside), by winding number:
/// the tests' own check of the core's polygons, written apart from them.
#[allow(dead_code)]
pub fn polygon_signed_distance(poly: &[[f64; 2]], p: [f64; 2]) -> f64 {
    let mut wn = 0i32;
    let mut d2 = f64::INFINITY;
    for (i, a) in poly.iter().enumerate() {
        let b = poly[(i + 1) % poly.len()];
        let (ex, ey) = (b[0] - a[0], b[1] - a[1]);
        let t = (((p[0] - a[0]) * ex + (p[1] - a[1]) * ey) / (ex * ex + ey * ey)).clamp(0.0, 1.0);
        d2 = d2.min((p[0] - a[0] - t * ex).powi(2) + (p[1] - a[1] - t * ey).powi(2));
        let side = ex * (p[1] - a[1]) - ey * (p[0] - a[0]);
        if a[1] <= p[1] && b[1] > p[1] && side > 0.0 {
            wn += 1;
        } else if a[1] > p[1] && b[1] <= p[1] && side < 0.0 {
            wn -= 1;
        }
    }
    if wn != 0 { -d2.sqrt() } else { d2.sqrt() }
}
