//! The mission automaton on the vehicle: a complete, minimal DFA over the world's
//! alphabet, as a dense state x letter table borrowed from the tables file.
//!
//! Section layout: `num_props: u8`, `num_states: u16`, `num_letters: u16`,
//! `initial: u16`, then `num_props` names (u8 length + bytes), `letters: [u64]`
//! strictly increasing (the label bit sets the world allows), `flags: [u8]` per state
//! (bit 0 accepting, bit 1 dead), `distance: [u16]` per state (transitions to
//! acceptance, `u16::MAX` when unreachable), `next: [u16]` row-major by state.

use crate::capacity::{
    Capacity, MAX_DFA_STATES, MAX_DFA_TRANSITIONS, MAX_LETTERS, MAX_NAME_LEN, MAX_PROPS,
};
use crate::error::{DecodeError, DecodeErrorKind as K, Section};
use crate::le::{Full, LeView, Reader, Sink, SinkExt};

/// A DFA state id.
pub type StateId = u16;
/// A label: bit `i` set when the position is inside area `i`.
pub type Label = u64;

pub const FLAG_ACCEPTING: u8 = 1;
pub const FLAG_DEAD: u8 = 2;
/// Distance of a state from which acceptance is unreachable.
pub const UNREACHABLE: u16 = u16::MAX;

/// Why a DFA step could not be taken.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StepError {
    /// The state id is not a state of this DFA.
    BadState(StateId),
    /// The label is not in the alphabet the DFA was compiled for.
    UnknownLetter(Label),
}

/// A validated DFA view.
#[derive(Debug, Clone, Copy)]
pub struct Dfa<'a> {
    num_props: u8,
    num_states: u16,
    initial: u16,
    names: &'a [u8],
    letters: LeView<'a, u64>,
    flags: LeView<'a, u8>,
    distance: LeView<'a, u16>,
    next: LeView<'a, u16>,
}

impl<'a> Dfa<'a> {
    /// Decodes and validates a DFA section body.
    pub fn decode(body: &'a [u8]) -> Result<Self, DecodeError> {
        let mut r = Reader::new(Section::Dfa, body);
        let num_props: u8 = r.scalar("num_props")?;
        if num_props as usize > MAX_PROPS {
            return Err(r.err(
                "num_props",
                K::ExceedsCapacity {
                    value: num_props as u64,
                    capacity: MAX_PROPS as u64,
                },
            ));
        }
        let num_states: u16 = r.scalar("num_states")?;
        if num_states == 0 || num_states as usize > MAX_DFA_STATES {
            return Err(r.err(
                "num_states",
                K::OutOfRange {
                    value: num_states as i64,
                    min: 1,
                    max: MAX_DFA_STATES as i64,
                },
            ));
        }
        let num_letters: u16 = r.scalar("num_letters")?;
        if num_letters == 0 || num_letters as usize > MAX_LETTERS {
            return Err(r.err(
                "num_letters",
                K::OutOfRange {
                    value: num_letters as i64,
                    min: 1,
                    max: MAX_LETTERS as i64,
                },
            ));
        }
        let transitions = num_states as usize * num_letters as usize;
        if transitions > MAX_DFA_TRANSITIONS {
            return Err(r.err(
                "next",
                K::ExceedsCapacity {
                    value: transitions as u64,
                    capacity: MAX_DFA_TRANSITIONS as u64,
                },
            ));
        }
        let initial: u16 = r.scalar("initial")?;
        if initial >= num_states {
            return Err(r.err(
                "initial",
                K::OutOfRange {
                    value: initial as i64,
                    min: 0,
                    max: num_states as i64 - 1,
                },
            ));
        }
        let names_start = body.len() - r.remaining();
        for i in 0..num_props as usize {
            r.name("names", MAX_NAME_LEN).map_err(|e| e.at(i))?;
        }
        let names = body
            .get(names_start..body.len() - r.remaining())
            .unwrap_or(&[]);

        let letters: LeView<'a, u64> = r.array("letters", num_letters as usize, MAX_LETTERS)?;
        let prop_mask = if num_props >= 64 {
            u64::MAX
        } else {
            (1u64 << num_props) - 1
        };
        let mut prev: Option<u64> = None;
        for (i, l) in letters.iter().enumerate() {
            if l & !prop_mask != 0 {
                return Err(r.err("letters", K::Inconsistent).at(i));
            }
            if prev.is_some_and(|p| p >= l) {
                return Err(r.err("letters", K::NotSorted { index: i as u64 }));
            }
            prev = Some(l);
        }
        if letters.get(0) != Some(0) {
            // The empty label (outside every area) always occurs.
            return Err(r.err("letters", K::Inconsistent).at(0));
        }
        let flags: LeView<'a, u8> = r.array("flags", num_states as usize, MAX_DFA_STATES)?;
        if let Some(i) = flags
            .iter()
            .position(|f| f & !(FLAG_ACCEPTING | FLAG_DEAD) != 0 || f == FLAG_ACCEPTING | FLAG_DEAD)
        {
            return Err(r
                .err(
                    "flags",
                    K::OutOfRange {
                        value: flags.get(i).unwrap_or(0) as i64,
                        min: 0,
                        max: 2,
                    },
                )
                .at(i));
        }
        let distance: LeView<'a, u16> = r.array("distance", num_states as usize, MAX_DFA_STATES)?;
        let next: LeView<'a, u16> = r.array("next", transitions, MAX_DFA_TRANSITIONS)?;
        if let Some(i) = next.iter().position(|s| s >= num_states) {
            return Err(r
                .err(
                    "next",
                    K::OutOfRange {
                        value: next.get(i).unwrap_or(0) as i64,
                        min: 0,
                        max: num_states as i64 - 1,
                    },
                )
                .at(i));
        }
        r.finish()?;
        let dfa = Dfa {
            num_props,
            num_states,
            initial,
            names,
            letters,
            flags,
            distance,
            next,
        };
        dfa.check_distances()?;
        Ok(dfa)
    }

