//! The vehicle's planner runs in slices of at most the loop's budget, one a cycle, and
//! a sliced search finds exactly the plan of an unsliced one (the planner is suspended
//! between slices and resumed over the same fixed storage).

use auvplan_firmware_sim::firmware::{Mission, MissionPlanner, PlanProgress};
use auvplan_firmware_sim::follow::PlanPoint;
use auvplan_firmware_sim::planning::{PlannerMemory, VehiclePlanner};

const MISSION: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../missions/coverage-5.toml");

/// Slices until the search ends; `(slices, plan)`.
fn run(planner: &mut VehiclePlanner<'_, '_>, budget: u32) -> (u32, Vec<PlanPoint>) {
    let mut slices = 0;
    loop {
        slices += 1;
        match planner.step(budget) {
            PlanProgress::Working => assert!(slices < 100_000, "the search never ends"),
            PlanProgress::Found => return (slices, planner.plan().to_vec()),
            PlanProgress::Failed => panic!("no plan after {slices} slices"),
        }
    }
}

#[test]
fn a_sliced_search_finds_the_unsliced_plan_first_plan_and_replan() {
    let m = auvplan::plan::load_mission(MISSION).expect("mission");
    let built = auvplan::plan::build_tables(&m, None).expect("tables");
    let mission = Mission::decode(&built.bytes, false).expect("decodes");
    let dfa = mission.dfa;
    let start = mission.full.expect("full").vehicle.start;

    let mut whole_mem = PlannerMemory::new(&auvplan_core::capacity::MEDIUM);
    let mut whole = VehiclePlanner::new(&mut whole_mem, &mission).expect("full tables");
    let mut sliced_mem = PlannerMemory::new(&auvplan_core::capacity::MEDIUM);
    let mut sliced = VehiclePlanner::new(&mut sliced_mem, &mission).expect("full tables");

    whole.begin(&start, dfa.initial(), 0, None);
    let (one, want) = run(&mut whole, u32::MAX);
    assert_eq!(one, 1);
    sliced.begin(&start, dfa.initial(), 0, None);
    let (slices, got) = run(&mut sliced, 7);
    // Search iterations plus 100 improvement attempts, seven a slice.
    assert!(slices >= 100 / 7, "{slices} slices");
    assert_eq!(got, want);

    // A re-plan from mid-plan, after the first search left its storage behind.
    let i = want.len() / 2;
    let (from, before) = (want[i].state, want[i - 1].dfa_state);
    whole.begin(&from, before, 1, None);
    let (_, want) = run(&mut whole, u32::MAX);
    sliced.begin(&from, before, 1, None);
    let (slices, got) = run(&mut sliced, 5);
    assert!(slices > 1, "{slices} slices");
    assert_eq!(got, want);
}
