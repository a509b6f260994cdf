//! Tasks on areas: a dwell (the area's proposition holds once the vehicle has been
//! inside it for its dwell time without leaving) and a survey (it holds once the
//! vehicle has flown every lane of the area's lawnmower pattern), each at that one
//! step and at no other.
//!
//! The accounting is a pure function of the path (its step labels, the areas the
//! vehicle is surely inside, and its positions), so the planner, the verifier, the
//! vehicle computer and the judge on the truth count a task the same way. One task is
//! in progress at a time; a dwell area the vehicle is inside takes precedence, and in
//! overlapping dwell areas the lowest-numbered one counts.
//!
//! A survey starts where the vehicle comes within the reach of one of its pattern's
//! four entry corners ([`Entry`]), which fixes the entry; each waypoint then counts
//! when the vehicle comes within the reach of it, in order, and on a lane (from its
//! first end to its second) the vehicle must stay within the lane tolerance of its
//! line, or the survey is dropped and starts over. Turns between lanes are free.

use serde::{Deserialize, Serialize};

use crate::dfa::Label;

use super::lanes::Entry;

/// No task area: [`Task::area`] outside any.
pub const NO_TASK_AREA: u8 = u8::MAX;

/// Relative slack on the dwell time: step times are sums of `dt`.
const DWELL_SLACK: f32 = 1.0e-4;

/// The task accounting at a step (8 B).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Task {
    /// The task area in progress ([`NO_TASK_AREA`] for none).
    pub area: u8,
    /// A survey: the next waypoint of its pattern. A dwell: 1 once the stay's dwell
    /// completed (it does not hold again until the vehicle leaves and comes back).
    pub next: u8,
    /// A survey's entry ([`Entry::code`]).
    pub entry: u8,
    /// The task completed at this very step: the proposition holds here.
    pub fired: bool,
    /// A dwell: mission time of the first step of this stay, s.
    pub since_s: f32,
}

impl Default for Task {
    fn default() -> Self {
        Task::OUTSIDE
    }
}

/// The task areas of a world: which areas have a task, and its parameters.
pub trait TaskAreas {
    /// The areas (bit `i`) with a dwell time.
    fn dwell_areas(&self) -> Label;
    /// Area `i`'s dwell time, s (0 for none).
    fn dwell_s(&self, i: usize) -> f32;
    /// The areas (bit `i`) with a survey.
    fn survey_areas(&self) -> Label {
        0
    }
    /// Waypoint `k` of area `i`'s survey pattern flown from `entry`.
    fn survey_waypoint(&self, _i: usize, _entry: Entry, _k: usize) -> Option<[f32; 2]> {
        None
    }
    /// Waypoints of area `i`'s pattern (2 per lane).
    fn survey_waypoints(&self, _i: usize) -> usize {
        0
    }
    /// Whether (x, y) is near enough area `i`'s box for an entry corner to be in
    /// reach (a cheap test before the corners are computed).
    fn survey_near(&self, _i: usize, _xy: [f32; 2]) -> bool {
        false
    }
    /// How near a waypoint counts as reached, m.
    fn survey_reach_m(&self) -> f32 {
        SURVEY_REACH_M
    }
    /// How far off a lane's line the vehicle may fly it, m.
    fn survey_tolerance_m(&self, _i: usize) -> f32 {
        0.0
    }
}

/// The planner's reach of a waypoint, m (its `reach_radius_m`).
pub const SURVEY_REACH_M: f32 = 3.0;

#[inline]
fn bit(area: u8) -> u64 {
    if area < 64 { 1u64 << area } else { 0 }
}

#[inline]
fn within(a: [f32; 2], b: [f32; 2], r: f32) -> bool {
    let (dx, dy) = (a[0] - b[0], a[1] - b[1]);
    dx * dx + dy * dy <= r * r
}

/// Distance from `p` to the line through `a` and `b` (to `a` when they coincide), m.
fn line_distance(a: [f32; 2], b: [f32; 2], p: [f32; 2]) -> f32 {
    let e = [b[0] - a[0], b[1] - a[1]];
    let len = libm::hypotf(e[0], e[1]);
    if len > 0.0 {
        ((p[0] - a[0]) * e[1] - (p[1] - a[1]) * e[0]).abs() / len
    } else {
        libm::hypotf(p[0] - a[0], p[1] - a[1])
    }
}

impl Task {
    /// No task in progress (a launch, or a world without tasks).
    pub const OUTSIDE: Task = Task {
        area: NO_TASK_AREA,
        next: 0,
        entry: 0,
        fired: false,
        since_s: 0.0,
    };

    /// Whether a task is in progress (a stay timed, or a survey flown).
    #[inline]
    pub fn inside(&self) -> bool {
        self.area != NO_TASK_AREA
    }

