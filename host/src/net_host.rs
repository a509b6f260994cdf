//! The laptop's end of the network link (`--connect`): signed commands, tag-checked
//! status, key generation. See `auvplan_firmware_sim::net` for the vehicle's end.

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use auvplan_core::link::Ack;
use auvplan_core::link::Command;
use auvplan_core::link::auth::{AuthError, Frame, Key};
use auvplan_firmware_sim::net::{self, RemoteStatus, TELEMETRY_HZ, TelemetryCheck};
use zenoh::Wait;

/// Why an exchange with the vehicle failed, over iceoryx2 or the network (the
/// vehicle's own refusals are [`Ack`]s).
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum LinkFailure {
    /// Setting up the iceoryx2 node, service or port, or the zenoh session, failed.
    Setup(String),
    /// No vehicle answered within the timeout.
    Timeout { service: String, waited: Duration },
    /// The vehicle's answer failed validation.
    BadAnswer(String),
}

impl std::fmt::Display for LinkFailure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            LinkFailure::Setup(s) => write!(f, "link setup: {s}"),
            LinkFailure::Timeout { service, waited } => write!(
                f,
                "no answer on {service} within {:.1} s (is auvplan-firmware-sim running with the same --vehicle?)",
                waited.as_secs_f64()
            ),
            LinkFailure::BadAnswer(s) => write!(f, "invalid answer from the vehicle: {s}"),
        }
    }
}

impl std::error::Error for LinkFailure {}

fn setup<E: std::fmt::Display>(e: E) -> LinkFailure {
    LinkFailure::Setup(e.to_string())
}

/// How long to listen for the status that carries a lost answer, at least.
const STATUS_WAIT: Duration = Duration::from_secs(5);

/// A zenoh session to one or more vehicles.
#[derive(Debug)]
pub struct Remote {
    session: zenoh::Session,
    endpoints: Vec<String>,
}

/// What came back for one command frame.
#[derive(Debug, Clone, PartialEq)]
pub enum Answer {
    /// The tag-checked ack.
    Ack(Ack),
    /// An answer that failed the check (without a key: any answer).
    Unverified(String),
}

impl Remote {
    pub fn open(endpoints: &[String]) -> Result<Self, LinkFailure> {
        Ok(Remote {
            session: net::open_session(endpoints, false).map_err(setup)?,
            endpoints: endpoints.to_vec(),
        })
    }

    /// Sends one frame to `vehicle`'s upload queryable; the raw answer, or `None` when
    /// no vehicle answered within `timeout` (not connected, or the link dropped
    /// mid-way). A query that ends at once without an answer found no vehicle yet
    /// (the session is new, or the vehicle's declaration is still on its way over a
    /// slow link): the same frame is sent again until `timeout`.
    fn query(&self, vehicle: &str, frame: Vec<u8>, timeout: Duration) -> Option<Vec<u8>> {
        let start = Instant::now();
        while let Some(left) = timeout.checked_sub(start.elapsed()) {
            let replies = self
                .session
                .get(net::key_expr(vehicle, "upload"))
                .payload(frame.clone())
                .timeout(left)
                .wait()
                .ok()?;
            loop {
                let left = timeout.checked_sub(start.elapsed())?;
                match replies.recv_timeout(left) {
                    Ok(Some(r)) => {
                        if let Ok(s) = r.result() {
                            return Some(s.payload().to_bytes().into_owned());
                        }
                    }
                    // Waited the whole timeout.
                    Ok(None) => return None,
                    // The query is over without an answer.
                    Err(_) => break,
                }
            }
            let left = timeout.checked_sub(start.elapsed())?;
            std::thread::sleep(Duration::from_millis(100).min(left));
        }
        None
    }

