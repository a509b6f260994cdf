//! The mission file schema. Keys are the contract shared by docs, tests and users'
//! files: extend freely, never rename. Lengths m, speeds m/s, angles degrees, times s.

use indexmap::IndexMap;
use serde::{Deserialize, Deserializer, Serialize};

pub use crate::geo::Origin;

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Mission {
    pub name: String,
    /// LTL over the area names.
    pub spec: String,
    /// Absent: the file is checked as a spec alone.
    #[serde(default)]
    pub world: Option<WorldSpec>,
    /// Area name -> box, in file order: area `i` is proposition `i`.
    #[serde(default)]
    pub areas: IndexMap<String, AreaSpec>,
    /// GeoJSON files whose polygons are areas too, appended to `areas` by the loader.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub area_files: Vec<AreaFileSpec>,
    #[serde(default)]
    pub vehicle: Option<VehicleSpec>,
    #[serde(default)]
    pub planner: PlannerSpec,
    /// The folder data-file paths (`file = "..."`) are relative to: the mission file's
    /// own folder, set by the loader.
    #[serde(skip)]
    pub base_dir: Option<std::path::PathBuf>,
    /// What the loader approximated (polygons taken as their bounding boxes), and what
    /// the world's imports report, one a line, for the operator.
    #[serde(skip)]
    pub warnings: Vec<String>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WorldSpec {
    pub x: [f64; 2],
    pub y: [f64; 2],
    pub depth: [f64; 2],
    #[serde(default)]
    pub origin: Option<Origin>,
    /// UTC time of t = 0, RFC 3339.
    #[serde(default)]
    pub start_time: Option<String>,
    pub seafloor: SeafloorSpec,
    #[serde(default)]
    pub currents: CurrentsSpec,
    #[serde(default)]
    pub obstacles: Vec<ObstacleSpec>,
}

/// A `kind`-tagged enum that serialises with serde's internal tag, and deserialises
/// through an externally tagged mirror (serde `remote`) so that a wrong type inside
/// names its field (serde's internally tagged derive buffers the table and loses it).
macro_rules! kind_tagged {
    ($(#[$m:meta])* $name:ident, $mirror:ident, $remote:literal, units = [$($unit:literal),*],
     { $($body:tt)* }) => {
        $(#[$m])*
        #[derive(Debug, Clone, PartialEq, Serialize)]
        #[serde(tag = "kind", rename_all = "kebab-case")]
        pub enum $name { $($body)* }

        #[derive(Deserialize)]
        #[serde(remote = $remote, rename_all = "kebab-case", deny_unknown_fields)]
        #[allow(dead_code)]
        enum $mirror { $($body)* }

        impl<'de> Deserialize<'de> for $name {
            fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
                let table = toml::Table::deserialize(d)?;
                let value = externally_tagged(table, &[$($unit),*])?;
                let mut track = serde_path_to_error::Track::new();
                $mirror::deserialize(serde_path_to_error::Deserializer::new(value, &mut track))
                    .map_err(|e| {
                        // Drop the variant segment: the user wrote `kind = ...`, not a table.
                        let path = track.path().to_string();
                        let field = path.split_once('.').map_or("", |(_, f)| f);
                        nested_error(field, e.message())
                    })
            }
        }
    };
}

/// `{kind = "k", rest..}` -> `{k = {rest..}}` (or `"k"` for unit variants).
fn externally_tagged<E: serde::de::Error>(
    mut table: toml::Table,
    units: &[&str],
) -> Result<toml::Value, E> {
    let kind = match table.remove("kind") {
        Some(toml::Value::String(k)) => k,
        Some(other) => {
            return Err(E::custom(format!(
                "at `kind`: expected a string naming the kind, found {}",
                other.type_str()
            )));
        }
        None => return Err(E::missing_field("kind")),
    };
    if table.is_empty() && units.contains(&kind.as_str()) {
        return Ok(toml::Value::String(kind));
    }
    let mut outer = toml::Table::new();
    outer.insert(kind, toml::Value::Table(table));
    Ok(toml::Value::Table(outer))
}

/// An error inside a tagged table, carrying the inner field for the loader to join
/// onto the outer path (`at `field`: message`).
fn nested_error<E: serde::de::Error>(field: &str, message: &str) -> E {
    let message = message.trim_end();
    // serde says "unknown variant `x`, expected one of ..." for a bad kind.
    if field.is_empty() && message.starts_with("unknown variant") {
        return E::custom(format!(
            "at `kind`: {}",
            message.replacen("variant", "kind", 1)
        ));
    }
    if field.is_empty() {
        E::custom(message)
    } else {
        E::custom(format!("at `{field}`: {message}"))
    }
}

kind_tagged!(SeafloorSpec, SeafloorMirror, "SeafloorSpec", units = [], {
    Flat {
        mean_depth: f64,
        #[serde(default)]
        uncertainty: f64,
    },
    Peaks {
        seed: u64,
        mean_depth: f64,
        relief: f64,
        features: u32,
        #[serde(default)]
        uncertainty: f64,
        /// Grid spacing of the compiled seafloor; default chosen from the extent.
        #[serde(default)]
        resolution: Option<f64>,
    },
    Gebco {
        file: String,
        #[serde(default)]
        uncertainty: f64,
    },
    EsriAscii {
        file: String,
        #[serde(default)]
        uncertainty: f64,
    },
    Geotiff {
        file: String,
        #[serde(default)]
        uncertainty: f64,
    },
});

kind_tagged!(CurrentsSpec, CurrentsMirror, "CurrentsSpec", units = ["none"], {
    None,
    Uniform {
        /// [east, north] m/s.
        velocity: [f64; 2],
    },
    Gyres {
        seed: u64,
        max_speed: f64,
        /// Period of the time variation, hours.
        period_h: f64,
        #[serde(default)]
        count: Option<u32>,
        /// Hours of forecast to tabulate; default one period.
        #[serde(default)]
        duration_h: Option<f64>,
    },
    Hycom {
        file: String,
    },
});

// Not derivable: the enum is declared inside `kind_tagged!`.
#[allow(clippy::derivable_impls)]
impl Default for CurrentsSpec {
    fn default() -> Self {
        CurrentsSpec::None
    }
}

/// A sphere (`center`, `radius`), a box (`min`, `max`) or a polygon extruded over a
/// depth range (`polygon` or `polygon_latlon`, and `depth`); the keys tell which.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(untagged)]
pub enum ObstacleSpec {
    Sphere {
        center: [f64; 3],
        radius: f64,
    },
    Box {
        min: [f64; 3],
        max: [f64; 3],
    },
    /// `polygon`: [x, y] m, local frame; `depth`: [min, max] m.
    Prism {
        polygon: Vec<[f64; 2]>,
        depth: [f64; 2],
    },
}

/// Both shapes' keys, so that an unknown key or a wrong type names its field (an
/// untagged enum would only say that no variant matched).
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ObstacleKeys {
    center: Option<Position3>,
    radius: Option<f64>,
    min: Option<Position3>,
    max: Option<Position3>,
    polygon: Option<Vec<[f64; 2]>>,
    polygon_latlon: Option<Vec<[f64; 2]>>,
    depth: Option<[f64; 2]>,
}

impl<'de> Deserialize<'de> for ObstacleSpec {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        use serde::de::Error;
        let k = ObstacleKeys::deserialize(d)?;
        if k.polygon.is_some() || k.polygon_latlon.is_some() || k.depth.is_some() {
            let only =
                k.center.is_none() && k.radius.is_none() && k.min.is_none() && k.max.is_none();
            let polygon = polygon_form(k.polygon, k.polygon_latlon).map_err(D::Error::custom)?;
            return match (only, polygon, k.depth) {
                (true, Some(polygon), Some(depth)) => Ok(ObstacleSpec::Prism { polygon, depth }),
                _ => Err(D::Error::custom(
                    "expected a polygon obstacle as `polygon` = [[x, y], ...] m (or \
                     `polygon_latlon` = [[lat, lon], ...]) with `depth` = [min, max] m, and \
                     no sphere or box keys",
                )),
            };
        }
        match (k.center, k.radius, k.min, k.max) {
            (Some(center), Some(radius), None, None) => Ok(ObstacleSpec::Sphere {
                center: center.local(),
                radius,
            }),
            (None, None, Some(Position3::Local(min)), Some(Position3::Local(max))) => {
                Ok(ObstacleSpec::Box { min, max })
            }
            (None, None, Some(Position3::Chart(a)), Some(Position3::Chart(b))) => {
                // The box whose corners are the two chart points: the bounding box of its
                // projected outline, which contains the chart box.
                let origin = chart_origin().ok_or_else(|| D::Error::custom(NEEDS_ORIGIN))?;
                let (min, max) = crate::geo::geo_box_to_local(
                    &origin,
                    [a.lat, b.lat],
                    [a.lon, b.lon],
                    [a.depth, b.depth],
                )
                .map_err(|e| {
                    D::Error::custom(format!(
                        "the chart box from `min` to `max`: {e} (`min` is the south-west, \
                         shallow corner)"
                    ))
                })?;
                Ok(ObstacleSpec::Box { min, max })
            }
            (None, None, Some(_), Some(_)) => Err(D::Error::custom(
                "expected `min` and `max` both as [x, y, depth] m or both as \
                 { lat, lon, depth }, not one of each",
            )),
            _ => Err(D::Error::custom(
                "expected a sphere (`center` = [x, y, depth] and `radius`), a box \
                 (`min` and `max` = [x, y, depth]) or a polygon (`polygon` and `depth`), not a \
                 mix or a part of any",
            )),
        }
    }
}

/// `[x, y, depth]` in metres, or `{ lat, lon, depth }` from the chart (mapped into the
/// local frame through `world.origin` as it is read).
#[derive(Debug, Clone, Copy, PartialEq)]
enum Position3 {
    Local([f64; 3]),
    Chart(ChartPoint3),
}

/// A chart point with its local position.
#[derive(Debug, Clone, Copy, PartialEq)]
struct ChartPoint3 {
    lat: f64,
    lon: f64,
    depth: f64,
    xy: (f64, f64),
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ChartKeys3 {
    lat: f64,
    lon: f64,
    depth: f64,
}

impl Position3 {
    fn local(self) -> [f64; 3] {
        match self {
            Position3::Local(p) => p,
            Position3::Chart(c) => [c.xy.0, c.xy.1, c.depth],
        }
    }
}

impl<'de> Deserialize<'de> for Position3 {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> serde::de::Visitor<'de> for V {
            type Value = Position3;
            fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str("[x, y, depth] in metres or { lat, lon, depth } from the chart")
            }
            fn visit_seq<A: serde::de::SeqAccess<'de>>(self, a: A) -> Result<Position3, A::Error> {
                let v = Vec::<f64>::deserialize(serde::de::value::SeqAccessDeserializer::new(a))?;
                let p: [f64; 3] = v.as_slice().try_into().map_err(|_| {
                    <A::Error as serde::de::Error>::invalid_length(v.len(), &"[x, y, depth]")
                })?;
                Ok(Position3::Local(p))
            }
            fn visit_map<A: serde::de::MapAccess<'de>>(self, a: A) -> Result<Position3, A::Error> {
                let k = ChartKeys3::deserialize(serde::de::value::MapAccessDeserializer::new(a))?;
                let xy =
                    chart_to_local(k.lat, k.lon).map_err(<A::Error as serde::de::Error>::custom)?;
                Ok(Position3::Chart(ChartPoint3 {
                    lat: k.lat,
                    lon: k.lon,
                    depth: k.depth,
                    xy,
                }))
            }
        }
        d.deserialize_any(V)
    }
}

