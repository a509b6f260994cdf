//! `auvplan bench` smoke test: a tiny sweep in-process (both approaches, both mission
//! kinds, n in {1, 2}, one seed), checked for real properties of its outputs; and the
//! command's bad-input exits.

use auvplan::bench::{CSV_HEADER, Config, run_to_dir};

/// Tags of `svg` open and close in nesting order (self-closing tags aside).
fn balanced(svg: &str) -> bool {
    let mut stack: Vec<String> = Vec::new();
    let mut rest = svg;
    while let Some(i) = rest.find('<') {
        rest = &rest[i + 1..];
        let Some(j) = rest.find('>') else {
            return false;
        };
        let tag = &rest[..j];
        rest = &rest[j + 1..];
        if tag.ends_with('/') || tag.starts_with('?') || tag.starts_with('!') {
            continue;
        }
        let name: String = tag
            .trim_start_matches('/')
            .chars()
            .take_while(|c| c.is_ascii_alphanumeric())
            .collect();
        if tag.starts_with('/') {
            if stack.pop().as_deref() != Some(name.as_str()) {
                return false;
            }
        } else {
            stack.push(name);
        }
    }
    stack.is_empty()
}

#[test]
fn tiny_sweep_writes_one_row_per_run_and_a_figure_with_one_path_per_series() {
    let dir = std::env::temp_dir().join(format!("auvplan-bench-smoke-{}", std::process::id()));
    let mut cfg = Config::quick(5.0);
    cfg.ns = vec![1, 2];
    cfg.seeds = 1;
    cfg.progress = false;
    let rows = run_to_dir(&cfg, &dir, "results.csv", true).unwrap();
    let runs = 2 * 2 * 2;
    assert_eq!(rows.len(), runs);

    let csv = std::fs::read_to_string(dir.join("results.csv")).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines[0], CSV_HEADER);
    assert_eq!(lines.len(), runs + 1);
    let cols: Vec<&str> = CSV_HEADER.split(',').collect();
    for want in [
        "approach",
        "mission",
        "n",
        "seed",
        "solved",
        "time_s",
        "decomposition_s",
        "dfa_s",
        "iterations",
        "vertices",
        "cost_s",
        "length_m",
    ] {
        assert!(cols.contains(&want), "missing column {want}");
    }
    let col = |name: &str| cols.iter().position(|c| *c == name).unwrap();
    let mut seen = std::collections::BTreeSet::new();
    for l in &lines[1..] {
        let f: Vec<&str> = l.split(',').collect();
        assert_eq!(f.len(), cols.len(), "{l}");
        let key = (
            f[col("approach")],
            f[col("mission")],
            f[col("n")],
            f[col("seed")],
        );
        assert!(seen.insert(key), "duplicate run {l}");
        assert!(["new", "prior"].contains(&f[col("approach")]));
        assert!(["coverage", "ordered"].contains(&f[col("mission")]));
        let t: f64 = f[col("time_s")].parse().unwrap();
        assert!(t > 0.0 && t < 60.0, "{l}");
        if f[col("approach")] == "new" {
            assert_eq!(f[col("solved")], "1", "the new approach must solve: {l}");
        }
        if f[col("solved")] == "1" {
            assert!(f[col("length_m")].parse::<f64>().unwrap() > 100.0, "{l}");
            assert!(f[col("cost_s")].parse::<f64>().unwrap() > 0.0, "{l}");
            assert!(f[col("iterations")].parse::<u32>().unwrap() >= 1, "{l}");
        }
    }

    let svg = std::fs::read_to_string(dir.join("fig3.svg")).unwrap();
    assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
    assert!(balanced(&svg), "unbalanced SVG tags");
    let series = svg.matches("class=\"series\"").count();
    // new/prior x coverage/ordered, each with at least one solved point.
    let solved_series = [
        "new coverage",
        "new ordered",
        "prior coverage",
        "prior ordered",
    ]
    .iter()
    .filter(|s| {
        let (a, k) = s.split_once(' ').unwrap();
        rows.iter()
            .any(|r| r.approach == a && r.mission.name() == k && r.solved)
    })
    .count();
    assert_eq!(series, solved_series);
    assert!(series >= 2);
    for s in [
        "new (PRM + classes)",
        "prior (grid + lead)",
        "number of areas n",
        "time [s]",
    ] {
        assert!(svg.contains(s), "figure lacks {s:?}");
    }
    // Redrawing from the CSV gives the same series (times are rounded in the CSV).
    let re = dir.join("replot");
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_auvplan"))
        .args(["bench", "--time-limit", "5", "--replot"])
        .arg(dir.join("results.csv"))
        .arg("--out")
        .arg(&re)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let again = std::fs::read_to_string(re.join("fig3.svg")).unwrap();
    assert!(balanced(&again));
    let ids = |s: &str| -> Vec<String> {
        s.lines()
            .filter_map(|l| l.split("data-series=\"").nth(1))
            .map(|r| r.split('"').next().unwrap_or("").to_string())
            .collect()
    };
    assert_eq!(ids(&again), ids(&svg));
    assert_eq!(ids(&svg).len(), series);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bad_options_exit_2() {
    let exe = env!("CARGO_BIN_EXE_auvplan");
    for args in [
        &["bench", "--time-limit=-1"][..],
        &["bench", "--seeds", "0"],
        &["bench", "--n", "31"],
        &["bench", "--approaches", "new,bogus"],
        &["bench", "--replot", "/nonexistent/results.csv"],
    ] {
        let out = std::process::Command::new(exe).args(args).output().unwrap();
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains("error:"), "{args:?}: {err}");
    }
}
