//! Re-planning on the vehicle: firmware-sim's planner (fixed memory, re-rooted DFA)
//! plans coverage-10 from the start and re-plans it half done from a mid-plan state,
//! in slices of the firmware's work budget, as the vehicle's loop runs it.
//!
//! `cargo bench -p auvplan-tests --bench replan` (`REPLAN_RUNS=N` re-plans,
//! `REPLAN_BUDGET=W` work units a slice). It prints, for the first plan and the
//! re-plans: slices, and the thread CPU time of the median and the worst slice. The
//! baseline in the same run is the whole search in one call.

use std::time::Instant;

use auvplan_firmware_sim::firmware::{Mission, MissionPlanner, PlanProgress};
use auvplan_firmware_sim::planning::{PlannerMemory, VehiclePlanner};
use auvplan_firmware_sim::timing::thread_cpu_s;

const MISSION: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../missions/coverage-10.toml");

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn env_u32(name: &str, default: u32) -> u32 {
    std::env::var(name)
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(default)
}

/// One search in slices: (found, CPU seconds of each slice).
fn sliced(planner: &mut VehiclePlanner<'_, '_>, budget: u32) -> (bool, Vec<f64>) {
    let mut cpu = Vec::new();
    loop {
        let t = thread_cpu_s().unwrap_or(0.0);
        let p = planner.step(budget);
        cpu.push(thread_cpu_s().unwrap_or(0.0) - t);
        match p {
            PlanProgress::Working => {}
            PlanProgress::Found => return (true, cpu),
            PlanProgress::Failed => return (false, cpu),
        }
    }
}

fn main() {
    let runs = env_u32("REPLAN_RUNS", 15);
    let budget = env_u32(
        "REPLAN_BUDGET",
        auvplan_firmware_sim::firmware::Settings::default().plan_budget,
    );
    let m = auvplan::plan::load_mission(MISSION).expect("mission");
    let built = auvplan::plan::build_tables(&m, None).expect("tables");
    let mission = Mission::decode(&built.bytes, false).expect("decodes");
    let dfa = *mission.automaton.dfa().expect("a single-DFA mission");
    let mut mem = PlannerMemory::new(&auvplan_core::capacity::LARGE);
    let mut planner = VehiclePlanner::new(&mut mem, &mission).expect("full tables");

    let start = mission.full.expect("full").vehicle.start;
    let t = Instant::now();
    planner.begin(&start, u64::from(dfa.initial()), 0, None);
    let (found, mut first) = sliced(&mut planner, budget);
    assert!(found);
    let first_s = t.elapsed().as_secs_f64();
    let plan = planner.plan().to_vec();
    // Half done: the first step from which five of the ten areas remain.
    let half = dfa.distance(dfa.initial()).unwrap_or(10) / 2;
    let i = plan
        .iter()
        .position(|p| dfa.distance(p.dfa_state) == Some(half))
        .expect("a half-done state on the plan");
    let (from, before) = (plan[i].state, u64::from(plan[i - 1].dfa_state));

    let mut slices = Vec::new();
    let mut counts = Vec::new();
    let mut solved = 0;
    for attempt in 1..=runs {
        planner.begin(&from, before, attempt, None);
        let (ok, cpu) = sliced(&mut planner, budget);
        solved += usize::from(ok);
        counts.push(cpu.len() as f64);
        slices.extend(cpu);
    }
    let worst = |v: &[f64]| v.iter().copied().fold(0.0, f64::max);
    println!("budget {budget} work units a slice");
    println!("| search | slices | median slice | worst slice | runs |");
    println!("|---|---|---|---|---|");
    if std::env::var("REPLAN_VERBOSE").is_ok() {
        let top: Vec<_> = {
            let mut ix: Vec<usize> = (0..first.len()).collect();
            ix.sort_by(|&a, &b| first[b].total_cmp(&first[a]));
            ix.into_iter()
                .take(5)
                .map(|i| (i, first[i] * 1e3))
                .collect()
        };
        eprintln!("first plan's largest slices (index, ms): {top:?}");
    }
    let n_first = first.len();
    let w_first = worst(&first);
    println!(
        "| first plan from the start ({:.1} ms wall) | {n_first} | {:.3} ms | {:.3} ms | 1 |",
        first_s * 1e3,
        median(&mut first) * 1e3,
        w_first * 1e3
    );
    let w = worst(&slices);
    println!(
        "| re-plan, half-done coverage-10 (t = {:.0} s, {half} areas left) | {:.0} (median) | {:.3} ms | {:.3} ms | {solved}/{runs} solved |",
        from.t_s,
        median(&mut counts),
        median(&mut slices) * 1e3,
        w * 1e3
    );
}
