//! Planner benchmark: medians over seeds of planning time (tables build, i.e. DFA +
//! decomposition, plus the core planner), success rate, decomposition time, and
//! solution cost beside the lower bounds (and the median ratio of length to roadmap
//! tour). `PLAN_BENCH_SEEDS` (default 10) and `PLAN_BENCH_FILTER` (substring of the
//! mission name) narrow a run; `PLAN_BENCH_IMPROVE` overrides the improvement budget.
//! Where libompl-dev is installed, the OMPL-like missions are also run through OMPL's
//! LTLPlanner (bench/ompl_peer.cpp) on the same seeds, interleaved with ours, so the
//! speed-up is a ratio measured under the same load (`PLAN_BENCH_NO_OMPL` skips it).
//!
//! The `wide-coverage-N` cases (N = 15, 20, 30) are the coverage missions of issue 19
//! in the 3 km x 3 km world (`wide_coverage_mission`, as `missions/coverage-20.toml`
//! and `coverage-30.toml`): past 12 areas the spec compiles to the composite
//! automaton. Their areas are fixed, the seed moves the roadmap and the planner. A
//! second table sets their solution length beside plan.json's `cost.tour_reference_m` (the
//! host's tour over the area boxes, obstacles ignored).

#[path = "../tests/plan_common/mod.rs"]
mod plan_common;

use auvplan::plan::{build_tables, decode_tables, plan_json, plan_tables};
use auvplan_core::planner::PlannerStatus;
use plan_common::{Spec, ompl, paper};

fn median(v: &mut [f64]) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// The coverage mission of `n` areas in the 3 km world (the seed moves only the
/// roadmap and the planner: `build_tables` takes it).
fn wide(n: usize) -> auvplan::mission::Mission {
    auvplan::bench::wide_mission(auvplan::bench::Kind::Coverage, n).expect("wide mission")
}

