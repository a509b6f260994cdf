//! The world the vehicle moves in: workspace bounds, seafloor, currents, obstacles and
//! areas of interest, as validated views over a tables section.
//!
//! Frame: local metres, x east, y north, depth positive down. Time in seconds from
//! mission start.
//!
//! Section layout (little-endian):
//! - `bounds`: 6 x f32 (x min/max, y min/max, depth min/max), `seafloor_uncertainty_m: f32`
//! - seafloor: `nx: u16, ny: u16, x0_m, y0_m, dx_m, dy_m: f32`, `values: [f32; nx*ny]`
//! - currents: `nx, ny, nz, nt: u16, x0_m, y0_m, dx_m, dy_m, scale_mps: f32`,
//!   `depths_m: [f32; nz]`, `times_s: [f32; nt]`, `u_mps`, `v_mps: [i16; nx*ny*nz*nt]`.
//!   Components are quantised as HYCOM ships them (`short` with a `scale_factor`): a
//!   component is `raw as f32 * scale_mps` m/s, `scale_mps` finite and in
//!   `(0, MAX_CURRENT_MPS]`, every decoded component within `MAX_CURRENT_MPS`. The host
//!   picks [`current_scale_mps`] (0.001 m/s, HYCOM's own, whenever the largest
//!   component fits in an `i16` at that step) and rounds with [`quantise_current`].
//! - obstacles: `count: u16`, `kinds: [u8; count]` (0 sphere, 1 box, 2 prism),
//!   `values: [f32; 6*count]` (sphere: centre, radius, 0, 0; box: min, max; prism:
//!   its footprint's bounding box, min and max, the depths being its depth range)
//! - areas: `count: u8`, `values: [f32; 6*count]` (min, max), `band_kinds: [u8; count]`
//!   (0 none, 1 depth, 2 altitude; see [`AreaBand`]), `bands: [f32; 2*count]` (the
//!   band's `[lo, hi]`, zeros for none), `by_s: [f32; count]` (deadline, `+inf` for none)
//! - tasks (format 7): `areas.dwell_s: [f32; count]`, 0 for an area without a dwell
//!   task, else the time (s) inside it that makes its proposition hold;
//!   `areas.survey_spacing_m: [f32; count]`, 0 for no survey, else its lane spacing;
//!   `areas.survey_heading_rad: [f32; count]`, the lanes' direction (compass). An area
//!   has at most one task ([`task`]); a survey's pattern fits `MAX_SURVEY_LANES`
//!   (checked after the polygons).
//! - polygons (format 6): `areas.polygon_n: [u8; areas]`, `obstacles.polygon_n: [u8;
//!   obstacles]` (0 for a box or sphere, else 3 to `MAX_POLYGON_VERTICES`; every prism
//!   has one), then `xy_m: [f32; 2*sum]`, the areas' footprints first, in order. A
//!   polygon area's or prism's `values` are its footprint's bounding box.
//!
//! Queries (total once decoded; NaN inputs give some finite answer, never a panic):
//! - [`World::seafloor_depth_m`]: bilinear, clamped at the grid edges.
//! - [`World::current_mps`]: bilinear in (x, y), linear between depth levels, linear
//!   between time slices; clamped outside the grid in x, y and depth, and held at the
//!   first slice before `times_s[0]` and at the last slice after the last time.
//! - [`World::obstacle_clearance_m`], [`World::label`] (closed boxes, [`box_contains`]).
//! - Validity ([`World::check_state`], [`World::check_segment`]) in `validity`.

// Negated float comparisons (`!(a < b)`) are deliberate: they also reject NaN.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

mod interp;
pub mod lanes;
pub mod polygon;
pub mod segment;
pub mod task;
mod validity;

pub use polygon::{Polygon, PolygonError};
pub use task::{NO_TASK_AREA, Task, TaskAreas};
pub use validity::Violation;

use serde::{Deserialize, Serialize};

use crate::capacity::{
    MAX_AREAS, MAX_CURRENT_DEPTHS, MAX_CURRENT_SAMPLES, MAX_CURRENT_TIMES, MAX_GRID_CELLS,
    MAX_OBSTACLES, MAX_POLYGON_POOL, MAX_POLYGON_VERTICES, MAX_SURVEY_LANES,
};
use crate::error::{DecodeError, DecodeErrorKind as K, Section};
use crate::le::{Full, LeScalar, LeView, Reader, Sink, SinkExt};
use crate::vehicle::{VehicleParams, VehicleState};
use interp::{bilinear, bilinear_raw, irregular, lerp, regular};

/// Largest coordinate magnitude (m) a world may use; keeps every distance finite in f32.
pub const MAX_COORD_M: f32 = 1.0e7;

/// Longest dwell an area may ask for, s (a day).
pub const MAX_DWELL_S: f32 = 86_400.0;

/// Widest survey lane spacing, m.
pub const MAX_SURVEY_SPACING_M: f32 = 10_000.0;
/// Largest current component (m/s) accepted; anything faster is a units mistake.
pub const MAX_CURRENT_MPS: f32 = 20.0;
/// The preferred quantum of a stored current component (m/s): HYCOM's `scale_factor`.
pub const CURRENT_QUANTUM_MPS: f32 = 0.001;

/// The scale (m/s per raw unit) for a field whose largest component magnitude is
/// `max_abs_mps`: [`CURRENT_QUANTUM_MPS`], or coarser when the largest component would
/// not fit an `i16` at that step (`max_abs_mps / 32767`, rounded up so it does).
/// Every field the core accepts (components within `MAX_CURRENT_MPS`) gets 0.001.
/// Never panics; a non-finite input is taken as `MAX_CURRENT_MPS`.
pub fn current_scale_mps(max_abs_mps: f32) -> f32 {
    let limit = i16::MAX as f32;
    let m = if max_abs_mps.is_finite() {
        max_abs_mps.abs().min(1.0e5)
    } else {
        MAX_CURRENT_MPS
    };
    if m <= CURRENT_QUANTUM_MPS * limit {
        return CURRENT_QUANTUM_MPS;
    }
    // One ulp up, so `m / scale` rounds to at most 32767.
    let s = m / limit;
    f32::from_bits(s.to_bits() + 1)
}

/// `v` m/s as a raw component at `scale_mps`: nearest, saturating at the `i16` range
/// (NaN gives 0).
pub fn quantise_current(v_mps: f32, scale_mps: f32) -> i16 {
    let q = crate::math::roundf(v_mps / scale_mps);
    if q.is_nan() {
        return 0;
    }
    q.max(i16::MIN as f32).min(i16::MAX as f32) as i16
}

/// Axis-aligned workspace extent.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Bounds {
    pub x_m: [f32; 2],
    pub y_m: [f32; 2],
    /// Surface (usually 0) to deepest allowed.
    pub depth_m: [f32; 2],
}

/// A regular (x, y) grid of samples, row-major: `values[j * nx + i]` at
/// `(x0_m + i * dx_m, y0_m + j * dy_m)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GridParts<'p> {
    pub nx: u16,
    pub ny: u16,
    pub x0_m: f32,
    pub y0_m: f32,
    pub dx_m: f32,
    pub dy_m: f32,
    pub values: &'p [f32],
}

/// Time-varying currents: raw components `u_raw`/`v_raw` (east/north; m/s =
/// `raw * scale_mps`) indexed `[((t * nz + k) * ny + j) * nx + i]` over the grid's
/// (x, y), `depths_m[k]` and `times_s[t]` (both strictly increasing).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CurrentParts<'p> {
    pub nx: u16,
    pub ny: u16,
    pub x0_m: f32,
    pub y0_m: f32,
    pub dx_m: f32,
    pub dy_m: f32,
    /// m/s per raw unit (see [`current_scale_mps`]).
    pub scale_mps: f32,
    pub depths_m: &'p [f32],
    pub times_s: &'p [f32],
    pub u_raw: &'p [i16],
    pub v_raw: &'p [i16],
}

impl CurrentParts<'static> {
    /// No current anywhere: one sample of zero.
    pub const NONE: CurrentParts<'static> = CurrentParts {
        nx: 1,
        ny: 1,
        x0_m: 0.0,
        y0_m: 0.0,
        dx_m: 1.0,
        dy_m: 1.0,
        scale_mps: CURRENT_QUANTUM_MPS,
        depths_m: &[0.0],
        times_s: &[0.0],
        u_raw: &[0],
        v_raw: &[0],
    };
}

/// An obstacle in (x, y, depth).
// The prism's inline footprint keeps obstacles `Copy` and allocation-free; they are
// read one at a time from the tables, never stored in bulk on the vehicle.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum Obstacle {
    Sphere {
        center_m: [f32; 3],
        radius_m: f32,
    },
    Box {
        min_m: [f32; 3],
        max_m: [f32; 3],
    },
    /// A polygon footprint extruded over depths `[min_m[2], max_m[2]]`; `min_m` and
    /// `max_m` are its bounding box.
    Prism {
        min_m: [f32; 3],
        max_m: [f32; 3],
        footprint: Polygon,
    },
}

