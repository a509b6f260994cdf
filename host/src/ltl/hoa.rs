//! HOA v1 output (<https://adl.github.io/hoaf/>): state-based Büchi acceptance on
//! the accepting states, whose self-loops make the co-safe language's good prefixes
//! the accepted runs.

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

impl Dfa {
    /// The DFA as HOA v1; `name` (the formula, say) goes in the `name:` header.
    pub fn to_hoa(&self, name: &str) -> String {
        let mut s = String::new();
        let _ = writeln!(s, "HOA: v1");
        let _ = writeln!(s, "name: {}", quote(name));
        let _ = writeln!(s, "States: {}", self.states.len());
        let _ = writeln!(s, "Start: 0");
        let _ = write!(s, "AP: {}", self.names.len());
        for n in &self.names {
            let _ = write!(s, " {}", quote(n));
        }
        let _ = writeln!(s);
        let _ = writeln!(s, "acc-name: Buchi");
        let _ = writeln!(s, "Acceptance: 1 Inf(0)");
        let _ = writeln!(
            s,
            "properties: trans-labels explicit-labels state-acc deterministic complete"
        );
        let _ = writeln!(s, "--BODY--");
        for (i, st) in self.states.iter().enumerate() {
            let acc = if st.accepting { " {0}" } else { "" };
            let _ = writeln!(s, "State: {i}{acc}");
            for e in &st.edges {
                let _ = writeln!(s, "[{}] {}", cube_hoa(&e.guard), e.to);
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
        assert!(h.contains("\nAP: 0\n"), "{h}");
    }
}
