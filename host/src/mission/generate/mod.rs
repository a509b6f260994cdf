//! The example missions in `missions/` that are generated, not hand written: the paper's
//! two experiments (`coverage-N`, `ordered-N`, N = 1..10) and the OMPL-comparison family.
//! `cargo run -p auvplan --example gen_missions` rewrites them; a test checks that the
//! committed files equal this output. [`seeded`] makes the planner tests' and
//! benchmark's families, whose areas move with a seed, from the same spec texts.

pub mod seeded;

use std::fmt::Write as _;

/// splitmix64: tiny, seeded, stable across platforms and releases (the files must not
/// change when a dependency does).
#[derive(Debug, Clone)]
struct Rng(u64);

impl Rng {
    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in [lo, hi), rounded to 0.1 m so the files read well.
    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        let u = (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
        ((lo + (hi - lo) * u) * 10.0).round() / 10.0
    }
}

/// Footprint rectangle [x0, y0, x1, y1].
type Rect = [f64; 4];

fn rect_gap(a: &Rect, b: &Rect) -> f64 {
    let dx = (b[0] - a[2]).max(a[0] - b[2]).max(0.0);
    let dy = (b[1] - a[3]).max(a[1] - b[3]).max(0.0);
    if dx == 0.0 && dy == 0.0 {
        // Overlapping or touching: report how far they overlap, negative.
        -((a[2].min(b[2]) - a[0].max(b[0])).min(a[3].min(b[3]) - a[1].max(b[1])))
    } else {
        dx.hypot(dy)
    }
}

fn circle_rect_gap(c: [f64; 2], r: f64, b: &Rect) -> f64 {
    let dx = (b[0] - c[0]).max(c[0] - b[2]).max(0.0);
    let dy = (b[1] - c[1]).max(c[1] - b[3]).max(0.0);
    dx.hypot(dy) - r
}

/// `(!a1 & ... & !aN)`.
fn none_of(n: usize) -> String {
    let lits: Vec<String> = (1..=n).map(|i| format!("!a{i}")).collect();
    format!("({})", lits.join(" & "))
}

/// `F a1 & ... & F aN`: visit every area, in any order.
pub fn coverage_spec(n: usize) -> String {
    let parts: Vec<String> = (1..=n).map(|i| format!("F a{i}")).collect();
    parts.join(" & ")
}

/// The paper's ordered coverage, b U (a1 & ((a1 | b) U (a2 & ... ((a(N-1) | b) U aN)))),
/// with b = !a1 & ... & !aN written out: visit the areas in order, touching no area
/// out of turn on the way.
pub fn ordered_spec(n: usize) -> String {
    let b = none_of(n);
    let mut inner = format!("a{n}");
    for i in (1..n).rev() {
        inner = format!("(a{i} & ((a{i} | {b}) U {inner}))");
    }
    format!("{b} U {inner}")
}

/// `F(a1 & F(a2 & ... F aN))`: visit the areas in order, others allowed in between.
pub fn sequence_spec(n: usize) -> String {
    let mut s = format!("F a{n}");
    for i in (1..n).rev() {
        s = format!("F(a{i} & {s})");
    }
    s
}

struct Sphere {
    c: [f64; 3],
    r: f64,
}

/// The paper world's obstacles and ten areas (mission N uses the first N areas, so the
/// experiments compare the same places).
fn paper_layout() -> (Vec<Sphere>, Vec<Rect>) {
    layout(0x5EED_2014, 2000.0, 10)
}

