//! The tiny world the no_std smoke binary and the fuzz seeds are built from.
#![allow(dead_code)]

use auvplan::ltl::{self, Limits, VecSink};
use auvplan::mission::Mission;
use auvplan::world::{WorldData, vehicle_params, vehicle_section};
use auvplan_core::capacity::Capacity;
use auvplan_core::error::Section;
use auvplan_core::tables;

/// The smoke world's mission. The binary drives start -> a -> b at cruise speed and
/// 30 m depth, so the legs must stay clear of the obstacles and inside the band
/// (floor 50..70 m, altitude 5..50 m).
pub const SMOKE_MISSION: &str = include_str!("../../../missions/test-worlds/nostd-smoke.toml");

/// The smoke world with a small planner section: a 40-sample roadmap, so the whole
/// plannable mission stays a few KiB and plans in a few hundred iterations.
pub fn smoke_mission_text() -> String {
    format!("{SMOKE_MISSION}\n[planner]\nsamples = 40\nneighbors = 6\n")
}

/// The smoke mission's full tables (DFA, world, roadmap, vehicle, planner), built as
/// `auvplan compile` builds them.
pub fn smoke_mission_tables() -> Vec<u8> {
    let m: Mission = toml::from_str(&smoke_mission_text()).unwrap();
    auvplan::plan::build_tables(&m, None).unwrap().bytes
}

/// The smoke world's sections: (world, vehicle).
pub fn smoke_world_sections() -> (Vec<u8>, Vec<u8>) {
    let m: Mission = toml::from_str(SMOKE_MISSION).unwrap();
    let w = WorldData::from_mission(&m).unwrap();
    let params = vehicle_params(m.vehicle.as_ref().unwrap()).unwrap();
    (w.world_section(), vehicle_section(&params))
}

/// The smoke world's tables file: DFA over the world's alphabet, world, vehicle.
pub fn smoke_world_tables() -> Vec<u8> {
    let m: Mission = toml::from_str(SMOKE_MISSION).unwrap();
    let w = WorldData::from_mission(&m).unwrap();
    let world = w.world_section();
    let params = vehicle_params(m.vehicle.as_ref().unwrap()).unwrap();
    let vehicle = vehicle_section(&params);
    let boxes: Vec<([f64; 3], [f64; 3])> = w
        .areas
        .iter()
        .map(|a| (a.min_m.map(f64::from), a.max_m.map(f64::from)))
        .collect();
    let letters = ltl::world_alphabet(&boxes).unwrap();
    let names: Vec<&str> = w.area_names.iter().map(String::as_str).collect();
    let f = ltl::parse(&m.spec).unwrap();
    let dense = ltl::compile_over(&f, &names, &letters, &Limits::default())
        .unwrap()
        .dense_parts()
        .unwrap();
    let dfa = dense.emit_section();
    let states = dense.flags().len() as u32;
    let mut out = VecSink::default();
    tables::emit(
        &mut out,
        &[
            (Capacity::Props, names.len() as u32),
            (Capacity::DfaStates, states),
            (Capacity::Letters, letters.len() as u32),
            (Capacity::DfaTransitions, states * letters.len() as u32),
        ],
        &[
            (Section::Dfa, &dfa),
            (Section::World, &world),
            (Section::Vehicle, &vehicle),
        ],
    )
    .unwrap();
    out.0
}
