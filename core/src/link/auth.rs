//! Authenticated frames for the network link between the laptop and the vehicle.
//!
//! Everything that crosses the network is one [`Frame`]: a fixed 56-byte header, a body
//! and an HMAC-SHA256 tag under the vehicle's pre-shared [`Key`]. The tag covers the
//! header (kind, vehicle name, counter, body length and CRC) and the body, so a frame
//! cannot be moved to another vehicle, another kind or another counter. Commands carry
//! a counter that must rise from one accepted command to the next ([`CounterGuard`]), so
//! a recorded command replayed later is refused. Telemetry (status, nav, helm, acks) is
//! tagged by the vehicle with the same key, so the laptop can tell it from an impostor.
//!
//! Layout (little-endian):
//!
//! | offset | size | field |
//! |---|---|---|
//! | 0 | 4 | `magic`, `AUVN` |
//! | 4 | 1 | `version`, 1 |
//! | 5 | 1 | `kind` ([`FrameKind`]) |
//! | 6 | 1 | `tag_len`: 0 (untagged) or 32 |
//! | 7 | 1 | `vehicle_len`: 1..=32 |
//! | 8 | 8 | `counter` |
//! | 16 | 4 | `body_len` |
//! | 20 | 4 | `body_crc` (CRC-32 of the body) |
//! | 24 | 32 | `vehicle` name, zero padded |
//! | 56 | `body_len` | body |
//! | 56 + `body_len` | `tag_len` | tag: HMAC-SHA256(key, bytes 0 .. 56 + `body_len`) |

use hmac::{Hmac, Mac};
use sha2::Sha256;

use super::*;

/// Bytes of a frame header.
pub const HEADER_LEN: usize = 56;
/// Bytes of an HMAC-SHA256 tag.
pub const TAG_LEN: usize = 32;
/// Bytes of a pre-shared vehicle key.
pub const KEY_LEN: usize = 32;
/// Longest vehicle name a frame carries.
pub const VEHICLE_LEN: usize = 32;
const MAGIC: [u8; 4] = *b"AUVN";
const VERSION: u8 = 1;

type HmacSha256 = Hmac<Sha256>;

wire_enum! {
    /// What a frame's body is.
    #[derive(Debug, Clone, Copy, PartialEq, Eq)]
    pub enum FrameKind: u8 (code, from_code, name) {
        /// Laptop to vehicle: [`Command`] code (u32) then the tables bytes.
        Command = 1 => "command",
        /// Vehicle to laptop: the [`UploadAck`] answering the command with this counter.
        Ack = 2 => "ack",
        /// Vehicle to laptop: [`StatusMsg`] then [`LinkStats`].
        Status = 3 => "status",
        /// Vehicle to laptop: [`NavMsg`].
        Nav = 4 => "nav",
        /// Vehicle to laptop: [`HelmMsg`].
        Helm = 5 => "helm",
    }
}

/// A pre-shared vehicle key.
#[derive(Clone, PartialEq, Eq)]
pub struct Key(pub [u8; KEY_LEN]);

impl fmt::Debug for Key {
    // Never print the secret.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("Key(..)")
    }
}

/// Why bytes are not a well-formed frame; each names the byte offset of the field.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FrameError {
    /// Fewer bytes than the header (or the lengths it declares) need.
    Truncated {
        needed: u64,
        available: u64,
    },
    /// More bytes than the header declares.
    TrailingBytes {
        count: u64,
    },
    BadMagic,
    UnsupportedVersion {
        found: u8,
    },
    UnknownKind {
        found: u8,
    },
    /// `tag_len` is neither 0 nor 32.
    BadTagLen {
        found: u8,
    },
    /// `vehicle_len` out of 1..=32, a name byte outside `[A-Za-z0-9_.-]`, or padding
    /// that is not zero; `offset` is the byte.
    BadVehicleName {
        offset: usize,
    },
    /// The body's CRC-32 is not the header's: a torn or corrupted transfer.
    CrcMismatch {
        stored: u32,
        computed: u32,
    },
}

