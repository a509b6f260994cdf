//! The tour reference of `plan.json`: the shortest open tour from the start that
//! touches every area the spec needs, in an order the spec accepts, on straight
//! horizontal lines, ignoring obstacles, currents and the vehicle's dynamics.
//!
//! It is a yardstick for a plan's length, not a lower bound: the touching points are
//! samples of each area's boundary (a finer sampling could only shorten it), and the
//! order is a local optimum of 2-opt and or-opt moves, not a proven best. For a given
//! order the length is exact over the samples: a layered shortest path, one layer per
//! area, from the start through one point of each area in turn (a point already inside
//! the next area touches it at no cost), then to the recovery point if there is one.

use auvplan_core::composite::{Composite, Tuple};
use auvplan_core::dfa::{Dfa, Label, StateId};

/// Boundary samples per side of an area's footprint (corners included).
pub const SAMPLES_PER_SIDE: usize = 8;

/// An area's horizontal footprint, m: its bounding box, and its outline when it is a
/// polygon.
#[derive(Debug, Clone, PartialEq)]
pub struct Rect {
    pub min_m: [f64; 2],
    pub max_m: [f64; 2],
    pub polygon: Option<Vec<[f64; 2]>>,
}

impl Rect {
    fn contains(&self, p: [f64; 2]) -> bool {
        let in_box = (0..2).all(|k| p[k] >= self.min_m[k] && p[k] <= self.max_m[k]);
        in_box
            && self.polygon.as_ref().is_none_or(|poly| {
                // Even-odd crossing test.
                let mut inside = false;
                for (i, a) in poly.iter().enumerate() {
                    let b = poly[(i + 1) % poly.len()];
                    if (a[1] > p[1]) != (b[1] > p[1])
                        && p[0] < a[0] + (p[1] - a[1]) / (b[1] - a[1]) * (b[0] - a[0])
                    {
                        inside = !inside;
                    }
                }
                inside
            })
    }

    /// Points on the boundary, every side (or polygon edge) cut into
    /// `SAMPLES_PER_SIDE` pieces.
    fn samples(&self) -> Vec<[f64; 2]> {
        let [x0, y0] = self.min_m;
        let [x1, y1] = self.max_m;
        let corners = match &self.polygon {
            Some(p) => p.clone(),
            None => vec![[x0, y0], [x1, y0], [x1, y1], [x0, y1]],
        };
        let n = corners.len();
        let mut out = Vec::with_capacity(n * SAMPLES_PER_SIDE);
        for i in 0..n {
            let (a, b) = (corners[i], corners[(i + 1) % n]);
            for s in 0..SAMPLES_PER_SIDE {
                let f = s as f64 / SAMPLES_PER_SIDE as f64;
                out.push([a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1])]);
            }
        }
        out
    }
}

/// Which orders of visits the spec accepts.
pub trait VisitOrder {
    /// The areas every accepted order visits.
    fn required(&self) -> Vec<usize>;
    /// Whether `order` (all of `required`, each once) satisfies the spec.
    fn accepts(&self, order: &[usize]) -> bool;
    /// Whether the spec can still be met after visiting `prefix`, with only
    /// `remaining` left to visit (a necessary condition: the greedy start uses it).
    fn can_continue(&self, prefix: &[usize], remaining: &[usize]) -> bool;
}

/// The reference: its length and its order of areas.
#[derive(Debug, Clone, PartialEq)]
pub struct TourReference {
    pub length_m: f64,
    pub order: Vec<usize>,
}

fn dist(a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - b[0]).hypot(a[1] - b[1])
}

/// The layered shortest path through `order`: the exact shortest tour over the
/// boundary samples (and points already inside the next area).
pub fn order_length(
    start: [f64; 2],
    areas: &[Rect],
    samples: &[Vec<[f64; 2]>],
    order: &[usize],
    end: Option<[f64; 2]>,
) -> f64 {
    Points::new(start, areas, samples, end).length(order, end.is_some())
}

/// Most points whose pairwise distances are kept (8 MiB of them); past it the
/// distances are computed as needed.
const MAX_CACHED_POINTS: usize = 1024;

/// The start and every area's samples, with their distances: the local search
/// evaluates thousands of orders over the same points.
struct Points {
    /// The start, then each area's samples.
    pts: Vec<[f64; 2]>,
    /// Area `a`'s samples are `first[a]..first[a + 1]`.
    first: Vec<usize>,
    /// `inside[a][p]`: point `p` touches area `a` already.
    inside: Vec<Vec<bool>>,
    /// Pairwise distances, row-major, when there are few enough points.
    dist: Option<Vec<f64>>,
    /// Distance from each point to the end, when there is one.
    to_end: Vec<f64>,
    /// `gap[(a + 1) * (areas + 1) + b + 1]`: the least distance between a point
    /// touching area `a` (index -1: the start) and one touching `b`; a tour through
    /// `a` then `b` covers at least that much on its way.
    gap: Vec<f64>,
    /// The least distance from a point touching each area to the end.
    end_gap: Vec<f64>,
}

