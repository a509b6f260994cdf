//! Plans in caller storage: the steering segments (tree edges) and, simulated from
//! them, the state, helm set-point, label and DFA state at every propagation step.

use crate::dfa::{Label, StateId};
use crate::vehicle::{Fix, Helm, VehicleParams, VehicleState};
use crate::world::Task;

use super::abstraction::Capacity;
use super::{Cursor, Sim, StepFail};

/// Steer toward `target_m` at `speed_mps` for `steps` propagation steps; with
/// `surface`, toward the surface (a surfacing for a GPS fix, [`Sim::advance`]).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Segment {
    pub target_m: [f32; 2],
    pub speed_mps: f32,
    pub steps: u16,
    pub surface: bool,
    /// Index of the plan step the segment starts at (filled by extraction).
    pub start_step: u32,
}

impl Segment {
    /// All zeros (the `Default`), usable in a `static`.
    pub const ZERO: Segment = Segment {
        target_m: [0.0; 2],
        speed_mps: 0.0,
        steps: 0,
        surface: false,
        start_step: 0,
    };
}

/// One propagation step of a plan: the state, the helm set-point applied from it to
/// the next state (the last step repeats the one before), the state's label and the
/// DFA state after reading it.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PlanStep {
    pub state: VehicleState,
    pub helm: Helm,
    pub label: Label,
    pub dfa_state: StateId,
    pub band_reached: bool,
    /// The GPS-fix accounting at `state`.
    pub fix: Fix,
    /// The task accounting at `state`.
    pub task: Task,
}

impl PlanStep {
    /// All zeros (the `Default`), usable in a `static`.
    pub const ZERO: PlanStep = PlanStep {
        state: VehicleState::ZERO,
        helm: Helm::ZERO,
        label: 0,
        dfa_state: 0,
        band_reached: false,
        fix: Fix::FRESH,
        task: Task::OUTSIDE,
    };
}

/// Plan cost.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Cost {
    /// Travel time, the cost the planner minimises.
    pub duration_s: f32,
    /// Length over ground.
    pub length_m: f32,
    /// Energy of the power model ([`crate::vehicle::VehicleParams::power_w`]), Wh.
    pub energy_wh: f32,
}

impl Cost {
    /// The cost an objective minimises: energy under `energy`, else the duration.
    #[inline]
    pub fn objective(&self, by_energy: bool) -> f32 {
        if by_energy {
            self.energy_wh
        } else {
            self.duration_s
        }
    }
}

/// Energy of one plan step from `a` to `b`, J.
#[inline]
fn step_energy_j(p: &VehicleParams, a: &VehicleState, b: &VehicleState) -> f32 {
    p.step_energy_j(a.speed_mps, b.speed_mps)
}

/// Energy of a run of plan steps, J.
pub fn steps_energy_j(p: &VehicleParams, steps: &[PlanStep]) -> f32 {
    steps
        .windows(2)
        .map(|w| match w {
            [a, b] => step_energy_j(p, &a.state, &b.state),
            _ => 0.0,
        })
        .sum()
}

/// Plan storage handed in by the caller.
#[derive(Debug)]
pub struct PlanStorage<'s> {
    /// >= the longest plan's steps + 1.
    pub steps: &'s mut [PlanStep],
    /// >= the most segments of a plan.
    pub segments: &'s mut [Segment],
    /// Same length as `segments`: candidate plans during improvement.
    pub scratch: &'s mut [Segment],
}

/// A plan held in storage.
#[derive(Debug)]
pub struct PlanBuf<'s> {
    pub st: PlanStorage<'s>,
    pub num_steps: usize,
    pub num_segments: usize,
    pub cost: Cost,
}

/// A finished, verified plan.
#[derive(Debug, Clone, Copy)]
pub struct Plan<'p> {
    pub steps: &'p [PlanStep],
    pub segments: &'p [Segment],
    pub cost: Cost,
}

impl Plan<'_> {
    /// Waypoints: the state at the end of every segment (the tree vertices on the path).
    pub fn waypoints(&self) -> impl Iterator<Item = VehicleState> + '_ {
        let last = self.steps.len().saturating_sub(1);
        self.segments.iter().enumerate().filter_map(move |(i, _)| {
            let end = self
                .segments
                .get(i + 1)
                .map_or(last, |n| n.start_step as usize);
            self.steps.get(end).map(|s| s.state)
        })
    }
}

