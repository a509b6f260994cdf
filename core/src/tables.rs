//! The tables file: the versioned container a mission is uploaded in.
//!
//! Layout (all integers little-endian):
//!
//! | bytes | field |
//! |---|---|
//! | 4 | magic `AUVT` |
//! | 2 | format version |
//! | 4 | header length `H` |
//! | H | header, postcard: the capacities the tables need and the section list |
//! | ... | section bodies; each entry's offset is relative to the end of the header |
//! | 4 | CRC-32 (ISO-HDLC) of every byte before it |
//!
//! The CRC is checked first, so random corruption is reported as such; the structural
//! checks that follow catch files that were built wrong but checksummed correctly.

use heapless::Vec;
use serde::{Deserialize, Serialize};

use crate::automaton::MissionAut;
use crate::capacity::{Capacity, LARGE, MAX_SECTIONS, MAX_TABLES_BYTES, Profile};
use crate::composite::Composite;
use crate::decomposition::Decomposition;
use crate::dfa::Dfa;
use crate::error::{DecodeError, DecodeErrorKind as K, Section};
use crate::le::{Full, Reader, Sink, SinkExt};
use crate::planner::settings::PlannerSettings;
use crate::vehicle::VehicleParams;
use crate::world::World;

pub const MAGIC: [u8; 4] = *b"AUVT";
/// 8: the mission automaton is a `dfa` or a `composite` section.
pub const FORMAT_VERSION: u16 = 8;
const PREAMBLE_LEN: usize = 10;
const CRC_LEN: usize = 4;
/// Capacity declarations one header can hold.
const MAX_NEEDS: usize = 16;
pub(crate) const CRC32: crc::Crc<u32> = crc::Crc::<u32>::new(&crc::CRC_32_ISO_HDLC);

/// CRC-32 (ISO-HDLC, as zlib) of `bytes`.
pub fn crc32(bytes: &[u8]) -> u32 {
    CRC32.checksum(bytes)
}

/// One capacity the tables need, as declared in the header.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Need {
    pub id: u8,
    pub value: u32,
}

/// Where a section's body lies.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct SectionEntry {
    pub id: u8,
    pub offset: u32,
    pub len: u32,
}

#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
struct Header {
    needs: Vec<Need, MAX_NEEDS>,
    sections: Vec<SectionEntry, MAX_SECTIONS>,
}

/// A header too big for this core's lists, said as such: a header that decodes with
/// roomier lists names the list and its limit instead of "malformed".
fn over_capacity(header_bytes: &[u8]) -> Option<DecodeError> {
    #[derive(Deserialize)]
    struct Loose {
        needs: Vec<Need, 64>,
        sections: Vec<SectionEntry, 64>,
    }
    let (loose, _) = postcard::take_from_bytes::<Loose>(header_bytes).ok()?;
    let cap = |field, value: usize, capacity: usize| {
        DecodeError::new(
            Section::Header,
            field,
            K::ExceedsCapacity {
                value: value as u64,
                capacity: capacity as u64,
            },
        )
    };
    if loose.sections.len() > MAX_SECTIONS {
        return Some(cap("sections", loose.sections.len(), MAX_SECTIONS));
    }
    if loose.needs.len() > MAX_NEEDS {
        return Some(cap("needs", loose.needs.len(), MAX_NEEDS));
    }
    None
}

/// A checked tables file: CRC verified, header decoded, section bounds validated.
#[derive(Debug, Clone)]
pub struct Container<'a> {
    needs: Vec<Need, MAX_NEEDS>,
    sections: Vec<(Section, &'a [u8]), MAX_SECTIONS>,
    total_len: usize,
}

