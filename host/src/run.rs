//! `auvplan run`: the main job. Compiles a mission, starts the vehicle computer
//! (`auvplan-firmware-sim`) and the vehicle simulator (`auvplan sim`) as child
//! processes, uploads the tables over iceoryx2, drives the mission to its end with a
//! progress bar, and writes what happened.
//!
//! Outputs in `--out DIR`: `summary.json` {satisfied, duration_s, distance_m, replans,
//! min_altitude_m, min_clearance_m, ...}, `trace.csv` (the driven navigation with its
//! labels and DFA states), `plan.json` (the plan the host computes from the same tables
//! and seed, which is the vehicle's first plan), `run.svg` (planned against driven path)
//! and `mission.auvt` (what was uploaded).

use std::io::{BufRead, Write as _};
use std::path::{Path, PathBuf};
use std::process::{Child, Command as Proc, ExitCode, Stdio};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use auvplan_core::automaton::MissionAut;
use auvplan_core::link::{Ack, Command, Mode, Status};
use auvplan_core::tables::MissionTables;
use auvplan_firmware_sim::transport::LinkName;
use serde_json::json;

use crate::link_host::{StatusWatch, firmware_exe, request};
use crate::plan::{PlanError, decode_tables, plan_json, plan_overlay, plan_tables_in};

/// `auvplan run` arguments.
#[derive(Debug, Clone, clap::Args)]
pub struct RunArgs {
    /// The mission file (TOML).
    pub mission: PathBuf,
    /// Seed of the roadmap, the planner and the simulated forecast error.
    #[arg(long)]
    pub seed: Option<u64>,
    /// Where to write summary.json, trace.csv, plan.json and run.svg.
    #[arg(long, default_value = "out/run")]
    pub out: PathBuf,
    /// Vehicle name on the link (default: unique to this run).
    #[arg(long)]
    pub vehicle: Option<String>,
    /// Forecast error of the simulated ocean, relative (0.15 = 15%).
    #[arg(long, default_value_t = 0.15)]
    pub perturbation: f32,
    /// Navigation position noise, standard deviation in m.
    #[arg(long, default_value_t = 0.0)]
    pub nav_noise: f32,
    /// Dead-reckoning drift of the simulated navigation under water, m per s (a
    /// random walk, reset at each surface fix); see `auvplan sim --nav-drift`.
    #[arg(long, default_value_t = 0.0)]
    pub nav_drift: f32,
    /// Run the simulator in real time instead of lock-step.
    #[arg(long)]
    pub realtime: bool,
    /// With --realtime: K times faster than real time; the vehicle computer owes each
    /// navigation message its answer within dt / K of wall clock.
    #[arg(long, default_value_t = 1.0, requires = "realtime")]
    pub time_scale: f64,
    /// Give up after this many wall-clock seconds.
    #[arg(long, default_value_t = 600.0)]
    pub wall_limit: f64,
    /// The vehicle computer's capacity profile (small, medium, large): the fit is
    /// checked and the host plans within it before any process starts.
    #[arg(long, default_value = "large", value_parser = crate::profile::parse)]
    pub profile: &'static auvplan_core::capacity::Profile,
}

/// A child process ended with SIGTERM (so it flushes and leaves the link cleanly),
/// then SIGKILL if it lingers; also on drop, so an error path never leaks one.
struct ChildGuard {
    child: Option<Child>,
}

impl ChildGuard {
    fn spawn(name: &'static str, exe: &Path, args: &[String], log: &Path) -> Result<Self, String> {
        let log = std::fs::File::create(log).map_err(|e| format!("{}: {e}", log.display()))?;
        let child = Proc::new(exe)
            .args(args)
            .stdin(Stdio::null())
            .stdout(log.try_clone().map_err(|e| e.to_string())?)
            .stderr(log)
            .spawn()
            .map_err(|e| format!("starting the {name} ({}): {e}", exe.display()))?;
        Ok(ChildGuard { child: Some(child) })
    }

    /// The exit status once the child has ended by itself.
    fn exited(&mut self) -> Option<std::process::ExitStatus> {
        self.child
            .as_mut()
            .and_then(|c| c.try_wait().ok().flatten())
    }

    fn running(&mut self) -> bool {
        self.child
            .as_mut()
            .is_some_and(|c| matches!(c.try_wait(), Ok(None)))
    }

