//! Visit moves: the anytime phase's changes to the order and the touch points of a
//! composite plan's visits.
//!
//! A move takes a window of consecutive visits and keeps their order, reverses it
//! (2-opt), or carries the first or the last visit to the other end (or-opt). It puts
//! one touch point in each area, the point of the area (shrunk by the visit margin)
//! that is shortest to pass through between its neighbours, and is tried only when
//! the straight legs through them are [`MIN_GAIN_M`] shorter than the plan's own path
//! over the window, from the middle of the leg before it to the middle of the leg
//! after it. The try ([`super::PlanBuf::try_route`]) flies the legs and the rest of the
//! plan through the vehicle model: it is kept only when the goal is still reached, no
//! step breaks a constraint, and the plan costs less. Straight lines are the
//! estimate, the vehicle model the judge: a leg through an obstacle fails its try.
//!
//! The moves sweep their slots (window start x [`KINDS`]) in a fixed order, one try
//! an improvement attempt; the sweep ends after a full turn of the slots without a
//! kept move, and the attempts left go to shortcuts. The plan's visits are scanned
//! into a stack array at each attempt (fixed memory, no state but the sweep's).

use heapless::Vec;

use crate::capacity::MAX_AREAS;
use crate::dfa::Label;

use super::Env;
use super::plan::{MAX_VIAS, PlanStep, Via};

/// Least gain a move's straight legs must promise over the plan's path, m, for it to
/// be tried: below it, the turns at the touch points eat the gain.
pub const MIN_GAIN_M: f32 = 10.0;

/// What a move does to its window of visits.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// The same order, through new touch points.
    Keep,
    /// The window backwards (2-opt).
    Reverse,
    /// The first visit carried to the end (or-opt).
    CarryFirst,
    /// The last visit carried to the front (or-opt).
    CarryLast,
}

/// The moves a sweep tries at each window start, with their window lengths, in order.
pub const KINDS: [(Kind, u8); 11] = [
    (Kind::Keep, 1),
    (Kind::Keep, 2),
    (Kind::Reverse, 2),
    (Kind::Reverse, 3),
    (Kind::CarryFirst, 3),
    (Kind::CarryLast, 3),
    (Kind::Reverse, 4),
    (Kind::CarryFirst, 4),
    (Kind::CarryLast, 4),
    (Kind::Reverse, 5),
    (Kind::Reverse, 6),
];

/// The sweep's place between attempts (and across a suspended planner's slices).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Sweep {
    /// The next slot to look at.
    pub slot: u32,
    /// Slots looked at since the last kept move.
    pub idle: u32,
    /// No slot is left to try.
    pub done: bool,
}

/// One visit of a plan: the area (its label bit) and the plan step it is made at.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Visit {
    pub area: u8,
    pub step: u32,
}

/// A plan's visits in order, with the middle step of every leg and the path length
/// up to it: leg `p` ends at visit `p`; leg `n` is the tail after the last visit.
#[derive(Debug)]
pub struct VisitSeq {
    visits: Vec<Visit, MAX_AREAS>,
    mids: Vec<(u32, f32), { MAX_AREAS + 1 }>,
    last: u32,
}

impl VisitSeq {
    /// The first entries of the areas of `mask` along `steps` (one at the start is no
    /// move's to make, so it is left out).
    pub fn scan(steps: &[PlanStep], mask: Label) -> Self {
        let mut visits: Vec<Visit, MAX_AREAS> = Vec::new();
        let mut seen = steps.first().map_or(0, |s| s.label) & mask;
        for (k, s) in steps.iter().enumerate().skip(1) {
            let mut new = s.label & mask & !seen;
            seen |= new;
            while new != 0 {
                let area = new.trailing_zeros() as u8;
                new &= new - 1;
                // At most 64 areas: MAX_AREAS holds them all.
                let _ = visits.push(Visit {
                    area,
                    step: k as u32,
                });
            }
        }
        let last = steps.len().saturating_sub(1) as u32;
        let mut mids: Vec<(u32, f32), { MAX_AREAS + 1 }> = Vec::new();
        let mut from = 0u32;
        for p in 0..=visits.len() {
            let to = visits.get(p).map_or(last, |v| v.step);
            let _ = mids.push((from + (to.saturating_sub(from)) / 2, 0.0));
            from = to;
        }
        // The path length at each middle step (they never decrease).
        let mut cum = 0.0f32;
        let mut next = 0usize;
        for (k, s) in steps.iter().enumerate() {
            if k > 0
                && let Some(p) = steps.get(k - 1)
            {
                cum += xy_dist(xy(p), xy(s));
            }
            while let Some(m) = mids.get_mut(next) {
                if m.0 as usize != k {
                    break;
                }
                m.1 = cum;
                next += 1;
            }
        }
        VisitSeq { visits, mids, last }
    }

