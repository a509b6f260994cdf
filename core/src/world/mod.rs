//! The world the vehicle moves in: workspace bounds, seafloor, currents, obstacles and
//! areas of interest, as validated views over a tables section.
//!
//! Frame: local metres, x east, y north, depth positive down. Time in seconds from
//! mission start.
//!
//! CONTRACT (shared by core, host and planner; implementations fill this module):
//! - `WorldParts::emit` writes the `world` section; `World::decode` validates it.
//! - Queries: `World::seafloor_depth_m(x, y)`, `World::current_mps(x, y, depth, t)`,
//!   `World::label(p)`, `World::obstacle_clearance_m(p)`, `World::check_state(..)`.

use serde::{Deserialize, Serialize};

/// Axis-aligned workspace extent.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Bounds {
    pub x_m: [f32; 2],
    pub y_m: [f32; 2],
    /// Surface (usually 0) to deepest allowed.
    pub depth_m: [f32; 2],
}

/// A regular (x, y) grid of samples, row-major: `values[j * nx + i]` at
/// `(x0_m + i * dx_m, y0_m + j * dy_m)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GridParts<'p> {
    pub nx: u16,
    pub ny: u16,
    pub x0_m: f32,
    pub y0_m: f32,
    pub dx_m: f32,
    pub dy_m: f32,
    pub values: &'p [f32],
}

/// Time-varying currents: `u_mps`/`v_mps` (east/north) indexed
/// `[((t * nz + k) * ny + j) * nx + i]` over the grid's (x, y), `depths_m[k]` and
/// `times_s[t]` (both strictly increasing).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CurrentParts<'p> {
    pub nx: u16,
    pub ny: u16,
    pub x0_m: f32,
    pub y0_m: f32,
    pub dx_m: f32,
    pub dy_m: f32,
    pub depths_m: &'p [f32],
    pub times_s: &'p [f32],
    pub u_mps: &'p [f32],
    pub v_mps: &'p [f32],
}

/// An obstacle in (x, y, depth).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum Obstacle {
    Sphere { center_m: [f32; 3], radius_m: f32 },
    Box { min_m: [f32; 3], max_m: [f32; 3] },
}

/// An area of interest: a closed box in (x, y, depth). Area `i` is proposition `i`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct AreaBox {
    pub min_m: [f32; 3],
    pub max_m: [f32; 3],
}

/// Everything the `world` section holds, for emitting one.
#[derive(Debug, Clone, Copy)]
pub struct WorldParts<'p> {
    pub bounds: Bounds,
    pub seafloor: GridParts<'p>,
    /// Seafloor depth uncertainty, added to the band's minimum altitude.
    pub seafloor_uncertainty_m: f32,
    pub currents: CurrentParts<'p>,
    pub obstacles: &'p [Obstacle],
    pub areas: &'p [AreaBox],
}
