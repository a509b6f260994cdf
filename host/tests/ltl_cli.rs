//! `auvplan dfa`: outputs and exit statuses.

use std::process::Command;

fn run(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_auvplan"))
        .args(args)
        .output()
        .unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn hoa_output() {
    let (code, out, _) = run(&["dfa", "F a & F b", "--format", "hoa"]);
    assert_eq!(code, 0);
    for line in [
        "HOA: v1",
        "States: 5",
        "Start: 0",
        "AP: 3 \"a\" \"b\" \"alive\"",
        "acc-name: Buchi",
        "Acceptance: 1 Inf(0)",
        "--BODY--",
        "State: 3",
        "[0&!1&2] 2",
        "[2] 3",
        "[!2] 4",
        "State: 4 {0}",
        "--END--",
    ] {
        assert!(out.lines().any(|l| l == line), "missing {line:?} in\n{out}");
    }
}

#[test]
fn text_and_dot_output() {
    let (code, out, _) = run(&["dfa", "F a & F b"]);
    assert_eq!(code, 0);
    assert!(out.contains("states: 4"), "{out}");
    assert!(out.contains("a & !b -> 2"), "{out}");
    let (code, out, _) = run(&["dfa", "a U b", "--format", "dot"]);
    assert_eq!(code, 0);
    assert!(out.starts_with("digraph"), "{out}");
    assert!(out.contains("doublecircle"), "{out}");
}

#[test]
fn malformed_formula_exits_2_with_column_and_caret() {
    let (code, _, err) = run(&["dfa", "F a & )"]);
    assert_eq!(code, 2);
    assert!(err.contains("column 7"), "{err}");
    assert!(err.contains("expected an operand"), "{err}");
    assert!(err.contains("\n        ^"), "{err}");
}

#[test]
fn unsatisfiable_spec_prints_the_dfa_and_exits_1() {
    let (code, out, err) = run(&["dfa", "F a & G !a"]);
    assert_eq!(code, 1);
    assert!(out.contains("states: 1"), "{out}");
    assert!(err.contains("unsatisfiable"), "{err}");
}

#[test]
fn too_many_propositions_exits_2_naming_the_limit() {
    let text: Vec<String> = (0..65).map(|i| format!("F p{i}")).collect();
    let (code, _, err) = run(&["dfa", &text.join(" & ")]);
    assert_eq!(code, 2);
    assert!(err.contains("MAX_PROPS") && err.contains("64"), "{err}");
}

#[test]
fn a_product_too_large_exits_2_saying_how_the_spec_splits() {
    let text: Vec<String> = (1..=20).map(|i| format!("F a{i}")).collect();
    let (code, out, err) = run(&["dfa", "--format", "hoa", &text.join(" & ")]);
    assert_eq!(code, 2, "{out}");
    assert!(err.contains("20 parts over disjoint propositions"), "{err}");
    assert!(err.contains("2^20 states"), "{err}");
}

#[test]
fn parts_print_one_automaton_each_that_step_as_the_whole_spec() {
    let text: Vec<String> = (1..=20).map(|i| format!("F a{i}")).collect();
    let (code, out, err) = run(&["dfa", "--parts", "--format", "hoa", &text.join(" & ")]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(out.matches("--END--").count(), 20, "{out}");
    assert!(out.contains("name: \"part 20 of 20, over a20\""), "{out}");
    // Each `F ai` part: waiting, done, and the LTLf end-of-word sink.
    assert_eq!(out.matches("States: 3").count(), 20);
    let (code, out, _) = run(&["dfa", "--parts", "F a & G !k & F (b & F c)"]);
    assert_eq!(code, 0);
    assert!(out.contains("part 3 of 3, over b c"), "{out}");
    // An unsatisfiable part makes the whole spec unsatisfiable.
    let (code, _, err) = run(&["dfa", "--parts", "F a & (b & !b)"]);
    assert_eq!(code, 1, "{err}");
}

/// `check` on 30 areas in a 3 km world: the compiler takes the composite automaton,
/// says so, and builds the core's section in well under the single DFA's BDD blow-up.
#[test]
fn check_says_the_compiler_takes_the_parts_for_thirty_areas() {
    let dir = std::env::temp_dir().join(format!("auvplan-wide-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("coverage-30.toml");
    std::fs::write(&path, auvplan::mission::generate::wide_coverage_mission(30)).unwrap();
    let p = path.to_str().unwrap();
    let (code, out, err) = run(&["check", p]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("automaton: composite"), "{out}");
    assert!(out.contains("30 parts over disjoint propositions"), "{out}");
    assert!(out.contains("a tuple of 30 bits"), "{out}");
    assert!(out.contains("the vehicle tracks the tuple"), "{out}");
    // `plan` flies it over the tuples (plan.json says so).
    let json = dir.join("p.json");
    let (code, _, err) = run(&["plan", p, "--out", json.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(v["status"], "solved", "{}", v["status"]);
    assert_eq!(v["automaton"]["kind"], "composite");
    assert_eq!(v["automaton"]["parts"], 30);
    assert!(v["automaton"]["tuples_reached"].as_u64().unwrap() > 30);
    // Ten areas fit one DFA, and check says that too.
    let ten = dir.join("coverage-10.toml");
    std::fs::write(&ten, auvplan::mission::generate::wide_coverage_mission(10)).unwrap();
    let (code, out, err) = run(&["check", ten.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("automaton: the single DFA"), "{out}");
    // Fifteen: the compiler builds the single DFA (2^15 states) but the core holds
    // 8,192, so the parts are taken, and `plan` flies them.
    let fifteen = dir.join("coverage-15.toml");
    std::fs::write(
        &fifteen,
        auvplan::mission::generate::wide_coverage_mission(15),
    )
    .unwrap();
    let (code, out, err) = run(&["check", fifteen.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("automaton: composite"), "{out}");
    assert!(out.contains("MAX_DFA_STATES"), "{out}");
    let json = dir.join("p15.json");
    let (code, _, err) = run(&[
        "plan",
        fifteen.to_str().unwrap(),
        "--out",
        json.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}
