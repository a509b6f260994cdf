//! `auvplan bench`: the paper's experiments (Fig. 3) and ablations.
//!
//! Missions are the generated coverage-N and ordered-N of the paper's world
//! (`mission::generate`), N areas out of the same ten. Each run builds the tables for
//! a seed (the seed drives the PRM samples and the planner) and plans under a wall-time
//! limit covering the whole run (tables and planner). Approaches:
//! - `new`: the paper, PRM decomposition + equivalence-class selection;
//! - `prior`: the prior work, uniform grid + lead following (`planner::lead`).
//!
//! Ablations change one factor of `new` at a time: the decomposition (grid), the guide
//! (lead), the currents (none), the seafloor (flat). Outputs: results.csv (or
//! ablations.csv), one row per run, and fig3.svg (mean and sd of time against N).

use std::fmt::Write as _;
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

use auvplan_core::planner::{GUIDE_CLASSES, GUIDE_LEAD, Planner, PlannerStatus, Stats, WorldEnv};

use crate::mission::Mission;
use crate::pipeline::Pipeline;
use crate::plan::{PlanError, decode_tables};
use crate::svg::{Frame, Marker, Style, Svg, nice_step};

/// The paper's two mission kinds.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Kind {
    Coverage,
    Ordered,
}

impl Kind {
    pub fn name(self) -> &'static str {
        match self {
            Kind::Coverage => "coverage",
            Kind::Ordered => "ordered",
        }
    }
}

/// One configuration of the planner and world: an approach or an ablation.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Variant {
    pub name: String,
    pub grid: bool,
    pub guide: u8,
    pub currents: bool,
    pub peaks: bool,
    /// Run OMPL's LTLPlanner (the compiled peer) instead of auvplan's planner.
    pub ompl: bool,
}

impl Variant {
    /// The paper's approach: PRM + equivalence classes, world as generated.
    pub fn new_approach() -> Self {
        Variant {
            name: "new".into(),
            grid: false,
            guide: GUIDE_CLASSES,
            currents: true,
            peaks: true,
            ompl: false,
        }
    }
    /// The prior work: uniform grid + lead following.
    pub fn prior() -> Self {
        Variant {
            name: "prior".into(),
            grid: true,
            guide: GUIDE_LEAD,
            ..Self::new_approach()
        }
    }
    /// OMPL's LTLPlanner on the mission projected to the plane (see bench/ompl_peer.cpp).
    pub fn ompl() -> Self {
        Variant {
            name: "ompl".into(),
            grid: true,
            guide: GUIDE_LEAD,
            ompl: true,
            ..Self::new_approach()
        }
    }
    /// `new` with one factor changed at a time, and `prior` for reference.
    pub fn ablations() -> Vec<Self> {
        let new = Self::new_approach();
        vec![
            new.clone(),
            Variant {
                name: "grid+classes".into(),
                grid: true,
                ..new.clone()
            },
            Variant {
                name: "prm+lead".into(),
                guide: GUIDE_LEAD,
                ..new.clone()
            },
            Variant {
                name: "no-currents".into(),
                currents: false,
                ..new.clone()
            },
            Variant {
                name: "flat-seafloor".into(),
                peaks: false,
                ..new
            },
            Self::prior(),
        ]
    }
}

/// A sweep: variants x kinds x n x seeds.
#[derive(Debug, Clone)]
pub struct Config {
    pub variants: Vec<Variant>,
    pub kinds: Vec<Kind>,
    pub ns: Vec<usize>,
    pub seeds: u64,
    /// Wall-time limit of one run (tables + planner), seconds.
    pub time_limit_s: f64,
    pub progress: bool,
    /// The compiled OMPL peer, for `ompl` variants (their runs are skipped without it).
    pub ompl_exe: Option<PathBuf>,
}

impl Config {
    /// The paper's sweep: both approaches, both kinds, n = 1..10.
    pub fn full(seeds: u64, time_limit_s: f64) -> Self {
        Config {
            variants: vec![Variant::new_approach(), Variant::prior()],
            kinds: vec![Kind::Coverage, Kind::Ordered],
            ns: (1..=10).collect(),
            seeds,
            time_limit_s,
            progress: true,
            ompl_exe: None,
        }
    }
    /// A smoke-test sweep: n in {1, 3, 5}, 2 seeds.
    pub fn quick(time_limit_s: f64) -> Self {
        Config {
            ns: vec![1, 3, 5],
            ..Self::full(2, time_limit_s)
        }
    }
}

/// One run's outcome: a CSV row.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    pub approach: String,
    pub mission: Kind,
    pub n: usize,
    pub seed: u64,
    pub solved: bool,
    /// Tables (DFA, world, decomposition) plus planner, seconds.
    pub time_s: f64,
    pub decomposition_s: f64,
    pub dfa_s: f64,
    /// The core planner alone (abstraction, search, improvement, verification).
    pub planner_s: f64,
    pub iterations: u32,
    pub vertices: u32,
    /// Plan duration and length (0 when unsolved).
    pub cost_s: f64,
    pub length_m: f64,
    /// `solved`, `timeout` or the planner's final status.
    pub status: String,
}

pub const CSV_HEADER: &str = "approach,mission,n,seed,solved,time_s,decomposition_s,dfa_s,planner_s,iterations,vertices,cost_s,length_m,status";

impl Row {
    pub fn csv(&self) -> String {
        format!(
            "{},{},{},{},{},{:.4},{:.4},{:.4},{:.4},{},{},{:.1},{:.1},{}",
            self.approach,
            self.mission.name(),
            self.n,
            self.seed,
            u8::from(self.solved),
            self.time_s,
            self.decomposition_s,
            self.dfa_s,
            self.planner_s,
            self.iterations,
            self.vertices,
            self.cost_s,
            self.length_m,
            self.status.replace(',', ";")
        )
    }
}

