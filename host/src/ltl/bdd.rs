//! A small reduced ordered BDD package, used to represent DFA states canonically.
//!
//! Variables `0..64` are the propositions (label bits), ordered first; variables from
//! [`ATOM_BASE`] on are the automaton's next-step obligations. With propositions on
//! top, every path through the proposition levels of a successor BDD is a cube guard
//! and the node where it leaves them is the successor state.

use std::collections::HashMap;

use super::dfa::Cube;
use super::fxhash::FxBuild;

pub(crate) type NodeId = u32;
pub(crate) const FALSE: NodeId = 0;
pub(crate) const TRUE: NodeId = 1;
/// First variable that is an obligation rather than a proposition.
pub(crate) const ATOM_BASE: u32 = 64;
/// The variable of the terminals: below every real variable.
const TERMINAL_VAR: u32 = u32::MAX;
/// Entries of the ite cache before it is dropped, bounding its memory.
const ITE_MEMO_MAX: usize = 1 << 22;

/// The node table is full; holds the limit.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct NodeLimit(pub usize);

#[derive(Debug, Clone, Copy)]
pub(crate) struct Node {
    pub var: u32,
    pub lo: NodeId,
    pub hi: NodeId,
}

#[derive(Debug)]
pub(crate) struct Bdd {
    nodes: Vec<Node>,
    unique: HashMap<(u32, NodeId, NodeId), NodeId, FxBuild>,
    ite_memo: HashMap<(NodeId, NodeId, NodeId), NodeId, FxBuild>,
    isop_memo: HashMap<(NodeId, NodeId), (NodeId, Vec<Cube>), FxBuild>,
    max_nodes: usize,
}

impl Bdd {
    pub(crate) fn new(max_nodes: usize) -> Self {
        let t = Node {
            var: TERMINAL_VAR,
            lo: FALSE,
            hi: FALSE,
        };
        Bdd {
            nodes: vec![
                t,
                Node {
                    lo: TRUE,
                    hi: TRUE,
                    ..t
                },
            ],
            unique: HashMap::default(),
            ite_memo: HashMap::default(),
            isop_memo: HashMap::default(),
            max_nodes,
        }
    }

    #[inline]
    pub(crate) fn node(&self, n: NodeId) -> Node {
        self.nodes[n as usize]
    }

    #[inline]
    pub(crate) fn var(&self, n: NodeId) -> u32 {
        self.nodes[n as usize].var
    }

    pub(crate) fn len(&self) -> usize {
        self.nodes.len()
    }

    /// True when `n` is a terminal or tests an obligation: no proposition below it.
    #[inline]
    pub(crate) fn below_props(&self, n: NodeId) -> bool {
        self.var(n) >= ATOM_BASE
    }

    pub(crate) fn mk(&mut self, var: u32, lo: NodeId, hi: NodeId) -> Result<NodeId, NodeLimit> {
        if lo == hi {
            return Ok(lo);
        }
        if let Some(&n) = self.unique.get(&(var, lo, hi)) {
            return Ok(n);
        }
        if self.nodes.len() >= self.max_nodes {
            return Err(NodeLimit(self.max_nodes));
        }
        let n = self.nodes.len() as NodeId;
        self.nodes.push(Node { var, lo, hi });
        self.unique.insert((var, lo, hi), n);
        Ok(n)
    }

    pub(crate) fn var_node(&mut self, var: u32) -> Result<NodeId, NodeLimit> {
        self.mk(var, FALSE, TRUE)
    }

    #[inline]
    fn cofactors(&self, n: NodeId, var: u32) -> (NodeId, NodeId) {
        let node = self.node(n);
        if node.var == var {
            (node.lo, node.hi)
        } else {
            (n, n)
        }
    }

    /// If-then-else: `(f & g) | (!f & h)`. Recursion depth is at most the number of
    /// variables, which the compiler caps.
    pub(crate) fn ite(&mut self, f: NodeId, g: NodeId, h: NodeId) -> Result<NodeId, NodeLimit> {
        if f == TRUE || g == h {
            return Ok(g);
        }
        if f == FALSE {
            return Ok(h);
        }
        if g == TRUE && h == FALSE {
            return Ok(f);
        }
        // Normalise the operands so more calls share a memo entry.
        let (g, h) = (
            if g == f { TRUE } else { g },
            if h == f { FALSE } else { h },
        );
        if let Some(&r) = self.ite_memo.get(&(f, g, h)) {
            return Ok(r);
        }
        let v = self.var(f).min(self.var(g)).min(self.var(h));
        let (f0, f1) = self.cofactors(f, v);
        let (g0, g1) = self.cofactors(g, v);
        let (h0, h1) = self.cofactors(h, v);
        let lo = self.ite(f0, g0, h0)?;
        let hi = self.ite(f1, g1, h1)?;
        let r = self.mk(v, lo, hi)?;
        if self.ite_memo.len() >= ITE_MEMO_MAX {
            // Only a cache: dropping it costs time, never correctness.
            self.ite_memo.clear();
        }
        self.ite_memo.insert((f, g, h), r);
        Ok(r)
    }

    pub(crate) fn and(&mut self, a: NodeId, b: NodeId) -> Result<NodeId, NodeLimit> {
        self.ite(a, b, FALSE)
    }

    pub(crate) fn or(&mut self, a: NodeId, b: NodeId) -> Result<NodeId, NodeLimit> {
        self.ite(a, TRUE, b)
    }

    #[cfg(test)]
    pub(crate) fn not(&mut self, a: NodeId) -> Result<NodeId, NodeLimit> {
        self.ite(a, FALSE, TRUE)
    }

