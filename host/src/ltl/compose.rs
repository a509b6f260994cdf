//! The compositional form of a spec: its top-level conjuncts grouped into parts over
//! disjoint propositions, each compiled to its own minimal DFA. The product of the
//! parts' DFAs (a tuple of part states, accepting when every part accepts) reads a
//! trace exactly as the monolithic DFA does, since a conjunct's truth depends only on
//! its own propositions; but it is held as the parts, so `F a1 & ... & F a30` is 30
//! DFAs of 2 states instead of one of 2^30.
//!
//! `check` reports the split. The planner runs on the monolithic DFA.

use auvplan_core::capacity::MAX_PARTS;
use auvplan_core::composite::CompositeParts;
use auvplan_core::dfa::DfaParts;

use super::alphabet::VecSink;
use super::dfa::{Dfa, Limits};
use super::parse::Formula;
use super::{LtlError, compile_formula, compile_over};

/// One part: conjuncts sharing propositions, transitively.
#[derive(Debug, Clone)]
pub struct Part {
    /// The part's propositions, as label bits over the mission's names.
    pub props: u64,
    /// Its minimal DFA over every letter of the names.
    pub dfa: Dfa,
}

/// The compositional form of a spec.
#[derive(Debug, Clone)]
pub struct Composition {
    pub parts: Vec<Part>,
}

/// The top-level conjuncts of `f` grouped by shared propositions (transitively), as
/// (conjunct ids, label mask); a conjunct with no proposition is a group of its own.
/// Groups are in the order of their first conjunct.
fn groups(f: &Formula, names: &[&str]) -> Result<Vec<(Vec<u32>, u64)>, LtlError> {
    let bits = f.bind(names)?;
    let to_labels = |mask: u64| {
        bits.iter()
            .enumerate()
            .filter(|(i, _)| mask >> i & 1 == 1)
            .fold(0u64, |acc, (_, &b)| acc | 1u64 << b)
    };
    let mut groups: Vec<(Vec<u32>, u64)> = Vec::new();
    for c in f.conjuncts() {
        let mask = to_labels(f.props_under(c));
        let (touching, rest): (Vec<_>, Vec<_>) =
            groups.into_iter().partition(|(_, m)| m & mask != 0);
        let mut merged = (vec![c], mask);
        for (ids, m) in touching {
            merged.0.extend(ids);
            merged.1 |= m;
        }
        groups = rest;
        groups.push(merged);
    }
    for (ids, _) in &mut groups {
        ids.sort_unstable();
    }
    groups.sort_by_key(|(ids, _)| ids.first().copied());
    Ok(groups)
}

/// How many parts `f` splits into, without compiling any.
pub fn group_count(f: &Formula, names: &[&str]) -> Result<usize, LtlError> {
    Ok(groups(f, names)?.len())
}

