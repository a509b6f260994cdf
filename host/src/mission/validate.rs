//! Checking a parsed mission: every problem, by field path, not only the first.
//!
//! The geometric checks (start depth against the seafloor, areas the altitude band can
//! reach, currents the vehicle can stem) need the seafloor and currents: they go through
//! [`WorldQuery`], which the built world implements through the core's `World`: the
//! band depths and obstacle distances are the core's own (one model everywhere).

use auvplan_core::vehicle::VehicleParams;
use auvplan_core::world::Obstacle;

use super::load::{MissionFile, Problem};
use crate::schema::{CurrentsSpec, Mission, ObstacleSpec, SeafloorSpec, VehicleSpec, WorldSpec};

/// What validation and plots need to know of a built world (host units, f64).
pub trait WorldQuery {
    /// Seafloor depth (m, positive down) at (x, y).
    fn seafloor_depth_m(&self, x: f64, y: f64) -> f64;
    /// Current [east, north] (m/s) at (x, y, depth) and time `t_s` from mission start.
    fn current_mps(&self, x: f64, y: f64, depth: f64, t_s: f64) -> [f64; 2];
    /// Fastest current anywhere in the tabulated field, m/s.
    fn max_current_mps(&self) -> f64;
    /// Vehicle depths `[shallowest, deepest]` the altitude band of `params` allows at
    /// (x, y), clamped to the workspace (`shallowest > deepest`: none), as the core's
    /// `World::band_depth_range_m` computes them.
    fn band_depth_range_m(&self, params: &VehicleParams, x: f64, y: f64) -> [f64; 2];
}

/// The LTL operator keywords an area name must not be.
pub const LTL_KEYWORDS: [&str; 10] = ["true", "false", "X", "F", "G", "U", "R", "W", "M", "WX"];

/// Most areas a mission may name (a label is a 64-bit set).
pub const MAX_AREAS: usize = 64;

/// Added to every seafloor-kind's optional uncertainty.
pub fn seafloor_uncertainty_m(s: &SeafloorSpec) -> f64 {
    match s {
        SeafloorSpec::Flat { uncertainty, .. }
        | SeafloorSpec::Peaks { uncertainty, .. }
        | SeafloorSpec::Gebco { uncertainty, .. }
        | SeafloorSpec::EsriAscii { uncertainty, .. }
        | SeafloorSpec::Geotiff { uncertainty, .. } => *uncertainty,
    }
}

/// `[a-z_][a-z0-9_]*` and not an LTL keyword.
pub fn is_valid_area_name(name: &str) -> bool {
    let mut chars = name.chars();
    let first_ok = chars
        .next()
        .is_some_and(|c| c.is_ascii_lowercase() || c == '_');
    first_ok
        && chars.all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '_')
        && !LTL_KEYWORDS.contains(&name)
}

/// Footprint samples per side for the reachability check: about every 2 m, at least
/// the corners and centre, at most 64 x 64.
fn footprint_samples(min: f64, max: f64) -> impl Iterator<Item = f64> {
    let n = (((max - min) / 2.0).ceil() as usize).clamp(2, 63);
    (0..=n).map(move |i| min + (max - min) * i as f64 / n as f64)
}

/// Whether (x, y) is inside the closed outline (even-odd rule).
fn in_outline(outline: &[[f64; 2]], x: f64, y: f64) -> bool {
    let mut inside = false;
    let n = outline.len();
    for i in 0..n {
        let ([xi, yi], [xj, yj]) = (outline[i], outline[(i + n - 1) % n]);
        if (yi > y) != (yj > y) && x < xi + (y - yi) * (xj - xi) / (yj - yi) {
            inside = !inside;
        }
    }
    inside
}

/// The footprint's sample points: the box's grid, or for a polygon (`outline`) the
/// grid points inside it and its vertices (a thin polygon may hold no grid point).
fn footprint_points(min: [f64; 3], max: [f64; 3], outline: Option<&[[f64; 2]]>) -> Vec<[f64; 2]> {
    let grid = footprint_samples(min[0], max[0])
        .flat_map(|x| footprint_samples(min[1], max[1]).map(move |y| [x, y]));
    match outline {
        None => grid.collect(),
        Some(o) => grid
            .filter(|p| in_outline(o, p[0], p[1]))
            .chain(o.iter().copied())
            .collect(),
    }
}

/// Seafloor depth range over an area's footprint (its box, or its polygon `outline`)
/// and whether any band depth there meets the area's depth range.
pub fn area_reach(
    world: &dyn WorldQuery,
    params: &VehicleParams,
    min: [f64; 3],
    max: [f64; 3],
    outline: Option<&[[f64; 2]]>,
) -> (bool, [f64; 2]) {
    let mut reach = false;
    let mut sf_range = [f64::INFINITY, f64::NEG_INFINITY];
    for [x, y] in footprint_points(min, max, outline) {
        let sf = world.seafloor_depth_m(x, y);
        sf_range = [sf_range[0].min(sf), sf_range[1].max(sf)];
        let [lo, hi] = world.band_depth_range_m(params, x, y);
        reach |= lo <= hi && lo <= max[2] && hi >= min[2];
    }
    (reach, sf_range)
}