    fn stop(&mut self) {
        let Some(mut c) = self.child.take() else {
            return;
        };
        if matches!(c.try_wait(), Ok(Some(_))) {
            return;
        }
        let _ = Proc::new("kill")
            .args(["-TERM", &c.id().to_string()])
            .status();
        let t0 = Instant::now();
        while t0.elapsed() < Duration::from_secs(3) {
            if matches!(c.try_wait(), Ok(Some(_))) {
                return;
            }
            std::thread::sleep(Duration::from_millis(20));
        }
        let _ = c.kill();
        let _ = c.wait();
    }
}

impl Drop for ChildGuard {
    fn drop(&mut self) {
        self.stop();
    }
}

/// A child that stopped by itself, reported with its own words: the last lines of its
/// log (where its error is), its exit status, and where the whole log is. A child that
/// failed on bad input (exit 2) makes `run` exit 2 too.
fn child_failure(name: &str, status: Option<std::process::ExitStatus>, log: &Path) -> PlanError {
    let text = std::fs::read_to_string(log).unwrap_or_default();
    let lines: Vec<&str> = text.lines().filter(|l| !l.trim().is_empty()).collect();
    let tail = lines[lines.len().saturating_sub(3)..].join("\n  ");
    let code = status.and_then(|s| s.code());
    let how = match code {
        Some(c) => format!("exit status {c}"),
        None => "killed by a signal".to_string(),
    };
    PlanError {
        exit_code: if code == Some(2) { 2 } else { 1 },
        message: format!(
            "the {name} stopped ({how}): {}\n  (whole log: {})",
            if tail.is_empty() {
                "it wrote nothing"
            } else {
                &tail
            },
            log.display()
        ),
    }
}

/// One row of the driven navigation.
#[derive(Debug, Clone, Copy)]
struct NavRow {
    t: f64,
    x: f64,
    y: f64,
    depth: f64,
    heading: f64,
    speed: f64,
    /// The vehicle computer's mode in the set-point applied from this row.
    mode: Mode,
}

/// The GPS fixes of the true trace and the stretches between them.
#[derive(Debug, Clone, PartialEq)]
struct FixLog {
    /// The longest stretch under water, s: from the launch (which counts as a fix) or
    /// the first row deeper after a fix, to the first row of the next fix, or of the
    /// final surfacing, or the end. A stay shorter than a fix does not end a stretch.
    max_between_s: f64,
    /// Each fix: (first row at the surface, s; its length, s).
    fixes: Vec<(f64, f64)>,
}

/// The fixes on the true trace: stays of at least `for_s` at `depth_m` or shallower.
/// Written from the mission's rule, not the core's accounting.
fn fix_log(rows: &[NavRow], depth_m: f64, for_s: f64) -> FixLog {
    let Some(first) = rows.first() else {
        return FixLog {
            max_between_s: 0.0,
            fixes: Vec::new(),
        };
    };
    let mut stretch_from = first.t;
    let mut stay_from: Option<f64> = None;
    let mut longest = 0.0f64;
    let mut fixes = Vec::new();
    for r in rows {
        if r.depth <= depth_m {
            stay_from.get_or_insert(r.t);
        } else if let Some(s0) = stay_from.take() {
            // The row that left the surface ends the stay: its length in rows.
            let len = r.t - s0;
            if s0 <= first.t {
                // The launch: under water from here.
                stretch_from = r.t;
            } else if len + 1.0e-6 >= for_s {
                longest = longest.max(s0 - stretch_from);
                fixes.push((s0, len));
                stretch_from = r.t;
            }
        }
    }
    let last = rows.last().map_or(first.t, |r| r.t);
    let end = match stay_from {
        Some(s0) => {
            if last - s0 + 1.0e-6 >= for_s && s0 > first.t {
                fixes.push((s0, last - s0));
            }
            s0
        }
        None => last,
    };
    longest = longest.max(end - stretch_from);
    FixLog {
        max_between_s: longest,
        fixes,
    }
}

