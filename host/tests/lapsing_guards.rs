//! A lapsing guard's area is kept at the margin while the guard binds: in
//! `missions/current-meter.toml` the anchor field (`!anchors U mooring`, `anchors`
//! nowhere else) must not be entered before the mooring's dwell is done. Its plans,
//! on several seeds, keep every state before that step at least the obstacle margin
//! (clearance plus navigation uncertainty) from the anchor box, measured here in f64
//! from the mission file's box; before, a plan passed 0.7 m from its corner and the
//! vehicle, with 0.5 m of navigation noise, entered it and violated the spec.

use std::path::Path;

/// `anchors` and the margin (clearance 5 m + nav_uncertainty 3 m) as the file writes them.
const ANCHORS: ([f64; 2], [f64; 2]) = ([600.0, 300.0], [700.0, 650.0]);
const MARGIN_M: f64 = 8.0;

fn box_distance(b: &([f64; 2], [f64; 2]), p: [f64; 2]) -> f64 {
    let dx = (b.0[0] - p[0]).max(p[0] - b.1[0]).max(0.0);
    let dy = (b.0[1] - p[1]).max(p[1] - b.1[1]).max(0.0);
    dx.hypot(dy)
}

#[test]
fn the_guarded_area_is_kept_at_the_margin_until_the_guard_lapses() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../missions/current-meter.toml");
    let text = std::fs::read_to_string(&path).unwrap();
    for line in [
        "anchors = { min = [600.0, 300.0, 0.0], max = [700.0, 650.0, 60.0] }",
        "clearance = 5.0",
        "nav_uncertainty = 3.0",
        "(!anchors U mooring)",
    ] {
        assert!(text.contains(line), "the mission changed: {line}");
    }
    for seed in 1..=3 {
        let out = auvplan::plan::plan_file(&path.to_string_lossy(), Some(seed), None)
            .unwrap_or_else(|e| panic!("{}", e.message));
        assert_eq!(out.json["status"], "solved", "seed {seed}");
        let states = out.json["states"].as_array().unwrap();
        let lapse = states
            .iter()
            .position(|s| {
                s["label"]
                    .as_array()
                    .unwrap()
                    .iter()
                    .any(|l| l == "mooring")
            })
            .expect("the mooring's dwell completes");
        let closest = states[..=lapse]
            .iter()
            .map(|s| {
                box_distance(
                    &ANCHORS,
                    [s["x"].as_f64().unwrap(), s["y"].as_f64().unwrap()],
                )
            })
            .fold(f64::INFINITY, f64::min);
        // f32 tables against f64 here: a centimetre of slack.
        assert!(
            closest >= MARGIN_M - 0.01,
            "seed {seed}: {closest} m from the anchor field"
        );
    }
}
