//! Current fields: `none`, `uniform` and seeded, time-varying `gyres` (as the paper's
//! Fig. 1): a stream function psi that is a sum of Gaussian eddies whose centres drift
//! on small circles and whose strengths oscillate with `period_h`; u = -dpsi/dy,
//! v = dpsi/dx (analytic, so every depth level is exactly divergence-free), times a
//! factor decaying with depth, scaled so the fastest node of a reference sampling
//! (about 40 nodes a side, 12 slices a period) is `max_speed`. It is stored on the
//! coarser [`GyreGrid`] the field needs, with node values fitted to the interpolation
//! (so the fastest stored node may exceed `max_speed` by under the interpolation error,
//! about 1 cm/s), quantised to `i16` at 0.001 m/s.

use auvplan_core::capacity::{MAX_CURRENT_DEPTHS, MAX_CURRENT_SAMPLES, MAX_CURRENT_TIMES};
use auvplan_core::world::{Bounds, MAX_CURRENT_MPS};
use rand_core::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;

use super::seafloor::{cover, unit};
use super::{CurrentData, WorldError, finite, positive};
use crate::schema::CurrentsSpec;

/// Default eddy count.
pub const DEFAULT_GYRES: u32 = 4;

/// How finely a gyre field is tabulated: no finer than the field needs. The grid
/// spacing is `sigma_min / nodes_per_sigma` (`sigma_min` the smallest eddy's e-folding
/// radius, the field's shortest length scale), `depth_levels` levels between the
/// workspace's surface and floor (the depth factor's e-folding depth is half of that
/// span, so the count is a fixed ratio too), and `slices_per_period` slices a period.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GyreGrid {
    pub nodes_per_sigma: f64,
    pub depth_levels: usize,
    pub slices_per_period: usize,
}

/// The grid at [`GYRE_GRID_SPEED_MPS`]: interpolated within 1.5 cm/s of the analytic
/// field on the missions (`gyres_tabulation_error_is_within_2_cm_s`).
pub const GYRE_GRID: GyreGrid = GyreGrid {
    nodes_per_sigma: 2.0,
    depth_levels: 4,
    slices_per_period: 12,
};
/// The `max_speed` [`GYRE_GRID`] is for.
pub const GYRE_GRID_SPEED_MPS: f64 = 0.5;

impl GyreGrid {
    /// The grid for a field of `max_speed`. Every interpolation error (bilinear in
    /// space, linear in depth and time) is `max_speed * (step / scale)^2` times a
    /// constant, so each step is [`GYRE_GRID`]'s divided by
    /// `r = sqrt(max_speed / GYRE_GRID_SPEED_MPS)` (r kept in 0.5..=8): the same error
    /// at every speed.
    pub fn for_speed(max_speed: f64) -> GyreGrid {
        let r = (max_speed / GYRE_GRID_SPEED_MPS).sqrt();
        let r = if r.is_finite() {
            r.clamp(0.5, 8.0)
        } else {
            1.0
        };
        let g = GYRE_GRID;
        GyreGrid {
            nodes_per_sigma: g.nodes_per_sigma * r,
            depth_levels: 1 + ((g.depth_levels - 1) as f64 * r).ceil() as usize,
            slices_per_period: (g.slices_per_period as f64 * r).ceil() as usize,
        }
    }
}

/// The reference tabulation the field's scale is taken from (and the grid before
/// quantised, coarser currents): 4 depth levels, 12 slices per period, about 40 nodes a
/// side, refined to fill the core's sample capacity. Its fastest node is `max_speed`.
const REFERENCE_DEPTH_LEVELS: usize = 4;
const REFERENCE_SLICES_PER_PERIOD: usize = 12;
const REFERENCE_SIDE: f64 = 40.0;

#[derive(Debug, Clone, Copy, PartialEq)]
struct Eddy {
    cx: f64,
    cy: f64,
    /// Radius of the circle the centre drifts on.
    drift_m: f64,
    sigma_m: f64,
    /// Signed strength (m^2/s before scaling); the sign sets the spin.
    amp: f64,
    phase: f64,
    amp_phase: f64,
}

/// The analytic, unscaled-by-default gyre field; `scale` multiplies every velocity.
#[derive(Debug, Clone, PartialEq)]
pub struct GyreField {
    eddies: Vec<Eddy>,
    omega_rad_s: f64,
    depth0_m: f64,
    decay_m: f64,
    pub scale: f64,
}

