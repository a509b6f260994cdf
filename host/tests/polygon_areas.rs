//! Polygon areas end to end: a mission with a concave area whose bounding box's
//! empty notch faces the start, and a triangle from the chart. Every state the plan
//! labels with an area is checked here, in f64 and apart from the core, to lie inside
//! the true outline by the navigation margin; the drawings and the GeoJSON carry the
//! outlines.

mod plan_common;

use std::path::{Path, PathBuf};

use auvplan::export::PlanFile;
use auvplan::geo::LocalFrame;
use auvplan::mission::Origin;

const ORIGIN: Origin = Origin {
    lat: 36.85,
    lon: -75.98,
};

/// The L: [40, 80]^2 without its south-west quarter [40, 60]^2, which faces the start.
const ELL: [[f64; 2]; 6] = [
    [60.0, 40.0],
    [80.0, 40.0],
    [80.0, 80.0],
    [40.0, 80.0],
    [40.0, 60.0],
    [60.0, 60.0],
];

/// The triangle, in local metres; the mission gives it from the chart.
const TRI: [[f64; 2]; 3] = [[90.0, 10.0], [115.0, 10.0], [100.0, 35.0]];

fn mission_dir() -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join("polygon_areas");
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn mission_text() -> String {
    let base = include_str!("../../missions/test-worlds/swept-path.toml");
    let frame = LocalFrame::new(&ORIGIN);
    let tri: Vec<String> = TRI
        .iter()
        .map(|p| {
            let (lat, lon) = frame.to_geo(p[0], p[1]);
            format!("[{lat:.9}, {lon:.9}]")
        })
        .collect();
    let ell: Vec<String> = ELL
        .iter()
        .map(|p| format!("[{}, {}]", p[0], p[1]))
        .collect();
    base.replace("spec = \"F true\"", "spec = \"F ell & F tri\"")
        .replace(
            "depth = [0.0, 40.0]\n",
            "depth = [0.0, 40.0]\norigin = { lat = 36.85, lon = -75.98 }\n",
        )
        .replace("clearance = 0.0", "clearance = 0.0\nnav_uncertainty = 1.5")
        + &format!(
            "\n[areas]\nell = {{ polygon = [{}], depth = [0.0, 40.0] }}\n\
             tri = {{ polygon_latlon = [{}], depth = [0.0, 40.0] }}\n",
            ell.join(", "),
            tri.join(", ")
        )
}

#[test]
fn visits_lie_inside_the_true_outlines_by_the_navigation_margin() {
    let path = mission_dir().join("polygons.toml");
    std::fs::write(&path, mission_text()).unwrap();
    let checked = auvplan::mission::load_valid_mission(&path).unwrap_or_else(|e| panic!("{e}"));
    let tri = checked.file.mission.areas["tri"].polygon.clone().unwrap();
    for (got, want) in tri.iter().zip(TRI) {
        assert!(
            (got[0] - want[0]).abs() < 0.01 && (got[1] - want[1]).abs() < 0.01,
            "{got:?}"
        );
    }
    let mut labelled = 0;
    for seed in 1..=3 {
        let out = auvplan::plan::plan_file(&path.to_string_lossy(), Some(seed), None)
            .unwrap_or_else(|e| panic!("{}", e.message));
        assert_eq!(out.json["status"], "solved", "seed {seed}");
        let mut seen = [false; 2];
        for s in out.json["states"].as_array().unwrap() {
            let p = [s["x"].as_f64().unwrap(), s["y"].as_f64().unwrap()];
            for l in s["label"].as_array().unwrap() {
                let (k, poly): (usize, &[[f64; 2]]) = match l.as_str().unwrap() {
                    "ell" => (0, &ELL),
                    "tri" => (1, &TRI),
                    other => panic!("unexpected label {other}"),
                };
                let d = plan_common::polygon_signed_distance(poly, p);
                // f32 tables and f64 here: a millimetre of rounding.
                assert!(
                    d <= -1.5 + 5e-3,
                    "seed {seed}: {l} at {p:?} is {d} m from the outline"
                );
                seen[k] = true;
                labelled += 1;
            }
        }
        assert_eq!(seen, [true, true], "seed {seed}: both areas visited");
        // The drawing shows the outlines, not their boxes.
        let outlines = out.svg.matches("<path d=\"M").count();
        assert!(outlines >= 2, "seed {seed}: {outlines} outlines drawn");
        // plan.json carries the outline; the GeoJSON export writes it as the ring.
        let plan: PlanFile = serde_json::from_value(out.json.clone()).unwrap();
        let ell = plan.areas.iter().find(|a| a.name == "ell").unwrap();
        assert_eq!(ell.polygon.as_ref().map(Vec::len), Some(6));
        let g: serde_json::Value = serde_json::from_str(&auvplan::export::geojson::to_geojson(
            &plan,
            &LocalFrame::new(&ORIGIN),
        ))
        .unwrap();
        let ring = g["features"]
            .as_array()
            .unwrap()
            .iter()
            .find(|f| f["properties"]["name"] == "ell")
            .map(|f| f["geometry"]["coordinates"][0].as_array().unwrap().len());
        assert_eq!(ring, Some(7), "six vertices and the closing one");
    }
    assert!(labelled > 0);
}

#[test]
fn render_draws_polygon_areas_and_obstacles() {
    let text = mission_text().replace(
        "[areas]",
        "[[world.obstacles]]\npolygon = [[20.0, 90.0], [35.0, 95.0], [25.0, 110.0]]\n\
         depth = [0.0, 40.0]\n\n[areas]",
    );
    let path = mission_dir().join("render.toml");
    std::fs::write(&path, text).unwrap();
    let checked = auvplan::mission::load_valid_mission(&path).unwrap_or_else(|e| panic!("{e}"));
    let svg = auvplan::render::render_svg(&checked, 0.0).unwrap();
    // Two areas and the obstacle, each a closed path of its vertices.
    let paths = svg.matches("<path d=\"M").count();
    assert!(paths >= 3, "{paths} outline paths");
    let summary = auvplan::check::check_mission(&path).unwrap().summary;
    assert!(summary.contains("polygon of 3 vertices"), "{summary}");
}
