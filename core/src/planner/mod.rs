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
pub mod area_distance;
pub mod ascent;
pub mod lead;
pub mod plan;
pub mod random_control;
pub mod settings;
pub mod steer;
pub mod storage;
pub mod tour_guide;
pub mod tree;
pub mod verify;
pub mod visit_moves;
pub mod world_env;

mod env;
mod sim;
mod status;

use rand_core::{Rng, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;

use crate::automaton::{Automaton, AutomatonFail};
use crate::decomposition::{Decomposition, RegionId};
use crate::dfa::{Dfa, Label, StateId};
use crate::vehicle::{self, VehicleParams};
use crate::world::lanes::Entry;

pub use abstraction::{
    Abstraction, AbstractionBuild, AbstractionError, AbstractionStorage, BUILD_POPS_PER_UNIT,
    Capacity, TaskCosts,
};
pub use lead::{LEAD_WORDS_PER_STATE, Lead};
pub use plan::{Cost, MAX_VIAS, Plan, PlanBuf, PlanStep, PlanStorage, Segment, SimError, Via};
pub use settings::{
    EXTENSION_RANDOM, EXTENSION_STEER, GUIDE_CLASSES, GUIDE_LEAD, OBJECTIVE_ENERGY, OBJECTIVE_TIME,
    Objective, PlannerSettings, energy_speeds, min_energy_speed_mps,
};
#[cfg(any(test, feature = "alloc"))]
pub use storage::OwnedStorage as OwnedPlannerStorage;
pub use storage::Sizes;
pub use tree::{Class, NONE, Tree, Vertex};
pub use verify::{Verifier, VerifyError, VerifyErrorKind, verify};
pub use world_env::WorldEnv;

pub use env::{Env, Tasks, start_label, task_costs, task_step};
use sim::Counting;
pub use sim::{Ctx, Cursor, Sim, StepFail};
pub use status::{PlannerStatus, StartProblem, Stats, TablesProblem};

/// Most segments one shortcut replaces (32 segments of 8 steps are a few hundred metres
/// at cruise). Spans drawn over the whole plan mostly skip a visit and fail where they
/// join it; on the bench missions this bound gave shorter plans for the same attempts.
pub const SHORTCUT_MAX_SEGMENTS: u64 = 32;

/// Simulated vehicle steps per work unit. [`Planner::step`]'s budget is in units: a
/// search iteration or an improvement attempt costs one unit plus one per this many
/// steps it simulated, plan extraction and verification one per this many plan steps.
/// So a unit is about the same CPU time in every phase (about 50 us on the bench
/// machine, as is a unit of the heuristic build), and a slice's time follows its budget.
pub const STEPS_PER_UNIT: u32 = 32;

/// Most legs one loiter flies (a quarter circle each): 64 legs of even a small circle
/// hold a dwell of minutes.
pub const LOITER_MAX_LEGS: u32 = 64;

/// Most extensions one survey macro runs: a lead-in and a lane start and end per lane,
/// several extensions for a long lane.
pub const SURVEY_MAX_LEGS: u32 = 8 * crate::capacity::MAX_SURVEY_LANES as u32;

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
impl From<AbstractionError> for PlannerStatus {
    fn from(e: AbstractionError) -> Self {
        match e {
            AbstractionError::Capacity(c) => PlannerStatus::CapacityExhausted(c),
            AbstractionError::LabelNotInAlphabet(r) => {
                PlannerStatus::BadTables(TablesProblem::RegionLabelNotInAlphabet(r))
            }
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
    sweep: visit_moves::Sweep,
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
    /// Steps simulated by the item (iteration, attempt, extraction) in progress.
    steps: u32,
    /// Work units the last [`Planner::step`] did.
    last_units: u32,
    /// The least energy per metre over ground ([`energy_per_m_bound`]), J/m.
    energy_per_m: f32,
    /// Where the visit moves' sweep is ([`visit_moves`]).
    sweep: visit_moves::Sweep,
}

/// DFA states the deadline cut's reachability search handles (a bit set on the stack);
/// a larger DFA gets no area cut (the DFA's time-gated labels still enforce `by`).
const NEEDED_MAX_STATES: usize = 2048;
/// Most (state, letter) reads one [`needed_areas`] call spends per area.
const NEEDED_MAX_WORK: usize = 1 << 16;

/// The areas of `mask` that every accepting continuation from `z` still visits: no
/// accepting state is reachable from `z` over letters without the area's bit. Fixed
/// memory, bounded work; an area it cannot decide within them is left out (no cut).
pub fn needed_areas(dfa: &Dfa<'_>, z: StateId, mask: Label) -> Label {
    let (ns, nl) = (dfa.num_states(), dfa.num_letters());
    if mask == 0 || ns > NEEDED_MAX_STATES || dfa.is_accepting(z) {
        return 0;
    }
    let mut needed = 0;
    let mut m = mask;
    while m != 0 {
        let i = m.trailing_zeros();
        m &= m - 1;
        let bit = 1u64 << i;
        let mut seen = [0u64; NEEDED_MAX_STATES / 64];
        let mark = |seen: &mut [u64], s: usize| -> bool {
            match seen.get_mut(s / 64) {
                Some(w) if *w & (1u64 << (s % 64)) == 0 => {
                    *w |= 1u64 << (s % 64);
                    true
                }
                _ => false,
            }
        };
        mark(&mut seen, z as usize);
        let (mut work, mut reach_accept, mut decided) = (0usize, false, true);
        // Fixpoint sweeps: each adds a state or ends; at most `ns` sweeps.
        'sweeps: for _ in 0..ns {
            let mut grew = false;
            for s in 0..ns {
                let on = seen
                    .get(s / 64)
                    .is_some_and(|w| w & (1u64 << (s % 64)) != 0);
                if !on {
                    continue;
                }
                for l in 0..nl {
                    work += 1;
                    if work > NEEDED_MAX_WORK {
                        decided = false;
                        break 'sweeps;
                    }
                    if dfa.letter(l).is_none_or(|lab| lab & bit != 0) {
                        continue;
                    }
                    let Some(t) = dfa.step_letter(s as StateId, l) else {
                        continue;
                    };
                    if mark(&mut seen, t as usize) {
                        grew = true;
                        if dfa.is_accepting(t) {
                            reach_accept = true;
                            break 'sweeps;
                        }
                    }
                }
            }
            if !grew {
                break;
            }
        }
        if decided && !reach_accept {
            needed |= bit;
        }
    }
    needed
}

/// The energy heuristic's unit: the least energy per metre over ground at any speed the
/// planner commands (from [`min_energy_speed_mps`] to `max_speed`) with the largest
/// current pushing along, J/m. Times a lower bound of the distance left it is a lower
/// bound of the energy left (admissible in spirit, as the distance is), so the
/// abstraction's metres serve the energy objective unchanged: class weights only see
/// heuristic ratios, and the energy cut multiplies by this.
pub fn energy_per_m_bound<E: Env + ?Sized>(env: &E, params: &VehicleParams) -> f32 {
    params.min_energy_per_m(min_energy_speed_mps(params), env.max_current_mps())
}

/// Mean roadmap edge length, m: the heuristic's unit in class weights.
fn mean_edge_m(dec: &Decomposition<'_>) -> f32 {
    let (sum, n) = (0..dec.num_regions() as u16)
        .flat_map(|r| dec.neighbors(r))
        .fold((0.0f32, 0u32), |(s, n), (_, l)| (s + l, n + 1));
    if n > 0 {
        (sum / n as f32).max(1.0e-3)
    } else {
        1.0
    }
}

/// The lower bound the cuts use at `<z, r>`: h over a single DFA, the tour guide's
/// bound over a composite (its h follows a planned order and is no bound).
fn bound_of(abs: &Abstraction<'_>, aut: &Automaton<'_>, z: StateId, r: RegionId) -> f32 {
    match (&abs.tour, aut.composite()) {
        (Some(g), Some((_, interner))) => {
            interner.tuple(z).map_or(f32::INFINITY, |t| g.bound(t, r))
        }
        _ => abs.h(z, r),
    }
}

/// h at `<z, r>`: the abstraction's table over a single DFA, the tour heuristic of
/// `z`'s tuple over a composite.
fn h_of(abs: &Abstraction<'_>, aut: &Automaton<'_>, z: StateId, r: RegionId) -> f32 {
    match (&abs.tour, aut.composite()) {
        (Some(g), Some((_, interner))) => interner.tuple(z).map_or(f32::INFINITY, |t| g.h(t, r)),
        _ => abs.h(z, r),
    }
}

impl<'a, 's, E: Env + ?Sized> Planner<'a, 's, E> {
    /// Builds the abstraction and heuristic and plants the tree at `params.start`. Fails
    /// with the final status when planning cannot start.
    pub fn new(
        env: &'a E,
        aut: impl Into<Automaton<'a>>,
        dec: &'a Decomposition<'a>,
        params: &'a VehicleParams,
        settings: &'a PlannerSettings,
        storage: PlannerStorage<'s>,
    ) -> Result<Self, PlannerStatus> {
        Self::new_reusing(env, aut, dec, params, settings, storage, false)
    }

    /// [`Planner::new`]; with `reuse_abstraction`, the abstraction and heuristic a
    /// previous search of the same mission left in `storage` are used as they are
    /// ([`Abstraction::reuse`]): a re-plan then skips the largest part of its work.
    /// Over a composite automaton the heuristic is rebuilt (n Dijkstra runs), and its
    /// interner must be fresh.
    pub fn new_reusing(
        env: &'a E,
        aut: impl Into<Automaton<'a>>,
        dec: &'a Decomposition<'a>,
        params: &'a VehicleParams,
        settings: &'a PlannerSettings,
        storage: PlannerStorage<'s>,
        reuse_abstraction: bool,
    ) -> Result<Self, PlannerStatus> {
        use PlannerStatus as P;
        let aut: Automaton<'a> = aut.into();
        let ctx = Ctx {
            env,
            aut,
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
        let label = env::start_label(env, params, &start);
        let automaton_fail = |e| match e {
            AutomatonFail::UnknownLetter => P::BadTables(TablesProblem::StartLabelNotInAlphabet),
            AutomatonFail::Full => P::CapacityExhausted(Capacity::Tuples),
        };
        let z0 = aut
            .initial()
            .and_then(|z| aut.step_label(z, label))
            .map_err(automaton_fail)?;
        if aut.is_dead(z0) {
            return Err(P::InfeasibleStart(StartProblem::DeadDfaState));
        }
        let goal_region = match params.recovery_m {
            Some([x, y]) => Some(
                dec.region_at(x, y)
                    .ok_or(P::InfeasibleStart(StartProblem::RecoveryOutsideRoadmap))?,
            ),
            None => None,
        };
        let tasks = env::task_costs(env, params);
        let ell = mean_edge_m(dec);
        let abs = match aut {
            Automaton::Single(dfa) if reuse_abstraction => {
                Abstraction::reuse(dfa, dec, tasks, storage.abstraction)
            }
            Automaton::Single(dfa) => {
                Abstraction::build(dfa, dec, goal_region, tasks, storage.abstraction)
            }
            Automaton::Composite(comp, interner) => {
                if settings.guide == GUIDE_LEAD {
                    return Err(P::BadTables(TablesProblem::LeadNeedsSingleDfa));
                }
                let (goal, tuples) = (goal_region, interner.capacity());
                let st = storage.abstraction;
                Abstraction::composite(comp, tuples, dec, r0, goal, tasks, ell, st, false)
            }
        }
        .map_err(PlannerStatus::from)?;
        let h_root = h_of(&abs, &aut, z0, r0);
        let h0 = bound_of(&abs, &aut, z0, r0);
        if !h0.is_finite() {
            return Err(P::Unsatisfiable);
        }
        // The start's cuts, like every vertex's ([`Planner::bound_h`]): a task under way
        // at a re-plan's start is partly flown.
        let t0 = params.start_task;
        let h0 = if t0.inside() && !t0.fired {
            (h0 - tasks.of_area(t0.area as usize)).max(0.0)
        } else {
            h0
        };
        if let Some(e) = params.endurance_s {
            // Roadmap paths can be longer than the best path, but not twice as long.
            let v = params.max_speed_mps + env.max_current_mps();
            if v > 0.0 && 0.5 * h0 / v > e {
                return Err(P::EnduranceExceeded);
            }
        }
        if let Some(by) = params.recovery_by_s {
            // The endurance's lower bound, against the recovery's deadline.
            let v = params.max_speed_mps + env.max_current_mps();
            if v > 0.0 && start.t_s + 0.5 * h0 / v > by {
                return Err(P::DeadlineMissed);
            }
        }
        let energy_per_m = energy_per_m_bound(env, params);
        if let Some(b) = params.energy_budget_j()
            && 0.5 * h0 * energy_per_m > b
        {
            return Err(P::EnergyExceeded);
        }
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
            steps: 0,
            last_units: 0,
            energy_per_m,
            sweep: visit_moves::Sweep::default(),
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
            energy_j: 0.0,
            fix: params.start_fix,
            task: params.start_task,
            surface: false,
        };
        let root_id = planner
            .tree
            .add_with(&mut planner.abs, root, h_root)
            .map_err(P::CapacityExhausted)?;
        let c = planner
            .ctx
            .cursor(start, z0, band, label, params.start_fix, params.start_task);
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
            sweep: self.sweep,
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
        aut: impl Into<Automaton<'a>>,
        dec: &'a Decomposition<'a>,
        params: &'a VehicleParams,
        settings: &'a PlannerSettings,
        storage: PlannerStorage<'s>,
        s: &Suspended,
    ) -> Result<Self, PlannerStatus> {
        use PlannerStatus as P;
        let aut: Automaton<'a> = aut.into();
        let tasks = env::task_costs(env, params);
        let abs = match aut {
            Automaton::Single(dfa) => Abstraction::reuse(dfa, dec, tasks, storage.abstraction),
            Automaton::Composite(comp, interner) => {
                let goal = params.recovery_m.and_then(|[x, y]| dec.region_at(x, y));
                let r0 = dec
                    .region_at(params.start.x_m, params.start.y_m)
                    .ok_or(P::InfeasibleStart(StartProblem::OutsideRoadmap))?;
                let st = storage.abstraction;
                let tuples = interner.capacity();
                Abstraction::composite(comp, tuples, dec, r0, goal, tasks, s.ell, st, true)
            }
        }
        .map_err(PlannerStatus::from)?;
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
                aut,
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
            steps: 0,
            last_units: 0,
            energy_per_m: energy_per_m_bound(env, params),
            sweep: s.sweep,
        })
    }

    /// Runs up to `units` work units (see [`STEPS_PER_UNIT`]; at least one item: a
    /// search iteration, an improvement attempt) and reports. An item is never split,
    /// so the plan does not depend on how the work is sliced.
    pub fn step(&mut self, units: u32) -> PlannerStatus {
        let mut budget = units.max(1);
        self.last_units = 0;
        while budget > 0 {
            self.steps = 0;
            match self.phase {
                Phase::Done(s) => {
                    self.sync_stats();
                    return s;
                }
                Phase::Search => {
                    if self.stats.iterations >= self.ctx.settings.max_iterations {
                        let s = if self.stats.endurance_cuts > 0 {
                            PlannerStatus::EnduranceExceeded
                        } else if self.stats.energy_cuts > 0 {
                            PlannerStatus::EnergyExceeded
                        } else if self.stats.deadline_cuts > 0 {
                            PlannerStatus::DeadlineMissed
                        } else {
                            PlannerStatus::IterationLimit
                        };
                        self.phase = Phase::Done(s);
                        continue;
                    }
                    self.stats.iterations += 1;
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
                    } else {
                        self.stats.improve_iterations += 1;
                        self.improve_once();
                    }
                }
            }
            let cost = 1 + self.steps / STEPS_PER_UNIT;
            budget = budget.saturating_sub(cost);
            self.last_units = self.last_units.saturating_add(cost);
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

    /// Work units the last [`Planner::step`] did.
    pub fn last_units(&self) -> u32 {
        self.last_units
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
            PlannerStatus::CapacityExhausted(Capacity::TreeVertices | Capacity::Classes)
                if self.stats.energy_cuts > 0 =>
            {
                PlannerStatus::EnergyExceeded
            }
            PlannerStatus::CapacityExhausted(Capacity::TreeVertices | Capacity::Classes)
                if self.stats.deadline_cuts > 0 =>
            {
                PlannerStatus::DeadlineMissed
            }
            s => s,
        }
    }

    /// h at `<z, r>` ([`h_of`]).
    fn h(&self, z: StateId, r: RegionId) -> f32 {
        h_of(&self.abs, &self.ctx.aut, z, r)
    }

    /// The heuristic at `<z, r>`, m: the abstraction's over a single DFA, the tour
    /// guide's over a composite.
    pub fn heuristic(&self, z: StateId, r: RegionId) -> f32 {
        self.h(z, r)
    }

    /// A lower bound on the rest at `<z, r>`, m, up to the roadmap: the heuristic over
    /// a single DFA (the abstraction's shortest path), the tour guide's bound over a
    /// composite (whose heuristic follows a planned order and bounds nothing).
    pub fn lower_bound_m(&self, z: StateId, r: RegionId) -> f32 {
        bound_of(&self.abs, &self.ctx.aut, z, r)
    }

    /// The areas of `mask` that every accepting continuation from `z` still visits:
    /// [`needed_areas`] over a single DFA, the open visits over a composite.
    fn needed(&self, z: StateId, mask: Label) -> Label {
        match (self.ctx.aut, &self.abs.tour) {
            (Automaton::Single(dfa), _) => needed_areas(dfa, z, mask),
            (Automaton::Composite(_, interner), Some(g)) => {
                interner.tuple(z).map_or(0, |t| g.open_areas(t)) & mask
            }
            (Automaton::Composite(..), None) => 0,
        }
    }

    /// Whether a vertex at `c` in `region` can still reach the goal within the
    /// endurance, by the same lower bound as the start's check in [`Planner::new`].
    fn within_endurance(&self, c: &Cursor, region: RegionId) -> bool {
        let Some(e) = self.ctx.params.endurance_s else {
            return true;
        };
        let v = self.ctx.params.max_speed_mps + self.ctx.env.max_current_mps();
        let left_s = 0.5 * self.bound_h(c, region) / v.max(1.0e-3);
        c.state.t_s - self.ctx.params.start.t_s + left_s <= e
    }

    /// Whether a vertex at `c` in `region` can still meet the deadlines: the recovery's
    /// by the endurance's lower bound, and each area of `needed` (areas every accepting
    /// continuation from `c.z` still visits, [`needed_areas`]) by the straight line to
    /// its footprint at max speed plus the fastest current.
    fn within_deadlines(&self, c: &Cursor, region: RegionId, needed: Label) -> bool {
        let v = (self.ctx.params.max_speed_mps + self.ctx.env.max_current_mps()).max(1.0e-3);
        if let Some(by) = self.ctx.params.recovery_by_s
            && c.state.t_s + 0.5 * self.bound_h(c, region) / v > by
        {
            return false;
        }
        let mut m = needed;
        while m != 0 {
            let i = m.trailing_zeros() as usize;
            m &= m - 1;
            let Some(([x0, y0, x1, y1], by)) = self.ctx.env.area_deadline(i) else {
                continue;
            };
            let (x, y) = (c.state.x_m, c.state.y_m);
            let dx = (x0 - x).max(x - x1).max(0.0);
            let dy = (y0 - y).max(y - y1).max(0.0);
            if c.state.t_s + crate::math::sqrtf(dx * dx + dy * dy) / v > by {
                return false;
            }
        }
        true
    }

    /// Whether a vertex in `region` with DFA state `z` that used `energy_j` can still
    /// reach the goal within the energy budget, by the lower bound of [`Planner::new`].
    fn within_energy(&self, c: &Cursor, region: RegionId, energy_j: f32) -> bool {
        let Some(b) = self.ctx.params.energy_budget_j() else {
            return true;
        };
        energy_j + 0.5 * self.bound_h(c, region) * self.energy_per_m <= b
    }

    /// h at `c` as the cuts' lower bound: h charges a task in full when it completes,
    /// so a task already under way (part of it flown) is left out.
    fn bound_h(&self, c: &Cursor, region: RegionId) -> f32 {
        let h = bound_of(&self.abs, &self.ctx.aut, c.z, region);
        if c.task.inside() && !c.task.fired {
            (h - self.abs.tasks.of_area(c.task.area as usize)).max(0.0)
        } else {
            h
        }
    }

    /// The speed of a new extension: under time `max_speed` with probability
    /// `fast_prob`, else cruise; under energy one of [`energy_speeds`], uniformly.
    fn extension_speed(&mut self) -> f32 {
        if self.ctx.by_energy() {
            let set = energy_speeds(self.ctx.params);
            let k = (self.rng.next_u64() % set.len() as u64) as usize;
            set.get(k)
                .copied()
                .unwrap_or(self.ctx.params.cruise_speed_mps)
        } else if self.unit() < self.ctx.settings.fast_prob {
            self.ctx.params.max_speed_mps
        } else {
            self.ctx.params.cruise_speed_mps
        }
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
        let (added, goal) = if self.wants_surface(v) {
            let speed = self.ctx.params.cruise_speed_mps;
            self.extend(v, target, speed, true)?
        } else if let Some(area) = self.pending_dwell(v) {
            self.loiter(v, area)?
        } else if let Some(area) = self.survey_to_fly(v) {
            self.survey(v, area)?
        } else {
            let speed = self.extension_speed();
            self.extend(v, target, speed, false)?
        };
        self.tree.charge(c, if added == 0 { 2 } else { 0 });
        Ok(goal)
    }

    /// Whether to extend `v` by a surfacing: always when it is in one (an ascent or
    /// a stay cut by a region or DFA change) or when its time under water, with the
    /// ascent, is past 85% of `surface_every`; from half on with a probability rising
    /// to 0.3, so the tree holds surfacings at many places and the search picks where
    /// they cost least. Without periodic surfacing it draws nothing from the random
    /// stream (plans are as before).
    fn wants_surface(&mut self, v: u32) -> bool {
        let p = self.ctx.params;
        let Some(every) = p.surfacing.every_s else {
            return false;
        };
        let Some(vert) = self.tree.vertex(v).copied() else {
            return false;
        };
        if vert.surface && !vert.fix.complete(p) {
            return true;
        }
        let due = (vert.fix.underwater_s + vehicle::ascent_time_s(p, vert.state.depth_m))
            / every.max(1.0e-3);
        if due >= 0.85 {
            return true;
        }
        due >= 0.5 && self.unit() < 0.3 * (due - 0.5) / 0.35
    }

    /// The dwell area `v` is inside and timing, when its completion there would move
    /// the DFA on (to a live state): the vertex a loiter should grow from.
    fn pending_dwell(&self, v: u32) -> Option<usize> {
        let vert = self.tree.vertex(v)?;
        let d = vert.task;
        let env = self.ctx.env;
        if !d.inside() || d.done() || d.area >= 64 || env.dwell_areas() & (1u64 << d.area) == 0 {
            return None;
        }
        let s = &vert.state;
        let plain = env.label(s.x_m, s.y_m, s.depth_m) & !env.dwell_areas();
        let aut = self.ctx.aut;
        let z = aut.step_label(vert.z, plain | (1u64 << d.area)).ok()?;
        (z != vert.z && !aut.is_dead(z)).then_some(usize::from(d.area))
    }

    /// The survey area whose pattern `v` is flying, or whose pattern is near `v`, when
    /// its completion would move the DFA on (to a live state).
    fn pending_survey(&self, v: u32) -> Option<usize> {
        let vert = self.tree.vertex(v)?;
        let env = self.ctx.env;
        let surveys = env.survey_areas();
        if surveys == 0 {
            return None;
        }
        let d = vert.task;
        let s = &vert.state;
        let xy = [s.x_m, s.y_m];
        let aut = self.ctx.aut;
        let plain = env.label(s.x_m, s.y_m, s.depth_m) & !(surveys | env.dwell_areas());
        let wanted = |a: usize| {
            aut.step_label(vert.z, plain | (1u64 << a))
                .is_ok_and(|z| z != vert.z && !aut.is_dead(z))
        };
        if d.inside() && !d.fired && d.area < 64 && surveys & (1u64 << d.area) != 0 {
            let a = usize::from(d.area);
            return wanted(a).then_some(a);
        }
        let mut m = surveys;
        while m != 0 {
            let a = m.trailing_zeros() as usize;
            m &= m - 1;
            if env.survey_near(a, xy) && wanted(a) {
                return Some(a);
            }
        }
        None
    }

    /// [`Planner::pending_survey`], for a survey not yet begun only half the time (a
    /// draw from the stream only near a survey area): a whole pattern from every
    /// vertex the tree grows near the area would crowd out the rest of the search.
    fn survey_to_fly(&mut self, v: u32) -> Option<usize> {
        let a = self.pending_survey(v)?;
        let begun = self
            .tree
            .vertex(v)
            .is_some_and(|t| t.task.inside() && usize::from(t.task.area) == a);
        (begun || self.unit() < 0.5).then_some(a)
    }

    /// A survey, the survey task's macro-extension: from `v`, the pattern's waypoints
    /// in order (from the entry corner nearest `v`, or on from where the survey in
    /// progress is), each lane entered from a lead-in point two turning radii before
    /// its start so the vehicle turns onto the lane's line before it, until the survey
    /// completes (the DFA moves), it is dropped or a leg fails. Every step is simulated
    /// and checked like any extension's, and the accounting counts the waypoints.
    fn survey(&mut self, v: u32, area: usize) -> Result<(u32, Option<u32>), PlannerStatus> {
        let Some(from) = self.tree.vertex(v).copied() else {
            return Ok((0, None));
        };
        let env = self.ctx.env;
        let p = self.ctx.params;
        let n = env.survey_waypoints(area);
        let at = |e: Entry, k: usize| env.survey_waypoint(area, e, k);
        let xy = [from.state.x_m, from.state.y_m];
        let d2 = |q: [f32; 2]| (q[0] - xy[0]) * (q[0] - xy[0]) + (q[1] - xy[1]) * (q[1] - xy[1]);
        let (mut entry, mut k) = if usize::from(from.task.area) == area && from.task.inside() {
            (
                Entry::from_code(from.task.entry),
                usize::from(from.task.next),
            )
        } else {
            let nearest = Entry::ALL
                .iter()
                .copied()
                .min_by(|a, b| {
                    let (da, db) = (
                        at(*a, 0).map_or(f32::INFINITY, d2),
                        at(*b, 0).map_or(f32::INFINITY, d2),
                    );
                    da.total_cmp(&db)
                })
                .unwrap_or(Entry::ALL[0]);
            (nearest, 0)
        };
        let speed = p.cruise_speed_mps;
        let lead_m = 2.0 * speed / p.max_turn_rate_rad_s.max(1.0e-3);
        let (mut tip, mut total) = (v, 0u32);
        let mut led = false;
        for _ in 0..SURVEY_MAX_LEGS {
            if k >= n {
                break;
            }
            let Some(target) = at(entry, k) else { break };
            // A lane's start (even waypoints): first its lead-in point, on the lane's
            // line extended back.
            let aim = match (k % 2 == 0 && !led, at(entry, k + 1)) {
                (true, Some(end)) => {
                    let (ex, ey) = (end[0] - target[0], end[1] - target[1]);
                    let len = crate::math::sqrtf(ex * ex + ey * ey).max(1.0e-3);
                    [target[0] - lead_m * ex / len, target[1] - lead_m * ey / len]
                }
                _ => target,
            };
            let (added, goal) = self.extend_with(tip, aim, speed, false, true, None)?;
            total += added;
            if goal.is_some() || added == 0 {
                return Ok((total, goal));
            }
            tip = (self.tree.len as u32).saturating_sub(1);
            let Some(t) = self.tree.vertex(tip) else {
                break;
            };
            if t.z != from.z {
                break;
            }
            if aim != target {
                // The lead-in flown: now the lane's start.
                led = true;
                continue;
            }
            if usize::from(t.task.area) == area && t.task.inside() {
                // The accounting counts the waypoints (and fixes the entry it began at).
                entry = Entry::from_code(t.task.entry);
                if usize::from(t.task.next) != k {
                    k = usize::from(t.task.next);
                    led = false;
                }
            } else if k > 0 {
                // Dropped: off a lane's line.
                break;
            }
        }
        Ok((total, None))
    }

    /// A loiter, the dwell task's macro-extension: legs at cruise a quarter turn
    /// apart on a circle inside the area, from `v` until the dwell completes (the DFA
    /// moves), the vehicle leaves the area or a leg fails. An AUV holds depth only
    /// under way, so a dwell is flown, never hovered; every step is simulated and
    /// checked like any extension's, so its time and energy are real.
    fn loiter(&mut self, v: u32, area: usize) -> Result<(u32, Option<u32>), PlannerStatus> {
        let (Some(from), Some((c, r_in))) =
            (self.tree.vertex(v).copied(), self.ctx.env.dwell_site(area))
        else {
            return Ok((0, None));
        };
        let p = self.ctx.params;
        // Inside the visit margin, with room for the reach radius at each corner.
        let room_m = r_in - p.nav_uncertainty_m - self.ctx.settings.reach_radius_m;
        let r_m = (0.7 * room_m).max(0.0);
        let speed = p.cruise_speed_mps;
        let left_s = (self.ctx.env.dwell_s(area) - from.task.held_s(from.state.t_s)).max(0.0);
        let leg_m = (r_m * core::f32::consts::SQRT_2).max(self.ctx.settings.reach_radius_m);
        let legs = ((left_s * speed / leg_m) as u32)
            .saturating_add(8)
            .min(LOITER_MAX_LEGS);
        let mut theta = crate::math::atan2f(from.state.y_m - c[1], from.state.x_m - c[0]);
        let (mut tip, mut total) = (v, 0u32);
        for _ in 0..legs {
            theta += core::f32::consts::FRAC_PI_2;
            let target = [
                c[0] + r_m * crate::math::cosf(theta),
                c[1] + r_m * crate::math::sinf(theta),
            ];
            // Steered under either extension: a loiter is a macro flown to its corners.
            let (added, goal) = self.extend_with(tip, target, speed, false, false, None)?;
            total += added;
            if goal.is_some() || added == 0 {
                return Ok((total, goal));
            }
            tip = (self.tree.len as u32).saturating_sub(1);
            let Some(t) = self.tree.vertex(tip) else {
                break;
            };
            if t.z != from.z || usize::from(t.task.area) != area {
                break;
            }
        }
        Ok((total, None))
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
        } else if let (Some(g), Some((_, interner))) = (&self.abs.tour, self.ctx.aut.composite()) {
            // The composite's lead: toward the area that starts the best tour bound,
            // or, with every visit made, toward the recovery.
            let area = interner.tuple(z).and_then(|t| g.next_area(t, r));
            let mut rr = r;
            for _ in 0..s.lookahead_regions {
                let next = match area {
                    Some(j) => g.toward(self.dec, j, rr),
                    None => g.toward_goal(self.dec, rr),
                };
                match next {
                    Some(n) => rr = n,
                    None => break,
                }
            }
            if area.is_none()
                && self.h(z, rr) <= 0.0
                && let Some(p) = self.ctx.params.recovery_m
            {
                return p;
            }
            to = rr;
        } else {
            let (mut zz, mut rr) = (z, r);
            for _ in 0..s.lookahead_regions {
                if self.abs.h(zz, rr) <= 0.0 {
                    break;
                }
                let Some(dfa) = self.ctx.aut.dfa() else {
                    break;
                };
                match self.abs.next_on_path(dfa, self.dec, zz, rr) {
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
        let d = crate::math::sqrtf(ex * ex + ey * ey);
        let rad = s.target_spread * d.max(self.ell);
        let a = self.unit() * core::f32::consts::TAU;
        let q = crate::math::sqrtf(self.unit()) * rad;
        [
            c[0] + q * crate::math::cosf(a),
            c[1] + q * crate::math::sinf(a),
        ]
    }

    /// Extends the tree from `v` toward `target`; returns the vertices added and the
    /// goal vertex if one was reached. With `surface` the extension is a surfacing:
    /// the ascent and the stay at the surface until the fix is complete. Under
    /// [`EXTENSION_RANDOM`] a plain extension (not a surfacing) ignores `target` and
    /// `speed` and holds a random control instead ([`Planner::extend_random`]).
    pub(super) fn extend(
        &mut self,
        v: u32,
        target: [f32; 2],
        speed: f32,
        surface: bool,
    ) -> Result<(u32, Option<u32>), PlannerStatus> {
        if !surface && self.ctx.settings.extension == EXTENSION_RANDOM {
            return self.extend_random(v);
        }
        self.extend_with(v, target, speed, surface, false, None)
    }

    /// The prior work's extension ([`random_control`]): from `v`, a random control
    /// drawn from the planner's stream within the vehicle's limits (the depth within
    /// the band at `v`), held for its random duration through the same steps, checks
    /// and vertex rules as a steered extension; the valid prefix is kept.
    fn extend_random(&mut self, v: u32) -> Result<(u32, Option<u32>), PlannerStatus> {
        let Some(from) = self.tree.vertex(v).copied() else {
            return Ok((0, None));
        };
        let s = self.ctx.settings;
        let band = self
            .ctx
            .env
            .band_depth_range_m(from.state.x_m, from.state.y_m);
        let c = random_control::sample(
            &mut self.rng,
            self.ctx.params,
            band,
            from.state.depth_m,
            s.vertex_every_steps,
            s.extend_steps,
        );
        let (target, speed) = random_control::encode(&c.helm);
        self.extend_with(v, target, speed, false, false, Some(c.steps))
    }

    /// [`Planner::extend`]; `sparse` adds vertices only where the product state or
    /// the region changes, at the target and at the end (a survey's legs: its
    /// progress lives in the accounting, and a vertex every few steps along hundreds
    /// of metres of lanes would fill the tree). At most `steps` propagation steps
    /// (`None`: the settings' `extend_steps`, and a surfacing's stay). A held control
    /// ([`random_control::held`]) has no target to reach: it runs its steps.
    #[allow(clippy::too_many_arguments)]
    fn extend_with(
        &mut self,
        v: u32,
        target: [f32; 2],
        speed: f32,
        surface: bool,
        sparse: bool,
        steps: Option<u16>,
    ) -> Result<(u32, Option<u32>), PlannerStatus> {
        let Some(&from) = self.tree.vertex(v) else {
            return Ok((0, None));
        };
        let s = self.ctx.settings;
        let label = self
            .ctx
            .env
            .label(from.state.x_m, from.state.y_m, from.state.depth_m);
        let mut cur = self.ctx.cursor(
            from.state,
            from.z,
            from.band_reached,
            label,
            from.fix,
            from.task,
        );
        let (mut parent, mut pz, mut pr) = (v, from.z, from.region);
        let mut since = 0u16;
        let mut added = 0u32;
        let mut energy_j = from.energy_j;
        let held = random_control::held(target, speed).is_some();
        let max_steps = if let Some(n) = steps {
            n
        } else if surface {
            let p = self.ctx.params;
            let stay = (p.surfacing.for_s + vehicle::ascent_time_s(p, cur.state.depth_m))
                / p.dt_s.max(1.0e-3);
            (stay as u16).saturating_add(s.extend_steps)
        } else {
            s.extend_steps
        };
        let deadlines =
            self.ctx.params.recovery_by_s.is_some() || self.ctx.env.deadline_areas() != 0;
        let mut needed = self.needed(from.z, self.ctx.env.deadline_areas());
        let mut needed_z = from.z;
        for k in 0..max_steps {
            self.steps = self.steps.saturating_add(1);
            let speed0 = cur.state.speed_mps;
            match self.ctx.advance(&mut cur, target, speed, surface) {
                Ok(_) => {}
                Err(StepFail::Endurance) => {
                    self.stats.endurance_cuts += 1;
                    break;
                }
                Err(StepFail::TuplesFull) => {
                    return Err(PlannerStatus::CapacityExhausted(Capacity::Tuples));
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
            // Past the point where an ascent still fits in `surface_every`, a vertex
            // could only break the limit: grow no tree there (a surfacing may go on).
            if !surface
                && !cur
                    .fix
                    .can_surface_in_time(self.ctx.params, cur.state.depth_m)
            {
                break;
            }
            if deadlines {
                if cur.z != needed_z {
                    needed = self.needed(cur.z, self.ctx.env.deadline_areas());
                    needed_z = cur.z;
                }
                // Nor where a deadline can no longer be met.
                if !self.within_deadlines(&cur, region, needed) {
                    self.stats.deadline_cuts += 1;
                    break;
                }
            }
            energy_j += self.ctx.params.step_energy_j(speed0, cur.state.speed_mps);
            // Nor beyond the energy budget.
            if !self.within_energy(&cur, region, energy_j) {
                self.stats.energy_cuts += 1;
                break;
            }
            let goal = self.ctx.is_goal(&cur);
            let z_changed = cur.z != pz;
            // A surfacing runs until its fix is complete, wherever its target is.
            let reached = if surface {
                cur.fix.complete(self.ctx.params)
            } else {
                !held && self.ctx.reached(&cur, target)
            };
            // A surfacing is one macro-extension: vertices only where the product
            // state changes and at the fix.
            if (since >= s.vertex_every_steps && !surface && !sparse)
                || z_changed
                || region != pr
                || goal
                || reached
                || k + 1 == max_steps
            {
                let h = h_of(&self.abs, &self.ctx.aut, cur.z, region);
                let id = self
                    .tree
                    .add_with(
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
                            energy_j,
                            fix: cur.fix,
                            task: cur.task,
                            surface,
                        },
                        h,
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
                    surface: vert.surface,
                    start_step: 0,
                };
            }
            x = vert.parent;
        }
        let p = self.ctx.params.start;
        let label = env::start_label(self.ctx.env, self.ctx.params, &p);
        let Some(root) = self.tree.vertex(0).copied() else {
            return;
        };
        let start = self
            .ctx
            .cursor(p, root.z, root.band_reached, label, root.fix, root.task);
        let extracted = self.plan.extract(&self.ctx, start, n);
        self.steps = self.steps.saturating_add(self.plan.num_steps as u32);
        self.phase = match extracted {
            Ok(()) => Phase::Improve,
            Err(SimError::Capacity(c)) => Phase::Done(PlannerStatus::CapacityExhausted(c)),
            Err(e) => Phase::Done(PlannerStatus::ExtractionFailed(e)),
        };
    }

    /// One improvement attempt on the current best plan: a visit move while the
    /// sweep has one to try ([`visit_moves`]), else a shortcut of up to
    /// [`SHORTCUT_MAX_SEGMENTS`] segments from a random one.
    fn improve_once(&mut self) {
        if self.visit_move_once() {
            return;
        }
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
        let speed = self.improvement_speed();
        let sim = Counting {
            sim: &self.ctx,
            steps: core::cell::Cell::new(0),
        };
        let tried = self.plan.try_shortcut(&sim, i, j, max_steps, speed);
        self.steps = self.steps.saturating_add(sim.steps.get());
        self.attempted(tried);
    }

    /// An improvement attempt's speed: under energy drawn like an extension's; under
    /// time `max_speed` (no draw: the random stream, so the plan, as before).
    fn improvement_speed(&mut self) -> f32 {
        if self.ctx.by_energy() {
            self.extension_speed()
        } else {
            self.ctx.fast_speed()
        }
    }

    /// Counts an improvement attempt's outcome (a failed simulation ends the planner
    /// with its status); whether it was kept.
    fn attempted(&mut self, tried: Result<bool, SimError>) -> bool {
        match tried {
            Ok(kept) => {
                self.stats.improvements += u32::from(kept);
                kept
            }
            Err(SimError::Capacity(c)) => {
                self.phase = Phase::Done(PlannerStatus::CapacityExhausted(c));
                false
            }
            Err(e) => {
                self.phase = Phase::Done(PlannerStatus::ExtractionFailed(e));
                false
            }
        }
    }

    /// Tries the sweep's next visit move that promises a gain; false when the sweep
    /// is over (or never applies: a single DFA, no visit parts).
    fn visit_move_once(&mut self) -> bool {
        use visit_moves::{KINDS, MIN_GAIN_M, VisitSeq, plan_move};
        if self.sweep.done {
            return false;
        }
        let env = self.ctx.env;
        let mask = match (&self.abs.tour, self.ctx.aut.composite()) {
            (Some(g), Some(_)) => g.visit_areas() & !(env.dwell_areas() | env.survey_areas()),
            _ => 0,
        };
        if mask == 0 {
            self.sweep.done = true;
            return false;
        }
        let found = {
            let steps = self.plan.plan().steps;
            let seq = VisitSeq::scan(steps, mask);
            self.steps = self.steps.saturating_add(steps.len() as u32 / 4);
            let slots = seq.len() * KINDS.len();
            let mut found = None;
            while slots > 0 && (self.sweep.idle as usize) < slots {
                let slot = self.sweep.slot as usize % slots;
                self.sweep.slot = (slot + 1) as u32;
                self.sweep.idle += 1;
                let Some(&(kind, len)) = KINDS.get(slot % KINDS.len()) else {
                    continue;
                };
                let a = slot / KINDS.len();
                // Deep enough inside that the leg's end (within the reach) is a visit
                // under the margin the label takes there.
                let from = steps.get(seq.mids_step(a)).map(|s| s.fix);
                let drift_m = from.map_or(0.0, |f| f.drift_m(self.ctx.params));
                let inset_m = self.ctx.params.nav_uncertainty_m
                    + drift_m
                    + self.ctx.settings.reach_radius_m
                    + 1.0;
                if let Some(mv) = plan_move(env, steps, &seq, a, kind, usize::from(len), inset_m)
                    && mv.gain_m >= MIN_GAIN_M
                {
                    found = Some(mv);
                    break;
                }
            }
            found
        };
        let Some(mv) = found else {
            self.sweep.done = true;
            return false;
        };
        let speed = self.improvement_speed();
        let sim = Counting {
            sim: &self.ctx,
            steps: core::cell::Cell::new(0),
        };
        let tried = self.plan.try_route(
            &sim,
            mv.from_step,
            &mv.vias,
            mv.join_step,
            mv.max_steps,
            speed,
        );
        self.steps = self.steps.saturating_add(sim.steps.get());
        self.stats.visit_moves += 1;
        if self.attempted(tried) {
            self.stats.visit_moves_kept += 1;
            self.sweep.idle = 0;
        }
        true
    }

    /// Verifies the best plan and reports.
    fn finish(&mut self) {
        self.steps = self.steps.saturating_add(self.plan.num_steps as u32);
        let p = self.plan.plan();
        let radius = self.ctx.settings.reach_radius_m;
        let s = match verify(
            self.ctx.env,
            self.ctx.aut,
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
pub(crate) mod tests;
