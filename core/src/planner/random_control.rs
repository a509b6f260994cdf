//! Random controls: the prior work's tree extension (Plaku 2012, as Syclop and OMPL's
//! `LTLPlanner` extend: sample a control, propagate it for a random duration, keep the
//! valid prefix), selected by `PlannerSettings::extension` = [`EXTENSION_RANDOM`].
//!
//! A control of this vehicle is its helm set-point. From the selected vertex, one is
//! drawn from the planner's seeded stream within the vehicle's limits — a heading
//! uniform on the compass, a speed uniform from `min_control_speed` to `max_speed`, a
//! depth uniform in the altitude band at the vertex (the vertex's depth where the band
//! is undefined) — with a duration uniform from `vertex_every_steps` to `extend_steps`
//! propagation steps. It is then held, open loop: no crab against the current, no
//! seafloor tracking, no target. The steps go through the same vehicle model,
//! currents, validity checks, cuts and vertex rules as a steered extension, and the
//! plan through the same extraction and verifier.
//!
//! A held control travels in the tree vertex and the plan segment in the fields a
//! steered one uses for its target and speed ([`encode`]): the target holds
//! (heading, depth) and the speed is negated. [`held`] reads it back, and
//! [`super::steer::steer`] returns the held set-point for such a segment, so plan
//! extraction and shortcut replays simulate the same steps as the extension did.
//!
//! [`EXTENSION_RANDOM`]: super::settings::EXTENSION_RANDOM

use rand_core::Rng;

use crate::vehicle::{Helm, VehicleParams};

use super::steer::wrap_2pi;

/// One random control: a helm set-point held for `steps` propagation steps.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RandomControl {
    pub helm: Helm,
    pub steps: u16,
}

/// A number uniform in [0, 1) from `rng` (24 bits, as the planner draws them).
fn unit<R: Rng + ?Sized>(rng: &mut R) -> f32 {
    (rng.next_u64() >> 40) as f32 / (1u64 << 24) as f32
}

/// Draws a random control within `p`'s limits: heading uniform in [0, 2 pi), speed
/// uniform in [`min_control_speed`, `max_speed`], depth uniform in `band_m` (the
/// altitude band's depths at the vertex; `depth_now_m` when `None`), duration uniform
/// in [`min_steps`, `max_steps`] (at least one step). Always four draws from `rng`,
/// so the stream after it does not depend on the world.
pub fn sample<R: Rng + ?Sized>(
    rng: &mut R,
    p: &VehicleParams,
    band_m: Option<[f32; 2]>,
    depth_now_m: f32,
    min_steps: u16,
    max_steps: u16,
) -> RandomControl {
    let heading_rad = wrap_2pi(unit(rng) * core::f32::consts::TAU);
    let lo = p.min_control_speed_mps.max(0.0);
    let hi = p.max_speed_mps.max(lo);
    // min/max, not clamp: clamp's NaN and order asserts are panic paths.
    let speed_mps = (lo + unit(rng) * (hi - lo)).max(lo).min(hi);
    let u = unit(rng);
    let depth_m = match band_m {
        Some([a, b]) if a <= b => (a + u * (b - a)).max(a).min(b),
        _ => depth_now_m,
    };
    let max = max_steps.max(1);
    let min = min_steps.max(1).min(max);
    let span = u64::from(max - min) + 1;
    let k = rng.next_u64().checked_rem(span).unwrap_or(0);
    let steps = min.saturating_add(u16::try_from(k).unwrap_or(0)).min(max);
    RandomControl {
        helm: Helm {
            heading_rad,
            speed_mps,
            depth_m,
        },
        steps,
    }
}

/// The (target, speed) a tree vertex and a plan segment carry for the held `helm`:
/// target (heading, depth), speed negated (negative zero too, so a zero speed stays
/// marked). No steered extension has a negative speed.
pub fn encode(helm: &Helm) -> ([f32; 2], f32) {
    ([helm.heading_rad, helm.depth_m], -helm.speed_mps.abs())
}

/// The held set-point a (target, speed) of [`encode`] carries; `None` for a steered
/// segment (a non-negative speed).
#[inline]
pub fn held(target: [f32; 2], speed_mps: f32) -> Option<Helm> {
    speed_mps.is_sign_negative().then_some(Helm {
        heading_rad: target[0],
        speed_mps: -speed_mps,
        depth_m: target[1],
    })
}

#[cfg(test)]
mod tests {
    extern crate std;

    use super::*;
    use crate::planner::settings::EXTENSION_RANDOM;
    use crate::planner::tests::{Fixture, TestEnv, owned};
    use crate::planner::{Env, GUIDE_LEAD, Planner, PlannerSettings, PlannerStatus, verify};
    use rand_core::SeedableRng;
    use rand_xoshiro::Xoshiro256PlusPlus;
    use std::vec::Vec;