impl Obstacle {
    /// Signed distance from `p` to the surface: positive outside, negative inside.
    #[inline]
    pub fn signed_distance_m(&self, p: [f32; 3]) -> f32 {
        match *self {
            Obstacle::Sphere { center_m, radius_m } => {
                let [dx, dy, dz] = sub(p, center_m);
                crate::math::sqrtf(dx * dx + dy * dy + dz * dz) - radius_m
            }
            Obstacle::Box { min_m, max_m } => box_signed_distance(min_m, max_m, p),
            Obstacle::Prism {
                min_m,
                max_m,
                ref footprint,
            } => footprint.prism_signed_distance_m([min_m[2], max_m[2]], p),
        }
    }

    /// A prism over `depth_m` with `footprint`, its bounding box filled in.
    pub fn prism(footprint: Polygon, depth_m: [f32; 2]) -> Obstacle {
        let (lo, hi) = footprint.bbox();
        Obstacle::Prism {
            min_m: [lo[0], lo[1], depth_m[0]],
            max_m: [hi[0], hi[1], depth_m[1]],
            footprint,
        }
    }

    /// The axis-aligned box that holds it.
    pub fn bounding_box(&self) -> ([f32; 3], [f32; 3]) {
        match *self {
            Obstacle::Sphere { center_m, radius_m } => (
                [
                    center_m[0] - radius_m,
                    center_m[1] - radius_m,
                    center_m[2] - radius_m,
                ],
                [
                    center_m[0] + radius_m,
                    center_m[1] + radius_m,
                    center_m[2] + radius_m,
                ],
            ),
            Obstacle::Box { min_m, max_m } | Obstacle::Prism { min_m, max_m, .. } => (min_m, max_m),
        }
    }
}

/// An obstacle as its tables record, before a prism's footprint is read: what the
/// per-step queries scan, since building every [`Obstacle`] would move a footprint's
/// worth of bytes for each one, prism or not.
#[derive(Debug, Clone, Copy)]
struct ObstacleRecord {
    kind: u8,
    v: [f32; 6],
    /// A prism's footprint: `n` vertices from vertex `off` of the pool.
    off: usize,
    n: usize,
}

impl ObstacleRecord {
    /// The axis-aligned box that holds it.
    #[inline]
    fn bounding_box(&self) -> ([f32; 3], [f32; 3]) {
        let [a, b, c, d, e, f] = self.v;
        if self.kind == OBSTACLE_SPHERE {
            ([a - d, b - d, c - d], [a + d, b + d, c + d])
        } else {
            ([a, b, c], [d, e, f])
        }
    }
}

/// Six little-endian f32 of an obstacle or area record (24 bytes).
#[inline]
fn record6(rec: &[u8]) -> [f32; 6] {
    let mut v = [0.0f32; 6];
    for (o, b) in v.iter_mut().zip(rec.chunks_exact(4)) {
        *o = f32::from_le(b).unwrap_or(0.0);
    }
    v
}

#[inline]
fn sub(a: [f32; 3], b: [f32; 3]) -> [f32; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

/// Signed distance to a closed box: Euclidean outside, minus the distance to the
/// nearest face inside.
#[inline]
pub(crate) fn box_signed_distance(min: [f32; 3], max: [f32; 3], p: [f32; 3]) -> f32 {
    let mut outside = 0.0f32;
    let mut inside = f32::NEG_INFINITY;
    for ((lo, hi), v) in min.into_iter().zip(max).zip(p) {
        // d > 0 outside along this axis, <= 0 inside (distance to the nearer face).
        let d = (lo - v).max(v - hi);
        if d > 0.0 {
            outside += d * d;
        }
        inside = inside.max(d);
    }
    if outside > 0.0 {
        crate::math::sqrtf(outside)
    } else {
        inside.min(0.0)
    }
}

/// THE closed-box membership test (`min <= p <= max` on every axis), shared by the
/// core's labels and the host's alphabet computation.
#[inline]
pub fn box_contains(min: [f32; 3], max: [f32; 3], p: [f32; 3]) -> bool {
    min.into_iter()
        .zip(max)
        .zip(p)
        .all(|((lo, hi), v)| lo <= v && v <= hi)
}

/// An area's own depth requirement (issue 18): inside its (x, y) footprint the allowed
/// depths are the hull of the global band's and this band's, and the area's
/// proposition holds only inside this band.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum AreaBand {
    /// The global band holds.
    None,
    /// Depth below the surface, `[lo, hi]` m. The global band's seafloor clearance
    /// still binds below it.
    Depth { min_m: f32, max_m: f32 },
    /// Altitude above the seafloor, `[lo, hi]` m (the seafloor uncertainty is added
    /// to `lo` for validity, as for the global band).
    Altitude { min_m: f32, max_m: f32 },
}

const BAND_NONE: u8 = 0;
const BAND_DEPTH: u8 = 1;
const BAND_ALTITUDE: u8 = 2;

impl AreaBand {
    fn kind_values(&self) -> (u8, [f32; 2]) {
        match *self {
            AreaBand::None => (BAND_NONE, [0.0, 0.0]),
            AreaBand::Depth { min_m, max_m } => (BAND_DEPTH, [min_m, max_m]),
            AreaBand::Altitude { min_m, max_m } => (BAND_ALTITUDE, [min_m, max_m]),
        }
    }

    fn from_kind(kind: u8, v: [f32; 2]) -> AreaBand {
        match kind {
            BAND_DEPTH => AreaBand::Depth {
                min_m: v[0],
                max_m: v[1],
            },
            BAND_ALTITUDE => AreaBand::Altitude {
                min_m: v[0],
                max_m: v[1],
            },
            _ => AreaBand::None,
        }
    }
}

/// An area of interest: a closed box in (x, y, depth), or a polygon footprint over a
/// depth range (the box is then its bounding box), optionally with its own band and a
/// deadline. Area `i` is proposition `i`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct AreaBox {
    pub min_m: [f32; 3],
    pub max_m: [f32; 3],
    pub band: AreaBand,
    /// Mission time (s from the start state's `t_s = 0`) by which the visit must
    /// happen: the proposition holds only at steps with `t_s <= by_s`. `+inf` for none.
    pub by_s: f32,
    /// Dwell task: seconds inside without leaving that make the proposition hold
    /// ([`task`]); 0 for a plain visit.
    pub dwell_s: f32,
    /// Survey task: lane spacing, m (0 for none), and the lanes' direction, rad
    /// (compass), of its lawnmower pattern ([`lanes::Pattern`]).
    pub survey_spacing_m: f32,
    pub survey_heading_rad: f32,
    /// The true (x, y) footprint, when it is a polygon.
    pub footprint: Option<Polygon>,
}

impl AreaBox {
    /// A box with the global band and no deadline.
    pub const fn new(min_m: [f32; 3], max_m: [f32; 3]) -> AreaBox {
        AreaBox {
            min_m,
            max_m,
            band: AreaBand::None,
            by_s: f32::INFINITY,
            dwell_s: 0.0,
            survey_spacing_m: 0.0,
            survey_heading_rad: 0.0,
            footprint: None,
        }
    }

