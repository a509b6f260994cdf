//! Vehicle formats out: plan.json (written by `auvplan plan`) to a MOOS-IvP behaviour
//! file and mission file, QGroundControl WPL and .plan (ArduSub), GeoJSON and CSV. Geographic formats go
//! through the one local projection ([`crate::geo::LocalFrame`]) about the mission's
//! origin and need it.

pub mod csv;
pub mod geojson;
pub mod moos;
pub mod qgc;

use std::fmt;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use serde::Deserialize;

use crate::geo::LocalFrame;
use crate::geo::Origin;

/// Why an export failed. `exit_code` is the CLI's: 2 bad input (unreadable plan.json,
/// missing origin), 1 no plan to export.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ExportError {
    pub message: String,
    pub exit_code: u8,
}

impl ExportError {
    pub fn bad_input(message: impl Into<String>) -> Self {
        ExportError {
            message: message.into(),
            exit_code: 2,
        }
    }
}

impl fmt::Display for ExportError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.message)
    }
}

impl std::error::Error for ExportError {}

/// plan.json as the exports read it; extra fields are ignored.
#[derive(Debug, Clone, PartialEq, Deserialize, Default)]
pub struct PlanFile {
    #[serde(default)]
    pub mission: String,
    #[serde(default)]
    pub origin: Option<PlanOrigin>,
    #[serde(default)]
    pub areas: Vec<PlanArea>,
    #[serde(default)]
    pub status: String,
    #[serde(default)]
    pub cost: Option<PlanCost>,
    #[serde(default)]
    pub states: Vec<PlanState>,
    #[serde(default)]
    pub helm: Vec<HelmPoint>,
    #[serde(default)]
    pub waypoints: Vec<Waypoint>,
    /// The planner's check of the exported route (absent in older files).
    #[serde(default)]
    pub route: Option<PlanRoute>,
    /// The world's bounds (absent in older files).
    #[serde(default)]
    pub workspace: Option<PlanWorkspace>,
    /// Periodic surfacing, when the mission has it.
    #[serde(default)]
    pub surfacing: Option<PlanSurfacing>,
}

/// plan.json's `surfacing`: what the exports need to hold a fix.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
pub struct PlanSurfacing {
    pub surface_for_s: f64,
    pub surface_depth_m: f64,
}

impl PlanFile {
    /// The hold at leg `k`, s: the fix's `surface_for` at the first leg of each stay at
    /// the surface (the leg before it ends deeper), under periodic surfacing; else 0.
    pub fn hold_s(&self, legs: &[Leg], k: usize) -> f64 {
        let Some(s) = self.surfacing else { return 0.0 };
        let at = |i: usize| legs.get(i).is_some_and(|l| l.depth <= s.surface_depth_m);
        if at(k) && k > 0 && !at(k - 1) {
            s.surface_for_s
        } else {
            0.0
        }
    }
}

/// The workspace the plan keeps to: [min, max] x and y (m, local frame) and depth (m,
/// surface to deepest allowed).
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
pub struct PlanWorkspace {
    pub x: [f64; 2],
    pub y: [f64; 2],
    pub depth: [f64; 2],
}

/// Whether every straight leg of the exported route passed the world's exact checks
/// when the plan was written.
#[derive(Debug, Clone, PartialEq, Deserialize, Default)]
pub struct PlanRoute {
    pub safe: bool,
    #[serde(default)]
    pub problem: Option<String>,
}

#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
pub struct PlanOrigin {
    pub lat: f64,
    pub lon: f64,
}

#[derive(Debug, Clone, PartialEq, Deserialize)]
pub struct PlanArea {
    pub name: String,
    /// [x, y, depth] m; a polygon area's bounding box.
    pub min: [f64; 3],
    pub max: [f64; 3],
    /// The (x, y) outline, m, of a polygon area.
    #[serde(default)]
    pub polygon: Option<Vec<[f64; 2]>>,
    /// A dwell task's time, s.
    #[serde(default)]
    pub dwell_s: Option<f64>,
    /// A survey task's pattern.
    #[serde(default)]
    pub survey: Option<PlanSurvey>,
}

