//! The heuristic over a composite automaton: h(tuple, region) from the region-to-area
//! distances and a tour bound over the areas still open, in place of the paper's
//! <DFA state, region> abstraction, which would enumerate 2^n states for n areas.
//!
//! A part whose open states each wait for one area (without it: stay; with it: move
//! on) is a *sequence* of visits (`sequence_of`): `F a` is `[a]`, an ordered piece
//! `F (a & F b)` is `[a, b]`. While open, its visits still to make join the tour
//! ([`AreaDistances::tour_bound`]: nearest open area plus a minimum spanning tree
//! over the open ones) with their tasks' cost, then the way from the last area to the
//! recovery region; the planned order keeps each sequence's order. Any other part
//! (`G !keepout` is accepting from the start; a guard `!b U a` is not a sequence)
//! weighs its DFA distance in mean roadmap edges; h is the larger of the two bounds.
//! A dead part makes h infinite.
//!
//! While the open visits are the planned order's tail from its `k`-th visit on (the
//! tree follows the order), the tour is `chain(k, r)`: the least roadmap way from
//! `r` through a region of each of those visits in turn, then to the recovery: one
//! Dijkstra per visit of the order, backwards, each seeded at its area's regions with
//! the next one's values. Summing area-to-area legs instead (each the least over all
//! of both areas' regions) assumes every visit is made in the region that suits the
//! next leg best; where that region is far from where the tree gets into the area (a
//! region of the roadmap that reaches across a keep-out strip), h drops toward
//! visits that cannot lead on and rises by the detour once they are made, a trap for
//! the class selection. The chain is what the tree sees after each visit too. Other
//! open sets (a visit made out of the order) tour by the legs.
//!
//! The guide borrows the abstraction's buffers (see [`guide_sizes`]): `h` holds the
//! distances, `heap` the Dijkstra queue, `pred` each part state's DFA distance.

use heapless::Vec;

use crate::capacity::{Capacity, MAX_AREAS, MAX_PARTS};
use crate::composite::{Composite, Tuple};
use crate::decomposition::{Decomposition, RegionId};
use crate::dfa::Label;

use super::abstraction::{Heap, NOT_QUEUED, TaskCosts};
use super::area_distance::{AreaDistanceStorage, AreaDistances};

/// No area: a part that is not a visit.
const NO_AREA: u8 = u8::MAX;

#[derive(Debug, Clone, Copy)]
struct PartInfo {
    shift: u8,
    width: u8,
    /// First of the part's states in `part_dist`.
    offset: u32,
    states: u16,
    props: Label,
    /// A sequence part's visits: `seq_len` entries of [`TourGuide::seq`] from
    /// `seq_start` (none for any other part).
    seq_start: u8,
    seq_len: u8,
}

/// One visit of a sequence part: the part's state that waits for it, and its area.
#[derive(Debug, Clone, Copy)]
struct SeqVisit {
    state: u16,
    area: u8,
}

/// The composite heuristic (see the module docs).
#[derive(Debug)]
pub struct TourGuide<'s> {
    dist: AreaDistances<'s>,
    parts: Vec<PartInfo, MAX_PARTS>,
    /// DFA distance per part state, `u16::MAX` when dead.
    part_dist: &'s [u16],
    /// Roadmap distance from each region to the recovery region (empty without one).
    goal_m: &'s [f32],
    /// Least distance from each area to the recovery region.
    area_goal_m: [f32; MAX_AREAS],
    /// Mean roadmap edge length, m: the unit of a part's DFA distance.
    ell: f32,
    tasks: TaskCosts,
    /// The visits in the order the search follows: a short open tour over the
    /// roadmap distances from the start ([`plan_order`]).
    order: Vec<u8, MAX_AREAS>,
    /// `chain(k, r)` at `k * regions + r`, `k` an index into `order` (see the module
    /// docs).
    chain_m: &'s [f32],
    regions: usize,
    /// The sequence parts' visits, part after part, each part's in its order.
    seq: Vec<SeqVisit, MAX_AREAS>,
    /// Per area, the visit its sequence part makes just before it (`NO_AREA`: none).
    prev: [u8; MAX_AREAS],
}

/// How long each borrowed buffer must be: (`h` f32s, `heap` u32s, `pred` u16s).
pub fn guide_sizes(comp: &Composite<'_>, regions: usize) -> (usize, usize, usize) {
    let n = comp.num_props().min(MAX_AREAS);
    let states: usize = (0..comp.num_parts())
        .filter_map(|i| comp.part(i))
        .map(|(_, d)| d.num_states())
        .sum();
    (2 * n * regions + n * n + regions, 2 * regions, states)
}

impl<'s> TourGuide<'s> {
    /// Runs the Dijkstra searches, reads the parts and orders the visits from
    /// `start`. `h`, `heap` and `pred` are the abstraction's buffers, at least
    /// [`guide_sizes`] long.
    #[allow(clippy::too_many_arguments)]
    pub fn build(
        comp: &Composite<'_>,
        dec: &Decomposition<'_>,
        start: RegionId,
        goal_region: Option<RegionId>,
        tasks: TaskCosts,
        ell: f32,
        h: &'s mut [f32],
        heap: &'s mut [u32],
        pred: &'s mut [u16],
    ) -> Result<Self, Capacity> {
        Self::make(
            comp,
            dec,
            start,
            goal_region,
            tasks,
            ell,
            h,
            heap,
            pred,
            false,
        )
    }

    /// The guide a [`TourGuide::build`] with the same inputs left in `h`: its
    /// distances read as they are, not searched again (a suspended search resumes
    /// every slice on the vehicle). The parts and the order are read again, the same.
    #[allow(clippy::too_many_arguments)]
    pub fn resume(
        comp: &Composite<'_>,
        dec: &Decomposition<'_>,
        start: RegionId,
        goal_region: Option<RegionId>,
        tasks: TaskCosts,
        ell: f32,
        h: &'s mut [f32],
        heap: &'s mut [u32],
        pred: &'s mut [u16],
    ) -> Result<Self, Capacity> {
        Self::make(
            comp,
            dec,
            start,
            goal_region,
            tasks,
            ell,
            h,
            heap,
            pred,
            true,
        )
    }