/// Eight sphere obstacles and `n` boxes 100-150 m a side, at least 100 m apart, in a
/// `size_m` square world (the paper's is 2 km with ten).
fn layout(seed: u64, size_m: f64, n: usize) -> (Vec<Sphere>, Vec<Rect>) {
    let mut rng = Rng(seed);
    let mut spheres: Vec<Sphere> = Vec::new();
    while spheres.len() < 8 {
        let r = rng.range(40.0, 90.0);
        let c = [
            rng.range(250.0, size_m - 250.0),
            rng.range(250.0, size_m - 250.0),
        ];
        // Centred about the band over the mean seafloor (150 m - altitude 5..30 m), so
        // they stand where the vehicle travels; away from the start and each other.
        let depth = rng.range(115.0, 145.0);
        let clear_start = (c[0] - 50.0).hypot(c[1] - 50.0) > r + 300.0;
        let apart = spheres
            .iter()
            .all(|s| (s.c[0] - c[0]).hypot(s.c[1] - c[1]) > s.r + r + 100.0);
        if clear_start && apart {
            spheres.push(Sphere {
                c: [c[0], c[1], depth],
                r,
            });
        }
    }
    let mut areas: Vec<Rect> = Vec::new();
    while areas.len() < n {
        let (w, h) = (rng.range(100.0, 150.0), rng.range(100.0, 150.0));
        let (x0, y0) = (
            rng.range(100.0, size_m - 100.0 - w),
            rng.range(100.0, size_m - 100.0 - h),
        );
        let a = [x0, y0, x0 + w, y0 + h];
        let disjoint = areas.iter().all(|b| rect_gap(&a, b) > 100.0);
        let clear = spheres
            .iter()
            .all(|s| circle_rect_gap([s.c[0], s.c[1]], s.r, &a) > 30.0);
        let off_start = a[0] > 200.0 || a[1] > 200.0;
        if disjoint && clear && off_start {
            areas.push(a);
        }
    }
    (spheres, areas)
}

fn paper_mission(
    name: &str,
    about: &str,
    spec: &str,
    spheres: &[Sphere],
    areas: &[Rect],
) -> String {
    mission_in(name, about, spec, 2000.0, spheres, areas)
}

/// The coverage mission of `n` areas in a 3 km x 3 km world of the paper's kind
/// (peaks seafloor, gyres, eight spheres): issue 19's `coverage-20` and `coverage-30`.
pub fn wide_coverage_mission(n: usize) -> String {
    let (spheres, areas) = layout(0x5EED_2019, 3000.0, n);
    let name = format!("coverage-{n}");
    let about =
        format!("Coverage of {n} areas in a 3 km x 3 km world: visit every area, in any order.");
    mission_in(&name, &about, &coverage_spec(n), 3000.0, &spheres, &areas)
}

fn mission_in(
    name: &str,
    about: &str,
    spec: &str,
    size_m: f64,
    spheres: &[Sphere],
    areas: &[Rect],
) -> String {
    let mut s = header(name, about, spec);
    let _ = write!(
        s,
        "[world]\nx = [0.0, {size_m:.1}]\ny = [0.0, {size_m:.1}]\n"
    );
    s.push_str(
        "depth = [0.0, 250.0]\n\n\
         [world.seafloor]\n\
         kind = \"peaks\"\n\
         seed = 7\n\
         mean_depth = 150.0\n\
         relief = 60.0\n\
         features = 25\n\
         uncertainty = 2.0\n\n\
         [world.currents]\n\
         kind = \"gyres\"\n\
         seed = 3\n\
         max_speed = 0.5\n\
         period_h = 12.0\n",
    );
    for o in spheres {
        let _ = write!(
            s,
            "\n[[world.obstacles]]\ncenter = [{:.1}, {:.1}, {:.1}]\nradius = {:.1}\n",
            o.c[0], o.c[1], o.c[2], o.r
        );
    }
    write_areas(&mut s, areas, 250.0);
    s.push_str(
        "\n[vehicle]\n\
         start = { x = 50.0, y = 50.0, depth = 5.0, heading = 45.0, speed = 0.0 }\n\
         max_speed = 2.5\n\
         cruise_speed = 1.5\n\
         max_accel = 0.2\n\
         max_decel = 0.5\n\
         max_turn_rate = 12.0\n\
         max_depth_rate = 1.0\n\
         altitude = [5.0, 30.0]\n\
         clearance = 5.0\n\
         dt = 1.0\n\n\
         [planner]\n\
         decomposition = \"prm\"\n\
         samples = 600\n\
         neighbors = 10\n\
         seed = 1\n\
         time_limit = 10.0\n",
    );
    s
}

