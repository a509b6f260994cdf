//! `missions/survey-day.toml` under `auvplan run` (issue 18's mission): six areas, one
//! at the surface, periodic surfacing, a battery and two deadlines. The driven truth
//! (`trace.csv`) is judged here from the mission file's own keys, read as TOML, not
//! through the planner: every stretch under water within `surface_every`, every fix a
//! full `surface_for` at `surface_depth` or shallower, each deadline met, the surface
//! area visited at the surface, and the energy within the budget less its reserve.

mod e2e_support;

use e2e_support::{run_ok, scratch, vehicle};

const MISSION: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../missions/survey-day.toml");

struct Row {
    t: f64,
    x: f64,
    y: f64,
    depth: f64,
}

fn inside(r: &Row, min: &[f64], max: &[f64]) -> bool {
    let p = [r.x, r.y, r.depth];
    (0..3).all(|k| min[k] <= p[k] && p[k] <= max[k])
}

#[test]
fn survey_day_meets_its_fixes_deadlines_and_battery_on_the_truth() {
    let text = std::fs::read_to_string(MISSION).unwrap();
    let m: toml::Value = toml::from_str(&text).unwrap();
    let v = &m["vehicle"];
    let f = |k: &str| v[k].as_float().unwrap();
    let (every, for_s, energy_wh) = (f("surface_every"), f("surface_for"), f("energy_wh"));
    let reserve = v.get("reserve").and_then(|r| r.as_float()).unwrap_or(0.2);
    let surface = v
        .get("surface_depth")
        .and_then(|r| r.as_float())
        .unwrap_or(0.5);

    let out = scratch("run-survey-day");
    let (summary, _) = run_ok(&[MISSION, "--vehicle", &vehicle("survey-day")], &out);
    assert_eq!(summary["satisfied"], true, "{summary}");
    assert_eq!(summary["final"]["mode"], "done", "{summary}");

    let csv = std::fs::read_to_string(out.join("trace.csv")).unwrap();
    let rows: Vec<Row> = csv
        .lines()
        .skip(1)
        .map(|l| {
            let c: Vec<f64> = l.split(',').take(4).map(|s| s.parse().unwrap()).collect();
            Row {
                t: c[0],
                x: c[1],
                y: c[2],
                depth: c[3],
            }
        })
        .collect();
    assert!(rows.len() > 100);

    // Stretches and fixes: the launch stay opens the first stretch; a stay of at
    // least `surface_for` closes one; the final surfacing closes the last.
    let (mut from, mut stay_from): (Option<f64>, Option<f64>) = (None, None);
    let (mut stretches, mut fixes) = (Vec::new(), Vec::new());
    for r in &rows {
        if r.depth <= surface {
            stay_from.get_or_insert(r.t);
            continue;
        }
        match (stay_from.take(), from) {
            (Some(_), None) => from = Some(r.t),
            (Some(s0), Some(f0)) if r.t - s0 >= for_s => {
                stretches.push(s0 - f0);
                fixes.push(r.t - s0);
                from = Some(r.t);
            }
            _ => {}
        }
        from.get_or_insert(r.t);
    }
    let end = stay_from.unwrap_or(rows.last().unwrap().t);
    stretches.push(end - from.unwrap());
    assert!(!fixes.is_empty(), "no fix: {stretches:?}");
    for (k, s) in stretches.iter().enumerate() {
        assert!(*s <= every, "stretch {k} lasted {s} s (limit {every})");
    }
    assert!(fixes.iter().all(|d| *d >= for_s), "fixes {fixes:?}");

    // Deadlines: each area's `by`, and the recovery's.
    let areas = m["areas"].as_table().unwrap();
    let mut deadlines = 0;
    for (name, a) in areas {
        let (min, max): (Vec<f64>, Vec<f64>) = (
            a["min"]
                .as_array()
                .unwrap()
                .iter()
                .map(|x| x.as_float().unwrap())
                .collect(),
            a["max"]
                .as_array()
                .unwrap()
                .iter()
                .map(|x| x.as_float().unwrap())
                .collect(),
        );
        let first = rows.iter().find(|r| inside(r, &min, &max)).map(|r| r.t);
        assert!(first.is_some(), "{name} never visited");
        if let Some(by) = a.get("by").and_then(|b| b.as_float()) {
            deadlines += 1;
            assert!(first.unwrap() <= by, "{name} first at {first:?}, by {by}");
        }
        if let Some(band) = a.get("depth_band").and_then(|b| b.as_array()) {
            let hi = band[1].as_float().unwrap();
            assert!(hi <= 1.0 + 1e-9, "{name}: the surface area");
            assert!(rows.iter().any(|r| inside(r, &min, &max) && r.depth <= hi));
        }
    }
    let rec = &v["recovery"];
    let (rx, ry, rby) = (
        rec["x"].as_float().unwrap(),
        rec["y"].as_float().unwrap(),
        rec["by"].as_float().unwrap(),
    );
    deadlines += 1;
    let at_recovery = rows
        .iter()
        .find(|r| (r.x - rx).hypot(r.y - ry) <= 20.0 && r.t >= 60.0)
        .map(|r| r.t);
    assert!(
        at_recovery.is_some_and(|t| t <= rby),
        "recovery at {at_recovery:?}, by {rby}"
    );
    assert_eq!(deadlines, 2);
    let met = summary["deadlines"].as_array().unwrap();
    assert!(met.iter().all(|d| d["met"] == true), "{summary}");

    let used = summary["energy_wh"].as_f64().unwrap();
    assert!(
        used <= energy_wh * (1.0 - reserve),
        "{used} Wh of {energy_wh}"
    );
}
