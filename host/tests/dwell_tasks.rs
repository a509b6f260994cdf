//! Dwell tasks end to end: `missions/wreck-dwell.toml` with a navigation margin,
//! planned on several seeds. Apart from the core and in f64, each plan is checked to
//! hold the wreck's 90 s and the outfall's 30 s inside their boxes (the margin in)
//! without leaving, to keep out of the outfall until the wreck's dwell is done, and to
//! label each dwell area at one step only; the core verifier re-simulates each plan.

use std::path::{Path, PathBuf};

/// The boxes and dwells of `missions/wreck-dwell.toml`, as written there.
const WRECK: ([f64; 2], [f64; 2], f64) = ([650.0, 700.0], [780.0, 830.0], 90.0);
const OUTFALL: ([f64; 2], [f64; 2], f64) = ([820.0, 380.0], [940.0, 500.0], 30.0);
const MARGIN_M: f64 = 1.5;

/// The mission with the margin, written as `tag`.toml (one file per test: they run
/// in parallel).
fn mission(tag: &str) -> PathBuf {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let text = std::fs::read_to_string(root.join("missions/wreck-dwell.toml")).unwrap();
    for line in [
        "wreck = { min = [650.0, 700.0, 0.0], max = [780.0, 830.0, 200.0], dwell = 90.0 }",
        "outfall = { min = [820.0, 380.0, 0.0], max = [940.0, 500.0, 200.0], dwell = 30.0 }",
    ] {
        assert!(text.contains(line), "the mission changed: {line}");
    }
    let text = text.replace(
        "clearance = 5.0 ",
        &format!("nav_uncertainty = {MARGIN_M}\nclearance = 5.0 "),
    );
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join("dwell_tasks");
    std::fs::create_dir_all(&d).unwrap();
    let path = d.join(format!("{tag}.toml"));
    std::fs::write(&path, text).unwrap();
    path
}

fn inside(b: &([f64; 2], [f64; 2], f64), p: [f64; 2], inset: f64) -> bool {
    (0..2).all(|k| p[k] >= b.0[k] + inset && p[k] <= b.1[k] - inset)
}

/// The longest run of consecutive states inside `b` (by `inset`) ending at or before
/// `until_s`, s.
fn longest_stay_s(states: &[(f64, [f64; 2])], b: &([f64; 2], [f64; 2], f64), inset: f64) -> f64 {
    let (mut best, mut since) = (0.0f64, None);
    for &(t, p) in states {
        if inside(b, p, inset) {
            let t0 = *since.get_or_insert(t);
            best = best.max(t - t0);
        } else {
            since = None;
        }
    }
    best
}

#[test]
fn plans_hold_each_dwell_inside_the_box_and_keep_the_order() {
    let path = mission("plans");
    for seed in 1..=3 {
        let out = auvplan::plan::plan_file(&path.to_string_lossy(), Some(seed), None)
            .unwrap_or_else(|e| panic!("{}", e.message));
        assert_eq!(out.json["status"], "solved", "seed {seed}");
        let states: Vec<(f64, [f64; 2], Vec<String>)> = out.json["states"]
            .as_array()
            .unwrap()
            .iter()
            .map(|s| {
                let labels = s["label"].as_array().unwrap();
                (
                    s["t"].as_f64().unwrap(),
                    [s["x"].as_f64().unwrap(), s["y"].as_f64().unwrap()],
                    labels
                        .iter()
                        .map(|l| l.as_str().unwrap().to_string())
                        .collect(),
                )
            })
            .collect();
        let at = |name: &str| -> Vec<f64> {
            states
                .iter()
                .filter(|s| s.2.iter().any(|l| l == name))
                .map(|s| s.0)
                .collect()
        };
        let (wreck_at, outfall_at) = (at("wreck"), at("outfall"));
        assert_eq!(wreck_at.len(), 1, "seed {seed}: `wreck` holds at one step");
        assert_eq!(
            outfall_at.len(),
            1,
            "seed {seed}: `outfall` holds at one step"
        );
        // The outfall box is kept out of until the wreck's dwell is done.
        let first_in_outfall = states
            .iter()
            .find(|s| inside(&OUTFALL, s.1, 0.0))
            .map(|s| s.0)
            .unwrap();
        assert!(first_in_outfall > wreck_at[0], "seed {seed}");
        // Up to each dwell's step, a stay inside its box, the margin in, of the dwell.
        for (b, t) in [(&WRECK, wreck_at[0]), (&OUTFALL, outfall_at[0])] {
            let upto: Vec<(f64, [f64; 2])> = states
                .iter()
                .filter(|s| s.0 <= t)
                .map(|s| (s.0, s.1))
                .collect();
            let held = longest_stay_s(&upto, b, MARGIN_M);
            assert!(held >= b.2, "seed {seed}: held {held} s of {} s", b.2);
        }
        // The core verifier agrees with the plan as re-simulated from its helm.
        let m = auvplan::plan::load_mission(&path.to_string_lossy()).unwrap();
        let t = auvplan::plan::build_tables(&m, Some(seed)).unwrap();
        let run = auvplan::plan::plan_tables(&t.bytes, Some(seed), 60.0).unwrap();
        let d = auvplan::plan::decode_tables(&t.bytes).unwrap();
        auvplan::plan::verify_plan(&d, &d.params, &run.steps).unwrap();
        // A dwell is flown, never hovered: under way through every step of it.
        let min = d.params.min_control_speed_mps;
        assert!(
            run.steps
                .iter()
                .skip(5)
                .all(|p| p.state.depth_m < 1.0 || p.state.speed_mps >= min)
        );
    }
}

