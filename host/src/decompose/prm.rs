//! The probabilistic roadmap decomposition (the paper's): free samples in the (x, y)
//! plane, with samples guaranteed in every area, k-nearest connections kept when the
//! segment is free, the component holding the start; regions are the vertices'
//! Voronoi cells, looked up through a grid filled by a bucketed nearest-vertex search.

use auvplan_core::decomposition::{DecompositionKind, RegionId};
use rand_core::{Rng, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;

use super::{Decomp, DecomposeError, Free, component, csr, region_grid};
use auvplan_core::capacity::{MAX_REGION_EDGES, MAX_REGION_GRID_CELLS, MAX_REGIONS};

/// PRM options (the mission's `[planner]` table).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PrmOptions {
    /// Uniform free samples.
    pub samples: usize,
    /// Neighbours each vertex tries to connect to.
    pub neighbors: usize,
    pub seed: u64,
    /// Samples placed inside each area of interest.
    pub per_area: usize,
}

fn uniform(rng: &mut Xoshiro256PlusPlus, lo: f32, hi: f32) -> f32 {
    let u = (rng.next_u64() >> 40) as f32 / (1u64 << 24) as f32;
    lo + (hi - lo) * u
}

/// Builds the roadmap. `anchors` (the start first, then the recovery point) become
/// vertices when free; the kept component is the one nearest the start.
pub fn build(
    free: &Free<'_>,
    anchors: &[[f32; 2]],
    o: &PrmOptions,
) -> Result<Decomp, DecomposeError> {
    let world = free.world;
    let b = world.bounds();
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(o.seed ^ 0x5052_4d00);
    let mut pts: Vec<[f32; 2]> = anchors
        .iter()
        .copied()
        .filter(|p| free.point(p[0], p[1]))
        .collect();
    for (i, a) in world.areas().enumerate() {
        let m = free.inset_m(i);
        let x0 = (a.min_m[0] + m).max(b.x_m[0]);
        let x1 = (a.max_m[0] - m).min(b.x_m[1]);
        let y0 = (a.min_m[1] + m).max(b.y_m[0]);
        let y1 = (a.max_m[1] - m).min(b.y_m[1]);
        if x0 > x1 || y0 > y1 {
            continue;
        }
        let bit = 1u64 << i;
        let mut got = 0;
        let centre = [0.5 * (x0 + x1), 0.5 * (y0 + y1)];
        if free.point(centre[0], centre[1]) && free.label(centre[0], centre[1]) & bit != 0 {
            pts.push(centre);
            got += 1;
        }
        let mut tries = 0;
        while got < o.per_area && tries < 200 * o.per_area.max(1) {
            tries += 1;
            let p = [uniform(&mut rng, x0, x1), uniform(&mut rng, y0, y1)];
            if free.point(p[0], p[1]) && free.label(p[0], p[1]) & bit != 0 {
                pts.push(p);
                got += 1;
            }
        }
    }
    let mut got = 0;
    let mut tries = 0;
    while got < o.samples && tries < 20 * o.samples.max(1) {
        tries += 1;
        let p = [
            uniform(&mut rng, b.x_m[0], b.x_m[1]),
            uniform(&mut rng, b.y_m[0], b.y_m[1]),
        ];
        if free.point(p[0], p[1]) {
            pts.push(p);
            got += 1;
        }
    }
    // Coincident points would make a zero-length edge, which the core rightly refuses
    // (`adj_len_m` must be positive): a recovery point at the launch point is the
    // common case. Keep the first of each; the planner finds both through the grid.
    let mut seen = std::collections::HashSet::with_capacity(pts.len());
    pts.retain(|p| seen.insert(((p[0] + 0.0).to_bits(), (p[1] + 0.0).to_bits())));
    if pts.is_empty() {
        return Err(DecomposeError(
            "no free point for a vehicle holding its altitude band was found".into(),
        ));
    }
    if pts.len() > MAX_REGIONS {
        return Err(DecomposeError(format!(
            "{} roadmap vertices, more than the core's MAX_REGIONS = {MAX_REGIONS}",
            pts.len()
        )));
    }
    let n = pts.len();
    let area = (b.x_m[1] - b.x_m[0]) * (b.y_m[1] - b.y_m[0]);
    let spacing = (area / n as f32).sqrt().max(1.0e-3);
    let buckets = Buckets::new(&pts, b.x_m[0], b.y_m[0], spacing, b.x_m[1], b.y_m[1]);

    // k nearest by bucket rings, then collision checks along each new edge.
    let step = free.check_step_m();
    let mut nbrs: Vec<Vec<(usize, f32)>> = vec![Vec::new(); n];
    let k = o.neighbors + 1;
    let knn: Vec<Vec<(usize, f32)>> = pts.iter().map(|&p| buckets.k_nearest(&pts, p, k)).collect();
    for i in 0..n {
        for &(j, d) in &knn[i] {
            // Each pair is checked once: by the lower index when it lists the other,
            // else by the higher one.
            if j == i || (j < i && knn[j].iter().any(|&(q, _)| q == i)) {
                continue;
            }
            if free.segment(pts[i], pts[j], step) {
                nbrs[i].push((j, d));
                nbrs[j].push((i, d));
            }
        }
    }
    let root = buckets
        .k_nearest(&pts, anchors.first().copied().unwrap_or(pts[0]), 1)
        .first()
        .map_or(0, |x| x.0);
    let keep = component(&nbrs, root);
    let (adj_start, adj, adj_len_m) = csr(&nbrs, &keep);
    if adj.len() > MAX_REGION_EDGES {
        return Err(DecomposeError(format!(
            "{} roadmap edges, more than the core's MAX_REGION_EDGES = {MAX_REGION_EDGES}",
            adj.len()
        )));
    }
    let centers: Vec<[f32; 2]> = keep.iter().map(|&v| pts[v]).collect();
    let labels: Vec<u64> = centers.iter().map(|p| free.label(p[0], p[1])).collect();

    // Voronoi point-to-region grid over the kept vertices.
    let kept_spacing = (area / centers.len() as f32).sqrt();
    let min_cell = (area / MAX_REGION_GRID_CELLS as f32).sqrt() * 1.01;
    let grid = region_grid(world, (kept_spacing / 3.0).max(min_cell));
    let kb = Buckets::new(
        &centers,
        b.x_m[0],
        b.y_m[0],
        kept_spacing.max(1.0e-3),
        b.x_m[1],
        b.y_m[1],
    );
    let cells_n = grid.nx as usize * grid.ny as usize;
    let cells: Vec<RegionId> = (0..cells_n)
        .map(|c| kb.nearest(&centers, grid.cell_center(c)).unwrap_or(0) as RegionId)
        .collect();
    let reach = free.region_reach(&grid, &cells, &labels);
    Ok(Decomp {
        kind: DecompositionKind::Prm,
        grid,
        centers,
        labels,
        reach,
        adj_start,
        adj,
        adj_len_m,
        cells,
    })
}

