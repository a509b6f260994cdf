//! Minimisation by partition refinement (Moore): split blocks by (accepting, the
//! function letter -> block of successor) until no block splits.
//!
//! Symbolically, a state's function is the proposition part of its successor BDD
//! with each leaf replaced by its block: hash-consed as a multi-terminal BDD, it is
//! canonical, so equal signatures are equal ids. Nodes of that part are shared
//! between states in the BDD, and each is mapped once per round.

use std::collections::{HashMap, VecDeque};

use super::LtlError;
use super::bdd::{Bdd, FALSE, NodeId, NodeLimit};
use super::dfa::{Cube, Dfa, DfaState, Edge, distances};
use super::fxhash::FxBuild;

/// Multi-terminal ids with this bit set are leaves holding a block id.
const LEAF: u32 = 1 << 31;

#[derive(Debug, Default)]
struct Mtbdd {
    nodes: Vec<(u32, u32, u32)>,
    unique: HashMap<(u32, u32, u32), u32, FxBuild>,
}

impl Mtbdd {
    fn mk(&mut self, var: u32, lo: u32, hi: u32) -> u32 {
        if lo == hi {
            return lo;
        }
        if let Some(&n) = self.unique.get(&(var, lo, hi)) {
            return n;
        }
        let n = self.nodes.len() as u32;
        self.nodes.push((var, lo, hi));
        self.unique.insert((var, lo, hi), n);
        n
    }

    fn clear(&mut self) {
        self.nodes.clear();
        self.unique.clear();
    }

    /// Paths from `root` as (cube, block), `!v` branch before `v`; `Err` once `out`
    /// would exceed `max` entries.
    fn paths(&self, root: u32, out: &mut Vec<(Cube, u32)>, max: usize) -> Result<(), ()> {
        let mut stack = vec![(root, Cube::default())];
        while let Some((n, cube)) = stack.pop() {
            if n & LEAF != 0 {
                if out.len() >= max {
                    return Err(());
                }
                out.push((cube, n & !LEAF));
                continue;
            }
            let (var, lo, hi) = self.nodes[n as usize];
            let bit = 1u64 << var;
            stack.push((
                hi,
                Cube {
                    must_true: cube.must_true | bit,
                    ..cube
                },
            ));
            stack.push((
                lo,
                Cube {
                    must_false: cube.must_false | bit,
                    ..cube
                },
            ));
        }
        Ok(())
    }
}

/// The stable partition and each state's final signature.
#[derive(Debug)]
pub(crate) struct SymbolicMin {
    block: Vec<u32>,
    accepting: Vec<bool>,
    roots: Vec<u32>,
    mt: Mtbdd,
}

/// Block ids by first appearance of each signature, and how many there are.
fn number<K: std::hash::Hash + Eq>(sigs: impl Iterator<Item = K>) -> (Vec<u32>, usize) {
    let mut ids: HashMap<K, u32, FxBuild> = HashMap::default();
    let block = sigs
        .map(|k| {
            let n = ids.len() as u32;
            *ids.entry(k).or_insert(n)
        })
        .collect();
    (block, ids.len())
}

/// `succ[s]` is state `s`'s successor BDD; `leaf_state[n]` the state whose BDD is
/// node `n` (every leaf below the proposition levels of a `succ` is a state).
pub(crate) fn refine_symbolic(
    bdd: &Bdd,
    succ: &[NodeId],
    accepting: &[bool],
    leaf_state: &[u32],
) -> SymbolicMin {
    let (mut block, mut count) = number(accepting.iter());
    let mut mt = Mtbdd::default();
    let mut memo_round = vec![u32::MAX; bdd.len()];
    let mut memo_val = vec![0u32; bdd.len()];
    let mut roots = vec![0u32; succ.len()];
    let mut round = 0u32;
    loop {
        mt.clear();
        for (s, &r) in succ.iter().enumerate() {
            roots[s] = signature(
                bdd,
                r,
                &block,
                leaf_state,
                round,
                &mut memo_round,
                &mut memo_val,
                &mut mt,
            );
        }
        let (next, next_count) = number(accepting.iter().zip(roots.iter()));
        // Refinement only splits blocks: an unchanged count is an unchanged partition,
        // and `roots` already refer to the blocks of `block`.
        if next_count == count {
            break;
        }
        block = next;
        count = next_count;
        round += 1;
    }
    SymbolicMin {
        block,
        accepting: accepting.to_vec(),
        roots,
        mt,
    }
}

