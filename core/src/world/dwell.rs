//! Dwell tasks: an area whose proposition holds once the vehicle has been inside it for
//! its dwell time without leaving, at that one step and at no other.
//!
//! The accounting is a pure function of the step labels a path takes (the areas the
//! vehicle is surely inside, after the navigation margin and deadlines), so the
//! planner, the verifier and the vehicle computer count a dwell the same way. One dwell
//! is timed at a time: in overlapping dwell areas the lowest-numbered one counts.

use serde::{Deserialize, Serialize};

use crate::dfa::Label;

/// No dwell area: [`Dwell::area`] outside any.
pub const NO_DWELL_AREA: u8 = u8::MAX;

/// Relative slack on the dwell time: step times are sums of `dt`.
const DWELL_SLACK: f32 = 1.0e-4;

/// The dwell accounting at a step.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Dwell {
    /// The dwell area the vehicle is inside ([`NO_DWELL_AREA`] for none).
    pub area: u8,
    /// Mission time of the first step of this stay, s.
    pub since_s: f32,
    /// The dwell of this stay completed (its proposition held once): it does not
    /// hold again until the vehicle leaves and comes back.
    pub done: bool,
    /// It completed at this very step: the proposition holds here.
    pub fired: bool,
}

impl Default for Dwell {
    fn default() -> Self {
        Dwell::OUTSIDE
    }
}

/// The dwell areas of a world: which areas are tasks, and for how long.
pub trait DwellAreas {
    /// The areas (bit `i`) with a dwell time.
    fn dwell_areas(&self) -> Label;
    /// Area `i`'s dwell time, s (0 for none).
    fn dwell_s(&self, i: usize) -> f32;
}

impl Dwell {
    /// Outside every dwell area (a launch, or a world without dwells).
    pub const OUTSIDE: Dwell = Dwell {
        area: NO_DWELL_AREA,
        since_s: 0.0,
        done: false,
        fired: false,
    };

    /// Whether a stay is being timed.
    #[inline]
    pub fn inside(&self) -> bool {
        self.area != NO_DWELL_AREA
    }

    /// Time of this stay so far at `t_s`, s (0 outside).
    #[inline]
    pub fn held_s(&self, t_s: f32) -> f32 {
        if self.inside() {
            (t_s - self.since_s).max(0.0)
        } else {
            0.0
        }
    }

    /// The accounting after the step at `t_s` whose step label (the areas surely
    /// inside) is `label`, and the label the trace takes there ([`Dwell::label`]).
    #[inline]
    pub fn after<W: DwellAreas + ?Sized>(self, w: &W, t_s: f32, label: Label) -> (Dwell, Label) {
        let mask = w.dwell_areas();
        if mask == 0 {
            return (self, label);
        }
        let inside = label & mask;
        let mut d = self;
        d.fired = false;
        let still = d.inside() && u32::from(d.area) < 64 && inside & (1u64 << d.area) != 0;
        if !still {
            d = match inside {
                0 => Dwell::OUTSIDE,
                m => Dwell {
                    area: m.trailing_zeros() as u8,
                    since_s: t_s,
                    done: false,
                    fired: false,
                },
            };
        }
        if d.inside() && !d.done {
            let need = w.dwell_s(usize::from(d.area));
            if t_s - d.since_s >= need * (1.0 - DWELL_SLACK) {
                d.done = true;
                d.fired = true;
            }
        }
        (d, d.label(w, label))
    }

    /// The trace label at the step this accounting is for: the dwell areas' bits of
    /// the step label replaced by the completion event. A plan rooted mid-mission
    /// reads its first label this way from the vehicle's own accounting there (the
    /// root's label cannot see how long the vehicle has been inside).
    #[inline]
    pub fn label<W: DwellAreas + ?Sized>(&self, w: &W, label: Label) -> Label {
        let mask = w.dwell_areas();
        let event = if self.fired && u32::from(self.area) < 64 {
            1u64 << self.area
        } else {
            0
        };
        (label & !mask) | (event & mask)
    }
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;

    struct Two;
    impl DwellAreas for Two {
        fn dwell_areas(&self) -> Label {
            0b110
        }
        fn dwell_s(&self, i: usize) -> f32 {
            [0.0, 10.0, 5.0][i]
        }
    }

    /// Runs labels at 1 s steps; returns the trace labels.
    fn trace(labels: &[Label]) -> std::vec::Vec<Label> {
        let mut d = Dwell::OUTSIDE;
        labels
            .iter()
            .enumerate()
            .map(|(k, &l)| {
                let (n, out) = d.after(&Two, k as f32, l);
                d = n;
                out
            })
            .collect()
    }

    #[test]
    fn the_proposition_holds_once_at_the_step_the_dwell_completes() {
        // Inside area 1 from t = 2 to t = 14: complete at t = 12, once.
        let labels: std::vec::Vec<Label> = (0..16)
            .map(|k| if (2..=14).contains(&k) { 0b011 } else { 0b001 })
            .collect();
        let out = trace(&labels);
        for (k, l) in out.iter().enumerate() {
            assert_eq!(l & 0b001, 0b001, "a plain area passes through");
            assert_eq!(l & 0b010 != 0, k == 12, "step {k}: {l:#b}");
        }
    }

    #[test]
    fn leaving_restarts_the_clock_and_a_short_stay_never_counts() {
        // 9 s inside, out one step, 9 s inside: never 10 s without leaving.
        let labels: std::vec::Vec<Label> = (0..22)
            .map(|k| if k == 10 || k == 21 { 0 } else { 0b010 })
            .collect();
        assert!(trace(&labels).iter().all(|l| l & 0b010 == 0));
        // Back again for long enough: it holds again, once per stay.
        let labels: std::vec::Vec<Label> =
            (0..30).map(|k| if k == 12 { 0 } else { 0b010 }).collect();
        let hits: std::vec::Vec<usize> = trace(&labels)
            .iter()
            .enumerate()
            .filter(|(_, l)| *l & 0b010 != 0)
            .map(|(k, _)| k)
            .collect();
        assert_eq!(hits, [10, 23]);
    }

    #[test]
    fn overlapping_dwells_time_the_lowest_area() {
        // Inside 1 and 2 at once for 12 s: area 1 completes at t = 10; area 2 is not
        // timed while area 1 is.
        let labels = [0b110; 13];
        let out = trace(&labels);
        assert_eq!(out.iter().filter(|l| **l & 0b010 != 0).count(), 1);
        assert!(out.iter().all(|l| l & 0b100 == 0));
    }

    #[test]
    fn a_world_without_dwells_leaves_labels_alone() {
        struct None_;
        impl DwellAreas for None_ {
            fn dwell_areas(&self) -> Label {
                0
            }
            fn dwell_s(&self, _: usize) -> f32 {
                0.0
            }
        }
        let (d, l) = Dwell::OUTSIDE.after(&None_, 3.0, 0b111);
        assert_eq!((d, l), (Dwell::OUTSIDE, 0b111));
    }
}