/// A named mission family: seed -> mission.
type Case = (&'static str, Box<dyn Fn(u64) -> auvplan::mission::Mission>);

fn main() {
    let seeds: u64 = std::env::var("PLAN_BENCH_SEEDS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(10);
    let filter = std::env::var("PLAN_BENCH_FILTER").unwrap_or_default();
    let improve: Option<u32> = std::env::var("PLAN_BENCH_IMPROVE")
        .ok()
        .and_then(|s| s.parse().ok());
    let cases: Vec<Case> = vec![
        ("coverage-5", Box::new(|s| paper(Spec::Coverage, 5, s))),
        ("coverage-10", Box::new(|s| paper(Spec::Coverage, 10, s))),
        ("ordered-10", Box::new(|s| paper(Spec::Ordered, 10, s))),
        ("ompl-coverage-8", Box::new(|s| ompl(Spec::Coverage, 8, s))),
        (
            "ompl-coverage-10",
            Box::new(|s| ompl(Spec::Coverage, 10, s)),
        ),
        (
            "ompl-sequence-10",
            Box::new(|s| ompl(Spec::Sequence, 10, s)),
        ),
        ("wide-coverage-15", Box::new(|_| wide(15))),
        ("wide-coverage-20", Box::new(|_| wide(20))),
        ("wide-coverage-30", Box::new(|_| wide(30))),
    ];
    let ompl_exe = if std::env::var("PLAN_BENCH_NO_OMPL").is_ok() {
        None
    } else {
        let dir = std::env::temp_dir().join(format!("auvplan-plan-bench-{}", std::process::id()));
        match auvplan::bench::build_ompl_peer(&dir) {
            Ok(exe) => Some(exe),
            Err(e) => {
                eprintln!("OMPL peer skipped: {e}");
                None
            }
        }
    };
    let mut ompl_rows = Vec::new();
    let mut tour_rows = Vec::new();
    println!(
        "| mission | seeds | solved | median total s | median decomposition s | median planner s | median iterations | median duration s | median length m | median roadmap bound m | median length / bound |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|");
    for (name, make) in &cases {
        if !name.contains(filter.as_str()) {
            continue;
        }
        let (mut total, mut dec, mut pl, mut it, mut dur, mut len, mut lb, mut ratio) = (
            vec![],
            vec![],
            vec![],
            vec![],
            vec![],
            vec![],
            vec![],
            vec![],
        );
        let mut solved = 0;
        let (mut peer_t, mut peer_solved, mut peer_len) = (vec![], 0, vec![]);
        let (mut tour, mut tour_ratio) = (vec![], vec![]);
        let mut refused: Option<String> = None;
        for seed in 1..=seeds {
            let mut m = make(seed);
            if let Some(exe) = ompl_exe.as_ref().filter(|_| name.starts_with("ompl-")) {
                let kind = if name.contains("coverage") {
                    auvplan::bench::Kind::Coverage
                } else {
                    auvplan::bench::Kind::Ordered
                };
                let grid = auvplan::bench::ompl_grid(&m);
                let input = auvplan::bench::ompl_input(&m, kind, seed, 30.0, grid);
                match auvplan::bench::run_ompl_input(exe, &input, 30.0) {
                    Ok(r) => {
                        peer_t.push(r.time_s);
                        peer_solved += usize::from(r.solved);
                        if r.solved {
                            peer_len.push(r.length_m);
                        }
                    }
                    Err(e) => eprintln!("{name} seed {seed}: OMPL peer: {e}"),
                }
            }
            if improve.is_some() {
                m.planner.improve_iterations = improve;
            }
            // A mission the pipeline refuses (a spec past the DFA limits) is reported
            // in the table, not a panic that ends the benchmark.
            let t = match build_tables(&m, Some(seed)) {
                Ok(t) => t,
                Err(e) => {
                    eprintln!("{name} seed {seed}: tables: {e}");
                    refused.get_or_insert(e.to_string());
                    continue;
                }
            };
            let run = plan_tables(&t.bytes, Some(seed), 30.0).expect("plan");
            if run.status == PlannerStatus::Solved {
                if std::env::var("PLAN_BENCH_VERBOSE").is_ok() {
                    eprintln!(
                        "{name} seed {seed}: duration {:.1} s, length {:.1} m, iterations {}, improvements {}",
                        run.cost.duration_s,
                        run.cost.length_m,
                        run.stats.iterations,
                        run.stats.improvements
                    );
                }
                solved += 1;
                if name.starts_with("wide-") {
                    let d = decode_tables(&t.bytes).expect("decode tables");
                    let j = plan_json(name, None, &d, &run, t.build_s + run.planner_s);
                    if let Some(r) = j["cost"]["tour_reference_m"].as_f64() {
                        tour.push(r);
                        tour_ratio.push(run.cost.length_m as f64 / r);
                    }
                }
                dur.push(run.cost.duration_s as f64);
                len.push(run.cost.length_m as f64);
                if let Some(b) = run.roadmap_bound_m {
                    ratio.push(run.cost.length_m as f64 / b as f64);
                }
            } else if std::env::var("PLAN_BENCH_VERBOSE").is_ok() {
                eprintln!("{name} seed {seed}: {:?} {:?}", run.status, run.stats);
            }
            total.push(t.build_s + run.planner_s);
            dec.push(t.decomposition_s);
            pl.push(run.planner_s);
            it.push(run.stats.iterations as f64);
            lb.push(run.roadmap_bound_m.unwrap_or(f32::NAN) as f64);
        }
        if let Some(e) = &refused {
            println!(
                "| {name} | {seeds} | {solved}/{seeds} ({} refused: {}) | — | — | — | — | — | — | — | — |",
                seeds as usize - total.len(),
                e.replace('|', "/")
            );
            continue;
        }
        println!(
            "| {name} | {seeds} | {solved}/{seeds} | {:.3} | {:.3} | {:.3} | {:.0} | {:.0} | {:.0} | {:.0} | {:.2} |",
            median(&mut total),
            median(&mut dec),
            median(&mut pl),
            median(&mut it),
            median(&mut dur),
            median(&mut len),
            median(&mut lb),
            median(&mut ratio)
        );
        if name.starts_with("wide-") {
            tour_rows.push(format!(
                "| {name} | {solved}/{seeds} | {:.0} | {:.0} | {:.2} |",
                median(&mut len),
                median(&mut tour),
                median(&mut tour_ratio)
            ));
        }
        if !peer_t.is_empty() {
            let ours = median(&mut total);
            let theirs = median(&mut peer_t);
            ompl_rows.push(format!(
                "| {name} | {seeds} | {solved}/{seeds} | {ours:.3} | {peer_solved}/{} | {theirs:.3} | {:.1} | {:.0} | {:.0} |",
                peer_t.len(),
                theirs / ours,
                median(&mut len),
                median(&mut peer_len),
            ));
        }
    }
    if !tour_rows.is_empty() {
        println!();
        println!(
            "| mission | solved | median length m | median tour reference m | median length / tour reference |"
        );
        println!("|---|---|---|---|---|");
        for r in tour_rows {
            println!("{r}");
        }
    }
    if !ompl_rows.is_empty() {
        println!();
        println!(
            "| mission | seeds | auvplan solved | auvplan median total s | OMPL solved | OMPL median s | OMPL / auvplan | auvplan median length m | OMPL median length m |"
        );
        println!("|---|---|---|---|---|---|---|---|---|");
        for r in ompl_rows {
            println!("{r}");
        }
    }
}
