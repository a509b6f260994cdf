//! The discrete abstraction <z, r> (DFA state, region) and its heuristic: h(<z, r>) is
//! the shortest roadmap distance from <z, r> to a goal abstract state, by Dijkstra run
//! backwards from all of them, in caller storage.
//!
//! With room for a queue over every abstract state (`heap` at least DFA states x
//! regions: the host, the large profile) the search is one Dijkstra with Dial's bucket
//! ring. With less (the small and medium profiles) it goes one strongly connected
//! component of the DFA at a time, sinks first ([`Components`]): every edge leaving a
//! component reaches states already final, whose relaxations leave the layer's keys
//! final from outside, so each layer (its states x regions) runs alone in a binary
//! heap of the largest layer's size: for a coverage mission (every component one
//! state) that is the region count. Both give the same values.
//!
//! <z, r> -> <z', r'> when r, r' are adjacent and z' = delta(z, L) for a letter L that
//! a path through r' can produce (every letter within r''s reach, see [`letters`]), at
//! the cost of the edge length (times [`OFF_LABEL_FACTOR`] for a letter other than r''s
//! point's label). Goal states are <z, r> with z accepting (for every r, or only
//! the recovery point's region when the mission has one). Abstract state ids are
//! `z * num_regions + r`.

use super::tour_guide::TourGuide;
pub use crate::capacity::Capacity;
use crate::capacity::MAX_AREAS;
use crate::composite::Composite;
use crate::decomposition::{Decomposition, RegionId};
use crate::dfa::{ComponentStorage, Components, Dfa, Label, StateId};

/// Heap slot of a state not in the heap.
pub(super) const NOT_QUEUED: u32 = u32::MAX;
/// Marker of a settled state.
const SETTLED: u32 = u32::MAX - 1;

/// What each task area's task costs, in metres of path, as a lower bound: producing a
/// letter that holds a task area's proposition means its task completed there, so the
/// abstraction charges the task on that edge. Areas without a task cost nothing, and a
/// mission without tasks gets the heuristic it always had. It also carries each
/// deadline area's path budget (the way the vehicle can go before the area's `by`),
/// which the composite's guide orders its visits by.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TaskCosts {
    mask: Label,
    cost_m: [f32; MAX_AREAS],
    by_mask: Label,
    by_m: [f32; MAX_AREAS],
}

impl Default for TaskCosts {
    fn default() -> Self {
        Self::NONE
    }
}

impl TaskCosts {
    /// No tasks.
    pub const NONE: TaskCosts = TaskCosts {
        mask: 0,
        cost_m: [0.0; MAX_AREAS],
        by_mask: 0,
        by_m: [0.0; MAX_AREAS],
    };

    /// Sets area `i`'s deadline as the path the vehicle can go before it, m (a
    /// non-finite one or an out-of-range area is ignored).
    pub fn set_deadline(&mut self, i: usize, by_m: f32) {
        if let Some(b) = self.by_m.get_mut(i)
            && by_m.is_finite()
        {
            *b = by_m;
            self.by_mask |= 1 << i;
        }
    }

    /// Area `i`'s deadline as a path budget, m (`None` without one).
    #[inline]
    pub fn deadline_m(&self, i: usize) -> Option<f32> {
        (i < 64 && self.by_mask >> i & 1 == 1)
            .then(|| self.by_m.get(i).copied())
            .flatten()
    }

    /// Whether any area has a deadline.
    #[inline]
    pub fn any_deadline(&self) -> bool {
        self.by_mask != 0
    }

    /// Sets area `i`'s task cost; a negative, non-finite or out-of-range one is ignored
    /// (the area then costs nothing extra, which keeps the bound a lower bound).
    pub fn set(&mut self, i: usize, cost_m: f32) {
        if let Some(c) = self.cost_m.get_mut(i)
            && cost_m.is_finite()
            && cost_m > 0.0
        {
            *c = cost_m;
            self.mask |= 1 << i;
        }
    }

    /// Area `i`'s task cost, m (0 without a task).
    #[inline]
    pub fn of_area(&self, i: usize) -> f32 {
        self.cost_m.get(i).copied().unwrap_or(0.0)
    }

    /// The tasks a letter holding `label` completes, m.
    #[inline]
    pub fn of_label(&self, label: Label) -> f32 {
        let mut m = label & self.mask;
        let mut c = 0.0;
        while m != 0 {
            c += self.of_area(m.trailing_zeros() as usize);
            m &= m - 1;
        }
        c
    }

    /// Whether any area has a task cost.
    #[inline]
    pub fn any(&self) -> bool {
        self.mask != 0
    }

    /// The tasks `dfa`'s letter `l` completes, m.
    #[inline]
    pub fn of_letter(&self, dfa: &Dfa<'_>, l: usize) -> f32 {
        if !self.any() {
            return 0.0;
        }
        dfa.letter(l).map_or(0.0, |x| self.of_label(x))
    }
}

/// Storage the heuristic needs, all handed in by the caller.
#[derive(Debug)]
pub struct AbstractionStorage<'s> {
    /// h per abstract state (>= DFA states x regions).
    pub h: &'s mut [f32],
    /// Heap position per abstract state during Dijkstra; the tree reuses it afterwards
    /// as the abstract state's class slot.
    pub slot: &'s mut [u32],
    /// The queue: >= DFA states x regions for the bucket ring, else >= the largest DFA
    /// component's states x regions for the one-layer heap.
    pub heap: &'s mut [u32],
    /// The DFA's components (>= DFA states each).
    pub components: ComponentStorage<'s>,
    /// Letter index of each region's label (>= regions).
    pub region_letter: &'s mut [u16],
    /// CSR offsets of the DFA predecessor lists per (state, letter) (>= states x letters + 1).
    pub pred_start: &'s mut [u32],
    /// DFA predecessor lists (>= states x letters).
    pub pred: &'s mut [u16],
}

/// Why the abstraction could not be built.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AbstractionError {
    Capacity(Capacity),
    /// A region's label is not a letter of the DFA's alphabet.
    LabelNotInAlphabet(RegionId),
}

/// The abstraction's dimensions and the heuristic, borrowed from storage.
#[derive(Debug)]
pub struct Abstraction<'s> {
    pub num_states: usize,
    pub num_regions: usize,
    pub h: &'s mut [f32],
    pub slot: &'s mut [u32],
    pub region_letter: &'s mut [u16],
    /// The task costs the heuristic charges ([`TaskCosts`]).
    pub tasks: TaskCosts,
    /// Over a composite automaton: the tour heuristic; `h` is then unused and `slot`
    /// is a hash table of the classes the tree has ([`Abstraction::slot_of`]).
    pub tour: Option<TourGuide<'s>>,
}

/// An empty slot of the composite's class hash table.
const FREE_SLOT: u32 = u32::MAX;