/// Rows of a results CSV written by [`run_to_dir`]; errors name the line and column.
pub fn parse_csv(text: &str) -> Result<Vec<Row>, String> {
    let mut lines = text.lines().enumerate();
    let header: Vec<&str> = match lines.next() {
        Some((_, h)) => h.split(',').collect(),
        None => return Err("empty file".into()),
    };
    let col = |name: &str| {
        header
            .iter()
            .position(|c| *c == name)
            .ok_or_else(|| format!("line 1: no column {name:?}"))
    };
    let idx = [
        "approach",
        "mission",
        "n",
        "seed",
        "solved",
        "time_s",
        "decomposition_s",
        "dfa_s",
        "planner_s",
        "iterations",
        "vertices",
        "cost_s",
        "length_m",
        "status",
    ]
    .map(col);
    let mut ix = [0usize; 14];
    for (i, r) in idx.into_iter().enumerate() {
        ix[i] = r?;
    }
    let mut rows = Vec::new();
    for (i, l) in lines {
        if l.trim().is_empty() {
            continue;
        }
        let f: Vec<&str> = l.split(',').collect();
        let get = |k: usize| -> Result<&str, String> {
            f.get(ix[k])
                .copied()
                .ok_or_else(|| format!("line {}: missing column {:?}", i + 1, header[ix[k]]))
        };
        let num = |k: usize| -> Result<f64, String> {
            let v = get(k)?;
            v.parse().map_err(|_| {
                format!(
                    "line {}: {}: expected a number, got {v:?}",
                    i + 1,
                    header[ix[k]]
                )
            })
        };
        let mission = match get(1)? {
            "coverage" => Kind::Coverage,
            "ordered" => Kind::Ordered,
            other => return Err(format!("line {}: mission: unknown {other:?}", i + 1)),
        };
        rows.push(Row {
            approach: get(0)?.to_string(),
            mission,
            n: num(2)? as usize,
            seed: num(3)? as u64,
            solved: get(4)? == "1",
            time_s: num(5)?,
            decomposition_s: num(6)?,
            dfa_s: num(7)?,
            planner_s: num(8)?,
            iterations: num(9)? as u32,
            vertices: num(10)? as u32,
            cost_s: num(11)?,
            length_m: num(12)?,
            status: get(13)?.to_string(),
        });
    }
    Ok(rows)
}

/// The generated paper mission `kind`-`n`, changed as `v` says.
pub fn mission(v: &Variant, kind: Kind, n: usize) -> Result<Mission, PlanError> {
    let file = format!("{}-{n}.toml", kind.name());
    let (_, mut text) = crate::mission::generate::generated_missions()
        .into_iter()
        .find(|(f, _)| *f == file)
        .ok_or_else(|| PlanError::input(format!("no generated mission {file}")))?;
    let mut swap = |from: &str, to: &str| {
        if !text.contains(from) {
            return Err(PlanError::input(format!(
                "{file}: generated text lacks {from:?}"
            )));
        }
        text = text.replace(from, to);
        Ok(())
    };
    if v.grid {
        swap("decomposition = \"prm\"", "decomposition = \"grid\"")?;
    }
    if !v.currents {
        swap(
            "kind = \"gyres\"\nseed = 3\nmax_speed = 0.5\nperiod_h = 12.0\n",
            "kind = \"none\"\n",
        )?;
    }
    if !v.peaks {
        swap(
            "kind = \"peaks\"\nseed = 7\nmean_depth = 150.0\nrelief = 60.0\nfeatures = 25\nuncertainty = 2.0\n",
            "kind = \"flat\"\nmean_depth = 150.0\n",
        )?;
    }
    toml::from_str(&text).map_err(|e| PlanError::input(format!("{file}: {e}")))
}

/// One run: tables for `seed`, then the planner with `v`'s guide until solved, a final
/// status, or the time limit (which covers the tables too).
pub fn run_one(
    v: &Variant,
    kind: Kind,
    n: usize,
    seed: u64,
    time_limit_s: f64,
) -> Result<Row, PlanError> {
    let pipeline = Pipeline::from_mission(mission(v, kind, n)?).with_seed(Some(seed));
    let t0 = Instant::now();
    // The DFA over the world's alphabet: the part of the tables the paper reports
    // separately, timed as the pipeline builds it.
    let dfa_s = pipeline.spec()?.compile_s;
    let built = pipeline.tables()?;
    let d = decode_tables(&built.bytes)?;
    let mut settings = d.settings;
    settings.seed = seed;
    settings.guide = v.guide;
    // The wall-time limit ends a run, not an iteration count.
    settings.max_iterations = u32::MAX;
    let env = WorldEnv {
        world: &d.world,
        params: &d.params,
        max_current_mps: settings.max_current_mps,
    };
    let tp = Instant::now();
    let mut buf =
        crate::plan::planner_buffers(&d.dfa, &d.dec, &auvplan_core::capacity::LARGE, &settings);
    let (status, stats, cost) =
        match Planner::new(&env, &d.dfa, &d.dec, &d.params, &settings, buf.storage()) {
            Err(s) => (format!("{s:?}"), Stats::default(), None),
            Ok(mut p) => {
                let end = loop {
                    let s = p.step(128);
                    if s.is_final() {
                        break Some(s);
                    }
                    if t0.elapsed().as_secs_f64() > time_limit_s {
                        break None;
                    }
                };
                let cost = p.plan().map(|pl| pl.cost);
                let status = match end {
                    None => "timeout".to_string(),
                    Some(PlannerStatus::Solved) => "solved".to_string(),
                    Some(s) => format!("{s:?}"),
                };
                (status, p.stats(), cost)
            }
        };
    let planner_s = tp.elapsed().as_secs_f64();
    let time_s = t0.elapsed().as_secs_f64();
    let solved = status == "solved";
    Ok(Row {
        approach: v.name.clone(),
        mission: kind,
        n,
        seed,
        solved,
        time_s,
        decomposition_s: built.decomposition_s,
        dfa_s,
        planner_s,
        iterations: stats.iterations,
        vertices: stats.vertices,
        cost_s: cost.map_or(0.0, |c| f64::from(c.duration_s)),
        length_m: cost.map_or(0.0, |c| f64::from(c.length_m)),
        status,
    })
}

