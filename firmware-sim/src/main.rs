//! `auvplan-firmware-sim [--vehicle NAME] [--state-dir DIR]`: the vehicle computer.

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::{Duration, Instant};

use auvplan_core::capacity::Profile;
use auvplan_core::link::mission_id;
use auvplan_firmware_sim::checkpoint::Checkpoint;
use auvplan_firmware_sim::firmware::{Buffers, Cycle, Firmware, Mission, Settings, cycle};
use auvplan_firmware_sim::ipc::FirmwareIo;
use auvplan_firmware_sim::planning::{PlannerMemory, VehiclePlanner};
use auvplan_firmware_sim::timing::{CycleStats, thread_cpu_s};
use auvplan_firmware_sim::transport::{self, DEFAULT_VEHICLE, LinkName};
use clap::Parser;

/// The AUV vehicle computer, emulated: takes uploaded tables, plans, executes and
/// re-plans over the iceoryx2 link.
#[derive(Debug, Parser)]
#[command(name = "auvplan-firmware-sim", version)]
struct Args {
    /// Vehicle name: services are `<prefix>auvplan/<vehicle>/...`.
    #[arg(long, default_value = DEFAULT_VEHICLE)]
    vehicle: String,
    /// Prepended to every service name (lets test runs share a machine).
    #[arg(long, default_value = "")]
    service_prefix: String,
    /// Emulated non-volatile storage: the checkpoint to resume a mission from.
    #[arg(long)]
    state_dir: Option<PathBuf>,
    /// The capacity profile this vehicle computer is started for (small, medium,
    /// large): every buffer is sized from it, and uploads needing more are refused.
    #[arg(long, default_value = "large", value_parser = parse_profile)]
    profile: &'static Profile,
    /// Size of each tables buffer, bytes (at most the profile's `tables_bytes`).
    #[arg(long)]
    max_tables_bytes: Option<usize>,
    /// Wall-clock seconds without navigation before the safe behaviour.
    #[arg(long, default_value_t = 2.0)]
    stale_wall_s: f64,
    /// The simulator runs K times real time: each navigation message is owed its answer
    /// within dt / K of wall clock (the deadline the cycle statistics count misses of).
    #[arg(long)]
    time_scale: Option<f64>,
    /// Serve the laptop over the network on this zenoh endpoint (`tcp/ADDR:PORT`;
    /// repeatable). Needs `--key`. Without it the vehicle is reachable only through
    /// iceoryx2 on this machine.
    #[arg(long, value_name = "ENDPOINT")]
    listen: Vec<String>,
    /// The vehicle's pre-shared key file (`auvplan keygen`); refused when group or
    /// others can read it.
    #[arg(long, value_name = "FILE")]
    key: Option<PathBuf>,
}

fn parse_profile(name: &str) -> Result<&'static Profile, String> {
    Profile::parse(name).map_err(|e| e.to_string())
}

fn run(args: Args) -> Result<(), String> {
    let profile = args.profile;
    let tables_bytes = args.max_tables_bytes.unwrap_or(profile.tables_bytes);
    if tables_bytes == 0 || tables_bytes > profile.tables_bytes {
        return Err(format!(
            "--max-tables-bytes {tables_bytes}: expected 1..={} (profile {})",
            profile.tables_bytes, profile.name
        ));
    }
    if args.time_scale.is_some_and(|k| !(k.is_finite() && k > 0.0)) {
        return Err(format!(
            "--time-scale {}: expected a positive factor",
            args.time_scale.unwrap_or(0.0)
        ));
    }
    let link = LinkName::new(&args.service_prefix, &args.vehicle).map_err(|e| e.to_string())?;
    let key = match &args.key {
        Some(p) => {
            Some(auvplan_firmware_sim::net::load_key(p, &link.vehicle).map_err(|e| e.to_string())?)
        }
        None => None,
    };
    if !args.listen.is_empty() && key.is_none() {
        return Err("--listen needs --key: network commands must be authenticated".into());
    }
    let checkpoint = match &args.state_dir {
        Some(d) => {
            Some(Checkpoint::open(d).map_err(|e| format!("--state-dir {}: {e}", d.display()))?)
        }
        None => None,
    };
    // Everything the loop uses is allocated here, once.
    let mut buffers = Buffers::new(tables_bytes);
    let mut planner_memory = PlannerMemory::new(profile);
    let settings = Settings {
        stale_wall_s: args.stale_wall_s,
        profile,
        ..Settings::default()
    };
    let mut fw = Firmware::new(settings, checkpoint);
    let resumed = fw.restore(&mut buffers.active)?;
    println!("auvplan-firmware-sim: vehicle {}", link.vehicle);
    let budget = auvplan_firmware_sim::planning::static_budget(&buffers, &planner_memory);
    println!("static memory budget, profile {}:", profile.name);
    for (what, n, bytes) in &budget {
        println!("  {what:<50} {n:>9} x -> {bytes:>10} B");
    }
    let total: usize = budget.iter().map(|r| r.2).sum();
    println!(
        "  total {total} B ({:.2} MiB), allocated once at start",
        total as f64 / (1024.0 * 1024.0)
    );
    // For `auvplan run`'s summary.json.
    if let Some(d) = &args.state_dir {
        let p = d.join("static-budget.txt");
        std::fs::write(
            &p,
            format!("profile {}\nstatic_bytes {total}\n", profile.name),
        )
        .map_err(|e| format!("{}: {e}", p.display()))?;
    }
    if resumed {
        println!(
            "resumed mission {:#010x} from the checkpoint: mode {}, DFA state {}",
            fw.mission_id(),
            fw.mode().name(),
            fw.dfa_state()
        );
    }
    let node = transport::node("auvplan-firmware").map_err(|e| e.to_string())?;
    let mut io = FirmwareIo::new(&node, &link).map_err(|e| e.to_string())?;
    if let (Some(key), false) = (key, args.listen.is_empty()) {
        // The bridge thread is detached: it ends with the process.
        auvplan_firmware_sim::net::spawn_vehicle_bridge(
            auvplan_firmware_sim::net::VehicleBridgeArgs {
                link: link.clone(),
                key,
                listen: args.listen.clone(),
                state_dir: args.state_dir.clone(),
            },
        )?;
        println!("network link: listening on {}", args.listen.join(", "));
    }
    let mut last_cleanup = Instant::now();
    let mut idle_since = Instant::now();
    let mut stats = CycleStats::new(None);
    let result = main_loop(
        &args,
        &node,
        &mut io,
        &mut fw,
        &mut buffers,
        &mut planner_memory,
        &mut stats,
        &mut last_cleanup,
        &mut idle_since,
    );
    // The statistics of this process's cycles, for `auvplan run` (written on SIGTERM).
    if let Some(d) = &args.state_dir {
        let p = d.join("cycle-stats.txt");
        let report = stats.report(fw.replan_latency_max_s()) + &fw.slicer.report();
        std::fs::write(&p, report).map_err(|e| format!("{}: {e}", p.display()))?;
    }
    result
}

