//! Issue 8, item 5: the exported waypoints flown. The starter mission (with an origin)
//! is planned, exported as QGC WPL and as MOOS-IvP behaviours, each parsed back to our
//! frame (WPL: lat/lon through our projection; MOOS: through UTM), and flown by a
//! simple waypoint-following helm (capture and slip radius as the MOOS export, heading
//! corrected for the forecast current) in the core's vehicle model and world. The
//! flown track must satisfy the spec and stay clear of seafloor and obstacles.

use std::path::Path;

use auvplan::export::{Format, export, moos, parse_plan};
use auvplan::geo::{LocalFrame, MoosLocal};
use auvplan::mission::Origin;
use auvplan::plan::{load_mission, plan_file};
use auvplan::world::{WorldData, vehicle_params};
use auvplan_core::vehicle::{Helm, VehicleState, propagate};

const O: Origin = Origin {
    lat: 36.85,
    lon: -75.98,
};

/// A waypoint read back: (x, y, depth, capture radius, speed).
type Wp = (f64, f64, f64, f64, Option<f64>);

/// Waypoints from a WPL text, item 0 (home) skipped; PARAM2 is the acceptance radius.
fn wpl_waypoints(text: &str) -> Vec<Wp> {
    let f = LocalFrame::new(&O);
    text.lines()
        .skip(2)
        .map(|l| {
            let c: Vec<f64> = l.split('\t').map(|v| v.parse().unwrap()).collect();
            let (x, y) = f.to_local(c[8], c[9]);
            (x, y, -c[10], c[5], None)
        })
        .collect()
}

/// Waypoints from a .bhv: MOOS points back through UTM to our frame.
fn moos_waypoints(bhv: &str) -> Vec<Wp> {
    let (m, f) = (MoosLocal::new(&O), LocalFrame::new(&O));
    let mut pts = Vec::new();
    let (mut depths, mut captures, mut speeds) = (Vec::new(), Vec::new(), Vec::new());
    for line in bhv.lines() {
        let Some((k, v)) = line.split_once('=') else {
            continue;
        };
        match k.trim() {
            "points" => {
                let xy: Vec<f64> = v.trim().split(',').map(|s| s.parse().unwrap()).collect();
                let (lat, lon) = m.to_geo(xy[0], xy[1]);
                pts.push(f.to_local(lat, lon));
            }
            "depth" => depths.push(v.trim().parse::<f64>().unwrap()),
            "capture_radius" => captures.push(v.trim().parse::<f64>().unwrap()),
            "speed" => speeds.push(v.trim().parse::<f64>().unwrap()),
            _ => {}
        }
    }
    assert!(pts.len() == depths.len() && pts.len() == captures.len() && pts.len() == speeds.len());
    (0..pts.len())
        .map(|i| (pts[i].0, pts[i].1, depths[i], captures[i], Some(speeds[i])))
        .collect()
}

struct Flight {
    labels: Vec<u64>,
    min_altitude_m: f32,
    min_clearance_m: f32,
    duration_s: f32,
}

