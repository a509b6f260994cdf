//! The planner's storage, sized from a capacity profile: [`Sizes`] says how long each
//! buffer is (a `const fn`, so a freestanding build sizes statics with it), and, with
//! the `alloc` feature, [`OwnedStorage`] holds them on the heap for the host, the
//! emulated vehicle computer and tests: one owner, one budget.

use crate::capacity::Profile;
use crate::composite::Composite;
use crate::decomposition::Decomposition;
use crate::dfa::Dfa;

/// The length of every planner buffer.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Sizes {
    /// `h` and `slot`.
    pub abstract_states: usize,
    /// The heuristic's queue (one DFA component's layer).
    pub layer_states: usize,
    /// Region letters.
    pub regions: usize,
    /// DFA component arrays.
    pub dfa_states: usize,
    /// DFA predecessor lists.
    pub dfa_transitions: usize,
    pub tree_vertices: usize,
    pub classes: usize,
    pub plan_steps: usize,
    pub plan_segments: usize,
    /// Words of lead-following storage (0 for the class guide).
    pub lead_words: usize,
    /// Composite tuples the interner holds (0 for a single DFA's tables).
    pub tuples: usize,
}

impl Sizes {
    /// Every buffer at `p`'s capacities (the class guide).
    pub const fn of(p: &Profile) -> Sizes {
        Sizes {
            abstract_states: p.abstract_states,
            layer_states: p.layer_states,
            regions: p.regions,
            dfa_states: p.dfa_states,
            dfa_transitions: p.dfa_transitions,
            tree_vertices: p.tree_vertices,
            classes: p.classes,
            plan_steps: p.plan_steps,
            plan_segments: p.plan_segments,
            lead_words: 0,
            tuples: p.tuples,
        }
    }

    /// The interner's hash index: the least power of two above `tuples` (0 without).
    pub const fn tuple_index(&self) -> usize {
        if self.tuples == 0 {
            0
        } else {
            (self.tuples + 1).next_power_of_two()
        }
    }

    /// The buffers `comp` x `dec` need (the tour guide's in the abstraction's, the
    /// class hash table twice the classes), the search at `p`'s capacities.
    pub fn for_composite(comp: &Composite<'_>, dec: &Decomposition<'_>, p: &Profile) -> Sizes {
        let (h, queue, part_states) = super::tour_guide::guide_sizes(comp, dec.num_regions());
        Sizes {
            abstract_states: h.max((2 * p.classes).next_power_of_two()),
            layer_states: queue,
            regions: 0,
            dfa_states: 0,
            dfa_transitions: part_states,
            ..Sizes::of(p)
        }
    }

    /// The abstraction exactly as `dfa` x `dec` need it, the search at `p`'s
    /// capacities: what a host run that has the tables in hand allocates.
    pub fn for_tables(dfa: &Dfa<'_>, dec: &Decomposition<'_>, p: &Profile) -> Sizes {
        let na = dfa.num_states().saturating_mul(dec.num_regions());
        Sizes {
            abstract_states: na,
            // The vehicle's queue: over every abstract state where the profile has room
            // (Dial's ring), else one layer at a time; the host takes the same path.
            layer_states: na.min(p.layer_states),
            regions: dec.num_regions(),
            dfa_states: dfa.num_states(),
            dfa_transitions: dfa.num_states().saturating_mul(dfa.num_letters()),
            tuples: 0,
            ..Sizes::of(p)
        }
    }

    /// With the lead-following storage the lead guide needs.
    pub const fn with_lead(self) -> Sizes {
        Sizes {
            lead_words: super::LEAD_WORDS_PER_STATE * self.abstract_states,
            ..self
        }
    }

    /// (what, count, bytes) of every buffer.
    pub const fn rows(&self) -> [(&'static str, usize, usize); 17] {
        use core::mem::size_of;
        let s = self;
        [
            (
                "abstraction h (abstract_states)",
                s.abstract_states,
                s.abstract_states * 4,
            ),
            (
                "class slot (abstract_states)",
                s.abstract_states,
                s.abstract_states * 4,
            ),
            (
                "heuristic queue (layer_states)",
                s.layer_states,
                s.layer_states * 4,
            ),
            ("region letters (regions)", s.regions, s.regions * 2),
            (
                "DFA components (dfa_states)",
                s.dfa_states,
                s.dfa_states * 2,
            ),
            (
                "DFA component order (dfa_states)",
                s.dfa_states,
                s.dfa_states * 2,
            ),
            (
                "DFA component starts (dfa_states+1)",
                s.dfa_states + 1,
                (s.dfa_states + 1) * 2,
            ),
            (
                "DFA component search (5 x dfa_states)",
                5 * s.dfa_states,
                5 * s.dfa_states * 4,
            ),
            (
                "DFA predecessor offsets (dfa_transitions+1)",
                s.dfa_transitions + 1,
                (s.dfa_transitions + 1) * 4,
            ),
            (
                "DFA predecessors (dfa_transitions)",
                s.dfa_transitions,
                s.dfa_transitions * 2,
            ),
            (
                "tree vertices (tree_vertices)",
                s.tree_vertices,
                s.tree_vertices * size_of::<super::Vertex>(),
            ),
            (
                "tree classes (classes)",
                s.classes,
                s.classes * size_of::<super::Class>(),
            ),
            (
                "plan steps (plan_steps)",
                s.plan_steps,
                s.plan_steps * size_of::<super::PlanStep>(),
            ),
            (
                "plan segments and candidates (2 x plan_segments)",
                2 * s.plan_segments,
                2 * s.plan_segments * size_of::<super::Segment>(),
            ),
            (
                "lead following (lead words)",
                s.lead_words,
                s.lead_words * 4,
            ),
            ("composite tuples (tuples)", s.tuples, s.tuples * 8),
            (
                "composite tuple index (tuple index)",
                s.tuple_index(),
                s.tuple_index() * 2,
            ),
        ]
    }

    /// Total bytes.
    pub fn bytes(&self) -> usize {
        self.rows().iter().map(|r| r.2).sum()
    }
}

#[cfg(any(test, feature = "alloc"))]
mod owned {
    extern crate alloc;
    use alloc::vec;
    use alloc::vec::Vec;

