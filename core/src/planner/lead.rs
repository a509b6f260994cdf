//! The prior work's guide (Plaku 2012; Syclop and OMPL's LTLPlanner): tree expansion
//! along a *lead*, a cheapest path in the product <z, r> of the DFA and the
//! decomposition from the abstract state of the tree's most promising vertex to a goal
//! abstract state, under weights that the search keeps updating.
//!
//! Weights (Syclop's): entering <z, r> costs `len / ell * (1 + sel^2) / (1 + cov)`, with
//! `sel` the times the abstract state was selected (plus failure penalties), `cov` the
//! tree vertices in it, `len` the roadmap edge and `ell` the mean edge length. Abstract
//! states that were tried often without gaining vertices grow expensive, and the lead
//! moves elsewhere. The lead starts at a tree-holding abstract state of least DFA
//! distance to acceptance (uniformly among ties) and is recomputed every `lead_every`
//! iterations, or when 8 extensions in a row added nothing (the lead is exhausted).
//!
//! Each iteration picks a lead position biased toward later ones (density growing
//! linearly along the lead), falls back to the nearest earlier position that holds
//! tree vertices, takes a *random* vertex of that abstract state and extends it toward
//! a random point around the next lead region. The vehicle model, checks, plan
//! extraction, improvement and verification are the planner's, shared with the
//! equivalence-class guide; only the selection differs.
//!
//! Storage: one caller slice of `u32`, five per abstract state (distance bits,
//! predecessor, heap, heap position, the lead itself); the indexed binary heap keeps the
//! Dijkstra exact at `O(E log V)` per recomputation.

use rand_core::Rng;

use crate::decomposition::{Decomposition, RegionId};
use crate::dfa::{Dfa, StateId};

use super::abstraction::{Abstraction, Capacity, letters};
use super::tree::{NONE, Tree};
use super::{Env, Planner, PlannerStatus};

/// `u32` entries of lead storage per abstract state.
pub const LEAD_WORDS_PER_STATE: usize = 5;
/// Consecutive failed extensions after which the lead is recomputed.
const EXHAUSTED_AFTER: u32 = 8;
/// Heap position of a state not queued, and of a settled one.
const NOT_QUEUED: u32 = u32::MAX;
const SETTLED: u32 = u32::MAX - 1;

/// The lead and its Dijkstra's working arrays, over caller storage.
#[derive(Debug)]
pub struct Lead<'s> {
    dist: &'s mut [u32],
    pred: &'s mut [u32],
    heap: &'s mut [u32],
    pos: &'s mut [u32],
    path: &'s mut [u32],
    /// Abstract states on the current lead (`path[..len]`).
    pub len: usize,
    /// Iterations since the lead was computed, and failed extensions in a row.
    age: u32,
    fails: u32,
    /// Lead recomputations so far.
    pub computed: u32,
}

/// Splits `storage` into the lead's arrays for `na` abstract states; an empty lead
/// when `na` is 0 (the class guide does not need one).
impl<'s> Lead<'s> {
    pub fn new(storage: &'s mut [u32], na: usize) -> Result<Self, Capacity> {
        let need = na
            .checked_mul(LEAD_WORDS_PER_STATE)
            .ok_or(Capacity::AbstractStates)?;
        let st = storage.get_mut(..need).ok_or(Capacity::AbstractStates)?;
        // `st` holds 5 x `na`, so these never fail; checked so no panic path is linked.
        let cap = Capacity::AbstractStates;
        let (dist, st) = st.split_at_mut_checked(na).ok_or(cap)?;
        let (pred, st) = st.split_at_mut_checked(na).ok_or(cap)?;
        let (heap, st) = st.split_at_mut_checked(na).ok_or(cap)?;
        let (pos, path) = st.split_at_mut_checked(na).ok_or(cap)?;
        Ok(Lead {
            dist,
            pred,
            heap,
            pos,
            path,
            len: 0,
            age: 0,
            fails: 0,
            computed: 0,
        })
    }

    /// The counters of a lead between two slices ([`Lead::resume`]).
    pub(crate) fn counters(&self) -> [u32; 4] {
        [self.len as u32, self.age, self.fails, self.computed]
    }

    /// [`Lead::new`] over arrays a suspended planner's lead left in `storage`, with its
    /// counters; a length beyond the arrays is a capacity error, never a panic.
    pub(crate) fn resume(storage: &'s mut [u32], na: usize, c: [u32; 4]) -> Result<Self, Capacity> {
        let mut lead = Lead::new(storage, na)?;
        let [len, age, fails, computed] = c;
        if len as usize > lead.path.len() {
            return Err(Capacity::AbstractStates);
        }
        (lead.len, lead.age, lead.fails, lead.computed) = (len as usize, age, fails, computed);
        Ok(lead)
    }

