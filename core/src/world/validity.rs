//! The hard constraints: workspace bounds, the surface, the altitude band above the
//! seafloor (with the launch-dive rule) and obstacle clearance.

use super::World;
use crate::vehicle::{VehicleParams, VehicleState};

/// Default spacing (m) of the points [`World::check_segment`] checks: finer than the
/// smallest obstacle a mission should hold and than one 1 s step at cruise speed.
pub const SEGMENT_RESOLUTION_M: f32 = 2.0;
/// Most points one `check_segment` call checks; longer segments are checked at a
/// proportionally coarser spacing, so the cost stays bounded.
pub const MAX_SEGMENT_POINTS: usize = 4096;

/// Why a state is invalid.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Violation {
    /// A state field is NaN or infinite.
    NotFinite,
    /// Outside the workspace's x/y extent, or shallower than its minimum depth.
    OutOfBounds,
    /// Depth < 0.
    AboveSurface,
    /// Deeper than the workspace's maximum depth.
    BelowMaxDepth,
    /// Closer to the seafloor than `altitude_min + seafloor_uncertainty`.
    AltitudeLow { altitude_m: f32 },
    /// Higher above the seafloor than `altitude_max` after the band was reached.
    AltitudeHigh { altitude_m: f32 },
    /// Closer to an obstacle than `clearance_m`.
    Obstacle { clearance_m: f32 },
    /// An ascent step that goes deeper.
    Deepens,
}

impl core::fmt::Display for Violation {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match *self {
            Violation::NotFinite => f.write_str("state is not finite"),
            Violation::OutOfBounds => f.write_str("outside the workspace bounds"),
            Violation::AboveSurface => f.write_str("above the surface"),
            Violation::BelowMaxDepth => f.write_str("deeper than the workspace allows"),
            Violation::AltitudeLow { altitude_m } => {
                write!(f, "altitude {altitude_m} m is below the band")
            }
            Violation::AltitudeHigh { altitude_m } => {
                write!(f, "altitude {altitude_m} m is above the band")
            }
            Violation::Obstacle { clearance_m } => {
                write!(f, "obstacle clearance {clearance_m} m is below the margin")
            }
            Violation::Deepens => f.write_str("an ascent step goes deeper"),
        }
    }
}

impl<'a> World<'a> {
    /// Altitude (m) of a vehicle at `depth_m` above the seafloor at (x, y).
    #[inline]
    pub fn altitude_m(&self, x_m: f32, y_m: f32, depth_m: f32) -> f32 {
        self.seafloor_depth_m(x_m, y_m) - depth_m
    }

    /// The band's lowest allowed altitude: `altitude_min + seafloor uncertainty`.
    #[inline]
    pub fn band_altitude_min_m(&self, params: &VehicleParams) -> f32 {
        params.altitude_min_m + self.seafloor_uncertainty_m()
    }

    /// Whether `s` is inside its altitude band.
    #[inline]
    pub fn in_band(&self, params: &VehicleParams, s: &VehicleState) -> bool {
        let alt = self.altitude_m(s.x_m, s.y_m, s.depth_m);
        alt >= self.band_altitude_min_m(params) && alt <= params.altitude_max_m
    }

    /// `band_reached` after a path reaches `s`: once inside the band, it binds.
    #[inline]
    pub fn band_reached_after(
        &self,
        params: &VehicleParams,
        s: &VehicleState,
        band_reached: bool,
    ) -> bool {
        band_reached || self.in_band(params, s)
    }

    /// Vehicle depths `(shallowest, deepest)` the band allows at (x, y), clamped to the
    /// workspace depth range. `shallowest > deepest` means no depth is allowed there
    /// (the seafloor is too shallow for the band, or too deep for the workspace).
    #[inline]
    pub fn band_depth_range_m(&self, params: &VehicleParams, x_m: f32, y_m: f32) -> (f32, f32) {
        let floor = self.seafloor_depth_m(x_m, y_m);
        let b = self.bounds();
        let lo = (floor - params.altitude_max_m).max(b.depth_m[0]);
        let hi = (floor - self.band_altitude_min_m(params)).min(b.depth_m[1]);
        (lo, hi)
    }