    /// The stored distances must be the true BFS distances: 0 exactly at accepting
    /// states, otherwise one more than the best successor, and dead exactly where
    /// acceptance is unreachable.
    fn check_distances(&self) -> Result<(), DecodeError> {
        let err = |field, i: usize| DecodeError::new(Section::Dfa, field, K::Inconsistent).at(i);
        for s in 0..self.num_states as usize {
            let d = self.distance.get(s).ok_or(err("distance", s))?;
            let f = self.flags.get(s).ok_or(err("flags", s))?;
            let accepting = f & FLAG_ACCEPTING != 0;
            let dead = f & FLAG_DEAD != 0;
            let mut best = UNREACHABLE;
            for l in 0..self.num_letters() {
                let t = self
                    .next
                    .get(s * self.num_letters() + l)
                    .ok_or(err("next", s))?;
                let dt = self.distance.get(t as usize).ok_or(err("next", s))?;
                best = best.min(dt.saturating_add(1));
            }
            let expected = if accepting { 0 } else { best };
            if d != expected {
                return Err(err("distance", s));
            }
            if dead != (d == UNREACHABLE) {
                return Err(err("flags", s));
            }
        }
        Ok(())
    }

    pub fn num_states(&self) -> usize {
        self.num_states as usize
    }
    pub fn num_letters(&self) -> usize {
        self.letters.len()
    }
    pub fn num_props(&self) -> usize {
        self.num_props as usize
    }
    pub fn initial(&self) -> StateId {
        self.initial
    }

    /// The same automaton started at `initial` instead (a mid-mission re-plan or its
    /// check starts from the state the vehicle is in); `None` when not a state.
    pub fn with_initial(self, initial: StateId) -> Option<Self> {
        (initial < self.num_states).then_some(Dfa { initial, ..self })
    }

    /// An accepting state every letter leads back to: rooted there, a search plans only
    /// the way to the recovery point (a mission abandoned on endurance). `None` when
    /// there is none.
    pub fn absorbing_accepting(&self) -> Option<StateId> {
        (0..self.num_states as StateId).find(|&z| {
            self.is_accepting(z)
                && (0..self.num_letters()).all(|l| self.step_letter(z, l) == Some(z))
        })
    }

    /// The index of `label` in the compiled alphabet.
    pub fn letter_index(&self, label: Label) -> Option<usize> {
        self.letters.binary_search(label)
    }