fn ompl_layout() -> (Vec<Rect>, Vec<Rect>) {
    let mut rng = Rng(0x03B1_2012);
    let mut boxes: Vec<Rect> = Vec::new();
    while boxes.len() < 5 {
        let (w, h) = (rng.range(10.0, 20.0), rng.range(10.0, 20.0));
        let (x0, y0) = (rng.range(10.0, 90.0 - w), rng.range(10.0, 90.0 - h));
        let b = [x0, y0, x0 + w, y0 + h];
        if boxes.iter().all(|o| rect_gap(&b, o) > 8.0) && (b[0] > 20.0 || b[1] > 20.0) {
            boxes.push(b);
        }
    }
    let mut areas: Vec<Rect> = Vec::new();
    while areas.len() < 10 {
        let (x0, y0) = (rng.range(2.0, 88.0), rng.range(2.0, 88.0));
        let a = [x0, y0, x0 + 10.0, y0 + 10.0];
        let apart = areas.iter().all(|b| rect_gap(&a, b) >= 5.0);
        let clear = boxes.iter().all(|o| rect_gap(&a, o) >= 5.0);
        let off_start = a[0] > 15.0 || a[1] > 15.0;
        if apart && clear && off_start {
            areas.push(a);
        }
    }
    (boxes, areas)
}

fn ompl_mission(name: &str, about: &str, spec: &str, boxes: &[Rect], areas: &[Rect]) -> String {
    let mut s = header(name, about, spec);
    s.push_str(
        "[world]\n\
         x = [0.0, 100.0]\n\
         y = [0.0, 100.0]\n\
         depth = [0.0, 30.0]\n\n\
         [world.seafloor]\n\
         kind = \"flat\"\n\
         mean_depth = 30.0\n\n\
         [world.currents]\n\
         kind = \"none\"\n",
    );
    for b in boxes {
        let _ = write!(
            s,
            "\n[[world.obstacles]]\nmin = [{:.1}, {:.1}, 0.0]\nmax = [{:.1}, {:.1}, 30.0]\n",
            b[0], b[1], b[2], b[3]
        );
    }
    write_areas(&mut s, areas, 30.0);
    s.push_str(
        "\n[vehicle]\n\
         start = { x = 5.0, y = 5.0, depth = 10.0, heading = 45.0, speed = 0.0 }\n\
         max_speed = 2.0\n\
         cruise_speed = 1.0\n\
         max_accel = 0.5\n\
         max_decel = 0.5\n\
         max_turn_rate = 28.65\n\
         max_depth_rate = 1.0\n\
         altitude = [5.0, 25.0]\n\
         clearance = 1.0\n\
         dt = 0.5\n\n\
         [planner]\n\
         decomposition = \"prm\"\n\
         samples = 300\n\
         neighbors = 10\n\
         seed = 1\n\
         time_limit = 10.0\n",
    );
    s
}

/// A generated file's opening: what it is, that it is generated, its name and spec.
fn header(name: &str, about: &str, spec: &str) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "# {about}");
    let _ = writeln!(
        s,
        "# Generated by `cargo run -p auvplan --example gen_missions`; edit the generator, not this file."
    );
    let _ = writeln!(s, "name = \"{name}\"");
    let _ = writeln!(s, "spec = \"{spec}\"\n");
    s
}

