//! The network link on a real network: the vehicle (firmware and simulator) in one
//! network namespace, the laptop's commands in another, joined through a third, the
//! "wire": `vehicle veth <-> [wire] <-> veth laptop`. Addresses 10.200.0.1 (vehicle)
//! and 10.200.0.2 (laptop) exist only inside the test's namespaces, and zenoh runs
//! without scouting, so traffic goes only between them.
//!
//! The wire applies loss, delay and cuts: `tc netem` on its two veth ends (bridged)
//! where the kernel has `sch_netem`, otherwise the same impairment in user space
//! (`netns_support/wire.rs`: frames relayed between the two ends over raw sockets, each
//! dropped or delayed as netem would). Kernels built without `CONFIG_NET_SCH_NETEM`,
//! as this project's CI machines are, take the second way; the test says which.
//!
//! Needs root and iproute2 (CI runs as root; `.ci/run` installs iproute2): where
//! namespaces cannot be made, each test says so and passes without running.

mod e2e_support;
#[path = "netns_support/wire.rs"]
mod wire;

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};

use auvplan_core::link::Command as LinkCommand;
use auvplan_core::tables::MissionTables;
use e2e_support::{bin_dir, mission_files, scratch};
use serde_json::Value;
use wire::{Impairment, Wire};

const VEHICLE_IP: &str = "10.200.0.1";
const LAPTOP_IP: &str = "10.200.0.2";
/// The realtime factor the simulator runs at: the 294 s mission takes about a minute.
const TIME_SCALE: &str = "5";

/// 10% loss, as the issue asks.
const LOSSY: Impairment = Impairment {
    loss: 0.10,
    delay: Duration::ZERO,
    jitter: Duration::ZERO,
};
/// 200 ms ± 50 ms each way.
const DELAYED: Impairment = Impairment {
    loss: 0.0,
    delay: Duration::from_millis(200),
    jitter: Duration::from_millis(50),
};
/// Both.
const LOSSY_AND_DELAYED: Impairment = Impairment {
    loss: 0.10,
    ..DELAYED
};

static NEXT: AtomicUsize = AtomicUsize::new(0);

/// What impairs the wire.
enum Impairer {
    /// The kernel's `tc netem` on both wire ends, bridged.
    Netem,
    /// The user-space relay.
    Relay(Wire),
}

/// Three namespaces and two veth pairs, removed on drop (also on panic).
struct Netns {
    vehicle_ns: String,
    laptop_ns: String,
    wire_ns: String,
    vehicle_dev: String,
    laptop_dev: String,
    /// The wire's ends: facing the vehicle, facing the laptop.
    wire_devs: [String; 2],
    impairer: Option<Impairer>,
}

fn ip(args: &[&str]) -> Result<(), String> {
    let out = Command::new("ip")
        .args(args)
        .output()
        .map_err(|e| format!("ip {}: {e}", args.join(" ")))?;
    if out.status.success() {
        Ok(())
    } else {
        Err(format!(
            "ip {}: {}",
            args.join(" "),
            String::from_utf8_lossy(&out.stderr).trim()
        ))
    }
}

impl Netns {
    /// `None` (with the reason printed) where namespaces cannot be made.
    fn new() -> Option<Netns> {
        let n = NEXT.fetch_add(1, Ordering::Relaxed);
        let pid = std::process::id();
        let p = pid % 1_000_000;
        let mut net = Netns {
            vehicle_ns: format!("auvplan-{pid}-{n}-vehicle"),
            laptop_ns: format!("auvplan-{pid}-{n}-laptop"),
            wire_ns: format!("auvplan-{pid}-{n}-wire"),
            // Interface names: at most 15 bytes.
            vehicle_dev: format!("av{p}v{n}"),
            laptop_dev: format!("av{p}l{n}"),
            wire_devs: [format!("aw{p}v{n}"), format!("aw{p}l{n}")],
            impairer: None,
        };
        match net.setup() {
            Ok(how) => {
                eprintln!("network: {how}");
                Some(net)
            }
            Err(e) => {
                eprintln!(
                    "SKIPPED: cannot make network namespaces here (needs root and iproute2): {e}"
                );
                None
            }
        }
    }

