//! The planner's share of each cycle: how many work units the next slice may do, set
//! from the cycle's deadline and the cost per unit the slices so far measured, and
//! what the slices did.
//!
//! The core is clock-free and counts work in units (a search iteration, an
//! improvement attempt, a unit of the heuristic build); the firmware owns the clock.
//! With a deadline (`--time-scale K`: dt / K of wall clock per answer) a slice gets
//! `plan_share` of it: budget = share x deadline / (CPU seconds per unit). The estimate
//! rises at once to any slice's measured cost per unit and decays slowly, so a phase
//! whose units cost more (extraction, verification) shrinks the next slices at once.
//! Without a deadline (lock-step) every slice gets `plan_budget` units, and the same
//! seed gives the same cycles, run after run.

use crate::timing::CycleStats;

/// CPU seconds per unit assumed before any slice is measured: about twice a search
/// iteration of the bench missions here.
const INITIAL_S_PER_UNIT: f64 = 100.0e-6;
/// Weight of a new sample when the estimate decays toward it.
const DECAY: f64 = 0.05;
/// Most units a slice gets whatever the measurements say.
const MAX_BUDGET: u32 = 100_000;

#[derive(Debug, Clone)]
pub struct Slicer {
    /// Answer deadline, s (`dt / K`); `None` in lock-step.
    deadline_s: Option<f64>,
    share: f64,
    fixed: u32,
    s_per_unit: f64,
    /// Every slice's thread CPU time (its histogram gives the median and the worst).
    pub cpu: CycleStats,
    /// Most units one slice did.
    pub units_max: u32,
    /// Slices of the search in progress, and the most any search took.
    search_slices: u32,
    pub search_slices_max: u32,
    /// Searches that finished (found or failed).
    pub searches: u32,
}

impl Slicer {
    pub fn new(share: f64, fixed: u32) -> Self {
        Slicer {
            deadline_s: None,
            share,
            fixed: fixed.max(1),
            s_per_unit: INITIAL_S_PER_UNIT,
            cpu: CycleStats::new(None),
            units_max: 0,
            search_slices: 0,
            search_slices_max: 0,
            searches: 0,
        }
    }

    /// The answer deadline the main loop works to (`None`: lock-step).
    pub fn set_deadline(&mut self, deadline_s: Option<f64>) {
        self.deadline_s = deadline_s.filter(|d| d.is_finite() && *d > 0.0);
        self.cpu.deadline_s = self.deadline_s.map(|d| d * self.share);
    }

    /// Units the next slice may do.
    pub fn budget(&self) -> u32 {
        match self.deadline_s {
            None => self.fixed,
            Some(d) => {
                let units = self.share * d / self.s_per_unit.max(1.0e-9);
                (units as u32).clamp(1, MAX_BUDGET)
            }
        }
    }

    /// One slice took `cpu_s` of thread CPU time for `units` units of work.
    pub fn record(&mut self, cpu_s: f64, units: u32, finished: bool) {
        self.cpu.record(cpu_s, cpu_s);
        self.units_max = self.units_max.max(units);
        if units > 0 && cpu_s.is_finite() && cpu_s >= 0.0 {
            let sample = cpu_s / f64::from(units);
            self.s_per_unit = if sample > self.s_per_unit {
                sample
            } else {
                self.s_per_unit + DECAY * (sample - self.s_per_unit)
            };
        }
        self.search_slices = self.search_slices.saturating_add(1);
        if finished {
            self.search_slices_max = self.search_slices_max.max(self.search_slices);
            self.search_slices = 0;
            self.searches = self.searches.saturating_add(1);
        }
    }

    /// `key value` lines for `cycle-stats.txt`.
    pub fn report(&self) -> String {
        format!(
            "slices {}\nslice_cpu_max_s {}\nslice_cpu_median_s {}\nslice_units_max {}\nslice_budget_last {}\nslices_per_search_max {}\nsearches {}\nplan_share {}\n",
            self.cpu.answers,
            self.cpu.cpu_max_s,
            self.cpu.wall_quantile_s(0.5),
            self.units_max,
            self.budget(),
            self.search_slices_max,
            self.searches,
            self.share,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_budget_follows_the_deadline_and_the_measured_cost() {
        let mut s = Slicer::new(0.25, 200);
        assert_eq!(s.budget(), 200, "lock-step: the fixed budget");
        s.set_deadline(Some(0.020));
        // 5 ms at the assumed 100 us a unit.
        assert_eq!(s.budget(), 50);
        // Units that cost 1 ms: the next slice shrinks at once to 5.
        s.record(0.010, 10, false);
        assert_eq!(s.budget(), 5);
        // Cheap units: it grows back, slowly.
        for _ in 0..200 {
            s.record(0.000_5, 10, false);
        }
        let b = s.budget();
        assert!((90..=101).contains(&b), "{b}");
        s.record(0.001, 10, true);
        assert_eq!(s.search_slices_max, 202);
        assert_eq!(s.searches, 1);
        assert!(s.report().contains("slices 202\n"));
    }
}
