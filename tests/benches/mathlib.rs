//! Math backends: libm (the core's default) against micromath's f32 approximations
//! (`auvplan-core/micromath`), for issue 14.
//!
//! `cargo bench -p auvplan-tests --bench mathlib` (the core on libm) and
//! `cargo bench -p auvplan-tests --bench mathlib --features auvplan-core/micromath`
//! (the core on micromath). Each run prints:
//! (a) ns/call of every function the core takes from `core::math`, libm vs micromath on
//!     the same inputs (both backends called directly, whatever the core is built with);
//! (b) their max absolute and relative error against f64 over the vehicle's domain;
//! (c) the core's vehicle step, validity and label queries with the compiled backend;
//! (d) coverage-10 planned with the compiled core, its helm schedule re-flown with an
//!     exact (libm) vehicle step: position divergence and validity verdicts.
//!
//! `MATHLIB_RUNS=N` timing repeats (median taken; default 15).

use std::hint::black_box;
use std::time::Instant;

use auvplan_core::dfa::Dfa;
use auvplan_core::planner::{Env, PlanStep, WorldEnv, verify};
use auvplan_core::vehicle::{self, Helm, VehicleParams, VehicleState};
use auvplan_core::world::World;
use auvplan_firmware_sim::firmware::{Mission, MissionModel, MissionPlanner, PlanProgress};
use auvplan_firmware_sim::planning::{PlannerMemory, VehiclePlanner};
use micromath::F32Ext;

/// The (d) missions: the paper's coverage-10 (whose plan also feeds (c)), and the
/// operator missions that fly close to obstacles and keep-out areas.
const MISSIONS: &[&str] = &[
    "coverage-10",
    "starter",
    "pier-inspection",
    "mooring-check",
    "outfall-monitoring",
    "keepout-corridor",
];
const N: usize = 4096;

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn env_usize(name: &str, default: usize) -> usize {
    std::env::var(name)
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(default)
}

/// xorshift64*: the same inputs every run.
struct Rng(u64);
impl Rng {
    fn unit(&mut self) -> f32 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        ((self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 40) as f32) / (1u64 << 24) as f32
    }
    fn range(&mut self, lo: f32, hi: f32) -> f32 {
        lo + (hi - lo) * self.unit()
    }
}

/// ns per call of one pass of `f` over `inputs`, `reps` times.
fn pass_ns<T: Copy, R>(
    inputs: &[T],
    out: &mut [Option<R>],
    reps: usize,
    f: &impl Fn(T) -> R,
) -> f64 {
    let t = Instant::now();
    for _ in 0..reps {
        for (o, &x) in out.iter_mut().zip(inputs) {
            // black_box per element: scalar calls, as in the core (no vectorising).
            *o = Some(f(black_box(x)));
        }
        black_box(&*out);
    }
    t.elapsed().as_secs_f64() * 1e9 / (reps * inputs.len()) as f64
}

/// Median ns per call of `f` over `inputs` (`reps` passes a run, `runs` runs).
fn time_ns<T: Copy, R>(inputs: &[T], runs: usize, reps: usize, f: impl Fn(T) -> R) -> f64 {
    let mut out: Vec<Option<R>> = (0..inputs.len()).map(|_| None).collect();
    let mut per: Vec<f64> = (0..runs)
        .map(|_| pass_ns(inputs, &mut out, reps, &f))
        .collect();
    median(&mut per)
}

/// [`time_ns`] of `f` and `g`, their runs interleaved so both see the same machine
/// (a shared VM's neighbours come and go).
fn time_pair_ns<T: Copy, R>(
    inputs: &[T],
    runs: usize,
    reps: usize,
    f: impl Fn(T) -> R,
    g: impl Fn(T) -> R,
) -> (f64, f64) {
    let mut out: Vec<Option<R>> = (0..inputs.len()).map(|_| None).collect();
    let (mut pf, mut pg) = (Vec::new(), Vec::new());
    for _ in 0..runs {
        pf.push(pass_ns(inputs, &mut out, reps, &f));
        pg.push(pass_ns(inputs, &mut out, reps, &g));
    }
    (median(&mut pf), median(&mut pg))
}

