//! Broken missions: every error names the file, the line (and column for parse
//! errors), the field path, and what was expected. Also `auvplan check` / `render`
//! exit statuses.

use std::path::{Path, PathBuf};
use std::process::Command;

use auvplan::mission::{MissionError, load_valid_mission};

fn starter() -> String {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("../missions/starter.toml");
    std::fs::read_to_string(p).unwrap()
}

fn write_case(name: &str, text: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("mission_errors");
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join(format!("{name}.toml"));
    std::fs::write(&p, text).unwrap();
    p
}

/// The 1-based line of the first occurrence of `needle` in `text`.
fn line_of(text: &str, needle: &str) -> usize {
    let i = text
        .find(needle)
        .unwrap_or_else(|| panic!("{needle:?} not in the text"));
    text[..i].matches('\n').count() + 1
}

struct Case {
    name: &'static str,
    /// Replace the first `from` with `to` in the starter mission.
    from: &'static str,
    to: &'static str,
    field: &'static str,
    says: &'static str,
    /// The error's line is the line holding this text (in the edited file).
    line_at: &'static str,
    /// For parse errors: the exact column.
    col: Option<usize>,
}

const CASES: &[Case] = &[
    Case {
        name: "dwell_not_positive",
        from: "wreck = { min = [650.0, 700.0, 0.0], max = [780.0, 830.0, 200.0] }",
        to: "wreck = { min = [650.0, 700.0, 0.0], max = [780.0, 830.0, 200.0], dwell = -30.0 }",
        field: "areas.wreck.dwell",
        says: "expected a dwell time above 0 and at most 86400 s, found -30",
        line_at: "wreck = ",
        col: None,
    },
    Case {
        name: "polygon_area_not_simple",
        from: "reef = { min = [150.0, 650.0, 0.0], max = [300.0, 800.0, 200.0] }",
        to: "reef = { polygon = [[150.0, 650.0], [300.0, 800.0], [300.0, 650.0], [150.0, 780.0]], depth = [0.0, 200.0] }",
        field: "areas.reef.polygon",
        says: "edges 0 and 2 cross or touch; the outline must be a simple polygon",
        line_at: "reef = ",
        col: None,
    },
    Case {
        name: "polygon_area_two_vertices",
        from: "reef = { min = [150.0, 650.0, 0.0], max = [300.0, 800.0, 200.0] }",
        to: "reef = { polygon = [[150.0, 650.0], [300.0, 800.0]], depth = [0.0, 200.0] }",
        field: "areas.reef.polygon",
        says: "2 vertices; a polygon needs at least 3",
        line_at: "reef = ",
        col: None,
    },
    Case {
        name: "polygon_area_without_depth",
        from: "reef = { min = [150.0, 650.0, 0.0], max = [300.0, 800.0, 200.0] }",
        to: "reef = { polygon = [[150.0, 650.0], [300.0, 650.0], [300.0, 800.0]] }",
        field: "areas.reef",
        says: "with `depth` = [min, max] m",
        line_at: "reef = ",
        col: None,
    },
    Case {
        name: "polygon_area_and_box",
        from: "reef = { min = [150.0, 650.0, 0.0], max = [300.0, 800.0, 200.0] }",
        to: "reef = { min = [150.0, 650.0, 0.0], max = [300.0, 800.0, 200.0], polygon = [[150.0, 650.0], [300.0, 650.0], [300.0, 800.0]], depth = [0.0, 200.0] }",
        field: "areas.reef",
        says: "and no `min`, `max`, `lat` or `lon`",
        line_at: "reef = ",
        col: None,
    },
    Case {
        name: "polygon_obstacle_depth_unordered",
        from: "min = [720.0, 200.0, 0.0]\nmax = [780.0, 260.0, 200.0]",
        to: "polygon = [[720.0, 200.0], [780.0, 200.0], [750.0, 260.0]]\ndepth = [200.0, 0.0]",
        field: "world.obstacles[1].depth",
        says: "expected [min, max] depth in m with min < max, found [200, 0]",
        line_at: "depth = [200.0, 0.0]",
        col: None,
    },
    Case {
        name: "polygon_obstacle_mixed_with_a_box",
        from: "max = [780.0, 260.0, 200.0]",
        to: "max = [780.0, 260.0, 200.0]\npolygon = [[720.0, 200.0], [780.0, 200.0], [750.0, 260.0]]",
        field: "world.obstacles[1]",
        says: "and no sphere or box keys",
        line_at: "[[world.obstacles]]                       # a moored",
        col: None,
    },
    Case {
        name: "missing_field",
        from: "max_decel = 0.5                           # m/s^2\n",
        to: "",
        field: "vehicle.max_decel",
        says: "missing field `max_decel`",
        line_at: "[vehicle]",
        col: None,
    },
    Case {
        name: "unknown_field",
        from: "dt = 1.0 ",
        to: "colour = \"yellow\"\ndt = 1.0 ",
        field: "vehicle.colour",
        says: "unknown field `colour`",
        line_at: "colour = ",
        col: Some(1),
    },
    Case {
        name: "wrong_type",
        from: "altitude = [5.0, 30.0]",
        to: "altitude = [5.0, \"high\"]",
        field: "vehicle.altitude[1]",
        says: "invalid type: string \"high\", expected f64",
        line_at: "altitude = [5.0, \"high\"]",
        col: Some(18),
    },
    Case {
        name: "wrong_type_in_tagged_table",
        from: "period_h = 12.0",
        to: "period_h = \"twelve\"",
        field: "world.currents.period_h",
        says: "expected f64",
        line_at: "period_h = ",
        col: Some(1),
    },
    Case {
        name: "unknown_seafloor_kind",
        from: "kind = \"peaks\"",
        to: "kind = \"mountains\"",
        field: "world.seafloor.kind",
        says: "unknown kind `mountains`, expected one of",
        line_at: "kind = \"mountains\"",
        col: Some(1),
    },
    Case {
        name: "half_an_obstacle",
        from: "radius = 60.0\n",
        to: "",
        field: "world.obstacles[0]",
        says: "expected a sphere (`center` = [x, y, depth] and `radius`), a box",
        line_at: "[[world.obstacles]]",
        col: None,
    },
    Case {
        name: "bad_toml",
        from: "[vehicle]",
        to: "[vehicle",
        field: "",
        says: "not valid TOML",
        line_at: "[vehicle",
        col: Some(9),
    },
    Case {
        name: "area_outside_workspace",
        from: "max = [300.0, 800.0, 200.0]",
        to: "max = [1300.0, 800.0, 200.0]",
        field: "areas.reef",
        says: "is not inside the workspace",
        line_at: "reef = ",
        col: None,
    },
    Case {
        name: "area_keyword_name",
        from: "reef = {",
        to: "U = {",
        field: "areas.U",
        says: "is an LTL keyword",
        line_at: "U = {",
        col: None,
    },
    Case {
        name: "area_bad_identifier",
        from: "reef = {",
        to: "Reef = {",
        field: "areas.Reef",
        says: "is not of the form [a-z_][a-z0-9_]*",
        line_at: "Reef = {",
        col: None,
    },
    Case {
        name: "extent_unordered",
        from: "x = [0.0, 1000.0]",
        to: "x = [1000.0, 0.0]",
        field: "world.x",
        says: "expected [west, east] with the first below the second",
        line_at: "x = [1000.0, 0.0]",
        col: None,
    },
    Case {
        name: "cruise_above_max",
        from: "cruise_speed = 1.5",
        to: "cruise_speed = 3.5",
        field: "vehicle.cruise_speed",
        says: "expected cruise_speed <= max_speed",
        line_at: "cruise_speed = 3.5",
        col: None,
    },
    Case {
        name: "negative_accel",
        from: "max_accel = 0.2",
        to: "max_accel = -0.2",
        field: "vehicle.max_accel",
        says: "expected a positive number",
        line_at: "max_accel = -0.2",
        col: None,
    },
    Case {
        name: "altitude_unordered",
        from: "altitude = [5.0, 30.0]",
        to: "altitude = [30.0, 5.0]",
        field: "vehicle.altitude",
        says: "min altitude, max altitude",
        line_at: "altitude = [30.0, 5.0]",
        col: None,
    },
    Case {
        name: "start_outside_workspace",
        from: "start = { x = 60.0,",
        to: "start = { x = -60.0,",
        field: "vehicle.start",
        says: "is outside the workspace",
        line_at: "start = {",
        col: None,
    },
    Case {
        name: "start_in_obstacle",
        from: "start = { x = 60.0, y = 60.0, depth = 0.0,",
        to: "start = { x = 500.0, y = 520.0, depth = 100.0,",
        field: "vehicle.start",
        says: "is inside world.obstacles[0]",
        line_at: "start = {",
        col: None,
    },
    Case {
        name: "start_near_obstacle",
        from: "start = { x = 60.0, y = 60.0, depth = 0.0,",
        to: "start = { x = 500.0, y = 520.0, depth = 42.0,",
        field: "vehicle.start",
        says: "too close to world.obstacles[0]",
        line_at: "start = {",
        col: None,
    },
    Case {
        name: "start_deeper_than_band",
        from: "start = { x = 60.0, y = 60.0, depth = 0.0,",
        to: "start = { x = 60.0, y = 60.0, depth = 190.0,",
        field: "vehicle.start.depth",
        says: "deeper than the altitude band allows",
        line_at: "start = {",
        col: None,
    },
    Case {
        name: "unreachable_area",
        from: "max = [300.0, 800.0, 200.0]",
        to: "max = [300.0, 800.0, 20.0]",
        field: "areas.reef",
        says: "no depth inside the altitude band reaches this area",
        line_at: "reef = ",
        col: None,
    },
    Case {
        name: "current_too_strong",
        from: "max_speed = 0.3",
        to: "max_speed = 4.0",
        field: "world.currents.max_speed",
        says: "cannot stem it",
        line_at: "max_speed = 4.0",
        col: None,
    },
    Case {
        name: "unknown_proposition",
        from: "F (wreck & F outfall)",
        to: "F (wreck & F outflow)",
        field: "spec",
        says: "unknown proposition 'outflow'",
        line_at: "spec = ",
        // `spec = "` is 8 characters; `outflow` is the formula's 23rd.
        col: Some(31),
    },
    Case {
        name: "spec_syntax",
        from: "F reef & F (wreck & F outfall)",
        to: "F reef & & F wreck",
        field: "spec",
        says: "column 10: expected",
        line_at: "spec = ",
        col: Some(18),
    },
    Case {
        name: "bad_start_time",
        from: "depth = [0.0, 200.0]",
        to: "depth = [0.0, 200.0]\nstart_time = \"tomorrow\"",
        field: "world.start_time",
        says: "expected an RFC 3339 UTC time",
        line_at: "start_time = ",
        col: None,
    },
];

