//! The mission automaton as the planner steps it: the single DFA, or a composite
//! ([`crate::composite`]) whose tuples are interned to small ids as the search reaches
//! them.
//!
//! The planner's vertices, classes and plan steps hold a [`StateId`]. Over a single
//! DFA it is the DFA's state; over a composite it is the index of the tuple in an
//! [`Interner`], a fixed table in caller storage filled in the order the search meets
//! tuples. The interner is a view of `Cell`s, so the copies held by the simulation,
//! the heuristic and the verifier share it, and interning during a step needs no
//! `&mut` through them. Only tuples the tree reaches are stored: a coverage mission of
//! 30 areas has 2^30 tuples and its search meets a few thousand.
//!
//! Outside a search (the vehicle tracking its navigated trace, its checkpoint, a
//! re-plan's root) a state is an [`AutState`] of a [`MissionAut`]: the DFA's state, or
//! the packed tuple itself.

use core::cell::Cell;

use crate::capacity::Capacity;
use crate::composite::{Composite, Tuple};
use crate::dfa::{Dfa, Label, StateId, UNREACHABLE};

/// An empty slot of the interner's hash index.
const EMPTY: u16 = u16::MAX;

/// Storage of an [`Interner`], handed in by the caller.
#[derive(Debug)]
pub struct InternerStorage<'s> {
    /// The tuples by id: at most `u16::MAX` are used.
    pub tuples: &'s mut [u64],
    /// The hash index: a power of two, more slots than tuples.
    pub index: &'s mut [u16],
    /// How many tuples are stored.
    pub len: &'s mut u32,
}

/// Tuples interned to [`StateId`]s (see the module docs).
#[derive(Debug, Clone, Copy)]
pub struct Interner<'s> {
    tuples: &'s [Cell<u64>],
    index: &'s [Cell<u16>],
    len: &'s Cell<u32>,
}

/// Why a step of the automaton failed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AutomatonFail {
    /// The label is not a letter of the automaton.
    UnknownLetter,
    /// The interner is full: a new tuple has no id.
    Full,
}

impl<'s> Interner<'s> {
    /// An empty interner over `st` (its index cleared).
    pub fn new(st: InternerStorage<'s>) -> Result<Self, Capacity> {
        let it = Self::resume(st)?;
        for c in it.index {
            c.set(EMPTY);
        }
        it.len.set(0);
        Ok(it)
    }

    /// The interner a previous [`Interner::new`] left in `st`, its tuples kept: the
    /// ids a suspended search holds stay valid.
    pub fn resume(st: InternerStorage<'s>) -> Result<Self, Capacity> {
        let cap = st.tuples.len().min(usize::from(EMPTY));
        let slots = st.index.len();
        if !slots.is_power_of_two() || slots <= cap {
            return Err(Capacity::Tuples);
        }
        let tuples = Cell::from_mut(st.tuples).as_slice_of_cells();
        let tuples = tuples.get(..cap).ok_or(Capacity::Tuples)?;
        Ok(Interner {
            tuples,
            index: Cell::from_mut(st.index).as_slice_of_cells(),
            len: Cell::from_mut(st.len),
        })
    }

