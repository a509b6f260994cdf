//! Building the `world` section from a mission: the `[world]` and `[areas]` tables
//! become owned grids ([`WorldData`]), emitted as [`WorldParts`] and decoded back into
//! the core's [`World`] for host-side queries. Also the `[vehicle]` table ->
//! [`VehicleParams`].
//!
//! Generation is seeded (`Xoshiro256PlusPlus::seed_from_u64`), so the same mission
//! always gives the same bytes.

mod currents;
mod seafloor;

use indexmap::IndexMap;
use std::fmt;

use auvplan_core::capacity::{MAX_AREAS, MAX_OBSTACLES};
use auvplan_core::vehicle::{Fix, Surfacing, VehicleParams, VehicleState, wrap_heading_rad};
use auvplan_core::world::{AreaBand, AreaBox, Bounds, Obstacle, Polygon, World, WorldParts};
use auvplan_core::{DecodeError, Section};

pub use crate::grid::{CurrentData, GridData};
use crate::schema::{AreaSpec, Mission, ObstacleSpec, VehicleSpec, WorldSpec};

pub use currents::{
    GYRE_GRID, GYRE_GRID_SPEED_MPS, GyreField, GyreGrid, gyre_tabulation, gyres_eddies,
};

/// A bad mission value: the field path (`world.currents.max_speed`) and what was
/// expected.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct WorldError {
    pub path: String,
    pub message: String,
}

impl WorldError {
    pub fn new(path: impl Into<String>, message: impl Into<String>) -> Self {
        WorldError {
            path: path.into(),
            message: message.into(),
        }
    }
}

impl fmt::Display for WorldError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: {}", self.path, self.message)
    }
}

impl std::error::Error for WorldError {}

/// Everything the `world` section holds, owned.
#[derive(Debug, Clone, PartialEq)]
pub struct WorldData {
    pub bounds: Bounds,
    pub seafloor: GridData,
    pub seafloor_uncertainty_m: f32,
    pub currents: CurrentData,
    pub obstacles: Vec<Obstacle>,
    pub areas: Vec<AreaBox>,
    /// `area_names[i]` is proposition `i` (the file order of `[areas]`).
    pub area_names: Vec<String>,
    /// What imports want the operator to know (land cells, coverage), one a line.
    pub warnings: Vec<String>,
}

fn non_negative_f32(path: &str, v: f64) -> Result<f32, WorldError> {
    if v.is_finite() && v >= 0.0 {
        Ok(v as f32)
    } else {
        Err(WorldError::new(
            path,
            format!("expected a number >= 0, found {v}"),
        ))
    }
}

/// A finite number, or an error naming `path`.
pub(crate) fn finite(path: &str, v: f64) -> Result<f32, WorldError> {
    let f = v as f32;
    if v.is_finite()
        && f.is_finite()
        && f64::from(f).abs() <= f64::from(auvplan_core::world::MAX_COORD_M)
    {
        Ok(f)
    } else {
        Err(WorldError::new(
            path,
            format!("expected a finite number of magnitude at most 1e7, found {v}"),
        ))
    }
}

/// A number > 0.
pub(crate) fn positive(path: &str, v: f64) -> Result<f32, WorldError> {
    let f = finite(path, v)?;
    if f > 0.0 {
        Ok(f)
    } else {
        Err(WorldError::new(
            path,
            format!("expected a number > 0, found {v}"),
        ))
    }
}

/// A number >= 0.
pub(crate) fn non_negative(path: &str, v: f64) -> Result<f32, WorldError> {
    let f = finite(path, v)?;
    if f >= 0.0 {
        Ok(f)
    } else {
        Err(WorldError::new(
            path,
            format!("expected a number >= 0, found {v}"),
        ))
    }
}

fn point3(path: &str, p: [f64; 3]) -> Result<[f32; 3], WorldError> {
    Ok([
        finite(&format!("{path}[0]"), p[0])?,
        finite(&format!("{path}[1]"), p[1])?,
        finite(&format!("{path}[2]"), p[2])?,
    ])
}