impl<'a> Container<'a> {
    /// Checks magic, version, length, CRC, header and section bounds.
    pub fn decode(bytes: &'a [u8]) -> Result<Self, DecodeError> {
        let h = |field, kind| DecodeError::new(Section::Header, field, kind);
        if bytes.len() > MAX_TABLES_BYTES {
            return Err(h(
                "file",
                K::ExceedsCapacity {
                    value: bytes.len() as u64,
                    capacity: MAX_TABLES_BYTES as u64,
                },
            ));
        }
        let min = PREAMBLE_LEN + CRC_LEN;
        if bytes.len() < min {
            return Err(h(
                "file",
                K::Truncated {
                    needed: min as u64,
                    available: bytes.len() as u64,
                },
            ));
        }
        if bytes.get(..4) != Some(&MAGIC[..]) {
            return Err(h("magic", K::BadMagic));
        }
        let (payload, crc_bytes) = bytes.split_at(bytes.len() - CRC_LEN);
        let mut r = Reader::new(Section::Header, crc_bytes);
        let stored: u32 = r.scalar("crc32")?;
        let computed = crc32(payload);
        if stored != computed {
            return Err(h("crc32", K::CrcMismatch { stored, computed }));
        }
        let mut r = Reader::new(Section::Header, payload);
        r.bytes("magic", 4)?;
        let version: u16 = r.scalar("version")?;
        if version != FORMAT_VERSION {
            return Err(h(
                "version",
                K::UnsupportedVersion {
                    found: version,
                    supported: FORMAT_VERSION,
                },
            ));
        }
        let header_len: u32 = r.scalar("header_len")?;
        let header_bytes = r.bytes("header", header_len as usize)?;
        let mut hr = Reader::new(Section::Header, header_bytes);
        let header: Header = match hr.postcard("header") {
            Ok(h) => h,
            Err(e) => return Err(over_capacity(header_bytes).unwrap_or(e)),
        };
        hr.finish()?;
        let body_len = r.remaining();
        let body = r.bytes("body", body_len)?;

        for (i, need) in header.needs.iter().enumerate() {
            let cap = Capacity::from_id(need.id)
                .filter(|c| Capacity::HEADER.contains(c))
                .ok_or(
                    h(
                        "needs.id",
                        K::OutOfRange {
                            value: need.id as i64,
                            min: 1,
                            max: 4,
                        },
                    )
                    .at(i),
                )?;
            if need.value as usize > LARGE.limit(cap) {
                return Err(h(
                    cap.name(),
                    K::ExceedsCapacity {
                        value: need.value as u64,
                        capacity: LARGE.limit(cap) as u64,
                    },
                ));
            }
        }

        let mut sections: Vec<(Section, &'a [u8]), MAX_SECTIONS> = Vec::new();
        for (i, e) in header.sections.iter().enumerate() {
            let sec = match Section::from_id(e.id) {
                Some(s) if s != Section::Header => s,
                _ => return Err(h("sections.id", K::UnknownSection { id: e.id }).at(i)),
            };
            if sections.iter().any(|(s, _)| *s == sec) {
                return Err(DecodeError::new(sec, "(section)", K::DuplicateSection));
            }
            let start = e.offset as usize;
            let end = start.checked_add(e.len as usize);
            let slice = end.and_then(|end| body.get(start..end)).ok_or(
                h(
                    "sections.len",
                    K::OutOfRange {
                        value: start as i64 + e.len as i64,
                        min: 0,
                        max: body.len() as i64,
                    },
                )
                .at(i),
            )?;
            // Sections tile the body in order: no gaps, no overlaps, nothing unaccounted.
            let expected_start: usize =
                header.sections.iter().take(i).map(|p| p.len as usize).sum();
            if start != expected_start {
                return Err(h(
                    "sections.offset",
                    K::OutOfRange {
                        value: start as i64,
                        min: expected_start as i64,
                        max: expected_start as i64,
                    },
                )
                .at(i));
            }
            sections
                .push((sec, slice))
                .map_err(|_| h("sections", K::Malformed))?;
        }
        let covered: usize = sections.iter().map(|(_, b)| b.len()).sum();
        if covered != body.len() {
            return Err(h(
                "body",
                K::TrailingBytes {
                    count: (body.len() - covered) as u64,
                },
            ));
        }
        Ok(Container {
            needs: header.needs,
            sections,
            total_len: bytes.len(),
        })
    }

    /// The body of `section`, if present.
    pub fn section(&self, section: Section) -> Option<&'a [u8]> {
        self.sections
            .iter()
            .find(|(s, _)| *s == section)
            .map(|(_, b)| *b)
    }

    /// The body of `section`, or a `MissingSection` error.
    pub fn require(&self, section: Section) -> Result<&'a [u8], DecodeError> {
        self.section(section)
            .ok_or(DecodeError::new(section, "(section)", K::MissingSection))
    }

    /// Sections in file order with their body sizes.
    pub fn sections(&self) -> impl Iterator<Item = (Section, usize)> + '_ {
        self.sections.iter().map(|(s, b)| (*s, b.len()))
    }

    /// The capacities the tables declare they need.
    pub fn needs(&self) -> impl Iterator<Item = (Capacity, u32)> + '_ {
        self.needs
            .iter()
            .filter_map(|n| Capacity::from_id(n.id).map(|c| (c, n.value)))
    }

    pub fn total_len(&self) -> usize {
        self.total_len
    }

    /// Checks that a decoded count agrees with the header's declared need.
    pub fn check_need(
        &self,
        cap: Capacity,
        actual: usize,
        section: Section,
    ) -> Result<(), DecodeError> {
        match self.needs.iter().find(|n| n.id == cap.id()) {
            Some(n) if n.value as usize >= actual => Ok(()),
            Some(_) => Err(DecodeError::new(section, cap.name(), K::Inconsistent)),
            None => Err(DecodeError::new(
                Section::Header,
                cap.name(),
                K::MissingSection,
            )),
        }
    }
}

