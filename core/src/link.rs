//! Messages between the vehicle computer, the vehicle (or its simulator) and the host.
//!
//! Every message is `#[repr(C)]`, holds only integers and floats and has no implicit
//! padding, so any bit pattern another process writes is a valid value of the type.
//! Receivers call `validate` to get the checked Rust view (finite floats, sane ranges,
//! known codes) and never act on a raw message.
//!
//! Services (see DESIGN, "Transport"): `auvplan/<vehicle>/upload` is request-response
//! of the tables bytes with an [`UploadRequest`] header, answered by an [`UploadAck`];
//! `nav` ([`NavMsg`]), `helm` ([`HelmMsg`]) and `status` ([`StatusMsg`]) are
//! publish-subscribe.

use core::fmt;

use crate::error::{DecodeError, DecodeErrorKind, Section};
use crate::vehicle::{Helm, VehicleState};

/// `index` value meaning "not at an array element".
pub const NO_INDEX: u32 = u32::MAX;
/// Bytes of a decode error's field path carried in an ack (longer paths are cut).
pub const FIELD_LEN: usize = 32;

/// Largest |x|, |y| accepted in navigation and helm messages, m.
const MAX_COORD_M: f32 = 1.0e7;
/// Depth range accepted (a little above the surface to the deepest trench), m.
const DEPTH_RANGE_M: (f32, f32) = (-50.0, 12_000.0);
/// Speed range accepted (astern to far beyond any AUV), m/s.
const SPEED_RANGE_MPS: (f32, f32) = (-20.0, 50.0);
/// Headings are accepted within one extra turn either way and normalised to [0, 2pi).
const HEADING_LIMIT_RAD: f32 = 4.0 * core::f32::consts::PI;

/// Why a received message was refused.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LinkError {
    /// A float that must be finite is NaN or infinite.
    NotFinite { field: &'static str },
    /// A value outside its allowed range.
    OutOfRange { field: &'static str },
    /// A code (mode, command, ...) this build does not know.
    UnknownCode { field: &'static str, value: u32 },
}

impl fmt::Display for LinkError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            LinkError::NotFinite { field } => write!(f, "field `{field}`: not a finite number"),
            LinkError::OutOfRange { field } => write!(f, "field `{field}`: out of range"),
            LinkError::UnknownCode { field, value } => {
                write!(f, "field `{field}`: unknown code {value}")
            }
        }
    }
}

fn finite(field: &'static str, v: f32) -> Result<f32, LinkError> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(LinkError::NotFinite { field })
    }
}

fn in_range(field: &'static str, v: f32, lo: f32, hi: f32) -> Result<f32, LinkError> {
    let v = finite(field, v)?;
    if (lo..=hi).contains(&v) {
        Ok(v)
    } else {
        Err(LinkError::OutOfRange { field })
    }
}

fn heading(field: &'static str, v: f32) -> Result<f32, LinkError> {
    let v = in_range(field, v, -HEADING_LIMIT_RAD, HEADING_LIMIT_RAD)?;
    let tau = 2.0 * core::f32::consts::PI;
    let mut h = v % tau;
    if h < 0.0 {
        h += tau;
    }
    // `-tiny % tau + tau` rounds to tau itself.
    Ok(if h >= tau { 0.0 } else { h })
}

fn state(
    t_s: f32,
    x_m: f32,
    y_m: f32,
    depth_m: f32,
    heading_rad: f32,
    speed_mps: f32,
) -> Result<VehicleState, LinkError> {
    Ok(VehicleState {
        t_s: in_range("t_s", t_s, 0.0, f32::MAX)?,
        x_m: in_range("x_m", x_m, -MAX_COORD_M, MAX_COORD_M)?,
        y_m: in_range("y_m", y_m, -MAX_COORD_M, MAX_COORD_M)?,
        depth_m: in_range("depth_m", depth_m, DEPTH_RANGE_M.0, DEPTH_RANGE_M.1)?,
        heading_rad: heading("heading_rad", heading_rad)?,
        speed_mps: in_range("speed_mps", speed_mps, SPEED_RANGE_MPS.0, SPEED_RANGE_MPS.1)?,
    })
}

