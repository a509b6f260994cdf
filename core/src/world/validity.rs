//! The hard constraints: workspace bounds, the surface, the altitude band above the
//! seafloor (with the launch-dive rule) and obstacle clearance.

use super::segment::{far_apart_box, quad_first_at_most, quad_range, segment_obstacle_distance_m};
use super::{AreaBand, World};
use crate::vehicle::{VehicleParams, VehicleState};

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
    /// Closer to an obstacle than `clearance_m + nav_uncertainty_m`.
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

/// The band at one (x, y), with the areas' own bands folded in: a depth is allowed
/// when its altitude is at least `alt_lo` and it is either at most `alt_hi` or at
/// least `depth_lo` deep. Outside every area with a band of its own this is the
/// global band (`depth_lo = +inf`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BandHere {
    pub alt_lo_m: f32,
    pub alt_hi_m: f32,
    pub depth_lo_m: f32,
}

impl BandHere {
    #[inline]
    pub fn holds(&self, altitude_m: f32, depth_m: f32) -> bool {
        altitude_m >= self.alt_lo_m && (altitude_m <= self.alt_hi_m || depth_m >= self.depth_lo_m)
    }
}

impl<'a> World<'a> {
    /// The band at (x, y): the global band, widened to the hull with the own band of
    /// every area whose (x, y) footprint holds the point.
    #[inline]
    pub fn band_here(&self, params: &VehicleParams, x_m: f32, y_m: f32) -> BandHere {
        let mut b = BandHere {
            alt_lo_m: self.band_altitude_min_m(params),
            alt_hi_m: params.altitude_max_m,
            depth_lo_m: f32::INFINITY,
        };
        let mut m = self.band_areas();
        while m != 0 {
            let i = m.trailing_zeros() as usize;
            m &= m - 1;
            let Some(a) = self.area(i) else { continue };
            if !(a.min_m[0] <= x_m && x_m <= a.max_m[0] && a.min_m[1] <= y_m && y_m <= a.max_m[1]) {
                continue;
            }
            match a.band {
                AreaBand::None => {}
                AreaBand::Depth { min_m, .. } => b.depth_lo_m = b.depth_lo_m.min(min_m),
                AreaBand::Altitude { min_m, max_m } => {
                    b.alt_lo_m = b.alt_lo_m.min(min_m + self.seafloor_uncertainty_m());
                    b.alt_hi_m = b.alt_hi_m.max(max_m);
                }
            }
        }
        b
    }

    /// The next parameter after `t0` in (0, 1] of a -> b where the band may change: an
    /// own-band footprint's edge, or a depth band's shallow end crossed; `+inf` when
    /// none (always without own bands).
    fn next_band_break(&self, a: &VehicleState, d: [f32; 3], t0: f32) -> f32 {
        let mut next = f32::INFINITY;
        let mut take = |t: f32| {
            if t > t0 && t < next {
                next = t;
            }
        };
        let mut m = self.band_areas();
        while m != 0 {
            let i = m.trailing_zeros() as usize;
            m &= m - 1;
            let Some(area) = self.area(i) else { continue };
            let (mut tin, mut tout) = (f32::NEG_INFINITY, f32::INFINITY);
            for (k, o) in [a.x_m, a.y_m].into_iter().enumerate() {
                let (lo, hi, v) = (
                    area.min_m.get(k).copied().unwrap_or(0.0),
                    area.max_m.get(k).copied().unwrap_or(0.0),
                    d.get(k).copied().unwrap_or(0.0),
                );
                if v != 0.0 {
                    let (p, q) = ((lo - o) / v, (hi - o) / v);
                    tin = tin.max(p.min(q));
                    tout = tout.min(p.max(q));
                } else if !(lo <= o && o <= hi) {
                    tin = f32::INFINITY;
                }
            }
            if tin <= tout {
                take(tin);
                take(tout);
            }
            if let AreaBand::Depth { min_m, .. } = area.band
                && d[2] != 0.0
            {
                take((min_m - a.depth_m) / d[2]);
            }
        }
        next
    }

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

