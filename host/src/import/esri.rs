//! Esri ASCII grids in degrees: a header (`ncols`, `nrows`, `xllcorner`|`xllcenter`,
//! `yllcorner`|`yllcenter`, `cellsize`, optional `NODATA_value`), then `nrows` rows of
//! elevations from north to south.

use std::path::Path;

use super::{Axis, GeoRaster, ImportError, SeafloorGrid};
use crate::geo::Origin;

pub(crate) fn read_esri_ascii(path: &Path) -> Result<GeoRaster, ImportError> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| ImportError::new(path, "", format!("cannot read: {e}")))?;
    parse_esri_ascii(path, &text)
}

pub(crate) fn parse_esri_ascii(path: &Path, text: &str) -> Result<GeoRaster, ImportError> {
    let mut lines = text.lines().enumerate().peekable();
    let (mut ncols, mut nrows, mut cellsize, mut nodata) = (None, None, None, None);
    let (mut xll, mut yll) = (None, None);
    while let Some(&(ln, line)) = lines.peek() {
        let mut parts = line.split_whitespace();
        let Some(key) = parts.next() else {
            lines.next();
            continue;
        };
        if !key.chars().next().is_some_and(char::is_alphabetic) {
            break;
        }
        let what = format!("line {} header `{key}`", ln + 1);
        let value: f64 = parts
            .next()
            .and_then(|v| v.parse().ok())
            .ok_or_else(|| ImportError::new(path, &what, "expected a number after the key"))?;
        match key.to_ascii_lowercase().as_str() {
            "ncols" => ncols = Some(value),
            "nrows" => nrows = Some(value),
            "xllcorner" => xll = Some((value, false)),
            "xllcenter" => xll = Some((value, true)),
            "yllcorner" => yll = Some((value, false)),
            "yllcenter" => yll = Some((value, true)),
            "cellsize" => cellsize = Some(value),
            "nodata_value" => nodata = Some(value),
            _ => {
                return Err(ImportError::new(
                    path,
                    &what,
                    "expected one of ncols, nrows, xllcorner, xllcenter, yllcorner, yllcenter, \
                     cellsize, NODATA_value",
                ));
            }
        }
        lines.next();
    }
    let need = |v: Option<f64>, key: &str| {
        v.ok_or_else(|| {
            ImportError::new(
                path,
                format!("header `{key}`"),
                "expected in the header, missing",
            )
        })
    };
    let count = |v: f64, key: &str| {
        if v >= 1.0 && v.fract() == 0.0 && v <= 1e6 {
            Ok(v as usize)
        } else {
            Err(ImportError::new(
                path,
                format!("header `{key}`"),
                format!("expected a positive whole number, found {v}"),
            ))
        }
    };
    let ncols = count(need(ncols, "ncols")?, "ncols")?;
    let nrows = count(need(nrows, "nrows")?, "nrows")?;
    let cs = need(cellsize, "cellsize")?;
    if !(cs.is_finite() && cs > 0.0) {
        return Err(ImportError::new(
            path,
            "header `cellsize`",
            format!("expected a positive size in degrees, found {cs}"),
        ));
    }
    let (x0, xc) = xll.ok_or_else(|| {
        ImportError::new(
            path,
            "header `xllcorner`",
            "expected in the header, missing",
        )
    })?;
    let (y0, yc) = yll.ok_or_else(|| {
        ImportError::new(
            path,
            "header `yllcorner`",
            "expected in the header, missing",
        )
    })?;
    let lon0 = if xc { x0 } else { x0 + 0.5 * cs };
    let lat_south = if yc { y0 } else { y0 + 0.5 * cs };
    if !(-90.0..=90.0).contains(&lat_south)
        || !(-90.0..=90.0).contains(&(lat_south + (nrows - 1) as f64 * cs))
    {
        return Err(ImportError::new(
            path,
            "header `yllcorner`",
            "expected latitudes in degrees (-90..90): the grid must be in longitude/latitude",
        ));
    }
    let mut values = Vec::with_capacity(ncols * nrows);
    for (ln, line) in lines {
        for tok in line.split_whitespace() {
            let v: f64 = tok.parse().map_err(|_| {
                ImportError::new(
                    path,
                    format!("line {}", ln + 1),
                    format!("expected a number, found `{tok}`"),
                )
            })?;
            values.push(if Some(v) == nodata || !v.is_finite() {
                f64::NAN
            } else {
                v
            });
        }
    }
    if values.len() != ncols * nrows {
        return Err(ImportError::new(
            path,
            "data",
            format!(
                "expected nrows × ncols = {nrows} × {ncols} = {} values, found {}",
                ncols * nrows,
                values.len()
            ),
        ));
    }
    // Rows run north to south; the lat axis follows them (descending).
    let lat = (0..nrows)
        .map(|j| lat_south + (nrows - 1 - j) as f64 * cs)
        .collect();
    let lon = (0..ncols).map(|i| lon0 + i as f64 * cs).collect();
    Ok(GeoRaster {
        lat: Axis::new(path, "header `yllcorner`", lat)?,
        lon: Axis::new(path, "header `xllcorner`", lon)?,
        values,
        what: "elevation grid".into(),
    })
}

/// Seafloor depth (= −elevation) from an Esri ASCII grid over the workspace; see
/// [`super::load_bathymetry`].
pub fn load_esri_ascii(
    path: &Path,
    origin: &Origin,
    x_m: [f64; 2],
    y_m: [f64; 2],
    resolution_m: Option<f64>,
) -> Result<SeafloorGrid, ImportError> {
    read_esri_ascii(path)?.resample_depth(path, origin, x_m, y_m, resolution_m)
}

#[cfg(test)]
mod tests {
    use super::*;

    proptest::proptest! {
        #[test]
        fn any_text_is_an_error_or_a_grid(text in "(ncols|nrows|xllcorner|yllcenter|cellsize|NODATA_value|-?[0-9.]{1,6}| |\n){0,40}") {
            match parse_esri_ascii(Path::new("t.asc"), &text) {
                // An error names the file.
                Err(e) => proptest::prop_assert!(e.to_string().starts_with("t.asc"), "{e}"),
                // A grid has one value per (lat, lon) node over strictly increasing axes.
                Ok(g) => {
                    let (ny, nx) = (g.lat.values.len(), g.lon.values.len());
                    proptest::prop_assert!(nx >= 1 && ny >= 1);
                    proptest::prop_assert_eq!(g.values.len(), nx * ny);
                    for axis in [&g.lat.values, &g.lon.values] {
                        proptest::prop_assert!(axis.windows(2).all(|w| w[0] < w[1]));
                    }
                }
            }
        }

        /// Well-formed headers with a random grid: always a grid of that shape.
        #[test]
        fn well_formed_text_is_a_grid_of_its_shape(
            nx in 1usize..6, ny in 1usize..6, vals in proptest::collection::vec(-500.0f64..0.0, 36)
        ) {
            let mut text = format!(
                "ncols {nx}\nnrows {ny}\nxllcorner -76.0\nyllcorner 36.8\ncellsize 0.01\nNODATA_value -9999\n"
            );
            for j in 0..ny {
                let row: Vec<String> = (0..nx).map(|i| format!("{:.2}", vals[j * nx + i])).collect();
                text.push_str(&row.join(" "));
                text.push('\n');
            }
            let g = parse_esri_ascii(Path::new("t.asc"), &text).unwrap();
            proptest::prop_assert_eq!((g.lat.values.len(), g.lon.values.len()), (ny, nx));
            proptest::prop_assert_eq!(g.values.len(), nx * ny);
        }
    }
}
