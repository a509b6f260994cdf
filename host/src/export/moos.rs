//! MOOS-IvP: a behaviour file (.bhv) for the IvP helm and the `.moos` mission file
//! beside it (LatOrigin/LongOrigin and the pHelmIvP block that names the .bhv).
//!
//! The route's legs are grouped into *stretches*: runs of consecutive legs whose
//! planned depths stay within `depth_tolerance_m` of one set-point (the middle of
//! their range). Each stretch is one `BHV_Waypoint` carrying all of its points and one
//! `BHV_ConstantDepth`, both active while `AUVPLAN_STRETCH` holds the stretch's number;
//! the waypoint behaviour's `endflag` advances it. A dwell's station is a stretch of
//! its own, flown by a `BHV_Loiter` on the plan's circle for the dwell time (its
//! `duration`, plus the time to acquire the circle) whose `endflag` advances the
//! stretch in the same way. Points closer than [`MIN_LEG_M`] to
//! the previous one are dropped (a helm has nothing to fly on a zero-length leg). A
//! `BHV_OpRegion` keeps the workspace and a `BHV_MaxDepth` its deepest depth.
//!
//! MOOS's local frame is its own geodesy's (CMOOSGeodesy: UTM easting/northing in the
//! origin's zone minus the origin's), not ours, so every point goes our (x, y) ->
//! lat/lon -> MOOS (x, y) and lands where ours does.

use std::fmt::Write;

use super::{ExportError, Leg, PlanFile, PlanWorkspace, deg8};
use crate::geo::{LocalFrame, MoosLocal};

/// Slip radius over capture radius: a point is also done when the range stops
/// decreasing within `SLIP_FACTOR * capture_radius`.
pub const SLIP_FACTOR: f64 = 3.0;
/// Track-line lead, m.
pub const LEAD_M: f64 = 8.0;
/// A point this close to the previous one (or to the start) is dropped, m.
pub const MIN_LEG_M: f64 = 0.5;
/// The helm variable that sequences the stretches.
pub const STRETCH_VAR: &str = "AUVPLAN_STRETCH";

/// A run of legs flown at one depth set-point: one `BHV_Waypoint` and one
/// `BHV_ConstantDepth`.
#[derive(Debug, Clone, PartialEq)]
pub struct Stretch {
    /// The legs' end points, in order, none closer than [`MIN_LEG_M`] to the previous.
    pub points: Vec<Leg>,
    /// The set-point, m: the middle of the points' planned depths.
    pub depth_m: f64,
    /// Shallowest and deepest planned depth of its points, m.
    pub planned_depth_m: [f64; 2],
    /// Length-weighted mean of the legs' speeds, m/s.
    pub speed_mps: f64,
    /// The smallest of its points' capture radii, m (MOOS has one per behaviour).
    pub capture_radius_m: f64,
    /// A dwell's station: its loiter radius, m, and hold, s; the stretch is its one
    /// point.
    pub loiter: Option<(f64, f64)>,
}

/// The route's legs without zero-length ones: a leg ending within [`MIN_LEG_M`] of the
/// previous point (the start for the first) is merged into that point, which keeps the
/// smaller capture radius and the area it visits.
pub fn without_short_legs(start: (f64, f64), legs: &[Leg]) -> Vec<Leg> {
    let mut out: Vec<Leg> = Vec::with_capacity(legs.len());
    let mut prev = start;
    for leg in legs {
        if (leg.x - prev.0).hypot(leg.y - prev.1) < MIN_LEG_M {
            if let Some(last) = out.last_mut() {
                last.capture_radius = last.capture_radius.min(leg.capture_radius);
                last.area = last.area.or(leg.area);
                last.hold_s = last.hold_s.max(leg.hold_s);
                last.loiter_radius_m = last.loiter_radius_m.max(leg.loiter_radius_m);
            }
            continue;
        }
        prev = (leg.x, leg.y);
        out.push(*leg);
    }
    out
}

