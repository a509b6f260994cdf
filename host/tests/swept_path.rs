//! The swept path keeps its clearance: every accepted plan's straight segments between
//! consecutive states stay `clearance` from every obstacle. The check here is written
//! from geometry in f64, independently of the core's segment tests: the signed distance
//! to a sphere or a box is convex in the point, so along a segment it is a convex
//! function of the parameter, minimised by ternary search to far below f32 rounding.
//! A polygon prism (possibly concave) is not convex: its segment minimum is found by
//! dense sampling, then refined by ternary search around the best sample.

mod plan_common;

use auvplan::mission::{Mission, ObstacleSpec};
use auvplan::plan::{build_tables, plan_tables};
use auvplan_core::planner::{PlanStep, PlannerStatus};
use proptest::prelude::*;

#[derive(Debug, Clone, Copy)]
enum Shape {
    Sphere {
        c: [f64; 3],
        r: f64,
    },
    Box {
        lo: [f64; 3],
        hi: [f64; 3],
    },
    Prism {
        poly: [[f64; 2]; 8],
        n: usize,
        depth: [f64; 2],
    },
}

fn signed_distance(s: &Shape, p: [f64; 3]) -> f64 {
    match *s {
        Shape::Sphere { c, r } => {
            ((p[0] - c[0]).powi(2) + (p[1] - c[1]).powi(2) + (p[2] - c[2]).powi(2)).sqrt() - r
        }
        Shape::Box { lo, hi } => {
            let e: Vec<f64> = (0..3).map(|k| (lo[k] - p[k]).max(p[k] - hi[k])).collect();
            let out: f64 = e.iter().map(|v| v.max(0.0).powi(2)).sum::<f64>().sqrt();
            if out > 0.0 {
                out
            } else {
                e.iter().copied().fold(f64::NEG_INFINITY, f64::max)
            }
        }
        Shape::Prism { poly, n, depth } => {
            let dxy = plan_common::polygon_signed_distance(&poly[..n], [p[0], p[1]]);
            let dz = (depth[0] - p[2]).max(p[2] - depth[1]);
            if dxy <= 0.0 && dz <= 0.0 {
                dxy.max(dz)
            } else {
                (dxy.max(0.0).powi(2) + dz.max(0.0).powi(2)).sqrt()
            }
        }
    }
}

/// Least signed distance from the segment a -> b to the shape.
fn segment_min(s: &Shape, a: [f64; 3], b: [f64; 3]) -> f64 {
    let at = |t: f64| signed_distance(s, [0, 1, 2].map(|k| a[k] + (b[k] - a[k]) * t));
    let (mut lo, mut hi) = (0.0f64, 1.0f64);
    if matches!(s, Shape::Prism { .. }) {
        const N: usize = 4000;
        let best = (0..=N)
            .min_by(|&i, &j| at(i as f64 / N as f64).total_cmp(&at(j as f64 / N as f64)))
            .unwrap_or(0);
        lo = (best.saturating_sub(1)) as f64 / N as f64;
        hi = ((best + 1).min(N)) as f64 / N as f64;
    }
    for _ in 0..200 {
        let m1 = lo + (hi - lo) / 3.0;
        let m2 = hi - (hi - lo) / 3.0;
        if at(m1) <= at(m2) {
            hi = m2;
        } else {
            lo = m1;
        }
    }
    at(0.5 * (lo + hi)).min(at(0.0)).min(at(1.0))
}

fn pos(s: &PlanStep) -> [f64; 3] {
    [
        s.state.x_m as f64,
        s.state.y_m as f64,
        s.state.depth_m as f64,
    ]
}

/// The least clearance of the plan's swept path over `shapes`.
fn swept_clearance(steps: &[PlanStep], shapes: &[Shape]) -> f64 {
    steps
        .windows(2)
        .flat_map(|w| {
            shapes
                .iter()
                .map(|o| segment_min(o, pos(&w[0]), pos(&w[1])))
        })
        .fold(f64::INFINITY, f64::min)
}

fn shapes_of(m: &Mission) -> Vec<Shape> {
    m.world
        .as_ref()
        .unwrap()
        .obstacles
        .iter()
        .map(|o| match *o {
            ObstacleSpec::Sphere { center, radius } => Shape::Sphere {
                c: center,
                r: radius,
            },
            ObstacleSpec::Box { min, max } => Shape::Box { lo: min, hi: max },
            ObstacleSpec::Prism { ref polygon, depth } => {
                let mut poly = [[0.0; 2]; 8];
                poly[..polygon.len()].copy_from_slice(polygon);
                Shape::Prism {
                    poly,
                    n: polygon.len(),
                    depth,
                }
            }
        })
        .collect()
}

fn lcg(s: &mut u64) -> f64 {
    *s = s
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    (*s >> 11) as f64 / (1u64 << 53) as f64
}

