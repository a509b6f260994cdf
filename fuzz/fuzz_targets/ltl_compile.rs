//! Any text must parse to a formula or to an error with a column inside the text; a
//! formula must compile (under small limits, so no input takes long) to a DFA the
//! core accepts, or to an error. Short formulas are checked against the independent
//! LTLf evaluator on a fuzzer-chosen trace.
#![no_main]

use auvplan::ltl::{self, Limits, LtlError};
use auvplan_core::dfa::Dfa as CoreDfa;
use libfuzzer_sys::fuzz_target;

/// Small enough that the worst input compiles in milliseconds; any cap added later
/// keeps its default.
#[allow(clippy::needless_update)]
fn limits() -> Limits {
    Limits {
        max_states: 256,
        max_bdd_nodes: 1 << 14,
        max_atoms: 64,
        max_edges: 1 << 12,
        max_transitions: 1 << 16,
        ..Limits::default()
    }
}

/// Props for binding: the formula's own plus one spare, so a label bit the formula
/// does not use is exercised.
fn names(f: &ltl::Formula) -> Vec<String> {
    let mut n: Vec<String> = f.prop_names().iter().map(|s| s.to_string()).collect();
    n.push("zz_spare".into());
    n
}

/// splitmix64: spreads one seed byte over all label bits.
fn mix(x: u64) -> u64 {
    let mut z = x.wrapping_add(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

fn check_parse_error(text: &str, e: &LtlError) {
    if let LtlError::Parse { column, .. } = e {
        // The caret may sit one past the end (unexpected end of input).
        assert!(*column >= 1 && *column <= text.chars().count() + 1, "{e}");
    }
    let _ = e.to_string();
}

fuzz_target!(|data: &[u8]| {
    // First byte chooses the trace for the evaluator cross-check; the rest is text.
    let Some((&seed, rest)) = data.split_first() else {
        return;
    };
    let Ok(text) = std::str::from_utf8(rest) else {
        return;
    };
    let f = match ltl::parse(text) {
        Ok(f) => f,
        Err(e) => return check_parse_error(text, &e),
    };
    let owned = names(&f);
    if owned.len() > 8 {
        // Binding is tested; compiling over 2^n letters beyond 8 props is not what
        // this target is for.
        let refs: Vec<&str> = owned.iter().map(String::as_str).collect();
        let _ = f.bind(&refs);
        return;
    }
    let refs: Vec<&str> = owned.iter().map(String::as_str).collect();
    let all: Vec<u64> = (0..1u64 << refs.len()).collect();

    let symbolic = ltl::compile_formula(&f, &refs, &limits());
    if let Ok(d) = &symbolic {
        let _ = (d.to_text(), d.to_hoa(text), d.to_dot(text));
    }
    let dense = match ltl::compile_over(&f, &refs, &all, &limits()) {
        Ok(d) => d,
        Err(e) => {
            let _ = e.to_string();
            return;
        }
    };
    // The vehicle's section must decode and step exactly as the host DFA does.
    if let Ok(parts) = dense.dense_parts() {
        let body = parts.emit_section();
        let core = CoreDfa::decode(&body).expect("the core rejects a compiled DFA");
        let mask = (1u64 << refs.len()) - 1;
        let trace: Vec<u64> = (0..3u64).map(|k| mix(u64::from(seed) + k) & mask).collect();
        let mut z = core.initial();
        let mut h = dense.initial();
        for &l in &trace {
            z = core.step(z, l).expect("letter in the alphabet");
            h = dense.step(h, l).expect("letter in the alphabet");
            assert_eq!(core.is_accepting(z), dense.is_accepting(h));
        }
        // The LTLf ground truth, only for formulas small enough to evaluate fast.
        if text.len() <= 24 {
            let bits = f.bind(&refs).expect("bound above");
            let n = 1 + (seed as usize >> 6) % 3;
            let t = &trace[..n];
            assert_eq!(
                ltl::eval::holds(&f, &bits, t),
                dense.accepts(t) == Some(true),
                "DFA disagrees with the LTLf evaluator on {t:?}"
            );
            if let Ok(d) = &symbolic {
                assert_eq!(d.accepts(t), dense.accepts(t) == Some(true));
            }
        }
    }
});
