//! The executor's C face: `TpjExecutorConfig`, `TpjJointDrive`, `TpjExecReport` and
//! `tpj_executor_*` / `tpj_execute`. The functions exist in every build, so the header is
//! one; without the `ethercat` feature each that needs the executor returns
//! `TPJ_ERR_UNSUPPORTED`, and `sim:` interfaces need the `sim` feature.

use std::ffi::c_char;

use crate::TpjStatus;
use crate::boundary::{Failure, call, clear_out, create, free_handle, reference, reference_mut};
use crate::struct_size::{self, Versioned};
use crate::trajectory::TpjTrajectory;

#[cfg(feature = "ethercat")]
#[path = "exec/backend.rs"]
mod backend;
#[cfg(not(feature = "ethercat"))]
#[path = "exec/unsupported.rs"]
mod backend;
#[path = "exec/cycle.rs"]
pub mod cycle;

/// An open EtherCAT bus with its drives in OP and the cyclic thread running.
pub struct TpjExecutor {
    executor: backend::Executor,
}

/// How one joint maps onto one CiA-402 drive. Fill with `tpj_joint_drive_default`.
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct TpjJointDrive {
    /// Index of the drive among the bus's CiA-402 drives, in bus order.
    pub drive: u32,
    /// +1 when the drive counts up as the joint moves positive, -1 otherwise.
    pub direction: i32,
    /// Encoder counts per radian of joint motion (per metre for a prismatic joint), gear
    /// ratio included; > 0 (default 2^20 / 2 pi).
    pub counts_per_unit: f64,
    /// Drive position (counts) at joint position 0 (default 0).
    pub offset_counts: i64,
    /// Largest |actual - commanded| position while streaming, rad (default 0.05).
    pub following_error_limit: f64,
    /// Joint torque per unit of 0x6077 (per mille of rated torque), N*m (default 0.001).
    pub torque_per_unit: f64,
}

/// Executor settings. Fill with `tpj_executor_config_init` (or the header's
/// `tpj_executor_config_default(config)`), then change fields.
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct TpjExecutorConfig {
    /// `sizeof(TpjExecutorConfig)` as the caller's tpj.h has it, set by
    /// `tpj_executor_config_init` (docs/c-api.md, "struct_size"): nothing beyond it is read.
    pub struct_size: u32,
    /// Try a fault reset when a drive is found in Fault before enabling (default 1).
    pub fault_reset: i32,
    /// Servo period, ns (default 1000000).
    pub cycle_period_ns: u64,
    /// Number of entries of `joints`; 0 (the default) means joint i is drive i with the
    /// `tpj_joint_drive_default` settings.
    pub n_joints: usize,
    /// `n_joints` joint settings in joint order, copied by `tpj_executor_open`.
    pub joints: *const TpjJointDrive,
    /// Largest |actual - start| accepted before the first cycle, rad (default 0.01);
    /// beyond it `tpj_execute` returns `TPJ_ERR_SAFETY` without moving.
    pub start_tolerance: f64,
    /// Time the final position is held after the last sample, s (default 0.5).
    pub settle_time: f64,
    /// Consecutive cycles without a returned frame that count as a lost link (default 20).
    pub link_loss_cycles: u32,
    /// Gaps of fresh feedback (runs of cycles whose frame was lost, late or back with a
    /// wrong working counter) tolerated beginning within any `fault_window`; one more stops
    /// the motion with `TPJ_ERR_LOST_FRAMES` (default 10).
    pub lost_frame_budget: u32,
    /// Runs of overruns tolerated beginning within any `fault_window`; one more stops the
    /// motion with `TPJ_ERR_OVERRUN` (default 10).
    pub overrun_budget: u32,
    /// Use distributed clocks (SYNC0) on drives that support them (default 1).
    pub distributed_clocks: i32,
    /// Time allowed for each CiA-402 and AL state change, s (default 1).
    pub state_timeout: f64,
    /// Duration of the stop ramp along the path, s (default 0.2).
    pub stop_ramp_time: f64,
    /// SCHED_FIFO priority of the cyclic thread and of the thread that moves its frames,
    /// 1..99, or 0 for none (default 80; without the permission: one warning line on
    /// stderr, and the threads run without it).
    pub realtime_priority: i32,
    /// CPU the cyclic thread is pinned to (0 to 1023), or -1 (default) for none.
    pub cpu: i32,
    /// Nonzero: `mlockall` before the first cycle, the whole process's memory kept
    /// resident (default 1; degrades like `realtime_priority`).
    pub lock_memory: i32,
    /// Lateness of a cycle's start beyond its deadline that counts as an overrun, ns
    /// (default 500000).
    pub overrun_threshold_ns: u64,
    /// Time over which the difference between the actual position and the trajectory's
    /// start (at most `start_tolerance`) is blended out of the commands, s (default 0.1).
    pub start_blend_time: f64,
    /// Consecutive cycles without fresh feedback tolerated; one more stops the motion
    /// (default 50: half a typical drive's 100 ms SyncManager watchdog). Added in 0.2, as
    /// the two below: a 0.1 caller's smaller struct gets the defaults, and its budgets
    /// count gaps per fault window instead of lost cycles per execution.
    pub lost_frame_run: u32,
    /// Consecutive overruns tolerated (a cycle that started k periods late counts k); one
    /// more stops the motion (default 50).
    pub overrun_run: u32,
    /// The window of `lost_frame_budget` and `overrun_budget`, s, at least one cycle
    /// (default 0.1: the SyncManager watchdog time most drives default to).
    pub fault_window: f64,
}