    /// The lead's abstract state ids, from its start to the goal.
    pub fn states(&self) -> &[u32] {
        self.path.get(..self.len).unwrap_or(&[])
    }

    fn d(&self, a: usize) -> f32 {
        self.dist
            .get(a)
            .map_or(f32::INFINITY, |&b| f32::from_bits(b))
    }

    fn less(&self, i: usize, j: usize) -> bool {
        let a = self.heap.get(i).copied().unwrap_or(0) as usize;
        let b = self.heap.get(j).copied().unwrap_or(0) as usize;
        self.d(a) < self.d(b)
    }

    fn swap(&mut self, i: usize, j: usize) {
        // Heap positions are always in bounds; the guard keeps `swap`'s panic unlinked.
        if i.max(j) >= self.heap.len() {
            return;
        }
        self.heap.swap(i, j);
        for k in [i, j] {
            if let Some(&a) = self.heap.get(k)
                && let Some(p) = self.pos.get_mut(a as usize)
            {
                *p = k as u32;
            }
        }
    }

    fn sift_up(&mut self, mut i: usize) {
        while i > 0 {
            let p = (i - 1) / 2;
            if !self.less(i, p) {
                break;
            }
            self.swap(i, p);
            i = p;
        }
    }

    fn sift_down(&mut self, mut i: usize, n: usize) {
        loop {
            let (l, r) = (2 * i + 1, 2 * i + 2);
            let mut m = i;
            if l < n && self.less(l, m) {
                m = l;
            }
            if r < n && self.less(r, m) {
                m = r;
            }
            if m == i {
                break;
            }
            self.swap(i, m);
            i = m;
        }
    }

    /// Cheapest path under the current weights from `source` to a goal abstract state
    /// (an accepting DFA state, in `goal_region` when given). Returns whether one exists;
    /// the lead is then `states()`.
    #[allow(clippy::too_many_arguments)]
    pub fn compute(
        &mut self,
        abs: &Abstraction<'_>,
        tree: &Tree<'_>,
        dfa: &Dfa<'_>,
        dec: &Decomposition<'_>,
        goal_region: Option<RegionId>,
        source: usize,
        ell: f32,
    ) -> bool {
        self.computed = self.computed.saturating_add(1);
        self.age = 0;
        self.fails = 0;
        self.len = 0;
        let nr = abs.num_regions.max(1);
        let inf = f32::INFINITY.to_bits();
        self.dist.fill(inf);
        self.pos.fill(NOT_QUEUED);
        let (Some(d0), Some(p0), Some(h0), Some(q0)) = (
            self.dist.get_mut(source),
            self.pos.get_mut(source),
            self.heap.get_mut(0),
            self.pred.get_mut(source),
        ) else {
            return false;
        };
        *d0 = 0.0f32.to_bits();
        *p0 = 0;
        *h0 = source as u32;
        *q0 = NONE;
        let mut n = 1usize;
        let mut goal = None;
        while n > 0 {
            let a = self.heap.first().copied().unwrap_or(0) as usize;
            n -= 1;
            self.swap(0, n);
            self.sift_down(0, n);
            if let Some(p) = self.pos.get_mut(a) {
                *p = SETTLED;
            }
            let (z, r) = ((a / nr) as StateId, (a % nr) as RegionId);
            if dfa.is_accepting(z) && goal_region.is_none_or(|g| g == r) {
                goal = Some(a);
                break;
            }
            let da = self.d(a);
            // Every letter a path into r2 can produce, as in the heuristic.
            for (r2, len, l) in dec
                .neighbors(r)
                .flat_map(|(r2, len)| letters(dfa, dec, r2).map(move |l| (r2, len, l)))
            {
                let Some(z2) = dfa.step_letter(z, l) else {
                    continue;
                };
                if dfa.is_dead(z2) {
                    continue;
                }
                let b = abs.id(z2, r2);
                let Some(&pb) = self.pos.get(b) else { continue };
                if pb == SETTLED {
                    continue;
                }
                let nd = da + abs.letter_cost(dfa, r2, l, len) / ell * weight(abs, tree, b);
                if nd >= self.d(b) {
                    continue;
                }
                if let Some(x) = self.dist.get_mut(b) {
                    *x = nd.to_bits();
                }
                if let Some(x) = self.pred.get_mut(b) {
                    *x = a as u32;
                }
                let i = if pb == NOT_QUEUED {
                    let Some(slot) = self.heap.get_mut(n) else {
                        continue;
                    };
                    *slot = b as u32;
                    if let Some(p) = self.pos.get_mut(b) {
                        *p = n as u32;
                    }
                    n += 1;
                    n - 1
                } else {
                    pb as usize
                };
                self.sift_up(i);
            }
        }
        let Some(g) = goal else { return false };
        // Walk back from the goal, then reverse into `path`.
        let mut a = g as u32;
        let mut len = 0usize;
        while a != NONE {
            let Some(slot) = self.path.get_mut(len) else {
                return false;
            };
            *slot = a;
            len += 1;
            a = self.pred.get(a as usize).copied().unwrap_or(NONE);
        }
        if let Some(p) = self.path.get_mut(..len) {
            p.reverse();
        }
        self.len = len;
        true
    }
}