/// Groups `legs` (already without short legs) from `start` into stretches whose
/// planned depths span at most `2 * depth_tolerance_m`.
pub fn stretches(start: (f64, f64), legs: &[Leg], depth_tolerance_m: f64) -> Vec<Stretch> {
    let mut out: Vec<Stretch> = Vec::new();
    // Per stretch: (points, length-weighted speed sum, length).
    let mut cur: Vec<Leg> = Vec::new();
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    let finish =
        |cur: &mut Vec<Leg>, out: &mut Vec<Stretch>, lo: f64, hi: f64, from: (f64, f64)| {
            if cur.is_empty() {
                return;
            }
            let (mut p, mut sum, mut len) = (from, 0.0, 0.0);
            for l in cur.iter() {
                let d = (l.x - p.0).hypot(l.y - p.1);
                sum += d * l.speed;
                len += d;
                p = (l.x, l.y);
            }
            let speed_mps = if len > 0.0 {
                sum / len
            } else {
                cur.iter().map(|l| l.speed).sum::<f64>() / cur.len() as f64
            };
            let capture_radius_m = cur
                .iter()
                .map(|l| l.capture_radius)
                .fold(f64::INFINITY, f64::min);
            let loiter = match cur.as_slice() {
                [l] if l.hold_s > 0.0 => Some((l.loiter_radius_m, l.hold_s)),
                _ => None,
            };
            out.push(Stretch {
                points: std::mem::take(cur),
                depth_m: 0.5 * (lo + hi),
                planned_depth_m: [lo, hi],
                speed_mps,
                capture_radius_m,
                loiter,
            });
        };
    let mut from = start;
    for leg in legs {
        let (nlo, nhi) = (lo.min(leg.depth), hi.max(leg.depth));
        // A dwell's station is a stretch of its own, and so ends the one before it.
        let station = leg.hold_s > 0.0 || cur.last().is_some_and(|l| l.hold_s > 0.0);
        if !cur.is_empty() && (station || nhi - nlo > 2.0 * depth_tolerance_m) {
            let next_from = cur.last().map_or(from, |l| (l.x, l.y));
            finish(&mut cur, &mut out, lo, hi, from);
            from = next_from;
            (lo, hi) = (leg.depth, leg.depth);
        } else {
            (lo, hi) = (nlo, nhi);
        }
        cur.push(*leg);
    }
    finish(&mut cur, &mut out, lo, hi, from);
    out
}

