//! `auvplan sim`: the vehicle simulator process. It integrates the core's vehicle model
//! (`propagate_with`, uSimMarine-like) through the "true" ocean, publishes navigation
//! and takes helm set-points over the iceoryx2 link.
//!
//! The true currents are the mission's (the planner's forecast) plus a seeded, smooth
//! perturbation standing for forecast error: a relative error of the forecast
//! (`perturbation` x |forecast|) plus an additive field of `perturbation` x the
//! forecast's largest speed, both smooth in space and time (sums of a few sinusoids).
//!
//! Modes: lock-step (default) advances one `dt` only after the helm answer to the last
//! navigation message arrived, or after `helm_wait` of wall clock (then the last
//! set-point is kept), so a run is deterministic and as fast as the CPU allows; real
//! time advances one `dt` per `dt` of wall clock with the newest set-point.
//!
//! With `state_file`, the true vehicle state is saved every simulated second, and a
//! restarted simulator continues from it (the vehicle does not jump back to its start).

use std::fmt::Write as _;
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use auvplan_core::Section;
use auvplan_core::link::{HelmMode, Mode, NavMsg};
use auvplan_core::tables::Container;
use auvplan_core::vehicle::{Helm, VehicleParams, VehicleState, propagate_with};
use auvplan_core::world::World;
use auvplan_firmware_sim::transport::{self, LinkName};
use auvplan_firmware_sim::wire::Wire;

use crate::world::{WorldData, vehicle_params};

/// The world bytes and vehicle limits the simulator runs on.
#[derive(Debug, Clone)]
pub struct SimWorld {
    /// A validated `world` section body.
    pub world_section: Vec<u8>,
    pub params: VehicleParams,
}

impl SimWorld {
    /// Loads a mission TOML or a compiled tables file (by extension: `.toml` or not).
    pub fn load(path: &Path) -> Result<Self, String> {
        let shown = path.display();
        let bytes = std::fs::read(path).map_err(|e| format!("{shown}: {e}"))?;
        if path.extension().is_some_and(|e| e == "toml") {
            drop(bytes);
            let m = crate::mission::load_mission(path).map_err(|e| e.to_string())?;
            let world = WorldData::from_mission(&m)
                .and_then(|w| w.compile())
                .map_err(|e| format!("{shown}: {e}"))?;
            let v = m
                .vehicle
                .as_ref()
                .ok_or_else(|| format!("{shown}: missing [vehicle] table"))?;
            let params = vehicle_params(v).map_err(|e| format!("{shown}: {e}"))?;
            Ok(SimWorld {
                world_section: world.bytes().to_vec(),
                params,
            })
        } else {
            let c = Container::decode(&bytes).map_err(|e| format!("{shown}: {e}"))?;
            let w = c
                .require(Section::World)
                .map_err(|e| format!("{shown}: {e}"))?;
            World::decode(w).map_err(|e| format!("{shown}: {e}"))?;
            let v = c
                .require(Section::Vehicle)
                .map_err(|e| format!("{shown}: {e}"))?;
            let params = VehicleParams::decode(v).map_err(|e| format!("{shown}: {e}"))?;
            Ok(SimWorld {
                world_section: w.to_vec(),
                params,
            })
        }
    }
}

/// Simulator options.
#[derive(Debug, Clone)]
pub struct SimOptions {
    pub link: LinkName,
    pub lockstep: bool,
    pub seed: u64,
    /// Relative size of the forecast error, e.g. 0.15.
    pub perturbation: f32,
    /// Standard deviation of the navigation position noise, m (0: none).
    pub nav_noise_m: f32,
    /// Dead-reckoning drift under water, m per s (0: none); see [`NavDrift`].
    pub nav_drift_mps: f32,
    /// At or above this depth the vehicle has a GPS fix: the drift is reset, m.
    pub surface_depth_m: f32,
    /// Stop after this much simulated time, s.
    pub duration_s: Option<f64>,
    /// Real time: one `dt` per `dt / time_scale` of wall clock.
    pub time_scale: f64,
    /// Lock-step: longest wall-clock wait for a helm answer.
    pub helm_wait: Duration,
    pub state_file: Option<PathBuf>,
    /// Write every step as CSV.
    pub trace: Option<PathBuf>,
}

impl SimOptions {
    pub fn new(link: LinkName) -> Self {
        SimOptions {
            link,
            lockstep: true,
            seed: 1,
            perturbation: 0.15,
            nav_noise_m: 0.0,
            nav_drift_mps: 0.0,
            surface_depth_m: DEFAULT_SURFACE_DEPTH_M,
            duration_s: None,
            time_scale: 1.0,
            helm_wait: Duration::from_secs(30),
            state_file: None,
            trace: None,
        }
    }
}

