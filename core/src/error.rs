//! The decode error: which section, which field, and what was wrong with it.

use core::fmt;

use crate::wire::wire_enum;

wire_enum! {
    /// A part of a tables file, for naming where a decode error is. `id` is the
    /// section's id on the wire; `name` the lower-case name printed in errors and by
    /// `auvplan inspect`.
    #[derive(Debug, Clone, Copy, PartialEq, Eq)]
    pub enum Section: u8 (id, from_id, name) {
        /// The fixed preamble, header and trailing CRC.
        Header = 0 => "header",
        /// The mission automaton.
        Dfa = 1 => "dfa",
        /// Workspace bounds, seafloor, currents, obstacles and areas.
        World = 2 => "world",
        /// The roadmap decomposition: regions, adjacency, point-to-region grid.
        Decomposition = 3 => "decomposition",
        /// Vehicle limits and start state.
        Vehicle = 4 => "vehicle",
        /// Planner settings.
        Planner = 5 => "planner",
        /// The mission automaton as parts over disjoint propositions.
        Composite = 6 => "composite",
    }
}

/// What was wrong with a field.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DecodeErrorKind {
    /// The bytes end before the field does.
    Truncated { needed: u64, available: u64 },
    /// Bytes left over after the last field.
    TrailingBytes { count: u64 },
    /// The value is outside its allowed range `[min, max]`.
    OutOfRange { value: i64, min: i64, max: i64 },
    /// The value exceeds what this core was built to hold.
    ExceedsCapacity { value: u64, capacity: u64 },
    /// A float that must be finite is NaN or infinite.
    NotFinite,
    /// The postcard encoding of a structured field is malformed.
    Malformed,
    /// The file does not start with the `AUVT` magic.
    BadMagic,
    /// The format version is not one this core reads.
    UnsupportedVersion { found: u16, supported: u16 },
    /// The CRC32 stored at the end does not match the bytes.
    CrcMismatch { stored: u32, computed: u32 },
    /// A required section is absent.
    MissingSection,
    /// A section appears twice.
    DuplicateSection,
    /// Section id not known to this core.
    UnknownSection { id: u8 },
    /// A sequence that must be strictly increasing is not.
    NotSorted { index: u64 },
    /// The field disagrees with another field it must match.
    Inconsistent,
    /// Text that must be an identifier `[a-z_][a-z0-9_]*` is not.
    BadName,
    /// A valid section this build does not fly yet (the vehicle refuses it).
    NotFlown,
}

/// A decode error: the section, the field path inside it and the problem.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct DecodeError {
    pub section: Section,
    pub field: &'static str,
    /// Element index inside an array field, when the problem is at one element.
    pub index: Option<u32>,
    pub kind: DecodeErrorKind,
}

impl DecodeError {
    pub const fn new(section: Section, field: &'static str, kind: DecodeErrorKind) -> Self {
        DecodeError {
            section,
            field,
            index: None,
            kind,
        }
    }

    pub const fn at(mut self, index: usize) -> Self {
        self.index = Some(index as u32);
        self
    }
}

impl fmt::Display for DecodeError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} section, field `{}`", self.section.name(), self.field)?;
        if let Some(i) = self.index {
            write!(f, "[{i}]")?;
        }
        f.write_str(": ")?;
        self.kind.fmt(f)
    }
}

/// The problem in words, the same on the vehicle and (from its ack) on the host.
impl fmt::Display for DecodeErrorKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            DecodeErrorKind::Truncated { needed, available } => {
                write!(f, "truncated: needs {needed} bytes, {available} available")
            }
            DecodeErrorKind::TrailingBytes { count } => {
                write!(f, "{count} unexpected trailing bytes")
            }
            DecodeErrorKind::OutOfRange { value, min, max } => {
                write!(f, "value {value} out of range, expected {min}..={max}")
            }
            DecodeErrorKind::ExceedsCapacity { value, capacity } => {
                write!(f, "{value} exceeds this core's capacity of {capacity}")
            }
            DecodeErrorKind::NotFinite => f.write_str("expected a finite number"),
            DecodeErrorKind::Malformed => f.write_str("malformed encoding"),
            DecodeErrorKind::BadMagic => {
                f.write_str("not an auvplan tables file (expected magic AUVT)")
            }
            DecodeErrorKind::UnsupportedVersion { found, supported } => {
                write!(
                    f,
                    "format version {found}, this core reads version {supported}"
                )
            }
            DecodeErrorKind::CrcMismatch { stored, computed } => write!(
                f,
                "CRC32 mismatch: stored {stored:#010x}, computed {computed:#010x} (file corrupted)"
            ),
            DecodeErrorKind::MissingSection => f.write_str("required section is missing"),
            DecodeErrorKind::DuplicateSection => f.write_str("section appears more than once"),
            DecodeErrorKind::UnknownSection { id } => write!(f, "unknown section id {id}"),
            DecodeErrorKind::NotSorted { index } => {
                write!(
                    f,
                    "expected strictly increasing values, broken at element {index}"
                )
            }
            DecodeErrorKind::Inconsistent => f.write_str("inconsistent with the rest of the table"),
            DecodeErrorKind::BadName => f.write_str("expected an identifier [a-z_][a-z0-9_]*"),
            DecodeErrorKind::NotFlown => {
                f.write_str("valid, but this vehicle build does not fly it yet")
            }
        }
    }
}
