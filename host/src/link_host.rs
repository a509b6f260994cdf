//! The host's side of the vehicle link: upload tables, re-task, abort, watch status.
//!
//! Upload protocol: one request on `auvplan/<vehicle>/upload` whose payload is the
//! tables file and whose header ([`UploadRequest`]) says upload, replace (re-task) or
//! abort (empty payload), with the payload's length and CRC32; the vehicle answers
//! with one [`UploadAck`]. A request that reaches no vehicle is sent again until the
//! timeout, so `upload` may be started before the firmware.

use std::time::{Duration, Instant};

use auvplan_core::link::{Ack, Command, Status, UploadRequest};
use auvplan_firmware_sim::transport::{self, LinkName, StatusSubscriber, Svc};
use auvplan_firmware_sim::wire::Wire;
use iceoryx2::node::Node;

/// Why an exchange with the vehicle failed; defined with the network end, which
/// both ends share (`net_host` is below this module).
pub use crate::net_host::LinkFailure;

fn setup<E: std::fmt::Display>(e: E) -> LinkFailure {
    LinkFailure::Setup(e.to_string())
}

/// Sends one command (with `payload` for uploads) and waits for the vehicle's ack.
pub fn request(
    link: &LinkName,
    command: Command,
    payload: &[u8],
    timeout: Duration,
) -> Result<Ack, LinkFailure> {
    let node = transport::node("auvplan-host-upload").map_err(setup)?;
    request_on(&node, link, command, payload, timeout)
}

/// [`request`] on an existing node.
pub fn request_on(
    node: &Node<Svc>,
    link: &LinkName,
    command: Command,
    payload: &[u8],
    timeout: Duration,
) -> Result<Ack, LinkFailure> {
    let service = transport::upload_service(node, link).map_err(setup)?;
    let client = service
        .client_builder()
        .initial_max_slice_len(payload.len().max(1))
        .create()
        .map_err(|e| setup(format!("{} client: {e:?}", link.service("upload"))))?;
    let header = UploadRequest::new(command, payload);
    let start = Instant::now();
    while start.elapsed() < timeout {
        let mut req = client
            .loan_slice_uninit(payload.len())
            .map_err(|e| setup(format!("loaning {} bytes: {e:?}", payload.len())))?;
        *req.user_header_mut() = Wire(header);
        let pending = req
            .write_from_slice(payload)
            .send()
            .map_err(|e| setup(format!("sending the request: {e:?}")))?;
        // Wait for this attempt's answer; with no vehicle connected, retry shortly.
        let attempt = Instant::now();
        while start.elapsed() < timeout {
            match pending.receive() {
                Ok(Some(r)) => {
                    return r
                        .payload()
                        .0
                        .validate()
                        .map_err(|e| LinkFailure::BadAnswer(e.to_string()));
                }
                Ok(None) => {}
                Err(e) => return Err(LinkFailure::BadAnswer(format!("{e:?}"))),
            }
            if pending.number_of_server_connections() == 0
                && attempt.elapsed() > Duration::from_millis(100)
            {
                break;
            }
            std::thread::sleep(Duration::from_millis(2));
        }
        std::thread::sleep(Duration::from_millis(50));
    }
    Err(LinkFailure::Timeout {
        service: link.service("upload"),
        waited: timeout,
    })
}

/// The `auvplan-firmware-sim` executable beside the running one (how `auvplan run`
/// finds the vehicle computer to start).
pub fn firmware_exe() -> Result<std::path::PathBuf, String> {
    let me = std::env::current_exe().map_err(|e| format!("locating this executable: {e}"))?;
    let dir = me
        .parent()
        .ok_or_else(|| format!("{}: no parent directory", me.display()))?;
    let exe = dir.join(format!(
        "auvplan-firmware-sim{}",
        std::env::consts::EXE_SUFFIX
    ));
    if exe.is_file() {
        Ok(exe)
    } else {
        Err(format!(
            "{} not found: build the workspace (cargo build --workspace)",
            exe.display()
        ))
    }
}

/// Sends the vehicle to its safe behaviour.
pub fn abort(link: &LinkName, timeout: Duration) -> Result<Ack, LinkFailure> {
    request(link, Command::Abort, &[], timeout)
}

/// A status subscription.
#[derive(Debug)]
pub struct StatusWatch {
    node: Node<Svc>,
    sub: StatusSubscriber,
    link: LinkName,
}

impl StatusWatch {
    pub fn new(link: &LinkName) -> Result<Self, LinkFailure> {
        let node = transport::node("auvplan-host-status").map_err(setup)?;
        let sub = transport::status_subscriber(&node, link).map_err(setup)?;
        Ok(StatusWatch {
            node,
            sub,
            link: link.clone(),
        })
    }

