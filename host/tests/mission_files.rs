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
    assert_eq!(generated.len(), 23);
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
