//! The fuzz targets' seed corpora (`fuzz/corpus/<target>/seed-*`): real, valid inputs
//! built by the host, so the fuzzers start inside the interesting region. This test
//! fails when a committed seed is stale or no longer valid;
//! `UPDATE_GOLDEN=1 cargo test -p auvplan-tests --test hardening_fuzz_seeds` rewrites
//! them.

#[path = "support/smoke_world.rs"]
mod smoke_world;

use std::path::PathBuf;

use auvplan::world::VecSink;
use auvplan_core::le::SinkExt;
use auvplan_core::vehicle::VehicleParams;
use auvplan_core::world::{AreaBox, Bounds, CurrentParts, GridParts, Obstacle, World, WorldParts};
use smoke_world::{smoke_world_sections, smoke_world_tables};

fn corpus(target: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../fuzz/corpus")
        .join(target)
}

fn seed(target: &str, name: &str, bytes: &[u8]) {
    let dir = corpus(target);
    let path = dir.join(format!("seed-{name}"));
    if std::env::var_os("UPDATE_GOLDEN").is_some() {
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(&path, bytes).unwrap();
    }
    let committed = std::fs::read(&path)
        .unwrap_or_else(|_| panic!("{} missing: run with UPDATE_GOLDEN=1", path.display()));
    assert!(
        committed == bytes,
        "{} is stale: run with UPDATE_GOLDEN=1",
        path.display()
    );
}

/// A world with a non-trivial current grid (3 x 2 plane, 2 depths, 3 times) and
/// every obstacle kind, built from the core's parts directly.
fn gridded_world() -> Vec<u8> {
    let floor: Vec<f32> = (0..9).map(|i| 40.0 + 3.0 * i as f32).collect();
    let n = 3 * 2 * 2 * 3;
    let u: Vec<f32> = (0..n).map(|i| 0.05 * (i % 7) as f32 - 0.1).collect();
    let v: Vec<f32> = (0..n).map(|i| -0.04 * (i % 5) as f32 + 0.08).collect();
    let parts = WorldParts {
        bounds: Bounds {
            x_m: [-100.0, 100.0],
            y_m: [0.0, 300.0],
            depth_m: [0.0, 80.0],
        },
        seafloor: GridParts {
            nx: 3,
            ny: 3,
            x0_m: -100.0,
            y0_m: 0.0,
            dx_m: 100.0,
            dy_m: 150.0,
            values: &floor,
        },
        seafloor_uncertainty_m: 1.5,
        currents: CurrentParts {
            nx: 3,
            ny: 2,
            x0_m: -100.0,
            y0_m: 0.0,
            dx_m: 100.0,
            dy_m: 300.0,
            depths_m: &[0.0, 60.0],
            times_s: &[0.0, 600.0, 3600.0],
            u_mps: &u,
            v_mps: &v,
        },
        obstacles: &[
            Obstacle::Sphere {
                center_m: [0.0, 150.0, 30.0],
                radius_m: 15.0,
            },
            Obstacle::Box {
                min_m: [50.0, 20.0, 0.0],
                max_m: [70.0, 60.0, 80.0],
            },
        ],
        areas: &[
            AreaBox {
                min_m: [-90.0, 250.0, 0.0],
                max_m: [-50.0, 290.0, 80.0],
            },
            AreaBox {
                min_m: [-60.0, 240.0, 10.0],
                max_m: [0.0, 280.0, 50.0],
            },
            AreaBox {
                min_m: [40.0, 200.0, 0.0],
                max_m: [90.0, 260.0, 80.0],
            },
        ],
    };
    let mut out = VecSink::default();
    parts.emit(&mut out).unwrap();
    World::decode(&out.0).unwrap();
    out.0
}

/// Query bytes for `world_decode`: fractions (low bit clear) spread over the range.
fn queries(n: usize) -> Vec<u8> {
    (0..n as u32)
        .flat_map(|i| (i.wrapping_mul(0x9e37_79b9) & !1).to_le_bytes())
        .collect()
}

fn world_input(world: &[u8], vehicle: &[u8]) -> Vec<u8> {
    let mut out = (world.len() as u32).to_le_bytes().to_vec();
    out.extend_from_slice(world);
    out.push(vehicle.len() as u8);
    out.extend_from_slice(vehicle);
    out.extend(queries(96));
    out
}

