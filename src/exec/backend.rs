//! The executor behind the C face, in a build with the `ethercat` feature: the
//! conversions between the C structs and the executor's Rust types, and the calls.

use tpj_core::{Error, Trajectory};
use tpj_ethercat::{
    DriveCommand, DriveFeedback, ExecReport, ExecutionPhase, ExecutorConfig, JointDrive,
};

use super::cycle::{
    TPJ_CYCLE_MAX_DRIVES, TPJ_FEEDBACK_ERROR_CODE, TPJ_FEEDBACK_TORQUE, TPJ_FEEDBACK_VELOCITY,
    TpjCyclePhase, TpjCycleState, TpjDriveCommand, TpjDriveFeedback,
};
use super::{TpjExecReport, TpjExecutorConfig, TpjJointDrive};
use crate::TpjStatus;
use crate::boundary::Failure;

/// The open bus behind a `TpjExecutor`.
pub(super) type Executor = tpj_ethercat::Executor;

impl From<&JointDrive> for TpjJointDrive {
    fn from(j: &JointDrive) -> Self {
        TpjJointDrive {
            drive: j.drive as u32,
            direction: i32::from(j.direction),
            counts_per_unit: j.counts_per_unit,
            offset_counts: j.offset_counts,
            following_error_limit: j.following_error_limit,
            torque_per_unit: j.torque_per_unit,
        }
    }
}

impl TpjJointDrive {
    fn to_joint_drive(self, joint: usize) -> Result<JointDrive, Error> {
        let direction = match self.direction {
            1 => 1,
            -1 => -1,
            other => {
                return Err(Error::invalid(
                    format!("config->joints[{joint}].direction"),
                    format!("is {other}; it must be +1 or -1"),
                ));
            }
        };
        Ok(JointDrive {
            drive: self.drive as usize,
            counts_per_unit: self.counts_per_unit,
            offset_counts: self.offset_counts,
            direction,
            following_error_limit: self.following_error_limit,
            torque_per_unit: self.torque_per_unit,
        })
    }
}

impl TpjExecutorConfig {
    pub(super) fn default_value() -> TpjExecutorConfig {
        let d = ExecutorConfig::default();
        TpjExecutorConfig {
            struct_size: std::mem::size_of::<TpjExecutorConfig>() as u32,
            fault_reset: i32::from(d.fault_reset),
            cycle_period_ns: d.cycle_period_ns,
            n_joints: 0,
            joints: std::ptr::null(),
            start_tolerance: d.start_tolerance,
            settle_time: d.settle_time,
            link_loss_cycles: d.link_loss_cycles,
            lost_frame_budget: d.lost_frame_budget,
            overrun_budget: d.overrun_budget,
            distributed_clocks: i32::from(d.distributed_clocks),
            state_timeout: d.state_timeout,
            stop_ramp_time: d.stop_ramp_time,
            realtime_priority: d.realtime_priority,
            cpu: d.cpu,
            lock_memory: i32::from(d.lock_memory),
            overrun_threshold_ns: d.overrun_threshold_ns,
            start_blend_time: d.start_blend_time,
            lost_frame_run: d.lost_frame_run,
            overrun_run: d.overrun_run,
            fault_window: d.fault_window,
        }
    }

