//! Test fixtures of the planner (a small synthetic world, its decomposition and
//! storage) and the planner's own tests.

use super::*;
use crate::decomposition::{DecompositionKind, DecompositionParts, NO_REGION, RegionGrid};
use crate::dfa::Label;
use crate::le::SliceSink;
use crate::planner::abstraction::tests::coverage2;
use crate::vehicle::{Fix, Helm, Surfacing, VehicleState};
use std::vec;
use std::vec::Vec;

extern crate std;

/// A flat 200 x 100 m world, seafloor at 50 m, a wall x in [90, 110], y < 70,
/// area a at x, y in [20, 40] x [60, 80], b at [160, 180] x [10, 30].
pub(crate) struct TestEnv {
    pub p: VehicleParams,
    pub current: [f32; 2],
}

const FLOOR: f32 = 50.0;
const AREAS: [[f32; 4]; 2] = [[20.0, 40.0, 60.0, 80.0], [160.0, 180.0, 10.0, 30.0]];

fn wall(x: f32, y: f32, margin: f32) -> bool {
    x > 90.0 - margin && x < 110.0 + margin && y < 70.0 + margin
}

impl Env for TestEnv {
    fn current_mps(&self, _: f32, _: f32, _: f32, _: f32) -> [f32; 2] {
        self.current
    }
    fn max_current_mps(&self) -> f32 {
        libm::sqrtf(self.current[0] * self.current[0] + self.current[1] * self.current[1])
    }
    fn label(&self, x: f32, y: f32, _: f32) -> Label {
        let mut l = 0;
        for (i, a) in AREAS.iter().enumerate() {
            if x >= a[0] && x <= a[1] && y >= a[2] && y <= a[3] {
                l |= 1 << i;
            }
        }
        l
    }
    fn band_depth_range_m(&self, _: f32, _: f32) -> Option<[f32; 2]> {
        Some([FLOOR - self.p.altitude_max_m, FLOOR - self.p.altitude_min_m])
    }
    fn in_band(&self, s: &VehicleState) -> bool {
        let alt = FLOOR - s.depth_m;
        alt >= self.p.altitude_min_m && alt <= self.p.altitude_max_m
    }
    fn valid(&self, s: &VehicleState, band: bool) -> bool {
        let inside = s.x_m >= 0.0 && s.x_m <= 200.0 && s.y_m >= 0.0 && s.y_m <= 100.0;
        let alt = FLOOR - s.depth_m;
        let depth_ok = if band {
            self.in_band(s)
        } else {
            alt >= self.p.altitude_min_m
        };
        inside && depth_ok && s.depth_m >= 0.0 && !wall(s.x_m, s.y_m, self.p.clearance_m)
    }
    fn segment_valid(&self, a: &VehicleState, b: &VehicleState, band: bool) -> bool {
        let m = VehicleState {
            x_m: 0.5 * (a.x_m + b.x_m),
            y_m: 0.5 * (a.y_m + b.y_m),
            depth_m: 0.5 * (a.depth_m + b.depth_m),
            ..*b
        };
        self.valid(&m, band) && self.valid(b, band || self.in_band(b))
    }
    fn area_box_m(&self, i: usize) -> Option<[f32; 4]> {
        AREAS.get(i).map(|a| [a[0], a[2], a[1], a[3]])
    }
    fn area_holds_inset(&self, i: usize, x: f32, y: f32, inset: f32) -> bool {
        AREAS.get(i).is_some_and(|a| {
            x >= a[0] + inset && x <= a[1] - inset && y >= a[2] + inset && y <= a[3] - inset
        })
    }
    fn clear_by(&self, a: &VehicleState, b: &VehicleState, margin_m: f32) -> bool {
        let (mx, my) = (0.5 * (a.x_m + b.x_m), 0.5 * (a.y_m + b.y_m));
        !wall(mx, my, margin_m) && !wall(b.x_m, b.y_m, margin_m)
    }
    fn propagate(&self, s: &VehicleState, h: &Helm) -> VehicleState {
        let p = &self.p;
        let dt = p.dt_s;
        let dv = (h.speed_mps - s.speed_mps).clamp(-p.max_decel_mps2 * dt, p.max_accel_mps2 * dt);
        let speed = s.speed_mps + dv;
        let rate = p.max_turn_rate_rad_s * (speed / p.cruise_speed_mps).min(1.0);
        let mut dh = h.heading_rad - s.heading_rad;
        let pi = core::f32::consts::PI;
        while dh > pi {
            dh -= 2.0 * pi;
        }
        while dh < -pi {
            dh += 2.0 * pi;
        }
        let heading = steer::wrap_2pi(s.heading_rad + dh.clamp(-rate * dt, rate * dt));
        let dd =
            (h.depth_m - s.depth_m).clamp(-p.max_depth_rate_mps * dt, p.max_depth_rate_mps * dt);
        VehicleState {
            x_m: s.x_m + (speed * libm::sinf(heading) + self.current[0]) * dt,
            y_m: s.y_m + (speed * libm::cosf(heading) + self.current[1]) * dt,
            depth_m: s.depth_m + dd,
            heading_rad: heading,
            speed_mps: speed,
            t_s: s.t_s + dt,
        }
    }
}

