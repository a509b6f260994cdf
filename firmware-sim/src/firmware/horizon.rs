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
    pub dfa_before: AutState,
    /// Vehicle-model steps simulated.
    pub steps: usize,
    /// The fix accounting at `state`.
    pub fix: Fix,
    /// The task accounting at `state` (its label read).
    pub task: Task,
}

/// Runs the vehicle model along `plan` from `nav` (the follower's set-points, clamped
/// to the helm limits, through the world's currents) for `horizon_s`, from the plan
/// index `from_index`, the DFA state `dfa_state` the vehicle is in and its fix
/// accounting `fix`. `None` when the old plan is not safe that far: it runs out, a
/// state or segment is invalid, the DFA dies on the predicted labels, or the time under
/// water passes `surface_every`. Steps the plan commands to the surface are held to
/// the ascent rule and leave the band, as the planner's surfacings are.
#[allow(clippy::too_many_arguments)]
pub fn predict<M: MissionModel + ?Sized>(
    mission: &M,
    plan: &[PlanPoint],
    from_index: usize,
    nav: &VehicleState,
    dfa_state: AutState,
    fix: Fix,
    task: Task,
    horizon_s: f32,
    follow_settings: &FollowSettings,
) -> Option<Prediction> {
    let env = mission.env()?;
    let dfa = mission.automaton();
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
    let mut fix = fix;
    let mut task = task;
    let surfacing = env.params.surfacing;
    for _ in 0..n {
        let f = follow(plan, index, &s, follow_settings)?;
        if f.at_end {
            return None;
        }
        index = f.index;
        let helm = limits.clamp(&f.helm, &f.helm);
        let next = env.propagate(&s, &helm);
        if surfacing.every_s.is_some() && helm.depth_m <= 0.0 {
            // A surfacing's step: the ascent rule, out of the band (as the planner).
            band = false;
            if !env.ascent_valid(&s, &next) {
                return None;
            }
        } else {
            let was = band;
            band = band || env.in_band(&next);
            if !env.valid(&next, band) || !env.segment_valid(&s, &next, was) {
                return None;
            }
        }
        fix = fix.after(env.params, &next);
        if surfacing.every_s.is_some_and(|e| fix.underwater_s > e) {
            return None;
        }
        let drift_m = fix.drift_m(env.params);
        if drift_m > 0.0 && !env.clear_by(&s, &next, env.params.obstacle_margin_m() + drift_m) {
            return None;
        }
        before = z;
        let (d, label) = task.after(
            env.world,
            [next.x_m, next.y_m],
            next.t_s,
            env.step_label_drift(Some(&s), &next, drift_m),
        );
        task = d;
        z = dfa.step(z, label)?;
        if dfa.is_dead(z) {
            return None;
        }
        s = next;
    }
    Some(Prediction {
        state: s,
        dfa_before: before,
        steps: n,
        fix,
        task,
    })
}