/// What `tpj_execute` hands back. The caller sets it up with `tpj_exec_report_init` (or
/// the header's `tpj_exec_report_setup(report)`) and, to record every cycle, `record_capacity` and any of the
/// record buffers (each `record_capacity * dof` doubles, joint-major within a cycle, or
/// NULL to skip it); tpj fills everything else.
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct TpjExecReport {
    /// `sizeof(TpjExecReport)` as the caller's tpj.h has it, set by `tpj_exec_report_init`:
    /// nothing beyond it is read or written.
    pub struct_size: u32,
    /// Status of the end of the execution: `TPJ_OK` when it completed, otherwise the
    /// same value `tpj_execute` returned (`TPJ_ERR_DRIVE_FAULT`, ...).
    pub stop_status: i32,
    /// Cycles run, from the first streamed sample to the end of the settle time or stop.
    pub cycles: u64,
    /// Mean and largest measured cycle period, ns.
    pub period_mean_ns: f64,
    pub period_max_ns: f64,
    /// 99th percentile and largest |period - nominal|, ns.
    pub jitter_p99_ns: f64,
    pub jitter_max_ns: f64,
    /// Mean and largest CPU time per cycle in tpj's own code, ns.
    pub work_mean_ns: f64,
    pub work_max_ns: f64,
    /// Overruns in all (a cycle that missed k deadlines counts k).
    pub overruns: u64,
    /// Cycles without fresh feedback in all (frames lost, late or with a wrong working
    /// counter).
    pub lost_frames: u64,
    /// Largest |actual - commanded| position seen, rad, and its joint.
    pub max_following_error: f64,
    pub max_following_error_joint: u32,
    /// Drive index of the first fault, or -1 when no drive faulted.
    pub fault_drive: i32,
    /// Statusword (0x6041) at the first fault.
    pub fault_statusword: u32,
    /// Error code (0x603F) at the first fault, or -1 when the drive does not map it.
    pub fault_error_code: i32,
    /// In: cycles each record buffer holds (0: record nothing).
    pub record_capacity: usize,
    /// Out: cycles recorded (at most `record_capacity`).
    pub recorded_cycles: usize,
    /// In: record buffers, each NULL or `record_capacity * dof` doubles. Time since the
    /// first streamed sample (s; `record_capacity` doubles only), commanded and actual
    /// position (rad), velocity (rad/s) and torque (N*m); actual velocity or torque is
    /// NaN where the drive does not map it, commanded torque in the last cycles, while
    /// the drives are disabled.
    pub time: *mut f64,
    pub commanded_position: *mut f64,
    pub commanded_velocity: *mut f64,
    pub commanded_torque: *mut f64,
    pub actual_position: *mut f64,
    pub actual_velocity: *mut f64,
    pub actual_torque: *mut f64,
    /// The longest run of consecutive cycles without fresh feedback, and the most such
    /// cycles in any fault window (added in 0.2).
    pub lost_frames_longest_run: u64,
    pub lost_frames_worst_window: u64,
    /// The longest run of consecutive overruns, and the most overruns in any fault window
    /// (added in 0.2).
    pub overruns_longest_run: u64,
    pub overruns_worst_window: u64,
}

