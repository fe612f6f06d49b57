//! Lost frames and overruns judged the way a drive experiences them: by how many come in a
//! row and how many fall in any window of time, never by a total over the whole motion
//! (whose chance of a stop would grow with the motion's length).
//!
//! A drive in CSP rides through a short gap of set-points (it holds or interpolates, and
//! its SyncManager watchdog, typically 100 ms, covers the gap); what harms the motion is a
//! gap that lasts, or gaps that keep coming. So events are judged twice:
//! - by *run*: consecutive cycles with an event (an overrun that skipped k periods counts
//!   k), which says how long one gap lasts; more than `run_limit` stops;
//! - by *incidents in a window*: how many runs began in the last `window` cycles, which
//!   says how often gaps come, whatever their length; more than `window_limit` stops.

/// The two limits of one kind of event, and its window in cycles.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct FaultLimits {
    /// Longest tolerated run of consecutive events.
    pub run_limit: u64,
    /// Most incidents (runs begun) tolerated in any `window` consecutive cycles.
    pub window_limit: u64,
    /// Window length, cycles (>= 1).
    pub window: usize,
}

/// What a counter saw over an execution.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct FaultSummary {
    /// Events in all.
    pub total: u64,
    /// Longest run of consecutive events.
    pub longest_run: u64,
    /// Most incidents (runs of events) begun within any window.
    pub worst_window: u64,
}

/// The counter of one kind of event. Allocates its window once, in [`FaultCounter::new`];
/// [`FaultCounter::record`] never allocates.
#[derive(Debug, Clone)]
pub(crate) struct FaultCounter {
    limits: FaultLimits,
    /// Per cycle of the last `window`: whether an incident began there, a ring.
    ring: Vec<bool>,
    head: usize,
    in_window: u64,
    run: u64,
    summary: FaultSummary,
    /// The run and window count when a limit was first exceeded.
    tripped: Option<(u64, u64)>,
}

impl FaultCounter {
    pub fn new(limits: FaultLimits) -> FaultCounter {
        FaultCounter {
            limits,
            ring: vec![false; limits.window.max(1)],
            head: 0,
            in_window: 0,
            run: 0,
            summary: FaultSummary::default(),
            tripped: None,
        }
    }

    /// Records one cycle with `events` events (0: a clean cycle, which ends any run);
    /// true when a limit is now exceeded.
    pub fn record(&mut self, events: u64) -> bool {
        let begins = events > 0 && self.run == 0;
        self.in_window -= u64::from(self.ring[self.head]);
        self.ring[self.head] = begins;
        self.in_window += u64::from(begins);
        self.head = (self.head + 1) % self.ring.len();
        self.run = if events == 0 { 0 } else { self.run + events };
        let s = &mut self.summary;
        s.total += events;
        s.longest_run = s.longest_run.max(self.run);
        s.worst_window = s.worst_window.max(self.in_window);
        let exceeded =
            self.run > self.limits.run_limit || self.in_window > self.limits.window_limit;
        if exceeded && self.tripped.is_none() {
            self.tripped = Some((self.run, self.in_window));
        }
        exceeded
    }

    /// Why a limit was first exceeded, in words: `what` names the events ("frames lost"),
    /// `happened` says they happened ("frames were lost"); `period` is the cycle, s.
    pub fn describe(&self, what: &str, happened: &str, period: f64) -> String {
        let l = self.limits;
        let window_ms = l.window as f64 * period * 1e3;
        let (run, in_window) = self.tripped.unwrap_or((self.run, self.in_window));
        if run > l.run_limit {
            format!(
                "{run} {what} in a row, more than the {} tolerated ({} in all)",
                l.run_limit, self.summary.total
            )
        } else {
            format!(
                "{happened} {in_window} times within {window_ms:.0} ms, more often than the {} \
                 tolerated ({} in all)",
                l.window_limit, self.summary.total
            )
        }
    }

    pub fn summary(&self) -> FaultSummary {
        self.summary
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn counter(run_limit: u64, window_limit: u64, window: usize) -> FaultCounter {
        FaultCounter::new(FaultLimits {
            run_limit,
            window_limit,
            window,
        })
    }

    #[test]
    fn isolated_events_never_exceed_however_many() {
        let mut c = counter(50, 10, 100);
        for cycle in 0..100_000 {
            assert!(!c.record(u64::from(cycle % 50 == 0)), "cycle {cycle}");
        }
        let s = c.summary();
        assert_eq!((s.total, s.longest_run, s.worst_window), (2000, 1, 2));
    }

    #[test]
    fn a_run_longer_than_its_limit_exceeds() {
        let mut c = counter(3, 10, 100);
        assert!(!c.record(1) && !c.record(1) && !c.record(1));
        assert!(c.record(1));
        assert!(
            c.describe("frames lost", "frames were lost", 1e-3)
                .starts_with("4 frames lost in a row, more than the 3")
        );
        // One overrun that skipped five periods is a run of five, and one incident.
        let mut c = counter(3, 10, 100);
        assert!(c.record(5));
        assert_eq!(c.summary().worst_window, 1);
    }

    #[test]
    fn incidents_within_the_window_exceed_and_old_ones_drop_out() {
        let mut c = counter(50, 10, 100);
        // Every other cycle: runs of one, the 11th incident within 21 cycles exceeds.
        for cycle in 0..20 {
            assert!(!c.record(u64::from(cycle % 2 == 0)));
        }
        assert!(c.record(1));
        assert!(
            c.describe("overruns", "cycles overran", 1e-3)
                .contains("cycles overran 11 times within 100 ms, more often than the 10")
        );
        // A long run is one incident: judged by its length only.
        let mut long = counter(50, 10, 100);
        for _ in 0..40 {
            assert!(!long.record(1));
        }
        assert_eq!(long.summary().worst_window, 1);
        // 100 clean cycles later the burst has left the window.
        for _ in 0..100 {
            c.record(0);
        }
        assert!(!c.record(1));
        assert_eq!(c.summary().worst_window, 11);
    }
}