#[test]
fn bad_input_table() {
    let base = starter();
    for c in CASES {
        assert!(
            base.contains(c.from),
            "{}: {:?} not in starter",
            c.name,
            c.from
        );
        let text = base.replacen(c.from, c.to, 1);
        let path = write_case(c.name, &text);
        let err = match auvplan::check::check_mission(&path) {
            Ok(_) => panic!("{}: accepted", c.name),
            Err(e) => e,
        };
        let msg = err.to_string();
        let line = line_of(&text, c.line_at);
        let want_at = match c.col {
            Some(col) => format!("{}:{line}:{col}: ", path.display()),
            None => format!("{}:{line}:", path.display()),
        };
        assert!(
            msg.contains(&want_at),
            "{}: want {want_at:?} in:\n{msg}",
            c.name
        );
        if !c.field.is_empty() {
            assert!(
                msg.contains(&format!(": {}: ", c.field)),
                "{}: want field {} in:\n{msg}",
                c.name,
                c.field
            );
            assert!(
                err.problems().iter().any(|p| p.field == c.field),
                "{}: {:?}",
                c.name,
                err.problems()
            );
        }
        assert!(
            msg.contains(c.says),
            "{}: want {:?} in:\n{msg}",
            c.name,
            c.says
        );
    }
}