    use super::Sizes;
    use crate::automaton::InternerStorage;
    use crate::dfa::ComponentStorage;
    use crate::planner::{
        AbstractionStorage, Class, PlanStep, PlanStorage, PlannerStorage, Segment, Vertex,
    };

    /// Every planner buffer on the heap, allocated once at [`Sizes`].
    #[derive(Debug)]
    pub struct OwnedStorage {
        pub sizes: Sizes,
        pub h: Vec<f32>,
        pub slot: Vec<u32>,
        pub heap: Vec<u32>,
        pub region_letter: Vec<u16>,
        pub component: Vec<u16>,
        pub order: Vec<u16>,
        pub component_start: Vec<u16>,
        pub component_scratch: Vec<u32>,
        pub pred_start: Vec<u32>,
        pub pred: Vec<u16>,
        pub vertices: Vec<Vertex>,
        pub classes: Vec<Class>,
        pub steps: Vec<PlanStep>,
        pub segments: Vec<Segment>,
        pub scratch: Vec<Segment>,
        pub lead: Vec<u32>,
        pub tuples: Vec<u64>,
        pub tuple_index: Vec<u16>,
        pub tuples_len: u32,
    }

    impl OwnedStorage {
        pub fn new(s: Sizes) -> Self {
            OwnedStorage {
                sizes: s,
                h: vec![0.0; s.abstract_states],
                slot: vec![0; s.abstract_states],
                heap: vec![0; s.layer_states],
                region_letter: vec![0; s.regions],
                component: vec![0; s.dfa_states],
                order: vec![0; s.dfa_states],
                component_start: vec![0; s.dfa_states + 1],
                component_scratch: vec![0; 5 * s.dfa_states],
                pred_start: vec![0; s.dfa_transitions + 1],
                pred: vec![0; s.dfa_transitions],
                vertices: vec![Vertex::default(); s.tree_vertices],
                classes: vec![Class::default(); s.classes],
                steps: vec![PlanStep::default(); s.plan_steps],
                segments: vec![Segment::default(); s.plan_segments],
                scratch: vec![Segment::default(); s.plan_segments],
                lead: vec![0; s.lead_words],
                tuples: vec![0; s.tuples],
                tuple_index: vec![0; s.tuple_index()],
                tuples_len: 0,
            }
        }

        /// The storage the planner borrows.
        pub fn storage(&mut self) -> PlannerStorage<'_> {
            self.split().0
        }

        /// The planner's storage and the composite interner's, borrowed together.
        pub fn split(&mut self) -> (PlannerStorage<'_>, InternerStorage<'_>) {
            let interner = InternerStorage {
                tuples: &mut self.tuples,
                index: &mut self.tuple_index,
                len: &mut self.tuples_len,
            };
            let planner = PlannerStorage {
                abstraction: AbstractionStorage {
                    h: &mut self.h,
                    slot: &mut self.slot,
                    heap: &mut self.heap,
                    components: ComponentStorage {
                        component: &mut self.component,
                        order: &mut self.order,
                        start: &mut self.component_start,
                        scratch: &mut self.component_scratch,
                    },
                    region_letter: &mut self.region_letter,
                    pred_start: &mut self.pred_start,
                    pred: &mut self.pred,
                },
                vertices: &mut self.vertices,
                classes: &mut self.classes,
                plan: PlanStorage {
                    steps: &mut self.steps,
                    segments: &mut self.segments,
                    scratch: &mut self.scratch,
                },
                lead: &mut self.lead,
            };
            (planner, interner)
        }

        /// Bytes held (the same as `sizes.bytes()`).
        pub fn bytes(&self) -> usize {
            self.sizes.bytes()
        }
    }
}

#[cfg(any(test, feature = "alloc"))]
pub use owned::OwnedStorage;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::capacity::{MEDIUM, SMALL};

    #[test]
    fn rows_count_what_owned_storage_holds() {
        for p in [SMALL, MEDIUM] {
            let s = Sizes::of(&p).with_lead();
            let o = OwnedStorage::new(s);
            let held = o.h.len() * 4
                + o.slot.len() * 4
                + o.heap.len() * 4
                + o.region_letter.len() * 2
                + (o.component.len() + o.order.len() + o.component_start.len()) * 2
                + o.component_scratch.len() * 4
                + o.pred_start.len() * 4
                + o.pred.len() * 2
                + core::mem::size_of_val(&o.vertices[..])
                + core::mem::size_of_val(&o.classes[..])
                + core::mem::size_of_val(&o.steps[..])
                + core::mem::size_of_val(&o.segments[..])
                + core::mem::size_of_val(&o.scratch[..])
                + o.lead.len() * 4
                + o.tuples.len() * 8
                + o.tuple_index.len() * 2;
            assert_eq!(held, s.bytes(), "{}", p.name);
        }
    }
}