/// Whether an area with its own band (`altitude` when `is_altitude`, else
/// `depth_band`) is reachable: somewhere in its footprint, its band's depths, its box's
/// depths and the depths allowed there (the hull of the global band and the area's)
/// share a depth.
pub fn own_band_reach(
    world: &dyn WorldQuery,
    params: &VehicleParams,
    min: [f64; 3],
    max: [f64; 3],
    outline: Option<&[[f64; 2]]>,
    is_altitude: bool,
    band: [f64; 2],
) -> bool {
    footprint_points(min, max, outline)
        .into_iter()
        .any(|[x, y]| {
            let [lo, hi] = world.band_depth_range_m(params, x, y);
            let [olo, ohi] = if is_altitude {
                let sf = world.seafloor_depth_m(x, y);
                [sf - band[1], sf - band[0]]
            } else {
                band
            };
            lo.max(olo).max(min[2]) <= hi.min(ohi).min(max[2])
        })
}

/// The core's obstacle for a spec (f32, as the tables carry it).
pub fn core_obstacle(o: &ObstacleSpec) -> Obstacle {
    let p = |v: [f64; 3]| v.map(|c| c as f32);
    match o {
        ObstacleSpec::Sphere { center, radius } => Obstacle::Sphere {
            center_m: p(*center),
            radius_m: *radius as f32,
        },
        ObstacleSpec::Box { min, max } => Obstacle::Box {
            min_m: p(*min),
            max_m: p(*max),
        },
        ObstacleSpec::Prism { polygon, depth } => {
            let xy: Vec<[f32; 2]> = polygon.iter().map(|v| [v[0] as f32, v[1] as f32]).collect();
            match auvplan_core::world::Polygon::new(&xy) {
                Ok(f) => Obstacle::prism(f, [depth[0] as f32, depth[1] as f32]),
                // The validator reports the outline; until then, its bounding box.
                Err(_) => {
                    let (min, max) = obstacle_bounds(o);
                    Obstacle::Box {
                        min_m: p(min),
                        max_m: p(max),
                    }
                }
            }
        }
    }
}

/// Distance from point `p` to obstacle `o` (negative or zero inside): the core's
/// `Obstacle::signed_distance_m`.
pub fn obstacle_distance_m(o: &ObstacleSpec, p: [f64; 3]) -> f64 {
    f64::from(core_obstacle(o).signed_distance_m(p.map(|c| c as f32)))
}

/// Axis-aligned bounding box of an obstacle.
pub fn obstacle_bounds(o: &ObstacleSpec) -> ([f64; 3], [f64; 3]) {
    match o {
        ObstacleSpec::Sphere { center, radius } => (
            [center[0] - radius, center[1] - radius, center[2] - radius],
            [center[0] + radius, center[1] + radius, center[2] + radius],
        ),
        ObstacleSpec::Box { min, max } => (*min, *max),
        ObstacleSpec::Prism { polygon, depth } => {
            let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
            for v in polygon {
                lo = [lo[0].min(v[0]), lo[1].min(v[1])];
                hi = [hi[0].max(v[0]), hi[1].max(v[1])];
            }
            ([lo[0], lo[1], depth[0]], [hi[0], hi[1], depth[1]])
        }
    }
}

struct Report<'f> {
    file: &'f MissionFile,
    problems: Vec<Problem>,
}

impl Report<'_> {
    fn add(&mut self, field: &str, message: impl Into<String>) {
        self.problems.push(self.file.problem(field, message));
    }

    fn finite(&mut self, field: &str, v: f64) -> bool {
        if !v.is_finite() {
            self.add(field, format!("expected a finite number, found {v}"));
        }
        v.is_finite()
    }

    fn positive(&mut self, field: &str, v: f64) {
        if self.finite(field, v) && v <= 0.0 {
            self.add(field, format!("expected a positive number, found {v}"));
        }
    }

    fn non_negative(&mut self, field: &str, v: f64) {
        if self.finite(field, v) && v < 0.0 {
            self.add(field, format!("expected zero or more, found {v}"));
        }
    }

    fn ordered(&mut self, field: &str, v: [f64; 2], what: &str) -> bool {
        let ok =
            self.finite(&format!("{field}[0]"), v[0]) & self.finite(&format!("{field}[1]"), v[1]);
        if ok && v[0] >= v[1] {
            self.add(
                field,
                format!(
                    "expected [{what}] with the first below the second, found [{}, {}]",
                    v[0], v[1]
                ),
            );
            return false;
        }
        ok
    }
}

fn fmt3(p: [f64; 3]) -> String {
    format!("[{}, {}, {}]", p[0], p[1], p[2])
}

/// Every problem found in the mission file alone (no seafloor or currents needed).
pub fn validate(file: &MissionFile) -> Vec<Problem> {
    let mut r = Report {
        file,
        problems: Vec::new(),
    };
    let m: &Mission = &file.mission;
    if m.name.trim().is_empty() {
        r.add("name", "expected a non-empty mission name");
    }
    if m.spec.trim().is_empty() {
        r.add("spec", "expected an LTL formula over the area names");
    }
    check_areas_names(&mut r, m);
    let ws_ok = m.world.as_ref().map(|w| check_world(&mut r, w, file));
    if let Some(v) = &m.vehicle {
        check_vehicle(&mut r, v);
    }
    check_planner(&mut r, m);
    match (&m.world, ws_ok) {
        (Some(w), Some(true)) => {
            check_areas_in_world(&mut r, m, w);
            if let Some(v) = &m.vehicle {
                check_start(&mut r, w, v);
            }
        }
        (None, _) if m.vehicle.is_some() => {
            r.add("vehicle", "a vehicle needs a [world] to move in")
        }
        _ => {}
    }
    r.problems
}

