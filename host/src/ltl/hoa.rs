//! HOA v1 output (<https://adl.github.io/hoaf/>) of a finite-word DFA, encoded as Spot
//! encodes LTLf (`ltlfilt --from-ltlf`): one more proposition, `alive`, holds on
//! the letters of the finite word and then never again, and the Büchi automaton accepts
//! `w · (!alive)^ω` exactly when the DFA accepts `w`. A Büchi reading of the DFA's
//! own accepting states would be wrong: an accepting state need not be a sink (in
//! `F a & G !b`, a later `b` leaves acceptance). Spot reads the output as the ω-language
//! of the LTLf formula, and `autfilt --to-finite` turns it back into the DFA.

use std::fmt::Write;

use super::dfa::{Cube, Dfa};

/// `0&!1` over AP indices; `t` for the empty cube.
fn cube_hoa(c: &Cube) -> String {
    let mut parts = Vec::new();
    for i in 0..64 {
        let bit = 1u64 << i;
        if c.must_true & bit != 0 {
            parts.push(i.to_string());
        } else if c.must_false & bit != 0 {
            parts.push(format!("!{i}"));
        }
    }
    if parts.is_empty() {
        "t".into()
    } else {
        parts.join("&")
    }
}

fn quote(s: &str) -> String {
    format!("\"{}\"", s.replace('\\', "\\\\").replace('"', "\\\""))
}

/// The proposition Spot's LTLf encoding adds; suffixed with `_` while it clashes.
fn alive_name(names: &[String]) -> String {
    let mut alive = "alive".to_string();
    while names.contains(&alive) {
        alive.push('_');
    }
    alive
}

