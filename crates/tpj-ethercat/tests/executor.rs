//! The executor end to end against emulated drives in-process (`sim:N`): the shipped
//! 6-axis robot and a shipped path, planned with `tpj_core::plan`, executed start to end, and
//! every injected fault ending in its own stop reason with the drives disabled.
//!
//! The tests take turns (one bus at a time) so that a shared 2-core machine keeps its
//! timing; budgets for overruns and lost frames are generous except in the tests about
//! them, and nothing asserts wall-clock times.

use std::sync::{Mutex, MutexGuard, OnceLock};
use std::time::Duration;

use tpj_core::{PlanOptions, Trajectory};
use tpj_ethercat::Error;
use tpj_ethercat::{ExecReport, Executor, ExecutorConfig, JointDrive, StopReason};
use tpj_fieldbus::cia402::State;

#[path = "../../../tests/support/industrial6.rs"]
mod industrial6;

/// One executor at a time.
fn turn() -> MutexGuard<'static, ()> {
    static TURN: Mutex<()> = Mutex::new(());
    TURN.lock().unwrap_or_else(|e| e.into_inner())
}

/// The industrial 6-axis robot on the shipped `path`, torque-limited on a coarse grid.
fn plan(path: &str) -> Trajectory {
    let options = PlanOptions {
        grid_points: 200,
        ..PlanOptions::default()
    };
    industrial6::plan(path, &options)
}

/// The short path (about 0.4 s), planned once.
fn trajectory() -> &'static Trajectory {
    static TRAJECTORY: OnceLock<Trajectory> = OnceLock::new();
    TRAJECTORY.get_or_init(|| plan("industrial6_short.csv"))
}

/// The pick-and-place path (a few seconds), planned once, for tests that act mid-motion.
fn long_trajectory() -> &'static Trajectory {
    static TRAJECTORY: OnceLock<Trajectory> = OnceLock::new();
    TRAJECTORY.get_or_init(|| plan("industrial6_pick.csv"))
}

/// Settings for tests not about timing: scheduling delays of a loaded machine (the
/// emulator's thread may wait tens of milliseconds for a core) must not stop them.
fn config() -> ExecutorConfig {
    ExecutorConfig {
        settle_time: 0.2,
        overrun_budget: u32::MAX,
        overrun_run: u32::MAX,
        lost_frame_budget: 1000,
        link_loss_cycles: 200,
        ..ExecutorConfig::default()
    }
}

fn start_position() -> [f64; 6] {
    let mut q = [0.0; 6];
    trajectory().sample(0.0, Some(&mut q), None, None, None);
    q
}

/// A `sim:6` bus whose drives start at the short trajectory's start position.
fn sim6(extra: &str) -> String {
    sim6_for(trajectory(), extra)
}

/// A `sim:6` bus whose drives start at `t`'s start position, with `extra` options
/// (`&`-separated, or empty).
fn sim6_for(t: &Trajectory, extra: &str) -> String {
    let extra: Vec<&str> = extra.split('&').filter(|o| !o.is_empty()).collect();
    industrial6::sim_at_start(6, t, &extra)
}

fn open(interface: &str, config: &ExecutorConfig) -> Executor {
    industrial6::open_sim(interface, config).unwrap_or_else(|e| panic!("open {interface}: {e}"))
}

fn run(interface: &str, config: &ExecutorConfig) -> (ExecReport, Vec<tpj_ethercat::DriveInfo>) {
    run_trajectory(trajectory(), interface, config)
}

/// Opens `interface`, executes `t` with recording and closes.
fn run_trajectory(
    t: &Trajectory,
    interface: &str,
    config: &ExecutorConfig,
) -> (ExecReport, Vec<tpj_ethercat::DriveInfo>) {
    let executor = open(interface, config);
    let report = executor.execute(t, executor.cycles_to_record(t)).unwrap();
    let drives = executor.drives().to_vec();
    executor.close();
    (report, drives)
}

