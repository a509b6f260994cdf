//! Helm steering toward a point: a crab angle that cancels the cross-track current so
//! that the velocity over ground points at the target, and a depth set-point that
//! tracks the seafloor in the middle of the altitude band.

use crate::vehicle::{Helm, VehicleState};

use super::Env;

/// The helm set-point that steers from `s` toward `target` at water speed `speed_mps`.
///
/// Heading: with `u` the unit vector to the target, `n` its normal and `c` the current,
/// the water velocity `w` has `w.n = -c.n` (cancelling the cross current) and
/// `w.u = sqrt(speed^2 - (c.n)^2)`; when the cross current is stronger than the
/// vehicle, it heads straight at the target. Depth: the middle of the band at the
/// vehicle and at a point `lookahead_s` ahead, the shallower of the two, so a rising
/// seafloor is met early.
pub fn steer<E: Env + ?Sized>(
    env: &E,
    s: &VehicleState,
    target: [f32; 2],
    speed_mps: f32,
    lookahead_s: f32,
) -> Helm {
    let dx = target[0] - s.x_m;
    let dy = target[1] - s.y_m;
    let dist = libm::sqrtf(dx * dx + dy * dy);
    let c = env.current_mps(s.x_m, s.y_m, s.depth_m, s.t_s);
    let (heading_rad, ground_mps, ux, uy) = if dist > 1.0e-3 {
        let (ux, uy) = (dx / dist, dy / dist);
        // n = u rotated +90 degrees (counter-clockwise in x-east, y-north).
        let (nx, ny) = (-uy, ux);
        let c_par = c[0] * ux + c[1] * uy;
        let c_perp = c[0] * nx + c[1] * ny;
        let (wx, wy) = if c_perp.abs() < speed_mps {
            let w_par = libm::sqrtf(speed_mps * speed_mps - c_perp * c_perp);
            (w_par * ux - c_perp * nx, w_par * uy - c_perp * ny)
        } else {
            (ux, uy)
        };
        let w_par = wx * ux + wy * uy;
        (libm::atan2f(wx, wy), (w_par + c_par).max(0.1), ux, uy)
    } else {
        let (sx, sy) = (libm::sinf(s.heading_rad), libm::cosf(s.heading_rad));
        (s.heading_rad, speed_mps.max(0.1), sx, sy)
    };
    let ahead = (ground_mps * lookahead_s).min(dist.max(1.0));
    let here = band_mid(env, s.x_m, s.y_m);
    let there = band_mid(env, s.x_m + ux * ahead, s.y_m + uy * ahead);
    let depth_m = match (here, there) {
        (Some(a), Some(b)) => a.min(b),
        (Some(a), None) | (None, Some(a)) => a,
        (None, None) => s.depth_m,
    };
    Helm {
        heading_rad: wrap_2pi(heading_rad),
        speed_mps,
        depth_m,
    }
}

fn band_mid<E: Env + ?Sized>(env: &E, x_m: f32, y_m: f32) -> Option<f32> {
    env.band_depth_range_m(x_m, y_m).map(|[a, b]| 0.5 * (a + b))
}

/// Heading into [0, 2 pi).
pub fn wrap_2pi(a: f32) -> f32 {
    let tau = core::f32::consts::TAU;
    let r = a - tau * libm::floorf(a / tau);
    if r >= tau || !r.is_finite() { 0.0 } else { r }
}
