//! Statistics over benchmark rows: mean and sd, medians, and the per-cell summary.

use super::*;

/// Mean and (sample) standard deviation.
pub fn mean_sd(v: &[f64]) -> (f64, f64) {
    if v.is_empty() {
        return (f64::NAN, f64::NAN);
    }
    let m = v.iter().sum::<f64>() / v.len() as f64;
    let var = if v.len() > 1 {
        v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (v.len() - 1) as f64
    } else {
        0.0
    };
    (m, var.sqrt())
}

pub fn median(v: &[f64]) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    let k = s.len();
    if k % 2 == 1 {
        s[k / 2]
    } else {
        0.5 * (s[k / 2 - 1] + s[k / 2])
    }
}

/// Per (approach, kind, n): the solved runs' times, and the run count.
#[derive(Debug, Clone, PartialEq)]
pub struct Cell {
    pub approach: String,
    pub kind: Kind,
    pub n: usize,
    pub runs: usize,
    pub solved_times: Vec<f64>,
    /// Runs the pipeline refused before planning ([`Row::error`]).
    pub errors: usize,
}

impl Cell {
    /// Every run was refused before planning: no planner figure at this n.
    pub fn all_errors(&self) -> bool {
        self.runs > 0 && self.errors == self.runs
    }
}

/// Groups rows into cells, approaches in first-seen order ([`Row::skipped`] rows, of
/// runs not made, make no cell: see [`stops`]).
pub fn cells(rows: &[Row]) -> Vec<Cell> {
    let mut out: Vec<Cell> = Vec::new();
    for r in rows.iter().filter(|r| !r.is_skipped()) {
        let i = match out
            .iter()
            .position(|c| c.approach == r.approach && c.kind == r.mission && c.n == r.n)
        {
            Some(i) => i,
            None => {
                out.push(Cell {
                    approach: r.approach.clone(),
                    kind: r.mission,
                    n: r.n,
                    runs: 0,
                    solved_times: Vec::new(),
                    errors: 0,
                });
                out.len() - 1
            }
        };
        let c = &mut out[i];
        c.runs += 1;
        c.errors += usize::from(r.is_error());
        if r.solved {
            c.solved_times.push(r.time_s);
        }
    }
    out
}

/// The series of the figure: (approach, kind) in first-seen order.
pub(super) fn series(rows: &[Row]) -> Vec<(String, Kind)> {
    let mut s: Vec<(String, Kind)> = Vec::new();
    for r in rows {
        if !s.iter().any(|(a, k)| *a == r.approach && *k == r.mission) {
            s.push((r.approach.clone(), r.mission));
        }
    }
    s
}

/// Where a series timed out: the first n at which every run of (approach, kind)
/// ended by the time limit, and the larger n not run because of it (the full sweep's
/// stop rule).
#[derive(Debug, Clone, PartialEq)]
pub struct Stop {
    pub approach: String,
    pub kind: Kind,
    /// The first n with runs, all timed out.
    pub n: usize,
    pub runs: usize,
    /// The larger n skipped (not run), ascending.
    pub skipped: Vec<usize>,
}

impl Stop {
    /// "all 5 runs timed out at n = 4; n = 5..30 not run (6 values)".
    pub fn describe(&self) -> String {
        let mut s = format!("all {} runs timed out at n = {}", self.runs, self.n);
        match self.skipped.as_slice() {
            [] => {}
            [k] => s.push_str(&format!("; n = {k} not run")),
            [a, .., b] => s.push_str(&format!(
                "; n = {a}..{b} not run ({} values)",
                self.skipped.len()
            )),
        }
        s
    }
}

/// Per series (first-seen order), its [`Stop`] if at some n every run timed out.
pub fn stops(rows: &[Row]) -> Vec<Stop> {
    let mut out = Vec::new();
    for (a, k) in series(rows) {
        let of = |r: &&Row| r.approach == a && r.mission == k;
        let mut ns: Vec<usize> = rows.iter().filter(of).map(|r| r.n).collect();
        ns.sort_unstable();
        ns.dedup();
        let first = ns.into_iter().find(|&n| {
            let mut runs = rows
                .iter()
                .filter(of)
                .filter(|r| r.n == n && !r.is_skipped());
            let first = runs.next();
            first.is_some_and(Row::is_timeout) && runs.all(Row::is_timeout)
        });
        let Some(n) = first else { continue };
        let runs = rows
            .iter()
            .filter(of)
            .filter(|r| r.n == n && !r.is_skipped())
            .count();
        let mut skipped: Vec<usize> = rows
            .iter()
            .filter(of)
            .filter(|r| r.is_skipped() && r.n > n)
            .map(|r| r.n)
            .collect();
        skipped.sort_unstable();
        skipped.dedup();
        out.push(Stop {
            approach: a,
            kind: k,
            n,
            runs,
            skipped,
        });
    }
    out
}

/// A cell where no run solved and not every run timed out or was refused: the
/// planner ended otherwise (a capacity, tables it cannot use, ...).
#[derive(Debug, Clone, PartialEq)]
pub struct Unsolved {
    pub approach: String,
    pub kind: Kind,
    pub n: usize,
    /// The runs' final statuses with their counts, most common first.
    pub statuses: Vec<(String, usize)>,
}

impl Unsolved {
    /// "2 x BadTables(LeadNeedsSingleDfa)" (statuses and counts).
    pub fn describe(&self) -> String {
        self.statuses
            .iter()
            .map(|(s, c)| format!("{c} x {s}"))
            .collect::<Vec<_>>()
            .join(", ")
    }
}

/// The [`Unsolved`] cells, in row order.
pub fn unsolved(rows: &[Row]) -> Vec<Unsolved> {
    let mut out: Vec<Unsolved> = Vec::new();
    for c in cells(rows) {
        let rs: Vec<&Row> = rows
            .iter()
            .filter(|r| r.approach == c.approach && r.mission == c.kind && r.n == c.n)
            .filter(|r| !r.is_skipped())
            .collect();
        if !c.solved_times.is_empty() || c.all_errors() || rs.iter().all(|r| r.is_timeout()) {
            continue;
        }
        let mut statuses: Vec<(String, usize)> = Vec::new();
        for r in rs {
            match statuses.iter_mut().find(|(s, _)| *s == r.status) {
                Some((_, k)) => *k += 1,
                None => statuses.push((r.status.clone(), 1)),
            }
        }
        statuses.sort_by_key(|s| std::cmp::Reverse(s.1));
        out.push(Unsolved {
            approach: c.approach,
            kind: c.kind,
            n: c.n,
            statuses,
        });
    }
    out
}
