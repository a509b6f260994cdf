//! Bathymetry: the same linear elevation field written as GEBCO NetCDF, Esri ASCII and
//! GeoTIFF, read back as seafloor depth (= −elevation) on the local grid.

#![allow(clippy::needless_range_loop)]

#[path = "fixtures/make.rs"]
mod make;

use auvplan::geo::LocalFrame;
use auvplan::import::{BathymetryKind, SeafloorGrid, load_bathymetry};
use auvplan::mission::Origin;
use make::*;

const X: [f64; 2] = [0.0, 2000.0];
const Y: [f64; 2] = [0.0, 2000.0];

fn origin() -> Origin {
    Origin {
        lat: ORIGIN_LAT,
        lon: ORIGIN_LON,
    }
}

fn check_depths(g: &SeafloorGrid, tol: f64) {
    let frame = LocalFrame::new(&origin());
    let (nx, ny) = (g.nx as usize, g.ny as usize);
    assert_eq!(g.values.len(), nx * ny);
    assert!((g.x0_m + (nx - 1) as f32 * g.dx_m - 2000.0).abs() < 1e-3);
    for j in 0..ny {
        for i in 0..nx {
            let x = f64::from(g.x0_m) + i as f64 * f64::from(g.dx_m);
            let y = f64::from(g.y0_m) + j as f64 * f64::from(g.dy_m);
            let (lat, lon) = frame.to_geo(x, y);
            let want = -elevation(lat, lon);
            let got = f64::from(g.values[j * nx + i]);
            assert!((got - want).abs() < tol, "({x}, {y}): {got} vs {want}");
        }
    }
}

#[test]
fn gebco_netcdf_depths_at_known_points() {
    let dir = scratch("gebco");
    for lon_360 in [false, true] {
        let path = dir.join(format!("gebco{lon_360}.nc"));
        put_gebco(&path, lon_360);
        let g =
            load_bathymetry(BathymetryKind::Gebco, &path, &origin(), X, Y, Some(100.0)).unwrap();
        assert_eq!((g.nx, g.ny, g.dx_m, g.dy_m), (21, 21, 100.0, 100.0));
        check_depths(&g, 1e-3);
        assert!(g.warnings.is_empty(), "{:?}", g.warnings);
    }
}

#[test]
fn esri_ascii_depths_at_known_points() {
    let dir = scratch("esri");
    let path = dir.join("bathy.asc");
    std::fs::write(&path, esri_text(None)).unwrap();
    let g = load_bathymetry(BathymetryKind::EsriAscii, &path, &origin(), X, Y, None).unwrap();
    // Default spacing: half the 0.01° cell (~445 m east-west here) -> 6 points a side.
    assert!(g.nx >= 4 && g.ny >= 4, "{} x {}", g.nx, g.ny);
    check_depths(&g, 1e-3);
}

#[test]
fn esri_ascii_nodata_and_header_errors() {
    let dir = scratch("esri_bad");
    let path = dir.join("bathy.asc");
    // NODATA at (36.85, -75.98), the origin corner of the workspace.
    std::fs::write(&path, esri_text(Some((2, 2)))).unwrap();
    let g = load_bathymetry(
        BathymetryKind::EsriAscii,
        &path,
        &origin(),
        X,
        Y,
        Some(200.0),
    )
    .unwrap();
    // Its neighbours still give values near it (no-data corners left out).
    assert!(g.values.iter().all(|v| v.is_finite()));
    let text = esri_text(None).replace("cellsize 0.01\n", "");
    std::fs::write(&path, text).unwrap();
    let e = load_bathymetry(BathymetryKind::EsriAscii, &path, &origin(), X, Y, None).unwrap_err();
    assert_eq!(
        e.to_string(),
        format!(
            "{}: header `cellsize`: expected in the header, missing",
            path.display()
        )
    );
    let text = esri_text(None).replacen("-", "x", 7);
    std::fs::write(&path, text).unwrap();
    let e = load_bathymetry(BathymetryKind::EsriAscii, &path, &origin(), X, Y, None).unwrap_err();
    assert!(e.to_string().contains("expected a number"), "{e}");
    // Every corner no data: an error naming the place.
    let mut text = esri_text(None);
    for (j, i) in [(3, 2), (3, 3), (2, 2), (2, 3)] {
        let old = format!("{:.4}", elevation(B_LAT[j], B_LON[i]));
        text = text.replace(&old, "-9999");
    }
    std::fs::write(&path, text).unwrap();
    let e = load_bathymetry(
        BathymetryKind::EsriAscii,
        &path,
        &origin(),
        X,
        Y,
        Some(100.0),
    )
    .unwrap_err();
    assert!(e.to_string().contains("only no-data cells"), "{e}");
}