    #[allow(clippy::too_many_arguments)]
    fn make(
        comp: &Composite<'_>,
        dec: &Decomposition<'_>,
        start: RegionId,
        goal_region: Option<RegionId>,
        tasks: TaskCosts,
        ell: f32,
        h: &'s mut [f32],
        heap: &'s mut [u32],
        pred: &'s mut [u16],
        resumed: bool,
    ) -> Result<Self, Capacity> {
        let regions = dec.num_regions();
        let n = comp.num_props();
        if n > MAX_AREAS {
            return Err(Capacity::Areas);
        }
        let (nh, nq, np) = guide_sizes(comp, regions);
        let h = h.get_mut(..nh).ok_or(Capacity::AbstractStates)?;
        let (heap, pos) = heap
            .get_mut(..nq)
            .and_then(|q| q.split_at_mut_checked(regions))
            .ok_or(Capacity::LayerStates)?;
        let part_dist = pred.get_mut(..np).ok_or(Capacity::DfaTransitions)?;
        let (dist_m, rest) = h
            .split_at_mut_checked(n * regions)
            .ok_or(Capacity::AbstractStates)?;
        let (between_m, rest) = rest
            .split_at_mut_checked(n * n)
            .ok_or(Capacity::AbstractStates)?;
        let (goal_m, chain_m) = rest
            .split_at_mut_checked(regions)
            .ok_or(Capacity::AbstractStates)?;

        let goal_m: &'s [f32] = match goal_region {
            Some(_) if resumed => goal_m,
            Some(g) => {
                goal_m.fill(f32::INFINITY);
                pos.fill(NOT_QUEUED);
                let mut q = Heap::new(heap, pos, goal_m);
                q.push_or_decrease(usize::from(g), 0.0);
                while let Some(r) = q.pop() {
                    let d = q.key_of(r);
                    for (nb, len_m) in dec.neighbors(r as RegionId) {
                        q.push_or_decrease(usize::from(nb), d + len_m);
                    }
                }
                goal_m
            }
            None => &[],
        };
        let mut area_goal_m = [f32::INFINITY; MAX_AREAS];
        if !goal_m.is_empty() {
            for r in 0..regions {
                let reach = dec.reach(r as RegionId).unwrap_or(0);
                let d = goal_m.get(r).copied().unwrap_or(f32::INFINITY);
                for (i, best) in area_goal_m.iter_mut().enumerate().take(n) {
                    if reach >> i & 1 == 1 && d < *best {
                        *best = d;
                    }
                }
            }
        }