/// The core's polygon for an outline at `path`, checked (simple, finite, within the
/// vertex capacity).
pub(crate) fn polygon(path: &str, outline: &[[f64; 2]]) -> Result<Polygon, WorldError> {
    let xy: Vec<[f32; 2]> = outline.iter().map(|p| [p[0] as f32, p[1] as f32]).collect();
    Polygon::new(&xy).map_err(|e| WorldError::new(path, format!("{e}")))
}

/// An ordered [min, max] depth range at `path`.
fn depth_range(path: &str, d: [f64; 2]) -> Result<[f32; 2], WorldError> {
    let lo = finite(&format!("{path}[0]"), d[0])?;
    let hi = finite(&format!("{path}[1]"), d[1])?;
    if lo > hi {
        return Err(WorldError::new(
            path,
            format!(
                "expected [min, max] depth with min <= max, found [{}, {}]",
                d[0], d[1]
            ),
        ));
    }
    Ok([lo, hi])
}

fn ordered_box(
    path: &str,
    min: [f64; 3],
    max: [f64; 3],
) -> Result<([f32; 3], [f32; 3]), WorldError> {
    let lo = point3(&format!("{path}.min"), min)?;
    let hi = point3(&format!("{path}.max"), max)?;
    for a in 0..3 {
        if lo[a] > hi[a] {
            return Err(WorldError::new(
                format!("{path}.max[{a}]"),
                format!("expected max >= min ({}), found {}", min[a], max[a]),
            ));
        }
    }
    Ok((lo, hi))
}

fn range(path: &str, r: [f64; 2], min_first: Option<f64>) -> Result<[f32; 2], WorldError> {
    let a = finite(&format!("{path}[0]"), r[0])?;
    let b = finite(&format!("{path}[1]"), r[1])?;
    if let Some(m) = min_first
        && r[0] < m
    {
        return Err(WorldError::new(
            format!("{path}[0]"),
            format!("expected a value >= {m}, found {}", r[0]),
        ));
    }
    if a >= b {
        return Err(WorldError::new(
            path,
            format!(
                "expected [low, high] with low < high, found [{}, {}]",
                r[0], r[1]
            ),
        ));
    }
    Ok([a, b])
}

/// An area's own band (`depth_band` or `altitude`, not both): `[lo, hi]`, finite,
/// `0 <= lo <= hi`.
fn area_band(path: &str, a: &AreaSpec) -> Result<AreaBand, WorldError> {
    let pair = |key: &str, r: [f64; 2]| -> Result<[f32; 2], WorldError> {
        let k = format!("{path}.{key}");
        let lo = non_negative(&format!("{k}[0]"), r[0])?;
        let hi = non_negative(&format!("{k}[1]"), r[1])?;
        if lo > hi {
            return Err(WorldError::new(
                k,
                format!(
                    "expected [low, high] m with low <= high, found [{}, {}]",
                    r[0], r[1]
                ),
            ));
        }
        Ok([lo, hi])
    };
    match (a.depth_band, a.altitude) {
        (Some(_), Some(_)) => Err(WorldError::new(
            path,
            "expected either `depth_band` (m below the surface) or `altitude` (m above \
             the seafloor), not both",
        )),
        (Some(r), None) => {
            pair("depth_band", r).map(|[min_m, max_m]| AreaBand::Depth { min_m, max_m })
        }
        (None, Some(r)) => {
            pair("altitude", r).map(|[min_m, max_m]| AreaBand::Altitude { min_m, max_m })
        }
        (None, None) => Ok(AreaBand::None),
    }
}

/// Worlds built in this process (every [`WorldData::from_spec_in`] call).
static WORLD_BUILDS: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);

/// How many worlds this process has built: a command builds its world once (the
/// pipeline's tests count).
pub fn world_builds() -> usize {
    WORLD_BUILDS.load(std::sync::atomic::Ordering::Relaxed)
}