#[test]
fn all_problems_are_reported_not_only_the_first() {
    let text = starter()
        .replacen("x = [0.0, 1000.0]", "x = [1000.0, 0.0]", 1)
        .replacen("cruise_speed = 1.5", "cruise_speed = 3.5", 1)
        .replacen("reef = {", "G = {", 1)
        .replacen("clearance = 5.0", "clearance = -1.0", 1);
    let path = write_case("many", &text);
    let Err(MissionError::Invalid { problems, .. }) = load_valid_mission(&path) else {
        panic!("expected Invalid");
    };
    let fields: Vec<&str> = problems.iter().map(|p| p.field.as_str()).collect();
    for f in [
        "world.x",
        "vehicle.cruise_speed",
        "areas.G",
        "vehicle.clearance",
    ] {
        assert!(fields.contains(&f), "{f} missing from {fields:?}");
    }
    assert!(problems.iter().all(|p| p.at.is_some()), "{problems:?}");
}

#[test]
fn vehicle_behaviour_keys_are_checked() {
    let text = starter().replacen(
        "clearance = 5.0",
        "clearance = 5.0\nmin_control_speed = 1.5\nbuoyancy_rate = -0.1",
        1,
    );
    let path = write_case("behaviour", &text);
    let Err(MissionError::Invalid { problems, .. }) = load_valid_mission(&path) else {
        panic!("expected Invalid");
    };
    let fields: Vec<&str> = problems.iter().map(|p| p.field.as_str()).collect();
    for f in ["vehicle.min_control_speed", "vehicle.buoyancy_rate"] {
        assert!(fields.contains(&f), "{f} missing from {fields:?}");
    }
    let m = problems
        .iter()
        .find(|p| p.field == "vehicle.min_control_speed")
        .unwrap();
    assert!(m.message.contains("cruise_speed"), "{m:?}");
}

