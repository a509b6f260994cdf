//! The network link between machines: zenoh, with authenticated frames.
//!
//! On the vehicle, the firmware and the simulator keep iceoryx2; a bridge thread in
//! the firmware process ([`spawn_vehicle_bridge`]) is the vehicle's only network end.
//! It serves one zenoh queryable, `auvplan/<vehicle>/upload`, whose queries are
//! command frames (see `auvplan_core::link::auth`): it verifies each one (structure,
//! CRC, vehicle, tag, counter) and only then hands it to the firmware's iceoryx2
//! `upload` service, so a refused command never reaches the mission. It publishes the
//! firmware's `status` (with the link's own counts of taken and refused commands),
//! `nav` and `helm` off the vehicle as tagged frames, each at most [`TELEMETRY_HZ`].
//! Nothing from the network is ever published on the vehicle's nav or helm.
//!
//! zenoh runs with explicit endpoints only: multicast scouting and gossip are off,
//! the vehicle listens on the endpoints given, the laptop connects to them.
//!
//! iceoryx2 has a zenoh tunnel (`iceoryx2-tunnel-zenoh`), but its newest release
//! (0.8) is built against iceoryx2 0.8 and this workspace uses 0.10; it also forwards
//! every service as it is, where the link must authenticate and filter. So this is a
//! small bridge on `zenoh` itself.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant, SystemTime, UNIX_EPOCH};

use auvplan_core::link::auth::{
    self, AuthError, Body, CounterGuard, Frame, FrameKind, KEY_LEN, Key, LinkStats,
};
use auvplan_core::link::{Ack, Command, UploadAck, UploadRequest};
use zenoh::Wait;

use crate::transport::{self, BoxError, LinkName};
use crate::wire::Wire;

/// Telemetry frames per second per service (status, nav, helm), at most.
pub const TELEMETRY_HZ: f64 = 10.0;
/// How long the bridge waits for the firmware's answer to a verified command.
const FIRMWARE_ANSWER: Duration = Duration::from_secs(5);

/// The zenoh key of a vehicle's service.
pub fn key_expr(vehicle: &str, topic: &str) -> String {
    format!("auvplan/{vehicle}/{topic}")
}

/// A zenoh configuration with only the given endpoints: `listen` on the vehicle,
/// connect on the laptop; no multicast scouting, no gossip, TCP only.
pub fn zenoh_config(endpoints: &[String], listen: bool) -> Result<zenoh::Config, BoxError> {
    for e in endpoints {
        let ok = e
            .strip_prefix("tcp/")
            .and_then(|a| a.rsplit_once(':'))
            .is_some_and(|(host, port)| !host.is_empty() && port.parse::<u16>().is_ok());
        if !ok {
            return Err(format!("endpoint {e:?}: expected tcp/HOST:PORT").into());
        }
    }
    if endpoints.is_empty() {
        return Err("no endpoint given".into());
    }
    let list = serde_list(endpoints);
    let mut c = zenoh::Config::default();
    let set = |c: &mut zenoh::Config, k: &str, v: &str| {
        c.insert_json5(k, v)
            .map_err(|e| BoxError::from(format!("zenoh config {k}: {e}")))
    };
    set(&mut c, "mode", "\"peer\"")?;
    set(&mut c, "scouting/multicast/enabled", "false")?;
    set(&mut c, "scouting/gossip/enabled", "false")?;
    if listen {
        set(&mut c, "listen/endpoints", &list)?;
        set(&mut c, "connect/endpoints", "[]")?;
    } else {
        set(&mut c, "listen/endpoints", "[]")?;
        set(&mut c, "connect/endpoints", &list)?;
        // Wait a little for the vehicle at open, keep retrying after; never exit.
        set(&mut c, "connect/timeout_ms", "3000")?;
        set(&mut c, "connect/exit_on_failure", "false")?;
        set(
            &mut c,
            "connect/retry",
            "{period_init_ms: 250, period_max_ms: 1000, period_increase_factor: 2}",
        )?;
    }
    Ok(c)
}

fn serde_list(items: &[String]) -> String {
    let quoted: Vec<String> = items.iter().map(|s| format!("{s:?}")).collect();
    format!("[{}]", quoted.join(","))
}

/// Opens a zenoh session (blocking).
pub fn open_session(endpoints: &[String], listen: bool) -> Result<zenoh::Session, BoxError> {
    let c = zenoh_config(endpoints, listen)?;
    zenoh::open(c)
        .wait()
        .map_err(|e| format!("opening the zenoh session on {endpoints:?}: {e}").into())
}

