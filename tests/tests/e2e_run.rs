//! The main job, `auvplan run`, end to end with real processes: the driven trace is
//! checked independently of the run's own summary (the host compiler's DFA over the
//! trace's labels, and the constraints from the mission file).

mod e2e_support;

use std::process::Command;

use e2e_support::{bin_dir, run_ok, scratch, vehicle};

const STARTER: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../missions/starter.toml");

#[test]
fn run_drives_the_starter_mission_to_a_satisfied_end() {
    let out = scratch("run-starter");
    let (summary, _) = run_ok(
        &[STARTER, "--seed", "2", "--vehicle", &vehicle("run")],
        &out,
    );
    for key in [
        "satisfied",
        "duration_s",
        "distance_m",
        "replans",
        "min_altitude_m",
        "min_clearance_m",
    ] {
        assert!(summary.get(key).is_some(), "summary.json lacks {key}");
    }
    assert_eq!(summary["satisfied"], true);
    // The mission ends when the vehicle enters `done`, not when `run` noticed it.
    let (dur, done_at) = (
        summary["duration_s"].as_f64().unwrap(),
        summary["done_at_s"].as_f64().unwrap(),
    );
    assert!((dur - done_at).abs() < 1.0e-6, "{summary}");
    // Done at the surface, never stopped under water on the way.
    assert!(
        summary["final"]["depth"].as_f64().unwrap() <= 0.5,
        "{summary}"
    );
    assert_eq!(
        summary["time_at_zero_speed_s"].as_f64(),
        Some(0.0),
        "{summary}"
    );

    // Independent judgement of trace.csv.
    let m = auvplan::mission::load_mission(std::path::Path::new(STARTER)).unwrap();
    let names: Vec<&str> = m.areas.keys().map(String::as_str).collect();
    let f = auvplan::ltl::parse(&m.spec).unwrap();
    let letters: Vec<u64> = (0..1u64 << names.len()).collect();
    let dfa = auvplan::ltl::compile_over(&f, &names, &letters, &Default::default()).unwrap();
    let csv = std::fs::read_to_string(out.join("trace.csv")).unwrap();
    let mut lines = csv.lines();
    assert!(
        lines
            .next()
            .unwrap()
            .starts_with("t,x,y,depth,heading,speed,label")
    );
    let v = m.vehicle.as_ref().unwrap();
    let (mut z, mut accepted, mut band, mut n) = (dfa.initial(), false, false, 0);
    for line in lines {
        let cols: Vec<&str> = line.split(',').collect();
        let label = cols[6]
            .split(';')
            .filter(|s| !s.is_empty())
            .map(|a| 1u64 << names.iter().position(|n| n == &a).expect("known area"))
            .fold(0, |acc, b| acc | b);
        z = dfa.step(z, label).unwrap();
        accepted |= dfa.is_accepting(z);
        let altitude: f64 = cols[8].parse().unwrap();
        band |= altitude <= v.altitude[1];
        if band {
            // Forecast error pushes the vehicle; the band's floor still holds.
            assert!(
                altitude >= v.altitude[0] - 0.5,
                "altitude {altitude} at {line}"
            );
        }
        n += 1;
    }
    assert!(n > 100, "trace too short: {n} rows");
    assert!(accepted, "the driven trace does not satisfy the spec");
    assert!(out.join("run.svg").is_file() && out.join("plan.json").is_file());
}

#[test]
fn run_rejects_a_bad_mission_with_status_2() {
    let out = scratch("run-bad");
    let bad = out.join("bad.toml");
    std::fs::write(&bad, "name = \"x\"\nspec = \"F a &\"\n[areas]\na = { min = [0.0, 0.0, 0.0], max = [1.0, 1.0, 1.0] }\n").unwrap();
    let st = Command::new(bin_dir().join("auvplan"))
        .args(["run"])
        .arg(&bad)
        .arg("--out")
        .arg(out.join("o"))
        .output()
        .unwrap();
    assert_eq!(st.status.code(), Some(2));
    let err = String::from_utf8_lossy(&st.stderr);
    assert!(
        err.contains("bad.toml:2:") && err.contains("expected"),
        "{err}"
    );
}

#[test]
fn a_child_that_fails_is_reported_in_its_own_words() {
    // The simulator alone validates its forecast-error range: `run` must pass its
    // refusal on, not the missing trace it leads to.
    let out = scratch("run-child-error");
    let st = Command::new(bin_dir().join("auvplan"))
        .args([
            "run",
            STARTER,
            "--perturbation",
            "2",
            "--vehicle",
            &vehicle("childerr"),
            "--out",
        ])
        .arg(&out)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&st.stderr);
    assert_eq!(st.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("the simulator stopped (exit status 2)")
            && stderr.contains("--perturbation 2: expected 0..=1"),
        "{stderr}"
    );
    assert!(!stderr.contains("No such file"), "{stderr}");
}

