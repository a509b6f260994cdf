//! Issue 8, item 5: exported waypoints still work when flown in the vehicle simulator.
//!
//! The starter mission (with an origin) is planned and exported as QGC WPL and as
//! MOOS-IvP behaviours; each file is parsed back into our frame (WPL through latitude
//! and longitude, MOOS through its UTM-based local frame) and flown by a
//! BHV_Waypoint-like follower (capture radius, slip radius, per-leg speed and depth,
//! heading corrected for the forecast current) that plays the vehicle's helm against a
//! real `auvplan sim` process in lock-step over iceoryx2. The simulator's ocean is the
//! forecast plus its perturbation, which the follower does not know. The flown track,
//! as the simulator reports it, must satisfy the spec and keep off the seafloor and the
//! obstacles.

mod e2e_support;

use std::path::Path;
use std::time::{Duration, Instant};

use auvplan::export::{Format, export, moos, parse_plan};
use auvplan::geo::{LocalFrame, MoosLocal};
use auvplan::mission::Origin;
use auvplan::plan::{load_mission, plan_file};
use auvplan::world::WorldData;
use auvplan_core::link::{HelmMode, HelmMsg, NavMsg};
use auvplan_core::vehicle::{Helm, VehicleState};
use auvplan_core::world::World;
use auvplan_firmware_sim::transport;
use e2e_support::*;

const O: Origin = Origin {
    lat: 36.85,
    lon: -75.98,
};

/// A waypoint read back: (x, y, depth, capture radius, speed).
type Wp = (f64, f64, f64, f64, Option<f64>);
/// A BHV_Waypoint read back: (points, capture radius, speed).
type WaypointBhv = (Vec<(f64, f64)>, f64, f64);

/// Waypoints from a WPL text, item 0 (home) skipped; PARAM2 is the acceptance radius,
/// and the speed is the last DO_CHANGE_SPEED's (MAV_CMD 178, PARAM2).
fn wpl_waypoints(text: &str) -> Vec<Wp> {
    let f = LocalFrame::new(&O);
    let mut speed = None;
    let mut out = Vec::new();
    for l in text.lines().skip(2) {
        let c: Vec<f64> = l.split('\t').map(|v| v.parse().unwrap()).collect();
        match c[3] as u32 {
            178 => speed = Some(c[5]),
            16 => {
                let (x, y) = f.to_local(c[8], c[9]);
                out.push((x, y, -c[10], c[5], speed));
            }
            other => panic!("unexpected MAV_CMD {other}"),
        }
    }
    out
}

/// Waypoints from a .bhv: each BHV_Waypoint's points (MOOS points back through UTM to
/// our frame) with its capture radius and speed, at its stretch's BHV_ConstantDepth.
fn moos_waypoints(bhv: &str) -> Vec<Wp> {
    let (m, f) = (MoosLocal::new(&O), LocalFrame::new(&O));
    // (points, capture radius, speed) per waypoint behaviour; depths per depth behaviour.
    let mut stretches: Vec<WaypointBhv> = Vec::new();
    let mut depths = Vec::new();
    let mut kind = String::new();
    for line in bhv.lines() {
        let Some((k, v)) = line.split_once('=') else {
            continue;
        };
        let v = v.trim();
        match (k.trim(), kind.as_str()) {
            ("Behavior", _) => {
                kind = v.to_string();
                if kind == "BHV_Waypoint" {
                    stretches.push((Vec::new(), 0.0, 0.0));
                }
            }
            ("points", "BHV_Waypoint") => {
                let s = stretches.last_mut().unwrap();
                for p in v.split(':') {
                    let xy: Vec<f64> = p.split(',').map(|s| s.parse().unwrap()).collect();
                    let (lat, lon) = m.to_geo(xy[0], xy[1]);
                    s.0.push(f.to_local(lat, lon));
                }
            }
            ("capture_radius", "BHV_Waypoint") => {
                stretches.last_mut().unwrap().1 = v.parse().unwrap()
            }
            ("speed", "BHV_Waypoint") => stretches.last_mut().unwrap().2 = v.parse().unwrap(),
            ("depth", "BHV_ConstantDepth") => depths.push(v.parse::<f64>().unwrap()),
            _ => {}
        }
    }
    assert_eq!(stretches.len(), depths.len());
    stretches
        .iter()
        .zip(&depths)
        .flat_map(|((pts, cr, sp), &d)| pts.iter().map(move |&(x, y)| (x, y, d, *cr, Some(*sp))))
        .collect()
}

/// The helm a BHV_Waypoint-like follower sends for the next waypoint, or `None` when
/// it is captured (inside the capture radius, or inside the slip radius and moving
/// away: MOOS's "slip" rule).
fn waypoint_helm(
    s: &VehicleState,
    wp: &Wp,
    speed_mps: f64,
    closest_m: &mut f64,
    current_mps: [f32; 2],
) -> Option<Helm> {
    let (dx, dy) = (wp.0 - f64::from(s.x_m), wp.1 - f64::from(s.y_m));
    let dist = dx.hypot(dy);
    if dist < wp.3 || (dist < moos::SLIP_FACTOR * wp.3 && dist > *closest_m) {
        return None;
    }
    *closest_m = closest_m.min(dist);
    // Aim the water velocity so that water + forecast current points at the waypoint.
    let (ax, ay) = (
        dx / dist * speed_mps - f64::from(current_mps[0]),
        dy / dist * speed_mps - f64::from(current_mps[1]),
    );
    Some(Helm {
        heading_rad: ax.atan2(ay) as f32,
        speed_mps: speed_mps as f32,
        depth_m: wp.2 as f32,
    })
}