    fn setup(&mut self) -> Result<String, String> {
        for ns in [&self.vehicle_ns, &self.laptop_ns, &self.wire_ns] {
            ip(&["netns", "add", ns])?;
        }
        let w = &self.wire_ns;
        for (ns, dev, wdev, addr) in [
            (
                &self.vehicle_ns,
                &self.vehicle_dev,
                &self.wire_devs[0],
                VEHICLE_IP,
            ),
            (
                &self.laptop_ns,
                &self.laptop_dev,
                &self.wire_devs[1],
                LAPTOP_IP,
            ),
        ] {
            ip(&[
                "-n", ns, "link", "add", dev, "type", "veth", "peer", "name", wdev, "netns", w,
            ])?;
            ip(&["-n", ns, "addr", "add", &format!("{addr}/24"), "dev", dev])?;
            // One segment per frame: a raw-socket relay cannot pass offloaded
            // super-frames on, and netem should drop segments, not bursts of them.
            let _ = ip(&["-n", ns, "link", "set", dev, "gso_max_segs", "1"]);
            ip(&["-n", ns, "link", "set", dev, "up"])?;
            ip(&["-n", ns, "link", "set", "lo", "up"])?;
            ip(&["-n", w, "link", "set", wdev, "up"])?;
        }
        let [wv, wl] = &self.wire_devs;
        let netem = Command::new("ip")
            .args([
                "netns", "exec", w, "tc", "qdisc", "add", "dev", wv, "root", "netem",
            ])
            .output();
        if netem.is_ok_and(|o| o.status.success()) {
            ip(&["-n", w, "link", "add", "br0", "type", "bridge"])?;
            ip(&["-n", w, "link", "set", wv, "master", "br0"])?;
            ip(&["-n", w, "link", "set", wl, "master", "br0"])?;
            ip(&["-n", w, "link", "set", "br0", "up"])?;
            self.impairer = Some(Impairer::Netem);
            Ok("veth pairs bridged in the wire namespace; impaired by tc netem".into())
        } else {
            self.impairer = Some(Impairer::Relay(Wire::start(w, wv, wl)?));
            Ok(
                "veth pairs joined by the user-space relay in the wire namespace \
                 (this kernel has no sch_netem)"
                    .into(),
            )
        }
    }

    /// Sets the wire's loss and delay (each way); `Impairment::CUT` cuts it.
    fn impair(&self, i: Impairment) {
        match &self.impairer {
            Some(Impairer::Relay(w)) => w.set(i),
            Some(Impairer::Netem) => {
                let loss = format!("{}%", i.loss * 100.0);
                let delay = format!("{}ms", i.delay.as_millis());
                let jitter = format!("{}ms", i.jitter.as_millis());
                for dev in &self.wire_devs {
                    ip(&[
                        "netns",
                        "exec",
                        &self.wire_ns,
                        "tc",
                        "qdisc",
                        "replace",
                        "dev",
                        dev,
                        "root",
                        "netem",
                        "loss",
                        &loss,
                        "delay",
                        &delay,
                        &jitter,
                    ])
                    .expect("tc netem");
                }
            }
            None => {}
        }
    }

    /// Relay frame counts (forwarded, dropped, refused by the far end), if a relay.
    fn relay_counts(&self) -> Option<(u64, u64, u64)> {
        match &self.impairer {
            Some(Impairer::Relay(w)) => Some(w.counts()),
            _ => None,
        }
    }

    /// Replaces the root qdisc of the vehicle's and the laptop's interfaces
    /// (`["tbf", "rate", ...]`).
    fn qdisc(&self, spec: &[&str]) -> Result<(), String> {
        for (ns, dev) in self.ends() {
            let mut args = vec![
                "netns", "exec", ns, "tc", "qdisc", "replace", "dev", dev, "root",
            ];
            args.extend_from_slice(spec);
            ip(&args)?;
        }
        Ok(())
    }

    fn clear_qdisc(&self) {
        for (ns, dev) in self.ends() {
            let _ = ip(&[
                "netns", "exec", ns, "tc", "qdisc", "del", "dev", dev, "root",
            ]);
        }
    }

    fn ends(&self) -> [(&str, &str); 2] {
        [
            (&self.vehicle_ns, &self.vehicle_dev),
            (&self.laptop_ns, &self.laptop_dev),
        ]
    }

    fn spawn(&self, ns: &str, bin: &str, args: &[String], log: &Path) -> NsProc {
        let f = std::fs::File::create(log).expect("log file");
        let child = Command::new("ip")
            .args(["netns", "exec", ns])
            .arg(bin_dir().join(bin))
            .args(args)
            .stdin(Stdio::null())
            .stdout(f.try_clone().expect("log"))
            .stderr(f)
            .spawn()
            .expect("spawn in namespace");
        NsProc {
            child: Some(child),
            log: log.to_path_buf(),
        }
    }

