//! GEBCO bathymetry as NetCDF: `elevation` (m, negative below sea level) over 1-D
//! `lat`, `lon` (cell centres, degrees; longitudes in -180..180 or 0..360).

use std::path::Path;

use super::{Axis, GeoRaster, ImportError, SeafloorGrid, nc};
use crate::mission::Origin;

pub(crate) fn read_gebco(path: &Path) -> Result<GeoRaster, ImportError> {
    let file = nc::open(path)?;
    let lat = Axis::new(path, "variable `lat`", nc::coordinate(path, &file, "lat")?)?;
    let lon = Axis::new(path, "variable `lon`", nc::coordinate(path, &file, "lon")?)?;
    let var = nc::variable(path, &file, "elevation")?;
    nc::expect_dims(path, &var, &["lat", "lon"])?;
    let raw = nc::values_f64(path, &var)?;
    let values = nc::unpack(path, &var, raw)?;
    Ok(GeoRaster {
        lat,
        lon,
        values,
        what: "variable `elevation`".into(),
    })
}

/// Seafloor depth (= −elevation) from a GEBCO NetCDF over the workspace; see
/// [`super::load_bathymetry`].
pub fn load_gebco(
    path: &Path,
    origin: &Origin,
    x_m: [f64; 2],
    y_m: [f64; 2],
    resolution_m: Option<f64>,
) -> Result<SeafloorGrid, ImportError> {
    read_gebco(path)?.resample_depth(path, origin, x_m, y_m, resolution_m)
}