    /// The Rust configuration these C settings stand for.
    ///
    /// # Safety
    /// `joints` is NULL or holds `n_joints` readable entries.
    pub(super) unsafe fn to_config(self) -> Result<ExecutorConfig, Failure> {
        let joints = if self.n_joints == 0 {
            Vec::new()
        } else {
            if self.joints.is_null() {
                return Err(Failure::Null("config->joints"));
            }
            if self.n_joints > tpj_core::robot::MAX_DOF {
                return Err(Error::invalid(
                    "config->n_joints",
                    format!(
                        "is {}; tpj drives at most {} joints",
                        self.n_joints,
                        tpj_core::robot::MAX_DOF
                    ),
                )
                .into());
            }
            // SAFETY: non-NULL and `n_joints` entries by the caller's contract.
            let joints = unsafe { std::slice::from_raw_parts(self.joints, self.n_joints) };
            joints
                .iter()
                .enumerate()
                .map(|(i, j)| j.to_joint_drive(i))
                .collect::<Result<_, _>>()?
        };
        Ok(ExecutorConfig {
            cycle_period_ns: self.cycle_period_ns,
            joints,
            start_tolerance: self.start_tolerance,
            settle_time: self.settle_time,
            link_loss_cycles: self.link_loss_cycles,
            lost_frame_budget: self.lost_frame_budget,
            lost_frame_run: self.lost_frame_run,
            overrun_budget: self.overrun_budget,
            overrun_run: self.overrun_run,
            fault_window: self.fault_window,
            state_timeout: self.state_timeout,
            stop_ramp_time: self.stop_ramp_time,
            fault_reset: self.fault_reset != 0,
            distributed_clocks: self.distributed_clocks != 0,
            realtime_priority: self.realtime_priority,
            cpu: self.cpu,
            lock_memory: self.lock_memory != 0,
            overrun_threshold_ns: self.overrun_threshold_ns,
            start_blend_time: self.start_blend_time,
        })
    }
}

impl TpjExecReport {
    /// `record_capacity` when any record buffer is given, else 0.
    fn cycles_to_record(&self) -> usize {
        let any = [
            self.time,
            self.commanded_position,
            self.commanded_velocity,
            self.commanded_torque,
            self.actual_position,
            self.actual_velocity,
            self.actual_torque,
        ]
        .iter()
        .any(|p| !p.is_null());
        if any { self.record_capacity } else { 0 }
    }

    /// Writes the outputs of `report` (and copies its recording into the buffers given).
    ///
    /// # Safety
    /// Every non-NULL buffer holds `record_capacity * dof` writable doubles (`time`:
    /// `record_capacity`).
    pub(super) unsafe fn fill(&mut self, report: &ExecReport, dof: usize) {
        self.stop_status = TpjStatus::from(report.stop_reason) as i32;
        self.cycles = report.cycles;
        self.period_mean_ns = report.period_mean_ns;
        self.period_max_ns = report.period_max_ns;
        self.jitter_p99_ns = report.jitter_p99_ns;
        self.jitter_max_ns = report.jitter_max_ns;
        self.work_mean_ns = report.work_mean_ns;
        self.work_max_ns = report.work_max_ns;
        self.overruns = report.overruns.total;
        self.lost_frames = report.lost_frames.total;
        self.overruns_longest_run = report.overruns.longest_run;
        self.overruns_worst_window = report.overruns.worst_window;
        self.lost_frames_longest_run = report.lost_frames.longest_run;
        self.lost_frames_worst_window = report.lost_frames.worst_window;
        (self.max_following_error, self.max_following_error_joint) = (
            report.max_following_error.0,
            report.max_following_error.1 as u32,
        );
        match report.first_fault {
            Some(f) => {
                self.fault_drive = f.drive as i32;
                self.fault_statusword = u32::from(f.statusword);
                self.fault_error_code = f.error_code.map_or(-1, i32::from);
            }
            None => {
                self.fault_drive = -1;
                self.fault_statusword = 0;
                self.fault_error_code = -1;
            }
        }
        self.recorded_cycles = 0;
        let Some(rec) = &report.recording else {
            return;
        };
        let cycles = rec.cycles.min(self.record_capacity);
        let copy = |dst: *mut f64, src: &[f64], per_cycle: usize| {
            if !dst.is_null() {
                let n = cycles * per_cycle;
                // SAFETY: `record_capacity * per_cycle` writable doubles by the contract,
                // and n is at most that.
                unsafe { std::slice::from_raw_parts_mut(dst, n) }.copy_from_slice(&src[..n]);
            }
        };
        copy(self.time, &rec.time, 1);
        copy(self.commanded_position, &rec.commanded_position, dof);
        copy(self.commanded_velocity, &rec.commanded_velocity, dof);
        copy(self.commanded_torque, &rec.commanded_torque, dof);
        copy(self.actual_position, &rec.actual_position, dof);
        copy(self.actual_velocity, &rec.actual_velocity, dof);
        copy(self.actual_torque, &rec.actual_torque, dof);
        self.recorded_cycles = cycles;
    }
}

