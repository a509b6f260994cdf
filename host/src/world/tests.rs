use super::*;
use crate::mission::{CurrentsSpec, SeafloorSpec};
use auvplan_core::world::box_contains;

const MISSION: &str = include_str!("../../../missions/test-worlds/peaks-gyres-2km.toml");

fn mission() -> Mission {
    toml::from_str(MISSION).unwrap()
}

fn build(m: &Mission) -> WorldData {
    WorldData::from_mission(m).unwrap()
}

fn err_path(m: &Mission) -> String {
    WorldData::from_mission(m).unwrap_err().path
}

#[test]
fn peaks_span_the_relief_around_the_mean_and_are_seeded() {
    let m = mission();
    let w = build(&m);
    let g = &w.seafloor;
    assert_eq!((g.nx, g.ny), (101, 101));
    assert!((g.dx_m - 20.0).abs() < 1e-4);
    let lo = g.values.iter().copied().fold(f32::INFINITY, f32::min);
    let hi = g.values.iter().copied().fold(f32::NEG_INFINITY, f32::max);
    assert!((hi - lo - 60.0).abs() < 1e-3, "span {}", hi - lo);
    assert!((lo - 120.0).abs() < 1e-3 && (hi - 180.0).abs() < 1e-3);
    assert_eq!(w.seafloor_uncertainty_m, 2.0);
    // Same seed, same bytes; another seed, another floor.
    assert_eq!(build(&m).world_section(), w.world_section());
    let mut m2 = m.clone();
    if let Some(SeafloorSpec::Peaks { seed, .. }) = m2.world.as_mut().map(|w| &mut w.seafloor) {
        *seed = 8;
    }
    assert_ne!(build(&m2).seafloor.values, w.seafloor.values);
}

#[test]
fn peaks_are_clamped_to_the_world_depth_range() {
    let mut m = mission();
    let ws = m.world.as_mut().unwrap();
    ws.seafloor = SeafloorSpec::Peaks {
        seed: 1,
        mean_depth: 240.0,
        relief: 100.0,
        features: 10,
        uncertainty: 0.0,
        resolution: Some(50.0),
    };
    let w = build(&m);
    assert_eq!((w.seafloor.nx, w.seafloor.ny), (41, 41));
    assert!(w.seafloor.values.iter().all(|d| (0.0..=250.0).contains(d)));
    assert!(w.seafloor.values.contains(&250.0));
}

#[test]
fn seafloor_query_is_exact_at_nodes_and_bilinear_between() {
    let w = build(&mission());
    let c = w.compile().unwrap();
    let v = c.world().unwrap();
    let g = &w.seafloor;
    let node = |i: usize, j: usize| g.values[j * g.nx as usize + i];
    for (i, j) in [(0, 0), (100, 100), (37, 61), (5, 99)] {
        let (x, y) = (i as f32 * g.dx_m, j as f32 * g.dy_m);
        assert_eq!(v.seafloor_depth_m(x, y), node(i, j));
    }
    let (i, j, fx, fy) = (40usize, 70usize, 0.3f32, 0.8f32);
    let x = (i as f32 + fx) * g.dx_m;
    let y = (j as f32 + fy) * g.dy_m;
    let r0 = node(i, j) + (node(i + 1, j) - node(i, j)) * fx;
    let r1 = node(i, j + 1) + (node(i + 1, j + 1) - node(i, j + 1)) * fx;
    let want = r0 + (r1 - r0) * fy;
    assert!((v.seafloor_depth_m(x, y) - want).abs() < 1e-3);
}