    /// How many tuples have ids.
    pub fn len(&self) -> usize {
        (self.len.get() as usize).min(self.tuples.len())
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    pub fn capacity(&self) -> usize {
        self.tuples.len()
    }

    /// The tuple of id `z`.
    pub fn tuple(&self, z: StateId) -> Option<Tuple> {
        (usize::from(z) < self.len())
            .then(|| self.tuples.get(usize::from(z)).map(|c| Tuple(c.get())))
            .flatten()
    }

    /// The id of `t`, given one if it has none yet; `None` when full.
    pub fn intern(&self, t: Tuple) -> Option<StateId> {
        let mask = self.index.len().wrapping_sub(1);
        // Fibonacci hashing spreads the packed bits of neighbouring tuples.
        let mut i = (t.0.wrapping_mul(0x9E37_79B9_7F4A_7C15) >> 32) as usize & mask;
        for _ in 0..self.index.len() {
            let slot = self.index.get(i)?;
            let id = slot.get();
            if id == EMPTY {
                let n = self.len();
                let cell = self.tuples.get(n)?;
                cell.set(t.0);
                self.len.set(n as u32 + 1);
                slot.set(n as u16);
                return Some(n as StateId);
            }
            if self
                .tuples
                .get(usize::from(id))
                .is_some_and(|c| c.get() == t.0)
            {
                return Some(id);
            }
            i = (i + 1) & mask;
        }
        None
    }
}

/// The automaton the planner steps (see the module docs).
#[derive(Debug, Clone, Copy)]
pub enum Automaton<'a> {
    Single(&'a Dfa<'a>),
    Composite(&'a Composite<'a>, Interner<'a>),
}

impl<'a> From<&'a Dfa<'a>> for Automaton<'a> {
    fn from(d: &'a Dfa<'a>) -> Self {
        Automaton::Single(d)
    }
}

impl<'a> Automaton<'a> {
    /// The single DFA, if this is one.
    pub fn dfa(&self) -> Option<&'a Dfa<'a>> {
        match *self {
            Automaton::Single(d) => Some(d),
            Automaton::Composite(..) => None,
        }
    }

    /// The composite and its interner, if this is one.
    pub fn composite(&self) -> Option<(&'a Composite<'a>, Interner<'a>)> {
        match *self {
            Automaton::Single(_) => None,
            Automaton::Composite(c, i) => Some((c, i)),
        }
    }

    /// The id of the state before any letter. A composite's initial tuple gets an id
    /// here (the first, in a fresh interner).
    pub fn initial(&self) -> Result<StateId, AutomatonFail> {
        match *self {
            Automaton::Single(d) => Ok(d.initial()),
            Automaton::Composite(c, i) => i.intern(c.initial()).ok_or(AutomatonFail::Full),
        }
    }

    /// The letter cached with a label: the DFA's letter index; over a composite 0 for
    /// every label every part knows.
    pub fn letter_of(&self, label: Label) -> Option<u16> {
        match *self {
            Automaton::Single(d) => d.letter_index(label).map(|l| l as u16),
            Automaton::Composite(c, _) => c.knows(label).then_some(0),
        }
    }

    /// The successor of `z` on `label`, whose letter ([`Self::letter_of`]) is `letter`.
    pub fn step(&self, z: StateId, label: Label, letter: u16) -> Result<StateId, AutomatonFail> {
        match *self {
            Automaton::Single(d) => d
                .step_letter(z, usize::from(letter))
                .ok_or(AutomatonFail::UnknownLetter),
            Automaton::Composite(c, i) => {
                let t = i.tuple(z).ok_or(AutomatonFail::UnknownLetter)?;
                let next = c.step(t, label).map_err(|_| AutomatonFail::UnknownLetter)?;
                if next == t {
                    return Ok(z);
                }
                i.intern(next).ok_or(AutomatonFail::Full)
            }
        }
    }

    /// [`Self::step`] looking the letter up.
    pub fn step_label(&self, z: StateId, label: Label) -> Result<StateId, AutomatonFail> {
        let l = self.letter_of(label).ok_or(AutomatonFail::UnknownLetter)?;
        self.step(z, label, l)
    }

    pub fn is_accepting(&self, z: StateId) -> bool {
        match *self {
            Automaton::Single(d) => d.is_accepting(z),
            Automaton::Composite(c, i) => i.tuple(z).is_some_and(|t| c.is_accepting(t)),
        }
    }

    /// Dead, or not a state.
    pub fn is_dead(&self, z: StateId) -> bool {
        match *self {
            Automaton::Single(d) => d.is_dead(z),
            Automaton::Composite(c, i) => i.tuple(z).is_none_or(|t| c.is_dead(t)),
        }
    }

