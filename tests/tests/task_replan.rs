//! A re-plan in the middle of a task goes on from the vehicle's progress: the vehicle's
//! planner, started mid-dwell with the vehicle's own task accounting, completes the
//! dwell after only the time left of it (the stay is not started over), and started
//! mid-survey it flies on from the lane it is on, not from the start of the pattern.
//! Each plan passes the vehicle's gate verification from that accounting. Started with
//! none, the same searches need the whole dwell, and the whole pattern.

use auvplan_core::planner::Verifier;
use auvplan_core::world::Task;
use auvplan_firmware_sim::firmware::{Mission, MissionModel, MissionPlanner, PlanProgress};
use auvplan_firmware_sim::follow::PlanPoint;
use auvplan_firmware_sim::planning::{PlannerMemory, VehiclePlanner};

const MISSION: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../missions/wreck-dwell.toml");
const WRECK: u8 = 1;
const DWELL_S: f32 = 90.0;

fn run(planner: &mut VehiclePlanner<'_, '_>) -> Vec<PlanPoint> {
    match planner.step(u32::MAX) {
        PlanProgress::Found => planner.plan().to_vec(),
        other => panic!("no plan: {other:?}"),
    }
}

/// The time of the plan's step where the wreck's dwell completes.
fn wreck_done_s(plan: &[PlanPoint]) -> f32 {
    plan.iter()
        .find(|p| p.task.fired && p.task.area == WRECK)
        .map(|p| p.state.t_s)
        .expect("the plan completes the wreck's dwell")
}

#[test]
fn a_replan_mid_dwell_completes_the_stay_it_is_in() {
    let m = auvplan::plan::load_mission(MISSION).expect("mission");
    let built = auvplan::plan::build_tables(&m, None).expect("tables");
    let mission = Mission::decode(&built.bytes, false).expect("decodes");
    let start = mission.full.expect("full").vehicle.start;
    let mut mem = PlannerMemory::new(&auvplan_core::capacity::MEDIUM);
    let mut planner = VehiclePlanner::new(&mut mem, &mission).expect("full tables");
    planner.begin(&start, mission.automaton.initial(), 0, None);
    let first = run(&mut planner);
    let done_s = wreck_done_s(&first);

    // Half way through the stay.
    let k = first
        .iter()
        .position(|p| p.task.area == WRECK && !p.task.done() && p.task.held_s(p.state.t_s) >= 45.0)
        .expect("a step half way through the wreck's stay");
    let (from, before, dwell) = (
        first[k].state,
        u64::from(first[k - 1].dfa_state),
        first[k].task,
    );
    let left_s = DWELL_S - dwell.held_s(from.t_s);

    planner.set_start_fix(first[k].fix);
    planner.set_start_task(dwell);
    planner.begin(&from, before, 1, None);
    let replan = run(&mut planner);
    assert_eq!(replan.first().map(|p| p.task), Some(dwell));
    let took_s = wreck_done_s(&replan) - from.t_s;
    assert!(
        took_s <= left_s + 1.0e-3 + 20.0,
        "completed {took_s} s after the re-plan, with {left_s} s of the dwell left \
         (the first plan at {done_s} s)"
    );
    // The gate's own check of the plan, from the accounting it starts with.
    let mut v = Verifier::new();
    let rooted = mission.automaton.rooted(before).unwrap();
    let aut = rooted.single().unwrap();
    let ok = mission.verify_plan_slice(&replan, &from, aut, None, &mut v, usize::MAX);
    assert_eq!(ok, Ok(true));

    // Without the vehicle's accounting the stay starts over: the whole dwell again.
    planner.set_start_task(Task::OUTSIDE);
    planner.begin(&from, before, 1, None);
    let fresh = run(&mut planner);
    let took_s = wreck_done_s(&fresh) - from.t_s;
    assert!(took_s >= DWELL_S - 1.0, "{took_s} s");
}

const SURVEY: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../missions/survey.toml");
const BANK: u8 = 0;

/// The time of the plan's step where the bank's survey completes.
fn bank_done_s(plan: &[PlanPoint]) -> f32 {
    plan.iter()
        .find(|p| p.task.fired && p.task.area == BANK)
        .map(|p| p.state.t_s)
        .expect("the plan completes the bank's survey")
}

#[test]
fn a_replan_mid_survey_flies_on_from_the_lane_it_is_on() {
    let m = auvplan::plan::load_mission(SURVEY).expect("mission");
    let built = auvplan::plan::build_tables(&m, None).expect("tables");
    let mission = Mission::decode(&built.bytes, false).expect("decodes");
    let start = mission.full.expect("full").vehicle.start;
    let mut mem = PlannerMemory::new(&auvplan_core::capacity::LARGE);
    let mut planner = VehiclePlanner::new(&mut mem, &mission).expect("full tables");
    planner.begin(&start, mission.automaton.initial(), 0, None);
    let first = run(&mut planner);
    let done_s = bank_done_s(&first);
    let waypoints = first
        .iter()
        .filter(|p| p.task.area == BANK)
        .map(|p| p.task.next)
        .max()
        .unwrap();

    // Half way through the pattern, on a lane.
    let k = first
        .iter()
        .position(|p| p.task.area == BANK && p.task.next >= waypoints / 2 && p.task.next % 2 == 1)
        .expect("a step half way through the bank's pattern");
    let (from, before, task) = (
        first[k].state,
        u64::from(first[k - 1].dfa_state),
        first[k].task,
    );
    let planned_left_s = done_s - from.t_s;

    planner.set_start_fix(first[k].fix);
    planner.set_start_task(task);
    planner.begin(&from, before, 1, None);
    let replan = run(&mut planner);
    assert_eq!(replan.first().map(|p| p.task), Some(task));
    let took_s = bank_done_s(&replan) - from.t_s;
    assert!(
        took_s <= 1.5 * planned_left_s + 60.0,
        "completed {took_s} s after the re-plan; the first plan had {planned_left_s} s left"
    );
    let mut v = Verifier::new();
    let rooted = mission.automaton.rooted(before).unwrap();
    let aut = rooted.single().unwrap();
    let ok = mission.verify_plan_slice(&replan, &from, aut, None, &mut v, usize::MAX);
    assert_eq!(ok, Ok(true));

    // Without the vehicle's accounting the pattern starts over from a corner.
    planner.set_start_task(Task::OUTSIDE);
    planner.begin(&from, before, 1, None);
    let fresh = run(&mut planner);
    let fresh_s = bank_done_s(&fresh) - from.t_s;
    assert!(
        fresh_s > took_s + 200.0,
        "{fresh_s} s from scratch against {took_s} s"
    );
}