        let mut parts: Vec<PartInfo, MAX_PARTS> = Vec::new();
        let mut seq: Vec<SeqVisit, MAX_AREAS> = Vec::new();
        let mut prev = [NO_AREA; MAX_AREAS];
        let mut offset = 0usize;
        for i in 0..comp.num_parts() {
            let (Some((props, dfa)), Some((shift, width))) = (comp.part(i), comp.layout(i)) else {
                return Err(Capacity::DfaStates);
            };
            let states = dfa.num_states();
            for s in 0..states {
                let d = dfa.distance(s as u16).unwrap_or(u16::MAX);
                if let Some(x) = part_dist.get_mut(offset + s) {
                    *x = d;
                }
            }
            let seq_start = seq.len();
            let seq_len = match sequence_of(dfa) {
                Some(v) if seq_start + v.len() <= MAX_AREAS => {
                    for &x in &v {
                        if let Some(p) = prev.get_mut(usize::from(x.area)) {
                            *p = seq
                                .last()
                                .filter(|_| seq.len() > seq_start)
                                .map_or(NO_AREA, |l| l.area);
                        }
                        let _ = seq.push(x);
                    }
                    v.len()
                }
                _ => 0,
            };
            parts
                .push(PartInfo {
                    shift,
                    width,
                    offset: offset as u32,
                    states: states as u16,
                    props,
                    seq_start: seq_start as u8,
                    seq_len: seq_len as u8,
                })
                .map_err(|_| Capacity::DfaStates)?;
            offset += states;
        }
        let st = AreaDistanceStorage {
            dist_m,
            between_m,
            pos: &mut *pos,
            heap: &mut *heap,
        };
        let dist = if resumed {
            AreaDistances::resume(dec, n, st)?
        } else {
            AreaDistances::build(dec, n, st)?
        };
        let visits = {
            let mut g = TourGuide {
                dist,
                parts,
                part_dist,
                goal_m,
                area_goal_m,
                ell,
                tasks,
                order: Vec::new(),
                chain_m: &[],
                regions,
                seq,
                prev,
            };
            let visits = g.open(comp.initial()).map_or(0, |o| o.open);
            g.order = plan_order(
                &g.dist,
                start,
                visits,
                &g.prev,
                &g.tasks,
                &g.area_goal_m,
                g.goal_m.is_empty(),
            );
            if !resumed {
                g.fill_chain(dec, chain_m, heap, pos);
            }
            (g.dist, g.parts, g.order, g.seq)
        };
        let (dist, parts, order, seq) = visits;
        Ok(TourGuide {
            dist,
            parts,
            part_dist,
            goal_m,
            area_goal_m,
            ell,
            tasks,
            order,
            chain_m,
            regions,
            seq,
            prev,
        })
    }

    /// Runs the chain's searches (see the module docs) into `chain_m`, one row of
    /// regions per visit of the order, from the last back: row `k` from the regions
    /// reaching `order[k]`, each seeded with row `k + 1` there (after the last, the
    /// way to the recovery, or 0 without one).
    fn fill_chain(
        &self,
        dec: &Decomposition<'_>,
        chain_m: &mut [f32],
        heap: &mut [u32],
        pos: &mut [u32],
    ) {
        let regions = self.regions;
        chain_m.fill(f32::INFINITY);
        for (k, &a) in self.order.iter().enumerate().rev() {
            let a = usize::from(a);
            let Some((lo, hi)) = chain_m.split_at_mut_checked((k + 1) * regions) else {
                continue;
            };
            let (Some(key), next) = (lo.get_mut(k * regions..), hi.get(..regions)) else {
                continue;
            };
            pos.fill(NOT_QUEUED);
            let mut q = Heap::new(heap, pos, key);
            for r in 0..regions {
                let reaches = dec.reach(r as RegionId).is_some_and(|l| l >> a & 1 == 1);
                if !reaches {
                    continue;
                }
                let on = match next {
                    Some(row) if k + 1 < self.order.len() => {
                        row.get(r).copied().unwrap_or(f32::INFINITY)
                    }
                    _ if !self.goal_m.is_empty() => {
                        self.goal_m.get(r).copied().unwrap_or(f32::INFINITY)
                    }
                    _ => 0.0,
                };
                if on.is_finite() {
                    q.push_or_decrease(r, on);
                }
            }
            while let Some(r) = q.pop() {
                let d = q.key_of(r);
                for (nb, len_m) in dec.neighbors(r as RegionId) {
                    q.push_or_decrease(usize::from(nb), d + len_m);
                }
            }
        }
    }

    /// `chain(k, r)`, m (see the module docs).
    fn chain(&self, k: usize, r: RegionId) -> f32 {
        if usize::from(r) >= self.regions {
            return f32::INFINITY;
        }
        self.chain_m
            .get(k * self.regions + usize::from(r))
            .copied()
            .unwrap_or(f32::INFINITY)
    }

    /// What is left in `t`; `None` when a part is dead.
    fn open(&self, t: Tuple) -> Option<Open> {
        let mut o = Open::default();
        for p in &self.parts {
            let mask = if p.width == 0 {
                0
            } else {
                u64::MAX >> (64 - u32::from(p.width))
            };
            let s = (t.0.checked_shr(u32::from(p.shift)).unwrap_or(0) & mask) as usize;
            if s >= usize::from(p.states) {
                return None;
            }
            let d = *self.part_dist.get(p.offset as usize + s)?;
            if d == u16::MAX {
                return None;
            }
            if d == 0 {
                continue;
            }
            let start = usize::from(p.seq_start);
            let visits = self
                .seq
                .get(start..start + usize::from(p.seq_len))
                .unwrap_or(&[]);
            match visits.iter().position(|v| usize::from(v.state) == s) {
                Some(k) => {
                    for (i, v) in visits.iter().enumerate().skip(k) {
                        let bit = 1u64.checked_shl(u32::from(v.area)).unwrap_or(0);
                        o.open |= bit;
                        if i == k {
                            o.ready |= bit;
                        }
                    }
                }
                None => {
                    o.other = o.other.max(f32::from(d) * self.ell);
                    o.other_props |= p.props;
                }
            }
        }
        Some(o)
    }

    /// The areas of the visit parts (bit `i` = area `i`): the ones a tour may order.
    /// A longer sequence's visits are left out: a move on them could break its order.
    pub fn visit_areas(&self) -> Label {
        self.parts
            .iter()
            .filter(|p| p.seq_len == 1)
            .filter_map(|p| self.seq.get(usize::from(p.seq_start)))
            .fold(0, |m, v| {
                m | 1u64.checked_shl(u32::from(v.area)).unwrap_or(0)
            })
    }

    /// The visits open in `t` (bit `i` = area `i`).
    pub fn open_areas(&self, t: Tuple) -> Label {
        self.open(t).map_or(0, |o| o.open)
    }

    /// The heuristic at `(t, r)`, m: the open visits toured in the planned order
    /// ([`TourGuide::order`]), then to the recovery (the chain while they are the
    /// order's tail, see the module docs); infinite when no goal can be reached. It
    /// guides; [`TourGuide::bound`] bounds.
    pub fn h(&self, t: Tuple, r: RegionId) -> f32 {
        let Some(Open { open, other, .. }) = self.open(t) else {
            return f32::INFINITY;
        };
        let d = &self.dist;
        // The order's tail from its first open visit on, all open: the chain.
        let first = self.order.iter().position(|&a| open >> a & 1 == 1);
        let chain = first.filter(|&k| {
            self.order
                .iter()
                .enumerate()
                .all(|(i, &a)| (open >> a & 1 == 1) == (i >= k))
        });
        let mut at: Option<usize> = None;
        let mut tour = 0.0f32;
        if let Some(k) = chain {
            tour = self.chain(k, r);
        } else {
            for &a in self.order.iter().filter(|&&a| open >> a & 1 == 1) {
                let a = usize::from(a);
                tour += match at {
                    None => d.to_area(a, r),
                    Some(p) => d.between(p, a).min(d.between(a, p)),
                };
                at = Some(a);
            }
        }
        // Visits the order does not hold (none, from the start's tuple) join by the
        // bound.
        let unordered = open & !self.ordered();
        if unordered != 0 {
            tour += d.tour_bound(r, unordered);
        }
        let tail = match at {
            // The chain goes on to the recovery.
            None if chain.is_some() => 0.0,
            None => self.tail(0, r),
            Some(last) if !self.goal_m.is_empty() => {
                self.area_goal_m.get(last).copied().unwrap_or(f32::INFINITY)
            }
            Some(_) => 0.0,
        };
        (tour + tail + self.tasks.of_label(open)).max(other)
    }

    /// A lower bound on the rest of the mission at `(t, r)`, m, up to the roadmap:
    /// the nearest open visit plus a spanning tree of them, the way on to the
    /// recovery, the tasks; the planner's endurance, energy and deadline cuts use it.
    pub fn bound(&self, t: Tuple, r: RegionId) -> f32 {
        let Some(Open { open, other, .. }) = self.open(t) else {
            return f32::INFINITY;
        };
        let tail = self.tail(open, r);
        let tour = self.dist.tour_bound(r, open) + tail + self.tasks.of_label(open);
        tour.max(other)
    }

    /// The visits the planned order holds.
    fn ordered(&self) -> Label {
        self.order.iter().fold(0, |m, &a| m | 1u64 << a)
    }

    /// The planned order of visits.
    pub fn order(&self) -> &[u8] {
        &self.order
    }

    /// The way on to the recovery region after the last open area (0 without one).
    fn tail(&self, open: Label, r: RegionId) -> f32 {
        if self.goal_m.is_empty() {
            0.0
        } else if open == 0 {
            self.goal_m
                .get(usize::from(r))
                .copied()
                .unwrap_or(f32::INFINITY)
        } else {
            bits(open)
                .map(|i| self.area_goal_m.get(i).copied().unwrap_or(f32::INFINITY))
                .fold(f32::INFINITY, f32::min)
        }
    }

    /// The area to head for from `r` in `t`: among the open visits, the one that
    /// starts the cheapest bound on the rest (to it, then on through a spanning tree
    /// of the others, then to the recovery); failing those, the nearest area an
    /// unfinished other part names. `None` when nothing is left to visit.
    pub fn next_area(&self, t: Tuple, r: RegionId) -> Option<usize> {
        let Open {
            open,
            ready,
            other_props,
            ..
        } = self.open(t)?;
        let d = &self.dist;
        if let Some(&a) = self.order.iter().find(|&&a| open >> a & 1 == 1) {
            return Some(usize::from(a));
        }
        if open != 0 {
            // Only a visit its sequence waits for now can be made next.
            return bits(ready)
                .map(|j| {
                    let rest = open & !(1u64 << j);
                    let link = bits(rest)
                        .map(|k| d.between(j, k))
                        .fold(f32::INFINITY, f32::min);
                    let on = if rest == 0 {
                        if self.goal_m.is_empty() {
                            0.0
                        } else {
                            self.area_goal_m.get(j).copied().unwrap_or(f32::INFINITY)
                        }
                    } else {
                        link + d.spanning_tree(rest) + self.tail(rest, r)
                    };
                    (j, d.to_area(j, r) + on)
                })
                .filter(|(_, c)| c.is_finite())
                .min_by(|a, b| a.1.total_cmp(&b.1))
                .map(|(j, _)| j);
        }
        bits(other_props & mask(d.areas()))
            .map(|j| (j, d.to_area(j, r)))
            .filter(|(_, c)| c.is_finite() && *c > 0.0)
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .map(|(j, _)| j)
    }

    /// The neighbour of `r` one edge closer to area `i` (see [`AreaDistances::toward`]).
    pub fn toward(&self, dec: &Decomposition<'_>, i: usize, r: RegionId) -> Option<RegionId> {
        self.dist.toward(dec, i, r)
    }

    /// The neighbour of `r` one edge closer to the recovery region.
    pub fn toward_goal(&self, dec: &Decomposition<'_>, r: RegionId) -> Option<RegionId> {
        let g = |q: RegionId| {
            self.goal_m
                .get(usize::from(q))
                .copied()
                .unwrap_or(f32::INFINITY)
        };
        let here = g(r);
        if here <= 0.0 || !here.is_finite() {
            return None;
        }
        dec.neighbors(r)
            .map(|(n, len_m)| (n, g(n) + len_m))
            .filter(|(_, d)| d.is_finite())
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .map(|(n, _)| n)
    }

    /// The region-to-area distances.
    pub fn distances(&self) -> &AreaDistances<'s> {
        &self.dist
    }
}