    /// A dwell: whether this stay's dwell completed.
    #[inline]
    pub fn done(&self) -> bool {
        self.next != 0
    }

    /// A dwell: time of this stay so far at `t_s`, s (0 outside).
    #[inline]
    pub fn held_s(&self, t_s: f32) -> f32 {
        if self.inside() {
            (t_s - self.since_s).max(0.0)
        } else {
            0.0
        }
    }

    /// The accounting after the step to (x, y) at `t_s` whose step label (the areas
    /// surely inside) is `label`, and the label the trace takes there
    /// ([`Task::label`]).
    #[inline]
    pub fn after<W: TaskAreas + ?Sized>(
        self,
        w: &W,
        xy: [f32; 2],
        t_s: f32,
        label: Label,
    ) -> (Task, Label) {
        let (dwells, surveys) = (w.dwell_areas(), w.survey_areas());
        if dwells | surveys == 0 {
            return (self, label);
        }
        let mut d = self;
        let was_fired = d.fired;
        d.fired = false;
        if bit(d.area) & surveys != 0 {
            d = if was_fired {
                Task::OUTSIDE
            } else {
                d.survey_step(w, xy)
            };
        }
        if bit(d.area) & surveys == 0 {
            let dwell = d.dwell_step(w, t_s, label & dwells);
            d = if dwell.inside() || surveys == 0 {
                dwell
            } else {
                Task::survey_start(w, xy, surveys)
            };
        }
        (d, d.label(w, label))
    }

    fn dwell_step<W: TaskAreas + ?Sized>(self, w: &W, t_s: f32, inside: Label) -> Task {
        let mut d = self;
        if !(d.inside() && inside & bit(d.area) != 0) {
            d = match inside {
                0 => return Task::OUTSIDE,
                m => Task {
                    area: m.trailing_zeros() as u8,
                    since_s: t_s,
                    ..Task::OUTSIDE
                },
            };
        }
        if !d.done() && t_s - d.since_s >= w.dwell_s(usize::from(d.area)) * (1.0 - DWELL_SLACK) {
            d.next = 1;
            d.fired = true;
        }
        d
    }

    /// A survey begins at an entry corner of the first area (by index) in reach.
    fn survey_start<W: TaskAreas + ?Sized>(w: &W, xy: [f32; 2], surveys: Label) -> Task {
        let reach = w.survey_reach_m();
        let mut m = surveys;
        while m != 0 {
            let i = m.trailing_zeros() as usize;
            m &= m - 1;
            if !w.survey_near(i, xy) {
                continue;
            }
            for e in Entry::ALL {
                if w.survey_waypoint(i, e, 0)
                    .is_some_and(|p| within(p, xy, reach))
                {
                    let t = Task {
                        area: i as u8,
                        next: 1,
                        entry: e.code(),
                        ..Task::OUTSIDE
                    };
                    // A one-point pattern is flown by reaching it.
                    return t.survey_arrived(w);
                }
            }
        }
        Task::OUTSIDE
    }

    fn survey_arrived<W: TaskAreas + ?Sized>(mut self, w: &W) -> Task {
        if usize::from(self.next) >= w.survey_waypoints(usize::from(self.area)) {
            self.fired = true;
        }
        self
    }

    fn survey_step<W: TaskAreas + ?Sized>(self, w: &W, xy: [f32; 2]) -> Task {
        let (i, k) = (usize::from(self.area), usize::from(self.next));
        let entry = Entry::from_code(self.entry);
        let Some(target) = w.survey_waypoint(i, entry, k) else {
            return Task::OUTSIDE;
        };
        // On a lane (from its first end to its second): held to its line.
        if k % 2 == 1 {
            let Some(from) = k
                .checked_sub(1)
                .and_then(|j| w.survey_waypoint(i, entry, j))
            else {
                return Task::OUTSIDE;
            };
            if !(line_distance(from, target, xy) <= w.survey_tolerance_m(i)) {
                return Task::OUTSIDE;
            }
        }
        if within(target, xy, w.survey_reach_m()) {
            let t = Task {
                next: self.next.saturating_add(1),
                ..self
            };
            return t.survey_arrived(w);
        }
        self
    }

    /// The trace label at the step this accounting is for: the task areas' bits of
    /// the step label replaced by the completion event. A plan rooted mid-mission
    /// reads its first label this way from the vehicle's own accounting there (the
    /// root's label cannot see the task's progress).
    #[inline]
    pub fn label<W: TaskAreas + ?Sized>(&self, w: &W, label: Label) -> Label {
        let mask = w.dwell_areas() | w.survey_areas();
        let event = if self.fired { bit(self.area) } else { 0 };
        (label & !mask) | (event & mask)
    }
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;

    struct Two;
    impl TaskAreas for Two {
        fn dwell_areas(&self) -> Label {
            0b110
        }
        fn dwell_s(&self, i: usize) -> f32 {
            [0.0, 10.0, 5.0][i]
        }
    }