pub(crate) fn params() -> VehicleParams {
    VehicleParams {
        max_speed_mps: 2.0,
        cruise_speed_mps: 1.5,
        max_accel_mps2: 0.5,
        max_decel_mps2: 0.5,
        max_turn_rate_rad_s: 0.3,
        max_depth_rate_mps: 1.0,
        dt_s: 1.0,
        altitude_min_m: 5.0,
        altitude_max_m: 20.0,
        clearance_m: 2.0,
        nav_uncertainty_m: 0.0,
        visit_areas: 0,
        avoid_areas: 0,
        endurance_s: None,
        recovery_m: None,
        recovery_by_s: None,
        start: VehicleState {
            x_m: 10.0,
            y_m: 10.0,
            depth_m: 0.0,
            heading_rad: 0.0,
            speed_mps: 0.0,
            t_s: 0.0,
        },
        min_control_speed_mps: 0.5,
        buoyancy_rate_mps: 0.1,
        nav_gap_s: 5.0,
        energy_wh: None,
        reserve: 0.2,
        hotel_w: 30.0,
        propulsion_w_at_cruise: 15.0,
        surfacing: Surfacing::OFF,
        start_fix: Fix::FRESH,
        start_task: crate::world::Task::OUTSIDE,
    }
}

/// A 4-adjacent grid decomposition of the test world with `cell` m cells.
pub(crate) fn grid_decomposition(env: &TestEnv, cell: f32) -> Vec<u8> {
    let nx = (200.0 / cell) as usize;
    let ny = (100.0 / cell) as usize;
    let mut id = vec![NO_REGION; nx * ny];
    let mut centers = Vec::new();
    let mut labels = Vec::new();
    for j in 0..ny {
        for i in 0..nx {
            let c = [(i as f32 + 0.5) * cell, (j as f32 + 0.5) * cell];
            if !wall(c[0], c[1], 0.0) {
                id[j * nx + i] = centers.len() as u16;
                centers.push(c);
                labels.push(env.label(c[0], c[1], 40.0));
            }
        }
    }
    let mut adj_start = vec![0u32];
    let mut adj = Vec::new();
    let mut lens = Vec::new();
    for j in 0..ny {
        for i in 0..nx {
            if id[j * nx + i] == NO_REGION {
                continue;
            }
            let nb = [(0, -1), (-1, 0), (1, 0), (0, 1)];
            for (di, dj) in nb {
                let (a, b) = (i as i32 + di, j as i32 + dj);
                if a < 0 || b < 0 || a >= nx as i32 || b >= ny as i32 {
                    continue;
                }
                let q = id[b as usize * nx + a as usize];
                if q != NO_REGION {
                    adj.push(q);
                    lens.push(cell);
                }
            }
            adj_start.push(adj.len() as u32);
        }
    }
    let parts = DecompositionParts {
        kind: DecompositionKind::Grid,
        grid: RegionGrid {
            nx: nx as u16,
            ny: ny as u16,
            x0_m: 0.0,
            y0_m: 0.0,
            dx_m: cell,
            dy_m: cell,
        },
        centers: &centers,
        labels: &labels,
        reach: &labels,
        adj_start: &adj_start,
        adj: &adj,
        adj_len_m: &lens,
        cells: &id,
    };
    let mut buf = vec![0u8; 1 << 16];
    let mut s = SliceSink::new(&mut buf);
    parts.emit(&mut s).unwrap();
    let n = s.len;
    buf.truncate(n);
    buf
}

