//! Per-cycle timing of the main loop: wall time, and the loop thread's own CPU time
//! (`CLOCK_THREAD_CPUTIME_ID`), which separates the cost of the firmware's work from
//! scheduling noise on a shared machine. Fixed storage: a log-spaced histogram gives
//! the 99th percentile without keeping every sample.
#![allow(unsafe_code)]

/// The calling thread's CPU time, s; `None` if the clock is not available.
pub fn thread_cpu_s() -> Option<f64> {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: `ts` is a valid, writable timespec for the duration of the call, and
    // CLOCK_THREAD_CPUTIME_ID is a clock id every Linux kernel since 2.6 provides.
    let rc = unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut ts) };
    (rc == 0).then_some(ts.tv_sec as f64 + ts.tv_nsec as f64 * 1.0e-9)
}

/// Histogram buckets: 1 us to 100 s, 40 per decade.
const BUCKETS: usize = 320;
const MIN_S: f64 = 1.0e-6;
const PER_DECADE: f64 = 40.0;

/// Timing of the cycles that answered a navigation message.
#[derive(Debug, Clone)]
pub struct CycleStats {
    /// Answer deadline, s (`dt / time_scale`); `None` in lock-step.
    pub deadline_s: Option<f64>,
    pub answers: u64,
    pub cpu_max_s: f64,
    pub wall_max_s: f64,
    /// Answers whose cycle took longer than the deadline on the wall clock.
    pub deadline_misses: u64,
    /// Answers whose cycle used more than the deadline in thread CPU time.
    pub deadline_misses_cpu: u64,
    wall_hist: [u32; BUCKETS],
}

impl CycleStats {
    pub fn new(deadline_s: Option<f64>) -> Self {
        CycleStats {
            deadline_s,
            answers: 0,
            cpu_max_s: 0.0,
            wall_max_s: 0.0,
            deadline_misses: 0,
            deadline_misses_cpu: 0,
            wall_hist: [0; BUCKETS],
        }
    }

    fn bucket(s: f64) -> usize {
        // NaN and anything below the first edge go to the first bucket.
        if s.is_nan() || s <= MIN_S {
            return 0;
        }
        let b = (libm::log10(s / MIN_S) * PER_DECADE) as usize;
        b.min(BUCKETS - 1)
    }

    /// The upper edge of bucket `b`, s.
    fn edge(b: usize) -> f64 {
        MIN_S * libm::pow(10.0, (b + 1) as f64 / PER_DECADE)
    }

    /// Records one answering cycle.
    pub fn record(&mut self, wall_s: f64, cpu_s: f64) {
        self.answers += 1;
        self.wall_max_s = self.wall_max_s.max(wall_s);
        self.cpu_max_s = self.cpu_max_s.max(cpu_s);
        if let Some(d) = self.deadline_s {
            self.deadline_misses += u64::from(wall_s > d);
            self.deadline_misses_cpu += u64::from(cpu_s > d);
        }
        if let Some(h) = self.wall_hist.get_mut(Self::bucket(wall_s)) {
            *h = h.saturating_add(1);
        }
    }

    /// The 99th percentile of the wall time, s (the bucket's upper edge: at most 6%
    /// above the true value).
    pub fn wall_p99_s(&self) -> f64 {
        self.wall_quantile_s(0.99)
    }

    /// The `q` quantile of the wall time, s, to the histogram's resolution (as above).
    pub fn wall_quantile_s(&self, q: f64) -> f64 {
        let want = (self.answers as f64 * q).ceil() as u64;
        let mut seen = 0u64;
        for (b, n) in self.wall_hist.iter().enumerate() {
            seen += u64::from(*n);
            if seen >= want && seen > 0 {
                return Self::edge(b).min(self.wall_max_s);
            }
        }
        0.0
    }

    /// `key value` lines, as `auvplan run` reads them.
    pub fn report(&self, replan_latency_max_s: f32) -> String {
        format!(
            "answers {}\ncycle_cpu_max_s {}\ncycle_wall_max_s {}\ncycle_wall_p99_s {}\ndeadline_s {}\ndeadline_misses {}\ndeadline_misses_cpu {}\nreplan_latency_max_s {}\n",
            self.answers,
            self.cpu_max_s,
            self.wall_max_s,
            self.wall_p99_s(),
            self.deadline_s.unwrap_or(0.0),
            self.deadline_misses,
            self.deadline_misses_cpu,
            replan_latency_max_s,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_misses_and_takes_the_99th_percentile() {
        let mut s = CycleStats::new(Some(0.02));
        for _ in 0..990 {
            s.record(0.001, 0.0008);
        }
        for _ in 0..10 {
            s.record(0.05, 0.01);
        }
        assert_eq!(s.answers, 1000);
        assert_eq!((s.deadline_misses, s.deadline_misses_cpu), (10, 0));
        assert_eq!((s.wall_max_s, s.cpu_max_s), (0.05, 0.01));
        let p99 = s.wall_p99_s();
        assert!((0.001..=0.00106).contains(&p99), "{p99}");
        s.record(0.05, 0.03);
        assert_eq!(s.deadline_misses_cpu, 1);
        assert!(s.wall_p99_s() > 0.04);
    }

    #[test]
    fn the_thread_clock_advances_with_work() {
        let a = thread_cpu_s().unwrap();
        let mut x = 0u64;
        for i in 0..5_000_000u64 {
            x = x.wrapping_mul(31).wrapping_add(i);
        }
        assert!(x != 1);
        assert!(thread_cpu_s().unwrap() > a);
    }
}
