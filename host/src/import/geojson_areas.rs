//! Areas from the chart: boxes given in latitude/longitude, or the polygons of a
//! GeoJSON file, mapped into the local frame as (x, y, depth) boxes.

use std::path::Path;

use serde_json::Value;

use super::{ImportError, unwrap_lon};
use crate::geo::LocalFrame;
use crate::geo::Origin;

/// Largest GeoJSON area file read, bytes.
const MAX_GEOJSON_BYTES: u64 = 16 << 20;

/// One area read from a GeoJSON file: its name, local box and what was approximated.
pub type GeoJsonArea = (String, [f64; 3], [f64; 3], Vec<String>);

/// The Polygon / MultiPolygon features of a GeoJSON file (a FeatureCollection, one
/// Feature or one geometry) as local boxes: each polygon's bounding box (said in a
/// warning), named by its `name` property, its depth range from a `depth` = [min, max]
/// property or else `default_depth`.
pub fn areas_from_geojson(
    path: &Path,
    origin: &Origin,
    default_depth: [f64; 2],
) -> Result<Vec<GeoJsonArea>, ImportError> {
    let meta = std::fs::metadata(path)
        .map_err(|e| ImportError::new(path, "", format!("cannot read: {e}")))?;
    // A chart of areas is small; refusing devices and huge files keeps a typo
    // (`/dev/zero`, a bathymetry grid) from exhausting memory.
    if !meta.is_file() || meta.len() > MAX_GEOJSON_BYTES {
        return Err(ImportError::new(
            path,
            "",
            format!(
                "expected a GeoJSON file of at most {MAX_GEOJSON_BYTES} bytes, found {}",
                if meta.is_file() {
                    format!("{} bytes", meta.len())
                } else {
                    "something that is not a regular file".to_string()
                }
            ),
        ));
    }
    let text = std::fs::read_to_string(path)
        .map_err(|e| ImportError::new(path, "", format!("cannot read: {e}")))?;
    let doc: Value = serde_json::from_str(&text).map_err(|e| {
        ImportError::new(
            path,
            format!("line {} column {}", e.line(), e.column()),
            format!("expected JSON: {e}"),
        )
    })?;
    let features: Vec<(String, &Value)> = match doc.get("type").and_then(Value::as_str) {
        Some("FeatureCollection") => doc
            .get("features")
            .and_then(Value::as_array)
            .ok_or_else(|| ImportError::new(path, "features", "expected an array of features"))?
            .iter()
            .enumerate()
            .map(|(i, f)| (format!("features[{i}]"), f))
            .collect(),
        Some("Feature") => vec![("feature".to_string(), &doc)],
        Some("Polygon" | "MultiPolygon") => vec![("geometry".to_string(), &doc)],
        other => {
            return Err(ImportError::new(
                path,
                "type",
                format!(
                    "expected FeatureCollection, Feature, Polygon or MultiPolygon, found {other:?}"
                ),
            ));
        }
    };
    let frame = LocalFrame::new(origin);
    let mut out = Vec::new();
    for (at, f) in features {
        let geom = if f.get("type").and_then(Value::as_str) == Some("Feature") {
            f.get("geometry").ok_or_else(|| {
                ImportError::new(path, format!("{at}.geometry"), "expected a geometry")
            })?
        } else {
            f
        };
        let props = f.get("properties");
        let name = props
            .and_then(|p| p.get("name"))
            .and_then(Value::as_str)
            .map(str::to_string)
            .ok_or_else(|| {
                ImportError::new(
                    path,
                    format!("{at}.properties.name"),
                    "expected a string naming the area",
                )
            })?;
        let depth = match props.and_then(|p| p.get("depth")) {
            None => default_depth,
            Some(d) => match d
                .as_array()
                .map(|a| a.iter().map(Value::as_f64).collect::<Vec<_>>())
            {
                Some(v) if v.len() == 2 && v.iter().all(Option::is_some) => {
                    [v[0].unwrap_or(0.0), v[1].unwrap_or(0.0)]
                }
                _ => {
                    return Err(ImportError::new(
                        path,
                        format!("{at}.properties.depth"),
                        "expected [min, max] in metres",
                    ));
                }
            },
        };
        if !(depth[0].is_finite() && depth[1].is_finite() && depth[0] <= depth[1]) {
            return Err(ImportError::new(
                path,
                format!("{at}.properties.depth"),
                "expected [min, max] with min <= max",
            ));
        }
        let gtype = geom.get("type").and_then(Value::as_str);
        let coords = geom.get("coordinates");
        let rings: Vec<&Value> = match (gtype, coords.and_then(Value::as_array)) {
            (Some("Polygon"), Some(rings)) => rings.iter().take(1).collect(),
            (Some("MultiPolygon"), Some(polys)) => polys
                .iter()
                .filter_map(|p| p.as_array().and_then(|r| r.first()))
                .collect(),
            _ => {
                return Err(ImportError::new(
                    path,
                    format!("{at}.geometry"),
                    format!("expected a Polygon or MultiPolygon with coordinates, found {gtype:?}"),
                ));
            }
        };
        let (mut min, mut max) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        let mut vertices = 0usize;
        for ring in rings {
            let pts = ring.as_array().ok_or_else(|| {
                ImportError::new(
                    path,
                    format!("{at}.geometry.coordinates"),
                    "expected rings of [lon, lat] positions",
                )
            })?;
            for (k, p) in pts.iter().enumerate() {
                let pos = p
                    .as_array()
                    .map(|a| a.iter().filter_map(Value::as_f64).collect::<Vec<_>>());
                let Some([lon, lat, ..]) = pos.as_deref() else {
                    return Err(ImportError::new(
                        path,
                        format!("{at}.geometry.coordinates[{k}]"),
                        "expected a [lon, lat] position",
                    ));
                };
                if !(-90.0..=90.0).contains(lat) || !lon.is_finite() {
                    return Err(ImportError::new(
                        path,
                        format!("{at}.geometry.coordinates[{k}]"),
                        format!("expected [lon, lat] in degrees, found [{lon}, {lat}]"),
                    ));
                }
                let (x, y) = frame.to_local(*lat, unwrap_lon(*lon, origin.lon));
                min = [min[0].min(x), min[1].min(y)];
                max = [max[0].max(x), max[1].max(y)];
                vertices += 1;
            }
        }
        if vertices < 3 {
            return Err(ImportError::new(
                path,
                format!("{at}.geometry.coordinates"),
                format!("expected a polygon of at least 3 positions, found {vertices}"),
            ));
        }
        let warnings = vec![format!(
            "{}: area `{name}`: polygon of {vertices} positions taken as its bounding box \
             x {:.0}..{:.0} m, y {:.0}..{:.0} m",
            path.display(),
            min[0],
            max[0],
            min[1],
            max[1]
        )];
        out.push((
            name,
            [min[0], min[1], depth[0]],
            [max[0], max[1], depth[1]],
            warnings,
        ));
    }
    Ok(out)
}
