//! The workspace decomposition on the vehicle: regions (a roadmap vertex each, or a grid
//! cell's centre), their labels, their adjacency with edge lengths, and a grid that maps
//! (x, y) to its region in O(1). Built on the host (PRM or uniform grid), borrowed here.
//!
//! Section layout (little-endian): `kind: u8` (0 PRM, 1 grid), `num_regions: u16`,
//! `num_edges: u32` (directed adjacency entries), grid `nx: u16`, `ny: u16`,
//! `x0_m, y0_m, dx_m, dy_m: f32`, then `region_x_m: [f32]`, `region_y_m: [f32]`,
//! `labels: [u64]` per region (the areas holding its point), `reach: [u64]` per region
//! (every area some point of the region's grid cells can be in; a superset of the
//! label), `adj_start: [u32]` (num_regions + 1, CSR offsets),
//! `adj: [u16]`, `adj_len_m: [f32]` per entry, `cells: [u16]` (nx * ny, row-major,
//! `NO_REGION` where no region is reachable). Cell `(i, j)` covers
//! `[x0 + i dx, x0 + (i + 1) dx) x [y0 + j dy, y0 + (j + 1) dy)`.

use crate::capacity::{MAX_REGION_EDGES, MAX_REGION_GRID_CELLS, MAX_REGIONS};
use crate::dfa::Label;
use crate::error::{DecodeError, DecodeErrorKind as K, Section};
use crate::le::{Full, LeView, Reader, Sink, SinkExt};
use crate::wire::wire_enum;

/// A region id.
pub type RegionId = u16;
/// Grid cells outside every region.
pub const NO_REGION: RegionId = u16::MAX;

wire_enum! {
    /// How the decomposition was built.
    #[derive(Debug, Clone, Copy, PartialEq, Eq)]
    pub enum DecompositionKind: u8 (id, from_id) {
        /// Voronoi cells of probabilistic roadmap vertices (the paper).
        Prm = 0,
        /// Uniform grid cells, 4-adjacent (the prior work).
        Grid = 1,
    }
}

/// The point-to-region grid's geometry.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RegionGrid {
    pub nx: u16,
    pub ny: u16,
    pub x0_m: f32,
    pub y0_m: f32,
    pub dx_m: f32,
    pub dy_m: f32,
}

impl RegionGrid {
    /// The cell index holding (x, y), if inside the grid.
    #[inline]
    pub fn cell(&self, x_m: f32, y_m: f32) -> Option<usize> {
        let fx = (x_m - self.x0_m) / self.dx_m;
        let fy = (y_m - self.y0_m) / self.dy_m;
        // Written so that NaN fails the test too.
        if !(fx >= 0.0 && fy >= 0.0 && fx < self.nx as f32 && fy < self.ny as f32) {
            return None;
        }
        let i = (fx as usize).min(self.nx as usize - 1);
        let j = (fy as usize).min(self.ny as usize - 1);
        Some(j * self.nx as usize + i)
    }

    /// The centre of cell `c`.
    pub fn cell_center(&self, c: usize) -> [f32; 2] {
        let nx = (self.nx as usize).max(1);
        let i = (c % nx) as f32;
        let j = (c / nx) as f32;
        [
            self.x0_m + (i + 0.5) * self.dx_m,
            self.y0_m + (j + 0.5) * self.dy_m,
        ]
    }
}

/// A validated decomposition view.
#[derive(Debug, Clone, Copy)]
pub struct Decomposition<'a> {
    kind: DecompositionKind,
    grid: RegionGrid,
    x: LeView<'a, f32>,
    y: LeView<'a, f32>,
    labels: LeView<'a, u64>,
    reach: LeView<'a, u64>,
    adj_start: LeView<'a, u32>,
    adj: LeView<'a, u16>,
    adj_len: LeView<'a, f32>,
    cells: LeView<'a, u16>,
}