/// plan.json's `areas[].survey`: the lawnmower pattern the plan flies.
#[derive(Debug, Clone, PartialEq, Deserialize)]
pub struct PlanSurvey {
    pub spacing_m: f64,
    pub heading_deg: f64,
    /// Each lane's two ends, [x, y] m, in offset order.
    #[serde(default)]
    pub lanes: Vec<[[f64; 2]; 2]>,
}

#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
pub struct PlanCost {
    #[serde(default)]
    pub duration_s: f64,
    #[serde(default)]
    pub length_m: f64,
    /// The power model's energy, Wh (absent from plans written before it).
    #[serde(default)]
    pub energy_wh: f64,
}

#[derive(Debug, Clone, PartialEq, Deserialize)]
pub struct PlanState {
    pub t: f64,
    pub x: f64,
    pub y: f64,
    pub depth: f64,
    /// Degrees, compass.
    #[serde(default)]
    pub heading: f64,
    #[serde(default)]
    pub speed: f64,
    #[serde(default)]
    pub label: Vec<String>,
    #[serde(default)]
    pub dfa_state: u32,
}

#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
pub struct HelmPoint {
    pub t: f64,
    #[serde(default)]
    pub heading: f64,
    #[serde(default)]
    pub speed: f64,
    #[serde(default)]
    pub depth: f64,
}

#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
pub struct Waypoint {
    pub x: f64,
    pub y: f64,
    pub depth: f64,
}

/// Reads plan.json; errors name the file, line and column.
pub fn read_plan(path: &Path) -> Result<PlanFile, ExportError> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| ExportError::bad_input(format!("{}: cannot read: {e}", path.display())))?;
    parse_plan(&text).map_err(|m| ExportError::bad_input(format!("{}: {m}", path.display())))
}

/// Parses plan.json text.
pub fn parse_plan(text: &str) -> Result<PlanFile, String> {
    let de = &mut serde_json::Deserializer::from_str(text);
    let plan: PlanFile = serde_path_to_error::deserialize(de).map_err(|e| {
        let inner = e.inner();
        let path = e.path().to_string();
        let at = if path == "." {
            String::new()
        } else {
            format!("`{path}`: ")
        };
        format!(
            "line {} column {}: {at}expected a plan.json written by `auvplan plan`: {inner}",
            inner.line(),
            inner.column()
        )
    })?;
    for (i, s) in plan.states.iter().enumerate() {
        if ![s.t, s.x, s.y, s.depth, s.heading, s.speed]
            .iter()
            .all(|v| v.is_finite())
        {
            return Err(format!("`states[{i}]`: expected finite numbers"));
        }
    }
    for (i, w) in plan.waypoints.iter().enumerate() {
        if ![w.x, w.y, w.depth].iter().all(|v| v.is_finite()) {
            return Err(format!("`waypoints[{i}]`: expected finite numbers"));
        }
    }
    if let Some(w) = plan.workspace
        && ![w.x, w.y, w.depth]
            .iter()
            .all(|r| r[0].is_finite() && r[1].is_finite() && r[0] <= r[1])
    {
        return Err(format!(
            "`workspace`: expected finite [min, max] ranges with min <= max, found {w:?}"
        ));
    }
    if let Some(o) = plan.origin
        && !(o.lat.is_finite() && o.lon.is_finite() && o.lat.abs() <= 90.0)
    {
        return Err(format!(
            "`origin`: expected lat in -90..90 and a finite lon, found {o:?}"
        ));
    }
    Ok(plan)
}

/// The export formats of `auvplan export --format`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Format {
    Moos,
    QgcWpl,
    QgcPlan,
    Geojson,
    Csv,
}

impl Format {
    pub fn name(self) -> &'static str {
        match self {
            Format::Moos => "moos",
            Format::QgcWpl => "qgc-wpl",
            Format::QgcPlan => "qgc-plan",
            Format::Geojson => "geojson",
            Format::Csv => "csv",
        }
    }
}

/// What an export produced: the main text and, for MOOS, the `.moos` mission file that
/// goes with the behaviour file.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Exported {
    pub text: String,
    pub moos_fragment: Option<String>,
}

/// Default of `--depth-tolerance`, m.
pub const DEFAULT_DEPTH_TOLERANCE_M: f64 = 2.0;
/// A planned speed change larger than this gets a DO_CHANGE_SPEED (QGC), m/s.
pub const SPEED_CHANGE_TOLERANCE_MPS: f64 = 0.1;