/// What a finished run reports.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimSummary {
    pub steps: u64,
    pub sim_s: f64,
    pub wall_s: f64,
    /// Helm answers that did not arrive within `helm_wait` (lock-step).
    pub missed_helms: u64,
    pub final_state: VehicleState,
}

impl SimSummary {
    pub fn speedup(&self) -> f64 {
        if self.wall_s > 0.0 {
            self.sim_s / self.wall_s
        } else {
            f64::INFINITY
        }
    }
}

/// splitmix64: small, seeded, reproducible.
#[derive(Debug, Clone)]
struct Rng(u64);

impl Rng {
    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
    /// Uniform in [0, 1).
    fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
    /// Approximately standard normal (Irwin-Hall, 12 uniforms).
    fn normal(&mut self) -> f64 {
        (0..12).map(|_| self.unit()).sum::<f64>() - 6.0
    }
}

/// The depth at or above which a surfaced vehicle has its GPS fix, m.
pub const DEFAULT_SURFACE_DEPTH_M: f32 = 0.5;

/// How fast the direction of the dead-reckoning error wanders, rad per sqrt(s).
const DRIFT_TURN_RAD_PER_SQRT_S: f64 = 0.05;

/// Dead-reckoning error: under water the navigated position walks away from the
/// truth at `rate_mps`, in a direction that itself wanders slowly (a heading or
/// velocity bias that changes over minutes), so the error after `t` s is at most
/// `rate_mps * t` and usually near it; at the surface (a GPS fix) it is reset to
/// zero. It is kept apart from the white `--nav-noise`, with its own random stream,
/// so adding one leaves the other's numbers as they were.
#[derive(Debug, Clone)]
pub struct NavDrift {
    rate_mps: f64,
    direction_rad: f64,
    error_m: [f64; 2],
    rng: Rng,
}

impl NavDrift {
    pub fn new(rate_mps: f32, seed: u64) -> Self {
        let mut rng = Rng(seed ^ 0x6e61_765f_6472_6674);
        let direction_rad = rng.unit() * std::f64::consts::TAU;
        NavDrift {
            rate_mps: f64::from(rate_mps),
            direction_rad,
            error_m: [0.0; 2],
            rng,
        }
    }

    /// Moves the error on by one step of `dt_s` at the true `depth_m`; returns it.
    pub fn step(&mut self, dt_s: f32, depth_m: f32, surface_depth_m: f32) -> [f64; 2] {
        if self.rate_mps <= 0.0 {
            return [0.0; 2];
        }
        if depth_m <= surface_depth_m {
            self.error_m = [0.0; 2];
            self.direction_rad = self.rng.unit() * std::f64::consts::TAU;
            return self.error_m;
        }
        let dt = f64::from(dt_s);
        self.direction_rad += DRIFT_TURN_RAD_PER_SQRT_S * dt.sqrt() * self.rng.normal();
        let d = self.rate_mps * dt;
        self.error_m[0] += d * self.direction_rad.sin();
        self.error_m[1] += d * self.direction_rad.cos();
        self.error_m
    }
}

/// A smooth random field in [-1, 1] over (x, y, t).
#[derive(Debug, Clone)]
struct SmoothField {
    modes: Vec<[f64; 4]>,
}

impl SmoothField {
    fn new(rng: &mut Rng, extent_m: f64) -> Self {
        let modes = (0..4)
            .map(|_| {
                let wavelength = extent_m * (0.3 + 0.7 * rng.unit());
                let dir = rng.unit() * std::f64::consts::TAU;
                let k = std::f64::consts::TAU / wavelength.max(1.0);
                // Periods of one to six hours.
                let omega = std::f64::consts::TAU / (3600.0 * (1.0 + 5.0 * rng.unit()));
                [
                    k * dir.sin(),
                    k * dir.cos(),
                    omega,
                    rng.unit() * std::f64::consts::TAU,
                ]
            })
            .collect();
        SmoothField { modes }
    }

    fn at(&self, x: f64, y: f64, t: f64) -> f64 {
        let n = self.modes.len().max(1) as f64;
        self.modes
            .iter()
            .map(|[kx, ky, w, ph]| (kx * x + ky * y + w * t + ph).sin())
            .sum::<f64>()
            / n
    }
}

