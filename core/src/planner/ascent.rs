//! Ascents to the surface an AUV can fly: forward speed keeps depth authority (the
//! vehicle model gives none below `min_control_speed`), the depth set-point is the
//! surface, and the course is either a circle around a point (the final ascent at the
//! recovery point) or a held heading (the safe ascent).
//!
//! The rule an ascent is held to ([`Env::ascent_valid`]) is the launch dive's exemption
//! turned upward: the band's ceiling does not bind, but no step deepens, and the bounds,
//! the seafloor clearance and the obstacle clearance hold along every step.
//! [`check_ascent`] flies an ascent through the forecast with the vehicle model and
//! checks every step by that rule before the vehicle flies it.

use crate::vehicle::{Helm, VehicleParams, VehicleState, wrap_heading_rad};

use super::Env;

/// Shallower than this the vehicle is at the surface, m.
pub const SURFACE_DEPTH_M: f32 = 0.5;
/// Headings tried for a safe ascent: the current one, then alternately to either side
/// in this many equal steps round the compass.
pub const SAFE_HEADINGS: usize = 12;

/// How an ascent steers.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Course {
    /// Circle `center_m` clockwise at `radius_m`.
    Orbit { center_m: [f32; 2], radius_m: f32 },
    /// Hold a compass heading.
    Heading { heading_rad: f32 },
}

/// An ascent: a course at a speed through the water, toward the surface.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ascent {
    pub course: Course,
    pub speed_mps: f32,
}

/// Why no ascent was found.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AscentFail {
    /// A step broke the ascent rule (the step index).
    Invalid(u32),
    /// The surface was not reached within the steps allowed.
    TooLong,
}

impl Ascent {
    /// The set-point at `s`.
    pub fn helm(&self, s: &VehicleState) -> Helm {
        let heading_rad = match self.course {
            Course::Heading { heading_rad } => heading_rad,
            Course::Orbit { center_m, radius_m } => {
                let (dx, dy) = (center_m[0] - s.x_m, center_m[1] - s.y_m);
                let d = crate::math::sqrtf(dx * dx + dy * dy);
                let to_center = crate::math::atan2f(dx, dy);
                // On the circle: the tangent, center to starboard. Outside it turns in
                // toward the center, inside it turns out.
                let err = (d - radius_m) / radius_m.max(1.0);
                let off = core::f32::consts::FRAC_PI_2 - crate::math::atanf(2.0 * err);
                to_center - off
            }
        };
        Helm {
            heading_rad: wrap_heading_rad(heading_rad),
            speed_mps: self.speed_mps,
            depth_m: 0.0,
        }
    }

    /// The final ascent's circle: twice the tightest turn the vehicle can make (the
    /// turn-rate limit grows with speed up to cruise, so that radius is speed-free).
    pub fn orbit(params: &VehicleParams, center_m: [f32; 2]) -> Ascent {
        let tightest_m = params.cruise_speed_mps / params.max_turn_rate_rad_s.max(1.0e-3);
        Ascent {
            course: Course::Orbit {
                center_m,
                radius_m: (2.0 * tightest_m).max(5.0),
            },
            speed_mps: params.cruise_speed_mps,
        }
    }
}

/// Most steps an ascent from `depth_m` may take: twice the time at the depth rate, and
/// a minute to speed up and turn.
pub fn max_ascent_steps(params: &VehicleParams, depth_m: f32) -> u32 {
    let rate = params.max_depth_rate_mps.max(1.0e-3);
    let s = 2.0 * depth_m.max(0.0) / rate + 60.0;
    let steps = s / params.dt_s.max(1.0e-3);
    if steps.is_finite() && steps < 100_000.0 {
        steps as u32 + 1
    } else {
        100_000
    }
}

/// Flies `ascent` from `start` through the forecast and checks every step by the ascent
/// rule; returns the steps to the surface.
pub fn check_ascent<E: Env + ?Sized>(
    env: &E,
    params: &VehicleParams,
    start: &VehicleState,
    ascent: &Ascent,
) -> Result<u32, AscentFail> {
    let mut s = *start;
    for k in 0..max_ascent_steps(params, start.depth_m) {
        if s.depth_m <= SURFACE_DEPTH_M {
            return Ok(k);
        }
        let next = env.propagate(&s, &ascent.helm(&s));
        if !env.ascent_valid(&s, &next) {
            return Err(AscentFail::Invalid(k));
        }
        s = next;
    }
    Err(AscentFail::TooLong)
}