impl fmt::Display for FrameError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            FrameError::Truncated { needed, available } => {
                write!(
                    f,
                    "frame truncated: needs {needed} bytes, {available} available"
                )
            }
            FrameError::TrailingBytes { count } => {
                write!(f, "frame has {count} bytes after its tag")
            }
            FrameError::BadMagic => f.write_str("bytes 0..4 (magic): not an auvplan frame"),
            FrameError::UnsupportedVersion { found } => {
                write!(f, "byte 4 (version): {found}, expected {VERSION}")
            }
            FrameError::UnknownKind { found } => {
                write!(f, "byte 5 (kind): unknown frame kind {found}")
            }
            FrameError::BadTagLen { found } => {
                write!(f, "byte 6 (tag_len): {found}, expected 0 or {TAG_LEN}")
            }
            FrameError::BadVehicleName { offset } => {
                write!(f, "byte {offset} (vehicle): not a valid vehicle name")
            }
            FrameError::CrcMismatch { stored, computed } => write!(
                f,
                "bytes 20..24 (body_crc): stored {stored:#010x}, body gives {computed:#010x}"
            ),
        }
    }
}

wire_enum! {
    /// Why an authenticated frame was refused (the code travels in acks and status).
    #[derive(Debug, Clone, Copy, PartialEq, Eq)]
    pub enum AuthError: u32 (code, from_code, name) {
        /// Not a well-formed frame (see [`FrameError`]).
        Malformed = 1 => "malformed frame",
        /// The frame carries no tag.
        MissingTag = 2 => "no authentication tag",
        /// The tag does not match the frame under this vehicle's key.
        BadTag = 3 => "bad authentication tag",
        /// The counter is not above the last accepted one: a replay.
        Replay = 4 => "replayed or old counter",
        /// The frame names another vehicle.
        WrongVehicle = 5 => "addressed to another vehicle",
        /// Not the kind of frame expected here.
        WrongKind = 6 => "unexpected frame kind",
        /// A byte-identical copy of the last accepted command: a retransmission whose
        /// answer was lost (or a replay of it). Not carried out again; the status
        /// carries the answer it got ([`LinkStats::last_ack`]).
        Duplicate = 7 => "a copy of the last accepted command, not carried out again",
    }
}

/// A checked view of a frame: the header's fields, the body and the tag, if any.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Frame<'a> {
    pub kind: FrameKind,
    pub counter: u64,
    pub vehicle: &'a str,
    pub body: &'a [u8],
    pub tag: Option<&'a [u8]>,
    /// Header and body: what the tag covers.
    signed: &'a [u8],
}

fn le_u32(b: &[u8], at: usize) -> u32 {
    let mut a = [0u8; 4];
    if let Some(s) = b.get(at..at + 4) {
        a.copy_from_slice(s);
    }
    u32::from_le_bytes(a)
}

fn le_u64(b: &[u8], at: usize) -> u64 {
    let mut a = [0u8; 8];
    if let Some(s) = b.get(at..at + 8) {
        a.copy_from_slice(s);
    }
    u64::from_le_bytes(a)
}

fn name_byte_ok(b: u8) -> bool {
    b.is_ascii_alphanumeric() || b == b'_' || b == b'-' || b == b'.'
}