fn by_distance_then_index(a: &(usize, f32), b: &(usize, f32)) -> std::cmp::Ordering {
    a.1.total_cmp(&b.1).then(a.0.cmp(&b.0))
}

/// Points bucketed on a square grid for nearest-neighbour queries.
struct Buckets {
    x0: f32,
    y0: f32,
    size: f32,
    nx: usize,
    ny: usize,
    cells: Vec<Vec<u32>>,
}

impl Buckets {
    fn new(pts: &[[f32; 2]], x0: f32, y0: f32, size: f32, x1: f32, y1: f32) -> Self {
        let nx = (((x1 - x0) / size).ceil() as usize).clamp(1, 4096);
        let ny = (((y1 - y0) / size).ceil() as usize).clamp(1, 4096);
        let mut cells = vec![Vec::new(); nx * ny];
        let mut b = Buckets {
            x0,
            y0,
            size,
            nx,
            ny,
            cells: Vec::new(),
        };
        for (i, p) in pts.iter().enumerate() {
            let (cx, cy) = b.cell(*p);
            cells[cy * nx + cx].push(i as u32);
        }
        b.cells = cells;
        b
    }

    fn cell(&self, p: [f32; 2]) -> (usize, usize) {
        let cx = ((p[0] - self.x0) / self.size)
            .floor()
            .clamp(0.0, (self.nx - 1) as f32) as usize;
        let cy = ((p[1] - self.y0) / self.size)
            .floor()
            .clamp(0.0, (self.ny - 1) as f32) as usize;
        (cx, cy)
    }