    /// Runs `auvplan ARGS` in the laptop's namespace.
    fn laptop(&self, args: &[&str]) -> Output {
        Command::new("ip")
            .args(["netns", "exec", &self.laptop_ns])
            .arg(bin_dir().join("auvplan"))
            .args(args)
            .output()
            .expect("auvplan in the laptop namespace")
    }
}

impl Drop for Netns {
    fn drop(&mut self) {
        // The relay first (its sockets hold the wire's interfaces), then the
        // namespaces: deleting one removes its veth ends, and the pairs with them.
        self.impairer = None;
        for ns in [&self.vehicle_ns, &self.laptop_ns, &self.wire_ns] {
            let _ = ip(&["netns", "del", ns]);
        }
    }
}

/// A process in a namespace (`ip netns exec` execs it: the pid is the process's),
/// stopped with SIGTERM then SIGKILL on drop.
struct NsProc {
    child: Option<Child>,
    log: PathBuf,
}

impl NsProc {
    fn stop(&mut self) {
        if let Some(mut c) = self.child.take() {
            let _ = Command::new("kill")
                .args(["-TERM", &c.id().to_string()])
                .status();
            let start = Instant::now();
            while start.elapsed() < Duration::from_secs(5) {
                if matches!(c.try_wait(), Ok(Some(_))) {
                    return;
                }
                std::thread::sleep(Duration::from_millis(20));
            }
            let _ = c.kill();
            let _ = c.wait();
        }
    }

    fn exited(&mut self) -> Option<std::process::ExitStatus> {
        self.child
            .as_mut()
            .and_then(|c| c.try_wait().ok().flatten())
    }

    fn log(&self) -> String {
        std::fs::read_to_string(&self.log).unwrap_or_default()
    }
}

impl Drop for NsProc {
    fn drop(&mut self) {
        self.stop();
    }
}

fn endpoint(port: u16) -> String {
    format!("tcp/{VEHICLE_IP}:{port}")
}

fn keygen(dir: &Path, vehicle: &str) -> PathBuf {
    let p = dir.join(format!("{vehicle}.key"));
    let st = Command::new(bin_dir().join("auvplan"))
        .args(["keygen", "--vehicle", vehicle, "-o"])
        .arg(&p)
        .status()
        .expect("keygen");
    assert!(st.success());
    p
}

/// A key file naming `vehicle` with another key's bytes (or fresh ones): a forger's.
fn other_key(dir: &Path, vehicle: &str, name: &str) -> PathBuf {
    let p = keygen(dir, &format!("{vehicle}-{name}"));
    let text = std::fs::read_to_string(&p).unwrap();
    let line = text.lines().last().unwrap();
    let hex = line.split_once(' ').unwrap().1;
    std::fs::write(&p, format!("{vehicle} {hex}\n")).unwrap();
    p
}

fn firmware(net: &Netns, dir: &Path, vehicle: &str, key: &Path, port: u16) -> NsProc {
    let state = dir.join(format!("{vehicle}-state"));
    std::fs::create_dir_all(&state).unwrap();
    let args = [
        "--vehicle",
        vehicle,
        "--state-dir",
        &state.display().to_string(),
        "--listen",
        &endpoint(port),
        "--key",
        &key.display().to_string(),
        "--time-scale",
        TIME_SCALE,
    ]
    .map(String::from);
    net.spawn(
        &net.vehicle_ns,
        "auvplan-firmware-sim",
        &args,
        &dir.join(format!("{vehicle}-firmware.log")),
    )
}

fn sim(net: &Netns, dir: &Path, vehicle: &str, mission: &Path, trace: &Path) -> NsProc {
    let args = [
        "sim",
        &mission.display().to_string(),
        "--vehicle",
        vehicle,
        "--realtime",
        "--time-scale",
        TIME_SCALE,
        "--trace",
        &trace.display().to_string(),
    ]
    .map(String::from);
    net.spawn(
        &net.vehicle_ns,
        "auvplan",
        &args,
        &dir.join(format!("{vehicle}-sim.log")),
    )
}

