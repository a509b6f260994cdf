//! [`Env`] for the core world model and vehicle: what the planner plans against on the
//! vehicle and on the host.

use crate::dfa::Label;
use crate::vehicle::{Helm, VehicleParams, VehicleState, propagate, propagate_in};
use crate::world::World;

use super::Env;

/// Steps a plan holds each dwell beyond its time ([`Env::dwell_s`]).
pub const DWELL_PLAN_SLACK_STEPS: f32 = 3.0;

/// The world and the vehicle parameters, as the planner sees them.
#[derive(Debug, Clone, Copy)]
pub struct WorldEnv<'a> {
    pub world: &'a World<'a>,
    pub params: &'a VehicleParams,
    /// An upper bound of the current speed anywhere (for the endurance lower bound):
    /// the largest tabulated node magnitude bounds the interpolated field.
    pub max_current_mps: f32,
}

impl Env for WorldEnv<'_> {
    #[inline]
    fn current_mps(&self, x_m: f32, y_m: f32, depth_m: f32, t_s: f32) -> [f32; 2] {
        self.world.current_mps(x_m, y_m, depth_m, t_s)
    }
    fn max_current_mps(&self) -> f32 {
        self.max_current_mps
    }
    #[inline]
    fn label(&self, x_m: f32, y_m: f32, depth_m: f32) -> Label {
        self.world.label(x_m, y_m, depth_m)
    }
    #[inline]
    fn step_label(&self, prev: Option<&VehicleState>, next: &VehicleState) -> Label {
        self.world.step_label(self.params, prev, next)
    }
    #[inline]
    fn step_label_drift(
        &self,
        prev: Option<&VehicleState>,
        next: &VehicleState,
        drift_m: f32,
    ) -> Label {
        self.world
            .step_label_drift(self.params, prev, next, drift_m)
    }
    fn clear_by(&self, a: &VehicleState, b: &VehicleState, margin_m: f32) -> bool {
        self.world.obstacles_along(a, b, margin_m).is_ok()
    }
    #[inline]
    fn band_depth_range_m(&self, x_m: f32, y_m: f32) -> Option<[f32; 2]> {
        let (lo, hi) = self.world.band_depth_range_m(self.params, x_m, y_m);
        (lo <= hi).then_some([lo, hi])
    }
    fn area_depth_range_m(&self, x_m: f32, y_m: f32, exclude: Label) -> Option<[f32; 2]> {
        // The area's own band, where it has one, is where its proposition holds.
        self.world
            .areas()
            .enumerate()
            .find(|(i, a)| {
                *i < 64
                    && exclude & (1u64 << i) == 0
                    && x_m >= a.min_m[0]
                    && x_m <= a.max_m[0]
                    && y_m >= a.min_m[1]
                    && y_m <= a.max_m[1]
            })
            .map(|(i, _)| {
                let (lo, hi) = self.world.area_depth_range_m(i, x_m, y_m);
                [lo, hi]
            })
    }
    fn deadline_areas(&self) -> Label {
        self.world.deadline_areas()
    }
    #[inline]
    fn dwell_areas(&self) -> Label {
        crate::world::TaskAreas::dwell_areas(self.world)
    }
    #[inline]
    fn dwell_s(&self, i: usize) -> f32 {
        // Plans hold a dwell a few steps longer than asked, as they keep a margin
        // inside areas: a vehicle that enters a step or two behind its plan still
        // completes the stay before the plan leaves (the vehicle computer and the
        // judge on the truth count the dwell itself, [`World`]'s own).
        let d = crate::world::TaskAreas::dwell_s(self.world, i);
        if d > 0.0 {
            d + DWELL_PLAN_SLACK_STEPS * self.params.dt_s
        } else {
            d
        }
    }
    #[inline]
    fn survey_areas(&self) -> Label {
        crate::world::TaskAreas::survey_areas(self.world)
    }
    fn survey_waypoint(
        &self,
        i: usize,
        entry: crate::world::lanes::Entry,
        k: usize,
    ) -> Option<[f32; 2]> {
        crate::world::TaskAreas::survey_waypoint(self.world, i, entry, k)
    }
    fn survey_waypoints(&self, i: usize) -> usize {
        crate::world::TaskAreas::survey_waypoints(self.world, i)
    }
    fn survey_near(&self, i: usize, xy: [f32; 2]) -> bool {
        self.world
            .survey_box_near(i, xy, crate::world::task::SURVEY_REACH_M)
    }
    fn survey_tolerance_m(&self, i: usize) -> f32 {
        self.world.survey_plan_tolerance_m(i)
    }
    fn dwell_site(&self, i: usize) -> Option<([f32; 2], f32)> {
        self.world.area(i).map(|a| a.dwell_site())
    }
    fn area_deadline(&self, i: usize) -> Option<([f32; 4], f32)> {
        let a = self.world.area(i)?;
        Some(([a.min_m[0], a.min_m[1], a.max_m[0], a.max_m[1]], a.by_s))
    }
    fn area_box_m(&self, i: usize) -> Option<[f32; 4]> {
        let a = self.world.area(i)?;
        Some([a.min_m[0], a.min_m[1], a.max_m[0], a.max_m[1]])
    }
    fn area_holds_inset(&self, i: usize, x_m: f32, y_m: f32, inset_m: f32) -> bool {
        self.world
            .area(i)
            .is_some_and(|a| a.footprint_contains_inset(x_m, y_m, inset_m))
    }
    #[inline]
    fn in_band(&self, s: &VehicleState) -> bool {
        self.world.in_band(self.params, s)
    }
    #[inline]
    fn valid(&self, s: &VehicleState, band_reached: bool) -> bool {
        self.world.check_state(self.params, s, band_reached).is_ok()
    }
    #[inline]
    fn segment_valid(&self, a: &VehicleState, b: &VehicleState, band_reached: bool) -> bool {
        self.world
            .check_segment(self.params, a, b, band_reached)
            .is_ok()
    }
    #[inline]
    fn segment_step(&self, a: &VehicleState, b: &VehicleState, band_reached: bool) -> Option<bool> {
        self.world
            .check_segment_band(self.params, a, b, band_reached)
            .ok()
    }
    fn ascent_valid(&self, a: &VehicleState, b: &VehicleState) -> bool {
        self.world.check_ascent_segment(self.params, a, b).is_ok()
    }
    #[inline]
    fn propagate(&self, s: &VehicleState, helm: &Helm) -> VehicleState {
        let mut out = *s;
        propagate(self.params, self.world, s, helm, &mut out);
        out
    }
    #[inline]
    fn propagate_in(&self, s: &VehicleState, helm: &Helm, current_mps: [f32; 2]) -> VehicleState {
        let mut out = *s;
        propagate_in(self.params, current_mps, s, helm, &mut out);
        out
    }
}
