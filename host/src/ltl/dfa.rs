//! DFA construction by formula progression, with states as BDDs over obligations.
//!
//! An obligation (atom) is `N(ψ, strong)`: "a next position exists and ψ holds
//! there", or `N(ψ, weak)`: "if a next position exists, ψ holds there". A DFA state
//! is a Boolean function of obligations, held as a BDD, so equal states are equal
//! node ids without any rewriting. Reading a letter replaces each obligation
//! `N(ψ, _)` by the progression `P(ψ)` of ψ at that position, a BDD over the
//! propositions (the letter) and new obligations:
//!
//! ```text
//! P(p) = p        P(X ψ) = N(ψ, strong)      P(a U b) = P(b) | P(a) & N(a U b, strong)
//! P(!p) = !p      P(WX ψ) = N(ψ, weak)       P(a R b) = P(b) & (P(a) | N(a R b, weak))
//! P(&), P(|) pointwise                       P(a W b) = P(b) | P(a) & N(a W b, weak)
//!                                            P(a M b) = P(b) & (P(a) | N(a M b, strong))
//! ```
//!
//! A state is accepting when the trace may end there: strong obligations false, weak
//! ones true. The initial state is `N(φ, strong)`: traces are non-empty, so the empty
//! trace is rejected and the initial state is never accepting. Substituting into a
//! state yields one BDD with the propositions on top; its paths through the
//! proposition levels are the cube guards, so no state enumerates letters.

use std::collections::HashMap;

use super::LtlError;
use super::bdd::{ATOM_BASE, Bdd, FALSE, NodeId, NodeLimit, TRUE};
use super::fxhash::FxBuild;
use super::minimize;
use super::nnf::{Arena, Fid, Node};

/// Resource caps of one compilation; exceeding one is an error naming it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Limits {
    /// States explored before minimisation.
    pub max_states: usize,
    /// BDD nodes (states, guards and progressions together).
    pub max_bdd_nodes: usize,
    /// Distinct obligations, i.e. BDD variables beyond the propositions. BDD
    /// operations recurse once per variable, so this also bounds stack use.
    pub max_atoms: usize,
    /// Cube-guarded edges of the minimal symbolic DFA. A small BDD can have
    /// exponentially many paths (parity over many areas, say).
    pub max_edges: usize,
    /// Entries of the explicit state x letter table before minimisation.
    pub max_transitions: usize,
}

impl Default for Limits {
    fn default() -> Self {
        Limits {
            max_states: 1 << 17,
            max_bdd_nodes: 1 << 22,
            max_atoms: 1024,
            max_edges: 1 << 22,
            max_transitions: 1 << 25,
        }
    }
}

impl From<NodeLimit> for LtlError {
    fn from(e: NodeLimit) -> Self {
        LtlError::TooLarge {
            what: "BDD nodes (Limits::max_bdd_nodes)",
            limit: e.0,
        }
    }
}

/// A conjunction of literals: the letters with every `must_true` bit set and every
/// `must_false` bit clear.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Default)]
pub struct Cube {
    pub must_true: u64,
    pub must_false: u64,
}

impl Cube {
    pub fn contains(&self, letter: u64) -> bool {
        letter & self.must_true == self.must_true && letter & self.must_false == 0
    }
}

/// A transition: letters in `guard` lead to state `to`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Edge {
    pub guard: Cube,
    pub to: u32,
}

#[derive(Debug, Clone, PartialEq, Eq)]
pub struct DfaState {
    pub accepting: bool,
    /// Acceptance is unreachable (the one dead state of the minimal DFA).
    pub dead: bool,
    /// Fewest transitions to an accepting state; `None` when dead.
    pub distance: Option<u32>,
    /// Disjoint guards covering every letter.
    pub edges: Vec<Edge>,
}

/// A complete, minimal DFA with cube guards, over every letter of its propositions.
/// States are numbered canonically (breadth first from the initial state 0, edges in
/// guard order), so equivalent formulas give equal `Dfa`s.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Dfa {
    pub(crate) names: Vec<String>,
    pub(crate) states: Vec<DfaState>,
}

impl Dfa {
    /// Proposition names; bit `i` of a letter is `names()[i]`.
    pub fn names(&self) -> &[String] {
        &self.names
    }
    pub fn num_states(&self) -> usize {
        self.states.len()
    }
    pub fn initial(&self) -> u32 {
        0
    }
    pub fn states(&self) -> &[DfaState] {
        &self.states
    }
    pub fn state(&self, s: u32) -> Option<&DfaState> {
        self.states.get(s as usize)
    }

    /// The successor of `state` on `letter`.
    pub fn step(&self, state: u32, letter: u64) -> Option<u32> {
        self.state(state)?
            .edges
            .iter()
            .find(|e| e.guard.contains(letter))
            .map(|e| e.to)
    }

