//! An independent LTLf evaluator: the semantics written out directly over the parsed
//! formula (no NNF, no progression), the ground truth the DFA is tested against.
//! Exponential in the worst case; meant for short traces in tests.

use super::parse::{Ast, AstId, Formula};

/// Whether `f` holds on the non-empty `trace` at position 0; `bits[k]` is the label
/// bit of the formula's `k`-th proposition (see [`Formula::bind`]).
pub fn holds(f: &Formula, bits: &[u8], trace: &[u64]) -> bool {
    !trace.is_empty() && at(f, bits, trace, f.root(), 0)
}

fn at(f: &Formula, bits: &[u8], t: &[u64], id: AstId, i: usize) -> bool {
    let ev = |id: AstId, i: usize| at(f, bits, t, id, i);
    let n = t.len();
    match f.node(id) {
        Ast::True => true,
        Ast::False => false,
        Ast::Prop(k) => bits.get(*k as usize).is_some_and(|&b| t[i] >> b & 1 == 1),
        Ast::Not(a) => !ev(*a, i),
        Ast::And(v) => v.iter().all(|&a| ev(a, i)),
        Ast::Or(v) => v.iter().any(|&a| ev(a, i)),
        Ast::Implies(a, b) => !ev(*a, i) || ev(*b, i),
        Ast::Equiv(a, b) => ev(*a, i) == ev(*b, i),
        // Strong next: a next position must exist.
        Ast::X(a) => i + 1 < n && ev(*a, i + 1),
        // Weak next: true at the last position.
        Ast::WX(a) => i + 1 >= n || ev(*a, i + 1),
        Ast::F(a) => (i..n).any(|j| ev(*a, j)),
        Ast::G(a) => (i..n).all(|j| ev(*a, j)),
        // b at some j >= i, a at every i <= k < j.
        Ast::U(a, b) => until(&ev, i, n, *a, *b),
        // a R b = !(!a U !b): b holds up to and including the first a, or forever.
        Ast::R(a, b) => (i..n).all(|j| ev(*b, j) || (i..j).any(|k| ev(*a, k))),
        // a W b = (a U b) | G a.
        Ast::W(a, b) => until(&ev, i, n, *a, *b) || (i..n).all(|j| ev(*a, j)),
        // a M b = b U (a & b).
        Ast::M(a, b) => (i..n).any(|j| ev(*a, j) && ev(*b, j) && (i..j).all(|k| ev(*b, k))),
    }
}

fn until(ev: &dyn Fn(AstId, usize) -> bool, i: usize, n: usize, a: AstId, b: AstId) -> bool {
    (i..n).any(|j| ev(b, j) && (i..j).all(|k| ev(a, k)))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ltl::parse;

    fn h(text: &str, trace: &[u64]) -> bool {
        let f = parse(text).unwrap();
        let bits = f.bind(&["a", "b"]).unwrap();
        holds(&f, &bits, trace)
    }

    #[test]
    fn next_operators_at_the_end() {
        assert!(!h("X true", &[0]));
        assert!(h("WX false", &[0]));
        assert!(h("X a", &[0, 1]));
        assert!(!h("X G a", &[1]));
        assert!(h("WX G a", &[1]));
    }

    #[test]
    fn binary_operators() {
        assert!(h("a U b", &[1, 1, 2]));
        assert!(!h("a U b", &[1, 1, 1]));
        assert!(h("a W b", &[1, 1, 1]));
        assert!(h("a R b", &[2, 2]));
        assert!(h("a R b", &[2, 3, 0]));
        assert!(!h("a M b", &[2, 2]));
        assert!(h("a M b", &[2, 3, 0]));
        assert!(h("F a & G !b", &[0, 1]));
    }
}
