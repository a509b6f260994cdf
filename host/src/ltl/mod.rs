//! The LTL → minimal DFA compiler (host side).
//!
//! Pipeline: [`parse`] (Spot syntax) → negation normal form (hash-consed) → DFA by
//! progression with BDD states and cube guards → minimisation → text, HOA v1 or DOT
//! over all letters ([`Dfa`]), or a dense table over the world's alphabet
//! ([`AlphabetDfa`], [`DenseDfa`]) for the vehicle's DFA section.
//!
//! Semantics: LTL over finite, non-empty traces (LTLf); `X` is strong next, `WX`
//! weak. A DFA reads a trace letter by letter from the initial state and accepts iff
//! it ends in an accepting state. The empty trace is rejected (traces are never
//! empty), so the initial state is never accepting: a planner starting in it must
//! read the start position's label before it can be done. (Marking it by whether φ
//! holds on the empty trace instead would merge it with an accepting state for
//! formulas like `G a`; `tests/ltl_props.rs` checks the chosen reading against an
//! independent evaluator.)
//!
//! Sizes (over all letters, `tests/ltl_sizes.rs`): `F p1 & ... & F pn` has 2^n
//! states; the paper's ordered mission, nested as
//! `b U (p1 & ((p1 | b) U (p2 & ... ((p{n-1} | b) U pn))))` with
//! `b = !p1 & ... & !pn`, has 2, 4, 6, 9, 14, 23, 39, 67, 116, 202 states for
//! n = 1..10, and n + 2 over disjoint areas.

mod alphabet;
mod bdd;
mod compose;
mod dfa;
mod dot;
#[doc(hidden)]
pub mod eval;
mod fxhash;
mod hoa;
mod minimize;
mod nnf;
mod parse;
mod text;

use std::fmt;

pub use alphabet::{AlphabetDfa, DenseDfa, VecSink, world_alphabet};
pub use compose::{Composition, Part, section_over};
pub use dfa::{Cube, Dfa, DfaState, Edge, Limits};
pub use parse::{Ast, AstId, Formula, MAX_DEPTH, PropRef, parse};

/// Everything that can go wrong compiling a spec.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum LtlError {
    /// The text is not a formula. `column` is 1-based, in characters.
    Parse {
        input: String,
        column: usize,
        expected: String,
        found: String,
    },
    /// A proposition that is not one of the given names (areas).
    UnknownProp {
        input: String,
        name: String,
        column: usize,
        known: Vec<String>,
    },
    TooManyProps {
        count: usize,
        limit: usize,
    },
    /// A compile-time resource cap was hit.
    TooLarge {
        what: &'static str,
        limit: usize,
    },
    /// The result does not fit a core capacity.
    Capacity {
        what: &'static str,
        value: usize,
        limit: usize,
    },
    /// The given alphabet is malformed.
    Alphabet {
        reason: String,
    },
    /// The monolithic automaton is too large ([`LtlError::TooLarge`] or
    /// [`LtlError::Capacity`], `inner`) for a spec that splits into `parts` parts over
    /// disjoint propositions ([`Composition`]), whose product has up to 2^`product_bits`
    /// states.
    Product {
        inner: Box<LtlError>,
        parts: usize,
        largest: usize,
        product_bits: u32,
    },
}

/// The input line and a caret under `column`.
fn caret(f: &mut fmt::Formatter<'_>, input: &str, column: usize) -> fmt::Result {
    // Show control characters as spaces so the caret stays aligned.
    let shown: String = input
        .chars()
        .map(|c| if c.is_control() { ' ' } else { c })
        .collect();
    write!(
        f,
        "\n  {shown}\n  {}^",
        " ".repeat(column.saturating_sub(1))
    )
}