#[allow(clippy::too_many_arguments)]
fn signature(
    bdd: &Bdd,
    n: NodeId,
    block: &[u32],
    leaf_state: &[u32],
    round: u32,
    memo_round: &mut [u32],
    memo_val: &mut [u32],
    mt: &mut Mtbdd,
) -> u32 {
    if bdd.below_props(n) {
        return LEAF | block[leaf_state[n as usize] as usize];
    }
    if memo_round[n as usize] == round {
        return memo_val[n as usize];
    }
    let node = bdd.node(n);
    let lo = signature(
        bdd, node.lo, block, leaf_state, round, memo_round, memo_val, mt,
    );
    let hi = signature(
        bdd, node.hi, block, leaf_state, round, memo_round, memo_val, mt,
    );
    let r = mt.mk(node.var, lo, hi);
    memo_round[n as usize] = round;
    memo_val[n as usize] = r;
    r
}

impl SymbolicMin {
    /// The quotient DFA, numbered breadth first from the initial state's block.
    pub(crate) fn into_dfa(self, names: Vec<String>, max_edges: usize) -> Result<Dfa, LtlError> {
        let nblocks = self
            .block
            .iter()
            .map(|&b| b as usize + 1)
            .max()
            .unwrap_or(0);
        let mut rep = vec![usize::MAX; nblocks];
        for (s, &b) in self.block.iter().enumerate() {
            if rep[b as usize] == usize::MAX {
                rep[b as usize] = s;
            }
        }
        let mut order = vec![u32::MAX; nblocks];
        let mut bfs = vec![self.block[0]];
        order[self.block[0] as usize] = 0;
        let mut edges_of: Vec<Vec<(Cube, u32)>> = Vec::with_capacity(nblocks);
        let mut i = 0;
        let mut edges = 0;
        while i < bfs.len() {
            let mut paths = Vec::new();
            let root = self.roots[rep[bfs[i] as usize]];
            self.mt
                .paths(root, &mut paths, max_edges - edges)
                .map_err(|()| LtlError::TooLarge {
                    what: "cube-guarded edges (Limits::max_edges)",
                    limit: max_edges,
                })?;
            edges += paths.len();
            for &(_, b) in &paths {
                if order[b as usize] == u32::MAX {
                    order[b as usize] = bfs.len() as u32;
                    bfs.push(b);
                }
            }
            edges_of.push(paths);
            i += 1;
        }
        let accepting: Vec<bool> = bfs
            .iter()
            .map(|&b| self.accepting[rep[b as usize]])
            .collect();
        let mut preds = vec![Vec::new(); bfs.len()];
        for (s, es) in edges_of.iter().enumerate() {
            for &(_, b) in es {
                preds[order[b as usize] as usize].push(s as u32);
            }
        }
        let dist = distances(&accepting, &preds);
        let states = edges_of
            .into_iter()
            .enumerate()
            .map(|(s, es)| DfaState {
                accepting: accepting[s],
                dead: dist[s].is_none(),
                distance: dist[s],
                edges: es
                    .into_iter()
                    .map(|(guard, b)| Edge {
                        guard,
                        to: order[b as usize],
                    })
                    .collect(),
            })
            .collect();
        Ok(Dfa { names, states })
    }
}

/// Rewrites every state's guards so that each target reached by several cubes gets
/// an irredundant cover of their union instead (`a & b`, `!a & b` → `b`). Different
/// targets' guards stay disjoint; one target's cubes may overlap, which is harmless
/// in a DFA. Deterministic, so canonical DFAs stay canonical.
pub(crate) fn compact_guards(dfa: &mut Dfa, max_bdd_nodes: usize) -> Result<(), NodeLimit> {
    let mut bdd = Bdd::new(max_bdd_nodes);
    for st in &mut dfa.states {
        let mut slot: HashMap<u32, usize, FxBuild> = HashMap::default();
        let mut groups: Vec<(u32, Vec<Cube>)> = Vec::new();
        for e in &st.edges {
            let k = *slot.entry(e.to).or_insert_with(|| {
                groups.push((e.to, Vec::new()));
                groups.len() - 1
            });
            groups[k].1.push(e.guard);
        }
        if groups.len() == st.edges.len() {
            continue;
        }
        let mut edges = Vec::with_capacity(groups.len());
        for (to, cs) in groups {
            if cs.len() == 1 {
                edges.push(Edge { guard: cs[0], to });
                continue;
            }
            let mut guard = FALSE;
            for c in cs {
                let cb = bdd.cube(c)?;
                guard = bdd.or(guard, cb)?;
            }
            edges.extend(bdd.isop(guard)?.into_iter().map(|guard| Edge { guard, to }));
        }
        st.edges = edges;
    }
    Ok(())
}