impl<'a> Decomposition<'a> {
    /// Decodes and validates a decomposition section body.
    pub fn decode(body: &'a [u8]) -> Result<Self, DecodeError> {
        let mut r = Reader::new(Section::Decomposition, body);
        let kind_id: u8 = r.scalar("kind")?;
        let kind = DecompositionKind::from_id(kind_id).ok_or(r.err(
            "kind",
            K::OutOfRange {
                value: kind_id as i64,
                min: 0,
                max: 1,
            },
        ))?;
        let n: u16 = r.scalar("num_regions")?;
        if n == 0 || n as usize > MAX_REGIONS || n == NO_REGION {
            return Err(r.err(
                "num_regions",
                K::OutOfRange {
                    value: n as i64,
                    min: 1,
                    max: MAX_REGIONS.min(NO_REGION as usize - 1) as i64,
                },
            ));
        }
        let n = n as usize;
        let e: u32 = r.scalar("num_edges")?;
        let e = e as usize;
        let nx: u16 = r.scalar("grid_nx")?;
        let ny: u16 = r.scalar("grid_ny")?;
        let cells_n = nx as usize * ny as usize;
        if cells_n == 0 {
            return Err(r.err(
                "grid_nx",
                K::OutOfRange {
                    value: 0,
                    min: 1,
                    max: u16::MAX as i64,
                },
            ));
        }
        if cells_n > MAX_REGION_GRID_CELLS {
            return Err(r.err(
                "cells",
                K::ExceedsCapacity {
                    value: cells_n as u64,
                    capacity: MAX_REGION_GRID_CELLS as u64,
                },
            ));
        }
        let x0_m = r.f32("grid_x0_m")?;
        let y0_m = r.f32("grid_y0_m")?;
        let dx_m = r.f32("grid_dx_m")?;
        let dy_m = r.f32("grid_dy_m")?;
        for (name, v) in [("grid_dx_m", dx_m), ("grid_dy_m", dy_m)] {
            if v <= 0.0 {
                return Err(r.err(name, K::Inconsistent));
            }
        }
        let x = r.f32_array("region_x_m", n, MAX_REGIONS)?;
        let y = r.f32_array("region_y_m", n, MAX_REGIONS)?;
        let labels = r.array::<u64>("labels", n, MAX_REGIONS)?;
        let reach = r.array::<u64>("reach", n, MAX_REGIONS)?;
        let adj_start = r.array::<u32>("adj_start", n + 1, MAX_REGIONS + 1)?;
        let adj = r.array::<u16>("adj", e, MAX_REGION_EDGES)?;
        let adj_len = r.f32_array("adj_len_m", e, MAX_REGION_EDGES)?;
        let cells = r.array::<u16>("cells", cells_n, MAX_REGION_GRID_CELLS)?;
        r.finish()?;

        let err = |field, i: usize| {
            DecodeError::new(Section::Decomposition, field, K::Inconsistent).at(i)
        };
        // The region's point is in the region, so its label is among what it can reach.
        if let Some(i) = labels
            .iter()
            .zip(reach.iter())
            .position(|(l, m)| l & !m != 0)
        {
            return Err(err("reach", i));
        }
        if adj_start.get(0) != Some(0) {
            return Err(err("adj_start", 0));
        }
        if adj_start.get(n) != Some(e as u32) {
            return Err(err("adj_start", n));
        }
        let mut prev = 0u32;
        for (i, s) in adj_start.iter().enumerate() {
            if s < prev {
                return Err(DecodeError::new(
                    Section::Decomposition,
                    "adj_start",
                    K::NotSorted { index: i as u64 },
                ));
            }
            prev = s;
        }
        let d = Decomposition {
            kind,
            grid: RegionGrid {
                nx,
                ny,
                x0_m,
                y0_m,
                dx_m,
                dy_m,
            },
            x,
            y,
            labels,
            reach,
            adj_start,
            adj,
            adj_len,
            cells,
        };
        for (k, l) in adj_len.iter().enumerate() {
            if l <= 0.0 {
                return Err(err("adj_len_m", k));
            }
        }
        // Targets in range, no self loops, each list strictly ascending (so no
        // duplicates, and the reverse edge is found by bisection: O(E log degree), not
        // O(E x degree)), and every edge has its reverse with the same length (the
        // heuristic runs Dijkstra backwards over it).
        for a in 0..n {
            let (s, t) = d.span(a);
            let mut prev: Option<u16> = None;
            for k in s..t {
                let b16 = adj.get(k).ok_or(err("adj", k))?;
                let b = b16 as usize;
                if b >= n || b == a {
                    return Err(err("adj", k));
                }
                if prev.is_some_and(|p| p >= b16) {
                    return Err(DecodeError::new(
                        Section::Decomposition,
                        "adj",
                        K::NotSorted { index: k as u64 },
                    ));
                }
                prev = Some(b16);
                let len = adj_len.get(k).ok_or(err("adj_len_m", k))?;
                let (bs, bt) = d.span(b);
                let back = adj
                    .sub(bs, bt)
                    .and_then(|row| row.binary_search(a as u16))
                    .map(|q| bs + q);
                if back.and_then(|q| adj_len.get(q)) != Some(len) {
                    return Err(err("adj", k));
                }
            }
        }
        if let Some(i) = cells.iter().position(|c| c != NO_REGION && c as usize >= n) {
            return Err(err("cells", i));
        }
        Ok(d)
    }