/// Why a simulation of segments did not give a plan.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SimError {
    Step(StepFail),
    /// The segments ended without reaching the goal.
    NoGoal,
    Capacity(Capacity),
}

impl<'s> PlanBuf<'s> {
    pub fn new(st: PlanStorage<'s>) -> Self {
        PlanBuf {
            st,
            num_steps: 0,
            num_segments: 0,
            cost: Cost::default(),
        }
    }

    /// Simulates `segments[..n]` (already in `self.st.segments`) from `start` into the
    /// step array, stopping at the goal; truncates the segments there and records each
    /// one's start step.
    pub fn extract<S: Sim + ?Sized>(
        &mut self,
        sim: &S,
        start: Cursor,
        n: usize,
    ) -> Result<(), SimError> {
        let first = self
            .st
            .steps
            .get_mut(0)
            .ok_or(SimError::Capacity(Capacity::PlanSteps))?;
        *first = step_of(&start, Helm::default());
        self.simulate(sim, start, 0, 0, 0.0, 0.0, n)
    }

    /// Re-simulates `segments[from..n]` from the recorded step where segment `from`
    /// starts, keeping the steps before it: simulation is deterministic, so this equals
    /// a full [`PlanBuf::extract`] when only segments `from..` changed.
    pub fn extract_from<S: Sim + ?Sized>(
        &mut self,
        sim: &S,
        from: usize,
        n: usize,
    ) -> Result<(), SimError> {
        let k = self
            .st
            .segments
            .get(from)
            .map_or(0, |s| s.start_step as usize);
        let start = self.cursor_at(sim, k).ok_or(SimError::NoGoal)?;
        let steps = self.st.steps.get(..=k).unwrap_or(&[]);
        let prefix = steps
            .windows(2)
            .map(|w| match w {
                [a, b] => dist(&a.state, &b.state),
                _ => 0.0,
            })
            .sum();
        let energy = steps_energy_j(sim.params(), steps);
        self.simulate(sim, start, from, k, prefix, energy, n)
    }

    /// Simulates `segments[from..n]` from `start`, recorded at step `k` with `length` m
    /// travelled and `energy_j` used before it.
    #[allow(clippy::too_many_arguments)]
    fn simulate<S: Sim + ?Sized>(
        &mut self,
        sim: &S,
        start: Cursor,
        from: usize,
        mut k: usize,
        mut length: f32,
        mut energy_j: f32,
        n: usize,
    ) -> Result<(), SimError> {
        let cap = SimError::Capacity;
        let steps = &mut *self.st.steps;
        let segs = self
            .st
            .segments
            .get_mut(from..n)
            .ok_or(cap(Capacity::PlanSegments))?;
        let mut cur = start;
        let mut used = from;
        let mut goal = sim.is_goal(&cur);
        for seg in segs.iter_mut() {
            if goal {
                break;
            }
            seg.start_step = k as u32;
            used += 1;
            let mut done = 0u16;
            while done < seg.steps {
                let prev = cur.state;
                let helm = sim
                    .advance(&mut cur, seg.target_m, seg.speed_mps, seg.surface)
                    .map_err(SimError::Step)?;
                length += dist(&prev, &cur.state);
                energy_j += step_energy_j(sim.params(), &prev, &cur.state);
                if let Some(p) = steps.get_mut(k) {
                    p.helm = helm;
                }
                k += 1;
                done += 1;
                let slot = steps.get_mut(k).ok_or(cap(Capacity::PlanSteps))?;
                *slot = step_of(&cur, helm);
                if sim.is_goal(&cur) {
                    goal = true;
                    break;
                }
            }
            seg.steps = done;
        }
        if !goal {
            return Err(SimError::NoGoal);
        }
        let t0 = steps.first().map_or(0.0, |s| s.state.t_s);
        self.num_steps = k + 1;
        self.num_segments = used;
        self.cost = Cost {
            duration_s: cur.state.t_s - t0,
            length_m: length,
            energy_wh: energy_j / 3600.0,
        };
        Ok(())
    }