/// The checks that need the seafloor and currents: start depth, areas the band can
/// reach, currents the vehicle can stem. Run on a mission that passed [`validate`].
pub fn validate_world(file: &MissionFile, q: &dyn WorldQuery) -> Vec<Problem> {
    let mut r = Report {
        file,
        problems: Vec::new(),
    };
    let m: &Mission = &file.mission;
    let (Some(w), Some(v)) = (&m.world, &m.vehicle) else {
        return r.problems;
    };
    // The vehicle section's own numbers; a `[vehicle]` the builder refuses is reported
    // when the tables are built, and the band means nothing without it.
    if let Ok(params) = crate::world::vehicle_params(v) {
        check_start_depth(&mut r, w, v, &params, q);
        check_reach(&mut r, m, w, v, &params, q);
    }
    check_deadlines(&mut r, m, v, q);
    let max_c = q.max_current_mps();
    if max_c.is_finite() && v.max_speed.is_finite() && max_c >= v.max_speed {
        let field = match w.currents {
            CurrentsSpec::Gyres { .. } => "world.currents.max_speed",
            CurrentsSpec::Uniform { .. } => "world.currents.velocity",
            _ => "world.currents",
        };
        r.add(
            field,
            format!(
                "the current reaches {max_c:.3} m/s, at or above the vehicle's max_speed {} m/s, \
                 so the vehicle cannot stem it; expected currents below vehicle.max_speed",
                v.max_speed
            ),
        );
    }
    r.problems
}

fn check_areas_names(r: &mut Report<'_>, m: &Mission) {
    if m.areas.len() > MAX_AREAS {
        r.add(
            "areas",
            format!(
                "expected at most {MAX_AREAS} areas, found {}",
                m.areas.len()
            ),
        );
    }
    for (name, a) in &m.areas {
        let field = format!("areas.{name}");
        if !is_valid_area_name(name) {
            let why = if LTL_KEYWORDS.contains(&name.as_str()) {
                "is an LTL keyword".to_string()
            } else {
                "is not of the form [a-z_][a-z0-9_]*".to_string()
            };
            r.add(
                &field,
                format!("area name `{name}` {why}; expected a lower-case identifier that is not one of {LTL_KEYWORDS:?}"),
            );
        }
        if let Some(outline) = &a.polygon {
            check_outline(r, &format!("{field}.polygon"), outline);
            check_depth_range(r, &format!("{field}.depth"), [a.min[2], a.max[2]]);
            check_area_band(r, &field, a.depth_band, a.altitude);
            if let Some(by) = a.by {
                r.non_negative(&format!("{field}.by"), by);
            }
            check_dwell(r, &field, a.dwell);
            check_survey(r, &field, a);
            continue;
        }
        for (i, axis) in ["x", "y", "depth"].iter().enumerate() {
            let (lo, hi) = (a.min[i], a.max[i]);
            if r.finite(&format!("{field}.min[{i}]"), lo)
                & r.finite(&format!("{field}.max[{i}]"), hi)
                && lo >= hi
            {
                r.add(
                    &format!("{field}.max[{i}]"),
                    format!(
                        "expected the area's max {axis} above its min, found min {lo} and max {hi}"
                    ),
                );
            }
        }
        check_area_band(r, &field, a.depth_band, a.altitude);
        if let Some(by) = a.by {
            r.non_negative(&format!("{field}.by"), by);
        }
        check_dwell(r, &field, a.dwell);
        check_survey(r, &field, a);
    }
}

/// A survey: a positive spacing, a finite heading, no dwell beside it, and a pattern
/// within the core's lane capacity.
fn check_survey(r: &mut Report<'_>, field: &str, a: &crate::schema::AreaSpec) {
    let Some(s) = a.survey else { return };
    if a.dwell.is_some() {
        r.add(
            &format!("{field}.survey"),
            "an area has one task: a `dwell` or a `survey`, not both".to_string(),
        );
    }
    let spacing_field = format!("{field}.survey.spacing");
    let max = f64::from(auvplan_core::world::MAX_SURVEY_SPACING_M);
    if !(r.finite(&spacing_field, s.spacing) && s.spacing > 0.0 && s.spacing <= max) {
        if s.spacing.is_finite() {
            r.add(
                &spacing_field,
                format!(
                    "expected a lane spacing above 0 and at most {max} m, found {}",
                    s.spacing
                ),
            );
        }
        return;
    }
    if let Some(h) = s.heading {
        r.finite(&format!("{field}.survey.heading"), h);
    }
    if let Err(e) = crate::world::survey_heading_rad(a) {
        r.add(&spacing_field, e);
    }
}

