//! Areas from the chart: boxes given in latitude/longitude, or the polygons of a
//! GeoJSON file, mapped into the local frame as polygons over a depth range (or, where
//! the core cannot hold the outline, its bounding box, with a warning).

use std::path::Path;

use serde_json::Value;

use super::{ImportError, unwrap_lon};
use crate::geo::LocalFrame;
use crate::geo::Origin;

/// Largest GeoJSON area file read, bytes.
const MAX_GEOJSON_BYTES: u64 = 16 << 20;

/// One area read from a GeoJSON file.
#[derive(Debug, Clone, PartialEq)]
pub struct GeoJsonArea {
    pub name: String,
    /// Local bounding box, [x, y, depth] m.
    pub min: [f64; 3],
    pub max: [f64; 3],
    /// The outer ring in the local frame, [x, y] m, without the closing vertex; `None`
    /// when the area is taken as its bounding box.
    pub polygon: Option<Vec<[f64; 2]>>,
    /// What was approximated.
    pub warnings: Vec<String>,
}

/// The Polygon / MultiPolygon features of a GeoJSON file (a FeatureCollection, one
/// Feature or one geometry) as local areas, named by their `name` property, with the
/// depth range of a `depth` = [min, max] property or else `default_depth`. A Polygon
/// is its outer ring (holes are dropped, with a warning); a MultiPolygon, or a ring
/// that is not simple or has more vertices than the core's capacity, is the bounding
/// box of its outline, with a warning saying why.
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
        let holes = match (gtype, geom.get("coordinates").and_then(Value::as_array)) {
            (Some("Polygon"), Some(rings)) => rings.len().saturating_sub(1),
            _ => 0,
        };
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
        let n_rings = rings.len();
        let mut outline: Vec<[f64; 2]> = Vec::new();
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
                outline.push([x, y]);
            }
        }
        if vertices < 3 {
            return Err(ImportError::new(
                path,
                format!("{at}.geometry.coordinates"),
                format!("expected a polygon of at least 3 positions, found {vertices}"),
            ));
        }
        if outline.len() > 1 && outline.first() == outline.last() {
            outline.pop();
        }
        let mut warnings = Vec::new();
        let as_box = |why: String| {
            format!(
                "{}: area `{name}`: {why}; taken as its bounding box x {:.0}..{:.0} m, \
                 y {:.0}..{:.0} m",
                path.display(),
                min[0],
                max[0],
                min[1],
                max[1]
            )
        };
        let polygon = if n_rings > 1 {
            warnings.push(as_box(format!("a MultiPolygon of {n_rings} parts")));
            None
        } else {
            let xy: Vec<[f32; 2]> = outline.iter().map(|p| [p[0] as f32, p[1] as f32]).collect();
            match auvplan_core::world::Polygon::new(&xy) {
                Ok(_) => Some(outline),
                Err(e) => {
                    warnings.push(as_box(format!("the outline ({e})")));
                    None
                }
            }
        };
        if polygon.is_some() && holes > 0 {
            warnings.push(format!(
                "{}: area `{name}`: {holes} hole(s) dropped; the area is its outer ring",
                path.display()
            ));
        }
        out.push(GeoJsonArea {
            name,
            min: [min[0], min[1], depth[0]],
            max: [max[0], max[1], depth[1]],
            polygon,
            warnings,
        });
    }
    Ok(out)
}
