//! Periodic surfacing on the vehicle: the vehicle's own GPS-fix count ([`Fix`], from
//! navigation) weighed against the plan's, which each plan step carries.

use auvplan_core::vehicle::{Fix, VehicleParams, VehicleState};

use crate::follow::PlanPoint;

/// Whether the vehicle, at plan step `index` with its own count `vehicle`, is so far
/// behind the plan's time under water that the plan's longest stretch ahead (up to its
/// next fix) would pass `surface_every`: a current held it back, a surfacing took
/// longer. Counts are compared under water only (at the surface they differ by the lag
/// of the stay itself). The scan ahead is bounded by the stretch's length in steps, so
/// it fits in the loop's deadline.
pub(crate) fn late_past_limit(
    p: &VehicleParams,
    plan: &[PlanPoint],
    index: usize,
    vehicle: &Fix,
) -> bool {
    let Some(every) = p.surfacing.every_s else {
        return false;
    };
    let Some(here) = plan.get(index) else {
        return false;
    };
    if here.fix.surface_s > 0.0 || vehicle.surface_s > 0.0 {
        return false;
    }
    let late_s = vehicle.underwater_s - here.fix.underwater_s;
    if late_s <= 0.0 {
        return false;
    }
    let max_steps = (every / p.dt_s.max(1.0e-3)) as usize + 2;
    let peak_s = plan
        .iter()
        .skip(index)
        .take(max_steps)
        .map(|q| q.fix)
        .take_while(|f| !f.complete(p))
        .map(|f| f.underwater_s)
        .fold(here.fix.underwater_s, f32::max);
    peak_s + late_s > every
}

/// Whether to hold the depth set-point at the surface: the vehicle is in a stay whose
/// fix is not complete yet, and the plan around `index` is in a surfacing (a step
/// commanded to the surface within a stay's length back). The follower tracks the plan
/// by position, and at the surface the vehicle may run ahead of the plan's clock: this
/// keeps a fix from being cut short.
pub(crate) fn holds_stay(
    p: &VehicleParams,
    plan: &[PlanPoint],
    index: usize,
    vehicle: &Fix,
) -> bool {
    if p.surfacing.every_s.is_none() || vehicle.surface_s <= 0.0 || vehicle.complete(p) {
        return false;
    }
    let back = (p.surfacing.for_s / p.dt_s.max(1.0e-3)) as usize + 2;
    plan.iter()
        .skip(index.saturating_sub(back))
        .take(back + 1)
        .any(|q| q.helm.depth_m <= 0.0)
}