impl fmt::Display for LtlError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            LtlError::Parse {
                input,
                column,
                expected,
                found,
            } => {
                write!(f, "column {column}: expected {expected}, found {found}")?;
                caret(f, input, *column)
            }
            LtlError::UnknownProp {
                input,
                name,
                column,
                known,
            } => {
                write!(f, "column {column}: unknown proposition '{name}'")?;
                if known.is_empty() {
                    write!(f, " (no areas are defined)")?;
                } else {
                    write!(f, "; expected one of the areas: {}", known.join(", "))?;
                }
                caret(f, input, *column)
            }
            LtlError::TooManyProps { count, limit } => write!(
                f,
                "{count} propositions, more than the limit of {limit} (MAX_PROPS)"
            ),
            LtlError::TooLarge { what, limit } => {
                write!(f, "the automaton exceeds {limit} {what}")
            }
            LtlError::Capacity { what, value, limit } => {
                write!(f, "{value} {what}, more than the core's limit of {limit}")
            }
            LtlError::Alphabet { reason } => write!(f, "bad alphabet: {reason}"),
            LtlError::Product {
                inner,
                parts,
                largest,
                product_bits,
            } => write!(
                f,
                "{inner}: the spec is {parts} parts over disjoint propositions (the largest \
                 {largest} states), which as one DFA have up to 2^{product_bits} states, \
                 past the vehicle's {} (MAX_DFA_STATES); a mission compiles it as the \
                 composite automaton instead (`auvplan dfa --parts` prints its parts)",
                auvplan_core::capacity::MAX_DFA_STATES
            ),
        }
    }
}

impl std::error::Error for LtlError {}

/// Binds `f`'s propositions to `names` (bit `i` = `names[i]`) and puts its negation
/// normal form into `arena`.
fn prepare(f: &Formula, names: &[&str], arena: &mut nnf::Arena) -> Result<nnf::Fid, LtlError> {
    let bits = f.bind(names)?;
    Ok(nnf::to_nnf(arena, f, &bits))
}

/// Compiles `formula` over every letter of `names` into the minimal complete DFA
/// with cube guards.
pub fn compile_formula(f: &Formula, names: &[&str], limits: &Limits) -> Result<Dfa, LtlError> {
    let mut arena = nnf::Arena::default();
    let root = prepare(f, names, &mut arena)?;
    let mut b = dfa::Builder::new(&arena, *limits);
    let init = b.atom(root, true)?;
    dfa::build_symbolic(&mut b, init, names.iter().map(|s| s.to_string()).collect())
}

/// Compiles `formula` over the given alphabet (sorted letters, starting with 0)
/// into the minimal complete DFA over those letters, never building the automaton
/// over all letters.
pub fn compile_over(
    f: &Formula,
    names: &[&str],
    letters: &[u64],
    limits: &Limits,
) -> Result<AlphabetDfa, LtlError> {
    if let Some(e) = past_single(f, names) {
        return Err(e);
    }
    let mut arena = nnf::Arena::default();
    let root = prepare(f, names, &mut arena)?;
    let mut b = dfa::Builder::new(&arena, *limits);
    let init = b.atom(root, true)?;
    alphabet::build_over(
        &mut b,
        init,
        names.iter().map(|s| s.to_string()).collect(),
        letters,
    )
    .map_err(|e| too_large_product(f, names, e))
}

/// `e`, and when it is a size limit of a spec made of parts over disjoint propositions,
/// how large their product is ([`LtlError::Product`]).
pub fn too_large_product(f: &Formula, names: &[&str], e: LtlError) -> LtlError {
    if !matches!(e, LtlError::TooLarge { .. } | LtlError::Capacity { .. }) {
        return e;
    }
    match Composition::of(f, names, &REPORT_FULL_LIMITS) {
        Ok(c) if c.parts.len() > 1 => LtlError::Product {
            inner: Box::new(e),
            parts: c.parts.len(),
            largest: c.largest(),
            product_bits: c.product_log2().ceil() as u32,
        },
        _ => e,
    }
}

/// Specs whose parts' product bound is more than this many times the core's DFA
/// states go to the composite form without trying the single DFA: the minimal DFA of
/// such a product is rarely that much smaller, and building it to find out takes
/// seconds of BDD work before the limit stops it.
const PRODUCT_SLACK: f64 = 4.0;