/// Flies `wps` against a lock-step `auvplan sim` of `mission` (the follower corrects
/// for `forecast`'s current); returns the states the simulator reported, in order.
fn fly_in_simulator(
    test: &str,
    mission: &Path,
    forecast: &World<'_>,
    wps: &[Wp],
    default_speed: f64,
) -> Vec<VehicleState> {
    let name = vehicle(test);
    let l = link(&name);
    let node = transport::node("export-fly-helm").unwrap();
    let nav_sub = transport::nav_subscriber(&node, &l).unwrap();
    let helm_pub = transport::helm_publisher(&node, &l).unwrap();
    let args = [
        "sim",
        &mission.display().to_string(),
        "--vehicle",
        &name,
        "--lockstep",
        "--seed",
        "7",
        "--helm-wait",
        "5",
    ]
    .map(String::from);
    let mut sim = Proc::spawn("sim", "auvplan", &args);
    let (mut track, mut next_wp, mut closest_m, mut helm_seq) = (Vec::new(), 0, f64::MAX, 0u64);
    let wall = Instant::now();
    while next_wp < wps.len() {
        assert!(
            wall.elapsed() < Duration::from_secs(120),
            "{test}: waypoint {next_wp} of {} not reached; last state {:?}",
            wps.len(),
            track.last()
        );
        assert!(sim.is_running(), "{test}: the simulator exited");
        let Some(raw) =
            transport::drain_latest::<auvplan_firmware_sim::wire::Wire<NavMsg>>(&nav_sub)
        else {
            std::thread::sleep(Duration::from_micros(50));
            continue;
        };
        let nav = raw
            .0
            .validate()
            .expect("the simulator sends valid navigation");
        let s = nav.state;
        track.push(s);
        let wp = &wps[next_wp];
        let speed = wp.4.unwrap_or(default_speed);
        let current = forecast.current_mps(s.x_m, s.y_m, s.depth_m, s.t_s);
        let helm = match waypoint_helm(&s, wp, speed, &mut closest_m, current) {
            Some(h) => h,
            None => {
                next_wp += 1;
                closest_m = f64::MAX;
                match wps.get(next_wp) {
                    Some(w) => {
                        let speed = w.4.unwrap_or(default_speed);
                        waypoint_helm(&s, w, speed, &mut closest_m, current).unwrap_or(Helm {
                            heading_rad: s.heading_rad,
                            speed_mps: 0.0,
                            depth_m: s.depth_m,
                        })
                    }
                    None => break,
                }
            }
        };
        helm_seq += 1;
        let msg = HelmMsg::new(helm_seq, nav.seq, s.t_s, &helm, HelmMode::Mission);
        helm_pub
            .send_copy(auvplan_firmware_sim::wire::Wire(msg))
            .unwrap();
    }
    sim.kill();
    track
}

/// "F reef & F (wreck & F outfall)" over areas reef = 0, wreck = 1, outfall = 2.
fn satisfies_starter_spec(labels: &[u64]) -> bool {
    let reef = labels.iter().any(|l| l & 1 != 0);
    let wreck = labels.iter().position(|l| l & 2 != 0);
    let outfall_after = wreck.is_some_and(|w| labels[w..].iter().any(|l| l & 4 != 0));
    reef && outfall_after
}

#[test]
fn e2e_exported_waypoints_fly_the_mission_in_the_simulator() {
    // The starter carries its chart origin, so it exports as it is.
    let mission = Path::new(env!("CARGO_MANIFEST_DIR")).join("../missions/starter.toml");
    let out = plan_file(mission.to_str().unwrap(), None, None).unwrap();
    let plan = parse_plan(&out.json.to_string()).unwrap();
    assert_eq!(plan.status, "solved");
    let planned = plan.cost.unwrap().duration_s;

    let m = load_mission(mission.to_str().unwrap()).unwrap();
    let compiled = WorldData::from_mission(&m).unwrap().compile().unwrap();
    let world = compiled.world().unwrap();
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
        let track = fly_in_simulator(name, &mission, &world, &wps, cruise);
        let labels: Vec<u64> = track
            .iter()
            .map(|s| world.label(s.x_m, s.y_m, s.depth_m))
            .collect();
        let min_altitude_m = track
            .iter()
            .map(|s| world.seafloor_depth_m(s.x_m, s.y_m) - s.depth_m)
            .fold(f32::MAX, f32::min);
        let min_clearance_m = track
            .iter()
            .map(|s| world.obstacle_clearance_m(s.x_m, s.y_m, s.depth_m))
            .fold(f32::MAX, f32::min);
        let flown_s = track.last().map_or(0.0, |s| s.t_s - track[0].t_s);
        eprintln!(
            "{name}: {} waypoints flown in the simulator in {flown_s:.0} s (planned \
             {planned:.0} s), min altitude {min_altitude_m:.1} m, min clearance {min_clearance_m:.1} m",
            wps.len(),
        );
        assert!(
            satisfies_starter_spec(&labels),
            "{name}: the flown track misses the spec"
        );
        assert!(
            min_altitude_m > 0.0,
            "{name}: hits the seafloor ({min_altitude_m} m)"
        );
        assert!(
            min_clearance_m > 0.0,
            "{name}: hits an obstacle ({min_clearance_m} m)"
        );
        assert!(
            f64::from(flown_s) < 1.5 * planned,
            "{name}: {flown_s} s vs {planned} s"
        );
    }
}
