//! Real data in: HYCOM currents, GEBCO / Esri ASCII / GeoTIFF bathymetry, and areas
//! from latitude/longitude boxes or GeoJSON polygons, all mapped into the mission's
//! local frame through [`crate::geo::LocalFrame`] and resampled onto regular local
//! grids in the core's layouts (`CurrentParts`, `GridParts`).

pub mod esri;
pub mod gebco;
pub mod geojson_areas;
pub mod geotiff;
pub mod hycom;
mod nc;

use std::fmt;
use std::path::Path;

use auvplan_core::world::{CurrentParts, GridParts};

use crate::geo::LocalFrame;
use crate::grid::{CurrentData, GridData};
use crate::schema::{CurrentsSpec, Origin, SeafloorSpec, WorldSpec};

pub use crate::geo::geo_box_to_local;
pub use esri::load_esri_ascii;
pub use gebco::load_gebco;
pub use geojson_areas::areas_from_geojson;
pub use geotiff::load_geotiff;
pub use hycom::load_hycom;

/// A file that could not be imported: the file, the variable / field / tag at fault
/// and what was expected, e.g. "subset.nc: variable `water_u`: expected dimensions
/// (time, depth, lat, lon), found (time, lat, lon)".
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ImportError {
    pub file: String,
    /// "variable `water_u`", "header `ncols`", "tag ModelPixelScale", ... ; empty when
    /// the file as a whole is at fault.
    pub what: String,
    pub message: String,
}

impl ImportError {
    pub fn new(path: &Path, what: impl Into<String>, message: impl Into<String>) -> Self {
        ImportError {
            file: path.display().to_string(),
            what: what.into(),
            message: message.into(),
        }
    }
}

impl fmt::Display for ImportError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.what.is_empty() {
            write!(f, "{}: {}", self.file, self.message)
        } else {
            write!(f, "{}: {}: {}", self.file, self.what, self.message)
        }
    }
}

impl std::error::Error for ImportError {}

/// Imported currents: the field in the world builder's layout (the core's
/// [`CurrentParts`]: `u_mps`/`v_mps` at `[((t * nz + k) * ny + j) * nx + i]`) and what
/// the operator should know about it. Derefs to the field.
#[derive(Debug, Clone, PartialEq)]
pub struct CurrentGrid {
    pub field: CurrentData,
    /// Land cells, time coverage and the like, one a line.
    pub warnings: Vec<String>,
}

impl CurrentGrid {
    /// The field as the world builder holds it.
    pub fn into_current_data(self) -> CurrentData {
        self.field
    }

    pub fn parts(&self) -> CurrentParts<'_> {
        self.field.parts()
    }
}

impl std::ops::Deref for CurrentGrid {
    type Target = CurrentData;
    fn deref(&self) -> &CurrentData {
        &self.field
    }
}

/// Imported seafloor depth (positive down, = −elevation) in the world builder's layout
/// (the core's [`GridParts`]: `values[j * nx + i]` at `(x0 + i dx, y0 + j dy)`), and
/// what the operator should know about it. Derefs to the grid.
#[derive(Debug, Clone, PartialEq)]
pub struct SeafloorGrid {
    pub grid: GridData,
    pub warnings: Vec<String>,
}

impl SeafloorGrid {
    /// The grid as the world builder holds it.
    pub fn into_grid_data(self) -> GridData {
        self.grid
    }

    pub fn parts(&self) -> GridParts<'_> {
        self.grid.parts()
    }
}

impl std::ops::Deref for SeafloorGrid {
    type Target = GridData;
    fn deref(&self) -> &GridData {
        &self.grid
    }
}

/// The bathymetry file kinds of `[world.seafloor]`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BathymetryKind {
    /// GEBCO NetCDF: `elevation` over 1-D `lat`, `lon`.
    Gebco,
    /// Esri ASCII grid in degrees.
    EsriAscii,
    /// GeoTIFF, EPSG:4326, ModelTiepoint + ModelPixelScale.
    Geotiff,
}

