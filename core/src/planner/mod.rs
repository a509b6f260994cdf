//! The LTL motion planner (McMahon & Plaku): a motion tree guided by a discrete
//! abstraction <DFA state, region> and its heuristic, in caller-provided fixed storage.
//!
//! [`Planner::new`] builds the abstraction and the heuristic ([`abstraction`]) and
//! plants the tree at the start; [`Planner::step`] runs a budget of iterations and
//! reports a [`PlannerStatus`], so a caller can interleave planning with other work.
//! Each search iteration selects an equivalence class ([`tree`]), samples a target on
//! the class's shortest abstract path, takes the class's vertex nearest to it and
//! extends a trajectory with helm steering ([`steer`]) through the vehicle model,
//! checking every step. When a vertex reaches the goal, the path is extracted into a
//! plan ([`plan`]), improved by shortcutting for `improve_iterations` attempts, and
//! re-simulated by the independent verifier ([`verify`]) before `Solved` is reported.
//!
//! The planner sees the world through [`Env`], implemented for the core world model
//! and vehicle (and by small synthetic worlds in tests).

pub mod abstraction;
pub mod ascent;
pub mod lead;
pub mod plan;
pub mod settings;
pub mod steer;
pub mod storage;
pub mod tree;
pub mod verify;
pub mod world_env;

use rand_core::{Rng, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;

use crate::decomposition::{Decomposition, RegionId};
use crate::dfa::{Dfa, Label, StateId};
use crate::vehicle::{Helm, VehicleParams, VehicleState};

pub use abstraction::{Abstraction, AbstractionError, AbstractionStorage, Capacity};
pub use lead::{LEAD_WORDS_PER_STATE, Lead};
pub use plan::{Cost, Plan, PlanBuf, PlanStep, PlanStorage, Segment, SimError};
pub use settings::{GUIDE_CLASSES, GUIDE_LEAD, PlannerSettings};
#[cfg(any(test, feature = "alloc"))]
pub use storage::OwnedStorage as OwnedPlannerStorage;
pub use storage::Sizes;
pub use tree::{Class, NONE, Tree, Vertex};
pub use verify::{VerifyError, VerifyErrorKind, verify};
pub use world_env::WorldEnv;

/// The world and vehicle as the planner queries them.
pub trait Env {
    /// Current (east, north) in m/s at a point and time.
    fn current_mps(&self, x_m: f32, y_m: f32, depth_m: f32, t_s: f32) -> [f32; 2];
    /// Largest current speed anywhere, for lower bounds.
    fn max_current_mps(&self) -> f32;
    /// The areas holding a point.
    fn label(&self, x_m: f32, y_m: f32, depth_m: f32) -> Label;
    /// Depths `[shallow, deep]` the altitude band allows at (x, y), within the
    /// workspace; `None` where there are none.
    fn band_depth_range_m(&self, x_m: f32, y_m: f32) -> Option<[f32; 2]>;
    /// Depth range `[shallow, deep]` of the first area (by index) whose footprint holds
    /// (x, y) and which is not in `exclude`; `None` when there is none.
    fn area_depth_range_m(&self, _x_m: f32, _y_m: f32, _exclude: Label) -> Option<[f32; 2]> {
        None
    }
    /// The label the trace takes at the step `prev -> next` (`None` at the start):
    /// by default the areas holding `next`; the world model applies the navigation
    /// margin here ([`crate::world::World::step_label`]).
    fn step_label(&self, _prev: Option<&VehicleState>, next: &VehicleState) -> Label {
        self.label(next.x_m, next.y_m, next.depth_m)
    }
    /// Whether the state is inside its altitude band.
    fn in_band(&self, s: &VehicleState) -> bool;
    /// Whether the state is valid (bounds, band or launch dive, obstacles).
    fn valid(&self, s: &VehicleState, band_reached: bool) -> bool;
    /// Whether the straight segment between two consecutive states is valid, `b`
    /// included; `band_reached` is as at `a` (the step into the band is still part of
    /// the launch dive).
    fn segment_valid(&self, a: &VehicleState, b: &VehicleState, band_reached: bool) -> bool;
    /// [`Env::segment_valid`] and, when valid, the band flag at `b`
    /// (`band_reached || in_band(b)`), for an env that can read both off one check.
    fn segment_step(&self, a: &VehicleState, b: &VehicleState, band_reached: bool) -> Option<bool> {
        self.segment_valid(a, b, band_reached)
            .then(|| band_reached || self.in_band(b))
    }
    /// One propagation step of the vehicle model.
    fn propagate(&self, s: &VehicleState, helm: &Helm) -> VehicleState;
    /// [`Env::propagate`] for a caller that holds `current_mps`, this env's current at
    /// `s`; an env that can use it saves a lookup (the default looks it up again).
    fn propagate_in(&self, s: &VehicleState, helm: &Helm, _current_mps: [f32; 2]) -> VehicleState {
        self.propagate(s, helm)
    }
    /// Whether `a -> b` is a valid ascent step ([`ascent`]): it never deepens and keeps
    /// the bounds, the seafloor and the obstacle clearance; the band's ceiling is exempt.
    fn ascent_valid(&self, a: &VehicleState, b: &VehicleState) -> bool {
        b.depth_m <= a.depth_m && self.valid(b, false)
    }
}

/// Why one propagation step was rejected.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StepFail {
    Invalid,
    /// The DFA state became dead (the spec can no longer hold).
    Dead,
    /// The plan would outlast the endurance.
    Endurance,
    /// The label is not a letter of the DFA.
    UnknownLetter,
}

/// A simulation cursor: the state, its DFA state, the band flag, and the last label
/// with its letter index (labels change rarely, so the letter search is cached).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cursor {
    pub state: VehicleState,
    pub z: StateId,
    pub band_reached: bool,
    pub label: Label,
    pub letter: u16,
    /// Steering's area depth range for (`area_for`, `label`): a pure function of
    /// both, cached because a segment keeps its target for many steps.
    pub area_for: [f32; 2],
    pub area_label: Label,
    pub area_depths_m: Option<[f32; 2]>,
}

/// Stepping a cursor: what plan extraction and shortcutting need.
pub trait Sim {
    /// Steers toward `target` for one step; returns the helm used.
    fn advance(&self, c: &mut Cursor, target: [f32; 2], speed_mps: f32) -> Result<Helm, StepFail>;
    fn is_goal(&self, c: &Cursor) -> bool;
    fn reached(&self, c: &Cursor, target: [f32; 2]) -> bool;
    fn cursor(&self, state: VehicleState, z: StateId, band_reached: bool, label: Label) -> Cursor;
    fn fast_speed(&self) -> f32;
}

/// Most segments one shortcut replaces (32 segments of 8 steps are a few hundred metres
/// at cruise). Spans drawn over the whole plan mostly skip a visit and fail where they
/// join it; on the bench missions this bound gave shorter plans for the same attempts.
pub const SHORTCUT_MAX_SEGMENTS: u64 = 32;