/// The behaviour file for `plan`; `Err` (exit 1) when nothing is left to fly.
pub fn to_bhv(
    plan: &PlanFile,
    frame: &LocalFrame,
    legs: &[Leg],
    depth_tolerance_m: f64,
) -> Result<String, ExportError> {
    let origin = frame.origin();
    let moos = MoosLocal::new(&origin);
    let to_moos = |x: f64, y: f64| {
        let (lat, lon) = frame.to_geo(x, y);
        moos.to_local(lat, lon)
    };
    let start = plan.states.first().map_or((0.0, 0.0), |s| (s.x, s.y));
    let kept = without_short_legs(start, legs);
    if kept.is_empty() {
        return Err(ExportError {
            message: "the plan does not move from its start: there is no leg for the helm to \
                      fly"
            .into(),
            exit_code: 1,
        });
    }
    let stretches = stretches(start, &kept, depth_tolerance_m);
    let mut s = String::new();
    let _ = writeln!(
        s,
        "// auvplan export: mission \"{}\", {} points in {} stretches (depth set-point \
         within {depth_tolerance_m} m of the planned depth)",
        plan.mission,
        kept.len(),
        stretches.len()
    );
    let _ = writeln!(
        s,
        "// Points are in MOOS's local frame: UTM zone {} about LatOrigin = {}, \
         LongOrigin = {} (see the .moos file).",
        moos.zone(),
        deg8(origin.lat),
        deg8(origin.lon)
    );
    let _ = writeln!(
        s,
        "// Set DEPLOY = true to start; {STRETCH_VAR} counts the stretches, AUVPLAN_DONE ends."
    );
    let _ = writeln!(s);
    let _ = writeln!(s, "initialize DEPLOY = false");
    let _ = writeln!(s, "initialize MOOS_MANUAL_OVERRIDE = false");
    let _ = writeln!(s, "initialize {STRETCH_VAR} = 1");
    let _ = writeln!(s, "initialize AUVPLAN_DONE = false");
    match plan.workspace {
        Some(w) => write_safety(&mut s, &w, &to_moos),
        None => {
            let _ = writeln!(s);
            let _ = writeln!(
                s,
                "// This plan.json has no workspace (an older auvplan wrote it): plan again \
                 for the BHV_OpRegion and BHV_MaxDepth safety behaviours."
            );
        }
    }
    let n = stretches.len();
    for (i, st) in stretches.iter().enumerate() {
        let k = i + 1;
        let _ = writeln!(s);
        let _ = writeln!(
            s,
            "// stretch {k}: {} points at {:.2} m (planned {:.2} to {:.2} m)",
            st.points.len(),
            st.depth_m,
            st.planned_depth_m[0],
            st.planned_depth_m[1]
        );
        for (j, p) in st.points.iter().enumerate() {
            if let Some(a) = p.area.and_then(|a| plan.areas.get(a)) {
                let _ = writeln!(s, "// point {} ends inside area `{}`", j + 1, a.name);
            }
        }
        let points: Vec<String> = st
            .points
            .iter()
            .map(|p| {
                let (mx, my) = to_moos(p.x, p.y);
                format!("{mx:.3},{my:.3}")
            })
            .collect();
        let endflags = if k < n {
            format!("{STRETCH_VAR} = {}", k + 1)
        } else {
            format!("{STRETCH_VAR} = 0")
        };
        if let (Some((radius_m, hold_s)), Some(p)) = (st.loiter, st.points.first()) {
            let (mx, my) = to_moos(p.x, p.y);
            // BHV_Loiter's clock runs from activation: the time to acquire the circle
            // (from its edge, at the stretch's speed) is added to the hold.
            let acquire_s = (2.0 * radius_m.max(LEAD_M) / st.speed_mps.max(0.1)).ceil();
            let _ = writeln!(s, "Behavior = BHV_Loiter");
            let _ = writeln!(s, "{{");
            let _ = writeln!(s, "  name           = auvplan_dwell_{k}");
            let _ = writeln!(s, "  pwt            = 100");
            let _ = writeln!(s, "  condition      = DEPLOY = true");
            let _ = writeln!(s, "  condition      = {STRETCH_VAR} = {k}");
            let _ = writeln!(s, "  endflag        = {endflags}");
            if k == n {
                let _ = writeln!(s, "  endflag        = AUVPLAN_DONE = true");
            }
            let _ = writeln!(s, "  perpetual      = true");
            let _ = writeln!(s, "  duration       = {}", hold_s.ceil() + acquire_s);
            let _ = writeln!(s, "  duration_idle_decay = false");
            let _ = writeln!(s, "  speed          = {:.2}", st.speed_mps);
            let _ = writeln!(s, "  clockwise      = false");
            let _ = writeln!(s, "  capture_radius = {:.1}", st.capture_radius_m);
            let _ = writeln!(
                s,
                "  slip_radius    = {:.1}",
                SLIP_FACTOR * st.capture_radius_m
            );
            let _ = writeln!(
                s,
                "  polygon        = format=radial, x={mx:.3}, y={my:.3}, radius={:.1}, pts=8",
                radius_m.max(LEAD_M)
            );
            let _ = writeln!(s, "}}");
            write_depth(&mut s, k, st.depth_m);
            continue;
        }
        let _ = writeln!(s, "Behavior = BHV_Waypoint");
        let _ = writeln!(s, "{{");
        let _ = writeln!(s, "  name           = auvplan_stretch_{k}");
        let _ = writeln!(s, "  pwt            = 100");
        let _ = writeln!(s, "  condition      = DEPLOY = true");
        let _ = writeln!(s, "  condition      = {STRETCH_VAR} = {k}");
        if k < n {
            let _ = writeln!(s, "  endflag        = {STRETCH_VAR} = {}", k + 1);
        } else {
            let _ = writeln!(s, "  endflag        = {STRETCH_VAR} = 0");
            let _ = writeln!(s, "  endflag        = AUVPLAN_DONE = true");
        }
        let _ = writeln!(s, "  perpetual      = true");
        let _ = writeln!(s, "  speed          = {:.2}", st.speed_mps);
        let _ = writeln!(s, "  capture_radius = {:.1}", st.capture_radius_m);
        let _ = writeln!(
            s,
            "  slip_radius    = {:.1}",
            SLIP_FACTOR * st.capture_radius_m
        );
        let _ = writeln!(s, "  lead           = {LEAD_M}");
        let _ = writeln!(s, "  lead_to_start  = true");
        let _ = writeln!(s, "  order          = normal");
        let _ = writeln!(s, "  repeat         = 0");
        let _ = writeln!(s, "  points         = {}", points.join(":"));
        let _ = writeln!(s, "}}");
        write_depth(&mut s, k, st.depth_m);
    }
    Ok(s)
}

/// Stretch `k`'s `BHV_ConstantDepth`.
fn write_depth(s: &mut String, k: usize, depth_m: f64) {
    let _ = writeln!(s);
    let _ = writeln!(s, "Behavior = BHV_ConstantDepth");
    let _ = writeln!(s, "{{");
    let _ = writeln!(s, "  name      = auvplan_depth_{k}");
    let _ = writeln!(s, "  pwt       = 100");
    let _ = writeln!(s, "  condition = DEPLOY = true");
    let _ = writeln!(s, "  condition = {STRETCH_VAR} = {k}");
    let _ = writeln!(s, "  duration  = no-time-limit");
    let _ = writeln!(s, "  perpetual = true");
    let _ = writeln!(s, "  depth     = {depth_m:.2}");
    let _ = writeln!(s, "}}");
}