/// The OMPL peer's source, written next to its binary.
pub const OMPL_PEER_SOURCE: &str = include_str!("../../bench/ompl_peer.cpp");

/// Compiles the OMPL peer into `dir` when `pkg-config` finds OMPL; `Err` says why not.
pub fn build_ompl_peer(dir: &Path) -> Result<PathBuf, String> {
    use std::process::Command;
    let cflags = Command::new("pkg-config")
        .args(["--cflags", "ompl"])
        .output()
        .map_err(|e| format!("pkg-config: {e}"))?;
    if !cflags.status.success() {
        return Err("libompl-dev not found by pkg-config (apt-get install libompl-dev)".into());
    }
    std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let src = dir.join("ompl_peer.cpp");
    let exe = dir.join("ompl_peer");
    std::fs::write(&src, OMPL_PEER_SOURCE).map_err(|e| format!("{}: {e}", src.display()))?;
    // OMPL's .pc names C++14 and boost's unversioned .so files that the runtime
    // package does not ship; the peer needs only OMPL's headers and libompl.
    let flags = String::from_utf8_lossy(&cflags.stdout).into_owned();
    let out = Command::new("g++")
        .args(["-O2", "-std=c++17", "-o"])
        .arg(&exe)
        .arg(&src)
        .args(flags.split_whitespace().filter(|f| !f.starts_with("-std=")))
        .args(["-lompl", "-lpthread"])
        .output()
        .map_err(|e| format!("g++: {e}"))?;
    if !out.status.success() {
        let err = String::from_utf8_lossy(&out.stderr);
        return Err(format!(
            "g++ failed: {}",
            err.lines().take(5).collect::<Vec<_>>().join("; ")
        ));
    }
    Ok(exe)
}

/// The peer's input for a mission: the plane projection of world, vehicle and areas.
pub fn ompl_input(m: &Mission, kind: Kind, seed: u64, time_limit_s: f64, grid: u32) -> String {
    let mut s = String::new();
    if let Some(w) = &m.world {
        let _ = writeln!(s, "bounds {} {} {} {}", w.x[0], w.x[1], w.y[0], w.y[1]);
        for o in &w.obstacles {
            match o {
                crate::mission::ObstacleSpec::Sphere { center, radius } => {
                    let _ = writeln!(s, "circle {} {} {radius}", center[0], center[1]);
                }
                crate::mission::ObstacleSpec::Box { min, max } => {
                    let _ = writeln!(s, "box {} {} {} {}", min[0], min[1], max[0], max[1]);
                }
            }
        }
    }
    if let Some(v) = &m.vehicle {
        // Compass heading (0 north, clockwise) to a math angle.
        let yaw = (90.0 - v.start.heading).to_radians();
        let _ = writeln!(s, "start {} {} {yaw}", v.start.x, v.start.y);
        let _ = writeln!(s, "speed {} {}", v.cruise_speed, v.max_speed);
        let _ = writeln!(s, "turn {}", v.max_turn_rate.to_radians());
        let _ = writeln!(s, "dt {}", v.dt);
        let _ = writeln!(s, "clearance {}", v.clearance);
    }
    for a in m.areas.values() {
        let _ = writeln!(
            s,
            "area {} {} {} {}",
            a.min[0], a.min[1], a.max[0], a.max[1]
        );
    }
    let spec = match kind {
        Kind::Coverage => "coverage",
        Kind::Ordered => "sequence",
    };
    let _ = writeln!(
        s,
        "grid {grid}\nspec {spec}\ntime_limit {time_limit_s}\nseed {seed}"
    );
    s
}

/// One run of the OMPL peer on a prepared input ([`ompl_input`]); killed if it
/// overruns the limit by 10 s.
pub fn run_ompl_input(exe: &Path, input: &str, time_limit_s: f64) -> Result<PeerRun, String> {
    use std::process::{Command, Stdio};
    let t0 = Instant::now();
    let mut child = Command::new(exe)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .map_err(|e| e.to_string())?;
    if let Some(mut i) = child.stdin.take() {
        i.write_all(input.as_bytes()).map_err(|e| e.to_string())?;
    }
    let status = loop {
        if let Some(st) = child.try_wait().map_err(|e| e.to_string())? {
            break Some(st);
        }
        if t0.elapsed().as_secs_f64() > time_limit_s + 10.0 {
            let _ = child.kill();
            let _ = child.wait();
            break None;
        }
        std::thread::sleep(std::time::Duration::from_millis(5));
    };
    let wall = t0.elapsed().as_secs_f64();
    let out = child
        .wait_with_output()
        .map(|o| String::from_utf8_lossy(&o.stdout).into_owned())
        .unwrap_or_default();
    // `solved 0|1 time_s T length_m L`
    let f: Vec<&str> = out.split_whitespace().collect();
    let run = |solved, time_s, length_m, status| PeerRun {
        solved,
        time_s,
        length_m,
        status,
    };
    Ok(match (status, f.as_slice()) {
        (Some(st), ["solved", ok, "time_s", t, "length_m", l]) if st.success() => {
            let solved = *ok == "1";
            let t = t.parse().unwrap_or(wall);
            let l = l.parse().unwrap_or(0.0);
            run(solved, t, l, if solved { "solved" } else { "timeout" })
        }
        (None, _) => run(false, wall, 0.0, "killed"),
        _ => run(false, wall, 0.0, "peer-error"),
    })
}