fn read_sim_trace(path: &Path) -> Result<Vec<NavRow>, String> {
    let f = std::fs::File::open(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut rows = Vec::new();
    for (i, line) in std::io::BufReader::new(f).lines().enumerate().skip(1) {
        let line = line.map_err(|e| e.to_string())?;
        let v: Vec<f64> = line
            .split(',')
            .take(6)
            .filter_map(|s| s.parse().ok())
            .collect();
        let mode = line
            .split(',')
            .nth(8)
            .and_then(|n| Mode::ALL.into_iter().find(|m| m.name() == n))
            .unwrap_or(Mode::Idle);
        if let [t, x, y, depth, heading, speed] = v[..] {
            rows.push(NavRow {
                t,
                x,
                y,
                depth,
                heading,
                speed,
                mode,
            });
        } else if !line.is_empty() {
            return Err(format!("{}:{}: expected 6 numbers", path.display(), i + 1));
        }
    }
    Ok(rows)
}

/// What the driven trace did, judged on the host with the uploaded tables.
#[derive(Debug)]
struct Judged {
    satisfied: bool,
    accepted_at_s: Option<f64>,
    distance_m: f64,
    min_altitude_m: f64,
    min_clearance_m: f64,
    /// Below `min_control_speed` deeper than [`ZERO_SPEED_DEPTH_M`], outside abort and
    /// float, after the vehicle first reached `min_control_speed` (the launch), s.
    time_at_zero_speed_s: f64,
    /// Per deadline (areas' `by`, then the recovery's): name, `by_s`, when it was met
    /// on the driven truth (first visit of the area's box and band; first arrival at
    /// recovery within the planner's reach radius after the spec held).
    deadlines: Vec<(String, f64, Option<f64>)>,
    csv: String,
}

/// Deeper than this, a vehicle below control speed is out of control, m.
const ZERO_SPEED_DEPTH_M: f64 = 1.0;

/// Energy of the driven trace by the vehicle's power model, Wh: the trapezoid of the
/// power at the speeds through the water of consecutive rows (as the planner prices
/// its steps, with the rows' own time steps).
fn driven_energy_wh(p: &auvplan_core::vehicle::VehicleParams, rows: &[NavRow]) -> f64 {
    let power = |v: f64| f64::from(p.power_w(v as f32));
    rows.windows(2)
        .map(|w| match w {
            [a, b] => 0.5 * (power(a.speed) + power(b.speed)) * (b.t - a.t).max(0.0),
            _ => 0.0,
        })
        .sum::<f64>()
        / 3600.0
}

fn judge(
    tables: &MissionTables<'_>,
    dfa: &MissionAut<'_>,
    names: &[String],
    rows: &[NavRow],
) -> Judged {
    let w = &tables.world;
    let mut z = dfa.initial();
    let mut accepted_at_s = None;
    let mut first_in: Vec<Option<f64>> = vec![None; names.len().min(64)];
    let mut at_recovery_s = None;
    let reach_m = f64::from(tables.planner.reach_radius_m);
    let mut distance_m = 0.0;
    let mut min_altitude_m = f64::INFINITY;
    let mut min_clearance_m = f64::INFINITY;
    let mut band_reached = false;
    let mut csv = String::from("t,x,y,depth,heading,speed,label,dfa_state,altitude,mode\n");
    let mut prev: Option<NavRow> = None;
    let min_control = f64::from(tables.vehicle.min_control_speed_mps);
    let mut under_way = false;
    let mut time_at_zero_speed_s = 0.0;
    let mut dwell_acc = auvplan_core::world::Task::OUTSIDE;
    for (i, r) in rows.iter().enumerate() {
        under_way |= r.speed >= min_control;
        if under_way
            && r.speed < min_control
            && r.depth > ZERO_SPEED_DEPTH_M
            && !matches!(r.mode, Mode::Aborted | Mode::Float)
        {
            time_at_zero_speed_s += rows.get(i + 1).map_or(0.0, |n| n.t - r.t);
        }
        let (x, y, d) = (r.x as f32, r.y as f32, r.depth as f32);
        let boxes = w.label(x, y, d);
        for (i, first) in first_in.iter_mut().enumerate() {
            if first.is_none() && boxes & (1u64 << i) != 0 {
                *first = Some(r.t);
            }
        }
        // A visit after its deadline is no visit, as the planner labels steps; a dwell
        // area holds at the row its stay in the box reaches the dwell time.
        let xy = [r.x as f32, r.y as f32];
        let (acc, label) = dwell_acc.after(w, xy, r.t as f32, boxes & !w.late_areas(r.t as f32));
        dwell_acc = acc;
        // A letter outside the alphabet cannot happen for a label of this world; keep
        // the state rather than guess if it ever does.
        z = dfa.step(z, label).unwrap_or(z);
        if accepted_at_s.is_none() && dfa.is_accepting(z) {
            accepted_at_s = Some(r.t);
        }
        if let Some([rx, ry]) = tables.vehicle.recovery_m
            && accepted_at_s.is_some()
            && at_recovery_s.is_none()
            && (r.x - f64::from(rx)).hypot(r.y - f64::from(ry)) <= reach_m
        {
            at_recovery_s = Some(r.t);
        }
        let altitude = f64::from(w.seafloor_depth_m(x, y)) - r.depth;
        let p = &tables.vehicle;
        band_reached |= altitude <= f64::from(p.altitude_max_m);
        // The launch dive from the surface is above the band by design.
        if band_reached {
            min_altitude_m = min_altitude_m.min(altitude);
        }
        min_clearance_m = min_clearance_m.min(f64::from(w.obstacle_clearance_m(x, y, d)));
        if let Some(q) = prev {
            distance_m +=
                ((r.x - q.x).powi(2) + (r.y - q.y).powi(2) + (r.depth - q.depth).powi(2)).sqrt();
        }
        prev = Some(*r);
        let label_names: Vec<&str> = (0..names.len())
            .filter(|i| label & (1u64 << i) != 0)
            .map(|i| names[i].as_str())
            .collect();
        csv.push_str(&format!(
            "{:.2},{:.3},{:.3},{:.3},{:.2},{:.3},{},{},{:.2},{}\n",
            r.t,
            r.x,
            r.y,
            r.depth,
            r.heading,
            r.speed,
            label_names.join(";"),
            z,
            altitude,
            r.mode.name()
        ));
    }
    let mut deadlines: Vec<(String, f64, Option<f64>)> = (0..first_in.len())
        .filter_map(|i| {
            let by = w.area(i)?.by_s;
            by.is_finite().then(|| {
                (
                    names.get(i).cloned().unwrap_or_default(),
                    f64::from(by),
                    first_in.get(i).copied().flatten(),
                )
            })
        })
        .collect();
    if let Some(by) = tables.vehicle.recovery_by_s {
        deadlines.push(("recovery".into(), f64::from(by), at_recovery_s));
    }
    Judged {
        deadlines,
        satisfied: accepted_at_s.is_some(),
        accepted_at_s,
        distance_m,
        min_altitude_m,
        min_clearance_m,
        time_at_zero_speed_s,
        csv,
    }
}

/// The firmware's `cycle-stats.txt` (`key value` lines); empty when it wrote none.
fn read_cycle_stats(path: &Path) -> std::collections::BTreeMap<String, f64> {
    std::fs::read_to_string(path)
        .unwrap_or_default()
        .lines()
        .filter_map(|l| {
            let (k, v) = l.split_once(' ')?;
            Some((k.to_string(), v.trim().parse().ok()?))
        })
        .collect()
}

fn mode_name(m: Mode) -> &'static str {
    match m {
        Mode::Idle => "idle",
        Mode::Planning => "planning",
        Mode::Executing => "executing",
        Mode::Safe => "safe",
        Mode::Done => "done",
        Mode::Aborted => "aborted",
        Mode::Float => "float",
    }
}

