//! Periodic surfacing and dead-reckoning drift (issue 18): the starter with
//! `surface_every` plans with surfacings the planner placed, and its plan, re-simulated
//! by the core verifier, keeps every stretch under water within the limit with each fix
//! a full `surface_for` at the surface, counted here from the plan's depths alone; with
//! `nav_drift` every step keeps the grown margin from the obstacles, measured here from
//! the world's obstacles. Missions without the keys plan as before (`plan_missions`).

use std::path::{Path, PathBuf};

use auvplan::plan::{PlanRun, build_tables, decode_tables, plan_tables, status_text};
use auvplan_core::planner::{PlanStep, PlannerStatus, VerifyErrorKind};

const STARTER: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../missions/starter.toml");

fn starter_with(tag: &str, vehicle_keys: &str) -> PathBuf {
    let text = std::fs::read_to_string(STARTER).unwrap();
    let text = text.replace("\ndt = 1.0", &format!("\ndt = 1.0\n{vehicle_keys}"));
    assert!(text.contains(vehicle_keys));
    let dir = std::env::temp_dir().join(format!("auvplan-surfacing-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(format!("starter-{tag}.toml"));
    std::fs::write(&path, text).unwrap();
    path
}

/// Plans `path`, re-verifies the plan from the decoded tables, and hands both over.
fn plan_verified(path: &Path) -> (PlanRun, auvplan::plan::Decoded<'static>) {
    let m = auvplan::plan::load_mission(path.to_str().unwrap()).unwrap();
    let t = build_tables(&m, None).unwrap();
    let run = plan_tables(&t.bytes, None, 120.0).unwrap();
    assert_eq!(run.status, PlannerStatus::Solved, "{}", status_text(&run));
    let bytes: &'static [u8] = Box::leak(t.bytes.into_boxed_slice());
    let d = decode_tables(bytes).unwrap();
    auvplan::plan::verify_plan(&d, &d.params, &run.steps).unwrap();
    assert!(
        d.dfa()
            .unwrap()
            .is_accepting(run.steps.last().unwrap().dfa_state)
    );
    (run, d)
}

/// Stretches under water (s) and stays at the surface (s), from the depths only.
fn stretches(
    steps: &[PlanStep],
    surface_depth_m: f32,
    surface_for_s: f32,
    dt_s: f32,
) -> (Vec<f32>, Vec<f32>) {
    // Time deeper than the surface depth since the last stay of at least
    // `surface_for_s` (the launch counts as one); shorter stays split nothing.
    let (mut under, mut fixes) = (vec![0.0f32], Vec::new());
    let mut stay = 0.0f32;
    for p in steps.iter().skip(1) {
        if p.state.depth_m <= surface_depth_m {
            stay += dt_s;
            continue;
        }
        if stay + 0.5 * dt_s >= surface_for_s {
            fixes.push(stay);
            under.push(0.0);
        }
        stay = 0.0;
        if let Some(u) = under.last_mut() {
            *u += dt_s;
        }
    }
    under.retain(|u| *u > 0.0);
    (under, fixes)
}

#[test]
fn the_planner_places_surfacings_that_keep_every_stretch_within_the_limit() {
    let (free, d0) = plan_verified(Path::new(STARTER));
    let (under, _) = stretches(&free.steps, 0.5, 20.0, d0.params.dt_s);
    let every = 400.0;
    assert!(
        under.iter().copied().fold(0.0, f32::max) > every,
        "the starter must need a surfacing: {under:?}"
    );

    let path = starter_with("surface", "surface_every = 400.0\nsurface_for = 20.0");
    let (run, d) = plan_verified(&path);
    let (under, fixes) = stretches(&run.steps, 0.5, 20.0, d.params.dt_s);
    assert!(under.len() >= 2, "no surfacing: {under:?}");
    for (k, u) in under.iter().enumerate() {
        assert!(*u <= every, "stretch {k}: {u} s under water");
    }
    // Stretches are split by full fixes only (a shorter stay splits nothing).
    assert_eq!(fixes.len(), under.len() - 1, "fixes {fixes:?}");
    let last = run.steps.last().unwrap().state;
    let ascent_s = last.depth_m / d.params.max_depth_rate_mps;
    assert!(under.last().unwrap() + ascent_s <= every);
    // The same plan against a tighter limit is refused by the verifier, naming it.
    let mut tight = d.params;
    tight.surfacing.every_s = Some(under.iter().copied().fold(0.0, f32::max) - 5.0);
    let e = auvplan::plan::verify_plan(&d, &tight, &run.steps).unwrap_err();
    assert_eq!(e.kind, VerifyErrorKind::FixOverdue);
}

#[test]
fn with_drift_every_step_keeps_the_grown_margin_from_the_obstacles() {
    let drift = 0.05f32;
    let path = starter_with("drift", &format!("nav_drift = {drift}"));
    let (run, d) = plan_verified(&path);
    let margin0 = d.params.clearance_m + d.params.nav_uncertainty_m;
    let mut under_s = 0.0f32;
    let mut closest = f32::INFINITY;
    for p in &run.steps {
        if p.state.depth_m > d.params.surfacing.depth_m {
            under_s += d.params.dt_s;
        }
        let s = p.state;
        let c = d.world.obstacle_clearance_m(s.x_m, s.y_m, s.depth_m) - drift * under_s;
        closest = closest.min(c);
    }
    assert!(closest >= margin0 - 1.0e-2, "{closest} < {margin0}");
    // The grown margin is not the fixed one: the drift grew past a metre here.
    assert!(drift * under_s > 1.0);
}