/// What one OMPL peer run gave.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PeerRun {
    pub solved: bool,
    pub time_s: f64,
    /// Solution length in the plane, m (0 when unsolved).
    pub length_m: f64,
    pub status: &'static str,
}

/// The grid OMPL's decomposition uses for a mission: as many cells as our roadmap
/// has samples, unless the mission names a grid.
pub fn ompl_grid(m: &Mission) -> u32 {
    m.planner
        .grid_cells
        .unwrap_or_else(|| (f64::from(m.planner.samples)).sqrt().ceil() as u32)
}

/// One run of the OMPL peer on a sweep mission.
pub fn run_ompl(
    exe: &Path,
    v: &Variant,
    kind: Kind,
    n: usize,
    seed: u64,
    time_limit_s: f64,
) -> Result<Row, PlanError> {
    let m = mission(v, kind, n)?;
    let input = ompl_input(&m, kind, seed, time_limit_s, ompl_grid(&m));
    let PeerRun {
        solved,
        time_s,
        length_m,
        status,
    } = run_ompl_input(exe, &input, time_limit_s)
        .map_err(|e| PlanError::no_plan(format!("ompl peer: {e}")))?;
    Ok(Row {
        approach: v.name.clone(),
        mission: kind,
        n,
        seed,
        solved,
        time_s,
        decomposition_s: 0.0,
        dfa_s: 0.0,
        planner_s: time_s,
        iterations: 0,
        vertices: 0,
        cost_s: 0.0,
        length_m,
        status: status.into(),
    })
}

/// Runs the sweep, calling `row` after each run (to stream the CSV).
pub fn sweep(cfg: &Config, mut row: impl FnMut(&Row)) -> Result<Vec<Row>, PlanError> {
    let variants: Vec<&Variant> = cfg
        .variants
        .iter()
        .filter(|v| !v.ompl || cfg.ompl_exe.is_some())
        .collect();
    let total = (variants.len() * cfg.kinds.len() * cfg.ns.len()) as u64 * cfg.seeds;
    let bar = if cfg.progress {
        indicatif::ProgressBar::new(total)
    } else {
        indicatif::ProgressBar::hidden()
    };
    bar.set_style(
        indicatif::ProgressStyle::with_template("{elapsed_precise} [{bar:30}] {pos}/{len} {msg}")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar())
            .progress_chars("=> "),
    );
    let mut rows = Vec::new();
    let mut solved = 0usize;
    // n outermost, so a sweep cut short still covers every approach at small n.
    for &n in &cfg.ns {
        for kind in &cfg.kinds {
            for v in &variants {
                for seed in 1..=cfg.seeds {
                    bar.set_message(format!(
                        "{} {}-{n} seed {seed} | solved {solved}/{}",
                        v.name,
                        kind.name(),
                        rows.len()
                    ));
                    let r = match (&cfg.ompl_exe, v.ompl) {
                        (Some(exe), true) => run_ompl(exe, v, *kind, n, seed, cfg.time_limit_s)?,
                        _ => run_one(v, *kind, n, seed, cfg.time_limit_s)?,
                    };
                    solved += usize::from(r.solved);
                    row(&r);
                    rows.push(r);
                    bar.inc(1);
                }
            }
        }
    }
    bar.finish_with_message(format!("solved {solved}/{}", rows.len()));
    Ok(rows)
}

/// Mean and (sample) standard deviation.
pub fn mean_sd(v: &[f64]) -> (f64, f64) {
    if v.is_empty() {
        return (f64::NAN, f64::NAN);
    }
    let m = v.iter().sum::<f64>() / v.len() as f64;
    let var = if v.len() > 1 {
        v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (v.len() - 1) as f64
    } else {
        0.0
    };
    (m, var.sqrt())
}

pub fn median(v: &[f64]) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    let k = s.len();
    if k % 2 == 1 {
        s[k / 2]
    } else {
        0.5 * (s[k / 2 - 1] + s[k / 2])
    }
}

/// Per (approach, kind, n): the solved runs' times, and the run count.
#[derive(Debug, Clone, PartialEq)]
pub struct Cell {
    pub approach: String,
    pub kind: Kind,
    pub n: usize,
    pub runs: usize,
    pub solved_times: Vec<f64>,
}

/// Groups rows into cells, approaches in first-seen order.
pub fn cells(rows: &[Row]) -> Vec<Cell> {
    let mut out: Vec<Cell> = Vec::new();
    for r in rows {
        let i = match out
            .iter()
            .position(|c| c.approach == r.approach && c.kind == r.mission && c.n == r.n)
        {
            Some(i) => i,
            None => {
                out.push(Cell {
                    approach: r.approach.clone(),
                    kind: r.mission,
                    n: r.n,
                    runs: 0,
                    solved_times: Vec::new(),
                });
                out.len() - 1
            }
        };
        let c = &mut out[i];
        c.runs += 1;
        if r.solved {
            c.solved_times.push(r.time_s);
        }
    }
    out
}

/// The series of the figure: (approach, kind) in first-seen order.
fn series(rows: &[Row]) -> Vec<(String, Kind)> {
    let mut s: Vec<(String, Kind)> = Vec::new();
    for r in rows {
        if !s.iter().any(|(a, k)| *a == r.approach && *k == r.mission) {
            s.push((r.approach.clone(), r.mission));
        }
    }
    s
}

