//! Workspace decompositions for the planner's abstraction, built on the host and
//! emitted as the core's `decomposition` section: the paper's probabilistic roadmap
//! ([`prm`]) and the prior work's uniform grid ([`grid`]).
//!
//! Both work in the (x, y) plane for a vehicle holding its altitude band: a point is
//! free when the band allows some depth there and the middle of that depth range is a
//! valid state (bounds, seafloor, obstacle clearance). A region lies in an area when
//! its point is in the area's footprint (shrunk by the navigation margin for areas
//! whose visits take it) and the band's depths there meet the area's depth range.
//!
//! A region's `reach` is every area some point of its grid cells can be in, by the same
//! rules over each cell's whole rectangle: the abstraction lets a path through the
//! region produce any letter within it, so regions straddling an area's faces are
//! labelled with every letter they can produce (an over-approximation: the heuristic
//! stays a lower bound). Splitting Voronoi cells at the faces would change the paper's
//! roadmap; the tree and the verifier label real states either way.

pub mod grid;
pub mod prm;

use auvplan_core::decomposition::{DecompositionKind, DecompositionParts, RegionGrid, RegionId};
use auvplan_core::vehicle::{VehicleParams, VehicleState};
use auvplan_core::world::World;

/// Most cells per side of the point-to-region grid.
const MAX_GRID_SIDE: usize = 1024;

/// An owned decomposition, ready to emit.
#[derive(Debug, Clone, PartialEq)]
pub struct Decomp {
    pub kind: DecompositionKind,
    pub grid: RegionGrid,
    pub centers: Vec<[f32; 2]>,
    pub labels: Vec<u64>,
    /// Per region: the areas any point of its cells can be in (a superset of `labels`).
    pub reach: Vec<u64>,
    pub adj_start: Vec<u32>,
    pub adj: Vec<RegionId>,
    pub adj_len_m: Vec<f32>,
    pub cells: Vec<RegionId>,
}

/// Why a decomposition could not be built.
#[derive(Debug, Clone, PartialEq)]
pub struct DecomposeError(pub String);

impl std::fmt::Display for DecomposeError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for DecomposeError {}

impl Decomp {
    /// The section body.
    pub fn section(&self) -> Vec<u8> {
        let mut sink = crate::sink::VecSink(Vec::new());
        // A Vec sink never fills; counts are within u16/u32 by construction.
        let _ = DecompositionParts {
            kind: self.kind,
            grid: self.grid,
            centers: &self.centers,
            labels: &self.labels,
            reach: &self.reach,
            adj_start: &self.adj_start,
            adj: &self.adj,
            adj_len_m: &self.adj_len_m,
            cells: &self.cells,
        }
        .emit(&mut sink);
        sink.0
    }

    pub fn num_regions(&self) -> usize {
        self.centers.len()
    }

    /// Undirected edges `(a, b)` with `a < b`.
    pub fn edges(&self) -> impl Iterator<Item = (usize, usize)> + '_ {
        (0..self.num_regions()).flat_map(move |a| {
            let (s, e) = (self.adj_start[a] as usize, self.adj_start[a + 1] as usize);
            self.adj[s..e]
                .iter()
                .map(|&b| b as usize)
                .filter(move |&b| a < b)
                .map(move |b| (a, b))
        })
    }
}

/// Free-space queries for a vehicle holding its band.
#[derive(Debug, Clone, Copy)]
pub struct Free<'a> {
    pub world: &'a World<'a>,
    pub params: &'a VehicleParams,
    /// The DFA's alphabet (sorted): region labels must be letters of it.
    pub letters: &'a [u64],
}

