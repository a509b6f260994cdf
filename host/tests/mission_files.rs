//! The committed example missions: generated ones equal the generator's output, and
//! every mission in `missions/` loads and validates.

use std::path::{Path, PathBuf};

use auvplan::mission::{generate::generated_missions, load_valid_mission};

fn missions_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../missions")
}

#[test]
fn committed_generated_missions_equal_generator_output() {
    let generated = generated_missions();
    assert_eq!(generated.len(), 25);
    for (name, text) in generated {
        let path = missions_dir().join(&name);
        let committed =
            std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        assert_eq!(
            committed, text,
            "{name} differs from the generator: run `cargo run -p auvplan --example gen_missions`"
        );
    }
}

#[test]
fn every_mission_in_missions_dir_is_valid() {
    let mut n = 0;
    for entry in std::fs::read_dir(missions_dir()).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "toml") {
            if let Err(e) = load_valid_mission(&path) {
                panic!("{e}");
            }
            n += 1;
        }
    }
    assert!(
        n >= 24,
        "expected the generated missions and starter.toml, found {n}"
    );
}

#[test]
fn areas_keep_file_order() {
    let f = load_valid_mission(&missions_dir().join("starter.toml")).unwrap();
    let names: Vec<&str> = f.file.mission.areas.keys().map(String::as_str).collect();
    assert_eq!(names, ["reef", "wreck", "outfall"]);
}

#[test]
fn paper_obstacles_stand_in_the_band_and_areas_are_disjoint() {
    use auvplan::mission::{ObstacleSpec, WorldQuery};
    let c = load_valid_mission(&missions_dir().join("coverage-10.toml")).unwrap();
    let m = &c.file.mission;
    let model = c.world.as_ref().unwrap();
    let q = model.view().unwrap();
    let v = m.vehicle.as_ref().unwrap();
    let obstacles = &m.world.as_ref().unwrap().obstacles;
    assert_eq!(obstacles.len(), 8);
    for o in obstacles {
        let ObstacleSpec::Sphere { center, radius } = o else {
            panic!("paper obstacles are spheres");
        };
        assert!((40.0..=90.0).contains(radius));
        // The band's depths over the centre meet the sphere's depth span.
        let sf = q.seafloor_depth_m(center[0], center[1]);
        let (lo, hi) = (sf - v.altitude[1], sf - v.altitude[0]);
        assert!(
            center[2] - radius < hi && center[2] + radius > lo,
            "{o:?} over seafloor {sf}"
        );
    }
    let boxes: Vec<_> = m.areas.values().collect();
    assert_eq!(boxes.len(), 10);
    for (i, a) in boxes.iter().enumerate() {
        let (w, h) = (a.max[0] - a.min[0], a.max[1] - a.min[1]);
        assert!((100.0..=150.0).contains(&w) && (100.0..=150.0).contains(&h));
        for b in &boxes[i + 1..] {
            let apart = a.max[0] < b.min[0]
                || b.max[0] < a.min[0]
                || a.max[1] < b.min[1]
                || b.max[1] < a.min[1];
            assert!(apart, "{a:?} overlaps {b:?}");
        }
    }
    // The coverage-N and ordered-N missions share the first N areas.
    let o3 = load_valid_mission(&missions_dir().join("ordered-3.toml")).unwrap();
    let firsts: Vec<_> = m.areas.iter().take(3).collect();
    assert_eq!(o3.file.mission.areas.iter().collect::<Vec<_>>(), firsts);
}