    /// The step in the middle of leg `p` (0 past the legs).
    pub fn mids_step(&self, p: usize) -> usize {
        self.mids.get(p).map_or(0, |m| m.0 as usize)
    }

    pub fn len(&self) -> usize {
        self.visits.len()
    }

    pub fn is_empty(&self) -> bool {
        self.visits.is_empty()
    }

    pub fn visits(&self) -> &[Visit] {
        &self.visits
    }
}

/// A move, ready to try: fly from plan step `from_step` through `vias` and straight
/// on to plan step `join_step`, within `max_steps` (the plan's own steps over it).
#[derive(Debug, Clone)]
pub struct Move {
    pub from_step: usize,
    pub join_step: usize,
    pub vias: Vec<Via, MAX_VIAS>,
    pub max_steps: u16,
    /// The plan's path over the window less the straight legs, m.
    pub gain_m: f32,
}

/// The move of `kind` on the `len` visits from position `a` of `seq`, with touch
/// points `inset_m` inside their areas; `None` when it does not apply (the window
/// runs past the visits, a leg is too short to start or join in, an area has no box
/// or its touch point falls outside its footprint).
pub fn plan_move<E: Env + ?Sized>(
    env: &E,
    steps: &[PlanStep],
    seq: &VisitSeq,
    a: usize,
    kind: Kind,
    len: usize,
    inset_m: f32,
) -> Option<Move> {
    let n = seq.len();
    let b = a.checked_add(len)?.checked_sub(1)?;
    if len == 0 || len > MAX_VIAS || b >= n {
        return None;
    }
    let before = if a == 0 {
        0
    } else {
        seq.visits.get(a - 1)?.step
    };
    let (s, cum_s) = *seq.mids.get(a)?;
    if s < before || s >= seq.visits.get(a)?.step {
        return None;
    }
    let e_b = seq.visits.get(b)?.step;
    let (tail_m, tail_cum) = *seq.mids.get(b + 1)?;
    // Joined in the leg after the window; after the last visit, at the plan's end when
    // there is no way on (the goal comes with the last visit).
    let (m, cum_m, join) = if tail_m > e_b {
        (tail_m, tail_cum, true)
    } else if b + 1 == n && e_b == seq.last {
        // The tail is empty: its middle is the last step, with the whole length.
        (seq.last, tail_cum, false)
    } else {
        return None;
    };
    let p0 = xy(steps.get(s as usize)?);
    let pm = xy(steps.get(m as usize)?);
    let mut areas: Vec<u8, MAX_VIAS> = Vec::new();
    for k in 0..len {
        let from = match kind {
            Kind::Keep => k,
            Kind::Reverse => len - 1 - k,
            Kind::CarryFirst => (k + 1) % len,
            Kind::CarryLast => (k + len - 1) % len,
        };
        areas.push(seq.visits.get(a + from)?.area).ok()?;
    }
    let mut boxes: Vec<([f32; 2], [f32; 2]), MAX_VIAS> = Vec::new();
    let mut q: Vec<[f32; 2], MAX_VIAS> = Vec::new();
    for &area in &areas {
        let [x0, y0, x1, y1] = env.area_box_m(usize::from(area))?;
        let (lo, hi) = shrink([x0, y0], [x1, y1], inset_m);
        boxes.push((lo, hi)).ok()?;
        q.push([0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1])])
            .ok()?;
    }
    // Two sweeps of each point toward the best between its neighbours' (a local
    // optimum of the layered path, as the host's tour reference finds it).
    for _ in 0..2 {
        for k in 0..len {
            let prev = if k == 0 { p0 } else { *q.get(k - 1)? };
            let next = match q.get(k + 1) {
                Some(p) => *p,
                None if join => pm,
                None => prev,
            };
            let (lo, hi) = *boxes.get(k)?;
            *q.get_mut(k)? = box_touch(lo, hi, prev, next);
        }
    }
    let mut vias: Vec<Via, MAX_VIAS> = Vec::new();
    let mut new_m = 0.0f32;
    let mut at = p0;
    for (&area, &p) in areas.iter().zip(q.iter()) {
        if !env.area_holds_inset(usize::from(area), p[0], p[1], inset_m) {
            return None;
        }
        new_m += xy_dist(at, p);
        at = p;
        vias.push(Via { target_m: p, area }).ok()?;
    }
    if join {
        new_m += xy_dist(at, pm);
    }
    Some(Move {
        from_step: s as usize,
        join_step: m as usize,
        vias,
        max_steps: u16::try_from(m.saturating_sub(s)).ok()?,
        gain_m: (cum_m - cum_s) - new_m,
    })
}

