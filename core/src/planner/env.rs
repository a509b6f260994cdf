//! [`Env`]: the world and vehicle as the planner queries them.

use super::abstraction::TaskCosts;
use super::settings::min_energy_speed_mps;
use crate::dfa::Label;
use crate::math::sqrtf;
use crate::vehicle::{Helm, VehicleParams, VehicleState};
use crate::world::lanes::Entry;
use crate::world::task::SURVEY_REACH_M;
use crate::world::{Task, TaskAreas};

/// The world and vehicle as the planner queries them.
pub trait Env {
    /// Current (east, north) in m/s at a point and time.
    fn current_mps(&self, x_m: f32, y_m: f32, depth_m: f32, t_s: f32) -> [f32; 2];
    /// Largest current speed anywhere, for lower bounds.
    fn max_current_mps(&self) -> f32;
    /// The areas holding a point.
    fn label(&self, x_m: f32, y_m: f32, depth_m: f32) -> Label;
    /// Depths `[shallow, deep]` the altitude band allows at (x, y), within the
    /// workspace; `None` where there are none.
    fn band_depth_range_m(&self, x_m: f32, y_m: f32) -> Option<[f32; 2]>;
    /// Depth range `[shallow, deep]` of the first area (by index) whose footprint holds
    /// (x, y) and which is not in `exclude`; `None` when there is none.
    fn area_depth_range_m(&self, _x_m: f32, _y_m: f32, _exclude: Label) -> Option<[f32; 2]> {
        None
    }
    /// The label the trace takes at the step `prev -> next` (`None` at the start):
    /// by default the areas holding `next`; the world model applies the navigation
    /// margin here ([`crate::world::World::step_label`]).
    fn step_label(&self, _prev: Option<&VehicleState>, next: &VehicleState) -> Label {
        self.label(next.x_m, next.y_m, next.depth_m)
    }
    /// [`Env::step_label`] with the navigation margin grown by `drift_m` (dead-reckoning
    /// error since the last fix); the default ignores it (an env without margins).
    fn step_label_drift(
        &self,
        prev: Option<&VehicleState>,
        next: &VehicleState,
        _drift_m: f32,
    ) -> Label {
        self.step_label(prev, next)
    }
    /// Whether the straight segment `a -> b` keeps `margin_m` from every obstacle: the
    /// check of the navigation margin grown by drift, on top of [`Env::segment_valid`]
    /// (which keeps the fixed margin). The default has no obstacles.
    fn clear_by(&self, _a: &VehicleState, _b: &VehicleState, _margin_m: f32) -> bool {
        true
    }
    /// The areas (bit `i`) with a visit deadline; none by default.
    fn deadline_areas(&self) -> Label {
        0
    }
    /// Area `i`'s (x, y) footprint `[x0, y0, x1, y1]` and deadline `by_s`, for the
    /// deadline cut.
    fn area_deadline(&self, _i: usize) -> Option<([f32; 4], f32)> {
        None
    }
    /// Area `i`'s (x, y) bounding box `[x0, y0, x1, y1]`, for the visit moves'
    /// touch points ([`super::visit_moves`]); none by default (no moves).
    fn area_box_m(&self, _i: usize) -> Option<[f32; 4]> {
        None
    }
    /// Whether (x, y) lies in area `i`'s footprint at least `inset_m` inside its edges.
    fn area_holds_inset(&self, _i: usize, _x_m: f32, _y_m: f32, _inset_m: f32) -> bool {
        false
    }
    /// The areas (bit `i`) with a dwell task ([`crate::world::task`]); none by default.
    fn dwell_areas(&self) -> Label {
        0
    }
    /// Area `i`'s dwell time, s.
    fn dwell_s(&self, _i: usize) -> f32 {
        0.0
    }
    /// The areas (bit `i`) with a survey task; none by default.
    fn survey_areas(&self) -> Label {
        0
    }
    /// Waypoint `k` of area `i`'s survey pattern from `entry` (the plan's rule: the
    /// world's pattern, reached within [`SURVEY_REACH_M`]).
    fn survey_waypoint(&self, _i: usize, _entry: Entry, _k: usize) -> Option<[f32; 2]> {
        None
    }
    /// Waypoints of area `i`'s pattern.
    fn survey_waypoints(&self, _i: usize) -> usize {
        0
    }
    /// Whether an entry corner of area `i`'s pattern may be in reach of (x, y).
    fn survey_near(&self, _i: usize, _xy: [f32; 2]) -> bool {
        false
    }
    /// How far off a lane's line a plan may fly it, m.
    fn survey_tolerance_m(&self, _i: usize) -> f32 {
        0.0
    }
    /// Where a loiter in area `i` circles: an (x, y) point inside its footprint and
    /// the distance from it to the footprint's edge, m.
    fn dwell_site(&self, _i: usize) -> Option<([f32; 2], f32)> {
        None
    }
    /// Whether the state is inside its altitude band.
    fn in_band(&self, s: &VehicleState) -> bool;
    /// Whether the state is valid (bounds, band or launch dive, obstacles).
    fn valid(&self, s: &VehicleState, band_reached: bool) -> bool;
    /// Whether the straight segment between two consecutive states is valid, `b`
    /// included; `band_reached` is as at `a` (the step into the band is still part of
    /// the launch dive).
    fn segment_valid(&self, a: &VehicleState, b: &VehicleState, band_reached: bool) -> bool;
    /// [`Env::segment_valid`] and, when valid, the band flag at `b`
    /// (`band_reached || in_band(b)`), for an env that can read both off one check.
    fn segment_step(&self, a: &VehicleState, b: &VehicleState, band_reached: bool) -> Option<bool> {
        self.segment_valid(a, b, band_reached)
            .then(|| band_reached || self.in_band(b))
    }
    /// One propagation step of the vehicle model.
    fn propagate(&self, s: &VehicleState, helm: &Helm) -> VehicleState;
    /// [`Env::propagate`] for a caller that holds `current_mps`, this env's current at
    /// `s`; an env that can use it saves a lookup (the default looks it up again).
    fn propagate_in(&self, s: &VehicleState, helm: &Helm, _current_mps: [f32; 2]) -> VehicleState {
        self.propagate(s, helm)
    }
    /// Whether `a -> b` is a valid ascent step ([`ascent`]): it never deepens and keeps
    /// the bounds, the seafloor and the obstacle clearance; the band's ceiling is exempt.
    fn ascent_valid(&self, a: &VehicleState, b: &VehicleState) -> bool {
        b.depth_m <= a.depth_m && self.valid(b, false)
    }
}

