//! Exports parsed back: MOOS points through UTM to our frame, QGC WPL by tabs, the
//! QGC .plan and GeoJSON via serde_json, CSV by commas; and the CLI's exit codes.

use std::path::{Path, PathBuf};
use std::process::Command;

use auvplan::export::{Format, export, parse_plan};
use auvplan::geo::{LocalFrame, MoosLocal};
use auvplan::mission::Origin;
use serde_json::{Value, json};

const O: Origin = Origin {
    lat: 36.85,
    lon: -75.98,
};
/// A 2 km mission: start, then three legs at different depths.
const WPS: [(f64, f64, f64); 3] = [
    (800.0, 1500.0, 20.0),
    (1900.0, 1900.0, 35.0),
    (1600.0, 100.0, 12.5),
];

/// A synthetic plan.json (with fields the exports don't read, to check tolerance).
fn plan_json(with_origin: bool) -> Value {
    let mut states = Vec::new();
    let mut helm = Vec::new();
    let (mut x, mut y, mut d, mut t) = (50.0f64, 50.0f64, 0.0f64, 0.0f64);
    for (leg, &(wx, wy, wd)) in WPS.iter().enumerate() {
        let speed = 1.2 + 0.3 * leg as f64;
        let heading = (wx - x).atan2(wy - y).to_degrees().rem_euclid(360.0);
        helm.push(json!({"t": t, "heading": heading, "speed": speed, "depth": wd}));
        let n = ((wx - x).hypot(wy - y) / 10.0).ceil() as usize;
        let (x0, y0, d0) = (x, y, d);
        for k in 0..n {
            let f = k as f64 / n as f64;
            let label: Vec<&str> = if leg == 1 && k > n / 2 {
                vec!["c1", "c2"]
            } else {
                vec![]
            };
            states.push(
                json!({"t": t, "x": x0 + f * (wx - x0), "y": y0 + f * (wy - y0),
                "depth": d0 + f * (wd - d0), "heading": heading, "speed": speed,
                "label": label, "dfa_state": leg, "extra": 1}),
            );
            t += 10.0 / speed;
        }
        (x, y, d) = (wx, wy, wd);
    }
    states.push(
        json!({"t": t, "x": x, "y": y, "depth": d, "heading": 0.0, "speed": 1.8,
        "label": [], "dfa_state": 3}),
    );
    let mut v = json!({
        "mission": "export-test",
        "areas": [{"name": "a1", "min": [700.0, 1400.0, 0.0], "max": [900.0, 1600.0, 250.0]},
                  {"name": "a2", "min": [1800.0, 1800.0, 10.0], "max": [1950.0, 1950.0, 60.0]}],
        "status": "solved",
        "planning_time_s": 0.5,
        "cost": {"duration_s": t, "length_m": 5000.0},
        "stats": {"iterations": 10, "vertices": 20, "classes": 3},
        "states": states,
        "helm": helm,
        "waypoints": WPS.iter().map(|&(x, y, d)| json!({"x": x, "y": y, "depth": d})).collect::<Vec<_>>(),
        "future_field": {"anything": true},
    });
    if with_origin {
        v["origin"] = json!({"lat": O.lat, "lon": O.lon});
    }
    v
}

fn run(format: Format) -> String {
    let plan = parse_plan(&plan_json(true).to_string()).unwrap();
    export(&plan, format).unwrap().text
}