/// Every drive ended disabled: Switch-on disabled or Fault, never enabled.
/// The execution completed and left every drive disabled.
fn assert_completed(report: &ExecReport) {
    assert_eq!(
        report.stop_reason,
        StopReason::Completed,
        "{}",
        report.detail
    );
    assert_disabled(report);
}

fn assert_disabled(report: &ExecReport) {
    assert_eq!(report.final_statuswords.len(), 6);
    for (d, &sw) in report.final_statuswords.iter().enumerate() {
        let state = State::from_statusword(sw);
        assert!(
            matches!(state, State::SwitchOnDisabled | State::Fault),
            "drive {d} ended in {state:?} ({sw:#06x}): {}",
            report.detail
        );
    }
}

#[test]
fn executes_start_to_end_and_the_drives_follow_with_their_lag() {
    let _turn = turn();
    let config = config();
    let (report, drives) = run(&sim6(""), &config);
    assert_completed(&report);
    assert_eq!(drives.len(), 6);
    assert!(
        drives
            .iter()
            .all(|d| d.remapped && d.torque_actual && d.velocity_offset)
    );
    let t = trajectory();
    let rec = report.recording.as_ref().unwrap();
    // The record spans the trajectory and the settle time (cycles the loaded machine
    // made the thread skip are missing rows, not missing time).
    let end = t.duration() + config.settle_time;
    let last_time = rec.time[rec.cycles - 1];
    assert!(
        last_time >= end - config.period(),
        "recorded until {last_time} s of {end} s"
    );
    assert!(rec.cycles as u64 + report.overruns.total >= (end / config.period()) as u64);
    assert_eq!(report.cycles as usize, rec.cycles);

    // The first command is the actual position: nothing jumps.
    let first = rec.sample(0, 0).unwrap();
    assert!((first.commanded_position - first.actual_position).abs() < 1e-5);
    // The drives lag a little (nonzero following error) but follow.
    let (fe, _) = report.max_following_error;
    assert!(
        fe > 1e-7 && fe < config.joint_map(6)[0].following_error_limit,
        "max following error {fe}"
    );
    // After the settle time every joint is at the end of the trajectory.
    let mut q_end = [0.0; 6];
    t.sample(t.duration(), Some(&mut q_end), None, None, None);
    for (j, q) in q_end.iter().enumerate() {
        let last = rec.sample(rec.cycles - 1, j).unwrap();
        assert!(
            (last.actual_position - q).abs() < 1e-4,
            "joint {j}: {} vs {q}",
            last.actual_position
        );
        assert!(last.actual_torque.is_finite() && last.actual_velocity.is_finite());
    }
    // Through the settle time the arm is at rest: the feed-forward is the static torque
    // (gravity and friction at rest), not the braking torque of the plan's last instant,
    // and the commanded velocity is zero.
    let mut tau_static = [0.0; 6];
    t.robot()
        .inverse_dynamics(&q_end, &[0.0; 6], &[0.0; 6], &mut tau_static);
    // (The cycles after the settle time disable the drives and command no torque.)
    let settling: Vec<usize> = (0..rec.cycles)
        .filter(|&c| rec.time[c] > t.duration() && rec.time[c] < end - config.period())
        .collect();
    assert!(
        settling.len() > 10,
        "{} settle cycles recorded",
        settling.len()
    );
    for &c in &settling {
        for (j, tau) in tau_static.iter().enumerate() {
            let cmd = rec.sample(c, j).unwrap();
            assert!(
                (cmd.commanded_torque - tau).abs() <= 1e-9 * (1.0 + tau.abs()),
                "cycle {c} joint {j}: commanded torque {} after T, static {tau}",
                cmd.commanded_torque
            );
            assert_eq!(cmd.commanded_velocity, 0.0, "cycle {c} joint {j}");
        }
    }
    // Mid-motion, actual velocity and torque come back from the drives.
    let mid = rec.cycles / 3;
    assert!((0..6).any(|j| rec.sample(mid, j).unwrap().actual_velocity.abs() > 1e-3));
    assert!(report.period_mean_ns > 0.0 && report.work_mean_ns > 0.0);
    eprintln!(
        "sim:6: {} cycles, period mean {:.1} us max {:.1} us, jitter p99 {:.1} us max {:.1} \
         us, work mean {:.2} us max {:.2} us, overruns {}, lost frames {}, max following \
         error {:.2e} rad",
        report.cycles,
        report.period_mean_ns / 1e3,
        report.period_max_ns / 1e3,
        report.jitter_p99_ns / 1e3,
        report.jitter_max_ns / 1e3,
        report.work_mean_ns / 1e3,
        report.work_max_ns / 1e3,
        report.overruns.total,
        report.lost_frames.total,
        fe
    );
}