impl TpjExecReport {
    fn empty() -> TpjExecReport {
        TpjExecReport {
            struct_size: std::mem::size_of::<TpjExecReport>() as u32,
            stop_status: TpjStatus::TPJ_OK as i32,
            cycles: 0,
            period_mean_ns: 0.0,
            period_max_ns: 0.0,
            jitter_p99_ns: 0.0,
            jitter_max_ns: 0.0,
            work_mean_ns: 0.0,
            work_max_ns: 0.0,
            overruns: 0,
            lost_frames: 0,
            max_following_error: 0.0,
            max_following_error_joint: 0,
            fault_drive: -1,
            fault_statusword: 0,
            fault_error_code: -1,
            record_capacity: 0,
            recorded_cycles: 0,
            time: std::ptr::null_mut(),
            commanded_position: std::ptr::null_mut(),
            commanded_velocity: std::ptr::null_mut(),
            commanded_torque: std::ptr::null_mut(),
            actual_position: std::ptr::null_mut(),
            actual_velocity: std::ptr::null_mut(),
            actual_torque: std::ptr::null_mut(),
            lost_frames_longest_run: 0,
            lost_frames_worst_window: 0,
            overruns_longest_run: 0,
            overruns_worst_window: 0,
        }
    }
}

// SAFETY: repr(C), begins with `struct_size: u32`; integers, floats and raw pointers.
unsafe impl Versioned for TpjExecutorConfig {
    const RELEASED_SIZES: &'static [usize] = &[
        std::mem::offset_of!(TpjExecutorConfig, lost_frame_run),
        std::mem::size_of::<TpjExecutorConfig>(),
    ];
    const ARGUMENT: &'static str = "config";
    const INIT: &'static str = "tpj_executor_config_init";
}

// SAFETY: repr(C), begins with `struct_size: u32`; integers, floats and raw pointers.
unsafe impl Versioned for TpjExecReport {
    const RELEASED_SIZES: &'static [usize] = &[
        std::mem::offset_of!(TpjExecReport, lost_frames_longest_run),
        std::mem::size_of::<TpjExecReport>(),
    ];
    const ARGUMENT: &'static str = "report";
    const INIT: &'static str = "tpj_exec_report_init";
    // A newer header's report fields are outputs it reads back: left alone.
    const TAIL_IS_INPUT: bool = false;
}

/// Fills the caller's `size` bytes at `config` with the defaults and `struct_size = size`,
/// never writing past them; pass `sizeof *config` (the header's
/// `tpj_executor_config_default(config)` does).
///
/// # Safety
/// `config` is NULL or `size` writable bytes aligned for `TpjExecutorConfig`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn tpj_executor_config_init(
    config: *mut TpjExecutorConfig,
    size: usize,
) -> TpjStatus {
    call("tpj_executor_config_init", || {
        if config.is_null() {
            return Err(Failure::Null("config"));
        }
        let defaults = backend::default_config()?;
        // SAFETY: non-NULL, `size` writable bytes by the caller's contract.
        unsafe { struct_size::init(config, size, &defaults) }?;
        Ok(TpjStatus::TPJ_OK)
    })
}

/// Fills `*joint` with the default joint settings for drive `drive`.
///
/// # Safety
/// `joint` is NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn tpj_joint_drive_default(
    drive: u32,
    joint: *mut TpjJointDrive,
) -> TpjStatus {
    call("tpj_joint_drive_default", || {
        let value = backend::default_joint(drive)?;
        // SAFETY: checked for NULL; writable by the caller's contract.
        *unsafe { reference_mut(joint, "joint") }? = value;
        Ok(TpjStatus::TPJ_OK)
    })
}

/// Sets up the caller's `size` bytes at `report`: `struct_size = size`, outputs cleared,
/// no recording (`record_capacity` 0, every buffer NULL), never writing past them; pass
/// `sizeof *report` (the header's `tpj_exec_report_setup(report)` does).
///
/// # Safety
/// `report` is NULL or `size` writable bytes aligned for `TpjExecReport`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn tpj_exec_report_init(
    report: *mut TpjExecReport,
    size: usize,
) -> TpjStatus {
    call("tpj_exec_report_init", || {
        if report.is_null() {
            return Err(Failure::Null("report"));
        }
        // SAFETY: non-NULL, `size` writable bytes by the caller's contract.
        unsafe { struct_size::init(report, size, &TpjExecReport::empty()) }?;
        Ok(TpjStatus::TPJ_OK)
    })
}

