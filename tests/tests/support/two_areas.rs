//! The two-area mission the end-to-end and no-allocation tests fly: a flat 600 m
//! world with a uniform current, `F a1 & F a2` (callers swap the spec).

/// The mission file's text.
pub const TWO_AREAS: &str = include_str!("../../../missions/test-worlds/two-areas.toml");