impl Points {
    fn new(
        start: [f64; 2],
        areas: &[Rect],
        samples: &[Vec<[f64; 2]>],
        end: Option<[f64; 2]>,
    ) -> Self {
        let mut pts = vec![start];
        let mut first = Vec::with_capacity(samples.len() + 1);
        for s in samples {
            first.push(pts.len());
            pts.extend_from_slice(s);
        }
        first.push(pts.len());
        let inside = areas
            .iter()
            .map(|r| pts.iter().map(|&p| r.contains(p)).collect())
            .collect();
        let n = pts.len();
        let table = (n <= MAX_CACHED_POINTS).then(|| {
            let mut d = vec![0.0; n * n];
            for (i, &a) in pts.iter().enumerate() {
                for (j, &b) in pts.iter().enumerate() {
                    d[i * n + j] = dist(a, b);
                }
            }
            d
        });
        let to_end = end.map_or_else(Vec::new, |e| pts.iter().map(|&p| dist(p, e)).collect());
        let mut points = Points {
            pts,
            first,
            inside,
            dist: table,
            to_end,
            gap: Vec::new(),
            end_gap: Vec::new(),
        };
        let m = areas.len();
        // Points touching each area (its samples and any point inside it); the start.
        let touch: Vec<Vec<usize>> = std::iter::once(vec![0])
            .chain((0..m).map(|a| {
                (0..points.pts.len())
                    .filter(|&p| {
                        (points.first[a]..points.first[a + 1]).contains(&p) || points.inside[a][p]
                    })
                    .collect()
            }))
            .collect();
        let mut gap = vec![0.0; (m + 1) * (m + 1)];
        for (i, ti) in touch.iter().enumerate() {
            for (j, tj) in touch.iter().enumerate() {
                gap[i * (m + 1) + j] = ti
                    .iter()
                    .flat_map(|&p| tj.iter().map(move |&q| (p, q)))
                    .map(|(p, q)| points.d(p, q))
                    .fold(f64::INFINITY, f64::min);
            }
        }
        points.end_gap = touch
            .iter()
            .skip(1)
            .map(|t| {
                t.iter()
                    .map(|&p| points.to_end.get(p).copied().unwrap_or(0.0))
                    .fold(f64::INFINITY, f64::min)
            })
            .collect();
        points.gap = gap;
        points
    }

    /// A lower bound on [`Points::length`]: the gaps between consecutive areas.
    fn lower_bound(&self, order: &[usize], to_end: bool) -> f64 {
        let m1 = self.first.len();
        let mut prev = 0usize;
        let mut sum = 0.0;
        for &a in order {
            sum += self.gap.get(prev * m1 + a + 1).copied().unwrap_or(0.0);
            prev = a + 1;
        }
        if to_end && prev > 0 {
            sum += self.end_gap.get(prev - 1).copied().unwrap_or(0.0);
        }
        sum
    }

    fn d(&self, i: usize, j: usize) -> f64 {
        match &self.dist {
            Some(d) => d[i * self.pts.len() + j],
            None => dist(self.pts[i], self.pts[j]),
        }
    }

    /// The layered shortest path through `order` (see [`order_length`]), on to the
    /// end when `to_end`.
    fn length(&self, order: &[usize], to_end: bool) -> f64 {
        let mut layer: Vec<(usize, f64)> = vec![(0, 0.0)];
        let mut next = Vec::new();
        for &a in order {
            let (Some(&lo), Some(&hi), Some(inside)) =
                (self.first.get(a), self.first.get(a + 1), self.inside.get(a))
            else {
                return f64::INFINITY;
            };
            next.clear();
            for s in lo..hi {
                let c = layer
                    .iter()
                    .map(|&(p, c)| c + self.d(p, s))
                    .fold(f64::INFINITY, f64::min);
                next.push((s, c));
            }
            next.extend(layer.iter().copied().filter(|&(p, _)| inside[p]));
            std::mem::swap(&mut layer, &mut next);
        }
        layer
            .iter()
            .map(|&(p, c)| {
                c + if to_end {
                    self.to_end.get(p).copied().unwrap_or(0.0)
                } else {
                    0.0
                }
            })
            .fold(f64::INFINITY, f64::min)
    }
}

