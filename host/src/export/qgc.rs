//! QGroundControl mission files for ArduSub: the WPL 110 text format and the `.plan`
//! JSON. Home (item 0 / plannedHomePosition) is the plan's start; each waypoint is a
//! MAV_CMD_NAV_WAYPOINT (16) in MAV_FRAME_GLOBAL_RELATIVE_ALT (3) with depth as a
//! negative altitude relative to the surface, PARAM2 the acceptance radius (MAVLink;
//! ArduSub itself uses its WPNAV_RADIUS). A MAV_CMD_DO_CHANGE_SPEED (178) goes before
//! the first waypoint and before every waypoint whose leg's planned speed differs from
//! the one in force by more than [`SPEED_CHANGE_TOLERANCE_MPS`]: PARAM1 speed type 0
//! (through the medium, here the water; ArduSub takes any type as horizontal speed),
//! PARAM2 the speed in m/s, PARAM3 -1 (throttle unchanged). Under periodic surfacing
//! the first waypoint of each stay at the surface holds for the fix (PARAM1, s).

use std::fmt::Write;

use serde_json::{Value, json};

use super::{Leg, PlanFile, SPEED_CHANGE_TOLERANCE_MPS, deg8, legs};
use crate::geo::LocalFrame;

const MAV_CMD_NAV_WAYPOINT: u32 = 16;
const MAV_CMD_DO_CHANGE_SPEED: u32 = 178;
const MAV_FRAME_GLOBAL: u32 = 0;
const MAV_FRAME_MISSION: u32 = 2;
const MAV_FRAME_GLOBAL_RELATIVE_ALT: u32 = 3;
const MAV_AUTOPILOT_ARDUPILOTMEGA: u32 = 3;
/// QGC's firmwareType for ArduPilot (MAV_AUTOPILOT_ARDUPILOTMEGA).
const FIRMWARE_ARDUPILOT: u32 = MAV_AUTOPILOT_ARDUPILOTMEGA;
const MAV_TYPE_SUBMARINE: u32 = 12;

/// One mission item after home.
enum Item {
    Speed(f64),
    /// A waypoint and its hold, s.
    Waypoint(Leg, f64),
}

/// The waypoints, with a speed change before the first and wherever the speed changes.
fn items(plan: &PlanFile) -> Vec<Item> {
    let mut out = Vec::new();
    let mut current: Option<f64> = None;
    let all = legs(plan);
    for (k, leg) in all.iter().enumerate() {
        let speed = (leg.speed * 100.0).round() / 100.0;
        if current.is_none_or(|c| (speed - c).abs() > SPEED_CHANGE_TOLERANCE_MPS) {
            out.push(Item::Speed(speed));
            current = Some(speed);
        }
        out.push(Item::Waypoint(*leg, plan.hold_s(&all, k).max(leg.hold_s)));
    }
    out
}

fn home(plan: &PlanFile, frame: &LocalFrame) -> (f64, f64) {
    let s = &plan.states[0];
    frame.to_geo(s.x, s.y)
}

/// QGC WPL 110: `INDEX CURRENT_WP COORD_FRAME COMMAND PARAM1..4 LAT LON ALT
/// AUTOCONTINUE`, tab-separated.
pub fn to_wpl(plan: &PlanFile, frame: &LocalFrame) -> String {
    let mut s = String::from("QGC WPL 110\n");
    let (hlat, hlon) = home(plan, frame);
    let _ = writeln!(
        s,
        "0\t1\t{MAV_FRAME_GLOBAL}\t{MAV_CMD_NAV_WAYPOINT}\t0\t0\t0\t0\t{}\t{}\t0\t1",
        deg8(hlat),
        deg8(hlon)
    );
    for (i, item) in items(plan).iter().enumerate() {
        match item {
            Item::Speed(v) => {
                let _ = writeln!(
                    s,
                    "{}\t0\t{MAV_FRAME_MISSION}\t{MAV_CMD_DO_CHANGE_SPEED}\t0\t{v}\t-1\t0\t0\t0\t0\t1",
                    i + 1
                );
            }
            Item::Waypoint(leg, hold) => {
                let (lat, lon) = frame.to_geo(leg.x, leg.y);
                let _ = writeln!(
                    s,
                    "{}\t0\t{MAV_FRAME_GLOBAL_RELATIVE_ALT}\t{MAV_CMD_NAV_WAYPOINT}\t{hold}\t{}\t0\t0\t{}\t{}\t{}\t1",
                    i + 1,
                    leg.capture_radius,
                    deg8(lat),
                    deg8(lon),
                    alt(leg.depth)
                );
            }
        }
    }
    s
}

/// Depth (positive down) as altitude relative to the surface, to the centimetre.
fn alt(depth: f64) -> f64 {
    let a = -(depth * 100.0).round() / 100.0;
    if a == 0.0 { 0.0 } else { a }
}

/// QGroundControl `.plan` (fileType "Plan", version 1), ArduPilot submarine.
pub fn to_plan(plan: &PlanFile, frame: &LocalFrame) -> String {
    let (hlat, hlon) = home(plan, frame);
    let legs = legs(plan);
    let items: Vec<Value> = items(plan)
        .iter()
        .enumerate()
        .map(|(i, item)| match item {
            Item::Speed(v) => json!({
                "autoContinue": true,
                "command": MAV_CMD_DO_CHANGE_SPEED,
                "doJumpId": i + 1,
                "frame": MAV_FRAME_MISSION,
                "params": [0, v, -1, 0, 0, 0, 0],
                "type": "SimpleItem",
            }),
            Item::Waypoint(leg, hold) => {
                let (lat, lon) = frame.to_geo(leg.x, leg.y);
                json!({
                    "autoContinue": true,
                    "command": MAV_CMD_NAV_WAYPOINT,
                    "doJumpId": i + 1,
                    "frame": MAV_FRAME_GLOBAL_RELATIVE_ALT,
                    "params": [hold, leg.capture_radius, 0, null, deg8(lat), deg8(lon), alt(leg.depth)],
                    "type": "SimpleItem",
                })
            }
        })
        .collect();
    let cruise = if legs.is_empty() {
        1.0
    } else {
        legs.iter().map(|l| l.speed).sum::<f64>() / legs.len() as f64
    };
    let cruise = (cruise * 100.0).round() / 100.0;
    let doc = json!({
        "fileType": "Plan",
        "version": 1,
        "groundStation": "QGroundControl",
        "mission": {
            "version": 2,
            "firmwareType": FIRMWARE_ARDUPILOT,
            "vehicleType": MAV_TYPE_SUBMARINE,
            "cruiseSpeed": cruise,
            "hoverSpeed": cruise,
            "plannedHomePosition": [deg8(hlat), deg8(hlon), 0],
            "items": items,
        },
        "geoFence": { "circles": [], "polygons": [], "version": 2 },
        "rallyPoints": { "points": [], "version": 2 },
    });
    let mut out = serde_json::to_string_pretty(&doc).unwrap_or_default();
    out.push('\n');
    out
}
