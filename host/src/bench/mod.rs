//! `auvplan bench`: the paper's experiments (Fig. 3) and ablations.
//!
//! Missions are the generated coverage-N and ordered-N of the paper's world
//! (`mission::generate`), N areas out of the same ten; past ten ([`PAPER_MAX_N`]), the
//! 3 km x 3 km world of the same kind (`wide_coverage_mission`, issue 19), N areas out
//! of the same thirty, so the sweep reaches the composite automaton (coverage of more
//! than 12 areas). Each run builds the tables for
//! a seed (the seed drives the PRM samples and the planner) and plans under a wall-time
//! limit covering the whole run (tables and planner). Approaches:
//! - `new`: the paper, PRM decomposition + equivalence-class selection, extensions by
//!   helm steering toward sampled targets;
//! - `prior`: the prior work (Plaku 2012, as Syclop and OMPL's LTLPlanner), uniform
//!   grid + lead following (`planner::lead`) + random controls
//!   (`planner::random_control`: a random helm set-point held for a random duration);
//! - `prior + our steering`: the prior work's grid and lead with `new`'s steering, so
//!   the figure separates what steering buys (prior against it) from what the PRM and
//!   equivalence classes buy (it against new).
//!
//! Ablations change one factor of `new` at a time: the decomposition (grid), the guide
//! (lead), the currents (none), the seafloor (flat); both priors for reference.
//! Outputs: results.csv (or ablations.csv), one row per run, and fig3.svg (mean and sd
//! of time against N).
//!
//! The full sweep stops an approach, per mission kind, at the first N where all of its
//! seeds time out: the larger N are not run, and get one `skipped` row each in the CSV
//! (seed 0), so the table and figure can say "timed out from N = k" (see
//! [`Config::stop_when_all_timed_out`]). That keeps the sweep to N = 30 within minutes
//! where an approach that times out at N = 12 would otherwise time out at every N.

use std::fmt::Write as _;
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

use auvplan_core::planner::{
    EXTENSION_RANDOM, EXTENSION_STEER, GUIDE_CLASSES, GUIDE_LEAD, Planner, PlannerStatus, Stats,
    WorldEnv,
};

use crate::mission::Mission;
use crate::pipeline::Pipeline;
use crate::plan::{PlanError, decode_tables};
use crate::svg::{Frame, Marker, Style, Svg, nice_step};

mod fig3;
mod ompl;
mod report;
mod stats;

pub use fig3::fig3_svg;
pub use ompl::*;
pub use report::{ablation_table, ratio_table, table};
use stats::series;
pub use stats::{Cell, Stop, Unsolved, cells, mean_sd, median, stops, unsolved};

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
    /// How plain extensions move the vehicle: `EXTENSION_STEER` or `EXTENSION_RANDOM`
    /// (set on the planner in process; the tables are the same).
    pub extension: u8,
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
            extension: EXTENSION_STEER,
            currents: true,
            peaks: true,
            ompl: false,
        }
    }
    /// The prior work (Plaku 2012 / Syclop): uniform grid + lead following + random
    /// controls.
    pub fn prior() -> Self {
        Variant {
            name: "prior".into(),
            grid: true,
            guide: GUIDE_LEAD,
            extension: EXTENSION_RANDOM,
            ..Self::new_approach()
        }
    }
    /// The prior work's grid and lead with `new`'s helm steering (what `prior` was
    /// before it extended by random controls).
    pub fn prior_steered() -> Self {
        Variant {
            name: PRIOR_STEERED.into(),
            extension: EXTENSION_STEER,
            ..Self::prior()
        }
    }
    /// The approach `name` (`new`, `prior`, `prior + our steering` or its short forms
    /// `prior+steering` and `prior-steering`, `ompl`).
    pub fn by_name(name: &str) -> Option<Self> {
        match name.trim() {
            "new" => Some(Self::new_approach()),
            "prior" => Some(Self::prior()),
            PRIOR_STEERED | "prior+steering" | "prior-steering" | "prior+our-steering" => {
                Some(Self::prior_steered())
            }
            "ompl" => Some(Self::ompl()),
            _ => None,
        }
    }
    /// The approaches `auvplan bench` runs by default: new, prior (random controls),
    /// prior + our steering and, with `ompl`, OMPL's LTLPlanner.
    pub fn approaches(ompl: bool) -> Vec<Self> {
        let mut v = vec![Self::new_approach(), Self::prior(), Self::prior_steered()];
        if ompl {
            v.push(Self::ompl());
        }
        v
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
    /// `new` with one factor changed at a time, and both priors for reference.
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
            Self::prior_steered(),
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
    /// Stop an approach (per kind) at the first n where every one of its seeds timed
    /// out: the larger n are not run and get a [`Row::skipped`] row each. (A run that
    /// ends otherwise unsolved, say by a capacity, costs little and does not stop it.)
    pub stop_when_all_timed_out: bool,
}

