//! Survey lanes over a footprint: the straight, parallel lines a lawnmower (boustrophedon)
//! pattern flies, `spacing` apart, covering every point of the footprint within
//! `spacing / 2` of a lane. The geometry of issue 17's survey task, in fixed memory.
//!
//! Lanes run along the heading `h` (compass: `u = (sin h, cos h)`, x east, y north) at
//! offsets across it (`n = (cos h, -sin h)`) centred over the footprint's width, so
//! the outer lanes lie at most `spacing / 2` inside its extremes. Each lane spans the
//! footprint's extent along `u` over its whole strip (the offsets within `spacing / 2`
//! of it), not just its own chord: a point of the strip then projects onto the lane
//! within `spacing / 2`, which is the coverage guarantee, at the price of lane ends
//! that can poke past a slanted edge.
//!
//! The planner's choice of orientation ([`Lanes::fewest`]): for a convex footprint the
//! narrowest width is across one of its edges (rotating calipers), so each edge's
//! direction is a candidate; fewest lanes wins, then the shortest total length.

use crate::capacity::MAX_SURVEY_LANES;

use super::Polygon;

/// A lane: its two ends, `[x, y]` m, in the pattern's order of lanes.
pub type Lane = [[f32; 2]; 2];

/// The lanes of a survey, inline.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Lanes {
    /// The lanes' direction, rad (compass).
    pub heading_rad: f32,
    pub spacing_m: f32,
    n: u8,
    lanes: [Lane; MAX_SURVEY_LANES],
}

/// Why no lanes could be laid.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum LaneError {
    /// `spacing` is not a positive finite number.
    Spacing,
    /// The footprint needs more lanes than [`MAX_SURVEY_LANES`] at this spacing.
    TooMany { needed: usize },
}

impl core::fmt::Display for LaneError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match *self {
            LaneError::Spacing => f.write_str("the lane spacing must be a positive number"),
            LaneError::TooMany { needed } => write!(
                f,
                "{needed} lanes at this spacing; at most {MAX_SURVEY_LANES} fit (widen the spacing or split the area)"
            ),
        }
    }
}

/// Where a pattern is entered: at its first or last lane, from either end.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Entry {
    /// Start at the last lane and work back.
    pub reversed: bool,
    /// Fly the first lane from its second end.
    pub flipped: bool,
}

impl Entry {
    /// The entry as 2 bits (bit 0 flipped, bit 1 reversed), for the task accounting.
    pub fn code(self) -> u8 {
        u8::from(self.flipped) | (u8::from(self.reversed) << 1)
    }

    pub fn from_code(c: u8) -> Entry {
        Entry {
            flipped: c & 1 != 0,
            reversed: c & 2 != 0,
        }
    }

    /// The four corners.
    pub const ALL: [Entry; 4] = [
        Entry {
            reversed: false,
            flipped: false,
        },
        Entry {
            reversed: false,
            flipped: true,
        },
        Entry {
            reversed: true,
            flipped: false,
        },
        Entry {
            reversed: true,
            flipped: true,
        },
    ];
}

#[inline]
fn dot(a: [f32; 2], b: [f32; 2]) -> f32 {
    a[0] * b[0] + a[1] * b[1]
}

/// A survey pattern without its lanes: enough to compute any one lane or waypoint in
/// O(edges), for the per-step task accounting (no 1 KB [`Lanes`] on every step).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pattern {
    pub heading_rad: f32,
    pub spacing_m: f32,
    n: u8,
    /// Offset across the heading of the first lane, m.
    first_s: f32,
}

impl Pattern {
    /// The pattern over `footprint` along `heading_rad`, `spacing_m` apart.
    pub fn new(
        footprint: &Polygon,
        spacing_m: f32,
        heading_rad: f32,
    ) -> Result<Pattern, LaneError> {
        if !(spacing_m > 0.0 && spacing_m.is_finite()) {
            return Err(LaneError::Spacing);
        }
        let n = normal(heading_rad);
        let (smin, smax) =
            footprint
                .vertices()
                .iter()
                .fold((f32::INFINITY, f32::NEG_INFINITY), |(lo, hi), p| {
                    let s = dot(*p, n);
                    (lo.min(s), hi.max(s))
                });
        let width = (smax - smin).max(0.0);
        // A width of exactly k spacings is k lanes, whatever the rounding of sin/cos.
        let needed = (libm::ceilf(width / spacing_m - 1.0e-4) as usize).max(1);
        if needed > MAX_SURVEY_LANES {
            return Err(LaneError::TooMany { needed });
        }
        Ok(Pattern {
            heading_rad,
            spacing_m,
            n: needed as u8,
            first_s: smin + 0.5 * (width - (needed - 1) as f32 * spacing_m),
        })
    }