    fn span(&self, r: usize) -> (usize, usize) {
        let s = self.adj_start.get(r).unwrap_or(0) as usize;
        let t = self.adj_start.get(r + 1).unwrap_or(0) as usize;
        (s, t.max(s))
    }

    pub fn kind(&self) -> DecompositionKind {
        self.kind
    }
    pub fn num_regions(&self) -> usize {
        self.x.len()
    }
    pub fn num_edges(&self) -> usize {
        self.adj.len()
    }
    pub fn grid(&self) -> RegionGrid {
        self.grid
    }

    /// The region's representative point (its roadmap vertex or cell centre).
    #[inline]
    pub fn center(&self, r: RegionId) -> Option<[f32; 2]> {
        Some([self.x.get(r as usize)?, self.y.get(r as usize)?])
    }

    /// The areas holding the region's vertex.
    #[inline]
    pub fn label(&self, r: RegionId) -> Option<Label> {
        self.labels.get(r as usize)
    }

    /// Every area some point of the region can be in (a superset of [`Self::label`]):
    /// a path through the region can produce any letter that is a subset of it.
    #[inline]
    pub fn reach(&self, r: RegionId) -> Option<Label> {
        self.reach.get(r as usize)
    }

    /// The region's neighbours with the edge lengths.
    #[inline]
    pub fn neighbors(&self, r: RegionId) -> impl Iterator<Item = (RegionId, f32)> + '_ {
        let (s, t) = self.span(r as usize);
        (s..t).filter_map(move |k| Some((self.adj.get(k)?, self.adj_len.get(k)?)))
    }

    /// The region holding (x, y), or `None` outside every region.
    #[inline]
    pub fn region_at(&self, x_m: f32, y_m: f32) -> Option<RegionId> {
        let c = self.grid.cell(x_m, y_m)?;
        self.cells.get(c).filter(|&r| r != NO_REGION)
    }

    /// The grid cell values, row-major.
    pub fn cells(&self) -> LeView<'a, u16> {
        self.cells
    }
}

/// The parts of a decomposition section, for emitting one.
#[derive(Debug, Clone, Copy)]
pub struct DecompositionParts<'p> {
    pub kind: DecompositionKind,
    pub grid: RegionGrid,
    pub centers: &'p [[f32; 2]],
    pub labels: &'p [Label],
    pub reach: &'p [Label],
    pub adj_start: &'p [u32],
    pub adj: &'p [RegionId],
    pub adj_len_m: &'p [f32],
    pub cells: &'p [RegionId],
}