impl<'a> Frame<'a> {
    /// Checks the structure of `bytes` (not the tag: see [`Frame::verify`]).
    pub fn parse(bytes: &'a [u8]) -> Result<Self, FrameError> {
        let available = bytes.len() as u64;
        let Some(header) = bytes.get(..HEADER_LEN) else {
            return Err(FrameError::Truncated {
                needed: HEADER_LEN as u64,
                available,
            });
        };
        if header.get(..4) != Some(&MAGIC[..]) {
            return Err(FrameError::BadMagic);
        }
        let byte = |i: usize| header.get(i).copied().unwrap_or(0);
        if byte(4) != VERSION {
            return Err(FrameError::UnsupportedVersion { found: byte(4) });
        }
        let kind =
            FrameKind::from_code(byte(5)).ok_or(FrameError::UnknownKind { found: byte(5) })?;
        let tag_len = match byte(6) {
            0 => 0,
            32 => TAG_LEN,
            found => return Err(FrameError::BadTagLen { found }),
        };
        let vehicle_len = usize::from(byte(7));
        if vehicle_len == 0 || vehicle_len > VEHICLE_LEN {
            return Err(FrameError::BadVehicleName { offset: 7 });
        }
        let counter = le_u64(header, 8);
        let body_len = le_u32(header, 16);
        let body_crc = le_u32(header, 20);
        let name_area = header.get(24..HEADER_LEN).unwrap_or(&[]);
        for (i, &b) in name_area.iter().enumerate() {
            let ok = if i < vehicle_len {
                name_byte_ok(b)
            } else {
                b == 0
            };
            if !ok {
                return Err(FrameError::BadVehicleName { offset: 24 + i });
            }
        }
        // Checked above: ASCII only.
        let vehicle = core::str::from_utf8(name_area.get(..vehicle_len).unwrap_or(&[]))
            .map_err(|_| FrameError::BadVehicleName { offset: 24 })?;
        let signed_len = HEADER_LEN as u64 + u64::from(body_len);
        let total = signed_len + tag_len as u64;
        if available < total {
            return Err(FrameError::Truncated {
                needed: total,
                available,
            });
        }
        if available > total {
            return Err(FrameError::TrailingBytes {
                count: available - total,
            });
        }
        // `total` fits: it is at most `bytes.len()`.
        let signed_end = signed_len as usize;
        let signed = bytes.get(..signed_end).unwrap_or(&[]);
        let body = bytes.get(HEADER_LEN..signed_end).unwrap_or(&[]);
        let computed = crate::tables::crc32(body);
        if computed != body_crc {
            return Err(FrameError::CrcMismatch {
                stored: body_crc,
                computed,
            });
        }
        let tag = (tag_len > 0).then(|| bytes.get(signed_end..).unwrap_or(&[]));
        Ok(Frame {
            kind,
            counter,
            vehicle,
            body,
            tag,
            signed,
        })
    }

    /// Checks the frame is a `kind` for `vehicle` with a valid tag under `key`.
    pub fn verify(&self, key: &Key, vehicle: &str, kind: FrameKind) -> Result<(), AuthError> {
        if self.vehicle != vehicle {
            return Err(AuthError::WrongVehicle);
        }
        if self.kind != kind {
            return Err(AuthError::WrongKind);
        }
        let tag = self.tag.ok_or(AuthError::MissingTag)?;
        let mut mac = HmacSha256::new_from_slice(&key.0).map_err(|_| AuthError::BadTag)?;
        mac.update(self.signed);
        // Constant time: a forger learns nothing from how long the refusal took.
        mac.verify_slice(tag).map_err(|_| AuthError::BadTag)
    }
}

/// Why a frame could not be written.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EmitError {
    /// The output buffer is smaller than [`frame_len`].
    BufferTooSmall { needed: usize, available: usize },
    /// The vehicle name is empty, longer than 32 bytes or has other characters than
    /// `[A-Za-z0-9_.-]`.
    BadVehicleName,
    /// The body is longer than `u32::MAX` bytes.
    BodyTooLong,
}

impl fmt::Display for EmitError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            EmitError::BufferTooSmall { needed, available } => {
                write!(f, "frame needs {needed} bytes, buffer has {available}")
            }
            EmitError::BadVehicleName => {
                f.write_str("vehicle name: expected 1 to 32 letters, digits, '_', '-' or '.'")
            }
            EmitError::BodyTooLong => f.write_str("body longer than 4 GiB"),
        }
    }
}

/// Bytes of a frame with a `body_len`-byte body.
pub const fn frame_len(body_len: usize, tagged: bool) -> usize {
    HEADER_LEN + body_len + if tagged { TAG_LEN } else { 0 }
}

/// The body of a frame, written by parts (a command's code, then its tables).
#[derive(Debug, Clone, Copy)]
pub struct Body<'a> {
    pub head: &'a [u8],
    pub rest: &'a [u8],
}

impl<'a> Body<'a> {
    pub const fn one(bytes: &'a [u8]) -> Self {
        Body {
            head: bytes,
            rest: &[],
        }
    }
    const fn len(&self) -> usize {
        self.head.len() + self.rest.len()
    }
}