    /// Signs and sends a command; sends the same frame again (same counter) until an
    /// answer comes or `timeout` passes. `save` receives the frame.
    ///
    /// Sending the same frame, not a fresh one, is what keeps a lost answer harmless:
    /// a fresh counter would be a second command (an upload answered "busy" by the
    /// mission the first one loaded). The vehicle answers a copy of the command it
    /// last took with [`AuthError::Duplicate`](auvplan_core::link::auth::AuthError),
    /// and the outcome is then read from its tagged status, which carries the answer
    /// to the last accepted counter.
    pub fn command(
        &self,
        vehicle: &str,
        key: &Key,
        command: Command,
        tables: &[u8],
        timeout: Duration,
        mut save: impl FnMut(&[u8]),
    ) -> Result<Ack, LinkFailure> {
        let start = Instant::now();
        let counter = net::now_us();
        let frame =
            net::command_frame(Some(key), vehicle, counter, command, tables).map_err(setup)?;
        save(&frame);
        while let Some(left) = timeout.checked_sub(start.elapsed()) {
            if let Some(bytes) = self.query(vehicle, frame.clone(), left) {
                let ack = net::check_ack(key, vehicle, counter, &bytes)
                    .map_err(LinkFailure::BadAnswer)?;
                if ack
                    == (Ack::Unauthorized {
                        reason: AuthError::Duplicate,
                    })
                {
                    let left = timeout.checked_sub(start.elapsed()).unwrap_or_default();
                    return self.outcome(vehicle, key, counter, left.max(STATUS_WAIT));
                }
                return Ok(ack);
            }
            let left = timeout.checked_sub(start.elapsed()).unwrap_or_default();
            std::thread::sleep(Duration::from_millis(250).min(left));
        }
        Err(self.timeout(vehicle, timeout))
    }

    /// The vehicle's answer to the command with `counter`, read from its status (the
    /// answer itself was lost on the way).
    fn outcome(
        &self,
        vehicle: &str,
        key: &Key,
        counter: u64,
        window: Duration,
    ) -> Result<Ack, LinkFailure> {
        let start = Instant::now();
        while let Some(left) = window.checked_sub(start.elapsed()) {
            let slice = left.min(Duration::from_secs(2));
            if let Some(s) = self.status(vehicle, key, slice)?.latest {
                if s.link.last_counter == counter {
                    return s
                        .link
                        .last_ack
                        .validate()
                        .map_err(|e| LinkFailure::BadAnswer(e.to_string()));
                }
                if s.link.last_counter > counter {
                    return Err(LinkFailure::BadAnswer(format!(
                        "the vehicle took this command (counter {counter}) but has since taken counter {}; its answer is gone",
                        s.link.last_counter
                    )));
                }
            }
        }
        Err(LinkFailure::BadAnswer(format!(
            "the vehicle took this command (counter {counter}) but its answer was lost, and no status carrying it arrived within {:.1} s",
            window.as_secs_f64()
        )))
    }

    /// Sends a frame as it is (a test of the vehicle's authentication: replays,
    /// forgeries, frames without a tag) and checks the answer with `key` when given.
    pub fn send_frame(
        &self,
        vehicle: &str,
        key: Option<&Key>,
        frame: &[u8],
        timeout: Duration,
    ) -> Result<Answer, LinkFailure> {
        let counter = Frame::parse(frame).map(|f| f.counter).unwrap_or(0);
        let Some(bytes) = self.query(vehicle, frame.to_vec(), timeout) else {
            return Err(self.timeout(vehicle, timeout));
        };
        Ok(match key {
            Some(k) => match net::check_ack(k, vehicle, counter, &bytes) {
                Ok(a) => Answer::Ack(a),
                Err(e) => Answer::Unverified(e),
            },
            None => Answer::Unverified(format!("{} bytes, not checked (no --key)", bytes.len())),
        })
    }

