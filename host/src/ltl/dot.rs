//! Graphviz DOT output; parallel edges are merged into one label joined by `|`.

use std::fmt::Write;

use super::dfa::Dfa;
use super::text::cube_names;

fn escape(s: &str) -> String {
    s.replace('\\', "\\\\").replace('"', "\\\"")
}

impl Dfa {
    pub fn to_dot(&self, name: &str) -> String {
        let mut s = String::new();
        let _ = writeln!(s, "digraph dfa {{");
        let _ = writeln!(s, "  label=\"{}\";", escape(name));
        let _ = writeln!(s, "  rankdir=LR;");
        let _ = writeln!(s, "  node [shape=circle];");
        let _ = writeln!(s, "  init [shape=point, label=\"\"];");
        let _ = writeln!(s, "  init -> 0;");
        for (i, st) in self.states.iter().enumerate() {
            if st.accepting {
                let _ = writeln!(s, "  {i} [shape=doublecircle];");
            } else if st.dead {
                let _ = writeln!(s, "  {i} [style=dashed];");
            }
        }
        for (i, st) in self.states.iter().enumerate() {
            // Targets in first-edge order, each with its guards.
            let mut targets: Vec<(u32, Vec<String>)> = Vec::new();
            for e in &st.edges {
                let g = cube_names(&e.guard, &self.names);
                match targets.iter_mut().find(|(t, _)| *t == e.to) {
                    Some((_, gs)) => gs.push(g),
                    None => targets.push((e.to, vec![g])),
                }
            }
            for (t, gs) in targets {
                let label = if gs.len() == 1 {
                    gs[0].clone()
                } else {
                    gs.iter()
                        .map(|g| format!("({g})"))
                        .collect::<Vec<_>>()
                        .join(" | ")
                };
                let _ = writeln!(s, "  {i} -> {t} [label=\"{}\"];", escape(&label));
            }
        }
        let _ = writeln!(s, "}}");
        s
    }
}
