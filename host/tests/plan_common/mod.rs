//! The planner tests' and benchmark's seeded missions: one generator, in
//! `auvplan::mission::generate::seeded`.
#![allow(unused_imports)]

pub use auvplan::mission::generate::seeded::{Spec, ompl, paper, spec_text};
