//! The `auvplan` command line. Exit status: 0 done; 1 spec unsatisfiable (or no
//! plan); 2 bad input.

use std::io::Write;
use std::process::ExitCode;

use std::path::PathBuf;

use auvplan::{check, ltl, render};
use auvplan_core::capacity::Profile;
use clap::{Parser, Subcommand, ValueEnum};

#[derive(Debug, Parser)]
#[command(name = "auvplan", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Validate a mission and summarise its world, areas, vehicle and DFA.
    Check {
        /// The mission file (TOML).
        mission: PathBuf,
    },
    /// Draw a mission's world (bathymetry, currents, obstacles, areas) as SVG.
    Render {
        mission: PathBuf,
        /// Where to write the SVG.
        #[arg(long)]
        svg: PathBuf,
        /// Time of the current field to draw, hours from mission start.
        #[arg(long, default_value_t = 0.0)]
        time: f64,
    },
    /// Export a plan.json for a vehicle or a chart (stdout by default).
    Export {
        /// plan.json, as `auvplan plan` writes it.
        plan: PathBuf,
        #[arg(long, value_enum)]
        format: auvplan::export::Format,
        /// Write here instead of stdout. MOOS: FILE must end in .bhv; `-o alpha.bhv`
        /// writes the behaviours to alpha.bhv and the mission file alpha.moos beside it
        /// (LatOrigin/LongOrigin and a pHelmIvP block with `behaviors = alpha.bhv`).
        #[arg(short, long)]
        out: Option<PathBuf>,
        /// MOOS: consecutive legs share one BHV_Waypoint and one BHV_ConstantDepth while
        /// the depth set-point stays within this many metres of every point's planned
        /// depth (0: a new stretch at every depth change).
        #[arg(long, value_name = "M", default_value_t = auvplan::export::DEFAULT_DEPTH_TOLERANCE_M)]
        depth_tolerance: f64,
    },
    /// Compile a mission into the tables file the vehicle receives.
    Compile {
        mission: PathBuf,
        /// Where to write the tables file (.auvt).
        #[arg(short = 'o', long = "out")]
        out: PathBuf,
        /// Refuse tables that do not fit this vehicle profile (small, medium, large).
        #[arg(long, default_value = "large", value_parser = auvplan::profile::parse)]
        profile: &'static Profile,
    },
    /// Validate a tables file and print its sections and capacity use.
    Inspect {
        file: PathBuf,
        /// Show the use against this vehicle profile (small, medium, large).
        #[arg(long, default_value = "large", value_parser = auvplan::profile::parse)]
        profile: &'static Profile,
    },
    /// Run the vehicle simulator: publishes navigation, takes helm set-points.
    Sim(auvplan::sim::SimArgs),
    /// The main job: compile, start the vehicle computer and the simulator, upload,
    /// drive the mission to its end and write summary.json, trace.csv, plan.json, run.svg.
    Run(auvplan::run::RunArgs),
    /// Upload a compiled tables file to the vehicle (--replace re-tasks it).
    Upload(auvplan::link_host::UploadArgs),
    /// Send the vehicle to its safe behaviour.
    Abort(auvplan::link_host::AbortArgs),
    /// Show the vehicle's mode, mission, DFA progress, time since its last fix and,
    /// with --connect, the link's quality and the commands it refused.
    Status(auvplan::link_host::StatusArgs),
    /// Write a new pre-shared key for a vehicle (mode 600).
    Keygen(auvplan::net_host::KeygenArgs),
    /// Send a saved command frame as it is (tests a vehicle's authentication).
    SendFrame(auvplan::link_host::SendFrameArgs),
    /// Compile an LTLf formula to its minimal DFA and print it.
    Dfa {
        /// The formula, in Spot's syntax (e.g. 'F a & F b').
        formula: String,
        #[arg(long, value_enum, default_value_t = DfaFormat::Text)]
        format: DfaFormat,
        /// Print each part over disjoint propositions as its own automaton (the
        /// composite form, for specs too large as one DFA).
        #[arg(long)]
        parts: bool,
    },
    /// Plan a mission (MISSION.toml, or a compiled FILE.auvt) and write plan.json.
    Plan {
        /// The mission file or tables file.
        mission: String,
        /// Planner seed (the mission's `[planner] seed` by default).
        #[arg(long)]
        seed: Option<u64>,
        /// Wall-time safety cap in seconds (the mission's `time_limit` by default).
        #[arg(long)]
        time_limit: Option<f64>,
        /// Where to write plan.json.
        #[arg(long, default_value = "plan.json")]
        out: String,
        /// Also plot the world, roadmap, tree and path.
        #[arg(long)]
        svg: Option<String>,
        /// Plan within this vehicle profile's capacities (small, medium, large), as
        /// the vehicle will; tables that do not fit it are refused.
        #[arg(long, default_value = "large", value_parser = auvplan::profile::parse)]
        profile: &'static Profile,
    },
    /// Reproduce the paper's Fig. 3: coverage and ordered missions, n = 1..10 (the
    /// paper's world) and 12..30 (the 3 km world, the composite automaton past 12), the
    /// new approach (PRM + classes) against the prior one (grid + lead); a planner stops
    /// at the first n where every seed timed out; results.csv and fig3.svg in --out.
    Bench {
        /// A small sweep (n in 1, 3, 5; 2 seeds; 3 s limit) for smoke tests.
        #[arg(long)]
        quick: bool,
        /// Ablations instead: one factor of the new approach changed at a time
        /// (ablations.csv).
        #[arg(long)]
        ablations: bool,
        /// Output directory.
        #[arg(long, default_value = "bench-out")]
        out: PathBuf,
        /// Seeds per (approach, mission, n) (10 full, 2 quick, 5 ablations).
        #[arg(long)]
        seeds: Option<u64>,
        /// Wall-time limit of one run in seconds (30 full, 3 quick).
        #[arg(long)]
        time_limit: Option<f64>,
        /// Comma-separated numbers of areas to sweep (1..=30; past 10, the 3 km world).
        #[arg(long, value_delimiter = ',')]
        n: Option<Vec<usize>>,
        /// Comma-separated approaches: new, prior (random controls), prior+steering
        /// (the prior's grid and lead with our steering), ompl (OMPL's LTLPlanner,
        /// compiled from bench/ompl_peer.cpp when libompl-dev is installed; skipped
        /// otherwise).
        #[arg(long, value_delimiter = ',')]
        approaches: Option<Vec<String>>,
        /// Redraw fig3.svg in --out from these results.csv files instead of running.
        #[arg(long, value_delimiter = ',')]
        replot: Option<Vec<PathBuf>>,
    },
}

