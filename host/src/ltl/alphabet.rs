//! The DFA over a given alphabet (the letters the world can produce), built over
//! those letters from the start and minimised over them, and its dense table for
//! the vehicle.

use std::collections::HashMap;

use auvplan_core::capacity::{
    MAX_DFA_STATES, MAX_DFA_TRANSITIONS, MAX_LETTERS, MAX_NAME_LEN, MAX_PROPS,
};
use auvplan_core::dfa::{DfaParts, FLAG_ACCEPTING, FLAG_DEAD, UNREACHABLE};

use super::LtlError;
use super::bdd::NodeId;
use super::dfa::{Builder, distances};
use super::fxhash::FxBuild;
use super::minimize;

/// A complete, minimal DFA over an explicit alphabet, as a dense table. State 0 is
/// initial; states are numbered breadth first, successors in letter order.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct AlphabetDfa {
    names: Vec<String>,
    letters: Vec<u64>,
    accepting: Vec<bool>,
    distance: Vec<Option<u32>>,
    /// `next[state * letters.len() + letter_index]`.
    next: Vec<u32>,
}

impl AlphabetDfa {
    pub fn names(&self) -> &[String] {
        &self.names
    }
    pub fn letters(&self) -> &[u64] {
        &self.letters
    }
    pub fn num_states(&self) -> usize {
        self.accepting.len()
    }
    pub fn initial(&self) -> u32 {
        0
    }
    pub fn is_accepting(&self, s: u32) -> bool {
        self.accepting.get(s as usize).copied().unwrap_or(false)
    }
    /// Fewest transitions to acceptance; `None` for the dead state (or a bad id).
    pub fn distance(&self, s: u32) -> Option<u32> {
        self.distance.get(s as usize).copied().flatten()
    }
    pub fn is_dead(&self, s: u32) -> bool {
        (s as usize) < self.num_states() && self.distance(s).is_none()
    }
    pub fn is_satisfiable(&self) -> bool {
        !self.is_dead(0)
    }
    pub fn letter_index(&self, letter: u64) -> Option<usize> {
        self.letters.binary_search(&letter).ok()
    }

    /// The successor of `state` on `letter`; `None` if either is unknown.
    pub fn step(&self, state: u32, letter: u64) -> Option<u32> {
        let l = self.letter_index(letter)?;
        if state as usize >= self.num_states() {
            return None;
        }
        self.next
            .get(state as usize * self.letters.len() + l)
            .copied()
    }

    /// Whether the non-empty `trace` is accepted; `None` if it has a letter outside
    /// the alphabet.
    pub fn accepts(&self, trace: &[u64]) -> Option<bool> {
        let mut s = 0;
        for &l in trace {
            s = self.step(s, l)?;
        }
        Some(!trace.is_empty() && self.is_accepting(s))
    }

    /// The dense table for the core's DFA section, checked against the core's
    /// capacities (each error names the limit).
    pub fn dense_parts(&self) -> Result<DenseDfa, LtlError> {
        let cap = |what: &'static str, value: usize, limit: usize| {
            if value > limit {
                Err(LtlError::Capacity { what, value, limit })
            } else {
                Ok(())
            }
        };
        cap("propositions (MAX_PROPS)", self.names.len(), MAX_PROPS)?;
        cap(
            "DFA states (MAX_DFA_STATES)",
            self.num_states(),
            MAX_DFA_STATES,
        )?;
        cap("letters (MAX_LETTERS)", self.letters.len(), MAX_LETTERS)?;
        cap(
            "DFA transitions (MAX_DFA_TRANSITIONS)",
            self.next.len(),
            MAX_DFA_TRANSITIONS,
        )?;
        for n in &self.names {
            cap(
                "proposition name bytes (MAX_NAME_LEN)",
                n.len(),
                MAX_NAME_LEN,
            )?;
        }
        let flags = (0..self.num_states() as u32)
            .map(|s| {
                if self.is_dead(s) {
                    FLAG_DEAD
                } else if self.is_accepting(s) {
                    FLAG_ACCEPTING
                } else {
                    0
                }
            })
            .collect();
        // Distances are below the state count, itself below u16::MAX by the cap above.
        let distance = self
            .distance
            .iter()
            .map(|d| d.map_or(UNREACHABLE, |d| d as u16))
            .collect();
        Ok(DenseDfa {
            names: self.names.clone(),
            letters: self.letters.clone(),
            initial: 0,
            flags,
            distance,
            next: self.next.iter().map(|&s| s as u16).collect(),
        })
    }
}