#[test]
fn moos_points_land_where_ours_do() {
    let plan = parse_plan(&plan_json(true).to_string()).unwrap();
    let out = export(&plan, Format::Moos).unwrap();
    let bhv = out.text;
    let fragment = out.moos_fragment.unwrap();
    assert!(
        fragment.contains("LatOrigin  = 36.85\n") && fragment.contains("LongOrigin = -75.98\n"),
        "{fragment}"
    );
    // Parse the behaviours: name, points, depth, conditions, endflags.
    let mut points = Vec::new();
    let mut depths = Vec::new();
    let mut endflags = Vec::new();
    let mut speeds = Vec::new();
    for line in bhv.lines() {
        let Some((k, v)) = line.split_once('=') else {
            continue;
        };
        match k.trim() {
            "points" => {
                let xy: Vec<f64> = v.trim().split(',').map(|s| s.parse().unwrap()).collect();
                points.push((xy[0], xy[1]));
            }
            "depth" => depths.push(v.trim().parse::<f64>().unwrap()),
            "speed" => speeds.push(v.trim().parse::<f64>().unwrap()),
            "endflag" => endflags.push(v.trim().to_string()),
            _ => {}
        }
    }
    assert_eq!(points.len(), 3);
    assert_eq!(depths, vec![20.0, 35.0, 12.5]);
    assert_eq!(
        endflags,
        vec![
            "AUVPLAN_LEG = 2",
            "AUVPLAN_LEG = 3",
            "AUVPLAN_LEG = 0",
            "AUVPLAN_DONE = true"
        ]
    );
    for (s, want) in speeds.iter().zip([1.2, 1.5, 1.8]) {
        assert!((s - want).abs() < 0.006, "{speeds:?}");
    }
    assert_eq!(bhv.matches("Behavior = BHV_Waypoint").count(), 3);
    assert_eq!(bhv.matches("Behavior = BHV_ConstantDepth").count(), 3);
    assert!(bhv.contains("condition      = AUVPLAN_LEG = 2"));
    // Back through MOOS's UTM geodesy into our frame.
    let moos = MoosLocal::new(&O);
    let ours = LocalFrame::new(&O);
    let (mut worst, mut worst_naive) = (0.0f64, 0.0f64);
    for (&(mx, my), &(wx, wy, _)) in points.iter().zip(WPS.iter()) {
        let (lat, lon) = moos.to_geo(mx, my);
        let (x, y) = ours.to_local(lat, lon);
        let err = (x - wx).hypot(y - wy);
        assert!(
            err < 0.5,
            "waypoint ({wx}, {wy}) comes back at ({x}, {y}): {err} m"
        );
        worst_naive = worst_naive.max((mx - wx).hypot(my - wy));
        worst = worst.max(err);
    }
    eprintln!(
        "MOOS round trip: worst {worst:.2e} m; MOOS x, y differ from ours by up to {worst_naive:.1} m"
    );
    // Copying our x, y straight into MOOS would be off by more (UTM scale, convergence).
    assert!(worst_naive > 0.5, "{worst_naive}");
}

#[test]
fn qgc_wpl_fields() {
    let text = run(Format::QgcWpl);
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("QGC WPL 110"));
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split('\t').collect()).collect();
    assert_eq!(rows.len(), 4);
    let ours = LocalFrame::new(&O);
    for (i, r) in rows.iter().enumerate() {
        assert_eq!(r.len(), 12, "{r:?}");
        assert_eq!(r[0], i.to_string());
        assert_eq!(r[1], if i == 0 { "1" } else { "0" });
        assert_eq!(r[2], if i == 0 { "0" } else { "3" });
        assert_eq!(r[3], "16");
        assert_eq!(r[5], if i == 0 { "0" } else { "5" }, "acceptance radius");
        assert_eq!(r[11], "1");
        let (lat, lon, alt): (f64, f64, f64) = (
            r[8].parse().unwrap(),
            r[9].parse().unwrap(),
            r[10].parse().unwrap(),
        );
        let (x, y) = ours.to_local(lat, lon);
        let (wx, wy, wd) = if i == 0 {
            (50.0, 50.0, 0.0)
        } else {
            WPS[i - 1]
        };
        assert!((x - wx).hypot(y - wy) < 0.01, "row {i}: ({x}, {y})");
        assert_eq!(alt, -wd);
    }
}