/// Opens the EtherCAT bus on `interface` (a network interface name such as `"eth1"`,
/// opened as a raw socket, which needs CAP_NET_RAW; or `"sim:N"` for N emulated drives
/// in-process, with injected faults after `?` as docs/executor.md documents), configures every
/// CiA-402 drive for CSP, brings the bus to OP and starts the cyclic thread. `config`
/// NULL means the defaults. On success `*executor` is a handle to close with
/// `tpj_executor_close`; on failure it is NULL and `tpj_last_error` names the interface,
/// drive or object (`TPJ_ERR_ETHERCAT`) or the setting (`TPJ_ERR_INVALID_ARGUMENT`).
///
/// # Safety
/// `interface` is NULL or NUL-terminated; `config` is NULL or filled by
/// `tpj_executor_config_default` with `joints` holding `n_joints` entries; `executor` is
/// NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn tpj_executor_open(
    interface: *const c_char,
    config: *const TpjExecutorConfig,
    executor: *mut *mut TpjExecutor,
) -> TpjStatus {
    call("tpj_executor_open", || {
        // SAFETY: as documented above.
        unsafe {
            clear_out(executor);
            let interface = crate::boundary::optional_str(interface, "interface")?
                .ok_or(Failure::Null("interface"))?;
            create(executor, "executor", || {
                let config = if config.is_null() {
                    None
                } else {
                    Some(struct_size::read(config, backend::default_config()?)?)
                };
                Ok(TpjExecutor {
                    executor: backend::open(interface, config.as_ref())?,
                })
            })
        }
    })
}

/// Streams `trajectory` to the drives: checks that every joint is within the start
/// tolerance of the trajectory's start, enables the drives (CiA-402), sends one sample
/// per cycle, holds the end for the settle time, disables them, and fills `*report`.
/// Blocks until then. Returns `TPJ_OK` when the trajectory completed, otherwise the
/// reason it stopped (`TPJ_ERR_SAFETY`, `TPJ_ERR_STOPPED`, `TPJ_ERR_DRIVE_FAULT`,
/// `TPJ_ERR_LINK_LOST`, `TPJ_ERR_LOST_FRAMES`, `TPJ_ERR_FOLLOWING_ERROR`,
/// `TPJ_ERR_OVERRUN`, `TPJ_ERR_DRIVE_STATE`; the drives are commanded to disabled in
/// every case; after `TPJ_ERR_LINK_LOST` nothing reaches them any more and their own
/// watchdogs stop them, and a drive that does not finish stopping within the state
/// timeout is named in the message), `TPJ_ERR_BUSY` while
/// another thread executes on the same executor, or an argument error. `report` is
/// filled whenever the execution started.
///
/// # Safety
/// `executor` and `trajectory` are NULL or live handles; `report` is NULL or a struct
/// set up by `tpj_exec_report_init` whose non-NULL buffers hold `record_capacity * dof`
/// writable doubles (`time`: `record_capacity`).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn tpj_execute(
    executor: *const TpjExecutor,
    trajectory: *const TpjTrajectory,
    report: *mut TpjExecReport,
) -> TpjStatus {
    call("tpj_execute", || {
        // SAFETY: as documented above.
        let (executor, trajectory) = unsafe {
            (
                reference(executor, "executor")?,
                reference(trajectory, "trajectory")?,
            )
        };
        if report.is_null() {
            return Err(Failure::Null("report"));
        }
        // SAFETY: non-NULL; its `struct_size` bytes readable and writable by the contract.
        let mut ours = unsafe { struct_size::read(report, TpjExecReport::empty()) }?;
        // SAFETY: the buffers' sizes are the caller's contract.
        let status =
            unsafe { backend::execute(&executor.executor, &trajectory.trajectory, &mut ours) };
        // The report is filled whenever the execution started, also when it then failed.
        // SAFETY: as above.
        unsafe { struct_size::write(report, &ours) }?;
        status
    })
}

/// Asks a running `tpj_execute` on `executor` to stop: it ramps down along the path
/// within the stop ramp time, disables the drives and returns `TPJ_ERR_STOPPED`. Safe to
/// call from any thread (also from a signal-handling thread, not from a signal handler);
/// a no-op when nothing is executing.
///
/// # Safety
/// `executor` is NULL or a live handle.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn tpj_executor_stop(executor: *const TpjExecutor) -> TpjStatus {
    call("tpj_executor_stop", || {
        // SAFETY: NULL or live by the caller's contract.
        backend::stop(&unsafe { reference(executor, "executor") }?.executor);
        Ok(TpjStatus::TPJ_OK)
    })
}

/// Takes the bus back to INIT, stops the cyclic thread and frees the handle; NULL is a
/// no-op. Must not be called while `tpj_execute` runs on it.
///
/// # Safety
/// `executor` is NULL or a live handle not used by any other thread.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn tpj_executor_close(executor: *mut TpjExecutor) {
    call("tpj_executor_close", || {
        // SAFETY: forwarded to the caller.
        unsafe { free_handle(executor) };
        Ok(TpjStatus::TPJ_OK)
    });
}
