//! Fixed-memory LTL task and motion planner core for autonomous underwater vehicles.
//!
//! The core is the part of auvplan that runs on the vehicle computer. It is `no_std`,
//! never allocates, never reads a clock and never panics on any input. It is layered
//! bottom-up: [`le`] gives checked little-endian views over table bytes; [`tables`]
//! decodes and validates an uploaded tables file (header, sections, CRC32) into
//! borrowed views; [`dfa`] steps the mission automaton one letter at a time; the world
//! model (seafloor, currents, obstacles, areas), the vehicle model, the abstraction
//! heuristic and the motion-tree planner build on those views, with every piece of
//! working storage handed in by the caller.
#![no_std]
#![forbid(unsafe_code)]
#![cfg_attr(
    not(test),
    deny(
        clippy::unwrap_used,
        clippy::expect_used,
        clippy::panic,
        clippy::indexing_slicing,
        clippy::unreachable,
        clippy::todo,
        clippy::unimplemented
    )
)]

pub mod automaton;
pub mod capacity;
pub mod composite;
pub mod decomposition;
pub mod dfa;
pub mod error;
pub mod le;
pub mod link;
pub mod math;
pub mod planner;
pub mod tables;
pub mod vehicle;
mod wire;
pub mod world;

pub use error::{DecodeError, DecodeErrorKind, Section};