/// What a tuple has left to do ([`TourGuide::open`]).
#[derive(Debug, Clone, Copy, Default)]
struct Open {
    /// The sequence parts' visits still to make (a visit part's one area, a longer
    /// sequence's rest).
    open: Label,
    /// Of those, the ones their parts wait for now.
    ready: Label,
    /// The largest other part's DFA distance, m.
    other: f32,
    other_props: Label,
}

/// The visits of a *sequence* part, in order: from its initial state, each live
/// state that is not accepting waits for one area (a letter without it stays, one
/// with it moves on), and the states so met are all of them. `F a` is the sequence
/// `[a]`, `F (a & F b)` is `[a, b]`; a guard (`!b U a`, whose `b` kills) or a
/// response (`G (a -> F b)`, accepting from the start) is none. `None` also when the
/// sequence is longer than [`MAX_AREAS`].
fn sequence_of(dfa: &crate::dfa::Dfa<'_>) -> Option<Vec<SeqVisit, MAX_AREAS>> {
    let mut out: Vec<SeqVisit, MAX_AREAS> = Vec::new();
    let mut s = dfa.initial();
    let letters = dfa.num_letters();
    while !dfa.is_accepting(s) {
        if dfa.is_dead(s) || out.iter().any(|v| v.state == s) {
            return None;
        }
        // The area: in every letter that leaves `s`, and one bit.
        let leaving = (0..letters)
            .filter(|&l| dfa.step_letter(s, l).is_some_and(|t| t != s))
            .filter_map(|l| dfa.letter(l));
        let area = leaving.fold(u64::MAX, |m, l| m & l);
        if area.count_ones() != 1 {
            return None;
        }
        // Every letter with it leaves, and never to a dead state.
        let moves_on = (0..letters).all(|l| {
            let (Some(label), Some(t)) = (dfa.letter(l), dfa.step_letter(s, l)) else {
                return false;
            };
            (label & area == 0) || (t != s && !dfa.is_dead(t))
        });
        if !moves_on {
            return None;
        }
        out.push(SeqVisit {
            state: s,
            area: area.trailing_zeros() as u8,
        })
        .ok()?;
        s = dfa.step_letter(s, dfa.letter_index(area)?)?;
    }
    let live_open = (0..dfa.num_states())
        .filter(|&z| {
            let z = z as u16;
            !dfa.is_accepting(z) && !dfa.is_dead(z)
        })
        .count();
    (live_open == out.len()).then_some(out)
}

