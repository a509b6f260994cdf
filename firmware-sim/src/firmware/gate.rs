//! The plan gate: the helm limits every set-point is clamped to, and the checks a
//! plan passes before the firmware follows it, whatever planner produced it.

use super::*;

/// The range of set-points the vehicle may be given.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HelmLimits {
    /// `[min, max]`, m/s.
    pub speed_mps: [f32; 2],
    /// `[shallow, deep]`, m.
    pub depth_m: [f32; 2],
}

impl HelmLimits {
    /// Any vehicle: no astern, no faster than the core accepts, no deeper than the link.
    pub const ANY: HelmLimits = HelmLimits {
        speed_mps: [0.0, MAX_SPEED_LIMIT_MPS],
        depth_m: [0.0, 12_000.0],
    };

    pub fn contains(&self, h: &Helm) -> bool {
        h.heading_rad.is_finite()
            && (self.speed_mps[0]..=self.speed_mps[1]).contains(&h.speed_mps)
            && (self.depth_m[0]..=self.depth_m[1]).contains(&h.depth_m)
    }

    /// `h` brought within the limits; a non-finite field takes `fallback`'s value.
    /// (`max`/`min` rather than `clamp`: never a panic, even on bad limits.)
    pub fn clamp(&self, h: &Helm, fallback: &Helm) -> Helm {
        let pick = |v: f32, f: f32| if v.is_finite() { v } else { f };
        let heading = pick(h.heading_rad, fallback.heading_rad);
        let speed = pick(h.speed_mps, 0.0);
        let depth = pick(h.depth_m, fallback.depth_m);
        Helm {
            heading_rad: wrap_heading_rad(heading),
            speed_mps: speed.max(self.speed_mps[0]).min(self.speed_mps[1]),
            depth_m: depth.max(self.depth_m[0]).min(self.depth_m[1]),
        }
    }
}

/// Why the firmware refused a plan its planner reported found.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PlanRejected {
    Empty,
    /// The plan does not start at the state the search started from.
    WrongStart,
    /// A state or set-point is not finite, or a set-point is outside the helm limits.
    OutOfLimits {
        step: usize,
    },
    /// The search's root is not a state of the mission's automaton, or no automaton
    /// came with a composite's plan.
    BadDfaState,
    /// The core verifier refused it.
    Verify(VerifyError),
}

fn finite_state(s: &VehicleState) -> bool {
    [s.t_s, s.x_m, s.y_m, s.depth_m, s.heading_rad, s.speed_mps]
        .iter()
        .all(|v| v.is_finite())
}

/// The firmware's acceptance of a plan from any [`MissionPlanner`]: a plan is followed
/// only when this holds. The core planner verifies its own plans too; this gate makes
/// it a property of the firmware, not of one planner. `dfa_before` roots the mission's
/// single DFA (a composite's plan is checked with [`accept_plan_slice`] and the
/// planner's interned tuples, [`MissionPlanner::found`]).
pub fn accept_plan<M: MissionModel + ?Sized>(
    mission: &M,
    plan: &[PlanPoint],
    start: &VehicleState,
    dfa_before: AutState,
    endurance_left_s: Option<f32>,
) -> Result<(), PlanRejected> {
    let rooted = mission
        .automaton()
        .rooted(dfa_before)
        .ok_or(PlanRejected::BadDfaState)?;
    let aut = rooted.single().ok_or(PlanRejected::BadDfaState)?;
    let mut v = Verifier::new();
    match accept_plan_slice(
        mission,
        plan,
        start,
        aut,
        endurance_left_s,
        &mut v,
        usize::MAX,
    )? {
        true => Ok(()),
        false => Err(PlanRejected::Empty),
    }
}

/// [`accept_plan`] in slices of at most `max_steps` plan steps re-simulated (the
/// limits are read in the first slice): `Ok(true)` once the plan is accepted,
/// `Ok(false)` while steps remain for the next slice, which gets the same `v`. `aut`
/// is the automaton rooted where the search started, the plan's states its ids.
pub fn accept_plan_slice<M: MissionModel + ?Sized>(
    mission: &M,
    plan: &[PlanPoint],
    start: &VehicleState,
    aut: Automaton<'_>,
    endurance_left_s: Option<f32>,
    v: &mut Verifier,
    max_steps: usize,
) -> Result<bool, PlanRejected> {
    if v.checked() == 0 {
        let first = plan.first().ok_or(PlanRejected::Empty)?;
        if first.state != *start {
            return Err(PlanRejected::WrongStart);
        }
        let limits = mission.helm_limits().unwrap_or(HelmLimits::ANY);
        if let Some(step) = plan
            .iter()
            .position(|p| !finite_state(&p.state) || !limits.contains(&p.helm))
        {
            return Err(PlanRejected::OutOfLimits { step });
        }
    }
    mission.verify_plan_slice(plan, start, aut, endurance_left_s, v, max_steps)
}