    /// Lanes.
    pub fn len(&self) -> usize {
        self.n as usize
    }

    pub fn is_empty(&self) -> bool {
        self.n == 0
    }

    /// Waypoints (2 per lane).
    pub fn num_waypoints(&self) -> usize {
        2 * self.len()
    }

    /// Lane `k` (in offset order) over `footprint`, which must be the one the pattern
    /// was made for: it spans the footprint's extent along the heading over its whole
    /// strip.
    pub fn lane(&self, footprint: &Polygon, k: usize) -> Option<Lane> {
        if k >= self.len() {
            return None;
        }
        let (sin_h, cos_h) = (libm::sinf(self.heading_rad), libm::cosf(self.heading_rad));
        let u = [sin_h, cos_h];
        let n = [cos_h, -sin_h];
        let s = self.first_s + k as f32 * self.spacing_m;
        let (lo_s, hi_s) = (s - 0.5 * self.spacing_m, s + 0.5 * self.spacing_m);
        // The extent along u of the footprint within the strip: its vertices in the
        // strip and its edges' crossings of the strip's two sides.
        let (mut umin, mut umax) = (f32::INFINITY, f32::NEG_INFINITY);
        let mut take = |p: [f32; 2]| {
            let t = dot(p, u);
            umin = umin.min(t);
            umax = umax.max(t);
        };
        for p in footprint.vertices() {
            let sp = dot(*p, n);
            if lo_s <= sp && sp <= hi_s {
                take(*p);
            }
        }
        for (a, b) in footprint.edges() {
            let (sa, sb) = (dot(a, n), dot(b, n));
            for side in [lo_s, hi_s] {
                if (sa - side) * (sb - side) < 0.0 {
                    let f = (side - sa) / (sb - sa);
                    take([a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1])]);
                }
            }
        }
        if !(umin <= umax) {
            // A strip the footprint only touches: a point lane at its offset.
            umin = 0.0;
            umax = 0.0;
        }
        let at = |t: f32| [n[0] * s + u[0] * t, n[1] * s + u[1] * t];
        Some([at(umin), at(umax)])
    }

    /// Waypoint `i` of the pattern flown from `entry`: each lane's two ends, alternate
    /// lanes flown the other way.
    pub fn waypoint(&self, footprint: &Polygon, entry: Entry, i: usize) -> Option<[f32; 2]> {
        let n = self.len();
        let lane = i / 2;
        if lane >= n {
            return None;
        }
        let k = if entry.reversed { n - 1 - lane } else { lane };
        let [a, b] = self.lane(footprint, k)?;
        let forward = lane.is_multiple_of(2) != entry.flipped;
        let (first, second) = if forward { (a, b) } else { (b, a) };
        Some(if i.is_multiple_of(2) { first } else { second })
    }
}

fn normal(heading_rad: f32) -> [f32; 2] {
    [libm::cosf(heading_rad), -libm::sinf(heading_rad)]
}

impl Lanes {
    /// The lanes over `footprint` along `heading_rad`, `spacing_m` apart.
    pub fn along(
        footprint: &Polygon,
        spacing_m: f32,
        heading_rad: f32,
    ) -> Result<Lanes, LaneError> {
        let p = Pattern::new(footprint, spacing_m, heading_rad)?;
        let mut out = Lanes {
            heading_rad,
            spacing_m,
            n: p.n,
            lanes: [[[0.0; 2]; 2]; MAX_SURVEY_LANES],
        };
        for (k, lane) in out.lanes.iter_mut().take(p.len()).enumerate() {
            *lane = p.lane(footprint, k).unwrap_or([[0.0; 2]; 2]);
        }
        Ok(out)
    }

