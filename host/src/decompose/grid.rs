//! The prior work's uniform grid decomposition: square cells, 4-adjacent, cells whose
//! centre is not free removed, the component holding the start kept. A cell is in an
//! area when their footprints overlap and the band's depths at the centre meet the
//! area's depth range (a centre test would miss areas smaller than a cell).

use auvplan_core::capacity::MAX_REGIONS;
use auvplan_core::decomposition::{DecompositionKind, NO_REGION, RegionId};

use super::{Decomp, DecomposeError, Free, component, csr, region_grid};

/// Builds a grid of about `cells_per_side` cells along the longer side.
pub fn build(
    free: &Free<'_>,
    start: [f32; 2],
    cells_per_side: usize,
) -> Result<Decomp, DecomposeError> {
    let world = free.world;
    let b = world.bounds();
    let side = (b.x_m[1] - b.x_m[0]).max(b.y_m[1] - b.y_m[0]) / cells_per_side.max(1) as f32;
    let grid = region_grid(world, side);
    let (nx, ny) = (grid.nx as usize, grid.ny as usize);
    let n = nx * ny;
    let centre = |c: usize| grid.cell_center(c);
    let is_free: Vec<bool> = (0..n)
        .map(|c| free.point(centre(c)[0], centre(c)[1]))
        .collect();
    let mut nbrs: Vec<Vec<(usize, f32)>> = vec![Vec::new(); n];
    for j in 0..ny {
        for i in 0..nx {
            let c = j * nx + i;
            if !is_free[c] {
                continue;
            }
            if i + 1 < nx && is_free[c + 1] {
                nbrs[c].push((c + 1, grid.dx_m));
                nbrs[c + 1].push((c, grid.dx_m));
            }
            if j + 1 < ny && is_free[c + nx] {
                nbrs[c].push((c + nx, grid.dy_m));
                nbrs[c + nx].push((c, grid.dy_m));
            }
        }
    }
    let root = grid
        .cell(start[0], start[1])
        .filter(|&c| is_free[c])
        .or_else(|| {
            (0..n).filter(|&c| is_free[c]).min_by(|&a, &c| {
                let d = |q: usize| {
                    let p = centre(q);
                    (p[0] - start[0]).powi(2) + (p[1] - start[1]).powi(2)
                };
                d(a).total_cmp(&d(c))
            })
        })
        .ok_or_else(|| {
            DecomposeError("no grid cell is free for a vehicle holding its altitude band".into())
        })?;
    let keep = component(&nbrs, root);
    if keep.len() > MAX_REGIONS {
        return Err(DecomposeError(format!(
            "{} grid cells, more than the core's MAX_REGIONS = {MAX_REGIONS}",
            keep.len()
        )));
    }
    let (adj_start, adj, adj_len_m) = csr(&nbrs, &keep);
    let mut cells = vec![NO_REGION; n];
    for (r, &c) in keep.iter().enumerate() {
        cells[c] = r as RegionId;
    }
    let centers: Vec<[f32; 2]> = keep.iter().map(|&c| centre(c)).collect();
    let labels: Vec<u64> = centers
        .iter()
        .map(|p| free.fit(cell_label(free, grid, p)))
        .collect();
    let reach = free.region_reach(&grid, &cells, &labels);
    Ok(Decomp {
        kind: DecompositionKind::Grid,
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

fn cell_label(free: &Free<'_>, grid: auvplan_core::decomposition::RegionGrid, p: &[f32; 2]) -> u64 {
    let world = free.world;
    let Some((lo, hi)) = free.band(p[0], p[1]) else {
        return 0;
    };
    let (hx, hy) = (0.5 * grid.dx_m, 0.5 * grid.dy_m);
    world.areas().enumerate().fold(0u64, |l, (i, a)| {
        let overlap = a.footprint_meets_rect(p[0] - hx, p[1] - hy, p[0] + hx, p[1] + hy);
        if overlap && lo <= a.max_m[2] && hi >= a.min_m[2] && i < 64 {
            l | 1 << i
        } else {
            l
        }
    })
}

#[cfg(test)]
mod tests {
    use auvplan_core::decomposition::Decomposition;
    use auvplan_core::planner::{PlannerStatus, StartProblem};

    use crate::mission::Mission;
    use crate::plan::{build_tables, decode_tables, plan_tables};

    /// 100 m flat world, 10 m grid cells, an obstacle [42, 60]^2: cell [40, 50]^2 has
    /// its centre in the obstacle (blocked) but a free corner near (40.5, 40.5).
    fn mission(start: [f32; 2]) -> Mission {
        let mut m: Mission = toml::from_str(include_str!(
            "../../../missions/test-worlds/grid-blocked.toml"
        ))
        .unwrap();
        let v = m.vehicle.as_mut().unwrap();
        (v.start.x, v.start.y) = (f64::from(start[0]), f64::from(start[1]));
        m
    }

    #[test]
    fn blocked_cells_map_to_no_region_and_a_start_there_is_reported() {
        let t = build_tables(&mission([5.0, 5.0]), None).unwrap();
        let d = decode_tables(&t.bytes).unwrap();
        let dec: &Decomposition<'_> = &d.dec;
        assert_eq!(dec.region_at(45.0, 45.0), None);
        // Free point, blocked cell.
        assert_eq!(dec.region_at(40.5, 40.5), None);
        assert!(dec.region_at(35.0, 35.0).is_some());
        // Outside the workspace.
        assert_eq!(dec.region_at(-1.0, 5.0), None);
        assert_eq!(dec.region_at(f32::NAN, 5.0), None);
        // The planner plans around it, and never files a vertex in a blocked cell.
        let run = plan_tables(&t.bytes, None, 30.0).unwrap();
        assert_eq!(run.status, PlannerStatus::Solved);
        assert!(
            run.steps
                .iter()
                .all(|s| dec.region_at(s.state.x_m, s.state.y_m).is_some())
        );
        // A valid start in a blocked cell: the start lies outside the roadmap.
        let t = build_tables(&mission([40.5, 40.5]), None).unwrap();
        let run = plan_tables(&t.bytes, None, 30.0).unwrap();
        assert_eq!(
            run.status,
            PlannerStatus::InfeasibleStart(StartProblem::OutsideRoadmap)
        );
    }
}