#[test]
fn a_drive_fault_stops_with_its_drive_and_error_code() {
    let _turn = turn();
    let (report, _) = run(&sim6("fault=2@300"), &config());
    assert_eq!(
        report.stop_reason,
        StopReason::DriveFault,
        "{}",
        report.detail
    );
    let fault = report.first_fault.unwrap();
    assert_eq!((fault.drive, fault.error_code), (2, Some(0x7500)));
    assert_ne!(fault.statusword & (1 << 3), 0);
    assert!(report.detail.contains("drive 2"), "{}", report.detail);
    assert_disabled(&report);
}

#[test]
fn losing_frames_beyond_the_budget_stops_along_the_path() {
    let _turn = turn();
    let config = ExecutorConfig {
        lost_frame_budget: 10,
        link_loss_cycles: 20,
        ..config()
    };
    let (report, _) = run(&sim6("drop=2@100"), &config);
    assert_eq!(
        report.stop_reason,
        StopReason::LostFrames,
        "{}",
        report.detail
    );
    assert!(report.lost_frames.total > 10);
    assert_disabled(&report);
}

#[test]
fn a_lost_link_is_reported_and_the_bus_stays_usable_for_errors() {
    let _turn = turn();
    let config = ExecutorConfig {
        link_loss_cycles: 20,
        ..config()
    };
    let executor = open(&sim6("linkloss=300"), &config);
    let report = executor
        .execute(trajectory(), executor.cycles_to_record(trajectory()))
        .unwrap();
    assert_eq!(
        report.stop_reason,
        StopReason::LinkLost,
        "{}",
        report.detail
    );
    assert!(report.detail.contains("20 cycles"), "{}", report.detail);
    // Nothing can be commanded any more: the next execution is refused before motion.
    match executor.execute(trajectory(), 0) {
        Err(e @ (Error::LinkDown { .. } | Error::Bus { .. })) => {
            let m = e.to_string();
            assert!(m.contains("link"), "{m}");
        }
        other => panic!("expected a link error, got {other:?}"),
    }
    executor.close();
}

#[test]
fn a_start_mismatch_moves_nothing() {
    let _turn = turn();
    let q = start_position();
    let interface = sim6(&format!("offset=1:{}", q[1] + 0.2));
    let (report, _) = run(&interface, &config());
    assert_eq!(
        report.stop_reason,
        StopReason::StartMismatch,
        "{}",
        report.detail
    );
    assert_eq!(report.cycles, 0);
    assert!(report.detail.contains("joint 1"), "{}", report.detail);
    assert_eq!(report.recording.as_ref().unwrap().cycles, 0);
    assert_disabled(&report);
}

