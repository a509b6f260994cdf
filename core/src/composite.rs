//! The mission automaton as a product kept implicit: one small DFA per part of a
//! spec whose conjuncts fall into groups over disjoint propositions, stepped together
//! on one label. `F a1 & ... & F a30` is 30 DFAs of 2 states, not one of 2^30.
//!
//! A state is a [`Tuple`]: each part's state index packed into the fewest bits it
//! needs, the parts side by side in one `u64`. The product accepts when every part
//! accepts; since a part's truth depends only on its own propositions, this reads
//! every trace as the single DFA of the whole spec would. It is dead when any part is
//! dead, which is sound but not complete: the world's alphabet can couple parts (no
//! label holds both `a` and `c`, so `F a & (b R c)` cannot be met) while each part
//! alone can still accept. The planner's heuristic, infinite there, catches those.
//!
//! Section layout: `num_parts: u8`, then per part `props: u64` (the part's
//! propositions as label bits), `len: u32` and `len` bytes of a DFA section body (see
//! [`crate::dfa`]) whose letters are the world's labels restricted to `props`. Every
//! part names the same propositions, in the same order.

use heapless::Vec;

use crate::capacity::MAX_PARTS;
use crate::dfa::{Dfa, DfaParts, Label, StateId, StepError};
use crate::error::{DecodeError, DecodeErrorKind as K, Section};
use crate::le::{CountingSink, Full, Reader, Sink, SinkExt};

/// A product state: part `i`'s state in bits `shift_i .. shift_i + width_i`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Tuple(pub u64);

/// One part of the product.
#[derive(Debug, Clone, Copy)]
struct Part<'a> {
    props: Label,
    shift: u8,
    width: u8,
    dfa: Dfa<'a>,
}

impl Part<'_> {
    fn state(&self, t: Tuple) -> StateId {
        let mask = if self.width == 0 {
            0
        } else {
            u64::MAX >> (64 - u32::from(self.width))
        };
        ((t.0 >> self.shift) & mask) as StateId
    }
}

/// A validated compositional automaton.
#[derive(Debug, Clone)]
pub struct Composite<'a> {
    parts: Vec<Part<'a>, MAX_PARTS>,
    initial: Tuple,
}

/// Bits needed for state indices `0..n`.
fn width_for(n: usize) -> u8 {
    (usize::BITS - n.saturating_sub(1).leading_zeros()) as u8
}

/// A part's DFA error, said as the part's: the field prefixed with `parts.`, the
/// index the part's (the element inside the part is not kept).
fn in_part(e: DecodeError, part: usize) -> DecodeError {
    let field = match e.field {
        "num_props" => "parts.num_props",
        "num_states" => "parts.num_states",
        "num_letters" => "parts.num_letters",
        "initial" => "parts.initial",
        "names" => "parts.names",
        "letters" => "parts.letters",
        "flags" => "parts.flags",
        "distance" => "parts.distance",
        "next" => "parts.next",
        _ => "parts",
    };
    DecodeError::new(Section::Composite, field, e.kind).at(part)
}