/// The eddies a seed gives over `bounds`, with period `period_s` (scale 1).
pub fn gyres_eddies(bounds: &Bounds, seed: u64, count: u32, period_s: f64) -> GyreField {
    let (x0, y0) = (f64::from(bounds.x_m[0]), f64::from(bounds.y_m[0]));
    let ex = f64::from(bounds.x_m[1] - bounds.x_m[0]);
    let ey = f64::from(bounds.y_m[1] - bounds.y_m[0]);
    let s = ex.min(ey);
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
    let eddies = (0..count)
        .map(|_| {
            let tau = std::f64::consts::TAU;
            Eddy {
                cx: x0 + (0.1 + 0.8 * unit(&mut rng)) * ex,
                cy: y0 + (0.1 + 0.8 * unit(&mut rng)) * ey,
                drift_m: s * 0.08 * unit(&mut rng),
                sigma_m: s * (0.10 + 0.12 * unit(&mut rng)),
                amp: if unit(&mut rng) < 0.5 { 1.0 } else { -1.0 } * (0.5 + 0.5 * unit(&mut rng)),
                phase: tau * unit(&mut rng),
                amp_phase: tau * unit(&mut rng),
            }
        })
        .collect();
    let (d0, d1) = (f64::from(bounds.depth_m[0]), f64::from(bounds.depth_m[1]));
    GyreField {
        eddies,
        omega_rad_s: std::f64::consts::TAU / period_s,
        depth0_m: d0,
        decay_m: (d1 - d0) * 0.5,
        scale: 1.0,
    }
}

impl GyreField {
    /// Stream function (m^2/s, before `scale`) at (x, y, t), surface level.
    pub fn psi(&self, x: f64, y: f64, t_s: f64) -> f64 {
        self.eddies
            .iter()
            .map(|e| {
                let (cx, cy, a, s2) = self.eddy_at(e, t_s);
                a * (-((x - cx).powi(2) + (y - cy).powi(2)) / (2.0 * s2)).exp()
            })
            .sum()
    }

    fn eddy_at(&self, e: &Eddy, t_s: f64) -> (f64, f64, f64, f64) {
        let wt = self.omega_rad_s * t_s;
        let cx = e.cx + e.drift_m * (wt + e.phase).cos();
        let cy = e.cy + e.drift_m * (wt + e.phase).sin();
        // Each eddy's psi peaks at amp * sigma, so velocities are O(amp) whatever sigma.
        let a = e.amp * e.sigma_m * (1.0 + 0.5 * (wt + e.amp_phase).sin());
        (cx, cy, a, e.sigma_m * e.sigma_m)
    }

    /// The smallest eddy's e-folding radius (m): the field's shortest length scale.
    pub fn sigma_min_m(&self) -> f64 {
        self.eddies
            .iter()
            .map(|e| e.sigma_m)
            .fold(f64::INFINITY, f64::min)
    }

    /// Speed factor at `depth_m`: 1 at the surface of the workspace, e^-2 at its floor.
    pub fn depth_factor(&self, depth_m: f64) -> f64 {
        if self.decay_m > 0.0 {
            (-(depth_m - self.depth0_m).max(0.0) / self.decay_m).exp()
        } else {
            1.0
        }
    }

    /// (east, north) m/s at (x, y, depth, t): -dpsi/dy, dpsi/dx, analytically.
    pub fn velocity(&self, x: f64, y: f64, depth_m: f64, t_s: f64) -> [f64; 2] {
        let (mut u, mut v) = (0.0, 0.0);
        for e in &self.eddies {
            let (cx, cy, a, s2) = self.eddy_at(e, t_s);
            let (rx, ry) = (x - cx, y - cy);
            let g = a * (-(rx * rx + ry * ry) / (2.0 * s2)).exp();
            // dpsi/dx = -rx / s2 * g, dpsi/dy = -ry / s2 * g.
            u += ry / s2 * g;
            v -= rx / s2 * g;
        }
        let k = self.scale * self.depth_factor(depth_m);
        [u * k, v * k]
    }
}

/// The current grid for `spec`.
pub(crate) fn build(bounds: &Bounds, spec: &CurrentsSpec) -> Result<CurrentData, WorldError> {
    match spec {
        CurrentsSpec::None => Ok(CurrentData::uniform(0.0, 0.0)),
        CurrentsSpec::Uniform { velocity } => {
            let mut uv = [0.0f32; 2];
            for (a, (o, v)) in uv.iter_mut().zip(velocity).enumerate() {
                let path = format!("world.currents.velocity[{a}]");
                *o = finite(&path, *v)?;
                if o.abs() > MAX_CURRENT_MPS {
                    return Err(WorldError::new(
                        path,
                        format!("expected |velocity| <= {MAX_CURRENT_MPS} m/s, found {v}"),
                    ));
                }
            }
            Ok(CurrentData::uniform(uv[0], uv[1]))
        }
        CurrentsSpec::Gyres { .. } => Ok(gyre_tabulation(bounds, spec, None)?.1),
        CurrentsSpec::Hycom { .. } => Err(WorldError::new(
            "world.currents.kind",
            "\"hycom\" currents are read by the importer, not generated",
        )),
    }
}