/// What the mission loader knows of the file while it reads it, for chart positions
/// (`{ lat, lon }`): the origin and the workspace's (x, y) extent.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ChartContext {
    /// `world.origin`, when it is given and valid.
    pub origin: Option<Origin>,
    /// `world.x` and `world.y`, when given.
    pub world_xy_m: Option<([f64; 2], [f64; 2])>,
}

thread_local! {
    static CHART: std::cell::RefCell<Option<ChartContext>> =
        const { std::cell::RefCell::new(None) };
}

/// Runs `f` (the deserialization of one mission) with `ctx` for its chart positions.
pub fn with_chart_context<T>(ctx: ChartContext, f: impl FnOnce() -> T) -> T {
    let prev = CHART.with(|c| c.replace(Some(ctx)));
    let out = f();
    CHART.with(|c| *c.borrow_mut() = prev);
    out
}

fn chart_origin() -> Option<Origin> {
    CHART.with(|c| c.borrow().as_ref().and_then(|c| c.origin.clone()))
}

const NEEDS_ORIGIN: &str = "a chart position ({ lat, lon }) needs `world.origin = { lat, lon }` \
     (the chart point of local (0, 0)): set world.origin in [world], or give x and y in metres";

/// A polygon outline from `polygon` ([x, y] m) or `polygon_latlon` ([lat, lon] degrees,
/// through `world.origin`); `None` when neither is given. A closing vertex equal to the
/// first is dropped (GeoJSON rings repeat it).
fn polygon_form(
    local: Option<Vec<[f64; 2]>>,
    chart: Option<Vec<[f64; 2]>>,
) -> Result<Option<Vec<[f64; 2]>>, String> {
    let mut v = match (local, chart) {
        (None, None) => return Ok(None),
        (Some(_), Some(_)) => {
            return Err("give `polygon` ([x, y] m) or `polygon_latlon`, not both".to_string());
        }
        (Some(v), None) => v,
        (None, Some(c)) => c
            .iter()
            .enumerate()
            .map(|(i, [lat, lon])| {
                chart_to_local(*lat, *lon)
                    .map(|(x, y)| [x, y])
                    .map_err(|e| format!("polygon_latlon[{i}]: {e}"))
            })
            .collect::<Result<_, _>>()?,
    };
    if v.len() > 1 && v.first() == v.last() {
        v.pop();
    }
    Ok(Some(v))
}

