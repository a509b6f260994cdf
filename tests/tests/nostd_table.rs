//! Keeps the no_std smoke binary's embedded tables in sync with the host compiler.
//! `UPDATE_GOLDEN=1 cargo test -p auvplan-tests --test nostd_table` rewrites them.
//!
//! - `coverage2.auvt`: the DFA of `F a & F b` alone.
//! - `world.auvt`: a tiny world (peaks seafloor, uniform current, a sphere and a box
//!   obstacle, areas `a` and `b`), its vehicle and the DFA of `F a & F b` over the
//!   world's alphabet, all built by the host; the smoke binary drives the vehicle
//!   model through it and steps the DFA on the labels.
//! - `mission.auvt`: the same world as a full plannable mission (DFA, world, a
//!   40-sample roadmap, vehicle, planner settings); the smoke binary plans it with
//!   the core planner in small static storage and verifies the plan.

use std::path::PathBuf;

#[path = "support/smoke_world.rs"]
mod smoke_world;

use auvplan_core::error::Section;
use auvplan_core::tables::{Container, Tables};
use auvplan_core::vehicle::VehicleParams;
use auvplan_core::world::World;
use smoke_world::{smoke_mission_tables, smoke_world_tables};

fn golden(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("nostd-smoke")
        .join(name)
}

fn check_golden(name: &str, fresh: &[u8]) -> Vec<u8> {
    let path = golden(name);
    if std::env::var_os("UPDATE_GOLDEN").is_some() {
        std::fs::write(&path, fresh).unwrap();
    }
    let committed = std::fs::read(&path).expect("golden table missing: run with UPDATE_GOLDEN=1");
    assert!(
        committed == fresh,
        "nostd-smoke/{name} is stale: run with UPDATE_GOLDEN=1"
    );
    committed
}

#[test]
fn smoke_table_matches_the_compiler() {
    let fresh = auvplan_tests::dfa_only_tables("F a & F b", &["a", "b"]);
    let committed = check_golden("coverage2.auvt", &fresh);
    let t = Tables::decode(&committed).unwrap();
    assert_eq!(t.dfa().unwrap().num_states(), 4);
}

#[test]
fn smoke_world_table_matches_the_builder() {
    let fresh = smoke_world_tables();
    let committed = check_golden("world.auvt", &fresh);
    let t = Tables::decode(&committed).unwrap();
    let c = Container::decode(&committed).unwrap();
    let w = World::decode(c.require(Section::World).unwrap()).unwrap();
    let p = VehicleParams::decode(c.require(Section::Vehicle).unwrap()).unwrap();
    assert_eq!(
        (
            t.dfa().unwrap().prop_index("a"),
            t.dfa().unwrap().prop_index("b")
        ),
        (Some(0), Some(1))
    );
    assert_eq!(w.num_obstacles(), 2);
    // The smoke binary's route must be valid at the waypoints it steers through.
    for (x, y) in [(110.0, 310.0), (310.0, 310.0)] {
        let floor = w.seafloor_depth_m(x, y);
        assert!(
            (50.0..=70.0).contains(&floor),
            "floor {floor} at ({x}, {y})"
        );
        let s = auvplan_core::vehicle::VehicleState {
            x_m: x,
            y_m: y,
            depth_m: 30.0,
            ..p.start
        };
        w.check_state(&p, &s, true).unwrap();
    }
    // Small enough to embed in a vehicle-sized binary.
    assert!(committed.len() < 4096, "{} bytes", committed.len());
}

/// The smoke binary's planner storage (tests/nostd-smoke/src/main.rs): the host must
/// solve the mission within it, so the binary's capacities are known to suffice.
/// The smoke binary plans in the `small` profile's arrays, with the lead guide's words
/// sized from this many abstract states (its `SMOKE_ABSTRACT_STATES`).
const SMOKE_ABSTRACT_STATES: usize = 256;

#[test]
fn smoke_mission_table_matches_the_builder_and_plans_in_the_smoke_storage() {
    use auvplan::plan::PlannerBuffers;
    use auvplan_core::planner::{
        GUIDE_CLASSES, GUIDE_LEAD, Planner, PlannerSettings, PlannerStatus, WorldEnv, verify,
    };
    use auvplan_core::tables::MissionTables;

    let fresh = smoke_mission_tables();
    let committed = check_golden("mission.auvt", &fresh);
    let m = MissionTables::decode(&committed).unwrap();
    let na = m.dfa().unwrap().num_states() * m.decomposition.num_regions();
    assert!(na <= SMOKE_ABSTRACT_STATES, "{na} abstract states");
    assert_eq!(
        m.check_profile(committed.len(), &auvplan_core::capacity::SMALL),
        Ok(())
    );
    let env = WorldEnv {
        world: &m.world,
        params: &m.vehicle,
        max_current_mps: m.planner.max_current_mps,
    };
    // The binary plans with both guides.
    for guide in [GUIDE_CLASSES, GUIDE_LEAD] {
        let settings = PlannerSettings { guide, ..m.planner };
        let mut buf = PlannerBuffers::new(auvplan_core::planner::Sizes {
            lead_words: auvplan_core::planner::LEAD_WORDS_PER_STATE * SMOKE_ABSTRACT_STATES,
            ..auvplan_core::planner::Sizes::of(&auvplan_core::capacity::SMALL)
        });
        let mut p = Planner::new(
            &env,
            m.dfa().unwrap(),
            &m.decomposition,
            &m.vehicle,
            &settings,
            buf.storage(),
        )
        .unwrap();
        assert_eq!(
            p.run(),
            PlannerStatus::Solved,
            "guide {guide}: {:?}",
            p.stats()
        );
        let plan = p.plan().unwrap();
        let r = settings.reach_radius_m;
        verify(
            &env,
            m.dfa().unwrap(),
            &m.vehicle,
            &m.vehicle.start,
            plan.steps,
            r,
        )
        .unwrap();
        eprintln!(
            "smoke mission, guide {guide}: {} bytes, {} regions, {na} abstract states, \
             {} steps, {} segments, {:?}",
            committed.len(),
            m.decomposition.num_regions(),
            plan.steps.len(),
            plan.segments.len(),
            p.stats()
        );
    }
    assert!(committed.len() < 8192, "{} bytes", committed.len());
}

/// `coverage-5.auvt`: `missions/coverage-5.toml` as compiled today; the smoke binary
/// copies it into the `small` profile's static tables buffer and plans it there. Here
/// it must fit that profile, and plan within the profile's capacities on the host too.
#[test]
fn smoke_coverage5_matches_the_compiler_and_fits_small() {
    use auvplan_core::capacity::SMALL;
    use auvplan_core::tables::MissionTables;

    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../missions/coverage-5.toml");
    let m = auvplan::plan::load_mission(&path.to_string_lossy()).unwrap();
    let fresh = auvplan::plan::build_tables(&m, None).unwrap().bytes;
    let committed = check_golden("coverage-5.auvt", &fresh);
    let t = MissionTables::decode(&committed).unwrap();
    assert_eq!(t.check_profile(committed.len(), &SMALL), Ok(()));
    let run = auvplan::plan::plan_tables_in(&committed, None, 60.0, &SMALL).unwrap();
    assert_eq!(
        run.status,
        auvplan_core::planner::PlannerStatus::Solved,
        "coverage-5 on the small profile"
    );
}