pub(crate) type OwnedStorage = super::storage::OwnedStorage;

/// Storage for the test worlds: the abstraction and the search at the sizes given,
/// the DFA's arrays roomy.
impl TestEnv {
    /// The test world with the default vehicle and a uniform current.
    pub(crate) fn with_current(current: [f32; 2]) -> TestEnv {
        TestEnv {
            p: params(),
            current,
        }
    }
}

/// The test world's 10 m grid decomposition and the two-area coverage DFA, as
/// table bytes the views borrow.
pub(crate) struct Fixture {
    db: Vec<u8>,
    fb: [u8; 256],
    m: usize,
}

impl Fixture {
    pub(crate) fn new(env: &TestEnv) -> Fixture {
        let mut fb = [0u8; 256];
        let m = coverage2(&mut fb);
        Fixture {
            db: grid_decomposition(env, 10.0),
            fb,
            m,
        }
    }
    pub(crate) fn dec(&self) -> Decomposition<'_> {
        Decomposition::decode(&self.db).unwrap()
    }
    pub(crate) fn dfa(&self) -> Dfa<'_> {
        Dfa::decode(&self.fb[..self.m]).unwrap()
    }
}

pub(crate) fn owned(
    abstract_states: usize,
    vertices: usize,
    classes: usize,
    steps: usize,
    segs: usize,
) -> OwnedStorage {
    OwnedStorage::new(super::Sizes {
        abstract_states,
        layer_states: abstract_states,
        regions: 1024,
        dfa_states: 1024,
        dfa_transitions: 1023,
        tree_vertices: vertices,
        classes,
        plan_steps: steps,
        plan_segments: segs,
        lead_words: LEAD_WORDS_PER_STATE * abstract_states,
        tuples: 0,
    })
}

fn solve(env: &TestEnv, seed: u64, st: &mut OwnedStorage) -> (PlannerStatus, Vec<PlanStep>, Stats) {
    solve_guided(env, seed, st, GUIDE_CLASSES)
}

fn solve_guided(
    env: &TestEnv,
    seed: u64,
    st: &mut OwnedStorage,
    guide: u8,
) -> (PlannerStatus, Vec<PlanStep>, Stats) {
    let fx = Fixture::new(env);
    let (dec, dfa) = (fx.dec(), fx.dfa());
    let settings = PlannerSettings {
        seed,
        max_iterations: 20_000,
        guide,
        ..Default::default()
    };
    match Planner::new(env, &dfa, &dec, &env.p, &settings, st.storage()) {
        Ok(mut p) => {
            let s = p.run();
            let steps = p.plan().map(|pl| pl.steps.to_vec()).unwrap_or_default();
            (s, steps, p.stats())
        }
        Err(s) => (s, Vec::new(), Stats::default()),
    }
}

fn big() -> OwnedStorage {
    owned(4096, 20_000, 4000, 4000, 1000)
}

