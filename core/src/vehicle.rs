//! The vehicle model: a second-order AUV as MOOS-IvP's uSimMarine, driven by a helm
//! set-point (desired heading, speed, depth) and advected by the current.
//!
//! One step of `dt_s` (explicit, deterministic, never panics on finite input):
//! 1. speed moves toward the desired speed (clamped to `[0, max_speed]`) by at most
//!    `max_accel * dt` up or `max_decel * dt` down;
//! 2. heading turns the shortest way toward the desired heading by at most
//!    `turn_rate_limit(speed) * dt`, with the limit taken at the speed at the start of
//!    the step: linear in speed, `max_turn_rate` at `cruise_speed`, zero at rest, and
//!    CAPPED at `max_turn_rate` above cruise (so the documented limit always holds;
//!    uSimMarine V22 keeps growing linearly);
//! 3. depth moves toward the desired depth (clamped to `>= 0`) by at most
//!    `max_depth_rate * dt`;
//! 4. position advances by the mean of the old and new speeds along the new heading
//!    (compass: dx = speed sin h, dy = speed cos h) plus the current at the start
//!    state's (x, y, depth, t).
//!
//! Below `min_control_speed` the fins give no depth authority: step 3 is replaced by a
//! rise on positive buoyancy at `buoyancy_rate` (as uSimMarine's `buoyancy_rate`),
//! stopping at the surface. The speed at the start of the step decides, as for turns.
//!
//! The `vehicle` section is the postcard encoding of [`VehicleParams`].

use serde::{Deserialize, Serialize};

use crate::error::{DecodeError, DecodeErrorKind as K, Section};
use crate::le::{Full, Reader, Sink, SinkExt};
use crate::world::{MAX_COORD_M, NO_TASK_AREA, Task, World};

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

impl VehicleState {
    /// All zeros (the `Default`), usable in a `static`.
    pub const ZERO: VehicleState = VehicleState {
        x_m: 0.0,
        y_m: 0.0,
        depth_m: 0.0,
        heading_rad: 0.0,
        speed_mps: 0.0,
        t_s: 0.0,
    };
}

/// A helm set-point.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Helm {
    pub heading_rad: f32,
    pub speed_mps: f32,
    pub depth_m: f32,
}

impl Helm {
    /// All zeros (the `Default`), usable in a `static`.
    pub const ZERO: Helm = Helm {
        heading_rad: 0.0,
        speed_mps: 0.0,
        depth_m: 0.0,
    };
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
    /// Navigation uncertainty (m, horizontal): kept from obstacles on top of
    /// `clearance_m`, and the depth of the footprint a visit must reach.
    pub nav_uncertainty_m: f32,
    /// The areas (bit `i` = area `i`) whose visits take the navigation margin: those
    /// the spec only asks to reach (no negated occurrence), where counting fewer
    /// visits can only make a plan more careful. With `nav_uncertainty_m > 0` such an
    /// area holds at a step only when the step's both ends are that far inside its
    /// footprint (so, the footprint being convex, the whole step), never at the start.
    pub visit_areas: u64,
    /// The keep-out areas (bit `i` = area `i`): entering one leaves the spec no way
    /// to hold. A step counts as entering one when it passes closer than the
    /// obstacle margin (`clearance_m + nav_uncertainty_m`) to its box, as for an
    /// obstacle.
    pub avoid_areas: u64,
    /// Longest mission the battery allows; `None` for no limit.
    pub endurance_s: Option<f32>,
    /// Where the plan ends after the spec holds.
    pub recovery_m: Option<[f32; 2]>,
    /// Mission time (the state's `t_s`) by which the plan is at recovery; `None` for
    /// no deadline. A goal reached later is no goal.
    pub recovery_by_s: Option<f32>,
    pub start: VehicleState,
    /// Speed through the water below which depth cannot be controlled, m/s.
    pub min_control_speed_mps: f32,
    /// Rise rate on positive buoyancy without depth control, m/s.
    pub buoyancy_rate_mps: f32,
    /// Longest navigation gap the vehicle computer bridges by dead reckoning along its
    /// plan, s of vehicle time; a longer one is stale navigation.
    pub nav_gap_s: f32,
    /// Battery capacity, Wh; `None` for no energy limit (energy is still reported).
    pub energy_wh: Option<f32>,
    /// Fraction of `energy_wh` kept in reserve: plans may use `energy_wh * (1 - reserve)`.
    pub reserve: f32,
    /// Power drawn whatever the speed (computers, sensors), W.
    pub hotel_w: f32,
    /// Propulsion power at `cruise_speed_mps` through the water, W; it scales with the
    /// cube of the speed (drag ~ v^2 times v).
    pub propulsion_w_at_cruise: f32,
    /// Periodic surfacing for GPS fixes and dead-reckoning drift ([`Surfacing::OFF`]
    /// for neither).
    pub surfacing: Surfacing,
    /// The fix accounting at `start` ([`Fix::FRESH`] at a launch from the surface; a
    /// re-plan carries the vehicle's own).
    pub start_fix: Fix,
    /// The task accounting at `start` ([`Task::OUTSIDE`] at a launch; a re-plan in
    /// the middle of a dwell or a survey carries the vehicle's own, so it goes on).
    pub start_task: Task,
}