    /// The letter at `index`.
    pub fn letter(&self, index: usize) -> Option<Label> {
        self.letters.get(index)
    }

    /// The successor of `state` on `label`.
    pub fn step(&self, state: StateId, label: Label) -> Result<StateId, StepError> {
        let l = self
            .letter_index(label)
            .ok_or(StepError::UnknownLetter(label))?;
        self.step_letter(state, l).ok_or(StepError::BadState(state))
    }

    /// The successor of `state` on the letter with index `letter`.
    #[inline]
    pub fn step_letter(&self, state: StateId, letter: usize) -> Option<StateId> {
        if state >= self.num_states {
            return None;
        }
        self.next.get(
            (state as usize)
                .checked_mul(self.num_letters())?
                .checked_add(letter)?,
        )
    }

    pub fn is_accepting(&self, state: StateId) -> bool {
        self.flags
            .get(state as usize)
            .is_some_and(|f| f & FLAG_ACCEPTING != 0)
    }

    pub fn is_dead(&self, state: StateId) -> bool {
        self.flags
            .get(state as usize)
            .is_some_and(|f| f & FLAG_DEAD != 0)
    }

    /// Fewest transitions from `state` to an accepting state; `None` when unreachable.
    pub fn distance(&self, state: StateId) -> Option<u16> {
        self.distance
            .get(state as usize)
            .filter(|d| *d != UNREACHABLE)
    }

    /// The propositions' names as encoded (length-prefixed), for comparing DFAs.
    pub fn names_bytes(&self) -> &'a [u8] {
        self.names
    }

    /// The name of proposition `i`.
    pub fn prop_name(&self, i: usize) -> Option<&'a str> {
        let mut rest = self.names;
        for _ in 0..i {
            let (n, tail) = rest.split_first()?;
            rest = tail.get(*n as usize..)?;
        }
        let (n, tail) = rest.split_first()?;
        core::str::from_utf8(tail.get(..*n as usize)?).ok()
    }

    /// The index of the proposition called `name`.
    pub fn prop_index(&self, name: &str) -> Option<usize> {
        (0..self.num_props()).find(|&i| self.prop_name(i) == Some(name))
    }
}

/// The parts of a DFA section, for emitting one.
#[derive(Debug, Clone, Copy)]
pub struct DfaParts<'p> {
    pub initial: StateId,
    pub names: &'p [&'p str],
    pub letters: &'p [Label],
    pub flags: &'p [u8],
    pub distance: &'p [u16],
    pub next: &'p [StateId],
}

impl DfaParts<'_> {
    /// Writes the section body.
    pub fn emit<S: Sink + ?Sized>(&self, sink: &mut S) -> Result<(), Full> {
        let np = u8::try_from(self.names.len()).map_err(|_| Full)?;
        let ns = u16::try_from(self.flags.len()).map_err(|_| Full)?;
        let nl = u16::try_from(self.letters.len()).map_err(|_| Full)?;
        sink.scalar(np)?;
        sink.scalar(ns)?;
        sink.scalar(nl)?;
        sink.scalar(self.initial)?;
        for n in self.names {
            sink.name(n)?;
        }
        sink.array(self.letters.iter().copied())?;
        sink.array(self.flags.iter().copied())?;
        sink.array(self.distance.iter().copied())?;
        sink.array(self.next.iter().copied())
    }
}

/// Storage for [`Components::compute`], handed in by the caller: `>=` DFA states each.
#[derive(Debug)]
pub struct ComponentStorage<'s> {
    /// Component id per state.
    pub component: &'s mut [u16],
    /// States grouped by component, components in id order.
    pub order: &'s mut [u16],
    /// Offset of each component's first state in `order` (`>=` states + 1).
    pub start: &'s mut [u16],
    /// Tarjan's scratch: the visit index and low link per state, then the DFS stack.
    pub scratch: &'s mut [u32],
}

impl ComponentStorage<'_> {
    /// The same storage, borrowed again (for one call that takes it by value).
    pub fn reborrow(&mut self) -> ComponentStorage<'_> {
        ComponentStorage {
            component: &mut *self.component,
            order: &mut *self.order,
            start: &mut *self.start,
            scratch: &mut *self.scratch,
        }
    }
}