#[test]
fn qgc_plan_fields() {
    let v: Value = serde_json::from_str(&run(Format::QgcPlan)).unwrap();
    assert_eq!(v["fileType"], "Plan");
    assert_eq!(v["version"], 1);
    assert_eq!(v["groundStation"], "QGroundControl");
    let m = &v["mission"];
    assert_eq!(
        (
            m["version"].as_u64(),
            m["firmwareType"].as_u64(),
            m["vehicleType"].as_u64()
        ),
        (Some(2), Some(3), Some(12))
    );
    assert!((m["cruiseSpeed"].as_f64().unwrap() - 1.5).abs() < 0.01);
    let home = m["plannedHomePosition"].as_array().unwrap();
    assert_eq!(home.len(), 3);
    let items = m["items"].as_array().unwrap();
    assert_eq!(items.len(), 3);
    let ours = LocalFrame::new(&O);
    for (i, it) in items.iter().enumerate() {
        assert_eq!(it["type"], "SimpleItem");
        assert_eq!(it["command"], 16);
        assert_eq!(it["frame"], 3);
        assert_eq!(it["autoContinue"], true);
        assert_eq!(it["doJumpId"], i + 1);
        let p = it["params"].as_array().unwrap();
        assert_eq!(p.len(), 7);
        assert!(p[3].is_null());
        assert_eq!(p[1], 5.0);
        let (x, y) = ours.to_local(p[4].as_f64().unwrap(), p[5].as_f64().unwrap());
        assert!((x - WPS[i].0).hypot(y - WPS[i].1) < 0.01);
        assert_eq!(p[6].as_f64().unwrap(), -WPS[i].2);
    }
    assert!(v["geoFence"].is_object() && v["rallyPoints"].is_object());
}

#[test]
fn geojson_is_lon_lat_with_depth_in_properties() {
    let v: Value = serde_json::from_str(&run(Format::Geojson)).unwrap();
    assert_eq!(v["type"], "FeatureCollection");
    let f = v["features"].as_array().unwrap();
    let path = &f[0];
    assert_eq!(path["geometry"]["type"], "LineString");
    let coords = path["geometry"]["coordinates"].as_array().unwrap();
    let n = plan_json(true)["states"].as_array().unwrap().len();
    assert_eq!(coords.len(), n);
    for c in coords {
        let c = c.as_array().unwrap();
        assert_eq!(c.len(), 2, "no third element: RFC 7946 altitude is height");
        assert!(
            (c[0].as_f64().unwrap() + 75.97).abs() < 0.05,
            "lon first: {c:?}"
        );
        assert!(
            (c[1].as_f64().unwrap() - 36.86).abs() < 0.05,
            "lat second: {c:?}"
        );
    }
    assert_eq!(path["properties"]["depth_m"].as_array().unwrap().len(), n);
    assert_eq!(path["properties"]["t_s"].as_array().unwrap().len(), n);
    let areas: Vec<&Value> = f
        .iter()
        .filter(|x| x["properties"]["kind"] == "area")
        .collect();
    assert_eq!(areas.len(), 2);
    assert_eq!(areas[1]["properties"]["name"], "a2");
    assert_eq!(areas[1]["properties"]["depth_m"], json!([10.0, 60.0]));
    let ring = areas[0]["geometry"]["coordinates"][0].as_array().unwrap();
    assert_eq!(ring.len(), 5);
    assert_eq!(ring[0], ring[4]);
    // Counterclockwise exterior ring (RFC 7946 right-hand rule): positive shoelace area.
    let pts: Vec<(f64, f64)> = ring
        .iter()
        .map(|p| (p[0].as_f64().unwrap(), p[1].as_f64().unwrap()))
        .collect();
    let area2: f64 = pts
        .windows(2)
        .map(|w| w[0].0 * w[1].1 - w[1].0 * w[0].1)
        .sum();
    assert!(area2 > 0.0);
    assert_eq!(
        f.iter()
            .filter(|x| x["properties"]["kind"] == "waypoint")
            .count(),
        3
    );
}