/// Microseconds since the Unix epoch: the laptop's command counter and the vehicle's
/// telemetry counter (rising as long as the clock does).
pub fn now_us() -> u64 {
    SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map(|d| d.as_micros() as u64)
        .unwrap_or(0)
}

// ---- key files ----

/// Why a key file could not be used.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum KeyFileError {
    Io(String),
    /// Group or others may read or write it.
    TooOpen {
        path: PathBuf,
        mode: u32,
    },
    /// Not `<vehicle> <64 hex digits>`; says where.
    Syntax {
        path: PathBuf,
        line: usize,
        column: usize,
        what: String,
    },
    /// The key is for another vehicle.
    WrongVehicle {
        path: PathBuf,
        found: String,
        expected: String,
    },
}

impl std::fmt::Display for KeyFileError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            KeyFileError::Io(s) => f.write_str(s),
            KeyFileError::TooOpen { path, mode } => write!(
                f,
                "key file {}: mode {:o} lets others read it; expected 600 (chmod 600 {})",
                path.display(),
                mode & 0o777,
                path.display()
            ),
            KeyFileError::Syntax {
                path,
                line,
                column,
                what,
            } => write!(f, "{}:{line}:{column}: {what}", path.display()),
            KeyFileError::WrongVehicle {
                path,
                found,
                expected,
            } => write!(
                f,
                "key file {}: key of vehicle {found:?}, expected {expected:?}",
                path.display()
            ),
        }
    }
}

impl std::error::Error for KeyFileError {}

/// Reads a vehicle key file (`<vehicle> <64 hex digits>`, `#` comments), refusing
/// one that group or others can read.
pub fn load_key(path: &Path, vehicle: &str) -> Result<Key, KeyFileError> {
    use std::os::unix::fs::PermissionsExt;
    let io = |e: std::io::Error| KeyFileError::Io(format!("key file {}: {e}", path.display()));
    let meta = std::fs::metadata(path).map_err(io)?;
    let mode = meta.permissions().mode();
    if mode & 0o077 != 0 {
        return Err(KeyFileError::TooOpen {
            path: path.to_path_buf(),
            mode,
        });
    }
    let text = std::fs::read_to_string(path).map_err(io)?;
    parse_key(&text, path, vehicle)
}

fn parse_key(text: &str, path: &Path, vehicle: &str) -> Result<Key, KeyFileError> {
    let syntax = |line, column, what: String| KeyFileError::Syntax {
        path: path.to_path_buf(),
        line,
        column,
        what,
    };
    let mut found = None;
    for (i, raw) in text.lines().enumerate() {
        let l = raw.trim_end();
        if l.trim_start().is_empty() || l.trim_start().starts_with('#') {
            continue;
        }
        if found.is_some() {
            return Err(syntax(
                i + 1,
                1,
                "expected one key line, found another".into(),
            ));
        }
        let Some((name, hex)) = l.split_once(' ') else {
            return Err(syntax(
                i + 1,
                l.len() + 1,
                "expected `<vehicle> <64 hex digits>`".into(),
            ));
        };
        let col0 = name.len() + 2;
        if hex.len() != 2 * KEY_LEN {
            return Err(syntax(
                i + 1,
                col0,
                format!("expected {} hex digits, found {}", 2 * KEY_LEN, hex.len()),
            ));
        }
        let mut key = [0u8; KEY_LEN];
        for (j, c) in hex.char_indices() {
            let Some(d) = c.to_digit(16) else {
                return Err(syntax(
                    i + 1,
                    col0 + j,
                    format!("expected a hex digit, found {c:?}"),
                ));
            };
            if let Some(b) = key.get_mut(j / 2) {
                *b = (*b << 4) | d as u8;
            }
        }
        found = Some((name.to_string(), key));
    }
    let Some((name, key)) = found else {
        return Err(syntax(
            1,
            1,
            "no key line (`<vehicle> <64 hex digits>`)".into(),
        ));
    };
    if name != vehicle {
        return Err(KeyFileError::WrongVehicle {
            path: path.to_path_buf(),
            found: name,
            expected: vehicle.to_string(),
        });
    }
    Ok(Key(key))
}