#[test]
fn gyres_are_divergence_free() {
    let b = Bounds {
        x_m: [0.0, 2000.0],
        y_m: [0.0, 2000.0],
        depth_m: [0.0, 250.0],
    };
    let f = gyres_eddies(&b, 3, 4, 12.0 * 3600.0);
    let h = 0.5;
    for (x, y, t) in [
        (500.0, 700.0, 0.0),
        (1500.0, 1200.0, 9000.0),
        (10.0, 1990.0, 30000.0),
    ] {
        let du = (f.velocity(x + h, y, 0.0, t)[0] - f.velocity(x - h, y, 0.0, t)[0]) / (2.0 * h);
        let dv = (f.velocity(x, y + h, 0.0, t)[1] - f.velocity(x, y - h, 0.0, t)[1]) / (2.0 * h);
        let scale = f.velocity(x, y, 0.0, t)[0].abs() + f.velocity(x, y, 0.0, t)[1].abs();
        assert!((du + dv).abs() < 1e-6 * (1.0 + scale), "div {}", du + dv);
    }
    // Also the tabulated field, by central differences over the grid nodes, is small
    // compared to the velocity gradients themselves.
    let w = build(&mission());
    let c = &w.currents;
    let (nx, ny) = (c.nx as usize, c.ny as usize);
    let (cu, cv) = (c.u_mps(), c.v_mps());
    let at = |a: &[f32], i: usize, j: usize| a[j * nx + i];
    let (mut div, mut grad) = (0.0f64, 0.0f64);
    for j in 1..ny - 1 {
        for i in 1..nx - 1 {
            let dudx = f64::from(at(&cu, i + 1, j) - at(&cu, i - 1, j)) / (2.0 * f64::from(c.dx_m));
            let dvdy = f64::from(at(&cv, i, j + 1) - at(&cv, i, j - 1)) / (2.0 * f64::from(c.dy_m));
            div += (dudx + dvdy).abs();
            grad += dudx.abs() + dvdy.abs();
        }
    }
    assert!(div < 0.05 * grad, "div {div} vs grad {grad}");
}

#[test]
fn gyres_respect_max_speed_vary_in_time_and_decay_with_depth() {
    let w = build(&mission());
    let c = &w.currents;
    // max_speed 0.5: the grid rule's reference speed.
    assert_eq!(c.depths_m.len(), GYRE_GRID.depth_levels);
    assert_eq!(c.times_s.len(), GYRE_GRID.slices_per_period + 1);
    assert_eq!(*c.times_s.last().unwrap(), 12.0 * 3600.0);
    assert_eq!(c.scale_mps, 0.001);
    // The nodes are fitted to the interpolation (see `tabulate`): near the fastest
    // point they sit a little above the field, by under the interpolation error.
    let fastest = c.max_node_speed_mps();
    assert!(fastest <= 0.52 && fastest > 0.49, "fastest {fastest}");
    let cw = w.compile().unwrap();
    let v = cw.world().unwrap();
    let mut x: u64 = 1;
    let mut surface = 0.0f32;
    let mut deep = 0.0f32;
    let mut changed = 0.0f32;
    for _ in 0..2000 {
        x = x
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        let r = |k: u32| ((x >> k) & 0xffff) as f32 / 65535.0;
        let (px, py, pt) = (r(0) * 2000.0, r(16) * 2000.0, r(32) * 43200.0);
        let s = v.current_mps(px, py, 10.0, pt);
        let d = v.current_mps(px, py, 240.0, pt);
        let later = v.current_mps(px, py, 10.0, pt + 10800.0);
        assert!(s[0].hypot(s[1]) <= 0.52);
        surface += s[0].hypot(s[1]);
        deep += d[0].hypot(d[1]);
        changed += (s[0] - later[0]).hypot(s[1] - later[1]);
    }
    assert!(deep < 0.3 * surface, "deep {deep} surface {surface}");
    assert!(
        changed > 0.1 * surface,
        "time variation {changed} vs {surface}"
    );
}

#[test]
fn uniform_and_none_currents() {
    let mut m = mission();
    m.world.as_mut().unwrap().currents = CurrentsSpec::Uniform {
        velocity: [0.2, -0.1],
    };
    let c = build(&m).compile().unwrap();
    let v = c.world().unwrap();
    assert_eq!(v.current_mps(3.0, 1e4, 77.0, -5.0), [0.2, -0.1]);
    m.world.as_mut().unwrap().currents = CurrentsSpec::None;
    let c = build(&m).compile().unwrap();
    assert_eq!(
        c.world().unwrap().current_mps(1.0, 2.0, 3.0, 4.0),
        [0.0, 0.0]
    );
}