#[test]
fn csv_rows_match_states() {
    let text = run(Format::Csv);
    let mut lines = text.lines();
    assert_eq!(
        lines.next(),
        Some("t,x,y,depth,heading,speed,lat,lon,label,dfa_state")
    );
    let states = plan_json(true)["states"].as_array().unwrap().clone();
    let rows: Vec<Vec<String>> = lines
        .map(|l| l.split(',').map(str::to_string).collect())
        .collect();
    assert_eq!(rows.len(), states.len());
    let ours = LocalFrame::new(&O);
    for (r, s) in rows.iter().zip(&states) {
        assert_eq!(r.len(), 10);
        let x: f64 = r[1].parse().unwrap();
        assert!((x - s["x"].as_f64().unwrap()).abs() < 1e-3);
        let (lx, ly) = ours.to_local(r[6].parse().unwrap(), r[7].parse().unwrap());
        assert!((lx - x).abs() < 0.01 && (ly - r[2].parse::<f64>().unwrap()).abs() < 0.01);
        let labels: Vec<&str> = s["label"]
            .as_array()
            .unwrap()
            .iter()
            .map(|l| l.as_str().unwrap())
            .collect();
        assert_eq!(r[8], labels.join(";"));
        assert_eq!(r[9], s["dfa_state"].to_string());
    }
    // Without an origin, CSV still works with lat/lon empty.
    let plan = parse_plan(&plan_json(false).to_string()).unwrap();
    let text = export(&plan, Format::Csv).unwrap().text;
    assert!(
        text.lines().nth(1).unwrap().contains(",,,"),
        "{}",
        text.lines().nth(1).unwrap()
    );
}

fn write_plan(dir: &str, v: &Value) -> (PathBuf, PathBuf) {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join(dir);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    let p = d.join("plan.json");
    std::fs::write(&p, v.to_string()).unwrap();
    (d, p)
}

fn cli(args: &[&str]) -> (i32, String, String) {
    let o = Command::new(env!("CARGO_BIN_EXE_auvplan"))
        .args(args)
        .output()
        .unwrap();
    (
        o.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&o.stdout).into(),
        String::from_utf8_lossy(&o.stderr).into(),
    )
}

