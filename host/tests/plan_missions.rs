//! Every synthetic mission (and every file in missions/) solved under several seeds,
//! each plan passing the core verifier (the planner verifies before reporting Solved;
//! this re-verifies from the decoded tables).

mod plan_common;

use auvplan::plan::{build_tables, decode_tables, plan_tables};
use auvplan_core::planner::{PlannerStatus, WorldEnv, verify};
use plan_common::{Spec, ompl, paper};

fn solve_and_verify(m: &auvplan::mission::Mission, seed: u64) -> f64 {
    let t = build_tables(m, Some(seed)).unwrap();
    let run = plan_tables(&t.bytes, Some(seed), 60.0).unwrap();
    assert_eq!(
        run.status,
        PlannerStatus::Solved,
        "{} seed {seed}: {:?}",
        m.name,
        run.stats
    );
    let d = decode_tables(&t.bytes).unwrap();
    let env = WorldEnv {
        world: &d.world,
        params: &d.params,
        max_current_mps: d.settings.max_current_mps,
    };
    verify(
        &env,
        &d.dfa,
        &d.params,
        &d.params.start,
        &run.steps,
        d.settings.reach_radius_m,
    )
    .unwrap();
    assert!(d.dfa.is_accepting(run.steps.last().unwrap().dfa_state));
    t.build_s + run.planner_s
}

#[test]
fn paper_missions_solve_and_verify() {
    for seed in 1..=3 {
        for (spec, n) in [
            (Spec::Coverage, 3),
            (Spec::Coverage, 5),
            (Spec::Ordered, 4),
            (Spec::Coverage, 10),
        ] {
            solve_and_verify(&paper(spec, n, seed), seed);
        }
    }
}

#[test]
fn ompl_like_missions_solve_and_verify() {
    for seed in 1..=3 {
        for (spec, n) in [
            (Spec::Coverage, 8),
            (Spec::Coverage, 10),
            (Spec::Sequence, 10),
        ] {
            solve_and_verify(&ompl(spec, n, seed), seed);
        }
    }
}

#[test]
fn grid_decomposition_solves_too() {
    let mut m = paper(Spec::Coverage, 3, 1);
    m.planner.decomposition = auvplan::mission::DecompositionKind::Grid;
    m.planner.grid_cells = Some(40);
    solve_and_verify(&m, 1);
}

#[test]
fn missions_directory_solves_under_several_seeds() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../missions");
    let entries = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}: the example missions are gone", dir.display()));
    let mut files: Vec<_> = entries
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    files.sort();
    // A test that finds nothing to test fails: the starter and the paper's 20.
    assert!(
        files.len() >= 20,
        "only {} missions in {}",
        files.len(),
        dir.display()
    );
    for f in files {
        let m = auvplan::plan::load_mission(f.to_str().unwrap()).unwrap();
        for seed in [1, 2, 3] {
            solve_and_verify(&m, seed);
        }
    }
}

#[test]
fn same_seed_same_plan() {
    let m = paper(Spec::Coverage, 4, 2);
    let a = build_tables(&m, Some(5)).unwrap();
    let b = build_tables(&m, Some(5)).unwrap();
    assert_eq!(a.bytes, b.bytes);
    let ra = plan_tables(&a.bytes, None, 60.0).unwrap();
    let rb = plan_tables(&b.bytes, None, 60.0).unwrap();
    assert_eq!(ra.steps, rb.steps);
    assert_eq!(ra.stats, rb.stats);
    let rc = plan_tables(&a.bytes, Some(6), 60.0).unwrap();
    assert_ne!(ra.steps, rc.steps);
}