#[test]
fn stop_from_another_thread_ramps_down_along_the_path() {
    let _turn = turn();
    let config = config();
    let t = long_trajectory();
    let executor = open(&sim6_for(t, ""), &config);
    let report = std::thread::scope(|s| {
        let run = s.spawn(|| executor.execute(t, executor.cycles_to_record(t)));
        std::thread::sleep(Duration::from_secs_f64(t.duration() / 3.0));
        executor.stop();
        run.join().unwrap().unwrap()
    });
    executor.close();
    assert_eq!(
        report.stop_reason,
        StopReason::StopRequested,
        "{}",
        report.detail
    );
    assert_disabled(&report);
    let rec = report.recording.as_ref().unwrap();
    let streamed = (t.duration() / config.period()) as usize;
    assert!(
        rec.cycles < streamed,
        "stopped early: {} of {streamed}",
        rec.cycles
    );
    // The commanded velocity stays continuous (no step beyond what 500 rad/s² give in a
    // cycle) and the ramp ends at rest: the last cycle before the drives are disabled
    // (commanded torque unknown from then on) commands (almost) no velocity.
    let disabling = (0..rec.cycles)
        .position(|c| rec.sample(c, 0).unwrap().commanded_torque.is_nan())
        .expect("the drives were disabled");
    let mut max_dv = 0.0f64;
    for c in 1..disabling {
        for j in 0..6 {
            let (a, b) = (rec.sample(c - 1, j).unwrap(), rec.sample(c, j).unwrap());
            max_dv = max_dv.max((b.commanded_velocity - a.commanded_velocity).abs());
        }
    }
    assert!(
        max_dv < 0.5,
        "largest commanded velocity step {max_dv} rad/s"
    );
    let moving_at_stop = (0..6)
        .map(|j| {
            rec.sample(disabling * 2 / 3, j)
                .unwrap()
                .commanded_velocity
                .abs()
        })
        .fold(0.0, f64::max);
    let at_rest = (0..6)
        .map(|j| {
            rec.sample(disabling - 1, j)
                .unwrap()
                .commanded_velocity
                .abs()
        })
        .fold(0.0, f64::max);
    assert!(
        at_rest < 1e-3 && at_rest < moving_at_stop,
        "{at_rest} rad/s at the end"
    );
}

#[test]
fn a_drive_dropping_to_safe_op_is_a_drive_state_stop_naming_it() {
    let _turn = turn();
    // From cycle 300 on drive 3's ESC is in SAFE-OP: its outputs no longer count in the
    // working counter, so no frame is fresh again; its AL state still comes back.
    let config = ExecutorConfig {
        state_timeout: 0.3,
        ..config()
    };
    let t = long_trajectory();
    let (report, _) = run_trajectory(t, &sim6_for(t, "safeop=3@300"), &config);
    assert_eq!(
        report.stop_reason,
        StopReason::DriveState,
        "{}",
        report.detail
    );
    assert!(
        report.detail.contains("drive 3") && report.detail.contains("left EtherCAT OP"),
        "{}",
        report.detail
    );
    assert_eq!(report.first_fault, None, "{}", report.detail);
    let streamed = (t.duration() / config.period()) as u64;
    assert!(
        report.cycles < streamed,
        "stopped early: {} of {streamed}",
        report.cycles
    );
    // The feedback of every drive is stale from the drop on (no fresh frame), so the
    // quick stop ends at the state timeout; the drives still in OP got the quick stop.
    assert!(
        report.lost_frames.total <= 2 * config.cycles(config.state_timeout) + 10,
        "{} frames lost",
        report.lost_frames.total
    );
}

#[test]
fn a_drive_stuck_in_switch_on_disabled_is_a_drive_state_stop() {
    let _turn = turn();
    let config = ExecutorConfig {
        state_timeout: 0.3,
        ..config()
    };
    let (report, _) = run(&sim6("stuck=3"), &config);
    assert_eq!(
        report.stop_reason,
        StopReason::DriveState,
        "{}",
        report.detail
    );
    assert!(
        report.detail.contains("drive 3") && report.detail.contains("SwitchOnDisabled"),
        "{}",
        report.detail
    );
    assert_eq!(report.cycles, 0);
    assert_disabled(&report);
}

