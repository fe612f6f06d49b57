//! The cyclic thread's loop: one process-data frame per servo period, from the moment
//! the bus is up until it is closed, so the drives' SM watchdogs stay fed between
//! executions too.
//!
//! Each cycle, at an absolute deadline on `CLOCK_MONOTONIC` (`clock_nanosleep` with
//! `TIMER_ABSTIME`): collect the frame sent in the previous cycle (without waiting for
//! it), decode every drive's inputs, let the running [`Execution`] (or the idle policy:
//! disable voltage, target = actual) decide the outputs, encode them, and send the next
//! frame. A frame that has not come back when the next cycle starts has had its period:
//! it is a lost frame, given up, and that cycle sends a new one, so one lost reply costs
//! the drives one set-point, not a run of them (a reply that still arrives is dropped).
//! No steady-state cycle
//! allocates (only the cycles that start or end an execution, and the first one in OP,
//! hand results over): feedback, commands, statistics and the execution's buffers are
//! allocated before, the frame future lives on this thread's stack, and it is polled
//! with a no-op waker (ethercrab's per-PDU timer is disabled, see `bus`).
//!
//! With distributed clocks, the deadline is nudged by at most period/1000 per cycle
//! so frames pass the DC reference half a period after SYNC0 (the clocks drift apart
//! otherwise).

use std::future::Future;
use std::pin::pin;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{Receiver, SyncSender, TryRecvError};
use std::task::{Context, Poll, Waker};
use std::time::Duration;

use ethercrab::MainDevice;

use super::bus::{self, Bus, Exchanged, NotOp};
use super::config::ExecutorConfig;
use super::drive::DriveInfo;
use super::execution::{CycleStatus, DriveCommand, DriveFeedback, Execution};
use super::pdo_layout::DriveLayout;
use super::report::ExecReport;
use super::timing::TimingStats;
use crate::error::{Error, Result};
use crate::realtime::{monotonic_ns, sleep_until, thread_cpu_ns};

/// An execution handed to the cyclic thread, and where its report goes.
pub struct Request {
    pub execution: Box<Execution>,
    /// Set by `Executor::stop` while this execution runs.
    pub stop: Arc<AtomicBool>,
    /// Tests: the loop panics while running this request.
    #[cfg(test)]
    pub panic: bool,
    pub reply: SyncSender<Result<ExecReport>>,
}

fn decode(layout: &DriveLayout, inputs: &[u8]) -> DriveFeedback {
    DriveFeedback {
        statusword: layout.statusword.read(inputs) as u16,
        position: layout.position_actual.read(inputs) as i32,
        velocity: layout.velocity_actual.map(|f| f.read(inputs) as i32),
        torque: layout.torque_actual.map(|f| f.read(inputs) as u16 as i16),
        error_code: layout.error_code.map(|f| f.read(inputs) as u16),
    }
}

fn encode_controlword(layout: &DriveLayout, controlword: u16, outputs: &mut [u8]) {
    layout.controlword.write(outputs, u32::from(controlword));
}

fn encode(layout: &DriveLayout, command: &DriveCommand, outputs: &mut [u8]) {
    encode_controlword(layout, command.controlword, outputs);
    layout.target_position.write(outputs, command.target as u32);
    if let Some(f) = layout.velocity_offset {
        f.write(outputs, command.velocity_offset as u32);
    }
    if let Some(f) = layout.torque_offset {
        f.write(outputs, u32::from(command.torque_offset as u16));
    }
}

/// Deadline correction toward a SYNC0 phase of half a period, ns (see module docs).
fn dc_correction(phase_ns: u64, period_ns: u64) -> i64 {
    let period = period_ns as i64;
    let error = (phase_ns % period_ns) as i64 - period / 2;
    (-error / 64).clamp(-period / 1000, period / 1000)
}

/// Deadlines missed when a cycle starts `lateness_ns` after its deadline: every whole
/// period skipped, plus the remaining lateness when it exceeds `threshold_ns`. Also
/// returns the periods skipped.
fn overruns(lateness_ns: u64, period_ns: u64, threshold_ns: u64) -> (u32, u64) {
    let skipped = lateness_ns / period_ns;
    let late = u64::from(lateness_ns % period_ns > threshold_ns);
    let overruns = skipped.saturating_add(late).min(u64::from(u32::MAX)) as u32;
    (overruns, skipped)
}

