//! Every synthetic mission (and every file in missions/) solved under several seeds,
//! each plan passing the core verifier (the planner verifies before reporting Solved;
//! this re-verifies from the decoded tables).

mod plan_common;

use auvplan::plan::{build_tables, decode_tables, plan_tables};
use auvplan_core::planner::PlannerStatus;
use plan_common::{Spec, ompl, paper};

/// The path of `missions/test-worlds/<name>`.
fn test_world(name: &str) -> String {
    format!(
        "{}/../missions/test-worlds/{name}",
        env!("CARGO_MANIFEST_DIR")
    )
}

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
    auvplan::plan::verify_plan_with(&d, &d.params, &run.steps, &run.tuples).unwrap();
    // The plan's labels satisfy the spec: stepped through the tables' automaton from
    // its initial state (a composite's, tuple by tuple), it ends accepting.
    match (d.dfa(), &d.composite) {
        (Some(dfa), _) => {
            let z = run
                .steps
                .iter()
                .fold(dfa.initial(), |z, s| dfa.step(z, s.label).unwrap());
            assert!(dfa.is_accepting(z), "{} seed {seed}", m.name);
        }
        (None, Some(c)) => {
            let t = run
                .steps
                .iter()
                .fold(c.initial(), |t, s| c.step(t, s.label).unwrap());
            assert!(c.is_accepting(t), "{} seed {seed}", m.name);
        }
        (None, None) => panic!("no automaton"),
    }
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

/// plan.json's tour reference: the order it reports is one the spec accepts (the
/// sequence's own order for an ordered mission), keep-out areas are not in it, and a
/// plan's length stays within a band of it (coverage-10's plans were measured at
/// 1.08-1.19x; a plan far off either way means the reference or the plan is wrong).
#[test]
fn the_tour_reference_follows_the_spec_and_plans_are_near_it() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../missions");
    for (file, ordered) in [
        ("coverage-10.toml", false),
        ("ordered-10.toml", true),
        ("keepout-corridor.toml", false),
    ] {
        let m = auvplan::plan::load_mission(dir.join(file).to_str().unwrap()).unwrap();
        let t = build_tables(&m, Some(1)).unwrap();
        let run = plan_tables(&t.bytes, Some(1), 60.0).unwrap();
        let d = decode_tables(&t.bytes).unwrap();
        let v = auvplan::plan::plan_json(file, None, &d, &run, 0.0);
        let order: Vec<String> = v["tour_reference"]["order"]
            .as_array()
            .unwrap_or_else(|| panic!("{file}: no tour reference: {}", v["tour_reference"]))
            .iter()
            .map(|s| s.as_str().unwrap().to_string())
            .collect();
        // Run the DFA on the order, one area's label at a time.
        let mut z = d
            .dfa()
            .unwrap()
            .step(d.dfa().unwrap().initial(), 0)
            .unwrap();
        for name in &order {
            let i = d.dfa().unwrap().prop_index(name).unwrap();
            z = d.dfa().unwrap().step(z, 1 << i).unwrap();
            z = d.dfa().unwrap().step(z, 0).unwrap();
        }
        assert!(
            d.dfa().unwrap().is_accepting(z),
            "{file}: order {order:?} not accepted"
        );
        if ordered {
            let expected: Vec<String> = (1..=10).map(|i| format!("a{i}")).collect();
            assert_eq!(order, expected, "{file}");
        }
        if file.starts_with("keepout") {
            // `G !cable` is never visited; a, b, c are ordered by the until-formulas.
            assert_eq!(order, ["a", "b", "c"], "{file}");
        }
        let ratio = v["cost"]["length_over_tour"].as_f64().unwrap();
        let limit = if file.starts_with("keepout") {
            2.0
        } else {
            1.3
        };
        assert!(
            (0.97..limit).contains(&ratio),
            "{file}: plan {} m against a tour reference of {} m",
            v["cost"]["length_m"],
            v["cost"]["tour_reference_m"]
        );
    }
}

/// Coverage of 20 and 30 areas (the composite automaton): every plan re-verified
/// from the tables and accepted tuple by tuple, the visit moves kept on every seed,
/// and the median length within 1.15x the tour reference (issue 19's target; before
/// the moves, coverage-30's median was 1.24x).
#[test]
fn wide_coverage_plans_come_within_the_tour_target() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../missions");
    for file in ["coverage-20.toml", "coverage-30.toml"] {
        let m = auvplan::plan::load_mission(dir.join(file).to_str().unwrap()).unwrap();
        let mut ratios = Vec::new();
        for seed in 1..=5 {
            solve_and_verify(&m, seed);
            let t = build_tables(&m, Some(seed)).unwrap();
            let run = plan_tables(&t.bytes, Some(seed), 60.0).unwrap();
            assert!(
                run.stats.visit_moves_kept > 0,
                "{file} seed {seed}: {:?}",
                run.stats
            );
            let d = decode_tables(&t.bytes).unwrap();
            let v = auvplan::plan::plan_json(file, None, &d, &run, 0.0);
            ratios.push(v["cost"]["length_over_tour"].as_f64().unwrap());
        }
        ratios.sort_by(f64::total_cmp);
        assert!(
            ratios[2] <= 1.15,
            "{file}: lengths over the tour {ratios:?}"
        );
        assert!(ratios[0] >= 0.97, "{file}: below the reference {ratios:?}");
    }
}

