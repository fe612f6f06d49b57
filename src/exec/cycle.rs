//! The per-cycle C face: `TpjCycle` and `tpj_cycle_*`, tpj's execution stepped by the
//! host's own real-time cycle and bus (bring your own master). The same state machine
//! `tpj_execute` runs on tpj's own bus.

use std::cell::UnsafeCell;

use super::backend;
use super::{TpjExecReport, TpjExecutorConfig};
use crate::TpjStatus;
use crate::boundary::{Failure, call, clear_out, create, free_handle, reference};
use crate::struct_size;
use crate::trajectory::TpjTrajectory;

/// Most drives one `TpjCycle` steps.
pub const TPJ_CYCLE_MAX_DRIVES: usize = 64;

/// `TpjDriveFeedback::mapped` bit: `velocity` holds 0x606C.
pub const TPJ_FEEDBACK_VELOCITY: u32 = 1;
/// `TpjDriveFeedback::mapped` bit: `torque` holds 0x6077.
pub const TPJ_FEEDBACK_TORQUE: u32 = 2;
/// `TpjDriveFeedback::mapped` bit: `error_code` holds 0x603F.
pub const TPJ_FEEDBACK_ERROR_CODE: u32 = 4;

/// One drive's inputs of this cycle, as the host's process image has them (drive units).
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct TpjDriveFeedback {
    /// Statusword (0x6041).
    pub statusword: u16,
    /// Position actual (0x6064), counts.
    pub position: i32,
    /// Velocity actual (0x606C), counts/s, when `mapped` says so.
    pub velocity: i32,
    /// Torque actual (0x6077), per mille of rated torque, when `mapped` says so.
    pub torque: i16,
    /// Error code (0x603F), when `mapped` says so.
    pub error_code: u16,
    /// Which of `velocity`, `torque`, `error_code` the host maps: `TPJ_FEEDBACK_*` bits.
    pub mapped: u32,
}

/// One drive's outputs for this cycle's frame (drive units).
#[repr(C)]
#[derive(Debug, Clone, Copy, Default)]
pub struct TpjDriveCommand {
    /// Controlword (0x6040).
    pub controlword: u16,
    /// Target position (0x607A), counts.
    pub target_position: i32,
    /// Velocity offset (0x60B1), counts/s: write it where the drive maps it.
    pub velocity_offset: i32,
    /// Torque offset (0x60B2), per mille of rated torque: write it where mapped.
    pub torque_offset: i16,
}

/// Where a stepped execution is.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[allow(non_camel_case_types)] // the C names, as the header has them
pub enum TpjCyclePhase {
    /// Waiting for fresh feedback to check the start position.
    TPJ_PHASE_START_CHECK = 0,
    /// The CiA-402 enable sequence.
    TPJ_PHASE_ENABLING = 1,
    /// Streaming the trajectory.
    TPJ_PHASE_MOVING = 2,
    /// Holding the end for the settle time.
    TPJ_PHASE_SETTLING = 3,
    /// A stop ramp along the path, or the other drives' quick stop.
    TPJ_PHASE_STOPPING = 4,
    /// Disabling the drives.
    TPJ_PHASE_DISABLING = 5,
    /// Ended, completed or stopped: `tpj_cycle_report` has the report.
    TPJ_PHASE_DONE = 6,
}

/// What `tpj_cycle_step` says after a step.
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct TpjCycleState {
    pub phase: TpjCyclePhase,
    /// Trajectory time of the commands just written, s (0 before streaming, T after).
    pub time: f64,
    /// `TPJ_OK` while nothing stops the execution and when it completed; otherwise why
    /// it stops or stopped (the statuses of `tpj_execute`).
    pub stop_status: TpjStatus,
}

/// Opaque handle: one execution of a trajectory on the host's drives.
pub struct TpjCycle {
    /// Stepped by one thread at a time (the caller's contract); the stop request may
    /// come from any thread and touches only `stop`.
    inner: UnsafeCell<backend::Cycle>,
    stop: backend::CycleStop,
    drives: usize,
}

// SAFETY: `inner` is only reached through `tpj_cycle_step` and `tpj_cycle_report`, which
// the caller's contract keeps to one thread at a time; `stop` is an atomic flag.
unsafe impl Sync for TpjCycle {}

/// A new execution of `trajectory` on `n_drives` CiA-402 drives of the host's bus (in
/// its order), with `config`'s joint map (`joints`: which drive is which joint, counts
/// per unit, offset, direction, following-error limit), start tolerance and blend,
/// settle time, stop ramp, state timeout and fault criteria (NULL: the defaults; its
/// scheduling and bus settings are the host's and ignored). Positions, velocities and
/// torques cross in drive units, converted with that joint map. On success `*cycle` is a
/// handle to free with `tpj_cycle_free`.
///
/// # Safety
/// `trajectory` is NULL or a live handle; `config` is NULL or set up by
/// `tpj_executor_config_init` with `joints` holding `n_joints` entries; `cycle` is NULL
/// or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn tpj_cycle_new(
    trajectory: *const TpjTrajectory,
    config: *const TpjExecutorConfig,
    n_drives: usize,
    cycle: *mut *mut TpjCycle,
) -> TpjStatus {
    call("tpj_cycle_new", || {
        // SAFETY: as documented above.
        unsafe {
            clear_out(cycle);
            let trajectory = reference(trajectory, "trajectory")?;
            if !(1..=TPJ_CYCLE_MAX_DRIVES).contains(&n_drives) {
                return Err(tpj_core::Error::invalid(
                    "n_drives",
                    format!("is {n_drives}; it must be 1 to {TPJ_CYCLE_MAX_DRIVES}"),
                )
                .into());
            }
            create(cycle, "cycle", || {
                let config = if config.is_null() {
                    None
                } else {
                    Some(struct_size::read(config, backend::default_config()?)?)
                };
                let (inner, stop) =
                    backend::cycle_new(&trajectory.trajectory, config.as_ref(), n_drives)?;
                Ok(TpjCycle {
                    inner: UnsafeCell::new(inner),
                    stop,
                    drives: n_drives,
                })
            })
        }
    })
}

