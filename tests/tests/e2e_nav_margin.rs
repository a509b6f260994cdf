//! Navigation margins end to end: the starter mission with `nav_uncertainty = 3` run
//! with 1 m of navigation noise (a third of it). The vehicle believes its navigation,
//! so the truth satisfies the spec only if the plan and the firmware's acceptance left
//! room for the error. The truth (the simulator's track) is judged here on its own:
//! the mission file's area boxes, the host compiler's DFA.

mod e2e_support;

use e2e_support::{run_ok, scratch, vehicle};

const STARTER: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../missions/starter.toml");

#[test]
fn truth_satisfies_the_spec_under_navigation_noise() {
    let dir = scratch("nav-margin");
    let text = std::fs::read_to_string(STARTER).unwrap();
    let text = text.replace(
        "\nclearance = 5.0",
        "\nnav_uncertainty = 3.0\nclearance = 5.0",
    );
    assert!(text.contains("nav_uncertainty = 3.0"));
    let mission = dir.join("starter-nav.toml");
    std::fs::write(&mission, &text).unwrap();

    let m = auvplan::mission::load_mission(&mission).unwrap();
    let names: Vec<&str> = m.areas.keys().map(String::as_str).collect();
    let boxes: Vec<([f64; 3], [f64; 3])> = m.areas.values().map(|a| (a.min, a.max)).collect();
    let f = auvplan::ltl::parse(&m.spec).unwrap();
    let letters: Vec<u64> = (0..1u64 << names.len()).collect();
    let dfa = auvplan::ltl::compile_over(&f, &names, &letters, &Default::default()).unwrap();

    for seed in 1..=10 {
        let out = dir.join(format!("seed{seed}"));
        let seed_s = seed.to_string();
        let mission_s = mission.display().to_string();
        let args = [
            mission_s.as_str(),
            "--seed",
            &seed_s,
            "--nav-noise",
            "1",
            "--vehicle",
            &vehicle("navm"),
        ];
        let (summary, stdout) = run_ok(&args, &out);
        assert_eq!(summary["satisfied"], true, "seed {seed}: {stdout}");

        // The truth's own labels from its positions.
        let csv = std::fs::read_to_string(out.join("trace.csv")).unwrap();
        let mut z = dfa.initial();
        let mut accepted = false;
        for line in csv.lines().skip(1) {
            let c: Vec<f64> = line
                .split(',')
                .take(4)
                .map(|v| v.parse().unwrap())
                .collect();
            let p = [c[1], c[2], c[3]];
            let label = boxes
                .iter()
                .enumerate()
                .filter(|(_, (lo, hi))| (0..3).all(|k| lo[k] <= p[k] && p[k] <= hi[k]))
                .fold(0u64, |l, (i, _)| l | 1 << i);
            z = dfa.step(z, label).unwrap();
            accepted |= dfa.is_accepting(z);
        }
        assert!(
            accepted,
            "seed {seed}: the true track does not satisfy the spec"
        );
    }
}