/// Navigation from the vehicle: position, attitude, speed through water and the
/// altitude a DVL measures (seafloor depth minus vehicle depth).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct NavMsg {
    pub seq: u64,
    /// Simulated (vehicle) time since mission start, s.
    pub t_s: f32,
    pub x_m: f32,
    pub y_m: f32,
    pub depth_m: f32,
    pub heading_rad: f32,
    pub speed_mps: f32,
    pub altitude_m: f32,
    /// 1 when `altitude_m` holds a measurement (the DVL has bottom lock), else 0.
    pub altitude_valid: u32,
}

/// Validated navigation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Nav {
    pub seq: u64,
    pub state: VehicleState,
    pub altitude_m: Option<f32>,
}

impl NavMsg {
    pub fn new(seq: u64, s: &VehicleState, altitude_m: Option<f32>) -> Self {
        let alt = altitude_m.filter(|a| a.is_finite());
        NavMsg {
            seq,
            t_s: s.t_s,
            x_m: s.x_m,
            y_m: s.y_m,
            depth_m: s.depth_m,
            heading_rad: s.heading_rad,
            speed_mps: s.speed_mps,
            altitude_m: alt.unwrap_or(0.0),
            altitude_valid: u32::from(alt.is_some()),
        }
    }

    pub fn validate(&self) -> Result<Nav, LinkError> {
        let state = state(
            self.t_s,
            self.x_m,
            self.y_m,
            self.depth_m,
            self.heading_rad,
            self.speed_mps,
        )?;
        let altitude_m = match self.altitude_valid {
            0 => None,
            1 => Some(in_range("altitude_m", self.altitude_m, -100.0, 12_000.0)?),
            v => {
                return Err(LinkError::UnknownCode {
                    field: "altitude_valid",
                    value: v,
                });
            }
        };
        Ok(Nav {
            seq: self.seq,
            state,
            altitude_m,
        })
    }
}

/// What the helm is steering for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum HelmMode {
    /// Following the mission plan.
    Mission,
    /// The safe behaviour: no plan to follow, stale navigation or an abort.
    Safe,
}

impl HelmMode {
    pub const fn code(self) -> u32 {
        match self {
            HelmMode::Mission => 0,
            HelmMode::Safe => 1,
        }
    }
}

/// A helm set-point from the vehicle computer.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct HelmMsg {
    pub seq: u64,
    /// The navigation message this set-point answers (lock-step simulation waits for it).
    pub nav_seq: u64,
    pub t_s: f32,
    pub heading_rad: f32,
    pub speed_mps: f32,
    pub depth_m: f32,
    /// [`HelmMode::code`].
    pub mode: u32,
    /// [`Mode::code`] of the vehicle computer when it sent this (what a trace records).
    pub vehicle_mode: u32,
}

/// A validated helm set-point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HelmCmd {
    pub seq: u64,
    pub nav_seq: u64,
    pub t_s: f32,
    pub helm: Helm,
    pub mode: HelmMode,
    pub vehicle_mode: Mode,
}

impl HelmMsg {
    pub fn new(seq: u64, nav_seq: u64, t_s: f32, helm: &Helm, mode: HelmMode) -> Self {
        HelmMsg {
            seq,
            nav_seq,
            t_s,
            heading_rad: helm.heading_rad,
            speed_mps: helm.speed_mps,
            depth_m: helm.depth_m,
            mode: mode.code(),
            vehicle_mode: Mode::Idle.code(),
        }
    }

    /// The same set-point, stamped with the vehicle computer's mode.
    pub fn with_vehicle_mode(self, m: Mode) -> Self {
        HelmMsg {
            vehicle_mode: m.code(),
            ..self
        }
    }