/// The mission automaton a tables file carries: one DFA (`dfa` section), or the
/// parts of a composite (`composite` section), kept as its validated bytes so the
/// tables stay `Copy`; [`MissionAutomaton::composite`] decodes the view again.
#[derive(Debug, Clone, Copy)]
pub enum MissionAutomaton<'a> {
    Dfa(Dfa<'a>),
    Composite(&'a [u8]),
}

/// What a composite needs of the DFA capacities: the largest part's states and
/// letters, and the parts' transitions together.
fn composite_needs(c: &Composite<'_>) -> (usize, usize, usize) {
    (0..c.num_parts())
        .filter_map(|i| c.part(i))
        .fold((0, 0, 0), |(s, l, t), (_, d)| {
            (
                s.max(d.num_states()),
                l.max(d.num_letters()),
                t + d.num_states() * d.num_letters(),
            )
        })
}

impl<'a> MissionAutomaton<'a> {
    /// The single DFA, if that is what the tables carry.
    pub fn dfa(&self) -> Option<&Dfa<'a>> {
        match self {
            MissionAutomaton::Dfa(d) => Some(d),
            MissionAutomaton::Composite(_) => None,
        }
    }

    /// The composite, if that is what the tables carry (validated on decode).
    pub fn composite(&self) -> Option<Composite<'a>> {
        match *self {
            MissionAutomaton::Dfa(_) => None,
            MissionAutomaton::Composite(b) => Composite::decode(b).ok(),
        }
    }

    /// The automaton as a trace is tracked in it ([`MissionAut`]).
    pub fn tracked(&self) -> Option<MissionAut<'a>> {
        match self {
            MissionAutomaton::Dfa(d) => Some(MissionAut::Dfa(*d)),
            MissionAutomaton::Composite(_) => self.composite().map(MissionAut::Composite),
        }
    }

    /// The section it came in.
    pub fn section(&self) -> Section {
        match self {
            MissionAutomaton::Dfa(_) => Section::Dfa,
            MissionAutomaton::Composite(_) => Section::Composite,
        }
    }

    pub fn num_props(&self) -> usize {
        match self {
            MissionAutomaton::Dfa(d) => d.num_props(),
            MissionAutomaton::Composite(_) => self.composite().map_or(0, |c| c.num_props()),
        }
    }

    /// (states, letters, transitions) as the DFA capacities count them.
    pub fn dfa_needs(&self) -> (usize, usize, usize) {
        match self {
            MissionAutomaton::Dfa(d) => (
                d.num_states(),
                d.num_letters(),
                d.num_states().saturating_mul(d.num_letters()),
            ),
            MissionAutomaton::Composite(_) => {
                self.composite().map_or((0, 0, 0), |c| composite_needs(&c))
            }
        }
    }
}

/// A tables file with its automaton decoded; other sections are decoded on demand.
#[derive(Debug, Clone)]
pub struct Tables<'a> {
    pub container: Container<'a>,
    pub automaton: MissionAutomaton<'a>,
}

impl<'a> Tables<'a> {
    /// Decodes the container and the automaton section (exactly one of `dfa` and
    /// `composite`), checking it against the capacities the header declares.
    pub fn decode(bytes: &'a [u8]) -> Result<Self, DecodeError> {
        let container = Container::decode(bytes)?;
        let (automaton, props, (states, letters, transitions)) = match (
            container.section(Section::Dfa),
            container.section(Section::Composite),
        ) {
            (Some(_), Some(_)) => {
                return Err(DecodeError::new(
                    Section::Composite,
                    "(section)",
                    K::Inconsistent,
                ));
            }
            (None, Some(b)) => {
                let c = Composite::decode(b)?;
                let n = composite_needs(&c);
                (MissionAutomaton::Composite(b), c.num_props(), n)
            }
            (_, None) => {
                let dfa = Dfa::decode(container.require(Section::Dfa)?)?;
                let n = (
                    dfa.num_states(),
                    dfa.num_letters(),
                    dfa.num_states() * dfa.num_letters(),
                );
                (MissionAutomaton::Dfa(dfa), dfa.num_props(), n)
            }
        };
        let sec = automaton.section();
        container.check_need(Capacity::DfaStates, states, sec)?;
        container.check_need(Capacity::Letters, letters, sec)?;
        container.check_need(Capacity::Props, props, sec)?;
        container.check_need(Capacity::DfaTransitions, transitions, sec)?;
        Ok(Tables {
            container,
            automaton,
        })
    }