impl Free<'_> {
    /// The band's depth range at (x, y), if any.
    pub fn band(&self, x: f32, y: f32) -> Option<(f32, f32)> {
        let (lo, hi) = self.world.band_depth_range_m(self.params, x, y);
        (lo <= hi).then_some((lo, hi))
    }

    /// Whether a vehicle in the middle of its band at (x, y) is valid, and clear of
    /// the keep-out areas by the obstacle margin.
    pub fn point(&self, x: f32, y: f32) -> bool {
        let Some((lo, hi)) = self.band(x, y) else {
            return false;
        };
        let s = VehicleState {
            x_m: x,
            y_m: y,
            depth_m: 0.5 * (lo + hi),
            ..Default::default()
        };
        let m = self.params.obstacle_margin_m();
        self.world.check_state(self.params, &s, true).is_ok()
            && (self.params.avoid_areas == 0
                || self.world.areas().enumerate().all(|(i, a)| {
                    // A keep-out area is kept as an obstacle: at the margin, wherever
                    // the band's depths meet its depth range.
                    i >= 64
                        || self.params.avoid_areas & (1u64 << i) == 0
                        || x < a.min_m[0] - m
                        || x > a.max_m[0] + m
                        || y < a.min_m[1] - m
                        || y > a.max_m[1] + m
                        || hi < a.min_m[2] - m
                        || lo > a.max_m[2] + m
                        || a.footprint.is_some_and(|f| f.signed_distance_m(x, y) >= m)
                }))
    }

    /// Whether every point of the segment (every `step_m`) is free.
    pub fn segment(&self, a: [f32; 2], b: [f32; 2], step_m: f32) -> bool {
        let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
        let len = (dx * dx + dy * dy).sqrt();
        let n = ((len / step_m).ceil() as usize).max(1);
        (0..=n).all(|i| {
            let f = i as f32 / n as f32;
            self.point(a[0] + dx * f, a[1] + dy * f)
        })
    }

    /// The areas holding the region point (x, y): in the footprint, and the band's
    /// depths there meet the area's depth range.
    pub fn label(&self, x: f32, y: f32) -> u64 {
        let Some((lo, hi)) = self.band(x, y) else {
            return 0;
        };
        let mut l = 0u64;
        for (i, a) in self.world.areas().enumerate() {
            let m = self.inset_m(i);
            let inside = a.footprint_contains_inset(x, y, m);
            // An area with its own band holds where that band (within its box)
            // meets the depths allowed here.
            let (amin, amax) = self.world.area_depth_range_m(i, x, y);
            if inside && lo <= amax && hi >= amin && amin <= amax && i < 64 {
                l |= 1 << i;
            }
        }
        self.fit(l)
    }

    /// The areas some point of the rectangle `[x0, x1] x [y0, y1]` can be in, by the
    /// rules of [`Free::label`]: it meets the (shrunk) footprint, and the band's depths
    /// somewhere in that overlap meet the area's depth range. Exact up to a 1 mm
    /// widening (the point-to-cell lookup rounds): the seafloor is bilinear between its
    /// nodes, so its extremes over the overlap are at the overlap's corners and where it
    /// crosses grid lines. Not reduced to a letter: it is a mask of areas.
    pub fn rect_reach(&self, x0: f32, x1: f32, y0: f32, y1: f32) -> u64 {
        const WIDEN_M: f32 = 1.0e-3;
        let (x0, x1, y0, y1) = (x0 - WIDEN_M, x1 + WIDEN_M, y0 - WIDEN_M, y1 + WIDEN_M);
        let mut l = 0u64;
        for (i, a) in self.world.areas().enumerate().take(64) {
            let m = self.inset_m(i);
            let (ox0, ox1) = (x0.max(a.min_m[0] + m), x1.min(a.max_m[0] - m));
            let (oy0, oy1) = (y0.max(a.min_m[1] + m), y1.min(a.max_m[1] - m));
            // A polygon's own test ignores the inset: reach may over-approximate.
            if ox0 > ox1 || oy0 > oy1 || !a.footprint_meets_rect(x0, y0, x1, y1) {
                continue;
            }
            // An area with its own band: its depths are allowed in its footprint by
            // construction (the hull); counted as reachable (a harmless over-reach).
            if self.world.band_areas() & (1u64 << i) != 0 {
                l |= 1 << i;
                continue;
            }
            let (lo, hi) = self.band_over(ox0, ox1, oy0, oy1);
            if lo <= hi && lo <= a.max_m[2] && hi >= a.min_m[2] {
                l |= 1 << i;
            }
        }
        l
    }

    /// An interval holding the band's depth ranges over a rectangle (empty when lo > hi).
    fn band_over(&self, x0: f32, x1: f32, y0: f32, y1: f32) -> (f32, f32) {
        let (_, _, gx0, gy0, gdx, gdy) = self.world.seafloor_grid();
        let lines = |a: f32, b: f32, o: f32, d: f32| {
            let mut v = vec![a, b];
            if d > 0.0 {
                let mut k = ((a - o) / d).ceil();
                while o + k * d < b && v.len() < 4096 {
                    v.push(o + k * d);
                    k += 1.0;
                }
            }
            v
        };
        let (xs, ys) = (lines(x0, x1, gx0, gdx), lines(y0, y1, gy0, gdy));
        let (mut lo, mut hi) = (f32::INFINITY, f32::NEG_INFINITY);
        for &x in &xs {
            for &y in &ys {
                // Both ends grow with the seafloor depth, so over the rectangle they
                // are least and greatest where it is: at one of these points.
                let (l, h) = self.world.band_depth_range_m(self.params, x, y);
                lo = lo.min(l);
                hi = hi.max(h);
            }
        }
        (lo, hi)
    }

    /// The reach of grid cell `c` of `g` (its whole rectangle).
    pub fn cell_reach(&self, g: &RegionGrid, c: usize) -> u64 {
        let nx = (g.nx as usize).max(1);
        let (i, j) = ((c % nx) as f32, (c / nx) as f32);
        self.rect_reach(
            g.x0_m + i * g.dx_m,
            g.x0_m + (i + 1.0) * g.dx_m,
            g.y0_m + j * g.dy_m,
            g.y0_m + (j + 1.0) * g.dy_m,
        )
    }

    /// Per region, the union of its cells' reach and its label.
    pub fn region_reach(&self, g: &RegionGrid, cells: &[RegionId], labels: &[u64]) -> Vec<u64> {
        let mut reach = labels.to_vec();
        for (c, &r) in cells.iter().enumerate() {
            if let Some(m) = reach.get_mut(r as usize) {
                *m |= self.cell_reach(g, c);
            }
        }
        reach
    }

    /// How far inside area `i`'s footprint a region point must be to be in it: the
    /// navigation margin for the areas whose visits take it (as the planner's labels).
    pub fn inset_m(&self, i: usize) -> f32 {
        let p = self.params;
        if i < 64 && p.visit_areas & (1u64 << i) != 0 && p.nav_uncertainty_m > 0.0 {
            p.nav_uncertainty_m
        } else {
            0.0
        }
    }

    /// `l` if it is a letter, else `l` with its highest areas dropped until it is: the
    /// band's depth range can meet two areas whose boxes share no point.
    pub fn fit(&self, mut l: u64) -> u64 {
        while l != 0 && self.letters.binary_search(&l).is_err() {
            l &= !(1u64 << (63 - l.leading_zeros()));
        }
        l
    }

    /// Spacing for segment checks: fine against obstacles and seafloor cells.
    pub fn check_step_m(&self) -> f32 {
        let (_, _, _, _, dx, dy) = self.world.seafloor_grid();
        dx.min(dy).clamp(0.5, 4.0)
    }
}