/// The default configuration.
pub(super) fn default_config() -> Result<TpjExecutorConfig, Failure> {
    Ok(TpjExecutorConfig::default_value())
}

/// The default settings of a joint on drive `drive`.
pub(super) fn default_joint(drive: u32) -> Result<TpjJointDrive, Failure> {
    let mut value = TpjJointDrive::from(&JointDrive::default());
    value.drive = drive;
    Ok(value)
}

/// The checked Rust configuration of the C `config` (None: the defaults), its errors
/// naming the fields as the caller sees them (`config->cpu`, ...).
///
/// # Safety
/// `config`'s `joints` is NULL or holds `n_joints` readable entries.
unsafe fn rust_config(config: Option<&TpjExecutorConfig>) -> Result<ExecutorConfig, Failure> {
    let c_config = config
        .copied()
        .unwrap_or_else(TpjExecutorConfig::default_value);
    // SAFETY: forwarded to the caller.
    let config = unsafe { c_config.to_config() }?;
    config.validate(None).map_err(|e| match e {
        tpj_ethercat::Error::Core(e) => Failure::from(e.with_argument_prefix("config->")),
        e => Failure::from(e),
    })?;
    Ok(config)
}

/// Opens the bus on `interface` with `config` (None: the defaults): `sim:...` is the
/// in-process emulated bus where the build has it, anything else a network interface.
///
/// # Safety
/// `config`'s `joints` is NULL or holds `n_joints` readable entries.
pub(super) unsafe fn open(
    interface: &str,
    config: Option<&TpjExecutorConfig>,
) -> Result<Executor, Failure> {
    // SAFETY: forwarded to the caller.
    let config = unsafe { rust_config(config) }?;
    if interface.starts_with("sim:") {
        return open_sim(interface, &config);
    }
    Ok(Executor::open(interface, &config)?)
}

#[cfg(feature = "sim")]
fn open_sim(interface: &str, config: &ExecutorConfig) -> Result<Executor, Failure> {
    let link = tpj_emulator::SimLink::parse(interface)?;
    Ok(Executor::open_on(Box::new(link), config)?)
}

#[cfg(not(feature = "sim"))]
fn open_sim(interface: &str, _: &ExecutorConfig) -> Result<Executor, Failure> {
    Err(Error::Unsupported {
        option: "interface",
        detail: format!("`{interface}`: this build has no emulated drives (the `sim` feature)"),
    }
    .into())
}

/// Streams `trajectory` and fills `report`; the status is the stop reason's.
///
/// # Safety
/// `report`'s non-NULL buffers hold `record_capacity * dof` writable doubles (`time`:
/// `record_capacity`).
pub(super) unsafe fn execute(
    executor: &Executor,
    trajectory: &Trajectory,
    report: &mut TpjExecReport,
) -> Result<TpjStatus, Failure> {
    let result = executor
        .execute(trajectory, report.cycles_to_record())
        .map_err(|e| match e {
            // The record's size is the caller's `record_capacity`.
            tpj_ethercat::Error::Core(Error::InvalidArgument { name, reason })
                if name == "record_cycles" =>
            {
                Error::invalid("report->record_capacity", reason).into()
            }
            e => Failure::from(e),
        })?;
    // SAFETY: the buffers' sizes are the caller's contract.
    unsafe { report.fill(&result, trajectory.dof()) };
    let status = TpjStatus::from(result.stop_reason);
    if status != TpjStatus::TPJ_OK {
        crate::last_error::set(format!("tpj_execute: {}", result.detail));
    }
    Ok(status)
}

/// Asks a running execution to stop.
pub(super) fn stop(executor: &Executor) {
    executor.stop();
}

pub(super) type Cycle = tpj_ethercat::Cycle;
pub(super) type CycleStop = tpj_ethercat::CycleStop;