/// A chart position through the loader's context (see [`chart_point_to_local`]).
fn chart_to_local(lat: f64, lon: f64) -> Result<(f64, f64), String> {
    CHART.with(|c| match c.borrow().as_ref() {
        Some(ctx) => chart_point_to_local(ctx, lat, lon),
        None => Err(NEEDS_ORIGIN.to_string()),
    })
}

/// Farthest a chart position may lie from `world.origin`, m: far beyond any mission,
/// well inside the local projection's accuracy.
pub const MAX_CHART_DISTANCE_M: f64 = 500_000.0;

/// Great-circle distance on the mean sphere, m (a plausibility check only).
fn sphere_distance_m(a: (f64, f64), b: (f64, f64)) -> f64 {
    let (p1, p2) = (a.0.to_radians(), b.0.to_radians());
    let dp = p2 - p1;
    let dl = (b.1 - a.1).to_radians();
    let h = (dp / 2.0).sin().powi(2) + p1.cos() * p2.cos() * (dl / 2.0).sin().powi(2);
    2.0 * 6_371_008.8 * h.sqrt().min(1.0).asin()
}

/// Maps a chart position (degrees) into the local frame about `ctx.origin`, with the
/// one projection every import uses. Refuses a missing origin, and says when `lat` and
/// `lon` look swapped: `|lat|` beyond 90 with `|lon|` within it, or the point outside
/// the workspace (or far from the origin) while the swapped pair lands inside it (near).
pub fn chart_point_to_local(ctx: &ChartContext, lat: f64, lon: f64) -> Result<(f64, f64), String> {
    let Some(origin) = &ctx.origin else {
        return Err(NEEDS_ORIGIN.to_string());
    };
    if !(lat.is_finite() && lon.is_finite()) {
        return Err(format!("lat = {lat}, lon = {lon}: expected finite degrees"));
    }
    let swapped = format!(
        "lat and lon look swapped (lat = {lat}, lon = {lon}); did you mean lat = {lon}, \
         lon = {lat}?"
    );
    let can_swap = lon.abs() <= 90.0;
    if lat.abs() > 90.0 {
        return Err(if can_swap {
            format!("lat = {lat} is beyond ±90 degrees: {swapped}")
        } else {
            format!("lat = {lat}: expected degrees north in [-90, 90]")
        });
    }
    if lon.abs() > 180.0 {
        return Err(format!("lon = {lon}: expected degrees east in [-180, 180]"));
    }
    let o = (origin.lat, origin.lon);
    let d = sphere_distance_m(o, (lat, lon));
    let ds = sphere_distance_m(o, (lon, lat));
    let km = |m: f64| m / 1000.0;
    if d > MAX_CHART_DISTANCE_M {
        return Err(if can_swap && ds <= MAX_CHART_DISTANCE_M {
            format!(
                "lands {:.0} km from world.origin ({}, {}), and swapped {:.1} km from it: \
                 {swapped}",
                km(d),
                origin.lat,
                origin.lon,
                km(ds)
            )
        } else {
            format!(
                "lands {:.0} km from world.origin ({}, {}): expected a position within {:.0} km \
                 of it",
                km(d),
                origin.lat,
                origin.lon,
                km(MAX_CHART_DISTANCE_M)
            )
        });
    }
    let frame = crate::geo::LocalFrame::new(origin);
    let (x, y) = frame.to_local(lat, lon);
    if let Some((wx, wy)) = ctx.world_xy_m {
        let inside = |x: f64, y: f64| (wx[0]..=wx[1]).contains(&x) && (wy[0]..=wy[1]).contains(&y);
        if can_swap && !inside(x, y) && ds <= MAX_CHART_DISTANCE_M {
            let (xs, ys) = frame.to_local(lon, lat);
            if inside(xs, ys) {
                return Err(format!(
                    "lands at ({x:.0}, {y:.0}) m, outside the workspace x = [{}, {}], \
                     y = [{}, {}], while swapped it lands inside at ({xs:.0}, {ys:.0}) m: \
                     {swapped}",
                    wx[0], wx[1], wy[0], wy[1]
                ));
            }
        }
    }
    Ok((x, y))
}