#[test]
fn geotiff_depths_at_known_points() {
    let dir = scratch("geotiff");
    let path = dir.join("bathy.tif");
    write_geotiff(&path, 4326);
    let g = load_bathymetry(BathymetryKind::Geotiff, &path, &origin(), X, Y, Some(250.0)).unwrap();
    assert_eq!((g.nx, g.ny), (9, 9));
    check_depths(&g, 1e-3);
}

#[test]
fn geotiff_wrong_crs_named() {
    let dir = scratch("geotiff_crs");
    let path = dir.join("bathy.tif");
    write_geotiff(&path, 4269);
    let e = load_bathymetry(BathymetryKind::Geotiff, &path, &origin(), X, Y, None).unwrap_err();
    assert_eq!(
        e.to_string(),
        format!(
            "{}: tag GeoKeyDirectory GeographicTypeGeoKey: expected EPSG:4326, found EPSG:4269",
            path.display()
        )
    );
}

#[test]
fn formats_agree_and_coverage_is_checked() {
    let dir = scratch("bathy_agree");
    let (nc, asc, tif) = (dir.join("b.nc"), dir.join("b.asc"), dir.join("b.tif"));
    put_gebco(&nc, false);
    std::fs::write(&asc, esri_text(None)).unwrap();
    write_geotiff(&tif, 4326);
    let load =
        |k, p: &std::path::Path| load_bathymetry(k, p, &origin(), X, Y, Some(400.0)).unwrap();
    let a = load(BathymetryKind::Gebco, &nc);
    let b = load(BathymetryKind::EsriAscii, &asc);
    let c = load(BathymetryKind::Geotiff, &tif);
    for ((x, y), z) in a.values.iter().zip(&b.values).zip(&c.values) {
        assert!((x - y).abs() < 1e-3 && (x - z).abs() < 1e-3, "{x} {y} {z}");
    }
    let e = load_bathymetry(
        BathymetryKind::Gebco,
        &nc,
        &origin(),
        [-9000.0, 0.0],
        Y,
        None,
    )
    .unwrap_err();
    assert!(
        e.to_string()
            .contains("expected the data to cover the workspace"),
        "{e}"
    );
}

#[test]
fn truncated_and_corrupted_files_are_errors_not_panics() {
    let dir = scratch("bathy_corrupt");
    let (nc, tif) = (dir.join("b.nc"), dir.join("b.tif"));
    put_gebco(&nc, false);
    write_geotiff(&tif, 4326);
    for (kind, src) in [
        (BathymetryKind::Gebco, &nc),
        (BathymetryKind::Geotiff, &tif),
    ] {
        let bytes = std::fs::read(src).unwrap();
        let bad = dir.join("bad");
        for cut in [0, 8, 64, bytes.len() / 3, bytes.len() / 2, bytes.len() - 7] {
            std::fs::write(&bad, &bytes[..cut]).unwrap();
            let r = load_bathymetry(kind, &bad, &origin(), X, Y, None);
            assert!(r.is_err(), "{kind:?} cut at {cut} of {}", bytes.len());
        }
        for at in (0..bytes.len()).step_by(97) {
            let mut b = bytes.clone();
            b[at] ^= 0x5a;
            std::fs::write(&bad, &b).unwrap();
            // Either outcome is fine; it must not panic or crash.
            let _ = load_bathymetry(kind, &bad, &origin(), X, Y, None);
        }
    }
}
