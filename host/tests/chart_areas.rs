//! Areas from the chart in a mission file: `lat`/`lon` boxes in `[areas]` and the
//! polygons of `[[area_files]]`, resolved by the loader into local boxes.

use std::path::{Path, PathBuf};

use auvplan::import::{areas_from_geojson, geo_box_to_local};
use auvplan::mission::{MissionError, Origin, load_mission_file, load_valid_mission};

const O: Origin = Origin {
    lat: 36.85,
    lon: -75.98,
};

const REEF: &str = r#"{"type":"FeatureCollection","features":[
  {"type":"Feature","properties":{"name":"reef","depth":[0,80]},
   "geometry":{"type":"Polygon","coordinates":[[[-75.9744,36.8514],[-75.9711,36.8514],
     [-75.9708,36.8528],[-75.9727,36.8540],[-75.9744,36.8528],[-75.9744,36.8514]]]}},
  {"type":"Feature","properties":{"name":"wreck"},
   "geometry":{"type":"Polygon","coordinates":[[[-75.955,36.870],[-75.952,36.870],
     [-75.952,36.872],[-75.955,36.870]]]}}
]}"#;

/// `../../missions/test-worlds/chart.toml` (without its `origin` line unless `origin`) with the
/// case's `[areas]` and `[[area_files]]` appended.
fn mission(areas: &str, origin: bool) -> String {
    let base = include_str!("../../missions/test-worlds/chart.toml");
    let mut text: String = base
        .lines()
        .filter(|l| origin || !l.starts_with("origin = "))
        .map(|l| format!("{l}\n"))
        .collect();
    text.push('\n');
    text.push_str(areas);
    text
}

const AREAS: &str = r#"[areas]
bank = { lat = [36.864, 36.8667], lon = [-75.9648, -75.9615], depth = [0.0, 200.0] }

[[area_files]]
file = "charts/areas.geojson"
depth = [0.0, 150.0]
"#;

fn dir(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("chart_areas")
        .join(name);
    std::fs::create_dir_all(d.join("charts")).unwrap();
    std::fs::write(d.join("charts/areas.geojson"), REEF).unwrap();
    d
}

fn write(d: &Path, text: &str) -> PathBuf {
    let p = d.join("mission.toml");
    std::fs::write(&p, text).unwrap();
    p
}

#[test]
fn chart_areas_resolve_to_local_boxes_in_file_order() {
    let d = dir("ok");
    let path = write(&d, &mission(AREAS, true));
    let checked = load_valid_mission(&path).unwrap_or_else(|e| panic!("{e}"));
    let m = &checked.file.mission;
    let names: Vec<&str> = m.areas.keys().map(String::as_str).collect();
    // `[areas]` first, then each file's features in order: proposition order.
    assert_eq!(names, ["bank", "reef", "wreck"]);
    let (min, max) =
        geo_box_to_local(&O, [36.864, 36.8667], [-75.9648, -75.9615], [0.0, 200.0]).unwrap();
    assert_eq!((m.areas["bank"].min, m.areas["bank"].max), (min, max));
    // About 1350..1650 m east and 1550..1850 m north of the origin.
    assert!(
        (min[0] - 1350.0).abs() < 15.0 && (max[1] - 1850.0).abs() < 15.0,
        "{min:?} {max:?}"
    );
    let from_file = areas_from_geojson(&d.join("charts/areas.geojson"), &O, [0.0, 150.0]).unwrap();
    assert_eq!(m.areas["reef"].min, from_file[0].min);
    assert_eq!(m.areas["reef"].max, from_file[0].max);
    assert_eq!(m.areas["reef"].polygon, from_file[0].polygon);
    assert_eq!(m.areas["reef"].max[2], 80.0, "the feature's own depth wins");
    assert_eq!(m.areas["wreck"].max[2], 150.0, "the file's default depth");
    // Polygon features are their true outlines (5 and 3 vertices, the closing position
    // dropped): nothing is approximated, so nothing is warned about.
    assert_eq!(m.areas["reef"].polygon.as_ref().map(Vec::len), Some(5));
    assert_eq!(m.areas["wreck"].polygon.as_ref().map(Vec::len), Some(3));
    assert!(
        !m.warnings.iter().any(|w| w.contains("bounding box")),
        "{:?}",
        m.warnings
    );
    // A charted mission without a navigation uncertainty is warned about too.
    assert!(
        m.warnings
            .iter()
            .any(|w| w.contains("vehicle.nav_uncertainty is 0")),
        "{:?}",
        m.warnings
    );

    // `check` shows the warning and the resolved boxes; the spec compiles over them.
    let out = auvplan::check::check_mission(&path).unwrap();
    assert!(out.satisfiable());
    assert!(out.summary.contains("warning    "), "{}", out.summary);
    assert!(out.summary.contains("bank"), "{}", out.summary);
}