    pub fn validate(&self) -> Result<HelmCmd, LinkError> {
        let mode = match self.mode {
            0 => HelmMode::Mission,
            1 => HelmMode::Safe,
            v => {
                return Err(LinkError::UnknownCode {
                    field: "mode",
                    value: v,
                });
            }
        };
        Ok(HelmCmd {
            seq: self.seq,
            nav_seq: self.nav_seq,
            t_s: in_range("t_s", self.t_s, 0.0, f32::MAX)?,
            helm: Helm {
                heading_rad: heading("heading_rad", self.heading_rad)?,
                speed_mps: in_range("speed_mps", self.speed_mps, 0.0, SPEED_RANGE_MPS.1)?,
                depth_m: in_range("depth_m", self.depth_m, DEPTH_RANGE_M.0, DEPTH_RANGE_M.1)?,
            },
            mode,
            vehicle_mode: Mode::from_code(self.vehicle_mode).ok_or(LinkError::UnknownCode {
                field: "vehicle_mode",
                value: self.vehicle_mode,
            })?,
        })
    }
}

/// The vehicle computer's mission mode.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mode {
    /// No mission loaded.
    Idle,
    /// A mission is loaded and a plan is being searched for.
    Planning,
    /// Following a plan.
    Executing,
    /// In the safe behaviour (stale navigation, no plan, a violated spec); see `last_error`.
    Safe,
    /// The mission's spec holds.
    Done,
    /// Stopped by an abort command; in the safe behaviour until the next upload.
    Aborted,
    /// No powered ascent is clear: thrusters stopped, rising on positive buoyancy.
    Float,
}

impl Mode {
    pub const ALL: [Mode; 7] = [
        Mode::Idle,
        Mode::Planning,
        Mode::Executing,
        Mode::Safe,
        Mode::Done,
        Mode::Aborted,
        Mode::Float,
    ];

    pub const fn code(self) -> u32 {
        match self {
            Mode::Idle => 0,
            Mode::Planning => 1,
            Mode::Executing => 2,
            Mode::Safe => 3,
            Mode::Done => 4,
            Mode::Aborted => 5,
            Mode::Float => 6,
        }
    }

    pub fn from_code(code: u32) -> Option<Mode> {
        Mode::ALL.into_iter().find(|m| m.code() == code)
    }

    pub const fn name(self) -> &'static str {
        match self {
            Mode::Idle => "idle",
            Mode::Planning => "planning",
            Mode::Executing => "executing",
            Mode::Safe => "safe",
            Mode::Done => "done",
            Mode::Aborted => "aborted",
            Mode::Float => "float",
        }
    }

    /// A mission is in progress: a plain upload is refused, a re-task is not.
    pub const fn is_active(self) -> bool {
        matches!(
            self,
            Mode::Planning | Mode::Executing | Mode::Safe | Mode::Float
        )
    }
}

/// Why the vehicle computer is in its current mode, or the last thing that went wrong.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StatusError {
    None,
    /// No navigation for longer than the stale limit.
    StaleNav,
    /// A navigation message failed validation.
    BadNav,
    /// The planner found no plan within its budget.
    NoPlan,
    /// The DFA reached its dead state: the spec can no longer hold.
    SpecViolated,
    /// The navigated position has a label outside the compiled alphabet.
    UnknownLabel,
    /// The checkpoint could not be written.
    Storage,
    /// The endurance left would not cover the rest of the plan: tasks abandoned, the
    /// vehicle goes to recovery and surfaces.
    Endurance,
}

impl StatusError {
    pub const ALL: [StatusError; 8] = [
        StatusError::None,
        StatusError::StaleNav,
        StatusError::BadNav,
        StatusError::NoPlan,
        StatusError::SpecViolated,
        StatusError::UnknownLabel,
        StatusError::Storage,
        StatusError::Endurance,
    ];

    pub const fn code(self) -> u32 {
        match self {
            StatusError::None => 0,
            StatusError::StaleNav => 1,
            StatusError::BadNav => 2,
            StatusError::NoPlan => 3,
            StatusError::SpecViolated => 4,
            StatusError::UnknownLabel => 5,
            StatusError::Storage => 6,
            StatusError::Endurance => 7,
        }
    }

    pub fn from_code(code: u32) -> Option<Self> {
        Self::ALL.into_iter().find(|m| m.code() == code)
    }