/// A DFA section's contents with owned storage, within the core's capacities.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct DenseDfa {
    names: Vec<String>,
    letters: Vec<u64>,
    initial: u16,
    flags: Vec<u8>,
    distance: Vec<u16>,
    next: Vec<u16>,
}

pub use crate::sink::VecSink;

impl DenseDfa {
    pub fn initial(&self) -> u16 {
        self.initial
    }
    pub fn letters(&self) -> &[u64] {
        &self.letters
    }
    pub fn flags(&self) -> &[u8] {
        &self.flags
    }
    pub fn distance(&self) -> &[u16] {
        &self.distance
    }
    pub fn next(&self) -> &[u16] {
        &self.next
    }

    /// Emits the parts through `f` (borrowing the names as the core wants them).
    pub fn with_parts<R>(&self, f: impl FnOnce(&DfaParts<'_>) -> R) -> R {
        let names: Vec<&str> = self.names.iter().map(String::as_str).collect();
        f(&DfaParts {
            initial: self.initial,
            names: &names,
            letters: &self.letters,
            flags: &self.flags,
            distance: &self.distance,
            next: &self.next,
        })
    }

    /// The DFA section body, as `auvplan_core::dfa::Dfa::decode` reads it.
    pub fn emit_section(&self) -> Vec<u8> {
        let mut sink = VecSink::default();
        // `emit` fails only on counts beyond u8/u16 or names over 255 bytes, which
        // `dense_parts` rules out against the (smaller) core capacities.
        let r = self.with_parts(|p| p.emit(&mut sink));
        debug_assert!(r.is_ok(), "DenseDfa within capacities always emits");
        sink.0
    }
}

/// Checks that `letters` is a valid alphabet over `num_props` propositions.
fn check_alphabet(letters: &[u64], num_props: usize) -> Result<(), LtlError> {
    let bad = |reason: String| Err(LtlError::Alphabet { reason });
    if letters.first() != Some(&0) {
        return bad("the alphabet must start with the empty letter 0".into());
    }
    if let Some(i) = letters.windows(2).position(|w| w[0] >= w[1]) {
        return bad(format!(
            "letters must be strictly increasing (index {})",
            i + 1
        ));
    }
    let mask = if num_props >= 64 {
        u64::MAX
    } else {
        (1u64 << num_props) - 1
    };
    if let Some(l) = letters.iter().find(|&&l| l & !mask != 0) {
        return bad(format!(
            "letter {l:#x} has bits beyond the {num_props} propositions"
        ));
    }
    Ok(())
}

/// Explores the states reachable from `init` over `letters` only, then minimises
/// over them.
pub(crate) fn build_over(
    b: &mut Builder<'_>,
    init: NodeId,
    names: Vec<String>,
    letters: &[u64],
) -> Result<AlphabetDfa, LtlError> {
    check_alphabet(letters, names.len())?;
    let nl = letters.len();
    let mut states = vec![init];
    let mut index: HashMap<NodeId, u32, FxBuild> = HashMap::default();
    index.insert(init, 0);
    let mut accepting = Vec::new();
    let mut next: Vec<u32> = Vec::new();
    let mut i = 0;
    while i < states.len() {
        let s = states[i];
        accepting.push(b.accepting(s));
        let r = b.successors(s)?;
        if next.len() + nl > b.limits.max_transitions {
            return Err(LtlError::TooLarge {
                what: "state x letter entries before minimisation (Limits::max_transitions)",
                limit: b.limits.max_transitions,
            });
        }
        for &l in letters {
            let t = b.bdd.walk(r, l);
            let id = match index.get(&t) {
                Some(&id) => id,
                None => {
                    if states.len() >= b.limits.max_states {
                        return Err(b.too_many_states());
                    }
                    let id = states.len() as u32;
                    index.insert(t, id);
                    states.push(t);
                    id
                }
            };
            next.push(id);
        }
        i += 1;
    }
    let (block, count) = minimize::refine_dense(&next, nl, &accepting);
    let (accepting, next) = minimize::quotient_dense(&next, nl, &accepting, &block, count, 0);
    let mut preds = vec![Vec::new(); accepting.len()];
    for (k, &t) in next.iter().enumerate() {
        preds[t as usize].push((k / nl) as u32);
    }
    for p in &mut preds {
        p.dedup();
    }
    let distance = distances(&accepting, &preds);
    Ok(AlphabetDfa {
        names,
        letters: letters.to_vec(),
        accepting,
        distance,
        next,
    })
}

/// The letters a world of closed axis-aligned boxes (`(min, max)` corners, x y depth)
/// can produce: the empty set and every set of boxes sharing a point, sorted. For
/// boxes, pairwise intersection implies a common point (Helly's theorem in 1-D, per
/// axis), so these are the cliques of the intersection graph, enumerated by
/// extending cliques with later neighbours only (40 disjoint boxes: 41 letters).
pub fn world_alphabet(boxes: &[([f64; 3], [f64; 3])]) -> Result<Vec<u64>, LtlError> {
    if boxes.len() > MAX_PROPS {
        return Err(LtlError::TooManyProps {
            count: boxes.len(),
            limit: MAX_PROPS,
        });
    }
    let n = boxes.len();
    let meets = |a: usize, b: usize| {
        let ((alo, ahi), (blo, bhi)) = (boxes[a], boxes[b]);
        (0..3).all(|k| {
            // Corners may come in either order.
            let (a0, a1) = (alo[k].min(ahi[k]), alo[k].max(ahi[k]));
            let (b0, b1) = (blo[k].min(bhi[k]), blo[k].max(bhi[k]));
            a0 <= b1 && b0 <= a1
        })
    };
    // later[i]: neighbours of i with a larger index.
    let later: Vec<u64> = (0..n)
        .map(|i| {
            ((i + 1)..n)
                .filter(|&j| meets(i, j))
                .fold(0u64, |m, j| m | 1 << j)
        })
        .collect();
    let mut letters = vec![0u64];
    // Each stack entry: (clique, candidates that extend it).
    let mut stack: Vec<(u64, u64)> = (0..n).rev().map(|i| (1u64 << i, later[i])).collect();
    while let Some((clique, cand)) = stack.pop() {
        if letters.len() >= MAX_LETTERS {
            return Err(LtlError::Capacity {
                what: "letters of the world's alphabet (MAX_LETTERS)",
                value: letters.len() + 1,
                limit: MAX_LETTERS,
            });
        }
        letters.push(clique);
        let mut c = cand;
        while c != 0 {
            let j = c.trailing_zeros() as usize;
            c &= c - 1;
            stack.push((clique | 1 << j, cand & later[j]));
        }
    }
    letters.sort_unstable();
    Ok(letters)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cube(lo: [f64; 3], size: f64) -> ([f64; 3], [f64; 3]) {
        (lo, [lo[0] + size, lo[1] + size, lo[2] + size])
    }

    #[test]
    fn disjoint_boxes_give_singletons() {
        let boxes: Vec<_> = (0..40)
            .map(|i| cube([i as f64 * 10.0, 0.0, 0.0], 5.0))
            .collect();
        let l = world_alphabet(&boxes).unwrap();
        assert_eq!(l.len(), 41);
        assert_eq!(l[0], 0);
        assert!(l[1..].iter().all(|x| x.count_ones() == 1));
    }

    #[test]
    fn overlaps_need_a_common_point() {
        // 0 and 1 overlap, 1 and 2 touch (closed boxes), 0 and 2 are apart.
        let boxes = [
            cube([0.0, 0.0, 0.0], 2.0),
            cube([1.0, 1.0, 1.0], 2.0),
            cube([3.0, 0.0, 0.0], 2.0),
        ];
        let l = world_alphabet(&boxes).unwrap();
        assert_eq!(l, vec![0, 0b001, 0b010, 0b011, 0b100, 0b110]);
        // All overlapping: every subset.
        let same = [cube([0.0; 3], 1.0); 4];
        assert_eq!(
            world_alphabet(&same).unwrap(),
            (0..16).collect::<Vec<u64>>()
        );
    }

    #[test]
    fn too_many_letters_names_the_limit() {
        let same = [cube([0.0; 3], 1.0); 13];
        match world_alphabet(&same) {
            Err(e @ LtlError::Capacity { limit, .. }) => {
                assert_eq!(limit, MAX_LETTERS);
                assert!(e.to_string().contains("MAX_LETTERS"));
            }
            other => panic!("{other:?}"),
        }
    }
}
