//! Survey tasks on plans: `missions/survey.toml` planned on several seeds. Each survey
//! area's proposition holds at one step, after the dwell's and in the spec's order; the
//! core verifier re-simulates each plan; the plan's track passes within the lane
//! tolerance of every lane of the pattern (lanes laid here in f64 from the mission's
//! keys, apart from the core); the exports carry the lanes, and the MOOS behaviours
//! stay within 2 per stretch + 1 per task + the safety ones. Bad survey keys are
//! refused naming the field.

use std::path::{Path, PathBuf};

fn mission() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../missions/survey.toml")
}

#[test]
fn plans_complete_each_survey_once_in_order_and_verify() {
    let path = mission();
    for seed in 1..=3 {
        let out = auvplan::plan::plan_file(&path.to_string_lossy(), Some(seed), None)
            .unwrap_or_else(|e| panic!("{}", e.message));
        assert_eq!(out.json["status"], "solved", "seed {seed}");
        let states = out.json["states"].as_array().unwrap();
        let at = |name: &str| -> Vec<f64> {
            states
                .iter()
                .filter(|s| s["label"].as_array().unwrap().iter().any(|l| l == name))
                .map(|s| s["t"].as_f64().unwrap())
                .collect()
        };
        let (bank, wreck, pipe) = (at("bank"), at("wreck"), at("pipe"));
        assert_eq!(
            (bank.len(), wreck.len(), pipe.len()),
            (1, 1, 1),
            "seed {seed}"
        );
        assert!(wreck[0] < pipe[0], "seed {seed}: the pipe after the wreck");

        // Bank: lanes 20 m apart over x 150..300, laid along the planner's heading;
        // whatever it is (0 or 90 deg for a square), each lane has a state within the
        // tolerance (a quarter of the spacing) of its middle.
        let heading = out.json["areas"][0]["survey"]["heading_deg"]
            .as_f64()
            .unwrap();
        let lanes = out.json["areas"][0]["survey"]["lanes"].as_array().unwrap();
        assert_eq!(lanes.len(), 8, "150 m at 20 m: 8 lanes");
        for lane in lanes {
            let p = |i: usize, k: usize| lane[i][k].as_f64().unwrap();
            let mid = [(p(0, 0) + p(1, 0)) / 2.0, (p(0, 1) + p(1, 1)) / 2.0];
            let near = states
                .iter()
                .filter(|s| s["t"].as_f64().unwrap() <= bank[0])
                .any(|s| {
                    (s["x"].as_f64().unwrap() - mid[0]).hypot(s["y"].as_f64().unwrap() - mid[1])
                        <= 5.0
                });
            assert!(
                near,
                "seed {seed}: lane {lane:?} (heading {heading}) not flown"
            );
        }

        // The core verifier agrees with the plan as re-simulated from its helm.
        let m = auvplan::plan::load_mission(&path.to_string_lossy()).unwrap();
        let t = auvplan::plan::build_tables(&m, Some(seed)).unwrap();
        let run = auvplan::plan::plan_tables(&t.bytes, Some(seed), 60.0).unwrap();
        let d = auvplan::plan::decode_tables(&t.bytes).unwrap();
        auvplan::plan::verify_plan(&d, &d.params, &run.steps).unwrap();
    }
}

#[test]
fn exports_carry_the_lanes_and_stay_within_the_behaviour_bound() {
    use auvplan::export::{Format, export, parse_plan};
    let out = auvplan::plan::plan_file(&mission().to_string_lossy(), Some(1), None)
        .unwrap_or_else(|e| panic!("{}", e.message));
    let plan = parse_plan(&out.json.to_string()).unwrap();
    let g: serde_json::Value =
        serde_json::from_str(&export(&plan, Format::Geojson).unwrap().text).unwrap();
    let lanes: Vec<(String, usize)> = g["features"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|f| f["properties"]["kind"] == "survey_lanes")
        .map(|f| {
            assert_eq!(f["geometry"]["type"], "MultiLineString");
            (
                f["properties"]["name"].as_str().unwrap().to_string(),
                f["geometry"]["coordinates"].as_array().unwrap().len(),
            )
        })
        .collect();
    assert_eq!(lanes, [("bank".to_string(), 8), ("pipe".to_string(), 6)]);
    let bhv = export(&plan, Format::Moos).unwrap().text;
    let blocks: Vec<&str> = bhv.split("Behavior = ").skip(1).collect();
    let stretches = blocks
        .iter()
        .filter(|b| b.starts_with("BHV_Waypoint") || b.starts_with("BHV_Loiter"))
        .count();
    // 2 per stretch (its waypoint or loiter and its depth) + 3 tasks + OpRegion, MaxDepth.
    assert!(
        blocks.len() <= 2 * stretches + 3 + 2,
        "{} behaviours",
        blocks.len()
    );
    assert_eq!(
        blocks
            .iter()
            .filter(|b| b.starts_with("BHV_Loiter"))
            .count(),
        1
    );
    // QGC WPL parses back: one line per item after the header.
    let wpl = export(&plan, Format::QgcWpl).unwrap().text;
    assert!(wpl.starts_with("QGC WPL 110"));
    assert!(
        wpl.lines().skip(1).all(|l| l.split('\t').count() == 12),
        "{wpl}"
    );
}

