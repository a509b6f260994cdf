//! Regions that straddle an area's faces: every region's `reach` holds every area some
//! point of its grid cells can be in (checked with this file's own rectangle geometry),
//! and missions whose areas only a region's cells (not its point) meet now plan.

use auvplan::mission::Mission;
use auvplan::plan::{build_tables, decode_tables, plan_tables};
use auvplan_core::decomposition::NO_REGION;
use auvplan_core::planner::PlannerStatus;

/// The base mission of `../../missions/test-worlds/straddling-regions.toml` with this case's
/// name, spec, areas (`[areas]` entries), seafloor and planner keys (TOML bodies) and
/// navigation uncertainty.
fn mission(
    name: &str,
    spec: &str,
    areas: &str,
    seafloor: &str,
    planner: &str,
    nav: f64,
) -> Mission {
    let mut m: Mission = toml::from_str(include_str!(
        "../../missions/test-worlds/straddling-regions.toml"
    ))
    .unwrap();
    m.name = name.into();
    m.spec = spec.into();
    m.areas = toml::from_str(areas).unwrap();
    m.world.as_mut().unwrap().seafloor = toml::from_str(seafloor).unwrap();
    m.planner = toml::from_str(planner).unwrap();
    m.vehicle.as_mut().unwrap().nav_uncertainty = nav;
    m
}

fn xorshift(x: &mut u64) -> f64 {
    *x ^= *x << 13;
    *x ^= *x >> 7;
    *x ^= *x << 17;
    (*x >> 11) as f64 / (1u64 << 53) as f64
}

/// For random worlds (peaks seafloor, areas over part of the depth, with and without
/// the navigation margin) and both decompositions: a grid cell whose rectangle meets an
/// area's (shrunk) footprint where the band's depths meet the area's has that area in
/// its region's reach, and every region's label is within its reach.
#[test]
fn reach_holds_every_area_a_cell_meets() {
    let mut rng = 0x9e37_79b9_7f4a_7c15u64;
    let mut straddling = 0;
    for case in 0..12 {
        let mut areas = String::new();
        for i in 0..3 {
            let (x, y) = (
                20.0 + 320.0 * xorshift(&mut rng),
                20.0 + 320.0 * xorshift(&mut rng),
            );
            let (w, h) = (
                8.0 + 50.0 * xorshift(&mut rng),
                8.0 + 50.0 * xorshift(&mut rng),
            );
            let d = 20.0 + 50.0 * xorshift(&mut rng);
            areas += &format!(
                "a{i} = {{ min = [{x}, {y}, {d}], max = [{}, {}, {}] }}\n",
                x + w,
                y + h,
                d + 8.0
            );
        }
        let seafloor = format!(
            "kind = \"peaks\"\nseed = {case}\nmean_depth = 60.0\nrelief = 30.0\nfeatures = 6"
        );
        let planner = if case % 2 == 0 {
            "samples = 150".to_string()
        } else {
            format!("decomposition = \"grid\"\ngrid_cells = {}", 6 + case)
        };
        let nav = if case % 3 == 0 { 0.0 } else { 3.0 };
        let m = mission(
            "reach",
            "F a0 & F a1 & F a2",
            &areas,
            &seafloor,
            &planner,
            nav,
        );
        let t = build_tables(&m, Some(case)).unwrap();
        let d = decode_tables(&t.bytes).unwrap();
        let (dec, world, p) = (&d.dec, &d.world, &d.params);
        for r in 0..dec.num_regions() as u16 {
            let (l, reach) = (dec.label(r).unwrap(), dec.reach(r).unwrap());
            assert_eq!(l & !reach, 0, "case {case} region {r}");
        }
        let g = dec.grid();
        for (c, r) in dec.cells().iter().enumerate() {
            if r == NO_REGION {
                continue;
            }
            let (i, j) = ((c % g.nx as usize) as f64, (c / g.nx as usize) as f64);
            let (x0, y0) = (
                g.x0_m as f64 + i * g.dx_m as f64,
                g.y0_m as f64 + j * g.dy_m as f64,
            );
            let (x1, y1) = (x0 + g.dx_m as f64, y0 + g.dy_m as f64);
            for (k, a) in world.areas().enumerate() {
                let m = if p.visit_areas & (1 << k) != 0 {
                    p.nav_uncertainty_m as f64
                } else {
                    0.0
                };
                let (ox0, ox1) = (x0.max(a.min_m[0] as f64 + m), x1.min(a.max_m[0] as f64 - m));
                let (oy0, oy1) = (y0.max(a.min_m[1] as f64 + m), y1.min(a.max_m[1] as f64 - m));
                if ox0 > ox1 || oy0 > oy1 {
                    continue;
                }
                // Sample the overlap: a point there whose band meets the area's depths.
                let n = 6;
                let meets = (0..=n).any(|u| {
                    (0..=n).any(|v| {
                        let x = ox0 + (ox1 - ox0) * u as f64 / n as f64;
                        let y = oy0 + (oy1 - oy0) * v as f64 / n as f64;
                        let (lo, hi) = world.band_depth_range_m(p, x as f32, y as f32);
                        lo <= hi && lo <= a.max_m[2] && hi >= a.min_m[2]
                    })
                });
                if meets {
                    let reach = dec.reach(r).unwrap();
                    assert_ne!(
                        reach & (1 << k),
                        0,
                        "case {case} cell {c} region {r} area {k}"
                    );
                    if dec.label(r).unwrap() & (1 << k) == 0 {
                        straddling += 1;
                    }
                }
            }
        }
    }
    // The worlds do have cells whose region's point is outside an area they meet.
    assert!(straddling > 0);
}

/// Two missions whose areas only regions' cells reach, not any region's point, were
/// "unsatisfiable on this roadmap" with point labels on every seed: two small areas
/// in one coarse grid cell (its label can hold only one: they share no point), and
/// `F (a & b)` with a 6 m x 6 m overlap no roadmap vertex falls in.
#[test]
fn areas_only_a_region_s_cells_meet_are_planned() {
    let flat = "kind = \"flat\"\nmean_depth = 50.0";
    let cell = mission(
        "two-in-a-cell",
        "F a & F b",
        "a = { min = [210.0, 210.0, 0.0], max = [230.0, 230.0, 100.0] }\n\
         b = { min = [262.0, 262.0, 0.0], max = [282.0, 282.0, 100.0] }",
        flat,
        "decomposition = \"grid\"\ngrid_cells = 4",
        0.0,
    );
    let sliver = mission(
        "overlap-sliver",
        "F (a & b)",
        "a = { min = [200.0, 200.0, 0.0], max = [240.0, 240.0, 100.0] }\n\
         b = { min = [234.0, 234.0, 0.0], max = [274.0, 274.0, 100.0] }",
        flat,
        "samples = 300",
        0.0,
    );
    for m in [&cell, &sliver] {
        for seed in 1..=5 {
            let t = build_tables(m, Some(seed)).unwrap();
            let run = plan_tables(&t.bytes, Some(seed), 30.0).unwrap();
            assert_eq!(run.status, PlannerStatus::Solved, "{} seed {seed}", m.name);
        }
    }
}