/// A function under test: its libm and micromath forms over `(a, b)` (unary ones
/// ignore `b`), its exact f64 value, and inputs from the core's domain.
struct Func {
    name: &'static str,
    domain: &'static str,
    libm: fn(f32, f32) -> f32,
    micro: fn(f32, f32) -> f32,
    exact: fn(f64, f64) -> f64,
    inputs: Vec<(f32, f32)>,
}

fn funcs() -> Vec<Func> {
    let mut r = Rng(0x9e37_79b9_7f4a_7c15);
    let tau = std::f32::consts::TAU;
    let mut gen_ = |g: &mut dyn FnMut(&mut Rng) -> (f32, f32)| -> Vec<(f32, f32)> {
        (0..N).map(|_| g(&mut r)).collect()
    };
    // Squared distances of 1 cm .. 2 km (log-uniform), headings [0, 2 pi), vector
    // components of +-2 km, and the ascent's atan argument.
    let dist2 = gen_(&mut |r| {
        let d = 10f32.powf(r.range(-2.0, 3.3));
        (d * d, 0.0)
    });
    let heading = gen_(&mut |r| (r.range(0.0, tau), 0.0));
    let vec2 = gen_(&mut |r| (r.range(-2000.0, 2000.0), r.range(-2000.0, 2000.0)));
    let atan_arg = gen_(&mut |r| (r.range(-20.0, 20.0), 0.0));
    vec![
        Func {
            name: "sqrtf",
            domain: "x = d^2, d in 1 cm..2 km",
            libm: |a, _| libm::sqrtf(a),
            micro: |a, _| F32Ext::sqrt(a),
            exact: |a, _| a.sqrt(),
            inputs: dist2,
        },
        Func {
            name: "sinf",
            domain: "heading [0, 2pi)",
            libm: |a, _| libm::sinf(a),
            micro: |a, _| F32Ext::sin(a),
            exact: |a, _| a.sin(),
            inputs: heading.clone(),
        },
        Func {
            name: "cosf",
            domain: "heading [0, 2pi)",
            libm: |a, _| libm::cosf(a),
            micro: |a, _| F32Ext::cos(a),
            exact: |a, _| a.cos(),
            inputs: heading.clone(),
        },
        Func {
            // Timed as the pair; the error is of the sine (the cosine is as cosf).
            name: "sincosf",
            domain: "heading [0, 2pi)",
            libm: |a, _| {
                let (s, c) = libm::sincosf(a);
                s + 0.0 * c
            },
            micro: |a, _| {
                let (s, c) = F32Ext::sin_cos(a);
                s + 0.0 * c
            },
            exact: |a, _| a.sin(),
            inputs: heading,
        },
        Func {
            name: "atanf",
            domain: "x in +-20",
            libm: |a, _| libm::atanf(a),
            micro: |a, _| F32Ext::atan(a),
            exact: |a, _| a.atan(),
            inputs: atan_arg,
        },
        Func {
            name: "atan2f",
            domain: "(east, north) in +-2 km",
            libm: libm::atan2f,
            micro: F32Ext::atan2,
            exact: f64::atan2,
            inputs: vec2.clone(),
        },
        Func {
            name: "hypotf",
            domain: "(east, north) in +-2 km",
            libm: libm::hypotf,
            micro: F32Ext::hypot,
            exact: f64::hypot,
            inputs: vec2,
        },
    ]
}

/// (max abs error, max relative error) of `f` against `exact` over `inputs`.
fn errors(inputs: &[(f32, f32)], f: fn(f32, f32) -> f32, exact: fn(f64, f64) -> f64) -> (f64, f64) {
    inputs.iter().fold((0.0f64, 0.0f64), |(ma, mr), &(a, b)| {
        let e = exact(f64::from(a), f64::from(b));
        let d = (f64::from(f(a, b)) - e).abs();
        (
            ma.max(d),
            if e.abs() > 1e-3 {
                mr.max(d / e.abs())
            } else {
                mr
            },
        )
    })
}