/// The fix accounting and the energy used (J) after the vehicle was off from the
/// checkpoint's navigation time `from_t_s` to `now`: the gap is counted as under
/// water, at `now`'s power. Nobody saw the vehicle surface meanwhile, so its own count
/// may run late, never early (a restart costs a fix, never hides a missed one). A time
/// going back (a restarted simulator) counts nothing.
pub(crate) fn after_restart(
    p: &VehicleParams,
    fix: Fix,
    energy_used_j: f32,
    from_t_s: f32,
    now: &VehicleState,
) -> (Fix, f32) {
    let g = now.t_s - from_t_s;
    if !(g > 0.0 && g.is_finite()) {
        return (fix, energy_used_j);
    }
    (
        Fix {
            underwater_s: fix.underwater_s + g,
            surface_s: 0.0,
        },
        energy_used_j + p.power_w(now.speed_mps) * g,
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use auvplan_core::vehicle::{Helm, Surfacing};

    fn params() -> VehicleParams {
        VehicleParams {
            max_speed_mps: 2.0,
            cruise_speed_mps: 1.5,
            max_accel_mps2: 0.5,
            max_decel_mps2: 0.5,
            max_turn_rate_rad_s: 0.3,
            max_depth_rate_mps: 1.0,
            dt_s: 1.0,
            altitude_min_m: 5.0,
            altitude_max_m: 20.0,
            clearance_m: 2.0,
            nav_uncertainty_m: 0.0,
            visit_areas: 0,
            avoid_areas: 0,
            endurance_s: None,
            recovery_m: None,
            recovery_by_s: None,
            start: VehicleState::ZERO,
            min_control_speed_mps: 0.5,
            buoyancy_rate_mps: 0.1,
            nav_gap_s: 5.0,
            energy_wh: None,
            reserve: 0.2,
            hotel_w: 30.0,
            propulsion_w_at_cruise: 15.0,
            surfacing: Surfacing {
                every_s: Some(100.0),
                for_s: 10.0,
                depth_m: 0.5,
                nav_drift_mps: 0.0,
            },
            start_fix: Fix::FRESH,
            start_task: auvplan_core::world::Task::OUTSIDE,
        }
    }

    /// A plan under water for 80 steps, then a surfacing with a 10 s stay.
    fn plan(p: &VehicleParams) -> Vec<PlanPoint> {
        let mut fix = Fix::FRESH;
        (0..100)
            .map(|k| {
                let surfacing = k >= 80;
                let depth_m = if surfacing { 0.0 } else { 20.0 };
                let state = VehicleState {
                    depth_m,
                    t_s: k as f32,
                    ..Default::default()
                };
                fix = fix.after(p, &state);
                PlanPoint {
                    state,
                    helm: Helm {
                        depth_m: if surfacing { 0.0 } else { 20.0 },
                        ..Default::default()
                    },
                    fix,
                    ..PlanPoint::default()
                }
            })
            .collect()
    }

    fn under(s: f32) -> Fix {
        Fix {
            underwater_s: s,
            surface_s: 0.0,
        }
    }

    #[test]
    fn a_vehicle_late_by_more_than_the_plans_slack_re_plans() {
        let p = params();
        let plan = plan(&p);
        // At step 30 the plan counts 31 s; its stretch peaks at 80 s: 20 s of slack.
        assert_eq!(plan[30].fix.underwater_s, 31.0);
        assert!(!late_past_limit(&p, &plan, 30, &under(31.0)));
        assert!(!late_past_limit(&p, &plan, 30, &under(50.0)));
        assert!(late_past_limit(&p, &plan, 30, &under(52.0)));
        // Not compared at the surface, nor without periodic surfacing.
        let stay = Fix {
            underwater_s: 90.0,
            surface_s: 3.0,
        };
        assert!(!late_past_limit(&p, &plan, 30, &stay));
        let mut off = p;
        off.surfacing.every_s = None;
        assert!(!late_past_limit(&off, &plan, 30, &under(99.0)));
    }

    #[test]
    fn a_stay_is_held_until_the_vehicles_own_fix_is_complete() {
        let p = params();
        let plan = plan(&p);
        let mid = Fix {
            underwater_s: 80.0,
            surface_s: 4.0,
        };
        // The follower has run ahead to the stay's end: still held.
        assert!(holds_stay(&p, &plan, 95, &mid));
        // The fix is complete: the plan's dive is followed.
        let done = Fix {
            underwater_s: 0.0,
            surface_s: 10.0,
        };
        assert!(!holds_stay(&p, &plan, 95, &done));
        // Under water, or far from any surfacing: never held.
        assert!(!holds_stay(&p, &plan, 95, &under(80.0)));
        assert!(!holds_stay(&p, &plan, 40, &mid));
    }

    #[test]
    fn a_restart_counts_the_time_off_as_under_water() {
        let p = params();
        let at = |t_s: f32, depth_m: f32| VehicleState {
            t_s,
            depth_m,
            speed_mps: 1.5,
            ..Default::default()
        };
        // 40 s under water at the checkpoint, 25 s off: 65 s, even when the vehicle is
        // found at the surface (a stay seen only from now on).
        let (f, e) = after_restart(&p, under(40.0), 1000.0, 100.0, &at(125.0, 0.0));
        assert_eq!(f, under(65.0));
        assert!((e - (1000.0 + p.power_w(1.5) * 25.0)).abs() < 1e-3, "{e}");
        // A stay in progress at the checkpoint is lost: the stay starts again.
        let stay = Fix {
            underwater_s: 70.0,
            surface_s: 8.0,
        };
        assert_eq!(
            after_restart(&p, stay, 0.0, 10.0, &at(11.0, 0.0)).0,
            under(71.0)
        );
        // A clock that went back counts nothing.
        assert_eq!(
            after_restart(&p, under(40.0), 5.0, 100.0, &at(90.0, 20.0)),
            (under(40.0), 5.0)
        );
    }
}
