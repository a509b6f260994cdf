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

/// A sphere (`center`, `radius`) or a box (`min`, `max`); the keys tell which.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(untagged)]
pub enum ObstacleSpec {
    Sphere { center: [f64; 3], radius: f64 },
    Box { min: [f64; 3], max: [f64; 3] },
}

/// Both shapes' keys, so that an unknown key or a wrong type names its field (an
/// untagged enum would only say that no variant matched).
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ObstacleKeys {
    center: Option<[f64; 3]>,
    radius: Option<f64>,
    min: Option<[f64; 3]>,
    max: Option<[f64; 3]>,
}

impl<'de> Deserialize<'de> for ObstacleSpec {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let k = ObstacleKeys::deserialize(d)?;
        match (k.center, k.radius, k.min, k.max) {
            (Some(center), Some(radius), None, None) => Ok(ObstacleSpec::Sphere { center, radius }),
            (None, None, Some(min), Some(max)) => Ok(ObstacleSpec::Box { min, max }),
            _ => Err(serde::de::Error::custom(
                "expected a sphere (`center` = [x, y, depth] and `radius`) or a box \
                 (`min` and `max` = [x, y, depth]), not a mix or a part of either",
            )),
        }
    }
}

/// An area of interest: a box in the local frame. Written either as `min`/`max` =
/// [x, y, depth] in metres, or from the chart as `lat`/`lon` = [min, max] degrees with
/// `depth` = [min, max] m, which the loader maps into the local frame through
/// `world.origin` (the bounding box of the projected outline).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "AreaForm")]
pub struct AreaSpec {
    /// [x, y, depth] m.
    pub min: [f64; 3],
    pub max: [f64; 3],
    /// The chart box it came from, when given in latitude and longitude; `min`/`max`
    /// are NaN until the loader resolves it.
    #[serde(skip)]
    pub geo: Option<GeoBox>,
}

impl AreaSpec {
    pub fn local(min: [f64; 3], max: [f64; 3]) -> Self {
        AreaSpec {
            min,
            max,
            geo: None,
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
}

impl TryFrom<AreaForm> for AreaSpec {
    type Error = String;
    fn try_from(f: AreaForm) -> Result<Self, String> {
        match f {
            AreaForm {
                min: Some(min),
                max: Some(max),
                lat: None,
                lon: None,
                depth: None,
            } => Ok(AreaSpec::local(min, max)),
            AreaForm {
                min: None,
                max: None,
                lat: Some(lat_deg),
                lon: Some(lon_deg),
                depth: Some(depth_m),
            } => Ok(AreaSpec {
                min: [f64::NAN; 3],
                max: [f64::NAN; 3],
                geo: Some(GeoBox {
                    lat_deg,
                    lon_deg,
                    depth_m,
                }),
            }),
            _ => Err(
                "expected a local box (`min` and `max` = [x, y, depth] m) or a chart box \
                 (`lat` and `lon` = [min, max] degrees and `depth` = [min, max] m), not a mix \
                 or a part of either"
                    .to_string(),
            ),
        }
    }
}

/// Areas read from a GeoJSON file of polygons (`[[area_files]]`): each Polygon or
/// MultiPolygon feature becomes the bounding box of its outline, named by its `name`
/// property, in file order after the `[areas]` table.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AreaFileSpec {
    /// Relative to the mission file's folder.
    pub file: String,
    /// [min, max] m for features without a `depth` property.
    pub depth: [f64; 2],
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StartSpec {
    pub x: f64,
    pub y: f64,
    pub depth: f64,
    #[serde(default)]
    pub heading: f64,
    #[serde(default)]
    pub speed: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PointSpec {
    pub x: f64,
    pub y: f64,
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
