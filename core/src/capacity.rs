//! The core's capacities: one vocabulary ([`Capacity`]) and the profiles that size a
//! vehicle computer ([`Profile`]).
//!
//! The `MAX_*` constants are the ceilings the wire types allow (ids are `u16`, labels
//! `u64`); section decoders check the tables against them, and a table compiled for a
//! larger core is rejected with the limit named. A [`Profile`] is one named set of
//! capacities at or below the ceilings: the vehicle is built or started for one, its
//! storage is sized from it, and an upload that needs more than it holds is refused
//! naming the capacity ([`Profile::check`]). Profiles are `const` values, so a
//! freestanding build can size statics with them (`[u8; SMALL.tables_bytes]`): a trait
//! with associated consts cannot size an array in generic code on stable Rust, and
//! const generics would put a dozen parameters on every storage type.

use core::fmt;

use crate::error::Section;
use crate::wire::wire_enum;

/// Propositions (areas of interest) a label can hold: one bit each in a `u64`.
pub const MAX_PROPS: usize = 64;
/// Longest proposition name, in bytes.
pub const MAX_NAME_LEN: usize = 32;
/// DFA states; state ids are `u16`.
pub const MAX_DFA_STATES: usize = 8192;
/// Parts of a compositional automaton ([`crate::composite`]); a tuple packs their
/// states into one `u64`.
pub const MAX_PARTS: usize = 64;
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
/// Samples of each current component (nx * ny * depths * times).
pub const MAX_CURRENT_SAMPLES: usize = 1 << 18;
/// Depth levels of the current field.
pub const MAX_CURRENT_DEPTHS: usize = 64;
/// Time slices of the current field.
pub const MAX_CURRENT_TIMES: usize = 1024;
/// Obstacles (spheres, boxes and prisms) in the world.
pub const MAX_OBSTACLES: usize = 64;
/// Areas of interest: one per proposition.
pub const MAX_AREAS: usize = MAX_PROPS;
/// Vertices of one polygon footprint (an area's or a prism obstacle's). A polygon is
/// stored inline (8 B a vertex), so this also sizes every `AreaBox` and `Obstacle`.
pub const MAX_POLYGON_VERTICES: usize = 32;
/// Polygon vertices in one world, all footprints together.
pub const MAX_POLYGON_POOL: usize = 1024;
/// Lanes of one survey pattern ([`crate::world::lanes`]); 8 B an end, 1 KiB a pattern.
pub const MAX_SURVEY_LANES: usize = 64;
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
/// Non-empty equivalence classes of the motion tree (class ids fit a `u16` slot).
pub const MAX_CLASSES: usize = 1 << 15;
/// Propagation steps of one plan.
pub const MAX_PLAN_STEPS: usize = 1 << 16;
/// Steering segments (tree edges) of one plan.
pub const MAX_PLAN_SEGMENTS: usize = 4096;
/// Composite tuples one search can reach: ids are `u16`, one value kept for "empty".
pub const MAX_TUPLES: usize = u16::MAX as usize;

wire_enum! {
    /// A capacity: of the tables (checked at upload) or of the planner's working storage
    /// (reported as exhausted when full). Wire ids (header needs, status messages) are
    /// stable; `ALL` is the report order; `name` is the lower-case name printed in
    /// errors, by `inspect` and in profile tables.
    #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
    pub enum Capacity: u8 (id, from_id, name) {
        Props = 1 => "propositions",
        DfaStates = 2 => "dfa_states",
        Letters = 3 => "letters",
        /// DFA states x letters: the dense table and the predecessor lists.
        DfaTransitions = 4 => "dfa_transitions",
        Regions = 5 => "regions",
        RegionEdges = 6 => "region_edges",
        RegionGridCells = 7 => "region_grid_cells",
        SeafloorCells = 8 => "seafloor_cells",
        CurrentSamples = 9 => "current_samples",
        Obstacles = 10 => "obstacles",
        Areas = 11 => "areas",
        /// DFA states x regions.
        AbstractStates = 12 => "abstract_states",
        /// Abstract states of the largest strongly connected part of the DFA, times
        /// regions: the heuristic's queue works one such layer at a time.
        LayerStates = 13 => "layer_states",
        TreeVertices = 14 => "tree_vertices",
        Classes = 15 => "classes",
        PlanSteps = 16 => "plan_steps",
        PlanSegments = 17 => "plan_segments",
        TablesBytes = 18 => "tables_bytes",
        /// Composite tuples the search reached, interned ([`crate::automaton`]).
        Tuples = 19 => "tuples",
    }
}