    pub const fn name(self) -> &'static str {
        match self {
            StatusError::None => "none",
            StatusError::StaleNav => "stale navigation",
            StatusError::BadNav => "invalid navigation message",
            StatusError::NoPlan => "no plan found",
            StatusError::SpecViolated => "spec violated (dead DFA state)",
            StatusError::UnknownLabel => "label outside the compiled alphabet",
            StatusError::Storage => "checkpoint write failed",
            StatusError::Endurance => "endurance: tasks abandoned, going to recovery",
        }
    }
}

/// Progress of the vehicle computer, published every cycle.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct StatusMsg {
    pub seq: u64,
    /// Time of the last navigation the firmware used, s.
    pub t_s: f32,
    /// [`Mode::code`].
    pub mode: u32,
    pub dfa_state: u32,
    /// Transitions to acceptance from `dfa_state` (`u16::MAX` when unreachable).
    pub dfa_distance: u32,
    pub replans: u32,
    pub plan_steps: u32,
    pub step_index: u32,
    /// [`StatusError::code`].
    pub last_error: u32,
    /// CRC32 of the loaded tables file (0 when idle): which mission is running.
    pub mission_id: u32,
    pub uploads_accepted: u32,
    pub uploads_rejected: u32,
    /// Times the firmware started with this state directory's checkpoint.
    pub restarts: u32,
    /// Distance from the navigated position to the plan, m.
    pub cross_track_m: f32,
    /// Simulated seconds since the last navigation message.
    pub nav_age_s: f32,
    /// Vehicle time at which `mode` was entered, s (`done`: when the mission ended).
    pub mode_since_t_s: f32,
    /// Longest main-loop cycle so far in the firmware thread's own CPU time, s.
    pub cycle_cpu_max_s: f32,
}

/// A validated status.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Status {
    pub seq: u64,
    pub t_s: f32,
    pub mode: Mode,
    pub dfa_state: u32,
    pub dfa_distance: u32,
    pub replans: u32,
    pub plan_steps: u32,
    pub step_index: u32,
    pub last_error: StatusError,
    pub mission_id: u32,
    pub uploads_accepted: u32,
    pub uploads_rejected: u32,
    pub restarts: u32,
    pub cross_track_m: f32,
    pub nav_age_s: f32,
    pub mode_since_t_s: f32,
    pub cycle_cpu_max_s: f32,
}

impl StatusMsg {
    pub fn validate(&self) -> Result<Status, LinkError> {
        let mode = Mode::from_code(self.mode).ok_or(LinkError::UnknownCode {
            field: "mode",
            value: self.mode,
        })?;
        let last_error = StatusError::from_code(self.last_error).ok_or(LinkError::UnknownCode {
            field: "last_error",
            value: self.last_error,
        })?;
        Ok(Status {
            seq: self.seq,
            t_s: in_range("t_s", self.t_s, 0.0, f32::MAX)?,
            mode,
            dfa_state: self.dfa_state,
            dfa_distance: self.dfa_distance,
            replans: self.replans,
            plan_steps: self.plan_steps,
            step_index: self.step_index,
            last_error,
            mission_id: self.mission_id,
            uploads_accepted: self.uploads_accepted,
            uploads_rejected: self.uploads_rejected,
            restarts: self.restarts,
            cross_track_m: in_range("cross_track_m", self.cross_track_m, 0.0, f32::MAX)?,
            nav_age_s: in_range("nav_age_s", self.nav_age_s, 0.0, f32::MAX)?,
            mode_since_t_s: in_range("mode_since_t_s", self.mode_since_t_s, 0.0, f32::MAX)?,
            cycle_cpu_max_s: in_range("cycle_cpu_max_s", self.cycle_cpu_max_s, 0.0, f32::MAX)?,
        })
    }
}

/// What an upload request asks for; the payload is the tables file (empty for abort).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Command {
    /// Load a mission; refused while one is in progress.
    Upload,
    /// Load a mission, replacing the one in progress (re-tasking).
    Replace,
    /// Stop the mission and go to the safe behaviour.
    Abort,
}

impl Command {
    pub const fn code(self) -> u32 {
        match self {
            Command::Upload => 0,
            Command::Replace => 1,
            Command::Abort => 2,
        }
    }
}