/// How to export.
#[derive(Debug, Clone, PartialEq)]
pub struct ExportOptions {
    /// MOOS: a stretch's depth set-point stays within this of every point's planned
    /// depth, m.
    pub depth_tolerance_m: f64,
    /// MOOS: the behaviour file's name, as the `.moos` file's pHelmIvP block names it.
    pub bhv_name: String,
}

impl Default for ExportOptions {
    fn default() -> Self {
        ExportOptions {
            depth_tolerance_m: DEFAULT_DEPTH_TOLERANCE_M,
            bhv_name: "plan.bhv".into(),
        }
    }
}

/// Exports `plan` in `format` with the default options.
pub fn export(plan: &PlanFile, format: Format) -> Result<Exported, ExportError> {
    export_with(plan, format, &ExportOptions::default())
}

/// Exports `plan` in `format`.
pub fn export_with(
    plan: &PlanFile,
    format: Format,
    options: &ExportOptions,
) -> Result<Exported, ExportError> {
    if !(options.depth_tolerance_m.is_finite() && options.depth_tolerance_m >= 0.0) {
        return Err(ExportError::bad_input(format!(
            "--depth-tolerance {}: expected a finite number of metres >= 0",
            options.depth_tolerance_m
        )));
    }
    if plan.states.is_empty() {
        return Err(ExportError {
            message: format!(
                "the plan has no states to export (status: \"{}\")",
                plan.status
            ),
            exit_code: 1,
        });
    }
    if let Some(r) = plan.route.as_ref().filter(|r| !r.safe) {
        return Err(ExportError {
            message: format!(
                "the plan's route failed its safety check, so it is not exported: {}",
                r.problem.as_deref().unwrap_or("no reason recorded")
            ),
            exit_code: 1,
        });
    }
    let text = match format {
        Format::Csv => csv::to_csv(plan),
        Format::Moos => {
            let frame = frame_of(plan, format)?;
            let bhv = moos::to_bhv(plan, &frame, &legs(plan), options.depth_tolerance_m)?;
            let community = Path::new(&options.bhv_name)
                .file_stem()
                .and_then(|s| s.to_str())
                .filter(|s| !s.is_empty())
                .unwrap_or("auvplan");
            let file = moos::to_moos_file(plan, &frame, &options.bhv_name, community);
            return Ok(Exported {
                text: bhv,
                moos_fragment: Some(file),
            });
        }
        Format::QgcWpl => qgc::to_wpl(plan, &frame_of(plan, format)?),
        Format::QgcPlan => qgc::to_plan(plan, &frame_of(plan, format)?),
        Format::Geojson => geojson::to_geojson(plan, &frame_of(plan, format)?),
    };
    Ok(Exported {
        text,
        moos_fragment: None,
    })
}

/// `auvplan export PLAN --format F [-o FILE] [--depth-tolerance M]`: stdout by
/// default. MOOS with `-o alpha.bhv` writes the behaviours to alpha.bhv and the mission
/// file alpha.moos beside it; any other extension is refused.
pub fn export_command(
    plan_path: &Path,
    format: Format,
    out: Option<&Path>,
    depth_tolerance_m: f64,
) -> ExitCode {
    let fail = |e: ExportError| {
        eprintln!("error: {e}");
        ExitCode::from(e.exit_code)
    };
    let mut options = ExportOptions {
        depth_tolerance_m,
        ..ExportOptions::default()
    };
    if format == Format::Moos
        && let Some(path) = out
    {
        match moos_bhv_name(path) {
            Ok(name) => options.bhv_name = name,
            Err(e) => return fail(e),
        }
    }
    let exported = match read_plan(plan_path).and_then(|p| export_with(&p, format, &options)) {
        Ok(e) => e,
        Err(e) => return fail(e),
    };
    let write = |path: &Path, text: &str| {
        std::fs::write(path, text).map_err(|e| format!("{}: cannot write: {e}", path.display()))
    };
    let res = match out {
        None => {
            // A closed pipe (`| head`) is not an error worth a panic.
            let _ = std::io::stdout().lock().write_all(exported.text.as_bytes());
            Ok(())
        }
        Some(path) => write(path, &exported.text).and_then(|()| match &exported.moos_fragment {
            Some(file) => {
                let side = moos_fragment_path(path);
                write(&side, file)
                    .map(|()| eprintln!("wrote {} and {}", path.display(), side.display()))
            }
            None => Ok(()),
        }),
    };
    match res {
        Ok(()) => ExitCode::SUCCESS,
        Err(m) => {
            eprintln!("error: {m}");
            ExitCode::from(2)
        }
    }
}