/// A dwell time: positive and at most the core's `MAX_DWELL_S`.
fn check_dwell(r: &mut Report<'_>, field: &str, dwell: Option<f64>) {
    let Some(d) = dwell else { return };
    let field = format!("{field}.dwell");
    let max = f64::from(auvplan_core::world::MAX_DWELL_S);
    if r.finite(&field, d) && !(d > 0.0 && d <= max) {
        r.add(
            &field,
            format!("expected a dwell time above 0 and at most {max} s, found {d}"),
        );
    }
}

/// A polygon outline: finite, simple, within the core's vertex capacity.
fn check_outline(r: &mut Report<'_>, field: &str, outline: &[[f64; 2]]) {
    let mut finite = true;
    for (k, v) in outline.iter().enumerate() {
        finite &= r.finite(&format!("{field}[{k}][0]"), v[0]);
        finite &= r.finite(&format!("{field}[{k}][1]"), v[1]);
    }
    if !finite {
        return;
    }
    let xy: Vec<[f32; 2]> = outline.iter().map(|v| [v[0] as f32, v[1] as f32]).collect();
    if let Err(e) = auvplan_core::world::Polygon::new(&xy) {
        r.add(
            field,
            format!("{e}; expected [[x, y], ...] m around a simple outline"),
        );
    }
}

/// A `[min, max]` depth range, m, with `min < max`.
fn check_depth_range(r: &mut Report<'_>, field: &str, d: [f64; 2]) {
    if r.finite(&format!("{field}[0]"), d[0]) & r.finite(&format!("{field}[1]"), d[1])
        && d[0] >= d[1]
    {
        r.add(
            field,
            format!(
                "expected [min, max] depth in m with min < max, found [{}, {}]",
                d[0], d[1]
            ),
        );
    }
}

/// An area's own band: `depth_band` or `altitude`, not both, each `[lo, hi]` m with
/// `0 <= lo <= hi`.
fn check_area_band(
    r: &mut Report<'_>,
    field: &str,
    depth_band: Option<[f64; 2]>,
    altitude: Option<[f64; 2]>,
) {
    if depth_band.is_some() && altitude.is_some() {
        r.add(
            field,
            "expected either `depth_band` (m below the surface) or `altitude` (m above the \
             seafloor) for this area, not both",
        );
        return;
    }
    for (key, what, band) in [
        ("depth_band", "depths below the surface", depth_band),
        ("altitude", "altitudes above the seafloor", altitude),
    ] {
        let Some([lo, hi]) = band else { continue };
        let k = format!("{field}.{key}");
        let ok = r.finite(&format!("{k}[0]"), lo) & r.finite(&format!("{k}[1]"), hi);
        if !ok {
            continue;
        }
        if lo < 0.0 || lo > hi {
            r.add(
                &k,
                format!("expected [min, max] {what} in m with 0 <= min <= max, found [{lo}, {hi}]"),
            );
        }
    }
}