/// The request header of the `upload` service.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct UploadRequest {
    /// [`Command::code`].
    pub command: u32,
    /// CRC32 of the payload as the host sent it, so a torn copy is told from a bad file.
    pub payload_crc: u32,
    pub payload_len: u64,
}

impl UploadRequest {
    pub fn new(command: Command, payload: &[u8]) -> Self {
        UploadRequest {
            command: command.code(),
            payload_crc: crate::tables::crc32(payload),
            payload_len: payload.len() as u64,
        }
    }

    pub fn validate(&self) -> Result<Command, LinkError> {
        match self.command {
            0 => Ok(Command::Upload),
            1 => Ok(Command::Replace),
            2 => Ok(Command::Abort),
            v => Err(LinkError::UnknownCode {
                field: "command",
                value: v,
            }),
        }
    }
}

/// The id of a mission: its tables file's stored CRC32 (the last four bytes), 0 for a
/// file too short to have one. (The CRC of the whole file, CRC included, is the same
/// constant for every valid file, so it cannot serve.)
pub fn mission_id(tables: &[u8]) -> u32 {
    match tables.len().checked_sub(4).and_then(|n| tables.get(n..)) {
        Some([a, b, c, d]) => u32::from_le_bytes([*a, *b, *c, *d]),
        _ => 0,
    }
}

/// Ack codes.
pub const ACK_ACCEPTED: u32 = 0;
/// The tables failed to decode: section, field, index and kind say why.
pub const ACK_DECODE_ERROR: u32 = 1;
/// A mission is in progress and the request was not a re-task.
pub const ACK_BUSY: u32 = 2;
/// Larger than the vehicle's tables buffer.
pub const ACK_TOO_LARGE: u32 = 3;
/// Unknown command, or a payload that disagrees with its header.
pub const ACK_BAD_REQUEST: u32 = 4;
/// The abort was carried out.
pub const ACK_ABORTED: u32 = 5;
/// Accepted, but the checkpoint could not be written.
pub const ACK_STORAGE_ERROR: u32 = 6;

/// The answer to an upload request.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct UploadAck {
    pub code: u32,
    /// Accepted: the tables' CRC32 (mission id). Busy: the current [`Mode::code`].
    pub detail: u32,
    /// [`Section::id`] of a decode error.
    pub section: u32,
    /// Array index of a decode error, or [`NO_INDEX`].
    pub index: u32,
    /// Which `DecodeErrorKind` (see `kind_code`).
    pub kind: u32,
    pub field_len: u32,
    /// The kind's numbers (needed/available, value/min/max, ...), or size/capacity.
    pub values: [i64; 3],
    /// The field path of a decode error, UTF-8, `field_len` bytes used.
    pub field: [u8; FIELD_LEN],
}

/// A decode error as reported by the vehicle.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RemoteDecodeError {
    pub section: Section,
    pub field: heapless::String<FIELD_LEN>,
    pub index: Option<u32>,
    pub kind: DecodeErrorKind,
}

/// A validated ack.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Ack {
    Accepted {
        mission_id: u32,
    },
    /// Accepted and running, but the checkpoint was not saved: a restart loses it.
    AcceptedNotSaved {
        mission_id: u32,
    },
    Aborted,
    Decode(RemoteDecodeError),
    Busy {
        mode: Mode,
    },
    TooLarge {
        len: u64,
        capacity: u64,
    },
    BadRequest,
}

impl fmt::Display for RemoteDecodeError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} section, field `{}`", self.section.name(), self.field)?;
        if let Some(i) = self.index {
            write!(f, "[{i}]")?;
        }
        f.write_str(": ")?;
        self.kind.fmt(f)
    }
}

impl fmt::Display for Ack {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Ack::Accepted { mission_id } => write!(f, "accepted (mission {mission_id:#010x})"),
            Ack::AcceptedNotSaved { mission_id } => write!(
                f,
                "accepted (mission {mission_id:#010x}) but the checkpoint could not be saved"
            ),
            Ack::Aborted => f.write_str("aborted: the vehicle is in its safe behaviour"),
            Ack::Decode(e) => write!(f, "rejected: {e}"),
            Ack::Busy { mode } => write!(
                f,
                "rejected: a mission is in progress (mode {}); use --replace to re-task",
                mode.name()
            ),
            Ack::TooLarge { len, capacity } => write!(
                f,
                "rejected: {len} bytes exceed the vehicle's tables buffer of {capacity} bytes"
            ),
            Ack::BadRequest => f.write_str("rejected: malformed request"),
        }
    }
}