/// Writes a frame into `out` (tagged when `key` is given); returns its length.
pub fn emit(
    kind: FrameKind,
    vehicle: &str,
    counter: u64,
    body: Body<'_>,
    key: Option<&Key>,
    out: &mut [u8],
) -> Result<usize, EmitError> {
    let name = vehicle.as_bytes();
    if name.is_empty() || name.len() > VEHICLE_LEN || !name.iter().all(|&b| name_byte_ok(b)) {
        return Err(EmitError::BadVehicleName);
    }
    let body_len = u32::try_from(body.len()).map_err(|_| EmitError::BodyTooLong)?;
    let needed = frame_len(body.len(), key.is_some());
    let available = out.len();
    let Some(out) = out.get_mut(..needed) else {
        return Err(EmitError::BufferTooSmall { needed, available });
    };
    let mut crc = crate::tables::CRC32.digest();
    crc.update(body.head);
    crc.update(body.rest);
    let mut header = [0u8; HEADER_LEN];
    let fields: [(usize, &[u8]); 8] = [
        (0, &MAGIC),
        (4, &[VERSION]),
        (5, &[kind.code()]),
        (6, &[if key.is_some() { TAG_LEN as u8 } else { 0 }]),
        (7, &[name.len() as u8]),
        (8, &counter.to_le_bytes()),
        (16, &body_len.to_le_bytes()),
        (20, &crc.finalize().to_le_bytes()),
    ];
    for (at, src) in fields {
        copy_into(&mut header, at, src);
    }
    copy_into(&mut header, 24, name);
    let signed_end = HEADER_LEN + body.len();
    copy_into(out, 0, &header);
    copy_into(out, HEADER_LEN, body.head);
    copy_into(out, HEADER_LEN + body.head.len(), body.rest);
    if let Some(key) = key {
        let mut mac = HmacSha256::new_from_slice(&key.0).map_err(|_| EmitError::BodyTooLong)?;
        mac.update(out.get(..signed_end).unwrap_or(&[]));
        copy_into(out, signed_end, &mac.finalize().into_bytes());
    }
    Ok(needed)
}

fn copy_into(dst: &mut [u8], at: usize, src: &[u8]) {
    if let Some(d) = dst.get_mut(at..at + src.len()) {
        d.copy_from_slice(src);
    }
}

/// The vehicle's memory of the last accepted command counter.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct CounterGuard {
    /// The last accepted counter (0: none yet; counters start at 1).
    pub last: u64,
}

impl CounterGuard {
    /// Verifies a command frame and, only when it is authentic and new, advances the
    /// counter. A frame with a bad tag never moves the counter, so a forger cannot
    /// lock out the laptop by sending a huge counter.
    pub fn accept(&mut self, frame: &Frame<'_>, key: &Key, vehicle: &str) -> Result<(), AuthError> {
        frame.verify(key, vehicle, FrameKind::Command)?;
        if frame.counter <= self.last {
            return Err(AuthError::Replay);
        }
        self.last = frame.counter;
        Ok(())
    }
}

/// A command frame's body, checked: the command and its tables bytes.
pub fn command_body(body: &[u8]) -> Result<(Command, &[u8]), LinkError> {
    let (code, tables) = body
        .split_at_checked(4)
        .ok_or(LinkError::OutOfRange { field: "command" })?;
    let code = le_u32(code, 0);
    let command = Command::from_code(code).ok_or(LinkError::UnknownCode {
        field: "command",
        value: code,
    })?;
    if command == Command::Abort && !tables.is_empty() {
        return Err(LinkError::OutOfRange { field: "payload" });
    }
    Ok((command, tables))
}

/// What the vehicle's link end reports beside its status: the commands it took and
/// refused, and why the last refusal happened.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct LinkStats {
    pub commands_accepted: u32,
    pub commands_refused: u32,
    /// [`AuthError::code`] of the last refusal, 0 for none.
    pub last_refusal: u32,
    /// The last accepted command counter.
    pub last_counter: u64,
    /// Counter of the last refused frame (0 when it had none readable).
    pub last_refused_counter: u64,
    /// The answer to the command with `last_counter`: a laptop whose ack was lost on
    /// the way reads its outcome here instead of sending the command again.
    pub last_ack: UploadAck,
}