#[test]
fn solves_coverage_around_a_wall_with_current_and_verifies() {
    for (seed, current) in [(1, [0.0, 0.0]), (2, [0.3, -0.2]), (3, [-0.4, 0.0])] {
        let env = TestEnv::with_current(current);
        let (s, steps, stats) = solve(&env, seed, &mut big());
        assert_eq!(s, PlannerStatus::Solved, "seed {seed}: {stats:?}");
        let last = steps.last().unwrap();
        assert_eq!(last.dfa_state, 3);
        // Independent re-check.
        let mut fb = [0u8; 256];
        let m = coverage2(&mut fb);
        let dfa = Dfa::decode(&fb[..m]).unwrap();
        verify(&env, &dfa, &env.p, &env.p.start, &steps, 3.0).unwrap();
        // Both areas were visited on the way.
        assert!(steps.iter().any(|p| p.label & 1 != 0));
        assert!(steps.iter().any(|p| p.label & 2 != 0));
    }
}

#[test]
fn lead_following_solves_and_verifies_and_needs_its_storage() {
    for (seed, current) in [(1, [0.0, 0.0]), (2, [0.3, -0.2])] {
        let env = TestEnv::with_current(current);
        let (s, steps, stats) = solve_guided(&env, seed, &mut big(), GUIDE_LEAD);
        assert_eq!(s, PlannerStatus::Solved, "seed {seed}: {stats:?}");
        let mut fb = [0u8; 256];
        let m = coverage2(&mut fb);
        let dfa = Dfa::decode(&fb[..m]).unwrap();
        verify(&env, &dfa, &env.p, &env.p.start, &steps, 3.0).unwrap();
        assert!(steps.iter().any(|p| p.label & 1 != 0));
        assert!(steps.iter().any(|p| p.label & 2 != 0));
    }
    let env = TestEnv::with_current([0.0, 0.0]);
    let mut st = big();
    st.lead.truncate(10);
    assert_eq!(
        solve_guided(&env, 1, &mut st, GUIDE_LEAD).0,
        PlannerStatus::CapacityExhausted(Capacity::AbstractStates)
    );
    // The class guide does not touch the lead storage.
    assert_eq!(solve(&env, 1, &mut st).0, PlannerStatus::Solved);
}

#[test]
fn same_seed_same_plan_and_tampering_is_caught() {
    let env = TestEnv::with_current([0.2, 0.1]);
    let (_, a, _) = solve(&env, 7, &mut big());
    let (_, b, _) = solve(&env, 7, &mut big());
    assert!(!a.is_empty());
    assert_eq!(a, b);
    let mut fb = [0u8; 256];
    let m = coverage2(&mut fb);
    let dfa = Dfa::decode(&fb[..m]).unwrap();
    let mut t = a.clone();
    t[20].helm.speed_mps = 0.0;
    assert_eq!(
        verify(&env, &dfa, &env.p, &env.p.start, &t, 3.0)
            .unwrap_err()
            .kind,
        VerifyErrorKind::StateMismatch
    );
    let mut t = a.clone();
    t[3].dfa_state = 3;
    assert!(verify(&env, &dfa, &env.p, &env.p.start, &t, 3.0).is_err());
    let t = &a[..a.len() - 1];
    assert_eq!(
        verify(&env, &dfa, &env.p, &env.p.start, t, 3.0)
            .unwrap_err()
            .kind,
        VerifyErrorKind::NotAccepting
    );
}

