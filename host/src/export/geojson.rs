//! GeoJSON (RFC 7946): a FeatureCollection with the path as a LineString of
//! [lon, lat] positions (no third element: RFC 7946 altitude is height above the
//! ellipsoid, so depth and time go in the properties, one entry per position), the
//! waypoints as Points and the areas as Polygons (exterior rings counterclockwise).

use serde_json::{Value, json};

use super::{PlanFile, deg8, legs};
use crate::geo::LocalFrame;

pub fn to_geojson(plan: &PlanFile, frame: &LocalFrame) -> String {
    let pos = |x: f64, y: f64| {
        let (lat, lon) = frame.to_geo(x, y);
        json!([deg8(lon), deg8(lat)])
    };
    let mut features = vec![json!({
        "type": "Feature",
        "geometry": {
            "type": "LineString",
            "coordinates": plan.states.iter().map(|s| pos(s.x, s.y)).collect::<Vec<_>>(),
        },
        "properties": {
            "kind": "path",
            "mission": plan.mission,
            "status": plan.status,
            "t_s": plan.states.iter().map(|s| s.t).collect::<Vec<_>>(),
            "depth_m": plan.states.iter().map(|s| s.depth).collect::<Vec<_>>(),
            "speed_mps": plan.states.iter().map(|s| s.speed).collect::<Vec<_>>(),
            "heading_deg": plan.states.iter().map(|s| s.heading).collect::<Vec<_>>(),
        },
    })];
    let all = legs(plan);
    for (i, leg) in all.iter().enumerate() {
        let mut props = json!({ "kind": "waypoint", "index": i + 1, "depth_m": leg.depth, "speed_mps": leg.speed });
        let hold = plan
            .hold_s(&all, i)
            .max(all.get(i).map_or(0.0, |l| l.hold_s));
        if hold > 0.0 {
            // The first waypoint of a surfacing's stay (held for the GPS fix), or a
            // dwell's station (held, loitering, for the dwell time).
            props["hold_s"] = json!(hold);
        }
        if leg.loiter_radius_m > 0.0 {
            props["kind"] = json!("loiter");
            props["loiter_radius_m"] = json!(leg.loiter_radius_m);
        }
        features.push(json!({
            "type": "Feature",
            "geometry": { "type": "Point", "coordinates": pos(leg.x, leg.y) },
            "properties": props,
        }));
    }
    for a in &plan.areas {
        if let Some(s) = &a.survey {
            // The survey's lanes, as one MultiLineString.
            let lines: Vec<Vec<Value>> = s
                .lanes
                .iter()
                .map(|l| l.iter().map(|p| pos(p[0], p[1])).collect())
                .collect();
            features.push(json!({
                "type": "Feature",
                "geometry": { "type": "MultiLineString", "coordinates": lines },
                "properties": {
                    "kind": "survey_lanes",
                    "name": a.name,
                    "spacing_m": s.spacing_m,
                    "heading_deg": s.heading_deg,
                },
            }));
        }
        let (x0, y0, x1, y1) = (a.min[0], a.min[1], a.max[0], a.max[1]);
        let mut outline: Vec<(f64, f64)> = match &a.polygon {
            Some(p) => p.iter().map(|v| (v[0], v[1])).collect(),
            None => vec![(x0, y0), (x1, y0), (x1, y1), (x0, y1)],
        };
        // RFC 7946: exterior rings counterclockwise, closed.
        let area2: f64 = outline
            .iter()
            .zip(outline.iter().cycle().skip(1))
            .map(|(a, b)| a.0 * b.1 - b.0 * a.1)
            .sum();
        if area2 < 0.0 {
            outline.reverse();
        }
        if let Some(&first) = outline.first() {
            outline.push(first);
        }
        let ring: Vec<Value> = outline.iter().map(|&(x, y)| pos(x, y)).collect();
        features.push(json!({
            "type": "Feature",
            "geometry": { "type": "Polygon", "coordinates": [ring] },
            "properties": { "kind": "area", "name": a.name, "depth_m": [a.min[2], a.max[2]] },
        }));
    }
    let doc = json!({ "type": "FeatureCollection", "features": features });
    let mut out = serde_json::to_string_pretty(&doc).unwrap_or_default();
    out.push('\n');
    out
}
