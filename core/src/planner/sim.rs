//! Stepping the vehicle model through the world and the DFA: [`Sim`], its
//! [`Cursor`], and [`Ctx`], the planner's view that implements it.

use core::cell::Cell;

use crate::automaton::{Automaton, AutomatonFail};
use crate::dfa::{Label, StateId};
use crate::vehicle::{Fix, Helm, VehicleParams, VehicleState};
use crate::world::Task;

use super::{Env, PlannerSettings, steer};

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
    /// The time under water since the last fix would pass `surface_every`.
    FixOverdue,
    /// The composite automaton's interner is full ([`crate::automaton`]).
    TuplesFull,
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
    /// The GPS-fix accounting at `state`.
    pub fix: Fix,
    /// The task accounting at `state`.
    pub task: Task,
}

/// Stepping a cursor: what plan extraction and shortcutting need.
pub trait Sim {
    /// Steers toward `target` for one step; returns the helm used. `surface` flies
    /// a step of a surfacing: the depth set-point is the surface (exactly 0, which
    /// marks the step for the verifier) and the step is held to the ascent rule
    /// ([`Env::ascent_valid`]) instead of the band; the dive after it follows the
    /// launch-dive rule.
    fn advance(
        &self,
        c: &mut Cursor,
        target: [f32; 2],
        speed_mps: f32,
        surface: bool,
    ) -> Result<Helm, StepFail>;
    fn is_goal(&self, c: &Cursor) -> bool;
    fn reached(&self, c: &Cursor, target: [f32; 2]) -> bool;
    fn cursor(
        &self,
        state: VehicleState,
        z: StateId,
        band_reached: bool,
        label: Label,
        fix: Fix,
        task: Task,
    ) -> Cursor;
    fn fast_speed(&self) -> f32;
    /// The vehicle (its power model prices the steps).
    fn params(&self) -> &VehicleParams;
    /// Whether the objective is energy (else time).
    fn by_energy(&self) -> bool;
}

/// The planner's view of world, DFA, vehicle and settings.
#[derive(Debug, Clone, Copy)]
pub struct Ctx<'a, E: Env + ?Sized> {
    pub env: &'a E,
    pub aut: Automaton<'a>,
    pub params: &'a VehicleParams,
    pub settings: &'a PlannerSettings,
}