#[test]
fn a_fixed_mapping_still_executes() {
    let _turn = turn();
    let (report, drives) = run(&sim6("fixedmap=0"), &config());
    assert!(!drives[0].remapped && drives[1].remapped);
    assert_completed(&report);
}

#[test]
fn without_distributed_clocks_the_drives_run_free_and_still_execute() {
    let _turn = turn();
    let (report, drives) = run(&sim6("nodc"), &config());
    assert!(
        drives.iter().all(|d| !d.distributed_clocks),
        "{}",
        drives[0]
    );
    assert!(drives[0].to_string().contains("free run"), "{}", drives[0]);
    assert_completed(&report);
}

#[test]
fn a_drive_without_torque_actual_executes_and_reports_it_unavailable() {
    let _turn = turn();
    let (report, drives) = run(&sim6("notorque=4"), &config());
    assert_completed(&report);
    assert!(!drives[4].torque_actual && drives[3].torque_actual);
    let rec = report.recording.as_ref().unwrap();
    let mid = rec.cycles / 2;
    assert!(rec.sample(mid, 4).unwrap().actual_torque.is_nan());
    assert!(rec.sample(mid, 3).unwrap().actual_torque.is_finite());
}

#[test]
fn a_drive_count_that_differs_from_the_dof_is_an_ethercat_error() {
    let _turn = turn();
    let executor = open("sim:5", &config());
    match executor.execute(trajectory(), 0) {
        Err(Error::DriveCount { drives, joints }) => assert_eq!((drives, joints), (5, 6)),
        other => panic!("expected an EtherCAT error, got {other:?}"),
    }
}

#[test]
fn a_second_execute_while_one_runs_is_busy() {
    let _turn = turn();
    let t = long_trajectory();
    let executor = open(&sim6_for(t, ""), &config());
    std::thread::scope(|s| {
        let first = s.spawn(|| executor.execute(t, 0));
        std::thread::sleep(Duration::from_secs_f64(t.duration() / 3.0));
        match executor.execute(t, 0) {
            Err(Error::Busy) => {}
            other => panic!("expected Busy, got {other:?}"),
        }
        executor.stop();
        let report = first.join().unwrap().unwrap();
        assert_eq!(
            report.stop_reason,
            StopReason::StopRequested,
            "{}",
            report.detail
        );
    });
}

/// A measurement, not a check: cycle timing and tpj's own work over the demanding
/// `industrial6_fig6` path, printed. Run it alone on an idle machine, optimized:
/// `cargo test --release --test executor long_run -- --ignored --nocapture`.
#[test]
#[ignore]
fn long_run_timing() {
    let _turn = turn();
    let t = plan("industrial6_fig6.csv");
    let config = config();
    let (report, _) = run_trajectory(&t, &sim6_for(&t, ""), &config);
    assert_completed(&report);
    eprintln!(
        "fig6 ({:.2} s): {} cycles, period mean {:.2} us max {:.1} us, jitter p99 {:.1} us \
         max {:.1} us, tpj work mean {:.2} us max {:.2} us, overruns {}, lost frames {}",
        t.duration(),
        report.cycles,
        report.period_mean_ns / 1e3,
        report.period_max_ns / 1e3,
        report.jitter_p99_ns / 1e3,
        report.jitter_max_ns / 1e3,
        report.work_mean_ns / 1e3,
        report.work_max_ns / 1e3,
        report.overruns.total,
        report.lost_frames.total
    );
}

#[test]
fn the_executor_can_be_shared_between_threads() {
    fn send_sync<T: Send + Sync>() {}
    send_sync::<Executor>();
}

