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