    /// Checks the hard constraints at `s`. `band_reached` is false while a path has
    /// not yet been inside the band (the launch dive): then being too high is allowed.
    pub fn check_state(
        &self,
        params: &VehicleParams,
        s: &VehicleState,
        band_reached: bool,
    ) -> Result<(), Violation> {
        let (x, y, d) = (s.x_m, s.y_m, s.depth_m);
        if !(x.is_finite() && y.is_finite() && d.is_finite()) {
            return Err(Violation::NotFinite);
        }
        let b = self.bounds();
        if x < b.x_m[0] || x > b.x_m[1] || y < b.y_m[0] || y > b.y_m[1] {
            return Err(Violation::OutOfBounds);
        }
        if d < 0.0 {
            return Err(Violation::AboveSurface);
        }
        if d < b.depth_m[0] {
            return Err(Violation::OutOfBounds);
        }
        if d > b.depth_m[1] {
            return Err(Violation::BelowMaxDepth);
        }
        let alt = self.altitude_m(x, y, d);
        if alt < self.band_altitude_min_m(params) {
            return Err(Violation::AltitudeLow { altitude_m: alt });
        }
        if band_reached && alt > params.altitude_max_m {
            return Err(Violation::AltitudeHigh { altitude_m: alt });
        }
        if let Some(c) = self.obstacle_within_m(x, y, d, params.clearance_m) {
            return Err(Violation::Obstacle { clearance_m: c });
        }
        Ok(())
    }

    /// Checks an ascent step a -> b: it never deepens, and the points along it keep the
    /// bounds, the band's floor (the seafloor clearance) and the obstacle clearance; the
    /// band's ceiling does not bind, as in the launch dive.
    pub fn check_ascent_segment(
        &self,
        params: &VehicleParams,
        a: &VehicleState,
        b: &VehicleState,
    ) -> Result<(), Violation> {
        if !(b.depth_m <= a.depth_m) {
            return Err(Violation::Deepens);
        }
        self.segment_points(a, b, 0.0, |p| self.check_state(params, p, false))
    }

    /// Calls `f` at points along a -> b every `resolution_m`, `b` included and `a` not.
    fn segment_points(
        &self,
        a: &VehicleState,
        b: &VehicleState,
        resolution_m: f32,
        mut f: impl FnMut(&VehicleState) -> Result<(), Violation>,
    ) -> Result<(), Violation> {
        let res = if resolution_m > 0.0 {
            resolution_m
        } else {
            SEGMENT_RESOLUTION_M
        };
        let (dx, dy, dd) = (b.x_m - a.x_m, b.y_m - a.y_m, b.depth_m - a.depth_m);
        let len = libm::sqrtf(dx * dx + dy * dy + dd * dd);
        if !len.is_finite() {
            return Err(Violation::NotFinite);
        }
        let n = libm::ceilf(len / res);
        let n = if n >= MAX_SEGMENT_POINTS as f32 {
            MAX_SEGMENT_POINTS
        } else {
            (n as usize).max(1)
        };
        for i in 1..=n {
            let t = i as f32 / n as f32;
            let p = VehicleState {
                x_m: a.x_m + dx * t,
                y_m: a.y_m + dy * t,
                depth_m: a.depth_m + dd * t,
                heading_rad: b.heading_rad,
                speed_mps: b.speed_mps,
                t_s: a.t_s + (b.t_s - a.t_s) * t,
            };
            f(if i == n { b } else { &p })?;
        }
        Ok(())
    }

    /// Checks points along the straight segment a -> b (in x, y, depth) every
    /// `resolution_m` (non-positive or NaN: [`SEGMENT_RESOLUTION_M`]), `b` included and
    /// `a` not (it was checked when it was reached). `band_reached` is as at `a` and
    /// is updated along the segment. At most [`MAX_SEGMENT_POINTS`] points. On success
    /// the path's flag at `b` is `band_reached_after(params, b, band_reached)` (a band
    /// entered mid-segment and left again fails here).
    pub fn check_segment(
        &self,
        params: &VehicleParams,
        a: &VehicleState,
        b: &VehicleState,
        band_reached: bool,
        resolution_m: f32,
    ) -> Result<(), Violation> {
        let mut reached = band_reached;
        self.segment_points(a, b, resolution_m, |p| {
            reached = self.band_reached_after(params, p, reached);
            self.check_state(params, p, reached)
        })
    }
}