impl BathymetryKind {
    /// The kind, file and uncertainty of a file-based `[world.seafloor]`; `None` for
    /// the generated kinds.
    pub fn of_spec(spec: &SeafloorSpec) -> Option<(BathymetryKind, &str, f64)> {
        match spec {
            SeafloorSpec::Gebco { file, uncertainty } => {
                Some((BathymetryKind::Gebco, file, *uncertainty))
            }
            SeafloorSpec::EsriAscii { file, uncertainty } => {
                Some((BathymetryKind::EsriAscii, file, *uncertainty))
            }
            SeafloorSpec::Geotiff { file, uncertainty } => {
                Some((BathymetryKind::Geotiff, file, *uncertainty))
            }
            _ => None,
        }
    }
}

/// Most grid points per axis an import produces (a 256 × 256 f32 grid is 256 KiB).
pub const MAX_GRID_POINTS: usize = 256;

/// Bathymetry over the workspace `x_m` × `y_m` as seafloor depth on a local grid of
/// spacing `resolution_m` (default: half the source's cell size, at most
/// [`MAX_GRID_POINTS`] per axis).
pub fn load_bathymetry(
    kind: BathymetryKind,
    path: &Path,
    origin: &Origin,
    x_m: [f64; 2],
    y_m: [f64; 2],
    resolution_m: Option<f64>,
) -> Result<SeafloorGrid, ImportError> {
    let src = match kind {
        BathymetryKind::Gebco => gebco::read_gebco(path)?,
        BathymetryKind::EsriAscii => esri::read_esri_ascii(path)?,
        BathymetryKind::Geotiff => geotiff::read_geotiff(path)?,
    };
    src.resample_depth(path, origin, x_m, y_m, resolution_m)
}

/// The fuzz target's entry point: `bytes` as a NetCDF file, read through both NetCDF
/// importers (GEBCO and HYCOM) over a 1 km workspace at the fixtures' origin. Every
/// outcome is a value; the target checks that none is a panic.
#[doc(hidden)]
pub fn fuzz_netcdf_bytes(
    bytes: &[u8],
) -> (
    Result<SeafloorGrid, ImportError>,
    Result<CurrentGrid, ImportError>,
) {
    let path = Path::new("<fuzz input>");
    let origin = Origin {
        lat: 36.85,
        lon: -75.98,
    };
    let (x_m, y_m) = ([0.0, 1000.0], [0.0, 1000.0]);
    let src = match nc::NcSource::from_bytes(path, bytes.to_vec()) {
        Ok(s) => s,
        Err(e) => return (Err(e.clone()), Err(e)),
    };
    let floor =
        gebco::gebco_from(&src).and_then(|r| r.resample_depth(path, &origin, x_m, y_m, None));
    let currents = hycom::hycom_from(&src, &origin, Some("2026-12-14T06:00:00Z"), x_m, y_m);
    (floor, currents)
}

/// The file-based `[world.seafloor]` of a mission, imported over its workspace; `None`
/// for the generated kinds. `base_dir` is the mission file's folder (file paths are
/// relative to it). The world builder's one line:
/// `if let Some(g) = import::seafloor_from_spec(w, base_dir)? { .. g.parts() .. }`.
pub fn seafloor_from_spec(
    w: &WorldSpec,
    base_dir: &Path,
) -> Result<Option<SeafloorGrid>, ImportError> {
    let Some((kind, file, _uncertainty)) = BathymetryKind::of_spec(&w.seafloor) else {
        return Ok(None);
    };
    let path = base_dir.join(file);
    let origin = needs_origin(w, &path, "world.seafloor")?;
    load_bathymetry(kind, &path, origin, w.x, w.y, None).map(Some)
}