/// The core's vehicle step with libm, whatever the core is built with (mirrors
/// `vehicle::propagate_in`; in a libm build it must agree bit for bit).
fn exact_step(p: &VehicleParams, c: [f32; 2], s: &VehicleState, helm: &Helm) -> VehicleState {
    use std::f32::consts::{PI, TAU};
    let wrap = |a: f32| {
        if !a.is_finite() {
            return 0.0;
        }
        let w = a - TAU * libm::floorf(a / TAU);
        if (0.0..TAU).contains(&w) { w } else { 0.0 }
    };
    let dt = p.dt_s;
    let fin = |v: f32, or: f32| if v.is_finite() { v } else { or };
    let want_speed = fin(helm.speed_mps.max(0.0).min(p.max_speed_mps), 0.0);
    let speed0 = fin(s.speed_mps.max(0.0).min(p.max_speed_mps), 0.0);
    let speed = if want_speed > speed0 {
        want_speed.min(speed0 + p.max_accel_mps2 * dt)
    } else {
        want_speed.max(speed0 - p.max_decel_mps2 * dt)
    };
    let max_turn = p.turn_rate_limit_rad_s(speed0) * dt;
    let h0 = wrap(s.heading_rad);
    let d = wrap(helm.heading_rad - h0);
    let d = if d > PI { d - TAU } else { d };
    let heading = wrap(h0 + d.max(-max_turn).min(max_turn));
    let want_depth = fin(helm.depth_m.max(0.0), s.depth_m);
    let depth = if speed0 < p.min_control_speed_mps {
        (s.depth_m - p.buoyancy_rate_mps.max(0.0) * dt).max(s.depth_m.min(0.0))
    } else {
        let max_dz = p.max_depth_rate_mps * dt;
        s.depth_m + (want_depth - s.depth_m).max(-max_dz).min(max_dz)
    };
    let v = 0.5 * (speed0 + speed);
    let (sin_h, cos_h) = libm::sincosf(heading);
    VehicleState {
        x_m: s.x_m + (v * sin_h + c[0]) * dt,
        y_m: s.y_m + (v * cos_h + c[1]) * dt,
        depth_m: depth,
        heading_rad: heading,
        speed_mps: speed,
        t_s: s.t_s + dt,
    }
}

/// The core's environment with the exact vehicle step (for the verifier).
struct ExactEnv<'a>(WorldEnv<'a>);
impl Env for ExactEnv<'_> {
    fn current_mps(&self, x: f32, y: f32, d: f32, t: f32) -> [f32; 2] {
        self.0.current_mps(x, y, d, t)
    }
    fn max_current_mps(&self) -> f32 {
        self.0.max_current_mps()
    }
    fn label(&self, x: f32, y: f32, d: f32) -> u64 {
        self.0.label(x, y, d)
    }
    fn step_label(&self, prev: Option<&VehicleState>, next: &VehicleState) -> u64 {
        self.0.step_label(prev, next)
    }
    fn band_depth_range_m(&self, x: f32, y: f32) -> Option<[f32; 2]> {
        self.0.band_depth_range_m(x, y)
    }
    fn in_band(&self, s: &VehicleState) -> bool {
        self.0.in_band(s)
    }
    fn valid(&self, s: &VehicleState, band: bool) -> bool {
        self.0.valid(s, band)
    }
    fn segment_valid(&self, a: &VehicleState, b: &VehicleState, band: bool) -> bool {
        self.0.segment_valid(a, b, band)
    }
    fn propagate(&self, s: &VehicleState, h: &Helm) -> VehicleState {
        let c = self.0.current_mps(s.x_m, s.y_m, s.depth_m, s.t_s);
        exact_step(self.0.params, c, s, h)
    }
}