/// Bytes of [`LinkStats`] on the wire.
pub const LINK_STATS_LEN: usize = 28 + ACK_LEN;

impl LinkStats {
    pub fn emit(&self) -> [u8; LINK_STATS_LEN] {
        let mut out = [0u8; LINK_STATS_LEN];
        copy_into(&mut out, 0, &self.commands_accepted.to_le_bytes());
        copy_into(&mut out, 4, &self.commands_refused.to_le_bytes());
        copy_into(&mut out, 8, &self.last_refusal.to_le_bytes());
        copy_into(&mut out, 12, &self.last_counter.to_le_bytes());
        copy_into(&mut out, 20, &self.last_refused_counter.to_le_bytes());
        copy_into(&mut out, 28, &self.last_ack.emit());
        out
    }

    pub fn parse(b: &[u8]) -> Result<Self, LinkError> {
        if b.len() != LINK_STATS_LEN {
            return Err(LinkError::OutOfRange {
                field: "link_stats",
            });
        }
        let s = LinkStats {
            commands_accepted: le_u32(b, 0),
            commands_refused: le_u32(b, 4),
            last_refusal: le_u32(b, 8),
            last_counter: le_u64(b, 12),
            last_refused_counter: le_u64(b, 20),
            last_ack: UploadAck::parse(b.get(28..).unwrap_or_default())?,
        };
        if s.last_refusal != 0 && AuthError::from_code(s.last_refusal).is_none() {
            return Err(LinkError::UnknownCode {
                field: "last_refusal",
                value: s.last_refusal,
            });
        }
        Ok(s)
    }

    /// The last refusal's reason, if any.
    pub fn refusal(&self) -> Option<AuthError> {
        AuthError::from_code(self.last_refusal)
    }
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;
    use std::string::ToString;

    const K: Key = Key([7; KEY_LEN]);

    fn frame(kind: FrameKind, counter: u64, body: &[u8], key: Option<&Key>) -> [u8; 256] {
        let mut out = [0u8; 256];
        emit(kind, "auv1", counter, Body::one(body), key, &mut out).unwrap();
        out
    }

    fn len(body: &[u8], tagged: bool) -> usize {
        frame_len(body.len(), tagged)
    }

    #[test]
    fn a_tagged_command_verifies_once() {
        let body = [0u8, 0, 0, 0, 1, 2, 3];
        let out = frame(FrameKind::Command, 5, &body, Some(&K));
        let f = Frame::parse(&out[..len(&body, true)]).unwrap();
        assert_eq!(f.counter, 5);
        assert_eq!(f.vehicle, "auv1");
        assert_eq!(
            command_body(f.body).unwrap(),
            (Command::Upload, &[1u8, 2, 3][..])
        );
        let mut g = CounterGuard::default();
        g.accept(&f, &K, "auv1").unwrap();
        assert_eq!(g.accept(&f, &K, "auv1"), Err(AuthError::Replay));
        assert_eq!(g.last, 5);
    }

    #[test]
    fn forged_unkeyed_and_misaddressed_frames_are_refused() {
        let body = [2u8, 0, 0, 0];
        let n = len(&body, true);
        let mut g = CounterGuard::default();
        // Another key.
        let out = frame(
            FrameKind::Command,
            u64::MAX,
            &body,
            Some(&Key([8; KEY_LEN])),
        );
        let f = Frame::parse(&out[..n]).unwrap();
        assert_eq!(g.accept(&f, &K, "auv1"), Err(AuthError::BadTag));
        assert_eq!(g.last, 0, "a forged counter must not advance the guard");
        // Every single bit of the signed part matters.
        let good = frame(FrameKind::Command, 9, &body, Some(&K));
        for byte in 0..n - TAG_LEN {
            for bit in 0..8 {
                let mut b = good;
                b[byte] ^= 1 << bit;
                if let Ok(f) = Frame::parse(&b[..n]) {
                    assert!(g.accept(&f, &K, "auv1").is_err(), "byte {byte} bit {bit}");
                }
            }
        }
        // No tag.
        let out = frame(FrameKind::Command, 10, &body, None);
        let f = Frame::parse(&out[..len(&body, false)]).unwrap();
        assert_eq!(g.accept(&f, &K, "auv1"), Err(AuthError::MissingTag));
        // Another vehicle, another kind.
        let f = Frame::parse(&good[..n]).unwrap();
        assert_eq!(g.accept(&f, &K, "auv2"), Err(AuthError::WrongVehicle));
        assert_eq!(
            f.verify(&K, "auv1", FrameKind::Status),
            Err(AuthError::WrongKind)
        );
        assert_eq!(g.last, 0);
    }

