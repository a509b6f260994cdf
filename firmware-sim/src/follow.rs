//! Following a plan: helm set-points from the planned trajectory and the navigation.
//!
//! The plan's helm schedule already steers against the forecast current; what the
//! vehicle meets differs. So the follower replays the scheduled heading and corrects it
//! by how far the course to a look-ahead point on the planned track differs from the
//! planned course there (pure pursuit on top of the schedule). Progress along the plan
//! only moves forward, searched in a window around the last index, so a track that
//! crosses itself is never mistaken for a later part.

use auvplan_core::vehicle::{Helm, VehicleState};

/// One propagation step of a plan: the state reached, the set-point that led there,
/// its label, DFA state and band flag. It is the core planner's own step type, so the
/// firmware can hand the plan it follows to the core verifier unchanged.
pub type PlanPoint = auvplan_core::planner::PlanStep;

/// Follower settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FollowSettings {
    /// How far ahead on the plan to aim, in plan steps.
    pub lookahead_steps: usize,
    /// How many steps past the last progress point to search for the nearest one.
    pub search_steps: usize,
    /// Largest heading correction applied to the schedule, rad.
    pub max_correction_rad: f32,
}

impl Default for FollowSettings {
    fn default() -> Self {
        FollowSettings {
            lookahead_steps: 8,
            search_steps: 60,
            max_correction_rad: 1.2,
        }
    }
}

/// One follower decision.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Follow {
    pub helm: Helm,
    /// Index of the plan step nearest the vehicle.
    pub index: usize,
    /// Horizontal distance from the vehicle to that step, m.
    pub cross_track_m: f32,
    /// The nearest step is the plan's last.
    pub at_end: bool,
}

/// Compass bearing from `a` to `b` (0 north, clockwise), rad in [0, 2pi).
pub fn bearing_rad(ax: f32, ay: f32, bx: f32, by: f32) -> f32 {
    wrap_2pi(libm::atan2f(bx - ax, by - ay))
}

pub fn wrap_2pi(a: f32) -> f32 {
    let tau = core::f32::consts::TAU;
    let r = a.rem_euclid(tau);
    if r >= tau { 0.0 } else { r }
}

/// Signed smallest angle from `from` to `to`, in (-pi, pi].
pub fn angle_diff(to: f32, from: f32) -> f32 {
    let pi = core::f32::consts::PI;
    let d = wrap_2pi(to - from);
    if d > pi { d - 2.0 * pi } else { d }
}

fn dist2(a: &VehicleState, x: f32, y: f32) -> f32 {
    let (dx, dy) = (a.x_m - x, a.y_m - y);
    dx * dx + dy * dy
}

