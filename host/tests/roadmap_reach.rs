//! An area walled off from the start by a keep-out: `check`, `plan` and `run` say
//! which areas the spec needs that the roadmap cannot reach, and the search indeed
//! fails; a spec that can do without them, and the example missions, get no warning.

use std::path::{Path, PathBuf};

use auvplan::pipeline::Pipeline;
use auvplan_core::planner::PlannerStatus;

fn corridor() -> String {
    std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../missions/keepout-corridor.toml"
    ))
    .expect("keepout-corridor.toml")
}

/// `keepout-corridor.toml` with `edit` applied, written under `name`.
fn mission(name: &str, edit: impl Fn(String) -> String) -> PathBuf {
    let p = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    std::fs::write(&p, edit(corridor())).expect("write mission");
    p
}

/// The cable run from edge to edge: `a` and `b` (east of it) are cut off, `c` is not.
fn walled(s: String) -> String {
    s.replace(
        "cable = { min = [600.0, 0.0, 0.0], max = [700.0, 1500.0, 100.0] }",
        "cable = { min = [600.0, 0.0, 0.0], max = [700.0, 2000.0, 100.0] }",
    )
}

fn names(p: &Pipeline, mask: u64) -> Vec<String> {
    p.mission()
        .areas
        .keys()
        .enumerate()
        .filter(|(i, _)| mask & (1u64 << i) != 0)
        .map(|(_, n)| n.clone())
        .collect()
}

#[test]
fn a_walled_off_area_the_spec_needs_is_named_and_the_search_fails() {
    for kind in ["prm", "grid"] {
        let path = mission(&format!("walled-{kind}.toml"), |s| {
            walled(s).replace(
                "samples = 400",
                &format!("samples = 400\ndecomposition = \"{kind}\""),
            )
        });
        let p = Pipeline::load(&path).expect("load");
        let u = p.tables().expect("tables").unreached;
        assert_eq!(names(&p, u.cut_off), ["a", "b"], "{kind}");
        assert_eq!(u.no_free_point, 0, "{kind}");
        let w = p.roadmap_warning().expect("a warning");
        assert!(w.contains("`a`, `b`") && !w.contains("`c`"), "{kind}: {w}");

        let c = auvplan::check::check_mission(&path).expect("check");
        assert!(
            c.summary.contains("no point of `a`, `b` in reach"),
            "{kind}: {}",
            c.summary
        );
        assert!(c.summary.contains(&format!("warning    {w}")), "{kind}");

        // The warning is true: the search does not find a plan.
        let out = auvplan::plan::plan_file(path.to_str().expect("utf-8"), None, Some(5.0))
            .expect("plan runs");
        assert_ne!(out.run.status, PlannerStatus::Solved, "{kind}");
    }
}

#[test]
fn a_spec_that_can_do_without_the_walled_off_areas_gets_no_warning() {
    let path = mission("walled-choice.toml", |s| {
        walled(s).replace(
            "spec = \"(!b & !c) U (a & (!c U (b & F c))) & G !cable\"",
            "spec = \"(F a | F c) & G !cable\"",
        )
    });
    let p = Pipeline::load(&path).expect("load");
    assert_eq!(
        names(&p, p.tables().expect("tables").unreached.any()),
        ["a", "b"]
    );
    assert_eq!(p.roadmap_warning(), None);
    let out = auvplan::plan::plan_file(path.to_str().expect("utf-8"), None, Some(5.0))
        .expect("plan runs");
    assert_eq!(out.run.status, PlannerStatus::Solved);
}

#[test]
fn the_example_missions_reach_every_area() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../missions");
    for name in [
        "starter.toml",
        "keepout-corridor.toml",
        "coverage-30.toml",
        "survey-day.toml",
        "test-worlds/shelf-sampling-24.toml",
        "test-worlds/receiver-download-16.toml",
    ] {
        let p = Pipeline::load(&Path::new(dir).join(name)).expect("load");
        let u = p.tables().expect("tables").unreached;
        assert_eq!(u.any(), 0, "{name}: {:?}", names(&p, u.any()));
        assert_eq!(p.roadmap_warning(), None, "{name}");
    }
}