/// Exact (f64) signed distance from `p` to an obstacle's surface.
fn distance_f64(o: &auvplan_core::world::Obstacle, p: [f64; 3]) -> f64 {
    use auvplan_core::world::Obstacle;
    match *o {
        Obstacle::Sphere { center_m, radius_m } => {
            let d2: f64 = (0..3)
                .map(|i| (p[i] - f64::from(center_m[i])).powi(2))
                .sum();
            d2.sqrt() - f64::from(radius_m)
        }
        Obstacle::Box { min_m, max_m } => {
            let (mut out, mut inside) = (0.0f64, f64::NEG_INFINITY);
            for i in 0..3 {
                let d = (f64::from(min_m[i]) - p[i]).max(p[i] - f64::from(max_m[i]));
                if d > 0.0 {
                    out += d * d;
                }
                inside = inside.max(d);
            }
            if out > 0.0 {
                out.sqrt()
            } else {
                inside.min(0.0)
            }
        }
        // The bench's worlds have none; the core's own (f32) distance stands in.
        Obstacle::Prism { .. } => f64::from(o.signed_distance_m(p.map(|c| c as f32))),
    }
}

/// Exact (f64) clearance of (x, y, depth) from the nearest obstacle or keep-out area
/// (both take the obstacle margin).
fn clearance_f64(world: &World<'_>, params: &VehicleParams, p: [f32; 3]) -> f64 {
    use auvplan_core::world::Obstacle;
    let p = p.map(f64::from);
    let avoid = world
        .areas()
        .enumerate()
        .filter(|(i, _)| *i < 64 && params.avoid_areas & (1u64 << i) != 0)
        .map(|(_, a)| Obstacle::Box {
            min_m: a.min_m,
            max_m: a.max_m,
        });
    world
        .obstacles()
        .chain(avoid)
        .map(|o| distance_f64(&o, p))
        .fold(f64::INFINITY, f64::min)
}

/// Smallest exact clearance minus the obstacle margin along a trajectory (each step's
/// segment sampled at 16 points): negative means the margin is broken.
fn min_slack_m(world: &World<'_>, p: &VehicleParams, states: &[VehicleState]) -> f64 {
    let margin = f64::from(p.obstacle_margin_m());
    let mut slack = f64::INFINITY;
    for w in states.windows(2) {
        let (a, b) = (w[0], w[1]);
        for k in 0..=16 {
            let f = k as f32 / 16.0;
            let q = [
                a.x_m + f * (b.x_m - a.x_m),
                a.y_m + f * (b.y_m - a.y_m),
                a.depth_m + f * (b.depth_m - a.depth_m),
            ];
            slack = slack.min(clearance_f64(world, p, q) - margin);
        }
    }
    slack
}

/// Steps whose segment the core's validity check rejects, and the DFA's verdict on the
/// trajectory's labels: (invalid steps, label differences from `plan`, accepting).
fn verdicts(
    env: &WorldEnv<'_>,
    dfa: &Dfa<'_>,
    plan: &[PlanStep],
    states: &[VehicleState],
) -> (usize, usize, bool) {
    let mut band = env.in_band(&states[0]);
    let mut z = dfa.initial();
    let (mut invalid, mut relabel) = (0, 0);
    for (k, s) in states.iter().enumerate() {
        let prev = k.checked_sub(1).map(|j| &states[j]);
        if let Some(a) = prev {
            let was = band;
            band = band || env.in_band(s);
            if !env.valid(s, band) || !env.segment_valid(a, s, was) {
                invalid += 1;
            }
        }
        let l = env.step_label(prev, s);
        relabel += usize::from(l != plan[k].label);
        if let Some(next) = dfa.letter_index(l).and_then(|i| dfa.step_letter(z, i)) {
            z = next;
        }
    }
    (invalid, relabel, dfa.is_accepting(z))
}