fn text(o: &Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

/// `auvplan upload|abort|send-frame ...` from the laptop; (succeeded, output, seconds).
fn command(net: &Netns, args: &[&str]) -> (bool, String, f64) {
    let t = Instant::now();
    let o = net.laptop(args);
    (o.status.success(), text(&o), t.elapsed().as_secs_f64())
}

/// `auvplan status --connect ... --json` from the laptop (`None`: no authentic status).
fn status(net: &Netns, vehicle: &str, key: &Path, endpoints: &[String]) -> Option<Value> {
    status_over(net, vehicle, key, endpoints, "2")
}

/// `status`, listening `window` seconds.
fn status_over(
    net: &Netns,
    vehicle: &str,
    key: &Path,
    endpoints: &[String],
    window: &str,
) -> Option<Value> {
    let mut args = vec!["status", "--vehicle", vehicle, "--json", "--window", window];
    let k = key.display().to_string();
    args.extend(["--key", &k]);
    for e in endpoints {
        args.extend(["--connect", e.as_str()]);
    }
    let o = net.laptop(&args);
    if !o.status.success() {
        return None;
    }
    serde_json::from_slice(&o.stdout).ok()
}

/// Polls the status until `pred` holds; panics with the last one after `timeout`.
fn wait_status(
    net: &Netns,
    vehicle: &str,
    key: &Path,
    endpoints: &[String],
    timeout: Duration,
    what: &str,
    mut pred: impl FnMut(&Value) -> bool,
) -> Value {
    let start = Instant::now();
    let mut last = None;
    while start.elapsed() < timeout {
        if let Some(s) = status(net, vehicle, key, endpoints) {
            if pred(&s) {
                return s;
            }
            last = Some(s);
        }
    }
    panic!("timed out waiting for {what}; last status {last:?}");
}

fn mode(s: &Value) -> &str {
    s["mode"].as_str().unwrap_or("")
}

/// The spec, judged on the simulator's true trace (`t,x,y,depth,...,vehicle_mode`).
fn satisfied_on_truth(tables: &[u8], trace: &Path) -> (bool, usize, Vec<String>) {
    let t = MissionTables::decode(tables).expect("tables decode");
    let csv = std::fs::read_to_string(trace).expect("sim trace");
    let mut z = t.dfa().unwrap().initial();
    let mut accepted = false;
    let mut rows = 0;
    let mut modes = Vec::new();
    for line in csv.lines().skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        let num = |i: usize| f[i].parse::<f32>().expect("number");
        let label = t.world.label(num(1), num(2), num(3));
        z = t.dfa().unwrap().step(z, label).unwrap_or(z);
        accepted |= t.dfa().unwrap().is_accepting(z);
        rows += 1;
        let m = f[8].to_string();
        if modes.last() != Some(&m) {
            modes.push(m);
        }
    }
    (accepted, rows, modes)
}