/// [`LtlError::Product`] when `f` splits and its parts' product bound is past
/// [`PRODUCT_SLACK`] x `MAX_DFA_STATES`: the single DFA is not worth attempting.
fn past_single(f: &Formula, names: &[&str]) -> Option<LtlError> {
    let max = auvplan_core::capacity::MAX_DFA_STATES;
    if compose::group_count(f, names).ok()? < 2 {
        return None;
    }
    let c = Composition::of(f, names, &REPORT_FULL_LIMITS).ok()?;
    let bits = c.product_log2();
    (bits > (max as f64 * PRODUCT_SLACK).log2()).then(|| LtlError::Product {
        inner: Box::new(LtlError::Capacity {
            what: "DFA states in the parts' product bound",
            value: 2f64.powf(bits).min(usize::MAX as f64) as usize,
            limit: max,
        }),
        parts: c.parts.len(),
        largest: c.largest(),
        product_bits: bits.ceil() as u32,
    })
}

/// Parses and compiles `text` over all letters, with its propositions in order of
/// first appearance and compact guards (as `auvplan dfa` prints it).
pub fn compile(text: &str) -> Result<Dfa, LtlError> {
    let f = parse(text)?;
    let names = f.prop_names();
    if let Some(e) = past_single(&f, &names) {
        return Err(e);
    }
    let mut d = compile_formula(&f, &names, &Limits::default())
        .map_err(|e| too_large_product(&f, &names, e))?;
    d.compact_guards()?;
    Ok(d)
}

/// [`compile`] part by part: each group of conjuncts over disjoint propositions as
/// its own DFA (over all of the spec's propositions, so the guards read alike), named
/// by the propositions it covers. A spec that does not split is one part.
pub fn compile_parts(text: &str) -> Result<Vec<(String, Dfa)>, LtlError> {
    let f = parse(text)?;
    let names = f.prop_names();
    let c = Composition::of(&f, &names, &Limits::default())?;
    let count = c.parts.len();
    c.parts
        .into_iter()
        .enumerate()
        .map(|(i, mut p)| {
            p.dfa.compact_guards()?;
            let props: Vec<&str> = names
                .iter()
                .enumerate()
                .filter(|(b, _)| p.props >> b & 1 == 1)
                .map(|(_, n)| *n)
                .collect();
            let over = if props.is_empty() {
                "no proposition".to_string()
            } else {
                props.join(" ")
            };
            Ok((format!("part {} of {count}, over {over}", i + 1), p.dfa))
        })
        .collect()
}

/// What `auvplan check` reports about a mission's spec.
#[derive(Debug, Clone)]
pub struct SpecReport {
    /// The propositions the spec uses, in the mission's area order.
    pub propositions: Vec<String>,
    /// The minimal DFA over every letter, or why it was not built (it can be
    /// exponential in the number of areas; the world's alphabet is what matters).
    pub full: Result<Dfa, LtlError>,
    /// The minimal DFA over the world's alphabet, when one was given.
    pub world: Option<AlphabetDfa>,
    /// Some trace over the world's alphabet (all letters without one) is accepted.
    pub satisfiable: bool,
    /// The spec's parts over disjoint propositions ([`Composition`]), when it has
    /// more than one; `Err` when a part did not compile within the report's limits.
    pub composition: Option<Result<Composition, LtlError>>,
    /// The core's composite section over the world's alphabet, when the compiler
    /// chose it: the single DFA was past the limits (`why`) and the spec splits.
    pub composite: Option<CompositeChoice>,
}

/// The compiler's choice of the composite automaton, as `check` reports it.
#[derive(Debug, Clone)]
pub struct CompositeChoice {
    /// Why not the single DFA.
    pub why: LtlError,
    /// The section as the core reads it.
    pub section: Vec<u8>,
    pub parts: usize,
    pub tuple_bits: u32,
}

/// Limits for the informational full-alphabet DFA in [`check_spec`]: small, so a
/// mission with many overlapping areas fails fast instead of exploding.
const REPORT_FULL_LIMITS: Limits = Limits {
    max_states: 1 << 14,
    max_bdd_nodes: 1 << 21,
    max_atoms: 1024,
    max_edges: 1 << 20,
    max_transitions: 1 << 20,
};

