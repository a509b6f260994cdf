//! Helm steering toward a point: a crab angle that cancels the cross-track current so
//! that the velocity over ground points at the target, and a depth set-point that
//! tracks the seafloor in the middle of the altitude band, or, when the target lies in
//! an area the vehicle is not in, inside that area's depth range where the band allows.

use crate::vehicle::{Helm, VehicleState};

use super::Env;

/// How far inside the altitude band an area's depth aim stays, m (less in a band
/// narrower than four times it).
pub const BAND_EDGE_MARGIN_M: f32 = 1.0;

/// The helm set-point that steers from `s` toward `target` at water speed `speed_mps`;
/// `area_depths_m` is [`Env::area_depth_range_m`] at the target for the vehicle's label,
/// `current_mps` the env's current at `s`.
///
/// Heading: with `u` the unit vector to the target, `n` its normal and `c` the current,
/// the water velocity `w` has `w.n = -c.n` (cancelling the cross current) and
/// `w.u = sqrt(speed^2 - (c.n)^2)`; when the cross current is stronger than the
/// vehicle, it heads straight at the target. Depth: the middle of the band at the
/// vehicle and at a point `lookahead_s` ahead, the shallower of the two, so a rising
/// seafloor is met early. When the target lies in the footprint of an area the vehicle
/// is not in, the depth aims at the middle of that area's depth range intersected with
/// the band at the target (an area whose depths miss mid-band is otherwise never
/// entered), still clamped to the band at the vehicle and ahead.
///
/// A segment of a random control ([`super::random_control::encode`]: a negative
/// speed) is not steered: its held set-point is returned as it is.
pub fn steer<E: Env + ?Sized>(
    env: &E,
    s: &VehicleState,
    target: [f32; 2],
    speed_mps: f32,
    lookahead_s: f32,
    area_depths_m: Option<[f32; 2]>,
    current_mps: [f32; 2],
) -> Helm {
    if let Some(h) = super::random_control::held(target, speed_mps) {
        return h;
    }
    let dx = target[0] - s.x_m;
    let dy = target[1] - s.y_m;
    let dist = crate::math::sqrtf(dx * dx + dy * dy);
    let c = current_mps;
    let (heading_rad, ground_mps, ux, uy) = if dist > 1.0e-3 {
        let (ux, uy) = (dx / dist, dy / dist);
        // n = u rotated +90 degrees (counter-clockwise in x-east, y-north).
        let (nx, ny) = (-uy, ux);
        let c_par = c[0] * ux + c[1] * uy;
        let c_perp = c[0] * nx + c[1] * ny;
        let (wx, wy) = if c_perp.abs() < speed_mps {
            let w_par = crate::math::sqrtf(speed_mps * speed_mps - c_perp * c_perp);
            (w_par * ux - c_perp * nx, w_par * uy - c_perp * ny)
        } else {
            (ux, uy)
        };
        let w_par = wx * ux + wy * uy;
        (
            crate::math::atan2f(wx, wy),
            (w_par + c_par).max(0.1),
            ux,
            uy,
        )
    } else {
        let (sx, sy) = (
            crate::math::sinf(s.heading_rad),
            crate::math::cosf(s.heading_rad),
        );
        (s.heading_rad, speed_mps.max(0.1), sx, sy)
    };
    let ahead = (ground_mps * lookahead_s).min(dist.max(1.0));
    let here = env.band_depth_range_m(s.x_m, s.y_m);
    let there = env.band_depth_range_m(s.x_m + ux * ahead, s.y_m + uy * ahead);
    let mid = |r: Option<[f32; 2]>| r.map(|[a, b]| 0.5 * (a + b));
    let mut depth_m = match (mid(here), mid(there)) {
        (Some(a), Some(b)) => a.min(b),
        (Some(a), None) | (None, Some(a)) => a,
        (None, None) => s.depth_m,
    };
    if let Some([amin, amax]) = area_depths_m
        && let Some([blo, bhi]) = env.band_depth_range_m(target[0], target[1])
    {
        let (lo, hi) = (amin.max(blo), amax.min(bhi));
        if lo <= hi && !(lo..=hi).contains(&depth_m) {
            // The band where the vehicle is and ahead stays the hard limit.
            let (mut clo, mut chi) = (lo, hi);
            for [a, b] in [here, there].into_iter().flatten() {
                clo = clo.max(a);
                chi = chi.min(b);
            }
            let aim = 0.5 * (lo + hi);
            depth_m = if clo <= chi {
                // Off the band's edge by a tracking margin, where the band is wide
                // enough: a vehicle that follows the plan within a few decimetres must
                // not leave the band where the plan runs along its edge.
                let m = BAND_EDGE_MARGIN_M.min(0.25 * (chi - clo));
                aim.max(clo + m).min(chi - m)
            } else {
                // Not yet reachable here: as close to it as the band here allows.
                here.map_or(depth_m, |[a, b]| aim.clamp(a, b))
            };
        }
    }
    Helm {
        heading_rad: wrap_2pi(heading_rad),
        speed_mps,
        depth_m,
    }
}