    /// Listens to `vehicle`'s status for `window`.
    pub fn status(
        &self,
        vehicle: &str,
        key: &Key,
        window: Duration,
    ) -> Result<StatusReport, LinkFailure> {
        let sub = self
            .session
            .declare_subscriber(net::key_expr(vehicle, "status"))
            .wait()
            .map_err(setup)?;
        let mut check = TelemetryCheck::new(key.clone(), vehicle);
        let mut report = StatusReport {
            vehicle: vehicle.to_string(),
            window_s: window.as_secs_f64(),
            ..StatusReport::default()
        };
        let start = Instant::now();
        let mut newest_at = None;
        while let Some(left) = window.checked_sub(start.elapsed()) {
            match sub.recv_timeout(left) {
                Ok(Some(sample)) => {
                    let bytes = sample.payload().to_bytes();
                    match check.status(&bytes) {
                        Ok(s) => {
                            report.frames += 1;
                            report.latest = Some(s);
                            newest_at = Some(Instant::now());
                        }
                        Err(_) => report.refused_frames += 1,
                    }
                }
                Ok(None) | Err(_) => break,
            }
        }
        report.newest_frame_age_s = newest_at.map(|t| t.elapsed().as_secs_f64());
        Ok(report)
    }

    fn timeout(&self, vehicle: &str, waited: Duration) -> LinkFailure {
        LinkFailure::Timeout {
            service: format!(
                "{} via {}",
                net::key_expr(vehicle, "upload"),
                self.endpoints.join(", ")
            ),
            waited,
        }
    }
}

/// What `auvplan status --connect` saw in its window.
#[derive(Debug, Clone, Default)]
pub struct StatusReport {
    pub vehicle: String,
    pub window_s: f64,
    /// Authentic status frames received.
    pub frames: u64,
    /// Frames that failed the tag, vehicle or freshness check (an impostor, a replay).
    pub refused_frames: u64,
    pub latest: Option<RemoteStatus>,
    pub newest_frame_age_s: Option<f64>,
}

/// The vehicle's answer to its last accepted command, as a line of text.
fn answer_text(l: &auvplan_core::link::auth::LinkStats) -> String {
    l.last_ack
        .validate()
        .map_or_else(|e| format!("invalid ({e})"), |a| a.to_string())
}

impl StatusReport {
    /// Received over expected status frames in the window, 0..=1.
    pub fn link_quality(&self) -> f64 {
        let expected = (self.window_s * TELEMETRY_HZ).max(1.0);
        (self.frames as f64 / expected).min(1.0)
    }

    pub fn to_json(&self) -> serde_json::Value {
        use serde_json::json;
        let mut v = json!({
            "vehicle": self.vehicle,
            "window_s": self.window_s,
            "frames": self.frames,
            "refused_frames": self.refused_frames,
            "link_quality": self.link_quality(),
            "newest_frame_age_s": self.newest_frame_age_s,
        });
        if let (Some(r), Some(o)) = (&self.latest, v.as_object_mut()) {
            let s = &r.status;
            let fields = json!({
                "mode": s.mode.name(),
                "mode_since_t_s": s.mode_since_t_s,
                "mission_id": format!("{:#010x}", s.mission_id),
                "dfa_state": s.dfa_state,
                "dfa_distance": s.dfa_distance,
                "t_s": s.t_s,
                "time_since_fix_s": s.nav_age_s,
                "replans": s.replans,
                "last_error": s.last_error.name(),
                "uploads_accepted": s.uploads_accepted,
                "uploads_rejected": s.uploads_rejected,
                "commands_accepted": r.link.commands_accepted,
                "commands_refused": r.link.commands_refused,
                "last_refusal": r.link.refusal().map(|e| e.name()),
                "last_refused_counter": r.link.last_refused_counter,
                "last_counter": r.link.last_counter,
                "last_answer": (r.link.last_counter != 0).then(|| answer_text(&r.link)),
            });
            if let Some(f) = fields.as_object() {
                o.extend(f.clone());
            }
        }
        v
    }

