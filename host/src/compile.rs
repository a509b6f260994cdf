//! `auvplan compile` and `auvplan inspect`: the tables file the vehicle receives.

use std::fmt::Write as _;
use std::path::Path;

use auvplan_core::Section;
use auvplan_core::capacity::{Capacity, Profile};
use auvplan_core::tables::{Container, MissionTables, Tables};

use crate::error::PlanError;
use crate::pipeline::Pipeline;

/// Compiles a mission file into a tables file at `out`; returns a one-line summary.
/// With a `profile`, tables that do not fit it are refused (nothing is written).
pub fn compile_to_file(mission: &Path, out: &Path, profile: &Profile) -> Result<String, PlanError> {
    let pipeline = Pipeline::for_command(&mission.to_string_lossy())?;
    let built = pipeline.tables()?;
    // Decode what we are about to hand the vehicle, exactly as it will.
    MissionTables::decode(&built.bytes).map_err(|e| {
        PlanError::input(format!(
            "compiled tables do not validate (a compiler bug): {e}"
        ))
    })?;
    crate::profile::check_fit(&mission.display().to_string(), &built.bytes, profile)?;
    std::fs::write(out, &built.bytes)
        .map_err(|e| PlanError::input(format!("{}: {e}", out.display())))?;
    Ok(format!(
        "{} -> {}: {} bytes, CRC-32 {:08x}; built in {:.3} s (decomposition {:.3} s)",
        mission.display(),
        out.display(),
        built.bytes.len(),
        auvplan_core::tables::crc32(&built.bytes[..built.bytes.len().saturating_sub(4)]),
        built.build_s,
        built.decomposition_s
    ))
}

fn pct(used: usize, cap: usize) -> String {
    if cap == 0 {
        return "-".into();
    }
    format!("{:.1}%", used as f64 * 100.0 / cap as f64)
}