impl<'a> Composite<'a> {
    /// Decodes and validates a composite section body.
    pub fn decode(body: &'a [u8]) -> Result<Self, DecodeError> {
        let mut r = Reader::new(Section::Composite, body);
        let num_parts: u8 = r.scalar("num_parts")?;
        if num_parts == 0 || num_parts as usize > MAX_PARTS {
            return Err(r.err(
                "num_parts",
                K::OutOfRange {
                    value: num_parts as i64,
                    min: 1,
                    max: MAX_PARTS as i64,
                },
            ));
        }
        let mut parts: Vec<Part<'a>, MAX_PARTS> = Vec::new();
        let (mut used_props, mut shift, mut initial) = (0u64, 0u32, 0u64);
        let mut names: Option<(usize, &'a [u8])> = None;
        for i in 0..num_parts as usize {
            let props: u64 = r.scalar("parts.props").map_err(|e| e.at(i))?;
            let len: u32 = r.scalar("parts.len").map_err(|e| e.at(i))?;
            let part_body = r.bytes("parts.len", len as usize).map_err(|e| e.at(i))?;
            let dfa = Dfa::decode(part_body).map_err(|e| in_part(e, i))?;
            let part_err =
                |field| DecodeError::new(Section::Composite, field, K::Inconsistent).at(i);
            match names {
                None => names = Some((dfa.num_props(), dfa.names_bytes())),
                Some(n) if n == (dfa.num_props(), dfa.names_bytes()) => {}
                Some(_) => return Err(part_err("parts.names")),
            }
            let prop_mask = match dfa.num_props() {
                n if n >= 64 => u64::MAX,
                n => (1u64 << n) - 1,
            };
            if props & !prop_mask != 0 || props & used_props != 0 {
                return Err(part_err("parts.props"));
            }
            used_props |= props;
            if (0..dfa.num_letters()).any(|l| dfa.letter(l).is_none_or(|lab| lab & !props != 0)) {
                return Err(part_err("parts.letters"));
            }
            let width = width_for(dfa.num_states());
            if shift + u32::from(width) > 64 {
                return Err(DecodeError::new(
                    Section::Composite,
                    "parts.num_states",
                    K::ExceedsCapacity {
                        value: u64::from(shift + u32::from(width)),
                        capacity: 64,
                    },
                )
                .at(i));
            }
            initial |= u64::from(dfa.initial()).checked_shl(shift).unwrap_or(0);
            let part = Part {
                props,
                shift: shift as u8,
                width,
                dfa,
            };
            shift += u32::from(width);
            parts
                .push(part)
                .map_err(|_| r.err("num_parts", K::Malformed))?;
        }
        r.finish()?;
        Ok(Composite {
            parts,
            initial: Tuple(initial),
        })
    }

    pub fn num_parts(&self) -> usize {
        self.parts.len()
    }

    /// Part `i`'s DFA and its propositions.
    pub fn part(&self, i: usize) -> Option<(Label, &Dfa<'a>)> {
        self.parts.get(i).map(|p| (p.props, &p.dfa))
    }

    /// The propositions every part names.
    pub fn num_props(&self) -> usize {
        self.parts.first().map_or(0, |p| p.dfa.num_props())
    }

    pub fn prop_name(&self, i: usize) -> Option<&'a str> {
        self.parts.first().and_then(|p| p.dfa.prop_name(i))
    }

    /// Bits a tuple uses.
    pub fn tuple_bits(&self) -> u32 {
        self.parts.iter().map(|p| u32::from(p.width)).sum()
    }

    pub fn initial(&self) -> Tuple {
        self.initial
    }

    /// The same parts rooted at `initial`: a re-plan searches from the tuple the
    /// vehicle is in. `None` when `initial` is not a state.
    pub fn with_initial(&self, initial: Tuple) -> Option<Self> {
        self.is_state(initial).then(|| Composite {
            parts: self.parts.clone(),
            initial,
        })
    }

    /// The tuple of every part's absorbing accepting state
    /// ([`Dfa::absorbing_accepting`]): rooted there, a search plans only the way to
    /// the recovery point. `None` when a part has none.
    pub fn absorbing_accepting(&self) -> Option<Tuple> {
        self.parts
            .iter()
            .try_fold(0u64, |acc, p| {
                let z = p.dfa.absorbing_accepting()?;
                Some(acc | u64::from(z).checked_shl(u32::from(p.shift)).unwrap_or(0))
            })
            .map(Tuple)
    }

    /// Part `i`'s place in a tuple: its shift and width in bits.
    pub fn layout(&self, i: usize) -> Option<(u8, u8)> {
        self.parts.get(i).map(|p| (p.shift, p.width))
    }

    /// Part `i`'s state in `t`.
    pub fn state_of(&self, t: Tuple, i: usize) -> Option<StateId> {
        self.parts.get(i).map(|p| p.state(t))
    }

    /// The successor of `t` on `label`: every part steps on the label restricted to
    /// its propositions.
    pub fn step(&self, t: Tuple, label: Label) -> Result<Tuple, StepError> {
        let mut out = 0u64;
        for p in &self.parts {
            let z = p.state(t);
            let l = p
                .dfa
                .letter_index(label & p.props)
                .ok_or(StepError::UnknownLetter(label))?;
            let next = p.dfa.step_letter(z, l).ok_or(StepError::BadState(z))?;
            out |= u64::from(next).checked_shl(u32::from(p.shift)).unwrap_or(0);
        }
        Ok(Tuple(out))
    }