/// Syclop's weight of entering abstract state `a`: `(1 + sel^2) / (1 + cov)`.
fn weight(abs: &Abstraction<'_>, tree: &Tree<'_>, a: usize) -> f32 {
    let (sel, cov) = tree
        .class_of(abs, a)
        .and_then(|c| tree.classes.get(c))
        .map_or((0.0, 0.0), |c| (c.sel as f32, c.count as f32));
    (1.0 + sel * sel) / (1.0 + cov)
}

impl<E: Env + ?Sized> Planner<'_, '_, E> {
    /// The class of a tree-holding abstract state of least DFA distance, uniformly among
    /// ties (reservoir sampling).
    fn lead_source(&mut self) -> Option<usize> {
        let mut best: Option<(u16, usize)> = None;
        let mut ties = 0u64;
        for i in 0..self.tree.num_classes {
            let Some(&c) = self.tree.classes.get(i) else {
                break;
            };
            let nr = self.abs.num_regions.max(1);
            let z = (c.id as usize / nr) as StateId;
            let Some(dz) = self.ctx.aut.dfa().and_then(|d| d.distance(z)) else {
                continue;
            };
            match best {
                Some((d, _)) if dz > d => {}
                Some((d, _)) if dz == d => {
                    ties += 1;
                    if self.rng.next_u64().is_multiple_of(ties) {
                        best = Some((d, c.id as usize));
                    }
                }
                _ => {
                    best = Some((dz, c.id as usize));
                    ties = 1;
                }
            }
        }
        best.map(|b| b.1)
    }

    fn recompute_lead(&mut self) -> Result<(), PlannerStatus> {
        let dfa = self.ctx.aut.dfa().ok_or(PlannerStatus::BadTables(
            super::TablesProblem::LeadNeedsSingleDfa,
        ))?;
        let goal_region = self
            .ctx
            .params
            .recovery_m
            .and_then(|[x, y]| self.dec.region_at(x, y));
        if let Some(src) = self.lead_source()
            && self.lead.compute(
                &self.abs,
                &self.tree,
                dfa,
                self.dec,
                goal_region,
                src,
                self.ell,
            )
        {
            return Ok(());
        }
        // From the root's abstract state the goal was reachable (h was finite).
        let root = self
            .tree
            .vertex(0)
            .copied()
            .ok_or(PlannerStatus::Unsatisfiable)?;
        let src = self.abs.id(root.z, root.region);
        if self.lead.compute(
            &self.abs,
            &self.tree,
            dfa,
            self.dec,
            goal_region,
            src,
            self.ell,
        ) {
            Ok(())
        } else {
            Err(PlannerStatus::Unsatisfiable)
        }
    }

    /// A uniformly random vertex of class `c`.
    fn random_in_class(&mut self, c: usize) -> Option<u32> {
        let class = *self.tree.classes.get(c)?;
        if class.count == 0 {
            return None;
        }
        let k = self.rng.next_u64() % class.count as u64;
        let mut v = class.head;
        for _ in 0..k {
            v = self.tree.vertex(v)?.next_in_class;
        }
        (v != NONE).then_some(v)
    }

