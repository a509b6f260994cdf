use super::*;
use crate::le::SliceSink;
use crate::world::{Bounds, CurrentParts, GridParts, WorldParts};
use proptest::prelude::*;

pub(crate) fn params() -> VehicleParams {
    VehicleParams {
        max_speed_mps: 2.5,
        cruise_speed_mps: 1.5,
        max_accel_mps2: 0.2,
        max_decel_mps2: 0.5,
        max_turn_rate_rad_s: 12f32.to_radians(),
        max_depth_rate_mps: 1.0,
        dt_s: 1.0,
        altitude_min_m: 5.0,
        altitude_max_m: 30.0,
        clearance_m: 5.0,
        nav_uncertainty_m: 0.0,
        visit_areas: 0,
        avoid_areas: 0,
        endurance_s: Some(14400.0),
        recovery_m: Some([60.0, 60.0]),
        recovery_by_s: None,
        start: VehicleState {
            x_m: 50.0,
            y_m: 50.0,
            depth_m: 5.0,
            heading_rad: 45f32.to_radians(),
            speed_mps: 0.0,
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
        start_task: crate::world::Task::OUTSIDE,
    }
}

fn no_current(_: f32, _: f32, _: f32, _: f32) -> [f32; 2] {
    [0.0, 0.0]
}

fn step(p: &VehicleParams, s: &VehicleState, h: &Helm) -> VehicleState {
    let mut out = VehicleState::default();
    propagate_with(p, no_current, s, h, &mut out);
    out
}

proptest! {
    #[test]
    fn limits_are_never_exceeded(
        x in -1e4f32..1e4, y in -1e4f32..1e4, depth in 0f32..300.0,
        heading in -10f32..10.0, speed in 0f32..2.5,
        want_h in -20f32..20.0, want_s in -5f32..10.0, want_d in -50f32..400.0,
        dt in 0.05f32..10.0,
    ) {
        let mut p = params();
        p.dt_s = dt;
        let s = VehicleState { x_m: x, y_m: y, depth_m: depth, heading_rad: heading, speed_mps: speed, t_s: 0.0 };
        let h = Helm { heading_rad: want_h, speed_mps: want_s, depth_m: want_d };
        let o = step(&p, &s, &h);
        let eps = 1e-4;
        let turn = heading_diff_rad(o.heading_rad, s.heading_rad).abs();
        prop_assert!(turn <= p.turn_rate_limit_rad_s(speed) * dt + eps, "turn {turn}");
        prop_assert!(p.turn_rate_limit_rad_s(speed) <= p.max_turn_rate_rad_s);
        let dv = o.speed_mps - s.speed_mps;
        prop_assert!(dv <= p.max_accel_mps2 * dt + eps && -dv <= p.max_decel_mps2 * dt + eps);
        prop_assert!((0.0..=p.max_speed_mps).contains(&o.speed_mps));
        prop_assert!((o.depth_m - s.depth_m).abs() <= p.max_depth_rate_mps * dt + eps);
        prop_assert!(o.depth_m >= 0.0);
        prop_assert!((0.0..TAU).contains(&o.heading_rad));
        prop_assert!((o.t_s - dt).abs() < 1e-6);
        // Without current, the step is at most the faster speed times dt.
        let moved = libm::hypotf(o.x_m - x, o.y_m - y);
        prop_assert!(moved <= o.speed_mps.max(speed) * dt * 1.001 + 1e-2);
    }

    #[test]
    fn steady_set_point_converges(
        heading in 0f32..TAU, speed in 0f32..2.5, depth in 0f32..200.0,
        want_h in 0f32..TAU, want_s in 0.5f32..2.5, want_d in 0f32..200.0,
    ) {
        let p = params();
        let mut s = VehicleState { heading_rad: heading, speed_mps: speed, depth_m: depth, ..VehicleState::default() };
        let h = Helm { heading_rad: want_h, speed_mps: want_s, depth_m: want_d };
        // At control speed or above (below it depth is not held). Slowest: 200 m of depth
        // at 1 m/s; a half turn needs a few tens of seconds.
        for _ in 0..400 {
            s = step(&p, &s, &h);
        }
        prop_assert!(heading_diff_rad(s.heading_rad, want_h).abs() < 1e-3);
        prop_assert!((s.speed_mps - want_s).abs() < 1e-4);
        prop_assert!((s.depth_m - want_d).abs() < 1e-3);
    }
}

#[test]
fn at_rest_the_vehicle_drifts_exactly_with_the_current() {
    let p = params();
    let (u, v) = (0.3f32, -0.2f32);
    // A uniform current through a real world section (mm/s at the default scale).
    let parts = WorldParts {
        bounds: Bounds {
            x_m: [0.0, 100.0],
            y_m: [0.0, 100.0],
            depth_m: [0.0, 100.0],
        },
        seafloor: GridParts {
            nx: 1,
            ny: 1,
            x0_m: 0.0,
            y0_m: 0.0,
            dx_m: 1.0,
            dy_m: 1.0,
            values: &[80.0],
        },
        seafloor_uncertainty_m: 0.0,
        currents: CurrentParts {
            u_raw: &[300],
            v_raw: &[-200],
            ..CurrentParts::NONE
        },
        obstacles: &[],
        areas: &[],
    };
    let mut buf = [0u8; 256];
    let mut sink = SliceSink::new(&mut buf);
    parts.emit(&mut sink).unwrap();
    let n = sink.len;
    let w = World::decode(&buf[..n]).unwrap();
    let s0 = VehicleState {
        x_m: 10.0,
        y_m: 20.0,
        depth_m: 30.0,
        heading_rad: 1.0,
        speed_mps: 0.0,
        t_s: 0.0,
    };
    let h = Helm {
        heading_rad: 3.0,
        speed_mps: 0.0,
        depth_m: 30.0,
    };
    let mut s = s0;
    for k in 1..=50 {
        let mut o = VehicleState::default();
        propagate(&p, &w, &s, &h, &mut o);
        s = o;
        let t = k as f32 * p.dt_s;
        assert!((s.x_m - (s0.x_m + u * t)).abs() < 1e-4, "{k}: {}", s.x_m);
        assert!((s.y_m - (s0.y_m + v * t)).abs() < 1e-4);
        // No speed, so no turning either.
        assert_eq!(s.heading_rad, s0.heading_rad);
    }
}

#[test]
fn heading_turns_the_shortest_way() {
    let p = params();
    let s = VehicleState {
        heading_rad: 350f32.to_radians(),
        speed_mps: 1.5,
        ..VehicleState::default()
    };
    let h = Helm {
        heading_rad: 10f32.to_radians(),
        speed_mps: 1.5,
        depth_m: 0.0,
    };
    let o = step(&p, &s, &h);
    // 12 deg/s at cruise: clockwise through north to 2 deg.
    assert!(
        (o.heading_rad.to_degrees() - 2.0).abs() < 1e-3,
        "{}",
        o.heading_rad.to_degrees()
    );
    // Heading north at 1.5 m/s moves north.
    let s = VehicleState {
        heading_rad: 0.0,
        speed_mps: 1.5,
        ..VehicleState::default()
    };
    let o = step(
        &p,
        &s,
        &Helm {
            heading_rad: 0.0,
            speed_mps: 1.5,
            depth_m: 0.0,
        },
    );
    assert!(o.x_m.abs() < 1e-6 && (o.y_m - 1.5).abs() < 1e-6);
    let o = step(
        &p,
        &VehicleState {
            heading_rad: core::f32::consts::FRAC_PI_2,
            ..s
        },
        &Helm {
            heading_rad: core::f32::consts::FRAC_PI_2,
            speed_mps: 1.5,
            depth_m: 0.0,
        },
    );
    assert!((o.x_m - 1.5).abs() < 1e-6 && o.y_m.abs() < 1e-5);
}

#[test]
fn turn_rate_is_linear_to_cruise_then_capped() {
    let p = params();
    assert_eq!(p.turn_rate_limit_rad_s(0.0), 0.0);
    assert!((p.turn_rate_limit_rad_s(0.75) - 0.5 * p.max_turn_rate_rad_s).abs() < 1e-7);
    assert_eq!(p.turn_rate_limit_rad_s(1.5), p.max_turn_rate_rad_s);
    assert_eq!(p.turn_rate_limit_rad_s(2.5), p.max_turn_rate_rad_s);
}

#[test]
fn non_finite_set_points_do_not_poison_the_state() {
    let p = params();
    let s = p.start;
    let h = Helm {
        heading_rad: f32::NAN,
        speed_mps: f32::NAN,
        depth_m: f32::INFINITY,
    };
    let o = step(&p, &s, &h);
    assert!(o.x_m.is_finite() && o.y_m.is_finite() && o.depth_m.is_finite());
    assert!(o.heading_rad.is_finite() && o.speed_mps.is_finite());
}

fn encode(p: &VehicleParams) -> ([u8; 256], usize) {
    let mut buf = [0u8; 256];
    let mut s = SliceSink::new(&mut buf);
    p.emit(&mut s).unwrap();
    let n = s.len;
    (buf, n)
}

#[test]
fn vehicle_section_round_trips() {
    let p = params();
    let (buf, n) = encode(&p);
    assert_eq!(VehicleParams::decode(&buf[..n]), Ok(p));
    let mut q = p;
    q.endurance_s = None;
    q.recovery_m = None;
    let (buf, n) = encode(&q);
    assert_eq!(VehicleParams::decode(&buf[..n]), Ok(q));
    assert!(VehicleParams::decode(&buf[..n - 1]).is_err());
}

#[test]
fn bad_vehicle_values_are_rejected_by_field() {
    type Case = (&'static str, fn(&mut VehicleParams));
    let cases: [Case; 18] = [
        ("max_speed_mps", |p| p.max_speed_mps = 0.0),
        ("cruise_speed_mps", |p| p.cruise_speed_mps = 3.0),
        ("max_accel_mps2", |p| p.max_accel_mps2 = -1.0),
        ("max_turn_rate_rad_s", |p| p.max_turn_rate_rad_s = f32::NAN),
        ("max_depth_rate_mps", |p| p.max_depth_rate_mps = 0.0),
        ("dt_s", |p| p.dt_s = 0.0),
        ("dt_s", |p| p.dt_s = 11.0),
        ("altitude_max_m", |p| p.altitude_max_m = 5.0),
        ("endurance_s", |p| p.endurance_s = Some(0.0)),
        ("start.x_m", |p| p.start.x_m = f32::INFINITY),
        ("start.speed_mps", |p| p.start.speed_mps = 9.0),
        ("min_control_speed_mps", |p| p.min_control_speed_mps = 1.5),
        ("min_control_speed_mps", |p| p.min_control_speed_mps = -0.1),
        ("buoyancy_rate_mps", |p| p.buoyancy_rate_mps = f32::NAN),
        ("energy_wh", |p| p.energy_wh = Some(0.0)),
        ("reserve", |p| p.reserve = 1.0),
        ("hotel_w", |p| p.hotel_w = -1.0),
        ("propulsion_w_at_cruise", |p| {
            p.propulsion_w_at_cruise = f32::NAN
        }),
    ];
    for (field, corrupt) in cases {
        let mut p = params();
        corrupt(&mut p);
        let (buf, n) = encode(&p);
        let e = VehicleParams::decode(&buf[..n]).unwrap_err();
        assert_eq!(e.section, Section::Vehicle);
        assert_eq!(e.field, field);
    }
}

#[test]
fn arbitrary_vehicle_bytes_never_panic() {
    let (base, n) = encode(&params());
    let mut x: u32 = 77;
    for _ in 0..20000 {
        x ^= x << 13;
        x ^= x >> 17;
        x ^= x << 5;
        let mut b = base;
        b[(x as usize) % n] = (x >> 8) as u8;
        let _ = VehicleParams::decode(&b[..((x >> 16) as usize) % (n + 1)]);
    }
}

#[test]
fn below_control_speed_the_vehicle_rises_on_its_buoyancy() {
    let p = params();
    let deep = VehicleState {
        depth_m: 40.0,
        speed_mps: 0.3,
        ..p.start
    };
    // Asked to dive, at 0.3 m/s (< 0.5): no depth authority, it rises 0.1 m per second.
    let dive = Helm {
        heading_rad: 1.0,
        speed_mps: 0.3,
        depth_m: 80.0,
    };
    let o = step(&p, &deep, &dive);
    assert!((o.depth_m - 39.9).abs() < 1e-5, "{o:?}");
    // At the surface it stays there.
    let top = VehicleState {
        depth_m: 0.05,
        ..deep
    };
    assert_eq!(step(&p, &top, &dive).depth_m, 0.0);
    // At control speed the depth set-point is followed at the depth rate.
    let fast = VehicleState {
        speed_mps: 0.5,
        ..deep
    };
    assert!((step(&p, &fast, &dive).depth_m - 41.0).abs() < 1e-5);
    // Without buoyancy it holds its depth instead.
    let mut neutral = p;
    neutral.buoyancy_rate_mps = 0.0;
    assert_eq!(step(&neutral, &deep, &dive).depth_m, 40.0);
}

#[test]
fn energy_of_a_straight_constant_speed_run_is_the_closed_form() {
    // Already at speed, heading held: every step runs at v, so the integral is
    // (hotel + prop (v / cruise)^3) * t exactly.
    for v in [1.0f32, 1.5, 2.5] {
        let mut p = params();
        p.start.speed_mps = v;
        p.start.heading_rad = 1.0;
        let helm = Helm {
            heading_rad: 1.0,
            speed_mps: v,
            depth_m: p.start.depth_m,
        };
        let (steps, mut s, mut energy_j) = (600, p.start, 0.0f64);
        for _ in 0..steps {
            let mut o = VehicleState::default();
            propagate_with(&p, no_current, &s, &helm, &mut o);
            energy_j += f64::from(p.step_energy_j(s.speed_mps, o.speed_mps));
            s = o;
        }
        let t = steps as f64 * f64::from(p.dt_s);
        let closed = (30.0 + 15.0 * (f64::from(v) / 1.5).powi(3)) * t;
        assert!(
            (energy_j - closed).abs() < 1.0e-6 * closed,
            "{v}: {energy_j} vs {closed}"
        );
        assert!((s.t_s as f64 - t).abs() < 1.0e-3);
    }
}

#[test]
fn least_energy_per_metre_is_at_cruise_in_still_water_and_lower_with_a_current() {
    let p = params();
    // Defaults (hotel 30 W = 2 x propulsion 15 W): (30 + 15) W / 1.5 m/s = 30 J/m.
    assert!((p.min_energy_per_m(0.0, 0.0) - 30.0).abs() < 1.0e-3);
    // It is a lower bound over the speed range, and a following current lowers it.
    for v in [0.8f32, 1.0, 1.5, 2.0, 2.5] {
        assert!(p.power_w(v) / v >= p.min_energy_per_m(0.0, 0.0) - 1.0e-3);
        assert!(p.power_w(v) / (v + 0.5) >= p.min_energy_per_m(0.0, 0.5) - 1.0e-3);
    }
    assert!(p.min_energy_per_m(0.0, 0.5) < 30.0);
    // A floor above the optimum moves the bound to the floor.
    assert!((p.min_energy_per_m(2.0, 0.0) - p.power_w(2.0) / 2.0).abs() < 1.0e-3);
    let mut q = p;
    q.energy_wh = Some(100.0);
    assert_eq!(q.energy_budget_j(), Some(100.0 * 0.8 * 3600.0));
    assert_eq!(p.energy_budget_j(), None);
}

#[test]
fn a_start_task_with_a_nan_time_or_a_bad_entry_is_rejected_naming_the_field() {
    // A NaN time without an area too: equal parameters must compare equal (found by
    // the vehicle_decode fuzz target).
    for (task, field) in [
        (
            crate::world::Task {
                since_s: f32::NAN,
                ..crate::world::Task::OUTSIDE
            },
            "start_task.since_s",
        ),
        (
            crate::world::Task {
                entry: 4,
                ..crate::world::Task::OUTSIDE
            },
            "start_task.entry",
        ),
        (
            crate::world::Task {
                area: 64,
                ..crate::world::Task::OUTSIDE
            },
            "start_task.area",
        ),
    ] {
        let p = VehicleParams {
            start_task: task,
            ..params()
        };
        assert_eq!(p.validate().map_err(|e| e.field), Err(field));
    }
    assert!(params().validate().is_ok());
}