#[test]
fn world_decode_seeds() {
    let (world, vehicle) = smoke_world_sections();
    VehicleParams::decode(&vehicle).unwrap();
    seed("world_decode", "smoke", &world_input(&world, &vehicle));
    seed(
        "world_decode",
        "gridded",
        &world_input(&gridded_world(), &vehicle),
    );
}

#[test]
fn vehicle_decode_seeds() {
    let (_, vehicle) = smoke_world_sections();
    let p = VehicleParams::decode(&vehicle).unwrap();
    seed("vehicle_decode", "smoke", &vehicle);
    let mut q = p;
    q.endurance_s = Some(3600.0);
    q.recovery_m = Some([60.0, 60.0]);
    q.start.speed_mps = 1.0;
    let mut out = VecSink::default();
    out.postcard(&q).unwrap();
    VehicleParams::decode(&out.0).unwrap();
    seed("vehicle_decode", "endurance-recovery", &out.0);
}

#[test]
fn tables_decode_seeds() {
    seed("tables_decode", "smoke-world", &smoke_world_tables());
}

/// Formulas over every operator and alias the parser knows; the first byte of a
/// seed picks the evaluator's trace.
const FORMULAS: &[(&str, &str)] = &[
    ("coverage2", "F a & F b"),
    ("response", "G (a -> X b) & F c"),
    ("release-weak", "!(a U b) R (c W d)"),
    ("aliases", "[]<> a && <> (b M c)"),
    ("equiv-weak-next", "a <-> WX b"),
    ("sequence", "F (a & F (b & F c))"),
    ("avoid", "G !o & F a & (a -> F b)"),
    ("constants", "true U (false | x1_b)"),
    ("bad-parse", "F (a & "),
];

#[test]
fn ltl_compile_seeds() {
    for (i, (name, f)) in FORMULAS.iter().enumerate() {
        let mut bytes = vec![(i * 37) as u8];
        bytes.extend_from_slice(f.as_bytes());
        let parsed = auvplan::ltl::parse(f);
        assert_eq!(parsed.is_err(), name.starts_with("bad-"), "{f}");
        seed("ltl_compile", name, &bytes);
    }
}

#[test]
fn mission_load_seeds() {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../missions");
    let mut n = 0;
    for name in ["starter", "coverage-3", "ordered-4", "ompl-sequence-10"] {
        let text = std::fs::read(dir.join(format!("{name}.toml"))).unwrap();
        seed("mission_load", name, &text);
        n += 1;
    }
    seed(
        "mission_load",
        "smoke",
        smoke_world::SMOKE_MISSION.as_bytes(),
    );
    // Areas from the chart: a lat/lon box and a GeoJSON file (absent under the fuzzer,
    // so the loader's error path for it is a seed too).
    let starter = String::from_utf8(std::fs::read(dir.join("starter.toml")).unwrap()).unwrap();
    let chart = starter
        .replacen(
            "[world]\n",
            "[world]\norigin = { lat = 36.85, lon = -75.98 }\n",
            1,
        )
        .replacen(
            "[areas]",
            "[[area_files]]\nfile = \"areas.geojson\"\ndepth = [0.0, 50.0]\n\n[areas]\n\
             bank = { lat = [36.855, 36.856], lon = [-75.975, -75.974], depth = [0.0, 50.0] }",
            1,
        );
    assert!(chart.contains("origin") && chart.contains("bank = { lat"));
    seed("mission_load", "chart-areas", chart.as_bytes());
    assert_eq!(n, 4);
}

/// A whole mission's tables, small: the smoke world with a 40-sample roadmap.
#[test]
fn planner_seeds() {
    let text = format!(
        "{}\n[planner]\nsamples = 40\nneighbors = 6\n",
        smoke_world::SMOKE_MISSION
    );
    let m: auvplan::mission::Mission = toml::from_str(&text).unwrap();
    let built = auvplan::plan::build_tables(&m, None).unwrap();
    auvplan_core::tables::MissionTables::decode(&built.bytes).unwrap();
    assert!(built.bytes.len() < 64 * 1024, "{} bytes", built.bytes.len());
    seed("planner", "smoke", &built.bytes);
    seed("tables_decode", "smoke-mission", &built.bytes);
}