/// The `[areas]` table: `a1..aN`, footprints `[x0, y0, x1, y1]`, depth 0 to `depth_max_m`.
pub(super) fn write_areas(s: &mut String, areas: &[Rect], depth_max_m: f64) {
    s.push_str("\n[areas]\n");
    for (i, a) in areas.iter().enumerate() {
        let _ = writeln!(
            s,
            "a{} = {{ min = [{:.1}, {:.1}, 0.0], max = [{:.1}, {:.1}, {:.1}] }}",
            i + 1,
            a[0],
            a[1],
            a[2],
            a[3],
            depth_max_m
        );
    }
}

/// Every generated mission as (file name, contents).
pub fn generated_missions() -> Vec<(String, String)> {
    let mut out = Vec::new();
    let (spheres, areas) = paper_layout();
    for n in 1..=10 {
        let name = format!("coverage-{n}");
        let about = format!(
            "The paper's coverage experiment with {n} area(s): visit every area, in any order."
        );
        out.push((
            format!("{name}.toml"),
            paper_mission(&name, &about, &coverage_spec(n), &spheres, &areas[..n]),
        ));
        let name = format!("ordered-{n}");
        let about = format!(
            "The paper's ordered experiment with {n} area(s): visit a1, then a2, ... in turn, entering no other area on the way."
        );
        out.push((
            format!("{name}.toml"),
            paper_mission(&name, &about, &ordered_spec(n), &spheres, &areas[..n]),
        ));
    }
    let (boxes, oareas) = ompl_layout();
    for n in [8, 10] {
        let name = format!("ompl-coverage-{n}");
        let about = format!(
            "OMPL-comparison coverage with {n} areas in a 100 m x 100 m box world: visit every area."
        );
        out.push((
            format!("{name}.toml"),
            ompl_mission(&name, &about, &coverage_spec(n), &boxes, &oareas[..n]),
        ));
    }
    out.push((
        "ompl-sequence-10.toml".to_string(),
        ompl_mission(
            "ompl-sequence-10",
            "OMPL-comparison sequence: visit a1, then a2, ... then a10 (others allowed in between).",
            &sequence_spec(10),
            &boxes,
            &oareas,
        ),
    ));
    // Past the single DFA: the composite automaton's missions (issue 19).
    for n in [20, 30] {
        out.push((format!("coverage-{n}.toml"), wide_coverage_mission(n)));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ordered_spec_matches_the_paper_for_three() {
        let b = "(!a1 & !a2 & !a3)";
        assert_eq!(
            ordered_spec(3),
            format!("{b} U (a1 & ((a1 | {b}) U (a2 & ((a2 | {b}) U a3))))")
        );
        assert_eq!(ordered_spec(1), "(!a1) U a1");
    }

    #[test]
    fn sequence_and_coverage_specs() {
        assert_eq!(sequence_spec(3), "F(a1 & F(a2 & F a3))");
        assert_eq!(coverage_spec(3), "F a1 & F a2 & F a3");
    }

    #[test]
    fn layouts_are_disjoint() {
        let (spheres, areas) = paper_layout();
        for (i, a) in areas.iter().enumerate() {
            for b in &areas[i + 1..] {
                assert!(rect_gap(a, b) > 0.0);
            }
            for s in &spheres {
                assert!(circle_rect_gap([s.c[0], s.c[1]], s.r, a) > 5.0);
            }
        }
        let (spheres, areas) = layout(0x5EED_2019, 3000.0, 30);
        assert_eq!((spheres.len(), areas.len()), (8, 30));
        for (i, a) in areas.iter().enumerate() {
            assert!(a[0] >= 100.0 && a[2] <= 2900.0 && a[1] >= 100.0 && a[3] <= 2900.0);
            for b in &areas[i + 1..] {
                assert!(rect_gap(a, b) > 100.0);
            }
            for s in &spheres {
                assert!(circle_rect_gap([s.c[0], s.c[1]], s.r, a) > 30.0);
            }
        }
        let (boxes, areas) = ompl_layout();
        for (i, a) in areas.iter().enumerate() {
            for b in areas[i + 1..].iter().chain(&boxes) {
                assert!(rect_gap(a, b) >= 5.0);
            }
        }
    }
}