#[test]
fn round_trip_gives_the_same_queries() {
    let w = build(&mission());
    let bytes = w.world_section();
    let v = World::decode(&bytes).unwrap();
    assert_eq!(v.bounds(), w.bounds);
    assert_eq!(v.num_obstacles(), 2);
    assert_eq!(v.obstacles().collect::<Vec<_>>(), w.obstacles);
    assert_eq!(v.areas().collect::<Vec<_>>(), w.areas);
    assert_eq!(w.area_names, ["a1", "a2", "a3"]);
    let c = &w.currents;
    let plane = c.nx as usize * c.ny as usize;
    let (nx, ny, nz, nt) = (
        c.nx as usize,
        c.ny as usize,
        c.depths_m.len(),
        c.times_s.len(),
    );
    let (cu, cv) = (c.u_mps(), c.v_mps());
    for (t, k, j, i) in [
        (0usize, 0usize, 0usize, 0usize),
        (nt / 2, nz / 2, ny / 3, nx / 2),
        (nt - 1, nz - 1, ny - 1, nx - 1),
    ] {
        let idx = (t * nz + k) * plane + j * c.nx as usize + i;
        let got = v.current_mps(
            i as f32 * c.dx_m,
            j as f32 * c.dy_m,
            c.depths_m[k],
            c.times_s[t],
        );
        assert!((got[0] - cu[idx]).abs() < 1e-6);
        assert!((got[1] - cv[idx]).abs() < 1e-6);
    }
    // Labels: the host's closed-box test agrees with the core's label bits.
    for p in [
        [100.0, 1500.0, 0.0],
        [250.0, 1650.0, 250.0],
        [1700.0, 1800.0, 10.0],
        [5.0, 5.0, 5.0],
    ] {
        let want = w
            .areas
            .iter()
            .enumerate()
            .filter(|(_, a)| box_contains(a.min_m, a.max_m, p))
            .fold(0u64, |l, (i, _)| l | 1 << i);
        assert_eq!(v.label(p[0], p[1], p[2]), want);
    }
    assert!(v.label(100.0, 1500.0, 0.0) == 1 && v.label(1700.0, 1800.0, 10.0) == 2);
    assert!((v.obstacle_clearance_m(800.0, 900.0, 200.0) - 20.0).abs() < 1e-3);
}