#[test]
fn a_reused_abstraction_gives_the_same_plan() {
    let env = TestEnv::with_current([0.2, 0.1]);
    let fx = Fixture::new(&env);
    let (dec, dfa) = (fx.dec(), fx.dfa());
    let settings = PlannerSettings::default();
    let mut st = big();
    let plan = |reuse: bool, st: &mut OwnedStorage| {
        let mut p =
            Planner::new_reusing(&env, &dfa, &dec, &env.p, &settings, st.storage(), reuse).unwrap();
        assert_eq!(p.run(), PlannerStatus::Solved);
        p.plan().unwrap().steps.to_vec()
    };
    let fresh = plan(false, &mut st);
    // The tree and plan storage were used in between; only the heuristic is kept.
    assert_eq!(plan(true, &mut st), fresh);
    // A clobbered heuristic misguides the search, but whatever it finds verifies.
    st.h.iter_mut().for_each(|h| *h = 0.0);
    let mut p =
        Planner::new_reusing(&env, &dfa, &dec, &env.p, &settings, st.storage(), true).unwrap();
    if p.run() == PlannerStatus::Solved {
        let steps = p.plan().unwrap().steps;
        verify(&env, &dfa, &env.p, &env.p.start, steps, 3.0).unwrap();
    }
}

#[test]
fn recovery_and_endurance() {
    let mut p = params();
    p.recovery_m = Some([15.0, 15.0]);
    let env = TestEnv {
        p,
        current: [0.0, 0.0],
    };
    let (s, steps, _) = solve(&env, 1, &mut big());
    assert_eq!(s, PlannerStatus::Solved);
    let end = steps.last().unwrap().state;
    assert!((end.x_m - 15.0).hypot(end.y_m - 15.0) <= 3.0);
    // Far too little endurance is known infeasible up front.
    let mut p = params();
    p.endurance_s = Some(20.0);
    let env = TestEnv {
        p,
        current: [0.0, 0.0],
    };
    assert_eq!(
        solve(&env, 1, &mut big()).0,
        PlannerStatus::EnduranceExceeded
    );
    // A generous endurance still solves, and the plan respects it.
    let mut p = params();
    p.endurance_s = Some(2000.0);
    let env = TestEnv {
        p,
        current: [0.0, 0.0],
    };
    let (s, steps, _) = solve(&env, 1, &mut big());
    assert_eq!(s, PlannerStatus::Solved);
    let need_s = steps.last().unwrap().state.t_s;
    assert!(need_s <= 2000.0);
    // Between the up-front bound and what a plan needs, the search itself fails,
    // small storage or not, and names the endurance (not the full tree).
    for mut st in [big(), owned(4096, 3000, 4000, 4000, 1000)] {
        let mut p = params();
        p.endurance_s = Some(0.75 * need_s);
        let env = TestEnv {
            p,
            current: [0.0, 0.0],
        };
        let (s, _, stats) = solve(&env, 1, &mut st);
        assert_eq!(s, PlannerStatus::EnduranceExceeded, "{stats:?}");
        assert!(stats.endurance_cuts > 0, "{stats:?}");
    }
}

#[test]
fn bad_starts_are_reported() {
    let mut p = params();
    p.start.x_m = 100.0;
    p.start.y_m = 10.0;
    let env = TestEnv {
        p,
        current: [0.0, 0.0],
    };
    assert_eq!(
        solve(&env, 1, &mut big()).0,
        PlannerStatus::InfeasibleStart(StartProblem::Invalid)
    );
    let mut p = params();
    p.start.depth_m = 49.0;
    let env = TestEnv {
        p,
        current: [0.0, 0.0],
    };
    assert_eq!(
        solve(&env, 1, &mut big()).0,
        PlannerStatus::InfeasibleStart(StartProblem::Invalid)
    );
}

#[test]
fn tiny_storage_gives_a_status_never_a_panic() {
    let env = TestEnv::with_current([0.0, 0.0]);
    let cases = [
        (
            owned(100, 20_000, 4000, 4000, 1000),
            Capacity::AbstractStates,
        ),
        (owned(4096, 30, 4000, 4000, 1000), Capacity::TreeVertices),
        (owned(4096, 20_000, 5, 4000, 1000), Capacity::Classes),
        (owned(4096, 20_000, 4000, 20, 1000), Capacity::PlanSteps),
        (owned(4096, 20_000, 4000, 4000, 2), Capacity::PlanSegments),
    ];
    for (mut st, cap) in cases {
        assert_eq!(
            solve(&env, 1, &mut st).0,
            PlannerStatus::CapacityExhausted(cap)
        );
    }
    let mut st = owned(4096, 20_000, 4000, 4000, 1000);
    st.vertices.clear();
    assert_eq!(
        solve(&env, 1, &mut st).0,
        PlannerStatus::CapacityExhausted(Capacity::TreeVertices)
    );
}