/// An area of interest: a box in the local frame, or a polygon over a depth range.
/// Written as `min`/`max` = [x, y, depth] in metres; from the chart as `lat`/`lon` =
/// [min, max] degrees with `depth` = [min, max] m, which the loader maps into the local
/// frame through `world.origin` (the bounding box of the projected outline); or as
/// `polygon` = [[x, y], ...] m or `polygon_latlon` = [[lat, lon], ...] with `depth`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "AreaForm")]
pub struct AreaSpec {
    /// [x, y, depth] m; a polygon area's bounding box.
    pub min: [f64; 3],
    pub max: [f64; 3],
    /// The (x, y) outline, m, when the area is a polygon (checked by the validator).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub polygon: Option<Vec<[f64; 2]>>,
    /// The chart box it came from, when given in latitude and longitude; `min`/`max`
    /// are NaN until the loader resolves it.
    #[serde(skip)]
    pub geo: Option<GeoBox>,
    /// Own band inside the footprint: [min, max] depth below the surface, m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub depth_band: Option<[f64; 2]>,
    /// Own band inside the footprint: [min, max] altitude above the seafloor, m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub altitude: Option<[f64; 2]>,
    /// Deadline: the visit counts only by this mission time, s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub by: Option<f64>,
    /// Dwell task: the proposition holds once the vehicle has been inside this long
    /// without leaving, s (and `<name>_inside` holds while it is inside).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dwell: Option<f64>,
    /// Survey task: a lawnmower pattern over the footprint; the proposition holds once
    /// its last lane is flown (and `<name>_inside` while inside).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub survey: Option<SurveySpec>,
}