    /// Whether the DFA accepts the (non-empty) trace of labels.
    pub fn accepts(&self, trace: &[u64]) -> bool {
        let mut s = self.initial();
        for &l in trace {
            match self.step(s, l) {
                Some(t) => s = t,
                None => return false,
            }
        }
        !trace.is_empty() && self.states[s as usize].accepting
    }

    /// Some trace is accepted: the initial state is not dead.
    pub fn is_satisfiable(&self) -> bool {
        !self.states[0].dead
    }

    /// Replaces the guards of every target reached by several cubes by an
    /// irredundant cover (`a & b`, `!a & b` → `b`): the form to print. Compilation
    /// leaves the guards as the disjoint paths of the canonical successor BDD, which
    /// is cheaper; both forms are canonical.
    pub fn compact_guards(&mut self) -> Result<(), LtlError> {
        let max = Limits::default().max_bdd_nodes;
        Ok(minimize::compact_guards(self, max)?)
    }

    /// Total number of cube-guarded edges.
    pub fn num_edges(&self) -> usize {
        self.states.iter().map(|s| s.edges.len()).sum()
    }
}

/// Progression machinery shared by the symbolic and the explicit-alphabet builds.
#[derive(Debug)]
pub(crate) struct Builder<'a> {
    pub arena: &'a Arena,
    pub bdd: Bdd,
    /// Obligation `i` is BDD variable `ATOM_BASE + i`: (formula, strong).
    atoms: Vec<(Fid, bool)>,
    atom_var: HashMap<(Fid, bool), u32, FxBuild>,
    prog_memo: Vec<NodeId>,
    compose_memo: HashMap<NodeId, NodeId, FxBuild>,
    accept_memo: HashMap<NodeId, bool, FxBuild>,
    pub(crate) limits: Limits,
}

const UNSET: NodeId = NodeId::MAX;

impl<'a> Builder<'a> {
    pub(crate) fn new(arena: &'a Arena, limits: Limits) -> Self {
        Builder {
            arena,
            bdd: Bdd::new(limits.max_bdd_nodes),
            atoms: Vec::new(),
            atom_var: HashMap::default(),
            prog_memo: vec![UNSET; arena.len()],
            compose_memo: HashMap::default(),
            accept_memo: HashMap::default(),
            limits,
        }
    }

    /// The BDD of obligation `N(f, strong)`.
    pub(crate) fn atom(&mut self, f: Fid, strong: bool) -> Result<NodeId, LtlError> {
        match (self.arena.node(f), strong) {
            // "If there is a next position, true holds" is true; "there is one and
            // false holds there" is false.
            (Node::True, false) => return Ok(TRUE),
            (Node::False, true) => return Ok(FALSE),
            _ => {}
        }
        let var = match self.atom_var.get(&(f, strong)) {
            Some(&v) => v,
            None => {
                if self.atoms.len() >= self.limits.max_atoms {
                    return Err(LtlError::TooLarge {
                        what: "temporal obligations (Limits::max_atoms)",
                        limit: self.limits.max_atoms,
                    });
                }
                let v = ATOM_BASE + self.atoms.len() as u32;
                self.atoms.push((f, strong));
                self.atom_var.insert((f, strong), v);
                v
            }
        };
        Ok(self.bdd.var_node(var)?)
    }

    /// `P(f)`: what `f` at the current position requires of the letter there and of
    /// the next positions. Recursion follows the formula's depth (bounded by the parser).
    fn prog(&mut self, f: Fid) -> Result<NodeId, LtlError> {
        let memo = self.prog_memo[f as usize];
        if memo != UNSET {
            return Ok(memo);
        }
        let arena = self.arena;
        let r = match arena.node(f) {
            Node::True => TRUE,
            Node::False => FALSE,
            Node::Lit(p, true) => self.bdd.mk(*p as u32, FALSE, TRUE)?,
            Node::Lit(p, false) => self.bdd.mk(*p as u32, TRUE, FALSE)?,
            Node::And(ops) => {
                let mut acc = TRUE;
                for &o in ops.iter() {
                    let p = self.prog(o)?;
                    acc = self.bdd.and(acc, p)?;
                }
                acc
            }
            Node::Or(ops) => {
                let mut acc = FALSE;
                for &o in ops.iter() {
                    let p = self.prog(o)?;
                    acc = self.bdd.or(acc, p)?;
                }
                acc
            }
            Node::X(a) => self.atom(*a, true)?,
            Node::WX(a) => self.atom(*a, false)?,
            &Node::U(a, b) | &Node::W(a, b) => {
                let strong = matches!(arena.node(f), Node::U(..));
                let (pa, pb) = (self.prog(a)?, self.prog(b)?);
                let again = self.atom(f, strong)?;
                let stay = self.bdd.and(pa, again)?;
                self.bdd.or(pb, stay)?
            }
            &Node::R(a, b) | &Node::M(a, b) => {
                let strong = matches!(arena.node(f), Node::M(..));
                let (pa, pb) = (self.prog(a)?, self.prog(b)?);
                let again = self.atom(f, strong)?;
                let stay = self.bdd.or(pa, again)?;
                self.bdd.and(pb, stay)?
            }
        };
        self.prog_memo[f as usize] = r;
        Ok(r)
    }