#[test]
fn a_mission_is_flown_across_the_network_through_a_cut_refusing_forged_replayed_and_unkeyed_commands()
 {
    let Some(net) = Netns::new() else { return };
    let dir = scratch("netns-fly");
    let vehicle = format!("n{}", std::process::id());
    let key = keygen(&dir, &vehicle);
    let eps = vec![endpoint(7447)];
    let (toml, auvt) = mission_files(&dir, "F a1 & F a2");
    let tables = std::fs::read(&auvt).unwrap();
    // The whole mission over 10% loss and 200 ms ± 50 ms each way.
    net.impair(LOSSY_AND_DELAYED);
    let mut fw = firmware(&net, &dir, &vehicle, &key, 7447);
    let frame = dir.join("upload.frame");
    let (ok, out, secs) = command(
        &net,
        &[
            "upload",
            &auvt.display().to_string(),
            "--vehicle",
            &vehicle,
            "--connect",
            &eps[0],
            "--key",
            &key.display().to_string(),
            "--save-frame",
            &frame.display().to_string(),
            "--timeout",
            "20",
        ],
    );
    assert!(ok, "upload over the network: {out}\nfirmware: {}", fw.log());
    eprintln!("upload accepted in {secs:.2} s at 10% loss, 200 ms ± 50 ms: {out}");
    let trace = dir.join("truth.csv");
    let mut sim = sim(&net, &dir, &vehicle, &toml, &trace);
    let s = wait_status(
        &net,
        &vehicle,
        &key,
        &eps,
        Duration::from_secs(60),
        "executing",
        |s| mode(s) == "executing",
    );
    let mission = s["mission_id"].clone();

    // Refused: the saved upload sent again (a copy of the command last taken, so not
    // carried out again; an older counter is refused as a replay in the interrupted-
    // upload test), an abort under a forger's key, an abort without a tag.
    let k = key.display().to_string();
    let link = ["--vehicle", vehicle.as_str(), "--connect", eps[0].as_str()];
    let mut replay = vec!["send-frame", frame.to_str().unwrap()];
    replay.extend(link);
    replay.extend(["--key", &k]);
    let (ok, out, _) = command(&net, &replay);
    assert!(!ok && out.contains("not carried out again"), "{out}");
    let forged = other_key(&dir, &vehicle, "forger");
    let f = forged.display().to_string();
    let mut abort = vec!["abort"];
    abort.extend(link);
    abort.extend(["--key", &f]);
    let (ok, out, _) = command(&net, &abort);
    assert!(!ok, "a forged abort must be refused: {out}");
    let unkeyed = dir.join("unkeyed.frame");
    let bytes = auvplan_firmware_sim::net::command_frame(
        None,
        &vehicle,
        u64::MAX - 1,
        LinkCommand::Abort,
        &[],
    )
    .unwrap();
    std::fs::write(&unkeyed, bytes).unwrap();
    let mut send = vec!["send-frame", unkeyed.to_str().unwrap()];
    send.extend(link);
    send.extend(["--key", &k]);
    let (ok, out, _) = command(&net, &send);
    assert!(!ok && out.contains("no authentication tag"), "{out}");
    let s = wait_status(
        &net,
        &vehicle,
        &key,
        &eps,
        Duration::from_secs(45),
        "the refusals in the status",
        |s| s["commands_refused"].as_u64() >= Some(3),
    );
    assert_eq!(s["last_refusal"], "no authentication tag", "{s}");
    assert_eq!(s["commands_accepted"], 1, "{s}");
    assert_eq!(s["mission_id"], mission, "{s}");
    assert_eq!(
        mode(&s),
        "executing",
        "refused commands touched the mission: {s}"
    );
    let before_cut_t = s["t_s"].as_f64().unwrap();

    // The dive: 30 s without a network. The vehicle carries on.
    net.impair(Impairment::CUT);
    let cut = Instant::now();
    let during = status(&net, &vehicle, &key, &eps);
    assert!(during.is_none(), "status through a cut link: {during:?}");
    while cut.elapsed() < Duration::from_secs(30) {
        if let Some(st) = fw.exited() {
            panic!("the firmware stopped ({st}): {}", fw.log());
        }
        // The simulator ends on its own only when the mission is done.
        if let Some(st) = sim.exited() {
            assert!(st.success(), "the simulator failed: {}", sim.log());
        }
        std::thread::sleep(Duration::from_millis(200));
    }
    net.impair(LOSSY_AND_DELAYED);
    let s = wait_status(
        &net,
        &vehicle,
        &key,
        &eps,
        Duration::from_secs(60),
        "status after the cut",
        |_| true,
    );
    let after_t = s["t_s"].as_f64().unwrap();
    eprintln!("after the cut: {s}");
    assert!(
        after_t > before_cut_t + 100.0,
        "the mission did not go on through the cut: t {before_cut_t} -> {after_t}"
    );
    assert!(
        matches!(mode(&s), "executing" | "done"),
        "mode after the cut: {s}"
    );
    assert_eq!(s["mission_id"], mission);
    // Link quality over 3 s at 10% loss and 200 ms each way.
    // A new session's handshake can lose its first packets: up to three tries.
    let q = (0..3)
        .find_map(|_| status_over(&net, &vehicle, &key, &eps, "3"))
        .expect("status over 3 s");
    eprintln!(
        "link quality at 10% loss, 200 ms ± 50 ms: {}",
        q["link_quality"]
    );
    // How much comes through a new session's first seconds varies widely here (a
    // lost segment stalls TCP for a retransmission timeout): the figure is reported,
    // and must show a live link.
    assert!(q["link_quality"].as_f64().unwrap() > 0.0, "{q}");
    let s = wait_status(
        &net,
        &vehicle,
        &key,
        &eps,
        Duration::from_secs(120),
        "done",
        |s| mode(s) == "done",
    );
    assert_eq!(s["mission_id"], mission);
    sim.stop();
    fw.stop();
    let (ok, rows, modes) = satisfied_on_truth(&tables, &trace);
    assert!(rows > 100, "trace of {rows} rows");
    assert!(
        ok,
        "the spec does not hold on the true trace (modes {modes:?})"
    );
    assert!(
        !modes.iter().any(|m| m == "aborted" || m == "safe"),
        "the vehicle left its mission: {modes:?}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn two_vehicles_on_one_network_keep_their_commands_apart() {
    let Some(net) = Netns::new() else { return };
    let dir = scratch("netns-two");
    let (a, b) = (
        format!("a{}", std::process::id()),
        format!("b{}", std::process::id()),
    );
    let (ka, kb) = (keygen(&dir, &a), keygen(&dir, &b));
    let _fa = firmware(&net, &dir, &a, &ka, 7447);
    let _fb = firmware(&net, &dir, &b, &kb, 7448);
    // One zenoh network: the laptop reaches both vehicles through one session.
    let eps = vec![endpoint(7447), endpoint(7448)];
    let (_, auvt) = mission_files(&dir, "F a1 & F a2");
    let conn = |v: &str, k: &Path, cmd: &[&str]| {
        let mut args: Vec<String> = cmd.iter().map(|s| s.to_string()).collect();
        args.extend(["--vehicle".into(), v.into(), "--key".into()]);
        args.push(k.display().to_string());
        for e in &eps {
            args.extend(["--connect".into(), e.clone()]);
        }
        args.extend(["--timeout".into(), "15".into()]);
        let refs: Vec<&str> = args.iter().map(String::as_str).collect();
        command(&net, &refs)
    };
    let frame = dir.join("a.frame");
    let f = frame.display().to_string();
    let (ok, out, _) = conn(
        &a,
        &ka,
        &["upload", &auvt.display().to_string(), "--save-frame", &f],
    );
    assert!(ok, "upload to {a}: {out}");
    let sa = wait_status(
        &net,
        &a,
        &ka,
        &eps,
        Duration::from_secs(20),
        "a loaded",
        |s| s["mission_id"] != "0x00000000",
    );
    let sb = wait_status(
        &net,
        &b,
        &kb,
        &eps,
        Duration::from_secs(20),
        "b idle",
        |_| true,
    );
    assert_eq!(mode(&sb), "idle", "{b} took {a}'s upload: {sb}");
    assert_eq!(sb["mission_id"], "0x00000000");
    // A's frame sent to B, and an abort for B under A's key: both refused by B.
    let (ok, out, _) = conn(&b, &kb, &["send-frame", &f]);
    assert!(!ok && out.contains("addressed to another vehicle"), "{out}");
    let a_key_for_b = dir.join("a-key-for-b.key");
    let hex = std::fs::read_to_string(&ka).unwrap();
    let hex = hex
        .lines()
        .last()
        .unwrap()
        .split_once(' ')
        .unwrap()
        .1
        .to_string();
    {
        use std::io::Write;
        use std::os::unix::fs::OpenOptionsExt;
        let mut fh = std::fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .mode(0o600)
            .open(&a_key_for_b)
            .unwrap();
        writeln!(fh, "{b} {hex}").unwrap();
    }
    let (ok, out, _) = conn(&b, &a_key_for_b, &["abort"]);
    assert!(!ok, "B obeyed an abort under A's key: {out}");
    // A's own abort reaches A only.
    let (ok, out, _) = conn(&a, &ka, &["abort"]);
    assert!(ok, "abort of {a}: {out}");
    let sa2 = wait_status(
        &net,
        &a,
        &ka,
        &eps,
        Duration::from_secs(20),
        "a aborted",
        |s| mode(s) == "aborted",
    );
    assert_eq!(sa2["mission_id"], sa["mission_id"]);
    let sb = wait_status(&net, &b, &kb, &eps, Duration::from_secs(20), "b", |_| true);
    assert_eq!(mode(&sb), "idle", "{sb}");
    assert_eq!(sb["commands_refused"], 2, "{sb}");
    assert_eq!(sb["commands_accepted"], 0, "{sb}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// A real mission of more than 1 MiB: the 2 km peaks-and-gyres world with its
/// seafloor at 8 m (251 x 251 cells) and a 150 h current forecast (151 slices), as a
/// week-long deployment over fine bathymetry would carry. Returns the tables' path and
/// their mission id (the CRC-32 the vehicle reports once it has checked every byte).
fn megabyte_mission(dir: &Path) -> (PathBuf, String) {
    const WORLD: &str = include_str!("../../missions/test-worlds/peaks-gyres-2km.toml");
    let text = WORLD
        .replace("uncertainty = 2.0", "uncertainty = 2.0\nresolution = 8.0")
        .replace("period_h = 12.0", "period_h = 12.0\nduration_h = 150.0");
    let m: auvplan::mission::Mission = toml::from_str(&text).expect("mission parses");
    let built = auvplan::plan::build_tables(&m, None).expect("tables build");
    assert!(
        built.bytes.len() > 1 << 20,
        "the mission is {} bytes, not over 1 MiB",
        built.bytes.len()
    );
    let path = dir.join("big.auvt");
    std::fs::write(&path, &built.bytes).unwrap();
    let crc = auvplan_core::tables::crc32(&built.bytes[..built.bytes.len() - 4]);
    (path, format!("{crc:#010x}"))
}

#[test]
fn an_interrupted_upload_is_discarded_and_a_new_one_goes_through() {
    let Some(net) = Netns::new() else { return };
    let dir = scratch("netns-cut-upload");
    let vehicle = format!("u{}", std::process::id());
    let key = keygen(&dir, &vehicle);
    let eps = vec![endpoint(7447)];
    let k = key.display().to_string();
    let _fw = firmware(&net, &dir, &vehicle, &key, 7447);
    let (_, first) = mission_files(&dir, "F a1 & F a2");
    let first_frame = dir.join("first.frame");
    let up_saving = |file: &Path, timeout: &str, save: Option<&Path>| {
        let f = file.display().to_string();
        let mut args = vec![
            "upload".to_string(),
            f,
            "--replace".into(),
            "--vehicle".into(),
            vehicle.clone(),
            "--connect".into(),
            eps[0].clone(),
            "--key".into(),
            k.clone(),
            "--timeout".into(),
            timeout.into(),
        ];
        if let Some(p) = save {
            args.extend(["--save-frame".into(), p.display().to_string()]);
        }
        let refs: Vec<&str> = args.iter().map(String::as_str).collect();
        command(&net, &refs)
    };
    let up = |file: &Path, timeout: &str| up_saving(file, timeout, None);
    let (ok, out, _) = up_saving(&first, "20", Some(&first_frame));
    assert!(ok, "{out}");
    let s0 = wait_status(
        &net,
        &vehicle,
        &key,
        &eps,
        Duration::from_secs(20),
        "loaded",
        |s| s["mission_id"] != "0x00000000",
    );
    // 1 MiB at 2 Mbit/s takes about 4 s: cut the link 1 s into it, for 10 s.
    let slow = net.qdisc(&["tbf", "rate", "2mbit", "burst", "16kb", "latency", "2s"]);
    if let Err(e) = slow {
        eprintln!("SKIPPED: tc tbf unavailable ({e}): cannot slow the link to cut an upload");
        return;
    }
    let (big, big_id) = megabyte_mission(&dir);
    let started = Instant::now();
    let (big_path, veh, key_s, ep) = (
        big.display().to_string(),
        vehicle.clone(),
        k.clone(),
        eps[0].clone(),
    );
    let laptop_ns = net.laptop_ns.clone();
    let upload = std::thread::spawn(move || {
        Command::new("ip")
            .args(["netns", "exec", &laptop_ns])
            .arg(bin_dir().join("auvplan"))
            .args([
                "upload",
                &big_path,
                "--replace",
                "--vehicle",
                &veh,
                "--connect",
                &ep,
                "--key",
                &key_s,
                "--timeout",
                "6",
            ])
            .output()
            .expect("upload")
    });
    std::thread::sleep(Duration::from_secs(1));
    net.impair(Impairment::CUT);
    let o = upload.join().unwrap();
    assert!(
        !o.status.success(),
        "the upload went through a cut link: {}",
        text(&o)
    );
    eprintln!(
        "interrupted upload gave up after {:.1} s: {}",
        started.elapsed().as_secs_f64(),
        text(&o).trim()
    );
    std::thread::sleep(Duration::from_secs(4));
    net.impair(Impairment::NONE);
    net.clear_qdisc();
    let s = wait_status(
        &net,
        &vehicle,
        &key,
        &eps,
        Duration::from_secs(30),
        "back",
        |_| true,
    );
    assert_eq!(s["mission_id"], s0["mission_id"], "{s}");
    assert_eq!(
        s["uploads_rejected"], s0["uploads_rejected"],
        "a torn upload reached the firmware: {s}"
    );
    // Restart cleanly: the whole mission arrives, is checked end to end and replaces
    // the first.
    let (ok, out, secs) = up(&big, "30");
    assert!(
        ok && out.contains(&format!("accepted (mission {big_id})")),
        "{out}"
    );
    eprintln!("1 MiB mission uploaded in {secs:.2} s: {}", out.trim());
    let s = wait_status(
        &net,
        &vehicle,
        &key,
        &eps,
        Duration::from_secs(20),
        "the big mission",
        |s| s["mission_id"] == big_id.as_str(),
    );
    assert_eq!(
        s["last_answer"],
        format!("accepted (mission {big_id})"),
        "{s}"
    );
    let d = dir.join("second");
    std::fs::create_dir_all(&d).unwrap();
    let (_, second) = mission_files(&d, "F (a2 & F a1)");
    let (ok, out, _) = up(&second, "20");
    assert!(ok && out.contains("accepted"), "{out}");
    let s = wait_status(
        &net,
        &vehicle,
        &key,
        &eps,
        Duration::from_secs(20),
        "new mission",
        |s| s["mission_id"] != s0["mission_id"],
    );
    assert_ne!(s["mission_id"], s0["mission_id"]);
    // The first upload's frame, sent again after later commands: an old counter.
    let replay = first_frame.display().to_string();
    let (ok, out, _) = command(
        &net,
        &[
            "send-frame",
            &replay,
            "--vehicle",
            &vehicle,
            "--connect",
            &eps[0],
            "--key",
            &k,
        ],
    );
    assert!(!ok && out.contains("replayed or old counter"), "{out}");
    let after = wait_status(
        &net,
        &vehicle,
        &key,
        &eps,
        Duration::from_secs(20),
        "after the replay",
        |s| s["last_refusal"] == "replayed or old counter",
    );
    assert_eq!(
        after["mission_id"], s["mission_id"],
        "the replay touched the mission"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_megabyte_upload_completes_at_ten_percent_loss_and_an_abort_is_obeyed_within_five_seconds_at_200_ms()
 {
    let Some(net) = Netns::new() else { return };
    net.impair(LOSSY);
    let dir = scratch("netns-netem");
    let vehicle = format!("m{}", std::process::id());
    let key = keygen(&dir, &vehicle);
    let eps = vec![endpoint(7447)];
    let k = key.display().to_string();
    let _fw = firmware(&net, &dir, &vehicle, &key, 7447);
    let (toml, auvt) = mission_files(&dir, "F a1 & F a2");
    let (big, big_id) = megabyte_mission(&dir);
    let up = |file: &Path| {
        let f = file.display().to_string();
        command(
            &net,
            &[
                "upload",
                &f,
                "--replace",
                "--vehicle",
                &vehicle,
                "--connect",
                &eps[0],
                "--key",
                &k,
                "--timeout",
                "60",
            ],
        )
    };
    let (ok, out, secs) = up(&big);
    assert!(
        ok && out.contains(&format!("accepted (mission {big_id})")),
        "{out}"
    );
    let kb = std::fs::metadata(&big).unwrap().len() as f64 / 1000.0;
    eprintln!(
        "{kb:.0} kB mission at 10% loss: accepted in {secs:.2} s ({:.0} kB/s); relay (forwarded, dropped, refused) {:?}",
        kb / secs,
        net.relay_counts()
    );
    let (ok, out, _) = up(&auvt);
    assert!(ok, "{out}");
    let trace = dir.join("truth.csv");
    let _sim = sim(&net, &dir, &vehicle, &toml, &trace);
    wait_status(
        &net,
        &vehicle,
        &key,
        &eps,
        Duration::from_secs(60),
        "executing",
        |s| mode(s) == "executing",
    );
    net.impair(DELAYED);
    let t = Instant::now();
    let (ok, out, secs) = command(
        &net,
        &[
            "abort",
            "--vehicle",
            &vehicle,
            "--connect",
            &eps[0],
            "--key",
            &k,
            "--timeout",
            "5",
        ],
    );
    assert!(ok, "{out}");
    wait_status(
        &net,
        &vehicle,
        &key,
        &eps,
        Duration::from_secs(5),
        "aborted",
        |s| mode(s) == "aborted",
    );
    let total = t.elapsed().as_secs_f64();
    eprintln!(
        "abort at 200 ms ± 50 ms: acked in {secs:.2} s, aborted status seen after {total:.2} s"
    );
    assert!(secs < 5.0, "abort took {secs:.2} s");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_vehicle_refuses_to_start_with_a_key_file_others_can_read() {
    use std::os::unix::fs::PermissionsExt;
    let dir = scratch("netns-keyfile");
    let key = keygen(&dir, "k1");
    std::fs::set_permissions(&key, std::fs::Permissions::from_mode(0o644)).unwrap();
    let o = Command::new(bin_dir().join("auvplan-firmware-sim"))
        .args(["--vehicle", "k1", "--listen", "tcp/127.0.0.1:1", "--key"])
        .arg(&key)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(e.contains("mode 644 lets others read it"), "{e}");
    // And --listen without a key at all.
    let o = Command::new(bin_dir().join("auvplan-firmware-sim"))
        .args(["--vehicle", "k1", "--listen", "tcp/127.0.0.1:1"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--listen needs --key"));
    let _ = std::fs::remove_dir_all(&dir);
}