    pub fn plan(&self) -> Plan<'_> {
        Plan {
            steps: self.st.steps.get(..self.num_steps).unwrap_or(&[]),
            segments: self.st.segments.get(..self.num_segments).unwrap_or(&[]),
            cost: self.cost,
        }
    }

    /// The cursor at plan step `k`.
    pub fn cursor_at<S: Sim + ?Sized>(&self, sim: &S, k: usize) -> Option<Cursor> {
        let p = self.st.steps.get(..self.num_steps)?.get(k)?;
        Some(sim.cursor(p.state, p.dfa_state, p.band_reached, p.label, p.fix, p.task))
    }

    /// Tries replacing segments `i..=j` by one segment steering straight to where
    /// segment `j` ends at `speed_mps`. Keeps it (and re-extracts) when the result
    /// still reaches the goal, stays valid (within the energy budget too), and costs
    /// less by the objective ([`Sim::by_energy`]). Returns whether it was kept.
    pub fn try_shortcut<S: Sim + ?Sized>(
        &mut self,
        sim: &S,
        i: usize,
        j: usize,
        max_steps: u16,
        speed_mps: f32,
    ) -> Result<bool, SimError> {
        let n = self.num_segments;
        if i >= j || j >= n {
            return Ok(false);
        }
        let k0 = self.st.segments.get(i).map_or(0, |s| s.start_step as usize);
        // Past the last segment the join is the plan's last step (the storage may hold
        // segments of an older plan beyond `num_segments`).
        let m = self
            .st
            .segments
            .get(j + 1)
            .filter(|_| j + 1 < n)
            .map_or(self.num_steps.saturating_sub(1), |s| s.start_step as usize);
        let route = Route {
            from: (i, k0),
            vias: &[],
            join: (j + 1, m),
            max_steps,
            speed_mps,
            join_state: true,
        };
        self.reroute(sim, &route)
    }

    /// Tries flying from plan step `from_step` through `vias` (each leg ends on its
    /// area's visit, [`Via`]) and straight on to where the plan is at `join_step`,
    /// then the plan's own segments from there, all within `max_steps` steps to the
    /// join. Kept on the terms of [`PlanBuf::try_shortcut`], except that the state at
    /// the join may differ from the plan's (a reordered window of visits arrives in
    /// the same tuple; one that visits more is still judged by the goal).
    pub fn try_route<S: Sim + ?Sized>(
        &mut self,
        sim: &S,
        from_step: usize,
        vias: &[Via],
        join_step: usize,
        max_steps: u16,
        speed_mps: f32,
    ) -> Result<bool, SimError> {
        let segs = self.st.segments.get(..self.num_segments).unwrap_or(&[]);
        // The segment holding a step: the last one starting at or before it.
        let holding = |k: usize| segs.iter().rposition(|s| s.start_step as usize <= k);
        let (Some(i), Some(j)) = (holding(from_step), holding(join_step)) else {
            return Ok(false);
        };
        // Rejoining at a segment's first step takes that segment whole.
        let route = Route {
            from: (i, from_step),
            vias,
            join: (j, join_step),
            max_steps,
            speed_mps,
            join_state: false,
        };
        self.reroute(sim, &route)
    }

    /// The candidate of `route`: the plan up to its start, the new legs, the rest of
    /// the plan from its join, simulated; kept when better (see the callers).
    fn reroute<S: Sim + ?Sized>(&mut self, sim: &S, route: &Route<'_>) -> Result<bool, SimError> {
        let n = self.num_segments;
        let last = self.num_steps.saturating_sub(1);
        let ((i, k0), (jn, m_step)) = (route.from, route.join);
        let (max_steps, speed) = (route.max_steps, route.speed_mps);
        if i >= n || k0 >= m_step || m_step > last || route.vias.len() > MAX_VIAS {
            return Ok(false);
        }
        let seg_i = *self.st.segments.get(i).ok_or(SimError::NoGoal)?;
        let Some((end, joined)) = self.st.steps.get(m_step).map(|s| (s.state, s.dfa_state)) else {
            return Ok(false);
        };
        let Some(mut cur) = self.cursor_at(sim, k0) else {
            return Ok(false);
        };
        let target = [end.x_m, end.y_m];
        // The candidate's steps are recorded past the plan (when the storage has room),
        // so a kept shortcut is copied into place instead of simulated again.
        let base = self.num_steps;
        let t0 = self.st.steps.first().map_or(0.0, |s| s.state.t_s);
        let mut rec = Recorder {
            steps: &mut *self.st.steps,
            base,
            len: 0,
            ok: true,
            length_m: 0.0,
            energy_j: 0.0,
            params: sim.params(),
        };
        rec.start(&cur);
        let mut done = 0u16;
        let mut goal = false;
        let mut legs: heapless::Vec<Segment, { MAX_VIAS + 1 }> = heapless::Vec::new();
        let leg = |target_m, steps, from: u16| Segment {
            target_m,
            speed_mps: speed,
            steps,
            surface: false,
            start_step: (k0 + usize::from(from)) as u32,
        };
        // Areas the candidate has been in: a via already visited on the way is skipped.
        let mut seen: Label = cur.label;
        for via in route.vias {
            let bit = 1u64.checked_shl(u32::from(via.area)).unwrap_or(0);
            if bit == 0 || seen & bit != 0 {
                continue;
            }
            let from = done;
            loop {
                if done.saturating_add(1) >= max_steps {
                    return Ok(false);
                }
                let prev = cur.state;
                let Ok(helm) = sim.advance(&mut cur, via.target_m, speed, false) else {
                    return Ok(false);
                };
                rec.push(&prev, &cur, helm);
                done += 1;
                seen |= cur.label;
                if sim.is_goal(&cur) {
                    goal = true;
                    break;
                }
                if cur.label & bit != 0 {
                    break;
                }
                // At the point without the visit: the point is not deep enough inside.
                if sim.reached(&cur, via.target_m) {
                    return Ok(false);
                }
            }
            if legs.push(leg(via.target_m, done - from, from)).is_err() {
                return Ok(false);
            }
            if goal {
                break;
            }
        }
        if !goal {
            let from = done;
            let mut reached = false;
            // The rest keeps its step counts, so the gain is what the shortcut saves: one
            // that does not arrive a step early cannot win and is not replayed.
            while done + 1 < max_steps {
                let prev = cur.state;
                let Ok(helm) = sim.advance(&mut cur, target, speed, false) else {
                    return Ok(false);
                };
                rec.push(&prev, &cur, helm);
                done += 1;
                if sim.is_goal(&cur) {
                    goal = true;
                    break;
                }
                if sim.reached(&cur, target) {
                    reached = true;
                    break;
                }
            }
            if !goal && !reached {
                return Ok(false);
            }
            // A shortcut joins the plan at a product state: it must arrive in the DFA
            // state the plan had there, or it skipped (or added) a visit the rest does
            // not make up.
            if !goal && route.join_state && joined != cur.z {
                return Ok(false);
            }
            if legs.push(leg(target, done - from, from)).is_err() {
                return Ok(false);
            }
        }
        // Candidate: segments[..i], segment i cut at the start, the legs, the rest of
        // the segment holding the join and the ones after, each with the steps it
        // actually ran (the one reaching the goal is cut there, later ones dropped).
        let cap = SimError::Capacity(Capacity::PlanSegments);
        let segs = &*self.st.segments;
        let cut = k0 - seg_i.start_step as usize;
        let prefix_n = if cut > 0 { i + 1 } else { i };
        let rem = match segs.get(jn) {
            Some(sj) if jn < n => {
                let j_end = segs
                    .get(jn + 1)
                    .filter(|_| jn + 1 < n)
                    .map_or(last, |s| s.start_step as usize);
                let left = j_end.saturating_sub(m_step);
                let Ok(cut_steps) = u16::try_from(left) else {
                    return Ok(false);
                };
                let steps = if m_step == sj.start_step as usize {
                    sj.steps
                } else {
                    cut_steps
                };
                // A join at the segment's start takes it whole, as it stands (a
                // shortcut's rest is the plan's segments after it, unchanged).
                let whole = m_step == sj.start_step as usize;
                (whole || steps > 0).then_some(Segment {
                    steps,
                    start_step: m_step as u32,
                    ..*sj
                })
            }
            _ => None,
        };
        let tail = segs.get(jn + 1..n).unwrap_or(&[]);
        let rest_len = usize::from(rem.is_some()) + tail.len();
        let mut m = prefix_n + legs.len();
        {
            let scratch = &mut *self.st.scratch;
            let out = scratch.get_mut(..m + rest_len).ok_or(cap)?;
            for (o, s) in out.iter_mut().zip(segs.get(..i).unwrap_or(&[])) {
                *o = *s;
            }
            if cut > 0
                && let Some(o) = out.get_mut(i)
            {
                let Ok(steps) = u16::try_from(cut) else {
                    return Ok(false);
                };
                *o = Segment { steps, ..seg_i };
            }
            for (o, l) in out.iter_mut().skip(prefix_n).zip(legs.iter()) {
                *o = *l;
            }
            let mut k = k0 + done as usize;
            let old_last = last;
            let mut lag = Lag::default();
            for (r, seg) in rem.iter().chain(tail.iter()).enumerate() {
                if goal {
                    break;
                }
                // The last segment may run on while the candidate is still faster: an
                // approach shifted by the shortcut that misses the goal by a hair at
                // its old step count reaches it a few steps later.
                let steps = if r + 1 == rest_len {
                    let left = old_last.saturating_sub(k + 1);
                    seg.steps.max(u16::try_from(left).unwrap_or(u16::MAX))
                } else {
                    seg.steps
                };
                let mut ran = 0u16;
                for _ in 0..steps {
                    let prev = cur.state;
                    let Ok(helm) = sim.advance(&mut cur, seg.target_m, seg.speed_mps, seg.surface)
                    else {
                        return Ok(false);
                    };
                    rec.push(&prev, &cur, helm);
                    ran += 1;
                    if sim.is_goal(&cur) {
                        goal = true;
                        break;
                    }
                }
                let z_at = |k: usize| rec.steps.get(k).map(|s| s.dfa_state);
                let start = seg.start_step as usize;
                if !goal && lag.behind(cur.z, z_at(start), z_at(start + seg.steps as usize)) {
                    return Ok(false);
                }
                if let Some(o) = out.get_mut(m) {
                    *o = Segment {
                        steps: ran,
                        start_step: k as u32,
                        ..*seg
                    };
                }
                k += ran as usize;
                m += 1;
            }
        }
        if !goal {
            return Ok(false);
        }
        let by_energy = sim.by_energy();
        let budget_j = sim.params().energy_budget_j();
        // Energy before the shortcut: only needed when energy is priced or limited.
        let prefix_j = if by_energy || budget_j.is_some() {
            steps_energy_j(sim.params(), rec.steps.get(..=k0).unwrap_or(&[]))
        } else {
            0.0
        };
        let cand_j = prefix_j + rec.energy_j;
        if budget_j.is_some_and(|b| cand_j > b) {
            return Ok(false);
        }
        let better = if by_energy {
            cand_j / 3600.0 < self.cost.energy_wh
        } else {
            cur.state.t_s - t0 < self.cost.duration_s
        };
        if !better {
            return Ok(false);
        }
        let (recorded, cand_len, cand_length) = (rec.ok, rec.len, rec.length_m);
        let (segs, scratch) = (&mut *self.st.segments, &*self.st.scratch);
        for (o, s) in segs.iter_mut().zip(scratch.get(..m).unwrap_or(&[])) {
            *o = *s;
        }
        let fits = base
            .checked_add(cand_len)
            .is_some_and(|e| e <= self.st.steps.len())
            && k0.checked_add(cand_len).is_some_and(|e| e <= base);
        if !recorded || !fits {
            self.extract_from(sim, i, m)?;
            return Ok(true);
        }
        let prefix: f32 = self
            .st
            .steps
            .get(..=k0)
            .unwrap_or(&[])
            .windows(2)
            .map(|w| match w {
                [a, b] => dist(&a.state, &b.state),
                _ => 0.0,
            })
            .sum();
        // In bounds and non-overlapping (`fits`): the candidate is shorter than the
        // plan it replaces. Split and zipped rather than `copy_within`, whose range
        // checks the optimiser cannot drop (the link-time panic proof).
        if let Some((head, tail)) = self.st.steps.split_at_mut_checked(base) {
            let dst = head.get_mut(k0..).unwrap_or(&mut []);
            for (d, s) in dst.iter_mut().zip(tail.get(..cand_len).unwrap_or(&[])) {
                *d = *s;
            }
        }
        self.num_steps = k0 + cand_len;
        self.num_segments = m;
        let energy_j = if by_energy || budget_j.is_some() {
            cand_j
        } else {
            steps_energy_j(
                sim.params(),
                self.st.steps.get(..self.num_steps).unwrap_or(&[]),
            )
        };
        self.cost = Cost {
            duration_s: cur.state.t_s - t0,
            length_m: prefix + cand_length,
            energy_wh: energy_j / 3600.0,
        };
        Ok(true)
    }
}

