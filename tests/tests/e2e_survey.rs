//! `missions/survey.toml` under `auvplan run` (issue 17's mission): a box survey, a
//! dwell and a polygon survey, in order. Judged here from the mission file's own keys,
//! read as TOML, not through the planner: on the driven truth (`trace.csv`) and on the
//! host's plan (`plan.json`), at least 95% of each survey area's footprint lies within
//! `spacing / 2 + 1 m` of the track flown in the altitude band, and the wreck's dwell
//! is held inside its box for its full time without leaving.

mod e2e_support;

use e2e_support::{run_ok, scratch, vehicle};

const MISSION: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../missions/survey.toml");

/// A point of a track: (t, x, y, altitude).
type Point = (f64, f64, f64, f64);

fn inside_polygon(poly: &[[f64; 2]], x: f64, y: f64) -> bool {
    let mut inside = false;
    for i in 0..poly.len() {
        let (a, b) = (poly[i], poly[(i + 1) % poly.len()]);
        if (a[1] > y) != (b[1] > y) && x < a[0] + (y - a[1]) * (b[0] - a[0]) / (b[1] - a[1]) {
            inside = !inside;
        }
    }
    inside
}

fn segment_distance(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    let e = [b[0] - a[0], b[1] - a[1]];
    let ee = e[0] * e[0] + e[1] * e[1];
    let t = if ee > 0.0 {
        (((p[0] - a[0]) * e[0] + (p[1] - a[1]) * e[1]) / ee).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (p[0] - a[0] - t * e[0]).hypot(p[1] - a[1] - t * e[1])
}

/// The share of a 61 x 61 grid over the footprint's box, inside the footprint, within
/// `reach_m` of a segment of `track` whose two ends are in the band.
fn coverage(poly: &[[f64; 2]], track: &[Point], band: [f64; 2], reach_m: f64) -> f64 {
    let (lo, hi) = poly.iter().fold(
        ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]),
        |(lo, hi), v| {
            (
                [lo[0].min(v[0]), lo[1].min(v[1])],
                [hi[0].max(v[0]), hi[1].max(v[1])],
            )
        },
    );
    let in_band = |p: &Point| band[0] <= p.3 && p.3 <= band[1];
    let segs: Vec<([f64; 2], [f64; 2])> = track
        .windows(2)
        .filter(|w| in_band(&w[0]) && in_band(&w[1]))
        .map(|w| ([w[0].1, w[0].2], [w[1].1, w[1].2]))
        .collect();
    let (mut n, mut hit) = (0usize, 0usize);
    for i in 0..=60 {
        for j in 0..=60 {
            let p = [
                lo[0] + (hi[0] - lo[0]) * f64::from(i) / 60.0,
                lo[1] + (hi[1] - lo[1]) * f64::from(j) / 60.0,
            ];
            if !inside_polygon(poly, p[0], p[1]) {
                continue;
            }
            n += 1;
            if segs
                .iter()
                .any(|(a, b)| segment_distance(p, *a, *b) <= reach_m)
            {
                hit += 1;
            }
        }
    }
    hit as f64 / n.max(1) as f64
}

/// The longest run of consecutive points inside the box, s.
fn longest_stay_s(track: &[Point], min: [f64; 2], max: [f64; 2]) -> f64 {
    let (mut best, mut since) = (0.0f64, None);
    for p in track {
        if (min[0]..=max[0]).contains(&p.1) && (min[1]..=max[1]).contains(&p.2) {
            let t0 = *since.get_or_insert(p.0);
            best = best.max(p.0 - t0);
        } else {
            since = None;
        }
    }
    best
}

#[test]
fn surveys_cover_their_areas_and_the_dwell_holds_on_the_truth() {
    let m: toml::Value = toml::from_str(&std::fs::read_to_string(MISSION).unwrap()).unwrap();
    let num = |v: &toml::Value| v.as_float().or_else(|| v.as_integer().map(|i| i as f64));
    let pair = |v: &toml::Value| -> [f64; 2] {
        let a = v.as_array().unwrap();
        [num(&a[0]).unwrap(), num(&a[1]).unwrap()]
    };
    let band = pair(&m["vehicle"]["altitude"]);
    let areas = m["areas"].as_table().unwrap();
    let surveys: Vec<(String, Vec<[f64; 2]>, f64)> = areas
        .iter()
        .filter_map(|(name, a)| {
            let spacing = num(&a.get("survey")?["spacing"])?;
            let poly = match a.get("polygon") {
                Some(p) => p.as_array().unwrap().iter().map(pair).collect(),
                None => {
                    let (lo, hi) = (pair(&a["min"]), pair(&a["max"]));
                    vec![lo, [hi[0], lo[1]], hi, [lo[0], hi[1]]]
                }
            };
            Some((name.clone(), poly, spacing))
        })
        .collect();
    assert_eq!(surveys.len(), 2, "two survey areas, one a polygon");
    let wreck = &areas["wreck"];
    let dwell_s = num(&wreck["dwell"]).unwrap();

    let out = scratch("run-survey");
    let (summary, _) = run_ok(&[MISSION, "--vehicle", &vehicle("survey")], &out);
    assert_eq!(summary["satisfied"], true, "{summary}");
    assert_eq!(summary["final"]["mode"], "done", "{summary}");

    // The driven truth: t, x, y, depth, heading, speed, label, dfa_state, altitude.
    let csv = std::fs::read_to_string(out.join("trace.csv")).unwrap();
    let truth: Vec<Point> = csv
        .lines()
        .skip(1)
        .map(|l| {
            let c: Vec<&str> = l.split(',').collect();
            let f = |i: usize| c[i].parse::<f64>().unwrap();
            (f(0), f(1), f(2), f(8))
        })
        .collect();
    // The host's plan: altitude from its own depth and the trace's seafloor is not at
    // hand, so every state after the launch dive counts as in the band.
    let plan: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("plan.json")).unwrap()).unwrap();
    let planned: Vec<Point> = plan["states"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| {
            let f = |k: &str| s[k].as_f64().unwrap();
            let alt = if f("depth") > 1.0 { band[0] } else { -1.0 };
            (f("t"), f("x"), f("y"), alt)
        })
        .collect();
    for (name, poly, spacing) in &surveys {
        for (what, track) in [("truth", &truth), ("plan", &planned)] {
            let c = coverage(poly, track, band, spacing / 2.0 + 1.0);
            // The figures the README quotes (`--nocapture`).
            eprintln!("{what}: {name} covered {:.1}%", 100.0 * c);
            assert!(c >= 0.95, "{what}: {name} covered {:.1}%", 100.0 * c);
        }
    }
    let (min, max) = (pair(&wreck["min"]), pair(&wreck["max"]));
    let held = longest_stay_s(&truth, min, max);
    eprintln!("truth: held the wreck {held} s of {dwell_s} s");
    assert!(held >= dwell_s, "held the wreck {held} s of {dwell_s} s");
}