/// The DFA's strongly connected components, numbered in reverse topological order:
/// every transition goes to the same component or to one with a smaller id. The
/// heuristic is computed one component at a time in id order, each over its states x
/// regions only.
#[derive(Debug)]
pub struct Components<'s> {
    component: &'s [u16],
    order: &'s [u16],
    start: &'s [u16],
    count: usize,
}

/// Marks a state Tarjan's search has not visited.
const UNVISITED: u32 = u32::MAX;

impl<'s> Components<'s> {
    /// Tarjan's algorithm without recursion. `Err(DfaStates)` when the storage is short
    /// of the DFA's states.
    pub fn compute(dfa: &Dfa<'_>, st: ComponentStorage<'s>) -> Result<Self, Capacity> {
        let n = dfa.num_states();
        let nl = dfa.num_letters();
        let ComponentStorage {
            component,
            order,
            start,
            scratch,
        } = st;
        let short = Capacity::DfaStates;
        let component = component.get_mut(..n).ok_or(short)?;
        let order = order.get_mut(..n).ok_or(short)?;
        let start = start.get_mut(..n + 1).ok_or(short)?;
        // index | low | stack of Tarjan | DFS frames (state, next letter): 2 words each.
        let scratch = scratch.get_mut(..5 * n).ok_or(short)?;
        let (index, rest) = scratch.split_at_mut(n);
        let (low, rest) = rest.split_at_mut(n);
        let (stack, frames) = rest.split_at_mut(n);
        index.fill(UNVISITED);
        component.fill(u16::MAX);
        let (mut next_index, mut sp, mut count, mut placed) = (0u32, 0usize, 0usize, 0usize);
        for root in 0..n {
            if get(index, root) != UNVISITED {
                continue;
            }
            // Push `root`: the first frame.
            set(index, root, next_index);
            set(low, root, next_index);
            next_index += 1;
            set(stack, sp, root as u32);
            sp += 1;
            set(frames, 0, root as u32);
            set(frames, 1, 0);
            let mut fp = 1usize;
            while fp > 0 {
                let v = get(frames, 2 * (fp - 1)) as usize;
                let l = get(frames, 2 * (fp - 1) + 1) as usize;
                if l < nl {
                    set(frames, 2 * (fp - 1) + 1, (l + 1) as u32);
                    let Some(w) = dfa.step_letter(v as StateId, l).map(usize::from) else {
                        continue;
                    };
                    if get(index, w) == UNVISITED {
                        set(index, w, next_index);
                        set(low, w, next_index);
                        next_index += 1;
                        set(stack, sp, w as u32);
                        sp += 1;
                        set(frames, 2 * fp, w as u32);
                        set(frames, 2 * fp + 1, 0);
                        fp += 1;
                    } else if component.get(w).copied() == Some(u16::MAX) {
                        // Still on the stack: w's index bounds v's low link.
                        set(low, v, get(low, v).min(get(index, w)));
                    }
                    continue;
                }
                fp -= 1;
                if fp > 0 {
                    let u = get(frames, 2 * (fp - 1)) as usize;
                    set(low, u, get(low, u).min(get(low, v)));
                }
                if get(low, v) == get(index, v) {
                    set16(start, count, placed as u16);
                    while sp > 0 {
                        sp -= 1;
                        let w = get(stack, sp) as usize;
                        set16(component, w, count as u16);
                        set16(order, placed, w as u16);
                        placed += 1;
                        if w == v {
                            break;
                        }
                    }
                    count += 1;
                }
            }
        }
        set16(start, count, placed as u16);
        Ok(Components {
            component,
            order,
            start,
            count,
        })
    }

    /// The components a [`Components::compute`] of `dfa` left in `st`, `count` of them,
    /// without computing them again (a sliced heuristic build resumes over them). The
    /// caller promises `st` holds that result; a broken one misorders the heuristic's
    /// layers, which misguides but never indexes out of the storage.
    pub fn resume(dfa: &Dfa<'_>, st: ComponentStorage<'s>, count: usize) -> Result<Self, Capacity> {
        let n = dfa.num_states();
        let short = Capacity::DfaStates;
        if count > n {
            return Err(short);
        }
        Ok(Components {
            component: st.component.get(..n).ok_or(short)?,
            order: st.order.get(..n).ok_or(short)?,
            start: st.start.get(..n + 1).ok_or(short)?,
            count,
        })
    }

