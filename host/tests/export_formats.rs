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
        "workspace": {"x": [0.0, 2000.0], "y": [0.0, 2000.0], "depth": [0.0, 80.0]},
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
    assert!(
        fragment.contains("ProcessConfig = pHelmIvP") && fragment.contains("behaviors = plan.bhv"),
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
            "max_depth" => assert_eq!(v.trim(), "80.00"),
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
            "AUVPLAN_STRETCH = 2",
            "AUVPLAN_STRETCH = 3",
            "AUVPLAN_STRETCH = 0",
            "AUVPLAN_DONE = true"
        ]
    );
    for (s, want) in speeds.iter().zip([1.2, 1.5, 1.8]) {
        assert!((s - want).abs() < 0.006, "{speeds:?}");
    }
    assert_eq!(bhv.matches("Behavior = BHV_Waypoint").count(), 3);
    assert_eq!(bhv.matches("Behavior = BHV_ConstantDepth").count(), 3);
    assert!(bhv.contains("condition      = AUVPLAN_STRETCH = 2"));
    assert_eq!(bhv.matches("Behavior = BHV_OpRegion").count(), 1);
    assert_eq!(bhv.matches("Behavior = BHV_MaxDepth").count(), 1);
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
    let all: Vec<Vec<&str>> = lines.map(|l| l.split('\t').collect()).collect();
    for (i, r) in all.iter().enumerate() {
        assert_eq!(r[0], i.to_string(), "items are numbered in order");
    }
    // DO_CHANGE_SPEED before each waypoint here: the three legs' speeds differ.
    let speeds: Vec<f64> = all
        .iter()
        .filter(|r| r[3] == "178")
        .map(|r| {
            assert_eq!((r[2], r[6]), ("2", "-1"), "{r:?}");
            r[5].parse().unwrap()
        })
        .collect();
    assert_eq!(speeds, vec![1.2, 1.5, 1.8]);
    assert_eq!(
        all[1][3], "178",
        "the first speed comes before the first waypoint"
    );
    let rows: Vec<Vec<&str>> = all.into_iter().filter(|r| r[3] != "178").collect();
    assert_eq!(rows.len(), 4);
    let ours = LocalFrame::new(&O);
    for (i, r) in rows.iter().enumerate() {
        assert_eq!(r.len(), 12, "{r:?}");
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
    let all = m["items"].as_array().unwrap();
    for (i, it) in all.iter().enumerate() {
        assert_eq!(it["doJumpId"], i + 1);
    }
    let speeds: Vec<f64> = all
        .iter()
        .filter(|it| it["command"] == 178)
        .map(|it| {
            assert_eq!(it["frame"], 2);
            it["params"][1].as_f64().unwrap()
        })
        .collect();
    assert_eq!(speeds, vec![1.2, 1.5, 1.8]);
    let items: Vec<&Value> = all.iter().filter(|it| it["command"] != 178).collect();
    assert_eq!(items.len(), 3);
    let ours = LocalFrame::new(&O);
    for (i, it) in items.iter().enumerate() {
        assert_eq!(it["type"], "SimpleItem");
        assert_eq!(it["command"], 16);
        assert_eq!(it["frame"], 3);
        assert_eq!(it["autoContinue"], true);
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
    let moos_file = std::fs::read_to_string(dir.join("mission.moos")).unwrap();
    assert!(
        moos_file.contains("LatOrigin") && moos_file.contains("behaviors = mission.bhv"),
        "{moos_file}"
    );
    assert!(moos_file.contains("Community  = mission"), "{moos_file}");
    for bad in ["mission.txt", "mission.moos", "mission"] {
        let (code, _, err) = cli(&[
            "export",
            ps,
            "--format",
            "moos",
            "-o",
            dir.join(bad).to_str().unwrap(),
        ]);
        assert_eq!(code, 2, "{bad}: {err}");
        assert!(
            err.contains("`.bhv`") && err.contains("alpha.moos"),
            "{err}"
        );
    }
    assert!(!dir.join("mission.txt").exists());
    let (code, _, err) = cli(&["export", ps, "--format", "moos", "--depth-tolerance=-1"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("--depth-tolerance"), "{err}");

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
    // Parsed back: at most 2 behaviours per stretch plus the two safety ones, far fewer
    // than one pair per leg, on the plan's track within the default 2 m.
    let v: Value = serde_json::from_str(&std::fs::read_to_string(&plan).unwrap()).unwrap();
    let stretches = bhv_stretches(&out, 200.0);
    check_stretches_follow_plan(&v, &stretches, 2.0);
    let legs = auvplan::export::legs(&parse_plan(&v.to_string()).unwrap()).len();
    let points: usize = stretches.iter().map(|s| s.0.len()).sum();
    eprintln!(
        "starter: {legs} legs -> {points} points in {} stretches",
        stretches.len()
    );
    assert!(
        stretches.len() < legs,
        "{} stretches, {legs} legs",
        stretches.len()
    );
}

/// A stretch read back: (points in our frame, depth set-point, speed).
type StretchBack = (Vec<(f64, f64)>, f64, f64);

/// A behaviour block of a .bhv: its kind and its `key = value` lines, in order.
#[derive(Debug)]
struct Block {
    kind: String,
    params: Vec<(String, String)>,
}

impl Block {
    fn all(&self, key: &str) -> Vec<&str> {
        self.params
            .iter()
            .filter(|(k, _)| k == key)
            .map(|(_, v)| v.as_str())
            .collect()
    }
    fn one(&self, key: &str) -> &str {
        let v = self.all(key);
        assert_eq!(v.len(), 1, "{}: `{key}` {v:?}", self.kind);
        v[0]
    }
}

/// A small .bhv reader of its own (MOOS-IvP's syntax, not the exporter's code):
/// `initialize` lines, and `Behavior = KIND { key = value ... }` blocks; `//` comments.
fn parse_bhv(text: &str) -> (Vec<(String, String)>, Vec<Block>) {
    let (mut init, mut blocks) = (Vec::new(), Vec::new());
    let mut cur: Option<Block> = None;
    let mut open = false;
    for raw in text.lines() {
        let line = raw.split("//").next().unwrap().trim();
        if line.is_empty() {
            continue;
        }
        if let Some(rest) = line.strip_prefix("initialize ") {
            let (k, v) = rest.split_once('=').expect("initialize VAR = value");
            init.push((k.trim().to_string(), v.trim().to_string()));
        } else if line == "{" {
            assert!(cur.is_some() && !open, "a block opens after `Behavior =`");
            open = true;
        } else if line == "}" {
            assert!(open, "unbalanced }}");
            blocks.push(cur.take().unwrap());
            open = false;
        } else {
            let (k, v) = line.split_once('=').unwrap_or_else(|| panic!("{line}"));
            if k.trim() == "Behavior" {
                assert!(cur.is_none(), "nested behaviour");
                cur = Some(Block {
                    kind: v.trim().to_string(),
                    params: Vec::new(),
                });
            } else {
                assert!(open, "a parameter outside a block: {line}");
                let b = cur.as_mut().unwrap();
                b.params.push((k.trim().to_string(), v.trim().to_string()));
            }
        }
    }
    assert!(cur.is_none() && !open, "unterminated block");
    (init, blocks)
}

/// MOOS `points = x,y:x,y:...` back into our frame.
fn moos_points(v: &str) -> Vec<(f64, f64)> {
    let (m, f) = (MoosLocal::new(&O), LocalFrame::new(&O));
    v.split(':')
        .map(|p| {
            let (x, y) = p.split_once(',').unwrap();
            let (lat, lon) = m.to_geo(x.parse().unwrap(), y.parse().unwrap());
            f.to_local(lat, lon)
        })
        .collect()
}

/// The stretches of a .bhv: (points in our frame, depth set-point, speed), checked for
/// the behaviour-count bound, the condition/endflag chain and the safety behaviours.
fn bhv_stretches(bhv: &str, max_depth_m: f64) -> Vec<StretchBack> {
    let (init, blocks) = parse_bhv(bhv);
    assert!(
        init.contains(&("AUVPLAN_STRETCH".into(), "1".into())),
        "{init:?}"
    );
    let wps: Vec<&Block> = blocks.iter().filter(|b| b.kind == "BHV_Waypoint").collect();
    let depths: Vec<&Block> = blocks
        .iter()
        .filter(|b| b.kind == "BHV_ConstantDepth")
        .collect();
    let n = wps.len();
    assert!(n >= 1 && depths.len() == n, "{} and {}", n, depths.len());
    let safety: Vec<&str> = blocks
        .iter()
        .map(|b| b.kind.as_str())
        .filter(|k| !matches!(*k, "BHV_Waypoint" | "BHV_ConstantDepth"))
        .collect();
    assert_eq!(safety, ["BHV_OpRegion", "BHV_MaxDepth"]);
    assert!(blocks.len() <= 2 * n + 2, "{} behaviours", blocks.len());
    let md = blocks.iter().find(|b| b.kind == "BHV_MaxDepth").unwrap();
    assert_eq!(md.one("max_depth").parse::<f64>().unwrap(), max_depth_m);
    let op = blocks.iter().find(|b| b.kind == "BHV_OpRegion").unwrap();
    let poly = op.one("polygon");
    let poly = poly
        .strip_prefix("pts={")
        .unwrap()
        .strip_suffix('}')
        .unwrap();
    assert_eq!(moos_points(poly).len(), 4);
    let mut out = Vec::new();
    for (i, (w, d)) in wps.iter().zip(&depths).enumerate() {
        let k = i + 1;
        let cond = format!("AUVPLAN_STRETCH = {k}");
        assert_eq!(w.all("condition"), ["DEPLOY = true", cond.as_str()]);
        assert_eq!(d.all("condition"), ["DEPLOY = true", cond.as_str()]);
        let next = format!("AUVPLAN_STRETCH = {}", k + 1);
        if k < n {
            assert_eq!(w.all("endflag"), [next.as_str()]);
        } else {
            assert_eq!(
                w.all("endflag"),
                ["AUVPLAN_STRETCH = 0", "AUVPLAN_DONE = true"]
            );
        }
        out.push((
            moos_points(w.one("points")),
            d.one("depth").parse().unwrap(),
            w.one("speed").parse().unwrap(),
        ));
    }
    out
}

/// Checks the stretches against the plan: no zero-length leg from the start on, every
/// point on the plan's track, every stretch's set-point within `tol` of the planned
/// depth at each of its points, and every plan waypoint among the points.
fn check_stretches_follow_plan(plan: &Value, stretches: &[StretchBack], tol: f64) {
    let states = plan["states"].as_array().unwrap();
    let st: Vec<(f64, f64, f64)> = states
        .iter()
        .map(|s| {
            (
                s["x"].as_f64().unwrap(),
                s["y"].as_f64().unwrap(),
                s["depth"].as_f64().unwrap(),
            )
        })
        .collect();
    let mut prev = (st[0].0, st[0].1);
    for (pts, depth, _) in stretches {
        for &p in pts {
            let leg = (p.0 - prev.0).hypot(p.1 - prev.1);
            assert!(leg > 0.1, "a zero-length leg to {p:?}");
            prev = p;
            // A plan state within the area look-ahead whose depth the set-point holds.
            let ok = st.iter().any(|s| {
                (s.0 - p.0).hypot(s.1 - p.1) <= auvplan::export::AREA_LOOKAHEAD_M + 0.5
                    && (s.2 - depth).abs() <= tol + 1e-6
            });
            assert!(ok, "point {p:?} at {depth} m is off the plan's track");
        }
    }
    let all: Vec<(f64, f64)> = stretches.iter().flat_map(|s| s.0.clone()).collect();
    for w in plan["waypoints"].as_array().unwrap() {
        let (x, y) = (w["x"].as_f64().unwrap(), w["y"].as_f64().unwrap());
        let near = all
            .iter()
            .chain(std::iter::once(&(st[0].0, st[0].1)))
            .map(|p| (p.0 - x).hypot(p.1 - y))
            .fold(f64::MAX, f64::min);
        assert!(near < 0.6, "waypoint ({x}, {y}) is not flown: {near} m");
    }
}

/// A plan along many waypoints whose depth drifts slowly, then jumps: with a
/// duplicate waypoint, one at the start, and speeds that change.
fn drifting_plan() -> Value {
    // (x, y, depth, speed of the leg to it)
    let wps: [(f64, f64, f64, f64); 11] = [
        (50.0, 50.0, 0.0, 1.5), // at the start: a zero-length leg
        (200.0, 100.0, 10.0, 1.5),
        (350.0, 100.0, 11.0, 1.5),
        (350.0, 100.0, 11.5, 1.5), // duplicate point
        (500.0, 250.0, 12.5, 1.5),
        (650.0, 250.0, 14.0, 1.5),
        (800.0, 400.0, 30.0, 1.5),
        (900.0, 500.0, 31.0, 2.0),
        (1000.0, 500.0, 29.0, 2.0),
        (1100.0, 600.0, 15.0, 2.0),
        (1200.0, 600.0, 15.5, 2.0),
    ];
    let (mut states, mut helm) = (Vec::new(), Vec::new());
    let (mut x, mut y, mut d, mut t) = (50.0f64, 50.0f64, 0.0f64, 0.0f64);
    for &(wx, wy, wd, sp) in &wps {
        let heading = (wx - x).atan2(wy - y).to_degrees().rem_euclid(360.0);
        helm.push(json!({"t": t, "heading": heading, "speed": sp, "depth": wd}));
        let n = ((wx - x).hypot(wy - y) / 5.0).ceil().max(1.0) as usize;
        for k in 0..n {
            let f = k as f64 / n as f64;
            states.push(json!({"t": t, "x": x + f * (wx - x), "y": y + f * (wy - y),
                "depth": d + f * (wd - d), "heading": heading, "speed": sp, "label": []}));
            t += 5.0 / sp;
        }
        (x, y, d) = (wx, wy, wd);
    }
    states.push(json!({"t": t, "x": x, "y": y, "depth": d, "heading": 0.0, "speed": 2.0}));
    json!({
        "mission": "drift", "status": "solved", "origin": {"lat": O.lat, "lon": O.lon},
        "workspace": {"x": [0.0, 1500.0], "y": [0.0, 1000.0], "depth": [0.0, 60.0]},
        "states": states, "helm": helm,
        "waypoints": wps.iter().map(|&(x, y, d, _)| json!({"x": x, "y": y, "depth": d})).collect::<Vec<_>>(),
    })
}

#[test]
fn moos_stretches_carry_the_track_within_the_depth_tolerance() {
    let v = drifting_plan();
    let plan = parse_plan(&v.to_string()).unwrap();
    for (tol, want) in [(2.0, 3), (0.0, 9), (20.0, 1)] {
        let opts = auvplan::export::ExportOptions {
            depth_tolerance_m: tol,
            bhv_name: "alpha.bhv".into(),
        };
        let out = auvplan::export::export_with(&plan, Format::Moos, &opts).unwrap();
        let stretches = bhv_stretches(&out.text, 60.0);
        // 2 m: 10..14 m, 29..31 m, 15..15.5 m. 0 m: one per point (the start's
        // zero-length leg and the duplicate point dropped). 20 m: 10..31 m fits in
        // 2 x 20 m, so all in one.
        assert_eq!(stretches.len(), want, "tolerance {tol} m");
        check_stretches_follow_plan(&v, &stretches, tol);
        let points: usize = stretches.iter().map(|s| s.0.len()).sum();
        assert_eq!(points, 9, "11 waypoints less the two zero-length legs");
        let file = out.moos_fragment.unwrap();
        assert!(file.contains("behaviors = alpha.bhv"), "{file}");
        assert!(file.contains("Community  = alpha"), "{file}");
    }
    // The first stretch flies 1.5 m/s, the second mostly 2 m/s (length-weighted).
    let stretches = bhv_stretches(&export(&plan, Format::Moos).unwrap().text, 60.0);
    assert_eq!(stretches[0].2, 1.5);
    assert!(
        stretches[1].2 > 1.5 && stretches[1].2 < 2.0,
        "{}",
        stretches[1].2
    );
    assert_eq!(stretches[2].2, 2.0);
}

#[test]
fn qgc_changes_speed_where_the_plan_does() {
    let plan = parse_plan(&drifting_plan().to_string()).unwrap();
    let wpl = export(&plan, Format::QgcWpl).unwrap().text;
    let cmds: Vec<(String, String)> = wpl
        .lines()
        .skip(2)
        .map(|l| {
            let c: Vec<&str> = l.split('\t').collect();
            (c[3].to_string(), c[5].to_string())
        })
        .collect();
    let speeds: Vec<&str> = cmds
        .iter()
        .filter(|c| c.0 == "178")
        .map(|c| c.1.as_str())
        .collect();
    assert_eq!(
        speeds,
        ["1.5", "2"],
        "one at the start, one where it changes"
    );
    assert_eq!(cmds[0].0, "178");
    let v: Value = serde_json::from_str(&export(&plan, Format::QgcPlan).unwrap().text).unwrap();
    let n178 = v["mission"]["items"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|i| i["command"] == 178)
        .count();
    assert_eq!(n178, 2);
}

#[test]
fn a_surfacing_stay_holds_for_its_fix_in_qgc_and_geojson() {
    let mut v = plan_json(true);
    // The second waypoint is a surfacing's stay.
    v["waypoints"][1]["depth"] = json!(0.0);
    v["surfacing"] = json!({"surface_for_s": 30.0, "surface_depth_m": 0.5, "fixes": []});
    let plan = parse_plan(&v.to_string()).unwrap();
    let wpl = export(&plan, Format::QgcWpl).unwrap().text;
    let holds: Vec<(String, String)> = wpl
        .lines()
        .skip(2)
        .filter_map(|l| {
            let c: Vec<&str> = l.split('\t').collect();
            (c[3] == "16").then(|| (c[4].to_string(), c[10].to_string()))
        })
        .collect();
    let held: Vec<_> = holds.iter().filter(|h| h.0 != "0").collect();
    assert_eq!(held.len(), 1, "{holds:?}");
    assert_eq!(held[0], &("30".to_string(), "0".to_string()));
    let plan_doc: Value =
        serde_json::from_str(&export(&plan, Format::QgcPlan).unwrap().text).unwrap();
    let n_held = plan_doc["mission"]["items"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|i| i["command"] == 16 && i["params"][0] == 30.0)
        .count();
    assert_eq!(n_held, 1);
    let gj: Value = serde_json::from_str(&export(&plan, Format::Geojson).unwrap().text).unwrap();
    let n_gj = gj["features"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|f| f["properties"]["hold_s"] == 30.0)
        .count();
    assert_eq!(n_gj, 1);
    // Without surfacing nothing holds.
    let plain = parse_plan(&plan_json(true).to_string()).unwrap();
    let wpl = export(&plain, Format::QgcWpl).unwrap().text;
    assert!(
        wpl.lines()
            .skip(2)
            .all(|l| l.split('\t').nth(4) == Some("0"))
    );
}
