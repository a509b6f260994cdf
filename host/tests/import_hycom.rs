//! HYCOM currents: reference-written NetCDF-3 (CDF-1, -2, -5) and NetCDF-4 (chunked,
//! deflated, shuffled) subsets read back at known points, with packing, fill values,
//! 0..360 longitudes and the time mapping checked.

#![allow(clippy::needless_range_loop)]

#[path = "fixtures/make.rs"]
mod make;

use auvplan::geo::LocalFrame;
use auvplan::import::load_hycom;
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

fn check_values(format: NcFormat) {
    let dir = scratch(&format!("hycom-{format:?}"));
    let path = dir.join("subset.nc");
    put_hycom(&path, format, HycomFlaw::None);
    let g = load_hycom(&path, &origin(), Some(START_TIME), X, Y).unwrap();
    assert_eq!(g.times_s, vec![-10800.0, 0.0, 10800.0]);
    assert_eq!(g.depths_m, vec![0.0, 10.0, 5000.0]);
    let (nx, ny, nz) = (g.nx as usize, g.ny as usize, g.depths_m.len());
    assert!(nx >= 2 && ny >= 2);
    assert_eq!(g.u_raw.len(), 3 * nz * nx * ny);
    assert_eq!(g.v_raw.len(), g.u_raw.len());
    // Stored as HYCOM ships them: 0.001 m/s steps.
    assert_eq!(g.scale_mps, 0.001);
    let (gu, gv) = (g.u_mps(), g.v_mps());
    assert_eq!((g.x0_m, g.y0_m), (0.0, 0.0));
    assert!((g.x0_m + (nx - 1) as f32 * g.dx_m - 2000.0).abs() < 1e-3);
    assert!((g.y0_m + (ny - 1) as f32 * g.dy_m - 2000.0).abs() < 1e-3);
    let frame = LocalFrame::new(&origin());
    for t in 0..3 {
        for k in 0..2 {
            for j in 0..ny {
                for i in 0..nx {
                    let (x, y) = (
                        f64::from(g.x0_m + i as f32 * g.dx_m),
                        f64::from(g.y0_m + j as f32 * g.dy_m),
                    );
                    let (lat, lon) = frame.to_geo(x, y);
                    let lon360 = lon + 360.0;
                    let idx = ((t * nz + k) * ny + j) * nx + i;
                    let (u, v) = (f64::from(gu[idx]), f64::from(gv[idx]));
                    let (eu, ev) = (
                        hycom_u(lat, lon360, H_DEPTH[k], t),
                        hycom_v(lat, lon360, H_DEPTH[k], t),
                    );
                    // The resampling's tolerance plus half a quantum.
                    assert!(
                        (u - eu).abs() < 2.0e-3,
                        "u at t{t} k{k} ({x},{y}): {u} vs {eu}"
                    );
                    assert!(
                        (v - ev).abs() < 3.0e-3,
                        "v at t{t} k{k} ({x},{y}): {v} vs {ev}"
                    );
                }
            }
        }
        // The level below the seafloor is all fill: no current there.
        for j in 0..ny {
            for i in 0..nx {
                let idx = ((t * nz + 2) * ny + j) * nx + i;
                assert_eq!((g.u_raw[idx], g.v_raw[idx]), (0, 0));
            }
        }
    }
    // 4 x 5 cells x 3 depths: one land column (3 depths) + the rest of the deepest level.
    let expect = 3 + (20 - 1);
    assert!(
        g.warnings
            .iter()
            .any(|w| w.contains(&format!("{expect} of 60 (depth, lat, lon) cells"))),
        "{:?}",
        g.warnings
    );
}

#[test]
fn hycom_netcdf3_classic_values_at_known_points() {
    check_values(NcFormat::Cdf1);
}

#[test]
fn hycom_netcdf3_64bit_offset_and_data_values_at_known_points() {
    check_values(NcFormat::Cdf2);
    check_values(NcFormat::Cdf5);
}