/// Validates a tables file and describes each section, its size and how much of each
/// of `profile`'s capacities it uses. Errors name the section and field.
pub fn inspect_bytes(path: &Path, bytes: &[u8], profile: &Profile) -> Result<String, String> {
    let at = |e: auvplan_core::DecodeError| format!("{}: {e}", path.display());
    let container = Container::decode(bytes).map_err(at)?;
    let tables = Tables::decode(bytes).map_err(at)?;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "{}: auvplan tables, format version {}, {} bytes, CRC-32 ok",
        path.display(),
        auvplan_core::tables::FORMAT_VERSION,
        container.total_len()
    );
    let _ = writeln!(s, "\nsections:");
    for (sec, len) in container.sections() {
        let _ = writeln!(s, "  {:<14} {:>10} bytes", sec.name(), len);
    }
    match (tables.dfa(), tables.automaton.composite()) {
        (Some(dfa), _) => {
            let _ = writeln!(
                s,
                "\ndfa: {} states (initial {}), {} letters, {} propositions: {}",
                dfa.num_states(),
                dfa.initial(),
                dfa.num_letters(),
                dfa.num_props(),
                (0..dfa.num_props())
                    .filter_map(|i| dfa.prop_name(i))
                    .collect::<Vec<_>>()
                    .join(", ")
            );
            let accepting = (0..dfa.num_states() as u16)
                .filter(|&z| dfa.is_accepting(z))
                .count();
            let _ = writeln!(
                s,
                "  accepting states {accepting}; initial distance to acceptance {}",
                dfa.distance(dfa.initial())
                    .map_or("unreachable (spec unsatisfiable)".into(), |d| d.to_string())
            );
        }
        (None, Some(c)) => {
            let largest = (0..c.num_parts())
                .filter_map(|i| c.part(i))
                .map(|(_, d)| d.num_states())
                .max()
                .unwrap_or(0);
            let _ = writeln!(
                s,
                "\ncomposite: {} parts (largest {largest} states), a tuple of {} bits, {} propositions: {}",
                c.num_parts(),
                c.tuple_bits(),
                c.num_props(),
                (0..c.num_props())
                    .filter_map(|i| c.prop_name(i))
                    .collect::<Vec<_>>()
                    .join(", ")
            );
            let _ = writeln!(
                s,
                "  initial distance to acceptance {}",
                c.distance_bound(c.initial())
                    .map_or("unreachable (a part is dead)".into(), |d| format!(
                        "{d} (largest part's)"
                    ))
            );
        }
        (None, None) => {}
    }

    let mut usage: Vec<(Capacity, usize)> = container
        .needs()
        .map(|(c, n)| (c, n as usize))
        .chain([(Capacity::TablesBytes, container.total_len())])
        .collect();
    if container.section(Section::World).is_some() {
        let m = tables.mission().map_err(at)?;
        let b = m.world.bounds();
        let (nx, ny, _, _, dx, dy) = m.world.seafloor_grid();
        let _ = writeln!(
            s,
            "\nworld: x {:.0}..{:.0} m, y {:.0}..{:.0} m, depth {:.0}..{:.0} m; seafloor grid {nx} x {ny} at {dx:.1} x {dy:.1} m; {} obstacles, {} areas",
            b.x_m[0],
            b.x_m[1],
            b.y_m[0],
            b.y_m[1],
            b.depth_m[0],
            b.depth_m[1],
            m.world.num_obstacles(),
            m.world.num_areas()
        );
        let (t0, t1) = m.world.current_time_range_s();
        let (cx, cy, cz, ct, cdx, cdy, scale) = m.world.current_grid();
        let _ = writeln!(
            s,
            "  currents tabulated from t = {t0:.0} s to {t1:.0} s: {cx} x {cy} nodes at {cdx:.1} x {cdy:.1} m, {cz} depth levels, {ct} slices; i16 components at {scale} m/s"
        );
        let d = &m.decomposition;
        let _ = writeln!(
            s,
            "decomposition: {:?}, {} regions, {} adjacency entries",
            d.kind(),
            d.num_regions(),
            d.num_edges()
        );
        let v = &m.vehicle;
        let _ = writeln!(s, "\nvehicle:");
        let _ = writeln!(
            s,
            "  start            ({:.1}, {:.1}) m, depth {:.1} m, heading {:.1} deg",
            v.start.x_m,
            v.start.y_m,
            v.start.depth_m,
            v.start.heading_rad.to_degrees()
        );
        let _ = writeln!(
            s,
            "  speed            max {:.2} m/s, cruise {:.2} m/s; accel {:.2} m/s², decel {:.2} m/s²",
            v.max_speed_mps, v.cruise_speed_mps, v.max_accel_mps2, v.max_decel_mps2
        );
        let _ = writeln!(
            s,
            "  turn, depth rate {:.1} deg/s, {:.2} m/s",
            v.max_turn_rate_rad_s.to_degrees(),
            v.max_depth_rate_mps
        );
        let _ = writeln!(
            s,
            "  altitude band    {:.1}..{:.1} m above the seafloor; clearance {:.1} m; step dt {:.2} s",
            v.altitude_min_m, v.altitude_max_m, v.clearance_m, v.dt_s
        );
        let _ = writeln!(
            s,
            "  endurance        {}",
            v.endurance_s
                .map_or("none set".to_string(), |e| format!("{e:.0} s"))
        );
        let _ = writeln!(
            s,
            "  energy           {}; power {:.1} W hotel + {:.1} W propulsion at cruise",
            v.energy_wh
                .map_or("no battery limit".to_string(), |e| format!(
                    "{e:.1} Wh, {:.0}% reserve",
                    100.0 * v.reserve
                )),
            v.hotel_w,
            v.propulsion_w_at_cruise
        );
        let _ = writeln!(
            s,
            "  recovery         {}",
            v.recovery_m.map_or(
                "none set (the mission ends where the spec holds)".to_string(),
                |[x, y]| format!("({x:.1}, {y:.1}) m")
            )
        );
        let p = &m.planner;
        let _ = writeln!(s, "\nplanner:");
        let _ = writeln!(
            s,
            "  guide            {}",
            match p.guide {
                auvplan_core::planner::settings::GUIDE_LEAD => format!(
                    "lead following (prior work), lead recomputed every {} iterations",
                    p.lead_every
                ),
                _ if tables.dfa().is_none() => "equivalence classes <tuple, region>, stored \
                    sparsely; heuristic: the tour over the open areas (one Dijkstra search \
                    per area)"
                    .to_string(),
                _ => "equivalence classes <DFA state, region> (the paper)".to_string(),
            }
        );
        let _ = writeln!(
            s,
            "  objective        {}",
            if p.objective == auvplan_core::planner::OBJECTIVE_ENERGY {
                "energy (speed chosen per extension)"
            } else {
                "time"
            }
        );
        let _ = writeln!(
            s,
            "  seed             {}; at most {} iterations, then {} shortcut attempts",
            p.seed, p.max_iterations, p.improve_iterations
        );
        let _ = writeln!(
            s,
            "  extension        at most {} steps, a vertex every {} steps, target {} regions ahead (spread {:.2}, explore {:.2})",
            p.extend_steps,
            p.vertex_every_steps,
            p.lookahead_regions,
            p.target_spread,
            p.explore_prob
        );
        let _ = writeln!(
            s,
            "  selection        greed {:.1}; fast extensions {:.0}%; reach radius {:.1} m; depth look-ahead {:.0} s",
            p.greed,
            100.0 * p.fast_prob,
            p.reach_radius_m,
            p.depth_lookahead_s
        );
        let _ = writeln!(
            s,
            "  largest current  {:.2} m/s (endurance bound)",
            p.max_current_mps
        );
        usage = crate::profile::needs(&m, container.total_len());
    }
    let _ = writeln!(s, "\ncapacity use against the {} profile:", profile.name);
    let mut over = 0;
    for (c, used) in usage {
        let cap = profile.limit(c);
        let mark = if used > cap {
            over += 1;
            "  exceeds"
        } else {
            ""
        };
        let _ = writeln!(
            s,
            "  {:<18} {used:>10} / {cap:<10} {:>7}{mark}",
            c.name(),
            pct(used, cap)
        );
    }
    if over > 0 {
        let _ = writeln!(
            s,
            "  {over} capacities exceed the {} profile: the vehicle would refuse these tables",
            profile.name
        );
    }
    Ok(s)
}