/// A short open tour over the visits in `visits` from region `start`, on the roadmap
/// distances: nearest-next, then 2-opt and or-opt moves (a run of 1 to 3 visits moved,
/// either way round) while one shortens it, at most `ORDER_PASSES` passes. It ends at
/// the recovery (`area_goal_m`) unless `open_end`. O(n^2) per pass for n visits.
fn plan_order(
    d: &AreaDistances<'_>,
    start: RegionId,
    visits: Label,
    prev: &[u8; MAX_AREAS],
    tasks: &TaskCosts,
    area_goal_m: &[f32; MAX_AREAS],
    open_end: bool,
) -> Vec<u8, MAX_AREAS> {
    // Whether visit `a` may come once the visits of `placed` are made: its sequence's
    // previous visit is made, or not to make.
    let may_follow = |a: u8, placed: Label| {
        let p = prev.get(usize::from(a)).copied().unwrap_or(NO_AREA);
        p == NO_AREA || visits >> p & 1 == 0 || placed >> p & 1 == 1
    };
    let keeps_sequences = |o: &[u8]| {
        let mut placed = 0u64;
        o.iter().all(|&a| {
            let ok = may_follow(a, placed);
            placed |= 1u64 << a;
            ok
        })
    };
    let leg = |a: u8, b: u8| {
        let (a, b) = (usize::from(a), usize::from(b));
        d.between(a, b).min(d.between(b, a))
    };
    let first = |a: u8| d.to_area(usize::from(a), start);
    let last = |a: u8| {
        if open_end {
            0.0
        } else {
            area_goal_m
                .get(usize::from(a))
                .copied()
                .unwrap_or(f32::INFINITY)
        }
    };
    let length = |o: &[u8]| -> f32 {
        let (Some(&h), Some(&t)) = (o.first(), o.last()) else {
            return 0.0;
        };
        first(h)
            + o.windows(2)
                .map(|w| match w {
                    [a, b] => leg(*a, *b),
                    _ => 0.0,
                })
                .sum::<f32>()
            + last(t)
    };
    // The path past each deadline area's budget along the order (arriving with the
    // tasks before it done), weighed far above any length: a late order loses to any
    // in time. 0 without deadlines, so the length alone decides.
    let late = |o: &[u8]| -> f32 {
        if !tasks.any_deadline() {
            return 0.0;
        }
        let (mut at_m, mut late_m) = (0.0f32, 0.0f32);
        let mut from: Option<u8> = None;
        for &a in o {
            at_m += from.map_or_else(|| first(a), |p| leg(p, a));
            if let Some(by_m) = tasks.deadline_m(usize::from(a)) {
                late_m += (at_m - by_m).max(0.0);
            }
            at_m += tasks.of_area(usize::from(a));
            from = Some(a);
        }
        late_m
    };
    let cost = |o: &[u8]| length(o) + LATE_WEIGHT * late(o);
    // Nearest next.
    let mut order: Vec<u8, MAX_AREAS> = Vec::new();
    let mut left = visits & mask(d.areas());
    let mut at: Option<u8> = None;
    while left != 0 {
        let placed = visits & !left;
        let next = bits(left)
            .map(|j| j as u8)
            .filter(|&j| may_follow(j, placed))
            .min_by(|&a, &b| {
                let c = |x: u8| at.map_or_else(|| first(x), |p| leg(p, x));
                c(a).total_cmp(&c(b))
            });
        let Some(j) = next else {
            break;
        };
        if order.push(j).is_err() {
            break;
        }
        left &= !(1u64 << j);
        at = Some(j);
    }
    let n = order.len();
    let mut best = cost(&order);
    let mut cand: Vec<u8, MAX_AREAS> = Vec::new();
    for _ in 0..ORDER_PASSES {
        let mut improved = false;
        // 2-opt: reverse order[i..=j].
        for i in 0..n {
            for j in i + 1..n {
                cand.clone_from(&order);
                if let Some(s) = cand.get_mut(i..=j) {
                    s.reverse();
                }
                let l = cost(&cand);
                if l < best - 1e-3 && keeps_sequences(&cand) {
                    (best, improved) = (l, true);
                    order.clone_from(&cand);
                }
            }
        }
        // Or-opt: move order[i..i + run] to before position `at` of the rest.
        for run in 1..=3usize.min(n.saturating_sub(1)) {
            for i in 0..=n - run {
                for at in 0..=n - run {
                    for reversed in [false, true] {
                        if (at == i && !reversed) || (reversed && run == 1) {
                            continue;
                        }
                        let block = order.get(i..i + run).unwrap_or(&[]);
                        cand.clear();
                        let rest = order
                            .iter()
                            .enumerate()
                            .filter(|(k, _)| *k < i || *k >= i + run)
                            .map(|(_, &a)| a);
                        for (k, a) in rest.enumerate() {
                            if k == at {
                                push_block(&mut cand, block, reversed);
                            }
                            let _ = cand.push(a);
                        }
                        if at == n - run {
                            push_block(&mut cand, block, reversed);
                        }
                        let l = cost(&cand);
                        if l < best - 1e-3 && keeps_sequences(&cand) {
                            (best, improved) = (l, true);
                            order.clone_from(&cand);
                        }
                    }
                }
            }
        }
        if !improved {
            break;
        }
    }
    order
}

/// How much more a metre past a deadline weighs in [`plan_order`] than a metre of
/// path.
const LATE_WEIGHT: f32 = 1000.0;