/// The ocean the simulated vehicle meets: the forecast plus the perturbation.
#[derive(Debug)]
pub struct TrueOcean<'w> {
    world: &'w World<'w>,
    relative: f32,
    additive_mps: f32,
    fields: [SmoothField; 3],
}

impl<'w> TrueOcean<'w> {
    pub fn new(world: &'w World<'w>, seed: u64, perturbation: f32) -> Self {
        let mut rng = Rng(seed ^ 0x5eed_0cea_u64);
        let b = world.bounds();
        let extent = f64::from((b.x_m[1] - b.x_m[0]).max(b.y_m[1] - b.y_m[0]));
        // The forecast's largest speed, sampled on a coarse grid at the start.
        let mut vmax: f32 = 0.0;
        for i in 0..=10 {
            for j in 0..=10 {
                let x = b.x_m[0] + (b.x_m[1] - b.x_m[0]) * i as f32 / 10.0;
                let y = b.y_m[0] + (b.y_m[1] - b.y_m[0]) * j as f32 / 10.0;
                let [u, v] = world.current_mps(x, y, b.depth_m[0], 0.0);
                vmax = vmax.max((u * u + v * v).sqrt());
            }
        }
        TrueOcean {
            world,
            relative: perturbation,
            additive_mps: perturbation * vmax,
            fields: [
                SmoothField::new(&mut rng, extent),
                SmoothField::new(&mut rng, extent),
                SmoothField::new(&mut rng, extent),
            ],
        }
    }

    pub fn current_mps(&self, x: f32, y: f32, depth: f32, t: f32) -> [f32; 2] {
        let [u, v] = self.world.current_mps(x, y, depth, t);
        let (xd, yd, td) = (f64::from(x), f64::from(y), f64::from(t));
        let scale = 1.0 + self.relative * self.fields[0].at(xd, yd, td) as f32;
        let du = self.additive_mps * self.fields[1].at(xd, yd, td) as f32;
        let dv = self.additive_mps * self.fields[2].at(xd, yd, td) as f32;
        [u * scale + du, v * scale + dv]
    }
}

fn load_state(path: &Path) -> Option<(u64, VehicleState)> {
    let text = std::fs::read_to_string(path).ok()?;
    let v: Vec<f64> = text
        .split_whitespace()
        .map(|s| s.parse().ok())
        .collect::<Option<_>>()?;
    let [seq, t, x, y, d, h, s] = v.as_slice().try_into().ok()?;
    let state = VehicleState {
        t_s: t as f32,
        x_m: x as f32,
        y_m: y as f32,
        depth_m: d as f32,
        heading_rad: h as f32,
        speed_mps: s as f32,
    };
    NavMsg::new(0, &state, None).validate().ok()?;
    Some((seq as u64, state))
}

fn save_state(path: &Path, seq: u64, s: &VehicleState) -> std::io::Result<()> {
    let tmp = path.with_extension("tmp");
    std::fs::write(
        &tmp,
        format!(
            "{seq} {} {} {} {} {} {}\n",
            s.t_s, s.x_m, s.y_m, s.depth_m, s.heading_rad, s.speed_mps
        ),
    )?;
    std::fs::rename(tmp, path)
}