impl<'s> Abstraction<'s> {
    /// The abstraction a previous [`Abstraction::build`] left in `st`, without
    /// rebuilding it. The heuristic runs backwards from the accepting states, so it does
    /// not depend on the DFA's initial state: every re-plan of one mission (same DFA
    /// table, decomposition and recovery region) can reuse it. The caller promises that
    /// `st` holds such a build; a broken promise gives a poor heuristic, never an
    /// unverified plan (the verifier does not read it).
    pub fn reuse(
        dfa: &Dfa<'_>,
        dec: &Decomposition<'_>,
        tasks: TaskCosts,
        st: AbstractionStorage<'s>,
    ) -> Result<Self, AbstractionError> {
        let nz = dfa.num_states();
        let nr = dec.num_regions();
        let na = nz
            .checked_mul(nr)
            .ok_or(AbstractionError::Capacity(Capacity::AbstractStates))?;
        let cap = |c| AbstractionError::Capacity(c);
        Ok(Abstraction {
            num_states: nz,
            num_regions: nr,
            h: st.h.get_mut(..na).ok_or(cap(Capacity::AbstractStates))?,
            slot: st.slot.get_mut(..na).ok_or(cap(Capacity::AbstractStates))?,
            region_letter: st
                .region_letter
                .get_mut(..nr)
                .ok_or(cap(Capacity::Regions))?,
            tasks,
            tour: None,
        })
    }

    /// The abstraction of a composite automaton: the tour heuristic over `st`'s
    /// buffers and a class hash table in `st.slot` (as many slots as the largest power
    /// of two it holds, cleared unless `keep_classes`, which a resumed search sets;
    /// it then also reads the guide's distances as its first slice left them).
    /// Abstract state ids are `interned tuple x regions + region`, up to `tuples`
    /// tuples. `start` is the search's start region (the guide orders the visits
    /// from it).
    #[allow(clippy::too_many_arguments)]
    pub fn composite(
        comp: &Composite<'_>,
        tuples: usize,
        dec: &Decomposition<'_>,
        start: RegionId,
        goal_region: Option<RegionId>,
        tasks: TaskCosts,
        ell: f32,
        st: AbstractionStorage<'s>,
        keep_classes: bool,
    ) -> Result<Self, AbstractionError> {
        let cap = AbstractionError::Capacity;
        let nr = dec.num_regions();
        tuples
            .checked_mul(nr)
            .filter(|&n| n < u32::MAX as usize)
            .ok_or(cap(Capacity::Tuples))?;
        let AbstractionStorage {
            h,
            slot,
            heap,
            pred,
            region_letter,
            ..
        } = st;
        let pow = match slot.len() {
            0 => 0,
            n => 1usize << (usize::BITS - 1 - n.leading_zeros()),
        };
        let slot = slot.get_mut(..pow).ok_or(cap(Capacity::Classes))?;
        if !keep_classes {
            slot.fill(FREE_SLOT);
        }
        // A resumed search's guide is the one its first slice built, in `h` still.
        let tour = if keep_classes {
            TourGuide::resume(comp, dec, start, goal_region, tasks, ell, h, heap, pred)
        } else {
            TourGuide::build(comp, dec, start, goal_region, tasks, ell, h, heap, pred)
        }
        .map_err(cap)?;
        Ok(Abstraction {
            num_states: tuples,
            num_regions: nr,
            h: &mut [],
            slot,
            region_letter: region_letter.get_mut(..0).ok_or(cap(Capacity::Regions))?,
            tasks,
            tour: Some(tour),
        })
    }

    /// Where abstract state `a`'s class slot is. Over a single DFA, `slot[a]` (a
    /// sparse set: `is_class(slot[a])` tells whether it names `a`'s class). Over a
    /// composite, open addressing from a hash of `a`: the first slot that is free or
    /// names `a`'s class; `None` when the table is full.
    #[inline]
    pub fn slot_of(&self, a: usize, is_class: impl Fn(u32) -> bool) -> Option<usize> {
        if self.tour.is_none() {
            return (a < self.slot.len()).then_some(a);
        }
        let n = self.slot.len();
        if n == 0 {
            return None;
        }
        let mask = n - 1;
        let mut i = ((a as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15) >> 32) as usize & mask;
        for _ in 0..n {
            let c = *self.slot.get(i)?;
            if c == FREE_SLOT || is_class(c) {
                return Some(i);
            }
            i = (i + 1) & mask;
        }
        None
    }

    /// Builds the abstraction and runs the backward Dijkstra, all at once: an
    /// [`AbstractionBuild`] run to its end. `goal_region` limits the goal states to one
    /// region (the recovery point's).
    pub fn build(
        dfa: &Dfa<'_>,
        dec: &Decomposition<'_>,
        goal_region: Option<RegionId>,
        tasks: TaskCosts,
        st: AbstractionStorage<'s>,
    ) -> Result<Self, AbstractionError> {
        // u32::MAX units are more work than any build within the capacities needs.
        AbstractionBuild::new(goal_region, tasks)
            .step(dfa, dec, st, u32::MAX)?
            .ok_or(AbstractionError::Capacity(Capacity::AbstractStates))
    }

    #[inline]
    pub fn id(&self, z: StateId, r: RegionId) -> usize {
        z as usize * self.num_regions + r as usize
    }

    /// h(<z, r>); infinite when no goal is reachable.
    #[inline]
    pub fn h(&self, z: StateId, r: RegionId) -> f32 {
        self.h.get(self.id(z, r)).copied().unwrap_or(f32::INFINITY)
    }

    #[inline]
    pub fn region_letter(&self, r: RegionId) -> usize {
        self.region_letter.get(r as usize).copied().unwrap_or(0) as usize
    }

    /// The cost of entering `r` over an edge of `len` producing letter `l`: the edge
    /// (times [`OFF_LABEL_FACTOR`] off the region point's label) and the tasks the
    /// letter completes.
    #[inline]
    pub fn letter_cost(&self, dfa: &Dfa<'_>, r: RegionId, l: usize, len: f32) -> f32 {
        let edge = if l == self.region_letter(r) {
            len
        } else {
            OFF_LABEL_FACTOR * len
        };
        edge + self.task_cost(dfa, l)
    }

    /// What letter `l` completes in tasks, m.
    #[inline]
    pub fn task_cost(&self, dfa: &Dfa<'_>, l: usize) -> f32 {
        self.tasks.of_letter(dfa, l)
    }

    /// The successor of <z, r> on its shortest abstract path: the neighbour minimising
    /// edge length + h, with that sum. `None` at a goal or where no goal is reachable.
    pub fn next_on_path(
        &self,
        dfa: &Dfa<'_>,
        dec: &Decomposition<'_>,
        z: StateId,
        r: RegionId,
    ) -> Option<(StateId, RegionId, f32)> {
        let mut best: Option<(StateId, RegionId, f32)> = None;
        for (r2, len) in dec.neighbors(r) {
            for l in letters(dfa, dec, r2) {
                let Some(z2) = dfa.step_letter(z, l) else {
                    continue;
                };
                let c = self.letter_cost(dfa, r2, l, len) + self.h(z2, r2);
                if c.is_finite() && best.is_none_or(|b| c < b.2) {
                    best = Some((z2, r2, c));
                }
            }
        }
        best
    }
}