/// An [`Env`]'s task areas, for [`Task`]'s accounting.
#[derive(Debug, Clone, Copy)]
pub struct Tasks<'e, E: Env + ?Sized>(pub &'e E);

impl<E: Env + ?Sized> TaskAreas for Tasks<'_, E> {
    #[inline]
    fn dwell_areas(&self) -> Label {
        self.0.dwell_areas()
    }
    #[inline]
    fn dwell_s(&self, i: usize) -> f32 {
        self.0.dwell_s(i)
    }
    #[inline]
    fn survey_areas(&self) -> Label {
        self.0.survey_areas()
    }
    fn survey_waypoint(&self, i: usize, entry: Entry, k: usize) -> Option<[f32; 2]> {
        self.0.survey_waypoint(i, entry, k)
    }
    fn survey_waypoints(&self, i: usize) -> usize {
        self.0.survey_waypoints(i)
    }
    fn survey_near(&self, i: usize, xy: [f32; 2]) -> bool {
        self.0.survey_near(i, xy)
    }
    fn survey_tolerance_m(&self, i: usize) -> f32 {
        self.0.survey_tolerance_m(i)
    }
}

/// What each task costs the heuristic, m of path, as a lower bound on any plan's:
/// - a survey, its pattern's legs from the cheapest entry, each shortened by the reach
///   at both ends (a leg is flown from within reach of one waypoint to within reach of
///   the next);
/// - a dwell, its time at the slowest speed the planner flies, so that at the cuts'
///   speeds it is never more time or energy than the stay takes.
pub fn task_costs<E: Env + ?Sized>(env: &E, params: &VehicleParams) -> TaskCosts {
    let mut costs = TaskCosts::NONE;
    let mut m = env.survey_areas();
    while m != 0 {
        let i = m.trailing_zeros() as usize;
        m &= m - 1;
        let n = env.survey_waypoints(i);
        let mut best = f32::INFINITY;
        for entry in Entry::ALL {
            let mut len = 0.0;
            let mut prev: Option<[f32; 2]> = None;
            for k in 0..n {
                let Some(w) = env.survey_waypoint(i, entry, k) else {
                    break;
                };
                if let Some(p) = prev {
                    let (dx, dy) = (w[0] - p[0], w[1] - p[1]);
                    len += (sqrtf(dx * dx + dy * dy) - 2.0 * SURVEY_REACH_M).max(0.0);
                }
                prev = Some(w);
            }
            best = best.min(len);
        }
        costs.set(i, best);
    }
    let v = min_energy_speed_mps(params).min(params.cruise_speed_mps);
    let mut m = env.dwell_areas();
    while m != 0 {
        let i = m.trailing_zeros() as usize;
        m &= m - 1;
        costs.set(i, env.dwell_s(i) * v);
    }
    // A deadline as the path at cruise before it: the composite's guide orders the
    // visits so that each deadline area comes within its budget (an order, not a cut).
    let mut m = env.deadline_areas();
    while m != 0 {
        let i = m.trailing_zeros() as usize;
        m &= m - 1;
        if let Some((_, by_s)) = env.area_deadline(i) {
            costs.set_deadline(i, (by_s - params.start.t_s) * params.cruise_speed_mps);
        }
    }
    costs
}

/// The trace label at the plan's first step: the start's step label, its task areas
/// read from the accounting the plan starts with (`params.start_task`).
pub fn start_label<E: Env + ?Sized>(
    env: &E,
    params: &VehicleParams,
    start: &VehicleState,
) -> Label {
    let raw = env.step_label(None, start);
    params.start_task.label(&Tasks(env), raw)
}

/// The task accounting after the step to `next` with step label `label`, and the
/// trace label there.
#[inline]
pub fn task_step<E: Env + ?Sized>(
    env: &E,
    task: Task,
    next: &VehicleState,
    label: Label,
) -> (Task, Label) {
    task.after(&Tasks(env), [next.x_m, next.y_m], next.t_s, label)
}