/// The behaviour file's name for `-o FILE` with `--format moos`: FILE must end in
/// `.bhv`, as MOOS-IvP missions name them.
pub fn moos_bhv_name(out: &Path) -> Result<String, ExportError> {
    let name = out.file_name().and_then(|n| n.to_str()).unwrap_or("");
    let stem = out.file_stem().and_then(|n| n.to_str()).unwrap_or("");
    if out.extension().is_some_and(|e| e == "bhv") && !stem.is_empty() {
        return Ok(name.to_string());
    }
    Err(ExportError::bad_input(format!(
        "-o {}: --format moos writes a MOOS-IvP behaviour file, which must end in `.bhv`: \
         `-o alpha.bhv` writes the behaviours to alpha.bhv and, beside it, alpha.moos (the \
         origin and a pHelmIvP block with `behaviors = alpha.bhv`)",
        out.display()
    )))
}

/// Where `-o alpha.bhv` puts the MOOS mission file: alpha.moos beside it.
pub fn moos_fragment_path(out: &Path) -> PathBuf {
    out.with_extension("moos")
}

fn frame_of(plan: &PlanFile, format: Format) -> Result<LocalFrame, ExportError> {
    let o = plan.origin.ok_or_else(|| {
        ExportError::bad_input(format!(
            "--format {} is geographic and needs the mission's `origin` {{lat, lon}}, which \
             this plan.json does not have: add `origin = {{ lat = .., lon = .. }}` to [world] \
             and plan again",
            format.name()
        ))
    })?;
    Ok(LocalFrame::new(&Origin {
        lat: o.lat,
        lon: o.lon,
    }))
}

/// Capture radius of an ordinary leg, m: the leg is done within it.
pub const CAPTURE_RADIUS_M: f64 = 5.0;
/// How far past an area visit's deepest-inside state its target may move along the
/// planned heading, m (the vehicle carries on that way; it cannot stop dead).
pub const AREA_LOOKAHEAD_M: f64 = 10.0;

/// One leg of the exported route: its end point, depth, commanded speed and capture
/// radius.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Leg {
    pub x: f64,
    pub y: f64,
    pub depth: f64,
    pub speed: f64,
    pub capture_radius: f64,
    /// The area this leg's end visits, for area targets.
    pub area: Option<usize>,
    /// The plan state the leg's end was placed on (the state it moves ahead of, for
    /// an area target).
    pub state_index: usize,
    /// A dwell's station: the time to hold there, s (0 for a plain point).
    pub hold_s: f64,
    /// A dwell's loiter radius about the point, m (the plan's own circle).
    pub loiter_radius_m: f64,
}

