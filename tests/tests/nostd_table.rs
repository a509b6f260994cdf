//! Keeps the no_std smoke binary's embedded tables in sync with the host compiler.
//! `UPDATE_GOLDEN=1 cargo test -p auvplan-tests --test nostd_table` rewrites them.
//!
//! - `coverage2.auvt`: the DFA of `F a & F b` alone.
//! - `world.auvt`: a tiny world (peaks seafloor, uniform current, a sphere and a box
//!   obstacle, areas `a` and `b`), its vehicle and the DFA of `F a & F b` over the
//!   world's alphabet, all built by the host; the smoke binary drives the vehicle
//!   model through it and steps the DFA on the labels.

use std::path::PathBuf;

#[path = "support/smoke_world.rs"]
mod smoke_world;

use auvplan_core::error::Section;
use auvplan_core::tables::{Container, Tables};
use auvplan_core::vehicle::VehicleParams;
use auvplan_core::world::World;
use smoke_world::smoke_world_tables;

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
    assert_eq!(t.dfa.num_states(), 4);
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
        (t.dfa.prop_index("a"), t.dfa.prop_index("b")),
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