/// World extents and kinds; returns whether the extents are usable for further checks.
fn check_world(r: &mut Report<'_>, w: &WorldSpec, file: &MissionFile) -> bool {
    let mut ok = r.ordered("world.x", w.x, "west, east");
    ok &= r.ordered("world.y", w.y, "south, north");
    ok &= r.ordered("world.depth", w.depth, "shallowest, deepest");
    if w.depth[0] < 0.0 {
        r.add(
            "world.depth[0]",
            format!(
                "expected a depth of 0 (the surface) or more, found {}",
                w.depth[0]
            ),
        );
    }
    if let Some(t) = &w.start_time {
        let full = t
            .parse::<toml::value::Datetime>()
            .is_ok_and(|d| d.date.is_some() && d.time.is_some() && d.offset.is_some());
        if !full {
            r.add(
                "world.start_time",
                format!(
                    "expected an RFC 3339 UTC time such as \"2026-12-14T06:00:00Z\", found {t:?}"
                ),
            );
        }
    }
    if let Some(o) = &w.origin {
        if !(-90.0..=90.0).contains(&o.lat) {
            r.add(
                "world.origin.lat",
                format!("expected a latitude in [-90, 90], found {}", o.lat),
            );
        }
        if !(-180.0..=360.0).contains(&o.lon) {
            r.add(
                "world.origin.lon",
                format!("expected a longitude in [-180, 180], found {}", o.lon),
            );
        }
    }
    let unc = seafloor_uncertainty_m(&w.seafloor);
    r.non_negative("world.seafloor.uncertainty", unc);
    match &w.seafloor {
        SeafloorSpec::Flat { mean_depth, .. } | SeafloorSpec::Peaks { mean_depth, .. } => {
            if r.finite("world.seafloor.mean_depth", *mean_depth)
                && !(w.depth[0] < *mean_depth && *mean_depth <= w.depth[1])
            {
                r.add(
                    "world.seafloor.mean_depth",
                    format!(
                        "expected a depth inside world.depth ({}, {}], found {mean_depth}",
                        w.depth[0], w.depth[1]
                    ),
                );
            }
        }
        SeafloorSpec::Gebco { file: f, .. }
        | SeafloorSpec::EsriAscii { file: f, .. }
        | SeafloorSpec::Geotiff { file: f, .. } => {
            let p = file.base_dir().join(f);
            if !p.is_file() {
                r.add(
                    "world.seafloor.file",
                    format!("no such file: {}", p.display()),
                );
            }
            if matches!(
                w.seafloor,
                SeafloorSpec::Gebco { .. } | SeafloorSpec::Geotiff { .. }
            ) && w.origin.is_none()
            {
                r.add(
                    "world.origin",
                    "a geographic seafloor file needs world.origin = { lat, lon }",
                );
            }
        }
    }
    if let SeafloorSpec::Peaks {
        relief,
        features,
        resolution,
        ..
    } = &w.seafloor
    {
        r.non_negative("world.seafloor.relief", *relief);
        if *features == 0 {
            r.add("world.seafloor.features", "expected at least one feature");
        }
        if let Some(res) = resolution {
            r.positive("world.seafloor.resolution", *res);
        }
    }
    match &w.currents {
        CurrentsSpec::None => {}
        CurrentsSpec::Uniform { velocity } => {
            r.finite("world.currents.velocity[0]", velocity[0]);
            r.finite("world.currents.velocity[1]", velocity[1]);
        }
        CurrentsSpec::Gyres {
            max_speed,
            period_h,
            count,
            duration_h,
            ..
        } => {
            r.non_negative("world.currents.max_speed", *max_speed);
            r.positive("world.currents.period_h", *period_h);
            if *count == Some(0) {
                r.add("world.currents.count", "expected at least one gyre");
            }
            if let Some(d) = duration_h {
                r.positive("world.currents.duration_h", *d);
            }
        }
        CurrentsSpec::Hycom { file: f } => {
            let p = file.base_dir().join(f);
            if !p.is_file() {
                r.add(
                    "world.currents.file",
                    format!("no such file: {}", p.display()),
                );
            }
            if w.origin.is_none() {
                r.add(
                    "world.origin",
                    "HYCOM currents need world.origin = { lat, lon }",
                );
            }
        }
    }
    for (i, o) in w.obstacles.iter().enumerate() {
        let field = format!("world.obstacles[{i}]");
        match o {
            ObstacleSpec::Sphere { center, radius } => {
                for (k, c) in center.iter().enumerate() {
                    r.finite(&format!("{field}.center[{k}]"), *c);
                }
                r.positive(&format!("{field}.radius"), *radius);
            }
            ObstacleSpec::Box { min, max } => {
                for k in 0..3 {
                    if r.finite(&format!("{field}.min[{k}]"), min[k])
                        & r.finite(&format!("{field}.max[{k}]"), max[k])
                        && min[k] >= max[k]
                    {
                        r.add(
                            &format!("{field}.max[{k}]"),
                            format!(
                                "expected max above min on axis {k}, found min {} and max {}",
                                min[k], max[k]
                            ),
                        );
                    }
                }
            }
            ObstacleSpec::Prism { polygon, depth } => {
                check_outline(r, &format!("{field}.polygon"), polygon);
                check_depth_range(r, &format!("{field}.depth"), *depth);
            }
        }
        if ok {
            let (lo, hi) = obstacle_bounds(o);
            let ext = [w.x, w.y, w.depth];
            if (0..3).any(|k| hi[k] < ext[k][0] || lo[k] > ext[k][1]) {
                r.add(
                    &field,
                    format!(
                        "the obstacle lies entirely outside the workspace x {:?}, y {:?}, depth {:?}; expected it to overlap the workspace",
                        w.x, w.y, w.depth
                    ),
                );
            }
        }
    }
    ok
}

fn check_vehicle(r: &mut Report<'_>, v: &VehicleSpec) {
    if let Some(by) = v.recovery.as_ref().and_then(|rec| rec.by) {
        r.non_negative("vehicle.recovery.by", by);
    }
    r.positive("vehicle.max_speed", v.max_speed);
    r.positive("vehicle.cruise_speed", v.cruise_speed);
    if v.cruise_speed > v.max_speed {
        r.add(
            "vehicle.cruise_speed",
            format!(
                "expected cruise_speed <= max_speed ({}), found {}",
                v.max_speed, v.cruise_speed
            ),
        );
    }
    r.positive("vehicle.max_accel", v.max_accel);
    r.positive("vehicle.max_decel", v.max_decel);
    r.positive("vehicle.max_turn_rate", v.max_turn_rate);
    r.positive("vehicle.max_depth_rate", v.max_depth_rate);
    r.positive("vehicle.dt", v.dt);
    r.non_negative("vehicle.clearance", v.clearance);
    r.non_negative("vehicle.buoyancy_rate", v.buoyancy_rate);
    r.non_negative("vehicle.nav_gap_s", v.nav_gap_s);
    if r.finite("vehicle.min_control_speed", v.min_control_speed)
        && !(0.0..v.cruise_speed).contains(&v.min_control_speed)
    {
        r.add(
            "vehicle.min_control_speed",
            format!(
                "expected a speed in [0, cruise_speed = {}) (no depth control below it), found {}",
                v.cruise_speed, v.min_control_speed
            ),
        );
    }
    if let Some(e) = v.endurance {
        r.positive("vehicle.endurance", e);
    }
    if let Some(e) = v.energy_wh {
        r.positive("vehicle.energy_wh", e);
    }
    if r.finite("vehicle.reserve", v.reserve) && !(0.0..=0.99).contains(&v.reserve) {
        r.add(
            "vehicle.reserve",
            format!(
                "expected a fraction of energy_wh in [0, 0.99], found {}",
                v.reserve
            ),
        );
    }
    r.non_negative("vehicle.hotel_w", v.hotel_w);
    r.non_negative("vehicle.propulsion_w_at_cruise", v.propulsion_w_at_cruise);
    r.non_negative("vehicle.altitude[0]", v.altitude[0]);
    r.ordered("vehicle.altitude", v.altitude, "min altitude, max altitude");
    r.finite("vehicle.start.heading", v.start.heading);
    if r.finite("vehicle.start.speed", v.start.speed)
        && !(0.0..=v.max_speed).contains(&v.start.speed)
    {
        r.add(
            "vehicle.start.speed",
            format!(
                "expected a speed in [0, max_speed = {}], found {}",
                v.max_speed, v.start.speed
            ),
        );
    }
}