/// The core's composite section for `f` over the world's `letters`: each part
/// compiled over the letters restricted to its propositions.
pub fn section_over(
    f: &Formula,
    names: &[&str],
    letters: &[u64],
    limits: &Limits,
) -> Result<Vec<u8>, LtlError> {
    let mut dense = Vec::new();
    for (ids, props) in groups(f, names)? {
        let mut own: Vec<u64> = letters.iter().map(|l| l & props).collect();
        own.sort_unstable();
        own.dedup();
        let dfa = compile_over(&f.conjunction_of(&ids), names, &own, limits)?;
        dense.push((props, dfa.dense_parts()?));
    }
    let too_many = || LtlError::Capacity {
        what: "parts of the composite automaton",
        value: dense.len(),
        limit: MAX_PARTS,
    };
    if dense.len() > MAX_PARTS {
        return Err(too_many());
    }
    let parts: Vec<(u64, DfaParts<'_>)> = dense
        .iter()
        .map(|(props, d)| {
            (
                *props,
                DfaParts {
                    initial: d.initial(),
                    names,
                    letters: d.letters(),
                    flags: d.flags(),
                    distance: d.distance(),
                    next: d.next(),
                },
            )
        })
        .collect();
    let mut sink = VecSink::default();
    CompositeParts { parts: &parts }
        .emit(&mut sink)
        .map_err(|_| too_many())?;
    Ok(sink.0)
}

impl Composition {
    /// Splits `f` (bound to `names`) into parts over disjoint propositions, each
    /// compiled within `limits`.
    pub fn of(f: &Formula, names: &[&str], limits: &Limits) -> Result<Self, LtlError> {
        let parts = groups(f, names)?
            .into_iter()
            .map(|(ids, props)| {
                let dfa = compile_formula(&f.conjunction_of(&ids), names, limits)?;
                Ok(Part { props, dfa })
            })
            .collect::<Result<Vec<_>, LtlError>>()?;
        Ok(Composition { parts })
    }

    /// The initial tuple.
    pub fn initial(&self) -> Vec<u32> {
        self.parts.iter().map(|p| p.dfa.initial()).collect()
    }

    /// The tuple after reading `letter`, `None` where a part has no edge for it.
    pub fn step(&self, tuple: &[u32], letter: u64) -> Option<Vec<u32>> {
        self.parts
            .iter()
            .zip(tuple)
            .map(|(p, &z)| p.dfa.step(z, letter & p.props))
            .collect()
    }

    /// Whether every part accepts.
    pub fn accepts(&self, tuple: &[u32]) -> bool {
        self.parts
            .iter()
            .zip(tuple)
            .all(|(p, &z)| p.dfa.state(z).is_some_and(|s| s.accepting))
    }

    /// Bits a tuple packs into: each part's state index in the fewest bits it needs.
    pub fn tuple_bits(&self) -> u32 {
        self.parts
            .iter()
            .map(|p| usize::BITS - p.dfa.num_states().saturating_sub(1).leading_zeros())
            .sum()
    }

    /// log2 of the product's size bound (the parts' state counts multiplied).
    pub fn product_log2(&self) -> f64 {
        self.parts
            .iter()
            .map(|p| (p.dfa.num_states() as f64).log2())
            .sum()
    }

    /// The largest part's states.
    pub fn largest(&self) -> usize {
        self.parts
            .iter()
            .map(|p| p.dfa.num_states())
            .max()
            .unwrap_or(0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ltl::parse;

    fn names(n: usize) -> Vec<String> {
        (1..=n).map(|i| format!("a{i}")).collect()
    }

    /// A seeded xorshift64 stream for the random traces.
    fn xorshift(mut x: u64) -> impl FnMut() -> u64 {
        move || {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            x
        }
    }

    #[test]
    fn coverage_splits_into_one_part_per_area() {
        let ns = names(30);
        let refs: Vec<&str> = ns.iter().map(String::as_str).collect();
        let f = parse(&crate::mission::generate::coverage_spec(30)).unwrap();
        let c = Composition::of(&f, &refs, &Limits::default()).unwrap();
        assert_eq!(c.parts.len(), 30);
        assert_eq!(c.largest(), 2);
        assert_eq!(c.tuple_bits(), 30);
        assert!((c.product_log2() - 30.0).abs() < 1e-9);
    }

    #[test]
    fn shared_propositions_keep_conjuncts_together() {
        let refs = ["a", "b", "c", "d", "k"];
        let f = parse("F a & G !k & F (b & F c) & (!c U a) & F d").unwrap();
        let c = Composition::of(&f, &refs, &Limits::default()).unwrap();
        // {a, b, c} (through `!c U a`), {k}, {d}.
        let masks: Vec<u64> = c.parts.iter().map(|p| p.props).collect();
        assert_eq!(masks, [0b00111, 0b10000, 0b01000]);
    }

    /// The parts' product reads random traces as the monolithic DFA does.
    #[test]
    fn the_product_of_the_parts_agrees_with_the_monolithic_dfa() {
        let refs = ["a", "b", "c", "d", "e", "k"];
        let specs = [
            "F a & F b & F c & F d & F e",
            "G !k & F (a & F b) & F c & (!e U d)",
            "(a | b) & G (c -> F d) & X e & !k",
            "F a & G (k -> X !k) & (b R c) & F e",
        ];
        let mut next = xorshift(0x9e3779b97f4a7c15u64);
        for spec in specs {
            let f = parse(spec).unwrap();
            let mono = compile_formula(&f, &refs, &Limits::default()).unwrap();
            let c = Composition::of(&f, &refs, &Limits::default()).unwrap();
            assert!(c.parts.len() > 1, "{spec}");
            for _ in 0..2_000 {
                let len = 1 + next() as usize % 12;
                let (mut z, mut t) = (mono.initial(), c.initial());
                for _ in 0..len {
                    // Mostly sparse letters, as areas rarely overlap.
                    let l = next() & next() & 0b111111;
                    z = mono.step(z, l).unwrap();
                    t = c.step(&t, l).unwrap();
                }
                let accepted = mono.state(z).unwrap().accepting;
                assert_eq!(accepted, c.accepts(&t), "{spec}");
            }
        }
    }

    /// The core's tuple automaton, decoded from the emitted section, reads random
    /// traces as the monolithic DFA over the same alphabet does. Over every letter the
    /// two agree on dead states too; over a world alphabet, which can couple parts (no
    /// letter holds both `a` and `c`), a dead tuple is dead for the monolithic DFA but
    /// not always the other way round.
    #[test]
    fn the_core_composite_agrees_with_the_monolithic_dfa() {
        use auvplan_core::composite::Composite;
        let refs = ["a", "b", "c", "d", "e", "k"];
        let every: Vec<u64> = (0..64).collect();
        // A world alphabet: singletons, a few overlaps, k over a and e.
        let world: Vec<u64> = vec![
            0, 0b1, 0b10, 0b11, 0b100, 0b1000, 0b1100, 0b10000, 0b100000, 0b100001, 0b110000,
        ];
        let specs = [
            "F a & F b & F c & F d & F e",
            "G !k & F (a & F b) & F c & (!e U d)",
            "(a | b) & G (c -> F d) & X e & !k",
            "F a & G (k -> X !k) & (b R c) & F e",
        ];
        let mut next = xorshift(0x2545f4914f6cdd1du64);
        let limits = Limits::default();
        let (mut coupled, mut traces) = (0, 0);
        for (letters, exact_dead) in [(&every, true), (&world, false)] {
            for spec in specs {
                let f = parse(spec).unwrap();
                let mono = compile_over(&f, &refs, letters, &limits).unwrap();
                let bytes = section_over(&f, &refs, letters, &limits).unwrap();
                let c = Composite::decode(&bytes).unwrap();
                assert!(c.num_parts() > 1, "{spec}");
                assert_eq!(c.prop_name(5), Some("k"));
                for _ in 0..1_000 {
                    let len = 1 + next() as usize % 14;
                    let (mut z, mut t) = (mono.initial(), c.initial());
                    for _ in 0..len {
                        // Mostly sparse letters, as areas rarely overlap.
                        let l = letters[(next() & next()) as usize % letters.len()];
                        z = mono.step(z, l).unwrap();
                        t = c.step(t, l).unwrap();
                    }
                    traces += 1;
                    assert_eq!(mono.is_accepting(z), c.is_accepting(t), "{spec}");
                    if exact_dead {
                        assert_eq!(mono.is_dead(z), c.is_dead(t), "{spec}");
                    } else {
                        assert!(!c.is_dead(t) || mono.is_dead(z), "{spec}");
                        coupled += usize::from(mono.is_dead(z) != c.is_dead(t));
                    }
                }
            }
        }
        assert_eq!(traces, 8_000);
        // The world alphabet does couple `F a` and `b R c`: the case is exercised.
        assert!(coupled > 0);
    }

    #[test]
    fn thirty_areas_pack_into_thirty_bits() {
        use auvplan_core::composite::Composite;
        let ns = names(30);
        let refs: Vec<&str> = ns.iter().map(String::as_str).collect();
        let f = parse(&crate::mission::generate::coverage_spec(30)).unwrap();
        let letters: Vec<u64> = std::iter::once(0)
            .chain((0..30).map(|i| 1u64 << i))
            .collect();
        let bytes = section_over(&f, &refs, &letters, &Limits::default()).unwrap();
        let c = Composite::decode(&bytes).unwrap();
        assert_eq!((c.num_parts(), c.tuple_bits()), (30, 30));
        let mut t = c.initial();
        for i in 0..30 {
            assert!(!c.is_accepting(t));
            assert_eq!(c.open_parts(t).count_ones(), 30 - i);
            t = c.step(t, 1 << i).unwrap();
        }
        assert!(c.is_accepting(t));
    }
}