/// Most via points of one re-route ([`PlanBuf::try_route`]).
pub const MAX_VIAS: usize = 8;

/// A via point of a re-route: steer to `target_m` until the step label holds area
/// `area` (a label bit), the visit the point stands for; the leg ends on the visit,
/// as a tour touching the area does. A point reached without the visit fails the
/// candidate (it is not deep enough inside the area).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Via {
    pub target_m: [f32; 2],
    pub area: u8,
}

/// A candidate re-route: from plan step `from.1` (in segment `from.0`) through the
/// vias to plan step `join.1` (in segment `join.0`, or past the segments at the end).
#[derive(Debug)]
struct Route<'v> {
    from: (usize, usize),
    vias: &'v [Via],
    join: (usize, usize),
    max_steps: u16,
    speed_mps: f32,
    /// Whether the candidate must reach the join in the plan's state there.
    join_state: bool,
}

/// Whether a candidate replaying the rest of a plan has fallen behind it for good: its
/// DFA state at two segment ends in a row is one the plan had already left, so it
/// missed a visit the plan makes and the rest, steering for the plan's targets, will
/// not make it up. The check is what keeps a failing candidate from being replayed to
/// the end (most failed shortcuts fail that way).
#[derive(Debug, Default)]
struct Lag {
    /// Segment ends the candidate has been behind at, in a row.
    ends: u8,
    /// The state it is stuck in.
    z: StateId,
}