/// Fig. 3: mean time (solved runs) against n with sd error bars, one path per
/// (approach, kind); no point where every run failed. Log-scale y when the means span
/// more than a factor of 20.
pub fn fig3_svg(rows: &[Row], time_limit_s: f64) -> String {
    let cells = cells(rows);
    let series = series(rows);
    let (w, h) = (880.0, 480.0);
    let (left, top, pw, ph) = (80.0, 50.0, 470.0, 360.0);
    let frame = Frame {
        x_m: [0.0, pw],
        y_m: [0.0, ph],
        left_px: left,
        top_px: top,
        width_px: pw,
        height_px: ph,
    };
    let mut svg = Svg::new(frame, w, h);
    let n_max = rows.iter().map(|r| r.n).max().unwrap_or(1).max(2) as f64;
    let stats: Vec<(f64, f64)> = cells
        .iter()
        .filter(|c| !c.solved_times.is_empty())
        .map(|c| mean_sd(&c.solved_times))
        .collect();
    let lo = stats
        .iter()
        .map(|(m, s)| (m - s).max(m * 0.5))
        .fold(f64::INFINITY, f64::min)
        .max(1e-3);
    let hi = stats
        .iter()
        .map(|(m, s)| m + s)
        .fold(0.0f64, f64::max)
        .max(time_limit_s.min(1.0));
    let log = stats.iter().map(|s| s.0).fold(0.0f64, f64::max)
        > 20.0 * stats.iter().map(|s| s.0).fold(f64::INFINITY, f64::min);
    let (y0, y1) = if log {
        (
            10f64.powf(lo.log10().floor()),
            10f64.powf(hi.log10().ceil()),
        )
    } else {
        (0.0, hi * 1.1)
    };
    let yv = |t: f64| -> f64 {
        if log {
            (t.max(y0).log10() - y0.log10()) / (y1.log10() - y0.log10()) * ph
        } else {
            (t - y0) / (y1 - y0) * ph
        }
    };
    let xv = |n: f64| (n - 0.5) / (n_max + 0.5 - 0.5) * pw;
    // Axes, ticks, grid.
    let axis = Style::stroke("#333", 1.0);
    svg.polyline(&[[0.0, ph], [0.0, 0.0], [pw, 0.0]], &axis);
    for n in 1..=n_max as usize {
        let x = xv(n as f64);
        svg.polyline(&[[x, 0.0], [x, -5.0]], &axis);
        let p = svg.frame.px([x, 0.0]);
        svg.text_px(p[0], p[1] + 18.0, 12.0, "middle", "#333", &n.to_string());
    }
    let mut ticks = Vec::new();
    if log {
        let mut t = y0;
        while t <= y1 * 1.0001 {
            ticks.push(t);
            t *= 10.0;
        }
    } else {
        let step = nice_step(y1 - y0, 6.0);
        let mut t = 0.0;
        while t <= y1 {
            ticks.push(t);
            t += step;
        }
    }
    let grid = Style::stroke("#ddd", 0.7);
    for t in ticks {
        let y = yv(t);
        svg.polyline(&[[0.0, y], [pw, y]], &grid);
        let p = svg.frame.px([0.0, y]);
        let label = if t >= 1.0 || t == 0.0 {
            format!("{t}")
        } else {
            format!("{t:.3}")
                .trim_end_matches('0')
                .trim_end_matches('.')
                .to_string()
        };
        svg.text_px(p[0] - 6.0, p[1] + 4.0, 12.0, "end", "#333", &label);
    }
    svg.text_px(
        left + pw / 2.0,
        top + ph + 40.0,
        13.0,
        "middle",
        "#111",
        "number of areas n",
    );
    svg.raw(&format!(
        "<text x=\"20\" y=\"{:.1}\" font-size=\"13\" text-anchor=\"middle\" fill=\"#111\" transform=\"rotate(-90 20 {:.1})\">time [s]{}</text>",
        top + ph / 2.0,
        top + ph / 2.0,
        if log { " (log scale)" } else { "" }
    ));
    svg.text_px(
        w / 2.0,
        28.0,
        15.0,
        "middle",
        "#111",
        &format!(
            "Planning time vs. number of areas (mean \u{b1} sd over solved runs; limit {time_limit_s} s)"
        ),
    );
    let colours = [
        "#1565c0", "#c62828", "#2e7d32", "#ef6c00", "#6a1b9a", "#00838f", "#5d4037", "#455a64",
    ];
    svg.begin_layer("series");
    let mut approaches: Vec<&str> = Vec::new();
    for (a, _) in &series {
        if !approaches.contains(&a.as_str()) {
            approaches.push(a);
        }
    }
    for (i, (a, k)) in series.iter().enumerate() {
        // One colour per approach; ordered missions dashed.
        let ai = approaches.iter().position(|x| x == a).unwrap_or(0);
        let colour = colours[ai % colours.len()];
        let mut st = Style::stroke(colour, 2.0);
        if *k == Kind::Ordered {
            st = st.dashed("6 4");
        }
        let pts: Vec<[f64; 2]> = cells
            .iter()
            .filter(|c| &c.approach == a && c.kind == *k && !c.solved_times.is_empty())
            .map(|c| [xv(c.n as f64), yv(mean_sd(&c.solved_times).0)])
            .collect();
        // One path per series (a single point is drawn as a zero-length path).
        let d: String = if pts.len() == 1 {
            let q = svg.frame.px(pts[0]);
            format!("M{:.1} {:.1} L{:.1} {:.1}", q[0], q[1], q[0], q[1])
        } else {
            pts.iter()
                .enumerate()
                .map(|(j, p)| {
                    let q = svg.frame.px(*p);
                    format!("{}{:.1} {:.1}", if j == 0 { "M" } else { " L" }, q[0], q[1])
                })
                .collect()
        };
        if !d.is_empty() {
            svg.raw(&format!(
                "<path class=\"series\" data-series=\"{a} {}\" d=\"{d}\" stroke=\"{colour}\" stroke-width=\"2\" fill=\"none\"{}/>",
                k.name(),
                if *k == Kind::Ordered {
                    " stroke-dasharray=\"6 4\""
                } else {
                    ""
                }
            ));
        }
        svg.markers(&pts, Marker::Circle, 5.0, &st.clone().filled(colour));
        let bar = Style::stroke(colour, 1.2);
        for c in cells
            .iter()
            .filter(|c| &c.approach == a && c.kind == *k && !c.solved_times.is_empty())
        {
            let (m, s) = mean_sd(&c.solved_times);
            let x = xv(c.n as f64);
            let (ya, yb) = (yv((m - s).max(y0)), yv(m + s));
            svg.segments(
                &[
                    ([x, ya], [x, yb]),
                    ([x - 4.0, ya], [x + 4.0, ya]),
                    ([x - 4.0, yb], [x + 4.0, yb]),
                ],
                &bar,
            );
            if c.solved_times.len() < c.runs {
                let p = svg.frame.px([x, yb]);
                svg.text_px(
                    p[0] + 6.0,
                    p[1] - 2.0,
                    9.0,
                    "start",
                    colour,
                    &format!("{}/{}", c.solved_times.len(), c.runs),
                );
            }
        }
        // Every run failed: a cross on the top edge instead of a point.
        let failed: Vec<[f64; 2]> = cells
            .iter()
            .filter(|c| &c.approach == a && c.kind == *k && c.solved_times.is_empty())
            .map(|c| [xv(c.n as f64), ph - 6.0 - 4.0 * i as f64])
            .collect();
        svg.markers(&failed, Marker::Cross, 6.0, &Style::stroke(colour, 1.5));
        // Legend.
        let ly = top + 10.0 + 22.0 * i as f64;
        let lx = left + pw + 20.0;
        svg.raw(&format!(
            "<line x1=\"{lx:.1}\" y1=\"{ly:.1}\" x2=\"{:.1}\" y2=\"{ly:.1}\" stroke=\"{colour}\" stroke-width=\"2\"{}/>",
            lx + 30.0,
            if *k == Kind::Ordered {
                " stroke-dasharray=\"6 4\""
            } else {
                ""
            }
        ));
        let label = match a.as_str() {
            "new" => format!("new (PRM + classes), {}", k.name()),
            "prior" => format!("prior (grid + lead), {}", k.name()),
            "ompl" => match k {
                Kind::Coverage => "OMPL LTLPlanner (2-D), coverage".to_string(),
                Kind::Ordered => "OMPL LTLPlanner (2-D), sequence".to_string(),
            },
            _ => format!("{a}, {}", k.name()),
        };
        svg.text_px(lx + 36.0, ly + 4.0, 11.0, "start", "#111", &label);
    }
    svg.end_layer();
    svg.text_px(
        left + pw + 20.0,
        top + 20.0 + 22.0 * series.len() as f64,
        10.0,
        "start",
        "#555",
        "k/m: k of m runs solved; x on top: none solved",
    );
    svg.finish()
}