/// The tour reference, or `None` when the spec needs no area or no order of its
/// areas was found that the spec accepts (a spec that is not about visiting areas).
pub fn tour_reference(
    start: [f64; 2],
    areas: &[Rect],
    end: Option<[f64; 2]>,
    spec: &dyn VisitOrder,
) -> Option<TourReference> {
    let samples: Vec<Vec<[f64; 2]>> = areas.iter().map(Rect::samples).collect();
    let points = Points::new(start, areas, &samples, end);
    let required = spec.required();
    if required.is_empty() {
        return None;
    }
    // Nearest-next orders, each from one of the first areas nearest the start, each
    // improved; the best one is the reference (local search alone is caught in a
    // local optimum on about one world in five).
    let mut by_distance = required.clone();
    by_distance.sort_by(|&a, &b| {
        let d = |i: usize| points.length(&[i], false);
        d(a).total_cmp(&d(b))
    });
    let firsts: Vec<Option<usize>> = std::iter::once(None)
        .chain(by_distance.iter().map(|&a| Some(a)))
        .take(RESTARTS + 1)
        .collect();
    let mut best: Option<TourReference> = None;
    for first in firsts {
        let Some(order) = nearest_next(&points, &required, first, spec) else {
            continue;
        };
        if !spec.accepts(&order) {
            continue;
        }
        let t = improve(&points, order, end.is_some(), spec);
        if best.as_ref().is_none_or(|b| t.length_m < b.length_m - 1e-9) {
            best = Some(t);
        }
    }
    best
}

/// Restarts of the local search beyond the plain nearest-next order.
const RESTARTS: usize = 4;

/// The order that always goes on to the nearest area the spec can still go on from,
/// beginning with `first` when given (and allowed).
fn nearest_next(
    points: &Points,
    required: &[usize],
    first: Option<usize>,
    spec: &dyn VisitOrder,
) -> Option<Vec<usize>> {
    let mut remaining = required.to_vec();
    let mut order = Vec::with_capacity(remaining.len());
    while !remaining.is_empty() {
        let mut best: Option<(f64, usize)> = None;
        for (k, &a) in remaining.iter().enumerate() {
            if order.is_empty() && first.is_some_and(|f| f != a) {
                continue;
            }
            let mut prefix = order.clone();
            prefix.push(a);
            let rest: Vec<usize> = remaining.iter().copied().filter(|&r| r != a).collect();
            if !spec.can_continue(&prefix, &rest) {
                continue;
            }
            let l = points.length(&prefix, false);
            if best.is_none_or(|(b, _)| l < b) {
                best = Some((l, k));
            }
        }
        let (_, k) = best?;
        order.push(remaining.remove(k));
    }
    Some(order)
}

/// 2-opt (reverse a stretch) and or-opt (move a run of 1..=3 elsewhere, either way
/// round) until no move both shortens the tour and keeps it accepted.
fn improve(
    points: &Points,
    mut order: Vec<usize>,
    to_end: bool,
    spec: &dyn VisitOrder,
) -> TourReference {
    let len = |o: &[usize]| points.length(o, to_end);
    let mut length_m = len(&order);
    let n = order.len();
    let mut improved = true;
    while improved {
        improved = false;
        let mut candidates: Vec<Vec<usize>> = Vec::new();
        for i in 0..n {
            for j in i + 1..n {
                let mut o = order.clone();
                o[i..=j].reverse();
                candidates.push(o);
            }
        }
        for run in 1..=3usize.min(n.saturating_sub(1)) {
            for i in 0..=n - run {
                let mut rest = order.clone();
                let block: Vec<usize> = rest.drain(i..i + run).collect();
                for at in 0..=rest.len() {
                    for reversed in [false, true] {
                        if (at == i && !reversed) || (reversed && run == 1) {
                            continue;
                        }
                        let mut o = rest.clone();
                        if reversed {
                            o.splice(at..at, block.iter().rev().copied());
                        } else {
                            o.splice(at..at, block.iter().copied());
                        }
                        candidates.push(o);
                    }
                }
            }
        }
        for o in candidates {
            // Most moves lengthen the tour past even their lower bound.
            if points.lower_bound(&o, to_end) >= length_m - 1e-6 {
                continue;
            }
            let l = len(&o);
            if l < length_m - 1e-6 && spec.accepts(&o) {
                order = o;
                length_m = l;
                improved = true;
                break;
            }
        }
    }
    TourReference { length_m, order }
}