    /// The single DFA, if that is what the tables carry.
    pub fn dfa(&self) -> Option<&Dfa<'a>> {
        self.automaton.dfa()
    }

    /// Decodes every other section and checks that they fit together.
    pub fn mission(&self) -> Result<MissionTables<'a>, DecodeError> {
        let c = &self.container;
        let world = World::decode(c.require(Section::World)?)?;
        let decomposition = Decomposition::decode(c.require(Section::Decomposition)?)?;
        let vehicle = VehicleParams::decode(c.require(Section::Vehicle)?)?;
        let planner = PlannerSettings::decode(c.require(Section::Planner)?)?;
        let automaton = self.automaton;
        let composite = automaton.composite();
        if world.num_areas() != automaton.num_props() {
            return Err(DecodeError::new(Section::World, "areas", K::Inconsistent));
        }
        let knows = |label| match (&automaton, &composite) {
            (MissionAutomaton::Dfa(d), _) => d.letter_index(label).is_some(),
            (MissionAutomaton::Composite(_), Some(c)) => c.knows(label),
            (MissionAutomaton::Composite(_), None) => false,
        };
        // Every region label must be a letter the automaton was compiled for, so that
        // stepping on a region's label can never fail on the vehicle.
        for r in 0..decomposition.num_regions() {
            let label = decomposition
                .label(r as u16)
                .ok_or(DecodeError::new(Section::Decomposition, "labels", K::Malformed).at(r))?;
            if !knows(label) {
                return Err(
                    DecodeError::new(Section::Decomposition, "labels", K::Inconsistent).at(r),
                );
            }
        }
        Ok(MissionTables {
            automaton,
            world,
            decomposition,
            vehicle,
            planner,
        })
    }
}

/// Everything the planner needs, decoded, validated and cross-checked.
#[derive(Debug, Clone, Copy)]
pub struct MissionTables<'a> {
    pub automaton: MissionAutomaton<'a>,
    pub world: World<'a>,
    pub decomposition: Decomposition<'a>,
    pub vehicle: VehicleParams,
    pub planner: PlannerSettings,
}

impl<'a> MissionTables<'a> {
    /// Decodes and cross-checks a whole mission tables file, as the vehicle does on
    /// upload.
    pub fn decode(bytes: &'a [u8]) -> Result<Self, DecodeError> {
        Tables::decode(bytes)?.mission()
    }

    /// The single DFA, if that is what the tables carry.
    pub fn dfa(&self) -> Option<&Dfa<'a>> {
        self.automaton.dfa()
    }

    /// What these tables need of each capacity known from the tables alone
    /// (`tables_len`: the file's length), in [`Capacity::ALL`] order. The layer states
    /// need the DFA's components, which the planner measures when it builds the
    /// heuristic (and the host before upload).
    pub fn needs(&self, tables_len: usize) -> [(Capacity, usize); 13] {
        let w = &self.world;
        let dec = &self.decomposition;
        let (states, letters, transitions) = self.automaton.dfa_needs();
        let abstract_states = match self.automaton.composite() {
            // The tour guide's distances live in the abstraction's buffer.
            Some(c) => crate::planner::tour_guide::guide_sizes(&c, dec.num_regions()).0,
            None => states.saturating_mul(dec.num_regions()),
        };
        let (nx, ny, ..) = w.seafloor_grid();
        let g = dec.grid();
        [
            (Capacity::Props, self.automaton.num_props()),
            (Capacity::DfaStates, states),
            (Capacity::Letters, letters),
            (Capacity::DfaTransitions, transitions),
            (Capacity::Regions, dec.num_regions()),
            (Capacity::RegionEdges, dec.num_edges()),
            (Capacity::RegionGridCells, g.nx as usize * g.ny as usize),
            (Capacity::SeafloorCells, nx as usize * ny as usize),
            (Capacity::CurrentSamples, w.current_samples()),
            (Capacity::Obstacles, w.num_obstacles()),
            (Capacity::Areas, w.num_areas()),
            (Capacity::AbstractStates, abstract_states),
            (Capacity::TablesBytes, tables_len),
        ]
    }

    /// `Err` naming the first capacity these tables (`tables_len` bytes) need more of
    /// than `profile` holds, with the profile's limit: what the vehicle answers an
    /// upload that does not fit it.
    pub fn check_profile(&self, tables_len: usize, profile: &Profile) -> Result<(), DecodeError> {
        match profile.check(self.needs(tables_len)) {
            Ok(()) => Ok(()),
            Err(e) => Err(DecodeError::new(
                e.capacity.section(),
                e.capacity.name(),
                K::ExceedsCapacity {
                    value: e.need as u64,
                    capacity: e.limit as u64,
                },
            )),
        }
    }
}

