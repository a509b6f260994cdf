//! Re-planning latency on the vehicle: firmware-sim's planner (fixed memory, re-rooted
//! DFA) re-plans a half-done 10-area coverage mission from a mid-plan state.
//!
//! `cargo bench -p auvplan-tests --bench replan` (REPLAN_RUNS=N for more runs). The
//! baseline in the same run is the first plan from the start.

use std::time::Instant;

use auvplan_firmware_sim::firmware::{Mission, MissionPlanner, PlanProgress};
use auvplan_firmware_sim::planning::{PlannerMemory, VehiclePlanner};

const MISSION: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../missions/coverage-10.toml");

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let runs: u32 = std::env::var("REPLAN_RUNS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(15);
    let m = auvplan::plan::load_mission(MISSION).expect("mission");
    let built = auvplan::plan::build_tables(&m, None).expect("tables");
    let mission = Mission::decode(&built.bytes, false).expect("decodes");
    let dfa = mission.tables.dfa;
    let mut mem = PlannerMemory::new(&auvplan_core::capacity::LARGE);
    let mut planner = VehiclePlanner::new(&mut mem, &mission).expect("full tables");

    let start = mission.full.expect("full").vehicle.start;
    let t = Instant::now();
    planner.begin(&start, dfa.initial(), 0, None);
    assert!(matches!(planner.step(u32::MAX), PlanProgress::Found));
    let first_s = t.elapsed().as_secs_f64();
    let plan = planner.plan().to_vec();
    // Half done: the first step from which five of the ten areas remain.
    let half = dfa.distance(dfa.initial()).unwrap_or(10) / 2;
    let i = plan
        .iter()
        .position(|p| dfa.distance(p.dfa_state) == Some(half))
        .expect("a half-done state on the plan");
    let (from, before) = (plan[i].state, plan[i - 1].dfa_state);

    let mut times = Vec::new();
    let mut solved = 0;
    for attempt in 1..=runs {
        let t = Instant::now();
        planner.begin(&from, before, attempt, None);
        if matches!(planner.step(u32::MAX), PlanProgress::Found) {
            solved += 1;
        }
        times.push(t.elapsed().as_secs_f64());
    }
    let worst = times.iter().copied().fold(0.0, f64::max);
    let med = median(&mut times);
    println!("| what | median | worst | runs |");
    println!("|---|---|---|---|");
    println!(
        "| first plan from the start (baseline) | {:.1} ms | | 1 |",
        first_s * 1e3
    );
    println!(
        "| re-plan, half-done coverage-10 (t = {:.0} s, {half} areas left) | {:.1} ms | {:.1} ms | {solved}/{runs} solved |",
        from.t_s,
        med * 1e3,
        worst * 1e3
    );
}
