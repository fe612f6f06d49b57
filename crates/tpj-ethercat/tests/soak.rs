//! Endurance on a busy host: 30 executions back to back on six emulated drives
//! (`sim:6`), the short path there and back, while two CPU hogs keep both cores of the
//! machine busy, with the default fault criteria and the default real-time setup. Every
//! execution must complete; the worst run, window, jitter and tpj's CPU time per cycle
//! are printed for the records.
//!
//! A virtual machine's host can take a CPU away for milliseconds, which no executor can
//! ride through; the [`host_stalls`] witnesses see when it does. An execution stopped for
//! lost frames or overruns while they saw a stall is the host's doing: it is counted,
//! printed and run again (on a new emulated bus whose drives are where it starts), at
//! most `MAX_HOST_STOPS` times. Without a stall, or more often, it fails the test.
//!
//! The hogs are bounded: they stop when the executions are done, or after
//! `HOG_LIMIT` whatever happens.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use tpj_core::{Path, PlanOptions, Trajectory};
use tpj_ethercat::{DEFAULT_REALTIME_PRIORITY, ExecutorConfig, StopReason};

#[path = "support/host_stalls.rs"]
mod host_stalls;
#[path = "../../../tests/support/industrial6.rs"]
mod industrial6;

const EXECUTIONS: usize = 30;
const HOGS: usize = 2;
const HOG_LIMIT: Duration = Duration::from_secs(180);
/// Executions stopped by a stall of the host that are run again before the test fails.
const MAX_HOST_STOPS: usize = 3;

/// The shipped arm along `robots/paths/industrial6_short.csv`, forward and reversed.
fn there_and_back() -> [Trajectory; 2] {
    let there = industrial6::plan("industrial6_short.csv", &PlanOptions::default());
    let path = there.path();
    let (dof, n) = (path.dof(), path.breaks().len());
    let mut q = vec![0.0; dof];
    let reversed: Vec<f64> = path
        .breaks()
        .iter()
        .rev()
        .flat_map(|&s| {
            path.eval(s, Some(&mut q), None, None, None);
            q.clone()
        })
        .collect();
    let back_path = Arc::new(Path::from_waypoints(&reversed, n, dof).unwrap());
    let back = tpj_core::plan(there.robot(), &back_path, &PlanOptions::default()).unwrap();
    [there, back]
}

#[test]
fn thirty_executions_under_load_all_complete() {
    let [there, back] = there_and_back();
    let host = host_stalls::HostStalls::start(DEFAULT_REALTIME_PRIORITY + 1);
    if let Some(w) = &host.warning {
        eprintln!("soak: the host-stall witnesses run without their real-time setup: {w}");
    }
    let done = Arc::new(AtomicBool::new(false));
    let hogs: Vec<_> = (0..HOGS)
        .map(|_| {
            let done = done.clone();
            std::thread::spawn(move || {
                let started = Instant::now();
                let mut x = 1u64;
                while !done.load(Ordering::Relaxed) && started.elapsed() < HOG_LIMIT {
                    for _ in 0..10_000 {
                        x = std::hint::black_box(
                            x.wrapping_mul(6364136223846793005).wrapping_add(1),
                        );
                    }
                }
            })
        })
        .collect();

    let config = ExecutorConfig {
        settle_time: 0.1,
        ..ExecutorConfig::default()
    };
    // The emulated drives power up where `trajectory` starts.
    let open = |trajectory: &Trajectory| {
        industrial6::open_sim(&industrial6::sim_at_start(6, trajectory, &[]), &config)
            .unwrap_or_else(|e| panic!("open: {e}"))
    };
    let mut executor = open(&there);
    let mut worst = (0u64, 0u64, 0u64, 0u64, 0.0f64, 0.0f64, 0.0f64);
    let mut failures = Vec::new();
    let mut host_stops = Vec::new();
    let (mut host_total, mut host_worst) = (0, 0);
    let mut k = 0;
    while k < EXECUTIONS {
        let trajectory = if k % 2 == 0 { &there } else { &back };
        host.take();
        let r = executor.execute(trajectory, 0).unwrap();
        let seen = host.take();
        host_total += seen.stalls;
        host_worst = host_worst.max(seen.worst_ns);
        if r.stop_reason != StopReason::Completed {
            let stop = format!(
                "execution {k}: {:?}: {} (the host stalled {} times for >= {} us, at worst \
                 {} us)",
                r.stop_reason,
                r.detail,
                seen.stalls,
                host_stalls::STALL / 1000,
                seen.worst_ns / 1000
            );
            let hosts_doing = matches!(r.stop_reason, StopReason::LostFrames | StopReason::Overrun)
                && seen.stalls > 0;
            if hosts_doing && host_stops.len() < MAX_HOST_STOPS {
                eprintln!("soak: run again, stopped by the host: {stop}");
                host_stops.push(stop);
                // The drives stopped along the path: a new bus has them where the
                // execution starts again.
                executor.close();
                executor = open(trajectory);
                continue;
            }
            failures.push(stop);
            break;
        }
        worst = (
            worst.0.max(r.lost_frames.longest_run),
            worst.1.max(r.lost_frames.worst_window),
            worst.2.max(r.overruns.longest_run),
            worst.3.max(r.overruns.worst_window),
            worst.4.max(r.jitter_max_ns),
            worst.5.max(r.work_mean_ns),
            worst.6.max(r.max_following_error.0),
        );
        k += 1;
    }
    executor.close();
    done.store(true, Ordering::Relaxed);
    for h in hogs {
        h.join().unwrap();
    }
    eprintln!(
        "soak: {EXECUTIONS} executions under {HOGS} CPU hogs: lost frames longest run {}, worst \
         window {}; overruns longest run {}, worst window {}; jitter max {:.0} us; tpj work \
         per cycle (mean, worst execution) {:.1} us; following error max {:.5} rad; host \
         stalls >= {} us: {host_total}, at worst {} us; executions stopped by them and run \
         again: {}",
        worst.0,
        worst.1,
        worst.2,
        worst.3,
        worst.4 / 1e3,
        worst.5 / 1e3,
        worst.6,
        host_stalls::STALL / 1000,
        host_worst / 1000,
        host_stops.len()
    );
    assert!(failures.is_empty(), "{failures:?}");
}
