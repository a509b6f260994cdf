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
}

/// Groups rows into cells, approaches in first-seen order.
pub fn cells(rows: &[Row]) -> Vec<Cell> {
    let mut out: Vec<Cell> = Vec::new();
    for r in rows {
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
                });
                out.len() - 1
            }
        };
        let c = &mut out[i];
        c.runs += 1;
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
