//! The core planner on the vehicle: its storage allocated once at the core's
//! capacities, and the [`MissionPlanner`] the main loop drives.
//!
//! Re-planning mid-mission must start from the automaton state the vehicle is in,
//! while the core planner starts from the automaton's initial state and the label at
//! its start. So the planner gets the mission's automaton re-rooted at the state before
//! the current label (`Dfa::with_initial`, `Composite::with_initial`: the same tables,
//! another initial state). Over a single DFA the state ids are unchanged, so the plan's
//! states are the ones the firmware tracks, and the abstraction and heuristic the first
//! search builds are reused by every re-plan of the mission (`Planner::new_reusing`):
//! they do not depend on the start. Over a composite the search interns the tuples it
//! reaches to small ids in its own interner, reset by the next search; so the gate
//! checks the found plan with that interner ([`MissionPlanner::found`]), and the
//! splice writes the followed plan's tuples beside it ([`MissionPlanner::followed_state`]).
//! A composite's heuristic (the tour guide: a Dijkstra search per area) is built by
//! each search, in its first slice.
//!
//! A search runs in slices of about `budget` work units, one slice a cycle. A unit is
//! `STEPS_PER_UNIT` simulated vehicle steps of the search, the improvement, the plan's
//! extraction and its verification (one unit at least per iteration or attempt), or
//! `BUILD_POPS_PER_UNIT` abstract states settled by the heuristic build: about the
//! same CPU time each (a slice overruns its budget by at most one item).
//! The first search of a mission builds the abstraction and heuristic in slices of
//! its own (`AbstractionBuild`); re-plans reuse them. The core planner borrows storage
//! this struct owns, so it cannot live between cycles: after each slice it is
//! suspended (`Planner::suspend`, its scalars) and the next cycle resumes it over the
//! same storage (`Planner::resume`), which continues the search exactly.

use auvplan_core::automaton::{Automaton, Interner, InternerStorage};
use auvplan_core::capacity::Profile;
use auvplan_core::decomposition::Decomposition;
use auvplan_core::planner::{
    AbstractionBuild, OwnedPlannerStorage, Planner, PlannerSettings, PlannerStatus, Sizes,
    StartProblem, Suspended, task_costs, world_env::WorldEnv,
};
use auvplan_core::vehicle::{Fix, VehicleParams, VehicleState};
use auvplan_core::world::World;

use crate::firmware::{AutState, Mission, MissionAut, MissionPlanner, PlanProgress};
use crate::follow::PlanPoint;

/// Every buffer the planner and the follower use, allocated once at start at the
/// vehicle profile's capacities: the core's planner storage and the followed plan. A
/// plan a re-plan found stays in the planner's own plan buffer (nothing writes there
/// until the next search) while the gate verifies it and the old plan is flown; the
/// splice copies it into the followed plan.
#[derive(Debug)]
pub struct PlannerMemory {
    planner: OwnedPlannerStorage,
    plan: Box<[PlanPoint]>,
    /// The followed plan's automaton states: a composite's tuples (its steps' ids
    /// were the search's, whose interner the next search resets).
    plan_states: Box<[AutState]>,
    plan_len: usize,
    /// Steps of the found plan, at the start of the planner's plan buffer.
    found_len: usize,
}

impl PlannerMemory {
    pub fn new(p: &Profile) -> Self {
        PlannerMemory {
            planner: OwnedPlannerStorage::new(Sizes::of(p)),
            plan: vec![PlanPoint::default(); p.plan_steps].into_boxed_slice(),
            // Only a profile that can hold a composite keeps its tuples.
            plan_states: vec![0; if p.tuples == 0 { 0 } else { p.plan_steps }].into_boxed_slice(),
            plan_len: 0,
            found_len: 0,
        }
    }