/// The legs of the plan, from the first state on: every waypoint of plan.json (the
/// last state when it lists none), plus one target per area visit.
///
/// Why area targets: the plan's states graze areas (a corner clipped for a few
/// seconds; the plan ends at the first state inside the last area, often centimetres
/// past its face), and a vehicle that counts a waypoint done within its capture radius
/// would turn away, or stop, before entering. So for every run of states labelled with
/// an area, the state deepest inside the area's (x, y) footprint is moved along its
/// heading by up to [`AREA_LOOKAHEAD_M`] to where it is deepest inside, and that point
/// is a target whose capture radius is smaller than its margin to the area's faces.
///
/// Speeds: the mean helm speed over the leg, else the mean state speed.
pub fn legs(plan: &PlanFile) -> Vec<Leg> {
    let states = &plan.states;
    let mean = |v: &mut dyn Iterator<Item = f64>| {
        let (s, n) = v.fold((0.0, 0usize), |(s, n), x| (s + x, n + 1));
        (n > 0).then(|| s / n as f64)
    };
    let overall = mean(&mut plan.helm.iter().map(|h| h.speed).filter(|&s| s > 0.0))
        .or_else(|| mean(&mut states.iter().map(|s| s.speed).filter(|&s| s > 0.0)))
        .unwrap_or(1.0);

    // (state index, leg) for the waypoints, found on the states in order.
    let mut targets: Vec<(usize, Leg)> = Vec::new();
    let mut k = 0usize;
    let wps: Vec<Waypoint> = if plan.waypoints.is_empty() {
        states
            .last()
            .map(|s| Waypoint {
                x: s.x,
                y: s.y,
                depth: s.depth,
            })
            .into_iter()
            .collect()
    } else {
        plan.waypoints.clone()
    };
    for w in &wps {
        let hit = states[k..]
            .iter()
            .position(|s| (s.x - w.x).hypot(s.y - w.y) < 1e-3)
            .map_or(states.len().saturating_sub(1).max(k), |p| p + k);
        k = hit;
        targets.push((
            hit,
            Leg {
                x: w.x,
                y: w.y,
                depth: w.depth,
                speed: overall,
                capture_radius: CAPTURE_RADIUS_M,
                area: None,
                state_index: hit,
                hold_s: 0.0,
                loiter_radius_m: 0.0,
            },
        ));
    }

    // One target per area visit (a run of states whose label holds the area).
    for (ai, area) in plan.areas.iter().enumerate() {
        let inside = |s: &PlanState| s.label.iter().any(|l| l == &area.name);
        let footprint = area.polygon.as_ref().and_then(|p| {
            let xy: Vec<[f32; 2]> = p.iter().map(|v| [v[0] as f32, v[1] as f32]).collect();
            auvplan_core::world::Polygon::new(&xy).ok()
        });
        // How far inside the footprint (x, y) is (negative outside).
        let margin = |x: f64, y: f64| match &footprint {
            Some(f) => -f64::from(f.signed_distance_m(x as f32, y as f32)),
            None => (x - area.min[0])
                .min(area.max[0] - x)
                .min(y - area.min[1])
                .min(area.max[1] - y),
        };
        let mut i = 0;
        while i < states.len() {
            if !inside(&states[i]) {
                i += 1;
                continue;
            }
            let run_end = (i..states.len())
                .find(|&j| !inside(&states[j]))
                .unwrap_or(states.len());
            let best = (i..run_end)
                .max_by(|&a, &b| {
                    margin(states[a].x, states[a].y).total_cmp(&margin(states[b].x, states[b].y))
                })
                .unwrap_or(i);
            let s = &states[best];
            let (sin_h, cos_h) = s.heading.to_radians().sin_cos();
            let (mut px, mut py, mut m) = (s.x, s.y, margin(s.x, s.y));
            for step in 1..=(AREA_LOOKAHEAD_M as usize) {
                let (qx, qy) = (s.x + step as f64 * sin_h, s.y + step as f64 * cos_h);
                let mq = margin(qx, qy);
                if mq > m {
                    (px, py, m) = (qx, qy, mq);
                }
            }
            targets.push((
                best,
                Leg {
                    x: px,
                    y: py,
                    depth: s.depth,
                    speed: overall,
                    capture_radius: (0.5 * m).clamp(0.5, CAPTURE_RADIUS_M),
                    area: Some(ai),
                    state_index: best,
                    hold_s: 0.0,
                    loiter_radius_m: 0.0,
                },
            ));
            i = run_end;
        }
    }
    // In plan order; an area target goes after a waypoint at the same state. A
    // waypoint that the path reaches before it gets as far as an area target's
    // look-ahead point would send the vehicle back: dropped.
    targets.sort_by_key(|(i, l)| (*i, l.area.is_some()));
    let mut arc = Vec::with_capacity(states.len());
    let mut acc = 0.0;
    for (i, s) in states.iter().enumerate() {
        if i > 0 {
            acc += (s.x - states[i - 1].x).hypot(s.y - states[i - 1].y);
        }
        arc.push(acc);
    }
    let mut kept: Vec<(usize, Leg)> = Vec::with_capacity(targets.len());
    for (idx, leg) in targets {
        let shadowed = leg.area.is_none()
            && idx + 1 < states.len()
            && kept
                .iter()
                .rev()
                .find(|(_, l)| l.area.is_some())
                .is_some_and(|&(ai, al)| {
                    let ahead = (al.x - states[ai].x).hypot(al.y - states[ai].y);
                    idx > ai && arc[idx] - arc[ai] < ahead
                });
        if !shadowed {
            kept.push((idx, leg));
        }
    }
    let targets = with_dwell_stations(plan, kept);

    // Speeds per leg, over the states since the previous target.
    let mut out = Vec::with_capacity(targets.len());
    let mut from = 0usize;
    for (idx, mut leg) in targets {
        let (t0, t1) = (states[from].t, states[idx].t);
        leg.speed = mean(
            &mut plan
                .helm
                .iter()
                .filter(|p| p.t >= t0 - 1e-9 && p.t < t1)
                .map(|p| p.speed)
                .filter(|&s| s > 0.0),
        )
        .or_else(|| {
            mean(
                &mut states[from..=idx]
                    .iter()
                    .map(|s| s.speed)
                    .filter(|&s| s > 0.0),
            )
        })
        .unwrap_or(overall);
        from = idx;
        out.push(leg);
    }
    out
}