#[derive(Debug, Clone, Copy, ValueEnum)]
enum DfaFormat {
    Text,
    Hoa,
    Dot,
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match cli.command {
        Command::Dfa {
            formula,
            format,
            parts,
        } => dfa(&formula, format, parts),
        Command::Sim(a) => auvplan::sim::main(a),
        Command::Run(a) => auvplan::run::main(a),
        Command::Upload(a) => auvplan::link_host::main_upload(a),
        Command::Abort(a) => auvplan::link_host::main_abort(a),
        Command::Status(a) => auvplan::link_host::main_status(a),
        Command::Keygen(a) => auvplan::net_host::main_keygen(a),
        Command::SendFrame(a) => auvplan::link_host::main_send_frame(a),
        Command::Export {
            plan,
            format,
            out,
            depth_tolerance,
        } => auvplan::export::export_command(&plan, format, out.as_deref(), depth_tolerance),
        Command::Check { mission } => check(&mission),
        Command::Compile {
            mission,
            out,
            profile,
        } => compile(&mission, &out, profile),
        Command::Inspect { file, profile } => inspect(&file, profile),
        Command::Render { mission, svg, time } => render::render_command(&mission, &svg, time),
        Command::Plan {
            mission,
            seed,
            time_limit,
            out,
            svg,
            profile,
        } => plan(&mission, seed, time_limit, &out, svg.as_deref(), profile),
        Command::Bench {
            quick,
            ablations,
            out,
            seeds,
            time_limit,
            n,
            approaches,
            replot,
        } => {
            let args = auvplan::bench::BenchArgs {
                quick,
                ablations,
                out,
                seeds,
                time_limit_s: time_limit,
                ns: n,
                approaches,
                replot,
            };
            match auvplan::bench::bench_command(&args) {
                Ok(text) => {
                    println!("{text}");
                    ExitCode::SUCCESS
                }
                Err(e) => {
                    eprintln!("error: {e}");
                    ExitCode::from(e.exit_code)
                }
            }
        }
    }
}