#[test]
fn exports_fly_each_dwell_as_a_loiter_or_a_hold() {
    use auvplan::export::{Format, export, parse_plan};
    let path = mission("exports");
    let out = auvplan::plan::plan_file(&path.to_string_lossy(), Some(1), None)
        .unwrap_or_else(|e| panic!("{}", e.message));
    let plan = parse_plan(&out.json.to_string()).unwrap();
    let dwells: Vec<f64> = plan.areas.iter().filter_map(|a| a.dwell_s).collect();
    assert_eq!(dwells, [90.0, 30.0]);

    // MOOS: one BHV_Loiter per dwell, on a circle inside its box, for at least the
    // dwell; the behaviour count stays within 2 per stretch + 1 per task + OpRegion
    // and MaxDepth.
    let bhv = export(&plan, Format::Moos).unwrap().text;
    let blocks: Vec<&str> = bhv.split("Behavior = ").skip(1).collect();
    let loiters: Vec<&&str> = blocks
        .iter()
        .filter(|b| b.starts_with("BHV_Loiter"))
        .collect();
    assert_eq!(loiters.len(), 2, "{bhv}");
    let waypoints = blocks
        .iter()
        .filter(|b| b.starts_with("BHV_Waypoint"))
        .count();
    assert!(blocks.len() <= 2 * (waypoints + loiters.len()) + 2, "{bhv}");
    for (l, want) in loiters.iter().zip(dwells) {
        let field = |k: &str| -> f64 {
            let line = l.lines().find(|x| x.trim_start().starts_with(k)).unwrap();
            let v = line.split('=').nth(1).unwrap().trim();
            v.parse().unwrap_or_else(|_| panic!("{k}: {line}"))
        };
        assert!(field("duration ") >= want, "{l}");
    }
    // QGC .plan: each dwell is a waypoint held (param 1) for its time.
    let qgc: serde_json::Value =
        serde_json::from_str(&export(&plan, Format::QgcPlan).unwrap().text).unwrap();
    let holds: Vec<f64> = qgc["mission"]["items"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|i| i["command"] == 16)
        .map(|i| i["params"][0].as_f64().unwrap())
        .filter(|h| *h > 0.0)
        .collect();
    assert_eq!(holds, [90.0, 30.0]);
    // GeoJSON: the stations as loiter points, inside their boxes.
    let g: serde_json::Value =
        serde_json::from_str(&export(&plan, Format::Geojson).unwrap().text).unwrap();
    let loiter_points = g["features"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|f| f["properties"]["kind"] == "loiter")
        .count();
    assert_eq!(loiter_points, 2);
    let legs = auvplan::export::legs(&plan);
    for (b, hold) in [(&WRECK, 90.0), (&OUTFALL, 30.0)] {
        let st = legs.iter().find(|l| l.hold_s == hold).unwrap();
        assert!(
            inside(b, [st.x, st.y], st.loiter_radius_m.min(20.0)),
            "{st:?}"
        );
    }
}

#[test]
fn check_warns_of_a_dwell_area_too_small_to_loiter_in_and_of_a_dwell_name_as_a_guard() {
    let shipped = mission("check");
    let text = std::fs::read_to_string(&shipped).unwrap();
    let small = text.replace(
        "wreck = { min = [650.0, 700.0, 0.0], max = [780.0, 830.0, 200.0], dwell = 90.0 }",
        "wreck = { min = [650.0, 700.0, 0.0], max = [662.0, 712.0, 200.0], dwell = 90.0 }",
    );
    let guard = text.replace("(!outfall_inside U wreck)", "(!outfall U wreck)");
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join("dwell_tasks");
    for (name, text, want) in [
        (
            "small.toml",
            small,
            "areas.wreck.dwell: the area's deepest inside point",
        ),
        (
            "guard.toml",
            guard,
            "task area `outfall` holds only at the step",
        ),
    ] {
        let path = d.join(name);
        std::fs::write(&path, text).unwrap();
        let m = auvplan::mission::load_valid_mission(&path).unwrap_or_else(|e| panic!("{e}"));
        assert!(
            m.file.mission.warnings.iter().any(|w| w.contains(want)),
            "{name}: {:?}",
            m.file.mission.warnings
        );
    }
    // The mission as shipped draws neither.
    let m = auvplan::mission::load_valid_mission(&shipped).unwrap();
    assert!(
        !m.file.mission.warnings.iter().any(|w| w.contains("dwell")),
        "{:?}",
        m.file.mission.warnings
    );
}