/// The letter indices a path through region `r` can produce: every letter of the
/// alphabet within the region's reach (its point's label among them).
pub fn letters<'d>(
    dfa: &Dfa<'d>,
    dec: &Decomposition<'_>,
    r: RegionId,
) -> impl Iterator<Item = usize> + 'd {
    let dfa = *dfa;
    let reach = dec.reach(r).unwrap_or(0);
    // The alphabet is sorted, and a subset of `reach` is at most `reach`.
    (0..dfa.num_letters())
        .map_while(move |l| dfa.letter(l).filter(|&x| x <= reach).map(|x| (l, x)))
        .filter(move |&(_, x)| x & !reach == 0)
        .map(|(l, _)| l)
}

/// Abstract states settled per work unit of a sliced build. A unit is sized to cost
/// about what one search iteration does (tens of microseconds on the bench machine),
/// so the firmware's slice budget means about the same work in either.
pub const BUILD_POPS_PER_UNIT: u64 = 96;
/// Array entries initialised per work unit.
const FILLS_PER_UNIT: u64 = 1_024;

/// How much one work unit does (tests use a finer grain to slice small builds).
#[derive(Debug, Clone, Copy)]
struct Grain {
    pops: u64,
    fills: u64,
}

const GRAIN: Grain = Grain {
    pops: BUILD_POPS_PER_UNIT,
    fills: FILLS_PER_UNIT,
};
/// DFA transitions read per work unit (predecessor lists, components).
const TRANSITIONS_PER_UNIT: u64 = 4_096;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum BuildPhase {
    /// Region letters, predecessor lists, the bucket width.
    Setup,
    /// Initialising h, the slots and the ring's links from this entry on.
    Fill(usize),
    /// Queueing the goal states (the ring), or the components and goal keys (layers).
    Seed,
    /// Dial's ring over every abstract state.
    Ring,
    /// The layer of DFA component `c`; `queued` once its finite keys are in the heap.
    Layer {
        c: usize,
        queued: bool,
    },
    Done,
}

/// A heuristic build in slices: [`AbstractionBuild::step`] does at most a budget of
/// work units and returns, and the next call goes on where it stopped, over the same
/// storage. Between calls it holds only scalars and Dial's ring heads (2 KiB); the
/// arrays stay in the caller's storage. Run to its end it is [`Abstraction::build`],
/// value for value.
#[derive(Debug, Clone)]
pub struct AbstractionBuild {
    goal_region: Option<RegionId>,
    tasks: TaskCosts,
    phase: BuildPhase,
    ring: bool,
    q: f32,
    heads: [u32; BUCKETS],
    cur: usize,
    len: usize,
    components: usize,
    units: u64,
}

impl AbstractionBuild {
    pub fn new(goal_region: Option<RegionId>, tasks: TaskCosts) -> Self {
        AbstractionBuild {
            goal_region,
            tasks,
            phase: BuildPhase::Setup,
            ring: false,
            q: 1.0,
            heads: [END; BUCKETS],
            cur: 0,
            len: 0,
            components: 0,
            units: 0,
        }
    }

    /// Work units done so far.
    pub fn units(&self) -> u64 {
        self.units
    }

    pub fn is_done(&self) -> bool {
        self.phase == BuildPhase::Done
    }