/// Polls `fut` once with a no-op waker (the loop looks again next cycle).
fn poll_once<F: Future>(fut: std::pin::Pin<&mut F>) -> Poll<F::Output> {
    fut.poll(&mut Context::from_waker(Waker::noop()))
}

/// Frames of disable-voltage commands sent after the loop panicked.
const DISABLE_FRAMES: u32 = 10;

/// Best effort after the loop panicked: sends [`DISABLE_FRAMES`] frames, one per period,
/// whose controlwords disable voltage (the rest of the outputs stays as last written),
/// each given at most ten periods to come back.
pub fn disable_all(maindevice: &MainDevice<'_>, bus: &Bus, config: &ExecutorConfig) {
    let period = Duration::from_nanos(config.cycle_period_ns);
    for _ in 0..DISABLE_FRAMES {
        let start = monotonic_ns();
        for drive in &bus.drives {
            bus.group
                .with_outputs(maindevice, drive.info.subdevice, |o| {
                    encode_controlword(&drive.layout, 0, o)
                });
        }
        let frame = bus::deadline(period.saturating_mul(10), bus.group.exchange(maindevice));
        let _ = futures_lite::future::block_on(frame);
        sleep_until(start.saturating_add(config.cycle_period_ns));
    }
}

/// Runs the cyclic loop on `bus` until `requests` is closed (or OP is not reached at
/// start-up: then `ready` gets the error). `ready` gets the drives once every SubDevice
/// is in OP. Returns when the loop ends, with whether frames still came back (the
/// caller takes the bus down only then). The running request lives in `job`, outside
/// the loop, so that the caller can still answer it when the loop panics.
#[expect(
    clippy::too_many_lines,
    reason = "the cyclic loop's one cycle, in the order of the cycle"
)]
pub fn run(
    maindevice: &MainDevice<'_>,
    bus: &Bus,
    config: &ExecutorConfig,
    requests: &Receiver<Request>,
    ready: SyncSender<Result<Vec<DriveInfo>>>,
    job: &mut Option<Request>,
) -> bool {
    let period = config.cycle_period_ns;
    let n = bus.drives.len();
    let mut feedback = vec![DriveFeedback::default(); n];
    let mut commands = vec![DriveCommand::default(); n];
    let mut stats = TimingStats::new(period);
    let mut ready = Some(ready);
    let mut op_cycles_left = config.cycles(config.state_timeout);

    let mut inflight = pin!(None);
    let mut early: Option<std::result::Result<Exchanged, ethercrab::error::Error>> = None;
    let mut silent_cycles = 0u32;
    let mut cycle = 0u64;
    let mut deadline = monotonic_ns() + period;
    let mut last_start: Option<u64> = None;
    let mut correction = 0i64;

    loop {
        sleep_until(deadline);
        let now = monotonic_ns();
        let lateness = now.saturating_sub(deadline);
        // Missed whole periods: skip their deadlines, staying on the absolute grid (the
        // trajectory does not skip: it advances per command sent).
        let (overruns, skipped) = overruns(lateness, period, config.overrun_threshold_ns);
        deadline += skipped * period;
        if job.is_some()
            && let Some(previous) = last_start
        {
            stats.record_period(now - previous);
        }
        last_start = Some(now);

        // Collect the previous frame.
        let outcome = match early.take() {
            Some(r) => Some(r),
            None => match inflight.as_mut().as_pin_mut().map(poll_once) {
                Some(Poll::Ready(r)) => {
                    inflight.set(None);
                    Some(r)
                }
                Some(Poll::Pending) => {
                    inflight.set(None);
                    None
                }
                None => None,
            },
        };
        let (returned, fresh, not_op) = match outcome {
            Some(Ok(x)) => {
                if let Some(phase) = x.sync0_phase_ns {
                    correction = dc_correction(phase, period);
                }
                (
                    true,
                    x.working_counter == bus.expected_working_counter,
                    x.not_op,
                )
            }
            Some(Err(_)) | None => (false, false, NotOp::default()),
        };
        silent_cycles = if returned {
            0
        } else {
            silent_cycles.saturating_add(1)
        };

        let work_start = thread_cpu_ns();
        if fresh {
            for (d, drive) in bus.drives.iter().enumerate() {
                if let Some(fb) = bus
                    .group
                    .with_inputs(maindevice, drive.info.subdevice, |i| {
                        decode(&drive.layout, i)
                    })
                {
                    feedback[d] = fb;
                }
            }
        }

        if let Some(opener) = ready.take() {
            // Start-up: wait for every SubDevice to reach OP.
            if returned && !not_op.any() {
                let drives = bus.drives.iter().map(|d| d.info.clone()).collect();
                // The opener may have given up already; nothing to do then.
                let _ = opener.send(Ok(drives));
            } else if op_cycles_left == 0 {
                let state = if returned {
                    not_op.describe(&bus.subdevices)
                } else {
                    "no answer".to_string()
                };
                let _ = opener.send(Err(Error::bus(format!(
                    "the bus did not reach OP within {} s: {state}",
                    config.state_timeout
                ))));
                return false;
            } else {
                op_cycles_left -= 1;
                ready = Some(opener);
            }
        } else if job.is_none() {
            match requests.try_recv() {
                Ok(request) if silent_cycles >= config.link_loss_cycles => {
                    let _ = request.reply.send(Err(Error::LinkDown {
                        cycles: u64::from(silent_cycles),
                    }));
                }
                Ok(request) => {
                    stats.reset();
                    *job = Some(request);
                }
                Err(TryRecvError::Empty) => {}
                Err(TryRecvError::Disconnected) => {
                    return silent_cycles < config.link_loss_cycles;
                }
            }
        }

        let finished = match job.as_mut() {
            Some(request) => {
                #[cfg(test)]
                assert!(!request.panic, "injected by a test");
                let status = CycleStatus {
                    cycle,
                    fresh,
                    can_send: inflight.is_none(),
                    silent_cycles,
                    overruns,
                    not_op: not_op.first(),
                    stop_requested: request.stop.load(Ordering::Acquire),
                };
                request.execution.step(&status, &feedback, &mut commands)
            }
            None => {
                for (c, fb) in commands.iter_mut().zip(&feedback) {
                    *c = DriveCommand::idle(fb);
                }
                false
            }
        };

        if inflight.is_none() {
            for (d, drive) in bus.drives.iter().enumerate() {
                bus.group
                    .with_outputs(maindevice, drive.info.subdevice, |o| {
                        encode(&drive.layout, &commands[d], o)
                    });
            }
        }
        if job.is_some() {
            stats.record_work(thread_cpu_ns() - work_start);
        }

        if inflight.is_none() {
            inflight.set(Some(bus.group.exchange(maindevice)));
            if let Some(Poll::Ready(r)) = inflight.as_mut().as_pin_mut().map(poll_once) {
                inflight.set(None);
                early = Some(r);
            }
        }

        if finished && let Some(request) = job.take() {
            let report = request.execution.finish(stats.summary(), &feedback);
            let _ = request.reply.send(Ok(report));
        }

        deadline = deadline.saturating_add_signed(period as i64 + correction);
        cycle += 1;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn overruns_count_skipped_periods_and_the_remaining_lateness() {
        let (p, threshold) = (1_000_000, 100_000);
        assert_eq!(overruns(0, p, threshold), (0, 0));
        assert_eq!(overruns(threshold, p, threshold), (0, 0));
        assert_eq!(overruns(threshold + 1, p, threshold), (1, 0));
        // One period skipped, and still late beyond the threshold after it: two.
        assert_eq!(overruns(p + threshold + 1, p, threshold), (2, 1));
        // One period skipped, then on time: one.
        assert_eq!(overruns(p + threshold, p, threshold), (1, 1));
        assert_eq!(overruns(3 * p + p / 2, p, threshold), (4, 3));
        assert_eq!(overruns(u64::MAX, 1, 0), (u32::MAX, u64::MAX));
    }

    #[test]
    fn dc_correction_pulls_toward_half_a_period_and_is_bounded() {
        let p = 1_000_000;
        assert_eq!(dc_correction(p / 2, p), 0);
        assert!(
            dc_correction(p / 2 + 6400, p) < 0,
            "late frames: shorter period"
        );
        assert!(dc_correction(p / 2 - 6400, p) > 0);
        assert_eq!(dc_correction(p - 1, p), -1000);
        assert_eq!(dc_correction(0, p), 1000);
    }
}