    /// Runs labels at 1 s steps; returns the trace labels.
    fn trace(labels: &[Label]) -> std::vec::Vec<Label> {
        let mut d = Task::OUTSIDE;
        labels
            .iter()
            .enumerate()
            .map(|(k, &l)| {
                let (n, out) = d.after(&Two, [0.0, 0.0], k as f32, l);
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
        impl TaskAreas for None_ {
            fn dwell_areas(&self) -> Label {
                0
            }
            fn dwell_s(&self, _: usize) -> f32 {
                0.0
            }
        }
        let (d, l) = Task::OUTSIDE.after(&None_, [0.0, 0.0], 3.0, 0b111);
        assert_eq!((d, l), (Task::OUTSIDE, 0b111));
    }

    /// A survey area 0 with two lanes, y = 0 and y = 20, x 0..100 (entry reversed
    /// starts at y = 20, flipped at x = 100); tolerance 5 m, reach 3 m.
    struct Lawn;
    impl TaskAreas for Lawn {
        fn dwell_areas(&self) -> Label {
            0
        }
        fn dwell_s(&self, _: usize) -> f32 {
            0.0
        }
        fn survey_areas(&self) -> Label {
            0b1
        }
        fn survey_waypoint(&self, _: usize, e: Entry, k: usize) -> Option<[f32; 2]> {
            let lanes = [[[0.0, 0.0], [100.0, 0.0]], [[0.0, 20.0], [100.0, 20.0]]];
            let lane = k / 2;
            let [a, b] = *lanes.get(if e.reversed { 1 - lane.min(1) } else { lane })?;
            if lane > 1 {
                return None;
            }
            let forward = lane.is_multiple_of(2) != e.flipped;
            let (p, q) = if forward { (a, b) } else { (b, a) };
            Some(if k.is_multiple_of(2) { p } else { q })
        }
        fn survey_waypoints(&self, _: usize) -> usize {
            4
        }
        fn survey_near(&self, _: usize, _: [f32; 2]) -> bool {
            true
        }
        fn survey_tolerance_m(&self, _: usize) -> f32 {
            5.0
        }
    }

    /// Flies straight legs through `points` in 1 m steps; the times the survey fired.
    fn fly(points: &[[f32; 2]]) -> std::vec::Vec<usize> {
        let mut d = Task::OUTSIDE;
        let mut fired = std::vec::Vec::new();
        let mut k = 0usize;
        for w in points.windows(2) {
            let (a, b) = (w[0], w[1]);
            let n = libm::hypotf(b[0] - a[0], b[1] - a[1]).ceil() as usize;
            for i in 0..=n {
                let f = i as f32 / n.max(1) as f32;
                let p = [a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1])];
                let (next, label) = d.after(&Lawn, p, k as f32, 0);
                d = next;
                if label & 1 != 0 {
                    fired.push(k);
                }
                k += 1;
            }
        }
        fired
    }

    #[test]
    fn a_survey_holds_once_when_its_last_lane_is_flown_in_order() {
        // From the start corner: lane 1 east, a turn outside, lane 2 west.
        let path = [
            [-30.0, -10.0],
            [0.0, 0.0],
            [100.0, 0.0],
            [115.0, 10.0],
            [100.0, 20.0],
            [0.0, 20.0],
            [-20.0, 20.0],
        ];
        assert_eq!(fly(&path).len(), 1);
        // From the far corner (reversed and flipped): lane 2 west first.
        let path = [
            [130.0, 30.0],
            [100.0, 20.0],
            [0.0, 20.0],
            [-15.0, 10.0],
            [0.0, 0.0],
            [100.0, 0.0],
        ];
        assert_eq!(fly(&path).len(), 1);
    }

    #[test]
    fn a_lane_flown_off_its_line_or_skipped_never_counts() {
        // Lane 1 bowed 8 m off its line (tolerance 5 m): dropped.
        let bowed = [
            [0.0, 0.0],
            [50.0, 8.0],
            [100.0, 0.0],
            [115.0, 10.0],
            [100.0, 20.0],
            [0.0, 20.0],
        ];
        assert!(fly(&bowed).is_empty());
        // Lane 1 only half flown, then lane 2: its start is never reached in order.
        let short = [
            [0.0, 0.0],
            [50.0, 0.0],
            [50.0, 20.0],
            [100.0, 20.0],
            [0.0, 20.0],
        ];
        assert!(fly(&short).is_empty());
        // Within the tolerance it counts.
        let wobbly = [
            [0.0, 0.0],
            [50.0, 4.0],
            [100.0, 0.0],
            [115.0, 10.0],
            [100.0, 20.0],
            [0.0, 20.0],
        ];
        assert_eq!(fly(&wobbly).len(), 1);
    }
}