/// `survey = { spacing = .., heading = .. }`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SurveySpec {
    /// Lane spacing, m: every point of the footprint lies within half of it of a lane.
    pub spacing: f64,
    /// The lanes' direction, degrees (compass); the planner's choice when absent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub heading: Option<f64>,
}

impl AreaSpec {
    pub fn local(min: [f64; 3], max: [f64; 3]) -> Self {
        AreaSpec {
            min,
            max,
            polygon: None,
            geo: None,
            depth_band: None,
            altitude: None,
            by: None,
            dwell: None,
            survey: None,
        }
    }
}

impl AreaSpec {
    /// A polygon area over `depth` = [min, max] m; `min`/`max` are its bounding box
    /// (NaN for an empty outline, which the validator rejects).
    pub fn polygon(polygon: Vec<[f64; 2]>, depth: [f64; 2]) -> Self {
        let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        for p in &polygon {
            lo = [lo[0].min(p[0]), lo[1].min(p[1])];
            hi = [hi[0].max(p[0]), hi[1].max(p[1])];
        }
        let nan_if_empty = |v: f64| if v.is_finite() { v } else { f64::NAN };
        AreaSpec {
            polygon: Some(polygon),
            ..AreaSpec::local(
                [nan_if_empty(lo[0]), nan_if_empty(lo[1]), depth[0]],
                [nan_if_empty(hi[0]), nan_if_empty(hi[1]), depth[1]],
            )
        }
    }
}