#[test]
fn cli_export_writes_files_and_exit_codes() {
    let (dir, p) = write_plan("export_cli", &plan_json(true));
    let ps = p.to_str().unwrap();
    let (code, out, _) = cli(&["export", ps, "--format", "qgc-wpl"]);
    assert_eq!(code, 0);
    assert!(out.starts_with("QGC WPL 110\n"));
    let bhv = dir.join("mission.bhv");
    let (code, _, err) = cli(&[
        "export",
        ps,
        "--format",
        "moos",
        "-o",
        bhv.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(
        std::fs::read_to_string(&bhv)
            .unwrap()
            .contains("BHV_Waypoint")
    );
    assert!(
        std::fs::read_to_string(dir.join("mission.moos"))
            .unwrap()
            .contains("LatOrigin")
    );

    let (_, p2) = write_plan("export_cli_noorigin", &plan_json(false));
    for f in ["moos", "qgc-wpl", "qgc-plan", "geojson"] {
        let (code, out, err) = cli(&["export", p2.to_str().unwrap(), "--format", f]);
        assert_eq!(code, 2, "{f}");
        assert!(out.is_empty());
        assert!(err.contains("`origin`"), "{err}");
    }
    let (code, _, _) = cli(&["export", p2.to_str().unwrap(), "--format", "csv"]);
    assert_eq!(code, 0);

    let mut empty = plan_json(true);
    empty["states"] = json!([]);
    empty["status"] = json!("time limit reached");
    let (_, p3) = write_plan("export_cli_empty", &empty);
    let (code, _, err) = cli(&["export", p3.to_str().unwrap(), "--format", "geojson"]);
    assert_eq!(code, 1);
    assert!(err.contains("time limit reached"), "{err}");

    let mut bad = plan_json(true);
    bad["states"][3]["x"] = json!("east");
    let (_, p4) = write_plan("export_cli_bad", &bad);
    let (code, _, err) = cli(&["export", p4.to_str().unwrap(), "--format", "csv"]);
    assert_eq!(code, 2);
    assert!(err.contains("states[3].x"), "{err}");
}

#[test]
fn area_visits_get_targets_inside_their_area() {
    // A path that clips an area's corner, then ends 0.2 m inside a second area's face
    // (as plans do: they stop at the first accepting state).
    let mut states = Vec::new();
    for k in 0..=100 {
        let (x, y) = (f64::from(k) * 2.0, 100.0 + f64::from(k) * 0.5);
        let mut label = vec![];
        if (95.0..=110.0).contains(&x) && (120.0..=200.0).contains(&y) {
            label.push("corner");
        }
        if x >= 199.8 {
            label.push("end");
        }
        let heading = 2.0f64.atan2(0.5).to_degrees();
        states.push(json!({"t": k, "x": x, "y": y, "depth": 10.0, "heading": heading, "speed": 2.0, "label": label, "dfa_state": 0}));
    }
    let v = json!({"mission": "m", "status": "solved", "states": states,
        "areas": [{"name": "corner", "min": [95.0, 120.0, 0.0], "max": [110.0, 200.0, 50.0]},
                  {"name": "end", "min": [199.8, 0.0, 0.0], "max": [400.0, 400.0, 50.0]}],
        "waypoints": [{"x": 100.0, "y": 125.0, "depth": 10.0}, {"x": 200.0, "y": 150.0, "depth": 10.0}]});
    let plan = parse_plan(&v.to_string()).unwrap();
    let legs = auvplan::export::legs(&plan);
    let areas: Vec<_> = legs.iter().filter(|l| l.area.is_some()).collect();
    assert_eq!(areas.len(), 2, "{legs:?}");
    for l in &areas {
        let a = &plan.areas[l.area.unwrap()];
        let margin = (l.x - a.min[0])
            .min(a.max[0] - l.x)
            .min(l.y - a.min[1])
            .min(a.max[1] - l.y);
        assert!(
            margin > l.capture_radius,
            "{} target {l:?}: margin {margin}",
            a.name
        );
    }
    // The last leg goes into `end`, past the plan's final state.
    let last = legs.last().unwrap();
    assert_eq!(last.area, Some(1));
    assert!(last.x > 205.0, "{last:?}");
}

#[test]
fn the_starter_mission_exports_in_every_format() {
    // The starter has a chart origin, so a new user's first plan exports as it is.
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join("export_starter");
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    let plan = d.join("plan.json");
    let starter = concat!(env!("CARGO_MANIFEST_DIR"), "/../missions/starter.toml");
    let (code, _, err) = cli(&["plan", starter, "--out", plan.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    let p = plan.to_str().unwrap();
    let (code, out, err) = cli(&["export", p, "--format", "qgc-wpl"]);
    assert_eq!(code, 0, "{err}");
    assert!(
        out.starts_with("QGC WPL 110\n") && out.lines().count() > 2,
        "{out}"
    );
    let (code, out, err) = cli(&["export", p, "--format", "qgc-plan"]);
    assert_eq!(code, 0, "{err}");
    let v: Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["fileType"], "Plan");
    let (code, out, err) = cli(&["export", p, "--format", "geojson"]);
    assert_eq!(code, 0, "{err}");
    let v: Value = serde_json::from_str(&out).unwrap();
    assert!(!v["features"].as_array().unwrap().is_empty());
    let (code, out, err) = cli(&["export", p, "--format", "moos"]);
    assert_eq!(code, 0, "{err}");
    assert!(
        out.contains("LatOrigin = 36.85") && out.contains("BHV_Waypoint"),
        "{out}"
    );
}