#[test]
fn hycom_netcdf4_chunked_deflated_values_at_known_points() {
    check_values(NcFormat::Nc4);
}

#[test]
fn hycom_without_start_time_starts_at_first_record() {
    let dir = scratch("hycom_nostart");
    let path = dir.join("subset.nc");
    put_hycom(&path, NcFormat::Cdf1, HycomFlaw::None);
    let g = load_hycom(&path, &origin(), None, X, Y).unwrap();
    assert_eq!(g.times_s, vec![0.0, 10800.0, 21600.0]);
    assert!(g.warnings.iter().any(|w| w.contains("start_time")));
    // A start after the forecast: warned, times negative.
    let g = load_hycom(&path, &origin(), Some("2026-12-15T00:00:00Z"), X, Y).unwrap();
    assert_eq!(g.times_s[2], -54000.0);
    assert!(
        g.warnings
            .iter()
            .any(|w| w.contains("does not contain the mission start"))
    );
    let e = load_hycom(&path, &origin(), Some("14 Dec 2026"), X, Y).unwrap_err();
    assert!(e.to_string().contains("world.start_time"), "{e}");
}

#[test]
fn hycom_wrong_dimensions_named() {
    let dir = scratch("hycom_dims");
    let path = dir.join("subset.nc");
    put_hycom(&path, NcFormat::Cdf1, HycomFlaw::NoDepthDim);
    let e = load_hycom(&path, &origin(), Some(START_TIME), X, Y).unwrap_err();
    assert_eq!(
        e.to_string(),
        format!(
            "{}: variable `water_u`: expected dimensions (time, depth, lat, lon), found (time, lat, lon)",
            path.display()
        )
    );
}

#[test]
fn hycom_workspace_outside_subset_is_an_error() {
    let dir = scratch("hycom_outside");
    let path = dir.join("subset.nc");
    put_hycom(&path, NcFormat::Nc4, HycomFlaw::None);
    let e = load_hycom(&path, &origin(), Some(START_TIME), [0.0, 30_000.0], Y).unwrap_err();
    assert!(
        e.to_string()
            .contains("expected the subset to cover the workspace"),
        "{e}"
    );
    let e = load_hycom(&dir.join("missing.nc"), &origin(), None, X, Y).unwrap_err();
    assert!(e.to_string().contains("missing.nc: file not found"), "{e}");
    std::fs::write(dir.join("junk.nc"), b"not netcdf").unwrap();
    let e = load_hycom(&dir.join("junk.nc"), &origin(), None, X, Y).unwrap_err();
    assert!(
        e.to_string()
            .contains("expected a NetCDF-3 or NetCDF-4 file"),
        "{e}"
    );
}

#[test]
fn truncated_and_corrupted_subsets_are_named_errors_not_panics() {
    let dir = scratch("hycom_corrupt");
    for format in [NcFormat::Cdf1, NcFormat::Cdf5, NcFormat::Nc4] {
        let src = dir.join("good.nc");
        put_hycom(&src, format, HycomFlaw::None);
        let bytes = std::fs::read(&src).unwrap();
        let bad = dir.join("bad.nc");
        for cut in [
            0,
            3,
            8,
            64,
            bytes.len() / 3,
            bytes.len() / 2,
            bytes.len() - 1,
        ] {
            std::fs::write(&bad, &bytes[..cut]).unwrap();
            let e = load_hycom(&bad, &origin(), Some(START_TIME), X, Y)
                .expect_err(&format!("{format:?} cut at {cut} of {}", bytes.len()));
            assert!(
                e.to_string().starts_with(&bad.display().to_string()),
                "{format:?} cut at {cut}: {e}"
            );
        }
        for at in (0..bytes.len()).step_by(13) {
            let mut b = bytes.clone();
            b[at] ^= 0xa5;
            std::fs::write(&bad, &b).unwrap();
            // Either outcome is fine as long as it is a value: no panic, no abort.
            let _ = load_hycom(&bad, &origin(), Some(START_TIME), X, Y);
        }
    }
}