    /// Whether every part knows `label`'s restriction to its propositions, so that
    /// [`Self::step`] cannot fail on it.
    pub fn knows(&self, label: Label) -> bool {
        self.parts
            .iter()
            .all(|p| p.dfa.letter_index(label & p.props).is_some())
    }

    /// Whether `t` names a state in every part.
    pub fn is_state(&self, t: Tuple) -> bool {
        let used = self.tuple_bits();
        let beyond = if used >= 64 { 0 } else { t.0 >> used };
        beyond == 0
            && self
                .parts
                .iter()
                .all(|p| (p.state(t) as usize) < p.dfa.num_states())
    }

    pub fn is_accepting(&self, t: Tuple) -> bool {
        self.parts.iter().all(|p| p.dfa.is_accepting(p.state(t)))
    }

    pub fn is_dead(&self, t: Tuple) -> bool {
        self.parts.iter().any(|p| p.dfa.is_dead(p.state(t)))
    }

    /// A lower bound on the letters still to read to acceptance: the parts step
    /// together, so it is the largest part's distance. `None` when dead.
    pub fn distance_bound(&self, t: Tuple) -> Option<u16> {
        self.parts.iter().try_fold(0u16, |acc, p| {
            p.dfa.distance(p.state(t)).map(|d| acc.max(d))
        })
    }

    /// The parts not yet accepting in `t`, as a bit set over part indices.
    pub fn open_parts(&self, t: Tuple) -> u64 {
        self.parts
            .iter()
            .enumerate()
            .filter(|(_, p)| !p.dfa.is_accepting(p.state(t)))
            .fold(0, |acc, (i, _)| acc | 1u64 << i)
    }
}

/// The parts of a composite section, for emitting one: each part's propositions and
/// its DFA over the world's labels restricted to them.
#[derive(Debug, Clone, Copy)]
pub struct CompositeParts<'p> {
    pub parts: &'p [(Label, DfaParts<'p>)],
}

