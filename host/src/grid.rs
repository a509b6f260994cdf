//! Owned grids in the core's layouts: the seafloor ([`GridData`], see [`GridParts`])
//! and the current field ([`CurrentData`], see [`CurrentParts`]). A leaf: imports
//! produce them and the world builder assembles them into a `world` section.

use auvplan_core::world::{CurrentParts, GridParts, current_scale_mps, quantise_current};

/// An owned regular (x, y) grid; see [`GridParts`].
#[derive(Debug, Clone, PartialEq)]
pub struct GridData {
    pub nx: u16,
    pub ny: u16,
    pub x0_m: f32,
    pub y0_m: f32,
    pub dx_m: f32,
    pub dy_m: f32,
    pub values: Vec<f32>,
}

impl GridData {
    pub fn parts(&self) -> GridParts<'_> {
        GridParts {
            nx: self.nx,
            ny: self.ny,
            x0_m: self.x0_m,
            y0_m: self.y0_m,
            dx_m: self.dx_m,
            dy_m: self.dy_m,
            values: &self.values,
        }
    }
}

/// An owned current field; see [`CurrentParts`] for the layout. Components are stored
/// as the tables carry them: raw `i16` at `scale_mps` m/s per unit
/// ([`CurrentData::quantised`] picks the scale and rounds).
#[derive(Debug, Clone, PartialEq)]
pub struct CurrentData {
    pub nx: u16,
    pub ny: u16,
    pub x0_m: f32,
    pub y0_m: f32,
    pub dx_m: f32,
    pub dy_m: f32,
    pub depths_m: Vec<f32>,
    pub times_s: Vec<f32>,
    /// m/s per raw unit: [`current_scale_mps`] of the largest component.
    pub scale_mps: f32,
    pub u_raw: Vec<i16>,
    pub v_raw: Vec<i16>,
}

impl CurrentData {
    /// One sample of (u, v) everywhere and always.
    pub fn uniform(u_mps: f32, v_mps: f32) -> Self {
        Self::quantised(
            [1, 1],
            [0.0, 0.0, 1.0, 1.0],
            vec![0.0],
            vec![0.0],
            &[u_mps],
            &[v_mps],
        )
    }

    /// A field from its components in m/s: the scale is [`current_scale_mps`] of the
    /// largest component magnitude (0.001 m/s for every field the core accepts), each
    /// component rounded to the nearest step. `origin_step` is `[x0, y0, dx, dy]` m.
    pub fn quantised(
        [nx, ny]: [u16; 2],
        [x0_m, y0_m, dx_m, dy_m]: [f32; 4],
        depths_m: Vec<f32>,
        times_s: Vec<f32>,
        u_mps: &[f32],
        v_mps: &[f32],
    ) -> Self {
        let max_abs = u_mps
            .iter()
            .chain(v_mps)
            .map(|x| x.abs())
            .fold(0.0f32, f32::max);
        let scale_mps = current_scale_mps(max_abs);
        let q = |v: &[f32]| v.iter().map(|&x| quantise_current(x, scale_mps)).collect();
        CurrentData {
            nx,
            ny,
            x0_m,
            y0_m,
            dx_m,
            dy_m,
            depths_m,
            times_s,
            scale_mps,
            u_raw: q(u_mps),
            v_raw: q(v_mps),
        }
    }

    /// The east components in m/s, as the core decodes them.
    pub fn u_mps(&self) -> Vec<f32> {
        self.u_raw
            .iter()
            .map(|&r| f32::from(r) * self.scale_mps)
            .collect()
    }

    /// The north components in m/s, as the core decodes them.
    pub fn v_mps(&self) -> Vec<f32> {
        self.v_raw
            .iter()
            .map(|&r| f32::from(r) * self.scale_mps)
            .collect()
    }

    /// Largest node speed (m/s): it bounds the interpolated field.
    pub fn max_node_speed_mps(&self) -> f32 {
        self.u_raw
            .iter()
            .zip(&self.v_raw)
            .map(|(&u, &v)| (f32::from(u) * self.scale_mps).hypot(f32::from(v) * self.scale_mps))
            .fold(0.0f32, f32::max)
    }

    pub fn parts(&self) -> CurrentParts<'_> {
        CurrentParts {
            nx: self.nx,
            ny: self.ny,
            x0_m: self.x0_m,
            y0_m: self.y0_m,
            dx_m: self.dx_m,
            dy_m: self.dy_m,
            scale_mps: self.scale_mps,
            depths_m: &self.depths_m,
            times_s: &self.times_s,
            u_raw: &self.u_raw,
            v_raw: &self.v_raw,
        }
    }
}