    /// The orientation with the fewest lanes (then the shortest total length) among
    /// the footprint's edge directions.
    pub fn fewest(footprint: &Polygon, spacing_m: f32) -> Result<Lanes, LaneError> {
        let mut best: Option<Lanes> = None;
        let mut err = LaneError::Spacing;
        for (a, b) in footprint.edges() {
            let h = libm::atan2f(b[0] - a[0], b[1] - a[1]);
            match Lanes::along(footprint, spacing_m, h) {
                Ok(l) => {
                    let better = best.is_none_or(|b| {
                        (l.len(), l.lanes_length_m()) < (b.len(), b.lanes_length_m())
                    });
                    if better {
                        best = Some(l);
                    }
                }
                Err(e) => err = e,
            }
        }
        best.ok_or(err)
    }

    pub fn len(&self) -> usize {
        self.n as usize
    }

    pub fn is_empty(&self) -> bool {
        self.n == 0
    }

    /// The lanes, in offset order.
    pub fn lanes(&self) -> &[Lane] {
        self.lanes.get(..self.n as usize).unwrap_or(&[])
    }

    /// Length of the lanes alone, m.
    pub fn lanes_length_m(&self) -> f32 {
        self.lanes()
            .iter()
            .map(|[a, b]| libm::hypotf(b[0] - a[0], b[1] - a[1]))
            .sum()
    }

