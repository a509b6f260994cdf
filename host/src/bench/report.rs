//! The markdown report tables: results, ablations and speed-up ratios.

use super::*;

/// The results table (markdown): per approach, kind and n, solved runs and the median
/// and mean +- sd of time over solved runs.
pub fn table(rows: &[Row]) -> String {
    let mut s = String::from(
        "| approach | mission | n | solved | median s | mean ± sd s |\n|---|---|---|---|---|---|\n",
    );
    for c in cells(rows) {
        let (m, sd) = mean_sd(&c.solved_times);
        let (med, ms) = if c.all_errors() {
            ("error".to_string(), "—".to_string())
        } else if c.solved_times.is_empty() {
            ("—".to_string(), "—".to_string())
        } else {
            (
                format!("{:.2}", median(&c.solved_times)),
                format!("{m:.2} ± {sd:.2}"),
            )
        };
        let _ = writeln!(
            s,
            "| {} | {} | {} | {}/{} | {med} | {ms} |",
            c.approach,
            c.kind.name(),
            c.n,
            c.solved_times.len(),
            c.runs
        );
    }
    let mut refused: Vec<(String, Kind, usize, &str)> = Vec::new();
    for r in rows.iter().filter(|r| r.is_error()) {
        if !refused
            .iter()
            .any(|(a, k, n, _)| *a == r.approach && *k == r.mission && *n == r.n)
        {
            refused.push((r.approach.clone(), r.mission, r.n, &r.status));
        }
    }
    if !refused.is_empty() {
        s.push_str("\nRefused before planning (not counted as time-outs):\n");
        for (a, k, n, why) in refused {
            let _ = writeln!(s, "- {a}, {}-{n}: {why}", k.name());
        }
    }
    let failed = unsolved(rows);
    if !failed.is_empty() {
        s.push_str("\nUnsolved, not by the time limit (the sweep goes on):\n");
        for u in failed {
            let _ = writeln!(
                s,
                "- {}, {}-{}: {}",
                u.approach,
                u.kind.name(),
                u.n,
                u.describe()
            );
        }
    }
    let stops = stops(rows);
    if !stops.is_empty() {
        s.push_str("\nTimed out (the first n at which every run of an approach timed out):\n");
        for st in stops {
            let _ = writeln!(
                s,
                "- {}, {}: {}",
                st.approach,
                st.kind.name(),
                st.describe()
            );
        }
    }
    s
}

/// Per variant and kind over every n: solved share and median time (time-outs count at
/// the limit, so failures are not hidden by the median of the successes).
pub fn ablation_table(rows: &[Row], time_limit_s: f64) -> String {
    let mut s = String::from(
        "| variant | mission | solved | median s (failures at limit) | mean s of solved |\n|---|---|---|---|---|\n",
    );
    for (a, k) in series(rows) {
        let rs: Vec<&Row> = rows
            .iter()
            .filter(|r| r.approach == a && r.mission == k && !r.is_skipped())
            .collect();
        let all: Vec<f64> = rs
            .iter()
            .map(|r| if r.solved { r.time_s } else { time_limit_s })
            .collect();
        let ok: Vec<f64> = rs.iter().filter(|r| r.solved).map(|r| r.time_s).collect();
        let _ = writeln!(
            s,
            "| {a} | {} | {}/{} | {:.2} | {:.2} |",
            k.name(),
            ok.len(),
            rs.len(),
            median(&all),
            mean_sd(&ok).0
        );
    }
    s
}

/// Ratios of mean times (solved runs) of `prior`, `prior + our steering` and `ompl` to
/// `new`, per kind and n.
pub fn ratio_table(rows: &[Row]) -> String {
    let cs = cells(rows);
    let mean = |a: &str, k: Kind, n: usize| {
        cs.iter()
            .find(|c| c.approach == a && c.kind == k && c.n == n && !c.solved_times.is_empty())
            .map(|c| mean_sd(&c.solved_times).0)
    };
    let others: Vec<&str> = ["prior", PRIOR_STEERED, "ompl"]
        .into_iter()
        .filter(|o| rows.iter().any(|r| r.approach == *o))
        .collect();
    if others.is_empty() || !rows.iter().any(|r| r.approach == "new") {
        return String::new();
    }
    let mut s = format!(
        "\n| mission | n |{}\n|---|---|{}\n",
        others
            .iter()
            .map(|o| format!(" {o} / new |"))
            .collect::<String>(),
        "---|".repeat(others.len())
    );
    let mut keys: Vec<(Kind, usize)> = cs.iter().map(|c| (c.kind, c.n)).collect();
    keys.sort();
    keys.dedup();
    for (k, n) in keys {
        let _ = write!(s, "| {} | {n} |", k.name());
        for o in &others {
            match (mean(o, k, n), mean("new", k, n)) {
                (Some(x), Some(y)) if y > 0.0 => {
                    let _ = write!(s, " {:.2} |", x / y);
                }
                _ => s.push_str(" — |"),
            }
        }
        s.push('\n');
    }
    s
}