/// `[world.currents] kind = "hycom"` of a mission, imported over its workspace through
/// its origin and `start_time`; `None` for the other kinds.
pub fn currents_from_spec(
    w: &WorldSpec,
    base_dir: &Path,
) -> Result<Option<CurrentGrid>, ImportError> {
    let CurrentsSpec::Hycom { file } = &w.currents else {
        return Ok(None);
    };
    let path = base_dir.join(file);
    let origin = needs_origin(w, &path, "world.currents")?;
    load_hycom(&path, origin, w.start_time.as_deref(), w.x, w.y).map(Some)
}

fn needs_origin<'w>(w: &'w WorldSpec, path: &Path, table: &str) -> Result<&'w Origin, ImportError> {
    w.origin.as_ref().ok_or_else(|| {
        ImportError::new(
            path,
            "world.origin",
            format!(
                "expected `origin = {{ lat = .., lon = .. }}` in [world]: {table} is geographic \
                 data and needs it to place the workspace"
            ),
        )
    })
}

/// A 1-D geographic coordinate axis (cell centres), strictly monotonic.
#[derive(Debug, Clone)]
pub(crate) struct Axis {
    pub values: Vec<f64>,
}

impl Axis {
    /// Checks finiteness and strict monotonicity.
    pub fn new(path: &Path, what: &str, values: Vec<f64>) -> Result<Axis, ImportError> {
        if values.is_empty() {
            return Err(ImportError::new(
                path,
                what,
                "expected at least one value, found none",
            ));
        }
        if let Some(i) = values.iter().position(|v| !v.is_finite()) {
            return Err(ImportError::new(
                path,
                what,
                format!(
                    "expected finite coordinates, found {} at index {i}",
                    values[i]
                ),
            ));
        }
        if values.len() > 1 {
            let up = values[1] > values[0];
            for (i, w) in values.windows(2).enumerate() {
                if (up && w[1] <= w[0]) || (!up && w[1] >= w[0]) {
                    return Err(ImportError::new(
                        path,
                        what,
                        format!(
                            "expected strictly monotonic coordinates, found {} then {} at index {}",
                            w[0],
                            w[1],
                            i + 1
                        ),
                    ));
                }
            }
        }
        Ok(Axis { values })
    }

    /// Mean spacing (absolute), or 0 for a single value.
    pub fn spacing(&self) -> f64 {
        let n = self.values.len();
        if n < 2 {
            return 0.0;
        }
        (self.values[n - 1] - self.values[0]).abs() / (n - 1) as f64
    }

    pub fn range(&self) -> (f64, f64) {
        let (a, b) = (self.values[0], self.values[self.values.len() - 1]);
        (a.min(b), a.max(b))
    }

    /// Interpolation indices and weight for `v`: samples `i0`, `i1` with weight `w`
    /// on `i1`. Values up to half a cell beyond the ends clamp to the end (data are
    /// cell centres); further out is `None`.
    pub fn locate(&self, v: f64) -> Option<(usize, usize, f64)> {
        let n = self.values.len();
        if n == 1 {
            return Some((0, 0, 0.0));
        }
        let (lo, hi) = self.range();
        let half = 0.5 * self.spacing() + 1e-9;
        if v < lo - half || v > hi + half {
            return None;
        }
        let up = self.values[1] > self.values[0];
        // First index whose coordinate is past v in the axis direction.
        let k = self
            .values
            .partition_point(|&c| if up { c <= v } else { c >= v });
        if k == 0 {
            return Some((0, 0, 0.0));
        }
        if k >= n {
            return Some((n - 1, n - 1, 0.0));
        }
        let (a, b) = (self.values[k - 1], self.values[k]);
        Some((k - 1, k, (v - a) / (b - a)))
    }
}

pub(crate) use crate::geo::unwrap_lon;

/// Regular local grid points over `[a, b]` with spacing near `step`, at least 2 and at
/// most [`MAX_GRID_POINTS`].
pub(crate) fn grid_axis(a: f64, b: f64, step: f64) -> (usize, f64) {
    let extent = b - a;
    let n = if step > 0.0 && step.is_finite() {
        ((extent / step).ceil() as usize).saturating_add(1)
    } else {
        2
    };
    let n = n.clamp(2, MAX_GRID_POINTS);
    (n, extent / (n - 1) as f64)
}

