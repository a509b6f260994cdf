//! Seafloor grids: `flat` and seeded `peaks` (a sum of Gaussian peaks and valleys
//! rescaled to the requested peak-to-valley relief, as the paper's Fig. 2).

use auvplan_core::capacity::MAX_GRID_CELLS;
use auvplan_core::world::Bounds;
use rand_core::{Rng, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;

use super::{GridData, WorldError, non_negative, positive};
use crate::schema::SeafloorSpec;

/// Default grid spacing: this fraction of the larger workspace side.
const DEFAULT_RESOLUTION_FRACTION: f64 = 0.01;

/// A uniform sample in `[0, 1)`.
pub(crate) fn unit(rng: &mut Xoshiro256PlusPlus) -> f64 {
    (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64
}

/// A grid covering `bounds` with spacing about `res` (coarsened to fit `max_cells`).
pub(crate) fn cover(bounds: &Bounds, res: f64, max_cells: usize) -> (u16, u16, f64, f64) {
    let ex = f64::from(bounds.x_m[1] - bounds.x_m[0]);
    let ey = f64::from(bounds.y_m[1] - bounds.y_m[0]);
    let mut res = res;
    loop {
        let nx = ((ex / res).ceil() as usize + 1).clamp(2, u16::MAX as usize);
        let ny = ((ey / res).ceil() as usize + 1).clamp(2, u16::MAX as usize);
        if nx * ny <= max_cells {
            return (
                nx as u16,
                ny as u16,
                ex / (nx - 1) as f64,
                ey / (ny - 1) as f64,
            );
        }
        res *= 1.05;
    }
}

/// The seafloor grid and its uncertainty.
pub(crate) fn build(bounds: &Bounds, spec: &SeafloorSpec) -> Result<(GridData, f32), WorldError> {
    match spec {
        SeafloorSpec::Flat {
            mean_depth,
            uncertainty,
        } => {
            let d = non_negative("world.seafloor.mean_depth", *mean_depth)?;
            let u = non_negative("world.seafloor.uncertainty", *uncertainty)?;
            let grid = GridData {
                nx: 1,
                ny: 1,
                x0_m: bounds.x_m[0],
                y0_m: bounds.y_m[0],
                dx_m: bounds.x_m[1] - bounds.x_m[0],
                dy_m: bounds.y_m[1] - bounds.y_m[0],
                values: vec![d],
            };
            Ok((grid, u))
        }
        SeafloorSpec::Peaks {
            seed,
            mean_depth,
            relief,
            features,
            uncertainty,
            resolution,
        } => {
            let mean = non_negative("world.seafloor.mean_depth", *mean_depth)?;
            let relief = non_negative("world.seafloor.relief", *relief)?;
            let u = non_negative("world.seafloor.uncertainty", *uncertainty)?;
            if *features > 1000 {
                return Err(WorldError::new(
                    "world.seafloor.features",
                    format!("expected at most 1000 features, found {features}"),
                ));
            }
            let ex = f64::from(bounds.x_m[1] - bounds.x_m[0]);
            let ey = f64::from(bounds.y_m[1] - bounds.y_m[0]);
            let res = match resolution {
                Some(r) => f64::from(positive("world.seafloor.resolution", *r)?),
                None => ex.max(ey) * DEFAULT_RESOLUTION_FRACTION,
            };
            Ok((peaks(bounds, *seed, mean, relief, *features, res), u))
        }
        SeafloorSpec::Gebco { .. }
        | SeafloorSpec::EsriAscii { .. }
        | SeafloorSpec::Geotiff { .. } => Err(WorldError::new(
            "world.seafloor.kind",
            "file-based seafloor (gebco, esri-ascii, geotiff) is read by the importer, not generated",
        )),
    }
}

struct Bump {
    cx: f64,
    cy: f64,
    inv_two_sigma2: f64,
    amp: f64,
}

/// Seeded peaks and valleys around `mean`, spanning exactly `relief` from the highest
/// peak to the deepest valley on the grid, clamped to the workspace depth range.
fn peaks(bounds: &Bounds, seed: u64, mean: f32, relief: f32, features: u32, res: f64) -> GridData {
    let (nx, ny, dx, dy) = cover(bounds, res, MAX_GRID_CELLS);
    let (x0, y0) = (f64::from(bounds.x_m[0]), f64::from(bounds.y_m[0]));
    let ex = f64::from(bounds.x_m[1] - bounds.x_m[0]);
    let ey = f64::from(bounds.y_m[1] - bounds.y_m[0]);
    let scale = ex.min(ey);
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
    let bumps: Vec<Bump> = (0..features)
        .map(|_| {
            let cx = x0 + unit(&mut rng) * ex;
            let cy = y0 + unit(&mut rng) * ey;
            let sigma = scale * (0.04 + 0.10 * unit(&mut rng));
            let sign = if rng.next_u64() & 1 == 0 { 1.0 } else { -1.0 };
            let amp = sign * (0.4 + 0.6 * unit(&mut rng));
            Bump {
                cx,
                cy,
                inv_two_sigma2: 1.0 / (2.0 * sigma * sigma),
                amp,
            }
        })
        .collect();
    let mut field = Vec::with_capacity(nx as usize * ny as usize);
    for j in 0..ny as usize {
        let y = y0 + j as f64 * dy;
        for i in 0..nx as usize {
            let x = x0 + i as f64 * dx;
            let h: f64 = bumps
                .iter()
                .map(|b| {
                    let r2 = (x - b.cx).powi(2) + (y - b.cy).powi(2);
                    b.amp * (-r2 * b.inv_two_sigma2).exp()
                })
                .sum();
            field.push(h);
        }
    }
    let lo = field.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = field.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let span = hi - lo;
    let mid = 0.5 * (hi + lo);
    let (dmin, dmax) = (f64::from(bounds.depth_m[0]), f64::from(bounds.depth_m[1]));
    let values = field
        .iter()
        .map(|&h| {
            // A peak (h > 0) is shallower.
            let d = if span > 0.0 {
                f64::from(mean) - (h - mid) * f64::from(relief) / span
            } else {
                f64::from(mean)
            };
            d.clamp(dmin, dmax) as f32
        })
        .collect();
    GridData {
        nx,
        ny,
        x0_m: bounds.x_m[0],
        y0_m: bounds.y_m[0],
        dx_m: dx as f32,
        dy_m: dy as f32,
        values,
    }
}