/// The results table (markdown): per approach, kind and n, solved runs and the median
/// and mean +- sd of time over solved runs.
pub fn table(rows: &[Row]) -> String {
    let mut s = String::from(
        "| approach | mission | n | solved | median s | mean ± sd s |\n|---|---|---|---|---|---|\n",
    );
    for c in cells(rows) {
        let (m, sd) = mean_sd(&c.solved_times);
        let (med, ms) = if c.solved_times.is_empty() {
            ("—".to_string(), "—".to_string())
        } else {
            (
                format!("{:.2}", median(&c.solved_times)),
                format!("{m:.2} ± {sd:.2}"),
            )
        };
        let _ = writeln!(
            s,
            "| {} | {} | {} | {}/{} | {med} | {ms} |",
            c.approach,
            c.kind.name(),
            c.n,
            c.solved_times.len(),
            c.runs
        );
    }
    s
}

/// Per variant and kind over every n: solved share and median time (time-outs count at
/// the limit, so failures are not hidden by the median of the successes).
pub fn ablation_table(rows: &[Row], time_limit_s: f64) -> String {
    let mut s = String::from(
        "| variant | mission | solved | median s (failures at limit) | mean s of solved |\n|---|---|---|---|---|\n",
    );
    for (a, k) in series(rows) {
        let rs: Vec<&Row> = rows
            .iter()
            .filter(|r| r.approach == a && r.mission == k)
            .collect();
        let all: Vec<f64> = rs
            .iter()
            .map(|r| if r.solved { r.time_s } else { time_limit_s })
            .collect();
        let ok: Vec<f64> = rs.iter().filter(|r| r.solved).map(|r| r.time_s).collect();
        let _ = writeln!(
            s,
            "| {a} | {} | {}/{} | {:.2} | {:.2} |",
            k.name(),
            ok.len(),
            rs.len(),
            median(&all),
            mean_sd(&ok).0
        );
    }
    s
}

