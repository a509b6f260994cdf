//! GEBCO bathymetry as NetCDF: `elevation` (m, negative below sea level) over 1-D
//! `lat`, `lon` (cell centres, degrees; longitudes in -180..180 or 0..360).

use std::path::Path;

use super::{Axis, GeoRaster, ImportError, SeafloorGrid, nc};
use crate::geo::Origin;

pub(crate) fn read_gebco(path: &Path) -> Result<GeoRaster, ImportError> {
    gebco_from(&nc::open(path)?)
}

pub(crate) fn gebco_from(file: &nc::NcSource) -> Result<GeoRaster, ImportError> {
    let path = file.path();
    let lat = Axis::new(path, "variable `lat`", file.coordinate("lat")?)?;
    let lon = Axis::new(path, "variable `lon`", file.coordinate("lon")?)?;
    let var = file.variable("elevation")?;
    file.expect_dims(var, &["lat", "lon"])?;
    let raw = file.values_f64(var)?;
    let values = file.unpack(var, raw)?;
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