impl WorldData {
    /// The world of a mission; `world` is required.
    pub fn from_mission(m: &Mission) -> Result<Self, WorldError> {
        let w = m
            .world
            .as_ref()
            .ok_or_else(|| WorldError::new("world", "missing [world] table"))?;
        let base = m
            .base_dir
            .clone()
            .unwrap_or_else(|| std::path::PathBuf::from("."));
        Self::from_spec_in(w, &m.areas, &base)
    }

    /// Builds the world from its spec and the areas (proposition `i` is the `i`-th
    /// name in file order).
    pub fn from_spec(
        w: &WorldSpec,
        areas: &IndexMap<String, AreaSpec>,
    ) -> Result<Self, WorldError> {
        Self::from_spec_in(w, areas, std::path::Path::new("."))
    }

    /// As [`WorldData::from_spec`], with data files (GEBCO, Esri ASCII, GeoTIFF, HYCOM)
    /// read relative to `base_dir`.
    pub fn from_spec_in(
        w: &WorldSpec,
        areas: &IndexMap<String, AreaSpec>,
        base_dir: &std::path::Path,
    ) -> Result<Self, WorldError> {
        WORLD_BUILDS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        let bounds = Bounds {
            x_m: range("world.x", w.x, None)?,
            y_m: range("world.y", w.y, None)?,
            depth_m: range("world.depth", w.depth, Some(0.0))?,
        };
        let mut warnings = Vec::new();
        let imported = crate::import::seafloor_from_spec(w, base_dir)
            .map_err(|e| WorldError::new("world.seafloor.file", e.to_string()))?;
        let (seafloor, seafloor_uncertainty_m) = match imported {
            Some(g) => {
                warnings.extend(g.warnings.iter().map(|m| format!("world.seafloor: {m}")));
                let u = crate::import::BathymetryKind::of_spec(&w.seafloor).map_or(0.0, |k| k.2);
                let u = non_negative_f32("world.seafloor.uncertainty", u)?;
                (g.into_grid_data(), u)
            }
            None => seafloor::build(&bounds, &w.seafloor)?,
        };
        let imported = crate::import::currents_from_spec(w, base_dir)
            .map_err(|e| WorldError::new("world.currents.file", e.to_string()))?;
        let currents = match imported {
            Some(c) => {
                warnings.extend(c.warnings.iter().map(|m| format!("world.currents: {m}")));
                c.into_current_data()
            }
            None => currents::build(&bounds, &w.currents)?,
        };

        if w.obstacles.len() > MAX_OBSTACLES {
            return Err(WorldError::new(
                "world.obstacles",
                format!(
                    "{} obstacles, at most {MAX_OBSTACLES} are supported",
                    w.obstacles.len()
                ),
            ));
        }
        let mut obstacles = Vec::with_capacity(w.obstacles.len());
        for (i, o) in w.obstacles.iter().enumerate() {
            let path = format!("world.obstacles[{i}]");
            obstacles.push(match o {
                ObstacleSpec::Sphere { center, radius } => Obstacle::Sphere {
                    center_m: point3(&format!("{path}.center"), *center)?,
                    radius_m: positive(&format!("{path}.radius"), *radius)?,
                },
                ObstacleSpec::Box { min, max } => {
                    let (min_m, max_m) = ordered_box(&path, *min, *max)?;
                    Obstacle::Box { min_m, max_m }
                }
                ObstacleSpec::Prism { polygon: p, depth } => Obstacle::prism(
                    polygon(&format!("{path}.polygon"), p)?,
                    depth_range(&format!("{path}.depth"), *depth)?,
                ),
            });
        }

        if areas.len() > MAX_AREAS {
            return Err(WorldError::new(
                "areas",
                format!("{} areas, at most {MAX_AREAS} are supported", areas.len()),
            ));
        }
        let mut boxes = Vec::with_capacity(areas.len());
        let mut area_names = Vec::with_capacity(areas.len());
        for (name, a) in areas {
            let path = format!("areas.{name}");
            let shape = match &a.polygon {
                Some(p) => AreaBox::polygon(
                    polygon(&format!("{path}.polygon"), p)?,
                    depth_range(&format!("{path}.depth"), [a.min[2], a.max[2]])?,
                ),
                None => {
                    let (min_m, max_m) = ordered_box(&path, a.min, a.max)?;
                    AreaBox::new(min_m, max_m)
                }
            };
            boxes.push(AreaBox {
                band: area_band(&path, a)?,
                by_s: a
                    .by
                    .map(|b| non_negative(&format!("{path}.by"), b))
                    .transpose()?
                    .unwrap_or(f32::INFINITY),
                dwell_s: a
                    .dwell
                    .map(|d| non_negative(&format!("{path}.dwell"), d))
                    .transpose()?
                    .unwrap_or(0.0),
                survey_spacing_m: a.survey.map_or(0.0, |s| s.spacing as f32),
                survey_heading_rad: survey_heading_rad(a)
                    .map_err(|e| WorldError::new(format!("{path}.survey.spacing"), e))?
                    .unwrap_or(0.0),
                ..shape
            });
            area_names.push(name.clone());
        }
        Ok(WorldData {
            bounds,
            seafloor,
            seafloor_uncertainty_m,
            currents,
            obstacles,
            areas: boxes,
            area_names,
            warnings,
        })
    }