/// `[vehicle] min_control_speed` when a mission does not set it, m/s.
pub const DEFAULT_MIN_CONTROL_SPEED_MPS: f32 = 0.5;
/// `[vehicle] buoyancy_rate` when a mission does not set it, m/s.
pub const DEFAULT_BUOYANCY_RATE_MPS: f32 = 0.1;

/// `[vehicle] nav_gap_s` when a mission does not set it, s.
pub const DEFAULT_NAV_GAP_S: f32 = 5.0;

/// `[vehicle] reserve` when a mission does not set it: the fraction of `energy_wh`
/// a plan may not use.
pub const DEFAULT_RESERVE: f32 = 0.2;
/// `[vehicle] hotel_w` when a mission does not set it, W.
pub const DEFAULT_HOTEL_W: f32 = 30.0;
/// `[vehicle] propulsion_w_at_cruise` when a mission does not set it, W. With the
/// default hotel load (twice this) the energy per metre in still water,
/// `(hotel + prop (v / cruise)^3) / v`, is least at exactly `cruise_speed`.
pub const DEFAULT_PROPULSION_W_AT_CRUISE: f32 = 15.0;
/// Largest power accepted, W (anything more is a units mistake).
pub const MAX_POWER_W: f32 = 1.0e6;

/// Largest propagation step accepted, s.
pub const MAX_DT_S: f32 = 10.0;
/// Largest speed accepted, m/s (anything faster is a units mistake).
pub const MAX_SPEED_LIMIT_MPS: f32 = 50.0;

const TAU: f32 = core::f32::consts::TAU;
const PI: f32 = core::f32::consts::PI;

/// `a` wrapped into `[0, 2 pi)`; non-finite becomes 0.
#[inline]
pub fn wrap_heading_rad(a: f32) -> f32 {
    if !a.is_finite() {
        return 0.0;
    }
    let w = a - TAU * crate::math::floorf(a / TAU);
    if (0.0..TAU).contains(&w) { w } else { 0.0 }
}

/// The signed shortest turn from `from` to `to`, in `[-pi, pi]`.
#[inline]
pub fn heading_diff_rad(to: f32, from: f32) -> f32 {
    let d = wrap_heading_rad(to - from);
    if d > PI { d - TAU } else { d }
}

impl VehicleParams {
    /// Turn-rate limit at `speed_mps`: linear up to cruise, capped at the max above.
    #[inline]
    pub fn turn_rate_limit_rad_s(&self, speed_mps: f32) -> f32 {
        let frac = if self.cruise_speed_mps > 0.0 {
            (speed_mps / self.cruise_speed_mps).clamp(0.0, 1.0)
        } else {
            0.0
        };
        self.max_turn_rate_rad_s * frac
    }

