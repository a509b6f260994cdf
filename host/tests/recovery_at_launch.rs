//! A recovery point at, beside and near the launch point: the tables validate (no
//! zero-length roadmap edge between coincident anchors) and the plan ends there.

use auvplan::mission::{Mission, PointSpec};
use auvplan::plan::{build_tables, decode_tables, plan_tables};
use auvplan_core::planner::PlannerStatus;

fn starter() -> Mission {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../missions/starter.toml");
    toml::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

#[test]
fn recovery_on_near_and_inside_the_start_region_compiles_and_plans() {
    let m0 = starter();
    let v = m0.vehicle.as_ref().unwrap();
    let (sx, sy) = (v.start.x, v.start.y);
    // On the start; a float step away; 0.5 m and 5 m away (one roadmap vertex's
    // region, whose vertices are about 50 m apart); 20 m away.
    for (dx, dy) in [
        (0.0, 0.0),
        (1.0e-4, 0.0),
        (0.5, -0.5),
        (5.0, 3.0),
        (20.0, 15.0),
    ] {
        let mut m = m0.clone();
        let r = PointSpec {
            x: sx + dx,
            y: sy + dy,
            by: None,
        };
        m.vehicle.as_mut().unwrap().recovery = Some(r.clone());
        let t = build_tables(&m, None).unwrap_or_else(|e| panic!("recovery {r:?}: {e}"));
        let d = decode_tables(&t.bytes).unwrap_or_else(|e| panic!("recovery {r:?}: {e}"));
        let run = plan_tables(&t.bytes, None, 60.0).unwrap();
        assert_eq!(
            run.status,
            PlannerStatus::Solved,
            "recovery {r:?}: {:?}",
            run.stats
        );
        let last = run.steps.last().unwrap();
        assert!(d.dfa().unwrap().is_accepting(last.dfa_state));
        let gap =
            ((last.state.x_m as f64 - r.x).powi(2) + (last.state.y_m as f64 - r.y).powi(2)).sqrt();
        assert!(
            gap <= d.settings.reach_radius_m as f64 + 1e-3,
            "recovery {r:?}: the plan ends {gap} m from it"
        );
    }
}