    /// (what, capacity, bytes) of every buffer, for the memory budget.
    pub fn budget(&self) -> Vec<(&'static str, usize, usize)> {
        let mut rows: Vec<_> = self
            .planner
            .sizes
            .rows()
            .into_iter()
            .filter(|r| r.1 > 0)
            .collect();
        rows.push((
            "followed plan (plan_steps)",
            self.plan.len(),
            std::mem::size_of_val(&self.plan[..]),
        ));
        rows.push((
            "followed plan's automaton states (plan_steps)",
            self.plan_states.len(),
            std::mem::size_of_val(&self.plan_states[..]),
        ));
        rows
    }

    pub fn bytes(&self) -> usize {
        self.budget().iter().map(|r| r.2).sum()
    }
}

/// (what, count, bytes) of everything the vehicle computer holds for a mission: the
/// two tables buffers, the planner's and follower's buffers, and the firmware state.
pub fn static_budget(
    buffers: &crate::firmware::Buffers,
    mem: &PlannerMemory,
) -> Vec<(&'static str, usize, usize)> {
    let mut rows = vec![
        (
            "tables buffer, running mission (tables_bytes)",
            buffers.active.capacity(),
            buffers.active.capacity(),
        ),
        (
            "tables buffer, upload being validated (tables_bytes)",
            buffers.staging.capacity(),
            buffers.staging.capacity(),
        ),
    ];
    rows.extend(mem.budget());
    let fw = std::mem::size_of::<crate::firmware::Firmware>();
    rows.push(("firmware state", 1, fw));
    rows
}

/// A search between two slices: its inputs, held by value so every slice plans with
/// the same ones, and the planner's state once it has run a slice.
#[derive(Debug)]
struct Job<'t> {
    params: VehicleParams,
    settings: PlannerSettings,
    /// The mission's automaton rooted where the search starts (`None`: the root is
    /// not a state of it).
    rooted: Option<MissionAut<'t>>,
    held: Option<Suspended>,
    /// The mission's heuristic build, while the first search runs it.
    build: Option<AbstractionBuild>,
}

/// One mission's planner.
#[derive(Debug)]
pub struct VehiclePlanner<'m, 't> {
    mem: &'m mut PlannerMemory,
    aut: MissionAut<'t>,
    world: World<'t>,
    dec: Decomposition<'t>,
    params: VehicleParams,
    settings: PlannerSettings,
    /// The search in progress, between its slices.
    job: Option<Job<'t>>,
    /// The automaton the found plan was searched over (what its states mean).
    found_over: Option<MissionAut<'t>>,
    /// The last search's final status.
    pub last_status: Option<PlannerStatus>,
    /// A search of this mission built the abstraction into the storage: re-plans reuse
    /// it (it does not depend on the start or the DFA's initial state).
    abstraction_built: bool,
    /// Work units the last slice did.
    last_units: u32,
    /// The energy the next search's plan must fit in, J, as the firmware last set it
    /// (`Some(None)`: no limit); `None` until set: the tables' budget.
    energy_left_j: Option<Option<f32>>,
    /// The fix accounting at the next search's start, as the firmware last set it.
    start_fix: Fix,
    /// The task accounting at the next search's start, as the firmware last set it.
    start_task: auvplan_core::world::Task,
}

impl<'m, 't> VehiclePlanner<'m, 't> {
    /// `None` when the tables lack a section the planner needs.
    pub fn new(mem: &'m mut PlannerMemory, mission: &Mission<'t>) -> Option<Self> {
        let full = mission.full?;
        Some(VehiclePlanner {
            mem,
            aut: mission.automaton.clone(),
            world: full.world,
            dec: full.decomposition,
            params: full.vehicle,
            settings: full.planner,
            job: None,
            found_over: None,
            last_status: None,
            abstraction_built: false,
            last_units: 0,
            energy_left_j: None,
            start_fix: Fix::FRESH,
            start_task: auvplan_core::world::Task::OUTSIDE,
        })
    }