/// Areas the roadmap does not reach from the start (bit `i` = area `i`), by why. The
/// planner's guide cannot tell: a Voronoi cell of the roadmap can reach across a wall
/// the roadmap's edges never cross, so its `reach` says the area is one region away.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Unreached {
    /// Areas with a free point for the band, none of them on the roadmap: cut off from
    /// the start (by a keep-out, the seafloor or an obstacle), or joined to it only
    /// through a passage the samples missed.
    pub cut_off: u64,
    /// Areas with no free point for the band at all (a lattice over the footprint).
    pub no_free_point: u64,
}

impl Unreached {
    pub fn any(&self) -> u64 {
        self.cut_off | self.no_free_point
    }
}

/// Lattice points per side when looking for an area's free point.
const AREA_PROBE_SIDE: usize = 16;

/// The areas (not the roadmap's keep-outs) no region of `dec` is in: a PRM vertex's
/// label, or a grid cell's reach (its own rectangle: a grid cell cannot straddle a
/// wall wider than itself). The per-area samples put PRM vertices in every area with
/// a free point, so an area without one on the roadmap has its vertices in another
/// component.
pub fn unreached_areas(free: &Free<'_>, dec: &Decomp) -> Unreached {
    let on_roadmap = match dec.kind {
        DecompositionKind::Prm => dec.labels.iter().fold(0, |m, l| m | l),
        DecompositionKind::Grid => dec.reach.iter().fold(0, |m, l| m | l),
    };
    let b = free.world.bounds();
    let mut out = Unreached::default();
    for (i, a) in free.world.areas().enumerate().take(64) {
        let bit = 1u64 << i;
        if on_roadmap & bit != 0 || free.params.avoid_areas & bit != 0 {
            continue;
        }
        let m = free.inset_m(i);
        let (x0, x1) = (
            (a.min_m[0] + m).max(b.x_m[0]),
            (a.max_m[0] - m).min(b.x_m[1]),
        );
        let (y0, y1) = (
            (a.min_m[1] + m).max(b.y_m[0]),
            (a.max_m[1] - m).min(b.y_m[1]),
        );
        let k = AREA_PROBE_SIDE as f32;
        let free_point = x0 <= x1
            && y0 <= y1
            && (0..AREA_PROBE_SIDE * AREA_PROBE_SIDE).any(|c| {
                let fx = ((c % AREA_PROBE_SIDE) as f32 + 0.5) / k;
                let fy = ((c / AREA_PROBE_SIDE) as f32 + 0.5) / k;
                let (x, y) = (x0 + (x1 - x0) * fx, y0 + (y1 - y0) * fy);
                free.point(x, y) && free.label(x, y) & bit != 0
            });
        if free_point {
            out.cut_off |= bit;
        } else {
            out.no_free_point |= bit;
        }
    }
    out
}