/// A latitude/longitude box with a depth range.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GeoBox {
    pub lat_deg: [f64; 2],
    pub lon_deg: [f64; 2],
    pub depth_m: [f64; 2],
}

/// The two written forms of an area, before the loader resolves the chart one.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct AreaForm {
    min: Option<[f64; 3]>,
    max: Option<[f64; 3]>,
    lat: Option<[f64; 2]>,
    lon: Option<[f64; 2]>,
    depth: Option<[f64; 2]>,
    polygon: Option<Vec<[f64; 2]>>,
    polygon_latlon: Option<Vec<[f64; 2]>>,
    depth_band: Option<[f64; 2]>,
    altitude: Option<[f64; 2]>,
    by: Option<f64>,
    dwell: Option<f64>,
    survey: Option<SurveySpec>,
}

impl TryFrom<AreaForm> for AreaSpec {
    type Error = String;
    fn try_from(mut f: AreaForm) -> Result<Self, String> {
        // Checked, with the area's name, by the validator.
        let (depth_band, altitude, by) = (f.depth_band.take(), f.altitude.take(), f.by.take());
        let (dwell, survey) = (f.dwell.take(), f.survey.take());
        let with = |a: AreaSpec| AreaSpec {
            depth_band,
            altitude,
            by,
            dwell,
            survey,
            ..a
        };
        if let Some(polygon) = polygon_form(f.polygon.take(), f.polygon_latlon.take())? {
            return match f {
                AreaForm {
                    min: None,
                    max: None,
                    lat: None,
                    lon: None,
                    depth: Some(depth),
                    ..
                } => Ok(with(AreaSpec::polygon(polygon, depth))),
                _ => Err(
                    "expected a polygon area as `polygon` = [[x, y], ...] m (or \
                          `polygon_latlon` = [[lat, lon], ...]) with `depth` = [min, max] m, \
                          and no `min`, `max`, `lat` or `lon`"
                        .to_string(),
                ),
            };
        }
        match f {
            AreaForm {
                min: Some(min),
                max: Some(max),
                lat: None,
                lon: None,
                depth: None,
                ..
            } => Ok(with(AreaSpec::local(min, max))),
            AreaForm {
                min: None,
                max: None,
                lat: Some(lat_deg),
                lon: Some(lon_deg),
                depth: Some(depth_m),
                ..
            } => Ok(with(AreaSpec {
                geo: Some(GeoBox {
                    lat_deg,
                    lon_deg,
                    depth_m,
                }),
                ..AreaSpec::local([f64::NAN; 3], [f64::NAN; 3])
            })),
            _ => Err(
                "expected a local box (`min` and `max` = [x, y, depth] m) or a chart box \
                 (`lat` and `lon` = [min, max] degrees and `depth` = [min, max] m), not a mix \
                 or a part of either"
                    .to_string(),
            ),
        }
    }
}

/// Areas read from a GeoJSON file of polygons (`[[area_files]]`): each Polygon feature
/// becomes a polygon area (its outer ring), named by its `name` property, in file
/// order after the `[areas]` table. A MultiPolygon, or a ring past the vertex capacity,
/// becomes the bounding box of its outline, with a warning.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AreaFileSpec {
    /// Relative to the mission file's folder.
    pub file: String,
    /// [min, max] m for features without a `depth` property.
    pub depth: [f64; 2],
}

