//! auvplan on the operator's laptop: mission files, the LTL compiler, table
//! compilation, planning, simulation, plots, benchmarks and exports.

pub mod link_host;
pub mod ltl;
pub mod mission;
pub mod sim;
pub mod world;