/// Writes a new random key for `vehicle` to `path`, created with mode 600 (never
/// overwriting a file).
pub fn write_new_key(path: &Path, vehicle: &str) -> Result<(), String> {
    use std::os::unix::fs::OpenOptionsExt;
    LinkName::new("", vehicle).map_err(|e| e.to_string())?;
    let mut key = [0u8; KEY_LEN];
    std::fs::File::open("/dev/urandom")
        .and_then(|mut f| std::io::Read::read_exact(&mut f, &mut key))
        .map_err(|e| format!("reading /dev/urandom: {e}"))?;
    let hex: String = key.iter().map(|b| format!("{b:02x}")).collect();
    let mut f = std::fs::OpenOptions::new()
        .write(true)
        .create_new(true)
        .mode(0o600)
        .open(path)
        .map_err(|e| format!("{}: {e}", path.display()))?;
    writeln!(
        f,
        "# auvplan pre-shared key of vehicle {vehicle}: copy to the vehicle and keep mode 600\n{vehicle} {hex}"
    )
    .map_err(|e| format!("{}: {e}", path.display()))
}

// ---- the vehicle's end ----

/// Where the vehicle keeps its last accepted counter across restarts.
fn counter_path(state_dir: &Path) -> PathBuf {
    state_dir.join("link-counter")
}

fn load_counter(state_dir: Option<&Path>) -> Result<u64, String> {
    let Some(d) = state_dir else { return Ok(0) };
    let p = counter_path(d);
    match std::fs::read_to_string(&p) {
        Ok(t) => t
            .trim()
            .parse()
            .map_err(|_| format!("{}: expected one unsigned integer", p.display())),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(0),
        Err(e) => Err(format!("{}: {e}", p.display())),
    }
}

fn save_counter(state_dir: &Path, counter: u64) -> std::io::Result<()> {
    let p = counter_path(state_dir);
    let tmp = p.with_extension("tmp");
    std::fs::write(&tmp, format!("{counter}\n"))?;
    std::fs::rename(&tmp, &p)
}

/// The vehicle end of the network link.
#[derive(Debug)]
pub struct VehicleBridgeArgs {
    pub link: LinkName,
    pub key: Key,
    pub listen: Vec<String>,
    pub state_dir: Option<PathBuf>,
}

/// Opens the zenoh session on the vehicle (so a bad endpoint stops the start) and
/// runs the bridge in its own thread; the firmware loop never waits for it.
pub fn spawn_vehicle_bridge(a: VehicleBridgeArgs) -> Result<std::thread::JoinHandle<()>, String> {
    let last = load_counter(a.state_dir.as_deref())?;
    let session = open_session(&a.listen, true).map_err(|e| e.to_string())?;
    std::thread::Builder::new()
        .name("auvplan-bridge".into())
        .spawn(move || {
            if let Err(e) = run_vehicle_bridge(&a, &session, last) {
                eprintln!("auvplan-firmware-sim: network link stopped: {e}");
            }
        })
        .map_err(|e| format!("starting the bridge thread: {e}"))
}

fn tagged(key: &Key, vehicle: &str, kind: FrameKind, counter: u64, body: Body<'_>) -> Vec<u8> {
    let mut out = vec![0u8; auth::frame_len(body.head.len() + body.rest.len(), true)];
    match auth::emit(kind, vehicle, counter, body, Some(key), &mut out) {
        Ok(n) => out.truncate(n),
        Err(_) => out.clear(),
    }
    out
}

