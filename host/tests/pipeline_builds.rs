//! One build of each artefact per command: the world is counted process-wide, so
//! this file holds a single test (the commands run one after the other).

use std::path::Path;

use auvplan::world::world_builds;

fn starter() -> String {
    concat!(env!("CARGO_MANIFEST_DIR"), "/../missions/starter.toml").to_string()
}

/// World builds while `f` runs.
fn builds(f: impl FnOnce()) -> usize {
    let before = world_builds();
    f();
    world_builds() - before
}

#[test]
fn each_command_builds_its_world_once() {
    let path = starter();
    let n = builds(|| {
        let out = auvplan::plan::plan_file(&path, None, None).expect("plan");
        assert!(!out.svg.is_empty());
    });
    assert_eq!(n, 1, "`auvplan plan` built the world {n} times");

    let out = Path::new(env!("CARGO_TARGET_TMPDIR")).join("pipeline_builds.auvt");
    let n = builds(|| {
        auvplan::compile::compile_to_file(Path::new(&path), &out, &auvplan_core::capacity::LARGE)
            .expect("compile");
    });
    assert_eq!(n, 1, "`auvplan compile` built the world {n} times");

    let n = builds(|| {
        let c = auvplan::check::check_mission(Path::new(&path)).expect("check");
        assert!(c.satisfiable());
    });
    assert_eq!(n, 1, "`auvplan check` built the world {n} times");

    let svg = Path::new(env!("CARGO_TARGET_TMPDIR")).join("pipeline_builds.svg");
    let n = builds(|| {
        let code = auvplan::render::render_command(Path::new(&path), &svg, 0.0);
        assert_eq!(code, std::process::ExitCode::SUCCESS);
    });
    assert_eq!(n, 1, "`auvplan render` built the world {n} times");

    // A pipeline hands out the same artefacts however often they are asked for.
    let n = builds(|| {
        let p = auvplan::pipeline::Pipeline::load(Path::new(&path)).expect("load");
        let a = p.tables().expect("tables").bytes.clone();
        let b = p.tables().expect("tables").bytes.clone();
        assert_eq!(a, b);
        p.spec().expect("spec");
        p.world().expect("world");
    });
    assert_eq!(n, 1, "a pipeline built its world {n} times");
}
