//! The realistic starter mission, end to end: GEBCO-shaped bathymetry and HYCOM-shaped
//! currents imported, the mission planned and verified, and every export written and
//! read back.

use auvplan::export::{Format, export, parse_plan};
use auvplan_core::planner::PlannerStatus;

const MISSION: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../missions/real-data/realistic.toml"
);

#[test]
fn realistic_mission_imports_plans_and_exports() {
    let out = auvplan::plan::plan_file(MISSION, Some(3), Some(60.0)).expect("plans");
    assert_eq!(
        out.run.status,
        PlannerStatus::Solved,
        "{}",
        auvplan::plan::status_text(&out.run)
    );
    let text = serde_json::to_string(&out.json).unwrap();
    let plan = parse_plan(&text).unwrap();
    // The recovery point ends the plan.
    let last = plan.states.last().unwrap();
    assert!(
        (last.x - 150.0).abs() < 10.0 && (last.y - 1500.0).abs() < 10.0,
        "{last:?}"
    );
    // Every area was visited on the way.
    for area in ["bank", "slope", "trough"] {
        assert!(
            plan.states
                .iter()
                .any(|s| s.label.iter().any(|l| l == area)),
            "{area} never visited"
        );
    }
    for f in [
        Format::Moos,
        Format::QgcWpl,
        Format::QgcPlan,
        Format::Geojson,
        Format::Csv,
    ] {
        let e = export(&plan, f).unwrap_or_else(|e| panic!("{f:?}: {e}"));
        assert!(!e.text.is_empty(), "{f:?}");
    }
    let geo: serde_json::Value =
        serde_json::from_str(&export(&plan, Format::Geojson).unwrap().text).unwrap();
    let coords = geo["features"][0]["geometry"]["coordinates"]
        .as_array()
        .unwrap();
    // Longitude first (RFC 7946), near the mission's origin.
    let p = coords[0].as_array().unwrap();
    assert!((p[0].as_f64().unwrap() + 75.98).abs() < 0.05);
    assert!((p[1].as_f64().unwrap() - 36.85).abs() < 0.05);
}
