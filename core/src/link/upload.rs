//! The `upload` service: the request header ([`UploadRequest`]), the mission id and
//! the answer ([`UploadAck`]) with its codec for decode errors.

use super::*;

wire_enum! {
    /// What an upload request asks for; the payload is the tables file (empty for
    /// abort).
    #[derive(Debug, Clone, Copy, PartialEq, Eq)]
    pub enum Command: u32 (code, from_code) {
        /// Load a mission; refused while one is in progress.
        Upload = 0,
        /// Load a mission, replacing the one in progress (re-tasking).
        Replace = 1,
        /// Stop the mission and go to the safe behaviour.
        Abort = 2,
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
        Command::from_code(self.command).ok_or(LinkError::UnknownCode {
            field: "command",
            value: self.command,
        })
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

wire_enum! {
    /// The code of an [`UploadAck`]; [`Ack`] is the decoded answer with its details.
    #[derive(Debug, Clone, Copy, PartialEq, Eq)]
    pub enum AckCode: u32 (code, from_code) {
        /// Accepted.
        Accepted = 0,
        /// The tables failed to decode: section, field, index and kind say why.
        DecodeError = 1,
        /// A mission is in progress and the request was not a re-task.
        Busy = 2,
        /// Larger than the vehicle's tables buffer.
        TooLarge = 3,
        /// Unknown command, or a payload that disagrees with its header.
        BadRequest = 4,
        /// The abort was carried out.
        Aborted = 5,
        /// Accepted, but the checkpoint could not be written.
        StorageError = 6,
        /// Refused by the network link's authentication; `detail` is the
        /// [`auth::AuthError::code`]. The command never reached the mission.
        Unauthorized = 7,
    }
}

/// Ack codes ([`AckCode`]'s, as the `code` field carries them).
pub const ACK_ACCEPTED: u32 = AckCode::Accepted.code();
/// [`AckCode::DecodeError`].
pub const ACK_DECODE_ERROR: u32 = AckCode::DecodeError.code();
/// [`AckCode::Busy`].
pub const ACK_BUSY: u32 = AckCode::Busy.code();
/// [`AckCode::TooLarge`].
pub const ACK_TOO_LARGE: u32 = AckCode::TooLarge.code();
/// [`AckCode::BadRequest`].
pub const ACK_BAD_REQUEST: u32 = AckCode::BadRequest.code();
/// [`AckCode::Aborted`].
pub const ACK_ABORTED: u32 = AckCode::Aborted.code();
/// [`AckCode::StorageError`].
pub const ACK_STORAGE_ERROR: u32 = AckCode::StorageError.code();
/// [`AckCode::Unauthorized`].
pub const ACK_UNAUTHORIZED: u32 = AckCode::Unauthorized.code();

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
    /// The link refused the command before it reached the mission.
    Unauthorized {
        reason: auth::AuthError,
    },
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
            Ack::Unauthorized { reason } => {
                write!(f, "refused by the link: {}", reason.name())
            }
        }
    }
}

/// The wire id of a decode error kind and its numbers.
pub(super) fn kind_code(k: DecodeErrorKind) -> (u32, [i64; 3]) {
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
        K::NotFlown => (16, [0; 3]),
    }
}

pub(super) fn kind_from_code(code: u32, v: [i64; 3]) -> Option<DecodeErrorKind> {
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
        16 => K::NotFlown,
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
    pub fn unauthorized(reason: auth::AuthError) -> Self {
        Self::code(ACK_UNAUTHORIZED, reason.code())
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
            ACK_UNAUTHORIZED => Ack::Unauthorized {
                reason: auth::AuthError::from_code(self.detail)
                    .ok_or(unknown("detail", self.detail))?,
            },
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
