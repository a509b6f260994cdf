//! GeoTIFF bathymetry, georeferenced by ModelTiepoint + ModelPixelScale in EPSG:4326
//! (longitude/latitude degrees): one band of elevations (m, negative below sea level),
//! GDAL_NODATA honoured. Decoded with the `tiff` crate.

use std::fs::File;
use std::io::BufReader;
use std::path::Path;

use tiff::decoder::{Decoder, DecodingResult};
use tiff::tags::Tag;

use super::{Axis, GeoRaster, ImportError, SeafloorGrid};
use crate::geo::Origin;

const GT_MODEL_TYPE: u16 = 1024;
const GT_RASTER_TYPE: u16 = 1025;
const GEOGRAPHIC_TYPE: u16 = 2048;
const PROJECTED_CS_TYPE: u16 = 3072;
const MODEL_TYPE_GEOGRAPHIC: u16 = 2;
const RASTER_PIXEL_IS_POINT: u16 = 2;
const EPSG_WGS84: u16 = 4326;

pub(crate) fn read_geotiff(path: &Path) -> Result<GeoRaster, ImportError> {
    let file =
        File::open(path).map_err(|e| ImportError::new(path, "", format!("cannot read: {e}")))?;
    let tiff_err = |what: &str, e: tiff::TiffError| {
        ImportError::new(path, what, format!("expected a readable TIFF: {e}"))
    };
    let mut dec = Decoder::new(BufReader::new(file)).map_err(|e| tiff_err("", e))?;
    let (w, h) = dec.dimensions().map_err(|e| tiff_err("", e))?;
    let (w, h) = (w as usize, h as usize);

    let f64_tag = |dec: &mut Decoder<BufReader<File>>,
                   tag: Tag,
                   name: &str,
                   n: usize|
     -> Result<Vec<f64>, ImportError> {
        let v = dec
            .find_tag(tag)
            .map_err(|e| tiff_err(name, e))?
            .ok_or_else(|| {
                ImportError::new(
                    path,
                    format!("tag {name}"),
                    "expected in the file (georeferencing), missing",
                )
            })?
            .into_f64_vec()
            .map_err(|e| {
                ImportError::new(
                    path,
                    format!("tag {name}"),
                    format!("expected doubles: {e}"),
                )
            })?;
        if v.len() < n || v.iter().any(|x| !x.is_finite()) {
            return Err(ImportError::new(
                path,
                format!("tag {name}"),
                format!("expected {n} finite doubles, found {v:?}"),
            ));
        }
        Ok(v)
    };
    if dec
        .find_tag(Tag::ModelTransformationTag)
        .map_err(|e| tiff_err("", e))?
        .is_some()
    {
        return Err(ImportError::new(
            path,
            "tag ModelTransformation",
            "expected ModelTiepoint + ModelPixelScale georeferencing (no rotation), found a transformation matrix",
        ));
    }
    let tie = f64_tag(&mut dec, Tag::ModelTiepointTag, "ModelTiepoint", 6)?;
    let scale = f64_tag(&mut dec, Tag::ModelPixelScaleTag, "ModelPixelScale", 2)?;
    if scale[0] <= 0.0 || scale[1] <= 0.0 {
        return Err(ImportError::new(
            path,
            "tag ModelPixelScale",
            format!("expected positive pixel sizes, found {:?}", &scale[..2]),
        ));
    }
    let keys = dec
        .find_tag(Tag::GeoKeyDirectoryTag)
        .map_err(|e| tiff_err("GeoKeyDirectory", e))?
        .ok_or_else(|| {
            ImportError::new(
                path,
                "tag GeoKeyDirectory",
                "expected in the file (EPSG:4326), missing",
            )
        })?
        .into_u16_vec()
        .map_err(|e| {
            ImportError::new(path, "tag GeoKeyDirectory", format!("expected shorts: {e}"))
        })?;
    let key = |id: u16| -> Option<u16> {
        keys.get(4..)?
            .chunks_exact(4)
            .find(|k| k[0] == id && k[1] == 0)
            .map(|k| k[3])
    };
    if key(PROJECTED_CS_TYPE).is_some()
        || key(GT_MODEL_TYPE).is_some_and(|m| m != MODEL_TYPE_GEOGRAPHIC)
    {
        return Err(ImportError::new(
            path,
            "tag GeoKeyDirectory",
            "expected a geographic model (EPSG:4326, longitude/latitude), found a projected one",
        ));
    }
    if let Some(code) = key(GEOGRAPHIC_TYPE)
        && code != EPSG_WGS84
    {
        return Err(ImportError::new(
            path,
            "tag GeoKeyDirectory GeographicTypeGeoKey",
            format!("expected EPSG:4326, found EPSG:{code}"),
        ));
    }
    let centre = if key(GT_RASTER_TYPE) == Some(RASTER_PIXEL_IS_POINT) {
        0.0
    } else {
        0.5
    };
    let nodata: Option<f64> = match dec
        .find_tag(Tag::GdalNodata)
        .map_err(|e| tiff_err("GDAL_NODATA", e))?
    {
        Some(v) => {
            let s = v.into_string().map_err(|e| {
                ImportError::new(path, "tag GDAL_NODATA", format!("expected text: {e}"))
            })?;
            let s = s.trim_matches(char::from(0)).trim();
            Some(s.parse().map_err(|_| {
                ImportError::new(
                    path,
                    "tag GDAL_NODATA",
                    format!("expected a number, found \"{s}\""),
                )
            })?)
        }
        None => None,
    };
    let img = dec.read_image().map_err(|e| tiff_err("image", e))?;
    let raw: Vec<f64> = match img {
        DecodingResult::U8(v) => v.into_iter().map(f64::from).collect(),
        DecodingResult::I8(v) => v.into_iter().map(f64::from).collect(),
        DecodingResult::U16(v) => v.into_iter().map(f64::from).collect(),
        DecodingResult::I16(v) => v.into_iter().map(f64::from).collect(),
        DecodingResult::U32(v) => v.into_iter().map(f64::from).collect(),
        DecodingResult::I32(v) => v.into_iter().map(f64::from).collect(),
        DecodingResult::F32(v) => v.into_iter().map(f64::from).collect(),
        DecodingResult::F64(v) => v,
        _ => {
            return Err(ImportError::new(
                path,
                "image",
                "expected 8/16/32-bit integer or 32/64-bit float samples",
            ));
        }
    };
    if raw.len() != w * h {
        return Err(ImportError::new(
            path,
            "image",
            format!(
                "expected one band of {w} × {h} samples, found {} values",
                raw.len()
            ),
        ));
    }
    let values = raw
        .into_iter()
        .map(|v| {
            if Some(v) == nodata || !v.is_finite() {
                f64::NAN
            } else {
                v
            }
        })
        .collect();
    let (ti, tj, tx, ty) = (tie[0], tie[1], tie[3], tie[4]);
    let lon = (0..w)
        .map(|i| tx + (i as f64 + centre - ti) * scale[0])
        .collect();
    let lat = (0..h)
        .map(|j| ty - (j as f64 + centre - tj) * scale[1])
        .collect();
    Ok(GeoRaster {
        lat: Axis::new(path, "tag ModelTiepoint", lat)?,
        lon: Axis::new(path, "tag ModelTiepoint", lon)?,
        values,
        what: "image".into(),
    })
}

/// Seafloor depth (= −elevation) from a GeoTIFF over the workspace; see
/// [`super::load_bathymetry`].
pub fn load_geotiff(
    path: &Path,
    origin: &Origin,
    x_m: [f64; 2],
    y_m: [f64; 2],
    resolution_m: Option<f64>,
) -> Result<SeafloorGrid, ImportError> {
    read_geotiff(path)?.resample_depth(path, origin, x_m, y_m, resolution_m)
}
