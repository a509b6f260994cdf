//! Human-readable DFA listing.

use std::fmt::Write;

use super::dfa::{Cube, Dfa};

/// `a & !b` over `names`; `true` for the empty cube.
pub(crate) fn cube_names(c: &Cube, names: &[String]) -> String {
    let mut parts = Vec::new();
    for (i, n) in names.iter().enumerate().take(64) {
        let bit = 1u64 << i;
        if c.must_true & bit != 0 {
            parts.push(n.clone());
        } else if c.must_false & bit != 0 {
            parts.push(format!("!{n}"));
        }
    }
    if parts.is_empty() {
        "true".into()
    } else {
        parts.join(" & ")
    }
}

impl Dfa {
    /// One line per state and per edge.
    pub fn to_text(&self) -> String {
        let mut s = String::new();
        let props = if self.names.is_empty() {
            "(none)".to_string()
        } else {
            self.names.join(" ")
        };
        let _ = writeln!(s, "propositions: {props}");
        let acc: Vec<String> = (0..self.states.len())
            .filter(|&i| self.states[i].accepting)
            .map(|i| i.to_string())
            .collect();
        let dead = self.states.iter().position(|st| st.dead);
        let _ = writeln!(
            s,
            "states: {} (initial 0; accepting {}; dead {})",
            self.states.len(),
            if acc.is_empty() {
                "none".into()
            } else {
                acc.join(" ")
            },
            dead.map_or("none".into(), |d| d.to_string())
        );
        for (i, st) in self.states.iter().enumerate() {
            let kind = if st.accepting {
                ", accepting"
            } else if st.dead {
                ", dead"
            } else {
                ""
            };
            let dist = st.distance.map_or("-".into(), |d| d.to_string());
            let _ = writeln!(s, "state {i} (distance {dist}{kind})");
            for e in &st.edges {
                let _ = writeln!(s, "  {} -> {}", cube_names(&e.guard, &self.names), e.to);
            }
        }
        s
    }
}