/// Runs the simulator until `duration_s` (or forever; SIGTERM/SIGINT stop it).
pub fn run(world: &SimWorld, opts: &SimOptions) -> Result<SimSummary, String> {
    let w = World::decode(&world.world_section).map_err(|e| format!("world section: {e}"))?;
    let ocean = TrueOcean::new(&w, opts.seed, opts.perturbation);
    let params = world.params;
    let node = transport::node("auvplan-sim").map_err(|e| e.to_string())?;
    let nav_pub = transport::nav_publisher(&node, &opts.link).map_err(|e| e.to_string())?;
    let helm_sub = transport::helm_subscriber(&node, &opts.link).map_err(|e| e.to_string())?;
    let mut trace = match &opts.trace {
        Some(p) => {
            let mut f = std::io::BufWriter::new(
                std::fs::File::create(p).map_err(|e| format!("{}: {e}", p.display()))?,
            );
            writeln!(
                f,
                "t,x,y,depth,heading,speed,altitude,helm_mode,vehicle_mode"
            )
            .map_err(|e| e.to_string())?;
            Some(f)
        }
        None => None,
    };
    let (mut seq, mut state) = opts
        .state_file
        .as_deref()
        .and_then(load_state)
        .unwrap_or((0, params.start));
    let mut rng = Rng(opts.seed);
    let mut drift = NavDrift::new(opts.nav_drift_mps, opts.seed);
    // Until the vehicle computer says otherwise: hold heading and depth, no thrust.
    let mut helm = Helm {
        heading_rad: state.heading_rad,
        speed_mps: 0.0,
        depth_m: state.depth_m,
    };
    let mut helm_mode = HelmMode::Safe;
    let mut vehicle_mode = Mode::Idle;
    let start = Instant::now();
    let t0 = f64::from(state.t_s);
    let mut steps = 0u64;
    let mut missed = 0u64;
    let mut last_saved_t = f32::NEG_INFINITY;
    let mut last_cleanup = Instant::now();
    let dt = Duration::from_secs_f64(f64::from(params.dt_s) / opts.time_scale);
    let mut next_tick = Instant::now();
    let mut line = String::new();
    loop {
        if opts
            .duration_s
            .is_some_and(|d| f64::from(state.t_s) - t0 >= d)
        {
            break;
        }
        if last_cleanup.elapsed() > Duration::from_secs(1) {
            transport::cleanup_dead_nodes(&node);
            last_cleanup = Instant::now();
        }
        seq += 1;
        let mut nav_state = state;
        let e = drift.step(params.dt_s, state.depth_m, opts.surface_depth_m);
        nav_state.x_m += e[0] as f32;
        nav_state.y_m += e[1] as f32;
        if opts.nav_noise_m > 0.0 {
            nav_state.x_m += opts.nav_noise_m * rng.normal() as f32;
            nav_state.y_m += opts.nav_noise_m * rng.normal() as f32;
        }
        let altitude = w.seafloor_depth_m(state.x_m, state.y_m) - state.depth_m;
        let nav = NavMsg::new(seq, &nav_state, Some(altitude));
        nav_pub
            .send_copy(Wire(nav))
            .map_err(|e| format!("publishing nav: {e:?}"))?;
        if opts.lockstep {
            let asked = Instant::now();
            let mut got = false;
            while !got {
                while let Ok(Some(s)) = helm_sub.receive() {
                    if let Ok(h) = s.payload().0.validate() {
                        helm = h.helm;
                        helm_mode = h.mode;
                        vehicle_mode = h.vehicle_mode;
                        got |= h.nav_seq == seq;
                    }
                }
                if got {
                    break;
                }
                if asked.elapsed() > opts.helm_wait {
                    missed += 1;
                    break;
                }
                if node.wait(Duration::from_micros(20)).is_err() {
                    return Ok(summary(steps, state, t0, start, missed));
                }
            }
        } else {
            next_tick += dt;
            let now = Instant::now();
            if next_tick > now && node.wait(next_tick - now).is_err() {
                return Ok(summary(steps, state, t0, start, missed));
            }
            while let Ok(Some(s)) = helm_sub.receive() {
                if let Ok(h) = s.payload().0.validate() {
                    helm = h.helm;
                    helm_mode = h.mode;
                    vehicle_mode = h.vehicle_mode;
                }
            }
        }
        if let Some(f) = trace.as_mut() {
            line.clear();
            let _ = writeln!(
                line,
                "{},{},{},{},{},{},{},{},{}",
                state.t_s,
                state.x_m,
                state.y_m,
                state.depth_m,
                state.heading_rad.to_degrees(),
                state.speed_mps,
                altitude,
                if helm_mode == HelmMode::Mission {
                    "mission"
                } else {
                    "safe"
                },
                vehicle_mode.name()
            );
            f.write_all(line.as_bytes()).map_err(|e| e.to_string())?;
        }
        let mut next = state;
        propagate_with(
            &params,
            |x, y, d, t| ocean.current_mps(x, y, d, t),
            &state,
            &helm,
            &mut next,
        );
        state = next;
        steps += 1;
        if let Some(p) = &opts.state_file
            && state.t_s - last_saved_t >= 1.0
        {
            save_state(p, seq, &state).map_err(|e| format!("{}: {e}", p.display()))?;
            last_saved_t = state.t_s;
        }
    }
    if let Some(mut f) = trace {
        f.flush().map_err(|e| e.to_string())?;
    }
    Ok(summary(steps, state, t0, start, missed))
}

