//! Negation normal form over a hash-consed arena.
//!
//! Equal subformulas get equal ids, `&`/`|` operands are flattened, sorted and
//! deduplicated, so the progression below is memoised per subformula and the
//! automaton's atoms are shared. `F a` is kept as `true U a` and `G a` as
//! `false R a`: one rule each in progression.

use std::collections::HashMap;

use super::fxhash::FxBuild;
use super::parse::{Ast, AstId, Formula};

/// Index of a node in an [`Arena`].
pub(crate) type Fid = u32;

#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub(crate) enum Node {
    True,
    False,
    /// Proposition (label bit) and polarity.
    Lit(u8, bool),
    And(Box<[Fid]>),
    Or(Box<[Fid]>),
    X(Fid),
    WX(Fid),
    U(Fid, Fid),
    R(Fid, Fid),
    W(Fid, Fid),
    M(Fid, Fid),
}

#[derive(Debug, Default)]
pub(crate) struct Arena {
    nodes: Vec<Node>,
    ids: HashMap<Node, Fid, FxBuild>,
}

impl Arena {
    pub(crate) fn node(&self, f: Fid) -> &Node {
        &self.nodes[f as usize]
    }

    pub(crate) fn len(&self) -> usize {
        self.nodes.len()
    }

    fn intern(&mut self, n: Node) -> Fid {
        if let Some(&id) = self.ids.get(&n) {
            return id;
        }
        let id = self.nodes.len() as Fid;
        self.nodes.push(n.clone());
        self.ids.insert(n, id);
        id
    }

    pub(crate) fn tt(&mut self) -> Fid {
        self.intern(Node::True)
    }

    pub(crate) fn ff(&mut self) -> Fid {
        self.intern(Node::False)
    }

    /// `&` (when `and`) or `|` of `ops`, flattened, sorted, deduplicated, with
    /// constants absorbed and `p` against `!p` folded.
    fn junction(&mut self, and: bool, ops: Vec<Fid>) -> Fid {
        let (unit, zero) = if and {
            (Node::True, Node::False)
        } else {
            (Node::False, Node::True)
        };
        let mut flat = Vec::with_capacity(ops.len());
        for op in ops {
            match self.node(op) {
                n if *n == unit => {}
                n if *n == zero => return self.intern(zero),
                Node::And(v) if and => flat.extend_from_slice(v),
                Node::Or(v) if !and => flat.extend_from_slice(v),
                _ => flat.push(op),
            }
        }
        flat.sort_unstable();
        flat.dedup();
        let lits: Vec<(u8, bool)> = flat
            .iter()
            .filter_map(|&f| match self.node(f) {
                Node::Lit(p, s) => Some((*p, *s)),
                _ => None,
            })
            .collect();
        if lits.iter().any(|&(p, s)| lits.contains(&(p, !s))) {
            return self.intern(zero);
        }
        match flat.len() {
            0 => self.intern(unit),
            1 => flat[0],
            _ if and => self.intern(Node::And(flat.into())),
            _ => self.intern(Node::Or(flat.into())),
        }
    }

    pub(crate) fn and(&mut self, ops: Vec<Fid>) -> Fid {
        self.junction(true, ops)
    }

    pub(crate) fn or(&mut self, ops: Vec<Fid>) -> Fid {
        self.junction(false, ops)
    }

    pub(crate) fn mk(&mut self, n: Node) -> Fid {
        self.intern(n)
    }
}

/// Converts `f` to NNF in `arena`; `bits[k]` is the label bit of the formula's `k`-th
/// proposition. Memoised per (node, polarity): `<->` duplicates its operands under
/// both polarities, which would otherwise double the work at every nesting level.
pub(crate) fn to_nnf(arena: &mut Arena, f: &Formula, bits: &[u8]) -> Fid {
    let mut memo: HashMap<(AstId, bool), Fid, FxBuild> = HashMap::default();
    nnf(arena, f, bits, f.root(), false, &mut memo)
}

