//! MOOS-IvP: a behaviour file (.bhv) for the IvP helm, one `BHV_Waypoint` and one
//! `BHV_ConstantDepth` per leg, sequenced by an `AUVPLAN_LEG` counter that each
//! waypoint behaviour's `endflag` advances; and the `.moos` fragment with
//! LatOrigin/LongOrigin. MOOS's local frame is its own geodesy's (CMOOSGeodesy: UTM
//! easting/northing in the origin's zone minus the origin's), not ours, so every point
//! goes our (x, y) -> lat/lon -> MOOS (x, y) and lands where ours does.

use std::fmt::Write;

use super::{PlanFile, deg8, legs};
use crate::geo::{LocalFrame, MoosLocal};

/// Slip radius over capture radius: a leg is also done when the range stops
/// decreasing within `SLIP_FACTOR * capture_radius`.
pub const SLIP_FACTOR: f64 = 3.0;
/// Track-line lead, m.
pub const LEAD_M: f64 = 8.0;

/// (behaviour file, .moos fragment).
pub fn to_moos(plan: &PlanFile, frame: &LocalFrame) -> (String, String) {
    let origin = frame.origin();
    let moos = MoosLocal::new(&origin);
    let to_moos = |x: f64, y: f64| {
        let (lat, lon) = frame.to_geo(x, y);
        moos.to_local(lat, lon)
    };
    let legs = legs(plan);
    let mut s = String::new();
    let _ = writeln!(
        s,
        "// auvplan export: mission \"{}\", {} legs",
        plan.mission,
        legs.len()
    );
    let _ = writeln!(
        s,
        "// Points are in MOOS's local frame: UTM zone {} about LatOrigin = {}, \
         LongOrigin = {} (see the .moos fragment).",
        moos.zone(),
        deg8(origin.lat),
        deg8(origin.lon)
    );
    let _ = writeln!(
        s,
        "// Set DEPLOY = true to start; AUVPLAN_LEG counts the legs, AUVPLAN_DONE ends."
    );
    let _ = writeln!(s);
    let _ = writeln!(s, "initialize DEPLOY = false");
    let _ = writeln!(s, "initialize MOOS_MANUAL_OVERRIDE = false");
    let _ = writeln!(s, "initialize AUVPLAN_LEG = 1");
    let _ = writeln!(s, "initialize AUVPLAN_DONE = false");
    let n = legs.len();
    for (i, leg) in legs.iter().enumerate() {
        let k = i + 1;
        let (mx, my) = to_moos(leg.x, leg.y);
        let _ = writeln!(s);
        if let Some(a) = leg.area.and_then(|a| plan.areas.get(a)) {
            let _ = writeln!(s, "// leg {k} ends inside area `{}`", a.name);
        }
        let _ = writeln!(s, "Behavior = BHV_Waypoint");
        let _ = writeln!(s, "{{");
        let _ = writeln!(s, "  name           = auvplan_leg_{k}");
        let _ = writeln!(s, "  pwt            = 100");
        let _ = writeln!(s, "  condition      = DEPLOY = true");
        let _ = writeln!(s, "  condition      = AUVPLAN_LEG = {k}");
        if k < n {
            let _ = writeln!(s, "  endflag        = AUVPLAN_LEG = {}", k + 1);
        } else {
            let _ = writeln!(s, "  endflag        = AUVPLAN_LEG = 0");
            let _ = writeln!(s, "  endflag        = AUVPLAN_DONE = true");
        }
        let _ = writeln!(s, "  perpetual      = true");
        let _ = writeln!(s, "  speed          = {:.2}", leg.speed);
        let _ = writeln!(s, "  capture_radius = {:.1}", leg.capture_radius);
        let _ = writeln!(
            s,
            "  slip_radius    = {:.1}",
            SLIP_FACTOR * leg.capture_radius
        );
        let _ = writeln!(s, "  lead           = {LEAD_M}");
        let _ = writeln!(s, "  lead_to_start  = true");
        let _ = writeln!(s, "  points         = {mx:.3},{my:.3}");
        let _ = writeln!(s, "}}");
        let _ = writeln!(s);
        let _ = writeln!(s, "Behavior = BHV_ConstantDepth");
        let _ = writeln!(s, "{{");
        let _ = writeln!(s, "  name      = auvplan_depth_{k}");
        let _ = writeln!(s, "  pwt       = 100");
        let _ = writeln!(s, "  condition = DEPLOY = true");
        let _ = writeln!(s, "  condition = AUVPLAN_LEG = {k}");
        let _ = writeln!(s, "  duration  = no-time-limit");
        let _ = writeln!(s, "  perpetual = true");
        let _ = writeln!(s, "  depth     = {:.2}", leg.depth);
        let _ = writeln!(s, "}}");
    }
    let mut f = String::new();
    let _ = writeln!(
        f,
        "// auvplan export: mission \"{}\": the global part of the .moos file.",
        plan.mission
    );
    let _ = writeln!(
        f,
        "// The .bhv's points are local to this origin (MOOS geodesy, UTM zone {}).",
        moos.zone()
    );
    let _ = writeln!(f, "LatOrigin  = {}", deg8(origin.lat));
    let _ = writeln!(f, "LongOrigin = {}", deg8(origin.lon));
    (s, f)
}