pub(crate) fn check_workspace(
    path: &Path,
    x_m: [f64; 2],
    y_m: [f64; 2],
) -> Result<(), ImportError> {
    for (name, r) in [("x", x_m), ("y", y_m)] {
        if !(r[0].is_finite() && r[1].is_finite() && r[1] > r[0]) {
            return Err(ImportError::new(
                path,
                "",
                format!(
                    "workspace {name} = [{}, {}]: expected finite min < max",
                    r[0], r[1]
                ),
            ));
        }
    }
    Ok(())
}

/// A geographic raster: `values[j * lon.len() + i]` at (`lat[j]`, `lon[i]`), NaN where
/// the source has no data; longitudes already unwrapped next to the origin by
/// [`GeoRaster::resample_depth`].
#[derive(Debug, Clone)]
pub(crate) struct GeoRaster {
    pub lat: Axis,
    pub lon: Axis,
    /// Elevation, m, positive up.
    pub values: Vec<f64>,
    /// What the values are, for messages ("variable `elevation`").
    pub what: String,
}

impl GeoRaster {
    /// Bilinear sample; NaN corners are left out and the rest re-weighted; `None` when
    /// outside the raster, `Some(NaN)` when every corner is NaN.
    pub fn sample(&self, lat: f64, lon: f64) -> Option<f64> {
        let (j0, j1, wy) = self.lat.locate(lat)?;
        let (i0, i1, wx) = self.lon.locate(lon)?;
        let nx = self.lon.values.len();
        let corners = [
            (j0 * nx + i0, (1.0 - wx) * (1.0 - wy)),
            (j0 * nx + i1, wx * (1.0 - wy)),
            (j1 * nx + i0, (1.0 - wx) * wy),
            (j1 * nx + i1, wx * wy),
        ];
        let (mut sum, mut wsum, mut plain, mut count) = (0.0, 0.0, 0.0, 0usize);
        for (idx, w) in corners {
            let v = self.values.get(idx).copied().unwrap_or(f64::NAN);
            if v.is_finite() {
                sum += w * v;
                wsum += w;
                plain += v;
                count += 1;
            }
        }
        // On a no-data sample itself, the stencil's other (zero-weight) corners stand in.
        Some(if wsum > 1e-9 {
            sum / wsum
        } else if count > 0 {
            plain / count as f64
        } else {
            f64::NAN
        })
    }