/// Most improvement passes of [`plan_order`] (each O(n^2) moves of O(n)).
const ORDER_PASSES: usize = 16;

fn push_block(out: &mut Vec<u8, MAX_AREAS>, block: &[u8], reversed: bool) {
    if reversed {
        for &a in block.iter().rev() {
            let _ = out.push(a);
        }
    } else {
        for &a in block {
            let _ = out.push(a);
        }
    }
}

fn mask(n: usize) -> Label {
    if n >= 64 { u64::MAX } else { (1u64 << n) - 1 }
}

fn bits(mut m: Label) -> impl Iterator<Item = usize> {
    core::iter::from_fn(move || {
        (m != 0).then(|| {
            let i = m.trailing_zeros() as usize;
            m &= m - 1;
            i
        })
    })
}

#[cfg(test)]
pub(crate) mod tests {
    extern crate std;
    use std::vec;
    use std::vec::Vec;

    use super::*;
    use crate::automaton::{Automaton, Interner, InternerStorage};
    use crate::composite::CompositeParts;
    use crate::dfa::{DfaParts, FLAG_ACCEPTING, FLAG_DEAD};
    use crate::le::{CountingSink, SliceSink};
    use crate::planner::tests::{Fixture, TestEnv, owned};
    use crate::planner::{Planner, PlannerSettings, PlannerStatus, verify};

    const NAMES: [&str; 2] = ["a", "b"];
    const LETTERS: [[u64; 2]; 2] = [[0, 1], [0, 2]];

    /// `F a` and `F b` of the planner's test world, as a composite section.
    pub(crate) fn visits() -> Vec<u8> {
        let part = |i: usize| DfaParts {
            initial: 0,
            names: &NAMES,
            letters: &LETTERS[i],
            flags: &[0, FLAG_ACCEPTING],
            distance: &[1, 0],
            next: &[0, 1, 1, 1],
        };
        let parts = [(1u64, part(0)), (2u64, part(1))];
        let mut count = CountingSink::default();
        CompositeParts { parts: &parts }.emit(&mut count).unwrap();
        let mut out = vec![0u8; count.len];
        CompositeParts { parts: &parts }
            .emit(&mut SliceSink::new(&mut out))
            .unwrap();
        out
    }

    /// The guide's borrowed buffers, sized for the test world.
    struct Bufs(Vec<f32>, Vec<u32>, Vec<u16>);

    impl Bufs {
        fn new() -> Self {
            Bufs(vec![0f32; 4096], vec![0u32; 4096], vec![0u16; 16])
        }

