//! Capacity profiles end to end: the host refuses tables that do not fit a profile
//! (naming each capacity with the need and the limit), `inspect` reports use against
//! one, `plan` plans within one, and the vehicle computer started for a profile refuses
//! an upload that does not fit it, with the limit named, while accepting one that does.

use std::path::{Path, PathBuf};
use std::process::Command;

use auvplan_core::capacity::{LARGE, MEDIUM, SMALL};
use auvplan_core::link::{
    Ack, Command as LinkCommand, HelmMsg, NavMsg, StatusMsg, UploadAck, UploadRequest,
};
use auvplan_firmware_sim::firmware::{Buffers, Cycle, Firmware, Io, Mission, Settings, cycle};
use auvplan_firmware_sim::planning::VehiclePlanner;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn auvplan(args: &[&str]) -> (i32, String, String) {
    let exe = root().join("target/debug/auvplan");
    let exe = if exe.exists() {
        exe
    } else {
        root().join("target/release/auvplan")
    };
    let out = Command::new(exe)
        .args(args)
        .current_dir(root())
        .output()
        .unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn tables(mission: &str) -> Vec<u8> {
    let m = auvplan::plan::load_mission(&root().join(mission).to_string_lossy()).unwrap();
    auvplan::plan::build_tables(&m, None).unwrap().bytes
}

#[test]
fn compile_refuses_what_does_not_fit_and_names_each_capacity() {
    let out = std::env::temp_dir().join(format!("auvplan-profile-{}.auvt", std::process::id()));
    let _ = std::fs::remove_file(&out);
    let o = out.to_string_lossy().into_owned();
    let (code, _, err) = auvplan(&[
        "compile",
        "missions/coverage-10.toml",
        "--profile",
        "small",
        "-o",
        &o,
    ]);
    assert_eq!(code, 2, "{err}");
    for line in [
        "the tables do not fit the small profile",
        "dfa_states         the mission needs      1024, the profile holds        64",
        "abstract_states    the mission needs    656384, the profile holds     20480",
        // Coverage-10 fits medium: the hint names it, not a profile it was already on.
        "the smallest larger profile that holds it: --profile medium",
    ] {
        assert!(err.contains(line), "missing {line:?} in:\n{err}");
    }
    assert!(
        !Path::new(&out).exists(),
        "nothing is written for a refused profile"
    );
    // The same mission fits medium; an unknown profile is a clear argument error.
    let (code, _, err) = auvplan(&[
        "compile",
        "missions/coverage-10.toml",
        "--profile",
        "medium",
        "-o",
        &o,
    ]);
    assert_eq!(code, 0, "{err}");
    let (code, _, err) = auvplan(&["inspect", &o, "--profile", "small"]);
    assert_eq!(code, 0, "{err}");
    let (_, report, _) = auvplan(&["inspect", &o, "--profile", "small"]);
    assert!(
        report.contains("capacity use against the small profile"),
        "{report}"
    );
    assert!(
        report.contains("capacities exceed the small profile"),
        "{report}"
    );
    let (_, report, _) = auvplan(&["inspect", &o, "--profile", "medium"]);
    assert!(!report.contains("exceeds"), "{report}");
    let (code, _, err) = auvplan(&["inspect", &o, "--profile", "huge"]);
    assert_eq!(code, 2);
    assert!(
        err.contains("unknown profile \"huge\": expected one of small, medium, large"),
        "{err}"
    );
    let _ = std::fs::remove_file(&out);
}

#[test]
fn plan_within_a_profile_solves_the_missions_it_fits() {
    for (mission, p) in [
        ("missions/starter.toml", &SMALL),
        ("missions/coverage-5.toml", &SMALL),
        ("missions/coverage-10.toml", &MEDIUM),
    ] {
        let t = tables(mission);
        auvplan::profile::check_fit(mission, &t, p).unwrap();
        let run = auvplan::plan::plan_tables_in(&t, None, 60.0, p).unwrap();
        assert_eq!(
            run.status,
            auvplan_core::planner::PlannerStatus::Solved,
            "{mission} on {}",
            p.name
        );
        assert!(run.stats.vertices as usize <= p.tree_vertices);
        assert!(run.steps.len() <= p.plan_steps);
    }
    let t = tables("missions/coverage-10.toml");
    let e = auvplan::profile::check_fit("coverage-10", &t, &SMALL).unwrap_err();
    assert_eq!(e.exit_code, 2);
    assert!(auvplan::profile::check_fit("coverage-10", &t, &LARGE).is_ok());
}

/// An `Io` that serves one upload and keeps its ack.
struct UploadIo<'a> {
    request: Option<(UploadRequest, &'a [u8])>,
    ack: Option<UploadAck>,
}

impl Io for UploadIo<'_> {
    fn wall_s(&self) -> f64 {
        0.0
    }
    fn recv_nav(&mut self) -> Option<NavMsg> {
        None
    }
    fn serve_request(&mut self, f: &mut dyn FnMut(&UploadRequest, &[u8]) -> UploadAck) {
        if let Some((r, p)) = self.request.take() {
            self.ack = Some(f(&r, p));
        }
    }
    fn send_helm(&mut self, _: &HelmMsg) {}
    fn send_status(&mut self, _: &StatusMsg) {}
}

fn upload(profile: &'static auvplan_core::capacity::Profile, t: &[u8]) -> (Cycle, Ack) {
    let mut fw = Firmware::new(
        Settings {
            profile,
            ..Settings::default()
        },
        None,
    );
    let mut bufs = Buffers::new(profile.tables_bytes);
    let mut io = UploadIo {
        request: Some((UploadRequest::new(LinkCommand::Upload, t), t)),
        ack: None,
    };
    let c = cycle::<Mission, VehiclePlanner>(&mut fw, None, None, &mut bufs.staging, &mut io);
    (c, io.ack.unwrap().validate().unwrap())
}

#[test]
fn the_vehicle_refuses_an_upload_that_does_not_fit_its_profile() {
    // Fits small's tables buffer but needs more than the profile holds (10 areas, 1,024
    // DFA states): a mission compiled for a larger vehicle. The refusal names the first
    // capacity exceeded and the profile's limit.
    let big = tables("missions/ompl-coverage-10.toml");
    assert!(big.len() <= SMALL.tables_bytes, "{} B", big.len());
    let (c, ack) = upload(&SMALL, &big);
    assert_eq!(c, Cycle::Continue);
    let text = format!("{ack:?}");
    assert!(
        matches!(ack, Ack::Decode(_)),
        "refused as not fitting: {text}"
    );
    let msg = match ack {
        Ack::Decode(e) => e.to_string(),
        _ => String::new(),
    };
    assert!(
        msg.contains("field `propositions`")
            && msg.contains("10 exceeds this core's capacity of 8"),
        "{msg}"
    );
    // Too big for the buffer itself: refused before decoding, with the buffer's size.
    let c10 = tables("missions/coverage-10.toml");
    let (_, ack) = upload(&SMALL, &c10);
    assert!(matches!(ack, Ack::TooLarge { .. }), "{ack:?}");
    // A mission that fits is accepted.
    let (c, ack) = upload(&SMALL, &tables("missions/coverage-5.toml"));
    assert_eq!(c, Cycle::NewMission);
    assert!(matches!(ack, Ack::Accepted { .. }), "{ack:?}");
}
