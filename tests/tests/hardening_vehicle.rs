//! The vehicle model never panics, whatever parameters a caller hands it.
//!
//! `VehicleParams` has public fields: the planner, the firmware and the simulator can
//! build one without `decode`/`validate`. `propagate_with` must then still return
//! (any state), never panic: a panic on the vehicle is a lost vehicle.

use std::panic::{AssertUnwindSafe, catch_unwind};

use auvplan_core::vehicle::{Fix, Helm, Surfacing, VehicleParams, VehicleState, propagate_with};

fn valid() -> VehicleParams {
    VehicleParams {
        max_speed_mps: 2.5,
        cruise_speed_mps: 1.5,
        max_accel_mps2: 0.2,
        max_decel_mps2: 0.5,
        max_turn_rate_rad_s: 0.2,
        max_depth_rate_mps: 1.0,
        dt_s: 1.0,
        altitude_min_m: 5.0,
        altitude_max_m: 30.0,
        clearance_m: 5.0,
        nav_uncertainty_m: 0.0,
        visit_areas: 0,
        avoid_areas: 0,
        endurance_s: None,
        recovery_m: None,
        recovery_by_s: None,
        start: VehicleState {
            x_m: 10.0,
            y_m: 10.0,
            depth_m: 5.0,
            heading_rad: 0.5,
            speed_mps: 1.0,
            t_s: 0.0,
        },
        min_control_speed_mps: 0.5,
        buoyancy_rate_mps: 0.1,
        nav_gap_s: 5.0,
        energy_wh: None,
        reserve: 0.2,
        hotel_w: 30.0,
        propulsion_w_at_cruise: 15.0,
        surfacing: Surfacing::OFF,
        start_fix: Fix::FRESH,
        start_task: auvplan_core::world::Task::OUTSIDE,
    }
}

fn step(p: &VehicleParams, helm: &Helm) -> std::thread::Result<VehicleState> {
    catch_unwind(AssertUnwindSafe(|| {
        let mut out = VehicleState::default();
        propagate_with(p, |_, _, _, _| [0.1, 0.0], &p.start, helm, &mut out);
        out
    }))
}

#[test]
fn propagate_never_panics_on_unvalidated_params() {
    let helm = Helm {
        heading_rad: 2.0,
        speed_mps: 1.5,
        depth_m: 40.0,
    };
    type Edit = fn(&mut VehicleParams);
    let edits: &[(&str, Edit)] = &[
        ("max_speed_mps = NaN", |p| p.max_speed_mps = f32::NAN),
        ("max_speed_mps = -1", |p| p.max_speed_mps = -1.0),
        ("max_turn_rate_rad_s = NaN", |p| {
            p.max_turn_rate_rad_s = f32::NAN
        }),
        ("max_turn_rate_rad_s = -0.2", |p| {
            p.max_turn_rate_rad_s = -0.2
        }),
        ("max_depth_rate_mps = NaN", |p| {
            p.max_depth_rate_mps = f32::NAN
        }),
        ("max_depth_rate_mps = -1", |p| p.max_depth_rate_mps = -1.0),
        ("dt_s = -1", |p| p.dt_s = -1.0),
        ("dt_s = NaN", |p| p.dt_s = f32::NAN),
        ("cruise_speed_mps = NaN", |p| p.cruise_speed_mps = f32::NAN),
    ];
    let mut panicked = Vec::new();
    for (what, edit) in edits {
        let mut p = valid();
        edit(&mut p);
        assert!(p.validate().is_err(), "{what} passes validation");
        if step(&p, &helm).is_err() {
            panicked.push(*what);
        }
    }
    assert!(
        panicked.is_empty(),
        "propagate_with panicked with: {panicked:?} \
         (f32::clamp asserts min <= max; core/src/vehicle.rs:212,218,228,238)"
    );
}

#[test]
fn propagate_is_total_on_any_helm_and_state() {
    let p = valid();
    let specials = [
        0.0,
        -0.0,
        1.0,
        -1.0,
        f32::NAN,
        f32::INFINITY,
        f32::NEG_INFINITY,
        f32::MAX,
        f32::MIN,
        f32::MIN_POSITIVE,
    ];
    for &a in &specials {
        for &b in &specials {
            let helm = Helm {
                heading_rad: a,
                speed_mps: b,
                depth_m: a,
            };
            let mut q = p;
            q.start.heading_rad = b;
            q.start.speed_mps = a;
            let out = step(&q, &helm).expect("propagate panicked");
            // Speed and heading stay within their limits whatever came in.
            assert!((0.0..=p.max_speed_mps).contains(&out.speed_mps), "{out:?}");
            assert!(
                (0.0..std::f32::consts::TAU).contains(&out.heading_rad),
                "{out:?}"
            );
        }
    }
}
