//! The realistic starter mission's data: the committed GEBCO- and HYCOM-shaped files in
//! missions/real-data (written by the reference library through
//! host/tests/fixtures/netcdf/make_fixtures.py) import over the mission's workspace
//! through its origin and start time, with the generator's own fill-cell count.

#[path = "fixtures/make.rs"]
mod make;

use std::path::{Path, PathBuf};

use auvplan::import::{
    BathymetryKind, currents_from_spec, load_bathymetry, load_hycom, seafloor_from_spec,
};
use auvplan::mission::{CurrentsSpec, load_mission};
use make::realistic;

fn missions() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../missions/real-data")
}

#[test]
fn committed_fixtures_are_small_reference_files() {
    let data = missions();
    for name in [realistic::GEBCO_FILE, realistic::HYCOM_FILE] {
        let bytes = std::fs::read(data.join(name)).unwrap();
        // NetCDF-3 classic (CDF-1), as a NetCDF subset service returns it.
        assert_eq!(&bytes[..4], b"CDF\x01", "{name}");
        assert!(bytes.len() < 64 * 1024, "{name}: keep fixtures small");
    }
}

#[test]
fn realistic_mission_data_imports_over_its_workspace() {
    let path = missions().join("realistic.toml");
    let m = load_mission(&path).unwrap();
    let w = m.world.as_ref().unwrap();
    let origin = w.origin.as_ref().unwrap();
    let base = path.parent().unwrap();
    let (kind, file, unc) = BathymetryKind::of_spec(&w.seafloor).unwrap();
    assert_eq!((kind, unc), (BathymetryKind::Gebco, 3.0));
    let floor = load_bathymetry(kind, &base.join(file), origin, w.x, w.y, None).unwrap();
    assert!(floor.warnings.is_empty(), "{:?}", floor.warnings);
    // 15″ cells are ~370 m east-west here: half that -> 18 x 16 points over 3 km.
    assert!(
        floor.nx >= 10 && floor.ny >= 10,
        "{} x {}",
        floor.nx,
        floor.ny
    );
    let (lo, hi) = floor
        .values
        .iter()
        .fold((f32::MAX, f32::MIN), |(a, b), &v| (a.min(v), b.max(v)));
    assert!(lo > 20.0 && hi < 160.0, "depths {lo}..{hi}");
    // The bank is shallower than the slope.
    let at = |x: f32, y: f32| {
        let i = ((x - floor.x0_m) / floor.dx_m).round() as usize;
        let j = ((y - floor.y0_m) / floor.dy_m).round() as usize;
        floor.values[j * floor.nx as usize + i]
    };
    assert!(
        at(1500.0, 1700.0) + 30.0 < at(2650.0, 2450.0),
        "{} vs {}",
        at(1500.0, 1700.0),
        at(2650.0, 2450.0)
    );

    let CurrentsSpec::Hycom { file } = &w.currents else {
        panic!("hycom currents expected")
    };
    let cur = load_hycom(&base.join(file), origin, w.start_time.as_deref(), w.x, w.y).unwrap();
    assert_eq!(cur.times_s.first(), Some(&-10800.0));
    assert_eq!(cur.times_s.len(), 10);
    assert_eq!(cur.depths_m.len(), 23);
    // Fill below the seafloor and on land is warned about and is no current.
    let (fill, cells) = realistic::HYCOM_FILL_CELLS;
    assert!(
        cur.warnings.iter().any(|s| s.contains(&format!(
            "{fill} of {cells} (depth, lat, lon) cells of water_u/water_v are fill values"
        ))),
        "{:?}",
        cur.warnings
    );
    let fastest = cur.max_node_speed_mps();
    assert!(fastest > 0.2 && fastest < 0.4, "{fastest}");
}

#[test]
fn spec_level_imports_match_and_need_the_origin() {
    let path = missions().join("realistic.toml");
    let m = load_mission(&path).unwrap();
    let mut w = m.world.clone().unwrap();
    let base = path.parent().unwrap();
    let floor = seafloor_from_spec(&w, base).unwrap().unwrap();
    let cur = currents_from_spec(&w, base).unwrap().unwrap();
    let origin = w.origin.clone().unwrap();
    let CurrentsSpec::Hycom { file } = &w.currents else {
        panic!()
    };
    let direct = load_hycom(&base.join(file), &origin, w.start_time.as_deref(), w.x, w.y).unwrap();
    assert_eq!(cur, direct);
    assert!(floor.nx >= 10);
    w.origin = None;
    let e = seafloor_from_spec(&w, base).unwrap_err();
    assert!(
        e.to_string()
            .contains("world.origin: expected `origin = { lat = .., lon = .. }`"),
        "{e}"
    );
    let e = currents_from_spec(&w, base).unwrap_err();
    assert!(
        e.to_string().contains("world.currents is geographic"),
        "{e}"
    );
    w.currents = CurrentsSpec::None;
    assert!(currents_from_spec(&w, base).unwrap().is_none());
}