    /// Whether `s` is inside its altitude band ([`World::band_here`]).
    #[inline]
    pub fn in_band(&self, params: &VehicleParams, s: &VehicleState) -> bool {
        let alt = self.altitude_m(s.x_m, s.y_m, s.depth_m);
        self.band_here(params, s.x_m, s.y_m).holds(alt, s.depth_m)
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
    /// Inside an area with its own band, the hull of both ([`World::band_here`]).
    #[inline]
    pub fn band_depth_range_m(&self, params: &VehicleParams, x_m: f32, y_m: f32) -> (f32, f32) {
        let floor = self.seafloor_depth_m(x_m, y_m);
        let b = self.bounds();
        let band = self.band_here(params, x_m, y_m);
        let lo = (floor - band.alt_hi_m)
            .min(band.depth_lo_m)
            .max(b.depth_m[0]);
        let hi = (floor - band.alt_lo_m).min(b.depth_m[1]);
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
        self.check_bounds(s)?;
        let (x, y, d) = (s.x_m, s.y_m, s.depth_m);
        let alt = self.altitude_m(x, y, d);
        let band = self.band_here(params, x, y);
        if alt < band.alt_lo_m {
            return Err(Violation::AltitudeLow { altitude_m: alt });
        }
        if band_reached && alt > band.alt_hi_m && d < band.depth_lo_m {
            return Err(Violation::AltitudeHigh { altitude_m: alt });
        }
        if let Some(c) = self.obstacle_within_m(x, y, d, params.obstacle_margin_m()) {
            return Err(Violation::Obstacle { clearance_m: c });
        }
        Ok(())
    }

    /// Checks the straight segment a -> b (in x, y, depth) exactly, `b` included and
    /// `a` taken as checked when it was reached: `b` within the workspace (a box, so
    /// the segment is too), the altitude band over every seafloor grid cell the
    /// segment crosses (the bilinear seafloor minus a linear depth is quadratic inside
    /// a cell, so each piece's range is exact), and the obstacle margin by exact
    /// segment distances. `band_reached` is as at `a`; the band binds from the first
    /// point of the segment inside it, so a band entered mid-segment and left again
    /// fails, and on success the path's flag at `b` is
    /// `band_reached_after(params, b, band_reached)`.
    pub fn check_segment(
        &self,
        params: &VehicleParams,
        a: &VehicleState,
        b: &VehicleState,
        band_reached: bool,
    ) -> Result<(), Violation> {
        self.check_segment_band(params, a, b, band_reached)
            .map(|_| ())
    }

    /// [`World::check_segment`] that also returns the path's band flag at `b`,
    /// `band_reached_after(params, b, band_reached)`, from the altitude at `b` the
    /// check has already read.
    #[inline]
    pub fn check_segment_band(
        &self,
        params: &VehicleParams,
        a: &VehicleState,
        b: &VehicleState,
        band_reached: bool,
    ) -> Result<bool, Violation> {
        if !(a.x_m.is_finite() && a.y_m.is_finite() && a.depth_m.is_finite()) {
            return Err(Violation::NotFinite);
        }
        self.check_bounds(b)?;
        let alt_b = self.band_along(params, a, b, band_reached, true, f32::INFINITY)?;
        self.obstacles_along(a, b, params.obstacle_margin_m())?;
        let in_band = self.band_here(params, b.x_m, b.y_m).holds(alt_b, b.depth_m);
        Ok(band_reached || in_band)
    }

    /// Checks a straight leg of an exported route (a waypoint follower flies the line
    /// between waypoints): `b` inside the workspace, never below the band's floor over
    /// every seafloor cell crossed, and the obstacle margin, with the same exact tests
    /// as [`World::check_segment`]. Above the band is allowed: a follower changes depth
    /// at its own rate.
    pub fn check_leg(
        &self,
        params: &VehicleParams,
        a: &VehicleState,
        b: &VehicleState,
    ) -> Result<(), Violation> {
        self.leg(params, a, b, f32::INFINITY)
    }

    /// [`World::check_leg`] with the band's floor lowered to `floor_cap_m` when that
    /// is lower.
    fn leg(
        &self,
        params: &VehicleParams,
        a: &VehicleState,
        b: &VehicleState,
        floor_cap_m: f32,
    ) -> Result<(), Violation> {
        if !(a.x_m.is_finite() && a.y_m.is_finite() && a.depth_m.is_finite()) {
            return Err(Violation::NotFinite);
        }
        self.check_bounds(b)?;
        self.band_along(params, a, b, false, false, floor_cap_m)?;
        self.obstacles_along(a, b, params.obstacle_margin_m())
    }

    /// The state checks that do not depend on the path: finite, inside the workspace.
    fn check_bounds(&self, s: &VehicleState) -> Result<(), Violation> {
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
        Ok(())
    }

    /// The first obstacle the segment comes closer than `margin_m` to, as a violation.
    pub fn obstacles_along(
        &self,
        a: &VehicleState,
        b: &VehicleState,
        margin_m: f32,
    ) -> Result<(), Violation> {
        let pa = [a.x_m, a.y_m, a.depth_m];
        let pb = [b.x_m, b.y_m, b.depth_m];
        for r in self.obstacle_records() {
            let (lo, hi) = r.bounding_box();
            if far_apart_box(lo, hi, pa, pb, margin_m) {
                continue;
            }
            // Only an obstacle this close is built (a prism's footprint read).
            let d = segment_obstacle_distance_m(&self.obstacle_of(&r), pa, pb);
            if d < margin_m {
                return Err(Violation::Obstacle { clearance_m: d });
            }
        }
        Ok(())
    }

    /// The altitude band along a -> b, cell piece by cell piece; its top only when
    /// `top`. Returns the altitude at `b`.
    fn band_along(
        &self,
        params: &VehicleParams,
        a: &VehicleState,
        b: &VehicleState,
        band_reached: bool,
        top: bool,
        floor_cap_m: f32,
    ) -> Result<f32, Violation> {
        let g = &self.seafloor;
        let global = BandHere {
            alt_lo_m: self.band_altitude_min_m(params),
            alt_hi_m: params.altitude_max_m,
            depth_lo_m: f32::INFINITY,
        };
        let own = self.band_areas() != 0;
        let (dx, dy, dd) = (b.x_m - a.x_m, b.y_m - a.y_m, b.depth_m - a.depth_m);
        let alt_at =
            |t: f32| self.seafloor_depth_m(a.x_m + dx * t, a.y_m + dy * t) - (a.depth_m + dd * t);
        let mut xs = Lines::new(a.x_m, dx, g.x0_m, g.dx_m, g.nx);
        let mut ys = Lines::new(a.y_m, dy, g.y0_m, g.dy_m, g.ny);
        let mut reached = band_reached;
        let (mut t0, mut h0) = (0.0f32, self.altitude_m(a.x_m, a.y_m, a.depth_m));
        // Each piece ends at a grid line, at b, or (with own bands) where the band may
        // change: 3 breaks per own-band area at most. All are finite in number.
        let pieces =
            g.nx as usize + g.ny as usize + 2 + 3 * self.band_areas().count_ones() as usize;
        for _ in 0..pieces {
            let (tx, ty) = (xs.peek(), ys.peek());
            let brk = if own {
                self.next_band_break(a, [dx, dy, dd], t0)
            } else {
                f32::INFINITY
            };
            let t1 = tx.min(ty).min(1.0).min(brk);
            if tx <= t1 {
                xs.advance();
            }
            if ty <= t1 {
                ys.advance();
            }
            if t1 > t0 {
                let hm = alt_at(0.5 * (t0 + t1));
                let h1 = if t1 >= 1.0 {
                    self.altitude_m(b.x_m, b.y_m, b.depth_m)
                } else {
                    alt_at(t1)
                };
                let (mn, mx) = quad_range(h0, hm, h1);
                // The band holds one shape over the piece (its breaks are pieces' ends).
                let tm = 0.5 * (t0 + t1);
                let band = if own {
                    self.band_here(params, a.x_m + dx * tm, a.y_m + dy * tm)
                } else {
                    global
                };
                let (lo_alt, hi_alt) = (band.alt_lo_m.min(floor_cap_m), band.alt_hi_m);
                if mn < lo_alt {
                    return Err(Violation::AltitudeLow { altitude_m: mn });
                }
                if !top {
                    // The floor alone.
                } else if a.depth_m + dd * tm >= band.depth_lo_m {
                    // Deep enough for an own depth band all over the piece: in the hull.
                    reached = true;
                } else if reached || h0 <= hi_alt {
                    reached = true;
                    if mx > hi_alt {
                        return Err(Violation::AltitudeHigh { altitude_m: mx });
                    }
                } else if quad_first_at_most(h0, hm, h1, hi_alt).is_some() {
                    // Inside the band from the first crossing s > 0 on: a quadratic
                    // going down through the level there is above it again later in
                    // the piece only if it is above it at the piece's end.
                    reached = true;
                    if h1 > hi_alt {
                        return Err(Violation::AltitudeHigh { altitude_m: h1 });
                    }
                }
                (t0, h0) = (t1, h1);
            }
            if t1 >= 1.0 {
                break;
            }
        }
        // The last piece ends at b (t = 1) and read its altitude there.
        Ok(if t0 >= 1.0 {
            h0
        } else {
            self.altitude_m(b.x_m, b.y_m, b.depth_m)
        })
    }

    /// Checks an ascent step a -> b exactly: it never deepens, `b` is inside the
    /// workspace, the band's floor (the seafloor clearance) holds over every seafloor
    /// cell crossed and the obstacle margin by exact segment distances; the band's
    /// ceiling does not bind, as in the launch dive. The same leg test as
    /// [`World::check_leg`], except where `a` is already below the band's floor (a
    /// current pushed the vehicle there): then the floor is `a`'s own altitude, so
    /// an ascent may climb out but never lose altitude, rather than no ascent at all
    /// (a buoyant float, without control) being left.
    pub fn check_ascent_segment(
        &self,
        params: &VehicleParams,
        a: &VehicleState,
        b: &VehicleState,
    ) -> Result<(), Violation> {
        if !(b.depth_m <= a.depth_m) {
            return Err(Violation::Deepens);
        }
        self.leg(params, a, b, self.altitude_m(a.x_m, a.y_m, a.depth_m))
    }
}

/// The parameters, ascending in (0, 1), where `o + v t` crosses the grid lines
/// `origin + k step`, `k` in `0..n`.
struct Lines {
    o: f32,
    v: f32,
    origin: f32,
    step: f32,
    k: i32,
    /// Last line index, inclusive (in the direction of travel).
    end: i32,
    dir: i32,
}

impl Lines {
    fn new(o: f32, v: f32, origin: f32, step: f32, n: u16) -> Lines {
        let last = i32::from(n.max(1)) - 1;
        // max/min, not clamp: no panic path for the link-time proof.
        let f = ((o - origin) / step).max(-2.0).min(last as f32 + 2.0);
        let (k, end, dir) = if v > 0.0 {
            ((crate::math::floorf(f) as i32 + 1).max(0), last, 1)
        } else if v < 0.0 {
            ((crate::math::ceilf(f) as i32 - 1).min(last), 0, -1)
        } else {
            (0, -1, 1)
        };
        Lines {
            o,
            v,
            origin,
            step,
            k,
            end,
            dir,
        }
    }

    fn peek(&self) -> f32 {
        if (self.dir > 0 && self.k > self.end) || (self.dir < 0 && self.k < self.end) {
            return f32::INFINITY;
        }
        (self.origin + self.k as f32 * self.step - self.o) / self.v
    }

    fn advance(&mut self) {
        self.k += self.dir;
    }
}
