//! Known minimal DFA sizes, and equivalent formulas giving isomorphic DFAs.

use auvplan::ltl::{Limits, compile_formula, compile_over, parse};

fn names(n: usize) -> Vec<String> {
    (1..=n).map(|i| format!("p{i}")).collect()
}

fn coverage(n: usize) -> String {
    (1..=n)
        .map(|i| format!("F p{i}"))
        .collect::<Vec<_>>()
        .join(" & ")
}

/// The paper's ordered mission, nested as
/// `b U (p1 & ((p1 | b) U (p2 & ((p2 | b) U (... ((p{n-1} | b) U pn))))))`
/// with `b = !p1 & ... & !pn` (outside every area).
fn ordered(n: usize) -> String {
    let b = format!(
        "({})",
        (1..=n)
            .map(|i| format!("!p{i}"))
            .collect::<Vec<_>>()
            .join(" & ")
    );
    let mut inner = format!("p{n}");
    for i in (1..n).rev() {
        inner = format!("p{i} & ((p{i} | {b}) U ({inner}))");
    }
    format!("{b} U ({inner})")
}

fn states_full(text: &str, n: usize) -> usize {
    let f = parse(text).unwrap();
    let names = names(n);
    let names: Vec<&str> = names.iter().map(String::as_str).collect();
    compile_formula(&f, &names, &Limits::default())
        .unwrap()
        .num_states()
}

/// Letters with at most one area: {0, 1 << i}.
fn disjoint(n: usize) -> Vec<u64> {
    std::iter::once(0)
        .chain((0..n).map(|i| 1u64 << i))
        .collect()
}

#[test]
fn coverage_has_two_to_the_n_states() {
    for n in 1..=8 {
        assert_eq!(states_full(&coverage(n), n), 1 << n, "n = {n}");
    }
}

#[test]
fn ordered_mission_sizes_over_all_letters() {
    let expected = [2, 4, 6, 9, 14, 23, 39, 67, 116, 202];
    let got: Vec<usize> = (1..=10).map(|n| states_full(&ordered(n), n)).collect();
    assert_eq!(got, expected);
}

#[test]
fn ordered_mission_over_disjoint_areas_is_linear() {
    for n in 2..=40 {
        let f = parse(&ordered(n)).unwrap();
        let names = names(n);
        let names: Vec<&str> = names.iter().map(String::as_str).collect();
        let d = compile_over(&f, &names, &disjoint(n), &Limits::default()).unwrap();
        assert_eq!(d.num_states(), n + 2, "n = {n}");
        assert!(d.is_satisfiable());
    }
}

#[test]
fn coverage_over_disjoint_areas_keeps_its_states() {
    // Every subset of visited areas is still reachable one area at a time.
    let f = parse(&coverage(5)).unwrap();
    let names = names(5);
    let names: Vec<&str> = names.iter().map(String::as_str).collect();
    let d = compile_over(&f, &names, &disjoint(5), &Limits::default()).unwrap();
    assert_eq!(d.num_states(), 32);
}

#[test]
fn equivalent_formulas_give_equal_canonical_dfas() {
    let pairs = [
        ("F a & F b", "F b & F a"),
        ("!G !a", "F a"),
        ("a U b", "!(!a R !b)"),
        ("a W b", "(a U b) | G a"),
        ("a M b", "b U (a & b)"),
        ("a R b", "b W (a & b)"),
        ("G (a -> F b)", "!F (a & G !b)"),
        ("X a", "!WX !a"),
        ("a -> b", "!a | b"),
        ("a <-> b", "(a & b) | (!a & !b)"),
        ("[]<> a", "G F a"),
        ("F (a & F b)", "F (a & X F b) | F (a & b)"),
    ];
    let names = ["a", "b"];
    for (x, y) in pairs {
        let dx = compile_formula(&parse(x).unwrap(), &names, &Limits::default()).unwrap();
        let dy = compile_formula(&parse(y).unwrap(), &names, &Limits::default()).unwrap();
        assert_eq!(dx, dy, "{x}  vs  {y}\n{}\n{}", dx.to_text(), dy.to_text());
        let full: Vec<u64> = (0..4).collect();
        let ax = compile_over(&parse(x).unwrap(), &names, &full, &Limits::default()).unwrap();
        let ay = compile_over(&parse(y).unwrap(), &names, &full, &Limits::default()).unwrap();
        assert_eq!(ax, ay, "{x} vs {y} over an explicit alphabet");
        assert_eq!(ax.num_states(), dx.num_states());
    }
}

#[test]
fn different_formulas_give_different_dfas() {
    let names = ["a", "b"];
    let a = compile_formula(&parse("F a & F b").unwrap(), &names, &Limits::default()).unwrap();
    let b = compile_formula(&parse("F (a & F b)").unwrap(), &names, &Limits::default()).unwrap();
    assert_ne!(a, b);
}

#[test]
fn state_cap_is_an_error_naming_the_limit() {
    let f = parse(&coverage(10)).unwrap();
    let names = names(10);
    let names: Vec<&str> = names.iter().map(String::as_str).collect();
    let limits = Limits {
        max_states: 100,
        ..Limits::default()
    };
    let e = compile_formula(&f, &names, &limits).unwrap_err();
    assert!(e.to_string().contains("max_states"), "{e}");
}

#[test]
fn exponentially_many_guards_are_an_error_not_a_hang() {
    // Parity of 40 areas: a linear BDD with 2^40 paths.
    let n = 40;
    let text = format!(
        "F ({})",
        (1..=n)
            .map(|i| format!("p{i}"))
            .collect::<Vec<_>>()
            .join(" <-> (")
            + &")".repeat(n - 1)
    );
    let f = parse(&text).unwrap();
    let names = names(n);
    let names: Vec<&str> = names.iter().map(String::as_str).collect();
    let e = compile_formula(&f, &names, &Limits::default()).unwrap_err();
    assert!(e.to_string().contains("max_edges"), "{e}");
    // Over disjoint areas it is small.
    let d = compile_over(&f, &names, &disjoint(n), &Limits::default()).unwrap();
    assert!(d.num_states() <= 3);
}

#[test]
fn many_obligations_stay_within_the_stack() {
    // Deep X chains, each an obligation: runs on a 2 MiB test thread.
    let chains: Vec<String> = (0..20)
        .map(|i| format!("{}p{}", "X ".repeat(40 + i), i % 4 + 1))
        .collect();
    let f = parse(&chains.join(" | ")).unwrap();
    let names = names(4);
    let names: Vec<&str> = names.iter().map(String::as_str).collect();
    let r = compile_formula(&f, &names, &Limits::default());
    assert!(r.is_ok(), "{r:?}");
    let deep = format!("{}p1", "X ".repeat(190));
    let f = parse(&deep).unwrap();
    assert_eq!(
        compile_formula(&f, &names, &Limits::default())
            .unwrap()
            .num_states(),
        190 + 3
    );
}