/// The planner's view of world, DFA, vehicle and settings.
#[derive(Debug, Clone, Copy)]
pub struct Ctx<'a, E: Env + ?Sized> {
    pub env: &'a E,
    pub dfa: &'a Dfa<'a>,
    pub params: &'a VehicleParams,
    pub settings: &'a PlannerSettings,
}

impl<E: Env + ?Sized> Sim for Ctx<'_, E> {
    #[inline]
    fn advance(&self, c: &mut Cursor, target: [f32; 2], speed_mps: f32) -> Result<Helm, StepFail> {
        if c.area_for != target || c.area_label != c.label {
            c.area_depths_m = self.env.area_depth_range_m(target[0], target[1], c.label);
            c.area_for = target;
            c.area_label = c.label;
        }
        // One lookup serves the steering and the step: both read the current at the state.
        let s = &c.state;
        let current = self.env.current_mps(s.x_m, s.y_m, s.depth_m, s.t_s);
        let helm = steer::steer(
            self.env,
            &c.state,
            target,
            speed_mps,
            self.settings.depth_lookahead_s,
            c.area_depths_m,
            current,
        );
        let next = self.env.propagate_in(&c.state, &helm, current);
        if let Some(e) = self.params.endurance_s
            && next.t_s - self.params.start.t_s > e
        {
            return Err(StepFail::Endurance);
        }
        let band = self
            .env
            .segment_step(&c.state, &next, c.band_reached)
            .ok_or(StepFail::Invalid)?;
        let label = self.env.step_label(Some(&c.state), &next);
        let letter = if label == c.label {
            c.letter
        } else {
            self.dfa
                .letter_index(label)
                .ok_or(StepFail::UnknownLetter)? as u16
        };
        let z = self
            .dfa
            .step_letter(c.z, letter as usize)
            .ok_or(StepFail::UnknownLetter)?;
        if self.dfa.is_dead(z) {
            return Err(StepFail::Dead);
        }
        *c = Cursor {
            state: next,
            z,
            band_reached: band,
            label,
            letter,
            ..*c
        };
        Ok(helm)
    }

    #[inline]
    fn is_goal(&self, c: &Cursor) -> bool {
        self.dfa.is_accepting(c.z) && self.params.recovery_m.is_none_or(|p| self.reached(c, p))
    }

    #[inline]
    fn reached(&self, c: &Cursor, target: [f32; 2]) -> bool {
        let dx = c.state.x_m - target[0];
        let dy = c.state.y_m - target[1];
        let r = self.settings.reach_radius_m;
        dx * dx + dy * dy <= r * r
    }

    fn cursor(&self, state: VehicleState, z: StateId, band_reached: bool, label: Label) -> Cursor {
        Cursor {
            state,
            z,
            band_reached,
            label,
            letter: self.dfa.letter_index(label).unwrap_or(0) as u16,
            area_for: [f32::NAN; 2],
            area_label: 0,
            area_depths_m: None,
        }
    }

    fn fast_speed(&self) -> f32 {
        self.params.max_speed_mps
    }
}

/// What is wrong with the start.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StartProblem {
    /// The start state is invalid (collision, out of bounds, below the band).
    Invalid,
    /// The start lies outside every region of the decomposition.
    OutsideRoadmap,
    /// The start's label already makes the spec false.
    DeadDfaState,
    /// The recovery point lies outside every region of the decomposition.
    RecoveryOutsideRoadmap,
}

/// Tables that do not fit together.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TablesProblem {
    /// A region's label is not a letter of the DFA.
    RegionLabelNotInAlphabet(RegionId),
    /// The start's label is not a letter of the DFA.
    StartLabelNotInAlphabet,
}

/// What a call to [`Planner::step`] (or [`Planner::new`]) ended with.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PlannerStatus {
    /// This call's iteration budget is used up, no solution yet: call again.
    BudgetExhausted,
    /// A solution was found and is being improved: call again.
    Improving,
    /// Done: the best plan, verified, is in [`Planner::plan`].
    Solved,
    /// `max_iterations` search iterations ran without a solution.
    IterationLimit,
    InfeasibleStart(StartProblem),
    /// No goal abstract state is reachable from the start's: the spec cannot be
    /// satisfied on this roadmap.
    Unsatisfiable,
    /// No plan within the vehicle's endurance was found (or none can exist).
    EnduranceExceeded,
    /// Caller storage or a core capacity is too small.
    CapacityExhausted(Capacity),
    BadTables(TablesProblem),
    /// The verifier rejected the extracted plan (a planner bug, reported, not hidden).
    VerifyFailed(VerifyError),
    /// Re-simulating the tree path failed (a planner bug, reported, not hidden).
    ExtractionFailed(SimError),
}

impl PlannerStatus {
    /// Whether calling `step` again can change the outcome.
    pub fn is_final(self) -> bool {
        !matches!(
            self,
            PlannerStatus::BudgetExhausted | PlannerStatus::Improving
        )
    }
}

/// Counters.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Stats {
    pub iterations: u32,
    pub improve_iterations: u32,
    pub improvements: u32,
    /// Extensions cut short by the endurance.
    pub endurance_cuts: u32,
    pub vertices: u32,
    pub classes: u32,
}

/// All storage the planner needs, handed in by the caller.
#[derive(Debug)]
pub struct PlannerStorage<'s> {
    pub abstraction: AbstractionStorage<'s>,
    pub vertices: &'s mut [Vertex],
    pub classes: &'s mut [Class],
    pub plan: PlanStorage<'s>,
    /// Lead following only (`guide = GUIDE_LEAD`): `LEAD_WORDS_PER_STATE` x abstract
    /// states; may be empty for the class guide.
    pub lead: &'s mut [u32],
}

/// The planner's status for an abstraction that cannot be built or reused.
fn abstraction_status(e: AbstractionError) -> PlannerStatus {
    match e {
        AbstractionError::Capacity(c) => PlannerStatus::CapacityExhausted(c),
        AbstractionError::LabelNotInAlphabet(r) => {
            PlannerStatus::BadTables(TablesProblem::RegionLabelNotInAlphabet(r))
        }
    }
}