fn check_planner(r: &mut Report<'_>, m: &Mission) {
    let p = &m.planner;
    if p.samples == 0 {
        r.add("planner.samples", "expected at least one roadmap sample");
    }
    if p.neighbors == 0 {
        r.add(
            "planner.neighbors",
            "expected at least one neighbour per sample",
        );
    }
    if p.grid_cells == Some(0) {
        r.add("planner.grid_cells", "expected at least one cell per side");
    }
    r.positive("planner.time_limit", p.time_limit);
    if let Some(n) = p.lead_every {
        if !(1..=u32::from(u16::MAX)).contains(&n) {
            r.add(
                "planner.lead_every",
                format!("expected 1..={} iterations, found {n}", u16::MAX),
            );
        } else if p.guide != crate::schema::GuideKind::Lead {
            r.add(
                "planner.lead_every",
                "only the lead guide recomputes a lead; expected guide = \"lead\" with it",
            );
        }
    }
}

fn inside(p: [f64; 3], w: &WorldSpec) -> bool {
    (w.x[0]..=w.x[1]).contains(&p[0])
        && (w.y[0]..=w.y[1]).contains(&p[1])
        && (w.depth[0]..=w.depth[1]).contains(&p[2])
}

fn check_areas_in_world(r: &mut Report<'_>, m: &Mission, w: &WorldSpec) {
    for (name, a) in &m.areas {
        if !(inside(a.min, w) && inside(a.max, w)) {
            r.add(
                &format!("areas.{name}"),
                format!(
                    "the area min {} max {} is not inside the workspace x {:?}, y {:?}, depth {:?}",
                    fmt3(a.min),
                    fmt3(a.max),
                    w.x,
                    w.y,
                    w.depth
                ),
            );
        }
    }
}

fn check_start(r: &mut Report<'_>, w: &WorldSpec, v: &VehicleSpec) {
    let s = &v.start;
    let p = [s.x, s.y, s.depth];
    if !p.iter().all(|c| c.is_finite()) {
        r.add("vehicle.start", "expected finite x, y and depth");
        return;
    }
    if !inside(p, w) {
        r.add(
            "vehicle.start",
            format!(
                "the start {} is outside the workspace x {:?}, y {:?}, depth {:?}",
                fmt3(p),
                w.x,
                w.y,
                w.depth
            ),
        );
        return;
    }
    for (i, o) in w.obstacles.iter().enumerate() {
        let d = obstacle_distance_m(o, p);
        if d < v.clearance {
            r.add(
                "vehicle.start",
                format!(
                    "the start {} is {} world.obstacles[{i}] (distance {d:.1} m, clearance {} m); expected it clear of every obstacle by vehicle.clearance",
                    fmt3(p),
                    if d <= 0.0 { "inside" } else { "too close to" },
                    v.clearance
                ),
            );
        }
    }
    if let Some(rec) = &v.recovery
        && !(w.x[0]..=w.x[1]).contains(&rec.x) | !(w.y[0]..=w.y[1]).contains(&rec.y)
    {
        r.add(
            "vehicle.recovery",
            format!(
                "the recovery point ({}, {}) is outside the workspace",
                rec.x, rec.y
            ),
        );
    }
}

fn check_start_depth(
    r: &mut Report<'_>,
    w: &WorldSpec,
    v: &VehicleSpec,
    params: &VehicleParams,
    q: &dyn WorldQuery,
) {
    let s = &v.start;
    let sf = q.seafloor_depth_m(s.x, s.y);
    // The start lies inside the workspace (checked before), so the band's deepest
    // depth, clamped to the workspace, is below it exactly when the unclamped is.
    let [_, deepest] = q.band_depth_range_m(params, s.x, s.y);
    if s.depth > deepest {
        r.add(
            "vehicle.start.depth",
            format!(
                "the start depth {} m is deeper than the altitude band allows there: \
                     seafloor {sf:.1} m - altitude min {} m{} = {deepest:.1} m",
                s.depth,
                v.altitude[0],
                match seafloor_uncertainty_m(&w.seafloor) {
                    u if u > 0.0 => format!(" - uncertainty {u} m"),
                    _ => String::new(),
                }
            ),
        );
    }
}