    pub fn parts(&self) -> WorldParts<'_> {
        WorldParts {
            bounds: self.bounds,
            seafloor: self.seafloor.parts(),
            seafloor_uncertainty_m: self.seafloor_uncertainty_m,
            currents: self.currents.parts(),
            obstacles: &self.obstacles,
            areas: &self.areas,
        }
    }

    /// The `world` section body.
    pub fn world_section(&self) -> Vec<u8> {
        let mut out = VecSink(Vec::new());
        // A Vec sink never fills; `emit` fails only on counts past u16, which
        // `from_spec` and the capacity checks rule out, and decode reports.
        let _ = self.parts().emit(&mut out);
        out.0
    }

    /// Emits and validates the section, keeping the bytes for [`CompiledWorld::world`].
    pub fn compile(&self) -> Result<CompiledWorld, WorldError> {
        let bytes = self.world_section();
        World::decode(&bytes).map_err(section_error)?;
        Ok(CompiledWorld { bytes })
    }
}

/// A core decode error of a section the host built, as a `WorldError`.
pub fn section_error(e: DecodeError) -> WorldError {
    let section = match e.section {
        Section::Vehicle => "vehicle",
        _ => "world",
    };
    WorldError::new(
        format!("{section} section"),
        format!("compiled table rejected by the core: {e}"),
    )
}

pub use crate::sink::VecSink;

/// A validated world section, for host-side queries through the core's view.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct CompiledWorld {
    bytes: Vec<u8>,
}

impl CompiledWorld {
    pub fn bytes(&self) -> &[u8] {
        &self.bytes
    }

    /// The core view. The bytes were validated by [`WorldData::compile`]; decode is
    /// deterministic, so this only re-reads them.
    pub fn world(&self) -> Result<World<'_>, WorldError> {
        World::decode(&self.bytes).map_err(section_error)
    }
}