/// Moore refinement of a dense table (`next[s * letters + l]`). Returns the block of
/// every state and the number of blocks.
pub(crate) fn refine_dense(next: &[u32], letters: usize, accepting: &[bool]) -> (Vec<u32>, usize) {
    let (mut block, mut count) = number(accepting.iter());
    let n = accepting.len();
    let mut sig = vec![0u32; n * (letters + 1)];
    loop {
        for s in 0..n {
            let row = &mut sig[s * (letters + 1)..(s + 1) * (letters + 1)];
            row[0] = block[s];
            for l in 0..letters {
                row[l + 1] = block[next[s * letters + l] as usize];
            }
        }
        let (next_block, next_count) = number(sig.chunks(letters + 1));
        if next_count == count {
            return (block, count);
        }
        block = next_block;
        count = next_count;
    }
}

/// Renumbers the quotient by `block` breadth first from `initial`'s block, successors
/// in letter order. Returns (accepting, next) of the quotient.
pub(crate) fn quotient_dense(
    next: &[u32],
    letters: usize,
    accepting: &[bool],
    block: &[u32],
    count: usize,
    initial: u32,
) -> (Vec<bool>, Vec<u32>) {
    let mut rep = vec![usize::MAX; count];
    for (s, &b) in block.iter().enumerate() {
        if rep[b as usize] == usize::MAX {
            rep[b as usize] = s;
        }
    }
    let mut order = vec![u32::MAX; count];
    let mut bfs = VecDeque::from([block[initial as usize]]);
    let mut seq = Vec::with_capacity(count);
    order[block[initial as usize] as usize] = 0;
    while let Some(b) = bfs.pop_front() {
        seq.push(b);
        let r = rep[b as usize];
        for l in 0..letters {
            let t = block[next[r * letters + l] as usize];
            if order[t as usize] == u32::MAX {
                order[t as usize] = (seq.len() + bfs.len()) as u32;
                bfs.push_back(t);
            }
        }
    }
    let acc = seq.iter().map(|&b| accepting[rep[b as usize]]).collect();
    let mut out = Vec::with_capacity(seq.len() * letters);
    for &b in &seq {
        let r = rep[b as usize];
        for l in 0..letters {
            out.push(order[block[next[r * letters + l] as usize] as usize]);
        }
    }
    (acc, out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn c(t: u64, f: u64) -> Cube {
        Cube {
            must_true: t,
            must_false: f,
        }
    }

    #[test]
    fn compaction_merges_cubes_of_one_target() {
        // a&b, !a&b -> 1 become b; a&!b -> 0 and !a&!b -> 2 stay.
        let edges = [
            (c(0b11, 0), 1),
            (c(0b01, 0b10), 0),
            (c(0b10, 0b01), 1),
            (c(0, 0b11), 2),
        ];
        let st = DfaState {
            accepting: false,
            dead: false,
            distance: Some(1),
            edges: edges
                .iter()
                .map(|&(guard, to)| Edge { guard, to })
                .collect(),
        };
        let mut d = Dfa {
            names: vec!["a".into(), "b".into()],
            states: vec![st],
        };
        compact_guards(&mut d, 1 << 10).unwrap();
        let got: Vec<(Cube, u32)> = d.states[0].edges.iter().map(|e| (e.guard, e.to)).collect();
        assert_eq!(
            got,
            vec![(c(0b10, 0), 1), (c(0b01, 0b10), 0), (c(0, 0b11), 2)]
        );
    }

    #[test]
    fn dense_refinement_merges_equivalent_states() {
        // Over one letter: 0 -> 1 -> 2 -> 2, with 1 and 2 accepting: 1 and 2 merge.
        let next = [1, 2, 2];
        let (block, count) = refine_dense(&next, 1, &[false, true, true]);
        assert_eq!(count, 2);
        assert_eq!(block[1], block[2]);
        let (acc, q) = quotient_dense(&next, 1, &[false, true, true], &block, count, 0);
        assert_eq!((acc, q), (vec![false, true], vec![1, 1]));
    }
}