    /// The successor function of state `s`: `s` with every obligation replaced by its
    /// progression. Memoised globally: the substitution never changes.
    pub(crate) fn successors(&mut self, s: NodeId) -> Result<NodeId, LtlError> {
        if s == TRUE || s == FALSE {
            return Ok(s);
        }
        if let Some(&r) = self.compose_memo.get(&s) {
            return Ok(r);
        }
        let n = self.bdd.node(s);
        let (f, _) = self.atoms[(n.var - ATOM_BASE) as usize];
        let p = self.prog(f)?;
        let hi = self.successors(n.hi)?;
        let lo = self.successors(n.lo)?;
        let r = self.bdd.ite(p, hi, lo)?;
        self.compose_memo.insert(s, r);
        Ok(r)
    }

    /// Whether the trace may end in state `s`: strong obligations fail, weak hold.
    pub(crate) fn accepting(&mut self, s: NodeId) -> bool {
        if s == TRUE || s == FALSE {
            return s == TRUE;
        }
        if let Some(&a) = self.accept_memo.get(&s) {
            return a;
        }
        let n = self.bdd.node(s);
        let strong = self.atoms[(n.var - ATOM_BASE) as usize].1;
        let a = self.accepting(if strong { n.lo } else { n.hi });
        self.accept_memo.insert(s, a);
        a
    }

    pub(crate) fn too_many_states(&self) -> LtlError {
        LtlError::TooLarge {
            what: "DFA states before minimisation (Limits::max_states)",
            limit: self.limits.max_states,
        }
    }
}

/// Explores every state reachable from `init` over all letters, then minimises.
pub(crate) fn build_symbolic(
    b: &mut Builder<'_>,
    init: NodeId,
    names: Vec<String>,
) -> Result<Dfa, LtlError> {
    let mut states: Vec<NodeId> = vec![init];
    let mut index: HashMap<NodeId, u32, FxBuild> = HashMap::default();
    index.insert(init, 0);
    let mut succ: Vec<NodeId> = Vec::new();
    let mut accepting: Vec<bool> = Vec::new();
    // Stamp per BDD node: the last state whose successor DAG visited it.
    let mut seen: Vec<u32> = Vec::new();
    let mut stack: Vec<NodeId> = Vec::new();
    let mut i = 0;
    while i < states.len() {
        let s = states[i];
        accepting.push(b.accepting(s));
        let r = b.successors(s)?;
        succ.push(r);
        seen.resize(b.bdd.len(), u32::MAX);
        stack.push(r);
        while let Some(n) = stack.pop() {
            if seen[n as usize] == i as u32 {
                continue;
            }
            seen[n as usize] = i as u32;
            if b.bdd.below_props(n) {
                if let std::collections::hash_map::Entry::Vacant(v) = index.entry(n) {
                    if states.len() >= b.limits.max_states {
                        return Err(b.too_many_states());
                    }
                    v.insert(states.len() as u32);
                    states.push(n);
                }
            } else {
                let node = b.bdd.node(n);
                stack.push(node.hi);
                stack.push(node.lo);
            }
        }
        i += 1;
    }
    let mut leaf_state = vec![u32::MAX; b.bdd.len()];
    for (k, &s) in states.iter().enumerate() {
        leaf_state[s as usize] = k as u32;
    }
    let min = minimize::refine_symbolic(&b.bdd, &succ, &accepting, &leaf_state);
    min.into_dfa(names, b.limits.max_edges)
}

/// Fewest transitions from each state to an accepting one, by BFS backwards over
/// `preds`; `None` where acceptance is unreachable.
pub(crate) fn distances(accepting: &[bool], preds: &[Vec<u32>]) -> Vec<Option<u32>> {
    let mut dist = vec![None; accepting.len()];
    let mut queue = std::collections::VecDeque::new();
    for (s, &a) in accepting.iter().enumerate() {
        if a {
            dist[s] = Some(0);
            queue.push_back(s);
        }
    }
    while let Some(s) = queue.pop_front() {
        let d = dist[s].unwrap_or(0) + 1;
        for &p in &preds[s] {
            if dist[p as usize].is_none() {
                dist[p as usize] = Some(d);
                queue.push_back(p as usize);
            }
        }
    }
    dist
}
