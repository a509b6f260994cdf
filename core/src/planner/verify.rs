//! The plan verifier: re-simulates a plan's helm schedule from its start state with the
//! vehicle model and the world, independently of the steering that produced it, and
//! checks every step: the state matches, it is valid (bounds, altitude band with the
//! launch dive, obstacles, the segment between steps), its label and DFA state are
//! right, the endurance holds, and the plan ends accepting (at the recovery point when
//! there is one, otherwise at the first accepting state). With periodic surfacing it
//! counts the time under water between fixes from the states ([`Fix`]) and holds it to
//! `surface_every`, the end included (the final ascent must fit); with drift, it keeps
//! the grown navigation margin from obstacles and keep-outs and in visits.

use crate::automaton::Automaton;
use crate::dfa::StateId;
use crate::vehicle::{Fix, VehicleParams, VehicleState};
use crate::world::Task;

use super::Env;
use super::plan::PlanStep;

/// What a plan got wrong, and at which step.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum VerifyErrorKind {
    Empty,
    /// The first state is not the mission's start.
    WrongStart,
    /// Re-simulating the helm from the previous state gives a different state.
    StateMismatch,
    /// Times are not the previous time plus `dt`.
    WrongTime,
    /// The state or the segment into it is invalid.
    Invalid,
    /// The stored label differs from the world's.
    WrongLabel,
    /// The label is not a letter of the DFA.
    UnknownLetter,
    /// The stored DFA state differs from the re-computed one.
    WrongDfaState,
    /// The band-reached flag is wrong.
    WrongBandFlag,
    /// An accepting state before the end of a plan without a recovery point.
    AcceptedEarly,
    /// The last DFA state is not accepting.
    NotAccepting,
    /// The plan does not end at the recovery point.
    MissedRecovery,
    /// The plan lasts longer than the endurance.
    Endurance,
    /// The plan uses more energy than the budget (`energy_wh` less its reserve).
    Energy,
    /// The time under water since the last fix passes `surface_every` (at the end:
    /// no ascent from the last state fits in it).
    FixOverdue,
    /// The plan reaches the recovery point after `recovery_by_s`.
    RecoveryLate,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct VerifyError {
    pub step: u32,
    pub kind: VerifyErrorKind,
}

/// Relative + absolute tolerance of the state comparison; re-simulation is the same
/// arithmetic, so this only absorbs a differently-ordered float evaluation.
const TOL: f32 = 1.0e-3;

fn close(a: f32, b: f32) -> bool {
    (a - b).abs() <= TOL * (1.0 + a.abs().max(b.abs()))
}

fn same_state(a: &VehicleState, b: &VehicleState) -> bool {
    close(a.x_m, b.x_m)
        && close(a.y_m, b.y_m)
        && close(a.depth_m, b.depth_m)
        && close(a.heading_rad, b.heading_rad)
        && close(a.speed_mps, b.speed_mps)
        && close(a.t_s, b.t_s)
}

/// Verifies `steps` as a plan from `start`. `recovery_radius_m` is how close the last
/// state must be to the recovery point.
pub fn verify<'d, E: Env + ?Sized>(
    env: &E,
    aut: impl Into<Automaton<'d>>,
    params: &VehicleParams,
    start: &VehicleState,
    steps: &[PlanStep],
    recovery_radius_m: f32,
) -> Result<(), VerifyError> {
    let mut v = Verifier::new();
    let done = v.step(
        env,
        aut,
        params,
        start,
        steps,
        recovery_radius_m,
        usize::MAX,
    )?;
    if done {
        Ok(())
    } else {
        Err(VerifyError {
            step: v.next as u32,
            kind: VerifyErrorKind::Empty,
        })
    }
}

/// [`verify`] in slices: each [`Verifier::step`] checks at most a number of plan steps
/// and the next call goes on from there, so a caller with a deadline (the firmware's
/// gate) never re-simulates a whole plan in one cycle. Every call must get the same
/// inputs; its state between calls is a few scalars.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Verifier {
    /// The next plan step to check.
    next: usize,
    band: bool,
    z: StateId,
    /// Energy of the steps checked so far, J (the power model over their speeds).
    energy_j: f32,
    /// The fix accounting at the last step checked.
    fix: Fix,
    /// The task accounting at the last step checked.
    task: Task,
}

impl Verifier {
    pub fn new() -> Self {
        Verifier::default()
    }

    /// Plan steps checked so far.
    pub fn checked(&self) -> usize {
        self.next
    }

