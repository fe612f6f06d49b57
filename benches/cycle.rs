//! CPU time of `tpj_cycle_step` through the C ABI: six drives (a model that obeys the
//! controlword at once and takes the target while enabled) stepped through a whole
//! execution of the shipped arm's pick-and-place path, jerk-limited, with a long settle
//! time, 20 times; per step the thread's CPU time (`CLOCK_THREAD_CPUTIME_ID`) around the
//! call. Reports the median, p99 and max per phase (moving, settling, all).
//!
//!     cargo bench -p tpj --bench cycle

use std::ffi::CString;
use std::time::Instant;

use tpj::TpjStatus;
use tpj::exec::cycle::{
    TPJ_FEEDBACK_ERROR_CODE, TpjCycle, TpjCyclePhase, TpjCycleState, TpjDriveCommand,
    TpjDriveFeedback, tpj_cycle_free, tpj_cycle_new, tpj_cycle_step,
};
use tpj::exec::{TpjExecutorConfig, tpj_executor_config_init};
use tpj::path::{TpjPath, tpj_path_free, tpj_path_from_waypoints};
use tpj::plan::{TPJ_METHOD_JERK, TpjPlanOptions, tpj_plan, tpj_plan_options_init};
use tpj::robot::{TpjRobot, tpj_robot_free, tpj_robot_load_urdf};
use tpj::trajectory::{TpjTrajectory, tpj_trajectory_free, tpj_trajectory_sample};

const ROOT: &str = env!("CARGO_MANIFEST_DIR");
const N: usize = 6;
const RUNS: usize = 20;

fn thread_cpu_ns() -> u64 {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: a valid, writable timespec.
    unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut ts) };
    ts.tv_sec as u64 * 1_000_000_000 + ts.tv_nsec as u64
}

/// One whole execution of `traj` on the drive model, each step's CPU time pushed to
/// `all` and, by phase, to `moving` or `settling`.
fn execute_once(
    traj: *const TpjTrajectory,
    config: &TpjExecutorConfig,
    moving: &mut Vec<u64>,
    settling: &mut Vec<u64>,
    all: &mut Vec<u64>,
) {
    let mut q = [0.0; N];
    // SAFETY: live handle, N writable doubles.
    unsafe {
        tpj_trajectory_sample(
            traj,
            0.0,
            q.as_mut_ptr(),
            std::ptr::null_mut(),
            std::ptr::null_mut(),
            std::ptr::null_mut(),
        )
    };
    let counts = 1_048_576.0 / std::f64::consts::TAU;
    let mut drives: Vec<(u16, i32)> = q
        .iter()
        .map(|q| (0x40, (q * counts).round() as i32))
        .collect();
    let mut cycle: *mut TpjCycle = std::ptr::null_mut();
    // SAFETY: live trajectory, valid config, writable out-handle.
    let status = unsafe { tpj_cycle_new(traj, config, N, &mut cycle) };
    assert_eq!(status, TpjStatus::TPJ_OK);
    let mut fb = [TpjDriveFeedback {
        statusword: 0,
        position: 0,
        velocity: 0,
        torque: 0,
        error_code: 0,
        mapped: TPJ_FEEDBACK_ERROR_CODE,
    }; N];
    let mut cmd = [TpjDriveCommand::default(); N];
    let mut state = TpjCycleState {
        phase: TpjCyclePhase::TPJ_PHASE_START_CHECK,
        time: 0.0,
        stop_status: TpjStatus::TPJ_OK,
    };
    while state.phase != TpjCyclePhase::TPJ_PHASE_DONE {
        for (f, d) in fb.iter_mut().zip(&drives) {
            (f.statusword, f.position) = *d;
        }
        let t0 = thread_cpu_ns();
        // SAFETY: live cycle stepped by this thread only; N entries each.
        let status =
            unsafe { tpj_cycle_step(cycle, 1, 0, fb.as_ptr(), cmd.as_mut_ptr(), &mut state) };
        let spent = thread_cpu_ns() - t0;
        assert_eq!(status, TpjStatus::TPJ_OK);
        all.push(spent);
        match state.phase {
            TpjCyclePhase::TPJ_PHASE_MOVING => moving.push(spent),
            TpjCyclePhase::TPJ_PHASE_SETTLING => settling.push(spent),
            _ => {}
        }
        for (d, c) in drives.iter_mut().zip(&cmd) {
            let (sw, cw) = (d.0 & 0x6F, c.controlword);
            if sw == 0x27 {
                d.1 = c.target_position;
            }
            d.0 = if cw & 0x82 == 0 {
                0x40
            } else if cw & 0x87 == 0x06 {
                0x21
            } else if cw & 0x8F == 0x07 && (sw == 0x21 || sw == 0x27) {
                0x23
            } else if cw & 0x8F == 0x0F && (sw == 0x23 || sw == 0x27) {
                0x27
            } else {
                d.0
            };
        }
    }
    // SAFETY: live handle, not used after.
    unsafe { tpj_cycle_free(cycle) };
}