#[test]
fn bad_interfaces_are_named_in_the_error() {
    let _turn = turn();
    match tpj_emulator::SimLink::parse("sim:0") {
        Err(e) => assert_eq!(e.spec, "sim:0"),
        Ok(_) => panic!("sim:0 is no bus"),
    }
    match Executor::open("tpj-no-such-nic", &config()) {
        Err(Error::Interface(e)) => assert_eq!(e.interface, "tpj-no-such-nic"),
        other => panic!("expected an interface error, got {:?}", other.err()),
    }
    let bad = ExecutorConfig {
        cycle_period_ns: 0,
        ..config()
    };
    match industrial6::open_sim("sim:1", &bad) {
        Err(Error::Core(tpj_core::Error::InvalidArgument { name, .. })) => {
            assert_eq!(name, "cycle_period_ns")
        }
        other => panic!("expected an invalid config, got {:?}", other.err()),
    }
}

#[test]
fn a_reply_later_than_the_cyclic_loop_waits_is_survived_and_the_motion_completes() {
    let _turn = turn();
    // The cyclic loop gives a frame up when the next cycle starts, long before the 5 ms
    // late reply of cycle 300 arrives (ethercrab refuses it: it matches no frame in
    // flight), and declares the link lost only after 9 silent cycles; the late reply keeps
    // the link silent for about 6. Real-time priority (when permitted) keeps the other load of
    // the machine from adding silent cycles.
    let config = ExecutorConfig {
        link_loss_cycles: 9,
        lost_frame_budget: 100,
        realtime_priority: 50,
        ..config()
    };
    let (report, _) = run(&sim6("late=300:5"), &config);
    assert_completed(&report);
    assert!(
        (1..=u64::from(config.lost_frame_budget)).contains(&report.lost_frames.total),
        "{} lost frames",
        report.lost_frames.total
    );
    assert_disabled(&report);
    eprintln!(
        "late reply: {} lost frames, {} cycles",
        report.lost_frames.total, report.cycles
    );
}

/// A slow plant is not a fault: drive 2 with a 2 Hz position loop (`bandwidth=2:2`) lags
/// the accelerating commands far more than the others. With a limit above its lag the
/// motion completes; with a limit of half that lag the following-error stop comes when
/// the measured lag first exceeds it (within one cycle's growth of the lag), naming the
/// joint, the lag, the commanded velocity and the limit.
#[test]
fn a_slow_plant_stops_exactly_where_its_lag_exceeds_the_limit() {
    let _turn = turn();
    let with_limit = |limit: f64| ExecutorConfig {
        joints: (0..6)
            .map(|d| JointDrive {
                drive: d,
                following_error_limit: if d == 2 { limit } else { 0.05 },
                ..JointDrive::default()
            })
            .collect(),
        ..config()
    };
    let slow = sim6("bandwidth=2:2");
    let (free, _) = run(&slow, &with_limit(1.0));
    assert_completed(&free);
    let (lag, joint) = free.max_following_error;
    assert_eq!(joint, 2, "the slow drive lags most ({lag} rad)");
    assert!(lag > 0.01, "a 2 Hz loop lags visibly: {lag} rad");

    let limit = 0.5 * lag;
    let (stopped, _) = run(&slow, &with_limit(limit));
    assert_eq!(
        stopped.stop_reason,
        StopReason::FollowingError,
        "{}",
        stopped.detail
    );
    assert_disabled(&stopped);
    let d = &stopped.detail;
    assert!(
        d.contains("joint 2 following error") && d.contains("commanded velocity"),
        "{d}"
    );
    assert!(
        d.contains(&format!("beyond its limit {limit:.6} rad")),
        "{d}"
    );
    let measured: f64 = d
        .split("lags its command by ")
        .nth(1)
        .and_then(|r| r.split(' ').next())
        .and_then(|v| v.parse().ok())
        .unwrap_or_else(|| panic!("no lag in: {d}"));
    // Exactly where it is crossed: above the limit, by less than the lag grows in a few
    // cycles (the lag is smooth: its growth per cycle is far below 5 % of the limit).
    assert!(
        measured > limit && measured < 1.05 * limit,
        "stopped at a lag of {measured} rad for a limit of {limit} rad"
    );
}