/// The start: `x`, `y` in metres, or `lat`, `lon` from the chart (mapped through
/// `world.origin` as it is read).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "StartForm")]
pub struct StartSpec {
    pub x: f64,
    pub y: f64,
    pub depth: f64,
    #[serde(default)]
    pub heading: f64,
    #[serde(default)]
    pub speed: f64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct StartForm {
    x: Option<f64>,
    y: Option<f64>,
    lat: Option<f64>,
    lon: Option<f64>,
    depth: f64,
    #[serde(default)]
    heading: f64,
    #[serde(default)]
    speed: f64,
}

/// (x, y) from either written form of a position.
fn position_xy(
    x: Option<f64>,
    y: Option<f64>,
    lat: Option<f64>,
    lon: Option<f64>,
) -> Result<(f64, f64), String> {
    match (x, y, lat, lon) {
        (Some(x), Some(y), None, None) => Ok((x, y)),
        (None, None, Some(lat), Some(lon)) => chart_to_local(lat, lon),
        _ => Err(
            "expected a local position (`x` and `y`, m) or a chart position (`lat` and `lon`, \
             degrees, with world.origin set), not a mix or a part of either"
                .to_string(),
        ),
    }
}

impl TryFrom<StartForm> for StartSpec {
    type Error = String;
    fn try_from(f: StartForm) -> Result<Self, String> {
        let (x, y) = position_xy(f.x, f.y, f.lat, f.lon)?;
        Ok(StartSpec {
            x,
            y,
            depth: f.depth,
            heading: f.heading,
            speed: f.speed,
        })
    }
}

/// A horizontal point: `x`, `y` in metres, or `lat`, `lon` from the chart.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "PointForm")]
pub struct PointSpec {
    pub x: f64,
    pub y: f64,
    /// Deadline (s of mission time) to be there by (`recovery.by`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub by: Option<f64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct PointForm {
    x: Option<f64>,
    y: Option<f64>,
    lat: Option<f64>,
    lon: Option<f64>,
    by: Option<f64>,
}

impl TryFrom<PointForm> for PointSpec {
    type Error = String;
    fn try_from(f: PointForm) -> Result<Self, String> {
        let (x, y) = position_xy(f.x, f.y, f.lat, f.lon)?;
        Ok(PointSpec { x, y, by: f.by })
    }
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VehicleSpec {
    pub start: StartSpec,
    pub max_speed: f64,
    pub cruise_speed: f64,
    pub max_accel: f64,
    pub max_decel: f64,
    /// deg/s at cruise speed.
    pub max_turn_rate: f64,
    pub max_depth_rate: f64,
    /// [min, max] altitude above the seafloor, m.
    pub altitude: [f64; 2],
    #[serde(default)]
    pub clearance: f64,
    /// Horizontal navigation uncertainty, m: kept from obstacles on top of
    /// `clearance`, and how far inside an area's footprint a visit must be.
    #[serde(default)]
    pub nav_uncertainty: f64,
    #[serde(default)]
    pub endurance: Option<f64>,
    #[serde(default)]
    pub recovery: Option<PointSpec>,
    #[serde(default = "default_dt")]
    pub dt: f64,
    /// m/s: below it the vehicle has no depth control and rises on its buoyancy.
    #[serde(default = "default_min_control_speed")]
    pub min_control_speed: f64,
    /// m/s: the rise on positive buoyancy without depth control.
    #[serde(default = "default_buoyancy_rate")]
    pub buoyancy_rate: f64,
    /// s of vehicle time: a navigation gap the vehicle bridges by dead reckoning.
    #[serde(default = "default_nav_gap")]
    pub nav_gap_s: f64,
    /// Battery capacity, Wh; unset: no energy limit, and the objective is time.
    #[serde(default)]
    pub energy_wh: Option<f64>,
    /// Fraction of `energy_wh` held back: plans may use `energy_wh * (1 - reserve)`.
    #[serde(default = "default_reserve")]
    pub reserve: f64,
    /// W drawn whatever the speed (the power model's constant term).
    #[serde(default = "default_hotel_w")]
    pub hotel_w: f64,
    /// W of propulsion at `cruise_speed` through the water; scales with (v / cruise)^3.
    #[serde(default = "default_propulsion_w_at_cruise")]
    pub propulsion_w_at_cruise: f64,
    /// s: the longest time under water between GPS fixes; unset: no periodic surfacing.
    #[serde(default)]
    pub surface_every: Option<f64>,
    /// s at the surface (at `surface_depth` or shallower) a fix takes.
    #[serde(default = "default_surface_for")]
    pub surface_for: f64,
    /// m: at or shallower than this the vehicle is at the surface.
    #[serde(default = "default_surface_depth")]
    pub surface_depth: f64,
    /// m of position error per s under water (dead-reckoning drift): the navigation
    /// margin grows by this times the time since the last fix.
    #[serde(default)]
    pub nav_drift: f64,
}

fn default_surface_for() -> f64 {
    f64::from(auvplan_core::vehicle::DEFAULT_SURFACE_FOR_S)
}

fn default_surface_depth() -> f64 {
    f64::from(auvplan_core::vehicle::DEFAULT_SURFACE_DEPTH_M)
}

fn default_reserve() -> f64 {
    f64::from(auvplan_core::vehicle::DEFAULT_RESERVE)
}

fn default_hotel_w() -> f64 {
    f64::from(auvplan_core::vehicle::DEFAULT_HOTEL_W)
}

fn default_propulsion_w_at_cruise() -> f64 {
    f64::from(auvplan_core::vehicle::DEFAULT_PROPULSION_W_AT_CRUISE)
}

fn default_dt() -> f64 {
    1.0
}

fn default_min_control_speed() -> f64 {
    f64::from(auvplan_core::vehicle::DEFAULT_MIN_CONTROL_SPEED_MPS)
}

fn default_buoyancy_rate() -> f64 {
    f64::from(auvplan_core::vehicle::DEFAULT_BUOYANCY_RATE_MPS)
}

fn default_nav_gap() -> f64 {
    f64::from(auvplan_core::vehicle::DEFAULT_NAV_GAP_S)
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum DecompositionKind {
    #[default]
    Prm,
    Grid,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlannerSpec {
    #[serde(default)]
    pub decomposition: DecompositionKind,
    #[serde(default = "default_samples")]
    pub samples: u32,
    #[serde(default = "default_neighbors")]
    pub neighbors: u32,
    /// Cells per side for the grid decomposition.
    #[serde(default)]
    pub grid_cells: Option<u32>,
    #[serde(default = "default_seed")]
    pub seed: u64,
    /// Safety cap in seconds; plans are budgeted in iterations.
    #[serde(default = "default_time_limit")]
    pub time_limit: f64,
    /// Improvement iterations after the first solution.
    #[serde(default)]
    pub improve_iterations: Option<u32>,
    /// What guides the motion tree: the paper's equivalence classes, or the prior
    /// work's lead (for comparison runs).
    #[serde(default)]
    pub guide: GuideKind,
    /// Lead guide only: iterations between lead recomputations.
    #[serde(default)]
    pub lead_every: Option<u32>,
    /// What the plan minimises; unset: `energy` when `vehicle.energy_wh` is set,
    /// `time` otherwise.
    #[serde(default)]
    pub objective: Option<ObjectiveKind>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ObjectiveKind {
    Time,
    Energy,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum GuideKind {
    #[default]
    Classes,
    Lead,
}

fn default_samples() -> u32 {
    600
}
fn default_neighbors() -> u32 {
    10
}
fn default_seed() -> u64 {
    1
}
fn default_time_limit() -> f64 {
    10.0
}

impl Default for PlannerSpec {
    fn default() -> Self {
        PlannerSpec {
            decomposition: DecompositionKind::default(),
            samples: default_samples(),
            neighbors: default_neighbors(),
            grid_cells: None,
            seed: default_seed(),
            time_limit: default_time_limit(),
            improve_iterations: None,
            guide: GuideKind::default(),
            lead_every: None,
            objective: None,
        }
    }
}