/// A host-stepped execution of `trajectory` on `drives` drives, and its stop handle.
///
/// # Safety
/// `config`'s `joints` is NULL or holds `n_joints` readable entries.
pub(super) unsafe fn cycle_new(
    trajectory: &Trajectory,
    config: Option<&TpjExecutorConfig>,
    drives: usize,
) -> Result<(Cycle, CycleStop), Failure> {
    // SAFETY: forwarded to the caller.
    let config = unsafe { rust_config(config) }?;
    let cycle = Cycle::new(trajectory, &config, drives)?;
    let stop = cycle.stop_handle();
    Ok((cycle, stop))
}

/// One step with the host's commands (one per drive) and its feedback, `None` when the
/// frame was lost; no allocation.
pub(super) fn cycle_step(
    cycle: &mut Cycle,
    fresh_feedback: Option<&[TpjDriveFeedback]>,
    overruns: u32,
    commands: &mut [TpjDriveCommand],
) -> TpjCycleState {
    let n = commands.len().min(TPJ_CYCLE_MAX_DRIVES);
    let mut ours = [DriveFeedback::default(); TPJ_CYCLE_MAX_DRIVES];
    for (o, f) in ours.iter_mut().zip(fresh_feedback.unwrap_or_default()) {
        let has = |bit: u32| f.mapped & bit != 0;
        *o = DriveFeedback {
            statusword: f.statusword,
            position: f.position,
            velocity: has(TPJ_FEEDBACK_VELOCITY).then_some(f.velocity),
            torque: has(TPJ_FEEDBACK_TORQUE).then_some(f.torque),
            error_code: has(TPJ_FEEDBACK_ERROR_CODE).then_some(f.error_code),
        };
    }
    let mut out = [DriveCommand::default(); TPJ_CYCLE_MAX_DRIVES];
    let fresh = fresh_feedback.is_some();
    let state = cycle.step(fresh, overruns, &ours[..n], &mut out[..n]);
    for (c, o) in commands.iter_mut().zip(&out[..n]) {
        *c = TpjDriveCommand {
            controlword: o.controlword,
            target_position: o.target,
            velocity_offset: o.velocity_offset,
            torque_offset: o.torque_offset,
        };
    }
    TpjCycleState {
        phase: match state.phase {
            ExecutionPhase::StartCheck => TpjCyclePhase::TPJ_PHASE_START_CHECK,
            ExecutionPhase::Enabling => TpjCyclePhase::TPJ_PHASE_ENABLING,
            ExecutionPhase::Moving => TpjCyclePhase::TPJ_PHASE_MOVING,
            ExecutionPhase::Settling => TpjCyclePhase::TPJ_PHASE_SETTLING,
            ExecutionPhase::Stopping => TpjCyclePhase::TPJ_PHASE_STOPPING,
            ExecutionPhase::Disabling => TpjCyclePhase::TPJ_PHASE_DISABLING,
            ExecutionPhase::Done => TpjCyclePhase::TPJ_PHASE_DONE,
        },
        time: state.time,
        stop_status: state.stop_reason.map_or(TpjStatus::TPJ_OK, TpjStatus::from),
    }
}

/// Asks a host-stepped execution to stop.
pub(super) fn cycle_stop(stop: &CycleStop) {
    stop.request();
}

/// The report of an ended host-stepped execution into `report`; its stop status.
pub(super) fn cycle_report(
    cycle: &mut Cycle,
    report: &mut TpjExecReport,
) -> Result<TpjStatus, Failure> {
    let r = cycle.report().ok_or_else(|| {
        Error::invalid(
            "cycle",
            "has not ended (step it until TPJ_PHASE_DONE), or its report was taken",
        )
    })?;
    // SAFETY: a cycle records nothing (`Cycle::new` asks for no recording), so no buffer
    // is written.
    unsafe { report.fill(&r, 0) };
    let status = TpjStatus::from(r.stop_reason);
    if status != TpjStatus::TPJ_OK {
        crate::last_error::set(format!("tpj_cycle_report: {}", r.detail));
    }
    Ok(status)
}