fn check_reach(
    r: &mut Report<'_>,
    m: &Mission,
    w: &WorldSpec,
    v: &VehicleSpec,
    params: &VehicleParams,
    q: &dyn WorldQuery,
) {
    // A bad band is reported by check_vehicle; reach means nothing without one.
    if v.altitude[0].partial_cmp(&v.altitude[1]) != Some(std::cmp::Ordering::Less) {
        return;
    }
    let unc = seafloor_uncertainty_m(&w.seafloor);
    for (name, a) in &m.areas {
        if !(a.min.iter().chain(&a.max).all(|c| c.is_finite())) {
            continue;
        }
        if let Some((key, band)) = a
            .depth_band
            .map(|b| ("depth_band", b))
            .or(a.altitude.map(|b| ("altitude", b)))
        {
            let outline = a.polygon.as_deref();
            if !own_band_reach(q, params, a.min, a.max, outline, key == "altitude", band) {
                r.add(
                    &format!("areas.{name}.{key}"),
                    format!(
                        "no depth inside this area's own {key} [{}, {}] m reaches its box \
                         (depths {}..{} m) anywhere in its footprint; expected a band that \
                         meets the box's depths above the seafloor",
                        band[0], band[1], a.min[2], a.max[2]
                    ),
                );
            }
            continue;
        }
        let (reach, sf) = area_reach(q, params, a.min, a.max, a.polygon.as_deref());
        if !reach {
            r.add(
                &format!("areas.{name}"),
                format!(
                    "no depth inside the altitude band reaches this area: the seafloor under it is \
                     {:.1}..{:.1} m, so the band [{}, {}] m above it allows depths {:.1}..{:.1} m, \
                     but the area spans depths {}..{} m",
                    sf[0],
                    sf[1],
                    v.altitude[0],
                    v.altitude[1],
                    sf[0] - v.altitude[1],
                    sf[1] - v.altitude[0] - unc,
                    a.min[2],
                    a.max[2]
                ),
            );
        }
    }
}

/// The straight-line lower bound (s) on the time from the start to a point set at
/// most `dist_m` away: at max speed with the fastest current behind the vehicle.
pub fn deadline_bound_s(dist_m: f64, v: &VehicleSpec, max_current_mps: f64) -> f64 {
    dist_m / (v.max_speed + max_current_mps.max(0.0))
}

/// Horizontal distance (m) from (x, y) to a box's footprint (0 inside).
pub fn footprint_distance_m(x: f64, y: f64, min: [f64; 3], max: [f64; 3]) -> f64 {
    let dx = (min[0] - x).max(x - max[0]).max(0.0);
    let dy = (min[1] - y).max(y - max[1]).max(0.0);
    dx.hypot(dy)
}