impl Lag {
    /// At a segment end: the candidate's state `z`, the plan's at the segment's start
    /// and end (original indices). True when it has been behind at two ends.
    fn behind(
        &mut self,
        z: StateId,
        plan_start: Option<StateId>,
        plan_end: Option<StateId>,
    ) -> bool {
        if plan_end == Some(z) {
            self.ends = 0;
        } else if self.ends > 0 && self.z == z {
            self.ends = self.ends.saturating_add(1);
        } else if plan_start == Some(z) && plan_start != plan_end {
            (self.ends, self.z) = (1, z);
        } else {
            self.ends = 0;
        }
        self.ends >= 2
    }
}

/// Records a candidate's steps at `steps[base..]` while there is room.
struct Recorder<'r> {
    steps: &'r mut [PlanStep],
    base: usize,
    /// Steps recorded, the start included.
    len: usize,
    ok: bool,
    length_m: f32,
    energy_j: f32,
    params: &'r VehicleParams,
}

impl Recorder<'_> {
    fn start(&mut self, c: &Cursor) {
        self.ok = match self.steps.get_mut(self.base) {
            Some(p) => {
                *p = step_of(c, Helm::default());
                true
            }
            None => false,
        };
        self.len = 1;
    }

    fn push(&mut self, prev: &VehicleState, c: &Cursor, helm: Helm) {
        self.length_m += dist(prev, &c.state);
        self.energy_j += step_energy_j(self.params, prev, &c.state);
        if !self.ok {
            return;
        }
        let k = self.base + self.len;
        if let Some(p) = self.steps.get_mut(k - 1) {
            p.helm = helm;
        }
        match self.steps.get_mut(k) {
            Some(p) => {
                *p = step_of(c, helm);
                self.len += 1;
            }
            None => self.ok = false,
        }
    }
}

