//! GPS fixes and dead-reckoning drift: how long the vehicle has been under water since
//! its last complete surface fix, the quantity periodic surfacing bounds and the
//! navigation margin grows with.
//!
//! A fix is a stay of at least `surfacing.for_s` at `surfacing.depth_m` or shallower. A
//! shorter stay is no fix: it neither resets nor adds to the time under water, so a
//! plan cannot pass off a brush with the surface as a fix. The accounting is a pure
//! function of the states a path visits, so the planner, the verifier and the vehicle
//! computer all count the same way.

use serde::{Deserialize, Serialize};

use super::{VehicleParams, VehicleState};

/// Periodic surfacing and dead-reckoning drift: the `[vehicle]` keys `surface_every`,
/// `surface_for`, `surface_depth` and `nav_drift`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Surfacing {
    /// Longest time under water between complete fixes, s; `None` for no limit.
    pub every_s: Option<f32>,
    /// Time at the surface a fix takes, s.
    pub for_s: f32,
    /// At or shallower than this the vehicle is at the surface, m.
    pub depth_m: f32,
    /// Dead-reckoning error growth under water, m per s: the navigation margin is
    /// `nav_uncertainty_m + nav_drift_mps * underwater_s`.
    pub nav_drift_mps: f32,
}

/// `[vehicle] surface_for` when a mission does not set it, s.
pub const DEFAULT_SURFACE_FOR_S: f32 = 30.0;
/// `[vehicle] surface_depth` when a mission does not set it, m.
pub const DEFAULT_SURFACE_DEPTH_M: f32 = 0.5;

impl Surfacing {
    /// No periodic surfacing and no drift: missions that use neither.
    pub const OFF: Surfacing = Surfacing {
        every_s: None,
        for_s: DEFAULT_SURFACE_FOR_S,
        depth_m: DEFAULT_SURFACE_DEPTH_M,
        nav_drift_mps: 0.0,
    };

    /// Whether the fix accounting changes anything a plan may do.
    #[inline]
    pub fn active(&self) -> bool {
        self.every_s.is_some() || self.nav_drift_mps > 0.0
    }
}

/// The fix accounting along a path.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Fix {
    /// Time spent deeper than `surface_depth_m` since the last complete fix, s.
    pub underwater_s: f32,
    /// Length of the current stay at the surface so far (0 under water), s.
    pub surface_s: f32,
}

impl Fix {
    /// Just after a complete fix (a launch from the surface).
    pub const FRESH: Fix = Fix {
        underwater_s: 0.0,
        surface_s: 0.0,
    };

    /// The accounting after one `dt_s` step that ends at `next`.
    #[inline]
    pub fn after(self, p: &VehicleParams, next: &VehicleState) -> Fix {
        self.after_dt(p, next, p.dt_s)
    }

    /// The accounting after `dt_s` s that end at `next` (navigation's own interval on
    /// the vehicle; half a planning step of slack, as stays are counted in steps).
    #[inline]
    pub fn after_dt(self, p: &VehicleParams, next: &VehicleState, dt_s: f32) -> Fix {
        let dt_s = dt_s.max(0.0);
        if next.depth_m <= p.surfacing.depth_m {
            let surface_s = self.surface_s + dt_s;
            let underwater_s = if surface_s + 0.5 * p.dt_s >= p.surfacing.for_s {
                0.0
            } else {
                self.underwater_s
            };
            Fix {
                underwater_s,
                surface_s,
            }
        } else {
            Fix {
                underwater_s: self.underwater_s + dt_s,
                surface_s: 0.0,
            }
        }
    }

    /// Whether the current surface stay is a complete fix.
    #[inline]
    pub fn complete(&self, p: &VehicleParams) -> bool {
        self.surface_s > 0.0 && self.surface_s + 0.5 * p.dt_s >= p.surfacing.for_s
    }

    /// The navigation margin's growth on top of `nav_uncertainty_m`, m:
    /// `nav_drift_mps` times the time under water.
    #[inline]
    pub fn drift_m(&self, p: &VehicleParams) -> f32 {
        p.surfacing.nav_drift_mps * self.underwater_s
    }

    /// Whether the vehicle, at `depth_m` with this accounting, can still reach the
    /// surface within `surface_every_s`: an ascent at the vehicle's depth rate, with a
    /// quarter of slack for the turns and the speed-up an ascent may need.
    #[inline]
    pub fn can_surface_in_time(&self, p: &VehicleParams, depth_m: f32) -> bool {
        match p.surfacing.every_s {
            None => true,
            Some(every) => self.underwater_s + ascent_time_s(p, depth_m) <= every,
        }
    }
}

/// A bound on the time an ascent from `depth_m` takes: the depth at the vehicle's
/// depth rate, a quarter more, and two steps.
#[inline]
pub fn ascent_time_s(p: &VehicleParams, depth_m: f32) -> f32 {
    let rate = p.max_depth_rate_mps.max(1.0e-3);
    1.25 * (depth_m - p.surfacing.depth_m).max(0.0) / rate + 2.0 * p.dt_s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::vehicle::tests::params;

    fn at(depth_m: f32) -> VehicleState {
        VehicleState {
            depth_m,
            ..VehicleState::ZERO
        }
    }

    #[test]
    fn a_stay_counts_as_a_fix_only_once_it_lasts_surface_for() {
        let mut p = params();
        p.dt_s = 1.0;
        p.surfacing.for_s = 3.0;
        p.surfacing.depth_m = 0.5;
        let mut f = Fix::FRESH;
        for _ in 0..10 {
            f = f.after(&p, &at(20.0));
        }
        assert_eq!(f.underwater_s, 10.0);
        // Two steps at the surface: not yet a fix, and the time under water stands.
        f = f.after(&p, &at(0.2)).after(&p, &at(0.4));
        assert!(!f.complete(&p));
        assert_eq!(f.underwater_s, 10.0);
        // Back down without a fix: the stretch goes on.
        f = f.after(&p, &at(5.0));
        assert_eq!((f.underwater_s, f.surface_s), (11.0, 0.0));
        // Three steps at the surface: a fix.
        for _ in 0..3 {
            f = f.after(&p, &at(0.0));
        }
        assert!(f.complete(&p));
        assert_eq!(f.underwater_s, 0.0);
        f = f.after(&p, &at(3.0));
        assert_eq!(f.underwater_s, 1.0);
    }

    #[test]
    fn drift_grows_with_the_time_under_water_only() {
        let mut p = params();
        p.surfacing.nav_drift_mps = 0.1;
        let f = Fix {
            underwater_s: 50.0,
            surface_s: 0.0,
        };
        assert!((f.drift_m(&p) - 5.0).abs() < 1e-6);
        assert_eq!(Fix::FRESH.drift_m(&p), 0.0);
    }

    #[test]
    fn an_ascent_that_cannot_finish_in_time_is_seen() {
        let mut p = params();
        p.surfacing.every_s = Some(100.0);
        p.max_depth_rate_mps = 1.0;
        let f = Fix {
            underwater_s: 60.0,
            surface_s: 0.0,
        };
        assert!(f.can_surface_in_time(&p, 20.0));
        assert!(!f.can_surface_in_time(&p, 40.0));
        p.surfacing.every_s = None;
        assert!(f.can_surface_in_time(&p, 4000.0));
    }
}