/// A spec's visit orders, read from its DFA: a visit is one step with the area's
/// label alone, between steps with the empty label (the water outside every area).
#[derive(Debug)]
pub struct DfaOrder<'a, 'd> {
    pub dfa: &'a Dfa<'d>,
    pub areas: usize,
}

impl DfaOrder<'_, '_> {
    fn run(&self, order: &[usize]) -> Option<StateId> {
        let mut z = self.dfa.step(self.dfa.initial(), 0).ok()?;
        for &a in order {
            z = self.dfa.step(z, 1 << a).ok()?;
            z = self.dfa.step(z, 0).ok()?;
        }
        Some(z)
    }

    /// Whether acceptance is reachable from `z` with letters whose labels are empty
    /// or a single area of `allowed`.
    fn reachable(&self, z: StateId, allowed: &[usize]) -> bool {
        let labels: Vec<Label> = std::iter::once(0)
            .chain(allowed.iter().map(|&a| 1u64 << a))
            .collect();
        self.reachable_on(z, &labels)
    }

    /// Whether acceptance is reachable from `z` on `labels`.
    fn reachable_on(&self, z: StateId, labels: &[Label]) -> bool {
        let mut seen = vec![false; self.dfa.num_states()];
        let mut stack = vec![z];
        while let Some(s) = stack.pop() {
            if self.dfa.is_accepting(s) {
                return true;
            }
            match seen.get_mut(usize::from(s)) {
                Some(v) if !*v => *v = true,
                _ => continue,
            }
            stack.extend(labels.iter().filter_map(|&l| self.dfa.step(s, l).ok()));
        }
        false
    }
}

impl VisitOrder for DfaOrder<'_, '_> {
    fn required(&self) -> Vec<usize> {
        let all: Vec<usize> = (0..self.areas.min(64)).collect();
        let Some(z) = self.run(&[]) else {
            return Vec::new();
        };
        // Needed: without it, acceptance is out of reach.
        all.iter()
            .copied()
            .filter(|&a| {
                let others: Vec<usize> = all.iter().copied().filter(|&b| b != a).collect();
                !self.reachable(z, &others)
            })
            .collect()
    }

    fn accepts(&self, order: &[usize]) -> bool {
        self.run(order).is_some_and(|z| self.dfa.is_accepting(z))
    }

    fn can_continue(&self, prefix: &[usize], remaining: &[usize]) -> bool {
        self.run(prefix)
            .is_some_and(|z| !self.dfa.is_dead(z) && self.reachable(z, remaining))
    }
}

/// A composite's visit orders: [`DfaOrder`]'s reading, on the tuple. Its parts are
/// over disjoint propositions, so acceptance is reachable from a tuple exactly when
/// every part can reach it on its own, which keeps the search per part.
#[derive(Debug)]
pub struct CompositeOrder<'a, 'd> {
    pub comp: &'a Composite<'d>,
    pub areas: usize,
}

impl CompositeOrder<'_, '_> {
    fn run(&self, order: &[usize]) -> Option<Tuple> {
        let c = self.comp;
        let mut t = c.step(c.initial(), 0).ok()?;
        for &a in order {
            t = c.step(t, 1 << a).ok()?;
            t = c.step(t, 0).ok()?;
        }
        Some(t)
    }

    fn reachable(&self, t: Tuple, allowed: &[usize]) -> bool {
        (0..self.comp.num_parts()).all(|i| {
            let (Some((props, dfa)), Some(z)) = (self.comp.part(i), self.comp.state_of(t, i))
            else {
                return false;
            };
            let labels: Vec<Label> = std::iter::once(0)
                .chain(allowed.iter().map(|&a| (1u64 << a) & props))
                .collect();
            DfaOrder { dfa, areas: 0 }.reachable_on(z, &labels)
        })
    }
}

impl VisitOrder for CompositeOrder<'_, '_> {
    fn required(&self) -> Vec<usize> {
        let all: Vec<usize> = (0..self.areas.min(64)).collect();
        let Some(t) = self.run(&[]) else {
            return Vec::new();
        };
        all.iter()
            .copied()
            .filter(|&a| {
                let others: Vec<usize> = all.iter().copied().filter(|&b| b != a).collect();
                !self.reachable(t, &others)
            })
            .collect()
    }

    fn accepts(&self, order: &[usize]) -> bool {
        self.run(order).is_some_and(|t| self.comp.is_accepting(t))
    }