#[allow(clippy::too_many_arguments)]
fn main_loop(
    args: &Args,
    node: &iceoryx2::node::Node<iceoryx2::service::ipc::Service>,
    io: &mut FirmwareIo,
    fw: &mut Firmware,
    buffers: &mut Buffers,
    planner_memory: &mut PlannerMemory,
    stats: &mut CycleStats,
    last_cleanup: &mut Instant,
    idle_since: &mut Instant,
) -> Result<(), String> {
    loop {
        // One mission: its decoded view and planner borrow the active buffer.
        {
            let Buffers { active, staging } = &mut *buffers;
            let mission = if active.is_empty() {
                None
            } else {
                Mission::decode(active.bytes(), false).ok()
            };
            stats.deadline_s = args.time_scale.and_then(|k| {
                let dt = mission.as_ref()?.full.as_ref()?.vehicle.dt_s;
                Some(f64::from(dt) / k)
            });
            fw.slicer.set_deadline(stats.deadline_s);
            let mut planner = mission
                .as_ref()
                .and_then(|m| VehiclePlanner::new(planner_memory, m));
            loop {
                // Busy: poll again at once; idle: sleep a little (SIGTERM/SIGINT end here).
                let pause = if idle_since.elapsed() < Duration::from_millis(20) {
                    Duration::from_micros(20)
                } else {
                    Duration::from_millis(1)
                };
                // SIGTERM/SIGINT end here. Any other signal only cuts the sleep short
                // (`Interrupt`): a stray one must not stop the vehicle computer.
                if let Err(iceoryx2::node::NodeWaitFailure::TerminationRequest) = node.wait(pause) {
                    return Ok(());
                }
                if last_cleanup.elapsed() > Duration::from_secs(1) {
                    transport::cleanup_dead_nodes(node);
                    *last_cleanup = Instant::now();
                }
                io.busy = false;
                let (helms, wall0, cpu0) = (io.helms_sent, Instant::now(), thread_cpu_s());
                let c = cycle(fw, mission.as_ref(), planner.as_mut(), staging, io);
                if io.helms_sent > helms {
                    let wall_s = wall0.elapsed().as_secs_f64();
                    let cpu_s = match (cpu0, thread_cpu_s()) {
                        (Some(a), Some(b)) => b - a,
                        _ => wall_s,
                    };
                    stats.record(wall_s, cpu_s);
                    fw.record_cycle_cpu(cpu_s as f32);
                }
                if io.busy {
                    *idle_since = Instant::now();
                }
                if c == Cycle::NewMission {
                    break;
                }
            }
        }
        buffers.promote();
        let id = mission_id(buffers.active.bytes());
        match Mission::decode(buffers.active.bytes(), false) {
            Ok(m) => {
                fw.start_mission(&m, id);
                println!("mission {id:#010x} accepted");
            }
            Err(e) => return Err(format!("accepted tables no longer decode: {e}")),
        }
    }
}

fn main() -> ExitCode {
    let args = Args::parse();
    match run(args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("auvplan-firmware-sim: {e}");
            ExitCode::from(2)
        }
    }
}