    #[test]
    fn structural_errors_name_the_byte() {
        let body = [1u8, 0, 0, 0];
        let n = len(&body, true);
        let good = frame(FrameKind::Command, 1, &body, Some(&K));
        assert_eq!(
            Frame::parse(&good[..10]),
            Err(FrameError::Truncated {
                needed: 56,
                available: 10
            })
        );
        assert!(matches!(
            Frame::parse(&good[..n - 1]),
            Err(FrameError::Truncated { .. })
        ));
        assert_eq!(
            Frame::parse(&good[..n + 2]),
            Err(FrameError::TrailingBytes { count: 2 })
        );
        let mut b = good;
        b[5] = 9;
        assert_eq!(
            Frame::parse(&b[..n]),
            Err(FrameError::UnknownKind { found: 9 })
        );
        let mut b = good;
        b[6] = 16;
        assert_eq!(
            Frame::parse(&b[..n]),
            Err(FrameError::BadTagLen { found: 16 })
        );
        let mut b = good;
        b[26] = b'/';
        assert_eq!(
            Frame::parse(&b[..n]),
            Err(FrameError::BadVehicleName { offset: 26 })
        );
        let mut b = good;
        b[HEADER_LEN] ^= 1;
        assert!(matches!(
            Frame::parse(&b[..n]),
            Err(FrameError::CrcMismatch { .. })
        ));
        assert_eq!(
            FrameError::UnknownKind { found: 9 }.to_string(),
            "byte 5 (kind): unknown frame kind 9"
        );
    }

    #[test]
    fn emit_checks_its_arguments() {
        let mut small = [0u8; 60];
        assert_eq!(
            emit(
                FrameKind::Nav,
                "auv1",
                1,
                Body::one(&[0; 8]),
                Some(&K),
                &mut small
            ),
            Err(EmitError::BufferTooSmall {
                needed: 96,
                available: 60
            })
        );
        let mut out = [0u8; 128];
        assert_eq!(
            emit(FrameKind::Nav, "a/b", 1, Body::one(&[]), None, &mut out),
            Err(EmitError::BadVehicleName)
        );
        assert_eq!(
            emit(FrameKind::Nav, "", 1, Body::one(&[]), None, &mut out),
            Err(EmitError::BadVehicleName)
        );
    }

    #[test]
    fn link_stats_round_trip() {
        let s = LinkStats {
            commands_accepted: 3,
            commands_refused: 2,
            last_refusal: AuthError::Replay.code(),
            last_counter: 1 << 40,
            last_refused_counter: 17,
            last_ack: UploadAck::accepted(0xdead_beef),
        };
        assert_eq!(LinkStats::parse(&s.emit()).unwrap(), s);
        assert_eq!(s.refusal(), Some(AuthError::Replay));
        assert_eq!(
            s.last_ack.validate(),
            Ok(Ack::Accepted {
                mission_id: 0xdead_beef
            })
        );
        let mut b = s.emit();
        b[8] = 99;
        assert!(LinkStats::parse(&b).is_err());
        assert!(LinkStats::parse(&b[..4]).is_err());
        assert!(LinkStats::parse(&s.emit()[..LINK_STATS_LEN - 1]).is_err());
    }

    #[test]
    fn hmac_matches_rfc_4231_case_2() {
        // Key "Jefe", data "what do ya want for nothing?".
        let mut mac = HmacSha256::new_from_slice(b"Jefe").unwrap();
        mac.update(b"what do ya want for nothing?");
        let tag = mac.finalize().into_bytes();
        assert_eq!(
            tag[..4],
            [0x5b, 0xdc, 0xc1, 0x46],
            "HMAC-SHA256 test vector (RFC 4231, test case 2)"
        );
    }
}