    /// States the abstraction must cover: the DFA's, or the interner's capacity.
    pub fn num_states(&self) -> usize {
        match *self {
            Automaton::Single(d) => d.num_states(),
            Automaton::Composite(_, i) => i.capacity(),
        }
    }
}

/// A state of a [`MissionAut`]: the single DFA's state id, or a composite's packed
/// tuple. The vehicle tracks its navigated trace, checkpoints it and roots re-plans
/// in these; only a search interns tuples to small ids, which never leave it.
pub type AutState = u64;

/// The automaton a mission's tables carry.
// Without `alloc` a composite (6.6 KB of part views) is held by value: one per
// mission, one per search's root.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone)]
pub enum MissionAut<'t> {
    Dfa(Dfa<'t>),
    Composite(Composite<'t>),
}

impl<'t> MissionAut<'t> {
    fn dfa_state(z: AutState) -> Option<StateId> {
        StateId::try_from(z).ok()
    }

    pub fn initial(&self) -> AutState {
        match self {
            MissionAut::Dfa(d) => AutState::from(d.initial()),
            MissionAut::Composite(c) => c.initial().0,
        }
    }

    pub fn is_state(&self, z: AutState) -> bool {
        match self {
            MissionAut::Dfa(d) => {
                Self::dfa_state(z).is_some_and(|s| usize::from(s) < d.num_states())
            }
            MissionAut::Composite(c) => c.is_state(Tuple(z)),
        }
    }

    /// The successor of `z` on `label`; `None` when the label is not a letter or `z`
    /// is not a state.
    pub fn step(&self, z: AutState, label: Label) -> Option<AutState> {
        match self {
            MissionAut::Dfa(d) => d.step(Self::dfa_state(z)?, label).ok().map(AutState::from),
            MissionAut::Composite(c) => {
                if !c.is_state(Tuple(z)) {
                    return None;
                }
                c.step(Tuple(z), label).ok().map(|t| t.0)
            }
        }
    }

    pub fn is_accepting(&self, z: AutState) -> bool {
        match self {
            MissionAut::Dfa(d) => Self::dfa_state(z).is_some_and(|s| d.is_accepting(s)),
            MissionAut::Composite(c) => c.is_state(Tuple(z)) && c.is_accepting(Tuple(z)),
        }
    }

    /// Dead, or not a state.
    pub fn is_dead(&self, z: AutState) -> bool {
        match self {
            MissionAut::Dfa(d) => Self::dfa_state(z).is_none_or(|s| d.is_dead(s)),
            MissionAut::Composite(c) => !c.is_state(Tuple(z)) || c.is_dead(Tuple(z)),
        }
    }

    /// How far acceptance is, in letters, for progress: the DFA's distance; over a
    /// composite the parts' distances summed (thirty visits count down from thirty;
    /// parts can advance on one letter together, so it is no bound). [`UNREACHABLE`]
    /// when dead.
    pub fn distance(&self, z: AutState) -> u16 {
        let d = match self {
            MissionAut::Dfa(d) => Self::dfa_state(z).and_then(|s| d.distance(s)),
            MissionAut::Composite(c) if c.is_state(Tuple(z)) => {
                (0..c.num_parts()).try_fold(0u16, |acc, i| {
                    let (_, dfa) = c.part(i)?;
                    let d = dfa.distance(c.state_of(Tuple(z), i)?)?;
                    Some(acc.saturating_add(d).min(UNREACHABLE - 1))
                })
            }
            MissionAut::Composite(_) => None,
        };
        d.unwrap_or(UNREACHABLE)
    }

    /// An accepting state every letter leads back to (see
    /// [`Dfa::absorbing_accepting`]).
    pub fn absorbing_accepting(&self) -> Option<AutState> {
        match self {
            MissionAut::Dfa(d) => d.absorbing_accepting().map(AutState::from),
            MissionAut::Composite(c) => c.absorbing_accepting().map(|t| t.0),
        }
    }

    /// The same automaton rooted at `z`; `None` when `z` is not a state.
    pub fn rooted(&self, z: AutState) -> Option<MissionAut<'t>> {
        match self {
            MissionAut::Dfa(d) => d.with_initial(Self::dfa_state(z)?).map(MissionAut::Dfa),
            MissionAut::Composite(c) => c.with_initial(Tuple(z)).map(MissionAut::Composite),
        }
    }

    /// The propositions the automaton reads (a label's bit `i` is proposition `i`).
    pub fn num_props(&self) -> usize {
        match self {
            MissionAut::Dfa(d) => d.num_props(),
            MissionAut::Composite(c) => c.num_props(),
        }
    }

    pub fn prop_name(&self, i: usize) -> Option<&'t str> {
        match self {
            MissionAut::Dfa(d) => d.prop_name(i),
            MissionAut::Composite(c) => c.prop_name(i),
        }
    }