/// The wire id of a decode error kind and its numbers.
fn kind_code(k: DecodeErrorKind) -> (u32, [i64; 3]) {
    use DecodeErrorKind as K;
    match k {
        K::Truncated { needed, available } => (1, [needed as i64, available as i64, 0]),
        K::TrailingBytes { count } => (2, [count as i64, 0, 0]),
        K::OutOfRange { value, min, max } => (3, [value, min, max]),
        K::ExceedsCapacity { value, capacity } => (4, [value as i64, capacity as i64, 0]),
        K::NotFinite => (5, [0; 3]),
        K::Malformed => (6, [0; 3]),
        K::BadMagic => (7, [0; 3]),
        K::UnsupportedVersion { found, supported } => {
            (8, [i64::from(found), i64::from(supported), 0])
        }
        K::CrcMismatch { stored, computed } => (9, [i64::from(stored), i64::from(computed), 0]),
        K::MissingSection => (10, [0; 3]),
        K::DuplicateSection => (11, [0; 3]),
        K::UnknownSection { id } => (12, [i64::from(id), 0, 0]),
        K::NotSorted { index } => (13, [index as i64, 0, 0]),
        K::Inconsistent => (14, [0; 3]),
        K::BadName => (15, [0; 3]),
    }
}

fn kind_from_code(code: u32, v: [i64; 3]) -> Option<DecodeErrorKind> {
    use DecodeErrorKind as K;
    let [a, b, c] = v;
    Some(match code {
        1 => K::Truncated {
            needed: a as u64,
            available: b as u64,
        },
        2 => K::TrailingBytes { count: a as u64 },
        3 => K::OutOfRange {
            value: a,
            min: b,
            max: c,
        },
        4 => K::ExceedsCapacity {
            value: a as u64,
            capacity: b as u64,
        },
        5 => K::NotFinite,
        6 => K::Malformed,
        7 => K::BadMagic,
        8 => K::UnsupportedVersion {
            found: u16::try_from(a).ok()?,
            supported: u16::try_from(b).ok()?,
        },
        9 => K::CrcMismatch {
            stored: u32::try_from(a).ok()?,
            computed: u32::try_from(b).ok()?,
        },
        10 => K::MissingSection,
        11 => K::DuplicateSection,
        12 => K::UnknownSection {
            id: u8::try_from(a).ok()?,
        },
        13 => K::NotSorted { index: a as u64 },
        14 => K::Inconsistent,
        15 => K::BadName,
        _ => return None,
    })
}

impl UploadAck {
    fn code(code: u32, detail: u32) -> Self {
        UploadAck {
            code,
            detail,
            index: NO_INDEX,
            ..Default::default()
        }
    }

    pub fn accepted(mission_id: u32) -> Self {
        Self::code(ACK_ACCEPTED, mission_id)
    }
    pub fn accepted_not_saved(mission_id: u32) -> Self {
        Self::code(ACK_STORAGE_ERROR, mission_id)
    }
    pub fn aborted() -> Self {
        Self::code(ACK_ABORTED, 0)
    }
    pub fn busy(mode: Mode) -> Self {
        Self::code(ACK_BUSY, mode.code())
    }
    pub fn bad_request() -> Self {
        Self::code(ACK_BAD_REQUEST, 0)
    }
    pub fn too_large(len: u64, capacity: u64) -> Self {
        UploadAck {
            values: [len as i64, capacity as i64, 0],
            ..Self::code(ACK_TOO_LARGE, 0)
        }
    }