/// A planner between two slices: every scalar of its state; its arrays stay in the
/// caller's storage. [`Planner::suspend`] takes it, [`Planner::resume`] continues from
/// it, so a caller that cannot keep a `Planner` alive across its loop's cycles (it
/// borrows storage the caller owns) still searches in slices.
#[derive(Debug, Clone)]
pub struct Suspended {
    rng: Xoshiro256PlusPlus,
    phase: Phase,
    stats: Stats,
    ell: f32,
    tree: (usize, usize, f32),
    plan: (usize, usize, plan::Cost),
    lead: [u32; 4],
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Phase {
    Search,
    Improve,
    Done(PlannerStatus),
}

/// The planner.
#[derive(Debug)]
pub struct Planner<'a, 's, E: Env + ?Sized> {
    ctx: Ctx<'a, E>,
    dec: &'a Decomposition<'a>,
    abs: Abstraction<'s>,
    tree: Tree<'s>,
    plan: PlanBuf<'s>,
    rng: Xoshiro256PlusPlus,
    phase: Phase,
    stats: Stats,
    /// Mean roadmap edge length: the heuristic's unit in class weights.
    ell: f32,
    /// The prior work's lead (empty unless `guide = GUIDE_LEAD`).
    lead: Lead<'s>,
}

impl<'a, 's, E: Env + ?Sized> Planner<'a, 's, E> {
    /// Builds the abstraction and heuristic and plants the tree at `params.start`. Fails
    /// with the final status when planning cannot start.
    pub fn new(
        env: &'a E,
        dfa: &'a Dfa<'a>,
        dec: &'a Decomposition<'a>,
        params: &'a VehicleParams,
        settings: &'a PlannerSettings,
        storage: PlannerStorage<'s>,
    ) -> Result<Self, PlannerStatus> {
        Self::new_reusing(env, dfa, dec, params, settings, storage, false)
    }

    /// [`Planner::new`]; with `reuse_abstraction`, the abstraction and heuristic a
    /// previous search of the same mission left in `storage` are used as they are
    /// ([`Abstraction::reuse`]): a re-plan then skips the largest part of its work.
    pub fn new_reusing(
        env: &'a E,
        dfa: &'a Dfa<'a>,
        dec: &'a Decomposition<'a>,
        params: &'a VehicleParams,
        settings: &'a PlannerSettings,
        storage: PlannerStorage<'s>,
        reuse_abstraction: bool,
    ) -> Result<Self, PlannerStatus> {
        use PlannerStatus as P;
        let ctx = Ctx {
            env,
            dfa,
            params,
            settings,
        };
        let start = params.start;
        let band = env.in_band(&start);
        if !env.valid(&start, band) {
            return Err(P::InfeasibleStart(StartProblem::Invalid));
        }
        let r0 = dec
            .region_at(start.x_m, start.y_m)
            .ok_or(P::InfeasibleStart(StartProblem::OutsideRoadmap))?;
        let label = env.step_label(None, &start);
        let letter = dfa
            .letter_index(label)
            .ok_or(P::BadTables(TablesProblem::StartLabelNotInAlphabet))?;
        let z0 = dfa
            .step_letter(dfa.initial(), letter)
            .ok_or(P::BadTables(TablesProblem::StartLabelNotInAlphabet))?;
        if dfa.is_dead(z0) {
            return Err(P::InfeasibleStart(StartProblem::DeadDfaState));
        }
        let goal_region = match params.recovery_m {
            Some([x, y]) => Some(
                dec.region_at(x, y)
                    .ok_or(P::InfeasibleStart(StartProblem::RecoveryOutsideRoadmap))?,
            ),
            None => None,
        };
        let abs = if reuse_abstraction {
            Abstraction::reuse(dfa, dec, storage.abstraction)
        } else {
            Abstraction::build(dfa, dec, goal_region, storage.abstraction)
        }
        .map_err(abstraction_status)?;
        abs.slot.fill(NONE);
        let h0 = abs.h(z0, r0);
        if !h0.is_finite() {
            return Err(P::Unsatisfiable);
        }
        if let Some(e) = params.endurance_s {
            // Roadmap paths can be longer than the best path, but not twice as long.
            let v = params.max_speed_mps + env.max_current_mps();
            if v > 0.0 && 0.5 * h0 / v > e {
                return Err(P::EnduranceExceeded);
            }
        }
        let (sum, n) = (0..dec.num_regions() as u16)
            .flat_map(|r| dec.neighbors(r))
            .fold((0.0f32, 0u32), |(s, n), (_, l)| (s + l, n + 1));
        let ell = if n > 0 {
            (sum / n as f32).max(1.0e-3)
        } else {
            1.0
        };
        let lead_states = if settings.guide == GUIDE_LEAD {
            abs.num_states * abs.num_regions
        } else {
            0
        };
        let lead = Lead::new(storage.lead, lead_states).map_err(P::CapacityExhausted)?;
        let mut planner = Planner {
            lead,
            ctx,
            dec,
            abs,
            tree: Tree::new(storage.vertices, storage.classes, ell, settings.greed),
            plan: PlanBuf::new(storage.plan),
            rng: Xoshiro256PlusPlus::seed_from_u64(settings.seed),
            phase: Phase::Search,
            stats: Stats::default(),
            ell,
        };
        let root = Vertex {
            state: start,
            target_m: [start.x_m, start.y_m],
            speed_mps: 0.0,
            parent: NONE,
            next_in_class: NONE,
            steps: 0,
            z: z0,
            region: r0,
            band_reached: band,
        };
        let root_id = planner
            .tree
            .add(&mut planner.abs, root)
            .map_err(P::CapacityExhausted)?;
        let c = planner.ctx.cursor(start, z0, band, label);
        if planner.ctx.is_goal(&c) {
            planner.found(root_id);
        }
        planner.sync_stats();
        Ok(planner)
    }

    /// The planner's state between two slices (see [`Suspended`]).
    pub fn suspend(&self) -> Suspended {
        Suspended {
            rng: self.rng.clone(),
            phase: self.phase,
            stats: self.stats,
            ell: self.ell,
            tree: (self.tree.len, self.tree.num_classes, self.tree.h_min),
            plan: (self.plan.num_steps, self.plan.num_segments, self.plan.cost),
            lead: self.lead.counters(),
        }
    }

    /// Continues a suspended planner: the same inputs (`params`, the start in it,
    /// `settings`, the DFA and its initial state) and the storage it left its arrays in,
    /// untouched since. [`Planner::step`] then goes on exactly as the planner would
    /// have without the pause. The caller promises the storage is that planner's; a
    /// broken promise gives a poor or failed search, never an unverified plan, and
    /// counts beyond the storage are a capacity status.
    pub fn resume(
        env: &'a E,
        dfa: &'a Dfa<'a>,
        dec: &'a Decomposition<'a>,
        params: &'a VehicleParams,
        settings: &'a PlannerSettings,
        storage: PlannerStorage<'s>,
        s: &Suspended,
    ) -> Result<Self, PlannerStatus> {
        use PlannerStatus as P;
        let abs = Abstraction::reuse(dfa, dec, storage.abstraction).map_err(abstraction_status)?;
        let lead_states = if settings.guide == GUIDE_LEAD {
            abs.num_states * abs.num_regions
        } else {
            0
        };
        let lead = Lead::resume(storage.lead, lead_states, s.lead).map_err(P::CapacityExhausted)?;
        let (len, num_classes, h_min) = s.tree;
        if len > storage.vertices.len() {
            return Err(P::CapacityExhausted(Capacity::TreeVertices));
        }
        if num_classes > storage.classes.len() {
            return Err(P::CapacityExhausted(Capacity::Classes));
        }
        let (num_steps, num_segments, cost) = s.plan;
        if num_steps > storage.plan.steps.len() {
            return Err(P::CapacityExhausted(Capacity::PlanSteps));
        }
        if num_segments > storage.plan.segments.len() {
            return Err(P::CapacityExhausted(Capacity::PlanSegments));
        }
        let mut tree = Tree::new(storage.vertices, storage.classes, s.ell, settings.greed);
        (tree.len, tree.num_classes, tree.h_min) = (len, num_classes, h_min);
        let mut plan = PlanBuf::new(storage.plan);
        (plan.num_steps, plan.num_segments, plan.cost) = (num_steps, num_segments, cost);
        Ok(Planner {
            ctx: Ctx {
                env,
                dfa,
                params,
                settings,
            },
            dec,
            abs,
            tree,
            plan,
            rng: s.rng.clone(),
            phase: s.phase,
            stats: s.stats,
            ell: s.ell,
            lead,
        })
    }