    /// The single DFA, if this is one.
    pub fn dfa(&self) -> Option<&Dfa<'t>> {
        match self {
            MissionAut::Dfa(d) => Some(d),
            MissionAut::Composite(_) => None,
        }
    }

    /// The core planner's view of a single DFA (a composite's needs an
    /// [`Interner`]).
    pub fn single(&self) -> Option<Automaton<'_>> {
        self.dfa().map(Automaton::Single)
    }
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;
    use crate::composite::CompositeParts;
    use crate::dfa::{DfaParts, FLAG_ACCEPTING};

    #[test]
    fn interning_gives_dense_ids_and_finds_them_again() {
        let mut tuples = [0u64; 100];
        let mut index = [0u16; 128];
        let mut len = 0u32;
        let it = Interner::new(InternerStorage {
            tuples: &mut tuples,
            index: &mut index,
            len: &mut len,
        })
        .unwrap();
        for k in 0..100u64 {
            assert_eq!(it.intern(Tuple(k * 977)), Some(k as u16));
        }
        for k in 0..100u64 {
            assert_eq!(it.intern(Tuple(k * 977)), Some(k as u16));
            assert_eq!(it.tuple(k as u16), Some(Tuple(k * 977)));
        }
        assert_eq!(it.intern(Tuple(5)), None, "full");
        assert_eq!(it.tuple(100), None);
    }

    #[test]
    fn an_index_no_larger_than_the_tuples_is_refused() {
        let mut tuples = [0u64; 64];
        let mut index = [0u16; 64];
        let mut len = 0u32;
        let st = InternerStorage {
            tuples: &mut tuples,
            index: &mut index,
            len: &mut len,
        };
        assert_eq!(Interner::new(st).err(), Some(Capacity::Tuples));
    }

    const AB: [&str; 2] = ["a", "b"];

    fn eventually(letters: &'static [u64]) -> DfaParts<'static> {
        DfaParts {
            initial: 0,
            names: &AB,
            letters,
            flags: &[0, FLAG_ACCEPTING],
            distance: &[1, 0],
            next: &[0, 1, 1, 1],
        }
    }

    #[test]
    fn a_tuple_steps_roots_and_reaches_the_absorbing_goal() {
        let parts = [
            (0b01, eventually(&[0, 0b01])),
            (0b10, eventually(&[0, 0b10])),
        ];
        let mut count = crate::le::CountingSink::default();
        CompositeParts { parts: &parts }.emit(&mut count).unwrap();
        let mut bytes = std::vec![0u8; count.len];
        CompositeParts { parts: &parts }
            .emit(&mut crate::le::SliceSink::new(&mut bytes))
            .unwrap();
        let a = MissionAut::Composite(Composite::decode(&bytes).unwrap());
        let z0 = a.initial();
        assert_eq!(a.distance(z0), 2);
        let z1 = a.step(z0, 0b01).unwrap();
        assert!(!a.is_accepting(z1) && !a.is_dead(z1));
        let r = a.rooted(z1).unwrap();
        assert_eq!(r.initial(), z1);
        let z2 = r.step(z1, 0b10).unwrap();
        assert!(a.is_accepting(z2));
        assert_eq!(a.absorbing_accepting(), Some(z2));
        // Beyond the tuple's bits: no state, so dead, and no step from it.
        assert!(!a.is_state(1 << 2) && a.is_dead(1 << 2) && a.step(1 << 2, 0).is_none());
        assert!(a.rooted(1 << 2).is_none());
    }
}