/// An operator's day past the single DFA with a keep-out and a recovery point:
/// twenty-four stations in any order, never through the anchorage, back to the boat,
/// with a 3 m navigation uncertainty. Every seed plans, re-verified, within the tour
/// target.
#[test]
fn a_shelf_sampling_day_plans_with_its_keep_out_and_recovery() {
    let path = test_world("shelf-sampling-24.toml");
    let m = auvplan::plan::load_mission(&path).unwrap();
    for seed in 1..=3 {
        solve_and_verify(&m, seed);
        let t = build_tables(&m, Some(seed)).unwrap();
        let run = plan_tables(&t.bytes, Some(seed), 60.0).unwrap();
        let d = decode_tables(&t.bytes).unwrap();
        let v = auvplan::plan::plan_json("shelf-sampling-24.toml", None, &d, &run, 0.0);
        let ratio = v["cost"]["length_over_tour"].as_f64().unwrap();
        assert!((0.97..1.15).contains(&ratio), "seed {seed}: {ratio}");
    }
}

/// An operator's mission past the single DFA: eighteen stations and a cable kept out
/// that splits the shelf but for its west end. Seed 2's roadmap has a region whose
/// cell reaches across the cable into st2, which made the tour guide's sum of legs
/// drop toward st2 and rise by the detour after it: the tree filled up north of the
/// cable. The guide's chain distances (`tour_guide.rs`) plan every seed.
#[test]
fn a_cable_shelf_survey_plans_under_every_seed() {
    let path = test_world("cable-shelf-18.toml");
    let m = auvplan::plan::load_mission(&path).unwrap();
    for seed in 1..=10 {
        solve_and_verify(&m, seed);
    }
}

/// An operator's mission mixing visits with an ordered piece: fourteen receivers in
/// any order, the calibration leg `F (cal_a & F cal_b)`, a wreck and a cable kept
/// out. The tour guide took the ordered piece for an "other" part, weighed by its DFA
/// distance in mean roadmap edges alone, and 6 of 10 seeds filled the tree; toured as
/// a sequence (its visits in the planned order, cal_a before cal_b) every seed plans.
#[test]
fn a_receiver_download_with_an_ordered_leg_plans_under_every_seed() {
    let path = test_world("receiver-download-16.toml");
    let m = auvplan::plan::load_mission(&path).unwrap();
    for seed in 1..=10 {
        solve_and_verify(&m, seed);
    }
}

/// The same download day with tasks and a deadline: `by = 2500` s on rx10 (the far
/// east receiver), 60 s dwells at rx3 and rx9, a survey of rx7. The composite's guide
/// ordered its visits by length alone; on seeds 3 and 6 that order came to rx10 too
/// late, every extension toward the rest was cut for the deadline, and the search
/// failed. Ordered with the deadlines' path budgets, every seed plans, and its plan,
/// accepted tuple by tuple, makes rx10 in time (the proposition holds only before
/// `by`).
#[test]
fn a_download_day_with_a_deadline_plans_it_first() {
    let path = test_world("receiver-download-16.toml");
    let text = std::fs::read_to_string(&path)
        .unwrap()
        .replace(
            "rx10 = { min = [1718.8, 198.4, 0.0], max = [1790.9, 253.3, 180.0] }",
            "rx10 = { min = [1718.8, 198.4, 0.0], max = [1790.9, 253.3, 180.0], by = 2500.0 }",
        )
        .replace(
            "rx3 = { min = [973.2, 1568.0, 0.0], max = [1029.0, 1643.2, 180.0] }",
            "rx3 = { min = [973.2, 1568.0, 0.0], max = [1029.0, 1643.2, 180.0], dwell = 60.0 }",
        )
        .replace(
            "rx9 = { min = [1371.3, 1561.9, 0.0], max = [1460.6, 1641.5, 180.0] }",
            "rx9 = { min = [1371.3, 1561.9, 0.0], max = [1460.6, 1641.5, 180.0], dwell = 60.0 }",
        )
        .replace(
            "rx7 = { min = [448.7, 1078.4, 0.0], max = [506.4, 1131.6, 180.0] }",
            "rx7 = { min = [448.7, 1078.4, 0.0], max = [506.4, 1131.6, 180.0], survey = { spacing = 20.0 } }",
        );
    assert!(text.contains("by = 2500.0") && text.matches("dwell = 60.0").count() == 2);
    assert!(text.contains("survey = {"));
    let out = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("download-deadline.toml");
    std::fs::write(&out, text).unwrap();
    let m = auvplan::plan::load_mission(out.to_str().unwrap()).unwrap();
    for seed in 1..=10 {
        solve_and_verify(&m, seed);
    }
}
