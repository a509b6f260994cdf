//! Seeded mission families for the planner tests and benchmark: the paper's coverage
//! and ordered missions (2 km peaks world with gyres and obstacles) and OMPL-like ones
//! (100 m flat world, five boxes, 10 m areas, no current). Areas are placed by a
//! seeded generator, clear of obstacles and of each other.

use crate::schema::Mission;

fn lcg(s: &mut u64) -> f64 {
    *s = s
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    (*s >> 11) as f64 / (1u64 << 53) as f64
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Spec {
    Coverage,
    /// The paper's phi_2: the areas in order, no other area before its turn.
    Ordered,
    /// OMPL's sequence: F(a1 & F(a2 & ...)).
    Sequence,
}

impl Spec {
    /// The family's name in mission names (`coverage-10`, `ompl-sequence-10`).
    pub fn family(self) -> &'static str {
        match self {
            Spec::Coverage => "coverage",
            Spec::Ordered => "ordered",
            Spec::Sequence => "sequence",
        }
    }
}

/// A generated mission's text, parsed (the generator's own output always parses).
fn parse(text: &str) -> Mission {
    toml::from_str(text).unwrap_or_else(|e| panic!("generated mission does not parse: {e}"))
}

/// The spec of `spec` over `a1..an`: [`super::coverage_spec`],
/// [`super::ordered_spec`] (the paper's phi_2) or [`super::sequence_spec`].
pub fn spec_text(spec: Spec, n: usize) -> String {
    match spec {
        Spec::Coverage => super::coverage_spec(n),
        Spec::Ordered => super::ordered_spec(n),
        Spec::Sequence => super::sequence_spec(n),
    }
}

/// The `[areas]` table of boxes `[x0, y0, x1, y1]`, depth 0 to `depth`.
fn areas_toml(boxes: &[[f64; 4]], depth: f64) -> String {
    let mut t = String::new();
    super::write_areas(&mut t, boxes, depth);
    t
}

fn place(
    n: usize,
    seed: u64,
    world: f64,
    size: f64,
    margin: f64,
    blocked: &[[f64; 4]],
) -> Vec<[f64; 4]> {
    let mut s = seed.wrapping_mul(0x9e3779b97f4a7c15) ^ 0xabcdef;
    let mut out: Vec<[f64; 4]> = Vec::new();
    let overlaps = |a: &[f64; 4], b: &[f64; 4], m: f64| {
        a[0] < b[2] + m && b[0] < a[2] + m && a[1] < b[3] + m && b[1] < a[3] + m
    };
    while out.len() < n {
        let x = margin + lcg(&mut s) * (world - 2.0 * margin - size);
        let y = margin + lcg(&mut s) * (world - 2.0 * margin - size);
        let b = [x, y, x + size, y + size];
        if out.iter().any(|o| overlaps(o, &b, 0.5 * size))
            || blocked.iter().any(|o| overlaps(o, &b, 0.3 * size))
        {
            continue;
        }
        out.push(b);
    }
    out
}

/// The paper-like 2 km world with `n` areas of 150 m. Panics only if the generator
/// itself writes a mission that does not parse (a bug here, not bad input).
pub fn paper(spec: Spec, n: usize, seed: u64) -> Mission {
    let obstacles = [
        [740.0, 840.0, 860.0, 960.0],
        [1200.0, 300.0, 1300.0, 450.0],
        [400.0, 1000.0, 520.0, 1120.0],
    ];
    let boxes = place(
        n,
        seed,
        2000.0,
        150.0,
        100.0,
        &[
            obstacles[0],
            obstacles[1],
            obstacles[2],
            [0.0, 0.0, 150.0, 150.0],
        ],
    );
    let text = format!(
        r#"name = "{name}-{n}"
spec = "{spec}"
[world]
x = [0.0, 2000.0]
y = [0.0, 2000.0]
depth = [0.0, 250.0]
[world.seafloor]
kind = "peaks"
seed = 7
mean_depth = 150.0
relief = 60.0
features = 25
[world.currents]
kind = "gyres"
seed = 3
max_speed = 0.5
period_h = 12.0
[[world.obstacles]]
center = [800.0, 900.0, 120.0]
radius = 60.0
[[world.obstacles]]
min = [1200.0, 300.0, 0.0]
max = [1300.0, 450.0, 250.0]
[[world.obstacles]]
center = [460.0, 1060.0, 130.0]
radius = 60.0
{areas}
[vehicle]
start = {{ x = 50.0, y = 50.0, depth = 5.0, heading = 45.0, speed = 0.0 }}
max_speed = 2.5
cruise_speed = 1.5
max_accel = 0.2
max_decel = 0.5
max_turn_rate = 12.0
max_depth_rate = 1.0
altitude = [5.0, 30.0]
clearance = 5.0
dt = 1.0
[planner]
seed = {seed}
"#,
        name = spec.family(),
        spec = spec_text(spec, n),
        areas = areas_toml(&boxes, 250.0),
    );
    parse(&text)
}

/// OMPL-like: 100 m flat world, five boxes, 10 m areas, no current, 0.5-2 m/s,
/// 0.5 rad/s, dt 0.5.
pub fn ompl(spec: Spec, n: usize, seed: u64) -> Mission {
    let obstacles = [
        [20.0, 20.0, 30.0, 45.0],
        [45.0, 60.0, 70.0, 70.0],
        [70.0, 15.0, 80.0, 40.0],
        [15.0, 70.0, 30.0, 80.0],
        [45.0, 35.0, 55.0, 45.0],
    ];
    let mut blocked = obstacles.to_vec();
    blocked.push([0.0, 0.0, 10.0, 10.0]);
    let boxes = place(n, seed, 100.0, 10.0, 3.0, &blocked);
    let mut obs = String::new();
    for o in obstacles {
        obs += &format!(
            "[[world.obstacles]]\nmin = [{}, {}, 0.0]\nmax = [{}, {}, 100.0]\n",
            o[0], o[1], o[2], o[3]
        );
    }
    let text = format!(
        r#"name = "ompl-{name}-{n}"
spec = "{spec}"
[world]
x = [0.0, 100.0]
y = [0.0, 100.0]
depth = [0.0, 100.0]
[world.seafloor]
kind = "flat"
mean_depth = 50.0
{obs}
{areas}
[vehicle]
start = {{ x = 3.0, y = 3.0, depth = 30.0, heading = 45.0, speed = 0.5 }}
max_speed = 2.0
cruise_speed = 1.0
max_accel = 0.5
max_decel = 0.5
max_turn_rate = 28.65
max_depth_rate = 1.0
altitude = [5.0, 30.0]
clearance = 1.0
dt = 0.5
[planner]
seed = {seed}
"#,
        name = spec.family(),
        spec = spec_text(spec, n),
        areas = areas_toml(&boxes, 100.0),
    );
    parse(&text)
}