    /// Does up to `work` units (at least one) and returns the abstraction once it is
    /// built, `None` while there is more to do. Every call must get the same `dfa`,
    /// `dec` and storage, untouched between calls; the caller promises it, and a broken
    /// promise gives a poor heuristic, never an out-of-bounds access.
    pub fn step<'s>(
        &mut self,
        dfa: &Dfa<'_>,
        dec: &Decomposition<'_>,
        st: AbstractionStorage<'s>,
        work: u32,
    ) -> Result<Option<Abstraction<'s>>, AbstractionError> {
        self.step_with(dfa, dec, st, work, GRAIN)
    }

    fn step_with<'s>(
        &mut self,
        dfa: &Dfa<'_>,
        dec: &Decomposition<'_>,
        st: AbstractionStorage<'s>,
        work: u32,
        grain: Grain,
    ) -> Result<Option<Abstraction<'s>>, AbstractionError> {
        let nz = dfa.num_states();
        let nr = dec.num_regions();
        let nl = dfa.num_letters();
        let na = nz
            .checked_mul(nr)
            .ok_or(AbstractionError::Capacity(Capacity::AbstractStates))?;
        let cap = AbstractionError::Capacity;
        let AbstractionStorage {
            h,
            slot,
            heap,
            region_letter,
            pred_start,
            pred,
            mut components,
        } = st;
        let h = h.get_mut(..na).ok_or(cap(Capacity::AbstractStates))?;
        let slot = slot.get_mut(..na).ok_or(cap(Capacity::AbstractStates))?;
        let rl = region_letter.get_mut(..nr).ok_or(cap(Capacity::Regions))?;
        let npl = nz * nl;
        let pred_start = pred_start
            .get_mut(..npl + 1)
            .ok_or(cap(Capacity::DfaTransitions))?;
        let pred = pred.get_mut(..npl).ok_or(cap(Capacity::DfaTransitions))?;
        let tasks = self.tasks;
        let mut left = u64::from(work.max(1));
        loop {
            if self.phase == BuildPhase::Done {
                return Ok(Some(Abstraction {
                    num_states: nz,
                    num_regions: nr,
                    h,
                    slot,
                    region_letter: rl,
                    tasks: self.tasks,
                    tour: None,
                }));
            }
            if left == 0 {
                return Ok(None);
            }
            let spent = match self.phase {
                BuildPhase::Setup => {
                    for (r, l) in rl.iter_mut().enumerate() {
                        let label = dec.label(r as RegionId).unwrap_or(0);
                        let li = dfa
                            .letter_index(label)
                            .ok_or(AbstractionError::LabelNotInAlphabet(r as RegionId))?;
                        *l = li as u16;
                    }
                    build_predecessors(dfa, pred_start, pred);
                    // Edges shorter than `q` cost `q`, as they always have here: a
                    // harmless rounding up of very short roadmap edges (kept so the
                    // heuristic's values do not change).
                    let (mut min_len, mut max_len) = (f32::INFINITY, 0.0f32);
                    for r in 0..nr {
                        for (_, l) in dec.neighbors(r as RegionId) {
                            min_len = min_len.min(l);
                            max_len = max_len.max(l);
                        }
                    }
                    self.q = if max_len > 0.0 {
                        min_len.max(max_len / EDGE_SPAN)
                    } else {
                        1.0
                    };
                    // Task costs span more than the ring's buckets: the heap takes any.
                    self.ring = heap.len() >= na && !self.tasks.any();
                    self.phase = BuildPhase::Fill(0);
                    1 + (2 * npl as u64 + nr as u64) / TRANSITIONS_PER_UNIT
                }
                BuildPhase::Fill(i) => {
                    let n = left.saturating_mul(grain.fills);
                    let e = na.min(i.saturating_add(usize::try_from(n).unwrap_or(usize::MAX)));
                    if let Some(x) = h.get_mut(i..e) {
                        x.fill(f32::INFINITY);
                    }
                    if let Some(x) = slot.get_mut(i..e) {
                        x.fill(NOT_QUEUED);
                    }
                    if self.ring
                        && let Some(x) = heap.get_mut(i..e)
                    {
                        x.fill(NOT_QUEUED);
                    }
                    self.phase = if e >= na {
                        BuildPhase::Seed
                    } else {
                        BuildPhase::Fill(e)
                    };
                    ((e - i) as u64).div_ceil(grain.fills).max(1)
                }
                BuildPhase::Seed => {
                    let goal = self.goal_region;
                    if self.ring {
                        let next = heap.get_mut(..na).ok_or(cap(Capacity::AbstractStates))?;
                        self.heads = [END; BUCKETS];
                        let mut queue = Buckets {
                            next,
                            prev: &mut *slot,
                            key: &mut *h,
                            heads: &mut self.heads,
                            q: self.q,
                            cur: 0,
                            len: 0,
                        };
                        for z in 0..nz {
                            if !dfa.is_accepting(z as StateId) {
                                continue;
                            }
                            for r in 0..nr {
                                if goal.is_none_or(|g| g as usize == r) {
                                    queue.push_or_decrease(z * nr + r, 0.0);
                                }
                            }
                        }
                        (self.cur, self.len) = (queue.cur, queue.len);
                        self.phase = BuildPhase::Ring;
                    } else {
                        let comps = Components::compute(dfa, components.reborrow()).map_err(cap)?;
                        let layer = comps
                            .largest()
                            .checked_mul(nr)
                            .ok_or(cap(Capacity::LayerStates))?;
                        if heap.len() < layer {
                            return Err(cap(Capacity::LayerStates));
                        }
                        self.components = comps.count();
                        for z in 0..nz {
                            if !dfa.is_accepting(z as StateId) {
                                continue;
                            }
                            for r in 0..nr {
                                if goal.is_none_or(|g| g as usize == r)
                                    && let Some(k) = h.get_mut(z * nr + r)
                                {
                                    *k = 0.0;
                                }
                            }
                        }
                        self.len = 0;
                        self.phase = BuildPhase::Layer {
                            c: 0,
                            queued: false,
                        };
                    }
                    1 + (na as u64) / grain.fills + (2 * npl as u64) / TRANSITIONS_PER_UNIT
                }
                BuildPhase::Ring => {
                    let next = heap.get_mut(..na).ok_or(cap(Capacity::AbstractStates))?;
                    let mut queue = Buckets {
                        next,
                        prev: &mut *slot,
                        key: &mut *h,
                        heads: &mut self.heads,
                        q: self.q,
                        cur: self.cur,
                        len: self.len,
                    };
                    let q = self.q;
                    let max_pops = left.saturating_mul(grain.pops);
                    let mut pops = 0u64;
                    let emptied = loop {
                        if pops >= max_pops {
                            break false;
                        }
                        let Some(a) = queue.pop() else { break true };
                        pops += 1;
                        let d = queue.key.get(a).copied().unwrap_or(f32::INFINITY);
                        relax_preds(
                            dfa,
                            dec,
                            rl,
                            pred_start,
                            pred,
                            &tasks,
                            a,
                            nr,
                            |z1, k, t, r2| {
                                let base = z1 as usize * nr;
                                for (r1, len) in dec.neighbors(r2) {
                                    queue.push_or_decrease(
                                        base + r1 as usize,
                                        d + t + k * len.max(q),
                                    );
                                }
                            },
                        );
                    };
                    (self.cur, self.len) = (queue.cur, queue.len);
                    if emptied {
                        self.phase = BuildPhase::Done;
                    }
                    pops.div_ceil(grain.pops).max(1)
                }
                BuildPhase::Layer { c, queued } => {
                    if c >= self.components {
                        self.phase = BuildPhase::Done;
                        continue;
                    }
                    let comps = Components::resume(dfa, components.reborrow(), self.components)
                        .map_err(cap)?;
                    let layer = comps
                        .largest()
                        .checked_mul(nr)
                        .ok_or(cap(Capacity::LayerStates))?;
                    let heap = heap.get_mut(..layer).ok_or(cap(Capacity::LayerStates))?;
                    let mut queue = Heap {
                        heap,
                        len: self.len,
                        pos: &mut *slot,
                        key: &mut *h,
                    };
                    let mut cost = 0u64;
                    if !queued {
                        // The layer's keys are final from every earlier layer's
                        // relaxations (edges only lead to earlier layers or stay):
                        // queue the finite ones.
                        for &z in comps.states(c) {
                            for r in 0..nr {
                                let a = z as usize * nr + r;
                                if queue.key(a).is_finite() {
                                    queue.insert(a);
                                }
                            }
                        }
                        cost += 1 + (comps.states(c).len() * nr) as u64 / grain.fills;
                    }
                    let q = self.q;
                    let max_pops = left.saturating_sub(cost).saturating_mul(grain.pops);
                    let mut pops = 0u64;
                    let emptied = loop {
                        if pops >= max_pops {
                            break queue.len == 0;
                        }
                        let Some(a) = queue.pop() else { break true };
                        pops += 1;
                        let d = queue.key(a);
                        relax_preds(
                            dfa,
                            dec,
                            rl,
                            pred_start,
                            pred,
                            &tasks,
                            a,
                            nr,
                            |z1, k, t, r2| {
                                let base = z1 as usize * nr;
                                queue.relax_from(
                                    c,
                                    comps.of(z1),
                                    base,
                                    dec,
                                    r2 as usize,
                                    d + t,
                                    k,
                                    q,
                                );
                            },
                        );
                    };
                    self.len = queue.len;
                    self.phase = if emptied {
                        BuildPhase::Layer {
                            c: c + 1,
                            queued: false,
                        }
                    } else {
                        BuildPhase::Layer { c, queued: true }
                    };
                    cost + pops.div_ceil(grain.pops)
                }
                BuildPhase::Done => 0,
            };
            self.units = self.units.saturating_add(spent);
            left = left.saturating_sub(spent);
        }
    }
}