/// Deadlines (`areas.<name>.by`, `vehicle.recovery.by`) no plan can meet: the start's
/// straight-line distance to the area's footprint (or the recovery point) at max speed
/// plus the fastest current takes longer than the deadline allows.
fn check_deadlines(r: &mut Report<'_>, m: &Mission, v: &VehicleSpec, q: &dyn WorldQuery) {
    let c = q.max_current_mps();
    if !(c.is_finite() && v.max_speed > 0.0) {
        return;
    }
    let (sx, sy) = (v.start.x, v.start.y);
    let late = |r: &mut Report<'_>, field: String, what: String, dist: f64, by: f64| {
        let bound = deadline_bound_s(dist, v, c);
        if bound > by {
            r.add(
                &field,
                format!(
                    "the deadline {by} s for {what} cannot be met: it is {dist:.1} m from the \
                     start in a straight line, at least {bound:.1} s at max_speed {} m/s plus \
                     the fastest current {c:.3} m/s; expected by >= {bound:.1}",
                    v.max_speed
                ),
            );
        }
    };
    for (name, a) in &m.areas {
        if let Some(by) = a.by
            && a.min.iter().chain(&a.max).all(|x| x.is_finite())
        {
            let d = footprint_distance_m(sx, sy, a.min, a.max);
            late(
                r,
                format!("areas.{name}.by"),
                format!("area `{name}`"),
                d,
                by,
            );
        }
    }
    if let Some(rec) = &v.recovery
        && let Some(by) = rec.by
    {
        let d = (rec.x - sx).hypot(rec.y - sy);
        late(
            r,
            "vehicle.recovery.by".into(),
            format!("the recovery point ({}, {})", rec.x, rec.y),
            d,
            by,
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A seafloor sloping down to the east: depth = 100 + x / 10, with `.0` m of
    /// seafloor uncertainty, over a workspace 0..250 m deep.
    struct Slope(f64);

    impl WorldQuery for Slope {
        fn seafloor_depth_m(&self, x: f64, _y: f64) -> f64 {
            100.0 + x / 10.0
        }
        fn current_mps(&self, _x: f64, _y: f64, _d: f64, _t: f64) -> [f64; 2] {
            [0.0, 0.0]
        }
        fn max_current_mps(&self) -> f64 {
            0.0
        }
        fn band_depth_range_m(&self, p: &VehicleParams, x: f64, y: f64) -> [f64; 2] {
            // The fake's band, for the sampling below; real worlds ask the core.
            let sf = self.seafloor_depth_m(x, y);
            [
                (sf - f64::from(p.altitude_max_m)).max(0.0),
                (sf - f64::from(p.altitude_min_m) - self.0).min(250.0),
            ]
        }
    }

    /// A vehicle holding 5..30 m above the seafloor.
    fn band_5_30() -> VehicleParams {
        let spec: VehicleSpec = toml::from_str(
            r#"start = { x = 0.0, y = 0.0, depth = 10.0, heading = 0.0, speed = 0.5 }
max_speed = 2.0
cruise_speed = 1.0
max_accel = 0.5
max_decel = 0.5
max_turn_rate = 28.65
max_depth_rate = 1.0
altitude = [5.0, 30.0]
clearance = 1.0
dt = 0.5
"#,
        )
        .unwrap();
        crate::world::vehicle_params(&spec).unwrap()
    }

    #[test]
    fn area_names() {
        for ok in ["a1", "_x", "reef_2", "wx", "f"] {
            assert!(is_valid_area_name(ok), "{ok}");
        }
        for bad in ["", "1a", "A", "reef-2", "F", "WX", "true", "U", "a b", "é"] {
            assert!(!is_valid_area_name(bad), "{bad}");
        }
    }

    #[test]
    fn reach_needs_one_footprint_point_only() {
        // Footprint x 0..100: seafloor 100..110, band depths 70..105.
        let v = band_5_30();
        let (reach, sf) = area_reach(
            &Slope(0.0),
            &v,
            [0.0, 0.0, 104.0],
            [100.0, 10.0, 120.0],
            None,
        );
        assert!(reach);
        assert_eq!(sf, [100.0, 110.0]);
        // Only the east edge reaches 104.5; with 1 m uncertainty nothing does.
        let (reach, _) = area_reach(
            &Slope(1.0),
            &v,
            [0.0, 0.0, 104.5],
            [100.0, 10.0, 120.0],
            None,
        );
        assert!(!reach);
        let (reach, _) = area_reach(&Slope(0.0), &v, [0.0, 0.0, 0.0], [100.0, 10.0, 60.0], None);
        assert!(!reach, "too shallow everywhere");
    }

    /// Seafloor 100 + (x + y) / 10 m, band as [`Slope`]'s.
    struct Ridge;

    impl WorldQuery for Ridge {
        fn seafloor_depth_m(&self, x: f64, y: f64) -> f64 {
            100.0 + (x + y) / 10.0
        }
        fn current_mps(&self, _x: f64, _y: f64, _d: f64, _t: f64) -> [f64; 2] {
            [0.0, 0.0]
        }
        fn max_current_mps(&self) -> f64 {
            0.0
        }
        fn band_depth_range_m(&self, p: &VehicleParams, x: f64, y: f64) -> [f64; 2] {
            let sf = self.seafloor_depth_m(x, y);
            [
                sf - f64::from(p.altitude_max_m),
                sf - f64::from(p.altitude_min_m),
            ]
        }
    }

    #[test]
    fn a_polygon_is_reached_inside_its_outline_not_its_bounding_box() {
        // The triangle's deepest band depth is 105 m (on its hypotenuse, x + y = 100);
        // its box's far corner (100, 100) would allow 115 m.
        let v = band_5_30();
        let tri = [[0.0, 0.0], [100.0, 0.0], [0.0, 100.0]];
        let (min, max) = ([0.0, 0.0, 108.0], [100.0, 100.0, 120.0]);
        assert!(area_reach(&Ridge, &v, min, max, None).0);
        let (reach, sf) = area_reach(&Ridge, &v, min, max, Some(&tri));
        assert!(!reach);
        assert!((sf[1] - 110.0).abs() < 1e-9, "{sf:?}");
        assert!(area_reach(&Ridge, &v, [0.0, 0.0, 104.0], max, Some(&tri)).0);
        assert!(!own_band_reach(
            &Ridge,
            &v,
            min,
            max,
            Some(&tri),
            false,
            [0.0, 250.0]
        ));
        assert!(own_band_reach(
            &Ridge,
            &v,
            min,
            max,
            None,
            false,
            [0.0, 250.0]
        ));
        // A sliver holding no grid point still reaches through its vertices.
        let sliver = [[0.0, 0.0], [100.0, 0.5], [100.0, 0.6]];
        assert!(
            area_reach(
                &Ridge,
                &v,
                [0.0, 0.0, 104.0],
                [100.0, 0.6, 120.0],
                Some(&sliver)
            )
            .0
        );
    }

    #[test]
    fn obstacle_distances() {
        let s = ObstacleSpec::Sphere {
            center: [0.0, 0.0, 50.0],
            radius: 10.0,
        };
        assert_eq!(obstacle_distance_m(&s, [0.0, 0.0, 50.0]), -10.0);
        assert_eq!(obstacle_distance_m(&s, [20.0, 0.0, 50.0]), 10.0);
        let b = ObstacleSpec::Box {
            min: [0.0, 0.0, 0.0],
            max: [10.0, 10.0, 10.0],
        };
        assert_eq!(obstacle_distance_m(&b, [5.0, 5.0, 5.0]), -5.0);
        assert_eq!(obstacle_distance_m(&b, [13.0, 14.0, 5.0]), 5.0);
        assert_eq!(
            obstacle_bounds(&s),
            ([-10.0, -10.0, 40.0], [10.0, 10.0, 60.0])
        );
    }
}