#[test]
fn budgeted_steps_interleave() {
    let env = TestEnv::with_current([0.0, 0.0]);
    let fx = Fixture::new(&env);
    let (dec, dfa) = (fx.dec(), fx.dfa());
    let settings = PlannerSettings::default();
    let mut st = big();
    let mut p = Planner::new(&env, &dfa, &dec, &env.p, &settings, st.storage()).unwrap();
    assert_eq!(p.step(1), PlannerStatus::BudgetExhausted);
    assert!(p.plan().is_none());
    let mut calls = 1;
    let mut saw_improving = false;
    loop {
        let s = p.step(5);
        calls += 1;
        saw_improving |= s == PlannerStatus::Improving;
        if s.is_final() {
            assert_eq!(s, PlannerStatus::Solved);
            break;
        }
    }
    assert!(calls > 2 && saw_improving);
    let plan = p.plan().unwrap();
    assert!(plan.waypoints().count() == plan.segments.len());
    assert!(plan.cost.duration_s > 0.0 && plan.cost.length_m > 0.0);
}

#[test]
fn a_suspended_planner_resumes_to_the_same_plan() {
    let fx = Fixture::new(&TestEnv::with_current([0.0; 2]));
    let (dec, dfa) = (fx.dec(), fx.dfa());
    for (seed, current, guide) in [
        (1, [0.0, 0.0], GUIDE_CLASSES),
        (3, [0.3, -0.2], GUIDE_CLASSES),
        (2, [0.1, 0.1], GUIDE_LEAD),
    ] {
        let env = TestEnv::with_current(current);
        let settings = PlannerSettings {
            seed,
            max_iterations: 20_000,
            guide,
            ..Default::default()
        };
        let mut st = big();
        let mut whole = Planner::new(&env, &dfa, &dec, &env.p, &settings, st.storage()).unwrap();
        assert_eq!(whole.run(), PlannerStatus::Solved);
        let (want, want_stats) = (whole.plan().unwrap().steps.to_vec(), whole.stats());

        // The same search a few iterations per slice, the planner dropped between
        // slices (as the vehicle's loop does) and resumed from its scalars.
        let mut st = big();
        let p = Planner::new(&env, &dfa, &dec, &env.p, &settings, st.storage()).unwrap();
        let mut held = p.suspend();
        let mut slices = 0;
        let got = loop {
            let mut p =
                Planner::resume(&env, &dfa, &dec, &env.p, &settings, st.storage(), &held).unwrap();
            let s = p.step(3);
            slices += 1;
            if s.is_final() {
                assert_eq!(s, PlannerStatus::Solved);
                assert_eq!(p.stats(), want_stats);
                break p.plan().unwrap().steps.to_vec();
            }
            held = p.suspend();
        };
        assert!(slices > 10, "{slices}");
        assert_eq!(got, want, "seed {seed}");
    }
}

#[test]
fn a_resume_beyond_its_storage_is_a_capacity_status() {
    let env = TestEnv::with_current([0.0; 2]);
    let fx = Fixture::new(&env);
    let (dec, dfa) = (fx.dec(), fx.dfa());
    let settings = PlannerSettings::default();
    let mut st = big();
    let mut p = Planner::new(&env, &dfa, &dec, &env.p, &settings, st.storage()).unwrap();
    p.step(50);
    let held = p.suspend();
    let mut small = owned(4096, 4, 4000, 4000, 1000);
    let r = Planner::resume(&env, &dfa, &dec, &env.p, &settings, small.storage(), &held);
    assert!(matches!(r, Err(PlannerStatus::CapacityExhausted(_))));
}