/// The set-point for `nav` on `plan`, searching for progress from `from_index`.
pub fn follow(
    plan: &[PlanPoint],
    from_index: usize,
    nav: &VehicleState,
    s: &FollowSettings,
) -> Option<Follow> {
    let n = plan.len();
    if n == 0 {
        return None;
    }
    let start = from_index.min(n - 1);
    let end = start.saturating_add(s.search_steps).min(n - 1);
    let mut best = (start, f32::INFINITY);
    for i in start..=end {
        let p = plan.get(i).copied()?;
        let d = dist2(&p.state, nav.x_m, nav.y_m);
        if d < best.1 {
            best = (i, d);
        }
    }
    let (index, d2) = best;
    let here = plan.get(index).copied()?;
    // The step's set-point is the one that leads to the next state.
    let sched = plan.get((index + 1).min(n - 1)).copied()?;
    let ahead_i = (index + s.lookahead_steps).min(n - 1);
    let ahead = plan.get(ahead_i).copied()?;
    let mut heading = sched.helm.heading_rad;
    if ahead_i > index {
        let planned = bearing_rad(
            here.state.x_m,
            here.state.y_m,
            ahead.state.x_m,
            ahead.state.y_m,
        );
        let wanted = bearing_rad(nav.x_m, nav.y_m, ahead.state.x_m, ahead.state.y_m);
        let corr = angle_diff(wanted, planned).clamp(-s.max_correction_rad, s.max_correction_rad);
        heading = wrap_2pi(heading + corr);
    } else {
        // At the end: head for the final point.
        let d = libm::sqrtf(d2);
        if d > 1.0 {
            heading = bearing_rad(nav.x_m, nav.y_m, ahead.state.x_m, ahead.state.y_m);
        }
    }
    Some(Follow {
        helm: Helm {
            heading_rad: heading,
            speed_mps: sched.helm.speed_mps,
            // The shallower of the set-point now and the one ahead: a rising seafloor is
            // met early, a falling one is not dived for before the plan dives (a dive
            // ahead of the plan's own lands below the band where the floor is still
            // shallow).
            depth_m: sched.helm.depth_m.min(ahead.helm.depth_m),
        },
        index,
        cross_track_m: libm::sqrtf(d2),
        at_end: index == n - 1,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A hand-made plan: due east at 1.5 m/s, 1 s steps, at 20 m depth.
    pub(crate) fn straight_east(n: usize) -> Vec<PlanPoint> {
        let east = core::f32::consts::FRAC_PI_2;
        (0..n)
            .map(|i| PlanPoint {
                state: VehicleState {
                    x_m: 1.5 * i as f32,
                    y_m: 0.0,
                    depth_m: 20.0,
                    heading_rad: east,
                    speed_mps: 1.5,
                    t_s: i as f32,
                },
                helm: Helm {
                    heading_rad: east,
                    speed_mps: 1.5,
                    depth_m: 20.0,
                },
                ..PlanPoint::default()
            })
            .collect()
    }

    #[test]
    fn on_track_replays_the_schedule() {
        let plan = straight_east(100);
        let nav = plan[10].state;
        let f = follow(&plan[..], 5, &nav, &FollowSettings::default()).unwrap();
        assert_eq!(f.index, 10);
        assert!(f.cross_track_m < 1e-3);
        assert!(angle_diff(f.helm.heading_rad, core::f32::consts::FRAC_PI_2).abs() < 1e-4);
        assert_eq!(f.helm.speed_mps, 1.5);
    }

    #[test]
    fn north_of_track_steers_south_of_east() {
        let plan = straight_east(100);
        let mut nav = plan[10].state;
        nav.y_m = 8.0;
        let f = follow(&plan[..], 0, &nav, &FollowSettings::default()).unwrap();
        assert!((f.cross_track_m - 8.0).abs() < 1e-3);
        let d = angle_diff(f.helm.heading_rad, core::f32::consts::FRAC_PI_2);
        assert!(d > 0.1, "expected a turn to starboard (south), got {d}");
    }

    #[test]
    fn progress_never_goes_back() {
        let plan = straight_east(100);
        let nav = plan[3].state;
        let f = follow(&plan[..], 20, &nav, &FollowSettings::default()).unwrap();
        assert_eq!(f.index, 20);
        assert!(f.cross_track_m > 20.0);
    }

    #[test]
    fn empty_plan_gives_nothing_and_the_end_is_reported() {
        let empty: Vec<PlanPoint> = Vec::new();
        assert!(
            follow(
                &empty[..],
                0,
                &VehicleState::default(),
                &FollowSettings::default()
            )
            .is_none()
        );
        let plan = straight_east(5);
        let f = follow(&plan[..], 4, &plan[4].state, &FollowSettings::default()).unwrap();
        assert!(f.at_end);
    }

    /// Closed loop on the straight plan: a simple kinematic vehicle in a cross current
    /// of 0.3 m/s from the south follows the plan within a few metres.
    #[test]
    fn closed_loop_tracks_the_plan_in_a_cross_current() {
        let plan = straight_east(200);
        let mut s = plan[0].state;
        let mut idx = 0;
        let mut worst: f32 = 0.0;
        for _ in 0..190 {
            let f = follow(&plan[..], idx, &s, &FollowSettings::default()).unwrap();
            idx = f.index;
            if s.t_s > 20.0 {
                worst = worst.max(f.cross_track_m);
            }
            // First-order heading response, 1 s step.
            s.heading_rad =
                wrap_2pi(s.heading_rad + 0.5 * angle_diff(f.helm.heading_rad, s.heading_rad));
            s.x_m += f.helm.speed_mps * libm::sinf(s.heading_rad);
            s.y_m += f.helm.speed_mps * libm::cosf(s.heading_rad) + 0.3;
            s.t_s += 1.0;
        }
        assert!(idx > 150, "made progress to {idx}");
        assert!(worst < 15.0, "worst cross-track {worst}");
    }
}