    pub fn text(&self) -> String {
        let mut t = String::new();
        let answer = |r: &RemoteStatus| {
            if r.link.last_counter == 0 {
                String::new()
            } else {
                format!("; last accepted answered: {}", answer_text(&r.link))
            }
        };
        let link = format!(
            "link: {} of {:.0} status frames in {:.1} s ({:.0}%), newest {}, {} refused",
            self.frames,
            self.window_s * TELEMETRY_HZ,
            self.window_s,
            100.0 * self.link_quality(),
            self.newest_frame_age_s
                .map_or("none".into(), |a| format!("{a:.2} s ago")),
            self.refused_frames
        );
        match &self.latest {
            None => t.push_str(&format!("vehicle {}: no authentic status\n", self.vehicle)),
            Some(r) => {
                let s = &r.status;
                t.push_str(&format!(
                    "vehicle {}: mode {} since t = {:.1} s ({})\n",
                    self.vehicle,
                    s.mode.name(),
                    s.mode_since_t_s,
                    s.last_error.name()
                ));
                t.push_str(&format!("mission {:#010x}\n", s.mission_id));
                t.push_str(&format!(
                    "DFA state {}, {} transitions to acceptance\n",
                    s.dfa_state, s.dfa_distance
                ));
                t.push_str(&format!(
                    "last fix {:.1} s ago (vehicle time {:.1} s); {} re-plans\n",
                    s.nav_age_s, s.t_s, s.replans
                ));
                t.push_str(&format!(
                    "commands: {} accepted, {} refused{}{}\n",
                    r.link.commands_accepted,
                    r.link.commands_refused,
                    r.link
                        .refusal()
                        .map_or(String::new(), |e| format!(" (last: {})", e.name())),
                    answer(r)
                ));
            }
        }
        t.push_str(&link);
        t.push('\n');
        t
    }
}

/// The network options of the link commands.
#[derive(Debug, Clone, Default, clap::Args)]
pub struct NetArgs {
    /// Reach the vehicle over the network at this zenoh endpoint (`tcp/HOST:PORT`;
    /// repeatable). Without it the vehicle is reached over iceoryx2 on this machine.
    #[arg(long, value_name = "ENDPOINT")]
    pub connect: Vec<String>,
    /// The vehicle's key file (`auvplan keygen`); needed with `--connect`.
    #[arg(long, value_name = "FILE")]
    pub key: Option<PathBuf>,
}

impl NetArgs {
    pub fn is_remote(&self) -> bool {
        !self.connect.is_empty()
    }

    /// The vehicle's key (required for a remote link).
    pub fn key(&self, vehicle: &str) -> Result<Key, String> {
        let p = self
            .key
            .as_ref()
            .ok_or("--connect needs --key FILE: commands over the network are signed")?;
        net::load_key(p, vehicle).map_err(|e| e.to_string())
    }
}

/// `auvplan keygen` arguments.
#[derive(Debug, clap::Args)]
pub struct KeygenArgs {
    /// The vehicle the key is for.
    #[arg(long)]
    pub vehicle: String,
    /// Where to write it (created with mode 600; never overwritten).
    #[arg(short = 'o', long)]
    pub out: Option<PathBuf>,
}

pub fn main_keygen(a: KeygenArgs) -> std::process::ExitCode {
    let path = a
        .out
        .unwrap_or_else(|| PathBuf::from(format!("{}.key", a.vehicle)));
    match net::write_new_key(&path, &a.vehicle) {
        Ok(()) => {
            println!(
                "wrote the key of vehicle {} to {} (mode 600): give it to the vehicle with --key, keep a copy for the laptop",
                a.vehicle,
                path.display()
            );
            std::process::ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: {e}");
            std::process::ExitCode::from(2)
        }
    }
}