#[test]
fn a_sliced_verification_gives_the_whole_verdict() {
    let env = TestEnv::with_current([0.2, -0.1]);
    let fx = Fixture::new(&env);
    let (dec, dfa) = (fx.dec(), fx.dfa());
    let settings = PlannerSettings {
        seed: 4,
        max_iterations: 20_000,
        ..Default::default()
    };
    let mut st = big();
    let mut p = Planner::new(&env, &dfa, &dec, &env.p, &settings, st.storage()).unwrap();
    assert_eq!(p.run(), PlannerStatus::Solved);
    let plan = p.plan().unwrap().steps.to_vec();
    let r = settings.reach_radius_m;
    let start = env.p.start;
    let sliced = |steps: &[PlanStep], per: usize| {
        let mut v = Verifier::new();
        let mut calls = 0;
        loop {
            calls += 1;
            match v.step(&env, &dfa, &env.p, &start, steps, r, per) {
                Ok(true) => return (Ok(()), calls),
                Ok(false) => assert!(v.checked() < steps.len()),
                Err(e) => return (Err(e), calls),
            }
        }
    };
    let (whole, calls) = sliced(&plan, 3);
    assert_eq!(whole, Ok(()));
    assert_eq!(calls, plan.len().div_ceil(3), "3 steps a call");
    // Corrupted anywhere, it fails at the same step and for the same reason.
    for k in (0..plan.len()).step_by(7) {
        let mut bad = plan.clone();
        bad[k].state.x_m += 1.0;
        let want = verify(&env, &dfa, &env.p, &start, &bad, r);
        assert!(want.is_err(), "step {k}");
        for per in [1, 5, 64] {
            assert_eq!(sliced(&bad, per).0, want, "step {k}, {per} a call");
        }
    }
}

#[test]
fn a_budget_in_units_slices_the_search_and_the_improvement() {
    let env = TestEnv::with_current([0.2, -0.1]);
    let fx = Fixture::new(&env);
    let (dec, dfa) = (fx.dec(), fx.dfa());
    let settings = PlannerSettings {
        seed: 2,
        max_iterations: 20_000,
        ..Default::default()
    };
    let mut st = big();
    let mut p = Planner::new(&env, &dfa, &dec, &env.p, &settings, st.storage()).unwrap();
    let mut items = 0u64;
    let mut units = 0u64;
    loop {
        let before = p.stats();
        let s = p.step(40);
        let after = p.stats();
        let n = u64::from(after.iterations - before.iterations)
            + u64::from(after.improve_iterations - before.improve_iterations);
        items += n;
        units += u64::from(p.last_units());
        // Never more than the budget plus the one item that crossed it (at most one
        // extension, attempt, extraction or verification: a few hundred steps here).
        assert!(
            p.last_units() <= 40 + 2000 / STEPS_PER_UNIT,
            "{}",
            p.last_units()
        );
        if s.is_final() {
            assert_eq!(s, PlannerStatus::Solved);
            break;
        }
        assert!(
            p.last_units() >= 40,
            "a slice short of its budget: {}",
            p.last_units()
        );
    }
    // Items with long simulations cost more than one unit each.
    assert!(units > items, "{units} units for {items} items");
}