    /// Checks up to `max_steps` more steps (at least one): `Ok(true)` once the whole
    /// plan verified, `Ok(false)` while steps remain.
    #[allow(clippy::too_many_arguments)]
    pub fn step<'d, E: Env + ?Sized>(
        &mut self,
        env: &E,
        aut: impl Into<Automaton<'d>>,
        params: &VehicleParams,
        start: &VehicleState,
        steps: &[PlanStep],
        recovery_radius_m: f32,
        max_steps: usize,
    ) -> Result<bool, VerifyError> {
        let aut: Automaton<'d> = aut.into();
        let fail = |step: usize, kind| {
            Err(VerifyError {
                step: step as u32,
                kind,
            })
        };
        let Some(first) = steps.first() else {
            return fail(0, VerifyErrorKind::Empty);
        };
        if self.next == 0 {
            self.energy_j = 0.0;
            self.fix = params.start_fix;
            self.task = params.start_task;
            if first.state != *start {
                return fail(0, VerifyErrorKind::WrongStart);
            }
            self.band = env.in_band(start);
            if !env.valid(start, self.band) {
                return fail(0, VerifyErrorKind::Invalid);
            }
            self.z = match aut.initial() {
                Ok(z) => z,
                Err(_) => return fail(0, VerifyErrorKind::WrongDfaState),
            };
        }
        let last = steps.len() - 1;
        let end = steps.len().min(self.next.saturating_add(max_steps.max(1)));
        let mut band = self.band;
        let mut z = self.z;
        let mut energy_j = self.energy_j;
        let mut fix = self.fix;
        let mut task = self.task;
        let budget_j = params.energy_budget_j();
        let surfacing = params.surfacing;
        for k in self.next..end {
            let Some(p) = steps.get(k) else {
                return fail(k, VerifyErrorKind::Empty);
            };
            if k > 0 {
                let Some(prev) = steps.get(k - 1) else {
                    return fail(k, VerifyErrorKind::Empty);
                };
                let s = env.propagate(&prev.state, &prev.helm);
                if !same_state(&s, &p.state) {
                    return fail(k, VerifyErrorKind::StateMismatch);
                }
                if !close(p.state.t_s, prev.state.t_s + params.dt_s) {
                    return fail(k, VerifyErrorKind::WrongTime);
                }
                energy_j += params.step_energy_j(prev.state.speed_mps, p.state.speed_mps);
                if budget_j.is_some_and(|b| energy_j > b) {
                    return fail(k, VerifyErrorKind::Energy);
                }
                // A step commanded to the surface (set-point 0) under periodic surfacing
                // is a surfacing's: held to the ascent rule, it leaves the band, which
                // binds again once the dive after it reaches the band.
                if surfacing.every_s.is_some() && prev.helm.depth_m <= 0.0 {
                    band = false;
                    if !env.ascent_valid(&prev.state, &p.state) {
                        return fail(k, VerifyErrorKind::Invalid);
                    }
                } else {
                    let was = band;
                    band = band || env.in_band(&p.state);
                    if !env.valid(&p.state, band) || !env.segment_valid(&prev.state, &p.state, was)
                    {
                        return fail(k, VerifyErrorKind::Invalid);
                    }
                }
                fix = fix.after(params, &p.state);
                if surfacing.every_s.is_some_and(|e| fix.underwater_s > e) {
                    return fail(k, VerifyErrorKind::FixOverdue);
                }
                let drift_m = fix.drift_m(params);
                if drift_m > 0.0
                    && !env.clear_by(&prev.state, &p.state, params.obstacle_margin_m() + drift_m)
                {
                    return fail(k, VerifyErrorKind::Invalid);
                }
            }
            if p.band_reached != band {
                return fail(k, VerifyErrorKind::WrongBandFlag);
            }
            let prev = k
                .checked_sub(1)
                .and_then(|j| steps.get(j))
                .map(|q| &q.state);
            let drift_m = fix.drift_m(params);
            let label = if prev.is_none() {
                super::env::start_label(env, params, &p.state)
            } else if drift_m > 0.0 {
                env.step_label_drift(prev, &p.state, drift_m)
            } else {
                env.step_label(prev, &p.state)
            };
            // The task accounting reads the step label; the plan's first step reads
            // the accounting it starts with.
            let label = if prev.is_none() {
                label
            } else {
                let (d, l) = super::env::task_step(env, task, &p.state, label);
                task = d;
                l
            };
            if label != p.label {
                return fail(k, VerifyErrorKind::WrongLabel);
            }
            let Some(l) = aut.letter_of(label) else {
                return fail(k, VerifyErrorKind::UnknownLetter);
            };
            z = match aut.step(z, label, l) {
                Ok(z) => z,
                Err(_) => return fail(k, VerifyErrorKind::WrongDfaState),
            };
            if z != p.dfa_state {
                return fail(k, VerifyErrorKind::WrongDfaState);
            }
            if params.recovery_m.is_none() && k < last && aut.is_accepting(z) {
                return fail(k, VerifyErrorKind::AcceptedEarly);
            }
            if let Some(e) = params.endurance_s
                && p.state.t_s - start.t_s > e
            {
                return fail(k, VerifyErrorKind::Endurance);
            }
        }
        (
            self.next,
            self.band,
            self.z,
            self.energy_j,
            self.fix,
            self.task,
        ) = (end, band, z, energy_j, fix, task);
        if end < steps.len() {
            return Ok(false);
        }
        if !aut.is_accepting(z) {
            return fail(last, VerifyErrorKind::NotAccepting);
        }
        let depth_m = steps.get(last).map_or(start.depth_m, |p| p.state.depth_m);
        if !fix.can_surface_in_time(params, depth_m) {
            return fail(last, VerifyErrorKind::FixOverdue);
        }
        if let Some([rx, ry]) = params.recovery_m {
            let s = steps.get(last).map(|p| p.state).unwrap_or(*start);
            let (dx, dy) = (s.x_m - rx, s.y_m - ry);
            if dx * dx + dy * dy > recovery_radius_m * recovery_radius_m {
                return fail(last, VerifyErrorKind::MissedRecovery);
            }
            if let Some(by) = params.recovery_by_s
                && (s.t_s > by || s.t_s.is_nan())
            {
                return fail(last, VerifyErrorKind::RecoveryLate);
            }
        }
        Ok(true)
    }
}