/// A sink that feeds the CRC as bytes pass through.
struct CrcSink<'s, S: Sink + ?Sized> {
    inner: &'s mut S,
    digest: crc::Digest<'static, u32>,
}

impl<S: Sink + ?Sized> Sink for CrcSink<'_, S> {
    fn put(&mut self, bytes: &[u8]) -> Result<(), Full> {
        self.digest.update(bytes);
        self.inner.put(bytes)
    }
}

/// Writes a tables file: `needs` declared in the header, then `sections` in order.
pub fn emit<S: Sink + ?Sized>(
    sink: &mut S,
    needs: &[(Capacity, u32)],
    sections: &[(Section, &[u8])],
) -> Result<(), Full> {
    let mut header = Header {
        needs: Vec::new(),
        sections: Vec::new(),
    };
    for (c, v) in needs {
        header
            .needs
            .push(Need {
                id: c.id(),
                value: *v,
            })
            .map_err(|_| Full)?;
    }
    let mut offset = 0u32;
    for (s, b) in sections {
        let len = u32::try_from(b.len()).map_err(|_| Full)?;
        header
            .sections
            .push(SectionEntry {
                id: s.id(),
                offset,
                len,
            })
            .map_err(|_| Full)?;
        offset = offset.checked_add(len).ok_or(Full)?;
    }
    let mut hbuf = [0u8; 512];
    let hbytes = postcard::to_slice(&header, &mut hbuf).map_err(|_| Full)?;
    let hlen = u32::try_from(hbytes.len()).map_err(|_| Full)?;
    let mut c = CrcSink {
        inner: sink,
        digest: CRC32.digest(),
    };
    c.put(&MAGIC)?;
    c.scalar(FORMAT_VERSION)?;
    c.scalar(hlen)?;
    c.put(hbytes)?;
    for (_, b) in sections {
        c.put(b)?;
    }
    let crc = c.digest.finalize();
    c.inner.scalar(crc)
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;
    use crate::le::SliceSink;

    fn tiny() -> ([u8; 128], usize) {
        let mut buf = [0u8; 128];
        let mut s = SliceSink::new(&mut buf);
        emit(
            &mut s,
            &[(Capacity::Props, 1)],
            &[(Section::World, b"abc"), (Section::Vehicle, b"de")],
        )
        .unwrap();
        let n = s.len;
        (buf, n)
    }

    #[test]
    fn container_round_trips() {
        let (buf, n) = tiny();
        let c = Container::decode(&buf[..n]).unwrap();
        assert_eq!(c.section(Section::World), Some(&b"abc"[..]));
        assert_eq!(c.section(Section::Vehicle), Some(&b"de"[..]));
        assert_eq!(c.section(Section::Dfa), None);
    }

    #[test]
    fn every_single_byte_corruption_is_rejected() {
        let (buf, n) = tiny();
        for i in 0..n {
            for flip in [0x01u8, 0x80, 0xff] {
                let mut b = buf;
                b[i] ^= flip;
                assert!(
                    Container::decode(&b[..n]).is_err(),
                    "byte {i} ^ {flip:#x} accepted"
                );
            }
        }
        for cut in 0..n {
            assert!(Container::decode(&buf[..cut]).is_err());
        }
    }

    #[test]
    fn structural_errors_survive_a_recomputed_crc() {
        let (mut buf, n) = tiny();
        // Bump the version and fix up the CRC: the version check must catch it.
        buf[4] = 9;
        let crc = crc32(&buf[..n - 4]);
        buf[n - 4..n].copy_from_slice(&crc.to_le_bytes());
        let e = Container::decode(&buf[..n]).unwrap_err();
        assert_eq!(e.field, "version");
    }

    /// `F a & F b` as a composite section body.
    fn composite_body() -> std::vec::Vec<u8> {
        use crate::composite::CompositeParts;
        use crate::dfa::{DfaParts, FLAG_ACCEPTING};
        use crate::le::CountingSink;
        const NAMES: [&str; 2] = ["a", "b"];
        const LETTERS: [[u64; 2]; 2] = [[0, 1], [0, 2]];
        let part = |i: usize| DfaParts {
            initial: 0,
            names: &NAMES,
            letters: &LETTERS[i],
            flags: &[0, FLAG_ACCEPTING],
            distance: &[1, 0],
            next: &[0, 1, 1, 1],
        };
        let parts = [(1u64, part(0)), (2u64, part(1))];
        let mut count = CountingSink::default();
        CompositeParts { parts: &parts }.emit(&mut count).unwrap();
        let mut out = std::vec![0u8; count.len];
        CompositeParts { parts: &parts }
            .emit(&mut SliceSink::new(&mut out))
            .unwrap();
        out
    }

    fn with_sections(
        needs: &[(Capacity, u32)],
        sections: &[(Section, &[u8])],
    ) -> std::vec::Vec<u8> {
        let mut buf = std::vec![0u8; 4096];
        let mut s = SliceSink::new(&mut buf);
        emit(&mut s, needs, sections).unwrap();
        let n = s.len;
        buf.truncate(n);
        buf
    }

    const NEEDS: [(Capacity, u32); 4] = [
        (Capacity::Props, 2),
        (Capacity::DfaStates, 2),
        (Capacity::Letters, 2),
        (Capacity::DfaTransitions, 8),
    ];

    #[test]
    fn a_composite_section_is_the_tables_automaton() {
        let body = composite_body();
        let bytes = with_sections(&NEEDS, &[(Section::Composite, &body)]);
        let t = Tables::decode(&bytes).unwrap();
        assert!(t.dfa().is_none());
        let c = t.automaton.composite().unwrap();
        assert_eq!((c.num_parts(), c.num_props()), (2, 2));
        assert_eq!(t.automaton.dfa_needs(), (2, 2, 8));
        // A header that declares less than the parts need names the composite section.
        let small = [(Capacity::DfaTransitions, 4), NEEDS[0], NEEDS[1], NEEDS[2]];
        let bytes = with_sections(&small, &[(Section::Composite, &body)]);
        let e = Tables::decode(&bytes).unwrap_err();
        assert_eq!(
            (e.section, e.field),
            (Section::Composite, "dfa_transitions")
        );
    }

    #[test]
    fn a_dfa_and_a_composite_together_are_refused() {
        let body = composite_body();
        let bytes = with_sections(
            &NEEDS,
            &[(Section::Dfa, &body), (Section::Composite, &body)],
        );
        let e = Tables::decode(&bytes).unwrap_err();
        assert_eq!((e.section, e.kind), (Section::Composite, K::Inconsistent));
    }

    #[test]
    fn a_corrupted_part_is_named() {
        let mut body = composite_body();
        // Part 1's initial state (past part 0: num_parts, props, len, body) out of range.
        let part0_len = u32::from_le_bytes(body[9..13].try_into().unwrap()) as usize;
        let part1 = 1 + 8 + 4 + part0_len + 8 + 4;
        let c = Composite::decode(&body).unwrap();
        drop(c);
        // The DFA body starts with num_props u8, num_states u16, num_letters u16, initial u16.
        body[part1 + 5] = 0x7f;
        let bytes = with_sections(&NEEDS, &[(Section::Composite, &body)]);
        let e = Tables::decode(&bytes).unwrap_err();
        assert_eq!(e.section, Section::Composite);
        assert_eq!(e.index, Some(1), "{e:?}");
    }

    #[test]
    fn a_file_of_the_previous_format_is_refused_by_its_version() {
        let (mut buf, n) = tiny();
        buf[4..6].copy_from_slice(&7u16.to_le_bytes());
        let crc = crc32(&buf[..n - 4]);
        buf[n - 4..n].copy_from_slice(&crc.to_le_bytes());
        let e = Container::decode(&buf[..n]).unwrap_err();
        assert_eq!(
            e.kind,
            K::UnsupportedVersion {
                found: 7,
                supported: 8
            }
        );
        use std::string::ToString;
        assert!(e.to_string().contains('7'), "{e}");
    }
}