/// BHV_OpRegion over the workspace's (x, y) rectangle and BHV_MaxDepth at its deepest
/// depth, active from DEPLOY on.
fn write_safety(s: &mut String, w: &PlanWorkspace, to_moos: &dyn Fn(f64, f64) -> (f64, f64)) {
    // Counter-clockwise from the south-west corner, in MOOS's frame.
    let corners = [
        (w.x[0], w.y[0]),
        (w.x[1], w.y[0]),
        (w.x[1], w.y[1]),
        (w.x[0], w.y[1]),
    ];
    let pts: Vec<String> = corners
        .iter()
        .map(|&(x, y)| {
            let (mx, my) = to_moos(x, y);
            format!("{mx:.3},{my:.3}")
        })
        .collect();
    let _ = writeln!(s);
    let _ = writeln!(
        s,
        "// The workspace: x = [{}, {}] m, y = [{}, {}] m, depth = [{}, {}] m.",
        w.x[0], w.x[1], w.y[0], w.y[1], w.depth[0], w.depth[1]
    );
    let _ = writeln!(s, "Behavior = BHV_OpRegion");
    let _ = writeln!(s, "{{");
    let _ = writeln!(s, "  name      = auvplan_opregion");
    let _ = writeln!(s, "  pwt       = 100");
    let _ = writeln!(s, "  condition = DEPLOY = true");
    let _ = writeln!(s, "  polygon   = pts={{{}}}", pts.join(":"));
    let _ = writeln!(s, "}}");
    let _ = writeln!(s);
    let _ = writeln!(s, "Behavior = BHV_MaxDepth");
    let _ = writeln!(s, "{{");
    let _ = writeln!(s, "  name      = auvplan_maxdepth");
    let _ = writeln!(s, "  pwt       = 200");
    let _ = writeln!(s, "  condition = DEPLOY = true");
    let _ = writeln!(s, "  duration  = no-time-limit");
    let _ = writeln!(s, "  max_depth = {:.2}", w.depth[1]);
    let _ = writeln!(s, "  tolerance = 0");
    let _ = writeln!(s, "}}");
}

/// The `.moos` mission file that goes with `bhv_name`: the origin, the MOOSDB and
/// pHelmIvP launch, and pHelmIvP's configuration naming the behaviour file. The
/// vehicle's own processes (simulator or drivers, pMarinePID) are the operator's to add.
pub fn to_moos_file(
    plan: &PlanFile,
    frame: &LocalFrame,
    bhv_name: &str,
    community: &str,
) -> String {
    let origin = frame.origin();
    let moos = MoosLocal::new(&origin);
    let top_speed = plan
        .helm
        .iter()
        .map(|h| h.speed)
        .chain(plan.states.iter().map(|s| s.speed))
        .fold(1.0f64, f64::max);
    // Helm domains: course in degrees, speed to 0.1 m/s, depth to 1 m.
    let speed_max = (top_speed * 1.5).ceil().max(1.0);
    let depth_max = plan
        .workspace
        .map(|w| w.depth[1])
        .unwrap_or_else(|| plan.states.iter().map(|s| s.depth).fold(0.0, f64::max))
        .ceil()
        .max(1.0);
    let mut f = String::new();
    let _ = writeln!(f, "// auvplan export: mission \"{}\".", plan.mission);
    let _ = writeln!(
        f,
        "// {bhv_name}'s points are local to this origin (MOOS geodesy, UTM zone {}).",
        moos.zone()
    );
    let _ = writeln!(f, "ServerHost = localhost");
    let _ = writeln!(f, "ServerPort = 9000");
    let _ = writeln!(f, "Community  = {community}");
    let _ = writeln!(f);
    let _ = writeln!(f, "LatOrigin  = {}", deg8(origin.lat));
    let _ = writeln!(f, "LongOrigin = {}", deg8(origin.lon));
    let _ = writeln!(f);
    let _ = writeln!(f, "ProcessConfig = ANTLER");
    let _ = writeln!(f, "{{");
    let _ = writeln!(f, "  MSBetweenLaunches = 200");
    let _ = writeln!(f, "  Run = MOOSDB   @ NewConsole = false");
    let _ = writeln!(f, "  Run = pHelmIvP @ NewConsole = false");
    let _ = writeln!(
        f,
        "  // Add the vehicle's processes here (uSimMarine or drivers, pMarinePID)."
    );
    let _ = writeln!(f, "}}");
    let _ = writeln!(f);
    let _ = writeln!(f, "ProcessConfig = pHelmIvP");
    let _ = writeln!(f, "{{");
    let _ = writeln!(f, "  AppTick   = 4");
    let _ = writeln!(f, "  CommsTick = 4");
    let _ = writeln!(f, "  behaviors = {bhv_name}");
    let _ = writeln!(f, "  verbose   = terse");
    let _ = writeln!(f, "  domain    = course:0:359:360");
    let _ = writeln!(
        f,
        "  domain    = speed:0:{speed_max}:{}",
        (speed_max * 10.0) as u64 + 1
    );
    let _ = writeln!(
        f,
        "  domain    = depth:0:{depth_max}:{}",
        depth_max as u64 + 1
    );
    let _ = writeln!(f, "}}");
    f
}
