//! The core planner on the vehicle: its storage allocated once at the core's
//! capacities, and the [`MissionPlanner`] the main loop drives.
//!
//! Re-planning mid-mission must start from the DFA state the vehicle is in, while the
//! core planner starts from the DFA's initial state and the label at its start. So the
//! planner gets the mission's DFA view re-rooted at the state before the current label
//! (`Dfa::with_initial`: the same table, another initial state, no copy); state ids are
//! unchanged, so the plan's DFA states are the ones the firmware tracks. The
//! abstraction and heuristic the first search builds are reused by every re-plan of the
//! mission (`Planner::new_reusing`): they do not depend on the start. A search runs to
//! its end inside one call (bounded by the tables' `max_iterations`), since the planner
//! borrows storage that lives in this struct.

use auvplan_core::capacity::{
    MAX_ABSTRACT_STATES, MAX_CLASSES, MAX_DFA_TRANSITIONS, MAX_PLAN_SEGMENTS, MAX_PLAN_STEPS,
    MAX_REGIONS, MAX_TREE_VERTICES,
};
use auvplan_core::decomposition::Decomposition;
use auvplan_core::dfa::{Dfa, StateId};
use auvplan_core::planner::{
    AbstractionStorage, Class, PlanStep, PlanStorage, Planner, PlannerSettings, PlannerStatus,
    PlannerStorage, Segment, Vertex, world_env::WorldEnv,
};
use auvplan_core::vehicle::{VehicleParams, VehicleState};
use auvplan_core::world::World;

use crate::firmware::{Mission, MissionPlanner, PlanProgress};
use crate::follow::PlanPoint;

/// Every buffer the planner and the follower use, allocated once at start.
#[derive(Debug)]
pub struct PlannerMemory {
    h: Box<[f32]>,
    slot: Box<[u32]>,
    heap: Box<[u32]>,
    region_letter: Box<[u16]>,
    pred_start: Box<[u32]>,
    pred: Box<[u16]>,
    vertices: Box<[Vertex]>,
    classes: Box<[Class]>,
    steps: Box<[PlanStep]>,
    segments: Box<[Segment]>,
    scratch: Box<[Segment]>,
    plan: Box<[PlanPoint]>,
    plan_len: usize,
}

fn boxed<T: Clone>(v: T, n: usize) -> Box<[T]> {
    vec![v; n].into_boxed_slice()
}

impl PlannerMemory {
    pub fn new() -> Self {
        PlannerMemory {
            h: boxed(0.0, MAX_ABSTRACT_STATES),
            slot: boxed(0, MAX_ABSTRACT_STATES),
            heap: boxed(0, MAX_ABSTRACT_STATES),
            region_letter: boxed(0, MAX_REGIONS),
            pred_start: boxed(0, MAX_DFA_TRANSITIONS + 1),
            pred: boxed(0, MAX_DFA_TRANSITIONS),
            vertices: boxed(Vertex::default(), MAX_TREE_VERTICES),
            classes: boxed(Class::default(), MAX_CLASSES),
            steps: boxed(PlanStep::default(), MAX_PLAN_STEPS),
            segments: boxed(Segment::default(), MAX_PLAN_SEGMENTS),
            scratch: boxed(Segment::default(), MAX_PLAN_SEGMENTS),
            plan: boxed(PlanPoint::default(), MAX_PLAN_STEPS),
            plan_len: 0,
        }
    }

    /// (what, capacity, bytes) of every buffer, for the memory budget.
    pub fn budget(&self) -> Vec<(&'static str, usize, usize)> {
        fn row<T>(name: &'static str, b: &[T]) -> (&'static str, usize, usize) {
            (name, b.len(), std::mem::size_of_val(b))
        }
        vec![
            row("abstraction h (MAX_ABSTRACT_STATES)", &self.h),
            row("abstraction slot (MAX_ABSTRACT_STATES)", &self.slot),
            row("abstraction heap (MAX_ABSTRACT_STATES)", &self.heap),
            row("region letters (MAX_REGIONS)", &self.region_letter),
            row(
                "DFA predecessor offsets (MAX_DFA_TRANSITIONS+1)",
                &self.pred_start,
            ),
            row("DFA predecessors (MAX_DFA_TRANSITIONS)", &self.pred),
            row("tree vertices (MAX_TREE_VERTICES)", &self.vertices),
            row("tree classes (MAX_CLASSES)", &self.classes),
            row("plan steps (MAX_PLAN_STEPS)", &self.steps),
            row("plan segments (MAX_PLAN_SEGMENTS)", &self.segments),
            row("plan scratch (MAX_PLAN_SEGMENTS)", &self.scratch),
            row("followed plan (MAX_PLAN_STEPS)", &self.plan),
        ]
    }