/// Ratios of mean times (solved runs) of `prior` and `ompl` to `new`, per kind and n.
pub fn ratio_table(rows: &[Row]) -> String {
    let cs = cells(rows);
    let mean = |a: &str, k: Kind, n: usize| {
        cs.iter()
            .find(|c| c.approach == a && c.kind == k && c.n == n && !c.solved_times.is_empty())
            .map(|c| mean_sd(&c.solved_times).0)
    };
    let others: Vec<&str> = ["prior", "ompl"]
        .into_iter()
        .filter(|o| rows.iter().any(|r| r.approach == *o))
        .collect();
    if others.is_empty() || !rows.iter().any(|r| r.approach == "new") {
        return String::new();
    }
    let mut s = format!(
        "\n| mission | n |{}\n|---|---|{}\n",
        others
            .iter()
            .map(|o| format!(" {o} / new |"))
            .collect::<String>(),
        "---|".repeat(others.len())
    );
    let mut keys: Vec<(Kind, usize)> = cs.iter().map(|c| (c.kind, c.n)).collect();
    keys.sort();
    keys.dedup();
    for (k, n) in keys {
        let _ = write!(s, "| {} | {n} |", k.name());
        for o in &others {
            match (mean(o, k, n), mean("new", k, n)) {
                (Some(x), Some(y)) if y > 0.0 => {
                    let _ = write!(s, " {:.2} |", x / y);
                }
                _ => s.push_str(" — |"),
            }
        }
        s.push('\n');
    }
    s
}

/// Runs `cfg`, streaming rows to `dir/csv_name`, then writes fig3.svg (sweeps only).
pub fn run_to_dir(
    cfg: &Config,
    dir: &Path,
    csv_name: &str,
    figure: bool,
) -> Result<Vec<Row>, PlanError> {
    let io = |p: &Path, e: std::io::Error| PlanError::input(format!("{}: {e}", p.display()));
    std::fs::create_dir_all(dir).map_err(|e| io(dir, e))?;
    let csv_path = dir.join(csv_name);
    let mut f = std::fs::File::create(&csv_path).map_err(|e| io(&csv_path, e))?;
    writeln!(f, "{CSV_HEADER}").map_err(|e| io(&csv_path, e))?;
    let mut err = None;
    let rows = sweep(cfg, |r| {
        if let Err(e) = writeln!(f, "{}", r.csv()).and_then(|()| f.flush()) {
            err.get_or_insert(e);
        }
    })?;
    if let Some(e) = err {
        return Err(io(&csv_path, e));
    }
    if figure {
        let p = dir.join("fig3.svg");
        std::fs::write(&p, fig3_svg(&rows, cfg.time_limit_s)).map_err(|e| io(&p, e))?;
    }
    Ok(rows)
}

/// Options of `auvplan bench`.
#[derive(Debug, Clone)]
pub struct BenchArgs {
    pub quick: bool,
    pub ablations: bool,
    pub out: PathBuf,
    pub seeds: Option<u64>,
    pub time_limit_s: Option<f64>,
    /// Comma-separated n values overriding the sweep's.
    pub ns: Option<Vec<usize>>,
    /// Approaches to run (`new`, `prior`, `ompl`); default new, prior and (full sweep,
    /// when libompl-dev is installed) ompl.
    pub approaches: Option<Vec<String>>,
    /// Instead of running: redraw fig3.svg (and the tables) from these results files.
    pub replot: Option<Vec<PathBuf>>,
}