/// Plans `name` with the compiled core, re-flies its helms with [`exact_step`] and
/// prints a row of (d); returns the tables, the planned states and the helms.
fn validity(name: &str) -> (Vec<u8>, Vec<VehicleState>, Vec<Helm>) {
    let path = format!("{}/../missions/{name}.toml", env!("CARGO_MANIFEST_DIR"));
    // The host builds the tables with the same core (its checks, its math).
    let m = auvplan::plan::load_mission(&path).expect("mission");
    let built = auvplan::plan::build_tables(&m, None).expect("tables");
    let mission = Mission::decode(&built.bytes, false).expect("decodes");
    let full = mission.full.expect("full tables");
    let (world, params) = (&full.world, &full.vehicle);
    let env = mission.env().expect("env");
    let fnv = built.bytes.iter().fold(0xcbf2_9ce4_8422_2325u64, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3)
    });
    let aut = mission.automaton.clone();
    let dfa = *aut.dfa().expect("a single-DFA mission");
    let mut mem = PlannerMemory::new(&auvplan_core::capacity::LARGE);
    let mut planner = VehiclePlanner::new(&mut mem, &mission).expect("planner");
    let start = params.start;
    let budget = auvplan_firmware_sim::firmware::Settings::default().plan_budget;
    let mut plan_s = Vec::new();
    let mut plan = Vec::new();
    for seed in 0..3 {
        let t = Instant::now();
        planner.begin(&start, aut.initial(), seed, None);
        let found = loop {
            match planner.step(budget) {
                PlanProgress::Working => {}
                PlanProgress::Found => break true,
                PlanProgress::Failed => break false,
            }
        };
        plan_s.push(t.elapsed().as_secs_f64());
        assert!(found, "{name} plans");
        if seed == 0 {
            plan = planner.plan().to_vec();
        }
    }
    let planned: Vec<VehicleState> = plan.iter().map(|p| p.state).collect();
    let mut exact = vec![start];
    for k in 1..plan.len() {
        let s = exact[k - 1];
        let c = world.current_mps(s.x_m, s.y_m, s.depth_m, s.t_s);
        exact.push(exact_step(params, c, &s, &plan[k - 1].helm));
    }
    let dev: Vec<f64> = planned
        .iter()
        .zip(&exact)
        .map(|(a, b)| f64::from(a.x_m - b.x_m).hypot(f64::from(a.y_m - b.y_m)))
        .collect();
    let (max_dev, last_dev) = (dev.iter().copied().fold(0.0, f64::max), dev[dev.len() - 1]);
    // One step from each planned state: the vehicle model's own error per step.
    let one_step = (1..plan.len())
        .map(|k| {
            let s = plan[k - 1].state;
            let c = world.current_mps(s.x_m, s.y_m, s.depth_m, s.t_s);
            let e = exact_step(params, c, &s, &plan[k - 1].helm);
            f64::from(e.x_m - plan[k].state.x_m).hypot(f64::from(e.y_m - plan[k].state.y_m))
        })
        .fold(0.0, f64::max);
    let verified = verify(
        &ExactEnv(env),
        &dfa,
        params,
        &start,
        &plan,
        mission.recovery_radius_m(),
    );
    let verified = match verified {
        Ok(()) => "ok".to_string(),
        Err(e) => format!("{:?} at step {}", e.kind, e.step),
    };
    let (inv_p, _, acc_p) = verdicts(&env, &dfa, &plan, &planned);
    let (inv_e, relabel_e, acc_e) = verdicts(&env, &dfa, &plan, &exact);
    let cost_s = plan.last().map_or(0.0, |p| p.state.t_s - start.t_s);
    println!(
        "| {name} | {fnv:016x} | {} | {cost_s:.0} | {:.0} | {max_dev:.3} / {last_dev:.3} m | {one_step:.4} m | {inv_p} / {inv_e} | {relabel_e} | {acc_p} / {acc_e} | {:.3} / {:.3} m | {verified} |",
        plan.len(),
        median(&mut plan_s) * 1e3,
        min_slack_m(world, params, &planned),
        min_slack_m(world, params, &exact),
    );
    let helms = plan.iter().map(|p| p.helm).collect();
    (built.bytes.clone(), planned, helms)
}