fn fail(msg: impl std::fmt::Display, code: u8) -> ExitCode {
    eprintln!("error: {msg}");
    ExitCode::from(code)
}

/// Runs `auvplan run`: exit 0 when the driven trace satisfies the spec, 1 when it does
/// not (or no plan was found), 2 on bad input.
pub fn main(a: RunArgs) -> ExitCode {
    match run(&a) {
        Ok(true) => ExitCode::SUCCESS,
        Ok(false) => ExitCode::from(1),
        Err(e) => fail(&e.message, e.exit_code),
    }
}

fn err2(message: impl Into<String>) -> PlanError {
    PlanError::input(message.into())
}

fn run(a: &RunArgs) -> Result<bool, PlanError> {
    let interrupted = Arc::new(AtomicBool::new(false));
    {
        let flag = interrupted.clone();
        // Ctrl-C: stop driving, shut the children down, keep what was recorded.
        let _ = ctrlc::set_handler(move || flag.store(true, Ordering::SeqCst));
    }
    let path = a.mission.to_string_lossy().into_owned();
    let pipeline = crate::pipeline::Pipeline::for_command(&path)?.with_seed(a.seed);
    let mission = pipeline.mission();
    if mission.planner.guide == crate::mission::GuideKind::Lead {
        // The vehicle's fixed memory holds the class guide's storage only.
        return Err(err2(format!(
            "{path}: planner.guide = \"lead\": the vehicle computer plans with equivalence \
             classes only; expected guide = \"classes\" (lead-guided runs are for `auvplan plan` \
             and `auvplan bench`)"
        )));
    }
    std::fs::create_dir_all(&a.out).map_err(|e| err2(format!("{}: {e}", a.out.display())))?;
    let write = |name: &str, bytes: &[u8]| -> Result<PathBuf, PlanError> {
        let p = a.out.join(name);
        std::fs::write(&p, bytes).map_err(|e| err2(format!("{}: {e}", p.display())))?;
        Ok(p)
    };

    eprintln!("compiling {path}");
    let built = pipeline.tables()?;
    if let Some(w) = pipeline.roadmap_warning() {
        eprintln!("warning: {path}: {w}");
    }
    crate::profile::check_fit(&path, &built.bytes, a.profile)?;
    let auvt = write("mission.auvt", &built.bytes)?;
    let tables = MissionTables::decode(&built.bytes).map_err(|e| err2(format!("tables: {e}")))?;
    // The single DFA, or a composite tracked tuple by tuple as the vehicle does.
    let dfa = tables
        .automaton
        .tracked()
        .ok_or_else(|| err2("tables: the automaton section does not decode"))?;
    let names: Vec<String> = (0..dfa.num_props())
        .map(|i| dfa.prop_name(i).unwrap_or("?").to_string())
        .collect();

    // The vehicle's first plan, computed here from the same tables and seed.
    let t_plan = Instant::now();
    let host_plan = plan_tables_in(&built.bytes, a.seed, mission.planner.time_limit, a.profile)?;
    let planning_time_s = t_plan.elapsed().as_secs_f64() + built.build_s;
    let decoded = decode_tables(&built.bytes)?;
    let origin = crate::plan::origin_of(mission);
    let pj = plan_json(&mission.name, origin, &decoded, &host_plan, planning_time_s);
    write(
        "plan.json",
        serde_json::to_string_pretty(&pj)
            .unwrap_or_default()
            .as_bytes(),
    )?;
    let planned_s = host_plan.cost.duration_s;
    // The vehicle plans from the same tables and seed: a mission the host cannot plan
    // would only be flown into its safe behaviour. Refuse before anything starts.
    if host_plan.status != auvplan_core::planner::PlannerStatus::Solved || host_plan.timed_out {
        return Err(PlanError::no_plan(format!(
            "host plan failed: {} (after {:.2} s); nothing was started. See {}",
            crate::plan::status_text(&host_plan),
            planning_time_s,
            a.out.join("plan.json").display()
        )));
    }
    eprintln!(
        "host plan: {} ({:.0} s, {:.0} m) in {:.2} s",
        crate::plan::status_text(&host_plan),
        host_plan.cost.duration_s,
        host_plan.cost.length_m,
        planning_time_s
    );

    let vehicle = a
        .vehicle
        .clone()
        .unwrap_or_else(|| format!("run{}", std::process::id()));
    let link =
        LinkName::new("", &vehicle).map_err(|e| err2(format!("--vehicle {vehicle}: {e}")))?;
    let fw_exe = firmware_exe().map_err(err2)?;
    let state_dir = a.out.join("vehicle-state");
    let _ = std::fs::remove_dir_all(&state_dir);
    std::fs::create_dir_all(&state_dir).map_err(|e| err2(e.to_string()))?;
    let mut fw_args = vec![
        "--vehicle".into(),
        vehicle.clone(),
        "--state-dir".into(),
        state_dir.display().to_string(),
        "--profile".into(),
        a.profile.name.into(),
    ];
    if a.realtime {
        fw_args.extend(["--time-scale".into(), a.time_scale.to_string()]);
    }
    let mut firmware =
        ChildGuard::spawn("firmware", &fw_exe, &fw_args, &a.out.join("firmware.log"))
            .map_err(err2)?;
    let watch = StatusWatch::new(&link).map_err(|e| err2(e.to_string()))?;

    // The firmware needs a moment to open its services: retry the upload until then.
    let t0 = Instant::now();
    let mission_id = loop {
        match request(&link, Command::Upload, &built.bytes, Duration::from_secs(2)) {
            Ok(Ack::Accepted { mission_id }) | Ok(Ack::AcceptedNotSaved { mission_id }) => {
                break mission_id;
            }
            Ok(other) => return Err(err2(format!("the vehicle refused the upload: {other:?}"))),
            Err(e) if t0.elapsed() > Duration::from_secs(20) || !firmware.running() => {
                return Err(err2(format!(
                    "no answer from the vehicle computer ({e}); see {}",
                    a.out.join("firmware.log").display()
                )));
            }
            Err(_) => std::thread::sleep(Duration::from_millis(100)),
        }
    };
    eprintln!(
        "uploaded {} ({} bytes) to vehicle `{vehicle}`, mission {mission_id:08x}",
        auvt.display(),
        built.bytes.len()
    );

    let me = std::env::current_exe().map_err(|e| err2(e.to_string()))?;
    let sim_trace = a.out.join("sim-trace.csv");
    let mut sim_args: Vec<String> = vec![
        "sim".into(),
        auvt.display().to_string(),
        "--vehicle".into(),
        vehicle.clone(),
        if a.realtime {
            "--realtime".into()
        } else {
            "--lockstep".into()
        },
        "--seed".into(),
        a.seed.unwrap_or(mission.planner.seed).to_string(),
        "--perturbation".into(),
        a.perturbation.to_string(),
        "--nav-noise".into(),
        a.nav_noise.to_string(),
        "--nav-drift".into(),
        a.nav_drift.to_string(),
        "--trace".into(),
        sim_trace.display().to_string(),
    ];
    if a.realtime {
        sim_args.extend(["--time-scale".into(), a.time_scale.to_string()]);
    }
    if let Some(e) = mission.vehicle.as_ref().and_then(|v| v.endurance) {
        sim_args.extend(["--duration".into(), e.to_string()]);
    }
    let mut sim =
        ChildGuard::spawn("simulator", &me, &sim_args, &a.out.join("sim.log")).map_err(err2)?;

    let bar = indicatif::ProgressBar::new(u64::from(dfa.distance(dfa.initial()).max(1)));
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "{spinner} [{elapsed_precise}] DFA {pos}/{len} {bar:30} {msg}",
        )
        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    let total = bar.length().unwrap_or(1);
    let wall = Instant::now();
    let mut last: Option<Status> = None;
    // Vehicle time at which the firmware entered `done`: where the mission ends.
    let mut done_at_s: Option<f64> = None;
    let outcome = loop {
        if interrupted.load(Ordering::SeqCst) {
            break "interrupted";
        }
        if let Some(s) = watch.latest()
            && s.mission_id == mission_id
        {
            bar.set_position(total.saturating_sub(u64::from(s.dfa_distance.min(total as u32))));
            bar.set_message(format!(
                "{} t={:.0} s replans={} cross-track={:.1} m",
                mode_name(s.mode),
                s.t_s,
                s.replans,
                s.cross_track_m
            ));
            last = Some(s);
            if s.mode == Mode::Done {
                done_at_s = Some(f64::from(s.mode_since_t_s));
                // The endurance watch gave up the tasks and brought the vehicle home.
                if s.last_error == auvplan_core::link::StatusError::Endurance {
                    break "done: tasks abandoned on endurance";
                }
                break "done";
            }
            if s.mode == Mode::Aborted {
                break "aborted";
            }
            // Far past the planned duration: the mission is not converging.
            if planned_s > 0.0 && f64::from(s.t_s) > 4.0 * f64::from(planned_s) + 600.0 {
                break "overdue";
            }
        }
        if !sim.running() {
            break "simulator stopped";
        }
        if !firmware.running() {
            break "vehicle computer stopped";
        }
        if wall.elapsed().as_secs_f64() > a.wall_limit {
            break "wall-clock limit";
        }
        bar.tick();
        std::thread::sleep(Duration::from_millis(20));
    };
    bar.finish_and_clear();
    if a.realtime && done_at_s.is_some() {
        // The simulator records a step one tick after it: let it write the last ones.
        let dt = f64::from(tables.vehicle.dt_s) / a.time_scale;
        std::thread::sleep(Duration::from_secs_f64((3.0 * dt).clamp(0.05, 5.0)));
    }
    let wall_s = wall.elapsed().as_secs_f64();
    // A child that ended by itself before the mission did is the run's error, in its
    // own words (a missing trace would only be the symptom).
    let failed = match outcome {
        "simulator stopped" => Some(child_failure(
            "simulator",
            sim.exited(),
            &a.out.join("sim.log"),
        )),
        "vehicle computer stopped" => Some(child_failure(
            "vehicle computer",
            firmware.exited(),
            &a.out.join("firmware.log"),
        )),
        _ => None,
    };
    sim.stop();
    firmware.stop();
    eprintln!("run ended: {outcome} after {wall_s:.1} s wall");
    if let Some(e) = failed {
        if !sim_trace.exists() {
            return Err(e);
        }
        eprintln!("warning: {}", e.message);
    }

    let cycles = read_cycle_stats(&state_dir.join("cycle-stats.txt"));
    let budget = read_cycle_stats(&state_dir.join("static-budget.txt"));
    let mut rows = read_sim_trace(&sim_trace).map_err(err2)?;
    // The simulator ran on while `run` noticed `done`: that hold is not the mission.
    if let Some(t) = done_at_s {
        rows.retain(|r| r.t <= t + 1.0e-3);
    }
    let j = judge(&tables, &dfa, &names, &rows);
    write("trace.csv", j.csv.as_bytes())?;
    let duration_s = rows.last().map_or(0.0, |r| r.t) - rows.first().map_or(0.0, |r| r.t);
    let energy_wh = driven_energy_wh(&tables.vehicle, &rows);
    let energy_budget_wh = tables
        .vehicle
        .energy_budget_j()
        .map(|j| f64::from(j) / 3600.0);
    let replans = last.map_or(0, |s| s.replans);
    let surfacing = tables.vehicle.surfacing;
    let fixes = fix_log(
        &rows,
        f64::from(surfacing.depth_m),
        f64::from(surfacing.for_s),
    );
    let end = rows.last();
    let recovery = tables.vehicle.recovery_m;
    let final_state = end.map(|r| {
        json!({
            "x": r.x,
            "y": r.y,
            "depth": r.depth,
            "mode": r.mode.name(),
            "distance_to_recovery_m": recovery
                .map(|[x, y]| ((r.x - f64::from(x)).powi(2) + (r.y - f64::from(y)).powi(2)).sqrt()),
        })
    });
    let summary = json!({
        "mission": mission.name,
        "satisfied": j.satisfied,
        "outcome": outcome,
        "duration_s": duration_s,
        "accepted_at_s": j.accepted_at_s,
        "done_at_s": done_at_s.map(|t| t - rows.first().map_or(0.0, |r| r.t)),
        "distance_m": j.distance_m,
        "energy_wh": energy_wh,
        "energy_budget_wh": energy_budget_wh,
        "replans": replans,
        "vehicle_last_error": last.map(|s| s.last_error.name()),
        "time_at_zero_speed_s": j.time_at_zero_speed_s,
        "nav_drift_mps": (f64::from(a.nav_drift) * 1e6).round() / 1e6,
        "max_time_between_fixes_s": fixes.max_between_s,
        "surfacing": {
            "surface_every_s": surfacing.every_s,
            "surface_for_s": surfacing.for_s,
            "surface_depth_m": surfacing.depth_m,
            "fixes": fixes.fixes.len(),
            "shortest_fix_s": fixes.fixes.iter().map(|f| f.1).reduce(f64::min),
            "within_limit": surfacing.every_s.map(|e| fixes.max_between_s <= f64::from(e) + 1.0e-3),
        },
        "time_scale": if a.realtime { json!(a.time_scale) } else { json!(null) },
        "firmware_profile": a.profile.name,
        "firmware_static_bytes": budget.get("static_bytes").map(|b| *b as u64),
        "answers": cycles.get("answers"),
        "cycle_cpu_max_s": cycles.get("cycle_cpu_max_s"),
        "cycle_wall_max_s": cycles.get("cycle_wall_max_s"),
        "cycle_wall_p99_s": cycles.get("cycle_wall_p99_s"),
        "deadline_s": if a.realtime { json!(cycles.get("deadline_s")) } else { json!(null) },
        "deadline_misses": if a.realtime { json!(cycles.get("deadline_misses")) } else { json!(null) },
        "deadline_misses_cpu": if a.realtime { json!(cycles.get("deadline_misses_cpu")) } else { json!(null) },
        "replan_latency_max_s": cycles.get("replan_latency_max_s"),
        "planning_slices": {
            "slices": cycles.get("slices"),
            "cpu_max_s": cycles.get("slice_cpu_max_s"),
            "cpu_median_s": cycles.get("slice_cpu_median_s"),
            "units_max": cycles.get("slice_units_max"),
            "budget_last": cycles.get("slice_budget_last"),
            "per_search_max": cycles.get("slices_per_search_max"),
            "searches": cycles.get("searches"),
            "share_of_deadline": cycles.get("plan_share"),
        },
        "final": final_state,
        "deadlines": j.deadlines.iter().map(|(name, by, at)| json!({
            "name": name,
            "by_s": by,
            "met": at.is_some_and(|t| t <= *by),
            "met_at_s": at,
        })).collect::<Vec<_>>(),
        "min_altitude_m": if j.min_altitude_m.is_finite() { json!(j.min_altitude_m) } else { json!(null) },
        "min_clearance_m": if j.min_clearance_m.is_finite() { json!(j.min_clearance_m) } else { json!(null) },
        "planned": {
            "duration_s": host_plan.cost.duration_s,
            "length_m": host_plan.cost.length_m,
            "energy_wh": host_plan.cost.energy_wh,
        },
        "wall_s": wall_s,
        "speedup": if wall_s > 0.0 { duration_s / wall_s } else { 0.0 },
        "vehicle": vehicle,
        "mission_id": format!("{mission_id:08x}"),
    });
    write(
        "summary.json",
        serde_json::to_string_pretty(&summary)
            .unwrap_or_default()
            .as_bytes(),
    )?;

    let mut overlay = plan_overlay(Some(&built.decomposition), &host_plan);
    overlay.tree.clear();
    overlay.driven = rows.iter().map(|r| [r.x, r.y]).collect();
    let title = format!("{}: planned (yellow) and driven (cyan)", mission.name);
    if let Ok(Some(svg)) = pipeline
        .world()
        .map_err(|e| e.message)
        .and_then(|w| crate::plot::mission_plot(mission, w, &title, &overlay))
    {
        write("run.svg", svg.as_bytes())?;
    }

    let mut out = std::io::stdout().lock();
    let _ = writeln!(out, "mission      {} ({outcome})", mission.name);
    let _ = writeln!(
        out,
        "satisfied    {}{}",
        if j.satisfied { "yes" } else { "NO" },
        j.accepted_at_s
            .map_or(String::new(), |t| format!(" (spec held at t = {t:.0} s)"))
    );
    let _ = writeln!(
        out,
        "time         {duration_s:.0} s simulated (planned {:.0} s), {wall_s:.1} s wall",
        host_plan.cost.duration_s
    );
    let _ = writeln!(
        out,
        "distance     {:.0} m (planned {:.0} m)",
        j.distance_m, host_plan.cost.length_m
    );
    let _ = writeln!(
        out,
        "energy       {energy_wh:.1} Wh (planned {:.1} Wh{})",
        host_plan.cost.energy_wh,
        energy_budget_wh.map_or(String::new(), |b| format!(", budget {b:.1} Wh"))
    );
    let _ = writeln!(out, "replans      {replans}");
    if let Some(r) = end {
        let _ = writeln!(
            out,
            "final        ({:.0}, {:.0}) m at {:.1} m depth{}",
            r.x,
            r.y,
            r.depth,
            recovery.map_or(String::new(), |[x, y]| format!(
                ", {:.1} m from recovery",
                ((r.x - f64::from(x)).powi(2) + (r.y - f64::from(y)).powi(2)).sqrt()
            ))
        );
    }
    let _ = writeln!(
        out,
        "zero speed   {:.0} s below {:.1} m/s under water",
        j.time_at_zero_speed_s, tables.vehicle.min_control_speed_mps
    );
    let _ = writeln!(
        out,
        "min altitude {:.1} m (band {:.1}..{:.1} m)",
        j.min_altitude_m, tables.vehicle.altitude_min_m, tables.vehicle.altitude_max_m
    );
    if j.min_clearance_m.is_finite() {
        let v = &tables.vehicle;
        let _ = write!(
            out,
            "min clearance {:.1} m (required {:.1} m",
            j.min_clearance_m, v.clearance_m
        );
        if v.nav_uncertainty_m > 0.0 {
            let _ = write!(
                out,
                ", planned with {:.1} m for the navigation uncertainty",
                v.obstacle_margin_m()
            );
        }
        let _ = writeln!(out, ")");
    } else {
        let _ = writeln!(out, "min clearance none needed: the world has no obstacles");
    }
    let _ = writeln!(
        out,
        "outputs      {}/{{summary.json,trace.csv,plan.json,run.svg}}",
        a.out.display()
    );
    Ok(j.satisfied && outcome == "done")
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(t: f64, depth: f64) -> NavRow {
        NavRow {
            t,
            x: 0.0,
            y: 0.0,
            depth,
            heading: 0.0,
            speed: 1.0,
            mode: Mode::Executing,
        }
    }

    #[test]
    fn the_longest_stretch_under_water_counts_from_launch_fixes_and_the_end() {
        // Launch at 5 m, a fix from 100 to 130 s, under again until the end at 400 s.
        let mut rows: Vec<NavRow> = (0..=400)
            .map(|t| {
                let t = f64::from(t);
                row(
                    t,
                    if (100.0..=130.0).contains(&t) {
                        0.2
                    } else {
                        5.0
                    },
                )
            })
            .collect();
        assert_eq!(fix_log(&rows, 0.5, 10.0).max_between_s, 269.0);
        // A second fix at 300 s: the longest is now the first stretch, 100 s.
        for r in rows.iter_mut().filter(|r| r.t >= 300.0 && r.t <= 310.0) {
            r.depth = 0.4;
        }
        let log = fix_log(&rows, 0.5, 10.0);
        assert_eq!(log.max_between_s, 169.0);
        assert_eq!(log.fixes, vec![(100.0, 31.0), (300.0, 11.0)]);
        // A stay shorter than a fix does not end the stretch.
        assert_eq!(fix_log(&rows, 0.5, 20.0).max_between_s, 269.0);
        assert_eq!(fix_log(&[], 0.5, 10.0).max_between_s, 0.0);
    }
}