/// `auvplan bench`: returns the text to print.
pub fn bench_command(a: &BenchArgs) -> Result<String, PlanError> {
    if let Some(t) = a.time_limit_s
        && !(t.is_finite() && t > 0.0)
    {
        return Err(PlanError::input(format!(
            "--time-limit: expected a positive number of seconds, got {t}"
        )));
    }
    if a.seeds == Some(0) {
        return Err(PlanError::input("--seeds: expected at least 1"));
    }
    if let Some(files) = &a.replot {
        let mut rows = Vec::new();
        for f in files {
            let text = std::fs::read_to_string(f)
                .map_err(|e| PlanError::input(format!("{}: {e}", f.display())))?;
            rows.extend(
                parse_csv(&text).map_err(|e| PlanError::input(format!("{}: {e}", f.display())))?,
            );
        }
        let limit = a.time_limit_s.unwrap_or(30.0);
        std::fs::create_dir_all(&a.out)
            .map_err(|e| PlanError::input(format!("{}: {e}", a.out.display())))?;
        let p = a.out.join("fig3.svg");
        std::fs::write(&p, fig3_svg(&rows, limit))
            .map_err(|e| PlanError::input(format!("{}: {e}", p.display())))?;
        return Ok(format!(
            "{}{}\nwrote {}",
            table(&rows),
            ratio_table(&rows),
            p.display()
        ));
    }
    let mut cfg = if a.quick {
        Config::quick(a.time_limit_s.unwrap_or(3.0))
    } else {
        Config::full(a.seeds.unwrap_or(10), a.time_limit_s.unwrap_or(30.0))
    };
    if let Some(s) = a.seeds {
        cfg.seeds = s;
    }
    if let Some(ns) = &a.ns {
        if ns.iter().any(|&n| !(1..=10).contains(&n)) || ns.is_empty() {
            return Err(PlanError::input("--n: expected values in 1..=10"));
        }
        cfg.ns = ns.clone();
    }
    let mut notes = String::new();
    let names = a.approaches.clone().unwrap_or_else(|| {
        let mut v = vec!["new".to_string(), "prior".to_string()];
        if !a.quick && !a.ablations {
            v.push("ompl".into());
        }
        v
    });
    let mut variants = Vec::new();
    for name in &names {
        variants.push(match name.as_str() {
            "new" => Variant::new_approach(),
            "prior" => Variant::prior(),
            "ompl" => Variant::ompl(),
            other => {
                return Err(PlanError::input(format!(
                    "--approaches: unknown {other:?}, expected new, prior or ompl"
                )));
            }
        });
    }
    if variants.iter().any(|v| v.ompl) {
        match build_ompl_peer(&a.out) {
            Ok(exe) => cfg.ompl_exe = Some(exe),
            Err(e) => {
                let _ = writeln!(notes, "OMPL peer skipped: {e}");
                eprintln!("OMPL peer skipped: {e}");
            }
        }
    }
    cfg.variants = variants;
    if a.ablations {
        cfg.variants = Variant::ablations();
        if a.seeds.is_none() {
            cfg.seeds = if a.quick { 1 } else { 5 };
        }
        let rows = run_to_dir(&cfg, &a.out, "ablations.csv", false)?;
        return Ok(format!(
            "{}\n{}\nwrote {}",
            ablation_table(&rows, cfg.time_limit_s),
            table(&rows),
            a.out.join("ablations.csv").display()
        ));
    }
    let rows = run_to_dir(&cfg, &a.out, "results.csv", true)?;
    Ok(format!(
        "{notes}{}{}\nwrote {} and {}",
        table(&rows),
        ratio_table(&rows),
        a.out.join("results.csv").display(),
        a.out.join("fig3.svg").display()
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(approach: &str, kind: Kind, n: usize, solved: bool, t: f64) -> Row {
        Row {
            approach: approach.into(),
            mission: kind,
            n,
            seed: 1,
            solved,
            time_s: t,
            decomposition_s: 0.0,
            dfa_s: 0.0,
            planner_s: t,
            iterations: 1,
            vertices: 1,
            cost_s: 0.0,
            length_m: 0.0,
            status: if solved { "solved" } else { "timeout" }.into(),
        }
    }

    #[test]
    fn csv_round_trips_and_errors_name_the_line() {
        let rows = vec![
            row("new", Kind::Coverage, 3, true, 0.25),
            row("ompl", Kind::Ordered, 10, false, 20.0),
        ];
        let text: String = std::iter::once(CSV_HEADER.to_string())
            .chain(rows.iter().map(Row::csv))
            .map(|l| l + "\n")
            .collect();
        assert_eq!(parse_csv(&text).unwrap(), rows);
        let bad = text.replace("0.2500", "x");
        assert!(parse_csv(&bad).unwrap_err().starts_with("line 2: time_s"));
        assert!(parse_csv("a,b\n").unwrap_err().contains("no column"));
    }

    #[test]
    fn ompl_input_projects_the_mission_to_the_plane() {
        let m = mission(&Variant::ompl(), Kind::Ordered, 4).unwrap();
        let t = ompl_input(&m, Kind::Ordered, 7, 20.0, 25);
        let count = |k: &str| t.lines().filter(|l| l.starts_with(k)).count();
        assert_eq!(count("area "), 4);
        assert_eq!(count("circle "), m.world.as_ref().unwrap().obstacles.len());
        assert!(t.contains("bounds 0 2000 0 2000\n"));
        assert!(t.contains("spec sequence\n") && t.contains("seed 7\n"));
        assert!(t.contains("grid 25\n") && t.contains("time_limit 20\n"));
        // Heading 45 (north-east) is yaw pi/4.
        let yaw: f64 = t
            .lines()
            .find(|l| l.starts_with("start "))
            .and_then(|l| l.split(' ').nth(3))
            .unwrap()
            .parse()
            .unwrap();
        assert!((yaw - std::f64::consts::FRAC_PI_4).abs() < 1e-9);
    }

    #[test]
    fn statistics() {
        assert_eq!(mean_sd(&[1.0, 3.0]), (2.0, 2f64.sqrt()));
        assert_eq!(mean_sd(&[5.0]), (5.0, 0.0));
        assert!(mean_sd(&[]).0.is_nan());
        assert_eq!(median(&[3.0, 1.0, 2.0]), 2.0);
        assert_eq!(median(&[4.0, 1.0, 2.0, 3.0]), 2.5);
    }

    #[test]
    fn figure_skips_failed_points_and_goes_log_when_spread() {
        let rows = vec![
            row("new", Kind::Coverage, 1, true, 0.1),
            row("new", Kind::Coverage, 2, true, 0.2),
            row("prior", Kind::Coverage, 1, true, 5.0),
            row("prior", Kind::Coverage, 2, false, 30.0),
        ];
        let svg = fig3_svg(&rows, 30.0);
        let paths: Vec<&str> = svg
            .lines()
            .filter(|l| l.contains("class=\"series\""))
            .collect();
        assert_eq!(paths.len(), 2);
        // The prior series has one point only: a zero-length path, no second vertex.
        let prior = paths.iter().find(|l| l.contains("prior")).unwrap();
        assert_eq!(prior.matches(" L").count(), 1);
        assert!(svg.contains("(log scale)"));
        assert!(svg.contains("x on top"));
        let t = table(&rows);
        assert!(t.contains("| prior | coverage | 2 | 0/1 | — | — |"));
        assert!(t.contains("| new | coverage | 1 | 1/1 | 0.10 | 0.10 ± 0.00 |"));
        let a = ablation_table(&rows, 30.0);
        assert!(a.contains("| prior | coverage | 1/2 | 17.50 | 5.00 |"));
    }

    #[test]
    fn variants_change_one_factor() {
        let m = mission(&Variant::new_approach(), Kind::Ordered, 3).unwrap();
        assert_eq!(m.areas.len(), 3);
        assert_eq!(
            m.planner.decomposition,
            crate::mission::DecompositionKind::Prm
        );
        let v = Variant::ablations();
        let grid = mission(&v[1], Kind::Ordered, 3).unwrap();
        assert_eq!(
            grid.planner.decomposition,
            crate::mission::DecompositionKind::Grid
        );
        let flat = mission(&v[4], Kind::Coverage, 2).unwrap();
        let still = mission(&v[3], Kind::Coverage, 2).unwrap();
        let w = |m: &Mission| format!("{:?}", m.world.as_ref().unwrap());
        assert!(w(&flat).contains("Flat") && !w(&flat).contains("Peaks"));
        assert!(!w(&still).contains("Gyres") && w(&still).contains("Peaks"));
        assert_eq!(v.iter().filter(|x| x.guide == GUIDE_LEAD).count(), 2);
    }
}