        /// [`TourGuide::build`] (or, `resumed`, [`TourGuide::resume`]) over these
        /// buffers, a mean edge of 10 m.
        fn guide<'s>(
            &'s mut self,
            comp: &Composite<'_>,
            dec: &Decomposition<'_>,
            r: RegionId,
            goal: Option<RegionId>,
            tasks: TaskCosts,
            resumed: bool,
        ) -> TourGuide<'s> {
            let Bufs(h, heap, pred) = self;
            if resumed {
                TourGuide::resume(comp, dec, r, goal, tasks, 10.0, h, heap, pred).unwrap()
            } else {
                TourGuide::build(comp, dec, r, goal, tasks, 10.0, h, heap, pred).unwrap()
            }
        }
    }

    /// One part over `a` and `b` (letters none, a, b) with these flags, distances and
    /// successors, as a composite section.
    fn one_part(flags: &[u8], distance: &[u16], next: &[u16]) -> Vec<u8> {
        let part = DfaParts {
            initial: 0,
            names: &NAMES,
            letters: &[0, 1, 2],
            flags,
            distance,
            next,
        };
        let parts = [(3u64, part)];
        let mut count = CountingSink::default();
        CompositeParts { parts: &parts }.emit(&mut count).unwrap();
        let mut out = vec![0u8; count.len];
        CompositeParts { parts: &parts }
            .emit(&mut SliceSink::new(&mut out))
            .unwrap();
        out
    }

    /// `F (b & F a)`: wait for b, then for a.
    fn b_then_a() -> Vec<u8> {
        one_part(
            &[0, 0, FLAG_ACCEPTING],
            &[2, 1, 0],
            &[0, 0, 1, 1, 2, 1, 2, 2, 2],
        )
    }

    /// A deadline reorders the visits: from the top right corner the nearer b first
    /// without one; a first when its budget allows only the direct way there.
    #[test]
    fn a_deadline_brings_its_area_forward_in_the_order() {
        let env = TestEnv::with_current([0.0, 0.0]);
        let fx = Fixture::new(&env);
        let dec = fx.dec();
        let bytes = visits();
        let comp = Composite::decode(&bytes).unwrap();
        let r = dec.region_at(190.0, 90.0).unwrap();
        let guide = |tasks: TaskCosts| {
            let mut bufs = Bufs::new();
            let g = bufs.guide(&comp, &dec, r, None, tasks, false);
            let d = g.distances();
            (
                Vec::from(g.order()),
                d.to_area(0, r),
                d.to_area(1, r) + d.between(1, 0),
            )
        };
        let (order, direct_m, via_b_m) = guide(TaskCosts::NONE);
        assert_eq!(order, [1, 0], "b is nearer");
        assert!(direct_m + 1.0 < via_b_m, "{direct_m} {via_b_m}");
        let mut tasks = TaskCosts::NONE;
        tasks.set_deadline(0, direct_m + 1.0);
        assert_eq!(guide(tasks).0, [0, 1]);
        // A budget the way through b meets leaves the order as it was.
        let mut tasks = TaskCosts::NONE;
        tasks.set_deadline(0, via_b_m + 1.0);
        assert_eq!(guide(tasks).0, [1, 0]);
    }

    #[test]
    fn sequences_are_read_off_the_parts() {
        let seq = |bytes: &[u8]| {
            let comp = Composite::decode(bytes).unwrap();
            let (_, d) = comp.part(0).unwrap();
            sequence_of(d).map(|v| v.iter().map(|x| x.area).collect::<Vec<u8>>())
        };
        let two = visits();
        let comp = Composite::decode(&two).unwrap();
        for i in 0..2 {
            let (_, d) = comp.part(i).unwrap();
            let v = sequence_of(d).unwrap();
            assert_eq!(v.iter().map(|x| x.area).collect::<Vec<_>>(), [i as u8]);
        }
        assert_eq!(seq(&b_then_a()), Some(vec![1, 0]));
        // `!b U a`: b kills.
        let guard = one_part(
            &[0, FLAG_ACCEPTING, FLAG_DEAD],
            &[1, 0, u16::MAX],
            &[0, 1, 2, 1, 1, 1, 2, 2, 2],
        );
        assert_eq!(seq(&guard), None);
        // `G (a -> F b)`: accepting from the start, one open state off the walk.
        let response = one_part(&[FLAG_ACCEPTING, 0], &[0, 1], &[0, 1, 0, 1, 1, 0]);
        assert_eq!(seq(&response), None);
        // `F a | F b` waits for either: no one area.
        let either = one_part(&[0, FLAG_ACCEPTING], &[1, 0], &[0, 1, 1, 1, 1, 1]);
        assert_eq!(seq(&either), None);
    }

    /// An ordered part's visits are toured in its order, whichever is nearer: h and the
    /// lead go to b first from the start's tuple, to a once b is made, and the
    /// planner's plan makes them in that order.
    #[test]
    fn an_ordered_part_is_toured_in_its_order() {
        let env = TestEnv::with_current([0.0, 0.0]);
        let fx = Fixture::new(&env);
        let dec = fx.dec();
        let bytes = b_then_a();
        let comp = Composite::decode(&bytes).unwrap();
        // Start in the region nearest a: the nearest-first tour would take a first.
        let a = crate::planner::Env::area_box_m(&env, 0).unwrap();
        let r = dec
            .region_at(0.5 * (a[0] + a[2]), 0.5 * (a[1] + a[3]))
            .unwrap();
        let mut bufs = Bufs::new();
        let g = bufs.guide(&comp, &dec, r, None, TaskCosts::NONE, false);
        let d = g.distances();
        assert!(d.to_area(0, r) < d.to_area(1, r), "a is the nearer");
        let t0 = comp.initial();
        assert_eq!(g.open_areas(t0), 0b11);
        assert_eq!(g.order(), [1, 0]);
        assert_eq!(g.next_area(t0, r), Some(1));
        assert!(g.h(t0, r) >= d.to_area(1, r) + d.between(1, 0) - 1e-3);
        assert_eq!(g.visit_areas(), 0, "no moves on a longer sequence");
        // Entering a first changes nothing; b then a finishes.
        assert_eq!(comp.step(t0, 0b01).unwrap(), t0);
        let t1 = comp.step(t0, 0b10).unwrap();
        assert_eq!(g.open_areas(t1), 0b01);
        assert_eq!(g.next_area(t1, r), Some(0));
        assert_eq!(g.h(comp.step(t1, 0b01).unwrap(), r), 0.0);

        for seed in 1..=3 {
            let (steps, ..) = fly_composite(&env, &env.p, &bytes, seed);
            let first = |bit: u64| steps.iter().position(|s| s.label & bit != 0);
            assert!(first(0b10).unwrap() < steps.len(), "seed {seed}: b made");
            let after_b = first(0b10).unwrap();
            assert!(
                steps.iter().skip(after_b).any(|s| s.label & 0b01 != 0),
                "seed {seed}: a after b"
            );
        }
    }

    #[test]
    fn h_tours_the_open_areas_and_is_zero_once_both_are_visited() {
        let env = TestEnv::with_current([0.0, 0.0]);
        let fx = Fixture::new(&env);
        let dec = fx.dec();
        let bytes = visits();
        let comp = Composite::decode(&bytes).unwrap();
        let r = dec.region_at(5.0, 5.0).unwrap();
        let mut bufs = Bufs::new();
        let g = bufs.guide(&comp, &dec, r, None, TaskCosts::NONE, false);
        let t0 = comp.initial();
        assert_eq!(g.open_areas(t0), 0b11);
        let d = g.distances();
        let both = d.to_area(0, r).min(d.to_area(1, r)) + d.between(0, 1);
        // Two areas: the planned order goes to the nearer first; h, the way through a
        // region of each in turn, is at least the bound (the legs' sum).
        assert!(g.h(t0, r) >= both - 1e-3, "{} vs {both}", g.h(t0, r));
        assert!((g.bound(t0, r) - both).abs() < 1e-3);
        let first = usize::from(g.order()[0]);
        assert_eq!(g.next_area(t0, r), Some(first));
        let t1 = comp.step(t0, 0b01).unwrap();
        assert_eq!(g.open_areas(t1), 0b10);
        assert!((g.h(t1, r) - d.to_area(1, r)).abs() < 1e-3);
        assert_eq!(g.next_area(t1, r), Some(1));
        let t2 = comp.step(t1, 0b10).unwrap();
        assert_eq!(g.h(t2, r), 0.0);
        assert_eq!(g.next_area(t2, r), None);
    }

    /// On the order's tails h is the chain: consistent along every roadmap edge, never
    /// rising where a visit is made, and equal across the visit in the region that
    /// leads on best (the legs' sum would drop toward a visit and rise after it).
    #[test]
    fn the_chain_is_consistent_across_edges_and_visits() {
        let env = TestEnv::with_current([0.0, 0.0]);
        let fx = Fixture::new(&env);
        let dec = fx.dec();
        let bytes = visits();
        let comp = Composite::decode(&bytes).unwrap();
        let r0 = dec.region_at(5.0, 5.0).unwrap();
        let goal = dec.region_at(90.0, 90.0);
        let mut bufs = Bufs::new();
        let g = bufs.guide(&comp, &dec, r0, goal, TaskCosts::NONE, false);
        let first = usize::from(g.order()[0]);
        let t0 = comp.initial();
        let t1 = comp.step(t0, 1u64 << first).unwrap();
        assert_eq!(g.open_areas(t1).count_ones(), 1);
        let mut tight = false;
        for q in 0..dec.num_regions() as RegionId {
            for t in [t0, t1] {
                assert!(g.h(t, q).is_finite());
                for (n, len_m) in dec.neighbors(q) {
                    assert!(g.h(t, q) <= len_m + g.h(t, n) + 1e-2, "edge {q}-{n}");
                }
            }
            if dec.reach(q).is_some_and(|l| l >> first & 1 == 1) {
                assert!(g.h(t0, q) <= g.h(t1, q) + 1e-3, "visit in {q}");
                tight |= (g.h(t0, q) - g.h(t1, q)).abs() < 1e-3;
            }
        }
        assert!(tight);
    }

    /// A resumed guide reads what the build left, with a recovery region too: every
    /// value and the order equal the build's, with the searches' scratch clobbered.
    #[test]
    fn a_resumed_guide_reads_the_built_one() {
        let env = TestEnv::with_current([0.0, 0.0]);
        let fx = Fixture::new(&env);
        let dec = fx.dec();
        let bytes = visits();
        let comp = Composite::decode(&bytes).unwrap();
        let r = dec.region_at(5.0, 5.0).unwrap();
        let goal = dec.region_at(90.0, 90.0);
        let regions = dec.num_regions() as u16;
        let t0 = comp.initial();
        let t1 = comp.step(t0, 0b01).unwrap();
        let read = |g: &TourGuide<'_>| {
            let mut v = std::vec::Vec::new();
            for q in 0..regions {
                for t in [t0, t1] {
                    v.push((g.h(t, q), g.bound(t, q), g.next_area(t, q)));
                }
                v.push((g.toward_goal(&dec, q).map_or(-1.0, f32::from), 0.0, None));
            }
            (v, std::vec::Vec::from(g.order()))
        };
        let mut bufs = Bufs::new();
        let built = read(&bufs.guide(&comp, &dec, r, goal, TaskCosts::NONE, false));
        bufs.1.fill(7);
        let g = bufs.guide(&comp, &dec, r, goal, TaskCosts::NONE, true);
        assert_eq!(read(&g), built);
    }

    /// The composite section `bytes` planned over `env` (`p` its vehicle) with `seed`,
    /// solved and verified: the plan's steps and cost, the planner's counters and the
    /// tuples interned.
    pub(crate) fn fly_composite<E: crate::planner::Env>(
        env: &E,
        p: &crate::vehicle::VehicleParams,
        bytes: &[u8],
        seed: u64,
    ) -> (
        Vec<crate::planner::PlanStep>,
        crate::planner::Cost,
        crate::planner::Stats,
        usize,
    ) {
        let fx = Fixture::new(&TestEnv::with_current([0.05, 0.0]));
        let dec = fx.dec();
        let comp = Composite::decode(bytes).unwrap();
        let (mut tuples, mut index, mut len) = (vec![0u64; 256], vec![0u16; 512], 0u32);
        let interner = Interner::new(InternerStorage {
            tuples: &mut tuples,
            index: &mut index,
            len: &mut len,
        })
        .unwrap();
        let aut = Automaton::Composite(&comp, interner);
        let settings = PlannerSettings {
            seed,
            max_iterations: 20_000,
            ..Default::default()
        };
        let mut st = owned(4096, 20_000, 4000, 4000, 1000);
        let mut pl = Planner::new(env, aut, &dec, p, &settings, st.storage()).unwrap();
        assert_eq!(pl.run(), PlannerStatus::Solved, "seed {seed}");
        let plan = pl.plan().unwrap();
        verify(env, aut, p, &p.start, plan.steps, 3.0).unwrap();
        (plan.steps.to_vec(), plan.cost, pl.stats(), interner.len())
    }

    #[test]
    fn the_planner_flies_a_composite_and_the_single_dfa_accepts_the_plan() {
        let env = TestEnv::with_current([0.05, 0.0]);
        let fx = Fixture::new(&env);
        let single = fx.dfa();
        let bytes = visits();
        for seed in 1..=5 {
            let (steps, _, _, tuples) = fly_composite(&env, &env.p, &bytes, seed);
            // The monolithic DFA, stepped on the plan's labels alone, accepts it.
            let mut z = single.initial();
            for s in &steps {
                z = single.step(z, s.label).unwrap();
            }
            assert!(single.is_accepting(z), "seed {seed}");
            assert!(tuples >= 3, "initial, one area, both");
        }
    }

    #[test]
    fn a_full_interner_is_a_capacity_status() {
        let env = TestEnv::with_current([0.0, 0.0]);
        let fx = Fixture::new(&env);
        let dec = fx.dec();
        let bytes = visits();
        let comp = Composite::decode(&bytes).unwrap();
        let (mut tuples, mut index, mut len) = (vec![0u64; 1], vec![0u16; 2], 0u32);
        let interner = Interner::new(InternerStorage {
            tuples: &mut tuples,
            index: &mut index,
            len: &mut len,
        })
        .unwrap();
        let aut = Automaton::Composite(&comp, interner);
        let settings = PlannerSettings {
            seed: 1,
            max_iterations: 20_000,
            ..Default::default()
        };
        let mut st = owned(4096, 20_000, 4000, 4000, 1000);
        let mut p = Planner::new(&env, aut, &dec, &env.p, &settings, st.storage()).unwrap();
        assert_eq!(p.run(), PlannerStatus::CapacityExhausted(Capacity::Tuples));
    }
}
