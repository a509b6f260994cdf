//! Mission files: the TOML an operator writes (every key: docs/mission-format.md).
//!
//! `schema` is the serde mirror of the file; `load` adds file, line, column and field
//! path to every error; `validate` checks the world against the vehicle.

pub mod generate;
pub mod load;
pub mod tasks;
pub mod validate;

pub use crate::schema;

pub use crate::schema::*;
pub use load::{
    LineCol, Locations, MissionError, MissionFile, Problem, load_mission, load_mission_file,
    parse_mission,
};
pub use validate::{WorldQuery, validate, validate_world};

use std::path::Path;

use auvplan_core::world::World;

use crate::world::{CompiledWorld, WorldData, WorldError};

/// A mission's built world: the owned grids and the core's validated view of them.
#[derive(Debug, Clone)]
pub struct WorldModel {
    pub data: WorldData,
    compiled: CompiledWorld,
    max_current_mps: f32,
}

impl WorldModel {
    pub fn build(m: &Mission) -> Result<Self, WorldError> {
        let data = WorldData::from_mission(m)?;
        let compiled = data.compile()?;
        let max_current_mps = data.currents.max_node_speed_mps();
        Ok(WorldModel {
            data,
            compiled,
            max_current_mps,
        })
    }

    /// The core view, for queries.
    pub fn view(&self) -> Result<WorldView<'_>, WorldError> {
        Ok(WorldView {
            world: self.compiled.world()?,
            max_current_mps: f64::from(self.max_current_mps),
        })
    }

    /// The validated `world` section.
    pub fn compiled(&self) -> &CompiledWorld {
        &self.compiled
    }

    /// Largest node speed of the current grid (m/s): it bounds the interpolated
    /// field, and the planner's endurance bound uses it.
    pub fn max_current_mps(&self) -> f32 {
        self.max_current_mps
    }
}

/// Queries on a built world through the core (the planner's own numbers).
#[derive(Debug, Clone)]
pub struct WorldView<'a> {
    pub world: World<'a>,
    max_current_mps: f64,
}

impl WorldQuery for WorldView<'_> {
    fn seafloor_depth_m(&self, x: f64, y: f64) -> f64 {
        f64::from(self.world.seafloor_depth_m(x as f32, y as f32))
    }
    fn current_mps(&self, x: f64, y: f64, depth: f64, t_s: f64) -> [f64; 2] {
        let c = self
            .world
            .current_mps(x as f32, y as f32, depth as f32, t_s as f32);
        [f64::from(c[0]), f64::from(c[1])]
    }
    fn max_current_mps(&self) -> f64 {
        self.max_current_mps
    }
    fn band_depth_range_m(
        &self,
        params: &auvplan_core::vehicle::VehicleParams,
        x: f64,
        y: f64,
    ) -> [f64; 2] {
        let (lo, hi) = self.world.band_depth_range_m(params, x as f32, y as f32);
        [f64::from(lo), f64::from(hi)]
    }
}

/// A mission that passed every check, with its world built when it has one.
#[derive(Debug, Clone)]
pub struct CheckedMission {
    pub file: MissionFile,
    pub world: Option<WorldModel>,
}

/// Load, validate and build the world: the mission, or every problem found.
pub fn load_valid_mission(path: &Path) -> Result<CheckedMission, MissionError> {
    let mut file = load_mission_file(path)?;
    let invalid = |mut problems: Vec<Problem>| {
        // In file order, so they read top to bottom alongside the file.
        problems.sort_by_key(|p| p.at);
        MissionError::Invalid {
            path: path.to_path_buf(),
            problems,
        }
    };
    let problems = validate(&file);
    if !problems.is_empty() {
        return Err(invalid(problems));
    }
    let Some(_) = &file.mission.world else {
        return Ok(CheckedMission { file, world: None });
    };
    let model = WorldModel::build(&file.mission)
        .map_err(|e| invalid(vec![file.problem(&e.path, e.message)]))?;
    let view = model
        .view()
        .map_err(|e| invalid(vec![file.problem(&e.path, e.message)]))?;
    let problems = validate_world(&file, &view);
    if !problems.is_empty() {
        return Err(invalid(problems));
    }
    file.mission
        .warnings
        .extend(model.data.warnings.iter().cloned());
    if let (Some(w), Some(v)) = (&file.mission.world, &file.mission.vehicle)
        && w.origin.is_some()
        && v.nav_uncertainty == 0.0
    {
        file.mission.warnings.push(
            "vehicle.nav_uncertainty is 0 for a mission placed on the chart (world.origin): a real vehicle's navigation always drifts; set it (m) so that visits and clearances leave room for it"
                .into(),
        );
    }
    if let Some(v) = &file.mission.vehicle {
        let warnings = loiter_room_warnings(&model.data.areas, &model.data.area_names, v);
        file.mission.warnings.extend(warnings);
    }
    Ok(CheckedMission {
        file,
        world: Some(model),
    })
}

/// Dwell areas too small for the vehicle's loiter: the planner circles inside the area
/// by the navigation margin, and a circle tighter than the vehicle's turn at cruise
/// cannot be flown.
fn loiter_room_warnings(
    areas: &[auvplan_core::world::AreaBox],
    names: &[String],
    v: &crate::schema::VehicleSpec,
) -> Vec<String> {
    let turn_rad_s = v.max_turn_rate.to_radians();
    if turn_rad_s.is_nan() || turn_rad_s <= 0.0 {
        return Vec::new();
    }
    let turn_m = v.cruise_speed / turn_rad_s;
    areas
        .iter()
        .zip(names)
        .filter(|(a, _)| a.dwell_s > 0.0)
        .filter_map(|(a, name)| {
            let room_m = f64::from(a.dwell_site().1) - v.nav_uncertainty;
            (room_m < 1.5 * turn_m).then(|| {
                format!(
                    "areas.{name}.dwell: the area's deepest inside point is {room_m:.1} m from                      its edge (less the navigation margin), and the vehicle turns on a                      circle of {turn_m:.1} m radius at cruise: a loiter inside it may not                      be found; make the area larger or the turn tighter"
                )
            })
        })
        .collect()
}
