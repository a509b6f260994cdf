//! The OMPL peer: OMPL's LTLPlanner (bench/ompl_peer.cpp) built where libompl-dev is
//! installed, fed our missions and run as a child process.

use super::*;

/// The OMPL peer's source, written next to its binary.
pub const OMPL_PEER_SOURCE: &str = include_str!("../../../bench/ompl_peer.cpp");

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
                // The peer harness knows circles and boxes: a polygon is its bounding
                // box there (conservative).
                o @ crate::mission::ObstacleSpec::Prism { .. } => {
                    let (min, max) = crate::mission::validate::obstacle_bounds(o);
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