/// A random 120 m world: flat seafloor at 40 m, `polygons` star-shaped prisms, then
/// boxes (up to six; some not full depth) and three spheres, nine obstacles in all,
/// two 10 m areas clear of them, start in the south-west corner.
fn random_world(seed: u64, clearance: f64, polygons: usize) -> (Mission, Vec<Shape>) {
    let mut s = seed ^ 0x5eed;
    let mut shapes = Vec::new();
    let mut obs = String::new();
    for _ in 0..polygons {
        // A star-shaped outline of 5 to 8 vertices about (x, y), concave where the
        // radii alternate: simple by construction (angles increase).
        let (x, y) = (25.0 + lcg(&mut s) * 70.0, 25.0 + lcg(&mut s) * 70.0);
        let n = 5 + (lcg(&mut s) * 4.0) as usize;
        let pts: Vec<String> = (0..n)
            .map(|k| {
                let ang = (k as f64 + 0.3 * lcg(&mut s)) / n as f64 * std::f64::consts::TAU;
                let r = 4.0 + lcg(&mut s) * 10.0;
                format!("[{:.3}, {:.3}]", x + r * ang.cos(), y + r * ang.sin())
            })
            .collect();
        let top = if lcg(&mut s) < 0.5 {
            0.0
        } else {
            10.0 + lcg(&mut s) * 15.0
        };
        obs += &format!(
            "[[world.obstacles]]\npolygon = [{}]\ndepth = [{top:.3}, 40.0]\n",
            pts.join(", ")
        );
    }
    for i in 0..9usize.saturating_sub(polygons) {
        let (x, y) = (20.0 + lcg(&mut s) * 80.0, 20.0 + lcg(&mut s) * 80.0);
        if i < 6 {
            let (w, h) = (5.0 + lcg(&mut s) * 20.0, 5.0 + lcg(&mut s) * 20.0);
            let top = if lcg(&mut s) < 0.5 {
                0.0
            } else {
                10.0 + lcg(&mut s) * 15.0
            };
            let lo = [x, y, top];
            let hi = [x + w, y + h, 40.0];
            obs += &format!(
                "[[world.obstacles]]\nmin = [{:.3}, {:.3}, {:.3}]\nmax = [{:.3}, {:.3}, {:.3}]\n",
                lo[0], lo[1], lo[2], hi[0], hi[1], hi[2]
            );
        } else {
            let r = 4.0 + lcg(&mut s) * 10.0;
            let d = 10.0 + lcg(&mut s) * 20.0;
            obs += &format!(
                "[[world.obstacles]]\ncenter = [{x:.3}, {y:.3}, {d:.3}]\nradius = {r:.3}\n"
            );
        }
    }
    let m0: Mission = toml::from_str(&format!("{}\n{obs}", base(clearance, ""))).unwrap();
    shapes.extend(shapes_of(&m0));
    // Areas where a vehicle in the band (20-35 m depth) is clear of every shape.
    let mut areas = String::from("[areas]\n");
    let mut placed = 0;
    let mut tries = 0;
    while placed < 2 && tries < 10_000 {
        tries += 1;
        let (x, y) = (lcg(&mut s) * 110.0, lcg(&mut s) * 110.0);
        let clear = shapes.iter().all(|o| {
            // The area's middle far enough that its whole band box is clear (its
            // half-diagonal is under 12 m).
            signed_distance(o, [x + 5.0, y + 5.0, 27.5]) > clearance + 12.0
        });
        if clear && (x > 15.0 || y > 15.0) {
            placed += 1;
            areas += &format!(
                "a{placed} = {{ min = [{x:.3}, {y:.3}, 0.0], max = [{:.3}, {:.3}, 40.0] }}\n",
                x + 10.0,
                y + 10.0
            );
        }
    }
    let m: Mission = toml::from_str(&format!(
        "{}\n{obs}\n{areas}",
        base(clearance, "F a1 & F a2")
    ))
    .unwrap();
    (m, shapes)
}

/// `../../missions/test-worlds/swept-path.toml` with this spec (`F true` when empty) and
/// clearance, as TOML text the random obstacles and areas are appended to.
fn base(clearance: f64, spec: &str) -> String {
    let mut t: toml::Table =
        toml::from_str(include_str!("../../missions/test-worlds/swept-path.toml")).unwrap();
    if !spec.is_empty() {
        t.insert("spec".into(), spec.into());
    }
    let vehicle = t.get_mut("vehicle").and_then(|v| v.as_table_mut()).unwrap();
    vehicle.insert("clearance".into(), clearance.into());
    toml::to_string(&t).unwrap()
}