/// Heading into [0, 2 pi).
pub fn wrap_2pi(a: f32) -> f32 {
    let tau = core::f32::consts::TAU;
    let r = a - tau * crate::math::floorf(a / tau);
    if r >= tau || !r.is_finite() { 0.0 } else { r }
}

#[cfg(test)]
mod tests {
    extern crate std;

    use super::*;
    use crate::decomposition::Decomposition;
    use crate::dfa::Dfa;
    use crate::dfa::Label;
    use crate::planner::abstraction::tests::coverage2;
    use crate::planner::tests::{TestEnv, grid_decomposition, owned};
    use crate::planner::{Planner, PlannerSettings, PlannerStatus, verify};
    use std::vec::Vec;

    /// The test world with area a (x, y in [20, 40] x [60, 80]) only at depths
    /// [42, 45]: the deepest 3 m of the band [30, 45] (seafloor 50 m, altitude 5-20 m).
    struct DeepArea(TestEnv);

    const A_DEPTHS: [f32; 2] = [42.0, 45.0];

    fn in_a_footprint(x: f32, y: f32) -> bool {
        (20.0..=40.0).contains(&x) && (60.0..=80.0).contains(&y)
    }

    impl Env for DeepArea {
        fn current_mps(&self, x: f32, y: f32, d: f32, t: f32) -> [f32; 2] {
            self.0.current_mps(x, y, d, t)
        }
        fn max_current_mps(&self) -> f32 {
            self.0.max_current_mps()
        }
        fn label(&self, x: f32, y: f32, d: f32) -> Label {
            let l = self.0.label(x, y, d);
            if (A_DEPTHS[0]..=A_DEPTHS[1]).contains(&d) {
                l
            } else {
                l & !1
            }
        }
        fn band_depth_range_m(&self, x: f32, y: f32) -> Option<[f32; 2]> {
            self.0.band_depth_range_m(x, y)
        }
        fn area_depth_range_m(&self, x: f32, y: f32, exclude: Label) -> Option<[f32; 2]> {
            (exclude & 1 == 0 && in_a_footprint(x, y)).then_some(A_DEPTHS)
        }
        fn in_band(&self, s: &VehicleState) -> bool {
            self.0.in_band(s)
        }
        fn valid(&self, s: &VehicleState, band: bool) -> bool {
            self.0.valid(s, band)
        }
        fn segment_valid(&self, a: &VehicleState, b: &VehicleState, band: bool) -> bool {
            self.0.segment_valid(a, b, band)
        }
        fn propagate(&self, s: &VehicleState, h: &Helm) -> VehicleState {
            self.0.propagate(s, h)
        }
    }

    fn env() -> DeepArea {
        DeepArea(TestEnv::with_current([0.0, 0.0]))
    }

    #[test]
    fn depth_aims_into_an_area_whose_range_misses_mid_band() {
        let e = env();
        let s = VehicleState {
            x_m: 10.0,
            y_m: 70.0,
            depth_m: 37.5,
            ..Default::default()
        };
        // Toward a: into its depths. Elsewhere, or already inside a: mid-band.
        let at = |t: [f32; 2], label| {
            let a = e.area_depth_range_m(t[0], t[1], label);
            steer(
                &e,
                &s,
                t,
                1.5,
                10.0,
                a,
                e.current_mps(s.x_m, s.y_m, s.depth_m, s.t_s),
            )
            .depth_m
        };
        let d = at([30.0, 70.0], 0);
        assert!((A_DEPTHS[0]..=A_DEPTHS[1]).contains(&d), "{d}");
        assert_eq!(at([10.0, 20.0], 0), 37.5);
        assert_eq!(at([30.0, 70.0], 1), 37.5);
    }

    #[test]
    fn an_area_in_the_deepest_3_m_of_the_band_is_visited() {
        let e = env();
        // Regions take the footprint labels: the band meets a's depths there.
        let db = grid_decomposition(&e.0, 10.0);
        let dec = Decomposition::decode(&db).unwrap();
        let mut fb = [0u8; 256];
        let m = coverage2(&mut fb);
        let dfa = Dfa::decode(&fb[..m]).unwrap();
        let settings = PlannerSettings {
            max_iterations: 20_000,
            ..Default::default()
        };
        let mut st = owned(4096, 20_000, 4000, 4000, 1000);
        let mut p = Planner::new(&e, &dfa, &dec, &e.0.p, &settings, st.storage()).unwrap();
        assert_eq!(p.run(), PlannerStatus::Solved, "{:?}", p.stats());
        let steps: Vec<_> = p.plan().unwrap().steps.to_vec();
        let in_a: Vec<_> = steps.iter().filter(|s| s.label & 1 != 0).collect();
        assert!(!in_a.is_empty());
        assert!(in_a.iter().all(|s| s.state.depth_m >= A_DEPTHS[0]));
        verify(&e, &dfa, &e.0.p, &e.0.p.start, &steps, 3.0).unwrap();
    }
}