/// Each dwell's loiter as one station: the targets on the states of a stay in a dwell
/// area (from the first state inside its footprint to the state its dwell completes,
/// the one its label holds) are replaced by one point at the area's loiter site, held
/// for the dwell time, with the loiter circle's radius as the plan flew it. A helm
/// then flies the dwell as a loiter (MOOS `BHV_Loiter`, a QGC hold), not as the
/// plan's corner points.
fn with_dwell_stations(plan: &PlanFile, mut targets: Vec<(usize, Leg)>) -> Vec<(usize, Leg)> {
    let states = &plan.states;
    for (ai, area) in plan.areas.iter().enumerate() {
        let Some(dwell_s) = area.dwell_s.filter(|d| *d > 0.0) else {
            continue;
        };
        let shape = area_box(area);
        let (site, _) = shape.dwell_site();
        let inside = |s: &PlanState| shape.footprint_contains_inset(s.x as f32, s.y as f32, 0.0);
        for (e, s) in states.iter().enumerate() {
            if !s.label.iter().any(|l| l == &area.name) {
                continue;
            }
            let s0 = (0..=e)
                .rev()
                .take_while(|&i| inside(&states[i]))
                .last()
                .unwrap_or(e);
            let stay = &states[s0..=e];
            let mut r: Vec<f64> = stay
                .iter()
                .map(|q| (q.x - f64::from(site[0])).hypot(q.y - f64::from(site[1])))
                .collect();
            r.sort_by(f64::total_cmp);
            let radius = r.get(r.len() / 2).copied().unwrap_or(0.0);
            targets.retain(|(i, _)| *i < s0 || *i > e);
            let at = targets.partition_point(|(i, _)| *i < s0);
            targets.insert(
                at,
                (
                    s0,
                    Leg {
                        x: f64::from(site[0]),
                        y: f64::from(site[1]),
                        depth: s.depth,
                        speed: s.speed,
                        capture_radius: CAPTURE_RADIUS_M,
                        area: Some(ai),
                        state_index: s0,
                        hold_s: dwell_s,
                        loiter_radius_m: radius,
                    },
                ),
            );
        }
    }
    targets
}

/// A plan.json area as the core's area (its box, and its polygon when it has one).
fn area_box(a: &PlanArea) -> auvplan_core::world::AreaBox {
    let f = |v: [f64; 3]| [v[0] as f32, v[1] as f32, v[2] as f32];
    let polygon = a.polygon.as_ref().and_then(|p| {
        let xy: Vec<[f32; 2]> = p.iter().map(|v| [v[0] as f32, v[1] as f32]).collect();
        auvplan_core::world::Polygon::new(&xy).ok()
    });
    match polygon {
        Some(p) => auvplan_core::world::AreaBox::polygon(p, [a.min[2] as f32, a.max[2] as f32]),
        None => auvplan_core::world::AreaBox::new(f(a.min), f(a.max)),
    }
}

/// Degrees rounded to 1e-8 (about a millimetre), as text.
pub(crate) fn deg8(v: f64) -> f64 {
    (v * 1e8).round() / 1e8
}
