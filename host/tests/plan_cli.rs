//! `auvplan plan` end to end: plan.json fields, the SVG, exit statuses.

mod plan_common;

use std::process::Command;

use plan_common::{Spec, ompl};

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_auvplan"))
}

#[test]
fn plan_writes_plan_json_and_svg() {
    let dir = std::env::temp_dir().join(format!("auvplan-plan-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let m = ompl(Spec::Coverage, 3, 1);
    let mission = dir.join("m.toml");
    std::fs::write(&mission, toml::to_string(&m).unwrap()).unwrap();
    let out = dir.join("plan.json");
    let svg = dir.join("plan.svg");
    let o = bin()
        .args([
            "plan",
            mission.to_str().unwrap(),
            "--seed",
            "3",
            "--out",
            out.to_str().unwrap(),
            "--svg",
            svg.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    assert_eq!(v["status"], "solved");
    assert_eq!(v["mission"], m.name.as_str());
    for k in [
        "planning_time_s",
        "cost",
        "stats",
        "states",
        "helm",
        "waypoints",
        "areas",
        "lower_bound",
    ] {
        assert!(!v[k].is_null(), "missing {k}");
    }
    let states = v["states"].as_array().unwrap();
    assert!(states.len() > 10);
    for k in [
        "t",
        "x",
        "y",
        "depth",
        "heading",
        "speed",
        "label",
        "dfa_state",
    ] {
        assert!(!states[0][k].is_null(), "state missing {k}");
    }
    let seen: std::collections::BTreeSet<String> = states
        .iter()
        .flat_map(|s| {
            s["label"]
                .as_array()
                .unwrap()
                .iter()
                .map(|l| l.as_str().unwrap().to_string())
        })
        .collect();
    assert_eq!(seen.len(), 3, "{seen:?}");
    assert!(
        v["cost"]["duration_s"].as_f64().unwrap()
            >= v["lower_bound"]["duration_s"].as_f64().unwrap()
    );
    assert!(std::fs::read_to_string(&svg).unwrap().starts_with("<svg"));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn bad_input_exits_2_and_unsatisfiable_exits_1() {
    let dir = std::env::temp_dir().join(format!("auvplan-plan-cli-bad-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let bad = dir.join("bad.toml");
    std::fs::write(&bad, "name = 3\n").unwrap();
    let o = bin()
        .args(["plan", bad.to_str().unwrap()])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("bad.toml"));
    let mut m = ompl(Spec::Coverage, 2, 1);
    m.spec = "F a1 & G !a1".into();
    let f = dir.join("unsat.toml");
    std::fs::write(&f, toml::to_string(&m).unwrap()).unwrap();
    let out = dir.join("p.json");
    let o = bin()
        .args(["plan", f.to_str().unwrap(), "--out", out.to_str().unwrap()])
        .output()
        .unwrap();
    assert_eq!(
        o.status.code(),
        Some(1),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    std::fs::remove_dir_all(&dir).ok();
}

/// `[planner] guide = "lead"` plans with the prior work's lead from the CLI; the tables
/// carry the guide, and the plan still passes the verifier (status "solved").
#[test]
fn lead_guide_from_the_mission_file() {
    let dir = std::env::temp_dir().join(format!("auvplan-plan-lead-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut m = ompl(Spec::Sequence, 4, 2);
    m.planner.guide = auvplan::mission::GuideKind::Lead;
    m.planner.lead_every = Some(50);
    let mission = dir.join("lead.toml");
    std::fs::write(&mission, toml::to_string(&m).unwrap()).unwrap();
    let built = auvplan::plan::build_tables(&m, None).unwrap();
    let d = auvplan::plan::decode_tables(&built.bytes).unwrap();
    assert_eq!(d.settings.guide, auvplan_core::planner::GUIDE_LEAD);
    assert_eq!(d.settings.lead_every, 50);
    let out = dir.join("plan.json");
    let o = bin()
        .args([
            "plan",
            mission.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    assert_eq!(v["status"], "solved");

    // The vehicle holds the class guide's storage only: `run` refuses before starting.
    let o = bin()
        .args([
            "run",
            mission.to_str().unwrap(),
            "--out",
            dir.join("run").to_str().unwrap(),
        ])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("planner.guide = \"lead\"") && err.contains("expected guide = \"classes\""),
        "{err}"
    );

    // lead_every without the lead guide, and out of range, are mission errors.
    for (guide, every, want) in [
        ("classes", 10, "expected guide = \"lead\""),
        ("lead", 0, "expected 1..=65535"),
    ] {
        let text = format!(
            "{}\n",
            toml::to_string(&m)
                .unwrap()
                .replace("guide = \"lead\"", &format!("guide = \"{guide}\""))
                .replace("lead_every = 50", &format!("lead_every = {every}"))
        );
        let p = dir.join(format!("bad-{guide}.toml"));
        std::fs::write(&p, text).unwrap();
        let o = bin().args(["check", p.to_str().unwrap()]).output().unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{err}");
        assert!(
            err.contains("planner.lead_every") && err.contains(want),
            "{err}"
        );
    }
}

#[test]
fn inspect_reads_as_sections_with_endurance_and_recovery() {
    let dir = std::env::temp_dir().join(format!("auvplan-inspect-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let tables = dir.join("starter.auvt");
    let starter = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../missions/starter.toml"
    ))
    .unwrap();
    let mission = dir.join("starter-endurance.toml");
    std::fs::write(
        &mission,
        starter.replace(
            "[vehicle]\n",
            "[vehicle]\nendurance = 3600.0\nrecovery = { x = 150.0, y = 900.0 }\n",
        ),
    )
    .unwrap();
    let o = bin()
        .args([
            "compile",
            mission.to_str().unwrap(),
            "-o",
            tables.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let o = bin()
        .args(["inspect", tables.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = String::from_utf8_lossy(&o.stdout);
    for line in [
        "vehicle:",
        "  endurance        3600 s",
        "  recovery         (150.0, 900.0) m",
        "planner:",
        "  guide            equivalence classes <DFA state, region> (the paper)",
    ] {
        assert!(
            text.lines().any(|l| l == line),
            "missing {line:?} in\n{text}"
        );
    }
    // Human-readable: no Rust debug structs.
    assert!(
        !text.contains("Settings {") && !text.contains("Some("),
        "{text}"
    );
}
