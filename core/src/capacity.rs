//! The core's compile-time capacities. The table sizes (propositions to regions and
//! their edges, grid cells, current samples, tables bytes) are checked at decode, and a
//! table compiled for a larger core is rejected with the limit named. The rest
//! (abstract states, tree vertices, classes, plan steps and segments) bound the
//! planner's working storage, which the caller hands in; the planner reports a full
//! one as capacity exhausted rather than overrunning it.

/// Propositions (areas of interest) a label can hold: one bit each in a `u64`.
pub const MAX_PROPS: usize = 64;
/// Longest proposition name, in bytes.
pub const MAX_NAME_LEN: usize = 32;
/// DFA states; state ids are `u16`.
pub const MAX_DFA_STATES: usize = 8192;
/// Letters (label bit sets) in the world's alphabet.
pub const MAX_LETTERS: usize = 4096;
/// Entries of the dense DFA transition table (states x letters).
pub const MAX_DFA_TRANSITIONS: usize = 1 << 20;
/// Sections in one tables file.
pub const MAX_SECTIONS: usize = 16;
/// Largest tables file the vehicle accepts, in bytes.
pub const MAX_TABLES_BYTES: usize = 16 << 20;
/// Samples of the seafloor grid (nx * ny): 256 x 256, 256 KiB of f32.
pub const MAX_GRID_CELLS: usize = 1 << 16;
/// Samples of each current component (nx * ny * depths * times): 1 MiB of f32 each.
pub const MAX_CURRENT_SAMPLES: usize = 1 << 18;
/// Depth levels of the current field.
pub const MAX_CURRENT_DEPTHS: usize = 64;
/// Time slices of the current field.
pub const MAX_CURRENT_TIMES: usize = 1024;
/// Obstacles (spheres and boxes) in the world.
pub const MAX_OBSTACLES: usize = 64;
/// Areas of interest: one per proposition.
pub const MAX_AREAS: usize = MAX_PROPS;
/// Regions of the decomposition; region ids are `u16` (`u16::MAX` means "none").
pub const MAX_REGIONS: usize = 8192;
/// Directed adjacency entries of the decomposition (twice the undirected edges).
pub const MAX_REGION_EDGES: usize = 1 << 17;
/// Cells of the decomposition's point-to-region grid.
pub const MAX_REGION_GRID_CELLS: usize = 1 << 20;
/// Abstract states <z, r> (DFA states x regions) the heuristic is computed over.
pub const MAX_ABSTRACT_STATES: usize = 1 << 21;
/// Motion-tree vertices.
pub const MAX_TREE_VERTICES: usize = 1 << 16;
/// Non-empty equivalence classes of the motion tree.
pub const MAX_CLASSES: usize = 1 << 15;
/// Propagation steps of one plan.
pub const MAX_PLAN_STEPS: usize = 1 << 16;
/// Steering segments (tree edges) of one plan.
pub const MAX_PLAN_SEGMENTS: usize = 4096;