    fn can_continue(&self, prefix: &[usize], remaining: &[usize]) -> bool {
        self.run(prefix)
            .is_some_and(|t| !self.comp.is_dead(t) && self.reachable(t, remaining))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Any order of all areas.
    struct Any(usize);
    impl VisitOrder for Any {
        fn required(&self) -> Vec<usize> {
            (0..self.0).collect()
        }
        fn accepts(&self, o: &[usize]) -> bool {
            let mut s = o.to_vec();
            s.sort_unstable();
            s == (0..self.0).collect::<Vec<_>>()
        }
        fn can_continue(&self, _: &[usize], _: &[usize]) -> bool {
            true
        }
    }

    /// Exactly 0, 1, 2, ...
    struct InOrder(usize);
    impl VisitOrder for InOrder {
        fn required(&self) -> Vec<usize> {
            (0..self.0).collect()
        }
        fn accepts(&self, o: &[usize]) -> bool {
            o == (0..self.0).collect::<Vec<_>>()
        }
        fn can_continue(&self, p: &[usize], _: &[usize]) -> bool {
            p.iter().enumerate().all(|(i, &a)| i == a)
        }
    }

    fn square(x: f64, y: f64, side: f64) -> Rect {
        Rect {
            polygon: None,
            min_m: [x, y],
            max_m: [x + side, y + side],
        }
    }

    fn permutations(n: usize) -> Vec<Vec<usize>> {
        if n == 0 {
            return vec![vec![]];
        }
        let mut out = Vec::new();
        for p in permutations(n - 1) {
            for at in 0..=p.len() {
                let mut q = p.clone();
                q.insert(at, n - 1);
                out.push(q);
            }
        }
        out
    }

    #[test]
    fn boxes_on_a_line_are_touched_at_their_near_sides() {
        // Start at the origin; boxes at x = 100..110, 300..310, 200..210, all on y 0..10.
        let areas = [
            square(100.0, 0.0, 10.0),
            square(300.0, 0.0, 10.0),
            square(200.0, 0.0, 10.0),
        ];
        let t = tour_reference([0.0, 5.0], &areas, None, &Any(3)).unwrap();
        assert_eq!(t.order, vec![0, 2, 1]);
        // 100 to the first box's near side (y = 5 lies between samples at 3.75 and
        // 5.0: 5.0 is a sample), then on along the line to x = 300.
        assert!((t.length_m - 300.0).abs() < 1e-9, "{}", t.length_m);
        // With a recovery point back at the start, the far box's near side is the turn.
        let back = tour_reference([0.0, 5.0], &areas, Some([0.0, 5.0]), &Any(3)).unwrap();
        assert!((back.length_m - 600.0).abs() < 1e-9, "{}", back.length_m);
    }

    #[test]
    fn a_start_inside_an_area_touches_it_at_no_cost() {
        let areas = [square(0.0, 0.0, 50.0), square(100.0, 0.0, 10.0)];
        let t = tour_reference([25.0, 5.0], &areas, None, &InOrder(2)).unwrap();
        assert!((t.length_m - 75.0).abs() < 1e-9, "{}", t.length_m);
    }

    #[test]
    fn a_fixed_order_is_kept_however_long() {
        let areas = [square(300.0, 0.0, 10.0), square(100.0, 0.0, 10.0)];
        let t = tour_reference([0.0, 0.0], &areas, None, &InOrder(2)).unwrap();
        assert_eq!(t.order, vec![0, 1]);
        assert!(
            (t.length_m - (300.0 + 190.0)).abs() < 1e-9,
            "{}",
            t.length_m
        );
    }

    #[test]
    fn the_improved_order_is_within_two_percent_of_the_best_on_random_worlds() {
        // Brute force over all 7! orders with the same layered path, on 20 worlds.
        let mut state = 0x2545_f491_4f6c_dd1du64;
        let mut rnd = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        let mut exact = 0;
        for _ in 0..20 {
            let areas: Vec<Rect> = (0..7)
                .map(|_| square(rnd() * 2900.0, rnd() * 2900.0, 20.0 + rnd() * 80.0))
                .collect();
            let start = [rnd() * 3000.0, rnd() * 3000.0];
            let t = tour_reference(start, &areas, None, &Any(7)).unwrap();
            let samples: Vec<_> = areas.iter().map(Rect::samples).collect();
            let best = permutations(7)
                .iter()
                .map(|o| order_length(start, &areas, &samples, o, None))
                .fold(f64::INFINITY, f64::min);
            assert!(t.length_m >= best - 1e-9);
            assert!(t.length_m <= best * 1.02, "{} against {best}", t.length_m);
            if t.length_m <= best + 1e-6 {
                exact += 1;
            }
        }
        assert!(
            exact >= 15,
            "the local search found the best order on {exact} of 20"
        );
    }
}