/// The point of the box `[lo, hi]` on the shortest way from `a` to `b` through it:
/// on the segment where it crosses the box (its middle there), else on the edge
/// where `|a q| + |q b|` is least (a reflection across the edge's line, clamped to
/// the edge: the sum is convex along it).
pub fn box_touch(lo: [f32; 2], hi: [f32; 2], a: [f32; 2], b: [f32; 2]) -> [f32; 2] {
    let d = [b[0] - a[0], b[1] - a[1]];
    let (mut t0, mut t1) = (0.0f32, 1.0f32);
    let mut meets = true;
    for (((&ak, &dk), &l), &h) in a.iter().zip(&d).zip(&lo).zip(&hi) {
        if dk.abs() < 1.0e-9 {
            if ak < l || ak > h {
                meets = false;
            }
        } else {
            let (u, v) = ((l - ak) / dk, (h - ak) / dk);
            t0 = t0.max(u.min(v));
            t1 = t1.min(u.max(v));
        }
    }
    if meets && t0 <= t1 {
        let t = 0.5 * (t0 + t1);
        return [a[0] + t * d[0], a[1] + t * d[1]];
    }
    // The edge x = c (y runs over the box), then y = c, each as (fixed, free) pairs.
    let on_edge = |c: f32, (af, ao): (f32, f32), (bf, bo): (f32, f32), (lo_o, hi_o): (f32, f32)| {
        let (ak, bk) = (af - c, bf - c);
        // Both on one side: reflect b across the edge's line.
        let bk = if ak * bk > 0.0 { -bk } else { bk };
        let den = ak - bk;
        let t = if den.abs() > 1.0e-9 { ak / den } else { 0.5 };
        (ao + t * (bo - ao)).max(lo_o).min(hi_o)
    };
    let (ax, ay, bx, by) = (a[0], a[1], b[0], b[1]);
    let candidates = [
        [lo[0], on_edge(lo[0], (ax, ay), (bx, by), (lo[1], hi[1]))],
        [hi[0], on_edge(hi[0], (ax, ay), (bx, by), (lo[1], hi[1]))],
        [on_edge(lo[1], (ay, ax), (by, bx), (lo[0], hi[0])), lo[1]],
        [on_edge(hi[1], (ay, ax), (by, bx), (lo[0], hi[0])), hi[1]],
    ];
    let mut best = [0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1])];
    let mut best_m = f32::INFINITY;
    for p in candidates {
        let cost = xy_dist(a, p) + xy_dist(p, b);
        if cost < best_m {
            (best, best_m) = (p, cost);
        }
    }
    best
}

