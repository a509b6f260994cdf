//! Shared pieces of the end-to-end tests: find the binaries, spawn them as real
//! processes with a unique vehicle name, kill them on drop, and build tables files.
#![allow(dead_code)]

#[path = "../support/two_areas.rs"]
mod two_areas;

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::OnceLock;
use std::time::{Duration, Instant};

use auvplan::link_host::StatusWatch;
use auvplan::mission::Mission;
use auvplan_core::link::Status;
use auvplan_firmware_sim::transport::LinkName;

/// Where the workspace's binaries are: `target/<profile>`, beside this test's own
/// `deps/` folder. No test builds them. `cargo test --workspace` already has: Cargo
/// builds a package's binaries before running its integration tests, and both `auvplan`
/// (host) and `auvplan-firmware-sim` have integration tests, so both are in
/// `target/<profile>` before any test runs. Running this package alone
/// (`cargo test -p auvplan-tests`) needs `cargo build --bins` first; a missing binary
/// says so.
pub fn bin_dir() -> &'static Path {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| {
        let exe = std::env::current_exe().expect("test executable path");
        // target/<profile>/deps/<test> -> target/<profile>
        let profile_dir = exe
            .parent()
            .and_then(Path::parent)
            .expect("test executable in target/<profile>/deps")
            .to_path_buf();
        for bin in ["auvplan", "auvplan-firmware-sim"] {
            let path = profile_dir.join(format!("{bin}{}", std::env::consts::EXE_SUFFIX));
            assert!(
                path.is_file(),
                "{} is missing: `cargo test --workspace` builds it; with `-p auvplan-tests` \
                 alone, run `cargo build --bins` (same profile) first",
                path.display()
            );
        }
        profile_dir
    })
}

/// Runs `auvplan run ARGS --out OUT`, asserts it succeeded (showing its output when
/// not), and returns `summary.json` and what it printed.
pub fn run_ok(args: &[&str], out: &Path) -> (serde_json::Value, String) {
    let st = Command::new(bin_dir().join("auvplan"))
        .arg("run")
        .args(args)
        .arg("--out")
        .arg(out)
        .output()
        .expect("running auvplan run");
    let stdout = String::from_utf8_lossy(&st.stdout).into_owned();
    assert!(
        st.status.success(),
        "auvplan run {}:\n{stdout}\n{}",
        args.join(" "),
        String::from_utf8_lossy(&st.stderr)
    );
    let text = std::fs::read_to_string(out.join("summary.json")).expect("summary.json");
    (
        serde_json::from_str(&text).expect("summary.json is JSON"),
        stdout,
    )
}

/// A child process killed (SIGKILL) and reaped when dropped, also on panic.
#[derive(Debug)]
pub struct Proc {
    pub name: String,
    child: Option<Child>,
}

impl Proc {
    pub fn spawn(name: &str, bin: &str, args: &[String]) -> Proc {
        let path = bin_dir().join(bin);
        let child = Command::new(&path)
            .args(args)
            .stdin(Stdio::null())
            .stdout(Stdio::null())
            .stderr(Stdio::inherit())
            .spawn()
            .unwrap_or_else(|e| panic!("spawning {}: {e}", path.display()));
        Proc {
            name: name.to_string(),
            child: Some(child),
        }
    }

    /// Kills the process (as a crash would) and waits for it.
    pub fn kill(&mut self) {
        if let Some(mut c) = self.child.take() {
            let _ = c.kill();
            let _ = c.wait();
        }
    }

    pub fn is_running(&mut self) -> bool {
        self.child
            .as_mut()
            .is_some_and(|c| matches!(c.try_wait(), Ok(None)))
    }
}

impl Drop for Proc {
    fn drop(&mut self) {
        self.kill();
    }
}

/// A vehicle name unique to this test and process.
pub fn vehicle(test: &str) -> String {
    format!("t{}-{test}", std::process::id())
}

pub fn link(vehicle: &str) -> LinkName {
    LinkName::new("", vehicle).expect("valid vehicle name")
}

pub fn firmware(vehicle: &str, state_dir: Option<&Path>) -> Proc {
    let mut args = vec!["--vehicle".to_string(), vehicle.to_string()];
    if let Some(d) = state_dir {
        args.push("--state-dir".into());
        args.push(d.display().to_string());
    }
    Proc::spawn("firmware", "auvplan-firmware-sim", &args)
}

pub fn sim(vehicle: &str, mission: &Path, state_file: &Path) -> Proc {
    let args = [
        "sim",
        &mission.display().to_string(),
        "--vehicle",
        vehicle,
        "--lockstep",
        "--state-file",
        &state_file.display().to_string(),
        "--helm-wait",
        "0.05",
    ]
    .map(String::from);
    Proc::spawn("sim", "auvplan", &args)
}

/// A fresh scratch directory for one test.
pub fn scratch(test: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("auvplan-e2e-{}-{test}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("scratch dir");
    d
}

pub use two_areas::TWO_AREAS as MISSION;

/// Writes the test mission and its tables (DFA, world and vehicle sections).
pub fn mission_files(dir: &Path, spec: &str) -> (PathBuf, PathBuf) {
    let text = MISSION.replace("F a1 & F a2", spec);
    let toml_path = dir.join("mission.toml");
    std::fs::write(&toml_path, &text).expect("write mission");
    let m: Mission = toml::from_str(&text).expect("mission parses");
    let built = auvplan::plan::build_tables(&m, None).expect("tables build");
    let auvt = dir.join("mission.auvt");
    std::fs::write(&auvt, &built.bytes).expect("write tables");
    (toml_path, auvt)
}

/// Waits for a status satisfying `pred`, panicking with `what` and the last status.
pub fn expect_status(
    w: &StatusWatch,
    timeout: Duration,
    what: &str,
    pred: impl FnMut(&Status) -> bool,
) -> Status {
    match w.wait_for(timeout, pred) {
        Ok(s) => s,
        Err(last) => panic!("timed out waiting for {what}; last status: {last:?}"),
    }
}

/// Polls `f` until it returns true or the timeout passes.
pub fn eventually(timeout: Duration, mut f: impl FnMut() -> bool) -> bool {
    let start = Instant::now();
    while start.elapsed() < timeout {
        if f() {
            return true;
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    false
}