    /// The power model: `hotel_w + propulsion_w_at_cruise * (v / cruise_speed)^3`, W,
    /// at speed through the water `speed_mps` (negative counts as rest).
    #[inline]
    pub fn power_w(&self, speed_mps: f32) -> f32 {
        let r = if self.cruise_speed_mps > 0.0 {
            speed_mps.max(0.0) / self.cruise_speed_mps
        } else {
            0.0
        };
        self.hotel_w + self.propulsion_w_at_cruise * r * r * r
    }

    /// Energy of one `dt_s` propagation step from speed `speed0_mps` to `speed1_mps`
    /// (through the water), J: the trapezoid of the power at both ends, exact for a
    /// step at constant speed.
    #[inline]
    pub fn step_energy_j(&self, speed0_mps: f32, speed1_mps: f32) -> f32 {
        0.5 * (self.power_w(speed0_mps) + self.power_w(speed1_mps)) * self.dt_s
    }

    /// The energy a plan may use, J: `energy_wh * (1 - reserve)`; `None` without a
    /// battery limit.
    #[inline]
    pub fn energy_budget_j(&self) -> Option<f32> {
        self.energy_wh
            .map(|e| e * (1.0 - self.reserve).clamp(0.0, 1.0) * 3600.0)
    }

    /// The least energy per metre over ground at any speed through the water in
    /// `[min_speed_mps, max_speed_mps]` with a current of at most `max_current_mps`
    /// pushing along, J/m: a lower bound of a path's energy from its length.
    /// `(H + K v^3) / (v + c)` is unimodal for v > 0 (its derivative has the sign of
    /// `2 K v^3 + 3 K c v^2 - H`, increasing in v), so the minimum over the interval is
    /// at the root of that cubic clamped into it; the root is found by bisection.
    pub fn min_energy_per_m(&self, min_speed_mps: f32, max_current_mps: f32) -> f32 {
        let c = max_current_mps.max(0.0);
        let k = if self.cruise_speed_mps > 0.0 {
            self.propulsion_w_at_cruise
                / (self.cruise_speed_mps * self.cruise_speed_mps * self.cruise_speed_mps)
        } else {
            0.0
        };
        let h = self.hotel_w;
        let g = |v: f32| 2.0 * k * v * v * v + 3.0 * k * c * v * v - h;
        let (mut lo, mut hi) = (0.0f32, self.max_speed_mps.max(0.0));
        for _ in 0..40 {
            let mid = 0.5 * (lo + hi);
            if g(mid) < 0.0 {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        let v = (0.5 * (lo + hi))
            .max(min_speed_mps.max(0.0))
            .min(self.max_speed_mps.max(0.0));
        if v + c > 0.0 {
            (self.power_w(v) / (v + c)).max(0.0)
        } else {
            0.0
        }
    }

    /// The margin kept from every obstacle: the clearance plus the navigation
    /// uncertainty.
    #[inline]
    pub fn obstacle_margin_m(&self) -> f32 {
        self.clearance_m + self.nav_uncertainty_m
    }

    /// Writes the `vehicle` section body.
    pub fn emit<S: Sink + ?Sized>(&self, sink: &mut S) -> Result<(), Full> {
        sink.postcard(self)
    }

    /// Decodes and validates a `vehicle` section body.
    pub fn decode(body: &[u8]) -> Result<VehicleParams, DecodeError> {
        let mut r = Reader::new(Section::Vehicle, body);
        let p: VehicleParams = r.postcard("vehicle")?;
        r.finish()?;
        p.validate()?;
        Ok(p)
    }

    /// The checks `decode` makes, naming the first bad field.
    pub fn validate(&self) -> Result<(), DecodeError> {
        let e = |field, kind| DecodeError::new(Section::Vehicle, field, kind);
        let range = |field, v: f32, min: f32, max: f32| {
            if !v.is_finite() {
                return Err(e(field, K::NotFinite));
            }
            if v < min || v > max {
                return Err(e(
                    field,
                    K::OutOfRange {
                        value: v as i64,
                        min: crate::math::floorf(min) as i64,
                        max: crate::math::ceilf(max) as i64,
                    },
                ));
            }
            Ok(())
        };
        // Strictly positive: `min` is the smallest positive f32.
        let pos = f32::MIN_POSITIVE;
        range(
            "max_speed_mps",
            self.max_speed_mps,
            pos,
            MAX_SPEED_LIMIT_MPS,
        )?;
        range(
            "cruise_speed_mps",
            self.cruise_speed_mps,
            pos,
            self.max_speed_mps,
        )?;
        range("max_accel_mps2", self.max_accel_mps2, pos, 100.0)?;
        range("max_decel_mps2", self.max_decel_mps2, pos, 100.0)?;
        range("max_turn_rate_rad_s", self.max_turn_rate_rad_s, pos, 100.0)?;
        range("max_depth_rate_mps", self.max_depth_rate_mps, pos, 100.0)?;
        range("dt_s", self.dt_s, pos, MAX_DT_S)?;
        range("altitude_min_m", self.altitude_min_m, 0.0, MAX_COORD_M)?;
        range("altitude_max_m", self.altitude_max_m, 0.0, MAX_COORD_M)?;
        if self.altitude_min_m >= self.altitude_max_m {
            return Err(e("altitude_max_m", K::Inconsistent));
        }
        range("clearance_m", self.clearance_m, 0.0, MAX_COORD_M)?;
        range(
            "nav_uncertainty_m",
            self.nav_uncertainty_m,
            0.0,
            MAX_COORD_M,
        )?;
        if let Some(t) = self.endurance_s {
            range("endurance_s", t, pos, f32::MAX)?;
        }
        if let Some([x, y]) = self.recovery_m {
            range("recovery_m", x, -MAX_COORD_M, MAX_COORD_M)?;
            range("recovery_m", y, -MAX_COORD_M, MAX_COORD_M)?;
        }
        if let Some(t) = self.recovery_by_s {
            range("recovery_by_s", t, 0.0, f32::MAX)?;
        }
        // A cruise below control speed could hold no depth at all.
        range(
            "min_control_speed_mps",
            self.min_control_speed_mps,
            0.0,
            self.cruise_speed_mps,
        )?;
        if self.min_control_speed_mps >= self.cruise_speed_mps {
            return Err(e("min_control_speed_mps", K::Inconsistent));
        }
        range("buoyancy_rate_mps", self.buoyancy_rate_mps, 0.0, 100.0)?;
        range("nav_gap_s", self.nav_gap_s, 0.0, 3600.0)?;
        if let Some(e) = self.energy_wh {
            range("energy_wh", e, pos, f32::MAX)?;
        }
        range("reserve", self.reserve, 0.0, 0.99)?;
        range("hotel_w", self.hotel_w, 0.0, MAX_POWER_W)?;
        range(
            "propulsion_w_at_cruise",
            self.propulsion_w_at_cruise,
            0.0,
            MAX_POWER_W,
        )?;
        let f = &self.surfacing;
        if let Some(t) = f.every_s {
            range("surfacing.every_s", t, pos, f32::MAX)?;
        }
        range("surfacing.for_s", f.for_s, 0.0, 86_400.0)?;
        range("surfacing.depth_m", f.depth_m, 0.0, 100.0)?;
        range("surfacing.nav_drift_mps", f.nav_drift_mps, 0.0, 100.0)?;
        range(
            "start_fix.underwater_s",
            self.start_fix.underwater_s,
            0.0,
            f32::MAX,
        )?;
        range(
            "start_fix.surface_s",
            self.start_fix.surface_s,
            0.0,
            f32::MAX,
        )?;
        let d = &self.start_task;
        let out_of = |field, v: u8, max: i64| {
            Err(e(
                field,
                K::OutOfRange {
                    value: i64::from(v),
                    min: 0,
                    max,
                },
            ))
        };
        if d.area != NO_TASK_AREA && d.area >= 64 {
            return out_of("start_task.area", d.area, 63);
        }
        if d.entry > 3 {
            return out_of("start_task.entry", d.entry, 3);
        }
        // Finite whatever the area: a NaN would make equal params compare unequal.
        range("start_task.since_s", d.since_s, -MAX_COORD_M, MAX_COORD_M)?;
        let s = &self.start;
        range("start.x_m", s.x_m, -MAX_COORD_M, MAX_COORD_M)?;
        range("start.y_m", s.y_m, -MAX_COORD_M, MAX_COORD_M)?;
        range("start.depth_m", s.depth_m, 0.0, MAX_COORD_M)?;
        range("start.heading_rad", s.heading_rad, -TAU, 2.0 * TAU)?;
        range("start.speed_mps", s.speed_mps, 0.0, self.max_speed_mps)?;
        range("start.t_s", s.t_s, -1.0e9, 1.0e9)?;
        Ok(())
    }
}

/// One `dt_s` step with the current taken from the world's forecast.
#[inline]
pub fn propagate(
    params: &VehicleParams,
    world: &World<'_>,
    s: &VehicleState,
    helm: &Helm,
    out: &mut VehicleState,
) {
    propagate_with(
        params,
        |x, y, d, t| world.current_mps(x, y, d, t),
        s,
        helm,
        out,
    );
}

/// One `dt_s` step with the current from `current_mps(x, y, depth, t) -> [east, north]`
/// (the simulator injects its "true" currents here).
#[inline]
pub fn propagate_with(
    params: &VehicleParams,
    current_mps: impl Fn(f32, f32, f32, f32) -> [f32; 2],
    s: &VehicleState,
    helm: &Helm,
    out: &mut VehicleState,
) {
    let c = current_mps(s.x_m, s.y_m, s.depth_m, s.t_s);
    propagate_in(params, c, s, helm, out);
}

/// One `dt_s` step in the current `current_mps` (east, north) at `s`, for a caller that
/// already looked it up (the planner's steering reads the same current).
#[inline]
pub fn propagate_in(
    params: &VehicleParams,
    current_mps: [f32; 2],
    s: &VehicleState,
    helm: &Helm,
    out: &mut VehicleState,
) {
    let dt = params.dt_s;

    let want_speed = helm.speed_mps.max(0.0).min(params.max_speed_mps);
    let want_speed = if want_speed.is_finite() {
        want_speed
    } else {
        0.0
    };
    let speed0 = s.speed_mps.max(0.0).min(params.max_speed_mps);
    let speed0 = if speed0.is_finite() { speed0 } else { 0.0 };
    let speed = if want_speed > speed0 {
        want_speed.min(speed0 + params.max_accel_mps2 * dt)
    } else {
        want_speed.max(speed0 - params.max_decel_mps2 * dt)
    };

    let max_turn = params.turn_rate_limit_rad_s(speed0) * dt;
    let h0 = wrap_heading_rad(s.heading_rad);
    let turn = heading_diff_rad(helm.heading_rad, h0)
        .max(-max_turn)
        .min(max_turn);
    let heading = wrap_heading_rad(h0 + turn);

    let want_depth = helm.depth_m.max(0.0);
    let want_depth = if want_depth.is_finite() {
        want_depth
    } else {
        s.depth_m
    };
    let depth = if speed0 < params.min_control_speed_mps {
        // No depth authority: positive buoyancy lifts the vehicle to the surface.
        (s.depth_m - params.buoyancy_rate_mps.max(0.0) * dt).max(s.depth_m.min(0.0))
    } else {
        let max_dz = params.max_depth_rate_mps * dt;
        s.depth_m + (want_depth - s.depth_m).max(-max_dz).min(max_dz)
    };

    let [cu, cv] = current_mps;
    let v = 0.5 * (speed0 + speed);
    let (sin_h, cos_h) = crate::math::sincosf(heading);
    *out = VehicleState {
        x_m: s.x_m + (v * sin_h + cu) * dt,
        y_m: s.y_m + (v * cos_h + cv) * dt,
        depth_m: depth,
        heading_rad: heading,
        speed_mps: speed,
        t_s: s.t_s + dt,
    };
}

mod fix;
pub use fix::{DEFAULT_SURFACE_DEPTH_M, DEFAULT_SURFACE_FOR_S, Fix, Surfacing, ascent_time_s};

#[cfg(test)]
pub(crate) mod tests;
