//! The vehicle in the loop: firmware and simulator as real processes run a mission to
//! the end, and two such runs side by side with different vehicle names.

mod e2e_support;

use std::time::{Duration, Instant};

use auvplan::link_host::{StatusWatch, request};
use auvplan_core::link::{Ack, Command, Mode};
use e2e_support::*;

const T: Duration = Duration::from_secs(10);

#[test]
fn e2e_mission_runs_to_done_in_lockstep() {
    let name = vehicle("mission");
    let dir = scratch("mission");
    let (toml, auvt) = mission_files(&dir, "F a1 & F a2");
    let tables = std::fs::read(&auvt).unwrap();
    let l = link(&name);
    let _fw = firmware(&name, None);
    let watch = StatusWatch::new(&l).unwrap();
    assert!(matches!(
        request(&l, Command::Upload, &tables, T).unwrap(),
        Ack::Accepted { .. }
    ));
    let _sim = sim(&name, &toml, &dir.join("sim.state"));
    let wall = Instant::now();
    let first = expect_status(&watch, T, "executing", |s| s.mode == Mode::Executing);
    // A corrupted re-task is rejected and the mission goes on undisturbed.
    let mut bad = tables.clone();
    let n = bad.len();
    bad[n / 2] ^= 0x55;
    let ack = request(&l, Command::Replace, &bad, T).unwrap();
    assert!(matches!(ack, Ack::Decode(_)), "{ack:?}");
    let done = expect_status(&watch, Duration::from_secs(60), "done", |s| {
        s.mode == Mode::Done
    });
    let secs = wall.elapsed().as_secs_f64();
    let speed = f64::from(done.t_s - first.t_s) / secs;
    eprintln!(
        "mission done at t = {:.0} s after {} re-plans; lock-step {:.0} simulated s per wall s",
        done.t_s, done.replans, speed
    );
    assert!(done.plan_steps > 0);
    assert_eq!(done.mission_id, first.mission_id);
    assert_eq!(done.uploads_rejected, 1);
}

#[test]
fn e2e_two_vehicles_side_by_side() {
    let specs = ["F a1 & F a2", "F a2"];
    let runs: Vec<_> = specs
        .iter()
        .enumerate()
        .map(|(i, spec)| {
            let name = vehicle(&format!("pair{i}"));
            let dir = scratch(&format!("pair{i}"));
            let (toml, auvt) = mission_files(&dir, spec);
            let tables = std::fs::read(&auvt).unwrap();
            let l = link(&name);
            let fw = firmware(&name, None);
            let watch = StatusWatch::new(&l).unwrap();
            let ack = request(&l, Command::Upload, &tables, T).unwrap();
            let Ack::Accepted { mission_id } = ack else {
                panic!("{ack:?}")
            };
            let sim = sim(&name, &toml, &dir.join("sim.state"));
            (fw, sim, watch, mission_id)
        })
        .collect();
    assert_ne!(runs[0].3, runs[1].3);
    for (_fw, _sim, watch, id) in &runs {
        let done = expect_status(watch, Duration::from_secs(60), "done", |s| {
            // 0: the idle status from before the upload.
            assert!(
                s.mission_id == *id || s.mission_id == 0,
                "another vehicle's status"
            );
            s.mode == Mode::Done
        });
        assert_eq!(done.uploads_accepted, 1);
    }
}

#[test]
fn e2e_realtime_sim_keeps_wall_clock_pace() {
    let name = vehicle("realtime");
    let dir = scratch("realtime");
    let (toml, _auvt) = mission_files(&dir, "F a1");
    let _fw = firmware(&name, None);
    let start = Instant::now();
    let out = std::process::Command::new(bin_dir().join("auvplan"))
        .args([
            "sim",
            toml.to_str().unwrap(),
            "--vehicle",
            &name,
            "--realtime",
        ])
        .args(["--duration", "3", "--seed", "7", "--nav-noise", "0.5"])
        .output()
        .unwrap();
    let wall = start.elapsed().as_secs_f64();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        (2.5..8.0).contains(&wall),
        "3 simulated seconds took {wall:.2} s"
    );
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("simulated 3.0 s"), "{text}");
}

#[test]
fn e2e_sim_rejects_bad_input_with_status_2() {
    let out = std::process::Command::new(bin_dir().join("auvplan"))
        .args([
            "sim",
            "/nonexistent/mission.toml",
            "--vehicle",
            &vehicle("badsim"),
        ])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("/nonexistent/mission.toml"), "{err}");
    let out = std::process::Command::new(bin_dir().join("auvplan-firmware-sim"))
        .args(["--vehicle", "bad name!"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("vehicle name"));
}