/// The `vehicle` section parameters from `[vehicle]` (degrees -> radians).
pub fn vehicle_params(v: &VehicleSpec) -> Result<VehicleParams, WorldError> {
    let p = |k: &str| format!("vehicle.{k}");
    let max_speed = positive(&p("max_speed"), v.max_speed)?;
    let cruise = positive(&p("cruise_speed"), v.cruise_speed)?;
    if cruise > max_speed {
        return Err(WorldError::new(
            p("cruise_speed"),
            format!(
                "expected at most max_speed ({}), found {}",
                v.max_speed, v.cruise_speed
            ),
        ));
    }
    let alt_min = non_negative(&p("altitude[0]"), v.altitude[0])?;
    let alt_max = non_negative(&p("altitude[1]"), v.altitude[1])?;
    if alt_min >= alt_max {
        return Err(WorldError::new(
            p("altitude"),
            format!(
                "expected [min, max] with min < max, found [{}, {}]",
                v.altitude[0], v.altitude[1]
            ),
        ));
    }
    let dt = positive(&p("dt"), v.dt)?;
    if dt > auvplan_core::vehicle::MAX_DT_S {
        return Err(WorldError::new(
            p("dt"),
            format!("expected a step in (0, 10] s, found {}", v.dt),
        ));
    }
    let start_speed = non_negative(&p("start.speed"), v.start.speed)?;
    if start_speed > max_speed {
        return Err(WorldError::new(
            p("start.speed"),
            format!(
                "expected at most max_speed ({}), found {}",
                v.max_speed, v.start.speed
            ),
        ));
    }
    let params = VehicleParams {
        max_speed_mps: max_speed,
        cruise_speed_mps: cruise,
        max_accel_mps2: positive(&p("max_accel"), v.max_accel)?,
        max_decel_mps2: positive(&p("max_decel"), v.max_decel)?,
        max_turn_rate_rad_s: positive(&p("max_turn_rate"), v.max_turn_rate)?.to_radians(),
        max_depth_rate_mps: positive(&p("max_depth_rate"), v.max_depth_rate)?,
        dt_s: dt,
        altitude_min_m: alt_min,
        altitude_max_m: alt_max,
        clearance_m: non_negative(&p("clearance"), v.clearance)?,
        nav_uncertainty_m: non_negative(&p("nav_uncertainty"), v.nav_uncertainty)?,
        // Set from the spec where the tables are built.
        visit_areas: 0,
        avoid_areas: 0,
        endurance_s: v
            .endurance
            .map(|e| positive(&p("endurance"), e))
            .transpose()?,
        recovery_m: v
            .recovery
            .as_ref()
            .map(|r| -> Result<[f32; 2], WorldError> {
                Ok([
                    finite(&p("recovery.x"), r.x)?,
                    finite(&p("recovery.y"), r.y)?,
                ])
            })
            .transpose()?,
        recovery_by_s: v
            .recovery
            .as_ref()
            .and_then(|r| r.by)
            .map(|b| non_negative(&p("recovery.by"), b))
            .transpose()?,
        start: VehicleState {
            x_m: finite(&p("start.x"), v.start.x)?,
            y_m: finite(&p("start.y"), v.start.y)?,
            depth_m: non_negative(&p("start.depth"), v.start.depth)?,
            heading_rad: wrap_heading_rad(
                finite(&p("start.heading"), v.start.heading)?.to_radians(),
            ),
            speed_mps: start_speed,
            t_s: 0.0,
        },
        min_control_speed_mps: non_negative(&p("min_control_speed"), v.min_control_speed)?,
        buoyancy_rate_mps: non_negative(&p("buoyancy_rate"), v.buoyancy_rate)?,
        nav_gap_s: non_negative(&p("nav_gap_s"), v.nav_gap_s)?,
        energy_wh: v
            .energy_wh
            .map(|e| positive(&p("energy_wh"), e))
            .transpose()?,
        reserve: non_negative(&p("reserve"), v.reserve)?,
        hotel_w: non_negative(&p("hotel_w"), v.hotel_w)?,
        propulsion_w_at_cruise: non_negative(
            &p("propulsion_w_at_cruise"),
            v.propulsion_w_at_cruise,
        )?,
        surfacing: Surfacing {
            every_s: v
                .surface_every
                .map(|e| positive(&p("surface_every"), e))
                .transpose()?,
            for_s: non_negative(&p("surface_for"), v.surface_for)?,
            depth_m: non_negative(&p("surface_depth"), v.surface_depth)?,
            nav_drift_mps: non_negative(&p("nav_drift"), v.nav_drift)?,
        },
        start_fix: Fix::FRESH,
        start_task: auvplan_core::world::Task::OUTSIDE,
    };
    // The core's checks are the last word (limits such as the largest rates).
    params.validate().map_err(|e| {
        WorldError::new(
            format!("vehicle.{}", mission_key(e.field)),
            format!("rejected by the core: {e}"),
        )
    })?;
    Ok(params)
}