#[test]
fn spec_only_file_is_valid() {
    let path = write_case(
        "spec_only",
        "name = \"s\"\nspec = \"F a & F b\"\n[areas]\na = { min = [0.0, 0.0, 0.0], max = [1.0, 1.0, 1.0] }\nb = { min = [2.0, 0.0, 0.0], max = [3.0, 1.0, 1.0] }\n",
    );
    let out = auvplan::check::check_mission(&path).unwrap();
    assert!(out.satisfiable());
    assert!(
        out.summary.contains("checked as a spec alone"),
        "{}",
        out.summary
    );
    assert!(out.summary.contains("propositions: a b"), "{}", out.summary);
}

fn auvplan(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_auvplan"))
        .args(args)
        .output()
        .unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn check_exit_statuses() {
    let good = Path::new(env!("CARGO_MANIFEST_DIR")).join("../missions/starter.toml");
    let (code, out, _) = auvplan(&["check", good.to_str().unwrap()]);
    assert_eq!(code, 0, "{out}");
    for want in [
        "workspace  x 0..1000 m",
        "seafloor   peaks",
        "currents   gyres",
        "obstacles  2",
        "reef",
        "altitude band 5..30 m",
        "propositions: reef wreck outfall",
        "states over the full alphabet",
        "states over the world alphabet",
        "satisfiable",
    ] {
        assert!(out.contains(want), "want {want:?} in:\n{out}");
    }

    let unsat = write_case(
        "unsat",
        &starter().replacen(
            "spec = \"F reef & F (wreck & F outfall)\"",
            "spec = \"F reef & G !reef\"",
            1,
        ),
    );
    let (code, out, err) = auvplan(&["check", unsat.to_str().unwrap()]);
    assert_eq!(code, 1, "{out}{err}");
    assert!(out.contains("UNSATISFIABLE") && err.contains("unsatisfiable"));

    let bad = write_case(
        "bad_exit",
        &starter().replacen("dt = 1.0", "dt = \"one\"", 1),
    );
    let (code, _, err) = auvplan(&["check", bad.to_str().unwrap()]);
    assert_eq!(code, 2);
    assert!(err.contains("vehicle.dt: invalid type"), "{err}");

    let (code, _, err) = auvplan(&["check", "/nonexistent/m.toml"]);
    assert_eq!(code, 2);
    assert!(err.contains("/nonexistent/m.toml: cannot read"), "{err}");
}

#[test]
fn render_writes_every_layer() {
    let good = Path::new(env!("CARGO_MANIFEST_DIR")).join("../missions/starter.toml");
    let out = Path::new(env!("CARGO_TARGET_TMPDIR")).join("render-starter.svg");
    let (code, _, err) = auvplan(&[
        "render",
        good.to_str().unwrap(),
        "--svg",
        out.to_str().unwrap(),
        "--time",
        "2.5",
    ]);
    assert_eq!(code, 0, "{err}");
    let svg = std::fs::read_to_string(&out).unwrap();
    for id in [
        "bathymetry",
        "contours",
        "currents",
        "obstacles",
        "areas",
        "start",
        "axes",
        "scale-bar",
        "north-arrow",
        "legend-seafloor",
        "legend-current",
    ] {
        assert!(
            svg.contains(&format!("<g id=\"{id}\">")),
            "layer {id} missing"
        );
    }
    assert!(svg.contains(">reef</text>") && svg.contains("at t = 2.5 h"));

    let (code, _, err) = auvplan(&[
        "render",
        good.to_str().unwrap(),
        "--svg",
        out.to_str().unwrap(),
        "--time=-1",
    ]);
    assert_eq!(code, 2);
    assert!(err.contains("--time"), "{err}");
}