fn run_vehicle_bridge(
    a: &VehicleBridgeArgs,
    session: &zenoh::Session,
    last_counter: u64,
) -> Result<(), BoxError> {
    let vehicle = a.link.vehicle.as_str();
    let z = |e: zenoh::Error| BoxError::from(e.to_string());
    let queryable = session
        .declare_queryable(key_expr(vehicle, "upload"))
        .wait()
        .map_err(z)?;
    let publisher = |topic: &str| {
        session
            .declare_publisher(key_expr(vehicle, topic))
            .congestion_control(zenoh::qos::CongestionControl::Drop)
            .wait()
            .map_err(z)
    };
    let (status_pub, nav_pub, helm_pub) =
        (publisher("status")?, publisher("nav")?, publisher("helm")?);
    let node = transport::node("auvplan-bridge")?;
    let status_sub = transport::status_subscriber(&node, &a.link)?;
    let nav_sub = transport::nav_subscriber(&node, &a.link)?;
    let helm_sub = transport::helm_subscriber(&node, &a.link)?;
    let upload = transport::upload_service(&node, &a.link)?;
    let mut guard = CounterGuard { last: last_counter };
    // The tag of the last accepted command (its counter is `guard.last`).
    let mut last_tag = None;
    let mut stats = LinkStats {
        last_counter,
        ..LinkStats::default()
    };
    let period = Duration::from_secs_f64(1.0 / TELEMETRY_HZ);
    let mut sent = [Instant::now(); 3];
    let mut latest_status = None;
    let mut latest_nav = None;
    let mut latest_helm = None;
    let mut last_cleanup = Instant::now();
    loop {
        // Only SIGTERM/SIGINT stop the bridge; another signal just ends the sleep.
        if let Err(iceoryx2::node::NodeWaitFailure::TerminationRequest) =
            node.wait(Duration::from_millis(5))
        {
            return Ok(());
        }
        if last_cleanup.elapsed() > Duration::from_secs(1) {
            transport::cleanup_dead_nodes(&node);
            last_cleanup = Instant::now();
        }
        while let Ok(Some(q)) = queryable.try_recv() {
            let bytes = q
                .payload()
                .map(|p| p.to_bytes().into_owned())
                .unwrap_or_default();
            let (ack, counter) = command(a, &upload, &mut guard, &mut last_tag, &mut stats, &bytes);
            let frame = tagged(
                &a.key,
                vehicle,
                FrameKind::Ack,
                counter,
                Body::one(&ack.emit()),
            );
            // A laptop gone before the answer is no error of ours.
            let _ = q.reply(q.key_expr().clone(), frame).wait();
        }
        if let Some(s) = transport::drain_latest(&status_sub) {
            latest_status = Some(s.0);
        }
        if let Some(s) = transport::drain_latest(&nav_sub) {
            latest_nav = Some(s.0);
        }
        if let Some(s) = transport::drain_latest(&helm_sub) {
            latest_helm = Some(s.0);
        }
        let due = |i: usize, sent: &mut [Instant; 3]| {
            let d = sent.get(i).is_some_and(|t| t.elapsed() >= period);
            if d && let Some(t) = sent.get_mut(i) {
                *t = Instant::now();
            }
            d
        };
        if let Some(s) = latest_status
            && due(0, &mut sent)
        {
            let f = tagged(
                &a.key,
                vehicle,
                FrameKind::Status,
                now_us(),
                Body {
                    head: &s.emit(),
                    rest: &stats.emit(),
                },
            );
            let _ = status_pub.put(f).wait();
        }
        if let Some(n) = latest_nav.take_if(|_| due(1, &mut sent)) {
            let f = tagged(
                &a.key,
                vehicle,
                FrameKind::Nav,
                now_us(),
                Body::one(&n.emit()),
            );
            let _ = nav_pub.put(f).wait();
        }
        if let Some(h) = latest_helm.take_if(|_| due(2, &mut sent)) {
            let f = tagged(
                &a.key,
                vehicle,
                FrameKind::Helm,
                now_us(),
                Body::one(&h.emit()),
            );
            let _ = helm_pub.put(f).wait();
        }
    }
}

/// Checks one command frame and, when it is authentic and new, has the firmware carry
/// it out; returns the ack and the counter to answer with.
fn command(
    a: &VehicleBridgeArgs,
    upload: &transport::UploadFactory,
    guard: &mut CounterGuard,
    last_tag: &mut Option<[u8; auth::TAG_LEN]>,
    stats: &mut LinkStats,
    bytes: &[u8],
) -> (UploadAck, u64) {
    let vehicle = a.link.vehicle.as_str();
    let mut refuse = |why: AuthError, counter: u64, detail: String| {
        stats.commands_refused += 1;
        stats.last_refusal = why.code();
        stats.last_refused_counter = counter;
        eprintln!(
            "auvplan-firmware-sim: refused a network command: {}: {detail}",
            why.name()
        );
        (UploadAck::unauthorized(why), counter)
    };
    let frame = match Frame::parse(bytes) {
        Ok(f) => f,
        Err(e) => return refuse(AuthError::Malformed, 0, e.to_string()),
    };
    if let Err(why) = guard.accept(&frame, &a.key, vehicle) {
        // A verified copy of the last accepted frame is the laptop sending again
        // after its answer was lost: say so, so that it reads the outcome from the
        // status rather than reporting a replay.
        let why = match (why, frame.tag) {
            (AuthError::Replay, Some(tag))
                if frame.counter == guard.last && *last_tag == Some(tag_bytes(tag)) =>
            {
                AuthError::Duplicate
            }
            (why, _) => why,
        };
        let detail = format!("counter {} (last accepted {})", frame.counter, guard.last);
        return refuse(why, frame.counter, detail);
    }
    *last_tag = frame.tag.map(tag_bytes);
    stats.last_counter = guard.last;
    // Before acting: a replay after a restart must find the counter already used.
    if let Some(d) = &a.state_dir
        && let Err(e) = save_counter(d, guard.last)
    {
        eprintln!("auvplan-firmware-sim: saving the link counter: {e}");
    }
    let ack = match auth::command_body(frame.body) {
        Ok((cmd, tables)) => forward(upload, cmd, tables),
        Err(_) => UploadAck::bad_request(),
    };
    stats.commands_accepted += 1;
    stats.last_ack = ack;
    (ack, frame.counter)
}