    /// Runs up to `iterations` iterations (search or improvement) and reports.
    pub fn step(&mut self, iterations: u32) -> PlannerStatus {
        let mut budget = iterations;
        while budget > 0 {
            match self.phase {
                Phase::Done(s) => {
                    self.sync_stats();
                    return s;
                }
                Phase::Search => {
                    if self.stats.iterations >= self.ctx.settings.max_iterations {
                        let s = if self.stats.endurance_cuts > 0 {
                            PlannerStatus::EnduranceExceeded
                        } else {
                            PlannerStatus::IterationLimit
                        };
                        self.phase = Phase::Done(s);
                        continue;
                    }
                    self.stats.iterations += 1;
                    budget -= 1;
                    let it = if self.ctx.settings.guide == GUIDE_LEAD {
                        self.iterate_lead()
                    } else {
                        self.iterate()
                    };
                    match it {
                        Ok(Some(v)) => self.found(v),
                        Ok(None) => {}
                        Err(s) => self.phase = Phase::Done(self.name_endurance(s)),
                    }
                }
                Phase::Improve => {
                    if self.stats.improve_iterations >= self.ctx.settings.improve_iterations {
                        self.finish();
                        continue;
                    }
                    self.stats.improve_iterations += 1;
                    budget -= 1;
                    self.improve_once();
                }
            }
        }
        self.sync_stats();
        match self.phase {
            Phase::Search => PlannerStatus::BudgetExhausted,
            Phase::Improve => PlannerStatus::Improving,
            Phase::Done(s) => s,
        }
    }

    /// Steps until a final status.
    pub fn run(&mut self) -> PlannerStatus {
        loop {
            let s = self.step(1024);
            if s.is_final() {
                return s;
            }
        }
    }

    /// The verified plan, once `Solved`.
    pub fn plan(&self) -> Option<Plan<'_>> {
        (self.phase == Phase::Done(PlannerStatus::Solved)).then(|| self.plan.plan())
    }

    pub fn stats(&self) -> Stats {
        self.stats
    }