/// Plans `m` under `seed`; the swept clearance of a solved plan, `None` otherwise.
fn solved_clearance(m: &Mission, shapes: &[Shape], seed: u64) -> Option<f64> {
    let t = build_tables(m, Some(seed)).ok()?;
    let run = plan_tables(&t.bytes, Some(seed), 30.0).unwrap();
    (run.status == PlannerStatus::Solved).then(|| swept_clearance(&run.steps, shapes))
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, max_shrink_iters: 4, ..ProptestConfig::default() })]
    #[test]
    fn accepted_plans_keep_clearance_on_the_swept_path(seed in any::<u64>(), c in 0.0f64..1.5) {
        let clearance = (c * 10.0).round() / 10.0;
        let (m, shapes) = random_world(seed, clearance, 0);
        if m.areas.len() < 2 {
            return Ok(());
        }
        if let Some(got) = solved_clearance(&m, &shapes, seed % 7 + 1) {
            prop_assert!(got >= clearance - 1e-3, "seed {seed}: swept clearance {got} < {clearance}");
        }
    }

    #[test]
    fn accepted_plans_keep_clearance_from_polygon_obstacles(seed in any::<u64>(), c in 0.0f64..1.5) {
        let clearance = (c * 10.0).round() / 10.0;
        let (m, shapes) = random_world(seed, clearance, 4);
        let prisms = shapes.iter().filter(|s| matches!(s, Shape::Prism { .. })).count();
        prop_assert_eq!(prisms, 4);
        if m.areas.len() < 2 {
            return Ok(());
        }
        if let Some(got) = solved_clearance(&m, &shapes, seed % 7 + 1) {
            prop_assert!(got >= clearance - 1e-3, "seed {seed}: swept clearance {got} < {clearance}");
        }
    }
}

/// Not vacuous: most random polygon worlds are solved, and each solved plan keeps its
/// clearance from the true (concave) outlines.
#[test]
fn polygon_worlds_are_solved_and_keep_clearance() {
    let mut solved = 0;
    for seed in 1..=10u64 {
        let (m, shapes) = random_world(seed * 7919, 1.0, 4);
        if m.areas.len() < 2 {
            continue;
        }
        if let Some(got) = solved_clearance(&m, &shapes, seed) {
            solved += 1;
            assert!(got >= 1.0 - 1e-3, "seed {seed}: swept clearance {got} < 1");
        }
    }
    assert!(solved >= 6, "only {solved} of 10 polygon worlds solved");
}

/// The issue's cases: with `clearance = 0` on the OMPL comparison worlds, coverage
/// seed 2 and sequence seeds 1 and 4 had a segment through a box.
#[test]
fn ompl_worlds_keep_clearance_on_the_swept_path() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../missions");
    for name in ["ompl-coverage-10", "ompl-sequence-10"] {
        let text = std::fs::read_to_string(dir.join(format!("{name}.toml"))).unwrap();
        for clearance in [0.0, 1.0] {
            let mut m: Mission = toml::from_str(&text).unwrap();
            m.vehicle.as_mut().unwrap().clearance = clearance;
            let shapes = shapes_of(&m);
            for seed in 1..=5 {
                let got = solved_clearance(&m, &shapes, seed)
                    .unwrap_or_else(|| panic!("{name} seed {seed} clearance {clearance}: no plan"));
                assert!(
                    got >= clearance - 1e-3,
                    "{name} seed {seed}: swept clearance {got} < {clearance}"
                );
            }
        }
    }
}

/// Plans `missions/<name>.toml` with `seed` and returns the mission and its exported
/// route: the start, then the end of every leg the export formats fly. The route must
/// have passed its own check (`route.safe`).
fn exported_route(name: &str, seed: u64) -> (Mission, Vec<[f64; 3]>) {
    use auvplan::export::{PlanFile, legs};
    use auvplan::plan::{decode_tables, plan_json};
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../missions");
    let text = std::fs::read_to_string(dir.join(format!("{name}.toml"))).unwrap();
    let m: Mission = toml::from_str(&text).unwrap();
    let t = build_tables(&m, Some(seed)).unwrap();
    let run = plan_tables(&t.bytes, Some(seed), 30.0).unwrap();
    assert_eq!(run.status, PlannerStatus::Solved, "{name} seed {seed}");
    let d = decode_tables(&t.bytes).unwrap();
    let j = plan_json(&m.name, None, &d, &run, 0.0);
    assert_eq!(
        j["route"]["safe"], true,
        "{name} seed {seed}: {}",
        j["route"]
    );
    let plan: PlanFile = serde_json::from_value(j).unwrap();
    let s0 = &run.steps[0].state;
    let mut route = vec![[s0.x_m as f64, s0.y_m as f64, s0.depth_m as f64]];
    route.extend(legs(&plan).iter().map(|l| [l.x, l.y, l.depth]));
    (m, route)
}