/// Calls `f(z1, factor, task_m, r2)` for each DFA predecessor z1 through which the
/// popped abstract state `a` = <z2, r2> is reached: those on r2's point label at factor
/// 1, then those on every other letter within r2's reach (so a region straddling an
/// area's faces lets the abstraction reach what a path there can; h is never above the
/// point labels' h) at [`OFF_LABEL_FACTOR`], skipping ones the point label already gave
/// unless that label completes a task (another letter may then be the cheaper one).
/// `task_m` is what the letter completes in tasks ([`TaskCosts`]).
#[allow(clippy::too_many_arguments)]
#[inline]
fn relax_preds(
    dfa: &Dfa<'_>,
    dec: &Decomposition<'_>,
    rl: &[u16],
    pred_start: &[u32],
    pred: &[u16],
    tasks: &TaskCosts,
    a: usize,
    nr: usize,
    mut f: impl FnMut(u16, f32, f32, RegionId),
) {
    let nl = dfa.num_letters();
    let (z2, r2) = (a / nr.max(1), a % nr.max(1));
    let preds_of = |l: usize| {
        let pl = z2 * nl + l;
        let ps = pred_start.get(pl).copied().unwrap_or(0) as usize;
        let pe = pred_start.get(pl + 1).copied().unwrap_or(0) as usize;
        pred.get(ps..pe).unwrap_or(&[])
    };
    let own = rl.get(r2).copied().unwrap_or(0) as usize;
    let own_preds = preds_of(own);
    let own_task = tasks.of_letter(dfa, own);
    for &z1 in own_preds {
        f(z1, 1.0, own_task, r2 as RegionId);
    }
    if dec.reach(r2 as RegionId).unwrap_or(0) == 0 {
        return;
    }
    for l in letters(dfa, dec, r2 as RegionId) {
        if l == own {
            continue;
        }
        let t = tasks.of_letter(dfa, l);
        for &z1 in preds_of(l) {
            if own_task > 0.0 || !own_preds.contains(&z1) {
                f(z1, OFF_LABEL_FACTOR, t, r2 as RegionId);
            }
        }
    }
}

/// Fills the CSR predecessor lists: `pred[pred_start[z' * nl + l]..]` holds every z
/// with delta(z, l) = z'.
fn build_predecessors(dfa: &Dfa<'_>, start: &mut [u32], pred: &mut [u16]) {
    let nz = dfa.num_states();
    let nl = dfa.num_letters();
    start.fill(0);
    for z in 0..nz {
        for l in 0..nl {
            if let Some(z2) = dfa.step_letter(z as StateId, l)
                && let Some(c) = start.get_mut(z2 as usize * nl + l + 1)
            {
                *c += 1;
            }
        }
    }
    // Prefix sums: `start[k]` becomes the beginning of list k.
    let mut acc = 0u32;
    for s in start.iter_mut() {
        acc += *s;
        *s = acc;
    }
    // Fill, using `start[k]` as list k's cursor; it ends at the beginning of list k + 1.
    for z in 0..nz {
        for l in 0..nl {
            if let Some(z2) = dfa.step_letter(z as StateId, l) {
                let k = z2 as usize * nl + l;
                if let Some(c) = start.get_mut(k) {
                    if let Some(p) = pred.get_mut(*c as usize) {
                        *p = z as u16;
                    }
                    *c += 1;
                }
            }
        }
    }
    // Each cursor now holds its list's end; shift right by one to restore the offsets.
    for k in (1..start.len()).rev() {
        let prev = start.get(k - 1).copied().unwrap_or(0);
        if let Some(s) = start.get_mut(k) {
            *s = prev;
        }
    }
    if let Some(s) = start.first_mut() {
        *s = 0;
    }
}

/// What entering a region costs, per metre of edge, when it produces a letter other
/// than its point's label (one only part of the region can produce). At 1 (the edge
/// length for every letter, the strictly admissible choice) the heuristic and the
/// targets it sets (region points) led to straddled faces, not into the areas: the
/// bench missions took 2-4x the iterations (ordered-10 still +47% at 4). At 8 the
/// regions' points lead wherever they reach the goal, as before, and the rest of each
/// region still counts where they cannot: h stays finite there, and nowhere above the
/// point labels' h (the planner's endurance cut still reads it as a lower bound).
pub const OFF_LABEL_FACTOR: f32 = 8.0;
/// Bucket widths an edge of the longest length spans at most.
const EDGE_SPAN: f32 = 62.0;
/// Buckets in Dial's ring: more than the longest edge cost spans (OFF_LABEL_FACTOR x
/// EDGE_SPAN), so queued keys always fit in it.
const BUCKETS: usize = 512;
/// End of a bucket list.
const END: u32 = u32::MAX - 2;

/// Dial's bucket queue over abstract states keyed by `key`: bucket lists are doubly
/// linked through `next`/`prev` (`next` is `NOT_QUEUED` or `SETTLED` off the lists).
struct Buckets<'h> {
    next: &'h mut [u32],
    prev: &'h mut [u32],
    key: &'h mut [f32],
    heads: &'h mut [u32; BUCKETS],
    q: f32,
    /// Absolute index of the bucket being emptied.
    cur: usize,
    len: usize,
}

impl Buckets<'_> {
    #[inline]
    fn bucket(&self, d: f32) -> usize {
        ((d / self.q) as usize) % BUCKETS
    }

    fn unlink(&mut self, a: usize, b: usize) {
        let n = self.next.get(a).copied().unwrap_or(END);
        let p = self.prev.get(a).copied().unwrap_or(END);
        if p == END {
            if let Some(h) = self.heads.get_mut(b) {
                *h = n;
            }
        } else if let Some(x) = self.next.get_mut(p as usize) {
            *x = n;
        }
        if n != END
            && let Some(x) = self.prev.get_mut(n as usize)
        {
            *x = p;
        }
        self.len -= 1;
    }

    #[inline]
    pub(super) fn push_or_decrease(&mut self, a: usize, d: f32) {
        // Key first: most relaxations fail here, and a settled state's key is below any
        // new `d` (it left a bucket no later than the one being emptied, and every edge
        // costs at least a bucket width), so settled states fail here too.
        let Some(&k) = self.key.get(a) else { return };
        if d >= k {
            return;
        }
        let Some(&n) = self.next.get(a) else { return };
        if n == SETTLED {
            return;
        }
        if n != NOT_QUEUED {
            let b = self.bucket(k);
            self.unlink(a, b);
        }
        if let Some(k) = self.key.get_mut(a) {
            *k = d;
        }
        let b = self.bucket(d);
        let head = self.heads.get(b).copied().unwrap_or(END);
        if let Some(x) = self.next.get_mut(a) {
            *x = head;
        }
        if let Some(x) = self.prev.get_mut(a) {
            *x = END;
        }
        if head != END
            && let Some(x) = self.prev.get_mut(head as usize)
        {
            *x = a as u32;
        }
        if let Some(h) = self.heads.get_mut(b) {
            *h = a as u32;
        }
        self.len += 1;
    }

    fn pop(&mut self) -> Option<usize> {
        if self.len == 0 {
            return None;
        }
        // Queued keys span less than the ring, so a non-empty bucket is near.
        for _ in 0..=BUCKETS {
            let b = self.cur % BUCKETS;
            let head = self.heads.get(b).copied().unwrap_or(END);
            if head != END {
                let a = head as usize;
                self.unlink(a, b);
                if let Some(x) = self.next.get_mut(a) {
                    *x = SETTLED;
                }
                return Some(a);
            }
            self.cur += 1;
        }
        None
    }
}