    /// One slice of the search: `Ok(false)` while it goes on, `Ok(true)` when the plan
    /// is in the planner's plan buffer (`found_len` steps), the final status otherwise.
    fn slice(&mut self, budget: u32) -> Result<bool, PlannerStatus> {
        let Some(job) = self.job.as_mut() else {
            return Err(PlannerStatus::IterationLimit);
        };
        let bad =
            PlannerStatus::BadTables(auvplan_core::planner::TablesProblem::StartLabelNotInAlphabet);
        let rooted = job.rooted.as_ref().ok_or(bad)?;
        let env = WorldEnv {
            world: &self.world,
            params: &job.params,
            max_current_mps: job.settings.max_current_mps,
        };
        let (params, settings) = (&job.params, &job.settings);
        let mut build_units = 0u32;
        if let (false, MissionAut::Dfa(rerooted)) = (self.abstraction_built, rooted) {
            let storage = self.mem.planner.storage();
            let goal = match params.recovery_m {
                Some([x, y]) => Some(self.dec.region_at(x, y).ok_or(
                    PlannerStatus::InfeasibleStart(StartProblem::RecoveryOutsideRoadmap),
                )?),
                None => None,
            };
            let tasks = task_costs(&env, params);
            let b = job
                .build
                .get_or_insert_with(|| AbstractionBuild::new(goal, tasks));
            let before = b.units();
            let built = b.step(rerooted, &self.dec, storage.abstraction, budget)?;
            build_units = u32::try_from(b.units() - before).unwrap_or(u32::MAX);
            self.last_units = build_units;
            if built.is_none() {
                return Ok(false);
            }
            self.abstraction_built = true;
            job.build = None;
            if build_units >= budget {
                return Ok(false);
            }
        }
        // The search, with what the build left of this slice's budget.
        let budget = budget - build_units;
        let (storage, interner) = self.mem.planner.split();
        let aut = match rooted {
            MissionAut::Dfa(d) => Automaton::Single(d),
            MissionAut::Composite(c) => {
                // A new search's interner starts empty; a resumed one keeps its ids.
                let i = match job.held {
                    Some(_) => Interner::resume(interner),
                    None => Interner::new(interner),
                };
                Automaton::Composite(c, i.map_err(PlannerStatus::CapacityExhausted)?)
            }
        };
        let mut p = match &job.held {
            Some(held) => Planner::resume(&env, aut, &self.dec, params, settings, storage, held)?,
            None => Planner::new_reusing(&env, aut, &self.dec, params, settings, storage, true)?,
        };
        let status = p.step(budget.max(1));
        self.last_units = build_units.saturating_add(p.last_units());
        if !status.is_final() {
            job.held = Some(p.suspend());
            return Ok(false);
        }
        if status != PlannerStatus::Solved {
            return Err(status);
        }
        let found = p.plan().ok_or(status)?;
        self.mem.found_len = found.steps.len();
        self.found_over = job.rooted.take();
        Ok(true)
    }
}

/// The planner's plan buffer and the last search's interner over its tuples, as
/// that search left them (`None` when the storage holds no interner).
fn search_interner(o: &mut OwnedPlannerStorage) -> (&[PlanPoint], Option<Interner<'_>>) {
    let interner = Interner::resume(InternerStorage {
        tuples: &mut o.tuples,
        index: &mut o.tuple_index,
        len: &mut o.tuples_len,
    })
    .ok();
    (&o.steps, interner)
}