    /// Where a loiter circles: the footprint's centre for a box; for a polygon the
    /// point of a 16 x 16 grid over its box farthest inside. With the distance from it
    /// to the footprint's edge, m.
    pub fn dwell_site(&self) -> ([f32; 2], f32) {
        let (lo, hi) = (
            [self.min_m[0], self.min_m[1]],
            [self.max_m[0], self.max_m[1]],
        );
        let centre = [0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1])];
        let Some(f) = &self.footprint else {
            let r = 0.5 * (hi[0] - lo[0]).min(hi[1] - lo[1]);
            return (centre, r.max(0.0));
        };
        let mut best = (centre, -f.signed_distance_m(centre[0], centre[1]));
        for i in 0..16 {
            for j in 0..16 {
                let p = [
                    lo[0] + (i as f32 + 0.5) / 16.0 * (hi[0] - lo[0]),
                    lo[1] + (j as f32 + 0.5) / 16.0 * (hi[1] - lo[1]),
                ];
                let inside_m = -f.signed_distance_m(p[0], p[1]);
                if inside_m > best.1 {
                    best = (p, inside_m);
                }
            }
        }
        (best.0, best.1.max(0.0))
    }

    /// A polygon area over depths `depth_m`, its box the footprint's bounding box.
    pub fn polygon(footprint: Polygon, depth_m: [f32; 2]) -> AreaBox {
        let (lo, hi) = footprint.bbox();
        AreaBox {
            footprint: Some(footprint),
            ..AreaBox::new([lo[0], lo[1], depth_m[0]], [hi[0], hi[1], depth_m[1]])
        }
    }

    /// Whether the closed area (box, or footprint over the depth range) holds `p`.
    #[inline]
    pub fn contains(&self, p: [f32; 3]) -> bool {
        box_contains(self.min_m, self.max_m, p)
            && self.footprint.is_none_or(|f| f.contains(p[0], p[1]))
    }

    /// Whether (x, y) is in the footprint at least `inset_m` inside its edges.
    #[inline]
    pub fn footprint_contains_inset(&self, x_m: f32, y_m: f32, inset_m: f32) -> bool {
        match self.footprint {
            Some(f) => f.contains_inset(x_m, y_m, inset_m),
            None => {
                let i = inset_m.max(0.0);
                self.min_m[0] + i <= x_m
                    && x_m <= self.max_m[0] - i
                    && self.min_m[1] + i <= y_m
                    && y_m <= self.max_m[1] - i
            }
        }
    }

    /// Whether the footprint and the rectangle `[x0, x1] x [y0, y1]` share a point.
    pub fn footprint_meets_rect(&self, x0: f32, y0: f32, x1: f32, y1: f32) -> bool {
        let boxes = x0 <= self.max_m[0]
            && self.min_m[0] <= x1
            && y0 <= self.max_m[1]
            && self.min_m[1] <= y1;
        boxes && self.footprint.is_none_or(|f| f.meets_rect(x0, y0, x1, y1))
    }
}

/// Everything the `world` section holds, for emitting one.
#[derive(Debug, Clone, Copy)]
pub struct WorldParts<'p> {
    pub bounds: Bounds,
    pub seafloor: GridParts<'p>,
    /// Seafloor depth uncertainty, added to the band's minimum altitude.
    pub seafloor_uncertainty_m: f32,
    pub currents: CurrentParts<'p>,
    pub obstacles: &'p [Obstacle],
    pub areas: &'p [AreaBox],
}

const OBSTACLE_SPHERE: u8 = 0;
const OBSTACLE_BOX: u8 = 1;
const OBSTACLE_PRISM: u8 = 2;

impl WorldParts<'_> {
    /// Writes the section body. Lengths are written as given; `World::decode` checks
    /// them, so the host should decode what it emitted.
    pub fn emit<S: Sink + ?Sized>(&self, sink: &mut S) -> Result<(), Full> {
        let b = &self.bounds;
        sink.array([
            b.x_m[0],
            b.x_m[1],
            b.y_m[0],
            b.y_m[1],
            b.depth_m[0],
            b.depth_m[1],
        ])?;
        sink.scalar(self.seafloor_uncertainty_m)?;
        let g = &self.seafloor;
        sink.scalar(g.nx)?;
        sink.scalar(g.ny)?;
        sink.array([g.x0_m, g.y0_m, g.dx_m, g.dy_m])?;
        sink.array(g.values.iter().copied())?;
        let c = &self.currents;
        let nz = u16::try_from(c.depths_m.len()).map_err(|_| Full)?;
        let nt = u16::try_from(c.times_s.len()).map_err(|_| Full)?;
        sink.array([c.nx, c.ny, nz, nt])?;
        sink.array([c.x0_m, c.y0_m, c.dx_m, c.dy_m, c.scale_mps])?;
        sink.array(c.depths_m.iter().copied())?;
        sink.array(c.times_s.iter().copied())?;
        sink.array(c.u_raw.iter().copied())?;
        sink.array(c.v_raw.iter().copied())?;
        let no = u16::try_from(self.obstacles.len()).map_err(|_| Full)?;
        sink.scalar(no)?;
        for o in self.obstacles {
            sink.scalar(match o {
                Obstacle::Sphere { .. } => OBSTACLE_SPHERE,
                Obstacle::Box { .. } => OBSTACLE_BOX,
                Obstacle::Prism { .. } => OBSTACLE_PRISM,
            })?;
        }
        for o in self.obstacles {
            match *o {
                Obstacle::Sphere { center_m, radius_m } => {
                    sink.array(center_m)?;
                    sink.array([radius_m, 0.0, 0.0])?;
                }
                Obstacle::Box { min_m, max_m } | Obstacle::Prism { min_m, max_m, .. } => {
                    sink.array(min_m)?;
                    sink.array(max_m)?;
                }
            }
        }
        let na = u8::try_from(self.areas.len()).map_err(|_| Full)?;
        sink.scalar(na)?;
        for a in self.areas {
            sink.array(a.min_m)?;
            sink.array(a.max_m)?;
        }
        for a in self.areas {
            sink.scalar(a.band.kind_values().0)?;
        }
        for a in self.areas {
            sink.array(a.band.kind_values().1)?;
        }
        sink.array(self.areas.iter().map(|a| a.by_s))?;
        sink.array(self.areas.iter().map(|a| a.dwell_s))?;
        sink.array(self.areas.iter().map(|a| a.survey_spacing_m))?;
        sink.array(self.areas.iter().map(|a| a.survey_heading_rad))?;
        let area_poly = |a: &AreaBox| a.footprint.map(|f| f.vertices().len() as u8);
        let obstacle_poly = |o: &Obstacle| match o {
            Obstacle::Prism { footprint, .. } => Some(footprint.vertices().len() as u8),
            _ => None,
        };
        sink.array(self.areas.iter().map(|a| area_poly(a).unwrap_or(0)))?;
        sink.array(self.obstacles.iter().map(|o| obstacle_poly(o).unwrap_or(0)))?;
        let footprints =
            self.areas
                .iter()
                .filter_map(|a| a.footprint)
                .chain(self.obstacles.iter().filter_map(|o| match o {
                    Obstacle::Prism { footprint, .. } => Some(*footprint),
                    _ => None,
                }));
        for f in footprints {
            for v in f.vertices() {
                sink.array(*v)?;
            }
        }
        Ok(())
    }
}

/// A validated regular (x, y) grid view.
#[derive(Debug, Clone, Copy)]
struct GridView<'a> {
    nx: u16,
    ny: u16,
    x0_m: f32,
    y0_m: f32,
    dx_m: f32,
    dy_m: f32,
    values: LeView<'a, f32>,
}

/// A validated current field view.
#[derive(Debug, Clone, Copy)]
struct CurrentView<'a> {
    nx: u16,
    ny: u16,
    x0_m: f32,
    y0_m: f32,
    dx_m: f32,
    dy_m: f32,
    scale_mps: f32,
    depths_m: LeView<'a, f32>,
    times_s: LeView<'a, f32>,
    u_raw: LeView<'a, i16>,
    v_raw: LeView<'a, i16>,
}

/// A validated world view over a `world` section body.
#[derive(Debug, Clone, Copy)]
pub struct World<'a> {
    bounds: Bounds,
    uncertainty_m: f32,
    seafloor: GridView<'a>,
    currents: CurrentView<'a>,
    obstacle_kinds: LeView<'a, u8>,
    obstacle_values: LeView<'a, f32>,
    area_values: LeView<'a, f32>,
    area_band_kinds: LeView<'a, u8>,
    area_bands: LeView<'a, f32>,
    area_by_s: LeView<'a, f32>,
    area_dwell_s: LeView<'a, f32>,
    area_survey_spacing_m: LeView<'a, f32>,
    area_survey_heading_rad: LeView<'a, f32>,
    area_polygon_n: LeView<'a, u8>,
    obstacle_polygon_n: LeView<'a, u8>,
    polygon_xy: LeView<'a, f32>,
    /// Areas (bit `i`) with a polygon footprint.
    polygon_areas: u64,
    /// Whether any obstacle is a prism (the per-step queries scan them apart).
    has_prisms: bool,
    /// Vertices of all the areas' footprints (where the obstacles' start in the pool).
    area_polygon_vertices: usize,
    /// Areas (bit `i`) with a band of their own: only these change validity.
    band_areas: u64,
    /// Areas (bit `i`) with a deadline: only these are time-gated.
    deadline_areas: u64,
    /// Areas (bit `i`) with a dwell task.
    dwell_areas: u64,
    /// Areas (bit `i`) with a survey task.
    survey_areas: u64,
}

fn range_err(r: &Reader<'_>, field: &'static str, v: f32, min: f32, max: f32) -> DecodeError {
    let v = if v.is_finite() { v as i64 } else { i64::MAX };
    r.err(
        field,
        K::OutOfRange {
            value: v,
            min: crate::math::floorf(min) as i64,
            max: crate::math::ceilf(max) as i64,
        },
    )
}

/// A finite coordinate within `MAX_COORD_M`.
fn coord(r: &mut Reader<'_>, field: &'static str) -> Result<f32, DecodeError> {
    let v = r.f32(field)?;
    if v.abs() > MAX_COORD_M {
        return Err(range_err(r, field, v, -MAX_COORD_M, MAX_COORD_M));
    }
    Ok(v)
}