/// Keeps the vertices of the component holding `root` of an undirected graph given as
/// neighbour lists; returns the kept vertices' old indices, in order.
pub(crate) fn component(nbrs: &[Vec<(usize, f32)>], root: usize) -> Vec<usize> {
    let mut seen = vec![false; nbrs.len()];
    let mut stack = vec![root];
    seen[root] = true;
    while let Some(v) = stack.pop() {
        for &(w, _) in &nbrs[v] {
            if !seen[w] {
                seen[w] = true;
                stack.push(w);
            }
        }
    }
    (0..nbrs.len()).filter(|&v| seen[v]).collect()
}

/// CSR adjacency of the kept vertices, re-indexed.
pub(crate) fn csr(
    nbrs: &[Vec<(usize, f32)>],
    keep: &[usize],
) -> (Vec<u32>, Vec<RegionId>, Vec<f32>) {
    let mut new_id = vec![usize::MAX; nbrs.len()];
    for (i, &v) in keep.iter().enumerate() {
        new_id[v] = i;
    }
    let mut start = vec![0u32];
    let mut adj = Vec::new();
    let mut len = Vec::new();
    for &v in keep {
        let mut list: Vec<(usize, f32)> = nbrs[v]
            .iter()
            .filter(|(w, _)| new_id[*w] != usize::MAX)
            .map(|&(w, l)| (new_id[w], l))
            .collect();
        list.sort_by_key(|a| a.0);
        list.dedup_by_key(|a| a.0);
        for (w, l) in list {
            adj.push(w as RegionId);
            len.push(l);
        }
        start.push(adj.len() as u32);
    }
    (start, adj, len)
}

/// The point-to-region grid's geometry over the workspace, `cell_m` target spacing.
pub(crate) fn region_grid(world: &World<'_>, cell_m: f32) -> RegionGrid {
    let b = world.bounds();
    let (w, h) = (b.x_m[1] - b.x_m[0], b.y_m[1] - b.y_m[0]);
    let nx = ((w / cell_m).ceil() as usize).clamp(1, MAX_GRID_SIDE);
    let ny = ((h / cell_m).ceil() as usize).clamp(1, MAX_GRID_SIDE);
    RegionGrid {
        nx: nx as u16,
        ny: ny as u16,
        x0_m: b.x_m[0],
        y0_m: b.y_m[0],
        // Slightly larger cells so the far bounds fall inside the grid.
        dx_m: w / nx as f32 * (1.0 + 1.0e-6) + 1.0e-6,
        dy_m: h / ny as f32 * (1.0 + 1.0e-6) + 1.0e-6,
    }
}