fn percentile(v: &mut [u64], q: f64) -> u64 {
    v.sort_unstable();
    v[((v.len() - 1) as f64 * q).round() as usize]
}

fn main() {
    let urdf = CString::new(format!("{ROOT}/robots/industrial6.urdf")).unwrap();
    let csv = format!("{ROOT}/robots/paths/industrial6_pick.csv");
    let w = tpj_core::io::read_waypoints_csv(std::path::Path::new(&csv)).unwrap();
    let (mut robot, mut path, mut traj) = (
        std::ptr::null_mut::<TpjRobot>(),
        std::ptr::null_mut::<TpjPath>(),
        std::ptr::null_mut::<TpjTrajectory>(),
    );
    let jerk = [250.0; N];
    // SAFETY: valid strings, arrays and out-handles; everything is freed at the end.
    unsafe {
        let null = std::ptr::null();
        assert_eq!(
            tpj_robot_load_urdf(urdf.as_ptr(), null, null, &mut robot),
            TpjStatus::TPJ_OK
        );
        assert_eq!(
            tpj_path_from_waypoints(w.values.as_ptr(), w.n, w.dof, &mut path),
            TpjStatus::TPJ_OK
        );
        let mut options = std::mem::zeroed::<TpjPlanOptions>();
        tpj_plan_options_init(&mut options, std::mem::size_of::<TpjPlanOptions>());
        options.method = TPJ_METHOD_JERK;
        options.jerk_max = jerk.as_ptr();
        assert_eq!(
            tpj_plan(robot, path, &options, &mut traj),
            TpjStatus::TPJ_OK
        );
    }
    let mut config = std::mem::MaybeUninit::<TpjExecutorConfig>::zeroed();
    // SAFETY: a writable config.
    unsafe {
        tpj_executor_config_init(
            config.as_mut_ptr(),
            std::mem::size_of::<TpjExecutorConfig>(),
        )
    };
    // SAFETY: initialized just above.
    let mut config = unsafe { config.assume_init() };
    config.settle_time = 2.0;
    let (mut moving, mut settling, mut all) = (Vec::new(), Vec::new(), Vec::new());
    let started = Instant::now();
    for _ in 0..RUNS {
        execute_once(traj, &config, &mut moving, &mut settling, &mut all);
    }
    println!(
        "tpj_cycle_step, 6 drives, industrial6_pick jerk-limited, {RUNS} executions ({} steps) in {:.1} s",
        all.len(),
        started.elapsed().as_secs_f64()
    );
    println!("| steps | count | median | p99 | max |\n|---|---:|---:|---:|---:|");
    for (name, v) in [
        ("moving", &mut moving),
        ("settling", &mut settling),
        ("all", &mut all),
    ] {
        let count = v.len();
        let (m, p, x) = (percentile(v, 0.5), percentile(v, 0.99), percentile(v, 1.0));
        println!(
            "| {name} | {count} | {:.2} us | {:.2} us | {:.2} us |",
            m as f64 / 1e3,
            p as f64 / 1e3,
            x as f64 / 1e3
        );
    }
    // SAFETY: live handles, not used after.
    unsafe {
        tpj_trajectory_free(traj);
        tpj_path_free(path);
        tpj_robot_free(robot);
    }
}