#[test]
fn chart_areas_are_planned_like_local_ones() {
    let d = dir("plan");
    let path = write(&d, &mission(AREAS, true));
    let out = auvplan::plan::plan_file(&path.to_string_lossy(), Some(3), None)
        .unwrap_or_else(|e| panic!("{}", e.message));
    assert_eq!(out.json["status"], "solved");
    let visited: std::collections::BTreeSet<String> = out.json["states"]
        .as_array()
        .unwrap()
        .iter()
        .flat_map(|s| s["label"].as_array().unwrap().clone())
        .map(|l| l.as_str().unwrap().to_string())
        .collect();
    assert!(
        ["bank", "reef", "wreck"]
            .iter()
            .all(|a| visited.contains(*a)),
        "{visited:?}"
    );
}

fn problems(e: MissionError) -> Vec<(String, Option<usize>, String)> {
    e.problems()
        .iter()
        .map(|p| (p.field.clone(), p.at.map(|a| a.line), p.message.clone()))
        .collect()
}

#[test]
fn chart_areas_need_the_origin() {
    let d = dir("no-origin");
    let path = write(&d, &mission(AREAS, false));
    let e = load_mission_file(&path).unwrap_err();
    let text = e.to_string();
    let p = problems(e);
    assert_eq!(p.len(), 2, "{text}");
    assert_eq!(p[0].0, "areas.bank");
    assert!(p[0].2.contains("needs world.origin"), "{text}");
    assert_eq!(p[1].0, "area_files[0]");
    assert!(p[1].1.is_some(), "located in the file: {text}");
    assert!(text.contains("mission.toml:"), "names the file: {text}");
}

#[test]
fn bad_chart_areas_name_the_field_and_what_was_expected() {
    let d = dir("bad");
    // A mix of the two forms.
    let mixed = "[areas]\nbank = { min = [0.0, 0.0, 0.0], lat = [36.86, 36.87] }\n";
    let e = load_mission_file(&write(&d, &mission(mixed, true))).unwrap_err();
    let p = problems(e);
    assert_eq!(p[0].0, "areas.bank");
    assert!(p[0].2.contains("not a mix"), "{p:?}");
    // Latitudes the wrong way round.
    let flipped =
        "[areas]\nbank = { lat = [36.87, 36.86], lon = [-75.96, -75.95], depth = [0.0, 9.0] }\n";
    let text = mission(flipped, true);
    let bank_line = text.lines().position(|l| l.starts_with("bank = ")).unwrap() + 1;
    let e = load_mission_file(&write(&d, &text)).unwrap_err();
    let p = problems(e);
    assert_eq!(p[0].0, "areas.bank");
    assert_eq!(p[0].1, Some(bank_line), "{p:?}");
    assert!(
        p[0].2.contains("lat = [36.87, 36.86]") && p[0].2.contains("min <= max"),
        "{p:?}"
    );
    // A missing file and a broken one: the file's key, then the GeoJSON field at fault.
    let missing = "[[area_files]]\nfile = \"charts/none.geojson\"\ndepth = [0.0, 1.0]\n";
    let e = load_mission_file(&write(&d, &mission(missing, true))).unwrap_err();
    let p = problems(e);
    assert_eq!(p[0].0, "area_files[0].file");
    assert!(
        p[0].2.contains("none.geojson") && p[0].2.contains("cannot read"),
        "{p:?}"
    );
    std::fs::write(
        d.join("charts/broken.geojson"),
        r#"{"type":"FeatureCollection","features":[{"type":"Feature","properties":{},
        "geometry":{"type":"Polygon","coordinates":[]}}]}"#,
    )
    .unwrap();
    let broken = "[[area_files]]\nfile = \"charts/broken.geojson\"\ndepth = [0.0, 1.0]\n";
    let e = load_mission_file(&write(&d, &mission(broken, true))).unwrap_err();
    let p = problems(e);
    assert!(p[0].2.contains("features[0].properties.name"), "{p:?}");
    // The same name twice.
    let twice = "[areas]\nreef = { min = [0.0, 0.0, 0.0], max = [9.0, 9.0, 9.0] }\n\
                 [[area_files]]\nfile = \"charts/areas.geojson\"\ndepth = [0.0, 1.0]\n";
    let e = load_mission_file(&write(&d, &mission(twice, true))).unwrap_err();
    let p = problems(e);
    assert_eq!(p[0].0, "area_files[0]");
    assert!(p[0].2.contains("area `reef` is already named"), "{p:?}");
}

#[test]
fn an_area_file_that_is_not_a_small_regular_file_is_refused() {
    let d = dir("device");
    let dev = "[[area_files]]\nfile = \"/dev/zero\"\ndepth = [0.0, 1.0]\n";
    let e = load_mission_file(&write(&d, &mission(dev, true))).unwrap_err();
    let p = problems(e);
    assert_eq!(p[0].0, "area_files[0].file");
    assert!(p[0].2.contains("not a regular file"), "{p:?}");
}