/// The stretches under water and the stays at the surface of a trace, counted
/// straight from its depths (not through [`Fix`]): the check a GPS log would give.
fn stretches(
    steps: &[PlanStep],
    surface_depth_m: f32,
    surface_for_s: f32,
    dt_s: f32,
) -> (Vec<f32>, Vec<f32>) {
    // Time deeper than the surface depth since the last stay of at least
    // `surface_for_s` (the launch counts as one); shorter stays split nothing.
    let (mut under, mut fixes) = (vec![0.0f32], Vec::new());
    let mut stay = 0.0f32;
    for p in steps.iter().skip(1) {
        if p.state.depth_m <= surface_depth_m {
            stay += dt_s;
            continue;
        }
        if stay + 0.5 * dt_s >= surface_for_s {
            fixes.push(stay);
            under.push(0.0);
        }
        stay = 0.0;
        if let Some(u) = under.last_mut() {
            *u += dt_s;
        }
    }
    under.retain(|u| *u > 0.0);
    (under, fixes)
}

#[test]
fn periodic_surfacing_bounds_every_stretch_under_water_and_each_fix_lasts() {
    let mut fb = [0u8; 256];
    let m = coverage2(&mut fb);
    let dfa = Dfa::decode(&fb[..m]).unwrap();
    let mut env = TestEnv::with_current([0.1, 0.0]);
    // Without the limit the plan stays under water longer than it will be allowed.
    let (s, free, _) = solve(&env, 3, &mut big());
    assert_eq!(s, PlannerStatus::Solved);
    let (under, _) = stretches(&free, 0.5, 10.0, 1.0);
    let longest_free = under.iter().copied().fold(0.0, f32::max);
    let every = 100.0;
    assert!(longest_free > every, "{longest_free}");
    env.p.surfacing = Surfacing {
        every_s: Some(every),
        for_s: 10.0,
        depth_m: 0.5,
        nav_drift_mps: 0.0,
    };
    let mut solved = 0;
    for seed in 1..=4 {
        let (s, steps, stats) = solve(&env, seed, &mut big());
        if s != PlannerStatus::Solved {
            continue;
        }
        solved += 1;
        verify(&env, &dfa, &env.p, &env.p.start, &steps, 3.0).unwrap();
        let (under, fixes) = stretches(&steps, 0.5, 10.0, 1.0);
        assert!(!fixes.is_empty(), "seed {seed}: no fix ({stats:?})");
        for (k, u) in under.iter().enumerate() {
            assert!(*u <= every, "seed {seed}: stretch {k} lasted {u} s");
        }
        assert!(steps.iter().any(|p| p.label & 1 != 0));
        assert!(steps.iter().any(|p| p.label & 2 != 0));
        // The verifier counts the same way: the plan, with the limit tightened below
        // its longest stretch, is refused.
        let mut tight = env.p;
        let longest = under.iter().copied().fold(0.0, f32::max);
        tight.surfacing.every_s = Some(longest - 2.0);
        let strict = TestEnv { p: tight, ..env };
        let e = verify(&strict, &dfa, &tight, &tight.start, &steps, 3.0).unwrap_err();
        assert_eq!(e.kind, VerifyErrorKind::FixOverdue);
    }
    assert!(solved >= 3, "{solved} of 4 seeds solved");
}

#[test]
fn drift_grows_the_margin_kept_from_obstacles_until_a_fix() {
    // A vehicle under water long enough for its drift margin to exceed the gap to the
    // wall cannot pass it; a plan with drift keeps the grown margin everywhere.
    let mut fb = [0u8; 256];
    let m = coverage2(&mut fb);
    let dfa = Dfa::decode(&fb[..m]).unwrap();
    let mut env = TestEnv::with_current([0.0, 0.0]);
    env.p.surfacing.nav_drift_mps = 0.02;
    let (s, steps, _) = solve(&env, 2, &mut big());
    assert_eq!(s, PlannerStatus::Solved);
    verify(&env, &dfa, &env.p, &env.p.start, &steps, 3.0).unwrap();
    let mut fix = env.p.start_fix;
    for w in steps.windows(2) {
        fix = fix.after(&env.p, &w[1].state);
        let margin = env.p.clearance_m + 0.02 * fix.underwater_s;
        assert!(!wall(w[1].state.x_m, w[1].state.y_m, margin - 1.0e-3));
    }
}