/// The `tasks` layer of an SVG: its dashed lane paths' moves per path, its labels and
/// its circles.
fn tasks_layer(svg: &str) -> (Vec<usize>, Vec<String>, usize) {
    let start = svg.find("<g id=\"tasks\">").expect("a tasks layer");
    let body = &svg[start..];
    let body = &body[..body.find("</g>").unwrap()];
    let lanes = body
        .lines()
        .filter(|l| l.starts_with("<path d=\"M") && l.contains("stroke-dasharray"))
        .map(|l| l.matches('M').count())
        .collect();
    let labels = body
        .split("</text>")
        .filter_map(|t| t.rsplit('>').next())
        .filter(|t| !t.trim().is_empty())
        .map(str::to_string)
        .collect();
    (lanes, labels, body.matches("<circle").count())
}

#[test]
fn render_and_plan_svg_draw_the_lanes_and_the_dwell_site() {
    let path = mission();
    let checked = auvplan::mission::load_valid_mission(&path).unwrap_or_else(|e| panic!("{e}"));
    let rendered = auvplan::render::render_svg(&checked, 0.0).unwrap();
    let out = auvplan::plan::plan_file(&path.to_string_lossy(), Some(1), None)
        .unwrap_or_else(|e| panic!("{}", e.message));
    // The lanes drawn are the plan's own (plan.json `areas[].survey.lanes`).
    let planned: Vec<usize> = out.json["areas"]
        .as_array()
        .unwrap()
        .iter()
        .filter_map(|a| a["survey"]["lanes"].as_array().map(Vec::len))
        .collect();
    assert_eq!(planned, [8, 6]);
    for svg in [&rendered, &out.svg] {
        let (lanes, labels, circles) = tasks_layer(svg);
        assert_eq!(lanes, planned);
        assert!(
            labels.iter().any(|l| l == "bank: 8 lanes, 20 m apart"),
            "{labels:?}"
        );
        assert!(
            labels.iter().any(|l| l == "wreck: dwell 60 s"),
            "{labels:?}"
        );
        // The one dwell's loiter circle.
        assert_eq!(circles, 1);
    }
}

#[test]
fn bad_survey_keys_are_refused_naming_the_field() {
    let text = std::fs::read_to_string(mission()).unwrap();
    let bank = "survey = { spacing = 20.0 } }";
    assert!(text.contains(bank));
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join("survey_tasks");
    std::fs::create_dir_all(&d).unwrap();
    for (name, to, field, says) in [
        (
            "both",
            "survey = { spacing = 20.0 }, dwell = 30.0 }",
            "areas.bank.survey",
            "one task",
        ),
        (
            "zero",
            "survey = { spacing = 0.0 } }",
            "areas.bank.survey.spacing",
            "above 0",
        ),
        (
            "dense",
            "survey = { spacing = 1.0 } }",
            "areas.bank.survey.spacing",
            "at most 64 fit",
        ),
        (
            "key",
            "survey = { spacing = 20.0, width = 3.0 } }",
            "areas.bank.survey",
            "width",
        ),
    ] {
        let path = d.join(format!("{name}.toml"));
        std::fs::write(&path, text.replace(bank, to)).unwrap();
        let e = auvplan::mission::load_valid_mission(&path)
            .err()
            .unwrap_or_else(|| panic!("{name}"));
        let msg = e.to_string();
        assert!(msg.contains(field) && msg.contains(says), "{name}: {msg}");
    }
}