    /// Number of components.
    pub fn count(&self) -> usize {
        self.count
    }

    /// The component holding `z`.
    pub fn of(&self, z: StateId) -> usize {
        self.component.get(z as usize).copied().unwrap_or(0) as usize
    }

    /// The states of component `c`.
    pub fn states(&self, c: usize) -> &[u16] {
        let a = self.start.get(c).copied().unwrap_or(0) as usize;
        let b = self.start.get(c + 1).copied().unwrap_or(0) as usize;
        self.order.get(a..b).unwrap_or(&[])
    }

    /// The most states of one component.
    pub fn largest(&self) -> usize {
        (0..self.count)
            .map(|c| self.states(c).len())
            .max()
            .unwrap_or(0)
    }
}

fn get(a: &[u32], i: usize) -> u32 {
    a.get(i).copied().unwrap_or(0)
}
fn set(a: &mut [u32], i: usize, v: u32) {
    if let Some(x) = a.get_mut(i) {
        *x = v;
    }
}
fn set16(a: &mut [u16], i: usize, v: u16) {
    if let Some(x) = a.get_mut(i) {
        *x = v;
    }
}

#[cfg(test)]
#[allow(clippy::needless_range_loop)]
pub(crate) mod tests {
    extern crate std;
    use super::*;
    use crate::le::SliceSink;
    use std::vec;

    /// `F a & F b` over the full alphabet of {a, b}: states 0 (none), 1 (a), 2 (b), 3 (acc).
    fn coverage2(buf: &mut [u8]) -> usize {
        let letters = [0b00, 0b01, 0b10, 0b11];
        #[rustfmt::skip]
        let next = [
            0, 1, 2, 3,
            1, 1, 3, 3,
            2, 3, 2, 3,
            3, 3, 3, 3,
        ];
        let parts = DfaParts {
            initial: 0,
            names: &["a", "b"],
            letters: &letters,
            flags: &[0, 0, 0, FLAG_ACCEPTING],
            distance: &[1, 1, 1, 0],
            next: &next,
        };
        let mut s = SliceSink::new(buf);
        parts.emit(&mut s).unwrap();
        s.len
    }

    #[test]
    fn decodes_and_steps() {
        let mut buf = [0u8; 256];
        let n = coverage2(&mut buf);
        let d = Dfa::decode(&buf[..n]).unwrap();
        assert_eq!(d.num_states(), 4);
        assert_eq!(d.prop_name(1), Some("b"));
        assert_eq!(d.prop_index("a"), Some(0));
        let mut z = d.initial();
        for l in [0, 1, 0, 2] {
            z = d.step(z, l).unwrap();
        }
        assert!(d.is_accepting(z));
        assert_eq!(d.distance(0), Some(1));
        assert_eq!(d.step(0, 4), Err(StepError::UnknownLetter(4)));
        assert_eq!(d.step(9, 0), Err(StepError::BadState(9)));
    }

    #[test]
    fn wrong_distance_is_rejected_by_field() {
        let mut buf = [0u8; 256];
        let n = coverage2(&mut buf);
        // distance[0] lives after 4 header fields (7 bytes), names (2+2), letters (32), flags (4).
        let at = 7 + 4 + 32 + 4;
        buf[at] = 5;
        let e = Dfa::decode(&buf[..n]).unwrap_err();
        assert_eq!((e.field, e.index), ("distance", Some(0)));
    }

    #[test]
    fn out_of_range_successor_is_rejected() {
        let mut buf = [0u8; 256];
        let n = coverage2(&mut buf);
        buf[n - 2] = 7;
        let e = Dfa::decode(&buf[..n]).unwrap_err();
        assert_eq!((e.field, e.index), ("next", Some(15)));
    }

    #[test]
    fn arbitrary_bytes_never_panic() {
        let mut buf = [0u8; 256];
        let n = coverage2(&mut buf);
        let mut x: u32 = 12345;
        for _ in 0..20000 {
            x ^= x << 13;
            x ^= x >> 17;
            x ^= x << 5;
            let mut b = buf;
            let i = (x as usize) % n;
            b[i] = (x >> 8) as u8;
            let cut = ((x >> 16) as usize) % (n + 1);
            let _ = Dfa::decode(&b[..cut]);
        }
    }

