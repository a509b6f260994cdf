use super::*;
use crate::le::SliceSink;
use crate::vehicle::{Fix, Surfacing, VehicleParams, VehicleState};

const SEAFLOOR: [f32; 6] = [100.0, 110.0, 120.0, 130.0, 140.0, 150.0];
// u = t + 0.5 k + 0.1 i, v = 0.2 j, at [((t * 2 + k) * 2 + j) * 2 + i], in mm/s.
const U: [i16; 16] = [
    0, 100, 0, 100, 500, 600, 500, 600, 1000, 1100, 1000, 1100, 1500, 1600, 1500, 1600,
];
const V: [i16; 16] = [
    0, 0, 200, 200, 0, 0, 200, 200, 0, 0, 200, 200, 0, 0, 200, 200,
];
const OBSTACLES: [Obstacle; 2] = [
    Obstacle::Sphere {
        center_m: [50.0, 50.0, 50.0],
        radius_m: 10.0,
    },
    Obstacle::Box {
        min_m: [80.0, 0.0, 0.0],
        max_m: [90.0, 10.0, 200.0],
    },
];
const AREAS: [AreaBox; 2] = [
    AreaBox::new([0.0, 0.0, 0.0], [10.0, 10.0, 200.0]),
    AreaBox::new([5.0, 5.0, 0.0], [20.0, 20.0, 50.0]),
];

fn parts() -> WorldParts<'static> {
    WorldParts {
        bounds: Bounds {
            x_m: [0.0, 100.0],
            y_m: [0.0, 100.0],
            depth_m: [0.0, 200.0],
        },
        seafloor: GridParts {
            nx: 3,
            ny: 2,
            x0_m: 0.0,
            y0_m: 0.0,
            dx_m: 50.0,
            dy_m: 100.0,
            values: &SEAFLOOR,
        },
        seafloor_uncertainty_m: 1.0,
        currents: CurrentParts {
            nx: 2,
            ny: 2,
            x0_m: 0.0,
            y0_m: 0.0,
            dx_m: 100.0,
            dy_m: 100.0,
            scale_mps: 0.001,
            depths_m: &[0.0, 100.0],
            times_s: &[0.0, 10.0],
            u_raw: &U,
            v_raw: &V,
        },
        obstacles: &OBSTACLES,
        areas: &AREAS,
    }
}

// Byte offsets of fields in the test world's section.
const OFF_BOUNDS_X1: usize = 4;
const OFF_SEAFLOOR_NX: usize = 28;
const OFF_SEAFLOOR_DX: usize = 40;
const OFF_SEAFLOOR_VALUES: usize = 48;
const OFF_CUR_NZ: usize = 76;
const OFF_CUR_SCALE: usize = 96;
const OFF_CUR_DEPTHS: usize = 100;
const OFF_CUR_TIMES: usize = 108;
const OFF_CUR_U: usize = 116;
const OFF_OBST_KINDS: usize = 182;
const OFF_OBST_VALUES: usize = 184;
const OFF_AREA_VALUES: usize = 233;
const TOTAL: usize = 335;

fn emit(p: &WorldParts<'_>, buf: &mut [u8]) -> usize {
    let mut s = SliceSink::new(buf);
    p.emit(&mut s).unwrap();
    s.len
}

fn bytes() -> [u8; TOTAL] {
    let mut buf = [0u8; TOTAL];
    assert_eq!(emit(&parts(), &mut buf), TOTAL);
    buf
}