impl Capacity {
    /// The capacities a tables header declares (its `needs`).
    pub const HEADER: [Capacity; 4] = [
        Capacity::Props,
        Capacity::DfaStates,
        Capacity::Letters,
        Capacity::DfaTransitions,
    ];

    /// The tables section whose contents need this capacity.
    pub const fn section(self) -> Section {
        match self {
            Capacity::Props
            | Capacity::DfaStates
            | Capacity::Letters
            | Capacity::DfaTransitions => Section::Dfa,
            Capacity::SeafloorCells
            | Capacity::CurrentSamples
            | Capacity::Obstacles
            | Capacity::Areas => Section::World,
            Capacity::TablesBytes => Section::Header,
            _ => Section::Decomposition,
        }
    }
}

impl fmt::Display for Capacity {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// One named set of capacities: what a vehicle computer is built or started for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Profile {
    pub name: &'static str,
    pub props: usize,
    pub dfa_states: usize,
    pub letters: usize,
    pub dfa_transitions: usize,
    pub regions: usize,
    pub region_edges: usize,
    pub region_grid_cells: usize,
    pub seafloor_cells: usize,
    pub current_samples: usize,
    pub obstacles: usize,
    pub areas: usize,
    pub abstract_states: usize,
    pub layer_states: usize,
    pub tree_vertices: usize,
    pub classes: usize,
    pub plan_steps: usize,
    pub plan_segments: usize,
    /// Bytes of one tables buffer. The vehicle has two on every profile: an upload is
    /// copied into and validated in the second, so it never touches the mission in
    /// the first until it is accepted.
    pub tables_bytes: usize,
    /// Composite tuples one search can reach ([`Capacity::Tuples`]).
    pub tuples: usize,
}

/// Today's ceilings: every limit at its `MAX_*`.
pub const LARGE: Profile = Profile {
    name: "large",
    props: MAX_PROPS,
    dfa_states: MAX_DFA_STATES,
    letters: MAX_LETTERS,
    dfa_transitions: MAX_DFA_TRANSITIONS,
    regions: MAX_REGIONS,
    region_edges: MAX_REGION_EDGES,
    region_grid_cells: MAX_REGION_GRID_CELLS,
    seafloor_cells: MAX_GRID_CELLS,
    current_samples: MAX_CURRENT_SAMPLES,
    obstacles: MAX_OBSTACLES,
    areas: MAX_AREAS,
    abstract_states: MAX_ABSTRACT_STATES,
    layer_states: MAX_ABSTRACT_STATES,
    tree_vertices: MAX_TREE_VERTICES,
    classes: MAX_CLASSES,
    plan_steps: MAX_PLAN_STEPS,
    plan_segments: MAX_PLAN_SEGMENTS,
    tables_bytes: MAX_TABLES_BYTES,
    tuples: MAX_TUPLES,
};

/// A Linux single-board computer's share, at most 8 MiB in all: a 10-area coverage
/// mission as one DFA (1,024 DFA states x about 640 regions), or 30 areas as a
/// composite (tuples interned as the search meets them: a few dozen).
pub const MEDIUM: Profile = Profile {
    name: "medium",
    props: 32,
    dfa_states: 2048,
    letters: 256,
    dfa_transitions: 1 << 15,
    regions: 1024,
    region_edges: 1 << 14,
    region_grid_cells: 1 << 16,
    seafloor_cells: 1 << 15,
    current_samples: 1 << 16,
    obstacles: MAX_OBSTACLES,
    areas: 32,
    abstract_states: 704_512,
    layer_states: 1 << 14,
    tree_vertices: 8192,
    classes: 4096,
    plan_steps: 8192,
    plan_segments: 1024,
    tables_bytes: 256 << 10,
    tuples: 2048,
};

/// An STM32H743-class computer, at most 1 MiB in all: up to 5 areas.
pub const SMALL: Profile = Profile {
    name: "small",
    props: 8,
    dfa_states: 64,
    letters: 64,
    dfa_transitions: 1024,
    regions: 768,
    region_edges: 1 << 13,
    region_grid_cells: 1 << 15,
    seafloor_cells: 1 << 14,
    current_samples: 1 << 15,
    obstacles: 16,
    areas: 8,
    abstract_states: 20_480,
    layer_states: 2048,
    tree_vertices: 1536,
    classes: 1024,
    plan_steps: 2560,
    plan_segments: 512,
    tables_bytes: 180 << 10,
    // No composite reaches it: the compiler takes one only past 32,768 product
    // states, more parts than its propositions can make.
    tuples: 0,
};