/// Compiles a mission's spec: `names` are the mission's areas in order (fixing the
/// label bits), `alphabet` the world's letters (see [`world_alphabet`]).
pub fn check_spec(
    formula: &str,
    names: &[&str],
    alphabet: Option<&[u64]>,
) -> Result<SpecReport, LtlError> {
    let f = parse(formula)?;
    f.bind(names)?;
    let world = alphabet
        .map(|l| compile_over(&f, names, l, &Limits::default()))
        .transpose()?;
    spec_report(&f, names, world)
}

/// The names `f` uses, in `names`' order.
fn used_names(f: &Formula, names: &[&str]) -> Result<Vec<String>, LtlError> {
    let mut used: Vec<u8> = f.bind(names)?;
    used.sort_unstable();
    used.dedup();
    Ok(used
        .iter()
        .filter_map(|&i| names.get(i as usize).map(|n| n.to_string()))
        .collect())
}

/// [`check_spec`] for a parsed formula whose DFA over the world's alphabet (when it
/// has a world) is already built.
pub fn spec_report(
    f: &Formula,
    names: &[&str],
    world: Option<AlphabetDfa>,
) -> Result<SpecReport, LtlError> {
    let propositions = used_names(f, names)?;
    let full = match past_single(f, names) {
        Some(e) => Err(e),
        None => compile_formula(f, names, &REPORT_FULL_LIMITS),
    };
    let satisfiable = match (&world, &full) {
        (Some(w), _) => w.is_satisfiable(),
        (None, Ok(d)) => d.is_satisfiable(),
        (None, Err(e)) => return Err(e.clone()),
    };
    let composition = match Composition::of(f, names, &REPORT_FULL_LIMITS) {
        Ok(c) if c.parts.len() < 2 => None,
        r => Some(r),
    };
    Ok(SpecReport {
        propositions,
        full,
        world,
        satisfiable,
        composition,
        composite: None,
    })
}