fn tag_bytes(tag: &[u8]) -> [u8; auth::TAG_LEN] {
    let mut t = [0u8; auth::TAG_LEN];
    for (d, s) in t.iter_mut().zip(tag) {
        *d = *s;
    }
    t
}

/// Hands a verified command to the firmware over its iceoryx2 `upload` service.
fn forward(upload: &transport::UploadFactory, cmd: Command, tables: &[u8]) -> UploadAck {
    let attempt = || -> Result<UploadAck, String> {
        let client = upload
            .client_builder()
            .initial_max_slice_len(tables.len().max(1))
            .create()
            .map_err(|e| format!("{e:?}"))?;
        let req = client
            .loan_slice_uninit(tables.len())
            .map_err(|e| format!("{e:?}"))?;
        let mut req = req;
        *req.user_header_mut() = Wire(UploadRequest::new(cmd, tables));
        let pending = req
            .write_from_slice(tables)
            .send()
            .map_err(|e| format!("{e:?}"))?;
        let start = Instant::now();
        while start.elapsed() < FIRMWARE_ANSWER {
            if let Ok(Some(r)) = pending.receive() {
                return Ok(r.payload().0);
            }
            std::thread::sleep(Duration::from_millis(1));
        }
        Err("no answer from the firmware".into())
    };
    attempt().unwrap_or_else(|e| {
        eprintln!("auvplan-firmware-sim: forwarding a command to the firmware: {e}");
        UploadAck::bad_request()
    })
}

// ---- the laptop's end ----

/// A validated status from the network, with the link's own figures.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RemoteStatus {
    pub status: auvplan_core::link::Status,
    pub link: LinkStats,
    /// The frame's counter (the vehicle's clock, µs).
    pub counter: u64,
}

/// Why a received telemetry frame was ignored.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum TelemetryError {
    Frame(String),
    Auth(AuthError),
    /// Older than one already taken: a replay.
    Old,
    Body(String),
}

/// The laptop's view of one vehicle: tag-checked telemetry, in counter order.
#[derive(Debug)]
pub struct TelemetryCheck {
    key: Key,
    vehicle: String,
    last: u64,
}

impl TelemetryCheck {
    pub fn new(key: Key, vehicle: &str) -> Self {
        TelemetryCheck {
            key,
            vehicle: vehicle.to_string(),
            last: 0,
        }
    }

    /// The body of an authentic, newer `kind` frame.
    pub fn check<'a>(
        &mut self,
        bytes: &'a [u8],
        kind: FrameKind,
    ) -> Result<(u64, &'a [u8]), TelemetryError> {
        let f = Frame::parse(bytes).map_err(|e| TelemetryError::Frame(e.to_string()))?;
        f.verify(&self.key, &self.vehicle, kind)
            .map_err(TelemetryError::Auth)?;
        if f.counter <= self.last {
            return Err(TelemetryError::Old);
        }
        self.last = f.counter;
        Ok((f.counter, f.body))
    }

    pub fn status(&mut self, bytes: &[u8]) -> Result<RemoteStatus, TelemetryError> {
        let (counter, body) = self.check(bytes, FrameKind::Status)?;
        let body_err = |e: auvplan_core::link::LinkError| TelemetryError::Body(e.to_string());
        let (s, l) = body
            .split_at_checked(auvplan_core::link::STATUS_LEN)
            .ok_or(TelemetryError::Body("status body too short".into()))?;
        Ok(RemoteStatus {
            status: auvplan_core::link::StatusMsg::parse(s)
                .and_then(|m| m.validate())
                .map_err(body_err)?,
            link: LinkStats::parse(l).map_err(body_err)?,
            counter,
        })
    }
}

