//! `docs/mission-format.md` is the mission reference: every TOML block in it is a
//! valid mission (the first alone, the others merged into it), every example cell
//! parses as its own key, and the keys it lists are exactly the keys the loader
//! accepts, table by table (asked of the loader itself by an unknown probe key).

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

use toml::{Table, Value};

const DOC: &str = include_str!("../../docs/mission-format.md");
const PROBE: &str = "zz_probe";

/// The ```toml blocks, in order.
fn blocks() -> Vec<String> {
    let mut out = Vec::new();
    let mut cur: Option<String> = None;
    for line in DOC.lines() {
        match (&mut cur, line.trim_end()) {
            (None, "```toml") => cur = Some(String::new()),
            (Some(b), "```") => {
                out.push(std::mem::take(b));
                cur = None;
            }
            (Some(b), l) => {
                b.push_str(l);
                b.push('\n');
            }
            _ => {}
        }
    }
    out
}

/// One keys table of the document: the TOML table it describes, the `kind` it is for,
/// and its rows as (key, example cell).
#[derive(Debug)]
struct Section {
    table: String,
    kind: Option<String>,
    rows: Vec<(String, String)>,
}

/// Splits a Markdown table row on `|` that are not escaped as `\|`.
fn cells(row: &str) -> Vec<String> {
    let mut out = vec![String::new()];
    let mut chars = row.trim().trim_start_matches('|').chars().peekable();
    while let Some(c) = chars.next() {
        match c {
            '\\' if chars.peek() == Some(&'|') => {
                chars.next();
                if let Some(last) = out.last_mut() {
                    last.push('|');
                }
            }
            '|' => out.push(String::new()),
            c => {
                if let Some(last) = out.last_mut() {
                    last.push(c);
                }
            }
        }
    }
    out.iter()
        .map(|c| c.trim().to_string())
        .filter(|c| !c.is_empty())
        .collect()
}

fn unticked(s: &str) -> String {
    s.trim().trim_matches('`').to_string()
}

fn sections() -> Vec<Section> {
    let mut out: Vec<Section> = Vec::new();
    for line in DOC.lines() {
        if let Some(h) = line.strip_prefix('#') {
            let h = h.trim_start_matches('#').trim();
            let table = if h == "Top level" {
                Some(String::new())
            } else {
                h.split('`')
                    .nth(1)
                    .map(|t| t.trim_matches(|c| c == '[' || c == ']').to_string())
            };
            if let Some(table) = table {
                let kind = h
                    .split_once("kind = \"")
                    .and_then(|(_, k)| k.split('"').next())
                    .map(str::to_string);
                out.push(Section {
                    table,
                    kind,
                    rows: Vec::new(),
                });
            }
        } else if line.starts_with("| `")
            && let Some(sec) = out.last_mut()
        {
            let c = cells(line);
            assert!(c.len() == 6, "a keys row has six cells: {line}");
            sec.rows.push((unticked(&c[0]), unticked(&c[4])));
        }
    }
    out.retain(|s| !s.rows.is_empty());
    out
}

/// A folder with the real-data files the examples name, for a mission to be written in.
fn scratch(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("../missions/real-data");
    for f in std::fs::read_dir(&data).unwrap() {
        let f = f.unwrap().path();
        if f.extension().is_some_and(|e| e != "toml") {
            std::fs::copy(&f, d.join(f.file_name().unwrap())).unwrap();
        }
    }
    d
}

fn base() -> Table {
    toml::from_str(&blocks()[0]).expect("the first block is a complete mission")
}

/// Overlays a fragment: a table with `kind`, `areas` and non-tables replace; other
/// tables merge key by key.
fn merge(base: &mut Table, frag: &Table) {
    for (k, v) in frag {
        match (base.get_mut(k), v) {
            (Some(Value::Table(b)), Value::Table(f)) if !f.contains_key("kind") && k != "areas" => {
                merge(b, f)
            }
            _ => {
                base.insert(k.clone(), v.clone());
            }
        }
    }
}

fn write(dir: &Path, name: &str, t: &Table) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, toml::to_string(t).unwrap()).unwrap();
    p
}

#[test]
fn every_example_block_is_a_valid_mission() {
    let dir = scratch("mission-format-blocks");
    let blocks = blocks();
    assert!(
        blocks.len() >= 5,
        "expected the complete mission and fragments"
    );
    for (i, b) in blocks.iter().enumerate() {
        let mut m = base();
        if i > 0 {
            let frag: Table = toml::from_str(b).unwrap_or_else(|e| panic!("block {i}: {e}"));
            merge(&mut m, &frag);
        }
        let p = write(&dir, &format!("block{i}.toml"), &m);
        if let Err(e) = auvplan::check::check_mission(&p) {
            panic!("block {i} is not a valid mission: {e}\n{b}");
        }
    }
}

