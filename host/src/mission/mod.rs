//! Mission files: the TOML an operator writes (see DESIGN, "Mission files").
//!
//! `schema` is the serde mirror of the file; `load` adds file, line, column and field
//! path to every error; `validate` checks the world against the vehicle.

pub mod load;
pub mod schema;

pub use load::{
    LineCol, Locations, MissionError, MissionFile, Problem, load_mission, load_mission_file,
    parse_mission,
};
pub use schema::*;