fn main() {
    let runs = env_usize("MATHLIB_RUNS", 15);
    let backend = auvplan_core::math::BACKEND;
    println!("core built with: {backend}\n");

    // (a) speed and (b) accuracy of each function, both backends on the same inputs.
    println!(
        "| function | domain | libm ns | micromath ns | libm / micromath | libm max abs err | micromath max abs err | micromath max rel err |"
    );
    println!("|---|---|---|---|---|---|---|---|");
    for f in funcs() {
        let (tl, tm) = time_pair_ns(
            &f.inputs,
            runs,
            200,
            |(a, b)| (f.libm)(a, b),
            |(a, b)| (f.micro)(a, b),
        );
        let (la, _) = errors(&f.inputs, f.libm, f.exact);
        let (ma, mr) = errors(&f.inputs, f.micro, f.exact);
        println!(
            "| {} | {} | {tl:.2} | {tm:.2} | {:.2}x | {la:.1e} | {ma:.1e} | {:.2}% |",
            f.name,
            f.domain,
            tl / tm,
            mr * 100.0
        );
    }

    // (d) each mission planned with the compiled core and re-flown exactly.
    println!(
        "\n(d) plan validity: each mission planned by the {backend} core, its helm schedule re-flown with the exact libm step"
    );
    println!(
        "| mission | tables fnv1a | steps | mission s | plan ms (median of 3 seeds) | max / final divergence | max one-step divergence | core: invalid steps planned / re-flown | relabelled steps | done planned / re-flown | exact slack planned / re-flown | verifier, exact step |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|");
    let mut coverage = None;
    for name in MISSIONS {
        let r = validity(name);
        if *name == "coverage-10" {
            coverage = Some(r);
        }
    }
    let (built, planned, helms) = coverage.expect("coverage-10 is in MISSIONS");
    let mission = Mission::decode(&built, false).expect("decodes");
    let full = mission.full.expect("full tables");
    let (world, params) = (&full.world, &full.vehicle);

    // (c) the core's queries, compiled backend, over coverage-10's plan's states.
    let pairs: Vec<(VehicleState, VehicleState)> =
        planned.windows(2).map(|w| (w[0], w[1])).collect();
    let idx: Vec<usize> = (0..planned.len().min(N)).collect();
    let reps = 40;
    let mut rows: Vec<(&str, f64)> = Vec::new();
    rows.push((
        "vehicle step (propagate, world current)",
        time_ns(&idx, runs, reps, |k| {
            let mut out = planned[k];
            vehicle::propagate(params, world, &planned[k], &helms[k], &mut out);
            out
        }),
    ));
    rows.push((
        "vehicle step (propagate_in, given current)",
        time_ns(&idx, runs, reps, |k| {
            let mut out = planned[k];
            vehicle::propagate_in(params, [0.1, -0.05], &planned[k], &helms[k], &mut out);
            out
        }),
    ));
    rows.push((
        "state check (check_state)",
        time_ns(&idx, runs, reps, |k| {
            world.check_state(params, &planned[k], true).is_ok()
        }),
    ));
    let pidx: Vec<usize> = (0..pairs.len().min(N)).collect();
    rows.push((
        "segment check (check_segment)",
        time_ns(&pidx, runs, reps, |k| {
            let (a, b) = pairs[k];
            world.check_segment(params, &a, &b, true).is_ok()
        }),
    ));
    rows.push((
        "obstacle clearance (obstacle_clearance_m)",
        time_ns(&idx, runs, reps, |k| {
            let s = planned[k];
            world.obstacle_clearance_m(s.x_m, s.y_m, s.depth_m)
        }),
    ));
    rows.push((
        "label (label)",
        time_ns(&idx, runs, reps, |k| {
            let s = planned[k];
            world.label(s.x_m, s.y_m, s.depth_m)
        }),
    ));
    rows.push((
        "step label (step_label)",
        time_ns(&pidx, runs, reps, |k| {
            let (a, b) = pairs[k];
            world.step_label(params, Some(&a), &b)
        }),
    ));
    println!(
        "\n(c) core queries with the {backend} backend, over coverage-10's plan states (median of {runs})"
    );
    println!("| query | ns/call |");
    println!("|---|---|");
    for (name, ns) in rows {
        println!("| {name} | {ns:.1} |");
    }
}