/// One servo cycle of the host: `feedback` (one per drive) is this cycle's inputs,
/// `fresh` nonzero when they came back with the expected working counter (0: the frame
/// was lost; `feedback` is then not read at all), `overruns` the deadlines the host
/// missed since the last step. Writes this cycle's outputs to `commands` (one per drive,
/// every entry in every cycle: without fresh feedback the enabling sequence sends its
/// last controlword and target again and the motion steps on, so `commands` need not
/// keep anything between cycles) and where the execution is to `*state`. Call it every
/// servo period until `state->phase` is `TPJ_PHASE_DONE`; after that it keeps the
/// drives disabled where they stand.
/// Real-time safe: no allocation, lock or system call (a Xenomai primary-mode thread may
/// call it).
///
/// # Safety
/// `cycle` is NULL or a live handle no other thread steps at the same time; `feedback`
/// is NULL or `n_drives` entries, readable when `fresh` is nonzero; `commands` NULL or
/// `n_drives` writable entries; `state` is NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn tpj_cycle_step(
    cycle: *mut TpjCycle,
    fresh: i32,
    overruns: u32,
    feedback: *const TpjDriveFeedback,
    commands: *mut TpjDriveCommand,
    state: *mut TpjCycleState,
) -> TpjStatus {
    call("tpj_cycle_step", || {
        // SAFETY: as documented above.
        unsafe {
            let cycle = reference(cycle.cast_const(), "cycle")?;
            if feedback.is_null() {
                return Err(Failure::Null("feedback"));
            }
            if commands.is_null() {
                return Err(Failure::Null("commands"));
            }
            let state = crate::boundary::reference_mut(state, "state")?;
            // A lost frame's feedback is not even referenced: the host need not have
            // written it, nor be able to read it.
            let feedback = (fresh != 0).then(|| std::slice::from_raw_parts(feedback, cycle.drives));
            let commands = std::slice::from_raw_parts_mut(commands, cycle.drives);
            *state = backend::cycle_step(&mut *cycle.inner.get(), feedback, overruns, commands);
        }
        Ok(TpjStatus::TPJ_OK)
    })
}

/// Asks the execution to stop: a ramp along the path within the stop ramp time, then the
/// drives disabled; it ends with `TPJ_ERR_STOPPED`. Safe from any thread, also while
/// another steps it; lock-free.
///
/// # Safety
/// `cycle` is NULL or a live handle.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn tpj_cycle_request_stop(cycle: *const TpjCycle) -> TpjStatus {
    call("tpj_cycle_request_stop", || {
        // SAFETY: NULL or live by the caller's contract.
        backend::cycle_stop(&unsafe { reference(cycle, "cycle") }?.stop);
        Ok(TpjStatus::TPJ_OK)
    })
}

/// Fills `*report` (set up by `tpj_exec_report_init`; no recording) with the ended
/// execution's report: cycles streamed, the largest following error, lost frames and
/// overruns with their runs and windows, the first drive fault, why it stopped (timing
/// fields are 0: the host measures its own cycle). Returns the stop status, as
/// `tpj_execute` does; `TPJ_ERR_INVALID_ARGUMENT` before `TPJ_PHASE_DONE` or when the
/// report was taken already.
///
/// # Safety
/// `cycle` is NULL or a live handle no other thread steps; `report` is NULL or set up by
/// `tpj_exec_report_init`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn tpj_cycle_report(
    cycle: *mut TpjCycle,
    report: *mut TpjExecReport,
) -> TpjStatus {
    call("tpj_cycle_report", || {
        // SAFETY: as documented above.
        unsafe {
            let cycle = reference(cycle.cast_const(), "cycle")?;
            if report.is_null() {
                return Err(Failure::Null("report"));
            }
            let mut ours = struct_size::read(report, TpjExecReport::empty())?;
            let status = backend::cycle_report(&mut *cycle.inner.get(), &mut ours)?;
            struct_size::write(report, &ours)?;
            Ok(status)
        }
    })
}

/// Frees a cycle handle; NULL is a no-op.
///
/// # Safety
/// `cycle` is NULL or a live handle not used by any thread after this call.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn tpj_cycle_free(cycle: *mut TpjCycle) {
    // SAFETY: forwarded to the caller.
    unsafe { free_handle(cycle) }
}
