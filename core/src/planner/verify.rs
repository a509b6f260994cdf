//! The plan verifier: re-simulates a plan's helm schedule from its start state with the
//! vehicle model and the world, independently of the steering that produced it, and
//! checks every step: the state matches, it is valid (bounds, altitude band with the
//! launch dive, obstacles, the segment between steps), its label and DFA state are
//! right, the endurance holds, and the plan ends accepting (at the recovery point when
//! there is one, otherwise at the first accepting state).

use crate::dfa::{Dfa, StateId};
use crate::vehicle::{VehicleParams, VehicleState};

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
pub fn verify<E: Env + ?Sized>(
    env: &E,
    dfa: &Dfa<'_>,
    params: &VehicleParams,
    start: &VehicleState,
    steps: &[PlanStep],
    recovery_radius_m: f32,
) -> Result<(), VerifyError> {
    let fail = |step: usize, kind| {
        Err(VerifyError {
            step: step as u32,
            kind,
        })
    };
    let Some(first) = steps.first() else {
        return fail(0, VerifyErrorKind::Empty);
    };
    if first.state != *start {
        return fail(0, VerifyErrorKind::WrongStart);
    }
    let mut band = env.in_band(start);
    if !env.valid(start, band) {
        return fail(0, VerifyErrorKind::Invalid);
    }
    let mut z: StateId = dfa.initial();
    let last = steps.len() - 1;
    for (k, p) in steps.iter().enumerate() {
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
            let was = band;
            band = band || env.in_band(&p.state);
            if !env.valid(&p.state, band) || !env.segment_valid(&prev.state, &p.state, was) {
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
        let label = env.step_label(prev, &p.state);
        if label != p.label {
            return fail(k, VerifyErrorKind::WrongLabel);
        }
        let Some(l) = dfa.letter_index(label) else {
            return fail(k, VerifyErrorKind::UnknownLetter);
        };
        z = match dfa.step_letter(z, l) {
            Some(z) => z,
            None => return fail(k, VerifyErrorKind::WrongDfaState),
        };
        if z != p.dfa_state {
            return fail(k, VerifyErrorKind::WrongDfaState);
        }
        if params.recovery_m.is_none() && k < last && dfa.is_accepting(z) {
            return fail(k, VerifyErrorKind::AcceptedEarly);
        }
        if let Some(e) = params.endurance_s
            && p.state.t_s - start.t_s > e
        {
            return fail(k, VerifyErrorKind::Endurance);
        }
    }
    if !dfa.is_accepting(z) {
        return fail(last, VerifyErrorKind::NotAccepting);
    }
    if let Some([rx, ry]) = params.recovery_m {
        let s = steps.get(last).map(|p| p.state).unwrap_or(*start);
        let (dx, dy) = (s.x_m - rx, s.y_m - ry);
        if dx * dx + dy * dy > recovery_radius_m * recovery_radius_m {
            return fail(last, VerifyErrorKind::MissedRecovery);
        }
    }
    Ok(())
}