    /// One lead-following iteration; `Some(vertex)` when a vertex reached the goal.
    pub(super) fn iterate_lead(&mut self) -> Result<Option<u32>, PlannerStatus> {
        let s = self.ctx.settings;
        if self.lead.len == 0
            || self.lead.age >= s.lead_every as u32
            || self.lead.fails >= EXHAUSTED_AFTER
        {
            self.recompute_lead()?;
        }
        self.lead.age += 1;
        let len = self.lead.len;
        // Density growing linearly toward the lead's end.
        let u = self.unit();
        let mut i = ((crate::math::sqrtf(u) * len as f32) as usize).min(len.saturating_sub(1));
        let class = loop {
            let a = self.lead.states().get(i).copied().unwrap_or(0) as usize;
            if let Some(c) = self.tree.class_of(&self.abs, a) {
                break c;
            }
            if i == 0 {
                // The lead starts at a tree-holding state; recompute if it no longer does.
                self.lead.len = 0;
                return Ok(None);
            }
            i -= 1;
        };
        let Some(v) = self.random_in_class(class) else {
            return Ok(None);
        };
        let nr = self.abs.num_regions.max(1);
        let next = self
            .lead
            .states()
            .get(i + 1)
            .or(self.lead.states().get(i))
            .copied()
            .unwrap_or(0) as usize;
        let last = i + 1 >= len;
        let target = match self.ctx.params.recovery_m {
            Some(p) if last => p,
            _ => {
                let c = self
                    .dec
                    .center((next % nr) as RegionId)
                    .unwrap_or([0.0, 0.0]);
                let rad = 0.5 * self.ell;
                let a = self.unit() * core::f32::consts::TAU;
                let q = crate::math::sqrtf(self.unit()) * rad;
                [
                    c[0] + q * crate::math::cosf(a),
                    c[1] + q * crate::math::sinf(a),
                ]
            }
        };
        let speed = if self.unit() < s.fast_prob {
            self.ctx.params.max_speed_mps
        } else {
            self.ctx.params.cruise_speed_mps
        };
        let (added, goal) = if let Some(area) = self.pending_dwell(v) {
            self.loiter(v, area)?
        } else if let Some(area) = self.survey_to_fly(v) {
            self.survey(v, area)?
        } else {
            self.extend(v, target, speed, false)?
        };
        self.tree.charge(class, if added == 0 { 2 } else { 0 });
        if added == 0 {
            self.lead.fails += 1;
        } else {
            self.lead.fails = 0;
        }
        Ok(goal)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::decomposition::tests::strip;
    use crate::planner::TaskCosts;
    use crate::planner::abstraction::tests::{Owned, coverage2};
    use crate::planner::tree::{Class, Vertex};
    use crate::vehicle::VehicleState;

    #[test]
    fn lead_is_the_cheapest_product_path_and_weights_follow_selection() {
        // Regions 0..6 in a chain; a at region 1, b at region 5.
        let mut db = [0u8; 1024];
        let n = strip(&mut db, &[0, 1, 0, 0, 0, 2]);
        let dec = Decomposition::decode(&db[..n]).unwrap();
        let mut fb = [0u8; 256];
        let m = coverage2(&mut fb);
        let dfa = Dfa::decode(&fb[..m]).unwrap();
        let mut o = Owned::new();
        let mut abs = Abstraction::build(&dfa, &dec, None, TaskCosts::NONE, o.storage()).unwrap();
        abs.slot.fill(NONE);
        let na = abs.num_states * abs.num_regions;
        let mut vs = [Vertex::default(); 8];
        let mut cs = [Class::default(); 8];
        let mut tree = Tree::new(&mut vs, &mut cs, 10.0, 4.0);
        let root = Vertex {
            state: VehicleState::default(),
            parent: NONE,
            ..Default::default()
        };
        tree.add(&mut abs, root).unwrap();
        let mut st = [0u32; 5 * 24];
        let mut lead = Lead::new(&mut st, na).unwrap();
        let src = abs.id(0, 0);
        assert!(lead.compute(&abs, &tree, &dfa, &dec, None, src, 10.0));
        // <0,0> -> <1,1> (a) -> <1,2> -> <1,3> -> <1,4> -> <3,5> (b, accepting).
        let expect =
            [(0, 0), (1, 1), (1, 2), (1, 3), (1, 4), (3, 5)].map(|(z, r)| abs.id(z, r) as u32);
        assert_eq!(lead.states(), &expect[..]);
        // A recovery region limits the goal: the lead ends in region 2, z accepting.
        assert!(lead.compute(&abs, &tree, &dfa, &dec, Some(2), src, 10.0));
        assert_eq!(lead.states().last(), Some(&(abs.id(3, 2) as u32)));
        // Too little storage is a capacity error, not a panic.
        let mut small = [0u32; 10];
        assert_eq!(
            Lead::new(&mut small, na).unwrap_err(),
            Capacity::AbstractStates
        );
        // Weights: an often-selected state with no vertices costs (1 + sel^2).
        tree.charge(0, 9);
        assert_eq!(weight(&abs, &tree, src), (1.0 + 100.0) / 2.0);
        assert_eq!(weight(&abs, &tree, abs.id(1, 1)), 1.0);
    }
}