/// The shipped profiles, smallest first.
pub const PROFILES: [Profile; 3] = [SMALL, MEDIUM, LARGE];

/// A capacity the tables need more of than a profile holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Exceeded {
    pub capacity: Capacity,
    pub need: usize,
    pub limit: usize,
}

impl fmt::Display for Exceeded {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{} {} exceeds the profile's {}",
            self.capacity, self.need, self.limit
        )
    }
}

/// A profile name that is not one of [`PROFILES`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct UnknownProfile<'a>(pub &'a str);

impl fmt::Display for UnknownProfile<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "unknown profile {:?}: expected one of ", self.0)?;
        for (i, p) in PROFILES.iter().enumerate() {
            if i > 0 {
                f.write_str(", ")?;
            }
            f.write_str(p.name)?;
        }
        Ok(())
    }
}

impl Profile {
    /// The shipped profile called `name`.
    pub fn by_name(name: &str) -> Option<&'static Profile> {
        PROFILES.iter().find(|p| p.name == name)
    }

    /// [`Profile::by_name`] for a command-line argument: the error names the choices.
    pub fn parse(name: &str) -> Result<&'static Profile, UnknownProfile<'_>> {
        Profile::by_name(name).ok_or(UnknownProfile(name))
    }

    /// The profile's limit for `c`.
    pub const fn limit(&self, c: Capacity) -> usize {
        match c {
            Capacity::Props => self.props,
            Capacity::DfaStates => self.dfa_states,
            Capacity::Letters => self.letters,
            Capacity::DfaTransitions => self.dfa_transitions,
            Capacity::Regions => self.regions,
            Capacity::RegionEdges => self.region_edges,
            Capacity::RegionGridCells => self.region_grid_cells,
            Capacity::SeafloorCells => self.seafloor_cells,
            Capacity::CurrentSamples => self.current_samples,
            Capacity::Obstacles => self.obstacles,
            Capacity::Areas => self.areas,
            Capacity::AbstractStates => self.abstract_states,
            Capacity::LayerStates => self.layer_states,
            Capacity::TreeVertices => self.tree_vertices,
            Capacity::Classes => self.classes,
            Capacity::PlanSteps => self.plan_steps,
            Capacity::PlanSegments => self.plan_segments,
            Capacity::TablesBytes => self.tables_bytes,
            Capacity::Tuples => self.tuples,
        }
    }

    /// Every capacity of `needs` (capacity, need) the profile is too small for.
    pub fn exceeded<'p, I>(&'p self, needs: I) -> impl Iterator<Item = Exceeded> + 'p
    where
        I: IntoIterator<Item = (Capacity, usize)>,
        I::IntoIter: 'p,
    {
        needs.into_iter().filter_map(move |(capacity, need)| {
            let limit = self.limit(capacity);
            (need > limit).then_some(Exceeded {
                capacity,
                need,
                limit,
            })
        })
    }

    /// The first capacity of `needs` the profile is too small for.
    pub fn check<I>(&self, needs: I) -> Result<(), Exceeded>
    where
        I: IntoIterator<Item = (Capacity, usize)>,
    {
        match self.exceeded(needs).next() {
            Some(e) => Err(e),
            None => Ok(()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn profiles_are_within_the_ceilings_and_ordered() {
        for c in Capacity::ALL {
            assert!(LARGE.limit(c) >= MEDIUM.limit(c), "{c}");
            assert!(MEDIUM.limit(c) >= SMALL.limit(c), "{c}");
        }
        for p in PROFILES {
            assert!(p.classes <= MAX_CLASSES && p.layer_states <= p.abstract_states);
            assert_eq!(Profile::by_name(p.name).map(|q| q.name), Some(p.name));
        }
        assert!(Profile::by_name("huge").is_none());
    }

    #[test]
    fn ids_are_unique_and_round_trip() {
        for c in Capacity::ALL {
            assert_eq!(Capacity::from_id(c.id()), Some(c));
            assert_eq!(Capacity::ALL.iter().filter(|d| d.id() == c.id()).count(), 1);
        }
        assert_eq!(Capacity::from_id(0), None);
    }

    #[test]
    fn check_names_the_first_exceeded() {
        let needs = [(Capacity::Regions, 10), (Capacity::DfaStates, 100)];
        assert_eq!(
            SMALL.check(needs),
            Err(Exceeded {
                capacity: Capacity::DfaStates,
                need: 100,
                limit: 64
            })
        );
        assert_eq!(MEDIUM.check(needs), Ok(()));
    }
}
