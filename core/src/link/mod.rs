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
use crate::wire::wire_enum;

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

pub mod auth;
mod codec;
mod nav;
mod status;
mod upload;

pub use codec::{ACK_LEN, HELM_LEN, NAV_LEN, STATUS_LEN};
pub use nav::*;
pub use status::*;
pub use upload::*;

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
            K::NotFlown,
        ];
        for k in kinds {
            let (c, v) = kind_code(k);
            assert_eq!(kind_from_code(c, v), Some(k));
        }
        assert_eq!(kind_from_code(0, [0; 3]), None);
        assert_eq!(kind_from_code(17, [0; 3]), None);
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