#[test]
fn every_example_cell_parses_as_its_key() {
    let secs = sections();
    assert!(secs.len() >= 15, "found only {} keys tables", secs.len());
    for s in &secs {
        for (key, example) in &s.rows {
            let t: Table = toml::from_str(example)
                .unwrap_or_else(|e| panic!("[{}] {key}: example `{example}`: {e}", s.table));
            let keys: Vec<&String> = t.keys().collect();
            assert_eq!(keys, [key], "[{}]: example `{example}`", s.table);
        }
    }
}

/// The backticked names after "expected" in a serde error: the keys (or kinds) the
/// loader would have taken there.
fn expected_names(message: &str) -> BTreeSet<String> {
    let after = message
        .split_once("expected")
        .map_or("", |(_, rest)| rest)
        .split(" (check the spelling")
        .next()
        .unwrap_or("");
    after
        .split('`')
        .skip(1)
        .step_by(2)
        .map(str::to_string)
        .collect()
}

/// What the loader says about `mission`, which must fail to load.
fn loader_error(dir: &Path, what: &str, mission: &Table) -> String {
    let p = write(dir, "probe.toml", mission);
    match auvplan::mission::load_mission(&p) {
        Ok(_) => panic!("{what}: the loader accepted a probe key"),
        Err(e) => e.to_string(),
    }
}

/// The table at `path` (created when missing), with arrays of tables and area names
/// standing in for their first element.
fn table_at<'t>(root: &'t mut Table, path: &str) -> &'t mut Table {
    let mut t = root;
    for seg in path.split('.').filter(|s| !s.is_empty()) {
        let seg = if seg == "NAME" { "reef" } else { seg };
        let entry = t
            .entry(seg.to_string())
            .or_insert_with(|| Value::Table(Table::new()));
        if matches!(seg, "obstacles" | "area_files") {
            *entry = Value::Array(vec![Value::Table(Table::new())]);
        }
        t = match entry {
            Value::Table(inner) => inner,
            Value::Array(a) => match a.first_mut() {
                Some(Value::Table(inner)) => inner,
                _ => panic!("{path}: not an array of tables"),
            },
            _ => panic!("{path}: `{seg}` is not a table"),
        };
    }
    t
}

#[test]
fn documented_keys_are_exactly_the_keys_the_loader_accepts() {
    let dir = scratch("mission-format-keys");
    let secs = sections();
    for s in &secs {
        let what = match &s.kind {
            Some(k) => format!("[{}] kind = \"{k}\"", s.table),
            None => format!("[{}]", s.table),
        };
        let mut m = base();
        let t = table_at(&mut m, &s.table);
        if let Some(k) = &s.kind {
            t.clear();
            t.insert("kind".into(), Value::String(k.clone()));
        } else {
            t.clear();
        }
        t.insert(PROBE.into(), Value::Integer(1));
        let err = loader_error(&dir, &what, &m);
        assert!(
            err.contains(&format!("unknown field `{PROBE}`")),
            "{what}: {err}"
        );
        assert!(
            err.contains("docs/mission-format.md"),
            "{what}: the error should point to the reference: {err}"
        );
        let accepted = expected_names(&err);
        let documented: BTreeSet<String> = s
            .rows
            .iter()
            .map(|(k, _)| k.clone())
            .filter(|k| s.kind.is_none() || k != "kind")
            .collect();
        assert_eq!(
            documented, accepted,
            "{what}: documented keys (left) differ from the loader's (right)"
        );
    }
    // Every kind the loader knows has its own keys table (`none` takes no keys).
    for table in ["world.seafloor", "world.currents"] {
        let mut m = base();
        let t = table_at(&mut m, table);
        t.clear();
        t.insert("kind".into(), Value::String(PROBE.into()));
        let err = loader_error(&dir, table, &m);
        let accepted = expected_names(&err);
        let mut documented: BTreeSet<String> = secs
            .iter()
            .filter(|s| s.table == table)
            .filter_map(|s| s.kind.clone())
            .collect();
        if table == "world.currents" {
            documented.insert("none".into());
        }
        assert_eq!(documented, accepted, "[{table}] kinds: {err}");
    }
}