/// A mission the host cannot plan (the starter with too little endurance) is refused:
/// exit 1 with the planner's reason, and no vehicle process is started.
#[test]
fn run_refuses_to_fly_without_a_host_plan() {
    let out = scratch("run-noplan");
    let text = std::fs::read_to_string(STARTER).unwrap().replacen(
        "[vehicle]\n",
        "[vehicle]\nendurance = 500.0\n",
        1,
    );
    assert!(text.contains("endurance = 500.0"));
    let mission = out.join("short.toml");
    std::fs::write(&mission, text).unwrap();
    let st = Command::new(bin_dir().join("auvplan"))
        .arg("run")
        .arg(&mission)
        .args(["--vehicle", &vehicle("noplan"), "--out"])
        .arg(out.join("o"))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&st.stderr);
    assert_eq!(st.status.code(), Some(1), "{err}");
    assert!(
        err.contains("host plan failed") && err.contains("endurance"),
        "{err}"
    );
    assert!(
        !out.join("o/firmware.log").exists(),
        "the firmware was started"
    );
    assert!(!out.join("o/sim.log").exists(), "the simulator was started");
}

/// The real-data mission has a recovery point: after the spec holds, the vehicle flies
/// there and circles up to the surface, and is done only there.
#[test]
fn run_ends_at_the_surface_at_the_recovery_point() {
    let mission = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../missions/real-data/realistic.toml"
    );
    let out = scratch("run-realistic");
    let (summary, _) = run_ok(&[mission, "--vehicle", &vehicle("real")], &out);
    let f = &summary["final"];
    assert_eq!(f["mode"], "done", "{summary}");
    assert!(f["depth"].as_f64().unwrap() <= 0.5, "{summary}");
    assert!(
        f["distance_to_recovery_m"].as_f64().unwrap() <= 20.0,
        "{summary}"
    );
    assert_eq!(
        summary["time_at_zero_speed_s"].as_f64(),
        Some(0.0),
        "{summary}"
    );
    let (dur, accepted) = (
        summary["duration_s"].as_f64().unwrap(),
        summary["accepted_at_s"].as_f64().unwrap(),
    );
    assert!(dur > accepted, "the way to recovery counts: {summary}");
}

/// `--realtime --time-scale 50`: one dt per dt / 50 of wall clock; the vehicle computer
/// times every answering cycle (wall and thread CPU) against that deadline.
#[test]
fn run_in_scaled_real_time_reports_cycle_times() {
    let out = scratch("run-rt50");
    let t0 = std::time::Instant::now();
    let (summary, _) = run_ok(
        &[
            STARTER,
            "--realtime",
            "--time-scale",
            "50",
            "--vehicle",
            &vehicle("rt50"),
        ],
        &out,
    );
    let wall = t0.elapsed().as_secs_f64();
    let f = |k: &str| {
        summary[k]
            .as_f64()
            .unwrap_or_else(|| panic!("{k} in {summary}"))
    };
    // About 680 s of mission at 50x: 14 s of wall clock, not the lock-step's 0.2 s.
    let dur = f("duration_s");
    assert!(wall > 0.8 * dur / 50.0, "{wall} s wall for {dur} s");
    assert_eq!(f("deadline_s"), 0.02);
    assert!(f("answers") > 0.9 * dur, "{summary}");
    let (cpu, wall_max, p99) = (
        f("cycle_cpu_max_s"),
        f("cycle_wall_max_s"),
        f("cycle_wall_p99_s"),
    );
    assert!(cpu > 0.0 && p99 > 0.0 && p99 <= wall_max, "{summary}");
    assert!(f("deadline_misses") <= f("answers"));
    assert!(f("deadline_misses_cpu") <= f("deadline_misses") + f("answers"));
    assert_eq!(f("time_at_zero_speed_s"), 0.0);
}

/// `run --profile small`: the starter flies on a vehicle computer started for the small
/// profile, and summary.json reports the profile and the static bytes the firmware
/// allocated at start (the figure `firmware_budget` checks against a counting
/// allocator), within the profile's 1 MiB.
#[test]
fn run_on_the_small_profile_reports_its_static_budget() {
    use auvplan_core::capacity::SMALL;
    use auvplan_firmware_sim::firmware::Buffers;
    use auvplan_firmware_sim::planning::{PlannerMemory, static_budget};

    let out = scratch("run-small");
    let (summary, _) = run_ok(
        &[
            STARTER,
            "--profile",
            "small",
            "--vehicle",
            &vehicle("small"),
        ],
        &out,
    );
    assert_eq!(summary["satisfied"], true, "{summary}");
    assert_eq!(summary["firmware_profile"], "small");
    let expected: usize = static_budget(
        &Buffers::new(SMALL.tables_bytes),
        &PlannerMemory::new(&SMALL),
    )
    .iter()
    .map(|r| r.2)
    .sum();
    assert_eq!(
        summary["firmware_static_bytes"].as_u64(),
        Some(expected as u64),
        "{summary}"
    );
    assert!(expected <= 1 << 20);
}
