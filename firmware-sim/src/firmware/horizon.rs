//! The commit horizon of a re-plan made while moving: the vehicle keeps flying the plan
//! it has, so the new search starts where the vehicle model, following that plan from
//! the navigated state, puts it a horizon ahead. The new plan is spliced in there.

use super::*;

/// Where a re-plan's search starts: the state predicted at the commit point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Prediction {
    /// The predicted state at the commit point (the new plan's first state).
    pub state: VehicleState,
    /// The DFA state before the label at `state` (what the search is rooted at).
    pub dfa_before: StateId,
    /// Vehicle-model steps simulated.
    pub steps: usize,
}

/// Runs the vehicle model along `plan` from `nav` (the follower's set-points, clamped
/// to the helm limits, through the world's currents) for `horizon_s`, from the plan
/// index `from_index` and the DFA state `dfa_state` the vehicle is in. `None` when the
/// old plan is not safe that far: it runs out, a state or segment is invalid, or the
/// DFA dies on the predicted labels.
pub fn predict<M: MissionModel + ?Sized>(
    mission: &M,
    plan: &[PlanPoint],
    from_index: usize,
    nav: &VehicleState,
    dfa_state: StateId,
    horizon_s: f32,
    follow_settings: &FollowSettings,
) -> Option<Prediction> {
    let env = mission.env()?;
    let dfa = &mission.tables().dfa;
    let dt_s = env.params.dt_s;
    if !(dt_s > 0.0 && horizon_s.is_finite() && horizon_s > 0.0) {
        return None;
    }
    let n = libm::ceilf(horizon_s / dt_s) as usize;
    let limits = mission.helm_limits().unwrap_or(HelmLimits::ANY);
    let mut s = *nav;
    let mut band = env.in_band(&s);
    let mut z = dfa_state;
    let mut before = dfa_state;
    let mut index = from_index;
    for _ in 0..n {
        let f = follow(plan, index, &s, follow_settings)?;
        if f.at_end {
            return None;
        }
        index = f.index;
        let helm = limits.clamp(&f.helm, &f.helm);
        let next = env.propagate(&s, &helm);
        let was = band;
        band = band || env.in_band(&next);
        if !env.valid(&next, band) || !env.segment_valid(&s, &next, was) {
            return None;
        }
        before = z;
        z = dfa.step(z, env.step_label(Some(&s), &next)).ok()?;
        if dfa.is_dead(z) {
            return None;
        }
        s = next;
    }
    Some(Prediction {
        state: s,
        dfa_before: before,
        steps: n,
    })
}
