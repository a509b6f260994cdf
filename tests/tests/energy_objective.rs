//! Speed choice and energy (issue 18): the starter mission with a battery added plans
//! under `objective = "energy"` with less energy than under `"time"`, every plan
//! re-simulated by the core verifier and accepted by the DFA; a battery too small is
//! refused naming energy (on the command line: `errors_cli`); a mission without the new keys keeps the time objective.

use std::path::{Path, PathBuf};

use auvplan::plan::{PlanRun, build_tables, decode_tables, plan_tables, status_text};
use auvplan::schema::ObjectiveKind;
use auvplan_core::planner::{OBJECTIVE_ENERGY, OBJECTIVE_TIME, PlannerStatus};

const STARTER: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../missions/starter.toml");

/// The starter with `vehicle_keys` added to `[vehicle]` and `planner_keys` to
/// `[planner]`, written beside the test's other files.
fn starter_with(tag: &str, vehicle_keys: &str, planner_keys: &str) -> PathBuf {
    let text = std::fs::read_to_string(STARTER).unwrap();
    let text = text.replace("\ndt = 1.0", &format!("\ndt = 1.0\n{vehicle_keys}"));
    let text = text.replace("\n[planner]\n", &format!("\n[planner]\n{planner_keys}\n"));
    assert!(text.contains(vehicle_keys) && text.contains(planner_keys));
    let dir = std::env::temp_dir().join(format!("auvplan-energy-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(format!("starter-{tag}.toml"));
    std::fs::write(&path, text).unwrap();
    path
}

fn mission(path: &Path) -> auvplan::mission::Mission {
    auvplan::plan::load_mission(path.to_str().unwrap()).unwrap()
}

/// Plans `path` and re-verifies the plan from the decoded tables; returns the run and
/// the compiled objective.
fn plan_verified(path: &Path) -> (PlanRun, u8) {
    let m = mission(path);
    let t = build_tables(&m, None).unwrap();
    let run = plan_tables(&t.bytes, None, 120.0).unwrap();
    assert_eq!(run.status, PlannerStatus::Solved, "{}", status_text(&run));
    let d = decode_tables(&t.bytes).unwrap();
    auvplan::plan::verify_plan(&d, &d.params, &run.steps).unwrap();
    assert!(
        d.dfa()
            .unwrap()
            .is_accepting(run.steps.last().unwrap().dfa_state)
    );
    // The reported energy is the power model over the plan's speeds.
    let e: f64 = run
        .steps
        .windows(2)
        .map(|w| {
            f64::from(
                d.params
                    .step_energy_j(w[0].state.speed_mps, w[1].state.speed_mps),
            )
        })
        .sum::<f64>()
        / 3600.0;
    assert!(
        (e - f64::from(run.cost.energy_wh)).abs() < 1.0e-3 * e,
        "{e} vs {}",
        run.cost.energy_wh
    );
    if let Some(b) = d.params.energy_budget_j() {
        assert!(e * 3600.0 <= f64::from(b));
    }
    (run, d.settings.objective)
}

#[test]
fn energy_objective_uses_less_energy_than_time_on_the_starter() {
    // The battery alone makes energy the default objective.
    let by_energy = starter_with("energy", "energy_wh = 500.0", "");
    assert_eq!(
        auvplan::pipeline::objective_of(&mission(&by_energy)),
        ObjectiveKind::Energy
    );
    let by_time = starter_with("time", "energy_wh = 500.0", "objective = \"time\"");
    let (e, oe) = plan_verified(&by_energy);
    let (t, ot) = plan_verified(&by_time);
    assert_eq!((oe, ot), (OBJECTIVE_ENERGY, OBJECTIVE_TIME));
    assert!(
        e.cost.energy_wh < t.cost.energy_wh,
        "energy {:?} vs time {:?}",
        e.cost,
        t.cost
    );
    // Time buys its speed with energy: the energy plan is slower.
    assert!(e.cost.duration_s > t.cost.duration_s);
    // Under energy most steps fly near cruise, not at max_speed.
    let fast = |r: &PlanRun| r.steps.iter().filter(|s| s.helm.speed_mps > 2.4).count();
    assert!(fast(&e) < fast(&t), "{} vs {}", fast(&e), fast(&t));
}

#[test]
fn a_battery_too_small_is_refused_naming_energy() {
    let path = starter_with("small", "energy_wh = 2.0", "");
    let m = mission(&path);
    let t = build_tables(&m, None).unwrap();
    let run = plan_tables(&t.bytes, None, 60.0).unwrap();
    assert_eq!(run.status, PlannerStatus::EnergyExceeded);
    let text = status_text(&run);
    assert!(text.contains("energy"), "{text}");
    assert!(text.contains("energy_wh"), "{text}");
}

#[test]
fn missions_without_energy_keys_keep_the_time_objective() {
    let m = mission(Path::new(STARTER));
    assert_eq!(auvplan::pipeline::objective_of(&m), ObjectiveKind::Time);
    let t = build_tables(&m, None).unwrap();
    let d = decode_tables(&t.bytes).unwrap();
    assert_eq!(d.settings.objective, OBJECTIVE_TIME);
    assert_eq!(d.params.energy_wh, None);
    // Energy is still reported, with the default power model.
    let run = plan_tables(&t.bytes, None, 120.0).unwrap();
    assert_eq!(run.status, PlannerStatus::Solved);
    assert!(run.cost.energy_wh > 0.0);
    let lo = run.cost.duration_s * 30.0 / 3600.0;
    assert!(run.cost.energy_wh > lo, "{:?}", run.cost);
}
