//! Issue 18: an area's own depth band or altitude (`depth_band`, `altitude`), and
//! deadlines (`by` on an area, `recovery.by`): surface areas plan and are visited, the
//! planner meets deadlines, `check` rejects unreachable ones by name, the verifier
//! rejects a late recovery, and bad keys are errors naming the area and field.

use std::path::{Path, PathBuf};

use auvplan::mission::{Mission, load_valid_mission};
use auvplan::plan::{build_tables, decode_tables, plan_tables};
use auvplan_core::planner::{PlanStep, PlannerStatus, VerifyErrorKind};

fn starter_text() -> String {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("../missions/starter.toml");
    std::fs::read_to_string(p).unwrap()
}

/// The starter mission with `edit` applied to its text.
fn starter_with(edit: impl Fn(String) -> String) -> Mission {
    toml::from_str(&edit(starter_text())).unwrap()
}

fn write_case(name: &str, text: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("area_bands_deadlines");
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join(format!("{name}.toml"));
    std::fs::write(&p, text).unwrap();
    p
}

/// Plans `m` with `seed`, re-verifies the plan from the decoded tables and returns
/// its steps and the area index of each name.
fn solve_and_verify(m: &Mission, seed: u64) -> (Vec<PlanStep>, Vec<String>) {
    let t = build_tables(m, Some(seed)).unwrap();
    let run = plan_tables(&t.bytes, Some(seed), 60.0).unwrap();
    assert_eq!(run.status, PlannerStatus::Solved, "{:?}", run.stats);
    let d = decode_tables(&t.bytes).unwrap();
    auvplan::plan::verify_plan(&d, &d.params, &run.steps).unwrap();
    let names = m.areas.keys().cloned().collect();
    (run.steps, names)
}

/// The first step whose label holds area `name`.
fn first_visit<'p>(steps: &'p [PlanStep], names: &[String], name: &str) -> Option<&'p PlanStep> {
    let i = names.iter().position(|n| n == name).unwrap();
    steps.iter().find(|p| p.label & (1u64 << i) != 0)
}

const BUOY: &str =
    "buoy = { min = [430.0, 120.0, 0.0], max = [530.0, 220.0, 1.0], depth_band = [0.0, 1.0] }\n";

#[test]
fn a_surface_area_with_its_own_depth_band_plans_and_is_visited_at_the_surface() {
    let m = starter_with(|s| {
        s.replace(
            "spec = \"F reef & F (wreck & F outfall)\"",
            "spec = \"F buoy & F outfall\"",
        )
        .replace("[vehicle]\n", &format!("{BUOY}\n[vehicle]\n"))
    });
    assert!(m.areas.contains_key("buoy"));
    let (steps, names) = solve_and_verify(&m, 1);
    let p = first_visit(&steps, &names, "buoy").expect("the plan visits the surface area");
    assert!(
        p.state.depth_m <= 1.0,
        "visited at depth {}",
        p.state.depth_m
    );
    assert!(first_visit(&steps, &names, "outfall").is_some());
}

#[test]
fn without_its_own_band_a_surface_area_is_unreachable_for_check() {
    let text = starter_text().replace(
        "[vehicle]\n",
        "buoy = { min = [430.0, 120.0, 0.0], max = [530.0, 220.0, 1.0] }\n\n[vehicle]\n",
    );
    let e = load_valid_mission(&write_case("surface_no_band", &text))
        .unwrap_err()
        .to_string();
    assert!(e.contains("areas.buoy"), "{e}");
    assert!(e.contains("no depth inside the altitude band"), "{e}");
    let ok = starter_text().replace("[vehicle]\n", &format!("{BUOY}\n[vehicle]\n"));
    load_valid_mission(&write_case("surface_band", &ok)).unwrap();
}

#[test]
fn bad_area_band_and_deadline_keys_name_the_area_and_field() {
    for (name, area, field, says) in [
        (
            "both",
            "depth_band = [0.0, 1.0], altitude = [2.0, 5.0]",
            "areas.buoy",
            "not both",
        ),
        (
            "depth_order",
            "depth_band = [3.0, 1.0]",
            "areas.buoy.depth_band",
            "min <= max",
        ),
        (
            "depth_negative",
            "depth_band = [-1.0, 1.0]",
            "areas.buoy.depth_band",
            "0 <= min",
        ),
        (
            "alt_order",
            "altitude = [9.0, 2.0]",
            "areas.buoy.altitude",
            "min <= max",
        ),
        (
            "by_negative",
            "depth_band = [0.0, 1.0], by = -5.0",
            "areas.buoy.by",
            "zero or more",
        ),
        (
            "typo",
            "depth_bands = [0.0, 1.0]",
            "areas.buoy",
            "depth_bands",
        ),
    ] {
        let text = starter_text().replace(
            "[vehicle]\n",
            &format!(
                "buoy = {{ min = [430.0, 120.0, 0.0], max = [530.0, 220.0, 1.0], {area} }}\n\n[vehicle]\n"
            ),
        );
        let e = load_valid_mission(&write_case(name, &text))
            .unwrap_err()
            .to_string();
        assert!(e.contains(field), "{name}: {e}");
        assert!(e.contains(says), "{name}: {e}");
        assert!(e.contains(".toml"), "{name}: names the file: {e}");
    }
    let text = starter_text().replace(
        "dt = 1.0 ",
        "recovery = { x = 60.0, y = 100.0, by = -1.0 }\ndt = 1.0 ",
    );
    let e = load_valid_mission(&write_case("recovery_by_negative", &text))
        .unwrap_err()
        .to_string();
    assert!(e.contains("vehicle.recovery.by"), "{e}");
}

