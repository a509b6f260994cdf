//! auvplan on the operator's laptop: mission files, the LTL compiler, table
//! compilation, planning, simulation, plots, benchmarks and exports.

pub mod bench;
pub mod check;
pub mod compile;
pub mod decompose;
pub mod error;
pub mod export;
pub mod geo;
pub mod grid;
pub mod import;
pub mod link_host;
pub mod ltl;
pub mod mission;
pub mod net_host;
pub mod pipeline;
pub mod plan;
pub mod plot;
pub mod profile;
pub mod render;
pub mod run;
pub mod schema;
pub mod sim;
pub mod sink;
pub mod svg;
pub mod tour;
pub mod world;