/// The box shrunk by `inset_m` on every side; a side too short for it shrinks to its
/// middle.
fn shrink(lo: [f32; 2], hi: [f32; 2], inset_m: f32) -> ([f32; 2], [f32; 2]) {
    let side = |l: f32, h: f32| {
        let (a, b) = (l + inset_m, h - inset_m);
        if a <= b {
            (a, b)
        } else {
            let c = 0.5 * (l + h);
            (c, c)
        }
    };
    let ((x0, x1), (y0, y1)) = (side(lo[0], hi[0]), side(lo[1], hi[1]));
    ([x0, y0], [x1, y1])
}

fn xy(s: &PlanStep) -> [f32; 2] {
    [s.state.x_m, s.state.y_m]
}

fn xy_dist(a: [f32; 2], b: [f32; 2]) -> f32 {
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    crate::math::sqrtf(dx * dx + dy * dy)
}

#[cfg(test)]
mod tests {
    extern crate std;

    use super::*;

    fn sum(a: [f32; 2], q: [f32; 2], b: [f32; 2]) -> f32 {
        xy_dist(a, q) + xy_dist(q, b)
    }

    use crate::composite::Composite;
    use crate::planner::tests::TestEnv;
    use crate::planner::tour_guide::tests::{fly_composite, visits};
    use crate::vehicle::{Helm, VehicleState};

    /// The test world without area boxes: no touch points, so no visit moves.
    struct NoBoxes(TestEnv);

    impl Env for NoBoxes {
        fn current_mps(&self, x: f32, y: f32, d: f32, t: f32) -> [f32; 2] {
            self.0.current_mps(x, y, d, t)
        }
        fn max_current_mps(&self) -> f32 {
            self.0.max_current_mps()
        }
        fn label(&self, x: f32, y: f32, d: f32) -> Label {
            self.0.label(x, y, d)
        }
        fn band_depth_range_m(&self, x: f32, y: f32) -> Option<[f32; 2]> {
            self.0.band_depth_range_m(x, y)
        }
        fn clear_by(&self, a: &VehicleState, b: &VehicleState, m: f32) -> bool {
            self.0.clear_by(a, b, m)
        }
        fn in_band(&self, s: &VehicleState) -> bool {
            self.0.in_band(s)
        }
        fn valid(&self, s: &VehicleState, band: bool) -> bool {
            self.0.valid(s, band)
        }
        fn segment_valid(&self, a: &VehicleState, b: &VehicleState, band: bool) -> bool {
            self.0.segment_valid(a, b, band)
        }
        fn propagate(&self, s: &VehicleState, h: &Helm) -> VehicleState {
            self.0.propagate(s, h)
        }
    }

    /// `(length, visit moves tried, kept)` of the composite plan of `seed`, verified
    /// and accepted tuple by tuple.
    fn plan_length<E: Env>(
        env: &E,
        p: &crate::vehicle::VehicleParams,
        seed: u64,
    ) -> (f32, u32, u32) {
        let bytes = visits();
        let (steps, cost, st, _) = fly_composite(env, p, &bytes, seed);
        let comp = Composite::decode(&bytes).unwrap();
        let mut t = comp.initial();
        for s in &steps {
            t = comp.step(t, s.label).unwrap();
        }
        assert!(comp.is_accepting(t), "seed {seed}");
        (cost.length_m, st.visit_moves, st.visit_moves_kept)
    }

    /// Over the two areas either side of the wall, the moves are tried, some kept,
    /// every plan they leave verifies, and together they shorten the plans: the
    /// straight legs the wall blocks fail in the vehicle model and are dropped.
    #[test]
    fn visit_moves_shorten_composite_plans_and_what_they_keep_verifies() {
        let env = TestEnv::with_current([0.05, 0.0]);
        let bare = NoBoxes(TestEnv::with_current([0.05, 0.0]));
        let (mut with, mut without, mut tried, mut kept) = (0.0, 0.0, 0, 0);
        for seed in 1..=8 {
            let (l, t, k) = plan_length(&env, &env.p, seed);
            let (l0, t0, _) = plan_length(&bare, &env.p, seed);
            assert_eq!(t0, 0, "no boxes, no moves");
            (with, without, tried, kept) = (with + l, without + l0, tried + t, kept + k);
        }
        assert!(kept > 0 && tried >= kept, "{tried} tried, {kept} kept");
        assert!(
            with < without,
            "{with} m with the moves, {without} m without"
        );
    }