    /// The ack for tables that failed to decode.
    pub fn decode_error(e: &DecodeError) -> Self {
        let (kind, values) = kind_code(e.kind);
        let mut field = [0u8; FIELD_LEN];
        // Cut at a char boundary so the receiver always gets valid UTF-8.
        let mut n = e.field.len().min(FIELD_LEN);
        while !e.field.is_char_boundary(n) {
            n -= 1;
        }
        for (d, s) in field.iter_mut().zip(e.field.bytes().take(n)) {
            *d = s;
        }
        UploadAck {
            code: ACK_DECODE_ERROR,
            detail: 0,
            section: u32::from(e.section.id()),
            index: e.index.unwrap_or(NO_INDEX),
            kind,
            field_len: n as u32,
            values,
            field,
        }
    }

    pub fn validate(&self) -> Result<Ack, LinkError> {
        let unknown = |field, value| LinkError::UnknownCode { field, value };
        Ok(match self.code {
            ACK_ACCEPTED => Ack::Accepted {
                mission_id: self.detail,
            },
            ACK_STORAGE_ERROR => Ack::AcceptedNotSaved {
                mission_id: self.detail,
            },
            ACK_ABORTED => Ack::Aborted,
            ACK_BUSY => Ack::Busy {
                mode: Mode::from_code(self.detail).ok_or(unknown("detail", self.detail))?,
            },
            ACK_BAD_REQUEST => Ack::BadRequest,
            ACK_TOO_LARGE => Ack::TooLarge {
                len: self.values[0] as u64,
                capacity: self.values[1] as u64,
            },
            ACK_DECODE_ERROR => {
                let section = u8::try_from(self.section)
                    .ok()
                    .and_then(Section::from_id)
                    .ok_or(unknown("section", self.section))?;
                let kind =
                    kind_from_code(self.kind, self.values).ok_or(unknown("kind", self.kind))?;
                let n = usize::try_from(self.field_len)
                    .ok()
                    .filter(|n| *n <= FIELD_LEN)
                    .ok_or(LinkError::OutOfRange { field: "field_len" })?;
                let bytes = self.field.get(..n).unwrap_or(&[]);
                let text = core::str::from_utf8(bytes)
                    .map_err(|_| LinkError::OutOfRange { field: "field" })?;
                let mut field = heapless::String::new();
                field
                    .push_str(text)
                    .map_err(|_| LinkError::OutOfRange { field: "field" })?;
                Ack::Decode(RemoteDecodeError {
                    section,
                    field,
                    index: (self.index != NO_INDEX).then_some(self.index),
                    kind,
                })
            }
            v => return Err(unknown("code", v)),
        })
    }
}