fn step_of(c: &Cursor, helm: Helm) -> PlanStep {
    PlanStep {
        state: c.state,
        helm,
        label: c.label,
        dfa_state: c.z,
        band_reached: c.band_reached,
        fix: c.fix,
        task: c.task,
    }
}

fn dist(a: &VehicleState, b: &VehicleState) -> f32 {
    let dx = b.x_m - a.x_m;
    let dy = b.y_m - a.y_m;
    crate::math::sqrtf(dx * dx + dy * dy)
}

#[cfg(test)]
mod tests {
    extern crate std;

    use super::*;
    use crate::planner::tests::{Fixture, TestEnv, owned};
    use crate::planner::{Ctx, Planner, PlannerSettings, PlannerStatus};
    use std::vec;

    #[test]
    fn improved_plans_equal_a_fresh_extraction_of_their_segments() {
        for (seed, current) in [(1, [0.0, 0.0]), (4, [0.3, -0.2])] {
            let env = TestEnv::with_current(current);
            let fx = Fixture::new(&env);
            let (dec, dfa) = (fx.dec(), fx.dfa());
            let settings = PlannerSettings {
                seed,
                max_iterations: 20_000,
                improve_iterations: 300,
                ..Default::default()
            };
            let mut st = owned(4096, 20_000, 4000, 4000, 1000);
            let mut p = Planner::new(&env, &dfa, &dec, &env.p, &settings, st.storage()).unwrap();
            assert_eq!(p.run(), PlannerStatus::Solved);
            assert!(p.stats().improvements > 0);
            let plan = p.plan().unwrap();
            let ctx = Ctx {
                env: &env,
                aut: (&dfa).into(),
                params: &env.p,
                settings: &settings,
            };
            let mut steps = vec![PlanStep::default(); 4000];
            let mut segs = plan.segments.to_vec();
            let mut scratch = segs.clone();
            let n = segs.len();
            let mut buf = PlanBuf::new(PlanStorage {
                steps: &mut steps,
                segments: &mut segs,
                scratch: &mut scratch,
            });
            let p0 = plan.steps[0];
            let start = ctx.cursor(
                p0.state,
                p0.dfa_state,
                p0.band_reached,
                p0.label,
                p0.fix,
                p0.task,
            );
            buf.extract(&ctx, start, n).unwrap();
            let fresh = buf.plan();
            assert_eq!(fresh.steps, plan.steps);
            assert_eq!(fresh.segments, plan.segments);
            assert!((fresh.cost.length_m - plan.cost.length_m).abs() < 1.0e-2);
            assert_eq!(fresh.cost.duration_s, plan.cost.duration_s);
        }
    }

