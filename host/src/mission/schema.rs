//! The mission file schema. Keys are the contract shared by docs, tests and users'
//! files: extend freely, never rename. Lengths m, speeds m/s, angles degrees, times s.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Mission {
    pub name: String,
    /// LTL over the area names.
    pub spec: String,
    /// Absent: the file is checked as a spec alone.
    #[serde(default)]
    pub world: Option<WorldSpec>,
    /// Area name -> box. Order of propositions is the sorted-by-name order of this map
    /// unless `area_order` says otherwise.
    #[serde(default)]
    pub areas: BTreeMap<String, AreaSpec>,
    #[serde(default)]
    pub vehicle: Option<VehicleSpec>,
    #[serde(default)]
    pub planner: PlannerSpec,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Origin {
    pub lat: f64,
    pub lon: f64,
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

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum SeafloorSpec {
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
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum CurrentsSpec {
    #[default]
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
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged, deny_unknown_fields)]
pub enum ObstacleSpec {
    Sphere { center: [f64; 3], radius: f64 },
    Box { min: [f64; 3], max: [f64; 3] },
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AreaSpec {
    /// [x, y, depth] m.
    pub min: [f64; 3],
    pub max: [f64; 3],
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
    #[serde(default)]
    pub endurance: Option<f64>,
    #[serde(default)]
    pub recovery: Option<PointSpec>,
    #[serde(default = "default_dt")]
    pub dt: f64,
}

fn default_dt() -> f64 {
    1.0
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
        }
    }
}