/// A binary min-heap of abstract states keyed by `key`, with each state's heap index
/// (or `NOT_QUEUED` / `SETTLED`) in `pos`: a settled state is never queued again, so
/// the heap holds at most one layer's states.
pub(super) struct Heap<'h> {
    heap: &'h mut [u32],
    len: usize,
    pos: &'h mut [u32],
    key: &'h mut [f32],
}

impl<'h> Heap<'h> {
    /// An empty heap over states `0..key.len()`; `pos` must hold `NOT_QUEUED` for
    /// every state and `key` each state's key (`INFINITY` for unreached).
    pub(super) fn new(heap: &'h mut [u32], pos: &'h mut [u32], key: &'h mut [f32]) -> Self {
        Heap {
            heap,
            len: 0,
            pos,
            key,
        }
    }

    #[inline]
    fn key(&self, a: usize) -> f32 {
        self.key.get(a).copied().unwrap_or(f32::INFINITY)
    }

    /// State `a`'s key: final once popped.
    #[inline]
    pub(super) fn key_of(&self, a: usize) -> f32 {
        self.key(a)
    }

    #[inline]
    fn at(&self, i: usize) -> usize {
        self.heap.get(i).copied().unwrap_or(0) as usize
    }

    #[inline]
    fn place(&mut self, i: usize, a: usize) {
        if let Some(x) = self.heap.get_mut(i) {
            *x = a as u32;
        }
        if let Some(p) = self.pos.get_mut(a) {
            *p = i as u32;
        }
    }

    fn sift_up(&mut self, mut i: usize, a: usize) {
        let k = self.key(a);
        while i > 0 {
            let parent = (i - 1) / 2;
            let b = self.at(parent);
            if self.key(b) <= k {
                break;
            }
            self.place(i, b);
            i = parent;
        }
        self.place(i, a);
    }

    fn sift_down(&mut self, mut i: usize, a: usize) {
        let k = self.key(a);
        loop {
            let l = 2 * i + 1;
            if l >= self.len {
                break;
            }
            let r = l + 1;
            let c = if r < self.len && self.key(self.at(r)) < self.key(self.at(l)) {
                r
            } else {
                l
            };
            let b = self.at(c);
            if self.key(b) >= k {
                break;
            }
            self.place(i, b);
            i = c;
        }
        self.place(i, a);
    }

    #[inline]
    pub(super) fn push_or_decrease(&mut self, a: usize, d: f32) {
        // Key first: most relaxations fail here, settled states included (their key is
        // final and no larger than any key still to come).
        let Some(&k) = self.key.get(a) else { return };
        if d >= k {
            return;
        }
        let Some(&p) = self.pos.get(a) else { return };
        if p == SETTLED {
            return;
        }
        if p == NOT_QUEUED {
            // Full: cannot happen (the heap holds a layer, the caller checked its size).
            if self.len >= self.heap.len() {
                return;
            }
            self.len += 1;
            if let Some(k) = self.key.get_mut(a) {
                *k = d;
            }
            self.sift_up(self.len - 1, a);
        } else {
            if let Some(k) = self.key.get_mut(a) {
                *k = d;
            }
            self.sift_up(p as usize, a);
        }
    }

    /// Queues `a` at its current key (not yet queued nor settled).
    fn insert(&mut self, a: usize) {
        if self.pos.get(a).copied() != Some(NOT_QUEUED) || self.len >= self.heap.len() {
            return;
        }
        self.len += 1;
        self.sift_up(self.len - 1, a);
    }

    /// Relaxes <z1, r1> for every neighbour r1 of `r2` from `d` at `factor` x the edge:
    /// in the heap when z1 is in the layer `c` being searched, else (a later layer's
    /// state, `c1 > c`) only its key, which that layer queues when its turn comes.
    #[allow(clippy::too_many_arguments)]
    #[inline]
    fn relax_from(
        &mut self,
        c: usize,
        c1: usize,
        base: usize,
        dec: &Decomposition<'_>,
        r2: usize,
        d: f32,
        factor: f32,
        q: f32,
    ) {
        if c1 == c {
            for (r1, len) in dec.neighbors(r2 as RegionId) {
                self.push_or_decrease(base + r1 as usize, d + factor * len.max(q));
            }
        } else {
            for (r1, len) in dec.neighbors(r2 as RegionId) {
                let nd = d + factor * len.max(q);
                if let Some(k) = self.key.get_mut(base + r1 as usize)
                    && nd < *k
                {
                    *k = nd;
                }
            }
        }
    }

    pub(super) fn pop(&mut self) -> Option<usize> {
        if self.len == 0 {
            return None;
        }
        let top = self.at(0);
        self.len -= 1;
        if self.len > 0 {
            let last = self.at(self.len);
            self.sift_down(0, last);
        }
        if let Some(p) = self.pos.get_mut(top) {
            *p = SETTLED;
        }
        Some(top)
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::decomposition::tests::{strip, strip_reach};
    use crate::dfa::{DfaParts, FLAG_ACCEPTING};
    use crate::le::SliceSink;

    /// `F a & F b` over {a, b}: 0 none, 1 a, 2 b, 3 accepting.
    pub(crate) fn coverage2(buf: &mut [u8]) -> usize {
        let letters = [0b00, 0b01, 0b10, 0b11];
        #[rustfmt::skip]
        let next = [0, 1, 2, 3, 1, 1, 3, 3, 2, 3, 2, 3, 3, 3, 3, 3];
        let parts = DfaParts {
            initial: 0,
            names: &["a", "b"],
            letters: &letters,
            flags: &[0, 0, 0, FLAG_ACCEPTING],
            distance: &[1, 1, 1, 0],
            next: &next,
        };
        let mut s = SliceSink::new(buf);
        parts.emit(&mut s).unwrap();
        s.len
    }

    pub(crate) struct Owned {
        pub h: [f32; 256],
        pub slot: [u32; 256],
        pub heap: [u32; 256],
        pub rl: [u16; 16],
        pub ps: [u32; 65],
        pub pred: [u16; 64],
        pub comp: [u16; 16],
        pub order: [u16; 16],
        pub start: [u16; 17],
        pub scratch: [u32; 80],
    }
    impl Owned {
        pub(crate) fn new() -> Self {
            Owned {
                h: [0.0; 256],
                slot: [0; 256],
                heap: [0; 256],
                rl: [0; 16],
                ps: [0; 65],
                pred: [0; 64],
                comp: [0; 16],
                order: [0; 16],
                start: [0; 17],
                scratch: [0; 80],
            }
        }
        pub(crate) fn storage(&mut self) -> AbstractionStorage<'_> {
            AbstractionStorage {
                h: &mut self.h,
                slot: &mut self.slot,
                heap: &mut self.heap,
                components: ComponentStorage {
                    component: &mut self.comp,
                    order: &mut self.order,
                    start: &mut self.start,
                    scratch: &mut self.scratch,
                },
                region_letter: &mut self.rl,
                pred_start: &mut self.ps,
                pred: &mut self.pred,
            }
        }
    }

