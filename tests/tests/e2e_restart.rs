//! Crashes: the firmware killed and restarted resumes from its checkpoint; the
//! simulator killed and restarted makes the firmware go safe on stale navigation and
//! then resume.

mod e2e_support;

use std::time::Duration;

use auvplan::link_host::{StatusWatch, request};
use auvplan_core::link::{Ack, Command, Mode, StatusError};
use e2e_support::*;

const T: Duration = Duration::from_secs(10);

#[test]
fn e2e_firmware_killed_and_restarted_resumes_from_checkpoint() {
    let name = vehicle("fwrestart");
    let dir = scratch("fwrestart");
    let state = dir.join("state");
    let (toml, auvt) = mission_files(&dir, "F a1 & F a2");
    let tables = std::fs::read(&auvt).unwrap();
    let l = link(&name);
    let mut fw = firmware(&name, Some(&state));
    let watch = StatusWatch::new(&l).unwrap();
    let Ack::Accepted { mission_id } = request(&l, Command::Upload, &tables, T).unwrap() else {
        panic!("upload refused")
    };
    let _sim = sim(&name, &toml, &dir.join("sim.state"));
    // Kill the firmware once the vehicle has visited one of the two areas.
    let before = expect_status(&watch, Duration::from_secs(30), "one area visited", |s| {
        s.mode == Mode::Executing && s.dfa_distance == 1
    });
    fw.kill();
    assert!(state.join("tables.auvt").exists());
    assert!(state.join("progress.bin").exists());
    let mut fw2 = firmware(&name, Some(&state));
    let resumed = expect_status(&watch, T, "the restarted firmware", |s| s.restarts == 1);
    assert_eq!(resumed.mission_id, mission_id);
    assert!(
        resumed.dfa_distance <= before.dfa_distance,
        "progress lost: {before:?} -> {resumed:?}"
    );
    let done = expect_status(&watch, Duration::from_secs(60), "done", |s| {
        s.mode == Mode::Done
    });
    assert_eq!(done.mission_id, mission_id);
    assert_eq!(done.uploads_accepted, 1, "resumed without a new upload");
    assert!(fw2.is_running());
}

#[test]
fn e2e_simulator_killed_goes_safe_then_resumes() {
    let name = vehicle("simrestart");
    let dir = scratch("simrestart");
    let (toml, auvt) = mission_files(&dir, "F a1 & F a2");
    let tables = std::fs::read(&auvt).unwrap();
    let l = link(&name);
    let _fw = firmware(&name, None);
    let watch = StatusWatch::new(&l).unwrap();
    assert!(matches!(
        request(&l, Command::Upload, &tables, T).unwrap(),
        Ack::Accepted { .. }
    ));
    let sim_state = dir.join("sim.state");
    let mut sim1 = sim(&name, &toml, &sim_state);
    let running = expect_status(&watch, T, "executing", |s| s.mode == Mode::Executing);
    sim1.kill();
    let safe = expect_status(&watch, T, "safe on stale navigation", |s| {
        s.mode == Mode::Safe
    });
    assert_eq!(safe.last_error, StatusError::StaleNav);
    assert!(safe.nav_age_s >= 1.5, "{safe:?}");
    let _sim2 = sim(&name, &toml, &sim_state);
    let back = expect_status(&watch, T, "executing again", |s| {
        s.mode == Mode::Executing && s.t_s >= safe.t_s - 1.0
    });
    assert!(back.replans > running.replans, "{running:?} -> {back:?}");
    expect_status(&watch, Duration::from_secs(60), "done", |s| {
        s.mode == Mode::Done
    });
}