fn fly(mission: &Path, wps: &[Wp], default_speed: f64) -> Flight {
    let m = load_mission(mission.to_str().unwrap()).unwrap();
    let data = WorldData::from_mission(&m).unwrap();
    let compiled = data.compile().unwrap();
    let world = compiled.world().unwrap();
    let params = vehicle_params(m.vehicle.as_ref().unwrap()).unwrap();
    let mut s: VehicleState = params.start;
    let mut f = Flight {
        labels: vec![world.label(s.x_m, s.y_m, s.depth_m)],
        min_altitude_m: f32::MAX,
        min_clearance_m: f32::MAX,
        duration_s: 0.0,
    };
    let mut steps = 0;
    for &(wx, wy, wd, capture, speed) in wps {
        let (wx, wy, capture) = (wx as f32, wy as f32, capture as f32);
        let speed = speed.unwrap_or(default_speed) as f32;
        let mut best = f32::MAX;
        loop {
            let (dx, dy) = (wx - s.x_m, wy - s.y_m);
            let dist = dx.hypot(dy);
            if dist < capture || (dist < moos::SLIP_FACTOR as f32 * capture && dist > best) {
                break;
            }
            best = best.min(dist);
            // Aim the water velocity so that water + current points at the waypoint.
            let [cu, cv] = world.current_mps(s.x_m, s.y_m, s.depth_m, s.t_s);
            let (ax, ay) = (dx / dist * speed - cu, dy / dist * speed - cv);
            let helm = Helm {
                heading_rad: ax.atan2(ay),
                speed_mps: speed,
                depth_m: wd as f32,
            };
            let mut next = s;
            propagate(&params, &world, &s, &helm, &mut next);
            s = next;
            f.labels.push(world.label(s.x_m, s.y_m, s.depth_m));
            f.min_altitude_m = f
                .min_altitude_m
                .min(world.seafloor_depth_m(s.x_m, s.y_m) - s.depth_m);
            f.min_clearance_m = f
                .min_clearance_m
                .min(world.obstacle_clearance_m(s.x_m, s.y_m, s.depth_m));
            steps += 1;
            assert!(steps < 20_000, "the follower does not reach ({wx}, {wy})");
        }
    }
    f.duration_s = s.t_s;
    f
}

/// "F reef & F (wreck & F outfall)" over areas reef = 0, wreck = 1, outfall = 2.
fn satisfies_starter_spec(labels: &[u64]) -> bool {
    let reef = labels.iter().any(|l| l & 1 != 0);
    let wreck = labels.iter().position(|l| l & 2 != 0);
    let outfall_after = wreck.is_some_and(|w| labels[w..].iter().any(|l| l & 4 != 0));
    reef && outfall_after
}

#[test]
fn exported_waypoints_fly_the_mission() {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("export_fly");
    std::fs::create_dir_all(&dir).unwrap();
    let starter = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../missions/starter.toml"),
    )
    .unwrap();
    let text = starter.replacen(
        "[world]\n",
        "[world]\norigin = { lat = 36.85, lon = -75.98 }\n",
        1,
    );
    assert_ne!(text, starter);
    let mission = dir.join("starter-geo.toml");
    std::fs::write(&mission, text).unwrap();
    let out = plan_file(mission.to_str().unwrap(), None, None).unwrap();
    let plan = parse_plan(&out.json.to_string()).unwrap();
    assert_eq!(plan.status, "solved");
    let planned = plan.cost.unwrap().duration_s;

    let wpl = export(&plan, Format::QgcWpl).unwrap().text;
    let qgc: serde_json::Value =
        serde_json::from_str(&export(&plan, Format::QgcPlan).unwrap().text).unwrap();
    let cruise = qgc["mission"]["cruiseSpeed"].as_f64().unwrap();
    let bhv = export(&plan, Format::Moos).unwrap().text;
    for (name, wps) in [
        ("qgc-wpl", wpl_waypoints(&wpl)),
        ("moos", moos_waypoints(&bhv)),
    ] {
        // Every waypoint, plus one target per area visit.
        assert!(wps.len() >= plan.waypoints.len().min(3), "{name}");
        let flight = fly(&mission, &wps, cruise);
        eprintln!(
            "{name}: {} waypoints flown in {:.0} s (planned {planned:.0} s), min altitude {:.1} m, min clearance {:.1} m",
            wps.len(),
            flight.duration_s,
            flight.min_altitude_m,
            flight.min_clearance_m
        );
        assert!(
            satisfies_starter_spec(&flight.labels),
            "{name}: the flown track misses the spec"
        );
        assert!(
            flight.min_altitude_m > 0.0,
            "{name}: hits the seafloor ({} m)",
            flight.min_altitude_m
        );
        assert!(
            flight.min_clearance_m > 0.0,
            "{name}: hits an obstacle ({} m)",
            flight.min_clearance_m
        );
        assert!(
            f64::from(flight.duration_s) < 1.5 * planned,
            "{name}: {} s vs {planned} s",
            flight.duration_s
        );
    }
}
