//! Mission files: the TOML an operator writes (see DESIGN, "Mission files").
//!
//! `schema` is the serde mirror of the file; `load` adds file, line, column and field
//! path to every error; `validate` checks the world against the vehicle.

pub mod generate;
pub mod load;
pub mod schema;
pub mod validate;

pub use load::{
    LineCol, Locations, MissionError, MissionFile, Problem, load_mission, load_mission_file,
    parse_mission,
};
pub use schema::*;
pub use validate::{AnalyticWorld, WorldQuery, validate};

use std::path::Path;

/// The world model for a mission's geometric checks and plots, when this build can
/// make one for its seafloor and currents kinds.
pub fn world_query(file: &MissionFile) -> Option<Box<dyn WorldQuery>> {
    let w = file.mission.world.as_ref()?;
    AnalyticWorld::from_spec(w).map(|a| Box::new(a) as Box<dyn WorldQuery>)
}

/// Load and validate: the mission, or every problem found.
pub fn load_valid_mission(path: &Path) -> Result<MissionFile, MissionError> {
    let file = load_mission_file(path)?;
    let world = world_query(&file);
    let problems = validate(&file, world.as_deref());
    if problems.is_empty() {
        Ok(file)
    } else {
        Err(MissionError::Invalid {
            path: path.to_path_buf(),
            problems,
        })
    }
}