impl MissionPlanner for VehiclePlanner<'_, '_> {
    fn begin(
        &mut self,
        start: &VehicleState,
        dfa_before: AutState,
        attempt: u32,
        endurance_left_s: Option<f32>,
    ) {
        let mut params = self.params;
        params.start = *start;
        params.start_fix = self.start_fix;
        params.start_task = self.start_task;
        // The endurance left, counted from the mission's start (not this search's).
        params.endurance_s = endurance_left_s;
        // The energy left after what the vehicle used so far, all of it usable (the
        // reserve was taken off it): the search counts its energy from this start.
        if let (Some(left), Some(_)) = (self.energy_left_j, params.energy_wh) {
            params.energy_wh = left.map(|j| (j / 3600.0).max(f32::MIN_POSITIVE));
            params.reserve = 0.0;
        }
        let mut settings = self.settings;
        settings.seed = settings.seed.wrapping_add(u64::from(attempt));
        // The next slice writes the planner's plan buffer: a found plan not yet
        // spliced is given up.
        self.mem.found_len = 0;
        self.found_over = None;
        self.job = Some(Job {
            params,
            settings,
            rooted: self.aut.rooted(dfa_before),
            held: None,
            build: None,
        });
    }

    fn set_energy_left_j(&mut self, energy_left_j: Option<f32>) {
        self.energy_left_j = Some(energy_left_j);
    }

    fn set_start_fix(&mut self, fix: Fix) {
        self.start_fix = fix;
    }

    fn set_start_task(&mut self, task: auvplan_core::world::Task) {
        self.start_task = task;
    }

    fn failed_on_endurance(&self) -> bool {
        matches!(
            self.last_status,
            Some(PlannerStatus::EnduranceExceeded | PlannerStatus::EnergyExceeded)
        )
    }

    fn failed_on_start(&self) -> bool {
        self.last_status
            == Some(PlannerStatus::InfeasibleStart(
                auvplan_core::planner::StartProblem::Invalid,
            ))
    }

    fn step(&mut self, budget: u32) -> PlanProgress {
        let r = self.slice(budget);
        if r == Ok(false) {
            return PlanProgress::Working;
        }
        self.job = None;
        self.last_status = Some(r.err().unwrap_or(PlannerStatus::Solved));
        match r {
            Ok(_) => PlanProgress::Found,
            Err(_) => {
                self.mem.found_len = 0;
                PlanProgress::Failed
            }
        }
    }

    fn plan(&self) -> &[PlanPoint] {
        // The planner's buffer, as the core planner left it when it solved.
        self.mem
            .planner
            .steps
            .get(..self.mem.found_len)
            .unwrap_or(&[])
    }

    fn followed(&self) -> &[PlanPoint] {
        self.mem.plan.get(..self.mem.plan_len).unwrap_or(&[])
    }

    fn adopt(&mut self) {
        let m = &mut *self.mem;
        let (steps, interner) = search_interner(&mut m.planner);
        // A composite's tuples, read from the search's interner while it holds them.
        let interner = match &self.found_over {
            Some(MissionAut::Composite(_)) => interner,
            _ => None,
        };
        let mut len = 0;
        for (d, s) in m.plan.iter_mut().zip(steps.iter().take(m.found_len)) {
            *d = *s;
            if let (Some(i), Some(z)) = (&interner, m.plan_states.get_mut(len)) {
                *z = i.tuple(s.dfa_state).map_or(AutState::MAX, |t| t.0);
            }
            len += 1;
        }
        m.plan_len = len;
        m.found_len = 0;
    }

    fn found(&mut self) -> (&[PlanPoint], Option<Automaton<'_>>) {
        let (steps, interner) = search_interner(&mut self.mem.planner);
        let plan = steps.get(..self.mem.found_len).unwrap_or(&[]);
        let aut = match &self.found_over {
            Some(MissionAut::Dfa(d)) => Some(Automaton::Single(d)),
            Some(MissionAut::Composite(c)) => interner.map(|i| Automaton::Composite(c, i)),
            None => None,
        };
        (plan, aut)
    }

    fn followed_state(&self, k: usize) -> Option<AutState> {
        if k >= self.mem.plan_len {
            return None;
        }
        match self.aut {
            MissionAut::Dfa(_) => self.mem.plan.get(k).map(|p| AutState::from(p.dfa_state)),
            MissionAut::Composite(_) => self.mem.plan_states.get(k).copied(),
        }
    }

    fn last_units(&self) -> u32 {
        self.last_units
    }
}