#[test]
fn bad_world_values_name_the_field() {
    type Case = (&'static str, fn(&mut Mission));
    let cases: [Case; 14] = [
        ("world.x", |m| m.world.as_mut().unwrap().x = [5.0, 5.0]),
        ("world.y[1]", |m| m.world.as_mut().unwrap().y[1] = f64::NAN),
        ("world.depth[0]", |m| {
            m.world.as_mut().unwrap().depth[0] = -1.0
        }),
        ("world.obstacles[0].radius", |m| {
            m.world.as_mut().unwrap().obstacles[0] = ObstacleSpec::Sphere {
                center: [1.0, 1.0, 1.0],
                radius: 0.0,
            }
        }),
        ("world.obstacles[1].max[1]", |m| {
            m.world.as_mut().unwrap().obstacles[1] = ObstacleSpec::Box {
                min: [0.0, 10.0, 0.0],
                max: [1.0, 5.0, 1.0],
            }
        }),
        ("world.obstacles", |m| {
            let o = m.world.as_ref().unwrap().obstacles[0].clone();
            m.world.as_mut().unwrap().obstacles = vec![o; 65];
        }),
        ("areas.a2.max[2]", |m| {
            m.areas.get_mut("a2").unwrap().max[2] = -1.0
        }),
        ("areas.a1.min[0]", |m| {
            m.areas.get_mut("a1").unwrap().min[0] = f64::INFINITY
        }),
        ("world.currents.max_speed", |m| set_gyres(m, 0.0, 12.0)),
        ("world.currents.period_h", |m| set_gyres(m, 0.5, f64::NAN)),
        ("world.currents.velocity[1]", |m| {
            m.world.as_mut().unwrap().currents = CurrentsSpec::Uniform {
                velocity: [0.0, 1e3],
            }
        }),
        // A data file that cannot be read (here: no origin, and no such file).
        ("world.currents.file", |m| {
            m.world.as_mut().unwrap().currents = CurrentsSpec::Hycom {
                file: "x.nc".into(),
            }
        }),
        ("world.seafloor.file", |m| {
            m.world.as_mut().unwrap().seafloor = SeafloorSpec::Gebco {
                file: "x.nc".into(),
                uncertainty: 0.0,
            }
        }),
        ("world.seafloor.relief", |m| {
            if let SeafloorSpec::Peaks { relief, .. } = &mut m.world.as_mut().unwrap().seafloor {
                *relief = -3.0;
            }
        }),
    ];
    for (path, corrupt) in cases {
        let mut m = mission();
        corrupt(&mut m);
        assert_eq!(err_path(&m), path);
    }
    let mut m = mission();
    m.world = None;
    assert_eq!(err_path(&m), "world");
}

fn set_gyres(m: &mut Mission, max_speed: f64, period_h: f64) {
    m.world.as_mut().unwrap().currents = CurrentsSpec::Gyres {
        seed: 1,
        max_speed,
        period_h,
        count: None,
        duration_h: None,
    };
}

#[test]
fn vehicle_params_convert_degrees_and_round_trip() {
    let m = mission();
    let p = vehicle_params(m.vehicle.as_ref().unwrap()).unwrap();
    assert!((p.max_turn_rate_rad_s - 12f32.to_radians()).abs() < 1e-7);
    assert!((p.start.heading_rad - 45f32.to_radians()).abs() < 1e-7);
    assert_eq!(p.recovery_m, Some([60.0, 60.0]));
    assert_eq!(p.endurance_s, Some(14400.0));
    let bytes = vehicle_section(&p);
    assert_eq!(VehicleParams::decode(&bytes), Ok(p));
    let mut v = m.vehicle.clone().unwrap();
    v.start.heading = -90.0;
    let q = vehicle_params(&v).unwrap();
    assert!((q.start.heading_rad - 270f32.to_radians()).abs() < 1e-5);
}

#[test]
fn bad_vehicle_values_name_the_field() {
    type Case = (&'static str, fn(&mut VehicleSpec));
    let cases: [Case; 8] = [
        ("vehicle.cruise_speed", |v| v.cruise_speed = 3.0),
        ("vehicle.max_speed", |v| v.max_speed = 0.0),
        ("vehicle.altitude", |v| v.altitude = [30.0, 5.0]),
        ("vehicle.dt", |v| v.dt = 20.0),
        ("vehicle.max_turn_rate", |v| v.max_turn_rate = f64::NAN),
        ("vehicle.start.speed", |v| v.start.speed = 5.0),
        ("vehicle.start.depth", |v| v.start.depth = -1.0),
        ("vehicle.max_speed", |v| v.max_speed = 80.0),
    ];
    for (path, corrupt) in cases {
        let mut v = mission().vehicle.unwrap();
        v.cruise_speed = v.cruise_speed.min(v.max_speed);
        corrupt(&mut v);
        if path == "vehicle.max_speed" && v.max_speed > 1.0 {
            v.cruise_speed = 1.0;
        }
        assert_eq!(vehicle_params(&v).unwrap_err().path, path);
    }
}

#[test]
fn two_km_peaks_gyres_section_fits_the_core() {
    let w = build(&mission());
    let bytes = w.world_section();
    assert!(bytes.len() < auvplan_core::capacity::MAX_TABLES_BYTES);
    assert!(w.compile().is_ok());
}

/// Largest |tabulated - analytic| current (m/s, vector difference) of the `gyres`
/// spec of `w` tabulated on `grid`, over `n` seeded random (x, y, depth, t) points of
/// the workspace and the tabulated times. The tabulated side is the core's
/// `World::current_mps` on the emitted, quantised section.
fn gyre_tabulation_error(
    w: &WorldData,
    spec: &CurrentsSpec,
    grid: Option<&GyreGrid>,
    n: usize,
    seed: u64,
) -> f64 {
    let (field, data) = gyre_tabulation(&w.bounds, spec, grid).unwrap();
    field_error(w, &field, data, n, seed)
}

/// Largest |`data` interpolated by the core - `field`| over `n` seeded random points.
fn field_error(w: &WorldData, field: &GyreField, data: CurrentData, n: usize, seed: u64) -> f64 {
    use rand_core::SeedableRng;
    let t_end = f64::from(*data.times_s.last().unwrap());
    let mut w = w.clone();
    w.currents = data;
    let cw = w.compile().unwrap();
    let v = cw.world().unwrap();
    let b = w.bounds;
    let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(seed);
    let mut unit = || super::seafloor::unit(&mut rng);
    let lerp = |r: [f32; 2], u: f64| f64::from(r[0]) + (f64::from(r[1]) - f64::from(r[0])) * u;
    let mut worst = 0.0f64;
    for _ in 0..n {
        let (x, y) = (lerp(b.x_m, unit()), lerp(b.y_m, unit()));
        let (d, t) = (lerp(b.depth_m, unit()), t_end * unit());
        let want = field.velocity(x, y, d, t);
        let got = v.current_mps(x as f32, y as f32, d as f32, t as f32);
        let e = (f64::from(got[0]) - want[0]).hypot(f64::from(got[1]) - want[1]);
        worst = worst.max(e);
    }
    worst
}

/// The tabulation before quantised, compact currents (format 1): the field sampled at
/// the nodes of about 40 a side (2 km: 41 x 41 at 50 m), 4 evenly spaced depth levels,
/// 12 slices a period, stored here at 2e-5 m/s so that only its interpolation errs.
fn old_tabulation(w: &WorldData, field: &GyreField) -> CurrentData {
    use auvplan_core::capacity::MAX_CURRENT_SAMPLES;
    let b = &w.bounds;
    let nt = 13;
    let ex = f64::from(b.x_m[1] - b.x_m[0]).max(f64::from(b.y_m[1] - b.y_m[0]));
    let (nx, ny, dx, dy) = super::seafloor::cover(b, ex / 40.0, MAX_CURRENT_SAMPLES / (4 * nt));
    let (d0, d1) = (f64::from(b.depth_m[0]), f64::from(b.depth_m[1]));
    let depths: Vec<f64> = (0..4).map(|k| d0 + (d1 - d0) * k as f64 / 3.0).collect();
    let times: Vec<f64> = (0..nt).map(|t| t as f64 * 3600.0).collect();
    let (mut u, mut v) = (vec![], vec![]);
    for &t in &times {
        for &z in &depths {
            for j in 0..ny as usize {
                for i in 0..nx as usize {
                    let x = f64::from(b.x_m[0]) + i as f64 * dx;
                    let y = f64::from(b.y_m[0]) + j as f64 * dy;
                    let [a, c] = field.velocity(x, y, z, t);
                    u.push((a / 2e-5).round() as i16);
                    v.push((c / 2e-5).round() as i16);
                }
            }
        }
    }
    CurrentData {
        nx,
        ny,
        x0_m: b.x_m[0],
        y0_m: b.y_m[0],
        dx_m: dx as f32,
        dy_m: dy as f32,
        depths_m: depths.iter().map(|&d| d as f32).collect(),
        times_s: times.iter().map(|&t| t as f32).collect(),
        scale_mps: 2e-5,
        u_raw: u,
        v_raw: v,
    }
}

fn gyre_missions() -> Vec<(String, Mission)> {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../missions");
    [
        "starter",
        "coverage-5",
        "coverage-10",
        "ordered-10",
        "coverage-1",
    ]
    .iter()
    .map(|n| {
        let m = crate::mission::load_mission(&dir.join(format!("{n}.toml"))).unwrap();
        (n.to_string(), m)
    })
    .collect()
}

#[test]
fn gyres_tabulation_error_is_within_2_cm_s() {
    let mut cases: Vec<(String, WorldData, CurrentsSpec)> = gyre_missions()
        .into_iter()
        .map(|(n, m)| {
            let spec = m.world.as_ref().unwrap().currents.clone();
            (n, build(&m), spec)
        })
        .collect();
    // And random seeds, bounds, speeds and periods.
    for s in 0..4u64 {
        let mut m = mission();
        let w = m.world.as_mut().unwrap();
        let side = [600.0, 2000.0, 5000.0, 1200.0][s as usize];
        w.x = [-100.0, -100.0 + side];
        w.y = [50.0, 50.0 + side * [1.0, 0.6, 1.3, 2.0][s as usize]];
        w.depth = [0.0, [100.0, 250.0, 400.0, 60.0][s as usize]];
        w.currents = CurrentsSpec::Gyres {
            seed: 100 + s,
            max_speed: [0.5, 1.0, 0.3, 0.8][s as usize],
            period_h: [12.0, 6.0, 24.0, 12.4][s as usize],
            count: Some([4, 6, 3, 8][s as usize]),
            duration_h: Some([12.0, 9.0, 24.0, 30.0][s as usize]),
        };
        let spec = w.currents.clone();
        cases.push((format!("random-{s}"), build(&m), spec));
    }
    for (name, w, spec) in &cases {
        let e = gyre_tabulation_error(w, spec, None, 4000, 7);
        let c = &w.currents;
        let mut line = format!(
            "{name}: {} x {} x {} x {} nodes, max error {e:.4} m/s",
            c.nx,
            c.ny,
            c.depths_m.len(),
            c.times_s.len()
        );
        if !name.starts_with("random") {
            // For comparison, the format-1 grid (12 h periods only).
            let (field, _) = gyre_tabulation(&w.bounds, spec, None).unwrap();
            let old = old_tabulation(w, &field);
            let dims = (old.nx, old.ny);
            let e_old = field_error(w, &field, old, 4000, 7);
            line += &format!("; old {} x {} x 4 x 13: {e_old:.4} m/s", dims.0, dims.1);
        }
        eprintln!("{line}");
        assert!(e <= 0.02, "{name}: {e} m/s");
    }
}

/// The error of candidate grids, for choosing [`GYRE_GRID`]:
/// `cargo test -p auvplan --lib gyre_grid_candidates -- --ignored --nocapture`.
#[test]
#[ignore]
fn gyre_grid_candidates() {
    let reference = GyreGrid {
        nodes_per_sigma: 0.0,
        depth_levels: 4,
        slices_per_period: 12,
    };
    for (name, m) in gyre_missions() {
        let w = build(&m);
        let spec = m.world.as_ref().unwrap().currents.clone();
        for (nps, nz, sl) in [
            (2.0, 4, 12),
            (2.0, 4, 8),
            (2.0, 4, 10),
            (2.0, 3, 12),
            (1.75, 4, 12),
            (2.5, 4, 8),
            (2.5, 3, 8),
            (3.0, 3, 8),
            (3.0, 4, 6),
        ] {
            let g = if nps == 0.0 {
                // The old, capacity-filling grid: about the reference's spacing.
                GyreGrid {
                    nodes_per_sigma: w.currents.nx as f64,
                    ..reference
                }
            } else {
                GyreGrid {
                    nodes_per_sigma: nps,
                    depth_levels: nz,
                    slices_per_period: sl,
                }
            };
            let g = if nps == 0.0 {
                let (f, _) = gyre_tabulation(&w.bounds, &spec, None).unwrap();
                let ext = f64::from(w.bounds.x_m[1] - w.bounds.x_m[0]);
                GyreGrid {
                    nodes_per_sigma: f.sigma_min_m() / (ext / 70.0),
                    ..g
                }
            } else {
                g
            };
            let (_, d) = gyre_tabulation(&w.bounds, &spec, Some(&g)).unwrap();
            let e = gyre_tabulation_error(&w, &spec, Some(&g), 4000, 7);
            eprintln!(
                "{name} {nps} {nz} {sl}: {} x {} x {} x {} = {} samples, max error {e:.4}",
                d.nx,
                d.ny,
                d.depths_m.len(),
                d.times_s.len(),
                d.u_raw.len()
            );
        }
    }
}