    #[test]
    fn a_crossing_segment_is_touched_on_its_way() {
        let q = box_touch([0.0, 0.0], [10.0, 10.0], [-5.0, 5.0], [15.0, 5.0]);
        assert!(
            (q[1] - 5.0).abs() < 1e-4 && (0.0..=10.0).contains(&q[0]),
            "{q:?}"
        );
    }

    #[test]
    fn a_missing_segment_is_touched_where_the_detour_is_least() {
        // Both ends below the box: the best point is on the bottom edge, at the
        // reflection's crossing.
        let (lo, hi) = ([0.0, 10.0], [10.0, 20.0]);
        let (a, b) = ([-10.0, 0.0], [30.0, 0.0]);
        let q = box_touch(lo, hi, a, b);
        assert!((q[1] - 10.0).abs() < 1e-4, "{q:?}");
        // No boundary sample does better.
        let best = sum(a, q, b);
        for i in 0..=200 {
            let f = i as f32 / 200.0;
            for p in [
                [f * 10.0, 10.0],
                [f * 10.0, 20.0],
                [0.0, 10.0 + 10.0 * f],
                [10.0, 10.0 + 10.0 * f],
            ] {
                assert!(sum(a, p, b) >= best - 1e-3, "{p:?} beats {q:?}");
            }
        }
    }

    #[test]
    fn a_corner_is_touched_when_the_way_turns_round_it() {
        let q = box_touch([0.0, 0.0], [10.0, 10.0], [-10.0, 20.0], [20.0, 20.0]);
        assert!((q[1] - 10.0).abs() < 1e-4, "{q:?}");
        let q = box_touch([0.0, 0.0], [10.0, 10.0], [20.0, -10.0], [20.0, 30.0]);
        assert!((q[0] - 10.0).abs() < 1e-4, "{q:?}");
        // Ends to the south-west and north-east outside both spans: a corner.
        let q = box_touch([0.0, 0.0], [10.0, 10.0], [-20.0, 5.0], [5.0, -20.0]);
        assert!(q[0] <= 1e-4 && q[1] <= 1e-4, "{q:?}");
    }

    #[test]
    fn the_nearest_point_when_both_ends_agree() {
        let q = box_touch([0.0, 0.0], [10.0, 10.0], [15.0, 5.0], [15.0, 5.0]);
        assert!(
            (q[0] - 10.0).abs() < 1e-4 && (q[1] - 5.0).abs() < 1e-4,
            "{q:?}"
        );
    }

    #[test]
    fn a_box_too_small_for_the_inset_shrinks_to_its_middle() {
        let (lo, hi) = shrink([0.0, 0.0], [4.0, 100.0], 3.0);
        assert_eq!((lo, hi), ([2.0, 3.0], [2.0, 97.0]));
    }

    #[test]
    fn the_scan_finds_first_entries_and_the_lengths_to_mid_legs() {
        let mut steps = std::vec![PlanStep::ZERO; 11];
        for (k, s) in steps.iter_mut().enumerate() {
            s.state.x_m = k as f32;
        }
        // Area 1 entered at step 4 (and again at 6), area 0 at 8; area 2 is not asked.
        for s in &mut steps[4..=6] {
            s.label = 0b010;
        }
        steps[8].label = 0b101;
        let seq = VisitSeq::scan(&steps, 0b011);
        assert_eq!(
            seq.visits(),
            &[Visit { area: 1, step: 4 }, Visit { area: 0, step: 8 }]
        );
        // Legs: 0..4, 4..8, the tail 8..10; middles 2, 6, 9 at those lengths.
        assert_eq!(&seq.mids[..], &[(2, 2.0), (6, 6.0), (9, 9.0)]);
    }
}