    #[test]
    fn task_costs_are_charged_where_the_task_completes() {
        // The strip of the test below; a (bit 0) a task of 100 m, b (bit 1) of 7 m.
        let mut db = [0u8; 1024];
        let n = strip(&mut db, &[0, 1, 0, 0, 0, 2]);
        let dec = Decomposition::decode(&db[..n]).unwrap();
        let mut fb = [0u8; 256];
        let m = coverage2(&mut fb);
        let dfa = Dfa::decode(&fb[..m]).unwrap();
        let mut tasks = TaskCosts::NONE;
        tasks.set(0, 100.0);
        tasks.set(1, 7.0);
        // Ignored: they would make the bound more than the task.
        tasks.set(2, f32::NAN);
        tasks.set(3, -5.0);
        tasks.set(MAX_AREAS, 5.0);
        assert_eq!(tasks.of_label(0b1111), 107.0);
        let mut o = Owned::new();
        let a = Abstraction::build(&dfa, &dec, None, tasks, o.storage()).unwrap();
        // Each task once, on top of the 50 m and 60 m tours.
        assert_eq!(a.h(0, 0), 157.0);
        assert_eq!(a.h(0, 3), 167.0);
        // a done: b's task and the 30 m to it.
        assert_eq!(a.h(1, 2), 37.0);
        assert_eq!(a.h(3, 4), 0.0);
        // The path's sums carry the task too.
        let (z, r, c) = a.next_on_path(&dfa, &dec, 0, 0).unwrap();
        assert_eq!((z, r, c), (1, 1, 157.0));
        // Without tasks the same storage gives the plain heuristic again.
        let a = Abstraction::build(&dfa, &dec, None, TaskCosts::NONE, o.storage()).unwrap();
        assert_eq!(a.h(0, 0), 50.0);
    }

    #[test]
    fn heuristic_is_the_shortest_tour_on_a_strip() {
        // Regions 0..6 in a chain 10 m apart; a at region 1, b at region 5.
        let mut db = [0u8; 1024];
        let n = strip(&mut db, &[0, 1, 0, 0, 0, 2]);
        let dec = Decomposition::decode(&db[..n]).unwrap();
        let mut fb = [0u8; 256];
        let m = coverage2(&mut fb);
        let dfa = Dfa::decode(&fb[..m]).unwrap();
        let mut o = Owned::new();
        let a = Abstraction::build(&dfa, &dec, None, TaskCosts::NONE, o.storage()).unwrap();
        // From region 0 with nothing seen: 0 -> 1 (a) -> ... -> 5 (b): 50 m.
        assert_eq!(a.h(0, 0), 50.0);
        // From region 3 with nothing seen: visit a (20 m) then b (40 m) = 60, or b (20)
        // then a (40) = 60.
        assert_eq!(a.h(0, 3), 60.0);
        // Having seen a, from region 2: 30 m to b.
        assert_eq!(a.h(1, 2), 30.0);
        // Accepting is 0 everywhere.
        assert_eq!(a.h(3, 4), 0.0);
        // Next on path from <0, 0> is <1, 1> (into a).
        let (z, r, c) = a.next_on_path(&dfa, &dec, 0, 0).unwrap();
        assert_eq!((z, r, c), (1, 1, 50.0));
        assert!(a.next_on_path(&dfa, &dec, 3, 2).is_some());
    }

    #[test]
    fn unreachable_area_gives_infinite_h_and_recovery_limits_goals() {
        let mut db = [0u8; 1024];
        // No region holds b.
        let n = strip(&mut db, &[0, 1, 0, 0]);
        let dec = Decomposition::decode(&db[..n]).unwrap();
        let mut fb = [0u8; 256];
        let m = coverage2(&mut fb);
        let dfa = Dfa::decode(&fb[..m]).unwrap();
        let mut o = Owned::new();
        let a = Abstraction::build(&dfa, &dec, None, TaskCosts::NONE, o.storage()).unwrap();
        assert!(a.h(0, 0).is_infinite());
        assert!(a.next_on_path(&dfa, &dec, 0, 0).is_none());

        let n = strip(&mut db, &[0, 1, 0, 2]);
        let dec = Decomposition::decode(&db[..n]).unwrap();
        let mut o = Owned::new();
        let a = Abstraction::build(&dfa, &dec, Some(0), TaskCosts::NONE, o.storage()).unwrap();
        // a at 1, b at 3, then back to region 0: 10 + 20 + 30.
        assert_eq!(a.h(0, 0), 60.0);
        assert_eq!(a.h(3, 3), 30.0);
    }