    /// The newest valid status waiting, if any.
    pub fn latest(&self) -> Option<Status> {
        let mut last = None;
        while let Ok(Some(s)) = self.sub.receive() {
            if let Ok(v) = s.payload().0.validate() {
                last = Some(v);
            }
        }
        last
    }

    /// Waits until a status satisfies `pred`; the last status seen on timeout.
    pub fn wait_for(
        &self,
        timeout: Duration,
        mut pred: impl FnMut(&Status) -> bool,
    ) -> Result<Status, Option<Status>> {
        let start = Instant::now();
        let mut last = None;
        while start.elapsed() < timeout {
            while let Ok(Some(s)) = self.sub.receive() {
                if let Ok(v) = s.payload().0.validate() {
                    if pred(&v) {
                        return Ok(v);
                    }
                    last = Some(v);
                }
            }
            std::thread::sleep(Duration::from_millis(5));
        }
        Err(last)
    }

    pub fn node(&self) -> &Node<Svc> {
        &self.node
    }

    pub fn link(&self) -> &LinkName {
        &self.link
    }
}

/// The `--vehicle` / `--service-prefix` options every link command takes.
#[derive(Debug, Clone, clap::Args)]
pub struct LinkArgs {
    /// Vehicle name: services are `<prefix>auvplan/<vehicle>/...`.
    #[arg(long, default_value = transport::DEFAULT_VEHICLE)]
    pub vehicle: String,
    /// Prepended to every service name (lets runs share a machine).
    #[arg(long, default_value = "")]
    pub service_prefix: String,
    #[command(flatten)]
    pub net: crate::net_host::NetArgs,
}

impl LinkArgs {
    pub fn link(&self) -> Result<LinkName, String> {
        LinkName::new(&self.service_prefix, &self.vehicle).map_err(|e| e.to_string())
    }
}

/// `auvplan upload` arguments.
#[derive(Debug, clap::Args)]
pub struct UploadArgs {
    /// The compiled tables file.
    pub file: std::path::PathBuf,
    #[command(flatten)]
    pub link: LinkArgs,
    /// Re-task: replace the mission in progress.
    #[arg(long)]
    pub replace: bool,
    /// Seconds to wait for the vehicle's answer.
    #[arg(long, default_value_t = 10.0)]
    pub timeout: f64,
    /// With `--connect`: also write the signed frame sent to this file (an audit
    /// record; `auvplan send-frame` replays it, which the vehicle must refuse).
    #[arg(long, value_name = "FILE")]
    pub save_frame: Option<std::path::PathBuf>,
}

/// `auvplan abort` arguments.
#[derive(Debug, clap::Args)]
pub struct AbortArgs {
    #[command(flatten)]
    pub link: LinkArgs,
    /// Seconds to wait for the vehicle's answer.
    #[arg(long, default_value_t = 10.0)]
    pub timeout: f64,
}

fn timeout(s: f64) -> Result<Duration, String> {
    if s.is_finite() && s > 0.0 && s < 1e6 {
        Ok(Duration::from_secs_f64(s))
    } else {
        Err(format!(
            "--timeout {s}: expected a positive number of seconds"
        ))
    }
}

fn report(ack: Result<Ack, LinkFailure>) -> std::process::ExitCode {
    use std::process::ExitCode;
    match ack {
        Ok(a @ (Ack::Accepted { .. } | Ack::Aborted)) => {
            println!("{a}");
            ExitCode::SUCCESS
        }
        Ok(a) => {
            eprintln!("error: vehicle {a}");
            ExitCode::from(2)
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(2)
        }
    }
}

/// One command, over the network with `--connect`, else over iceoryx2.
fn command(
    args: &LinkArgs,
    link: &LinkName,
    cmd: Command,
    payload: &[u8],
    t: Duration,
    save_frame: Option<&std::path::Path>,
) -> Result<Ack, LinkFailure> {
    if !args.net.is_remote() {
        return request(link, cmd, payload, t);
    }
    let key = args.net.key(&link.vehicle).map_err(LinkFailure::Setup)?;
    let remote = crate::net_host::Remote::open(&args.net.connect)?;
    remote.command(
        &link.vehicle,
        &key,
        cmd,
        payload,
        t,
        crate::net_host::frame_saver(save_frame),
    )
}

/// `auvplan status` arguments.
#[derive(Debug, clap::Args)]
pub struct StatusArgs {
    #[command(flatten)]
    pub link: LinkArgs,
    /// Seconds to listen (link quality is the share of status frames received in it).
    #[arg(long, default_value_t = 2.0)]
    pub window: f64,
    /// Print JSON instead of text.
    #[arg(long)]
    pub json: bool,
}