impl CompositeParts<'_> {
    /// Writes the section body.
    pub fn emit<S: Sink + ?Sized>(&self, sink: &mut S) -> Result<(), Full> {
        let n = u8::try_from(self.parts.len()).map_err(|_| Full)?;
        sink.scalar(n)?;
        for (props, dfa) in self.parts {
            let mut count = CountingSink::default();
            dfa.emit(&mut count)?;
            sink.scalar(*props)?;
            sink.scalar(u32::try_from(count.len).map_err(|_| Full)?)?;
            dfa.emit(sink)?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    extern crate std;
    use std::vec::Vec as StdVec;

    use super::*;
    use crate::dfa::{FLAG_ACCEPTING, FLAG_DEAD, UNREACHABLE};

    const NAMES: [&str; 3] = ["a", "b", "k"];

    /// `F a` over letters {0, a}: states 0 (waiting), 1 (done).
    fn eventually(bit: u64) -> DfaParts<'static> {
        let letters: &'static [u64] = std::boxed::Box::leak(std::vec![0, bit].into_boxed_slice());
        DfaParts {
            initial: 0,
            names: &NAMES,
            letters,
            flags: &[0, FLAG_ACCEPTING],
            distance: &[1, 0],
            next: &[0, 1, 1, 1],
        }
    }

    /// `G !k` over {0, k}: states 0 (safe, accepting), 1 (dead).
    fn never_k() -> DfaParts<'static> {
        DfaParts {
            initial: 0,
            names: &NAMES,
            letters: &[0, 0b100],
            flags: &[FLAG_ACCEPTING, FLAG_DEAD],
            distance: &[0, UNREACHABLE],
            next: &[0, 1, 1, 1],
        }
    }

    fn emit(parts: &[(Label, DfaParts<'_>)]) -> StdVec<u8> {
        let mut count = CountingSink::default();
        CompositeParts { parts }.emit(&mut count).unwrap();
        let mut out = std::vec![0u8; count.len];
        CompositeParts { parts }
            .emit(&mut crate::le::SliceSink::new(&mut out))
            .unwrap();
        out
    }

    fn sample() -> StdVec<u8> {
        emit(&[
            (0b001, eventually(1)),
            (0b010, eventually(2)),
            (0b100, never_k()),
        ])
    }

    #[test]
    fn steps_accepts_and_dies_on_the_tuple() {
        let bytes = sample();
        let c = Composite::decode(&bytes).unwrap();
        assert_eq!((c.num_parts(), c.tuple_bits()), (3, 3));
        let t0 = c.initial();
        assert!(!c.is_accepting(t0) && !c.is_dead(t0));
        assert_eq!(c.distance_bound(t0), Some(1));
        assert_eq!(c.open_parts(t0), 0b011);
        let t1 = c.step(t0, 0b001).unwrap();
        assert_eq!(c.state_of(t1, 0), Some(1));
        assert_eq!(c.open_parts(t1), 0b010);
        // a and b at once: both parts advance on one label.
        let both = c.step(t0, 0b011).unwrap();
        assert!(c.is_accepting(both));
        let dead = c.step(both, 0b100).unwrap();
        assert!(c.is_dead(dead) && !c.is_accepting(dead));
        assert_eq!(c.distance_bound(dead), None);
        assert!(c.is_state(dead) && !c.is_state(Tuple(1 << 3)));
        assert!(c.knows(0b111));
    }

    #[test]
    fn rerooted_at_a_tuple_and_the_absorbing_goal() {
        let bytes = sample();
        let c = Composite::decode(&bytes).unwrap();
        let t1 = c.step(c.initial(), 0b001).unwrap();
        let r = c.with_initial(t1).unwrap();
        assert_eq!(r.initial(), t1);
        assert_eq!(r.step(t1, 0b010), c.step(t1, 0b010));
        assert!(c.with_initial(Tuple(1 << 3)).is_none());
        // `G !k` leaves on k: no tuple takes every letter back to itself.
        assert_eq!(c.absorbing_accepting(), None);
        let visits = emit(&[(0b001, eventually(1)), (0b010, eventually(2))]);
        let v = Composite::decode(&visits).unwrap();
        let goal = v.absorbing_accepting().unwrap();
        assert!(v.is_accepting(goal));
        assert!((0..4u64).all(|l| v.step(goal, l) == Ok(goal)));
    }

    #[test]
    fn overlapping_props_are_rejected_naming_the_part() {
        let bytes = emit(&[(0b001, eventually(1)), (0b011, eventually(2))]);
        let e = Composite::decode(&bytes).unwrap_err();
        assert_eq!(
            (e.section, e.field, e.index),
            (Section::Composite, "parts.props", Some(1))
        );
    }

    #[test]
    fn a_letter_outside_the_parts_props_is_rejected() {
        let bytes = emit(&[(0b001, eventually(1)), (0b100, eventually(2))]);
        let e = Composite::decode(&bytes).unwrap_err();
        assert_eq!((e.field, e.index), ("parts.letters", Some(1)));
    }

    #[test]
    fn a_corrupted_part_is_named() {
        let mut bytes = sample();
        // The second part's body starts after num_parts (1) and part 0 (8 + 4 + len).
        let len0 = u32::from_le_bytes(bytes[9..13].try_into().unwrap()) as usize;
        let p1 = 1 + 12 + len0;
        // Its initial state (after props, len, num_props, num_states, num_letters).
        let init = p1 + 12 + 1 + 2 + 2;
        bytes[init] = 9;
        let e = Composite::decode(&bytes).unwrap_err();
        assert_eq!(
            (e.section, e.field, e.index),
            (Section::Composite, "parts.initial", Some(1))
        );
    }

    #[test]
    fn arbitrary_bytes_never_panic() {
        let base = sample();
        let mut x: u32 = 7;
        for _ in 0..20_000 {
            x ^= x << 13;
            x ^= x >> 17;
            x ^= x << 5;
            let mut b = base.clone();
            let i = x as usize % b.len();
            b[i] = (x >> 8) as u8;
            if let Ok(c) = Composite::decode(&b) {
                let mut t = c.initial();
                for l in 0..8u64 {
                    if let Ok(n) = c.step(t, l) {
                        t = n;
                    }
                    let _ = (c.is_accepting(t), c.is_dead(t), c.distance_bound(t));
                }
            }
        }
    }

    #[test]
    fn every_truncation_is_an_error() {
        let bytes = sample();
        for n in 0..bytes.len() {
            assert!(Composite::decode(&bytes[..n]).is_err(), "{n}");
        }
        let mut longer = bytes.clone();
        longer.push(0);
        assert!(Composite::decode(&longer).is_err());
    }
}