/// A grid spacing: positive and at most `MAX_COORD_M`.
fn spacing(r: &mut Reader<'_>, field: &'static str) -> Result<f32, DecodeError> {
    let v = r.f32(field)?;
    if !(v > 0.0 && v <= MAX_COORD_M) {
        return Err(range_err(r, field, v, 0.0, MAX_COORD_M));
    }
    Ok(v)
}

fn side(r: &mut Reader<'_>, field: &'static str) -> Result<u16, DecodeError> {
    let n: u16 = r.scalar(field)?;
    if n == 0 {
        return Err(r.err(
            field,
            K::OutOfRange {
                value: 0,
                min: 1,
                max: u16::MAX as i64,
            },
        ));
    }
    Ok(n)
}

fn coord_array<'a>(
    r: &mut Reader<'a>,
    field: &'static str,
    n: usize,
    capacity: usize,
) -> Result<LeView<'a, f32>, DecodeError> {
    let v = r.f32_array(field, n, capacity)?;
    if let Some(i) = v.iter().position(|x| x.abs() > MAX_COORD_M) {
        let x = v.get(i).unwrap_or(0.0);
        return Err(range_err(r, field, x, -MAX_COORD_M, MAX_COORD_M).at(i));
    }
    Ok(v)
}

/// `n` vertices from vertex `off` of the pool (as far as it has them).
fn pool_vertices(
    xy: &LeView<'_, f32>,
    off: usize,
    n: usize,
) -> ([[f32; 2]; MAX_POLYGON_VERTICES], usize) {
    let mut v = [[0.0f32; 2]; MAX_POLYGON_VERTICES];
    let n = n.min(MAX_POLYGON_VERTICES);
    for (k, slot) in v.iter_mut().take(n).enumerate() {
        let i = 2 * (off + k);
        *slot = [
            xy.get(i).unwrap_or(f32::NAN),
            xy.get(i + 1).unwrap_or(f32::NAN),
        ];
    }
    (v, n)
}

/// Checks the footprints of `counts` (for the records `values`, 6 per item) from vertex
/// `off` of the pool; returns the mask of items with one and the vertices used.
#[allow(clippy::too_many_arguments)]
fn check_footprints(
    r: &Reader<'_>,
    counts: &LeView<'_, u8>,
    values: &LeView<'_, f32>,
    xy: &LeView<'_, f32>,
    mut off: usize,
    count_field: &'static str,
    polygon_field: &'static str,
) -> Result<(u64, usize), DecodeError> {
    let mut mask = 0u64;
    for (i, n) in counts.iter().enumerate() {
        let n = n as usize;
        if n == 0 {
            continue;
        }
        if !(3..=MAX_POLYGON_VERTICES).contains(&n) {
            return Err(r
                .err(
                    count_field,
                    K::OutOfRange {
                        value: n as i64,
                        min: 3,
                        max: MAX_POLYGON_VERTICES as i64,
                    },
                )
                .at(i));
        }
        let (v, n) = pool_vertices(xy, off, n);
        let verts = v.get(..n).unwrap_or(&[]);
        if Polygon::new(verts).is_err() {
            return Err(r.err(polygon_field, K::Inconsistent).at(i));
        }
        let val = |k: usize| values.get(i * 6 + k).unwrap_or(f32::NAN);
        let (x0, y0, x1, y1) = (val(0), val(1), val(3), val(4));
        if !verts
            .iter()
            .all(|p| x0 <= p[0] && p[0] <= x1 && y0 <= p[1] && p[1] <= y1)
        {
            // The record must be a box that holds the footprint: it is the fast test.
            return Err(r.err(polygon_field, K::Inconsistent).at(i));
        }
        if i < 64 {
            mask |= 1u64 << i;
        }
        off += n;
    }
    Ok((mask, off))
}

fn strictly_increasing(
    r: &Reader<'_>,
    field: &'static str,
    v: &LeView<'_, f32>,
) -> Result<(), DecodeError> {
    let mut prev = f32::NEG_INFINITY;
    for (i, x) in v.iter().enumerate() {
        if !(x > prev) {
            return Err(r.err(field, K::NotSorted { index: i as u64 }));
        }
        prev = x;
    }
    Ok(())
}

/// The vehicle's rule for a survey, looser than a plan's: a waypoint within twice the
/// planner's reach, a lane within its tolerance plus that reach (as visits are counted
/// on the bare areas, plans inside the navigation margin).
impl TaskAreas for World<'_> {
    #[inline]
    fn dwell_areas(&self) -> u64 {
        self.dwell_areas
    }
    #[inline]
    fn dwell_s(&self, i: usize) -> f32 {
        self.area_dwell_s.get(i).unwrap_or(0.0)
    }
    #[inline]
    fn survey_areas(&self) -> u64 {
        self.survey_areas
    }
    fn survey_waypoint(&self, i: usize, entry: lanes::Entry, k: usize) -> Option<[f32; 2]> {
        let (f, p) = self.survey_pattern(i)?;
        p.waypoint(&f, entry, k)
    }
    fn survey_waypoints(&self, i: usize) -> usize {
        self.survey_pattern(i).map_or(0, |(_, p)| p.num_waypoints())
    }
    fn survey_near(&self, i: usize, xy: [f32; 2]) -> bool {
        self.survey_box_near(i, xy, 2.0 * task::SURVEY_REACH_M)
    }
    fn survey_reach_m(&self) -> f32 {
        2.0 * task::SURVEY_REACH_M
    }
    fn survey_tolerance_m(&self, i: usize) -> f32 {
        self.survey_plan_tolerance_m(i) + task::SURVEY_REACH_M
    }
}

