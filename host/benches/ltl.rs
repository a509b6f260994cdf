//! LTL → DFA compile times and sizes. `cargo bench -p auvplan --bench ltl`
//! (add `-- --quick` for 5 runs per case instead of 9, and e.g. `-- ordered/10/all`
//! to select rows). Prints a markdown table:
//! median wall time of the whole compile (parse, construction, minimisation), state
//! count, and the dense DFA section's size where it fits the core's capacities.

use std::hint::black_box;
use std::time::{Duration, Instant};

use auvplan::ltl::{Limits, compile_formula, compile_over, parse};
use auvplan_core::capacity::MAX_DFA_TRANSITIONS;

fn names(n: usize) -> Vec<String> {
    (1..=n).map(|i| format!("p{i}")).collect()
}

fn coverage(n: usize) -> String {
    (1..=n)
        .map(|i| format!("F p{i}"))
        .collect::<Vec<_>>()
        .join(" & ")
}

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

/// (median, fastest) wall time of `runs` calls, and what the last call returned. The
/// fastest run is the figure least disturbed by other load on a shared machine.
fn median(runs: usize, mut f: impl FnMut() -> usize) -> ((Duration, Duration), usize) {
    let mut times = Vec::with_capacity(runs);
    let mut states = 0;
    for _ in 0..runs {
        let t = Instant::now();
        states = black_box(f());
        times.push(t.elapsed());
    }
    times.sort();
    ((times[runs / 2], times[0]), states)
}

/// Size of the dense section over `letters`, if it fits the core.
fn dense_bytes(text: &str, names: &[&str], letters: &[u64], states: usize) -> String {
    // The minimal DFA over the full alphabet bounds the one over `letters`; skip
    // building tables that cannot fit.
    if states.saturating_mul(letters.len()) > MAX_DFA_TRANSITIONS {
        return "exceeds core".into();
    }
    let f = parse(text).expect("bench formulas parse");
    match compile_over(&f, names, letters, &Limits::default()).and_then(|d| d.dense_parts()) {
        Ok(d) => d.emit_section().len().to_string(),
        Err(_) => "exceeds core".into(),
    }
}

fn row(case: &str, n: usize, letters: &str, states: usize, t: (Duration, Duration), bytes: &str) {
    println!(
        "| {case} | {n} | {letters} | {states} | {:.3} | {:.3} | {bytes} |",
        t.0.as_secs_f64() * 1e3,
        t.1.as_secs_f64() * 1e3
    );
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let runs = if args.iter().any(|a| a == "--quick") {
        5
    } else {
        9
    };
    // Any other argument (cargo passes `--bench`) selects rows by "mission/n/kind".
    let filters: Vec<&String> = args.iter().filter(|a| !a.starts_with("--")).collect();
    let wanted = |key: &str| filters.is_empty() || filters.iter().any(|f| key.contains(f.as_str()));
    println!("median of {runs} runs per case\n");
    println!("| mission | n | alphabet | states | median ms | fastest ms | dense section bytes |");
    println!("|---|---:|---|---:|---:|---:|---:|");
    for n in 1..=12 {
        if !wanted(&format!("coverage/{n}/all")) {
            continue;
        }
        let (text, names) = (coverage(n), names(n));
        let names: Vec<&str> = names.iter().map(String::as_str).collect();
        let (t, states) = median(runs, || {
            let f = parse(&text).expect("parses");
            compile_formula(&f, &names, &Limits::default())
                .expect("compiles")
                .num_states()
        });
        let all: Vec<u64> = (0..1u64 << n).collect();
        let bytes = dense_bytes(&text, &names, &all, states);
        row("coverage", n, &format!("all 2^{n}"), states, t, &bytes);
    }
    for n in 1..=10 {
        if !wanted(&format!("ordered/{n}/all")) {
            continue;
        }
        let (text, names) = (ordered(n), names(n));
        let names: Vec<&str> = names.iter().map(String::as_str).collect();
        let (t, states) = median(runs, || {
            let f = parse(&text).expect("parses");
            compile_formula(&f, &names, &Limits::default())
                .expect("compiles")
                .num_states()
        });
        let all: Vec<u64> = (0..1u64 << n).collect();
        let bytes = dense_bytes(&text, &names, &all, states);
        row("ordered", n, &format!("all 2^{n}"), states, t, &bytes);
    }
    for n in 1..=40 {
        if !wanted(&format!("ordered/{n}/disjoint")) {
            continue;
        }
        let (text, names) = (ordered(n), names(n));
        let names: Vec<&str> = names.iter().map(String::as_str).collect();
        let letters: Vec<u64> = std::iter::once(0)
            .chain((0..n).map(|i| 1u64 << i))
            .collect();
        let (t, states) = median(runs, || {
            let f = parse(&text).expect("parses");
            compile_over(&f, &names, &letters, &Limits::default())
                .expect("compiles")
                .num_states()
        });
        let bytes = dense_bytes(&text, &names, &letters, states);
        row(
            "ordered",
            n,
            &format!("disjoint ({})", n + 1),
            states,
            t,
            &bytes,
        );
    }
}