fn summary(steps: u64, state: VehicleState, t0: f64, start: Instant, missed: u64) -> SimSummary {
    SimSummary {
        steps,
        sim_s: f64::from(state.t_s) - t0,
        wall_s: start.elapsed().as_secs_f64(),
        missed_helms: missed,
        final_state: state,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn drift_stays_within_its_rate_grows_under_water_and_resets_at_the_surface() {
        for seed in 1..=20 {
            let mut d = NavDrift::new(0.1, seed);
            let mut e = [0.0; 2];
            for _ in 0..600 {
                e = d.step(1.0, 20.0, DEFAULT_SURFACE_DEPTH_M);
            }
            let r = e[0].hypot(e[1]);
            // At most rate x time; the direction wanders slowly, so most of it stays.
            assert!(
                r <= 60.0 + 1e-9,
                "seed {seed}: {r} m after 600 s at 0.1 m/s"
            );
            assert!(r > 30.0, "seed {seed}: only {r} m after 600 s at 0.1 m/s");
            assert_eq!(d.step(1.0, 0.3, DEFAULT_SURFACE_DEPTH_M), [0.0; 2]);
            let again = d.step(1.0, 20.0, DEFAULT_SURFACE_DEPTH_M);
            assert!(again[0].hypot(again[1]) <= 0.1 + 1e-6);
        }
        // No rate, no error; and the white noise's stream is not touched by the drift.
        let mut none = NavDrift::new(0.0, 3);
        assert_eq!(none.step(1.0, 50.0, 0.5), [0.0; 2]);
    }

    #[test]
    fn smooth_field_is_bounded_and_seeded() {
        let f1 = SmoothField::new(&mut Rng(3), 2000.0);
        let f2 = SmoothField::new(&mut Rng(3), 2000.0);
        let f3 = SmoothField::new(&mut Rng(4), 2000.0);
        let mut differs = false;
        for i in 0..50 {
            let (x, y, t) = (i as f64 * 37.0, i as f64 * 11.0, i as f64 * 60.0);
            let a = f1.at(x, y, t);
            assert!((-1.0..=1.0).contains(&a));
            assert_eq!(a, f2.at(x, y, t));
            differs |= a != f3.at(x, y, t);
            // Smooth: a metre moves it by far less than its range.
            assert!((a - f1.at(x + 1.0, y, t)).abs() < 0.05);
        }
        assert!(differs);
    }

    #[test]
    fn true_ocean_is_the_forecast_plus_a_bounded_seeded_error() {
        let text = include_str!("../../missions/test-worlds/ocean.toml");
        let m: crate::mission::Mission = toml::from_str(text).unwrap();
        let compiled = WorldData::from_mission(&m).unwrap().compile().unwrap();
        let w = compiled.world().unwrap();
        let exact = TrueOcean::new(&w, 1, 0.0);
        let a = TrueOcean::new(&w, 1, 0.15);
        let b = TrueOcean::new(&w, 2, 0.15);
        let mut max_err: f32 = 0.0;
        let mut seeds_differ = false;
        for i in 0..40 {
            let (x, y, t) = (25.0 * i as f32, 1000.0 - 20.0 * i as f32, 90.0 * i as f32);
            assert_eq!(exact.current_mps(x, y, 10.0, t), [0.4, -0.3]);
            let [u, v] = a.current_mps(x, y, 10.0, t);
            let err = ((u - 0.4).powi(2) + (v + 0.3).powi(2)).sqrt();
            // |relative| <= 0.15 * 0.5 m/s, |additive| <= 0.15 * 0.5 * sqrt(2).
            assert!(err <= 0.15 * 0.5 * (1.0 + 2f32.sqrt()) + 1e-4, "{err}");
            max_err = max_err.max(err);
            seeds_differ |= a.current_mps(x, y, 10.0, t) != b.current_mps(x, y, 10.0, t);
        }
        assert!(max_err > 0.01, "the forecast error is there: {max_err}");
        assert!(seeds_differ);
    }

    #[test]
    fn state_file_round_trips_and_rejects_garbage() {
        let dir = std::env::temp_dir().join(format!("auvplan-simstate-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("sim.state");
        let s = VehicleState {
            x_m: 10.5,
            y_m: 20.25,
            depth_m: 7.0,
            heading_rad: 1.0,
            speed_mps: 1.2,
            t_s: 42.0,
        };
        save_state(&p, 42, &s).unwrap();
        assert_eq!(load_state(&p), Some((42, s)));
        std::fs::write(&p, "1 2 nan 4 5 6 7").unwrap();
        assert_eq!(load_state(&p), None);
        std::fs::write(&p, "1 2 3").unwrap();
        assert_eq!(load_state(&p), None);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}

/// `auvplan sim` arguments.
#[derive(Debug, clap::Args)]
pub struct SimArgs {
    /// A mission file (.toml) or a compiled tables file (.auvt).
    pub mission: PathBuf,
    #[command(flatten)]
    pub link: crate::link_host::LinkArgs,
    /// Advance only after the helm answer (default): deterministic, as fast as the CPU.
    #[arg(long, conflicts_with = "realtime")]
    pub lockstep: bool,
    /// Advance one dt per dt of wall clock (divided by --time-scale).
    #[arg(long)]
    pub realtime: bool,
    /// With --realtime: run K times faster than real time (one dt per dt / K).
    #[arg(long, default_value_t = 1.0, requires = "realtime")]
    pub time_scale: f64,
    /// Seed of the forecast error and the navigation noise.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Forecast error, relative (0.15 = 15%).
    #[arg(long, default_value_t = 0.15)]
    pub perturbation: f32,
    /// Navigation position noise, standard deviation in m.
    #[arg(long, default_value_t = 0.0)]
    pub nav_noise: f32,
    /// Dead-reckoning drift under water, m per s: the navigated position walks away
    /// from the truth at this rate, reset at each surface fix.
    #[arg(long, default_value_t = 0.0)]
    pub nav_drift: f32,
    /// Depth at or above which the vehicle has a GPS fix, m.
    #[arg(long, default_value_t = DEFAULT_SURFACE_DEPTH_M)]
    pub surface_depth: f32,
    /// Stop after this many simulated seconds.
    #[arg(long)]
    pub duration: Option<f64>,
    /// Lock-step: longest wait for a helm answer, wall seconds.
    #[arg(long, default_value_t = 30.0)]
    pub helm_wait: f64,
    /// Keep the true vehicle state here; a restarted simulator continues from it.
    #[arg(long)]
    pub state_file: Option<PathBuf>,
    /// Write every step to this CSV file.
    #[arg(long)]
    pub trace: Option<PathBuf>,
}

/// Runs `auvplan sim`: exit 0 when done, 2 on bad input or link failure.
pub fn main(a: SimArgs) -> std::process::ExitCode {
    let fail = |e: String| {
        eprintln!("error: {e}");
        std::process::ExitCode::from(2)
    };
    if !(0.0..=1.0).contains(&a.perturbation) {
        return fail(format!("--perturbation {}: expected 0..=1", a.perturbation));
    }
    if !(a.nav_noise.is_finite() && a.nav_noise >= 0.0) {
        return fail(format!("--nav-noise {}: expected >= 0", a.nav_noise));
    }
    if !(a.nav_drift.is_finite() && (0.0..=10.0).contains(&a.nav_drift)) {
        return fail(format!(
            "--nav-drift {}: expected 0..=10 m of position error per s under water",
            a.nav_drift
        ));
    }
    if !(a.surface_depth.is_finite() && (0.0..=10.0).contains(&a.surface_depth)) {
        return fail(format!(
            "--surface-depth {}: expected 0..=10 m",
            a.surface_depth
        ));
    }
    if !(a.time_scale.is_finite() && a.time_scale > 0.0 && a.time_scale <= 1.0e4) {
        return fail(format!(
            "--time-scale {}: expected 0 < K <= 10000",
            a.time_scale
        ));
    }
    if !(a.helm_wait.is_finite() && a.helm_wait > 0.0) {
        return fail(format!("--helm-wait {}: expected > 0", a.helm_wait));
    }
    let link = match a.link.link() {
        Ok(l) => l,
        Err(e) => return fail(e),
    };
    let world = match SimWorld::load(&a.mission) {
        Ok(w) => w,
        Err(e) => return fail(e),
    };
    let opts = SimOptions {
        lockstep: !a.realtime,
        seed: a.seed,
        perturbation: a.perturbation,
        nav_noise_m: a.nav_noise,
        nav_drift_mps: a.nav_drift,
        surface_depth_m: a.surface_depth,
        duration_s: a.duration,
        time_scale: a.time_scale,
        helm_wait: Duration::from_secs_f64(a.helm_wait),
        state_file: a.state_file,
        trace: a.trace,
        ..SimOptions::new(link)
    };
    match run(&world, &opts) {
        Ok(s) => {
            println!(
                "simulated {:.1} s in {:.2} s wall ({:.0}x real time), {} steps, {} helm answers missed",
                s.sim_s,
                s.wall_s,
                s.speedup(),
                s.steps,
                s.missed_helms
            );
            std::process::ExitCode::SUCCESS
        }
        Err(e) => fail(e),
    }
}