    #[test]
    fn a_candidate_is_behind_only_after_two_segment_ends_in_a_state_the_plan_left() {
        // The plan goes 0 -> 1 in one segment and 1 -> 2 in a later one.
        let mut lag = Lag::default();
        // In step with the plan.
        assert!(!lag.behind(0, Some(0), Some(0)));
        // The plan reached 1 in this segment, the candidate did not: one end behind.
        assert!(!lag.behind(0, Some(0), Some(1)));
        // Still in 0 while the plan stays in 1: two ends behind, dropped.
        assert!(lag.behind(0, Some(1), Some(1)));

        // A visit made one segment late catches up: never dropped.
        let mut lag = Lag::default();
        assert!(!lag.behind(0, Some(0), Some(1)));
        assert!(!lag.behind(1, Some(1), Some(1)));
        assert!(!lag.behind(1, Some(1), Some(2)));
        assert!(!lag.behind(2, Some(2), Some(2)));

        // Ahead of the plan (a visit a segment early) is not behind.
        let mut lag = Lag::default();
        assert!(!lag.behind(1, Some(0), Some(0)));
        assert!(!lag.behind(1, Some(0), Some(1)));
    }

    #[test]
    fn improvement_never_lengthens_and_its_plans_verify() {
        let env = TestEnv::with_current([0.2, 0.1]);
        let fx = Fixture::new(&env);
        let (dec, dfa) = (fx.dec(), fx.dfa());
        let mut improved = 0;
        for seed in 1..=6 {
            let mut durations = std::vec::Vec::new();
            for improve_iterations in [0, 50, 200] {
                let settings = PlannerSettings {
                    seed,
                    max_iterations: 20_000,
                    improve_iterations,
                    ..Default::default()
                };
                let mut st = owned(4096, 20_000, 4000, 4000, 1000);
                let mut p =
                    Planner::new(&env, &dfa, &dec, &env.p, &settings, st.storage()).unwrap();
                // Solved means the verifier re-simulated the improved plan and accepted it.
                assert_eq!(p.run(), PlannerStatus::Solved, "seed {seed}");
                durations.push(p.plan().unwrap().cost.duration_s);
            }
            // The same search, then more shortcut attempts: never slower.
            assert!(
                durations.windows(2).all(|w| w[1] <= w[0]),
                "seed {seed}: {durations:?}"
            );
            improved += usize::from(durations[2] < durations[0]);
        }
        assert!(improved >= 3, "{improved} of 6 seeds improved");
    }
}
