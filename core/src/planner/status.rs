//! What a search ends with: [`PlannerStatus`], its reasons and [`Stats`].

use super::{Capacity, SimError, VerifyError};
use crate::decomposition::RegionId;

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
    /// The prior work's lead (`guide = GUIDE_LEAD`) needs the single DFA; a composite
    /// automaton is planned with the class guide.
    LeadNeedsSingleDfa,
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
    /// No plan within the vehicle's energy budget (`energy_wh` less its reserve) was
    /// found (or none can exist).
    EnergyExceeded,
    /// No plan meeting the deadlines (areas' and recovery's `by`) was found (or none
    /// can exist).
    DeadlineMissed,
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
    /// Visit moves tried ([`super::visit_moves`]), and kept (they count as
    /// improvements too).
    pub visit_moves: u32,
    pub visit_moves_kept: u32,
    /// Extensions cut short by the endurance.
    pub endurance_cuts: u32,
    /// Extensions cut short by the energy budget.
    pub energy_cuts: u32,
    /// Extensions cut short by a deadline (an area's `by`, the recovery's `by`).
    pub deadline_cuts: u32,
    pub vertices: u32,
    pub classes: u32,
}