fn nnf(
    a: &mut Arena,
    f: &Formula,
    bits: &[u8],
    id: AstId,
    neg: bool,
    memo: &mut HashMap<(AstId, bool), Fid, FxBuild>,
) -> Fid {
    if let Some(&r) = memo.get(&(id, neg)) {
        return r;
    }
    let mut go = |a: &mut Arena, id: AstId, neg: bool| nnf(a, f, bits, id, neg, memo);
    let r = match f.node(id) {
        Ast::True if neg => a.ff(),
        Ast::True => a.tt(),
        Ast::False if neg => a.tt(),
        Ast::False => a.ff(),
        Ast::Prop(k) => {
            let bit = bits.get(*k as usize).copied().unwrap_or(0);
            a.mk(Node::Lit(bit, !neg))
        }
        Ast::Not(x) => go(a, *x, !neg),
        Ast::And(v) | Ast::Or(v) => {
            let is_and = matches!(f.node(id), Ast::And(_)) != neg;
            let ops: Vec<Fid> = v.iter().map(|&x| go(a, x, neg)).collect();
            a.junction(is_and, ops)
        }
        Ast::Implies(x, y) => {
            // x -> y = !x | y; negated: x & !y.
            let (nx, y2) = (go(a, *x, !neg), go(a, *y, neg));
            if neg {
                a.and(vec![nx, y2])
            } else {
                a.or(vec![nx, y2])
            }
        }
        Ast::Equiv(x, y) => {
            // x <-> y = (x & y) | (!x & !y); negated: (x & !y) | (!x & y).
            let (px, nx, py, ny) = (
                go(a, *x, false),
                go(a, *x, true),
                go(a, *y, false),
                go(a, *y, true),
            );
            let (l, r) = if neg {
                (a.and(vec![px, ny]), a.and(vec![nx, py]))
            } else {
                (a.and(vec![px, py]), a.and(vec![nx, ny]))
            };
            a.or(vec![l, r])
        }
        // Over finite traces !X x = WX !x and !WX x = X !x.
        Ast::X(x) => {
            let x = go(a, *x, neg);
            a.mk(if neg { Node::WX(x) } else { Node::X(x) })
        }
        Ast::WX(x) => {
            let x = go(a, *x, neg);
            a.mk(if neg { Node::X(x) } else { Node::WX(x) })
        }
        Ast::F(x) => {
            let x = go(a, *x, neg);
            if neg {
                let ff = a.ff();
                a.mk(Node::R(ff, x))
            } else {
                let tt = a.tt();
                a.mk(Node::U(tt, x))
            }
        }
        Ast::G(x) => {
            let x = go(a, *x, neg);
            if neg {
                let tt = a.tt();
                a.mk(Node::U(tt, x))
            } else {
                let ff = a.ff();
                a.mk(Node::R(ff, x))
            }
        }
        // Dualities: !(x U y) = !x R !y, !(x R y) = !x U !y, !(x W y) = !x M !y,
        // !(x M y) = !x W !y.
        Ast::U(x, y) | Ast::R(x, y) | Ast::W(x, y) | Ast::M(x, y) => {
            let (x, y) = (go(a, *x, neg), go(a, *y, neg));
            let n = match (f.node(id), neg) {
                (Ast::U(..), false) | (Ast::R(..), true) => Node::U(x, y),
                (Ast::R(..), false) | (Ast::U(..), true) => Node::R(x, y),
                (Ast::W(..), false) | (Ast::M(..), true) => Node::W(x, y),
                _ => Node::M(x, y),
            };
            a.mk(n)
        }
    };
    memo.insert((id, neg), r);
    r
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ltl::parse::parse;

    fn nnf_of(text: &str, arena: &mut Arena) -> Fid {
        let f = parse(text).unwrap();
        let names = ["a", "b", "c"];
        let bits = f.bind(&names).unwrap();
        to_nnf(arena, &f, &bits)
    }

    #[test]
    fn equal_formulas_share_ids() {
        let mut a = Arena::default();
        let x = nnf_of("F a & F b & a", &mut a);
        let y = nnf_of("a & (F b & F a) & a", &mut a);
        assert_eq!(x, y);
        assert_eq!(nnf_of("!G !a", &mut a), nnf_of("F a", &mut a));
        assert_eq!(nnf_of("a U b", &mut a), nnf_of("!(!a R !b)", &mut a));
        assert_eq!(nnf_of("!(a W b)", &mut a), nnf_of("!a M !b", &mut a));
        assert_eq!(nnf_of("!X a", &mut a), nnf_of("WX !a", &mut a));
        let ff = a.ff();
        assert_eq!(nnf_of("a & !a & b", &mut a), ff);
    }

    #[test]
    fn nested_equivalences_stay_linear() {
        let mut a = Arena::default();
        let text = "a".to_string() + &" <-> a".repeat(150);
        let _ = nnf_of(&text, &mut a);
        assert!(a.len() < 2000, "{}", a.len());
    }
}