impl<E: Env + ?Sized> Sim for Ctx<'_, E> {
    #[inline]
    fn advance(
        &self,
        c: &mut Cursor,
        target: [f32; 2],
        speed_mps: f32,
        surface: bool,
    ) -> Result<Helm, StepFail> {
        if c.area_for != target || c.area_label != c.label {
            c.area_depths_m = self.env.area_depth_range_m(target[0], target[1], c.label);
            c.area_for = target;
            c.area_label = c.label;
        }
        // One lookup serves the steering and the step: both read the current at the state.
        let s = &c.state;
        let current = self.env.current_mps(s.x_m, s.y_m, s.depth_m, s.t_s);
        let mut helm = steer::steer(
            self.env,
            &c.state,
            target,
            speed_mps,
            self.settings.depth_lookahead_s,
            c.area_depths_m,
            current,
        );
        if surface {
            helm.depth_m = 0.0;
        }
        let next = self.env.propagate_in(&c.state, &helm, current);
        if let Some(e) = self.params.endurance_s
            && next.t_s - self.params.start.t_s > e
        {
            return Err(StepFail::Endurance);
        }
        let band = if surface {
            // The ascent rule: never deeper, the seafloor and obstacle clearances kept.
            if !self.env.ascent_valid(&c.state, &next) {
                return Err(StepFail::Invalid);
            }
            false
        } else {
            self.env
                .segment_step(&c.state, &next, c.band_reached)
                .ok_or(StepFail::Invalid)?
        };
        let fix = c.fix.after(self.params, &next);
        let surfacing = &self.params.surfacing;
        if surfacing.every_s.is_some_and(|e| fix.underwater_s > e) {
            return Err(StepFail::FixOverdue);
        }
        let drift_m = fix.drift_m(self.params);
        let label = if drift_m > 0.0 {
            let margin_m = self.params.obstacle_margin_m() + drift_m;
            if !self.env.clear_by(&c.state, &next, margin_m) {
                return Err(StepFail::Invalid);
            }
            self.env.step_label_drift(Some(&c.state), &next, drift_m)
        } else {
            self.env.step_label(Some(&c.state), &next)
        };
        let (task, label) = super::env::task_step(self.env, c.task, &next, label);
        let letter = if label == c.label {
            c.letter
        } else {
            self.aut.letter_of(label).ok_or(StepFail::UnknownLetter)?
        };
        let z = self.aut.step(c.z, label, letter).map_err(|e| match e {
            AutomatonFail::UnknownLetter => StepFail::UnknownLetter,
            AutomatonFail::Full => StepFail::TuplesFull,
        })?;
        if self.aut.is_dead(z) {
            return Err(StepFail::Dead);
        }
        *c = Cursor {
            state: next,
            z,
            band_reached: band,
            label,
            letter,
            fix,
            task,
            ..*c
        };
        Ok(helm)
    }

    #[inline]
    fn is_goal(&self, c: &Cursor) -> bool {
        self.aut.is_accepting(c.z)
            && self.params.recovery_m.is_none_or(|p| self.reached(c, p))
            && c.fix.can_surface_in_time(self.params, c.state.depth_m)
            && self.params.recovery_by_s.is_none_or(|by| c.state.t_s <= by)
    }

    #[inline]
    fn reached(&self, c: &Cursor, target: [f32; 2]) -> bool {
        let dx = c.state.x_m - target[0];
        let dy = c.state.y_m - target[1];
        let r = self.settings.reach_radius_m;
        dx * dx + dy * dy <= r * r
    }

    fn cursor(
        &self,
        state: VehicleState,
        z: StateId,
        band_reached: bool,
        label: Label,
        fix: Fix,
        task: Task,
    ) -> Cursor {
        Cursor {
            fix,
            task,
            state,
            z,
            band_reached,
            label,
            letter: self.aut.letter_of(label).unwrap_or(0),
            area_for: [f32::NAN; 2],
            area_label: 0,
            area_depths_m: None,
        }
    }

    fn fast_speed(&self) -> f32 {
        self.params.max_speed_mps
    }

    fn params(&self) -> &VehicleParams {
        self.params
    }

    fn by_energy(&self) -> bool {
        self.settings.objective == super::OBJECTIVE_ENERGY
    }
}

/// A [`Sim`] that counts the steps it simulates: the planner's measure of the work an
/// improvement attempt did.
pub(crate) struct Counting<'s, S: Sim + ?Sized> {
    pub sim: &'s S,
    pub steps: Cell<u32>,
}

impl<S: Sim + ?Sized> Sim for Counting<'_, S> {
    #[inline]
    fn advance(
        &self,
        c: &mut Cursor,
        target: [f32; 2],
        speed_mps: f32,
        surface: bool,
    ) -> Result<Helm, StepFail> {
        self.steps.set(self.steps.get().saturating_add(1));
        self.sim.advance(c, target, speed_mps, surface)
    }
    fn is_goal(&self, c: &Cursor) -> bool {
        self.sim.is_goal(c)
    }
    fn reached(&self, c: &Cursor, target: [f32; 2]) -> bool {
        self.sim.reached(c, target)
    }
    fn cursor(
        &self,
        state: VehicleState,
        z: StateId,
        band_reached: bool,
        label: Label,
        fix: Fix,
        task: Task,
    ) -> Cursor {
        self.sim.cursor(state, z, band_reached, label, fix, task)
    }
    fn fast_speed(&self) -> f32 {
        self.sim.fast_speed()
    }
    fn params(&self) -> &VehicleParams {
        self.sim.params()
    }
    fn by_energy(&self) -> bool {
        self.sim.by_energy()
    }
}