/// The `[vehicle]` key of a core `VehicleParams` field.
fn mission_key(core_field: &str) -> &str {
    match core_field {
        "max_speed_mps" => "max_speed",
        "cruise_speed_mps" => "cruise_speed",
        "max_accel_mps2" => "max_accel",
        "max_decel_mps2" => "max_decel",
        "max_turn_rate_rad_s" => "max_turn_rate",
        "max_depth_rate_mps" => "max_depth_rate",
        "dt_s" => "dt",
        "altitude_min_m" | "altitude_max_m" => "altitude",
        "clearance_m" => "clearance",
        "nav_uncertainty_m" => "nav_uncertainty",
        "endurance_s" => "endurance",
        "recovery_m" => "recovery",
        "recovery_by_s" => "recovery.by",
        "min_control_speed_mps" => "min_control_speed",
        "buoyancy_rate_mps" => "buoyancy_rate",
        "nav_gap_s" => "nav_gap_s",
        "surfacing.every_s" => "surface_every",
        "surfacing.for_s" => "surface_for",
        "surfacing.depth_m" => "surface_depth",
        "surfacing.nav_drift_mps" => "nav_drift",
        "start.x_m" => "start.x",
        "start.y_m" => "start.y",
        "start.depth_m" => "start.depth",
        "start.heading_rad" => "start.heading",
        "start.speed_mps" => "start.speed",
        other => other,
    }
}

/// The `vehicle` section body.
pub fn vehicle_section(p: &VehicleParams) -> Vec<u8> {
    let mut out = VecSink(Vec::new());
    // VehicleParams is ~80 bytes of postcard, well inside the 512-byte bound.
    let _ = p.emit(&mut out);
    out.0
}

#[cfg(test)]
mod tests;

/// An area's (x, y) footprint as the core's polygon: its outline, or its box's corners.
pub fn area_footprint(
    a: &crate::schema::AreaSpec,
) -> Result<auvplan_core::world::Polygon, auvplan_core::world::PolygonError> {
    let outline: Vec<[f32; 2]> = match &a.polygon {
        Some(p) => p.iter().map(|v| [v[0] as f32, v[1] as f32]).collect(),
        None => {
            let (x0, y0, x1, y1) = (
                a.min[0] as f32,
                a.min[1] as f32,
                a.max[0] as f32,
                a.max[1] as f32,
            );
            vec![[x0, y0], [x1, y0], [x1, y1], [x0, y1]]
        }
    };
    auvplan_core::world::Polygon::new(&outline)
}

/// A survey area's lane direction, rad (compass): the mission's `heading`, or the
/// planner's choice, the footprint edge direction with the fewest lanes
/// ([`auvplan_core::world::lanes::Lanes::fewest`]). `None` without a survey; `Err` when
/// the pattern does not fit the core's lane capacity.
pub fn survey_heading_rad(a: &crate::schema::AreaSpec) -> Result<Option<f32>, String> {
    use auvplan_core::world::lanes::{Lanes, Pattern};
    let Some(s) = a.survey else {
        return Ok(None);
    };
    let footprint =
        area_footprint(a).map_err(|e| format!("the survey needs a valid footprint: {e:?}"))?;
    let spacing = s.spacing as f32;
    match s.heading {
        Some(h) => {
            let h = (h as f32).to_radians();
            Pattern::new(&footprint, spacing, h).map_err(|e| e.to_string())?;
            Ok(Some(h))
        }
        None => Lanes::fewest(&footprint, spacing)
            .map(|l| Some(l.heading_rad))
            .map_err(|e| e.to_string()),
    }
}