/// The safe ascent: at cruise speed on the heading nearest the current one whose ascent
/// passes [`check_ascent`]; `None` when none does (then only a buoyant float is left).
pub fn safe_ascent<E: Env + ?Sized>(
    env: &E,
    params: &VehicleParams,
    start: &VehicleState,
) -> Option<Ascent> {
    let step = core::f32::consts::TAU / SAFE_HEADINGS as f32;
    (0..SAFE_HEADINGS).find_map(|i| {
        // 0, +1, -1, +2, -2, ... steps from the current heading.
        let k = i.div_ceil(2) as f32;
        let side = if i % 2 == 1 { 1.0 } else { -1.0 };
        let a = Ascent {
            course: Course::Heading {
                heading_rad: wrap_heading_rad(start.heading_rad + side * k * step),
            },
            speed_mps: params.cruise_speed_mps,
        };
        check_ascent(env, params, start, &a).ok().map(|_| a)
    })
}

/// The final ascent at `center_m`: the orbit when it is clear, else a safe ascent.
pub fn final_ascent<E: Env + ?Sized>(
    env: &E,
    params: &VehicleParams,
    start: &VehicleState,
    center_m: [f32; 2],
) -> Option<Ascent> {
    let orbit = Ascent::orbit(params, center_m);
    match check_ascent(env, params, start, &orbit) {
        Ok(_) => Some(orbit),
        Err(_) => safe_ascent(env, params, start),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::planner::tests::{TestEnv, params};

    fn deep() -> VehicleState {
        VehicleState {
            x_m: 50.0,
            y_m: 50.0,
            depth_m: 40.0,
            heading_rad: 0.0,
            speed_mps: 1.5,
            t_s: 0.0,
        }
    }

    #[test]
    fn the_final_orbit_surfaces_near_its_center_and_never_deepens() {
        let mut p = params();
        p.min_control_speed_mps = 0.5;
        let env = TestEnv {
            p,
            current: [0.1, 0.0],
        };
        let a = Ascent::orbit(&env.p, [50.0, 50.0]);
        let n = check_ascent(&env, &env.p, &deep(), &a).unwrap();
        let mut s = deep();
        let mut far: f32 = 0.0;
        for _ in 0..n {
            let next = env.propagate(&s, &a.helm(&s));
            assert!(next.depth_m <= s.depth_m);
            assert!(next.speed_mps >= 0.5 || next.depth_m <= SURFACE_DEPTH_M);
            s = next;
            far = far.max((s.x_m - 50.0).hypot(s.y_m - 50.0));
        }
        assert!(s.depth_m <= SURFACE_DEPTH_M);
        // Radius 2 x 1.5 / 0.3 = 10 m, with some drift and overshoot.
        assert!(far < 20.0, "{far}");
    }

    #[test]
    fn a_safe_ascent_turns_away_from_the_wall() {
        let env = TestEnv::with_current([0.0, 0.0]);
        // Heading east at x = 80 toward the wall at x = 90 (y < 70), 40 m down.
        let s = VehicleState {
            x_m: 80.0,
            y_m: 30.0,
            heading_rad: core::f32::consts::FRAC_PI_2,
            ..deep()
        };
        let straight = Ascent {
            course: Course::Heading {
                heading_rad: s.heading_rad,
            },
            speed_mps: 1.5,
        };
        assert!(matches!(
            check_ascent(&env, &env.p, &s, &straight),
            Err(AscentFail::Invalid(_))
        ));
        let a = safe_ascent(&env, &env.p, &s).expect("a clear heading");
        assert!(check_ascent(&env, &env.p, &s, &a).is_ok());
        assert_ne!(a, straight);
        // Inside the wall: no step from there is clear, so nothing flies.
        let boxed = VehicleState { x_m: 100.0, ..s };
        assert_eq!(safe_ascent(&env, &env.p, &boxed), None);
    }
}