/// The largest n of the paper's world (its ten areas); larger n are the wide world's.
pub const PAPER_MAX_N: usize = 10;
/// The largest n `auvplan bench` sweeps (`--n`); the wide world's generator goes to 64,
/// the figure to 30.
pub const MAX_N: usize = 30;
/// The full sweep's n: the paper's 1..=10, then the wide world's up to 30.
pub const FULL_NS: [usize; 15] = [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 12, 15, 20, 25, 30];
/// Seeds and time limit of the full sweep (`auvplan bench` without options).
pub const FULL_SEEDS: u64 = 10;
pub const FULL_TIME_LIMIT_S: f64 = 30.0;

impl Config {
    /// The paper's sweep extended to n = 30 ([`FULL_NS`]): new and prior, both kinds
    /// (`auvplan bench` runs [`Variant::approaches`]: prior + our steering too), each
    /// approach stopped at the first n where all its seeds time out.
    pub fn full(seeds: u64, time_limit_s: f64) -> Self {
        Config {
            variants: vec![Variant::new_approach(), Variant::prior()],
            kinds: vec![Kind::Coverage, Kind::Ordered],
            ns: FULL_NS.to_vec(),
            seeds,
            time_limit_s,
            progress: true,
            ompl_exe: None,
            stop_when_all_timed_out: true,
        }
    }
    /// A smoke-test sweep: n in {1, 3, 5}, 2 seeds, every run made.
    pub fn quick(time_limit_s: f64) -> Self {
        Config {
            ns: vec![1, 3, 5],
            stop_when_all_timed_out: false,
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
    /// `solved`, `timeout`, the planner's final status, or `skipped` (not run: see
    /// [`Row::skipped`]).
    pub status: String,
}

/// The status of a [`Row::skipped`] row.
pub const SKIPPED: &str = "skipped";
/// The status of a run ended by the time limit.
pub const TIMEOUT: &str = "timeout";
/// How the status of a [`Row::error`] row starts.
pub const ERROR_PREFIX: &str = "error: ";

/// The name of the `prior + our steering` approach.
pub const PRIOR_STEERED: &str = "prior + our steering";

pub const CSV_HEADER: &str = "approach,mission,n,seed,solved,time_s,decomposition_s,dfa_s,planner_s,iterations,vertices,cost_s,length_m,status";

impl Row {
    /// The row of an (approach, kind, n) not run because the approach solved no seed
    /// of that kind at a smaller n: seed 0, unsolved, zero times, status `skipped`.
    pub fn skipped(approach: &str, mission: Kind, n: usize) -> Self {
        Row {
            approach: approach.to_string(),
            mission,
            n,
            seed: 0,
            solved: false,
            time_s: 0.0,
            decomposition_s: 0.0,
            dfa_s: 0.0,
            planner_s: 0.0,
            iterations: 0,
            vertices: 0,
            cost_s: 0.0,
            length_m: 0.0,
            status: SKIPPED.to_string(),
        }
    }
    pub fn is_skipped(&self) -> bool {
        self.status == SKIPPED
    }
    /// The row of a run the pipeline refused before planning (status `error: ...`).
    pub fn error(
        approach: &str,
        mission: Kind,
        n: usize,
        seed: u64,
        time_s: f64,
        e: &PlanError,
    ) -> Self {
        let msg: String = e
            .to_string()
            .chars()
            .map(|c| if c.is_control() { ' ' } else { c })
            .collect();
        Row {
            seed,
            time_s,
            status: format!("{ERROR_PREFIX}{msg}"),
            ..Self::skipped(approach, mission, n)
        }
    }
    pub fn is_error(&self) -> bool {
        self.status.starts_with(ERROR_PREFIX)
    }
    /// Ended by the time limit (status `timeout`).
    pub fn is_timeout(&self) -> bool {
        self.status == TIMEOUT
    }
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

/// The text of the wide world's mission `kind`-`n` (n areas in the 3 km x 3 km world
/// of `wide_coverage_mission`; ordered: the paper's ordered spec over the same areas).
pub fn wide_mission_text(kind: Kind, n: usize) -> Result<String, PlanError> {
    use crate::mission::generate::{coverage_spec, ordered_spec, wide_coverage_mission};
    if !(1..=64).contains(&n) {
        return Err(PlanError::input(format!(
            "the wide world has 1..=64 areas, not {n}"
        )));
    }
    let text = wide_coverage_mission(n);
    Ok(match kind {
        Kind::Coverage => text,
        Kind::Ordered => {
            let spec = |s: String| format!("spec = \"{s}\"\n");
            let (from, to) = (spec(coverage_spec(n)), spec(ordered_spec(n)));
            if !text.contains(&from) {
                return Err(PlanError::input(format!(
                    "wide coverage-{n}: generated text lacks {from:?}"
                )));
            }
            text.replace(&from, &to)
                .replace(
                    &format!("name = \"coverage-{n}\""),
                    &format!("name = \"ordered-{n}\""),
                )
                .replacen(
                    "visit every area, in any order.",
                    "visit a1, then a2, ... in turn, entering no other area on the way.",
                    1,
                )
        }
    })
}

/// The wide world's mission `kind`-`n`, parsed (see [`wide_mission_text`]).
pub fn wide_mission(kind: Kind, n: usize) -> Result<Mission, PlanError> {
    let text = wide_mission_text(kind, n)?;
    toml::from_str(&text).map_err(|e| PlanError::input(format!("wide {}-{n}: {e}", kind.name())))
}

/// The generated mission `kind`-`n`, changed as `v` says: the paper's for
/// n <= [`PAPER_MAX_N`], the wide world's past it.
pub fn mission(v: &Variant, kind: Kind, n: usize) -> Result<Mission, PlanError> {
    let (file, mut text) = if n > PAPER_MAX_N {
        (
            format!("wide {}-{n}", kind.name()),
            wide_mission_text(kind, n)?,
        )
    } else {
        let file = format!("{}-{n}.toml", kind.name());
        let (_, text) = crate::mission::generate::generated_missions()
            .into_iter()
            .find(|(f, _)| *f == file)
            .ok_or_else(|| PlanError::input(format!("no generated mission {file}")))?;
        (file, text)
    };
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
    settings.extension = v.extension;
    // The wall-time limit ends a run, not an iteration count.
    settings.max_iterations = u32::MAX;
    let env = WorldEnv {
        world: &d.world,
        params: &d.params,
        max_current_mps: settings.max_current_mps,
    };
    let tp = Instant::now();
    let mut buf = crate::plan::planner_buffers(&d, &auvplan_core::capacity::LARGE, &settings);
    let (storage, interner) = buf.split();
    let (aut, _) = crate::plan::automaton(&d, interner)?;
    let (status, stats, cost) = match Planner::new(&env, aut, &d.dec, &d.params, &settings, storage)
    {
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
                None => TIMEOUT.to_string(),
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

/// Runs the sweep, calling `row` after each run (to stream the CSV).
pub fn sweep(cfg: &Config, mut row: impl FnMut(&Row)) -> Result<Vec<Row>, PlanError> {
    let variants: Vec<&Variant> = cfg
        .variants
        .iter()
        .filter(|v| !v.ompl || cfg.ompl_exe.is_some())
        .collect();
    // Ascending, so "stop at the first n none solved" means the smaller n first.
    let mut ns = cfg.ns.clone();
    ns.sort_unstable();
    ns.dedup();
    let total = (variants.len() * cfg.kinds.len() * ns.len()) as u64 * cfg.seeds;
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
    // (approach, kind) pairs stopped: none of their seeds solved at some smaller n.
    let mut stopped: Vec<(String, Kind)> = Vec::new();
    // n outermost, so a sweep cut short still covers every approach at small n.
    for &n in &ns {
        for kind in &cfg.kinds {
            for v in &variants {
                if stopped.iter().any(|(a, k)| *a == v.name && k == kind) {
                    let r = Row::skipped(&v.name, *kind, n);
                    row(&r);
                    rows.push(r);
                    bar.inc(cfg.seeds);
                    continue;
                }
                let mut all_timeouts = true;
                for seed in 1..=cfg.seeds {
                    bar.set_message(format!(
                        "{} {}-{n} seed {seed} | solved {solved}/{}",
                        v.name,
                        kind.name(),
                        rows.len()
                    ));
                    let t0 = Instant::now();
                    let r = match (&cfg.ompl_exe, v.ompl) {
                        (Some(exe), true) => run_ompl(exe, v, *kind, n, seed, cfg.time_limit_s),
                        _ => run_one(v, *kind, n, seed, cfg.time_limit_s),
                    };
                    // A mission the pipeline refuses (say a spec past the DFA limits)
                    // is a row, not the end of the sweep: it says nothing of the
                    // planner, so it neither solves nor stops the series.
                    let r = r.unwrap_or_else(|e| {
                        bar.println(format!("{} {}-{n} seed {seed}: {e}", v.name, kind.name()));
                        Row::error(&v.name, *kind, n, seed, t0.elapsed().as_secs_f64(), &e)
                    });
                    solved += usize::from(r.solved);
                    all_timeouts &= r.is_timeout();
                    row(&r);
                    rows.push(r);
                    bar.inc(1);
                }
                if cfg.stop_when_all_timed_out && all_timeouts {
                    bar.println(format!(
                        "{} {}: every seed timed out at n = {n}; larger n not run",
                        v.name,
                        kind.name()
                    ));
                    stopped.push((v.name.clone(), *kind));
                }
            }
        }
    }
    let runs = rows.iter().filter(|r| !r.is_skipped()).count();
    bar.finish_with_message(format!("solved {solved}/{runs}"));
    Ok(rows)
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
    /// Approaches to run (`new`, `prior`, `prior + our steering`, `ompl`); default new,
    /// prior, prior + our steering and (full sweep, when libompl-dev is installed) ompl.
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
        Config::full(
            a.seeds.unwrap_or(FULL_SEEDS),
            a.time_limit_s.unwrap_or(FULL_TIME_LIMIT_S),
        )
    };
    if let Some(s) = a.seeds {
        cfg.seeds = s;
    }
    if let Some(ns) = &a.ns {
        if ns.iter().any(|&n| !(1..=MAX_N).contains(&n)) || ns.is_empty() {
            return Err(PlanError::input(format!(
                "--n: expected values in 1..={MAX_N} (past {PAPER_MAX_N}: the 3 km world)"
            )));
        }
        cfg.ns = ns.clone();
    }
    let mut notes = String::new();
    let variants = match &a.approaches {
        None => Variant::approaches(!a.quick && !a.ablations),
        Some(names) => {
            let mut variants = Vec::new();
            for name in names {
                variants.push(Variant::by_name(name).ok_or_else(|| {
                    PlanError::input(format!(
                        "--approaches: unknown {name:?}, expected new, prior, \
                         prior+steering (prior + our steering) or ompl"
                    ))
                })?);
            }
            variants
        }
    };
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
        // The ablation table's medians count failures at the limit over every n, so
        // every run is made; and the paper's n only, unless --n says otherwise.
        cfg.stop_when_all_timed_out = false;
        if a.ns.is_none() && !a.quick {
            cfg.ns = (1..=PAPER_MAX_N).collect();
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
        assert!(svg.contains("x at the limit line"));
        assert!(svg.contains("time limit 30 s"));
        assert!(svg.contains("prior, coverage: timed out from n = 2"));
        let t = table(&rows);
        assert!(t.contains("| prior | coverage | 2 | 0/1 | — | — |"));
        assert!(t.contains("| new | coverage | 1 | 1/1 | 0.10 | 0.10 ± 0.00 |"));
        let a = ablation_table(&rows, 30.0);
        assert!(a.contains("| prior | coverage | 1/2 | 17.50 | 5.00 |"));
    }

    #[test]
    fn a_series_that_solves_nothing_is_stopped_and_the_outputs_say_from_which_n() {
        let mut rows = vec![
            row("new", Kind::Coverage, 10, true, 0.5),
            row("new", Kind::Coverage, 20, true, 2.0),
            row("prior", Kind::Coverage, 10, false, 20.0),
            Row::skipped("prior", Kind::Coverage, 20),
        ];
        rows[2].seed = 2;
        let st = stops(&rows);
        assert_eq!(st.len(), 1);
        assert_eq!((st[0].approach.as_str(), st[0].n), ("prior", 10));
        assert_eq!(st[0].skipped, vec![20]);
        assert_eq!(
            st[0].describe(),
            "all 1 runs timed out at n = 10; n = 20 not run"
        );
        // A skipped row is no run: no cell, no ablation count.
        assert!(
            !cells(&rows)
                .iter()
                .any(|c| c.n == 20 && c.approach == "prior")
        );
        assert!(ablation_table(&rows, 20.0).contains("| prior | coverage | 0/1 |"));
        let t = table(&rows);
        assert!(t.contains("- prior, coverage: all 1 runs timed out at n = 10"));
        assert!(!t.contains("| prior | coverage | 20 |"));
        let svg = fig3_svg(&rows, 20.0);
        assert!(svg.contains("prior, coverage: timed out from n = 10, n &gt; 10 not run"));
        assert!(svg.contains("2 km world") && svg.contains("3 km world"));
        assert!(svg.contains("time limit 20 s"));
        // Unsolved otherwise: noted, not a stop; refused: "error", neither.
        let mut other = rows.clone();
        other[2].status = "CapacityExhausted(PlanSegments)".into();
        other.push(Row {
            status: format!("{ERROR_PREFIX}spec: too large"),
            ..row("new", Kind::Coverage, 15, false, 0.1)
        });
        assert!(stops(&other).is_empty());
        let u = unsolved(&other);
        assert_eq!(u.len(), 1);
        assert_eq!(u[0].describe(), "1 x CapacityExhausted(PlanSegments)");
        let t = table(&other);
        assert!(t.contains("| new | coverage | 15 | 0/1 | error | — |"));
        assert!(t.contains("- new, coverage-15: error: spec: too large"));
        let svg = fig3_svg(&other, 20.0);
        assert!(svg.contains("prior, coverage: unsolved at n = 10 (CapacityExhausted"));
        assert!(svg.contains(">error</text>"));
        // The CSV keeps the skipped row.
        let text = format!("{CSV_HEADER}\n{}\n", rows[3].csv());
        assert!(parse_csv(&text).unwrap()[0].is_skipped());
    }

    #[test]
    fn past_ten_areas_the_missions_are_the_wide_worlds() {
        let cov = mission(&Variant::new_approach(), Kind::Coverage, 20).unwrap();
        assert_eq!(cov.areas.len(), 20);
        assert_eq!(cov.world.as_ref().unwrap().x, [0.0, 3000.0]);
        let ord = mission(&Variant::prior(), Kind::Ordered, 12).unwrap();
        assert_eq!(ord.areas.len(), 12);
        assert_eq!(
            ord.planner.decomposition,
            crate::mission::DecompositionKind::Grid
        );
        assert_eq!(
            ord.spec,
            crate::mission::generate::ordered_spec(12),
            "ordered over the wide world's areas"
        );
        assert!(wide_mission(Kind::Coverage, 0).is_err());
        assert_eq!(Config::full(1, 1.0).ns.last(), Some(&MAX_N));
        assert!(!Config::quick(1.0).stop_when_all_timed_out);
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
        assert_eq!(v.iter().filter(|x| x.guide == GUIDE_LEAD).count(), 3);
    }

    #[test]
    fn the_approaches_have_prior_by_random_controls_and_prior_with_our_steering() {
        let all = Variant::approaches(false);
        let names: Vec<&str> = all.iter().map(|v| v.name.as_str()).collect();
        assert_eq!(names, ["new", "prior", "prior + our steering"]);
        assert_eq!(Config::quick(1.0).variants, all[..2]);
        let prior = &all[1];
        let steered = &all[2];
        assert!(prior.grid && prior.guide == GUIDE_LEAD);
        assert_eq!(prior.extension, EXTENSION_RANDOM);
        // One factor apart: the extension.
        assert_eq!(
            Variant {
                name: prior.name.clone(),
                extension: EXTENSION_RANDOM,
                ..steered.clone()
            },
            *prior
        );
        assert_eq!(all[0].extension, EXTENSION_STEER);
        assert_eq!(Variant::approaches(true).last().map(|v| v.ompl), Some(true));
        for n in ["prior + our steering", "prior+steering", "prior-steering"] {
            assert_eq!(Variant::by_name(n).as_ref(), Some(steered));
        }
        assert_eq!(Variant::by_name("prior").as_ref(), Some(prior));
        assert!(Variant::by_name("steering").is_none());
        // Both priors are in the ablations, and the CSV keeps the name with spaces.
        let ab = Variant::ablations();
        assert!(ab.contains(prior) && ab.contains(steered));
        let r = Row {
            approach: steered.name.clone(),
            ..row("x", Kind::Coverage, 2, true, 0.5)
        };
        let text = format!("{CSV_HEADER}\n{}\n", r.csv());
        assert_eq!(parse_csv(&text).unwrap(), vec![r]);
    }
}
