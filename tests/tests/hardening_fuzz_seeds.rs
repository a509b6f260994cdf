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
use auvplan_core::world::{
    AreaBox, Bounds, CurrentParts, GridParts, Obstacle, Polygon, World, WorldParts,
};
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

/// A world with a non-trivial current grid (3 x 2 plane, 2 depths, 3 times), every
/// obstacle kind and both area kinds, built from the core's parts directly.
fn gridded_world() -> Vec<u8> {
    let floor: Vec<f32> = (0..9).map(|i| 40.0 + 3.0 * i as f32).collect();
    let n = 3 * 2 * 2 * 3;
    // mm/s at the 0.001 m/s scale.
    let u: Vec<i16> = (0..n).map(|i| 50 * (i % 7) as i16 - 100).collect();
    let v: Vec<i16> = (0..n).map(|i| -40 * (i % 5) as i16 + 80).collect();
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
            scale_mps: 0.001,
            depths_m: &[0.0, 60.0],
            times_s: &[0.0, 600.0, 3600.0],
            u_raw: &u,
            v_raw: &v,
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
            Obstacle::prism(
                Polygon::new(&[[-80.0, 40.0], [-40.0, 50.0], [-60.0, 90.0]]).unwrap(),
                [10.0, 60.0],
            ),
        ],
        areas: &[
            AreaBox::new([-90.0, 250.0, 0.0], [-50.0, 290.0, 80.0]),
            AreaBox::new([-60.0, 240.0, 10.0], [0.0, 280.0, 50.0]),
            AreaBox::new([40.0, 200.0, 0.0], [90.0, 260.0, 80.0]),
            AreaBox::polygon(
                Polygon::new(&[
                    [0.0, 100.0],
                    [40.0, 110.0],
                    [20.0, 130.0],
                    [30.0, 160.0],
                    [0.0, 150.0],
                ])
                .unwrap(),
                [0.0, 80.0],
            ),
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

/// Composite sections as the host builds them over a world alphabet: coverage of
/// five areas, and parts with a keep-out and an ordered pair.
#[test]
fn composite_decode_seeds() {
    let names = ["a", "b", "c", "d", "e", "k"];
    let letters: Vec<u64> = vec![0, 1, 2, 3, 4, 8, 16, 32, 33];
    for (name, spec) in [
        ("coverage5", "F a & F b & F c & F d & F e"),
        ("keep-out-ordered", "G !k & F (a & F b) & F c & (!e U d)"),
    ] {
        let f = auvplan::ltl::parse(spec).unwrap();
        let bytes = auvplan::ltl::section_over(&f, &names, &letters, &Default::default()).unwrap();
        auvplan_core::composite::Composite::decode(&bytes).unwrap();
        seed("composite_decode", name, &bytes);
    }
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
    let bytes = smoke_world::smoke_mission_tables();
    auvplan_core::tables::MissionTables::decode(&bytes).unwrap();
    assert!(bytes.len() < 64 * 1024, "{} bytes", bytes.len());
    seed("planner", "smoke", &bytes);
    seed("tables_decode", "smoke-mission", &bytes);
}

/// Little-endian field-by-field bytes of the link messages, in declaration order: what
/// the `#[repr(C)]` structs (no padding) hold in memory on the vehicle, and how the
/// `link_messages` target reads them back.
mod link_bytes {
    use auvplan_core::link::{HelmMsg, NavMsg, StatusMsg, UploadAck, UploadRequest};

    #[derive(Default)]
    pub struct W(pub Vec<u8>);
    impl W {
        fn u32(mut self, v: u32) -> Self {
            self.0.extend(v.to_le_bytes());
            self
        }
        fn u64(mut self, v: u64) -> Self {
            self.0.extend(v.to_le_bytes());
            self
        }
        fn f32(mut self, v: f32) -> Self {
            self.0.extend(v.to_le_bytes());
            self
        }
    }

    pub fn nav(m: &NavMsg) -> Vec<u8> {
        W::default()
            .u64(m.seq)
            .f32(m.t_s)
            .f32(m.x_m)
            .f32(m.y_m)
            .f32(m.depth_m)
            .f32(m.heading_rad)
            .f32(m.speed_mps)
            .f32(m.altitude_m)
            .u32(m.altitude_valid)
            .0
    }
    pub fn helm(m: &HelmMsg) -> Vec<u8> {
        W::default()
            .u64(m.seq)
            .u64(m.nav_seq)
            .f32(m.t_s)
            .f32(m.heading_rad)
            .f32(m.speed_mps)
            .f32(m.depth_m)
            .u32(m.mode)
            .u32(m.vehicle_mode)
            .0
    }
    pub fn status(m: &StatusMsg) -> Vec<u8> {
        let mut w = W::default().u64(m.seq).f32(m.t_s);
        for v in [
            m.mode,
            m.dfa_state,
            m.dfa_distance,
            m.replans,
            m.plan_steps,
            m.step_index,
            m.last_error,
            m.mission_id,
            m.uploads_accepted,
            m.uploads_rejected,
            m.restarts,
        ] {
            w = w.u32(v);
        }
        w.f32(m.cross_track_m)
            .f32(m.nav_age_s)
            .f32(m.mode_since_t_s)
            .f32(m.cycle_cpu_max_s)
            .0
    }
    pub fn request(m: &UploadRequest) -> Vec<u8> {
        W::default()
            .u32(m.command)
            .u32(m.payload_crc)
            .u64(m.payload_len)
            .0
    }
    pub fn ack(m: &UploadAck) -> Vec<u8> {
        let mut w = W::default();
        for v in [m.code, m.detail, m.section, m.index, m.kind, m.field_len] {
            w = w.u32(v);
        }
        for v in m.values {
            w.0.extend(v.to_le_bytes());
        }
        w.0.extend(m.field);
        w.0
    }
}

/// Valid messages of every kind, and some invalid ones (NaN, out of range, unknown
/// codes, a cut field path), as their in-memory bytes.
#[test]
fn link_messages_seeds() {
    use auvplan_core::link::{
        Command, HelmMode, HelmMsg, Mode, NavMsg, StatusError, StatusMsg, UploadAck, UploadRequest,
    };
    use auvplan_core::vehicle::{Helm, VehicleState};
    use auvplan_core::{DecodeError, DecodeErrorKind, Section};
    use std::mem::size_of;

    let s = VehicleState {
        t_s: 120.5,
        x_m: 410.0,
        y_m: -35.25,
        depth_m: 42.0,
        heading_rad: -0.75,
        speed_mps: 1.5,
    };
    let nav = NavMsg::new(17, &s, Some(18.0));
    assert!(nav.validate().is_ok());
    let nav_bad = NavMsg {
        depth_m: f32::NAN,
        altitude_valid: 3,
        ..nav
    };
    assert!(nav_bad.validate().is_err());
    let helm = HelmMsg::new(
        9,
        17,
        120.5,
        &Helm {
            heading_rad: 1.25,
            speed_mps: 1.5,
            depth_m: 40.0,
        },
        HelmMode::Mission,
    );
    assert!(helm.validate().is_ok());
    let status = StatusMsg {
        seq: 4,
        t_s: 120.5,
        mode: Mode::Executing.code(),
        dfa_state: 2,
        dfa_distance: 1,
        replans: 3,
        plan_steps: 900,
        step_index: 120,
        last_error: StatusError::StaleNav.code(),
        mission_id: 0xdead_beef,
        uploads_accepted: 1,
        uploads_rejected: 2,
        restarts: 1,
        cross_track_m: 3.5,
        nav_age_s: 0.01,
        mode_since_t_s: 100.0,
        cycle_cpu_max_s: 0.002,
    };
    assert!(status.validate().is_ok());
    let request = UploadRequest::new(Command::Replace, b"tables");
    let decode = UploadAck::decode_error(
        &DecodeError::new(
            Section::Dfa,
            "next",
            DecodeErrorKind::OutOfRange {
                value: 9,
                min: 0,
                max: 3,
            },
        )
        .at(15),
    );
    assert!(decode.validate().is_ok());
    let mut decode_cut = decode;
    decode_cut.field_len = 200;
    assert!(decode_cut.validate().is_err());

    let b = link_bytes::nav(&nav);
    assert_eq!(b.len(), size_of::<NavMsg>());
    seed("link_messages", "nav", &b);
    seed("link_messages", "nav-bad", &link_bytes::nav(&nav_bad));
    let b = link_bytes::helm(&helm);
    assert_eq!(b.len(), size_of::<HelmMsg>());
    seed("link_messages", "helm", &b);
    let b = link_bytes::status(&status);
    assert_eq!(b.len(), size_of::<StatusMsg>());
    seed("link_messages", "status", &b);
    let b = link_bytes::request(&request);
    assert_eq!(b.len(), size_of::<UploadRequest>());
    seed("link_messages", "request-replace", &b);
    let b = link_bytes::ack(&decode);
    assert_eq!(b.len(), size_of::<UploadAck>());
    seed("link_messages", "ack-decode", &b);
    seed(
        "link_messages",
        "ack-decode-cut",
        &link_bytes::ack(&decode_cut),
    );
    seed(
        "link_messages",
        "ack-busy",
        &link_bytes::ack(&UploadAck::busy(Mode::Safe)),
    );
    seed(
        "link_messages",
        "ack-too-large",
        &link_bytes::ack(&UploadAck::too_large(1 << 30, 16 << 20)),
    );
}