fn plan(
    mission: &str,
    seed: Option<u64>,
    time_limit: Option<f64>,
    out: &str,
    svg: Option<&str>,
    profile: &'static Profile,
) -> ExitCode {
    let o = match auvplan::plan::plan_file_in(mission, seed, time_limit, profile) {
        Ok(o) => o,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(e.exit_code);
        }
    };
    let text = serde_json::to_string_pretty(&o.json).unwrap_or_default();
    if let Err(e) = std::fs::write(out, text) {
        eprintln!("error: {out}: {e}");
        return ExitCode::from(2);
    }
    if let Some(path) = svg
        && let Err(e) = std::fs::write(path, &o.svg)
    {
        eprintln!("error: {path}: {e}");
        return ExitCode::from(2);
    }
    let status = auvplan::plan::status_text(&o.run);
    if o.run.status == auvplan_core::planner::PlannerStatus::Solved {
        println!(
            "solved in {:.3} s: {:.1} s, {:.1} m, {} iterations, {} vertices, {} classes -> {out}",
            o.planning_time_s,
            o.run.cost.duration_s,
            o.run.cost.length_m,
            o.run.stats.iterations,
            o.run.stats.vertices,
            o.run.stats.classes
        );
        ExitCode::SUCCESS
    } else {
        eprintln!(
            "no plan: {status} (after {:.3} s, {} iterations)",
            o.planning_time_s, o.run.stats.iterations
        );
        ExitCode::from(1)
    }
}

fn dfa(formula: &str, format: DfaFormat, parts: bool) -> ExitCode {
    let compiled = if parts {
        ltl::compile_parts(formula)
    } else {
        ltl::compile(formula).map(|d| vec![(formula.to_string(), d)])
    };
    let automata = match compiled {
        Ok(d) => d,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(2);
        }
    };
    let mut out = String::new();
    for (name, d) in &automata {
        match format {
            DfaFormat::Text if parts => {
                out.push_str(&format!("{name}\n"));
                out.push_str(&d.to_text());
            }
            DfaFormat::Text => out.push_str(&d.to_text()),
            // HOA streams hold automata one after another, each ending `--END--`.
            DfaFormat::Hoa => out.push_str(&d.to_hoa(name)),
            DfaFormat::Dot => out.push_str(&d.to_dot(name)),
        }
    }
    // A closed pipe (`| head`) is not an error worth a panic.
    let _ = std::io::stdout().lock().write_all(out.as_bytes());
    if automata.iter().all(|(_, d)| d.is_satisfiable()) {
        ExitCode::SUCCESS
    } else {
        eprintln!("the spec is unsatisfiable: no trace is accepted");
        ExitCode::from(1)
    }
}

fn check(path: &std::path::Path) -> ExitCode {
    match check::check_mission(path) {
        Ok(out) => {
            print!("{}", out.summary);
            if out.satisfiable() {
                ExitCode::SUCCESS
            } else {
                eprintln!("{}: spec: unsatisfiable over this world", path.display());
                ExitCode::from(1)
            }
        }
        Err(e) => {
            eprintln!("{e}");
            ExitCode::from(2)
        }
    }
}

fn compile(mission: &std::path::Path, out: &std::path::Path, profile: &Profile) -> ExitCode {
    match auvplan::compile::compile_to_file(mission, out, profile) {
        Ok(summary) => {
            println!("{summary}");
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(e.exit_code)
        }
    }
}

fn inspect(path: &std::path::Path, profile: &Profile) -> ExitCode {
    let bytes = match std::fs::read(path) {
        Ok(b) => b,
        Err(e) => {
            eprintln!("error: {}: {e}", path.display());
            return ExitCode::from(2);
        }
    };
    match auvplan::compile::inspect_bytes(path, &bytes, profile) {
        Ok(report) => {
            print!("{report}");
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(2)
        }
    }
}
