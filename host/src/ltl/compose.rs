//! The compositional form of a spec: its top-level conjuncts grouped into parts over
//! disjoint propositions, each compiled to its own minimal DFA. The product of the
//! parts' DFAs (a tuple of part states, accepting when every part accepts) reads a
//! trace exactly as the monolithic DFA does, since a conjunct's truth depends only on
//! its own propositions; but it is held as the parts, so `F a1 & ... & F a30` is 30
//! DFAs of 2 states instead of one of 2^30.
//!
//! `check` reports the split. The planner runs on the monolithic DFA.

use super::dfa::{Dfa, Limits};
use super::parse::Formula;
use super::{LtlError, compile_formula};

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

impl Composition {
    /// Splits `f` (bound to `names`) into parts over disjoint propositions, each
    /// compiled within `limits`.
    pub fn of(f: &Formula, names: &[&str], limits: &Limits) -> Result<Self, LtlError> {
        let bits = f.bind(names)?;
        let to_labels = |mask: u64| {
            bits.iter()
                .enumerate()
                .filter(|(i, _)| mask >> i & 1 == 1)
                .fold(0u64, |acc, (_, &b)| acc | 1u64 << b)
        };
        // Conjuncts with their label masks; one with no proposition is a part of its
        // own (`true` or `false` whatever the labels).
        let conjuncts: Vec<(u32, u64)> = f
            .conjuncts()
            .into_iter()
            .map(|c| (c, to_labels(f.props_under(c))))
            .collect();
        // Group by shared propositions: merge a conjunct into every group it touches.
        let mut groups: Vec<(Vec<u32>, u64)> = Vec::new();
        for (c, mask) in conjuncts {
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
        groups.sort_by_key(|(ids, _)| ids.iter().min().copied());
        let parts = groups
            .into_iter()
            .map(|(mut ids, props)| {
                ids.sort_unstable();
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
        let mut rng = 0x9e3779b97f4a7c15u64;
        let mut next = || {
            rng ^= rng << 13;
            rng ^= rng >> 7;
            rng ^= rng << 17;
            rng
        };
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
}