impl<'a> World<'a> {
    /// Decodes and validates a world section body.
    pub fn decode(body: &'a [u8]) -> Result<World<'a>, DecodeError> {
        let mut r = Reader::new(Section::World, body);
        let bx = [coord(&mut r, "bounds.x_m")?, coord(&mut r, "bounds.x_m")?];
        let by = [coord(&mut r, "bounds.y_m")?, coord(&mut r, "bounds.y_m")?];
        let bd = [
            coord(&mut r, "bounds.depth_m")?,
            coord(&mut r, "bounds.depth_m")?,
        ];
        if !(bx[0] < bx[1]) {
            return Err(r.err("bounds.x_m", K::NotSorted { index: 1 }));
        }
        if !(by[0] < by[1]) {
            return Err(r.err("bounds.y_m", K::NotSorted { index: 1 }));
        }
        if bd[0] < 0.0 {
            return Err(range_err(&r, "bounds.depth_m", bd[0], 0.0, MAX_COORD_M).at(0));
        }
        if !(bd[0] < bd[1]) {
            return Err(r.err("bounds.depth_m", K::NotSorted { index: 1 }));
        }
        let bounds = Bounds {
            x_m: bx,
            y_m: by,
            depth_m: bd,
        };
        let uncertainty_m = r.f32("seafloor_uncertainty_m")?;
        if !(0.0..=MAX_COORD_M).contains(&uncertainty_m) {
            return Err(range_err(
                &r,
                "seafloor_uncertainty_m",
                uncertainty_m,
                0.0,
                MAX_COORD_M,
            ));
        }

        let nx = side(&mut r, "seafloor.nx")?;
        let ny = side(&mut r, "seafloor.ny")?;
        let cells = nx as usize * ny as usize;
        if cells > MAX_GRID_CELLS {
            return Err(r.err(
                "seafloor.values",
                K::ExceedsCapacity {
                    value: cells as u64,
                    capacity: MAX_GRID_CELLS as u64,
                },
            ));
        }
        let seafloor = GridView {
            nx,
            ny,
            x0_m: coord(&mut r, "seafloor.x0_m")?,
            y0_m: coord(&mut r, "seafloor.y0_m")?,
            dx_m: spacing(&mut r, "seafloor.dx_m")?,
            dy_m: spacing(&mut r, "seafloor.dy_m")?,
            values: coord_array(&mut r, "seafloor.values", cells, MAX_GRID_CELLS)?,
        };

        let nx = side(&mut r, "currents.nx")?;
        let ny = side(&mut r, "currents.ny")?;
        let nz = side(&mut r, "currents.nz")?;
        let nt = side(&mut r, "currents.nt")?;
        if nz as usize > MAX_CURRENT_DEPTHS {
            return Err(r.err(
                "currents.depths_m",
                K::ExceedsCapacity {
                    value: nz as u64,
                    capacity: MAX_CURRENT_DEPTHS as u64,
                },
            ));
        }
        if nt as usize > MAX_CURRENT_TIMES {
            return Err(r.err(
                "currents.times_s",
                K::ExceedsCapacity {
                    value: nt as u64,
                    capacity: MAX_CURRENT_TIMES as u64,
                },
            ));
        }
        let samples = nx as usize * ny as usize * nz as usize * nt as usize;
        if samples > MAX_CURRENT_SAMPLES {
            return Err(r.err(
                "currents.u_mps",
                K::ExceedsCapacity {
                    value: samples as u64,
                    capacity: MAX_CURRENT_SAMPLES as u64,
                },
            ));
        }
        let x0_m = coord(&mut r, "currents.x0_m")?;
        let y0_m = coord(&mut r, "currents.y0_m")?;
        let dx_m = spacing(&mut r, "currents.dx_m")?;
        let dy_m = spacing(&mut r, "currents.dy_m")?;
        let scale_mps = r.f32("currents.scale_mps")?;
        if !(scale_mps > 0.0 && scale_mps <= MAX_CURRENT_MPS) {
            return Err(range_err(
                &r,
                "currents.scale_mps",
                scale_mps,
                0.0,
                MAX_CURRENT_MPS,
            ));
        }
        let depths_m = coord_array(&mut r, "currents.depths_m", nz as usize, MAX_CURRENT_DEPTHS)?;
        strictly_increasing(&r, "currents.depths_m", &depths_m)?;
        // Times up to ~ 300 years; the cap only keeps arithmetic finite.
        let times_s = coord_array(&mut r, "currents.times_s", nt as usize, MAX_CURRENT_TIMES)?;
        strictly_increasing(&r, "currents.times_s", &times_s)?;
        let mut component = |field| -> Result<LeView<'a, i16>, DecodeError> {
            let v: LeView<'a, i16> = r.array(field, samples, MAX_CURRENT_SAMPLES)?;
            let decoded = |raw: i16| raw as f32 * scale_mps;
            if let Some(i) = v.iter().position(|x| decoded(x).abs() > MAX_CURRENT_MPS) {
                let x = decoded(v.get(i).unwrap_or(0));
                return Err(range_err(&r, field, x, -MAX_CURRENT_MPS, MAX_CURRENT_MPS).at(i));
            }
            Ok(v)
        };
        let u_raw = component("currents.u_mps")?;
        let v_raw = component("currents.v_mps")?;
        let currents = CurrentView {
            nx,
            ny,
            x0_m,
            y0_m,
            dx_m,
            dy_m,
            scale_mps,
            depths_m,
            times_s,
            u_raw,
            v_raw,
        };

        let no: u16 = r.scalar("obstacles.count")?;
        let no = no as usize;
        let obstacle_kinds: LeView<'a, u8> = r.array("obstacles.kinds", no, MAX_OBSTACLES)?;
        let obstacle_values = coord_array(&mut r, "obstacles.values", no * 6, MAX_OBSTACLES * 6)?;
        for i in 0..no {
            let val = |k: usize| obstacle_values.get(i * 6 + k).unwrap_or(0.0);
            match obstacle_kinds.get(i) {
                Some(OBSTACLE_SPHERE) => {
                    let radius = val(3);
                    if !(radius > 0.0) {
                        return Err(
                            range_err(&r, "obstacles.radius_m", radius, 0.0, MAX_COORD_M).at(i),
                        );
                    }
                    if val(4) != 0.0 || val(5) != 0.0 {
                        return Err(r.err("obstacles.values", K::Inconsistent).at(i));
                    }
                }
                Some(OBSTACLE_BOX | OBSTACLE_PRISM) => {
                    if !(0..3).all(|a| val(a) <= val(a + 3)) {
                        return Err(r.err("obstacles.max_m", K::Inconsistent).at(i));
                    }
                }
                k => {
                    return Err(r
                        .err(
                            "obstacles.kinds",
                            K::OutOfRange {
                                value: k.unwrap_or(0) as i64,
                                min: 0,
                                max: OBSTACLE_PRISM as i64,
                            },
                        )
                        .at(i));
                }
            }
        }

        let na: u8 = r.scalar("areas.count")?;
        let na = na as usize;
        if na > MAX_AREAS {
            return Err(r.err(
                "areas.count",
                K::ExceedsCapacity {
                    value: na as u64,
                    capacity: MAX_AREAS as u64,
                },
            ));
        }
        let area_values = coord_array(&mut r, "areas.values", na * 6, MAX_AREAS * 6)?;
        for i in 0..na {
            let val = |k: usize| area_values.get(i * 6 + k).unwrap_or(0.0);
            if !(0..3).all(|a| val(a) <= val(a + 3)) {
                return Err(r.err("areas.max_m", K::Inconsistent).at(i));
            }
        }
        let area_band_kinds: LeView<'a, u8> = r.array("areas.band_kinds", na, MAX_AREAS)?;
        let area_bands = coord_array(&mut r, "areas.bands", na * 2, MAX_AREAS * 2)?;
        // +inf (no deadline) is allowed here, so not `f32_array`.
        let area_by_s: LeView<'a, f32> = r.array("areas.by_s", na, MAX_AREAS)?;
        let (mut band_areas, mut deadline_areas) = (0u64, 0u64);
        for i in 0..na.min(64) {
            let kind = area_band_kinds.get(i).unwrap_or(BAND_NONE);
            let (lo, hi) = (
                area_bands.get(i * 2).unwrap_or(0.0),
                area_bands.get(i * 2 + 1).unwrap_or(0.0),
            );
            match kind {
                BAND_NONE => {
                    if lo != 0.0 || hi != 0.0 {
                        return Err(r.err("areas.bands", K::Inconsistent).at(i));
                    }
                }
                BAND_DEPTH | BAND_ALTITUDE => {
                    if !(0.0 <= lo && lo <= hi) {
                        return Err(r.err("areas.bands", K::Inconsistent).at(i));
                    }
                    band_areas |= 1u64 << i;
                }
                k => {
                    return Err(r
                        .err(
                            "areas.band_kinds",
                            K::OutOfRange {
                                value: k as i64,
                                min: 0,
                                max: 2,
                            },
                        )
                        .at(i));
                }
            }
            let by = area_by_s.get(i).unwrap_or(f32::INFINITY);
            // +inf is "no deadline"; NaN and negative times are rejected.
            if !(by >= 0.0) {
                return Err(range_err(&r, "areas.by_s", by, 0.0, MAX_COORD_M).at(i));
            }
            if by.is_finite() {
                deadline_areas |= 1u64 << i;
            }
        }
        let area_dwell_s = coord_array(&mut r, "areas.dwell_s", na, MAX_AREAS)?;
        let mut dwell_areas = 0u64;
        for i in 0..na.min(64) {
            let d = area_dwell_s.get(i).unwrap_or(0.0);
            if !(0.0..=MAX_DWELL_S).contains(&d) {
                return Err(range_err(&r, "areas.dwell_s", d, 0.0, MAX_DWELL_S).at(i));
            }
            if d > 0.0 {
                dwell_areas |= 1u64 << i;
            }
        }
        let area_survey_spacing_m = coord_array(&mut r, "areas.survey_spacing_m", na, MAX_AREAS)?;
        let area_survey_heading_rad =
            coord_array(&mut r, "areas.survey_heading_rad", na, MAX_AREAS)?;
        let mut survey_areas = 0u64;
        for i in 0..na.min(64) {
            let sp = area_survey_spacing_m.get(i).unwrap_or(0.0);
            if !(0.0..=MAX_SURVEY_SPACING_M).contains(&sp) {
                return Err(
                    range_err(&r, "areas.survey_spacing_m", sp, 0.0, MAX_SURVEY_SPACING_M).at(i),
                );
            }
            let h = area_survey_heading_rad.get(i).unwrap_or(0.0);
            if !(h.abs() <= 2.0 * core::f32::consts::TAU) {
                let tau2 = 2.0 * core::f32::consts::TAU;
                return Err(range_err(&r, "areas.survey_heading_rad", h, -tau2, tau2).at(i));
            }
            if sp > 0.0 {
                if dwell_areas & (1u64 << i) != 0 {
                    // One task an area.
                    return Err(r.err("areas.survey_spacing_m", K::Inconsistent).at(i));
                }
                survey_areas |= 1u64 << i;
            }
        }
        let area_polygon_n: LeView<'a, u8> = r.array("areas.polygon_n", na, MAX_AREAS)?;
        let obstacle_polygon_n: LeView<'a, u8> =
            r.array("obstacles.polygon_n", no, MAX_OBSTACLES)?;
        let total: usize = area_polygon_n
            .iter()
            .chain(obstacle_polygon_n.iter())
            .map(usize::from)
            .sum();
        if total > MAX_POLYGON_POOL {
            return Err(r.err(
                "polygons.xy_m",
                K::ExceedsCapacity {
                    value: total as u64,
                    capacity: MAX_POLYGON_POOL as u64,
                },
            ));
        }
        let polygon_xy = coord_array(&mut r, "polygons.xy_m", total * 2, MAX_POLYGON_POOL * 2)?;
        let (polygon_areas, area_polygon_vertices) = check_footprints(
            &r,
            &area_polygon_n,
            &area_values,
            &polygon_xy,
            0,
            "areas.polygon_n",
            "areas.polygon",
        )?;
        let (prisms, _) = check_footprints(
            &r,
            &obstacle_polygon_n,
            &obstacle_values,
            &polygon_xy,
            area_polygon_vertices,
            "obstacles.polygon_n",
            "obstacles.polygon",
        )?;
        for i in 0..no {
            let prism = obstacle_kinds.get(i) == Some(OBSTACLE_PRISM);
            let has = i < 64 && prisms & (1u64 << i) != 0;
            if prism != has {
                // A prism needs its footprint, and only a prism has one.
                return Err(r.err("obstacles.polygon_n", K::Inconsistent).at(i));
            }
        }
        r.finish()?;
        let world = World {
            bounds,
            uncertainty_m,
            seafloor,
            currents,
            obstacle_kinds,
            obstacle_values,
            area_values,
            area_band_kinds,
            area_bands,
            area_by_s,
            area_dwell_s,
            area_survey_spacing_m,
            area_survey_heading_rad,
            area_polygon_n,
            obstacle_polygon_n,
            polygon_xy,
            polygon_areas,
            has_prisms: prisms != 0,
            area_polygon_vertices,
            band_areas,
            deadline_areas,
            dwell_areas,
            survey_areas,
        };
        // Every survey's pattern fits: the per-step accounting can always lay it.
        let mut m = survey_areas;
        while m != 0 {
            let i = m.trailing_zeros() as usize;
            m &= m - 1;
            if world.survey_pattern(i).is_none() {
                return Err(DecodeError::new(
                    Section::World,
                    "areas.survey_spacing_m",
                    K::ExceedsCapacity {
                        value: u64::from(u8::MAX),
                        capacity: MAX_SURVEY_LANES as u64,
                    },
                )
                .at(i));
            }
        }
        Ok(world)
    }