impl DecompositionParts<'_> {
    /// Writes the section body.
    pub fn emit<S: Sink + ?Sized>(&self, sink: &mut S) -> Result<(), Full> {
        let n = u16::try_from(self.centers.len()).map_err(|_| Full)?;
        let e = u32::try_from(self.adj.len()).map_err(|_| Full)?;
        sink.scalar(self.kind.id())?;
        sink.scalar(n)?;
        sink.scalar(e)?;
        sink.scalar(self.grid.nx)?;
        sink.scalar(self.grid.ny)?;
        sink.scalar(self.grid.x0_m)?;
        sink.scalar(self.grid.y0_m)?;
        sink.scalar(self.grid.dx_m)?;
        sink.scalar(self.grid.dy_m)?;
        sink.array(self.centers.iter().map(|c| c[0]))?;
        sink.array(self.centers.iter().map(|c| c[1]))?;
        sink.array(self.labels.iter().copied())?;
        sink.array(self.reach.iter().copied())?;
        sink.array(self.adj_start.iter().copied())?;
        sink.array(self.adj.iter().copied())?;
        sink.array(self.adj_len_m.iter().copied())?;
        sink.array(self.cells.iter().copied())
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::le::SliceSink;

    /// A 1 x `n` strip of 10 m cells, regions in a chain, with `labels`.
    pub(crate) fn strip(buf: &mut [u8], labels: &[Label]) -> usize {
        strip_reach(buf, labels, labels)
    }

    /// [`strip`] with each region's `reach`.
    #[allow(clippy::needless_range_loop)]
    pub(crate) fn strip_reach(buf: &mut [u8], labels: &[Label], reach: &[Label]) -> usize {
        let n = labels.len();
        let centers: [[f32; 2]; 16] = core::array::from_fn(|i| [5.0 + 10.0 * i as f32, 5.0]);
        let mut adj_start = [0u32; 17];
        let mut adj = [0u16; 32];
        let mut e = 0;
        for r in 0..n {
            adj_start[r] = e as u32;
            if r > 0 {
                adj[e] = (r - 1) as u16;
                e += 1;
            }
            if r + 1 < n {
                adj[e] = (r + 1) as u16;
                e += 1;
            }
        }
        adj_start[n] = e as u32;
        let lens = [10.0f32; 32];
        let cells: [u16; 16] = core::array::from_fn(|i| i as u16);
        let parts = DecompositionParts {
            kind: DecompositionKind::Grid,
            grid: RegionGrid {
                nx: n as u16,
                ny: 1,
                x0_m: 0.0,
                y0_m: 0.0,
                dx_m: 10.0,
                dy_m: 10.0,
            },
            centers: &centers[..n],
            labels,
            reach,
            adj_start: &adj_start[..=n],
            adj: &adj[..e],
            adj_len_m: &lens[..e],
            cells: &cells[..n],
        };
        let mut s = SliceSink::new(buf);
        parts.emit(&mut s).unwrap();
        s.len
    }

    #[test]
    fn round_trips_and_looks_up() {
        let mut buf = [0u8; 1024];
        let n = strip(&mut buf, &[0, 1, 0, 2]);
        let d = Decomposition::decode(&buf[..n]).unwrap();
        assert_eq!(d.num_regions(), 4);
        assert_eq!(d.num_edges(), 6);
        assert_eq!(d.region_at(12.0, 3.0), Some(1));
        assert_eq!(d.region_at(39.9, 9.9), Some(3));
        assert_eq!(d.region_at(40.0, 3.0), None);
        assert_eq!(d.region_at(-0.1, 3.0), None);
        assert_eq!(d.region_at(f32::NAN, 3.0), None);
        assert_eq!(d.label(3), Some(2));
        let nb: heapless::Vec<(u16, f32), 4> = d.neighbors(1).collect();
        assert_eq!(&nb[..], &[(0, 10.0), (2, 10.0)]);
    }

    #[test]
    fn asymmetric_edge_is_rejected() {
        let mut buf = [0u8; 1024];
        let n = strip(&mut buf, &[0, 0, 0]);
        // adj entries start after header (1+2+4+2+2+16), x, y, labels, reach, adj_start.
        let adj_at = 27 + 12 + 12 + 24 + 24 + 16;
        // Region 0's only neighbour 1 -> 2: 2 is then not symmetric.
        buf[adj_at] = 2;
        let e = Decomposition::decode(&buf[..n]).unwrap_err();
        assert_eq!(e.field, "adj");
    }

    #[test]
    fn a_label_outside_its_reach_is_rejected() {
        let mut buf = [0u8; 1024];
        let n = strip_reach(&mut buf, &[0, 1, 2], &[0, 3, 2]);
        let d = Decomposition::decode(&buf[..n]).unwrap();
        assert_eq!(d.reach(1), Some(3));
        assert_eq!(d.label(1), Some(1));
        let n = strip_reach(&mut buf, &[0, 1, 2], &[0, 3, 1]);
        let e = Decomposition::decode(&buf[..n]).unwrap_err();
        assert_eq!((e.field, e.index), ("reach", Some(2)));
    }

    #[test]
    fn arbitrary_bytes_never_panic() {
        let mut buf = [0u8; 1024];
        let n = strip(&mut buf, &[0, 1, 2, 0, 0]);
        let mut x: u32 = 99;
        for _ in 0..20000 {
            x ^= x << 13;
            x ^= x >> 17;
            x ^= x << 5;
            let mut b = buf;
            let i = (x as usize) % n;
            b[i] = (x >> 8) as u8;
            let cut = ((x >> 16) as usize) % (n + 1);
            if let Ok(d) = Decomposition::decode(&b[..cut]) {
                for r in 0..d.num_regions() as u16 {
                    let _ = d.neighbors(r).count();
                }
                let _ = d.region_at(13.0, 2.0);
            }
        }
    }
}