    /// The pattern's waypoints from `entry`: each lane's two ends, alternate lanes
    /// flown the other way (2 per lane).
    pub fn waypoints(&self, entry: Entry) -> impl Iterator<Item = [f32; 2]> + '_ {
        let n = self.len();
        (0..n).flat_map(move |i| {
            let k = if entry.reversed { n - 1 - i } else { i };
            let [a, b] = self.lanes().get(k).copied().unwrap_or([[0.0; 2]; 2]);
            let forward = (i % 2 == 0) != entry.flipped;
            if forward { [a, b] } else { [b, a] }
        })
    }

    /// Distance from `p` to the nearest lane, m.
    pub fn distance_m(&self, p: [f32; 2]) -> f32 {
        self.lanes()
            .iter()
            .map(|[a, b]| {
                let e = [b[0] - a[0], b[1] - a[1]];
                let w = [p[0] - a[0], p[1] - a[1]];
                let ee = dot(e, e);
                // max/min, not clamp: no panic path for the link-time proof.
                #[allow(clippy::manual_clamp)]
                let t = if ee > 0.0 {
                    (dot(w, e) / ee).max(0.0).min(1.0)
                } else {
                    0.0
                };
                libm::hypotf(w[0] - t * e[0], w[1] - t * e[1])
            })
            .fold(f32::INFINITY, f32::min)
    }
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;

    fn poly(v: &[[f32; 2]]) -> Polygon {
        Polygon::new(v).unwrap()
    }

    /// Every footprint point on a fine grid lies within `spacing / 2` of a lane.
    fn assert_covers(f: &Polygon, l: &Lanes) {
        let (lo, hi) = f.bbox();
        let mut checked = 0;
        for i in 0..=200 {
            for j in 0..=200 {
                let p = [
                    lo[0] + (hi[0] - lo[0]) * i as f32 / 200.0,
                    lo[1] + (hi[1] - lo[1]) * j as f32 / 200.0,
                ];
                if f.contains(p[0], p[1]) {
                    checked += 1;
                    let d = l.distance_m(p);
                    assert!(d <= 0.5 * l.spacing_m + 1e-3, "{p:?} is {d} m from a lane");
                }
            }
        }
        assert!(checked > 1000);
    }

    #[test]
    fn lanes_cover_boxes_concave_outlines_and_any_heading() {
        let square = poly(&[[0.0, 0.0], [100.0, 0.0], [100.0, 60.0], [0.0, 60.0]]);
        let l = Lanes::along(&square, 20.0, core::f32::consts::FRAC_PI_2).unwrap();
        // East-west lanes across 60 m: 3, at y = 50, 30, 10 (offsets along
        // n = (cos h, -sin h), so north first here).
        assert_eq!(l.len(), 3);
        for (k, lane) in l.lanes().iter().enumerate() {
            let y = 50.0 - 20.0 * k as f32;
            assert!((lane[0][1] - y).abs() < 1e-3 && (lane[1][1] - y).abs() < 1e-3);
            assert!((lane[0][0] - 0.0).abs() < 1e-3 && (lane[1][0] - 100.0).abs() < 1e-3);
        }
        assert_covers(&square, &l);
        let ell = poly(&[
            [0.0, 0.0],
            [80.0, 0.0],
            [80.0, 30.0],
            [30.0, 30.0],
            [30.0, 90.0],
            [0.0, 90.0],
        ]);
        let tri = poly(&[[0.0, 0.0], [120.0, 10.0], [40.0, 70.0]]);
        for f in [&square, &ell, &tri] {
            for h_deg in [0.0f32, 17.0, 45.0, 90.0, 133.0] {
                let l = Lanes::along(f, 15.0, h_deg.to_radians()).unwrap();
                assert_covers(f, &l);
            }
            assert_covers(f, &Lanes::fewest(f, 15.0).unwrap());
        }
    }

    #[test]
    fn the_planner_orientation_takes_the_fewest_lanes() {
        // A long thin strip at 30 degrees: lanes along it, not across.
        let h = 30.0f32.to_radians();
        let (s, c) = (libm::sinf(h), libm::cosf(h));
        let along = [s * 300.0, c * 300.0];
        let across = [c * 40.0, -s * 40.0];
        let strip = poly(&[
            [0.0, 0.0],
            along,
            [along[0] + across[0], along[1] + across[1]],
            across,
        ]);
        let l = Lanes::fewest(&strip, 10.0).unwrap();
        assert_eq!(l.len(), 4);
        // Along the strip, either way round.
        let d = libm::fabsf(libm::sinf(l.heading_rad - h));
        assert!(d < 1e-3, "{}", l.heading_rad);
        assert_covers(&strip, &l);
    }

    #[test]
    fn waypoints_alternate_from_each_entry() {
        let square = poly(&[[0.0, 0.0], [100.0, 0.0], [100.0, 60.0], [0.0, 60.0]]);
        let l = Lanes::along(&square, 20.0, core::f32::consts::FRAC_PI_2).unwrap();
        let w: heapless::Vec<[f32; 2], 8> = l.waypoints(Entry::ALL[0]).collect();
        let xs: heapless::Vec<i32, 8> = w.iter().map(|p| p[0].round() as i32).collect();
        assert_eq!(xs.as_slice(), &[0, 100, 100, 0, 0, 100]);
        let w: heapless::Vec<[f32; 2], 8> = l.waypoints(Entry::ALL[3]).collect();
        // From the last lane (y = 10), flipped: its east end first; the pattern ends
        // at the first lane's west end.
        assert_eq!((w[0][0].round(), w[0][1].round()), (100.0, 10.0));
        assert_eq!((w[5][0].round(), w[5][1].round()), (0.0, 50.0));
    }

    #[test]
    fn bad_spacing_and_too_many_lanes_are_errors() {
        let square = poly(&[[0.0, 0.0], [100.0, 0.0], [100.0, 60.0], [0.0, 60.0]]);
        assert_eq!(Lanes::along(&square, 0.0, 0.0), Err(LaneError::Spacing));
        assert_eq!(
            Lanes::along(&square, f32::NAN, 0.0),
            Err(LaneError::Spacing)
        );
        assert_eq!(
            Lanes::along(&square, 0.5, 0.0),
            Err(LaneError::TooMany { needed: 200 })
        );
    }

    #[test]
    fn a_pattern_lays_the_same_waypoints_as_its_lanes() {
        let f = poly(&[
            [0.0, 0.0],
            [120.0, -10.0],
            [150.0, 90.0],
            [20.0, 110.0],
            [40.0, 50.0],
        ]);
        for h in [0.0f32, 0.5, 1.3, 2.9] {
            let l = Lanes::along(&f, 17.0, h).unwrap();
            let p = Pattern::new(&f, 17.0, h).unwrap();
            assert_eq!(p.num_waypoints(), 2 * l.len());
            for e in Entry::ALL {
                let want: std::vec::Vec<[f32; 2]> = l.waypoints(e).collect();
                let got: std::vec::Vec<[f32; 2]> = (0..p.num_waypoints())
                    .map(|i| p.waypoint(&f, e, i).unwrap())
                    .collect();
                assert_eq!(got, want);
                assert_eq!(Entry::from_code(e.code()), e);
            }
            assert!(p.waypoint(&f, Entry::ALL[0], p.num_waypoints()).is_none());
        }
    }
}