/// The analytic field of a `gyres` spec (scaled as tabulated) and its tabulation on
/// `grid` (`None`: [`GyreGrid::for_speed`] of its `max_speed`), with the spec's values
/// checked.
pub fn gyre_tabulation(
    bounds: &Bounds,
    spec: &CurrentsSpec,
    grid: Option<&GyreGrid>,
) -> Result<(GyreField, CurrentData), WorldError> {
    let CurrentsSpec::Gyres {
        seed,
        max_speed,
        period_h,
        count,
        duration_h,
    } = spec
    else {
        return Err(WorldError::new("world.currents.kind", "expected \"gyres\""));
    };
    let max_speed = positive("world.currents.max_speed", *max_speed)?;
    if max_speed > MAX_CURRENT_MPS {
        return Err(WorldError::new(
            "world.currents.max_speed",
            format!("expected at most {MAX_CURRENT_MPS} m/s, found {max_speed}"),
        ));
    }
    let period_h = f64::from(positive("world.currents.period_h", *period_h)?);
    let duration_h = match duration_h {
        Some(d) => f64::from(positive("world.currents.duration_h", *d)?),
        None => period_h,
    };
    let count = count.unwrap_or(DEFAULT_GYRES);
    if !(1..=64).contains(&count) {
        return Err(WorldError::new(
            "world.currents.count",
            format!("expected 1..=64 gyres, found {count}"),
        ));
    }
    let grid = grid
        .copied()
        .unwrap_or_else(|| GyreGrid::for_speed(f64::from(max_speed)));
    gyres(
        bounds,
        *seed,
        count,
        f64::from(max_speed),
        period_h,
        duration_h,
        &grid,
    )
}

/// Slices `0, slice_s, ...` covering `duration_h`, or an error naming the capacity.
fn slices(duration_h: f64, period_h: f64, per_period: usize) -> Result<(usize, f64), WorldError> {
    let slice_s = period_h * 3600.0 / per_period as f64;
    let need = (duration_h * 3600.0 / slice_s).ceil() as usize + 1;
    if need > MAX_CURRENT_TIMES {
        return Err(WorldError::new(
            "world.currents.duration_h",
            format!(
                "{duration_h} h at {per_period} slices per period needs more than {MAX_CURRENT_TIMES} time slices"
            ),
        ));
    }
    Ok((need, slice_s))
}

/// The scaled analytic field of the eddies `seed` gives, and its tabulation on `grid`.
fn gyres(
    bounds: &Bounds,
    seed: u64,
    count: u32,
    max_speed: f64,
    period_h: f64,
    duration_h: f64,
    grid: &GyreGrid,
) -> Result<(GyreField, CurrentData), WorldError> {
    let mut field = gyres_eddies(bounds, seed, count, period_h * 3600.0);
    // The scale: the fastest node of the reference tabulation is max_speed (its
    // surface level is the fastest; the depth factor is 1 there), so the field is the
    // one the reference grid tabulated, whatever grid stores it.
    let (ref_nt, ref_slice_s) = slices(duration_h, period_h, REFERENCE_SLICES_PER_PERIOD)?;
    let ex = f64::from(bounds.x_m[1] - bounds.x_m[0]);
    let ey = f64::from(bounds.y_m[1] - bounds.y_m[0]);
    let ref_cap = MAX_CURRENT_SAMPLES / (REFERENCE_DEPTH_LEVELS * ref_nt);
    let (rnx, rny, rdx, rdy) = cover(bounds, ex.max(ey) / REFERENCE_SIDE, ref_cap.max(4));
    let (x0, y0) = (f64::from(bounds.x_m[0]), f64::from(bounds.y_m[0]));
    let d0 = f64::from(bounds.depth_m[0]);
    let mut fastest = 0.0f64;
    for t in 0..ref_nt {
        for j in 0..rny as usize {
            for i in 0..rnx as usize {
                let (x, y) = (x0 + i as f64 * rdx, y0 + j as f64 * rdy);
                let [a, b] = field.velocity(x, y, d0, t as f64 * ref_slice_s);
                fastest = fastest.max(a.hypot(b));
            }
        }
    }
    field.scale = if fastest > 0.0 {
        max_speed / fastest
    } else {
        0.0
    };

    // The grid the field needs.
    let (nt, slice_s) = slices(duration_h, period_h, grid.slices_per_period.max(1))?;
    let nz = grid.depth_levels.clamp(2, MAX_CURRENT_DEPTHS);
    let plane_cap = MAX_CURRENT_SAMPLES / (nz * nt);
    let h = field.sigma_min_m() / grid.nodes_per_sigma;
    let (nx, ny, dx, dy) = cover(bounds, h, plane_cap.max(4));
    let data = tabulate(bounds, &field, [nx, ny], [dx, dy], nz, nt, slice_s);
    Ok((field, data))
}

