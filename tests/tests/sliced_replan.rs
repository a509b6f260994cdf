//! The vehicle's planner runs in slices of at most the loop's budget, one a cycle, and
//! a sliced search finds exactly the plan of an unsliced one (the planner is suspended
//! between slices and resumed over the same fixed storage).

use auvplan_core::planner::Verifier;
use auvplan_firmware_sim::firmware::{
    Mission, MissionAut, MissionPlanner, PlanProgress, accept_plan_slice,
};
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
    let aut = mission.automaton.clone();
    let start = mission.full.expect("full").vehicle.start;

    let mut whole_mem = PlannerMemory::new(&auvplan_core::capacity::MEDIUM);
    let mut whole = VehiclePlanner::new(&mut whole_mem, &mission).expect("full tables");
    let mut sliced_mem = PlannerMemory::new(&auvplan_core::capacity::MEDIUM);
    let mut sliced = VehiclePlanner::new(&mut sliced_mem, &mission).expect("full tables");

    whole.begin(&start, aut.initial(), 0, None);
    let (one, want) = run(&mut whole, u32::MAX);
    assert_eq!(one, 1);
    sliced.begin(&start, aut.initial(), 0, None);
    let (slices, got) = run(&mut sliced, 7);
    // Search iterations plus 100 improvement attempts, seven a slice.
    assert!(slices >= 100 / 7, "{slices} slices");
    assert_eq!(got, want);

    // A re-plan from mid-plan, after the first search left its storage behind.
    let i = want.len() / 2;
    let (from, before) = (want[i].state, u64::from(want[i - 1].dfa_state));
    whole.begin(&from, before, 1, None);
    let (_, want) = run(&mut whole, u32::MAX);
    sliced.begin(&from, before, 1, None);
    let (slices, got) = run(&mut sliced, 5);
    assert!(slices > 1, "{slices} slices");
    assert_eq!(got, want);
}

/// The same over a composite automaton (twenty visits, tuples interned by each
/// search): the sliced search finds the unsliced plan, and a re-plan rooted at the
/// tuple the followed plan holds mid-way does too, its plan accepted by the gate.
#[test]
fn a_sliced_composite_search_finds_the_unsliced_plan_first_plan_and_replan() {
    const WIDE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../missions/coverage-20.toml");
    let m = auvplan::plan::load_mission(WIDE).expect("mission");
    let built = auvplan::plan::build_tables(&m, None).expect("tables");
    let mission = Mission::decode(&built.bytes, false).expect("decodes");
    assert!(matches!(mission.automaton, MissionAut::Composite(_)));
    let aut = mission.automaton.clone();
    let start = mission.full.as_ref().expect("full").vehicle.start;

    let mut whole_mem = PlannerMemory::new(&auvplan_core::capacity::MEDIUM);
    let mut whole = VehiclePlanner::new(&mut whole_mem, &mission).expect("full tables");
    let mut sliced_mem = PlannerMemory::new(&auvplan_core::capacity::MEDIUM);
    let mut sliced = VehiclePlanner::new(&mut sliced_mem, &mission).expect("full tables");

    whole.begin(&start, aut.initial(), 0, None);
    let (_, want) = run(&mut whole, u32::MAX);
    sliced.begin(&start, aut.initial(), 0, None);
    let (slices, got) = run(&mut sliced, 50);
    assert!(slices > 1, "{slices} slices");
    assert_eq!(got, want);
    {
        let (plan, found) = sliced.found();
        let found = found.expect("a composite's plan comes with its interner");
        accept_plan_slice(
            &mission,
            plan,
            &start,
            found,
            None,
            &mut Verifier::new(),
            usize::MAX,
        )
        .expect("the gate accepts the plan");
    }
    whole.adopt();
    sliced.adopt();

    // Mid-plan, the followed plan names the tuple there; the tuples step as the
    // composite does on the plan's labels.
    let i = want.len() / 2;
    let mut z = aut.initial();
    for (k, p) in want.iter().enumerate() {
        z = aut.step(z, p.label).expect("a letter");
        assert_eq!(sliced.followed_state(k), Some(z), "step {k}");
    }
    assert!(aut.is_accepting(z));
    let before = sliced.followed_state(i - 1).expect("a state");
    let from = want[i].state;
    whole.begin(&from, before, 1, None);
    let (_, want) = run(&mut whole, u32::MAX);
    sliced.begin(&from, before, 1, None);
    let (slices, got) = run(&mut sliced, 50);
    assert!(slices > 1, "{slices} slices");
    assert_eq!(got, want);
    let (plan, found) = sliced.found();
    accept_plan_slice(
        &mission,
        plan,
        &from,
        found.expect("interner"),
        None,
        &mut Verifier::new(),
        usize::MAX,
    )
    .expect("the gate accepts the re-plan");
}