/// The least distance from the route's legs to any of `shapes`.
fn route_clearance(route: &[[f64; 3]], shapes: &[Shape]) -> f64 {
    route
        .windows(2)
        .flat_map(|w| shapes.iter().map(move |o| segment_min(o, w[0], w[1])))
        .fold(f64::INFINITY, f64::min)
}

/// The exported route (start, then every leg the export formats fly) keeps the
/// clearance on the OMPL worlds, where plans pass close to the boxes, and stays above
/// the band's floor (flat seafloor: the depth at the legs' ends bounds it).
#[test]
fn exported_route_keeps_clearance_and_the_band_floor() {
    for name in ["ompl-coverage-10", "ompl-sequence-10"] {
        for seed in 1..=5 {
            let (m, route) = exported_route(name, seed);
            let v = m.vehicle.as_ref().unwrap();
            let floor = 30.0 - v.altitude[0];
            for to in &route[1..] {
                assert!(
                    to[2] <= floor + 1e-3,
                    "{name} seed {seed}: leg below the band"
                );
            }
            let worst = route_clearance(&route, &shapes_of(&m));
            assert!(
                worst >= v.clearance - 1e-3,
                "{name} seed {seed}: exported route within {worst} m of an obstacle"
            );
        }
    }
}

#[test]
fn exports_refuse_a_route_that_failed_its_check() {
    use auvplan::export::{Format, export, parse_plan};
    let text = r#"{"mission": "m", "status": "solved",
        "states": [{"t": 0, "x": 0, "y": 0, "depth": 0}],
        "route": {"safe": false, "problem": "exported leg 3 is unsafe"}}"#;
    let plan = parse_plan(text).unwrap();
    let e = export(&plan, Format::Csv).unwrap_err();
    assert_eq!(e.exit_code, 1);
    assert!(
        e.message.contains("exported leg 3 is unsafe"),
        "{}",
        e.message
    );
}

/// The keep-out corridor (`G !cable`, until-guards on `b` and `c`) solves on seeds
/// 1-5 within 3x the iterations of its twin with the corridor as an obstacle, and
/// its swept path keeps the clearance from the corridor as from an obstacle.
#[test]
fn keep_out_corridor_plans_as_its_obstacle_twin() {
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../missions/keepout-corridor.toml");
    let text = std::fs::read_to_string(path).unwrap();
    let m: Mission = toml::from_str(&text).unwrap();
    let cable = m.areas["cable"].clone();
    let twin_text = text.replace(" & G !cable\"", "\"").replace(
        "[vehicle]",
        "[[world.obstacles]]\nmin = [600.0, 0.0, 0.0]\nmax = [700.0, 1500.0, 100.0]\n[vehicle]",
    );
    let mut twin: Mission = toml::from_str(&twin_text).unwrap();
    twin.areas.shift_remove("cable");
    assert_eq!(twin.spec, "(!b & !c) U (a & (!c U (b & F c)))");
    let clearance = m.vehicle.as_ref().unwrap().clearance;
    let keep_out = [Shape::Box {
        lo: cable.min,
        hi: cable.max,
    }];
    let (mut ours, mut theirs) = (0u64, 0u64);
    for seed in 1..=5 {
        for (mission, sum) in [(&m, &mut ours), (&twin, &mut theirs)] {
            let t = build_tables(mission, Some(seed)).unwrap();
            let run = plan_tables(&t.bytes, Some(seed), 30.0).unwrap();
            assert_eq!(
                run.status,
                PlannerStatus::Solved,
                "{} seed {seed}",
                mission.name
            );
            *sum += u64::from(run.stats.iterations);
            let got = swept_clearance(&run.steps, &keep_out);
            assert!(
                got >= clearance - 1e-3,
                "seed {seed}: {got} m from the corridor"
            );
        }
    }
    assert!(
        ours <= 3 * theirs,
        "{ours} iterations against the twin's {theirs}"
    );
}

/// The exported route of the missions with a keep-out area (start, then every leg the
/// export formats fly) keeps the clearance and the navigation margin from it, measured
/// by this file's own geometry, as it keeps them from obstacles.
#[test]
fn exported_route_keeps_out_of_keep_out_areas() {
    for name in ["keepout-corridor", "pier-inspection"] {
        for seed in 1..=5 {
            let (m, route) = exported_route(name, seed);
            let cable = &m.areas["cable"];
            let keep_out = Shape::Box {
                lo: cable.min,
                hi: cable.max,
            };
            let v = m.vehicle.as_ref().unwrap();
            let worst = route_clearance(&route, &[keep_out]);
            assert!(
                worst >= v.clearance + v.nav_uncertainty - 1e-3,
                "{name} seed {seed}: an exported leg passes {worst} m from the keep-out"
            );
        }
    }
}
