//! The host's modules form layers: no module reaches, through `crate::` paths, a
//! module that reaches it back. The graph is over the top-level modules of
//! `host/src` (each file counts for the module it lies in); test code (`tests.rs`
//! files and everything from a line-leading `#[cfg(test)]` on) is left out, since
//! tests may drive the whole pipeline.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).expect("read host/src") {
        let p = e.expect("dir entry").path();
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

/// Top-level module names that `line` refers to through `crate::`.
fn crate_refs(line: &str, out: &mut BTreeSet<String>) {
    let ident = |s: &str| -> String {
        s.chars()
            .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
            .collect()
    };
    let mut rest = line;
    while let Some(i) = rest.find("crate::") {
        // `auvplan_core::...` and other crates' paths end in "crate::" too rarely to
        // matter, but a path segment must start the match.
        let before = rest[..i].chars().last();
        rest = &rest[i + "crate::".len()..];
        if before.is_some_and(|c| c.is_ascii_alphanumeric() || c == '_') {
            continue;
        }
        if let Some(group) = rest.strip_prefix('{') {
            // `use crate::{a::X, b};`: every item's first segment (one line).
            let mut depth = 0;
            let mut start = true;
            for (k, c) in group.char_indices() {
                match c {
                    '{' => depth += 1,
                    '}' if depth == 0 => break,
                    '}' => depth -= 1,
                    ',' if depth == 0 => start = true,
                    c if start && !c.is_whitespace() => {
                        start = false;
                        let id = ident(&group[k..]);
                        if !id.is_empty() {
                            out.insert(id);
                        }
                    }
                    _ => {}
                }
            }
        } else {
            let id = ident(rest);
            if !id.is_empty() {
                out.insert(id);
            }
        }
    }
}

/// module -> the modules its (non-test) code names.
fn module_graph(src: &Path) -> BTreeMap<String, BTreeSet<String>> {
    let mut files = Vec::new();
    rust_files(src, &mut files);
    let mut graph: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for f in files {
        let rel = f.strip_prefix(src).expect("under src");
        let first = rel
            .components()
            .next()
            .expect("a path")
            .as_os_str()
            .to_string_lossy()
            .trim_end_matches(".rs")
            .to_string();
        // The crate root and the binary (another crate) are above every layer.
        if first == "lib" || first == "main" || rel.file_name().is_some_and(|n| n == "tests.rs") {
            continue;
        }
        let text = std::fs::read_to_string(&f).expect("read source");
        let deps = graph.entry(first.clone()).or_default();
        for line in text.lines() {
            if line.starts_with("#[cfg(test)]") {
                break;
            }
            let code = line.split("//").next().unwrap_or("");
            crate_refs(code, deps);
        }
        deps.remove(&first);
    }
    graph
}

/// A cycle in `graph`, as the modules along it, if there is one.
fn find_cycle(graph: &BTreeMap<String, BTreeSet<String>>) -> Option<Vec<String>> {
    #[derive(Clone, Copy, PartialEq)]
    enum Mark {
        New,
        Open,
        Done,
    }
    fn visit(
        n: &str,
        graph: &BTreeMap<String, BTreeSet<String>>,
        mark: &mut BTreeMap<String, Mark>,
        stack: &mut Vec<String>,
    ) -> Option<Vec<String>> {
        mark.insert(n.to_string(), Mark::Open);
        stack.push(n.to_string());
        for d in graph.get(n).into_iter().flatten() {
            match mark.get(d.as_str()).copied().unwrap_or(Mark::New) {
                Mark::Open => {
                    let at = stack.iter().position(|s| s == d).unwrap_or(0);
                    let mut cycle = stack[at..].to_vec();
                    cycle.push(d.clone());
                    return Some(cycle);
                }
                Mark::New => {
                    if let Some(c) = visit(d, graph, mark, stack) {
                        return Some(c);
                    }
                }
                Mark::Done => {}
            }
        }
        stack.pop();
        mark.insert(n.to_string(), Mark::Done);
        None
    }
    let mut mark = BTreeMap::new();
    for n in graph.keys() {
        if mark.get(n.as_str()).copied().unwrap_or(Mark::New) == Mark::New {
            let mut stack = Vec::new();
            if let Some(c) = visit(n, graph, &mut mark, &mut stack) {
                return Some(c);
            }
        }
    }
    None
}

/// `host/src`, or the tree `AUVPLAN_LAYERS_SRC` names (to check another checkout).
fn src() -> PathBuf {
    std::env::var_os("AUVPLAN_LAYERS_SRC")
        .map(PathBuf::from)
        .unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("src"))
}

#[test]
fn host_modules_have_no_import_cycle() {
    let graph = module_graph(&src());
    assert!(
        graph.len() > 10,
        "found only {} modules under {}",
        graph.len(),
        src().display()
    );
    if let Some(cycle) = find_cycle(&graph) {
        panic!("import cycle between host modules: {}", cycle.join(" -> "));
    }
}

/// The layers, bottom up: leaves (`error`, `sink`, `geo` with `Origin`, `grid`,
/// `schema`), `import`, `world` (building), the compilers (`ltl`, `decompose`) and
/// `mission` (loading and validation), then the one `pipeline`, then the commands
/// (`plan`, `run`, `compile`, `check`, `render`, `bench`, ...) and their outputs. Each
/// layer below the commands names only what lies below it.
#[test]
fn low_layers_stay_low() {
    let graph = module_graph(&src());
    let allowed: &[(&str, &[&str])] = &[
        ("error", &[]),
        ("sink", &[]),
        ("geo", &[]),
        ("grid", &[]),
        ("schema", &["geo"]),
        ("import", &["geo", "grid", "schema"]),
        ("world", &["geo", "grid", "schema", "import", "sink"]),
        ("decompose", &["sink"]),
        ("ltl", &["sink"]),
        (
            "mission",
            &["geo", "grid", "schema", "import", "world", "ltl", "sink"],
        ),
        (
            "pipeline",
            &[
                "error",
                "sink",
                "geo",
                "grid",
                "schema",
                "import",
                "world",
                "ltl",
                "decompose",
                "mission",
            ],
        ),
    ];
    for (module, may) in allowed {
        let deps = graph.get(*module).cloned().unwrap_or_default();
        let extra: Vec<&String> = deps.iter().filter(|d| !may.contains(&d.as_str())).collect();
        assert!(
            extra.is_empty(),
            "`{module}` names {extra:?}; it may name only {may:?}"
        );
    }
}

#[test]
fn the_checker_sees_cycles_and_grouped_uses() {
    let mut refs = BTreeSet::new();
    crate_refs(
        "use crate::{geo::LocalFrame, mission::{Origin, X}, world};",
        &mut refs,
    );
    crate_refs("let x = crate::plan::f(auvplan_core::x);", &mut refs);
    let refs: Vec<&str> = refs.iter().map(String::as_str).collect();
    assert_eq!(refs, ["geo", "mission", "plan", "world"]);
    let mut g: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    g.entry("a".into()).or_default().insert("b".into());
    g.entry("b".into()).or_default().insert("c".into());
    assert_eq!(find_cycle(&g), None);
    g.entry("c".into()).or_default().insert("a".into());
    assert_eq!(
        find_cycle(&g),
        Some(vec!["a".into(), "b".into(), "c".into(), "a".into()])
    );
}