    pub fn bytes(&self) -> usize {
        self.budget().iter().map(|r| r.2).sum()
    }
}

impl Default for PlannerMemory {
    fn default() -> Self {
        Self::new()
    }
}

/// One mission's planner.
#[derive(Debug)]
pub struct VehiclePlanner<'m, 't> {
    mem: &'m mut PlannerMemory,
    dfa: Dfa<'t>,
    world: World<'t>,
    dec: Decomposition<'t>,
    params: VehicleParams,
    settings: PlannerSettings,
    start: Option<(VehicleState, StateId, u32, Option<f32>)>,
    /// The last search's final status.
    pub last_status: Option<PlannerStatus>,
    /// A search of this mission built the abstraction into the storage: re-plans reuse
    /// it (it does not depend on the start or the DFA's initial state).
    abstraction_built: bool,
}

impl<'m, 't> VehiclePlanner<'m, 't> {
    /// `None` when the tables lack a section the planner needs.
    pub fn new(mem: &'m mut PlannerMemory, mission: &Mission<'t>) -> Option<Self> {
        let full = mission.full?;
        Some(VehiclePlanner {
            mem,
            dfa: mission.tables.dfa,
            world: full.world,
            dec: full.decomposition,
            params: full.vehicle,
            settings: full.planner,
            start: None,
            last_status: None,
            abstraction_built: false,
        })
    }

    fn search(&mut self, budget: u32) -> Result<(), PlannerStatus> {
        let Some((start, before, attempt, endurance_s)) = self.start.take() else {
            return Err(PlannerStatus::IterationLimit);
        };
        let bad =
            PlannerStatus::BadTables(auvplan_core::planner::TablesProblem::StartLabelNotInAlphabet);
        let PlannerMemory {
            h,
            slot,
            heap,
            region_letter,
            pred_start,
            pred,
            vertices,
            classes,
            steps,
            segments,
            scratch,
            plan,
            plan_len,
        } = &mut *self.mem;
        let rerooted = self.dfa.with_initial(before).ok_or(bad)?;
        let mut params = self.params;
        params.start = start;
        // The endurance left, counted from the mission's start (not this search's).
        params.endurance_s = endurance_s;
        let mut settings = self.settings;
        settings.seed = settings.seed.wrapping_add(u64::from(attempt));
        let env = WorldEnv {
            world: &self.world,
            params: &params,
            max_current_mps: settings.max_current_mps,
        };
        let storage = PlannerStorage {
            abstraction: AbstractionStorage {
                h,
                slot,
                heap,
                region_letter,
                pred_start,
                pred,
            },
            vertices,
            classes,
            plan: PlanStorage {
                steps,
                segments,
                scratch,
            },
            // The class guide only: lead-following tables report a capacity error.
            lead: &mut [],
        };
        let reuse = self.abstraction_built;
        let mut p = Planner::new_reusing(
            &env, &rerooted, &self.dec, &params, &settings, storage, reuse,
        )?;
        self.abstraction_built = true;
        let status = loop {
            let s = p.step(budget.max(1));
            if s.is_final() {
                break s;
            }
        };
        if status != PlannerStatus::Solved {
            return Err(status);
        }
        let found = p.plan().ok_or(status)?;
        let mut len = 0;
        for (d, s) in plan.iter_mut().zip(found.steps) {
            *d = *s;
            len += 1;
        }
        *plan_len = len;
        Ok(())
    }
}

impl MissionPlanner for VehiclePlanner<'_, '_> {
    fn begin(
        &mut self,
        start: &VehicleState,
        dfa_before: StateId,
        attempt: u32,
        endurance_left_s: Option<f32>,
    ) {
        self.start = Some((*start, dfa_before, attempt, endurance_left_s));
    }

    fn failed_on_endurance(&self) -> bool {
        self.last_status == Some(PlannerStatus::EnduranceExceeded)
    }

    fn step(&mut self, budget: u32) -> PlanProgress {
        let r = self.search(budget);
        self.last_status = Some(r.err().unwrap_or(PlannerStatus::Solved));
        match r {
            Ok(()) => PlanProgress::Found,
            Err(_) => {
                self.mem.plan_len = 0;
                PlanProgress::Failed
            }
        }
    }

    fn plan(&self) -> &[PlanPoint] {
        self.mem.plan.get(..self.mem.plan_len).unwrap_or(&[])
    }
}