fn params() -> VehicleParams {
    VehicleParams {
        max_speed_mps: 2.0,
        cruise_speed_mps: 1.5,
        max_accel_mps2: 0.2,
        max_decel_mps2: 0.5,
        max_turn_rate_rad_s: 0.2,
        max_depth_rate_mps: 1.0,
        dt_s: 1.0,
        altitude_min_m: 5.0,
        altitude_max_m: 30.0,
        clearance_m: 2.0,
        nav_uncertainty_m: 0.0,
        visit_areas: 0,
        avoid_areas: 0,
        endurance_s: None,
        recovery_m: None,
        recovery_by_s: None,
        start: VehicleState::default(),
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

fn at(x: f32, y: f32, d: f32) -> VehicleState {
    VehicleState {
        x_m: x,
        y_m: y,
        depth_m: d,
        ..VehicleState::default()
    }
}

fn put_f32(b: &mut [u8], off: usize, v: f32) {
    b[off..off + 4].copy_from_slice(&v.to_le_bytes());
}

fn close(a: f32, b: f32) -> bool {
    (a - b).abs() < 1e-4
}

#[test]
fn seafloor_exact_at_nodes_and_bilinear_between() {
    let b = bytes();
    let w = World::decode(&b).unwrap();
    for j in 0..2 {
        for i in 0..3 {
            let d = w.seafloor_depth_m(i as f32 * 50.0, j as f32 * 100.0);
            assert_eq!(d, SEAFLOOR[j * 3 + i]);
            assert_eq!(w.seafloor_node_m(i, j), Some(d));
        }
    }
    // Halfway in x and a quarter in y: rows 105 and 135 -> 112.5.
    assert!(close(w.seafloor_depth_m(25.0, 25.0), 112.5));
    // Bilinear: (x=75, y=50) -> rows 115, 145 -> 130.
    assert!(close(w.seafloor_depth_m(75.0, 50.0), 130.0));
    assert_eq!(w.seafloor_node_m(3, 0), None);
}

#[test]
fn seafloor_clamped_at_edges_and_total_on_nan() {
    let b = bytes();
    let w = World::decode(&b).unwrap();
    assert_eq!(w.seafloor_depth_m(-1e6, -5.0), 100.0);
    assert_eq!(w.seafloor_depth_m(1e6, 1e6), 150.0);
    assert_eq!(w.seafloor_depth_m(f32::NAN, f32::NAN), 100.0);
    assert_eq!(w.seafloor_depth_m(f32::INFINITY, 0.0), 120.0);
}

#[test]
fn currents_interpolate_in_space_depth_and_time() {
    let b = bytes();
    let w = World::decode(&b).unwrap();
    // Node (i=1, j=1), depth level 0, time 0.
    let [u, v] = w.current_mps(100.0, 100.0, 0.0, 0.0);
    assert!(close(u, 0.1) && close(v, 0.2));
    // Bilinear in x: 0.05 at x = 50.
    assert!(close(w.current_mps(50.0, 0.0, 0.0, 0.0)[0], 0.05));
    // Linear in depth: half way, +0.25.
    assert!(close(w.current_mps(0.0, 0.0, 50.0, 0.0)[0], 0.25));
    // Linear in time: t = 2.5 -> +0.25.
    assert!(close(w.current_mps(0.0, 0.0, 0.0, 2.5)[0], 0.25));
    // All four at once: 0.05 + 0.25 + 0.25.
    assert!(close(w.current_mps(50.0, 50.0, 50.0, 2.5)[0], 0.55));
    assert!(close(w.current_mps(50.0, 50.0, 50.0, 2.5)[1], 0.1));
}

#[test]
fn currents_clamped_in_space_and_depth_and_held_in_time() {
    let b = bytes();
    let w = World::decode(&b).unwrap();
    assert!(close(w.current_mps(-50.0, 0.0, 0.0, 0.0)[0], 0.0));
    assert!(close(w.current_mps(500.0, 0.0, 0.0, 0.0)[0], 0.1));
    assert!(close(w.current_mps(0.0, 0.0, 1000.0, 0.0)[0], 0.5));
    assert!(close(w.current_mps(0.0, 0.0, -3.0, 0.0)[0], 0.0));
    assert!(close(w.current_mps(0.0, 0.0, 0.0, -100.0)[0], 0.0));
    assert!(close(w.current_mps(0.0, 0.0, 0.0, 1e6)[0], 1.0));
    assert_eq!(w.current_time_range_s(), (0.0, 10.0));
}

#[test]
fn current_scale_and_quantisation() {
    assert_eq!(current_scale_mps(0.0), CURRENT_QUANTUM_MPS);
    assert_eq!(current_scale_mps(2.5), CURRENT_QUANTUM_MPS);
    assert_eq!(current_scale_mps(-32.0), CURRENT_QUANTUM_MPS);
    assert_eq!(current_scale_mps(MAX_CURRENT_MPS), CURRENT_QUANTUM_MPS);
    assert_eq!(current_scale_mps(f32::NAN), CURRENT_QUANTUM_MPS);
    for m in [40.0f32, 1000.0, 1e9] {
        let s = current_scale_mps(m);
        let m = m.min(1e5);
        assert!(s > m / 32767.0 && s < m / 32766.0, "{m} {s}");
        assert_eq!(quantise_current(m, s), i16::MAX);
    }
    assert_eq!(quantise_current(0.1234, 0.001), 123);
    assert_eq!(quantise_current(-0.1236, 0.001), -124);
    assert_eq!(quantise_current(f32::NAN, 0.001), 0);
    assert_eq!(quantise_current(1e9, 0.001), i16::MAX);
    assert_eq!(quantise_current(-1e9, 0.001), i16::MIN);
    // HYCOM's shorts at its 0.001 survive the round trip exactly.
    for raw in [-32767i16, -1234, -1, 0, 1, 999, 20000] {
        let v = (f64::from(raw) * 0.001) as f32;
        assert_eq!(quantise_current(v, CURRENT_QUANTUM_MPS), raw);
    }
}

#[test]
fn no_currents_is_zero_everywhere() {
    let mut p = parts();
    p.currents = CurrentParts::NONE;
    let mut buf = [0u8; 512];
    let n = emit(&p, &mut buf);
    let w = World::decode(&buf[..n]).unwrap();
    for (x, y, d, t) in [(0.0, 0.0, 0.0, 0.0), (77.0, -5.0, 300.0, 1e5)] {
        assert_eq!(w.current_mps(x, y, d, t), [0.0, 0.0]);
    }
}

#[test]
fn obstacle_clearance_spheres_boxes_and_none() {
    let b = bytes();
    let w = World::decode(&b).unwrap();
    assert_eq!(w.num_obstacles(), 2);
    assert_eq!(w.obstacle(0), Some(OBSTACLES[0]));
    assert_eq!(w.obstacle(1), Some(OBSTACLES[1]));
    // 20 m from the sphere centre, 10 from its surface; the box is farther.
    assert!(close(w.obstacle_clearance_m(50.0, 70.0, 50.0), 10.0));
    assert!(close(w.obstacle_clearance_m(50.0, 50.0, 50.0), -10.0));
    // Box: 3 m east of its east face, and a corner distance 3-4-5.
    assert!(close(w.obstacle_clearance_m(93.0, 5.0, 10.0), 3.0));
    assert!(close(w.obstacle_clearance_m(93.0, 14.0, 10.0), 5.0));
    // Inside the box: minus the distance to the nearest face; on a face: 0.
    assert!(close(w.obstacle_clearance_m(82.0, 5.0, 100.0), -2.0));
    assert_eq!(w.obstacle_clearance_m(80.0, 5.0, 100.0), 0.0);
    // The early-exit test agrees with the clearance on either side of the margin.
    assert_eq!(w.obstacle_within_m(50.0, 70.0, 50.0, 9.9), None);
    assert!(close(
        w.obstacle_within_m(50.0, 70.0, 50.0, 10.1).unwrap(),
        10.0
    ));
    assert_eq!(w.obstacle_within_m(93.0, 5.0, 10.0, 3.0), None);
    assert!(close(
        w.obstacle_within_m(93.0, 5.0, 10.0, 3.1).unwrap(),
        3.0
    ));
    assert!(close(
        w.obstacle_within_m(82.0, 5.0, 100.0, 0.0).unwrap(),
        -2.0
    ));
    let mut p = parts();
    p.obstacles = &[];
    let mut buf = [0u8; 512];
    let n = emit(&p, &mut buf);
    let w = World::decode(&buf[..n]).unwrap();
    assert_eq!(w.obstacle_clearance_m(50.0, 50.0, 50.0), f32::INFINITY);
}

#[test]
fn labels_use_closed_boxes() {
    let b = bytes();
    let w = World::decode(&b).unwrap();
    assert_eq!(w.num_areas(), 2);
    assert_eq!(w.area(1), Some(AREAS[1]));
    assert_eq!(w.area(2), None);
    assert_eq!(w.label(1.0, 1.0, 10.0), 0b01);
    assert_eq!(w.label(7.0, 7.0, 10.0), 0b11);
    assert_eq!(w.label(7.0, 7.0, 60.0), 0b01);
    // Boundaries belong to the box on every axis.
    assert_eq!(w.label(10.0, 10.0, 200.0), 0b01);
    assert_eq!(w.label(20.0, 5.0, 50.0), 0b10);
    assert_eq!(w.label(20.001, 5.0, 50.0), 0);
    assert_eq!(w.label(f32::NAN, 5.0, 5.0), 0);
    assert!(box_contains([0.0; 3], [0.0; 3], [0.0; 3]));
    assert!(!box_contains([0.0; 3], [1.0; 3], [0.5, 0.5, 1.5]));
}

#[test]
fn check_state_names_each_violation() {
    let b = bytes();
    let w = World::decode(&b).unwrap();
    let p = params();
    // Seafloor 120 at (25, 50); band depths [90, 114] (uncertainty 1).
    assert_eq!(w.band_depth_range_m(&p, 25.0, 50.0), (90.0, 114.0));
    assert_eq!(w.check_state(&p, &at(25.0, 50.0, 100.0), true), Ok(()));
    assert!(w.in_band(&p, &at(25.0, 50.0, 100.0)));
    assert_eq!(
        w.check_state(&p, &at(-1.0, 50.0, 100.0), true),
        Err(Violation::OutOfBounds)
    );
    assert_eq!(
        w.check_state(&p, &at(25.0, 100.5, 100.0), true),
        Err(Violation::OutOfBounds)
    );
    assert_eq!(
        w.check_state(&p, &at(25.0, 50.0, -0.5), false),
        Err(Violation::AboveSurface)
    );
    assert_eq!(
        w.check_state(&p, &at(25.0, 50.0, 201.0), false),
        Err(Violation::BelowMaxDepth)
    );
    assert_eq!(
        w.check_state(&p, &at(25.0, 50.0, 115.0), true),
        Err(Violation::AltitudeLow { altitude_m: 5.0 })
    );
    assert_eq!(
        w.check_state(&p, &at(25.0, 50.0, 80.0), true),
        Err(Violation::AltitudeHigh { altitude_m: 40.0 })
    );
    assert_eq!(
        w.check_state(&p, &at(f32::NAN, 50.0, 80.0), true),
        Err(Violation::NotFinite)
    );
    // Near the sphere: 11 m from the centre, 1 m from the surface (< 2 m clearance).
    assert_eq!(
        w.check_state(&p, &at(50.0, 50.0, 61.0), false),
        Err(Violation::Obstacle { clearance_m: 1.0 })
    );
}

#[test]
fn launch_dive_allows_too_high_until_band_reached() {
    let b = bytes();
    let w = World::decode(&b).unwrap();
    let p = params();
    let surface = at(25.0, 50.0, 0.0);
    assert!(!w.in_band(&p, &surface));
    assert_eq!(w.check_state(&p, &surface, false), Ok(()));
    assert_eq!(
        w.check_state(&p, &surface, true),
        Err(Violation::AltitudeHigh { altitude_m: 120.0 })
    );
    assert!(!w.band_reached_after(&p, &surface, false));
    assert!(w.band_reached_after(&p, &at(25.0, 50.0, 100.0), false));
    // Deeper than the band is never allowed, dive or not.
    assert!(matches!(
        w.check_state(&p, &at(25.0, 50.0, 118.0), false),
        Err(Violation::AltitudeLow { .. })
    ));
}

/// Below the band's floor (altitude 3 m, floor 6 m): an ascent step may climb out,
/// though no leg from there passes the band's floor, but it may not lose altitude.
#[test]
fn an_ascent_from_below_the_floor_climbs_out_but_never_loses_altitude() {
    let b = bytes();
    let w = World::decode(&b).unwrap();
    let p = params();
    let low = at(25.0, 50.0, 117.0);
    let up = at(25.5, 50.0, 116.0);
    assert!(matches!(
        w.check_leg(&p, &low, &up),
        Err(Violation::AltitudeLow { .. })
    ));
    assert_eq!(w.check_ascent_segment(&p, &low, &up), Ok(()));
    // Level, toward the shallower seafloor at -x: altitude 3 m down to 1 m.
    assert!(matches!(
        w.check_ascent_segment(&p, &low, &at(15.0, 50.0, 117.0)),
        Err(Violation::AltitudeLow { .. })
    ));
}

#[test]
fn band_depth_range_clamps_to_workspace_and_reports_empty() {
    let b = bytes();
    let w = World::decode(&b).unwrap();
    let mut p = params();
    p.altitude_max_m = 500.0;
    assert_eq!(w.band_depth_range_m(&p, 0.0, 0.0), (0.0, 94.0));
    p.altitude_min_m = 150.0;
    let (lo, hi) = w.band_depth_range_m(&p, 0.0, 0.0);
    assert!(lo > hi, "no depth fits: ({lo}, {hi})");
}

#[test]
fn check_segment_finds_obstacle_between_valid_ends() {
    let b = bytes();
    let w = World::decode(&b).unwrap();
    let p = params();
    // Both ends clear of the sphere (centre (50, 50, 50), r 10), the middle is inside.
    let a = at(30.0, 50.0, 50.0);
    let e = at(70.0, 50.0, 50.0);
    assert_eq!(w.check_state(&p, &a, false), Ok(()));
    assert_eq!(w.check_state(&p, &e, false), Ok(()));
    assert!(matches!(
        w.check_segment(&p, &a, &e, false),
        Err(Violation::Obstacle { .. })
    ));
    // A clear segment passes.
    let a = at(25.0, 10.0, 90.0);
    let e = at(25.0, 30.0, 95.0);
    assert_eq!(w.check_segment(&p, &a, &e, true), Ok(()));
    // The band binds from its first point inside it: dive into it then climb out.
    let top = at(25.0, 50.0, 20.0);
    let inside = at(25.0, 50.0, 100.0);
    assert_eq!(w.check_segment(&p, &top, &inside, false), Ok(()));
    assert!(matches!(
        w.check_segment(&p, &inside, &top, false),
        Err(Violation::AltitudeHigh { .. })
    ));
}

#[test]
fn round_trip_keeps_every_query() {
    let b = bytes();
    let w = World::decode(&b).unwrap();
    assert_eq!(w.bounds(), parts().bounds);
    assert_eq!(w.seafloor_uncertainty_m(), 1.0);
    assert_eq!(w.seafloor_grid(), (3, 2, 0.0, 0.0, 50.0, 100.0));
    let mut buf = [0u8; TOTAL];
    let mut s = SliceSink::new(&mut buf);
    // Re-emitting the decoded view gives the same bytes.
    let obstacles = [w.obstacle(0).unwrap(), w.obstacle(1).unwrap()];
    let areas = [w.area(0).unwrap(), w.area(1).unwrap()];
    let p = WorldParts {
        obstacles: &obstacles,
        areas: &areas,
        ..parts()
    };
    p.emit(&mut s).unwrap();
    assert_eq!(buf, b);
}

fn decode_err(b: &[u8]) -> DecodeError {
    World::decode(b).unwrap_err()
}

#[test]
fn corruptions_are_rejected_naming_the_field() {
    type Case = (&'static str, fn(&mut [u8]));
    let cases: [Case; 14] = [
        ("bounds.x_m", |b| put_f32(b, OFF_BOUNDS_X1, f32::NAN)),
        ("bounds.x_m", |b| put_f32(b, OFF_BOUNDS_X1, -1.0)),
        ("seafloor.dx_m", |b| put_f32(b, OFF_SEAFLOOR_DX, 0.0)),
        ("seafloor.values", |b| {
            put_f32(b, OFF_SEAFLOOR_VALUES + 8, f32::INFINITY)
        }),
        ("seafloor.nx", |b| {
            b[OFF_SEAFLOOR_NX..OFF_SEAFLOOR_NX + 2].fill(0)
        }),
        ("currents.depths_m", |b| put_f32(b, OFF_CUR_DEPTHS + 4, 0.0)),
        ("currents.times_s", |b| put_f32(b, OFF_CUR_TIMES, 20.0)),
        ("currents.scale_mps", |b| {
            put_f32(b, OFF_CUR_SCALE, f32::NAN)
        }),
        ("currents.scale_mps", |b| put_f32(b, OFF_CUR_SCALE, 0.0)),
        ("currents.scale_mps", |b| put_f32(b, OFF_CUR_SCALE, -0.001)),
        ("currents.u_mps", |b| {
            b[OFF_CUR_U + 2..OFF_CUR_U + 4].copy_from_slice(&i16::MIN.to_le_bytes())
        }),
        ("obstacles.radius_m", |b| {
            put_f32(b, OFF_OBST_VALUES + 12, 0.0)
        }),
        ("obstacles.kinds", |b| b[OFF_OBST_KINDS] = 7),
        ("areas.max_m", |b| put_f32(b, OFF_AREA_VALUES + 12, -1.0)),
    ];
    for (field, corrupt) in cases {
        let mut b = bytes();
        corrupt(&mut b);
        let e = decode_err(&b);
        assert_eq!(e.section, Section::World);
        assert_eq!(e.field, field, "{e}");
    }
    let mut b = bytes();
    b[OFF_CUR_U + 2..OFF_CUR_U + 4].copy_from_slice(&i16::MIN.to_le_bytes());
    assert_eq!(decode_err(&b).index, Some(1));
    // A coarser scale decodes the same raw values faster: 1,600 mm/s x 0.0125 = 20 m/s
    // is the largest accepted, one more unit is not.
    let mut b = bytes();
    put_f32(&mut b, OFF_CUR_SCALE, 0.0125);
    assert!(World::decode(&b).is_ok());
    b[OFF_CUR_U + 30..OFF_CUR_U + 32].copy_from_slice(&1601i16.to_le_bytes());
    assert_eq!(decode_err(&b).field, "currents.u_mps");
    assert_eq!(decode_err(&b).index, Some(15));
    let mut b = bytes();
    put_f32(&mut b, OFF_OBST_VALUES + 24 + 12, 70.0); // box max x < min x
    assert_eq!(decode_err(&b).field, "obstacles.max_m");
    assert_eq!(decode_err(&b).index, Some(1));
    let mut b = bytes();
    b[OFF_CUR_NZ..OFF_CUR_NZ + 2].copy_from_slice(&200u16.to_le_bytes());
    assert!(matches!(
        decode_err(&b).kind,
        K::ExceedsCapacity { value: 200, .. }
    ));
    // Truncated and trailing bytes.
    let b = bytes();
    assert!(matches!(
        decode_err(&b[..TOTAL - 1]).kind,
        K::Truncated { .. }
    ));
    let mut long = [0u8; TOTAL + 1];
    long[..TOTAL].copy_from_slice(&b);
    assert_eq!(decode_err(&long).field, "(end)");
}

#[test]
fn capacity_overflow_is_rejected_before_reading_arrays() {
    let mut p = parts();
    p.seafloor.nx = 300;
    p.seafloor.ny = 300;
    let mut buf = [0u8; 512];
    let n = emit(&p, &mut buf);
    let e = decode_err(&buf[..n]);
    assert_eq!(e.field, "seafloor.values");
    assert!(matches!(e.kind, K::ExceedsCapacity { value: 90000, .. }));

    let mut p = parts();
    p.currents.nx = 1000;
    p.currents.ny = 1000;
    let n = emit(&p, &mut buf);
    assert_eq!(decode_err(&buf[..n]).field, "currents.u_mps");

    let many = [AREAS[0]; MAX_AREAS + 1];
    let mut p = parts();
    p.areas = &many;
    let mut big = [0u8; 4096];
    let n = emit(&p, &mut big);
    assert!(matches!(
        decode_err(&big[..n]).kind,
        K::ExceedsCapacity { .. }
    ));
    let many = [OBSTACLES[0]; MAX_OBSTACLES + 1];
    let mut p = parts();
    p.obstacles = &many;
    let n = emit(&p, &mut big);
    assert_eq!(decode_err(&big[..n]).field, "obstacles.kinds");
}

#[test]
fn arbitrary_bytes_never_panic() {
    let base = bytes();
    let mut x: u32 = 0x9e37_79b9;
    let params = params();
    for _ in 0..20000 {
        x ^= x << 13;
        x ^= x >> 17;
        x ^= x << 5;
        let mut b = base;
        let i = (x as usize) % TOTAL;
        b[i] = (x >> 8) as u8;
        let cut = ((x >> 16) as usize) % (TOTAL + 1);
        if let Ok(w) = World::decode(&b[..cut]) {
            let f = (x >> 4) as f32 * 1e-3;
            let _ = w.seafloor_depth_m(f, -f);
            let _ = w.current_mps(f, f, f, f);
            let _ = w.label(f, f, f);
            let _ = w.check_state(&params, &at(f, f, f), false);
        }
    }
}

/// A world with the given seafloor grid (nx x ny nodes `spacing_m` apart from the
/// origin), no current, obstacles or areas.
fn floor_world(nx: u16, ny: u16, spacing_m: f32, values: &[f32], buf: &mut [u8]) -> usize {
    let mut p = parts();
    p.bounds.x_m = [0.0, spacing_m * f32::from(nx - 1)];
    p.bounds.y_m = [0.0, spacing_m * f32::from(ny - 1)];
    p.seafloor = GridParts {
        nx,
        ny,
        x0_m: 0.0,
        y0_m: 0.0,
        dx_m: spacing_m,
        dy_m: spacing_m,
        values,
    };
    p.obstacles = &[];
    p.areas = &[];
    emit(&p, buf)
}

#[test]
fn check_segment_holds_the_band_over_every_cell_it_crosses() {
    let p = params();
    // A ridge at the middle node line x = 1 m: a 1.6 m segment with both ends 10 m
    // above the seafloor crosses it 2 m above (the band's floor is 5 + 1 m).
    let mut buf = [0u8; 512];
    let n = floor_world(
        3,
        2,
        1.0,
        &[100.0, 90.0, 100.0, 100.0, 90.0, 100.0],
        &mut buf,
    );
    let w = World::decode(&buf[..n]).unwrap();
    let (a, b) = (at(0.2, 0.5, 88.0), at(1.8, 0.5, 88.0));
    assert_eq!(w.check_state(&p, &a, true), Ok(()));
    assert_eq!(w.check_state(&p, &b, true), Ok(()));
    match w.check_segment(&p, &a, &b, true) {
        Err(Violation::AltitudeLow { altitude_m }) => {
            assert!((altitude_m - 2.0).abs() < 1e-3, "{altitude_m}")
        }
        other => panic!("{other:?}"),
    }
    // Inside one cell the bilinear seafloor along a diagonal is quadratic: one
    // shallow corner node lifts the middle of the other diagonal by 10 m.
    let n = floor_world(2, 2, 10.0, &[100.0, 100.0, 100.0, 60.0], &mut buf);
    let w = World::decode(&buf[..n]).unwrap();
    let (a, b) = (at(0.0, 10.0, 86.0), at(10.0, 0.0, 86.0));
    match w.check_segment(&p, &a, &b, true) {
        Err(Violation::AltitudeLow { altitude_m }) => {
            assert!((altitude_m - 4.0).abs() < 1e-3, "{altitude_m}")
        }
        other => panic!("{other:?}"),
    }
    // Shallower, the same segment is in the band all along. Along the other
    // diagonal the seafloor is 100 - 40 s^2: a descent from 85 to 45 m stays 15-25 m
    // above it, one from 75 to 35 m has both ends 25 m above and rises to 35 m (over
    // the band's 30 m top) in the middle.
    assert_eq!(
        w.check_segment(&p, &at(0.0, 10.0, 72.0), &at(10.0, 0.0, 72.0), true),
        Ok(())
    );
    assert_eq!(
        w.check_segment(&p, &at(0.0, 0.0, 85.0), &at(10.0, 10.0, 45.0), true),
        Ok(())
    );
    match w.check_segment(&p, &at(0.0, 0.0, 75.0), &at(10.0, 10.0, 35.0), true) {
        Err(Violation::AltitudeHigh { altitude_m }) => {
            assert!((altitude_m - 35.0).abs() < 1e-3, "{altitude_m}")
        }
        other => panic!("{other:?}"),
    }
    // Starting the segment inside the band binds it from there, even in the launch
    // dive; diving from above it (85 m above the seafloor at the surface) does not.
    assert!(matches!(
        w.check_segment(&p, &at(0.0, 0.0, 75.0), &at(10.0, 10.0, 35.0), false),
        Err(Violation::AltitudeHigh { .. })
    ));
    assert_eq!(
        w.check_segment(&p, &at(0.0, 0.0, 15.0), &at(10.0, 10.0, 50.0), false),
        Ok(())
    );
    // Entering the band mid-segment and leaving it again fails: at 66 m the ends of
    // the first diagonal are 34 m above the seafloor, its middle 24 m.
    assert!(matches!(
        w.check_segment(&p, &at(0.0, 10.0, 66.0), &at(10.0, 0.0, 66.0), false),
        Err(Violation::AltitudeHigh { .. })
    ));
}

#[test]
fn step_label_takes_the_navigation_margin_for_visit_areas_only() {
    let b = bytes();
    let w = World::decode(&b).unwrap();
    let mut p = params();
    let (edge, mid, both) = (at(1.0, 1.0, 10.0), at(4.0, 4.0, 10.0), at(7.0, 7.0, 10.0));
    // No margin: the point label.
    assert_eq!(w.step_label(&p, None, &edge), 0b01);
    assert_eq!(w.step_label(&p, Some(&mid), &both), 0b11);
    p.nav_uncertainty_m = 2.0;
    p.visit_areas = 0b01;
    // Area 0 ([0, 10] x [0, 10]) counts 2 m inside, at both ends of a step, never at
    // the start; area 1 is not a visit area and keeps its point label.
    assert_eq!(w.step_label(&p, Some(&mid), &edge), 0);
    assert_eq!(w.step_label(&p, Some(&edge), &mid), 0);
    assert_eq!(w.step_label(&p, None, &mid), 0);
    assert_eq!(w.step_label(&p, Some(&mid), &mid), 0b01);
    assert_eq!(w.step_label(&p, Some(&mid), &both), 0b11);
    assert_eq!(w.step_label(&p, Some(&both), &at(8.5, 8.5, 10.0)), 0b10);
    // The obstacle margin grows by the uncertainty: 2.5 m from the box obstacle
    // ([80, 90] x [0, 10]) is clear of 2 m of clearance, not of 2 + 2 m.
    let near = at(77.5, 5.0, 10.0);
    p.nav_uncertainty_m = 0.0;
    assert_eq!(w.check_state(&p, &near, false), Ok(()));
    p.nav_uncertainty_m = 2.0;
    assert!(matches!(
        w.check_state(&p, &near, false),
        Err(Violation::Obstacle { .. })
    ));
    assert!(matches!(
        w.check_segment(&p, &at(77.5, 20.0, 10.0), &near, false),
        Err(Violation::Obstacle { .. })
    ));
}

#[test]
fn keep_out_areas_hold_within_the_margin_of_a_step() {
    let b = bytes();
    let w = World::decode(&b).unwrap();
    let mut p = params();
    p.avoid_areas = 0b10;
    // Area 1 is [5, 20] x [5, 20] x [0, 50]; clearance 2 m. A step passing 1 m south
    // of its corner at (20, 5) holds it, though neither end is inside.
    let (a, e) = (at(22.0, 3.0, 10.0), at(20.0, 4.0, 10.0));
    assert_eq!(w.label(e.x_m, e.y_m, e.depth_m), 0);
    assert_eq!(w.step_label(&p, Some(&a), &e), 0b10);
    assert_eq!(
        w.step_label(&p, Some(&at(30.0, 0.0, 10.0)), &at(25.0, 0.0, 10.0)),
        0
    );
    // At the start, the point alone.
    assert_eq!(w.step_label(&p, None, &e), 0b10);
    p.avoid_areas = 0;
    assert_eq!(w.step_label(&p, Some(&a), &e), 0);
}

/// The test world with one area: `[0, 20] x [0, 20]`, box depths 0..50, and `band`.
fn with_area(band: AreaBand, by_s: f32, buf: &mut [u8]) -> World<'_> {
    let areas = [AreaBox {
        band,
        by_s,
        ..AreaBox::new([0.0, 0.0, 0.0], [20.0, 20.0, 50.0])
    }];
    let n = emit(
        &WorldParts {
            areas: &areas,
            ..parts()
        },
        buf,
    );
    World::decode(&buf[..n]).unwrap()
}

#[test]
fn own_depth_band_labels_within_it_and_widens_the_band_in_its_footprint() {
    let mut buf = [0u8; 512];
    let w = with_area(
        AreaBand::Depth {
            min_m: 0.0,
            max_m: 1.0,
        },
        f32::INFINITY,
        &mut buf,
    );
    let p = params();
    // Labelled only within its own band, though the box reaches 50 m.
    assert_eq!(w.label(10.0, 10.0, 0.5), 1);
    assert_eq!(w.label(10.0, 10.0, 1.0), 1);
    assert_eq!(w.label(10.0, 10.0, 5.0), 0);
    assert_eq!(w.label(30.0, 10.0, 0.5), 0, "outside the box");
    // Inside the footprint: the hull of the surface band and the global band.
    let floor = w.seafloor_depth_m(10.0, 10.0);
    let (lo, hi) = w.band_depth_range_m(&p, 10.0, 10.0);
    assert_eq!(lo, 0.0);
    assert_eq!(hi, floor - 6.0);
    for d in [0.0, 0.5, 20.0, floor - 30.0, floor - 6.0] {
        assert!(w.check_state(&p, &at(10.0, 10.0, d), true).is_ok(), "{d}");
    }
    assert!(matches!(
        w.check_state(&p, &at(10.0, 10.0, floor - 5.0), true),
        Err(Violation::AltitudeLow { .. })
    ));
    assert!(w.in_band(&p, &at(10.0, 10.0, 0.5)));
    // Outside the footprint the global band holds unchanged.
    let floor_out = w.seafloor_depth_m(50.0, 50.0);
    assert_eq!(
        w.band_depth_range_m(&p, 50.0, 50.0),
        (floor_out - 30.0, floor_out - 6.0)
    );
    assert!(!w.in_band(&p, &at(50.0, 50.0, 0.5)));
    assert!(matches!(
        w.check_state(&p, &at(50.0, 50.0, 0.5), true),
        Err(Violation::AltitudeHigh { .. })
    ));
    // Segments: at the surface inside the footprint, fine; leaving it at the surface
    // is above the band from the footprint's edge on; a climb inside it is fine.
    let s = |x: f32, d: f32| at(x, 10.0, d);
    assert!(
        w.check_segment(&p, &s(10.0, 0.5), &s(15.0, 0.5), true)
            .is_ok()
    );
    assert!(matches!(
        w.check_segment(&p, &s(10.0, 0.5), &s(30.0, 0.5), true),
        Err(Violation::AltitudeHigh { .. })
    ));
    assert!(
        w.check_segment(&p, &s(10.0, 80.0), &s(12.0, 0.5), true)
            .is_ok()
    );
    // The band flag: reached at the surface inside the footprint.
    assert_eq!(
        w.check_segment_band(&p, &s(10.0, 0.5), &s(12.0, 0.5), false),
        Ok(true)
    );
}

#[test]
fn own_altitude_band_lowers_the_floor_in_its_footprint() {
    let mut buf = [0u8; 512];
    let w = with_area(
        AreaBand::Altitude {
            min_m: 1.0,
            max_m: 3.0,
        },
        f32::INFINITY,
        &mut buf,
    );
    let p = params();
    let floor = w.seafloor_depth_m(10.0, 10.0);
    // Box depths stop at 50 m: above the seafloor, so nothing is labelled; the band
    // itself still widens validity (floor: 1 m + 1 m uncertainty).
    assert_eq!(w.label(10.0, 10.0, floor - 2.0), 0);
    assert!(
        w.check_state(&p, &at(10.0, 10.0, floor - 2.0), true)
            .is_ok()
    );
    assert!(
        w.check_state(&p, &at(10.0, 10.0, floor - 1.5), true)
            .is_err()
    );
    assert!(
        w.check_state(
            &p,
            &at(50.0, 50.0, w.seafloor_depth_m(50.0, 50.0) - 2.0),
            true
        )
        .is_err()
    );
    assert_eq!(
        w.band_depth_range_m(&p, 10.0, 10.0),
        (floor - 30.0, floor - 2.0)
    );
}

#[test]
fn deadline_gates_the_step_label() {
    let mut buf = [0u8; 512];
    let w = with_area(AreaBand::None, 100.0, &mut buf);
    let p = params();
    let mut s = at(10.0, 10.0, 20.0);
    s.t_s = 100.0;
    assert_eq!(w.step_label(&p, None, &s), 1, "on time");
    assert_eq!(w.label(s.x_m, s.y_m, s.depth_m), 1, "the box alone");
    s.t_s = 100.5;
    assert_eq!(w.step_label(&p, None, &s), 0, "late");
    assert_eq!(w.late_areas(100.5), 1);
    assert_eq!(w.area(0).map(|a| a.by_s), Some(100.0));
}

#[test]
fn area_band_and_deadline_decode_errors() {
    let mut buf = [0u8; 512];
    let areas = [AreaBox {
        by_s: 100.0,
        ..AreaBox::new([0.0, 0.0, 0.0], [20.0, 20.0, 50.0])
    }];
    let n = emit(
        &WorldParts {
            areas: &areas,
            ..parts()
        },
        &mut buf,
    );
    assert_eq!(World::decode(&buf[..n]).unwrap().deadline_areas(), 1);
    // Layout tail: kind (1), band (8), by_s (4), dwell_s (4), the survey's spacing and
    // heading (8), then the polygon counts (1 area, 2 obstacles) and no vertices.
    let (kind_at, band_at, by_at) = (n - 28, n - 27, n - 19);
    let mut bad = buf;
    bad[kind_at] = 3;
    assert!(World::decode(&bad[..n]).is_err(), "unknown band kind");
    let mut bad = buf;
    bad[band_at..band_at + 4].copy_from_slice(&1.0f32.to_le_bytes());
    assert!(World::decode(&bad[..n]).is_err(), "values without a band");
    let mut bad = buf;
    bad[by_at..by_at + 4].copy_from_slice(&(-1.0f32).to_le_bytes());
    assert!(World::decode(&bad[..n]).is_err(), "negative deadline");
    bad[by_at..by_at + 4].copy_from_slice(&f32::NAN.to_le_bytes());
    assert!(World::decode(&bad[..n]).is_err(), "NaN deadline");
    bad[by_at..by_at + 4].copy_from_slice(&f32::INFINITY.to_le_bytes());
    assert!(World::decode(&bad[..n]).is_ok(), "no deadline");
}

/// The L of `polygon::tests`: 20 x 20 without its north-east quarter.
fn ell(dx: f32, dy: f32) -> Polygon {
    Polygon::new(&[
        [dx, dy],
        [dx + 20.0, dy],
        [dx + 20.0, dy + 10.0],
        [dx + 10.0, dy + 10.0],
        [dx + 10.0, dy + 20.0],
        [dx, dy + 20.0],
    ])
    .unwrap()
}

fn polygon_world(buf: &mut [u8]) -> usize {
    let areas = [
        AreaBox::polygon(ell(0.0, 0.0), [0.0, 50.0]),
        AreaBox::new([60.0, 60.0, 0.0], [70.0, 70.0, 50.0]),
    ];
    let obstacles = [Obstacle::prism(ell(40.0, 0.0), [10.0, 30.0])];
    emit(
        &WorldParts {
            areas: &areas,
            obstacles: &obstacles,
            ..parts()
        },
        buf,
    )
}

#[test]
fn polygon_areas_and_prisms_round_trip_and_use_the_true_outline() {
    let mut buf = [0u8; 1024];
    let n = polygon_world(&mut buf);
    let w = World::decode(&buf[..n]).unwrap();
    assert_eq!(w.polygon_areas(), 0b01);
    assert_eq!(w.area(0).and_then(|a| a.footprint), Some(ell(0.0, 0.0)));
    assert_eq!(w.area(1).and_then(|a| a.footprint), None);
    // Inside the L, and inside its bounding box but in the missing quarter.
    assert_eq!(w.label(5.0, 15.0, 20.0), 0b01);
    assert_eq!(
        w.label(15.0, 15.0, 20.0),
        0,
        "the bounding box is not the area"
    );
    assert_eq!(w.label(65.0, 65.0, 20.0), 0b10);
    // The inset follows the outline: 3 m from the inner corner's edges is not 4 m.
    assert_eq!(w.label_inset(7.0, 13.0, 20.0, 2.5, 0b01), 0b01);
    assert_eq!(w.label_inset(7.0, 13.0, 20.0, 3.5, 0b01), 0);
    // The prism: clearance to its notch, and inside it.
    let c = w.obstacle_clearance_m(55.0, 15.0, 20.0);
    assert!((c - 5.0).abs() < 1e-4, "{c}");
    assert!(w.obstacle_clearance_m(45.0, 5.0, 20.0) < 0.0);
    assert!(w.obstacle_clearance_m(45.0, 5.0, 5.0) > 4.9, "above it");
    assert!(matches!(w.obstacle(0), Some(Obstacle::Prism { .. })));
    // A keep-out step along the notch, clear of the outline by 2 m, is near at a
    // 3 m margin and not at 1 m.
    let (a, b) = (at(52.0, 12.0, 20.0), at(58.0, 12.0, 20.0));
    assert_eq!(w.areas_near(&a, &b, 1.0, 0b01), 0);
    let (a, b) = (at(12.0, 12.0, 20.0), at(18.0, 12.0, 20.0));
    assert_eq!(w.areas_near(&a, &b, 1.0, 0b01), 0);
    assert_eq!(w.areas_near(&a, &b, 3.0, 0b01), 0b01);
}

#[test]
fn corrupted_polygons_are_rejected_naming_the_field() {
    let mut buf = [0u8; 1024];
    let n = polygon_world(&mut buf);
    // Tail: area counts (2), obstacle count (1), then 12 vertices (96 B).
    let (area_n_at, obst_n_at, xy_at) = (n - 99, n - 97, n - 96);
    let field = |b: &[u8]| World::decode(b).err().map(|e| e.field);
    let mut bad = buf;
    bad[area_n_at] = 2;
    assert_eq!(field(&bad[..n]), Some("areas.polygon_n"), "two vertices");
    let mut bad = buf;
    bad[obst_n_at] = 0;
    assert!(
        World::decode(&bad[..n]).is_err(),
        "a prism without its footprint"
    );
    let mut bad = buf;
    bad[area_n_at + 1] = 3;
    assert!(
        World::decode(&bad[..n]).is_err(),
        "a box area that claims vertices"
    );
    // Vertex 1 of the area's L moved onto vertex 4's far side: the outline crosses.
    let mut bad = buf;
    bad[xy_at + 8..xy_at + 12].copy_from_slice(&5.0f32.to_le_bytes());
    bad[xy_at + 12..xy_at + 16].copy_from_slice(&25.0f32.to_le_bytes());
    assert_eq!(
        field(&bad[..n]),
        Some("areas.polygon"),
        "not simple, or off its box"
    );
    // A vertex outside the record's box.
    let mut bad = buf;
    bad[xy_at..xy_at + 4].copy_from_slice(&(-1.0f32).to_le_bytes());
    assert_eq!(field(&bad[..n]), Some("areas.polygon"));
    // Every byte flip of the polygon tail decodes or is rejected; none panics.
    for i in area_n_at..n {
        for bit in 0..8 {
            let mut bad = buf;
            bad[i] ^= 1 << bit;
            let _ = World::decode(&bad[..n]);
        }
    }
}

#[test]
fn dwell_times_round_trip_and_a_corrupted_one_is_rejected_naming_the_field() {
    let areas = [
        AreaBox {
            dwell_s: 90.0,
            ..AreaBox::new([0.0, 0.0, 0.0], [20.0, 20.0, 50.0])
        },
        AreaBox::new([30.0, 0.0, 0.0], [40.0, 10.0, 50.0]),
    ];
    let mut buf = [0u8; 1024];
    let n = emit(
        &WorldParts {
            areas: &areas,
            ..parts()
        },
        &mut buf,
    );
    let w = World::decode(&buf[..n]).unwrap();
    assert_eq!(w.area(0).map(|a| a.dwell_s), Some(90.0));
    assert_eq!(TaskAreas::dwell_areas(&w), 0b01);
    assert_eq!(
        w.area(0).map(|a| a.dwell_site()),
        Some(([10.0, 10.0], 10.0))
    );
    // The dwell times follow the deadlines: find area 0's 90.0 after them.
    let at = (0..n - 4)
        .rev()
        .find(|&i| buf[i..i + 4] == 90.0f32.to_le_bytes())
        .unwrap();
    for bad_s in [-1.0f32, f32::NAN, 1.0e6] {
        let mut bad = buf;
        bad[at..at + 4].copy_from_slice(&bad_s.to_le_bytes());
        let e = World::decode(&bad[..n]).unwrap_err();
        assert_eq!(
            (e.field, e.index),
            ("areas.dwell_s", Some(0)),
            "{bad_s}: {e}"
        );
    }
}

#[test]
fn a_survey_decodes_with_its_pattern_and_bad_ones_are_rejected_naming_the_field() {
    let survey = |spacing_m: f32, dwell_s: f32| {
        [AreaBox {
            survey_spacing_m: spacing_m,
            survey_heading_rad: 0.0,
            dwell_s,
            ..AreaBox::new([0.0, 0.0, 0.0], [20.0, 20.0, 50.0])
        }]
    };
    let decode = |areas: &[AreaBox], buf: &mut [u8]| {
        let n = emit(&WorldParts { areas, ..parts() }, buf);
        World::decode(&buf[..n]).map(|w| {
            (
                TaskAreas::survey_areas(&w),
                TaskAreas::survey_waypoints(&w, 0),
                TaskAreas::survey_waypoint(&w, 0, lanes::Entry::ALL[0], 0),
            )
        })
    };
    let mut buf = [0u8; 1024];
    // 20 m wide at 5 m: 4 lanes along north, the first 2.5 m in from x = 0.
    assert_eq!(
        decode(&survey(5.0, 0.0), &mut buf),
        Ok((1, 8, Some([2.5, 0.0])))
    );
    let field = |r: Result<_, DecodeError>| r.err().map(|e| (e.field, e.index));
    assert_eq!(
        field(decode(&survey(-1.0, 0.0), &mut buf)),
        Some(("areas.survey_spacing_m", Some(0)))
    );
    assert_eq!(
        field(decode(&survey(5.0, 30.0), &mut buf)),
        Some(("areas.survey_spacing_m", Some(0))),
        "a dwell and a survey on one area"
    );
    assert_eq!(
        field(decode(&survey(0.1, 0.0), &mut buf)),
        Some(("areas.survey_spacing_m", Some(0))),
        "200 lanes do not fit"
    );
}
