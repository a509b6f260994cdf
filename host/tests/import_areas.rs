//! Areas from the chart: lat/lon boxes, and GeoJSON polygons as local polygons (or
//! boxes where the core cannot hold the outline).

use auvplan::geo::LocalFrame;
use auvplan::import::{areas_from_geojson, geo_box_to_local};
use auvplan::mission::Origin;

const O: Origin = Origin {
    lat: 36.85,
    lon: -75.98,
};

#[test]
fn geo_box_covers_its_outline() {
    let (lat, lon) = ([36.86, 36.87], [-75.975, -75.96]);
    let (min, max) = geo_box_to_local(&O, lat, lon, [0.0, 40.0]).unwrap();
    let f = LocalFrame::new(&O);
    for la in [36.86, 36.865, 36.87] {
        for lo in [-75.975, -75.9675, -75.96] {
            let (x, y) = f.to_local(la, lo);
            assert!(
                x >= min[0] - 1e-9
                    && x <= max[0] + 1e-9
                    && y >= min[1] - 1e-9
                    && y <= max[1] + 1e-9
            );
        }
    }
    // Tight: about 0.015° x 0.01° of the globe here.
    assert!((max[0] - min[0] - 1336.0).abs() < 5.0, "{min:?} {max:?}");
    assert!((max[1] - min[1] - 1110.0).abs() < 5.0, "{min:?} {max:?}");
    assert_eq!((min[2], max[2]), (0.0, 40.0));
    // 0..360 longitudes give the same box.
    let (m2, x2) = geo_box_to_local(&O, lat, [284.025, 284.04], [0.0, 40.0]).unwrap();
    assert!((m2[0] - min[0]).abs() < 1e-6 && (x2[1] - max[1]).abs() < 1e-6);
    let e = geo_box_to_local(&O, [36.9, 36.8], lon, [0.0, 1.0]).unwrap_err();
    assert!(e.starts_with("lat = [36.9, 36.8]"), "{e}");
}

#[test]
fn geojson_polygons_become_named_polygons_and_multipolygons_boxes() {
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("areas");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("areas.geojson");
    std::fs::write(
        &path,
        r#"{"type":"FeatureCollection","features":[
          {"type":"Feature","properties":{"name":"reef","depth":[10,60]},
           "geometry":{"type":"Polygon","coordinates":[[[-75.97,36.86],[-75.96,36.86],[-75.965,36.87],[-75.97,36.86]]]}},
          {"type":"Feature","properties":{"name":"wreck"},
           "geometry":{"type":"MultiPolygon","coordinates":[[[[284.01,36.855],[284.015,36.855],[284.015,36.86],[284.01,36.855]]]]}},
          {"type":"Feature","properties":{"name":"shoals"},
           "geometry":{"type":"MultiPolygon","coordinates":[
             [[[-75.95,36.85],[-75.949,36.85],[-75.949,36.851],[-75.95,36.85]]],
             [[[-75.94,36.85],[-75.939,36.85],[-75.939,36.851],[-75.94,36.85]]]]}}
        ]}"#,
    )
    .unwrap();
    let areas = areas_from_geojson(&path, &O, [0.0, 250.0]).unwrap();
    assert_eq!(areas.len(), 3);
    let f = LocalFrame::new(&O);
    let a = &areas[0];
    let (name, min, max) = (&a.name, a.min, a.max);
    assert_eq!(name, "reef");
    let (x0, y0) = f.to_local(36.86, -75.97);
    let (_, y1) = f.to_local(36.87, -75.965);
    assert!((min[0] - x0).abs() < 1e-6 && (min[1] - y0).abs() < 0.5 && (max[1] - y1).abs() < 1e-6);
    assert_eq!((min[2], max[2]), (10.0, 60.0));
    // The triangle itself, its closing position dropped, each vertex the projection
    // of its [lon, lat].
    let poly = a
        .polygon
        .as_ref()
        .expect("a Polygon feature is a polygon area");
    assert_eq!(poly.len(), 3);
    for (v, (lat, lon)) in poly
        .iter()
        .zip([(36.86, -75.97), (36.86, -75.96), (36.87, -75.965)])
    {
        let (x, y) = f.to_local(lat, lon);
        assert!((v[0] - x).abs() < 1e-6 && (v[1] - y).abs() < 1e-6, "{v:?}");
    }
    assert!(a.warnings.is_empty(), "{:?}", a.warnings);
    // Two parts cannot be one polygon: the bounding box of both, said in a warning.
    let a = &areas[2];
    assert_eq!((a.name.as_str(), a.polygon.as_ref()), ("shoals", None));
    assert!(
        a.warnings[0].contains("MultiPolygon of 2 parts"),
        "{:?}",
        a.warnings
    );
    assert!(a.warnings[0].contains("bounding box"), "{:?}", a.warnings);
    // One part, on 0..360 longitudes, is a polygon like any other.
    let a = &areas[1];
    let (name, min, max) = (&a.name, a.min, a.max);
    assert_eq!(a.polygon.as_ref().map(Vec::len), Some(3));
    assert_eq!(name, "wreck");
    assert_eq!((min[2], max[2]), (0.0, 250.0));
    assert!(
        min[0] < 0.0 && max[0] < 0.0 && min[1] > 0.0,
        "{min:?} {max:?}"
    );

    std::fs::write(
        &path,
        r#"{"type":"Feature","properties":{},"geometry":{"type":"Polygon","coordinates":[]}}"#,
    )
    .unwrap();
    let e = areas_from_geojson(&path, &O, [0.0, 1.0]).unwrap_err();
    assert_eq!(
        e.to_string(),
        format!(
            "{}: feature.properties.name: expected a string naming the area",
            path.display()
        )
    );
    std::fs::write(&path, "{").unwrap();
    let e = areas_from_geojson(&path, &O, [0.0, 1.0]).unwrap_err();
    assert!(
        e.to_string().contains("line 1 column 1: expected JSON"),
        "{e}"
    );
}