/// Tabulates the scaled `field` on `nx` x `ny` nodes, `nz` depth levels and `nt` slices
/// over `bounds`, and quantises it.
///
/// Depth levels are spaced evenly in `exp(-depth / (2 decay))`, so that linear
/// interpolation of the depth factor errs about as much in every interval. Node
/// values are not the field at the node but fitted to the interpolation: linear
/// interpolation of a curved function errs by up to `h^2 f'' / 8` on one side (at the
/// middle of an interval), so each node is moved by minus half that,
/// `(2 f(p) - f(p - h/2) - f(p + h/2)) / 4` along each axis, which centres the error
/// and halves its largest value. The field is `D(depth) * w(x, y, t)`, so the depth
/// factor and the surface field are fitted apart.
fn tabulate(
    bounds: &Bounds,
    field: &GyreField,
    [nx, ny]: [u16; 2],
    [dx, dy]: [f64; 2],
    nz: usize,
    nt: usize,
    slice_s: f64,
) -> CurrentData {
    let (d0, d1) = (f64::from(bounds.depth_m[0]), f64::from(bounds.depth_m[1]));
    let factor = |z: f64| {
        if field.decay_m > 0.0 {
            (-(z - d0) / field.decay_m).exp()
        } else {
            1.0
        }
    };
    let s_end = if field.decay_m > 0.0 {
        (-(d1 - d0) / (2.0 * field.decay_m)).exp()
    } else {
        0.0
    };
    let depths: Vec<f64> = (0..nz)
        .map(|k| {
            if k == 0 {
                d0
            } else if k + 1 == nz {
                d1
            } else if field.decay_m > 0.0 {
                let s = 1.0 + (s_end - 1.0) * k as f64 / (nz - 1) as f64;
                d0 - 2.0 * field.decay_m * s.ln()
            } else {
                d0 + (d1 - d0) * k as f64 / (nz - 1) as f64
            }
        })
        .collect();
    let fitted_factor: Vec<f64> = (0..nz)
        .map(|k| {
            let z = depths[k];
            let below = if k + 1 < nz {
                depths[k + 1] - z
            } else {
                z - depths[k - 1]
            };
            let above = if k > 0 { z - depths[k - 1] } else { below };
            let f = factor(z);
            f + (2.0 * f - factor(z - above / 2.0) - factor(z + below / 2.0)) / 4.0
        })
        .collect();
    let times: Vec<f64> = (0..nt).map(|t| t as f64 * slice_s).collect();
    let (x0, y0) = (f64::from(bounds.x_m[0]), f64::from(bounds.y_m[0]));
    let at = |x: f64, y: f64, t: f64| field.velocity(x, y, d0, t);
    // The fitted surface field, per (t, j, i).
    let mut surface = Vec::with_capacity(nx as usize * ny as usize * nt);
    for &t in &times {
        for j in 0..ny as usize {
            for i in 0..nx as usize {
                let (x, y) = (x0 + i as f64 * dx, y0 + j as f64 * dy);
                let f = at(x, y, t);
                let mut fit = f;
                let mut fit_axis = |a: [f64; 2], b: [f64; 2]| {
                    for c in 0..2 {
                        fit[c] += (2.0 * f[c] - a[c] - b[c]) / 4.0;
                    }
                };
                if nx > 1 {
                    fit_axis(at(x - dx / 2.0, y, t), at(x + dx / 2.0, y, t));
                }
                if ny > 1 {
                    fit_axis(at(x, y - dy / 2.0, t), at(x, y + dy / 2.0, t));
                }
                if nt > 1 {
                    fit_axis(at(x, y, t - slice_s / 2.0), at(x, y, t + slice_s / 2.0));
                }
                surface.push(fit);
            }
        }
    }
    let plane = nx as usize * ny as usize;
    let n = plane * nz * nt;
    let mut u = Vec::with_capacity(n);
    let mut v = Vec::with_capacity(n);
    for t in 0..nt {
        for g in &fitted_factor {
            for w in surface.get(t * plane..(t + 1) * plane).unwrap_or(&[]) {
                u.push((w[0] * g) as f32);
                v.push((w[1] * g) as f32);
            }
        }
    }
    CurrentData::quantised(
        [nx, ny],
        [bounds.x_m[0], bounds.y_m[0], dx as f32, dy as f32],
        depths.iter().map(|&d| d as f32).collect(),
        times.iter().map(|&t| t as f32).collect(),
        &u,
        &v,
    )
}