    pub fn tree(&self) -> &Tree<'s> {
        &self.tree
    }

    pub fn abstraction(&self) -> &Abstraction<'s> {
        &self.abs
    }

    /// The lead (lead following only; empty otherwise).
    pub fn lead(&self) -> &Lead<'s> {
        &self.lead
    }

    /// A tree that filled up while the endurance cut its extensions failed because of
    /// the endurance: the vertices it holds are the ones that still fit in it.
    fn name_endurance(&self, s: PlannerStatus) -> PlannerStatus {
        match s {
            PlannerStatus::CapacityExhausted(Capacity::TreeVertices | Capacity::Classes)
                if self.stats.endurance_cuts > 0 =>
            {
                PlannerStatus::EnduranceExceeded
            }
            s => s,
        }
    }

    /// Whether a vertex at `c` in `region` can still reach the goal within the
    /// endurance, by the same lower bound as the start's check in [`Planner::new`].
    fn within_endurance(&self, c: &Cursor, region: RegionId) -> bool {
        let Some(e) = self.ctx.params.endurance_s else {
            return true;
        };
        let v = self.ctx.params.max_speed_mps + self.ctx.env.max_current_mps();
        let left_s = 0.5 * self.abs.h(c.z, region) / v.max(1.0e-3);
        c.state.t_s - self.ctx.params.start.t_s + left_s <= e
    }

    fn sync_stats(&mut self) {
        self.stats.vertices = self.tree.len as u32;
        self.stats.classes = self.tree.num_classes as u32;
    }

    fn unit(&mut self) -> f32 {
        (self.rng.next_u64() >> 40) as f32 / (1u64 << 24) as f32
    }

    /// One search iteration; `Some(vertex)` when a vertex reached the goal.
    fn iterate(&mut self) -> Result<Option<u32>, PlannerStatus> {
        let u = self.unit();
        let s = self.ctx.settings;
        let Some(c) = self.tree.select(u) else {
            return Err(PlannerStatus::Unsatisfiable);
        };
        let (z, r) = self
            .tree
            .class_state(&self.abs, c)
            .ok_or(PlannerStatus::Unsatisfiable)?;
        let target = self.sample_target(z, r);
        let Some(v) = self.tree.nearest_in_class(c, target) else {
            return Ok(None);
        };
        let speed = if self.unit() < s.fast_prob {
            self.ctx.params.max_speed_mps
        } else {
            self.ctx.params.cruise_speed_mps
        };
        let (added, goal) = self.extend(v, target, speed)?;
        self.tree.charge(c, if added == 0 { 2 } else { 0 });
        Ok(goal)
    }

    /// A target point on the class's shortest abstract path, `lookahead_regions` ahead
    /// (the recovery point itself at its region), or in a random neighbour region.
    fn sample_target(&mut self, z: StateId, r: RegionId) -> [f32; 2] {
        let s = self.ctx.settings;
        let here = self.dec.center(r).unwrap_or([0.0, 0.0]);
        let mut to = r;
        if self.unit() < s.explore_prob {
            let n = self.dec.neighbors(r).count();
            if n > 0 {
                let k = (self.rng.next_u64() % n as u64) as usize;
                to = self.dec.neighbors(r).nth(k).map_or(r, |(q, _)| q);
            }
        } else {
            let (mut zz, mut rr) = (z, r);
            for _ in 0..s.lookahead_regions {
                if self.abs.h(zz, rr) <= 0.0 {
                    break;
                }
                match self.abs.next_on_path(self.ctx.dfa, self.dec, zz, rr) {
                    Some((z2, r2, _)) => {
                        zz = z2;
                        rr = r2;
                    }
                    None => break,
                }
            }
            to = rr;
            if self.abs.h(zz, rr) <= 0.0
                && let Some(p) = self.ctx.params.recovery_m
            {
                return p;
            }
        }
        let c = self.dec.center(to).unwrap_or(here);
        let (ex, ey) = (c[0] - here[0], c[1] - here[1]);
        let d = libm::sqrtf(ex * ex + ey * ey);
        let rad = s.target_spread * d.max(self.ell);
        let a = self.unit() * core::f32::consts::TAU;
        let q = libm::sqrtf(self.unit()) * rad;
        [c[0] + q * libm::cosf(a), c[1] + q * libm::sinf(a)]
    }

    /// Extends the tree from `v` toward `target`; returns the vertices added and the
    /// goal vertex if one was reached.
    fn extend(
        &mut self,
        v: u32,
        target: [f32; 2],
        speed: f32,
    ) -> Result<(u32, Option<u32>), PlannerStatus> {
        let Some(&from) = self.tree.vertex(v) else {
            return Ok((0, None));
        };
        let s = self.ctx.settings;
        let label = self
            .ctx
            .env
            .label(from.state.x_m, from.state.y_m, from.state.depth_m);
        let mut cur = self
            .ctx
            .cursor(from.state, from.z, from.band_reached, label);
        let (mut parent, mut pz, mut pr) = (v, from.z, from.region);
        let mut since = 0u16;
        let mut added = 0u32;
        for k in 0..s.extend_steps {
            match self.ctx.advance(&mut cur, target, speed) {
                Ok(_) => {}
                Err(StepFail::Endurance) => {
                    self.stats.endurance_cuts += 1;
                    break;
                }
                Err(_) => break,
            }
            since += 1;
            let Some(region) = self.dec.region_at(cur.state.x_m, cur.state.y_m) else {
                break;
            };
            // Beyond this point no plan fits in the endurance: grow no tree there.
            if !self.within_endurance(&cur, region) {
                self.stats.endurance_cuts += 1;
                break;
            }
            let goal = self.ctx.is_goal(&cur);
            let z_changed = cur.z != pz;
            let reached = self.ctx.reached(&cur, target);
            if since >= s.vertex_every_steps
                || z_changed
                || region != pr
                || goal
                || reached
                || k + 1 == s.extend_steps
            {
                let id = self
                    .tree
                    .add(
                        &mut self.abs,
                        Vertex {
                            state: cur.state,
                            target_m: target,
                            speed_mps: speed,
                            parent,
                            next_in_class: NONE,
                            steps: since,
                            z: cur.z,
                            region,
                            band_reached: cur.band_reached,
                        },
                    )
                    .map_err(PlannerStatus::CapacityExhausted)?;
                added += 1;
                (parent, pz, pr) = (id, cur.z, region);
                since = 0;
                if goal {
                    return Ok((added, Some(id)));
                }
                if z_changed || reached {
                    break;
                }
            }
        }
        Ok((added, None))
    }

    /// A vertex reached the goal: extract its path into the plan.
    fn found(&mut self, v: u32) {
        let mut n = 0usize;
        let mut x = v;
        while let Some(vert) = self.tree.vertex(x) {
            if vert.parent == NONE {
                break;
            }
            n += 1;
            x = vert.parent;
        }
        if n > self.plan.st.segments.len() {
            self.phase = Phase::Done(PlannerStatus::CapacityExhausted(Capacity::PlanSegments));
            return;
        }
        let mut x = v;
        for i in (0..n).rev() {
            let Some(vert) = self.tree.vertex(x).copied() else {
                break;
            };
            if let Some(seg) = self.plan.st.segments.get_mut(i) {
                *seg = Segment {
                    target_m: vert.target_m,
                    speed_mps: vert.speed_mps,
                    steps: vert.steps,
                    start_step: 0,
                };
            }
            x = vert.parent;
        }
        let p = self.ctx.params.start;
        let label = self.ctx.env.step_label(None, &p);
        let Some(root) = self.tree.vertex(0).copied() else {
            return;
        };
        let start = self.ctx.cursor(p, root.z, root.band_reached, label);
        self.phase = match self.plan.extract(&self.ctx, start, n) {
            Ok(()) => Phase::Improve,
            Err(SimError::Capacity(c)) => Phase::Done(PlannerStatus::CapacityExhausted(c)),
            Err(e) => Phase::Done(PlannerStatus::ExtractionFailed(e)),
        };
    }

    /// One shortcut attempt on the current best plan: up to [`SHORTCUT_MAX_SEGMENTS`]
    /// segments from a random one.
    fn improve_once(&mut self) {
        let n = self.plan.num_segments;
        if n < 2 {
            self.stats.improve_iterations = self.ctx.settings.improve_iterations;
            return;
        }
        let i = (self.rng.next_u64() % (n as u64 - 1)) as usize;
        let room = (n - 1 - i) as u64;
        let span = 1 + self.rng.next_u64() % room.min(SHORTCUT_MAX_SEGMENTS);
        let j = i + span as usize;
        let max_steps: u32 = self
            .plan
            .st
            .segments
            .get(i..=j)
            .map_or(0, |s| s.iter().map(|s| s.steps as u32).sum());
        let max_steps = max_steps.min(u16::MAX as u32) as u16;
        match self.plan.try_shortcut(&self.ctx, i, j, max_steps) {
            Ok(true) => self.stats.improvements += 1,
            Ok(false) => {}
            Err(SimError::Capacity(c)) => {
                self.phase = Phase::Done(PlannerStatus::CapacityExhausted(c));
            }
            Err(e) => self.phase = Phase::Done(PlannerStatus::ExtractionFailed(e)),
        }
    }

    /// Verifies the best plan and reports.
    fn finish(&mut self) {
        let p = self.plan.plan();
        let radius = self.ctx.settings.reach_radius_m;
        let s = match verify(
            self.ctx.env,
            self.ctx.dfa,
            self.ctx.params,
            &self.ctx.params.start,
            p.steps,
            radius,
        ) {
            Ok(()) => PlannerStatus::Solved,
            Err(e) => PlannerStatus::VerifyFailed(e),
        };
        self.phase = Phase::Done(s);
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::decomposition::{DecompositionKind, DecompositionParts, NO_REGION, RegionGrid};
    use crate::le::SliceSink;
    use crate::planner::abstraction::tests::coverage2;
    use std::vec;
    use std::vec::Vec;

    extern crate std;

    /// A flat 200 x 100 m world, seafloor at 50 m, a wall x in [90, 110], y < 70,
    /// area a at x, y in [20, 40] x [60, 80], b at [160, 180] x [10, 30].
    pub(crate) struct TestEnv {
        pub p: VehicleParams,
        pub current: [f32; 2],
    }

    const FLOOR: f32 = 50.0;
    const AREAS: [[f32; 4]; 2] = [[20.0, 40.0, 60.0, 80.0], [160.0, 180.0, 10.0, 30.0]];

    fn wall(x: f32, y: f32, margin: f32) -> bool {
        x > 90.0 - margin && x < 110.0 + margin && y < 70.0 + margin
    }

    impl Env for TestEnv {
        fn current_mps(&self, _: f32, _: f32, _: f32, _: f32) -> [f32; 2] {
            self.current
        }
        fn max_current_mps(&self) -> f32 {
            libm::sqrtf(self.current[0] * self.current[0] + self.current[1] * self.current[1])
        }
        fn label(&self, x: f32, y: f32, _: f32) -> Label {
            let mut l = 0;
            for (i, a) in AREAS.iter().enumerate() {
                if x >= a[0] && x <= a[1] && y >= a[2] && y <= a[3] {
                    l |= 1 << i;
                }
            }
            l
        }
        fn band_depth_range_m(&self, _: f32, _: f32) -> Option<[f32; 2]> {
            Some([FLOOR - self.p.altitude_max_m, FLOOR - self.p.altitude_min_m])
        }
        fn in_band(&self, s: &VehicleState) -> bool {
            let alt = FLOOR - s.depth_m;
            alt >= self.p.altitude_min_m && alt <= self.p.altitude_max_m
        }
        fn valid(&self, s: &VehicleState, band: bool) -> bool {
            let inside = s.x_m >= 0.0 && s.x_m <= 200.0 && s.y_m >= 0.0 && s.y_m <= 100.0;
            let alt = FLOOR - s.depth_m;
            let depth_ok = if band {
                self.in_band(s)
            } else {
                alt >= self.p.altitude_min_m
            };
            inside && depth_ok && s.depth_m >= 0.0 && !wall(s.x_m, s.y_m, self.p.clearance_m)
        }
        fn segment_valid(&self, a: &VehicleState, b: &VehicleState, band: bool) -> bool {
            let m = VehicleState {
                x_m: 0.5 * (a.x_m + b.x_m),
                y_m: 0.5 * (a.y_m + b.y_m),
                depth_m: 0.5 * (a.depth_m + b.depth_m),
                ..*b
            };
            self.valid(&m, band) && self.valid(b, band || self.in_band(b))
        }
        fn propagate(&self, s: &VehicleState, h: &Helm) -> VehicleState {
            let p = &self.p;
            let dt = p.dt_s;
            let dv =
                (h.speed_mps - s.speed_mps).clamp(-p.max_decel_mps2 * dt, p.max_accel_mps2 * dt);
            let speed = s.speed_mps + dv;
            let rate = p.max_turn_rate_rad_s * (speed / p.cruise_speed_mps).min(1.0);
            let mut dh = h.heading_rad - s.heading_rad;
            let pi = core::f32::consts::PI;
            while dh > pi {
                dh -= 2.0 * pi;
            }
            while dh < -pi {
                dh += 2.0 * pi;
            }
            let heading = steer::wrap_2pi(s.heading_rad + dh.clamp(-rate * dt, rate * dt));
            let dd = (h.depth_m - s.depth_m)
                .clamp(-p.max_depth_rate_mps * dt, p.max_depth_rate_mps * dt);
            VehicleState {
                x_m: s.x_m + (speed * libm::sinf(heading) + self.current[0]) * dt,
                y_m: s.y_m + (speed * libm::cosf(heading) + self.current[1]) * dt,
                depth_m: s.depth_m + dd,
                heading_rad: heading,
                speed_mps: speed,
                t_s: s.t_s + dt,
            }
        }
    }

    pub(crate) fn params() -> VehicleParams {
        VehicleParams {
            max_speed_mps: 2.0,
            cruise_speed_mps: 1.5,
            max_accel_mps2: 0.5,
            max_decel_mps2: 0.5,
            max_turn_rate_rad_s: 0.3,
            max_depth_rate_mps: 1.0,
            dt_s: 1.0,
            altitude_min_m: 5.0,
            altitude_max_m: 20.0,
            clearance_m: 2.0,
            nav_uncertainty_m: 0.0,
            visit_areas: 0,
            avoid_areas: 0,
            endurance_s: None,
            recovery_m: None,
            start: VehicleState {
                x_m: 10.0,
                y_m: 10.0,
                depth_m: 0.0,
                heading_rad: 0.0,
                speed_mps: 0.0,
                t_s: 0.0,
            },
            min_control_speed_mps: 0.5,
            buoyancy_rate_mps: 0.1,
        }
    }

    /// A 4-adjacent grid decomposition of the test world with `cell` m cells.
    pub(crate) fn grid_decomposition(env: &TestEnv, cell: f32) -> Vec<u8> {
        let nx = (200.0 / cell) as usize;
        let ny = (100.0 / cell) as usize;
        let mut id = vec![NO_REGION; nx * ny];
        let mut centers = Vec::new();
        let mut labels = Vec::new();
        for j in 0..ny {
            for i in 0..nx {
                let c = [(i as f32 + 0.5) * cell, (j as f32 + 0.5) * cell];
                if !wall(c[0], c[1], 0.0) {
                    id[j * nx + i] = centers.len() as u16;
                    centers.push(c);
                    labels.push(env.label(c[0], c[1], 40.0));
                }
            }
        }
        let mut adj_start = vec![0u32];
        let mut adj = Vec::new();
        let mut lens = Vec::new();
        for j in 0..ny {
            for i in 0..nx {
                if id[j * nx + i] == NO_REGION {
                    continue;
                }
                let nb = [(0, -1), (-1, 0), (1, 0), (0, 1)];
                for (di, dj) in nb {
                    let (a, b) = (i as i32 + di, j as i32 + dj);
                    if a < 0 || b < 0 || a >= nx as i32 || b >= ny as i32 {
                        continue;
                    }
                    let q = id[b as usize * nx + a as usize];
                    if q != NO_REGION {
                        adj.push(q);
                        lens.push(cell);
                    }
                }
                adj_start.push(adj.len() as u32);
            }
        }
        let parts = DecompositionParts {
            kind: DecompositionKind::Grid,
            grid: RegionGrid {
                nx: nx as u16,
                ny: ny as u16,
                x0_m: 0.0,
                y0_m: 0.0,
                dx_m: cell,
                dy_m: cell,
            },
            centers: &centers,
            labels: &labels,
            reach: &labels,
            adj_start: &adj_start,
            adj: &adj,
            adj_len_m: &lens,
            cells: &id,
        };
        let mut buf = vec![0u8; 1 << 16];
        let mut s = SliceSink::new(&mut buf);
        parts.emit(&mut s).unwrap();
        let n = s.len;
        buf.truncate(n);
        buf
    }

    pub(crate) type OwnedStorage = super::storage::OwnedStorage;

    /// Storage for the test worlds: the abstraction and the search at the sizes given,
    /// the DFA's arrays roomy.
    /// The test world's 10 m grid decomposition and the two-area coverage DFA, as
    /// table bytes the views borrow.
    pub(crate) struct Fixture {
        db: Vec<u8>,
        fb: [u8; 256],
        m: usize,
    }

    impl Fixture {
        pub(crate) fn new(env: &TestEnv) -> Fixture {
            let mut fb = [0u8; 256];
            let m = coverage2(&mut fb);
            Fixture {
                db: grid_decomposition(env, 10.0),
                fb,
                m,
            }
        }
        pub(crate) fn dec(&self) -> Decomposition<'_> {
            Decomposition::decode(&self.db).unwrap()
        }
        pub(crate) fn dfa(&self) -> Dfa<'_> {
            Dfa::decode(&self.fb[..self.m]).unwrap()
        }
    }

    pub(crate) fn owned(
        abstract_states: usize,
        vertices: usize,
        classes: usize,
        steps: usize,
        segs: usize,
    ) -> OwnedStorage {
        OwnedStorage::new(super::Sizes {
            abstract_states,
            layer_states: abstract_states,
            regions: 1024,
            dfa_states: 1024,
            dfa_transitions: 1023,
            tree_vertices: vertices,
            classes,
            plan_steps: steps,
            plan_segments: segs,
            lead_words: LEAD_WORDS_PER_STATE * abstract_states,
        })
    }

    fn solve(
        env: &TestEnv,
        seed: u64,
        st: &mut OwnedStorage,
    ) -> (PlannerStatus, Vec<PlanStep>, Stats) {
        solve_guided(env, seed, st, GUIDE_CLASSES)
    }

    fn solve_guided(
        env: &TestEnv,
        seed: u64,
        st: &mut OwnedStorage,
        guide: u8,
    ) -> (PlannerStatus, Vec<PlanStep>, Stats) {
        let fx = Fixture::new(env);
        let (dec, dfa) = (fx.dec(), fx.dfa());
        let settings = PlannerSettings {
            seed,
            max_iterations: 20_000,
            guide,
            ..Default::default()
        };
        match Planner::new(env, &dfa, &dec, &env.p, &settings, st.storage()) {
            Ok(mut p) => {
                let s = p.run();
                let steps = p.plan().map(|pl| pl.steps.to_vec()).unwrap_or_default();
                (s, steps, p.stats())
            }
            Err(s) => (s, Vec::new(), Stats::default()),
        }
    }

    fn big() -> OwnedStorage {
        owned(4096, 20_000, 4000, 4000, 1000)
    }

    #[test]
    fn solves_coverage_around_a_wall_with_current_and_verifies() {
        for (seed, current) in [(1, [0.0, 0.0]), (2, [0.3, -0.2]), (3, [-0.4, 0.0])] {
            let env = TestEnv {
                p: params(),
                current,
            };
            let (s, steps, stats) = solve(&env, seed, &mut big());
            assert_eq!(s, PlannerStatus::Solved, "seed {seed}: {stats:?}");
            let last = steps.last().unwrap();
            assert_eq!(last.dfa_state, 3);
            // Independent re-check.
            let mut fb = [0u8; 256];
            let m = coverage2(&mut fb);
            let dfa = Dfa::decode(&fb[..m]).unwrap();
            verify(&env, &dfa, &env.p, &env.p.start, &steps, 3.0).unwrap();
            // Both areas were visited on the way.
            assert!(steps.iter().any(|p| p.label & 1 != 0));
            assert!(steps.iter().any(|p| p.label & 2 != 0));
        }
    }

    #[test]
    fn lead_following_solves_and_verifies_and_needs_its_storage() {
        for (seed, current) in [(1, [0.0, 0.0]), (2, [0.3, -0.2])] {
            let env = TestEnv {
                p: params(),
                current,
            };
            let (s, steps, stats) = solve_guided(&env, seed, &mut big(), GUIDE_LEAD);
            assert_eq!(s, PlannerStatus::Solved, "seed {seed}: {stats:?}");
            let mut fb = [0u8; 256];
            let m = coverage2(&mut fb);
            let dfa = Dfa::decode(&fb[..m]).unwrap();
            verify(&env, &dfa, &env.p, &env.p.start, &steps, 3.0).unwrap();
            assert!(steps.iter().any(|p| p.label & 1 != 0));
            assert!(steps.iter().any(|p| p.label & 2 != 0));
        }
        let env = TestEnv {
            p: params(),
            current: [0.0, 0.0],
        };
        let mut st = big();
        st.lead.truncate(10);
        assert_eq!(
            solve_guided(&env, 1, &mut st, GUIDE_LEAD).0,
            PlannerStatus::CapacityExhausted(Capacity::AbstractStates)
        );
        // The class guide does not touch the lead storage.
        assert_eq!(solve(&env, 1, &mut st).0, PlannerStatus::Solved);
    }

    #[test]
    fn same_seed_same_plan_and_tampering_is_caught() {
        let env = TestEnv {
            p: params(),
            current: [0.2, 0.1],
        };
        let (_, a, _) = solve(&env, 7, &mut big());
        let (_, b, _) = solve(&env, 7, &mut big());
        assert!(!a.is_empty());
        assert_eq!(a, b);
        let mut fb = [0u8; 256];
        let m = coverage2(&mut fb);
        let dfa = Dfa::decode(&fb[..m]).unwrap();
        let mut t = a.clone();
        t[20].helm.speed_mps = 0.0;
        assert_eq!(
            verify(&env, &dfa, &env.p, &env.p.start, &t, 3.0)
                .unwrap_err()
                .kind,
            VerifyErrorKind::StateMismatch
        );
        let mut t = a.clone();
        t[3].dfa_state = 3;
        assert!(verify(&env, &dfa, &env.p, &env.p.start, &t, 3.0).is_err());
        let t = &a[..a.len() - 1];
        assert_eq!(
            verify(&env, &dfa, &env.p, &env.p.start, t, 3.0)
                .unwrap_err()
                .kind,
            VerifyErrorKind::NotAccepting
        );
    }

    #[test]
    fn a_reused_abstraction_gives_the_same_plan() {
        let env = TestEnv {
            p: params(),
            current: [0.2, 0.1],
        };
        let fx = Fixture::new(&env);
        let (dec, dfa) = (fx.dec(), fx.dfa());
        let settings = PlannerSettings::default();
        let mut st = big();
        let plan = |reuse: bool, st: &mut OwnedStorage| {
            let mut p =
                Planner::new_reusing(&env, &dfa, &dec, &env.p, &settings, st.storage(), reuse)
                    .unwrap();
            assert_eq!(p.run(), PlannerStatus::Solved);
            p.plan().unwrap().steps.to_vec()
        };
        let fresh = plan(false, &mut st);
        // The tree and plan storage were used in between; only the heuristic is kept.
        assert_eq!(plan(true, &mut st), fresh);
        // A clobbered heuristic misguides the search, but whatever it finds verifies.
        st.h.iter_mut().for_each(|h| *h = 0.0);
        let mut p =
            Planner::new_reusing(&env, &dfa, &dec, &env.p, &settings, st.storage(), true).unwrap();
        if p.run() == PlannerStatus::Solved {
            let steps = p.plan().unwrap().steps;
            verify(&env, &dfa, &env.p, &env.p.start, steps, 3.0).unwrap();
        }
    }

    #[test]
    fn recovery_and_endurance() {
        let mut p = params();
        p.recovery_m = Some([15.0, 15.0]);
        let env = TestEnv {
            p,
            current: [0.0, 0.0],
        };
        let (s, steps, _) = solve(&env, 1, &mut big());
        assert_eq!(s, PlannerStatus::Solved);
        let end = steps.last().unwrap().state;
        assert!((end.x_m - 15.0).hypot(end.y_m - 15.0) <= 3.0);
        // Far too little endurance is known infeasible up front.
        let mut p = params();
        p.endurance_s = Some(20.0);
        let env = TestEnv {
            p,
            current: [0.0, 0.0],
        };
        assert_eq!(
            solve(&env, 1, &mut big()).0,
            PlannerStatus::EnduranceExceeded
        );
        // A generous endurance still solves, and the plan respects it.
        let mut p = params();
        p.endurance_s = Some(2000.0);
        let env = TestEnv {
            p,
            current: [0.0, 0.0],
        };
        let (s, steps, _) = solve(&env, 1, &mut big());
        assert_eq!(s, PlannerStatus::Solved);
        let need_s = steps.last().unwrap().state.t_s;
        assert!(need_s <= 2000.0);
        // Between the up-front bound and what a plan needs, the search itself fails,
        // small storage or not, and names the endurance (not the full tree).
        for mut st in [big(), owned(4096, 3000, 4000, 4000, 1000)] {
            let mut p = params();
            p.endurance_s = Some(0.75 * need_s);
            let env = TestEnv {
                p,
                current: [0.0, 0.0],
            };
            let (s, _, stats) = solve(&env, 1, &mut st);
            assert_eq!(s, PlannerStatus::EnduranceExceeded, "{stats:?}");
            assert!(stats.endurance_cuts > 0, "{stats:?}");
        }
    }

    #[test]
    fn bad_starts_are_reported() {
        let mut p = params();
        p.start.x_m = 100.0;
        p.start.y_m = 10.0;
        let env = TestEnv {
            p,
            current: [0.0, 0.0],
        };
        assert_eq!(
            solve(&env, 1, &mut big()).0,
            PlannerStatus::InfeasibleStart(StartProblem::Invalid)
        );
        let mut p = params();
        p.start.depth_m = 49.0;
        let env = TestEnv {
            p,
            current: [0.0, 0.0],
        };
        assert_eq!(
            solve(&env, 1, &mut big()).0,
            PlannerStatus::InfeasibleStart(StartProblem::Invalid)
        );
    }

    #[test]
    fn tiny_storage_gives_a_status_never_a_panic() {
        let env = TestEnv {
            p: params(),
            current: [0.0, 0.0],
        };
        let cases = [
            (
                owned(100, 20_000, 4000, 4000, 1000),
                Capacity::AbstractStates,
            ),
            (owned(4096, 30, 4000, 4000, 1000), Capacity::TreeVertices),
            (owned(4096, 20_000, 5, 4000, 1000), Capacity::Classes),
            (owned(4096, 20_000, 4000, 20, 1000), Capacity::PlanSteps),
            (owned(4096, 20_000, 4000, 4000, 2), Capacity::PlanSegments),
        ];
        for (mut st, cap) in cases {
            assert_eq!(
                solve(&env, 1, &mut st).0,
                PlannerStatus::CapacityExhausted(cap)
            );
        }
        let mut st = owned(4096, 20_000, 4000, 4000, 1000);
        st.vertices.clear();
        assert_eq!(
            solve(&env, 1, &mut st).0,
            PlannerStatus::CapacityExhausted(Capacity::TreeVertices)
        );
    }

    #[test]
    fn budgeted_steps_interleave() {
        let env = TestEnv {
            p: params(),
            current: [0.0, 0.0],
        };
        let fx = Fixture::new(&env);
        let (dec, dfa) = (fx.dec(), fx.dfa());
        let settings = PlannerSettings::default();
        let mut st = big();
        let mut p = Planner::new(&env, &dfa, &dec, &env.p, &settings, st.storage()).unwrap();
        assert_eq!(p.step(1), PlannerStatus::BudgetExhausted);
        assert!(p.plan().is_none());
        let mut calls = 1;
        let mut saw_improving = false;
        loop {
            let s = p.step(5);
            calls += 1;
            saw_improving |= s == PlannerStatus::Improving;
            if s.is_final() {
                assert_eq!(s, PlannerStatus::Solved);
                break;
            }
        }
        assert!(calls > 2 && saw_improving);
        let plan = p.plan().unwrap();
        assert!(plan.waypoints().count() == plan.segments.len());
        assert!(plan.cost.duration_s > 0.0 && plan.cost.length_m > 0.0);
    }

    #[test]
    fn a_suspended_planner_resumes_to_the_same_plan() {
        let fx = Fixture::new(&TestEnv {
            p: params(),
            current: [0.0; 2],
        });
        let (dec, dfa) = (fx.dec(), fx.dfa());
        for (seed, current, guide) in [
            (1, [0.0, 0.0], GUIDE_CLASSES),
            (3, [0.3, -0.2], GUIDE_CLASSES),
            (2, [0.1, 0.1], GUIDE_LEAD),
        ] {
            let env = TestEnv {
                p: params(),
                current,
            };
            let settings = PlannerSettings {
                seed,
                max_iterations: 20_000,
                guide,
                ..Default::default()
            };
            let mut st = big();
            let mut whole =
                Planner::new(&env, &dfa, &dec, &env.p, &settings, st.storage()).unwrap();
            assert_eq!(whole.run(), PlannerStatus::Solved);
            let (want, want_stats) = (whole.plan().unwrap().steps.to_vec(), whole.stats());

            // The same search a few iterations per slice, the planner dropped between
            // slices (as the vehicle's loop does) and resumed from its scalars.
            let mut st = big();
            let p = Planner::new(&env, &dfa, &dec, &env.p, &settings, st.storage()).unwrap();
            let mut held = p.suspend();
            let mut slices = 0;
            let got = loop {
                let mut p =
                    Planner::resume(&env, &dfa, &dec, &env.p, &settings, st.storage(), &held)
                        .unwrap();
                let s = p.step(3);
                slices += 1;
                if s.is_final() {
                    assert_eq!(s, PlannerStatus::Solved);
                    assert_eq!(p.stats(), want_stats);
                    break p.plan().unwrap().steps.to_vec();
                }
                held = p.suspend();
            };
            assert!(slices > 10, "{slices}");
            assert_eq!(got, want, "seed {seed}");
        }
    }

    #[test]
    fn a_resume_beyond_its_storage_is_a_capacity_status() {
        let env = TestEnv {
            p: params(),
            current: [0.0; 2],
        };
        let fx = Fixture::new(&env);
        let (dec, dfa) = (fx.dec(), fx.dfa());
        let settings = PlannerSettings::default();
        let mut st = big();
        let mut p = Planner::new(&env, &dfa, &dec, &env.p, &settings, st.storage()).unwrap();
        p.step(50);
        let held = p.suspend();
        let mut small = owned(4096, 4, 4000, 4000, 1000);
        let r = Planner::resume(&env, &dfa, &dec, &env.p, &settings, small.storage(), &held);
        assert!(matches!(r, Err(PlannerStatus::CapacityExhausted(_))));
    }
}
