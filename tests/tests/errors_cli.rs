//! Error quality of the `auvplan` binary: a table of bad inputs, each with the exit
//! status it must give (2 bad input, 1 unsatisfiable / no plan) and substrings its
//! message must hold: the file, line and column or the field path, and what was
//! expected.
//!
//! The binary is a dependency's, so there is no `CARGO_BIN_EXE_auvplan` here: it is
//! found beside the test executable's profile folder (`cargo test --workspace` builds
//! it; `cargo build -p auvplan` does too).

use std::path::{Path, PathBuf};
use std::process::Command;

fn auvplan() -> PathBuf {
    let exe = std::env::current_exe().unwrap();
    // target/<profile>/deps/errors_cli-<hash> -> target/<profile>/auvplan
    let profile = exe.parent().and_then(Path::parent).unwrap();
    let bin = profile.join(format!("auvplan{}", std::env::consts::EXE_SUFFIX));
    assert!(
        bin.exists(),
        "{} not built: run `cargo build -p auvplan` (or `cargo test --workspace`)",
        bin.display()
    );
    bin
}

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("auvplan-errors-cli-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

struct Outcome {
    code: i32,
    stderr: String,
}

fn run(dir: &Path, args: &[&str]) -> Outcome {
    let out = Command::new(auvplan())
        .args(args)
        .current_dir(dir)
        .output()
        .unwrap();
    Outcome {
        code: out.status.code().unwrap_or(-1),
        stderr: String::from_utf8_lossy(&out.stderr).into_owned(),
    }
}

/// Runs every case and reports all mismatches at once.
fn check_all<N: std::fmt::Display>(dir: &Path, cases: &[(N, Vec<String>, i32, Vec<String>)]) {
    let mut bad = Vec::new();
    for (name, args, code, want) in cases {
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let o = run(dir, &args);
        let missing: Vec<&String> = want
            .iter()
            .filter(|w| !o.stderr.contains(w.as_str()))
            .collect();
        if o.code != *code || !missing.is_empty() {
            bad.push(format!(
                "{name}: `auvplan {}` exited {} (want {code}), missing {missing:?} in:\n{}",
                args.join(" "),
                o.code,
                o.stderr
            ));
        }
        assert!(
            !o.stderr.contains("panicked"),
            "{name} panicked:\n{}",
            o.stderr
        );
    }
    assert!(bad.is_empty(), "{}", bad.join("\n---\n"));
}

fn s(v: &[&str]) -> Vec<String> {
    v.iter().map(|x| x.to_string()).collect()
}

#[test]
fn ltl_and_argument_errors() {
    let dir = scratch("ltl");
    let many: String = (0..65)
        .map(|i| format!("F p{i}"))
        .collect::<Vec<_>>()
        .join(" & ");
    let cases = vec![
        (
            "malformed LTL",
            s(&["dfa", "F (a &"]),
            2,
            s(&["column 7", "expected an operand", "\n  F (a &\n        ^"]),
        ),
        (
            "unbalanced parenthesis",
            s(&["dfa", "F (a & b"]),
            2,
            s(&["column 9", "expected", "^"]),
        ),
        (
            "stray token",
            s(&["dfa", "a b"]),
            2,
            s(&["column 3", "expected", "^"]),
        ),
        (
            "unsatisfiable",
            s(&["dfa", "F a & G !a"]),
            1,
            s(&["unsatisfiable"]),
        ),
        (
            "too many propositions",
            s(&["dfa", &many]),
            2,
            s(&["65 propositions", "limit of 64"]),
        ),
        ("missing formula", s(&["dfa"]), 2, s(&["<FORMULA>"])),
        (
            "bad format value",
            s(&["dfa", "--format", "xml", "F a"]),
            2,
            s(&["'xml'", "possible values: text, hoa, dot"]),
        ),
        (
            "unknown subcommand",
            s(&["frobnicate"]),
            2,
            s(&["unrecognized subcommand"]),
        ),
        ("no subcommand", s(&[]), 2, s(&["Usage"])),
        (
            "unknown option",
            s(&["check", "--wat", "x.toml"]),
            2,
            s(&["--wat"]),
        ),
        (
            "negative drift",
            s(&["sim", "missions/starter.toml", "--nav-drift=-0.1"]),
            2,
            s(&[
                "--nav-drift -0.1",
                "expected 0..=10 m of position error per s",
            ]),
        ),
    ];
    check_all(&dir, &cases);
}

/// A `check` case of [`variant`] that must exit 2 naming the line and `want`.
fn add_plain(
    dir: &Path,
    cases: &mut Vec<(String, Vec<String>, i32, Vec<String>)>,
    name: &str,
    from: &str,
    to: &str,
    mark: &str,
    want: &[&str],
) {
    let (file, line) = variant(dir, name, from, to, mark);
    let mut w = s(want);
    w.push(format!("{file}:{line}:"));
    cases.push((format!("{name} (check)"), s(&["check", &file]), 2, w));
}

/// The starter mission with `from` replaced by `to` (which must occur), written to
/// `dir/name.toml`; returns the file name and the 1-based line of `mark`.
fn variant(dir: &Path, name: &str, from: &str, to: &str, mark: &str) -> (String, usize) {
    let base = std::fs::read_to_string(
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../missions/starter.toml"),
    )
    .unwrap();
    // The cases are written for the starter without its chart origin (some need its
    // absence); the others do not depend on it.
    let base: String = base
        .lines()
        .filter(|l| !l.starts_with("origin =") && !l.contains("# so plans export"))
        .map(|l| format!("{l}\n"))
        .collect();
    assert!(base.contains(from), "starter.toml no longer has {from:?}");
    let text = base.replacen(from, to, 1);
    let line = text
        .lines()
        .position(|l| l.contains(mark))
        .unwrap_or_else(|| panic!("{mark:?} not in {name}"))
        + 1;
    let file = format!("{name}.toml");
    std::fs::write(dir.join(&file), text).unwrap();
    (file, line)
}

#[test]
fn mission_errors_name_file_line_and_field() {
    let dir = scratch("mission");
    let mut cases = Vec::new();
    let mut add = |name: &str, from: &str, to: &str, mark: &str, code: i32, want: &[&str]| {
        let (file, line) = variant(&dir, name, from, to, mark);
        let mut w = s(want);
        w.push(format!("{file}:{line}:"));
        for cmd in ["check", "compile"] {
            let mut args = s(&[cmd, &file]);
            if cmd == "compile" {
                args.extend(s(&["-o", "out.auvt"]));
            }
            cases.push((format!("{name} ({cmd})"), args, code, w.clone()));
        }
    };
    add(
        "missing-field",
        "max_accel = 0.2",
        "",
        "[vehicle]",
        2,
        &["vehicle.max_accel", "missing field", "required"],
    );
    add(
        "unknown-field",
        "clearance = 5.0",
        "clearance = 5.0\nwarp_speed = 9.0",
        "warp_speed",
        2,
        &["vehicle.warp_speed", "unknown field", "expected one of"],
    );
    add(
        "wrong-type",
        "max_speed = 2.5",
        "max_speed = \"fast\"",
        "\"fast\"",
        2,
        &["vehicle.max_speed", "expected f64"],
    );
    add(
        "wrong-type-in-tagged-table",
        "relief = 40.0",
        "relief = \"high\"",
        "\"high\"",
        2,
        &["world.seafloor.relief", "expected f64"],
    );
    add(
        "unknown-kind",
        "kind = \"peaks\"",
        "kind = \"mountains\"",
        "mountains",
        2,
        &["world.seafloor.kind", "expected one of", "peaks"],
    );
    add(
        "bad-toml",
        "x = [0.0, 1000.0]",
        "x = [0.0, 1000.0",
        // The parser sees the missing comma on the next line.
        "y = [0.0, 1000.0]",
        2,
        &["not valid TOML", "expected"],
    );
    add(
        "reversed-range",
        "altitude = [5.0, 30.0]",
        "altitude = [30.0, 5.0]",
        "altitude = [30.0, 5.0]",
        2,
        &["vehicle.altitude", "expected"],
    );
    add(
        "start-below-band",
        "depth = 0.0, heading = 45.0",
        "depth = 190.0, heading = 45.0",
        "depth = 190.0",
        2,
        &["vehicle.start.depth", "band"],
    );
    add(
        "unknown-proposition",
        "F reef & F (wreck",
        "F reef & F (shipwreck",
        "spec =",
        2,
        &[
            "spec",
            "column 13",
            "unknown proposition 'shipwreck'",
            "expected one of the areas",
            "^",
        ],
    );
    add(
        "malformed-spec",
        "F reef & F (wreck & F outfall)",
        "F reef & F (wreck &",
        "spec =",
        2,
        &["spec", "column 20", "expected", "^"],
    );
    let many_areas: String = (0..65)
        .map(|i| {
            format!(
                "p{i} = {{ min = [{}.0, 10.0, 0.0], max = [{}.0, 15.0, 200.0] }}\n",
                10 * i,
                10 * i + 5
            )
        })
        .collect();
    add(
        "too-many-areas",
        "[areas]",
        &format!("[areas]\n{many_areas}"),
        "[areas]",
        2,
        &["areas", "at most 64"],
    );
    add(
        "chart-area-without-origin",
        "[areas]",
        "[areas]\nbank = { lat = [36.86, 36.87], lon = [-75.97, -75.96], depth = [0.0, 50.0] }",
        "bank = { lat",
        2,
        &["areas.bank", "latitude/longitude area needs world.origin"],
    );
    add(
        "chart-area-mixed-forms",
        "[areas]",
        "[areas]\nbank = { lat = [36.86, 36.87], min = [0.0, 0.0, 0.0] }",
        "bank = { lat",
        2,
        &["areas.bank", "expected a local box", "or a chart box"],
    );
    add(
        "area-file-without-origin",
        "[areas]",
        "[[area_files]]\nfile = \"charts/none.geojson\"\ndepth = [0.0, 50.0]\n[areas]",
        "[[area_files]]",
        2,
        &["area_files[0]", "GeoJSON area file needs world.origin"],
    );
    add(
        "chart-start-without-origin",
        "start = { x = 60.0, y = 60.0,",
        "start = { lat = 36.8506, lon = -75.9793,",
        "start = { lat",
        2,
        &["vehicle.start", "needs `world.origin", "set world.origin"],
    );
    add(
        "chart-obstacle-without-origin",
        "center = [500.0, 520.0, 105.0]",
        "center = { lat = 36.8547, lon = -75.9744, depth = 105.0 }",
        "center = { lat",
        2,
        &["world.obstacles[0].center", "set world.origin"],
    );
    // With the origin: lat and lon swapped (the pair as written lands on the other side
    // of the globe, swapped it lands at the origin).
    let with_origin = |name: &str, from: &str, to: &str, mark: &str| {
        let (file, _) = variant(&dir, name, from, to, mark);
        let text = std::fs::read_to_string(dir.join(&file)).unwrap().replacen(
            "x = [0.0, 1000.0]",
            "x = [0.0, 1000.0]\norigin = { lat = 36.85, lon = -75.98 }",
            1,
        );
        let line = text.lines().position(|l| l.contains(mark)).unwrap() + 1;
        std::fs::write(dir.join(&file), text).unwrap();
        (file, line)
    };
    for (name, from, to, mark, want) in [
        (
            "chart-start-swapped",
            "start = { x = 60.0, y = 60.0,",
            "start = { lat = -75.9793, lon = 36.8506,",
            "start = { lat",
            vec![
                "vehicle.start",
                "look swapped",
                "did you mean lat = 36.8506",
            ],
        ),
        (
            "chart-recovery-swapped",
            "clearance = 5.0",
            "clearance = 5.0\nrecovery = { lat = -75.9793, lon = 36.8506 }",
            "recovery = { lat",
            vec!["vehicle.recovery", "look swapped"],
        ),
    ] {
        let (file, line) = with_origin(name, from, to, mark);
        let mut w = s(&want);
        w.push(format!("{file}:{line}:"));
        cases.push((format!("{name} (check)"), s(&["check", &file]), 2, w));
    }
    // Unsatisfiable is not a location problem: the file and the field suffice.
    let (file, _) = variant(
        &dir,
        "unsatisfiable-spec",
        "F reef & F (wreck & F outfall)",
        "F reef & G !reef",
        "spec =",
    );
    cases.push((
        "unsatisfiable-spec (check)".into(),
        s(&["check", &file]),
        1,
        vec![format!("{file}: spec"), "unsatisfiable".into()],
    ));
    cases.push((
        "missing file".into(),
        s(&["check", "nonexistent.toml"]),
        2,
        s(&["nonexistent.toml", "cannot read"]),
    ));
    // `plan` reads missions too: same messages.
    let (file, line) = variant(
        &dir,
        "plan-missing-field",
        "max_accel = 0.2",
        "",
        "[vehicle]",
    );
    cases.push((
        "missing field (plan)".into(),
        s(&["plan", &file, "--out", "p.json"]),
        2,
        vec![
            format!("{file}:{line}:"),
            "vehicle.max_accel".into(),
            "missing field".into(),
        ],
    ));
    let (file, line) = variant(
        &dir,
        "plan-bad-spec",
        "F reef & F (wreck",
        "F reef & F (shipwreck",
        "spec =",
    );
    cases.push((
        "unknown proposition (plan)".into(),
        s(&["plan", &file, "--out", "p.json"]),
        2,
        vec![format!("{file}:{line}:"), "shipwreck".into(), "^".into()],
    ));
    let (file, _) = variant(
        &dir,
        "plan-unsat",
        "F reef & F (wreck & F outfall)",
        "F reef & G !reef",
        "spec =",
    );
    cases.push((
        "unsatisfiable (plan)".into(),
        s(&["plan", &file, "--out", "p.json"]),
        1,
        s(&["unsatisfiable"]),
    ));
    // A battery far too small for the starter's tour: refused on the energy bound.
    let (file, _) = variant(
        &dir,
        "plan-energy",
        "dt = 1.0",
        "dt = 1.0\nenergy_wh = 2.0",
        "energy_wh",
    );
    cases.push((
        "energy budget too small (plan)".into(),
        s(&["plan", &file, "--out", "p.json"]),
        1,
        s(&["energy budget", "vehicle.energy_wh"]),
    ));
    // Bad energy keys are named like any other.
    add_plain(
        &dir,
        &mut cases,
        "bad-reserve",
        "dt = 1.0",
        "dt = 1.0\nreserve = 1.5",
        "reserve",
        &["vehicle.reserve", "expected a fraction"],
    );
    check_all(&dir, &cases);
}

#[test]
fn export_errors() {
    let dir = scratch("export");
    let plan = serde_json::json!({
        "mission": "m", "status": "solved", "origin": {"lat": 36.85, "lon": -75.98},
        "states": [
            {"t": 0.0, "x": 0.0, "y": 0.0, "depth": 5.0},
            {"t": 10.0, "x": 15.0, "y": 0.0, "depth": 5.0}
        ],
    });
    std::fs::write(dir.join("plan.json"), plan.to_string()).unwrap();
    let cases = vec![
        (
            "moos to a non-.bhv file",
            s(&["export", "plan.json", "--format", "moos", "-o", "alpha.txt"]),
            2,
            s(&[
                "-o alpha.txt",
                "must end in `.bhv`",
                "`-o alpha.bhv`",
                "alpha.moos",
            ]),
        ),
        (
            "moos to a .moos file",
            s(&[
                "export",
                "plan.json",
                "--format",
                "moos",
                "-o",
                "alpha.moos",
            ]),
            2,
            s(&["-o alpha.moos", "must end in `.bhv`"]),
        ),
        (
            "negative depth tolerance",
            s(&[
                "export",
                "plan.json",
                "--format",
                "moos",
                "--depth-tolerance=-2",
            ]),
            2,
            s(&[
                "--depth-tolerance -2",
                "expected a finite number of metres >= 0",
            ]),
        ),
    ];
    check_all(&dir, &cases);
    assert!(!dir.join("alpha.txt").exists() && !dir.join("alpha.moos").exists());
    // And the right name writes both files.
    let o = run(
        &dir,
        &["export", "plan.json", "--format", "moos", "-o", "alpha.bhv"],
    );
    assert_eq!(o.code, 0, "{}", o.stderr);
    let moos = std::fs::read_to_string(dir.join("alpha.moos")).unwrap();
    assert!(moos.contains("behaviors = alpha.bhv"), "{moos}");
}

#[test]
fn corrupted_tables_files() {
    let dir = scratch("tables");
    let (file, _) = variant(&dir, "ok", "samples = 400", "samples = 100", "samples");
    let o = run(&dir, &["compile", &file, "-o", "ok.auvt"]);
    assert_eq!(o.code, 0, "{}", o.stderr);
    let good = std::fs::read(dir.join("ok.auvt")).unwrap();
    assert_eq!(run(&dir, &["inspect", "ok.auvt"]).code, 0);

    let write = |name: &str, bytes: &[u8]| std::fs::write(dir.join(name), bytes).unwrap();
    let fix_crc = |b: &mut Vec<u8>| {
        let n = b.len() - 4;
        let crc = auvplan_core::tables::crc32(&b[..n]);
        b[n..].copy_from_slice(&crc.to_le_bytes());
    };
    let mut flip = good.clone();
    let mid = flip.len() / 2;
    flip[mid] ^= 0x10;
    write("flip.auvt", &flip);
    write("trunc.auvt", &good[..good.len() / 3]);
    write("empty.auvt", b"");
    let mut magic = good.clone();
    magic[..4].copy_from_slice(b"JUNK");
    write("magic.auvt", &magic);
    let mut version = good.clone();
    version[4] = 9;
    fix_crc(&mut version);
    write("version.auvt", &version);
    // A NaN in the world section's first float (bounds.x_m), CRC made valid: the
    // structural checks must catch it.
    let c = auvplan_core::tables::Container::decode(&good).unwrap();
    let world = c.require(auvplan_core::Section::World).unwrap();
    let world_at = world.as_ptr() as usize - good.as_ptr() as usize;
    let mut nan = good.clone();
    nan[world_at..world_at + 4].copy_from_slice(&f32::NAN.to_le_bytes());
    fix_crc(&mut nan);
    write("nan.auvt", &nan);

    let cases = vec![
        (
            "bit flip",
            s(&["inspect", "flip.auvt"]),
            2,
            s(&["flip.auvt", "crc32", "CRC32 mismatch", "corrupted"]),
        ),
        (
            "truncated",
            s(&["inspect", "trunc.auvt"]),
            2,
            s(&["trunc.auvt", "header section"]),
        ),
        (
            "empty",
            s(&["inspect", "empty.auvt"]),
            2,
            s(&["empty.auvt", "truncated", "needs 14 bytes"]),
        ),
        (
            "bad magic",
            s(&["inspect", "magic.auvt"]),
            2,
            s(&["magic.auvt", "expected magic AUVT"]),
        ),
        (
            "version",
            s(&["inspect", "version.auvt"]),
            2,
            vec![
                "version.auvt".to_string(),
                "format version 9".to_string(),
                format!("reads version {}", auvplan_core::tables::FORMAT_VERSION),
            ],
        ),
        (
            "NaN in world",
            s(&["inspect", "nan.auvt"]),
            2,
            s(&["nan.auvt", "world section", "bounds.x_m", "finite"]),
        ),
        (
            "a mission is not tables",
            s(&["inspect", &file]),
            2,
            s(&[&file, "not an auvplan tables file"]),
        ),
        (
            "missing file",
            s(&["inspect", "nope.auvt"]),
            2,
            s(&["nope.auvt"]),
        ),
        // `plan` reads tables too and must name the file as `inspect` does.
        (
            "bit flip (plan)",
            s(&["plan", "flip.auvt", "--out", "p.json"]),
            2,
            s(&["flip.auvt", "CRC32 mismatch"]),
        ),
    ];
    check_all(&dir, &cases);
}
