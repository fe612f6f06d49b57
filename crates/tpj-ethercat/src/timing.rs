//! Cycle timing statistics without allocation: measured periods (mean, max), the jitter
//! |period - nominal| (max and 99th percentile, from a preallocated histogram) and the
//! CPU time of tpj's own work per cycle (mean, max).

/// Width of one jitter histogram bin, ns.
const BIN_NS: u64 = 1_000;
/// Number of jitter histogram bins; jitter beyond `BINS * BIN_NS` (4.096 ms) falls in the
/// last bin, whose percentile reads as the largest jitter seen.
const BINS: usize = 4096;

/// Period, jitter and work-time statistics of one execution. All times in ns.
/// Allocates once in [`TimingStats::new`]; recording and reading never allocate.
#[derive(Debug, Clone)]
pub struct TimingStats {
    nominal_ns: u64,
    histogram: Box<[u32; BINS]>,
    periods: u64,
    period_sum_ns: u128,
    period_max_ns: u64,
    jitter_max_ns: u64,
    works: u64,
    work_sum_ns: u128,
    work_max_ns: u64,
}

/// The statistics as numbers, ns.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TimingSummary {
    pub period_mean_ns: f64,
    pub period_max_ns: f64,
    pub jitter_p99_ns: f64,
    pub jitter_max_ns: f64,
    pub work_mean_ns: f64,
    pub work_max_ns: f64,
}

impl TimingStats {
    /// Empty statistics for a nominal period of `nominal_ns`.
    pub fn new(nominal_ns: u64) -> TimingStats {
        TimingStats {
            nominal_ns,
            histogram: Box::new([0; BINS]),
            periods: 0,
            period_sum_ns: 0,
            period_max_ns: 0,
            jitter_max_ns: 0,
            works: 0,
            work_sum_ns: 0,
            work_max_ns: 0,
        }
    }

    /// Forgets everything recorded (keeps the nominal period).
    pub fn reset(&mut self) {
        self.histogram.fill(0);
        self.periods = 0;
        self.period_sum_ns = 0;
        self.period_max_ns = 0;
        self.jitter_max_ns = 0;
        self.works = 0;
        self.work_sum_ns = 0;
        self.work_max_ns = 0;
    }

    /// Records one measured period (time between two consecutive cycle starts).
    pub fn record_period(&mut self, period_ns: u64) {
        let jitter = period_ns.abs_diff(self.nominal_ns);
        let bin = ((jitter / BIN_NS) as usize).min(BINS - 1);
        self.histogram[bin] = self.histogram[bin].saturating_add(1);
        self.periods += 1;
        self.period_sum_ns += u128::from(period_ns);
        self.period_max_ns = self.period_max_ns.max(period_ns);
        self.jitter_max_ns = self.jitter_max_ns.max(jitter);
    }

    /// Records the CPU time of one cycle's own work.
    pub fn record_work(&mut self, work_ns: u64) {
        self.works += 1;
        self.work_sum_ns += u128::from(work_ns);
        self.work_max_ns = self.work_max_ns.max(work_ns);
    }

    /// The 99th percentile of the jitter: the upper edge of the bin holding it (so
    /// within `BIN_NS` above the true value), never more than the largest jitter seen.
    fn jitter_p99_ns(&self) -> u64 {
        if self.periods == 0 {
            return 0;
        }
        let rank = (self.periods * 99).div_ceil(100);
        let mut seen = 0u64;
        for (bin, &count) in self.histogram.iter().enumerate() {
            seen += u64::from(count);
            if seen >= rank && bin < BINS - 1 {
                return ((bin as u64 + 1) * BIN_NS).min(self.jitter_max_ns);
            }
        }
        self.jitter_max_ns
    }

    /// The statistics recorded so far (zeros when nothing was).
    pub fn summary(&self) -> TimingSummary {
        let mean = |sum: u128, n: u64| if n == 0 { 0.0 } else { sum as f64 / n as f64 };
        TimingSummary {
            period_mean_ns: mean(self.period_sum_ns, self.periods),
            period_max_ns: self.period_max_ns as f64,
            jitter_p99_ns: self.jitter_p99_ns() as f64,
            jitter_max_ns: self.jitter_max_ns as f64,
            work_mean_ns: mean(self.work_sum_ns, self.works),
            work_max_ns: self.work_max_ns as f64,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn percentile_mean_and_max_of_known_periods() {
        let mut s = TimingStats::new(1_000_000);
        // 990 exact periods, 10 periods 5 us long (jitter 5 us), one 3 ms period.
        for _ in 0..990 {
            s.record_period(1_000_000);
        }
        for _ in 0..10 {
            s.record_period(1_005_000);
        }
        s.record_period(3_000_000);
        let m = s.summary();
        assert_eq!(m.period_max_ns, 3_000_000.0);
        assert_eq!(m.jitter_max_ns, 2_000_000.0);
        // Rank 1000 of 1001 lies among the 5 us jitters: bin [5, 6) us.
        assert_eq!(m.jitter_p99_ns, 6_000.0);
        let mean = (990.0 * 1e6 + 10.0 * 1.005e6 + 3e6) / 1001.0;
        assert!((m.period_mean_ns - mean).abs() < 1e-6);
        s.record_work(100);
        s.record_work(300);
        assert_eq!(s.summary().work_mean_ns, 200.0);
        assert_eq!(s.summary().work_max_ns, 300.0);
        s.reset();
        assert_eq!(s.summary(), TimingSummary::default());
    }

    #[test]
    fn percentile_never_exceeds_the_largest_jitter() {
        let mut s = TimingStats::new(1_000_000);
        s.record_period(1_000_100);
        assert_eq!(s.summary().jitter_p99_ns, 100.0);
        s.record_period(1_000_000 + 10 * BINS as u64 * BIN_NS);
        assert_eq!(s.summary().jitter_p99_ns, s.summary().jitter_max_ns);
    }
}