    /// The BDD of a cube over the propositions.
    pub(crate) fn cube(&mut self, c: Cube) -> Result<NodeId, NodeLimit> {
        let mut n = TRUE;
        // Build bottom-up: highest variable first.
        for v in (0..ATOM_BASE).rev() {
            let bit = 1u64 << v;
            if c.must_true & bit != 0 {
                n = self.mk(v, FALSE, n)?;
            } else if c.must_false & bit != 0 {
                n = self.mk(v, n, FALSE)?;
            }
        }
        Ok(n)
    }

    /// An irredundant sum of products of `f` (a function of the propositions only),
    /// by Minato-Morreale: fewer, larger cubes than the BDD's paths, and
    /// deterministic, so canonical DFAs keep canonical guards.
    pub(crate) fn isop(&mut self, f: NodeId) -> Result<Vec<Cube>, NodeLimit> {
        Ok(self.isop_between(f, f)?.1)
    }

    /// A cover `g` with `lower <= g <= upper`, as (BDD of `g`, cubes).
    fn isop_between(
        &mut self,
        lower: NodeId,
        upper: NodeId,
    ) -> Result<(NodeId, Vec<Cube>), NodeLimit> {
        if lower == FALSE {
            return Ok((FALSE, Vec::new()));
        }
        if upper == TRUE {
            return Ok((TRUE, vec![Cube::default()]));
        }
        if let Some(r) = self.isop_memo.get(&(lower, upper)) {
            return Ok(r.clone());
        }
        let v = self.var(lower).min(self.var(upper));
        let (l0, l1) = self.cofactors(lower, v);
        let (u0, u1) = self.cofactors(upper, v);
        // Cubes that must mention !v: in l0 but outside u1; likewise v.
        let nu1 = self.ite(u1, FALSE, TRUE)?;
        let nu0 = self.ite(u0, FALSE, TRUE)?;
        let need0 = self.and(l0, nu1)?;
        let need1 = self.and(l1, nu0)?;
        let (f0, c0) = self.isop_between(need0, u0)?;
        let (f1, c1) = self.isop_between(need1, u1)?;
        // What is left is covered by cubes without v.
        let nf0 = self.ite(f0, FALSE, TRUE)?;
        let nf1 = self.ite(f1, FALSE, TRUE)?;
        let rest0 = self.and(l0, nf0)?;
        let rest1 = self.and(l1, nf1)?;
        let rest = self.or(rest0, rest1)?;
        let both = self.and(u0, u1)?;
        let (fs, cs) = self.isop_between(rest, both)?;
        let bit = 1u64 << v;
        let mut cubes = Vec::with_capacity(c0.len() + c1.len() + cs.len());
        cubes.extend(c0.into_iter().map(|c| Cube {
            must_false: c.must_false | bit,
            ..c
        }));
        cubes.extend(c1.into_iter().map(|c| Cube {
            must_true: c.must_true | bit,
            ..c
        }));
        cubes.extend(cs);
        let hi = self.or(f1, fs)?;
        let lo = self.or(f0, fs)?;
        let g = self.mk(v, lo, hi)?;
        self.isop_memo.insert((lower, upper), (g, cubes.clone()));
        Ok((g, cubes))
    }

    /// Follows `letter`'s bits through the proposition levels of `n`.
    #[inline]
    pub(crate) fn walk(&self, mut n: NodeId, letter: u64) -> NodeId {
        loop {
            let node = self.node(n);
            if node.var >= ATOM_BASE {
                return n;
            }
            n = if letter >> node.var & 1 == 1 {
                node.hi
            } else {
                node.lo
            };
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn canonical_and_reduced() {
        let mut b = Bdd::new(1 << 16);
        let x = b.var_node(0).unwrap();
        let y = b.var_node(1).unwrap();
        let xy = b.and(x, y).unwrap();
        let yx = b.and(y, x).unwrap();
        assert_eq!(xy, yx);
        let nx = b.not(x).unwrap();
        assert_eq!(b.or(x, nx), Ok(TRUE));
        assert_eq!(b.and(x, nx), Ok(FALSE));
        // De Morgan gives the same node.
        let ny = b.not(y).unwrap();
        let l = b.or(nx, ny).unwrap();
        let r = b.not(xy).unwrap();
        assert_eq!(l, r);
        assert_eq!(b.walk(xy, 0b11), TRUE);
        assert_eq!(b.walk(xy, 0b01), FALSE);
    }

    #[test]
    fn isop_finds_large_cubes() {
        let mut b = Bdd::new(1 << 16);
        let x = b.var_node(0).unwrap();
        let y = b.var_node(1).unwrap();
        let z = b.var_node(2).unwrap();
        // x | (y & z): two cubes.
        let yz = b.and(y, z).unwrap();
        let f = b.or(x, yz).unwrap();
        let cover = b.isop(f).unwrap();
        assert_eq!(cover.len(), 2);
        let mut g = FALSE;
        for c in &cover {
            let cb = b.cube(*c).unwrap();
            g = b.or(g, cb).unwrap();
        }
        assert_eq!(g, f);
        assert_eq!(b.isop(TRUE).unwrap(), vec![Cube::default()]);
        assert!(b.isop(FALSE).unwrap().is_empty());
    }

    #[test]
    fn node_limit_is_an_error() {
        let mut b = Bdd::new(4);
        let x = b.var_node(0).unwrap();
        let y = b.var_node(1).unwrap();
        assert_eq!(b.and(x, y), Err(NodeLimit(4)));
    }
}