    #[test]
    fn layered_heuristic_equals_a_fixed_point_on_cyclic_automata() {
        extern crate std;
        use std::vec;
        let mut fb = vec![0u8; 1 << 16];
        let mut db = [0u8; 1024];
        let mut layered_runs = 0;
        for seed in 1..150u64 {
            let nz = 1 + (seed as usize * 5) % 15;
            let nl = 1 + (seed as usize) % 4;
            let m = crate::dfa::tests::random_dfa(seed, nz, nl, &mut fb);
            let dfa = Dfa::decode(&fb[..m]).unwrap();
            let nr = 2 + (seed as usize) % 14;
            let labels: vec::Vec<u64> = (0..nr)
                .map(|r| ((r * 7 + seed as usize) % nl) as u64)
                .collect();
            // Some regions reach more than their point's label.
            let reach: vec::Vec<u64> = (0..nr)
                .map(|r| labels[r] | ((r * 3 + seed as usize) % nl) as u64)
                .collect();
            let n = strip_reach(&mut db, &labels, &reach);
            let dec = Decomposition::decode(&db[..n]).unwrap();
            // The queue over every abstract state (Dial's ring), and the one-layer queue
            // when the storage is too short for that (a heap of the largest layer).
            let mut o = Owned::new();
            let a = Abstraction::build(&dfa, &dec, None, TaskCosts::NONE, o.storage()).unwrap();
            let mut ol = Owned::new();
            let layer = {
                let st = ol.storage();
                let c = Components::compute(&dfa, st.components).unwrap();
                c.largest() * nr
            };
            let layered = (layer < nz * nr).then(|| {
                let st = ol.storage();
                let st = AbstractionStorage {
                    heap: &mut st.heap[..layer],
                    ..st
                };
                let b = Abstraction::build(&dfa, &dec, None, TaskCosts::NONE, st).unwrap();
                (0..nz * nr).map(|i| b.h[i]).collect::<vec::Vec<f32>>()
            });
            // Value iteration to the fixed point, independently of any queue.
            let mut h = vec![f32::INFINITY; nz * nr];
            for z in 0..nz {
                if dfa.is_accepting(z as u16) {
                    for r in 0..nr {
                        h[z * nr + r] = 0.0;
                    }
                }
            }
            loop {
                let mut changed = false;
                for z in 0..nz {
                    for r in 0..nr {
                        for r2 in [r.wrapping_sub(1), r + 1] {
                            if r2 >= nr {
                                continue;
                            }
                            let reach = dec.reach(r2 as u16).unwrap();
                            for l in (0..nl as u64).filter(|l| l & !reach == 0) {
                                let z2 = dfa.step(z as u16, l).unwrap() as usize;
                                let k = if l == labels[r2] { 10.0 } else { 80.0 };
                                let c = k + h[z2 * nr + r2];
                                if c < h[z * nr + r] {
                                    h[z * nr + r] = c;
                                    changed = true;
                                }
                            }
                        }
                    }
                }
                if !changed {
                    break;
                }
            }
            // Both queues again, sliced as finely as they go: one settled state or three
            // array entries a unit, one unit a call.
            let fine = Grain { pops: 1, fills: 3 };
            let sliced = |heap_len: Option<usize>| {
                let mut os = Owned::new();
                let mut b = AbstractionBuild::new(None, TaskCosts::NONE);
                let mut calls = 0u64;
                loop {
                    calls += 1;
                    let st = os.storage();
                    let st = match heap_len {
                        Some(n) => AbstractionStorage {
                            heap: &mut st.heap[..n],
                            ..st
                        },
                        None => st,
                    };
                    if let Some(x) = b.step_with(&dfa, &dec, st, 1, fine).unwrap() {
                        assert!(b.is_done() && b.units() >= calls - 1);
                        let h: vec::Vec<f32> = (0..nz * nr).map(|i| x.h[i]).collect();
                        return (h, calls);
                    }
                }
            };
            let (ring_sliced, calls) = sliced(None);
            assert!(calls as usize > nz * nr / 3, "seed {seed}: {calls} slices");
            let layered_sliced = layered.as_ref().map(|_| sliced(Some(layer)).0);
            for z in 0..nz {
                for r in 0..nr {
                    let i = z * nr + r;
                    assert_eq!(ring_sliced[i].to_bits(), a.h[i].to_bits(), "seed {seed}");
                    if let Some(l) = &layered_sliced {
                        assert_eq!(l[i], h[i], "layered, sliced, seed {seed}");
                    }
                    assert_eq!(
                        a.h(z as u16, r as u16),
                        h[z * nr + r],
                        "seed {seed} <{z}, {r}>"
                    );
                    if let Some(l) = &layered {
                        assert_eq!(l[z * nr + r], h[z * nr + r], "layered, seed {seed}");
                    }
                }
            }
            layered_runs += usize::from(layered.is_some());
        }
        assert!(
            layered_runs > 50,
            "{layered_runs} automata with several components"
        );
    }

    #[test]
    fn a_region_partly_in_an_area_can_produce_its_letter() {
        // a lies partly inside region 2, whose point is outside it; b holds region 3.
        let mut db = [0u8; 1024];
        let mut fb = [0u8; 256];
        let m = coverage2(&mut fb);
        let dfa = Dfa::decode(&fb[..m]).unwrap();
        // Point labels alone: no region produces a, so no goal is reachable.
        let n = strip(&mut db, &[0, 0, 0, 2]);
        let dec = Decomposition::decode(&db[..n]).unwrap();
        let mut o = Owned::new();
        let a = Abstraction::build(&dfa, &dec, None, TaskCosts::NONE, o.storage()).unwrap();
        assert!(a.h(0, 0).is_infinite());
        // With region 2's reach {a}: 10 m to 1, into 2 producing a (off its point's
        // label: 8 x 10 m), then 10 m into 3 (b).
        let n = strip_reach(&mut db, &[0, 0, 0, 2], &[0, 0, 1, 2]);
        let dec = Decomposition::decode(&db[..n]).unwrap();
        let mut o = Owned::new();
        let a = Abstraction::build(&dfa, &dec, None, TaskCosts::NONE, o.storage()).unwrap();
        assert_eq!(a.h(0, 0), 10.0 + 80.0 + 10.0);
        // Region 2 still produces its own label at the edge length.
        assert_eq!(a.h(1, 1), 20.0);
        assert_eq!(a.h(0, 3), 80.0 + 10.0);
        let l: heapless::Vec<usize, 4> = letters(&dfa, &dec, 2).collect();
        assert_eq!(&l[..], &[0, 1]);
        assert_eq!(a.next_on_path(&dfa, &dec, 0, 1), Some((1, 2, 90.0)));
        // No larger than with point labels anywhere, where those reach the goal.
        let n = strip_reach(&mut db, &[0, 1, 0, 2], &[1, 1, 1, 2]);
        let dec = Decomposition::decode(&db[..n]).unwrap();
        let mut o = Owned::new();
        let b = Abstraction::build(&dfa, &dec, None, TaskCosts::NONE, o.storage()).unwrap();
        assert_eq!(b.h(0, 0), 30.0);
        assert_eq!(b.h(0, 3), 40.0);
    }

    #[test]
    fn small_storage_is_a_capacity_error() {
        let mut db = [0u8; 1024];
        let n = strip(&mut db, &[0, 1, 0, 2]);
        let dec = Decomposition::decode(&db[..n]).unwrap();
        let mut fb = [0u8; 256];
        let m = coverage2(&mut fb);
        let dfa = Dfa::decode(&fb[..m]).unwrap();
        let mut o = Owned::new();
        let st = o.storage();
        let st = AbstractionStorage {
            h: &mut st.h[..15],
            ..st
        };
        assert_eq!(
            Abstraction::build(&dfa, &dec, None, TaskCosts::NONE, st).unwrap_err(),
            AbstractionError::Capacity(Capacity::AbstractStates)
        );
        let mut o = Owned::new();
        let st = o.storage();
        let st = AbstractionStorage {
            pred: &mut st.pred[..3],
            ..st
        };
        assert_eq!(
            Abstraction::build(&dfa, &dec, None, TaskCosts::NONE, st).unwrap_err(),
            AbstractionError::Capacity(Capacity::DfaTransitions)
        );
    }

    #[test]
    fn predecessor_lists_invert_the_table() {
        let mut fb = [0u8; 256];
        let m = coverage2(&mut fb);
        let dfa = Dfa::decode(&fb[..m]).unwrap();
        let mut ps = [0u32; 17];
        let mut pred = [0u16; 16];
        build_predecessors(&dfa, &mut ps, &mut pred);
        for z2 in 0..4u16 {
            for l in 0..4 {
                let k = z2 as usize * 4 + l;
                let list = &pred[ps[k] as usize..ps[k + 1] as usize];
                for z in 0..4u16 {
                    let is_pred = dfa.step_letter(z, l) == Some(z2);
                    assert_eq!(list.contains(&z), is_pred, "z={z} l={l} z2={z2}");
                }
            }
        }
    }
}