/// Saves the frames a command sent (the last one wins), for `--save-frame`.
pub fn frame_saver(path: Option<&Path>) -> impl FnMut(&[u8]) + '_ {
    move |frame: &[u8]| {
        if let Some(p) = path
            && let Err(e) = std::fs::write(p, frame)
        {
            eprintln!("warning: --save-frame {}: {e}", p.display());
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use auvplan_core::link::auth::{self, Body, FrameKind, LinkStats};
    use auvplan_core::link::{Mode, StatusMsg, UploadAck};

    fn tagged(key: &Key, vehicle: &str, kind: FrameKind, counter: u64, body: Body<'_>) -> Vec<u8> {
        let mut out = vec![0u8; auth::frame_len(body.head.len() + body.rest.len(), true)];
        let n = auth::emit(kind, vehicle, counter, body, Some(key), &mut out).unwrap();
        out.truncate(n);
        out
    }

    fn free_port() -> u16 {
        std::net::TcpListener::bind("127.0.0.1:0")
            .unwrap()
            .local_addr()
            .unwrap()
            .port()
    }

    /// A vehicle whose first answer is lost: it takes the command, the query ends
    /// without a reply, and the copy the laptop sends next is answered `Duplicate`.
    /// The laptop must report the first answer, read from the tagged status, rather
    /// than a refusal or a second command.
    #[test]
    fn a_lost_answer_is_read_from_the_status_not_sent_as_a_new_command() {
        let key = Key([9; auth::KEY_LEN]);
        let vehicle = "lost1";
        let ep = vec![format!("tcp/127.0.0.1:{}", free_port())];
        let v = net::open_session(&ep, true).unwrap();
        let q = v
            .declare_queryable(net::key_expr(vehicle, "upload"))
            .wait()
            .unwrap();
        let status = v
            .declare_publisher(net::key_expr(vehicle, "status"))
            .wait()
            .unwrap();
        let stop = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
        let stop2 = stop.clone();
        let k2 = key.clone();
        let vehicle_side = std::thread::spawn(move || {
            let mut seen = Vec::new();
            let mut stats = LinkStats::default();
            let msg = StatusMsg {
                mode: Mode::Executing.code(),
                mission_id: 0x1234_5678,
                ..StatusMsg::default()
            };
            let mut t = 1u64;
            while !stop2.load(std::sync::atomic::Ordering::Relaxed) {
                if let Ok(Some(query)) = q.try_recv() {
                    let bytes = query.payload().unwrap().to_bytes().into_owned();
                    let f = Frame::parse(&bytes).unwrap();
                    f.verify(&k2, vehicle, FrameKind::Command).unwrap();
                    if seen.is_empty() {
                        // Taken; the answer is lost (the query ends unanswered).
                        stats.commands_accepted = 1;
                        stats.last_counter = f.counter;
                        stats.last_ack = UploadAck::accepted(0x1234_5678);
                        drop(query);
                    } else {
                        assert_eq!(bytes, seen, "the laptop must send the same frame again");
                        let ack = UploadAck::unauthorized(AuthError::Duplicate).emit();
                        let a = tagged(&k2, vehicle, FrameKind::Ack, f.counter, Body::one(&ack));
                        query.reply(query.key_expr().clone(), a).wait().unwrap();
                    }
                    seen = bytes;
                }
                t += 1;
                let body = Body {
                    head: &msg.emit(),
                    rest: &stats.emit(),
                };
                status
                    .put(tagged(&k2, vehicle, FrameKind::Status, t, body))
                    .wait()
                    .unwrap();
                std::thread::sleep(Duration::from_millis(20));
            }
            seen
        });
        let laptop = Remote::open(&ep).unwrap();
        let mut sent = 0;
        let ack = laptop
            .command(
                vehicle,
                &key,
                Command::Upload,
                &[1, 2, 3],
                Duration::from_secs(20),
                |_| sent += 1,
            )
            .unwrap();
        stop.store(true, std::sync::atomic::Ordering::Relaxed);
        let seen = vehicle_side.join().unwrap();
        assert_eq!(
            ack,
            Ack::Accepted {
                mission_id: 0x1234_5678
            }
        );
        assert_eq!(sent, 1, "one command, one frame");
        assert!(!seen.is_empty());
    }
}
