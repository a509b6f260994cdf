//! Current fields: `none`, `uniform` and seeded, time-varying `gyres` (as the paper's
//! Fig. 1): a stream function psi that is a sum of Gaussian eddies whose centres drift
//! on small circles and whose strengths oscillate with `period_h`; u = -dpsi/dy,
//! v = dpsi/dx (analytic, so every depth level is exactly divergence-free), times a
//! factor decaying with depth, scaled so the fastest tabulated sample is `max_speed`.

use auvplan_core::capacity::{MAX_CURRENT_DEPTHS, MAX_CURRENT_SAMPLES, MAX_CURRENT_TIMES};
use auvplan_core::world::{Bounds, MAX_CURRENT_MPS};
use rand_core::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;

use super::seafloor::{cover, unit};
use super::{CurrentData, WorldError, finite, positive};
use crate::mission::CurrentsSpec;

/// Default eddy count.
pub const DEFAULT_GYRES: u32 = 4;
/// Tabulated depth levels of a gyre field.
pub const GYRE_DEPTH_LEVELS: usize = 4;
/// Time slices per period.
pub const GYRE_SLICES_PER_PERIOD: usize = 12;
/// Default horizontal samples per side.
const GYRE_SIDE: f64 = 40.0;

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
        CurrentsSpec::Gyres {
            seed,
            max_speed,
            period_h,
            count,
            duration_h,
        } => {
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
            let slice_s = period_h * 3600.0 / GYRE_SLICES_PER_PERIOD as f64;
            let nt = ((duration_h * 3600.0 / slice_s).ceil() as usize + 1).min(MAX_CURRENT_TIMES);
            if (duration_h * 3600.0 / slice_s).ceil() as usize + 1 > MAX_CURRENT_TIMES {
                return Err(WorldError::new(
                    "world.currents.duration_h",
                    format!(
                        "{duration_h} h at {GYRE_SLICES_PER_PERIOD} slices per period needs more than {MAX_CURRENT_TIMES} time slices"
                    ),
                ));
            }
            let field = gyres_eddies(bounds, *seed, count, period_h * 3600.0);
            Ok(tabulate(bounds, field, f64::from(max_speed), nt, slice_s))
        }
        CurrentsSpec::Hycom { .. } => Err(WorldError::new(
            "world.currents.kind",
            "\"hycom\" currents are read by the importer, not generated",
        )),
    }
}

/// Samples `field` on a grid over `bounds` and scales it so the fastest sample is
/// `max_speed`.
fn tabulate(
    bounds: &Bounds,
    mut field: GyreField,
    max_speed: f64,
    nt: usize,
    slice_s: f64,
) -> CurrentData {
    let nz = GYRE_DEPTH_LEVELS.min(MAX_CURRENT_DEPTHS);
    let ex = f64::from(bounds.x_m[1] - bounds.x_m[0]);
    let ey = f64::from(bounds.y_m[1] - bounds.y_m[0]);
    let plane_cap = MAX_CURRENT_SAMPLES / (nz * nt);
    let (nx, ny, dx, dy) = cover(bounds, ex.max(ey) / GYRE_SIDE, plane_cap.max(4));
    let (d0, d1) = (f64::from(bounds.depth_m[0]), f64::from(bounds.depth_m[1]));
    let depths: Vec<f64> = (0..nz)
        .map(|k| d0 + (d1 - d0) * k as f64 / (nz - 1).max(1) as f64)
        .collect();
    let times: Vec<f64> = (0..nt).map(|t| t as f64 * slice_s).collect();
    let (x0, y0) = (f64::from(bounds.x_m[0]), f64::from(bounds.y_m[0]));
    let n = nx as usize * ny as usize * nz * nt;
    let mut u = Vec::with_capacity(n);
    let mut v = Vec::with_capacity(n);
    for &t in &times {
        for &z in &depths {
            for j in 0..ny as usize {
                for i in 0..nx as usize {
                    let [a, b] = field.velocity(x0 + i as f64 * dx, y0 + j as f64 * dy, z, t);
                    u.push(a);
                    v.push(b);
                }
            }
        }
    }
    let fastest = u
        .iter()
        .zip(&v)
        .map(|(a, b)| a.hypot(*b))
        .fold(0.0f64, f64::max);
    let scale = if fastest > 0.0 {
        max_speed / fastest
    } else {
        0.0
    };
    field.scale = scale;
    // f32 rounding may push a sample a hair past max_speed; shrink by one ulp's worth.
    let k = scale * (1.0 - 1e-6);
    CurrentData {
        nx,
        ny,
        x0_m: bounds.x_m[0],
        y0_m: bounds.y_m[0],
        dx_m: dx as f32,
        dy_m: dy as f32,
        depths_m: depths.iter().map(|&d| d as f32).collect(),
        times_s: times.iter().map(|&t| t as f32).collect(),
        u_mps: u.iter().map(|&a| (a * k) as f32).collect(),
        v_mps: v.iter().map(|&b| (b * k) as f32).collect(),
    }
}