/// The report for a spec whose single DFA over the world's `letters` is past the
/// limits (`why`): the compiler takes the composite automaton, built here as the
/// core's section and decoded by the core. Satisfiable here means every part is,
/// over the world's letters restricted to its propositions (the world can still
/// couple parts: no label holding two propositions two parts need together).
pub fn composite_report(
    f: &Formula,
    names: &[&str],
    letters: &[u64],
    why: LtlError,
) -> Result<SpecReport, LtlError> {
    let propositions = used_names(f, names)?;
    let composition = Composition::of(f, names, &Limits::default())?;
    if composition.parts.len() < 2 {
        return Err(why);
    }
    let section = compose::section_over(f, names, letters, &Limits::default())?;
    let core =
        auvplan_core::composite::Composite::decode(&section).map_err(|e| LtlError::Alphabet {
            reason: format!("the composite section does not decode: {e}"),
        })?;
    let satisfiable = (0..core.num_parts()).all(|i| {
        core.part(i)
            .is_some_and(|(_, d)| d.distance(d.initial()).is_some())
    });
    let (parts, tuple_bits) = (core.num_parts(), core.tuple_bits());
    drop(core);
    Ok(SpecReport {
        propositions,
        full: Err(why.clone()),
        world: None,
        satisfiable,
        composition: Some(Ok(composition)),
        composite: Some(CompositeChoice {
            why,
            section,
            parts,
            tuple_bits,
        }),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unknown_prop_names_identifier_and_column() {
        let e = check_spec("F a & F zone_b", &["a", "b"], None).unwrap_err();
        assert!(matches!(&e, LtlError::UnknownProp { name, column: 9, .. } if name == "zone_b"));
        let msg = e.to_string();
        assert!(msg.contains("zone_b") && msg.contains("column 9"), "{msg}");
        assert!(msg.ends_with("\n  F a & F zone_b\n          ^"), "{msg}");
    }

    #[test]
    fn a_product_too_large_says_how_the_spec_splits() {
        let names: Vec<String> = (1..=16).map(|i| format!("a{i}")).collect();
        let refs: Vec<&str> = names.iter().map(String::as_str).collect();
        let f = parse(&crate::mission::generate::coverage_spec(16)).unwrap();
        // Disjoint areas: nothing, or one area at a time.
        let letters: Vec<u64> = std::iter::once(0).chain((0..16).map(|i| 1 << i)).collect();
        let small = Limits {
            max_states: 1 << 12,
            ..Limits::default()
        };
        let e = compile_over(&f, &refs, &letters, &small).unwrap_err();
        let LtlError::Product {
            parts,
            largest,
            product_bits,
            ..
        } = &e
        else {
            panic!("{e:?}");
        };
        assert_eq!((*parts, *largest, *product_bits), (16, 2, 16));
        let msg = e.to_string();
        assert!(msg.contains("16 parts over disjoint propositions"), "{msg}");
        assert!(msg.contains("MAX_DFA_STATES"), "{msg}");
        // A spec of one part keeps the plain limit error.
        let one = parse(&format!("F ({})", refs.join(" & F "))).unwrap();
        let tiny = Limits {
            max_states: 2,
            ..Limits::default()
        };
        let e = compile_over(&one, &refs, &letters, &tiny).unwrap_err();
        assert!(matches!(e, LtlError::TooLarge { .. }), "{e:?}");
        // `check` reports the split of a spec it can build.
        let r = check_spec("F a & G !k & F (b & F c)", &["a", "b", "c", "k"], None).unwrap();
        let c = r.composition.unwrap().unwrap();
        assert_eq!(c.parts.len(), 3);
        assert!(
            check_spec("F (a & F b)", &["a", "b"], None)
                .unwrap()
                .composition
                .is_none()
        );
    }

    #[test]
    fn too_many_props_names_the_limit() {
        let names: Vec<String> = (0..65).map(|i| format!("p{i}")).collect();
        let text = names
            .iter()
            .map(|n| format!("F {n}"))
            .collect::<Vec<_>>()
            .join(" & ");
        let e = compile(&text).unwrap_err();
        assert_eq!(
            e,
            LtlError::TooManyProps {
                count: 65,
                limit: 64
            }
        );
        assert!(e.to_string().contains("MAX_PROPS"));
    }

    #[test]
    fn report_uses_the_world_alphabet() {
        let names = ["a", "b", "c"];
        let disjoint = [0, 1, 2, 4];
        let r = check_spec("F (a & b)", &names, Some(&disjoint)).unwrap();
        assert!(!r.satisfiable);
        assert!(r.full.as_ref().unwrap().is_satisfiable());
        assert_eq!(r.propositions, ["a", "b"]);
        let r = check_spec("F a & F b", &names, Some(&disjoint)).unwrap();
        assert!(r.satisfiable);
        assert_eq!(r.world.as_ref().unwrap().num_states(), 4);
    }

    #[test]
    fn small_dfas() {
        // Coverage of two areas: 4 states, no dead one.
        let d = compile("F a & F b").unwrap();
        assert_eq!(d.num_states(), 4);
        assert!(d.states().iter().all(|s| !s.dead));
        assert!(d.accepts(&[0, 1, 0, 2]));
        assert!(!d.accepts(&[0, 1, 1]));
        // Unsatisfiable: one dead state.
        let d = compile("F a & G !a").unwrap();
        assert!(!d.is_satisfiable());
        assert_eq!(d.num_states(), 1);
        // The empty trace is rejected, so `true` needs two states.
        assert_eq!(compile("true").unwrap().num_states(), 2);
        assert_eq!(compile("G a").unwrap().num_states(), 3);
        assert_eq!(compile("X X a").unwrap().num_states(), 5);
    }
}

/// The areas (bit `i` = `names[i]`) the formula mentions only positively, in negation
/// normal form: making such an area hold at fewer positions can only falsify the
/// formula (LTLf is monotone in a positive-only proposition), so the planner may
/// count its visits conservatively. An area under `!`, on the left of `->` or in
/// `<->` is not one.
pub fn positive_only_areas(f: &Formula, names: &[&str]) -> Result<u64, LtlError> {
    let (pos, neg) = polarities(f, names)?;
    Ok(pos & !neg)
}

/// The areas the formula mentions only negatively, in negation normal form: making
/// such an area hold at more positions can only falsify the formula, so the planner
/// may label it wherever the vehicle comes within the margin of it. A lapsing guard
/// (`!p U q` with `p` nowhere else) is one; its area is then kept at the margin while
/// the guard binds, as a keep-out is.
pub fn negative_only_areas(f: &Formula, names: &[&str]) -> Result<u64, LtlError> {
    let (pos, neg) = polarities(f, names)?;
    Ok(neg & !pos)
}

/// The areas occurring positively and negatively in negation normal form.
fn polarities(f: &Formula, names: &[&str]) -> Result<(u64, u64), LtlError> {
    let bits = f.bind(names)?;
    let (mut pos, mut neg) = (0u64, 0u64);
    let mut stack = vec![(f.root(), true)];
    while let Some((id, p)) = stack.pop() {
        match f.node(id) {
            Ast::True | Ast::False => {}
            Ast::Prop(k) => {
                let b = 1u64 << bits[*k as usize];
                if p { pos |= b } else { neg |= b }
            }
            Ast::Not(a) => stack.push((*a, !p)),
            Ast::X(a) | Ast::WX(a) | Ast::F(a) | Ast::G(a) => stack.push((*a, p)),
            Ast::And(v) | Ast::Or(v) => stack.extend(v.iter().map(|a| (*a, p))),
            Ast::Implies(a, b) => stack.extend([(*a, !p), (*b, p)]),
            Ast::Equiv(a, b) => stack.extend([(*a, p), (*a, !p), (*b, p), (*b, !p)]),
            Ast::U(a, b) | Ast::R(a, b) | Ast::W(a, b) | Ast::M(a, b) => {
                stack.extend([(*a, p), (*b, p)])
            }
        }
    }
    Ok((pos, neg))
}

/// The keep-out areas of a compiled spec (bit `i` = area `i`): those whose entry
/// leaves no way to satisfy it from any live state, on the automaton itself (not the
/// formula's text): `G !p`, and an area guarded `!p` until something that itself
/// needs `p` gone. The planner keeps them at the obstacle margin.
pub fn keep_out_areas(dfa: &AlphabetDfa, num_areas: usize) -> u64 {
    let mut mask = 0u64;
    for i in 0..num_areas.min(64) {
        let bit = 1u64 << i;
        let with: Vec<u64> = dfa
            .letters()
            .iter()
            .copied()
            .filter(|l| l & bit != 0)
            .collect();
        let all_dead = (0..dfa.num_states() as u32)
            .filter(|&z| !dfa.is_dead(z))
            .all(|z| {
                with.iter()
                    .all(|&l| dfa.step(z, l).is_none_or(|n| dfa.is_dead(n)))
            });
        if !with.is_empty() && all_dead {
            mask |= bit;
        }
    }
    mask
}

#[cfg(test)]
mod polarity_tests {
    use super::*;

    #[test]
    fn positive_only_areas_follow_negation() {
        let names = ["a", "b", "c", "d"];
        let m = |s: &str| positive_only_areas(&parse(s).unwrap(), &names).unwrap();
        assert_eq!(m("F a & F (b & F c)"), 0b0111);
        assert_eq!(m("(!b & !c) U (a & (!c U (b & F c))) & G !d"), 0b0001);
        assert_eq!(m("a -> F b"), 0b0010);
        assert_eq!(m("a <-> F b"), 0);
        assert_eq!(m("!(!a U !b)"), 0b0011);
    }

    #[test]
    fn keep_outs_are_read_off_the_automaton() {
        let names = ["a", "b", "c", "cable"];
        let letters: Vec<u64> = (0..16).collect();
        let k = |s: &str| {
            let d = compile_over(&parse(s).unwrap(), &names, &letters, &Limits::default());
            keep_out_areas(&d.unwrap(), names.len())
        };
        assert_eq!(k("(!b & !c) U (a & (!c U (b & F c))) & G !cable"), 0b1000);
        // A guard that lapses once `a` is reached is not a keep-out.
        assert_eq!(k("!b U a & F b"), 0);
        assert_eq!(k("F a & G !b & G !c"), 0b0110);
    }
}
