//! The vehicle model: a second-order AUV as MOOS-IvP's uSimMarine, driven by a helm
//! set-point (desired heading, speed, depth) and advected by the current.
//!
//! CONTRACT: `propagate(params, world, state, helm, out)` advances one `dt_s` step.

use serde::{Deserialize, Serialize};

/// Vehicle state in the local frame. Heading is compass (0 = north, clockwise).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct VehicleState {
    pub x_m: f32,
    pub y_m: f32,
    pub depth_m: f32,
    pub heading_rad: f32,
    /// Speed through the water.
    pub speed_mps: f32,
    pub t_s: f32,
}

/// A helm set-point.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Helm {
    pub heading_rad: f32,
    pub speed_mps: f32,
    pub depth_m: f32,
}

/// Vehicle limits and mission constraints: the `vehicle` section.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct VehicleParams {
    pub max_speed_mps: f32,
    /// Speed at which `max_turn_rate_rad_s` applies; turn rate scales linearly below it.
    pub cruise_speed_mps: f32,
    pub max_accel_mps2: f32,
    pub max_decel_mps2: f32,
    pub max_turn_rate_rad_s: f32,
    pub max_depth_rate_mps: f32,
    pub dt_s: f32,
    /// Altitude band above the seafloor to hold.
    pub altitude_min_m: f32,
    pub altitude_max_m: f32,
    /// Margin kept from every obstacle.
    pub clearance_m: f32,
    /// Longest mission the battery allows; `None` for no limit.
    pub endurance_s: Option<f32>,
    /// Where the plan ends after the spec holds.
    pub recovery_m: Option<[f32; 2]>,
    pub start: VehicleState,
}