/// Checks the vehicle's answer to the command sent with `counter`.
pub fn check_ack(key: &Key, vehicle: &str, counter: u64, bytes: &[u8]) -> Result<Ack, String> {
    let f = Frame::parse(bytes).map_err(|e| e.to_string())?;
    f.verify(key, vehicle, FrameKind::Ack)
        .map_err(|e| format!("ack: {}", e.name()))?;
    if f.counter != counter {
        return Err(format!("ack for counter {}, expected {counter}", f.counter));
    }
    UploadAck::parse(f.body)
        .and_then(|a| a.validate())
        .map_err(|e| e.to_string())
}

/// A command frame for `vehicle`, tagged under `key` (untagged with `None`).
pub fn command_frame(
    key: Option<&Key>,
    vehicle: &str,
    counter: u64,
    command: Command,
    tables: &[u8],
) -> Result<Vec<u8>, String> {
    let code = command.code().to_le_bytes();
    let body = Body {
        head: &code,
        rest: tables,
    };
    let mut out = vec![0u8; auth::frame_len(4 + tables.len(), key.is_some())];
    let n = auth::emit(FrameKind::Command, vehicle, counter, body, key, &mut out)
        .map_err(|e| e.to_string())?;
    out.truncate(n);
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn key_files_name_what_is_wrong() {
        let p = Path::new("k");
        let hex = "ab".repeat(32);
        assert_eq!(
            parse_key(&format!("# c\nauv1 {hex}\n"), p, "auv1").unwrap(),
            Key([0xab; 32])
        );
        let e = parse_key(&format!("auv1 {}zz", &hex[..62]), p, "auv1").unwrap_err();
        assert_eq!(e.to_string(), "k:1:68: expected a hex digit, found 'z'");
        let e = parse_key(&format!("auv1 {}", &hex[..10]), p, "auv1").unwrap_err();
        assert!(
            e.to_string().contains("expected 64 hex digits, found 10"),
            "{e}"
        );
        let e = parse_key(&format!("auv2 {hex}"), p, "auv1").unwrap_err();
        assert!(matches!(e, KeyFileError::WrongVehicle { .. }), "{e}");
        assert!(parse_key("", p, "auv1").is_err());
    }

    #[test]
    fn a_readable_key_file_is_refused() {
        use std::os::unix::fs::PermissionsExt;
        let dir = std::env::temp_dir().join(format!("auvplan-key-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("auv1.key");
        write_new_key(&p, "auv1").unwrap();
        let mode = std::fs::metadata(&p).unwrap().permissions().mode();
        assert_eq!(mode & 0o777, 0o600);
        let k = load_key(&p, "auv1").unwrap();
        assert_ne!(k, Key([0; 32]));
        assert!(write_new_key(&p, "auv1").is_err(), "never overwrites a key");
        std::fs::set_permissions(&p, std::fs::Permissions::from_mode(0o644)).unwrap();
        let e = load_key(&p, "auv1").unwrap_err();
        assert!(
            e.to_string().contains("mode 644 lets others read it"),
            "{e}"
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn endpoints_must_be_explicit_tcp() {
        assert!(zenoh_config(&["tcp/10.200.0.1:7447".into()], true).is_ok());
        for bad in ["udp/1.2.3.4:5", "tcp/1.2.3.4", "10.0.0.1:7447", "tcp/:80"] {
            assert!(zenoh_config(&[bad.into()], false).is_err(), "{bad}");
        }
        assert!(zenoh_config(&[], true).is_err());
    }

    #[test]
    fn telemetry_must_be_tagged_new_and_ours() {
        let key = Key([3; 32]);
        let s = auvplan_core::link::StatusMsg {
            mode: 2,
            ..Default::default()
        };
        let frame = |k: &Key, counter| {
            tagged(
                k,
                "auv1",
                FrameKind::Status,
                counter,
                Body {
                    head: &s.emit(),
                    rest: &LinkStats::default().emit(),
                },
            )
        };
        let mut c = TelemetryCheck::new(key.clone(), "auv1");
        assert_eq!(c.status(&frame(&key, 5)).unwrap().status.mode.code(), 2);
        assert_eq!(c.status(&frame(&key, 5)), Err(TelemetryError::Old));
        assert_eq!(
            c.status(&frame(&Key([4; 32]), 9)),
            Err(TelemetryError::Auth(AuthError::BadTag))
        );
        let ack = tagged(
            &key,
            "auv1",
            FrameKind::Ack,
            7,
            Body::one(&UploadAck::aborted().emit()),
        );
        assert_eq!(check_ack(&key, "auv1", 7, &ack), Ok(Ack::Aborted));
        assert!(check_ack(&key, "auv1", 8, &ack).is_err());
        assert!(check_ack(&key, "auv2", 7, &ack).is_err());
    }
}