    fn draws(seed: u64, n: usize) -> Vec<RandomControl> {
        let p = TestEnv::with_current([0.0, 0.0]).p;
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
        (0..n)
            .map(|_| sample(&mut rng, &p, Some([30.0, 45.0]), 37.0, 8, 80))
            .collect()
    }

    #[test]
    fn controls_are_reproducible_from_the_seed_and_within_the_limits() {
        let p = TestEnv::with_current([0.0, 0.0]).p;
        let a = draws(7, 500);
        assert_eq!(a, draws(7, 500));
        assert_ne!(a, draws(8, 500));
        for c in &a {
            let h = c.helm;
            assert!(
                (0.0..core::f32::consts::TAU).contains(&h.heading_rad),
                "{h:?}"
            );
            assert!(
                (p.min_control_speed_mps..=p.max_speed_mps).contains(&h.speed_mps),
                "{h:?}"
            );
            assert!((30.0..=45.0).contains(&h.depth_m), "{h:?}");
            assert!((8..=80).contains(&c.steps), "{c:?}");
        }
        // The draws cover the ranges, not one corner of them.
        let max = |f: fn(&RandomControl) -> f32| a.iter().map(f).fold(f32::MIN, f32::max);
        let min = |f: fn(&RandomControl) -> f32| a.iter().map(f).fold(f32::MAX, f32::min);
        assert!(max(|c| c.helm.heading_rad) - min(|c| c.helm.heading_rad) > 5.5);
        assert!(max(|c| c.steps as f32) - min(|c| c.steps as f32) > 60.0);
        // No band: the vertex's depth. Degenerate step ranges: one step at least.
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(1);
        let c = sample(&mut rng, &p, None, 12.5, 0, 0);
        assert_eq!((c.helm.depth_m, c.steps), (12.5, 1));
        let c = sample(&mut rng, &p, None, 12.5, 90, 80);
        assert_eq!(c.steps, 80);
    }

    #[test]
    fn the_encoding_round_trips_and_steered_segments_are_not_held() {
        for c in draws(3, 50) {
            let (t, s) = encode(&c.helm);
            assert_eq!(held(t, s), Some(c.helm));
        }
        let stop = Helm {
            heading_rad: 1.0,
            speed_mps: 0.0,
            depth_m: 20.0,
        };
        let (t, s) = encode(&stop);
        assert_eq!(held(t, s).map(|h| h.speed_mps), Some(0.0));
        assert_eq!(held([10.0, 20.0], 1.5), None);
        assert_eq!(held([10.0, 20.0], 0.0), None);
    }

    /// The lead guide with random controls solves the two-area coverage test world
    /// (with a cross current): the same plan again from the same seed, every segment a
    /// held control and every set-point within the vehicle's limits, the plan accepted
    /// by the verifier.
    #[test]
    fn a_random_control_search_is_reproducible_and_verified() {
        let e = TestEnv::with_current([0.2, 0.0]);
        let fx = Fixture::new(&e);
        let (dec, dfa) = (fx.dec(), fx.dfa());
        let run = |seed: u64| {
            let settings = PlannerSettings {
                seed,
                max_iterations: 200_000,
                // No shortcuts: those steer; every segment is then a random control.
                improve_iterations: 0,
                guide: GUIDE_LEAD,
                extension: EXTENSION_RANDOM,
                ..Default::default()
            };
            let mut st = owned(4096, 60_000, 4000, 8000, 2000);
            let mut p = Planner::new(&e, &dfa, &dec, &e.p, &settings, st.storage()).unwrap();
            assert_eq!(p.run(), PlannerStatus::Solved, "{:?}", p.stats());
            let plan = p.plan().unwrap();
            assert!(
                plan.segments
                    .iter()
                    .all(|s| held(s.target_m, s.speed_mps).is_some())
            );
            plan.steps.to_vec()
        };
        let a = run(5);
        assert_eq!(a, run(5));
        assert_ne!(a, run(6));
        verify(&e, &dfa, &e.p, &e.p.start, &a, 3.0).unwrap();
        let p = &e.p;
        let band = e.band_depth_range_m(0.0, 0.0).unwrap();
        for s in a.iter().take(a.len() - 1) {
            let h = s.helm;
            assert!(
                (p.min_control_speed_mps..=p.max_speed_mps).contains(&h.speed_mps),
                "{h:?}"
            );
            assert!(
                (0.0..core::f32::consts::TAU).contains(&h.heading_rad),
                "{h:?}"
            );
            assert!((band[0]..=band[1]).contains(&h.depth_m), "{h:?}");
        }
    }
}