    /// The point nearest `q` (ties by index), without allocating: the Voronoi grid
    /// asks this once per cell.
    fn nearest(&self, pts: &[[f32; 2]], q: [f32; 2]) -> Option<usize> {
        let (cx, cy) = self.cell(q);
        let mut best: Option<(usize, f32)> = None;
        for ring in 0..=self.nx.max(self.ny) {
            // Points in ring r are at least (r - 1) * size away.
            let reach = (ring as f32 - 1.0).max(0.0) * self.size;
            if let Some((_, d2)) = best
                && d2 < reach * reach
            {
                break;
            }
            let r = ring as isize;
            for dy in -r..=r {
                let y = cy as isize + dy;
                if y < 0 || y >= self.ny as isize {
                    continue;
                }
                // Only the ring's border: both ends of inner rows, all of the edge rows.
                let step = if dy.abs() == r { 1 } else { (2 * r).max(1) };
                let mut dx = -r;
                while dx <= r {
                    let x = cx as isize + dx;
                    if x >= 0 && x < self.nx as isize {
                        for &i in &self.cells[y as usize * self.nx + x as usize] {
                            let p = pts[i as usize];
                            let d2 = (p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2);
                            let i = i as usize;
                            if best.is_none_or(|(bi, bd)| d2 < bd || (d2 == bd && i < bi)) {
                                best = Some((i, d2));
                            }
                        }
                    }
                    dx += step;
                }
            }
        }
        best.map(|b| b.0)
    }

    /// The `k` points nearest `q` (index, distance), nearest first; ties by index.
    fn k_nearest(&self, pts: &[[f32; 2]], q: [f32; 2], k: usize) -> Vec<(usize, f32)> {
        let (cx, cy) = self.cell(q);
        let mut best = Vec::new();
        if k == 0 {
            return best;
        }
        // Distance of the k-th nearest so far.
        let mut kth = f32::INFINITY;
        let max_ring = self.nx.max(self.ny);
        for ring in 0..=max_ring {
            // Points in ring r are at least (r - 1) * size away.
            if kth < (ring as f32 - 1.0) * self.size {
                break;
            }
            let r = ring as isize;
            for dy in -r..=r {
                for dx in -r..=r {
                    if dx.abs() != r && dy.abs() != r {
                        continue;
                    }
                    let (x, y) = (cx as isize + dx, cy as isize + dy);
                    if x < 0 || y < 0 || x >= self.nx as isize || y >= self.ny as isize {
                        continue;
                    }
                    for &i in &self.cells[y as usize * self.nx + x as usize] {
                        let p = pts[i as usize];
                        let d = ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2)).sqrt();
                        best.push((i as usize, d));
                    }
                }
            }
            // Keep the k best, unordered: the total order (distance, then index) makes
            // the kept set the one a full sort would keep.
            if best.len() > k {
                best.select_nth_unstable_by(k - 1, by_distance_then_index);
                best.truncate(k);
            }
            if best.len() == k {
                kth = best.iter().map(|x| x.1).fold(0.0, f32::max);
            }
        }
        best.sort_by(by_distance_then_index);
        best
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn k_nearest_matches_brute_force() {
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(3);
        let pts: Vec<[f32; 2]> = (0..500)
            .map(|_| [uniform(&mut rng, 0.0, 100.0), uniform(&mut rng, 0.0, 50.0)])
            .collect();
        let b = Buckets::new(&pts, 0.0, 0.0, 7.0, 100.0, 50.0);
        for q in [[0.0, 0.0], [50.0, 25.0], [99.0, 49.0], [120.0, -10.0]] {
            let got = b.k_nearest(&pts, q, 8);
            let mut all: Vec<(usize, f32)> = pts
                .iter()
                .enumerate()
                .map(|(i, p)| (i, ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2)).sqrt()))
                .collect();
            all.sort_by(|a, b| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0)));
            assert_eq!(got, all[..8].to_vec());
            assert_eq!(b.nearest(&pts, q), Some(all[0].0));
        }
        for _ in 0..300 {
            let q = [
                uniform(&mut rng, -5.0, 105.0),
                uniform(&mut rng, -5.0, 55.0),
            ];
            let d2 = |p: &[f32; 2]| (p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2);
            let brute = (0..pts.len()).min_by(|&i, &j| d2(&pts[i]).total_cmp(&d2(&pts[j])));
            assert_eq!(b.nearest(&pts, q), brute);
        }
    }
}