impl Dfa {
    /// The DFA as HOA v1 under Spot's LTLf encoding (see the module docs); `name`
    /// (the formula, say) goes in the `name:` header. States `0..n` are the DFA's; `n`
    /// is the end state entered on the first `!alive` letter from an accepting state;
    /// when the DFA's start state accepts, `n + 1` is a start copy that cannot end at
    /// once, since the empty trace is never accepted.
    pub fn to_hoa(&self, name: &str) -> String {
        let n = self.states.len();
        let alive = self.names.len();
        let end = n;
        let fresh_start = self.states.first().is_some_and(|q| q.accepting);
        let total = n + 1 + usize::from(fresh_start);
        let start = if fresh_start { n + 1 } else { 0 };
        let mut s = String::new();
        let _ = writeln!(s, "HOA: v1");
        let _ = writeln!(s, "name: {}", quote(name));
        let _ = writeln!(s, "tool: \"auvplan\"");
        let _ = writeln!(s, "States: {total}");
        let _ = writeln!(s, "Start: {start}");
        let _ = write!(s, "AP: {}", self.names.len() + 1);
        for n in &self.names {
            let _ = write!(s, " {}", quote(n));
        }
        let _ = writeln!(s, " {}", quote(&alive_name(&self.names)));
        let _ = writeln!(s, "acc-name: Buchi");
        let _ = writeln!(s, "Acceptance: 1 Inf(0)");
        let _ = writeln!(
            s,
            "properties: trans-labels explicit-labels state-acc deterministic"
        );
        let _ = writeln!(
            s,
            "/* LTLf over finite words: AP {alive} is `alive`, true on each letter of the \
             word and false forever after it; the word is accepted iff the run reaches \
             state {end} */"
        );
        let _ = writeln!(s, "--BODY--");
        // `alive` can be AP 64, past a cube's bits: its literal is written apart.
        let with_alive = |c: &Cube| match cube_hoa(c).as_str() {
            "t" => alive.to_string(),
            g => format!("{g}&{alive}"),
        };
        let dead_end = format!("!{alive}");
        // One label per target, a disjunction of its cubes: the DFA's cover may
        // overlap within a target, and HOA's `deterministic` asks for disjoint labels.
        let edges_of = |st: &super::dfa::DfaState| {
            let mut by_target: Vec<(u32, Vec<String>)> = Vec::new();
            for e in &st.edges {
                let g = with_alive(&e.guard);
                match by_target.iter_mut().find(|(t, _)| *t == e.to) {
                    Some((_, gs)) => gs.push(g),
                    None => by_target.push((e.to, vec![g])),
                }
            }
            by_target
                .into_iter()
                .map(|(to, gs)| format!("[{}] {to}", gs.join(" | ")))
                .collect::<Vec<_>>()
        };
        for (i, st) in self.states.iter().enumerate() {
            let _ = writeln!(s, "State: {i}");
            for e in edges_of(st) {
                let _ = writeln!(s, "{e}");
            }
            if st.accepting {
                let _ = writeln!(s, "[{}] {end}", dead_end);
            }
        }
        let _ = writeln!(s, "State: {end} {{0}}");
        let _ = writeln!(s, "[{}] {end}", dead_end);
        if let (true, Some(q0)) = (fresh_start, self.states.first()) {
            let _ = writeln!(s, "State: {start}");
            for e in edges_of(q0) {
                let _ = writeln!(s, "{e}");
            }
        }
        let _ = writeln!(s, "--END--");
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn guards_and_quoting() {
        assert_eq!(cube_hoa(&Cube::default()), "t");
        let c = Cube {
            must_true: 0b101,
            must_false: 0b010,
        };
        assert_eq!(cube_hoa(&c), "0&!1&2");
        assert_eq!(quote("a\"b"), "\"a\\\"b\"");
        let h = crate::ltl::compile("false").unwrap().to_hoa("false");
        assert!(h.contains("\nAP: 1 \"alive\"\n"), "{h}");
    }

    /// A deterministic HOA automaton read back from text: start, accepting states and
    /// edges as (conjunction of literals, target). Written from the HOA grammar, not
    /// from `to_hoa`.
    /// A label: a disjunction of conjunctions of (AP, polarity).
    type Label = Vec<Vec<(usize, bool)>>;

    struct Hoa {
        start: usize,
        accepting: Vec<bool>,
        edges: Vec<Vec<(Label, usize)>>,
    }

    fn parse_hoa(text: &str) -> Hoa {
        let header = |key: &str| -> usize {
            text.lines()
                .find_map(|l| l.strip_prefix(key))
                .and_then(|v| v.split_whitespace().next())
                .unwrap()
                .parse()
                .unwrap()
        };
        let n = header("States: ");
        let mut h = Hoa {
            start: header("Start: "),
            accepting: vec![false; n],
            edges: vec![Vec::new(); n],
        };
        assert!(text.contains("\nAcceptance: 1 Inf(0)\n"));
        let body = text.split("--BODY--").nth(1).unwrap();
        let mut cur = 0;
        for line in body.lines().map(str::trim).filter(|l| !l.is_empty()) {
            if let Some(rest) = line.strip_prefix("State: ") {
                let mut it = rest.split_whitespace();
                cur = it.next().unwrap().parse().unwrap();
                h.accepting[cur] = it.next() == Some("{0}");
            } else if let Some(rest) = line.strip_prefix('[') {
                let (guard, to) = rest.split_once("] ").unwrap();
                let label: Label = guard
                    .split(" | ")
                    .map(|conj| {
                        if conj == "t" {
                            return Vec::new();
                        }
                        conj.split('&')
                            .map(|l| match l.strip_prefix('!') {
                                Some(i) => (i.parse().unwrap(), false),
                                None => (l.parse().unwrap(), true),
                            })
                            .collect()
                    })
                    .collect();
                h.edges[cur].push((label, to.parse().unwrap()));
            }
        }
        h
    }

    /// Runs `w · (!alive)^ω`: deterministic, so the run is a lasso; accepted iff its
    /// cycle visits an accepting state.
    fn hoa_accepts(h: &Hoa, trace: &[u64], alive: usize) -> bool {
        let bit = |letter: u64, alive_now: bool, i: usize| {
            if i == alive {
                alive_now
            } else {
                letter >> i & 1 == 1
            }
        };
        let step = |q: usize, letter: u64, alive_now: bool| {
            let mut hits = h.edges[q].iter().filter(|(label, _)| {
                label
                    .iter()
                    .any(|conj| conj.iter().all(|&(i, v)| bit(letter, alive_now, i) == v))
            });
            let to = hits.next().map(|e| e.1);
            assert!(
                hits.next().is_none(),
                "not deterministic at state {q} on {letter:#b} alive {alive_now}: {:?}",
                h.edges[q]
            );
            to
        };
        let mut q = h.start;
        for &l in trace {
            match step(q, l, true) {
                Some(t) => q = t,
                None => return false,
            }
        }
        let n = h.accepting.len();
        let mut seen_accepting = false;
        for k in 0..2 * n {
            match step(q, 0, false) {
                Some(t) => q = t,
                None => return false,
            }
            if k >= n {
                seen_accepting |= h.accepting[q];
            }
        }
        seen_accepting
    }

    #[test]
    fn buchi_reading_of_the_hoa_is_the_finite_word_language() {
        let mut seed = 0x9e37_79b9_7f4a_7c15u64;
        let mut rand = move || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            seed
        };
        for f in [
            "F a & F b",
            "F a & G !b",
            "G !b",
            "a U b",
            "(!b & !c) U (a & (!c U (b & F c))) & G !d",
            "X a",
            "true",
            "false",
        ] {
            let dfa = crate::ltl::compile(f).unwrap();
            let h = parse_hoa(&dfa.to_hoa(f));
            let n = dfa.names().len();
            for _ in 0..2000 {
                let len = (rand() % 7) as usize;
                let trace: Vec<u64> = (0..len).map(|_| rand() & ((1u64 << n) - 1)).collect();
                assert_eq!(
                    hoa_accepts(&h, &trace, n),
                    dfa.accepts(&trace),
                    "{f} on {trace:?}"
                );
            }
        }
    }
}