#[test]
fn check_rejects_a_deadline_unreachable_on_the_straight_line_and_names_it() {
    // The outfall is ~ 840 m from the start: at 2.5 + 0.3 m/s at least ~ 300 s.
    let text = starter_text().replace(
        "outfall = { min = [820.0, 380.0, 0.0], max = [940.0, 500.0, 200.0] }",
        "outfall = { min = [820.0, 380.0, 0.0], max = [940.0, 500.0, 200.0], by = 100.0 }",
    );
    let e = load_valid_mission(&write_case("late_outfall", &text))
        .unwrap_err()
        .to_string();
    assert!(e.contains("areas.outfall.by"), "{e}");
    assert!(
        e.contains("area `outfall`") && e.contains("cannot be met"),
        "{e}"
    );
    let text = starter_text().replace(
        "dt = 1.0 ",
        "recovery = { x = 900.0, y = 900.0, by = 30.0 }\ndt = 1.0 ",
    );
    let e = load_valid_mission(&write_case("late_recovery", &text))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("vehicle.recovery.by") && e.contains("cannot be met"),
        "{e}"
    );
    // Reachable deadlines pass.
    let text = starter_text().replace(
        "outfall = { min = [820.0, 380.0, 0.0], max = [940.0, 500.0, 200.0] }",
        "outfall = { min = [820.0, 380.0, 0.0], max = [940.0, 500.0, 200.0], by = 2000.0 }",
    );
    load_valid_mission(&write_case("ok_outfall", &text)).unwrap();
}

#[test]
fn the_verifier_rejects_a_plan_reaching_recovery_after_its_deadline() {
    let m =
        starter_with(|s| s.replace("dt = 1.0 ", "recovery = { x = 60.0, y = 100.0 }\ndt = 1.0 "));
    let t = build_tables(&m, Some(1)).unwrap();
    let run = plan_tables(&t.bytes, Some(1), 60.0).unwrap();
    assert_eq!(run.status, PlannerStatus::Solved);
    let d = decode_tables(&t.bytes).unwrap();
    let end_s = run.steps.last().unwrap().state.t_s;
    let mut params = d.params;
    for (by, ok) in [(end_s + 1.0, true), (end_s - 10.0, false)] {
        params.recovery_by_s = Some(by);
        let r = auvplan::plan::verify_plan(&d, &params, &run.steps);
        if ok {
            r.unwrap();
        } else {
            assert_eq!(r.unwrap_err().kind, VerifyErrorKind::RecoveryLate);
        }
    }
}

#[test]
fn a_deadline_makes_the_plan_visit_its_area_earlier() {
    let spec = |s: String| {
        s.replace(
            "spec = \"F reef & F (wreck & F outfall)\"",
            "spec = \"F reef & F outfall\"",
        )
    };
    let (steps, names) = solve_and_verify(&starter_with(spec), 1);
    let t = |steps: &[PlanStep], names: &[String], n: &str| {
        first_visit(steps, names, n).unwrap().state.t_s
    };
    let (t_reef, t_out) = (t(&steps, &names, "reef"), t(&steps, &names, "outfall"));
    // The area visited second, its box line, and its straight-line distance.
    let (late, late_t, box_line, dist_m) = if t_reef > t_out {
        (
            "reef",
            t_reef,
            "reef = { min = [150.0, 650.0, 0.0], max = [300.0, 800.0, 200.0] }",
            90.0f32.hypot(590.0),
        )
    } else {
        (
            "outfall",
            t_out,
            "outfall = { min = [820.0, 380.0, 0.0], max = [940.0, 500.0, 200.0] }",
            760.0f32.hypot(320.0),
        )
    };
    // Between straight there at max speed (with slack for the launch dive and the
    // currents) and the unconstrained visit.
    let direct_s = dist_m / 2.5;
    let by = (direct_s * 1.15 + 30.0).max(late_t - 30.0);
    assert!(
        by < late_t,
        "{late} at {late_t} s already meets {by} s: no test"
    );
    let with_by = box_line.replace(" }", &format!(", by = {by:.1} }}"));
    let m = starter_with(|s| spec(s).replace(box_line, &with_by));
    assert!(m.areas[late].by.is_some());
    let (steps, names) = solve_and_verify(&m, 1);
    let t_late = t(&steps, &names, late);
    assert!(
        t_late <= by,
        "{late} visited at {t_late} s, after its deadline {by} s"
    );
    assert!(t_late < late_t);
}