/// Runs `auvplan status`: 0 with an authentic status, 2 without.
pub fn main_status(a: StatusArgs) -> std::process::ExitCode {
    use crate::net_host::{Remote, StatusReport};
    let run = || -> Result<StatusReport, String> {
        let link = a.link.link()?;
        let window = timeout(a.window).map_err(|e| e.replace("--timeout", "--window"))?;
        if a.link.net.is_remote() {
            let key = a.link.net.key(&link.vehicle)?;
            let remote = Remote::open(&a.link.net.connect).map_err(|e| e.to_string())?;
            return remote
                .status(&link.vehicle, &key, window)
                .map_err(|e| e.to_string());
        }
        let watch = StatusWatch::new(&link).map_err(|e| e.to_string())?;
        let mut report = StatusReport {
            vehicle: link.vehicle.clone(),
            window_s: window.as_secs_f64(),
            ..StatusReport::default()
        };
        let start = Instant::now();
        while start.elapsed() < window {
            if let Some(s) = watch.latest() {
                report.latest = Some(auvplan_firmware_sim::net::RemoteStatus {
                    status: s,
                    link: Default::default(),
                    counter: 0,
                });
                report.frames += 1;
            }
            std::thread::sleep(Duration::from_millis(100));
        }
        Ok(report)
    };
    match run() {
        Ok(r) => {
            if a.json {
                println!("{}", r.to_json());
            } else {
                print!("{}", r.text());
            }
            if r.latest.is_some() {
                std::process::ExitCode::SUCCESS
            } else {
                std::process::ExitCode::from(2)
            }
        }
        Err(e) => {
            eprintln!("error: {e}");
            std::process::ExitCode::from(2)
        }
    }
}

/// `auvplan send-frame` arguments.
#[derive(Debug, clap::Args)]
pub struct SendFrameArgs {
    /// A command frame file (as `upload --save-frame` writes it).
    pub file: std::path::PathBuf,
    #[command(flatten)]
    pub link: LinkArgs,
    /// Seconds to wait for the vehicle's answer.
    #[arg(long, default_value_t = 10.0)]
    pub timeout: f64,
}

/// Runs `auvplan send-frame`: sends the bytes as they are and prints the answer; 0
/// when the vehicle accepted it, 2 otherwise.
pub fn main_send_frame(a: SendFrameArgs) -> std::process::ExitCode {
    use crate::net_host::{Answer, Remote};
    let run = || -> Result<Answer, String> {
        let link = a.link.link()?;
        if !a.link.net.is_remote() {
            return Err("send-frame needs --connect".into());
        }
        let key = match &a.link.net.key {
            Some(_) => Some(a.link.net.key(&link.vehicle)?),
            None => None,
        };
        let frame = std::fs::read(&a.file).map_err(|e| format!("{}: {e}", a.file.display()))?;
        let remote = Remote::open(&a.link.net.connect).map_err(|e| e.to_string())?;
        remote
            .send_frame(&link.vehicle, key.as_ref(), &frame, timeout(a.timeout)?)
            .map_err(|e| e.to_string())
    };
    match run() {
        Ok(Answer::Ack(ack)) => report(Ok(ack)),
        Ok(Answer::Unverified(s)) => {
            eprintln!("error: unverified answer: {s}");
            std::process::ExitCode::from(2)
        }
        Err(e) => {
            eprintln!("error: {e}");
            std::process::ExitCode::from(2)
        }
    }
}

/// Runs `auvplan upload`: 0 accepted; 2 rejected (the reason printed) or no answer.
pub fn main_upload(a: UploadArgs) -> std::process::ExitCode {
    let prep = || -> Result<(LinkName, Vec<u8>, Duration), String> {
        let bytes = std::fs::read(&a.file).map_err(|e| format!("{}: {e}", a.file.display()))?;
        Ok((a.link.link()?, bytes, timeout(a.timeout)?))
    };
    match prep() {
        Ok((link, bytes, t)) => {
            let cmd = if a.replace {
                Command::Replace
            } else {
                Command::Upload
            };
            report(command(
                &a.link,
                &link,
                cmd,
                &bytes,
                t,
                a.save_frame.as_deref(),
            ))
        }
        Err(e) => {
            eprintln!("error: {e}");
            std::process::ExitCode::from(2)
        }
    }
}

/// Runs `auvplan abort`.
pub fn main_abort(a: AbortArgs) -> std::process::ExitCode {
    match a.link.link().and_then(|l| Ok((l, timeout(a.timeout)?))) {
        Ok((link, t)) => report(command(&a.link, &link, Command::Abort, &[], t, None)),
        Err(e) => {
            eprintln!("error: {e}");
            std::process::ExitCode::from(2)
        }
    }
}