// No implicit padding: every byte of a message is a field another process wrote.
const _: () = assert!(core::mem::size_of::<NavMsg>() == 40);
const _: () = assert!(core::mem::size_of::<HelmMsg>() == 40);
const _: () = assert!(core::mem::size_of::<StatusMsg>() == 8 + 16 * 4);
const _: () = assert!(core::mem::size_of::<UploadRequest>() == 16);
const _: () = assert!(core::mem::size_of::<UploadAck>() == 24 + 24 + FIELD_LEN);

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;
    use std::string::ToString;

    #[test]
    fn nav_round_trips_and_rejects_nan() {
        let s = VehicleState {
            x_m: 10.0,
            y_m: -5.0,
            depth_m: 20.0,
            heading_rad: -0.5,
            speed_mps: 1.5,
            t_s: 12.0,
        };
        let m = NavMsg::new(7, &s, Some(30.0));
        let n = m.validate().unwrap();
        assert_eq!(n.altitude_m, Some(30.0));
        assert!((n.state.heading_rad - (2.0 * core::f32::consts::PI - 0.5)).abs() < 1e-5);
        let no_lock = NavMsg::new(8, &s, Some(f32::NAN)).validate().unwrap();
        assert_eq!(no_lock.altitude_m, None);
        let mut bad = m;
        bad.depth_m = f32::NAN;
        assert_eq!(
            bad.validate(),
            Err(LinkError::NotFinite { field: "depth_m" })
        );
        let mut bad = m;
        bad.altitude_valid = 7;
        assert!(matches!(
            bad.validate(),
            Err(LinkError::UnknownCode { value: 7, .. })
        ));
    }

    #[test]
    fn helm_and_status_reject_unknown_modes() {
        let h = HelmMsg::new(1, 1, 0.0, &Helm::default(), HelmMode::Safe);
        assert_eq!(h.validate().unwrap().mode, HelmMode::Safe);
        let mut bad = h;
        bad.mode = 9;
        assert!(bad.validate().is_err());
        let st = StatusMsg {
            mode: 99,
            ..Default::default()
        };
        assert!(st.validate().is_err());
        let st = StatusMsg {
            mode: Mode::Done.code(),
            ..Default::default()
        };
        assert_eq!(st.validate().unwrap().mode, Mode::Done);
    }

    #[test]
    fn decode_errors_render_as_the_core_does() {
        let errs = [
            DecodeError::new(
                Section::Dfa,
                "next",
                DecodeErrorKind::OutOfRange {
                    value: 9,
                    min: 0,
                    max: 3,
                },
            )
            .at(15),
            DecodeError::new(
                Section::Header,
                "crc32",
                DecodeErrorKind::CrcMismatch {
                    stored: 0xdead_beef,
                    computed: 1,
                },
            ),
            DecodeError::new(
                Section::World,
                "seafloor",
                DecodeErrorKind::Truncated {
                    needed: 1 << 40,
                    available: 3,
                },
            ),
            DecodeError::new(
                Section::Header,
                "version",
                DecodeErrorKind::UnsupportedVersion {
                    found: 9,
                    supported: 1,
                },
            ),
        ];
        for e in errs {
            let ack = UploadAck::decode_error(&e).validate().unwrap();
            let Ack::Decode(r) = ack else { panic!() };
            assert_eq!(r.to_string(), e.to_string());
        }
    }

    #[test]
    fn every_kind_code_round_trips() {
        use DecodeErrorKind as K;
        let kinds = [
            K::Truncated {
                needed: 5,
                available: 1,
            },
            K::TrailingBytes { count: 3 },
            K::OutOfRange {
                value: -1,
                min: 0,
                max: 2,
            },
            K::ExceedsCapacity {
                value: 9,
                capacity: 8,
            },
            K::NotFinite,
            K::Malformed,
            K::BadMagic,
            K::UnsupportedVersion {
                found: 2,
                supported: 1,
            },
            K::CrcMismatch {
                stored: u32::MAX,
                computed: 0,
            },
            K::MissingSection,
            K::DuplicateSection,
            K::UnknownSection { id: 200 },
            K::NotSorted { index: 4 },
            K::Inconsistent,
            K::BadName,
        ];
        for k in kinds {
            let (c, v) = kind_code(k);
            assert_eq!(kind_from_code(c, v), Some(k));
        }
        assert_eq!(kind_from_code(0, [0; 3]), None);
        assert_eq!(kind_from_code(16, [0; 3]), None);
    }

    #[test]
    fn hostile_acks_never_panic() {
        let mut a = UploadAck::decode_error(&DecodeError::new(
            Section::Dfa,
            "names",
            DecodeErrorKind::BadName,
        ));
        a.field_len = 1000;
        assert!(a.validate().is_err());
        a.field_len = 2;
        a.field[0] = 0xff;
        assert!(a.validate().is_err());
        a.field[0] = b'n';
        a.section = 77;
        assert!(a.validate().is_err());
        a.section = 1;
        a.kind = 8;
        a.values = [-1, 1 << 20, 0];
        assert!(a.validate().is_err());
        let mut b = UploadAck::busy(Mode::Executing);
        assert_eq!(
            b.validate().unwrap(),
            Ack::Busy {
                mode: Mode::Executing
            }
        );
        b.detail = 42;
        assert!(b.validate().is_err());
        b.code = 1234;
        assert!(b.validate().is_err());
    }

    #[test]
    fn long_fields_are_cut_on_a_char_boundary() {
        let e = DecodeError::new(
            Section::World,
            "currents.a_rather_long_field_name_ééé",
            DecodeErrorKind::NotFinite,
        );
        let Ack::Decode(r) = UploadAck::decode_error(&e).validate().unwrap() else {
            panic!()
        };
        assert!(r.field.len() <= FIELD_LEN);
        assert!(e.field.starts_with(r.field.as_str()));
    }
}