    /// Seafloor depth (−elevation) on a regular local grid over the workspace.
    pub fn resample_depth(
        mut self,
        path: &Path,
        origin: &Origin,
        x_m: [f64; 2],
        y_m: [f64; 2],
        resolution_m: Option<f64>,
    ) -> Result<SeafloorGrid, ImportError> {
        check_workspace(path, x_m, y_m)?;
        if let Some(r) = resolution_m
            && !(r.is_finite() && r > 0.0)
        {
            return Err(ImportError::new(
                path,
                "resolution",
                format!("expected a positive grid spacing in metres, found {r}"),
            ));
        }
        let lon_vals: Vec<f64> = self
            .lon
            .values
            .iter()
            .map(|&l| unwrap_lon(l, origin.lon))
            .collect();
        self.lon = Axis::new(path, "longitudes", lon_vals)?;
        let frame = LocalFrame::new(origin);
        let step =
            resolution_m.unwrap_or_else(|| 0.5 * source_spacing_m(&self.lat, &self.lon, origin));
        let (nx, dx) = grid_axis(x_m[0], x_m[1], step);
        let (ny, dy) = grid_axis(y_m[0], y_m[1], step);
        let mut values = Vec::with_capacity(nx * ny);
        let mut warnings = Vec::new();
        let mut land = 0usize;
        for j in 0..ny {
            for i in 0..nx {
                let (x, y) = (x_m[0] + i as f64 * dx, y_m[0] + j as f64 * dy);
                let (lat, lon) = frame.to_geo(x, y);
                let lon = unwrap_lon(lon, origin.lon);
                let Some(elev) = self.sample(lat, lon) else {
                    let (la0, la1) = self.lat.range();
                    let (lo0, lo1) = self.lon.range();
                    return Err(ImportError::new(
                        path,
                        &self.what,
                        format!(
                            "expected the data to cover the workspace: local ({x:.0}, {y:.0}) m is \
                             lat {lat:.5}, lon {lon:.5}, outside the data's lat {la0:.5}..{la1:.5}, \
                             lon {lo0:.5}..{lo1:.5}"
                        ),
                    ));
                };
                if !elev.is_finite() {
                    return Err(ImportError::new(
                        path,
                        &self.what,
                        format!(
                            "expected data over the workspace: only no-data cells around local \
                             ({x:.0}, {y:.0}) m (lat {lat:.5}, lon {lon:.5})"
                        ),
                    ));
                }
                if elev >= 0.0 {
                    land += 1;
                }
                values.push(-elev as f32);
            }
        }
        if land > 0 {
            warnings.push(format!(
                "{}: {land} of {} grid points are at or above sea level (land)",
                path.display(),
                nx * ny
            ));
        }
        Ok(SeafloorGrid {
            grid: GridData {
                nx: nx as u16,
                ny: ny as u16,
                x0_m: x_m[0] as f32,
                y0_m: y_m[0] as f32,
                dx_m: dx as f32,
                dy_m: dy as f32,
                values,
            },
            warnings,
        })
    }
}

/// The source cell size in metres at the origin (the finer of the two axes).
pub(crate) fn source_spacing_m(lat: &Axis, lon: &Axis, origin: &Origin) -> f64 {
    const M_PER_DEG: f64 = 111_320.0;
    let dy = lat.spacing() * M_PER_DEG;
    let dx = lon.spacing() * M_PER_DEG * origin.lat.to_radians().cos();
    match (dx > 0.0, dy > 0.0) {
        (true, true) => dx.min(dy),
        (true, false) => dx,
        (false, true) => dy,
        (false, false) => 0.0,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn axis_locates_both_directions_and_clamps_half_a_cell() {
        let p = Path::new("t");
        let up = Axis::new(p, "lat", vec![0.0, 1.0, 2.0]).unwrap();
        assert_eq!(up.locate(0.25), Some((0, 1, 0.25)));
        assert_eq!(up.locate(2.4), Some((2, 2, 0.0)));
        assert_eq!(up.locate(-0.4), Some((0, 0, 0.0)));
        assert_eq!(up.locate(2.6), None);
        let down = Axis::new(p, "lat", vec![2.0, 1.0, 0.0]).unwrap();
        let (i0, i1, w) = down.locate(0.25).unwrap();
        assert_eq!((i0, i1), (1, 2));
        assert!((w - 0.75).abs() < 1e-12);
        assert!(Axis::new(p, "lat", vec![0.0, 0.0]).is_err());
        assert!(Axis::new(p, "lat", vec![]).is_err());
    }

    #[test]
    fn grid_axis_bounds_counts() {
        assert_eq!(grid_axis(0.0, 1000.0, 100.0), (11, 100.0));
        assert_eq!(grid_axis(0.0, 1000.0, 5000.0).0, 2);
        assert_eq!(grid_axis(0.0, 1e6, 1.0).0, MAX_GRID_POINTS);
        assert_eq!(grid_axis(0.0, 10.0, 0.0).0, 2);
    }

    #[test]
    fn unwrap_handles_0_360() {
        assert!((unwrap_lon(284.02, -75.98) - (-75.98)).abs() < 1e-9);
        assert!((unwrap_lon(-179.5, 179.5) - 180.5).abs() < 1e-9);
    }
}