    /// A random DFA table with consistent distances and flags.
    pub(crate) fn random_dfa(seed: u64, n: usize, nl: usize, buf: &mut [u8]) -> usize {
        let mut x = seed | 1;
        let mut rnd = |m: usize| {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            (x % m as u64) as usize
        };
        // Mostly forward edges with some back edges, so components of several sizes.
        let next: std::vec::Vec<u16> = (0..n * nl)
            .map(|k| {
                let s = k / nl;
                if rnd(4) == 0 {
                    rnd(n)
                } else {
                    (s + rnd(3)).min(n - 1)
                }
            } as u16)
            .collect();
        let accepting: std::vec::Vec<bool> = (0..n).map(|s| s == n - 1 || rnd(8) == 0).collect();
        let mut dist = vec![UNREACHABLE; n];
        for s in 0..n {
            if accepting[s] {
                dist[s] = 0;
            }
        }
        loop {
            let mut changed = false;
            for s in 0..n {
                if accepting[s] {
                    continue;
                }
                let best = (0..nl)
                    .map(|l| dist[next[s * nl + l] as usize].saturating_add(1))
                    .min()
                    .unwrap();
                if best < dist[s] {
                    dist[s] = best;
                    changed = true;
                }
            }
            if !changed {
                break;
            }
        }
        let flags: std::vec::Vec<u8> = (0..n)
            .map(|s| {
                (if accepting[s] { FLAG_ACCEPTING } else { 0 })
                    | (if dist[s] == UNREACHABLE { FLAG_DEAD } else { 0 })
            })
            .collect();
        let letters: std::vec::Vec<u64> = (0..nl as u64).collect();
        let parts = DfaParts {
            initial: 0,
            names: &["a", "b", "c", "d"],
            letters: &letters,
            flags: &flags,
            distance: &dist,
            next: &next,
        };
        let mut sink = SliceSink::new(buf);
        parts.emit(&mut sink).unwrap();
        sink.len
    }

    #[test]
    fn components_match_mutual_reachability_and_come_in_reverse_topological_order() {
        let mut buf = vec![0u8; 1 << 16];
        for seed in 1..200u64 {
            let n = 1 + (seed as usize * 7) % 40;
            let nl = 1 + (seed as usize) % 5;
            let len = random_dfa(seed, n, nl, &mut buf);
            let dfa = Dfa::decode(&buf[..len]).unwrap();
            let (mut c, mut o, mut st) = (vec![0u16; n], vec![0u16; n], vec![0u16; n + 1]);
            let mut scratch = vec![0u32; 5 * n];
            let comps = Components::compute(
                &dfa,
                ComponentStorage {
                    component: &mut c,
                    order: &mut o,
                    start: &mut st,
                    scratch: &mut scratch,
                },
            )
            .unwrap();
            // Reachability closure, independently.
            let mut reach = vec![vec![false; n]; n];
            for s in 0..n {
                let mut todo = vec![s];
                reach[s][s] = true;
                while let Some(u) = todo.pop() {
                    for l in 0..nl {
                        let w = dfa.step_letter(u as u16, l).unwrap() as usize;
                        if !reach[s][w] {
                            reach[s][w] = true;
                            todo.push(w);
                        }
                    }
                }
            }
            let mut seen = vec![0usize; n];
            for k in 0..comps.count() {
                for &z in comps.states(k) {
                    assert_eq!(comps.of(z), k);
                    seen[z as usize] += 1;
                }
            }
            assert!(
                seen.iter().all(|&k| k == 1),
                "seed {seed}: every state once"
            );
            for a in 0..n {
                for b in 0..n {
                    let same = reach[a][b] && reach[b][a];
                    assert_eq!(
                        same,
                        comps.of(a as u16) == comps.of(b as u16),
                        "seed {seed}"
                    );
                }
                for l in 0..nl {
                    let w = dfa.step_letter(a as u16, l).unwrap();
                    assert!(
                        comps.of(w) <= comps.of(a as u16),
                        "seed {seed}: edge goes up"
                    );
                }
            }
        }
    }
}
