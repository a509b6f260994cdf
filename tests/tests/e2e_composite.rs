//! Thirty areas end to end: `auvplan run missions/coverage-30.toml` on the `medium`
//! vehicle. The spec compiles to a composite automaton (thirty parts, a 30-bit tuple);
//! the vehicle tracks the tuple and re-plans from it. The driven trace is judged by the
//! spec's own semantics (every area entered), apart from the run's summary, and the
//! vehicle's static budget is the medium profile's, within 8 MiB.

mod e2e_support;

use e2e_support::{run_ok, scratch, vehicle};

const C30: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../missions/coverage-30.toml");

#[test]
fn thirty_areas_fly_on_the_medium_vehicle_and_every_area_is_entered() {
    let out = scratch("run-c30");
    let (summary, _) = run_ok(
        &[C30, "--profile", "medium", "--vehicle", &vehicle("c30")],
        &out,
    );
    assert_eq!(summary["satisfied"], true, "{summary}");
    assert_eq!(summary["firmware_profile"], "medium", "{summary}");
    let budget = summary["firmware_static_bytes"].as_u64().unwrap();
    assert!(budget <= 8 << 20, "static budget {budget} B");
    let plan: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("plan.json")).unwrap()).unwrap();
    assert_eq!(
        plan["automaton"]["kind"], "composite",
        "{}",
        plan["automaton"]
    );

    // The spec is the conjunction of `F a` over every area: it holds on a trace that
    // enters each area at least once.
    let m = auvplan::mission::load_mission(std::path::Path::new(C30)).unwrap();
    let names: Vec<&str> = m.areas.keys().map(String::as_str).collect();
    assert_eq!(names.len(), 30);
    let want: Vec<String> = names.iter().map(|a| format!("F {a}")).collect();
    let mut got: Vec<&str> = m.spec.split('&').map(str::trim).collect();
    let mut want_sorted: Vec<&str> = want.iter().map(String::as_str).collect();
    got.sort_unstable();
    want_sorted.sort_unstable();
    assert_eq!(got, want_sorted, "the mission's spec changed");

    let csv = std::fs::read_to_string(out.join("trace.csv")).unwrap();
    let mut lines = csv.lines();
    assert!(
        lines
            .next()
            .unwrap()
            .starts_with("t,x,y,depth,heading,speed,label")
    );
    let v = m.vehicle.as_ref().unwrap();
    let (mut seen, mut band, mut rows) = (0u64, false, 0);
    for line in lines {
        let cols: Vec<&str> = line.split(',').collect();
        for a in cols[6].split(';').filter(|s| !s.is_empty()) {
            seen |= 1u64 << names.iter().position(|n| n == &a).expect("known area");
        }
        let altitude: f64 = cols[8].parse().unwrap();
        band |= altitude <= v.altitude[1];
        if band {
            assert!(
                altitude >= v.altitude[0] - 0.5,
                "altitude {altitude} at {line}"
            );
        }
        rows += 1;
    }
    assert!(rows > 1000, "trace too short: {rows} rows");
    let missed: Vec<&str> = (0..30)
        .filter(|i| seen >> i & 1 == 0)
        .map(|i| names[i])
        .collect();
    assert!(missed.is_empty(), "areas never entered: {missed:?}");
}
