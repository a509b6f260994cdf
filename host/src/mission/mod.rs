//! Mission files: the TOML an operator writes (see DESIGN, "Mission files").
//!
//! `schema` is the serde mirror of the file; loading adds file, line, column and field
//! path to every error; validation checks the world against the vehicle.

pub mod schema;

pub use schema::*;