    pub fn bounds(&self) -> Bounds {
        self.bounds
    }

    /// Added to the band's minimum altitude.
    pub fn seafloor_uncertainty_m(&self) -> f32 {
        self.uncertainty_m
    }

    /// Seafloor depth at (x, y): bilinear between grid nodes, clamped at the edges.
    #[inline]
    pub fn seafloor_depth_m(&self, x_m: f32, y_m: f32) -> f32 {
        let g = &self.seafloor;
        let bx = regular(x_m, g.x0_m, g.dx_m, g.nx as usize);
        let by = regular(y_m, g.y0_m, g.dy_m, g.ny as usize);
        bilinear(&g.values, 0, g.nx as usize, bx, by)
    }

    /// Seafloor grid shape `(nx, ny, x0_m, y0_m, dx_m, dy_m)`, for plots and exports.
    pub fn seafloor_grid(&self) -> (u16, u16, f32, f32, f32, f32) {
        let g = &self.seafloor;
        (g.nx, g.ny, g.x0_m, g.y0_m, g.dx_m, g.dy_m)
    }

    /// The seafloor sample at node (i, j).
    pub fn seafloor_node_m(&self, i: usize, j: usize) -> Option<f32> {
        let g = &self.seafloor;
        if i >= g.nx as usize || j >= g.ny as usize {
            return None;
        }
        g.values.get(j * g.nx as usize + i)
    }

    /// Current (east, north) m/s at (x, y, depth, t). Bilinear in (x, y), linear in
    /// depth between levels and in time between slices; clamped outside the grid and
    /// the depth levels, held at the first / last slice before / after the tabulated
    /// times. The interpolation runs on the raw components and is scaled once at the
    /// end (interpolation is linear, so this is `raw * scale_mps` interpolated, up to
    /// f32 rounding).
    #[inline]
    pub fn current_mps(&self, x_m: f32, y_m: f32, depth_m: f32, t_s: f32) -> [f32; 2] {
        let c = &self.currents;
        let (nx, ny) = (c.nx as usize, c.ny as usize);
        let nz = c.depths_m.len();
        let bx = regular(x_m, c.x0_m, c.dx_m, nx);
        let by = regular(y_m, c.y0_m, c.dy_m, ny);
        let bz = irregular(depth_m, &c.depths_m);
        let bt = irregular(t_s, &c.times_s);
        let plane = nx * ny;
        let at_level = |t: usize, k: usize| {
            let base = (t * nz + k) * plane;
            [
                bilinear_raw(&c.u_raw, base, nx, bx, by),
                bilinear_raw(&c.v_raw, base, nx, bx, by),
            ]
        };
        let at_time = |t: usize| {
            let a = at_level(t, bz.lo);
            if bz.w == 0.0 {
                a
            } else {
                let b = at_level(t, bz.hi);
                [lerp(a[0], b[0], bz.w), lerp(a[1], b[1], bz.w)]
            }
        };
        let a = at_time(bt.lo);
        let raw = if bt.w == 0.0 {
            a
        } else {
            let b = at_time(bt.hi);
            [lerp(a[0], b[0], bt.w), lerp(a[1], b[1], bt.w)]
        };
        [raw[0] * c.scale_mps, raw[1] * c.scale_mps]
    }

    /// Current grid shape `(nx, ny, nz, nt, dx_m, dy_m, scale_mps)`, for reports.
    pub fn current_grid(&self) -> (u16, u16, usize, usize, f32, f32, f32) {
        let c = &self.currents;
        (
            c.nx,
            c.ny,
            c.depths_m.len(),
            c.times_s.len(),
            c.dx_m,
            c.dy_m,
            c.scale_mps,
        )
    }

    /// Tabulated current times `(first, last)`; outside them the field is held.
    pub fn current_time_range_s(&self) -> (f32, f32) {
        let t = &self.currents.times_s;
        (
            t.get(0).unwrap_or(0.0),
            t.get(t.len().saturating_sub(1)).unwrap_or(0.0),
        )
    }

    pub fn num_obstacles(&self) -> usize {
        self.obstacle_kinds.len()
    }

    /// Samples of each current component (nx * ny * depths * times).
    pub fn current_samples(&self) -> usize {
        let c = &self.currents;
        c.nx as usize * c.ny as usize * c.depths_m.len() * c.times_s.len()
    }

    /// Obstacle `i`.
    pub fn obstacle(&self, i: usize) -> Option<Obstacle> {
        self.obstacles().nth(i)
    }

    /// The footprint of `n` vertices from vertex `off` of the pool.
    fn pool_polygon(&self, off: usize, n: usize) -> Polygon {
        let (v, n) = pool_vertices(&self.polygon_xy, off, n);
        Polygon::from_trusted(v.get(..n).unwrap_or(&[]))
    }

    /// The obstacles' records with their footprints' places in the pool, in order.
    fn obstacle_records(&self) -> impl Iterator<Item = ObstacleRecord> + '_ {
        let mut off = self.area_polygon_vertices;
        self.obstacle_kinds
            .iter()
            .zip(self.obstacle_values.as_bytes().chunks_exact(24))
            .enumerate()
            .map(move |(i, (kind, rec))| {
                let n = if kind == OBSTACLE_PRISM {
                    self.obstacle_polygon_n.get(i).unwrap_or(0) as usize
                } else {
                    0
                };
                let r = ObstacleRecord {
                    kind,
                    v: record6(rec),
                    off,
                    n,
                };
                off += n;
                r
            })
    }

    /// The obstacle of a record (a prism's footprint read from the pool).
    fn obstacle_of(&self, r: &ObstacleRecord) -> Obstacle {
        let [a, b, c, d, e, f] = r.v;
        match r.kind {
            OBSTACLE_SPHERE => Obstacle::Sphere {
                center_m: [a, b, c],
                radius_m: d,
            },
            OBSTACLE_PRISM => Obstacle::Prism {
                min_m: [a, b, c],
                max_m: [d, e, f],
                footprint: self.pool_polygon(r.off, r.n),
            },
            _ => Obstacle::Box {
                min_m: [a, b, c],
                max_m: [d, e, f],
            },
        }
    }

    /// [`Obstacle::signed_distance_m`] of a record, without building the obstacle.
    #[inline]
    fn record_distance_m(&self, r: &ObstacleRecord, p: [f32; 3]) -> f32 {
        let [a, b, c, d, e, f] = r.v;
        match r.kind {
            OBSTACLE_SPHERE => {
                let [dx, dy, dz] = sub(p, [a, b, c]);
                crate::math::sqrtf(dx * dx + dy * dy + dz * dz) - d
            }
            OBSTACLE_PRISM => self.prism_distance_m(r, p),
            _ => box_signed_distance([a, b, c], [d, e, f], p),
        }
    }

    /// A prism record's signed distance: out of line, so that the loops over spheres
    /// and boxes stay as small as they were before prisms.
    #[cold]
    #[inline(never)]
    fn prism_distance_m(&self, r: &ObstacleRecord, p: [f32; 3]) -> f32 {
        self.pool_polygon(r.off, r.n)
            .prism_signed_distance_m([r.v[2], r.v[5]], p)
    }

    pub fn obstacles(&self) -> impl Iterator<Item = Obstacle> + '_ {
        self.obstacle_records().map(|r| self.obstacle_of(&r))
    }

    /// Distance from (x, y, depth) to the nearest obstacle surface: negative (or 0 on
    /// a box's surface) inside one, `f32::INFINITY` when there are none.
    #[inline]
    pub fn obstacle_clearance_m(&self, x_m: f32, y_m: f32, depth_m: f32) -> f32 {
        let p = [x_m, y_m, depth_m];
        // Spheres and boxes straight off their records (every step asks this); the
        // prisms, if any, in a pass of their own.
        let mut best = f32::INFINITY;
        for (kind, rec) in self
            .obstacle_kinds
            .iter()
            .zip(self.obstacle_values.as_bytes().chunks_exact(24))
        {
            let [a, b, c, d, e, f] = record6(rec);
            let dist = match kind {
                OBSTACLE_SPHERE => {
                    let [dx, dy, dz] = sub(p, [a, b, c]);
                    crate::math::sqrtf(dx * dx + dy * dy + dz * dz) - d
                }
                OBSTACLE_PRISM => continue,
                _ => box_signed_distance([a, b, c], [d, e, f], p),
            };
            best = best.min(dist);
        }
        if self.has_prisms {
            best = best.min(self.prisms_clearance_m(p));
        }
        best
    }

    /// The least signed distance from `p` to a prism.
    #[cold]
    #[inline(never)]
    fn prisms_clearance_m(&self, p: [f32; 3]) -> f32 {
        self.obstacle_records()
            .filter(|r| r.kind == OBSTACLE_PRISM)
            .map(|r| self.record_distance_m(&r, p))
            .fold(f32::INFINITY, f32::min)
    }

    /// The clearance of the first obstacle found closer than `margin_m` to the point,
    /// or `None`; cheaper than [`World::obstacle_clearance_m`] (no square root unless
    /// one is that close).
    #[inline]
    pub fn obstacle_within_m(
        &self,
        x_m: f32,
        y_m: f32,
        depth_m: f32,
        margin_m: f32,
    ) -> Option<f32> {
        let p = [x_m, y_m, depth_m];
        // As for the clearance: spheres and boxes off their records, prisms apart.
        let found = self
            .obstacle_kinds
            .iter()
            .zip(self.obstacle_values.as_bytes().chunks_exact(24))
            .find_map(|(kind, rec)| {
                let [a, b, c, d, e, f] = record6(rec);
                let dist = match kind {
                    OBSTACLE_SPHERE => {
                        let [dx, dy, dz] = sub(p, [a, b, c]);
                        let reach = d + margin_m;
                        let d2 = dx * dx + dy * dy + dz * dz;
                        if !(reach > 0.0 && d2 < reach * reach) {
                            return None;
                        }
                        crate::math::sqrtf(d2) - d
                    }
                    OBSTACLE_PRISM => return None,
                    _ => {
                        // The signed distance is at least the largest per-axis one, so
                        // a point that far from the slab on any axis is not within.
                        let (lo, hi) = ([a, b, c], [d, e, f]);
                        if !lo
                            .into_iter()
                            .zip(hi)
                            .zip(p)
                            .all(|((lo, hi), v)| (lo - v).max(v - hi) < margin_m)
                        {
                            return None;
                        }
                        box_signed_distance(lo, hi, p)
                    }
                };
                (dist < margin_m).then_some(dist)
            });
        if found.is_some() || !self.has_prisms {
            return found;
        }
        self.prism_within_m(p, margin_m)
    }

    /// The clearance of the first prism closer than `margin_m` to `p`, if any.
    #[cold]
    #[inline(never)]
    fn prism_within_m(&self, p: [f32; 3], margin_m: f32) -> Option<f32> {
        self.obstacle_records()
            .filter(|r| r.kind == OBSTACLE_PRISM)
            .find_map(|r| {
                let (lo, hi) = r.bounding_box();
                // A prism's bounding box is no further than the prism.
                let near = lo
                    .into_iter()
                    .zip(hi)
                    .zip(p)
                    .all(|((lo, hi), v)| (lo - v).max(v - hi) < margin_m);
                let d = if near {
                    self.record_distance_m(&r, p)
                } else {
                    f32::INFINITY
                };
                (d < margin_m).then_some(d)
            })
    }

    pub fn num_areas(&self) -> usize {
        self.area_values.len() / 6
    }

    /// Area `i` (proposition `i`).
    pub fn area(&self, i: usize) -> Option<AreaBox> {
        if i >= self.num_areas() {
            return None;
        }
        let v = |k: usize| self.area_values.get(i * 6 + k).unwrap_or(0.0);
        Some(AreaBox {
            min_m: [v(0), v(1), v(2)],
            max_m: [v(3), v(4), v(5)],
            band: self.area_band(i),
            by_s: self.area_by_s.get(i).unwrap_or(f32::INFINITY),
            dwell_s: self.area_dwell_s.get(i).unwrap_or(0.0),
            survey_spacing_m: self.area_survey_spacing_m.get(i).unwrap_or(0.0),
            survey_heading_rad: self.area_survey_heading_rad.get(i).unwrap_or(0.0),
            footprint: self.area_polygon(i),
        })
    }

    /// Area `i`'s (x, y) footprint as a polygon: its own, or its box's four corners.
    pub fn area_footprint(&self, i: usize) -> Option<Polygon> {
        if let Some(p) = self.area_polygon(i) {
            return Some(p);
        }
        let v = |k: usize| self.area_values.get(i * 6 + k);
        let (x0, y0, x1, y1) = (v(0)?, v(1)?, v(3)?, v(4)?);
        Polygon::new(&[[x0, y0], [x1, y0], [x1, y1], [x0, y1]]).ok()
    }

    /// Area `i`'s survey: its footprint and pattern (`None` without a survey).
    pub fn survey_pattern(&self, i: usize) -> Option<(Polygon, lanes::Pattern)> {
        let spacing = self.area_survey_spacing_m.get(i).filter(|s| *s > 0.0)?;
        let heading = self.area_survey_heading_rad.get(i)?;
        let f = self.area_footprint(i)?;
        let p = lanes::Pattern::new(&f, spacing, heading).ok()?;
        Some((f, p))
    }

    /// How far off a lane's line a plan may fly it: a quarter of the spacing, m.
    pub fn survey_plan_tolerance_m(&self, i: usize) -> f32 {
        0.25 * self.area_survey_spacing_m.get(i).unwrap_or(0.0)
    }

    /// Whether (x, y) lies within `reach_m` of area `i`'s box (lane ends may poke a
    /// little past a slanted edge: the spacing is added).
    pub fn survey_box_near(&self, i: usize, xy: [f32; 2], reach_m: f32) -> bool {
        let v = |k: usize| self.area_values.get(i * 6 + k).unwrap_or(0.0);
        let r = reach_m + self.area_survey_spacing_m.get(i).unwrap_or(0.0);
        xy[0] >= v(0) - r && xy[0] <= v(3) + r && xy[1] >= v(1) - r && xy[1] <= v(4) + r
    }

    /// Area `i`'s polygon footprint, if it has one.
    pub fn area_polygon(&self, i: usize) -> Option<Polygon> {
        if i >= 64 || self.polygon_areas & (1u64 << i) == 0 {
            return None;
        }
        let n = self.area_polygon_n.get(i)? as usize;
        let off: usize = self.area_polygon_n.iter().take(i).map(usize::from).sum();
        Some(self.pool_polygon(off, n))
    }

    /// The areas (bit `i`) with a polygon footprint.
    #[inline]
    pub fn polygon_areas(&self) -> u64 {
        self.polygon_areas
    }

    /// The areas of `mask` whose polygon footprints hold (x, y) at least `inset_m`
    /// inside (box areas of `mask` are kept as they are). Out of line: `label` runs
    /// every step, and most worlds have no polygon.
    #[cold]
    #[inline(never)]
    fn in_own_footprints(&self, mask: u64, x_m: f32, y_m: f32, inset_m: f32) -> u64 {
        let mut keep = mask;
        let mut m = mask & self.polygon_areas;
        while m != 0 {
            let i = m.trailing_zeros() as usize;
            m &= m - 1;
            if !self
                .area_polygon(i)
                .is_some_and(|f| f.contains_inset(x_m, y_m, inset_m))
            {
                keep &= !(1u64 << i);
            }
        }
        keep
    }

    /// Area `i`'s own band ([`AreaBand::None`] past the end).
    #[inline]
    pub fn area_band(&self, i: usize) -> AreaBand {
        let kind = self.area_band_kinds.get(i).unwrap_or(BAND_NONE);
        if kind == BAND_NONE {
            return AreaBand::None;
        }
        let v = |k: usize| self.area_bands.get(i * 2 + k).unwrap_or(0.0);
        AreaBand::from_kind(kind, [v(0), v(1)])
    }

    /// The areas (bit `i`) with a band of their own.
    #[inline]
    pub fn band_areas(&self) -> u64 {
        self.band_areas
    }

    /// The areas (bit `i`) with a deadline.
    #[inline]
    pub fn deadline_areas(&self) -> u64 {
        self.deadline_areas
    }

    /// The areas of `mask` whose deadline has passed at mission time `t_s`.
    #[inline]
    pub fn late_areas(&self, t_s: f32) -> u64 {
        let mut late = 0u64;
        let mut m = self.deadline_areas;
        while m != 0 {
            let i = m.trailing_zeros() as usize;
            m &= m - 1;
            // NaN time counts as late: a deadline never holds on a broken state.
            if !(t_s <= self.area_by_s.get(i).unwrap_or(f32::INFINITY)) {
                late |= 1u64 << i;
            }
        }
        late
    }

    /// The depths `[shallow, deep]` area `i`'s own band holds at (x, y), intersected
    /// with its box's depths (`shallow > deep`: none); the box's depths without a band.
    pub fn area_depth_range_m(&self, i: usize, x_m: f32, y_m: f32) -> (f32, f32) {
        let Some(a) = self.area(i) else {
            return (1.0, 0.0);
        };
        let (lo, hi) = match a.band {
            AreaBand::None => (a.min_m[2], a.max_m[2]),
            AreaBand::Depth { min_m, max_m } => (min_m, max_m),
            AreaBand::Altitude { min_m, max_m } => {
                let floor = self.seafloor_depth_m(x_m, y_m);
                (floor - max_m, floor - min_m)
            }
        };
        (lo.max(a.min_m[2]), hi.min(a.max_m[2]))
    }

    /// Whether the areas of `mask` holding a point by their boxes also hold it by
    /// their own bands: the mask of those that do.
    #[inline]
    fn in_own_bands(&self, mask: u64, x_m: f32, y_m: f32, depth_m: f32) -> u64 {
        let mut keep = mask;
        let mut m = mask & self.band_areas;
        while m != 0 {
            let i = m.trailing_zeros() as usize;
            m &= m - 1;
            let ok = match self.area_band(i) {
                AreaBand::None => true,
                AreaBand::Depth { min_m, max_m } => min_m <= depth_m && depth_m <= max_m,
                AreaBand::Altitude { min_m, max_m } => {
                    let alt = self.seafloor_depth_m(x_m, y_m) - depth_m;
                    min_m <= alt && alt <= max_m
                }
            };
            if !ok {
                keep &= !(1u64 << i);
            }
        }
        keep
    }

    pub fn areas(&self) -> impl Iterator<Item = AreaBox> + '_ {
        (0..self.num_areas()).filter_map(|i| self.area(i))
    }

    /// The label at (x, y, depth) with the footprints of the areas in `mask` shrunk by
    /// `inset_m` in x and y (depth comes from a pressure sensor and takes no margin);
    /// the other areas are left out.
    pub fn label_inset(&self, x_m: f32, y_m: f32, depth_m: f32, inset_m: f32, mask: u64) -> u64 {
        let mut label = 0u64;
        for (i, rec) in self.area_values.as_bytes().chunks_exact(24).enumerate() {
            let [x0, y0, d0, x1, y1, d1] = record6(rec);
            if i < 64
                && mask & (1u64 << i) != 0
                && box_contains(
                    [x0 + inset_m, y0 + inset_m, d0],
                    [x1 - inset_m, y1 - inset_m, d1],
                    [x_m, y_m, depth_m],
                )
            {
                label |= 1u64 << i;
            }
        }
        if label & self.polygon_areas != 0 {
            label = self.in_own_footprints(label, x_m, y_m, inset_m);
        }
        self.in_own_bands(label, x_m, y_m, depth_m)
    }

    /// The label of the step `prev -> next` (`prev = None` at the start) under the
    /// margins of `params`: an area in `visit_areas` holds only when both ends are
    /// `nav_uncertainty_m` inside its footprint, and never at the start (see
    /// [`VehicleParams::visit_areas`]); an area in `avoid_areas` holds when the step
    /// passes within the obstacle margin of its box; the others as [`World::label`]
    /// at `next`; an area whose deadline `next.t_s` is past does not hold (keep-outs
    /// always do). Without margins, deadlines or such areas this is `label(next)`.
    #[inline]
    pub fn step_label(
        &self,
        params: &VehicleParams,
        prev: Option<&VehicleState>,
        next: &VehicleState,
    ) -> u64 {
        self.step_label_drift(params, prev, next, 0.0)
    }

    /// [`World::step_label`] with the navigation margin grown by `drift_m` (the
    /// dead-reckoning error since the last fix, [`crate::vehicle::Fix::drift_m`]): a
    /// visit must be that much further inside, a keep-out that much further away.
    #[inline]
    pub fn step_label_drift(
        &self,
        params: &VehicleParams,
        prev: Option<&VehicleState>,
        next: &VehicleState,
        drift_m: f32,
    ) -> u64 {
        let mut label = self.label(next.x_m, next.y_m, next.depth_m);
        let drift_m = drift_m.max(0.0);
        let (u, mask) = (params.nav_uncertainty_m + drift_m, params.visit_areas);
        if u > 0.0 && mask != 0 {
            let sure = match prev {
                Some(p) => {
                    self.label_inset(next.x_m, next.y_m, next.depth_m, u, mask)
                        & self.label_inset(p.x_m, p.y_m, p.depth_m, u, mask)
                }
                None => 0,
            };
            label = (label & !mask) | (sure & mask);
        }
        if self.deadline_areas != 0 {
            // A visit after its deadline is no visit: the DFA then enforces `by`.
            label &= !self.late_areas(next.t_s);
        }
        if params.avoid_areas != 0 {
            label |= self.areas_near(
                prev.unwrap_or(next),
                next,
                params.obstacle_margin_m() + drift_m,
                params.avoid_areas,
            );
        }
        label
    }

    /// The areas of `mask` the segment `a -> b` passes closer than `margin_m` to (or
    /// into), by the exact segment-box distance.
    pub fn areas_near(&self, a: &VehicleState, b: &VehicleState, margin_m: f32, mask: u64) -> u64 {
        let (pa, pb) = ([a.x_m, a.y_m, a.depth_m], [b.x_m, b.y_m, b.depth_m]);
        let mut label = 0u64;
        for (i, rec) in self.area_values.as_bytes().chunks_exact(24).enumerate() {
            if i >= 64 || mask & (1u64 << i) == 0 {
                continue;
            }
            let [x0, y0, d0, x1, y1, d1] = record6(rec);
            let near = if segment::far_apart_box([x0, y0, d0], [x1, y1, d1], pa, pb, margin_m) {
                false
            } else {
                let d = match self.area_polygon(i) {
                    Some(f) => f.segment_prism_distance_m([d0, d1], pa, pb).max(0.0),
                    None => segment::segment_box_distance_m([x0, y0, d0], [x1, y1, d1], pa, pb),
                };
                d < margin_m || (margin_m <= 0.0 && d <= 0.0)
            };
            if near {
                label |= 1u64 << i;
            }
        }
        label
    }

    /// The label at (x, y, depth): bit `i` set when area `i` (its closed box, or its
    /// footprint over its depths) holds it.
    #[inline]
    pub fn label(&self, x_m: f32, y_m: f32, depth_m: f32) -> u64 {
        // Every propagation step asks this: read the boxes straight off their records
        // rather than through indexed lookups.
        let p = [x_m, y_m, depth_m];
        let mut label = 0u64;
        for (i, rec) in self.area_values.as_bytes().chunks_exact(24).enumerate() {
            let [x0, y0, d0, x1, y1, d1] = record6(rec);
            if i < 64 && box_contains([x0, y0, d0], [x1, y1, d1], p) {
                label |= 1u64 << i;
            }
        }
        if label & self.polygon_areas != 0 {
            label = self.in_own_footprints(label, x_m, y_m, 0.0);
        }
        if label & self.band_areas != 0 {
            label = self.in_own_bands(label, x_m, y_m, depth_m);
        }
        label
    }
}

#[cfg(test)]
mod tests;
