//! One execution of a trajectory, advanced one cycle at a time by the cyclic thread:
//! check the start position, enable the drives, stream the samples, hold the end for the
//! settle time, stop (see below) and disable, while counting lost frames and overruns
//! and watching every drive. Everything it needs is allocated by [`Execution::new`],
//! before the first cycle; [`Execution::step`] never allocates.
//!
//! # Phases and stops
//!
//! - **Check**: on the first cycle with fresh feedback, every joint must be within the
//!   start tolerance of the trajectory's start, or the execution ends with
//!   `StartMismatch` without enabling anything. Without fresh feedback for more than
//!   the state timeout (counted in cycles) it ends with `LostFrames`.
//! - **Enable**: the controlword sequence toward Operation enabled (fault reset when
//!   allowed). A drive's target is its actual position until it shows Operation
//!   enabled, then the actual position it showed first there, held; so nothing moves.
//!   Each state must be left within the state timeout, counted in cycles whether or not
//!   their feedback is fresh (`DriveState` naming the drive and the state it stayed
//!   in; `LostFrames` when no fresh feedback came at all); a Fault that cannot be reset
//!   is a `DriveFault`. Once every drive is enabled, the start check runs again on the
//!   latest actual positions and on the held targets (`StartMismatch`, nothing
//!   streamed, the drives disabled).
//! - **Stream**: sample t = n · period for the n-th command sent (a cycle in which no
//!   frame can go out holds t, so no command ever jumps ahead), plus the blended
//!   difference between the held targets and the start, then hold the end for the
//!   settle time; afterwards `Completed` → Disable.
//! - **Ramp** (after `StopRequested`, `LostFrames`, `Overrun`, `FollowingError` while
//!   streaming): the jerk-limited time scaling of [`StopRamp`] over the stop ramp time
//!   (in commands sent, like the stream), staying on the path, then Disable. During the
//!   settle time these go straight to Disable (the arm holds the end).
//! - **QuickStop** (after `DriveFault`, `DriveState` or a drive leaving OP: coordinated
//!   motion is lost): every other drive decelerates on its own (controlword quick stop);
//!   one that then stays in Quick stop active is given disable voltage once it has stood
//!   still for [`STANDSTILL_CYCLES`]. A drive leaving OP (`DriveState`, naming it and
//!   its AL state) is seen in every frame that comes back, fresh or not: a SubDevice
//!   out of OP stops counting its outputs in the working counter, so its frames are
//!   never fresh. Before streaming it ends Check at once and Enable in Disable.
//! - **Disable**: disable operation, then disable voltage, until every drive shows
//!   Switch-on disabled (or Fault).
//! - In every phase that does not stream, each drive's target is the last one sent
//!   to it (the held one while enabling, the last streamed one afterwards).
//! - `LinkLost`: nothing can be commanded any more; the execution ends at once (the
//!   drives' own SM watchdogs take them out of operation) and the cyclic thread keeps
//!   sending disable-voltage frames. It replaces a `LostFrames` stop that was its start.
//!
//! Bound: once a stop starts, the execution ends after the ramp (stop ramp time / period
//! cycles while frames flow) and at most two CiA-402 transitions of at most the state
//! timeout each (a drive that overstays is named in the detail and left to the idle
//! disable-voltage frames); if frames stop coming back, the link-loss limit ends it.
//! The first reason is the one reported.

use ethercrab::SubDeviceState;

use super::StopReason;
use super::cia402_control::{DriveControl, Goal, Progress};
use super::config::{ExecutorConfig, JointDrive};
use super::drive::DriveInfo;
use super::fault_window::{FaultCounter, FaultLimits};
use super::report::{DriveFault, ExecReport, JointSample, Recording};
use super::start_check::{blend_weight, first_mismatch};
use super::stop_ramp::StopRamp;
use super::timing::TimingSummary;
use crate::error::{Error, Result};
use tpj_core::robot::MAX_DOF;
use tpj_core::trajectory::{PathState, Trajectory, joint_state};
use tpj_fieldbus::cia402::{Command, State, statusword};

/// Frames between a command and the feedback that answers it: the reply of the frame
/// that carried command k brings the inputs the drive latched after command k-1, and is
/// read before command k+1 goes out; so the feedback read before sending command m
/// answers command m - 2. Following errors compare the actual position with that
/// command. Counted in frames sent, so cycles without a frame (lost or late) do not
/// shift the comparison.
pub const FEEDBACK_LAG: usize = 2;

/// Cycles a quick-stopped drive must stand still (position change per cycle within
/// [`STANDSTILL_RAD`] of joint motion) before it is disabled.
pub const STANDSTILL_CYCLES: u32 = 10;
/// Joint motion per cycle that still counts as standing still, rad (m).
pub const STANDSTILL_RAD: f64 = 1e-5;

/// One drive's inputs as the cyclic thread decoded them (drive units).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct DriveFeedback {
    pub statusword: u16,
    /// 0x6064, counts.
    pub position: i32,
    /// 0x606C, counts/s, when mapped.
    pub velocity: Option<i32>,
    /// 0x6077, per mille of rated torque, when mapped.
    pub torque: Option<i16>,
    /// 0x603F, when mapped.
    pub error_code: Option<u16>,
}

/// One drive's outputs for the next frame (drive units).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct DriveCommand {
    pub controlword: u16,
    /// 0x607A, counts.
    pub target: i32,
    /// 0x60B1, counts/s (written when mapped).
    pub velocity_offset: i32,
    /// 0x60B2, per mille of rated torque (written when mapped).
    pub torque_offset: i16,
}

impl DriveCommand {
    /// The command between executions: disable voltage, target = actual position (so a
    /// drive enabled later starts where it is), no feed-forward.
    pub fn idle(feedback: &DriveFeedback) -> DriveCommand {
        DriveCommand {
            controlword: 0,
            target: feedback.position,
            velocity_offset: 0,
            torque_offset: 0,
        }
    }
}

/// What the cyclic thread saw in one cycle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CycleStatus {
    /// Cycle number since the bus was opened.
    pub cycle: u64,
    /// The feedback was refreshed this cycle by a frame with the expected working counter.
    pub fresh: bool,
    /// Consecutive cycles, up to this one, in which no frame came back.
    pub silent_cycles: u32,
    /// This cycle's outputs go out in a new frame (none is still in flight).
    pub can_send: bool,
    /// Deadlines missed since the previous cycle (0 normally).
    pub overruns: u32,
    /// The first SubDevice (bus position) not in OP, from this cycle's frame.
    pub not_op: Option<(usize, SubDeviceState)>,
    /// `stop` was called.
    pub stop_requested: bool,
}

/// Why the execution is stopping, with what the report's detail names.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Cause {
    Completed,
    StopRequested,
    DriveFault(DriveFault),
    DriveState {
        drive: usize,
        state: State,
        enabling: bool,
    },
    NotOp {
        drive: usize,
        state: SubDeviceState,
    },
    LinkLost,
    LostFrames,
    /// No fresh feedback for more than the state timeout before streaming.
    NoFeedback {
        enabling: bool,
    },
    FollowingError {
        joint: usize,
        /// |actual - commanded|, rad (m), against the command the feedback answers.
        error: f64,
        limit: f64,
        /// The commanded velocity of that command, rad/s (m/s).
        velocity: f64,
    },
    Overrun,
    StartMismatch {
        joint: usize,
        actual: f64,
        expected: f64,
    },
}

impl Cause {
    fn reason(self) -> StopReason {
        match self {
            Cause::Completed => StopReason::Completed,
            Cause::StopRequested => StopReason::StopRequested,
            Cause::DriveFault(_) => StopReason::DriveFault,
            Cause::DriveState { .. } | Cause::NotOp { .. } => StopReason::DriveState,
            Cause::LinkLost => StopReason::LinkLost,
            Cause::LostFrames | Cause::NoFeedback { .. } => StopReason::LostFrames,
            Cause::FollowingError { .. } => StopReason::FollowingError,
            Cause::Overrun => StopReason::Overrun,
            Cause::StartMismatch { .. } => StopReason::StartMismatch,
        }
    }

    /// Stops that the other drives take as a quick stop (coordinated motion is lost).
    fn is_drive_failure(self) -> bool {
        matches!(
            self,
            Cause::DriveFault(_) | Cause::DriveState { .. } | Cause::NotOp { .. }
        )
    }
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Phase {
    Check,
    Enable,
    /// Streaming (and settling).
    Stream,
    /// Ramping down since `since` commands had been sent.
    Ramp {
        since: u64,
        ramp: StopRamp,
    },
    /// Stopping; `streamed`: streaming had begun (these cycles are recorded too).
    QuickStop {
        streamed: bool,
    },
    Disable {
        streamed: bool,
    },
    Done,
}

/// The per-execution limits, from the configuration.
#[derive(Debug, Clone, Copy)]
struct Limits {
    period: f64,
    start_tolerance: f64,
    start_blend_time: f64,
    settle_time: f64,
    stop_ramp_time: f64,
    timeout_cycles: u64,
    fault_reset: bool,
    link_loss_cycles: u32,
}

/// The phase of an execution as a host stepping it sees it ([`crate::Cycle::step`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ExecutionPhase {
    /// Waiting for fresh feedback to check the start position.
    StartCheck,
    /// CiA-402 enable sequence.
    Enabling,
    /// Streaming the trajectory.
    Moving,
    /// Holding the end for the settle time.
    Settling,
    /// A stop ramp along the path, or the other drives' quick stop.
    Stopping,
    /// Disabling the drives.
    Disabling,
    /// Ended (completed or stopped); the report is ready.
    Done,
}

/// What a drive maps, as far as the execution cares.
#[derive(Debug, Clone, Copy)]
struct DriveCaps {
    subdevice: usize,
    joint: Option<usize>,
    velocity_offset: bool,
    torque_offset: bool,
}

/// One execution in progress (see the module documentation).
pub struct Execution {
    trajectory: Trajectory,
    joints: Vec<JointDrive>,
    drives: Vec<DriveCaps>,
    names: Vec<String>,
    limits: Limits,
    needs_torque: bool,
    phase: Phase,
    controls: Vec<DriveControl>,
    /// Commanded joint positions of the last FEEDBACK_LAG + 1 frames sent while
    /// streaming, and how many frames were sent.
    history: [[f64; MAX_DOF]; FEEDBACK_LAG + 1],
    /// The commanded joint velocities of the same frames.
    history_qd: [[f64; MAX_DOF]; FEEDBACK_LAG + 1],
    sent: u64,
    /// The trajectory's start position.
    start: [f64; MAX_DOF],
    /// Held target minus start position per joint when streaming began.
    start_offset: [f64; MAX_DOF],
    /// Per drive: the last target sent, counts, and whether it is the one latched on
    /// reaching Operation enabled while enabling.
    held: Vec<i32>,
    latched: Vec<bool>,
    /// The first cycle of the execution.
    first_cycle: Option<u64>,
    /// The last commanded joint position, velocity, acceleration and torque.
    q: [f64; MAX_DOF],
    qd: [f64; MAX_DOF],
    qdd: [f64; MAX_DOF],
    tau: [f64; MAX_DOF],
    recording: Option<Recording>,
    row: Vec<JointSample>,
    streamed_cycles: u64,
    lost_frames: FaultCounter,
    overruns: FaultCounter,
    max_following_error: (f64, usize),
    first_fault: Option<DriveFault>,
    cause: Option<Cause>,
    /// A drive that did not finish the stop in time, and its state.
    stop_incomplete: Option<(usize, State)>,
    /// Per drive: position at the last fresh cycle and cycles it stood still since.
    last_position: Vec<i32>,
    still_cycles: Vec<u32>,
    /// Per joint: [`STANDSTILL_RAD`] in counts (at least 1).
    standstill_counts: Vec<f64>,
}

impl Execution {
    /// Prepares the execution of `trajectory` on `drives` (bus order) with `config`,
    /// recording the first `record_cycles` cycles (0: none). Errors: a trajectory with no joints or more
    /// than tpj supports, a joint map of the wrong length, or (with the default map) a
    /// bus with a different number of CiA-402 drives than the trajectory has joints.
    #[expect(
        clippy::too_many_lines,
        reason = "the execution's set-up checks, in the order they are reported"
    )]
    pub fn new(
        trajectory: &Trajectory,
        config: &ExecutorConfig,
        drives: &[DriveInfo],
        record_cycles: usize,
    ) -> Result<Execution> {
        let dof = trajectory.dof();
        if dof == 0 || dof > MAX_DOF {
            return Err(Error::invalid(
                "trajectory",
                format!("has {dof} joints; the executor drives 1 to {MAX_DOF}"),
            ));
        }
        config.validate(Some(dof))?;
        if config.joints.is_empty() && drives.len() != dof {
            return Err(Error::DriveCount {
                drives: drives.len(),
                joints: dof,
            });
        }
        let joints = config.joint_map(dof);
        if let Some((j, jd)) = joints
            .iter()
            .enumerate()
            .find(|(_, jd)| jd.drive >= drives.len())
        {
            return Err(Error::NoSuchDrive {
                joint: j,
                drive: jd.drive,
                drives: drives.len(),
            });
        }
        let caps: Vec<DriveCaps> = drives
            .iter()
            .enumerate()
            .map(|(d, info)| DriveCaps {
                subdevice: info.subdevice,
                joint: joints.iter().position(|j| j.drive == d),
                velocity_offset: info.velocity_offset,
                torque_offset: info.torque_offset,
            })
            .collect();
        let limits = Limits {
            period: config.period(),
            start_tolerance: config.start_tolerance,
            start_blend_time: config.start_blend_time,
            settle_time: config.settle_time,
            stop_ramp_time: config.stop_ramp_time,
            timeout_cycles: config.cycles(config.state_timeout),
            fault_reset: config.fault_reset,
            link_loss_cycles: config.link_loss_cycles,
        };
        let window = config.cycles(config.fault_window).max(1) as usize;
        let counter = |run: u32, budget: u32| {
            FaultCounter::new(FaultLimits {
                run_limit: u64::from(run),
                window_limit: u64::from(budget),
                window,
            })
        };
        let recording = if record_cycles > 0 {
            Some(Recording::with_capacity(dof, record_cycles).ok_or_else(|| {
                Error::invalid(
                    "record_cycles",
                    format!("{record_cycles} cycles of {dof} joints do not fit in memory"),
                )
            })?)
        } else {
            None
        };
        let mut start = [0.0; MAX_DOF];
        trajectory.sample(0.0, Some(&mut start[..dof]), None, None, None);
        let standstill_counts = joints
            .iter()
            .map(|j| (STANDSTILL_RAD * j.counts_per_unit).max(1.0))
            .collect();
        Ok(Execution {
            trajectory: trajectory.clone(),
            needs_torque: record_cycles > 0
                || caps.iter().any(|c| c.joint.is_some() && c.torque_offset),
            names: drives
                .iter()
                .enumerate()
                .map(|(d, i)| format!("drive {d} ({} at {:#06x})", i.name, i.address))
                .collect(),
            controls: vec![DriveControl::new(); drives.len()],
            drives: caps,
            joints,
            limits,
            phase: Phase::Check,
            history: [[0.0; MAX_DOF]; FEEDBACK_LAG + 1],
            history_qd: [[0.0; MAX_DOF]; FEEDBACK_LAG + 1],
            sent: 0,
            start,
            start_offset: [0.0; MAX_DOF],
            held: vec![0; drives.len()],
            latched: vec![false; drives.len()],
            first_cycle: None,
            q: [0.0; MAX_DOF],
            qd: [0.0; MAX_DOF],
            qdd: [0.0; MAX_DOF],
            tau: [f64::NAN; MAX_DOF],
            recording,
            row: vec![JointSample::default(); dof],
            streamed_cycles: 0,
            lost_frames: counter(config.lost_frame_run, config.lost_frame_budget),
            overruns: counter(config.overrun_run, config.overrun_budget),
            max_following_error: (0.0, 0),
            first_fault: None,
            cause: None,
            stop_incomplete: None,
            last_position: vec![0; drives.len()],
            still_cycles: vec![0; drives.len()],
            standstill_counts,
        })
    }

    fn dof(&self) -> usize {
        self.joints.len()
    }

    /// Enters `phase` at `cycle`, restarting every drive's state timeout.
    fn enter(&mut self, phase: Phase, cycle: u64) {
        self.phase = phase;
        for c in &mut self.controls {
            c.restart(cycle);
        }
    }

    /// Decides how to stop for `cause`. The first cause is the one reported, except
    /// that a lost link replaces lost frames or missing feedback (they were its
    /// beginning).
    fn stop(&mut self, cause: Cause, cycle: u64) {
        if self.cause.is_none()
            || (cause == Cause::LinkLost
                && matches!(
                    self.cause,
                    Some(Cause::LostFrames | Cause::NoFeedback { .. })
                ))
        {
            self.cause = Some(cause);
        }
        if cause == Cause::LinkLost {
            self.phase = Phase::Done;
            return;
        }
        let failure = cause.is_drive_failure();
        match self.phase {
            Phase::Check => self.phase = Phase::Done,
            Phase::Enable => self.enter(Phase::Disable { streamed: false }, cycle),
            Phase::Stream => {
                let t = self.stream_time();
                if failure {
                    self.enter(Phase::QuickStop { streamed: true }, cycle);
                } else if t >= self.trajectory.duration() {
                    self.enter(Phase::Disable { streamed: true }, cycle);
                } else {
                    let ramp = StopRamp::new(t, self.limits.stop_ramp_time);
                    self.phase = Phase::Ramp {
                        since: self.sent,
                        ramp,
                    };
                }
            }
            Phase::Ramp { .. } if failure => {
                self.enter(Phase::QuickStop { streamed: true }, cycle);
            }
            Phase::Ramp { .. } | Phase::QuickStop { .. } | Phase::Disable { .. } | Phase::Done => {}
        }
    }

    fn record_fault(&mut self, drive: usize, fb: &DriveFeedback) -> DriveFault {
        let fault = DriveFault {
            drive,
            statusword: fb.statusword,
            error_code: fb.error_code,
        };
        self.first_fault.get_or_insert(fault);
        fault
    }

    /// Budgets, link, stop request, faults and AL states: the stops any cycle may start.
    fn watch(&mut self, st: &CycleStatus, feedback: &[DriveFeedback]) {
        let lost = self.lost_frames.record(u64::from(!st.fresh));
        let late = self.overruns.record(u64::from(st.overruns));
        if st.silent_cycles >= self.limits.link_loss_cycles {
            self.stop(Cause::LinkLost, st.cycle);
            return;
        }
        if lost {
            self.stop(Cause::LostFrames, st.cycle);
        }
        if late {
            self.stop(Cause::Overrun, st.cycle);
        }
        if st.stop_requested {
            self.stop(Cause::StopRequested, st.cycle);
        }
        if self.phase == Phase::Done {
            return;
        }
        // Any frame that came back tells the AL states, fresh or not (a SubDevice out of
        // OP no longer counts its outputs: its frames are never fresh).
        if let Some((sub, state)) = st.not_op
            && let Some(d) = self
                .drives
                .iter()
                .position(|c| c.joint.is_some() && c.subdevice == sub)
        {
            self.stop(Cause::NotOp { drive: d, state }, st.cycle);
        }
        if !st.fresh {
            self.watch_stale(st.cycle, feedback);
            return;
        }
        if self.phase == Phase::Check {
            return;
        }
        let enabling = self.phase == Phase::Enable;
        for (d, fb) in feedback.iter().enumerate() {
            if self.drives[d].joint.is_none() {
                continue;
            }
            // While enabling, a Fault is the fault reset's business (DriveControl).
            if !enabling && fb.statusword & statusword::FAULT != 0 {
                let fault = self.record_fault(d, fb);
                self.stop(Cause::DriveFault(fault), st.cycle);
            }
        }
    }

    /// The state timeout of Check and Enable in a cycle without fresh feedback (fresh
    /// cycles are timed by `check_start` and `enable`): a drive that stayed in one state
    /// for longer is a `DriveState` stop (`DriveFault` in Fault), no fresh feedback at
    /// all since the phase began is `NoFeedback`.
    fn watch_stale(&mut self, cycle: u64, feedback: &[DriveFeedback]) {
        let timeout = self.limits.timeout_cycles;
        match self.phase {
            Phase::Check => {
                let since = self.first_cycle.unwrap_or(cycle);
                if cycle.saturating_sub(since) > timeout {
                    self.stop(Cause::NoFeedback { enabling: false }, cycle);
                }
            }
            Phase::Enable => {
                for (d, fb) in feedback.iter().enumerate() {
                    if self.drives[d].joint.is_none() {
                        continue;
                    }
                    let cause = match self.controls[d].dwell(cycle) {
                        (_, dwell) if dwell <= timeout => continue,
                        (Some(State::OperationEnabled), _) => continue,
                        (None, _) => Cause::NoFeedback { enabling: true },
                        (Some(State::Fault), _) => Cause::DriveFault(self.record_fault(d, fb)),
                        (Some(state), _) => Cause::DriveState {
                            drive: d,
                            state,
                            enabling: true,
                        },
                    };
                    self.stop(cause, cycle);
                    return;
                }
            }
            _ => {}
        }
    }

    /// Advances one cycle: `feedback` holds every drive's latest inputs (refreshed when
    /// `st.fresh`), `commands` receives the outputs of the next frame, every drive's in
    /// every cycle (a cycle without fresh feedback repeats the last enabling command or
    /// steps the motion on; nothing is left to what the buffer held). Returns true once
    /// the execution has ended (see [`Execution::finish`]).
    pub fn step(
        &mut self,
        st: &CycleStatus,
        feedback: &[DriveFeedback],
        commands: &mut [DriveCommand],
    ) -> bool {
        self.first_cycle.get_or_insert(st.cycle);
        self.watch(st, feedback);
        for (d, caps) in self.drives.iter().enumerate() {
            if caps.joint.is_none() {
                commands[d] = DriveCommand::idle(&feedback[d]);
            }
        }
        match self.phase {
            Phase::Check if st.fresh => self.check_start(st.cycle, feedback, commands),
            Phase::Enable if st.fresh => self.enable(st, feedback, commands),
            Phase::Enable => self.repeat_enabling(commands),
            Phase::Stream => self.stream(st, feedback, commands),
            Phase::Ramp { since, ramp } => self.ramp(st, since, ramp, feedback, commands),
            Phase::QuickStop { streamed } => {
                self.wind_down(st, Goal::QuickStopped, streamed, feedback, commands);
            }
            Phase::Disable { streamed } => {
                self.wind_down(st, Goal::Disabled, streamed, feedback, commands);
            }
            Phase::Check | Phase::Done => {
                for (c, fb) in commands.iter_mut().zip(feedback) {
                    *c = DriveCommand::idle(fb);
                }
            }
        }
        self.phase == Phase::Done
    }

    /// An enabling cycle without fresh feedback: every joint drive gets its last
    /// controlword and held target again, so that a lost frame neither undoes a step of
    /// the CiA-402 sequence nor moves a target.
    fn repeat_enabling(&self, commands: &mut [DriveCommand]) {
        for (d, c) in commands.iter_mut().enumerate() {
            if self.drives[d].joint.is_some() {
                *c = DriveCommand {
                    controlword: self.controls[d].last_controlword(),
                    target: self.held[d],
                    velocity_offset: 0,
                    torque_offset: 0,
                };
            }
        }
    }

    fn actual_position(&self, joint: usize, feedback: &[DriveFeedback]) -> f64 {
        let jd = &self.joints[joint];
        jd.counts_to_position(feedback[jd.drive].position)
    }

    fn check_start(
        &mut self,
        cycle: u64,
        feedback: &[DriveFeedback],
        commands: &mut [DriveCommand],
    ) {
        let n = self.dof();
        let mut actual = [0.0; MAX_DOF];
        for (j, a) in actual[..n].iter_mut().enumerate() {
            *a = self.actual_position(j, feedback);
        }
        for ((c, fb), held) in commands.iter_mut().zip(feedback).zip(&mut self.held) {
            *c = DriveCommand::idle(fb);
            *held = c.target;
        }
        match first_mismatch(&actual[..n], &self.start[..n], self.limits.start_tolerance) {
            Some((joint, actual, expected)) => self.stop(
                Cause::StartMismatch {
                    joint,
                    actual,
                    expected,
                },
                cycle,
            ),
            None => self.enter(Phase::Enable, cycle),
        }
    }

    fn enable(
        &mut self,
        st: &CycleStatus,
        feedback: &[DriveFeedback],
        commands: &mut [DriveCommand],
    ) {
        let cycle = st.cycle;
        let mut all = true;
        for d in 0..self.drives.len() {
            if self.drives[d].joint.is_none() {
                continue;
            }
            let (word, progress) = self.controls[d].step(
                Goal::Enabled,
                feedback[d].statusword,
                cycle,
                self.limits.timeout_cycles,
                self.limits.fault_reset,
            );
            // The target follows the actual position until the drive shows Operation
            // enabled, then holds the position it showed first there.
            let reached = progress == Progress::Reached;
            if !(reached && self.latched[d]) {
                self.held[d] = feedback[d].position;
            }
            self.latched[d] = reached;
            commands[d] = DriveCommand {
                controlword: word,
                target: self.held[d],
                velocity_offset: 0,
                torque_offset: 0,
            };
            match progress {
                Progress::Reached => {}
                Progress::Moving => all = false,
                // In Fault without a reset, or still after resetting for the timeout.
                Progress::Faulted | Progress::TimedOut(State::Fault) => {
                    let fault = self.record_fault(d, &feedback[d]);
                    self.stop(Cause::DriveFault(fault), cycle);
                    return;
                }
                Progress::TimedOut(state) => {
                    self.stop(
                        Cause::DriveState {
                            drive: d,
                            state,
                            enabling: true,
                        },
                        cycle,
                    );
                    return;
                }
            }
        }
        if all {
            // The start check again: the arm may have moved while it was enabled.
            let n = self.dof();
            let mut actual = [0.0; MAX_DOF];
            let mut held = [0.0; MAX_DOF];
            for j in 0..n {
                let jd = &self.joints[j];
                actual[j] = self.actual_position(j, feedback);
                held[j] = jd.counts_to_position(self.held[jd.drive]);
            }
            let (start, tolerance) = (&self.start[..n], self.limits.start_tolerance);
            if let Some((joint, actual, expected)) = first_mismatch(&actual[..n], start, tolerance)
                .or_else(|| first_mismatch(&held[..n], start, tolerance))
            {
                let cause = Cause::StartMismatch {
                    joint,
                    actual,
                    expected,
                };
                self.stop(cause, cycle);
                return;
            }
            for ((offset, held), start) in self
                .start_offset
                .iter_mut()
                .zip(&held)
                .zip(&self.start)
                .take(n)
            {
                *offset = held - start;
            }
            self.phase = Phase::Stream;
            self.stream(st, feedback, commands);
        }
    }

    /// Sets q, qd, qdd (and tau when needed) to the joint state of `state`, plus the
    /// blended start offset `elapsed` s after streaming began.
    fn set_command(&mut self, state: &PathState, elapsed: f64) {
        let n = self.dof();
        joint_state(
            self.trajectory.path(),
            state,
            Some(&mut self.q[..n]),
            Some(&mut self.qd[..n]),
            Some(&mut self.qdd[..n]),
            None,
        );
        let w = blend_weight(elapsed, self.limits.start_blend_time);
        for j in 0..n {
            self.q[j] += w * self.start_offset[j];
        }
        if self.needs_torque {
            self.trajectory.robot().inverse_dynamics(
                &self.q[..n],
                &self.qd[..n],
                &self.qdd[..n],
                &mut self.tau[..n],
            );
        }
    }

    /// Writes the current q, qd, tau as enabled-drive commands.
    fn write_motion(&mut self, commands: &mut [DriveCommand]) {
        for (d, caps) in self.drives.iter().enumerate() {
            let Some(j) = caps.joint else { continue };
            let jd = &self.joints[j];
            self.held[d] = jd.position_to_counts(self.q[j]);
            commands[d] = DriveCommand {
                controlword: Command::EnableOperation.controlword(),
                target: self.held[d],
                velocity_offset: if caps.velocity_offset {
                    jd.velocity_to_counts(self.qd[j])
                } else {
                    0
                },
                torque_offset: if caps.torque_offset {
                    jd.torque_to_units(self.tau[j])
                } else {
                    0
                },
            };
        }
    }

    /// Following error and Operation-enabled checks of one streamed cycle, then notes
    /// the current command when it goes out.
    fn check_motion(&mut self, st: &CycleStatus, feedback: &[DriveFeedback]) {
        if st.fresh {
            self.check_feedback(st, feedback);
        }
        if st.can_send {
            let dof = self.dof();
            let slot = (self.sent % (FEEDBACK_LAG as u64 + 1)) as usize;
            self.history[slot][..dof].copy_from_slice(&self.q[..dof]);
            self.history_qd[slot][..dof].copy_from_slice(&self.qd[..dof]);
            self.sent += 1;
        }
    }

    fn check_feedback(&mut self, st: &CycleStatus, feedback: &[DriveFeedback]) {
        let dof = self.dof();
        for (d, fb) in feedback.iter().enumerate() {
            if self.drives[d].joint.is_some() {
                let state = State::from_statusword(fb.statusword);
                if state != State::OperationEnabled && fb.statusword & statusword::FAULT == 0 {
                    let cause = Cause::DriveState {
                        drive: d,
                        state,
                        enabling: false,
                    };
                    self.stop(cause, st.cycle);
                }
            }
        }
        let Some(answered) = self.sent.checked_sub(FEEDBACK_LAG as u64) else {
            return;
        };
        let slot = (answered % (FEEDBACK_LAG as u64 + 1)) as usize;
        let (then, velocity) = (self.history[slot], self.history_qd[slot]);
        for (j, commanded) in then[..dof].iter().enumerate() {
            let error = (self.actual_position(j, feedback) - commanded).abs();
            if error > self.max_following_error.0 {
                self.max_following_error = (error, j);
            }
            let limit = self.joints[j].following_error_limit;
            if error > limit {
                self.stop(
                    Cause::FollowingError {
                        joint: j,
                        error,
                        limit,
                        velocity: velocity[j],
                    },
                    st.cycle,
                );
            }
        }
    }

    /// Trajectory time of this cycle's command: one period per command sent since
    /// streaming began, so a cycle without a frame (the previous one still in flight,
    /// or the thread late) holds the trajectory instead of letting the next command
    /// jump ahead.
    fn stream_time(&self) -> f64 {
        self.sent as f64 * self.limits.period
    }

    fn stream(
        &mut self,
        st: &CycleStatus,
        feedback: &[DriveFeedback],
        commands: &mut [DriveCommand],
    ) {
        let t = self.stream_time();
        let duration = self.trajectory.duration();
        if t >= duration + self.limits.settle_time {
            self.stop(Cause::Completed, st.cycle);
            self.wind_down(st, Goal::Disabled, true, feedback, commands);
            return;
        }
        let (state, _) = self.trajectory.path_state(t.min(duration));
        self.set_command(&state, t);
        self.write_motion(commands);
        self.record(t, feedback);
        self.check_motion(st, feedback);
    }

    fn ramp(
        &mut self,
        st: &CycleStatus,
        since: u64,
        ramp: StopRamp,
        feedback: &[DriveFeedback],
        commands: &mut [DriveCommand],
    ) {
        let elapsed = (self.sent - since) as f64 * self.limits.period;
        if ramp.finished(elapsed) {
            self.enter(Phase::Disable { streamed: true }, st.cycle);
            self.wind_down(st, Goal::Disabled, true, feedback, commands);
            return;
        }
        let point = ramp.at(elapsed);
        let (at_tau, _) = self.trajectory.path_state(point.tau);
        let t = self.stream_time();
        self.set_command(&point.compose(&at_tau), t);
        self.write_motion(commands);
        self.record(t, feedback);
        self.check_motion(st, feedback);
    }

    /// Quick stop or disable: every mapped drive steps toward `goal`, holding the last
    /// target sent to it; ends the execution when all are there or one timed out. A drive that
    /// stays in Quick stop active (quick stop option codes 5 to 8) is disabled once it
    /// has stood still for [`STANDSTILL_CYCLES`].
    fn wind_down(
        &mut self,
        st: &CycleStatus,
        goal: Goal,
        streamed: bool,
        feedback: &[DriveFeedback],
        commands: &mut [DriveCommand],
    ) {
        let mut all = true;
        for d in 0..self.drives.len() {
            let Some(j) = self.drives[d].joint else {
                continue;
            };
            if st.fresh {
                let moved = feedback[d].position.wrapping_sub(self.last_position[d]);
                self.last_position[d] = feedback[d].position;
                let still = f64::from(moved).abs() <= self.standstill_counts[j];
                self.still_cycles[d] = if still { self.still_cycles[d] + 1 } else { 0 };
            }
            let goal = if goal == Goal::QuickStopped && self.still_cycles[d] >= STANDSTILL_CYCLES {
                Goal::Disabled
            } else {
                goal
            };
            let (word, progress) = self.controls[d].step(
                goal,
                feedback[d].statusword,
                st.cycle,
                self.limits.timeout_cycles,
                false,
            );
            commands[d] = DriveCommand {
                controlword: word,
                target: self.held[d],
                velocity_offset: 0,
                torque_offset: 0,
            };
            match progress {
                Progress::Reached | Progress::Faulted => {}
                Progress::Moving => all = false,
                Progress::TimedOut(state) => {
                    self.stop_incomplete.get_or_insert((d, state));
                }
            }
        }
        self.qd = [0.0; MAX_DOF];
        self.tau = [f64::NAN; MAX_DOF];
        if streamed {
            self.record(self.stream_time(), feedback);
        }
        if all || self.stop_incomplete.is_some() {
            self.phase = Phase::Done;
        }
    }

    /// Counts one cycle since streaming began and records it at trajectory time `time`.
    fn record(&mut self, time: f64, feedback: &[DriveFeedback]) {
        self.streamed_cycles += 1;
        let Some(rec) = self.recording.as_mut() else {
            return;
        };
        for (j, row) in self.row.iter_mut().enumerate() {
            let jd = &self.joints[j];
            let fb = &feedback[jd.drive];
            *row = JointSample {
                commanded_position: self.q[j],
                commanded_velocity: self.qd[j],
                commanded_torque: self.tau[j],
                actual_position: jd.counts_to_position(fb.position),
                actual_velocity: fb.velocity.map_or(f64::NAN, |v| jd.counts_to_velocity(v)),
                actual_torque: fb.torque.map_or(f64::NAN, |u| jd.units_to_torque(u)),
            };
        }
        rec.push(time, &self.row);
    }

    /// Where the execution is: its phase, the trajectory time of the last command (s) and,
    /// once a stop has begun or it completed, why. Allocates nothing.
    pub fn progress(&self) -> (ExecutionPhase, f64, Option<StopReason>) {
        let phase = match self.phase {
            Phase::Check => ExecutionPhase::StartCheck,
            Phase::Enable => ExecutionPhase::Enabling,
            Phase::Stream if self.stream_time() >= self.trajectory.duration() => {
                ExecutionPhase::Settling
            }
            Phase::Stream => ExecutionPhase::Moving,
            Phase::Ramp { .. } | Phase::QuickStop { .. } => ExecutionPhase::Stopping,
            Phase::Disable { .. } => ExecutionPhase::Disabling,
            Phase::Done => ExecutionPhase::Done,
        };
        let time = self.stream_time().min(self.trajectory.duration());
        (phase, time, self.cause.map(Cause::reason))
    }

    /// The report of the ended execution, with the cycle `timing` the cyclic thread
    /// measured and the drives' last `feedback`.
    pub fn finish(self, timing: TimingSummary, feedback: &[DriveFeedback]) -> ExecReport {
        let mut cause = self.cause.unwrap_or(Cause::Completed);
        let mut detail = self.describe(cause);
        if let Some((drive, state)) = self.stop_incomplete {
            detail.push_str(&format!(
                "; {} did not finish stopping within the state timeout (still {state:?})",
                self.names[drive]
            ));
            if cause == Cause::Completed {
                cause = Cause::DriveState {
                    drive,
                    state,
                    enabling: false,
                };
            }
        }
        ExecReport {
            cycles: self.streamed_cycles,
            period_mean_ns: timing.period_mean_ns,
            period_max_ns: timing.period_max_ns,
            jitter_p99_ns: timing.jitter_p99_ns,
            jitter_max_ns: timing.jitter_max_ns,
            work_mean_ns: timing.work_mean_ns,
            work_max_ns: timing.work_max_ns,
            overruns: self.overruns.summary(),
            lost_frames: self.lost_frames.summary(),
            max_following_error: self.max_following_error,
            stop_reason: cause.reason(),
            first_fault: self.first_fault,
            detail,
            recording: self.recording,
            final_statuswords: feedback.iter().map(|f| f.statusword).collect(),
        }
    }

    fn describe(&self, cause: Cause) -> String {
        let l = &self.limits;
        match cause {
            Cause::Completed => "completed".to_string(),
            Cause::StopRequested => "stop requested".to_string(),
            Cause::DriveFault(f) => format!(
                "{} reported a fault: statusword {:#06x}, error code {}",
                self.names[f.drive],
                f.statusword,
                f.error_code
                    .map_or("unavailable (0x603F not mapped)".to_string(), |c| format!(
                        "{c:#06x}"
                    ))
            ),
            Cause::DriveState {
                drive,
                state,
                enabling: true,
            } => format!(
                "{} did not reach Operation enabled: stayed in {state:?} for more than {:.3} s",
                self.names[drive],
                l.timeout_cycles as f64 * l.period
            ),
            Cause::DriveState { drive, state, .. } => format!(
                "{} left Operation enabled without a fault: now {state:?}",
                self.names[drive]
            ),
            Cause::NotOp { drive, state } => {
                format!("{} left EtherCAT OP: AL state {state}", self.names[drive])
            }
            Cause::LinkLost => format!(
                "link lost: no frame came back for {} cycles",
                l.link_loss_cycles
            ),
            Cause::LostFrames => self.lost_frames.describe(
                "frames lost or with a wrong working counter",
                "frames were lost or had a wrong working counter",
                l.period,
            ),
            Cause::NoFeedback { enabling } => format!(
                "no fresh feedback (frames lost or with a wrong working counter) for more \
                 than {:.3} s while {}; nothing was streamed",
                l.timeout_cycles as f64 * l.period,
                if enabling {
                    "enabling the drives"
                } else {
                    "checking the start position"
                }
            ),
            Cause::FollowingError {
                joint,
                error,
                limit,
                velocity,
            } => format!(
                "joint {joint} following error: the drive lags its command by {error:.6} rad \
                 (measured against the position commanded {FEEDBACK_LAG} cycles earlier, at \
                 a commanded velocity of {velocity:.4} rad/s), beyond its limit {limit:.6} rad"
            ),
            Cause::Overrun => self.overruns.describe(
                "cycles overran their deadline",
                "cycles overran their deadline",
                l.period,
            ),
            Cause::StartMismatch {
                joint,
                actual,
                expected,
            } => format!(
                "joint {joint} is at {actual:.6} but the trajectory starts at {expected:.6} \
                 (tolerance {:.6}); nothing was streamed",
                l.start_tolerance
            ),
        }
    }
}

#[cfg(test)]
mod tests {

    use super::*;
    use tpj_fieldbus::cia402::{self, controlword};

    const PERIOD: f64 = 1e-3;

    fn trajectory() -> &'static Trajectory {
        crate::test_trajectory::short()
    }

    fn info(d: usize) -> DriveInfo {
        DriveInfo {
            name: format!("fake{d}"),
            address: 0x1000 + d as u16,
            velocity_actual: false,
            torque_actual: false,
            ..DriveInfo::of_host(d)
        }
    }

    /// A drive that obeys the controlword at once, follows the target in Operation
    /// enabled and holds otherwise; like a drive on the bus, each exchange returns the
    /// inputs from before it, so a command shows two cycles later.
    struct FakeDrive {
        state: State,
        position: i32,
        previous: u16,
        fault_at: Option<u64>,
        /// The motor does not move (a blocked axis).
        blocked: bool,
        /// `(C, N)`: at cycle C the motor is pushed N counts.
        pushed_at: Option<(u64, i32)>,
    }

    impl FakeDrive {
        fn exchange(&mut self, c: &DriveCommand, cycle: u64) -> DriveFeedback {
            let fb = DriveFeedback {
                statusword: self.state.statusword_bits(),
                position: self.position,
                velocity: None,
                torque: None,
                error_code: Some(if self.state == State::Fault {
                    0x7500
                } else {
                    0
                }),
            };
            // A drive enabled when the frame arrives takes its target in that cycle.
            if self.state == State::OperationEnabled && !self.blocked {
                self.position = c.target;
            }
            let command = cia402::Command::decode(c.controlword);
            let edge = c.controlword & controlword::FAULT_RESET != 0
                && self.previous & controlword::FAULT_RESET == 0;
            if command != cia402::Command::FaultReset || edge {
                self.state = self.state.after(command).unwrap_or(self.state);
            }
            self.previous = c.controlword;
            if self.fault_at == Some(cycle) {
                self.state = State::Fault;
            }
            if let Some((at, counts)) = self.pushed_at
                && at == cycle
            {
                self.position += counts;
            }
            fb
        }
    }

    /// Runs an execution against fake drives starting at the trajectory's start;
    /// `status` may alter each cycle's status. Returns the report and the cycles run.
    fn run(
        config: &ExecutorConfig,
        drives: Vec<FakeDrive>,
        status: impl FnMut(&mut CycleStatus),
    ) -> (ExecReport, u64) {
        let (report, cycle, _) = run_drives(config, drives, status);
        (report, cycle)
    }

    /// [`run`], also returning the drives as they ended.
    fn run_drives(
        config: &ExecutorConfig,
        mut drives: Vec<FakeDrive>,
        mut status: impl FnMut(&mut CycleStatus),
    ) -> (ExecReport, u64, Vec<FakeDrive>) {
        let t = trajectory();
        let infos: Vec<DriveInfo> = (0..6).map(info).collect();
        let mut e = Execution::new(t, config, &infos, 1 << 16).unwrap();
        let mut feedback: Vec<DriveFeedback> = drives
            .iter_mut()
            .map(|d| d.exchange(&DriveCommand::default(), 0))
            .collect();
        let mut commands = vec![DriveCommand::default(); 6];
        for cycle in 1..20_000 {
            let mut st = CycleStatus {
                cycle,
                fresh: true,
                can_send: true,
                silent_cycles: 0,
                overruns: 0,
                not_op: None,
                stop_requested: false,
            };
            status(&mut st);
            // A cycle without fresh feedback exchanged no frame: nothing goes out.
            st.can_send = st.fresh;
            if e.step(&st, &feedback, &mut commands) {
                return (e.finish(TimingSummary::default(), &feedback), cycle, drives);
            }
            if st.fresh {
                for (d, drive) in drives.iter_mut().enumerate() {
                    feedback[d] = drive.exchange(&commands[d], cycle);
                }
            }
        }
        panic!("the execution did not end");
    }

    fn drives_at_start() -> Vec<FakeDrive> {
        let mut q = [0.0; 6];
        trajectory().sample(0.0, Some(&mut q), None, None, None);
        q.iter()
            .map(|&q| FakeDrive {
                state: State::SwitchOnDisabled,
                position: JointDrive::default().position_to_counts(q),
                previous: 0,
                fault_at: None,
                blocked: false,
                pushed_at: None,
            })
            .collect()
    }

    fn config() -> ExecutorConfig {
        ExecutorConfig {
            settle_time: 0.05,
            ..ExecutorConfig::default()
        }
    }

    fn all_disabled(r: &ExecReport) -> bool {
        r.final_statuswords.iter().all(|&sw| {
            matches!(
                State::from_statusword(sw),
                State::SwitchOnDisabled | State::Fault
            )
        })
    }

    #[test]
    fn a_complete_execution_streams_every_sample_and_disables() {
        let (r, _) = run(&config(), drives_at_start(), |_| {});
        assert_eq!(r.stop_reason, StopReason::Completed, "{}", r.detail);
        let rec = r.recording.as_ref().unwrap();
        let streamed = ((trajectory().duration() + 0.05) / PERIOD).ceil() as usize;
        // Plus the cycles of disable operation and disable voltage (two cycles each: the
        // fake drive, like the bus, shows a command two cycles later).
        assert!(
            (streamed..=streamed + 5).contains(&rec.cycles),
            "{} cycles, {streamed} streamed",
            rec.cycles
        );
        assert_eq!(r.cycles as usize, rec.cycles);
        // One cycle of motion between command and feedback: a small following error.
        assert!(r.max_following_error.0 > 0.0 && r.max_following_error.0 < 0.01);
        assert!(all_disabled(&r));
        assert_eq!(
            (r.lost_frames.total, r.overruns.total, r.first_fault),
            (0, 0, None)
        );
    }

    #[test]
    fn lost_frames_stop_by_run_and_by_window_never_by_total() {
        fn lost(cycles: impl Fn(u64) -> bool) -> impl FnMut(&mut CycleStatus) {
            move |st: &mut CycleStatus| st.fresh = !cycles(st.cycle)
        }
        // 50 in a row (the default run limit) ride through; 51 stop.
        let (r, _) = run(
            &config(),
            drives_at_start(),
            lost(|c| (100..150).contains(&c)),
        );
        assert_eq!(r.stop_reason, StopReason::Completed, "{}", r.detail);
        assert_eq!((r.lost_frames.total, r.lost_frames.longest_run), (50, 50));
        let (r, _) = run(
            &config(),
            drives_at_start(),
            lost(|c| (100..151).contains(&c)),
        );
        assert_eq!(r.stop_reason, StopReason::LostFrames, "{}", r.detail);
        assert!(
            r.detail.contains(
                "51 frames lost or with a wrong working counter in a row, more than the 50"
            ),
            "{}",
            r.detail
        );
        assert!(all_disabled(&r));
        // Every third cycle: gaps of one, but 11 within 100 ms stop, 10 do not.
        let every_third =
            |n: u64| move |c: u64| c >= 100 && c < 100 + 3 * n && (c - 100).is_multiple_of(3);
        let (r, _) = run(&config(), drives_at_start(), lost(every_third(10)));
        assert_eq!(r.stop_reason, StopReason::Completed, "{}", r.detail);
        assert_eq!(r.lost_frames.worst_window, 10);
        let (r, _) = run(&config(), drives_at_start(), lost(every_third(11)));
        assert_eq!(r.stop_reason, StopReason::LostFrames, "{}", r.detail);
        assert!(
            r.detail
                .contains("frames were lost or had a wrong working counter 11 times within 100 ms"),
            "{}",
            r.detail
        );
        // One in 20 through the whole motion: more in all than any budget, at most 5 gaps
        // in a window.
        let (r, _) = run(&config(), drives_at_start(), lost(|c| c.is_multiple_of(20)));
        assert_eq!(r.stop_reason, StopReason::Completed, "{}", r.detail);
        assert!(
            r.lost_frames.total > 20 && r.lost_frames.worst_window <= 5,
            "{:?}",
            r.lost_frames
        );
    }

    #[test]
    fn overruns_stop_by_run_and_by_window() {
        // One stall that skipped k periods is a run of k: 50 (the default) ride through.
        let stall =
            |k: u32| move |st: &mut CycleStatus| st.overruns = if st.cycle == 150 { k } else { 0 };
        let (r, _) = run(&config(), drives_at_start(), stall(50));
        assert_eq!(r.stop_reason, StopReason::Completed, "{}", r.detail);
        assert_eq!((r.overruns.total, r.overruns.longest_run), (50, 50));
        let (r, _) = run(&config(), drives_at_start(), stall(51));
        assert_eq!(r.stop_reason, StopReason::Overrun, "{}", r.detail);
        assert!(
            r.detail
                .contains("51 cycles overran their deadline in a row"),
            "{}",
            r.detail
        );
        // Isolated late cycles: 10 within 100 ms ride through, 11 stop.
        let alternate = |n: u64| {
            move |st: &mut CycleStatus| {
                st.overruns = u32::from(
                    st.cycle >= 100 && st.cycle < 100 + 2 * n && st.cycle.is_multiple_of(2),
                );
            }
        };
        let (r, _) = run(&config(), drives_at_start(), alternate(10));
        assert_eq!(r.stop_reason, StopReason::Completed, "{}", r.detail);
        let (r, _) = run(&config(), drives_at_start(), alternate(11));
        assert_eq!(r.stop_reason, StopReason::Overrun, "{}", r.detail);
        assert!(
            r.detail
                .contains("cycles overran their deadline 11 times within 100 ms"),
            "{}",
            r.detail
        );
    }

    #[test]
    fn a_silent_link_ends_the_execution_at_once() {
        let (r, cycle) = run(&config(), drives_at_start(), |st| {
            if st.cycle >= 200 {
                st.fresh = false;
                st.silent_cycles = (st.cycle - 199) as u32;
            }
        });
        assert_eq!(r.stop_reason, StopReason::LinkLost, "{}", r.detail);
        assert_eq!(cycle, 199 + 20);
    }

    #[test]
    fn a_stop_ramps_down_on_the_path_within_the_ramp_time() {
        let config = config();
        let stop_at = 150;
        let (r, cycle) = run(&config, drives_at_start(), |st| {
            st.stop_requested = st.cycle >= stop_at
        });
        assert_eq!(r.stop_reason, StopReason::StopRequested, "{}", r.detail);
        assert!(all_disabled(&r));
        // Ramp (200 cycles) and the disable transitions, nothing more.
        assert!(cycle < stop_at + 200 + 5, "ended at cycle {cycle}");
        let rec = r.recording.as_ref().unwrap();
        // Velocity continuous and decreasing to rest; joint positions on the path.
        let mut max_dv = 0.0f64;
        for c in 1..rec.cycles {
            for j in 0..6 {
                let (a, b) = (rec.sample(c - 1, j).unwrap(), rec.sample(c, j).unwrap());
                max_dv = max_dv.max((b.commanded_velocity - a.commanded_velocity).abs());
            }
        }
        assert!(max_dv < 0.2, "velocity step {max_dv} rad/s per cycle");
        let end = rec.cycles - 1;
        assert!((0..6).all(|j| rec.sample(end, j).unwrap().commanded_velocity == 0.0));
        // The ramp ends where the trajectory is T_r/2 after the stop's time.
        let started = rec.time[0];
        let tau = (stop_at as f64 - 4.0) * PERIOD - started + config.stop_ramp_time / 2.0;
        let mut q = [0.0; 6];
        trajectory().sample(tau, Some(&mut q), None, None, None);
        let last = rec.sample(end, 0).unwrap().commanded_position;
        assert!((last - q[0]).abs() < 0.02, "{last} vs {}", q[0]);
    }

    #[test]
    fn a_fault_quick_stops_the_others_and_names_the_drive() {
        let mut drives = drives_at_start();
        drives[2].fault_at = Some(120);
        let (r, _) = run(&config(), drives, |_| {});
        assert_eq!(r.stop_reason, StopReason::DriveFault, "{}", r.detail);
        let f = r.first_fault.unwrap();
        assert_eq!((f.drive, f.error_code), (2, Some(0x7500)));
        assert!(r.detail.contains("drive 2 (fake2"), "{}", r.detail);
        assert!(all_disabled(&r));
    }

    #[test]
    fn a_blocked_axis_is_a_following_error_then_a_ramp() {
        let mut drives = drives_at_start();
        drives[2].blocked = true;
        let (r, _) = run(&config(), drives, |_| {});
        assert_eq!(r.stop_reason, StopReason::FollowingError, "{}", r.detail);
        assert!(r.detail.contains("joint 2"), "{}", r.detail);
        assert_eq!(r.max_following_error.1, 2);
        assert!(r.max_following_error.0 > 0.05);
        assert!(all_disabled(&r));
    }

    #[test]
    fn a_drive_leaving_op_quick_stops_the_others() {
        let (r, _) = run(&config(), drives_at_start(), |st| {
            if st.cycle >= 100 {
                st.not_op = Some((4, SubDeviceState::SafeOp));
            }
        });
        assert_eq!(r.stop_reason, StopReason::DriveState, "{}", r.detail);
        assert!(
            r.detail.contains("drive 4") && r.detail.contains("OP"),
            "{}",
            r.detail
        );
        assert!(all_disabled(&r));
    }

    #[test]
    fn a_start_mismatch_names_the_joint_and_enables_nothing() {
        let mut drives = drives_at_start();
        drives[1].position += 100_000;
        let (r, cycle) = run(&config(), drives, |_| {});
        assert_eq!(r.stop_reason, StopReason::StartMismatch, "{}", r.detail);
        assert!(r.detail.contains("joint 1"), "{}", r.detail);
        assert_eq!((r.cycles, cycle), (0, 1));
    }

    #[test]
    fn a_drive_leaving_op_is_seen_in_frames_that_are_not_fresh() {
        // A SubDevice in SAFE-OP no longer counts its outputs: no frame is fresh again.
        let (r, cycle) = run(&config(), drives_at_start(), |st| {
            if st.cycle >= 100 {
                st.fresh = false;
                st.not_op = Some((4, SubDeviceState::SafeOp));
            }
        });
        assert_eq!(r.stop_reason, StopReason::DriveState, "{}", r.detail);
        assert!(
            r.detail.contains("drive 4") && r.detail.contains("OP"),
            "{}",
            r.detail
        );
        // The quick stop of the others, bounded by the state timeout (1 s).
        assert!(cycle < 100 + 1000 + 10, "ended at cycle {cycle}");
    }

    #[test]
    fn enabling_without_fresh_feedback_ends_within_the_state_timeout() {
        let config = ExecutorConfig {
            lost_frame_budget: u32::MAX,
            lost_frame_run: u32::MAX,
            ..config()
        };
        // Fresh feedback on the first cycle only: Check passes, Enable sees nothing.
        let (r, cycle) = run(&config, drives_at_start(), |st| st.fresh = st.cycle == 1);
        assert_eq!(r.stop_reason, StopReason::LostFrames, "{}", r.detail);
        assert!(r.detail.contains("while enabling"), "{}", r.detail);
        assert_eq!(r.cycles, 0);
        // Enable's timeout, then Disable's (stale feedback never shows it done).
        assert!(cycle <= 2 + 2 * 1002, "ended at cycle {cycle}");
        // Fresh once while enabling: the drive is known to stay in Switch-on disabled.
        let (r, _) = run(&config, drives_at_start(), |st| st.fresh = st.cycle <= 2);
        assert_eq!(r.stop_reason, StopReason::DriveState, "{}", r.detail);
        assert!(
            r.detail.contains("drive 0") && r.detail.contains("SwitchOnDisabled"),
            "{}",
            r.detail
        );
        // Nothing fresh at all: Check ends by itself.
        let (r, cycle) = run(&config, drives_at_start(), |st| st.fresh = false);
        assert_eq!(r.stop_reason, StopReason::LostFrames, "{}", r.detail);
        assert!(r.detail.contains("checking the start"), "{}", r.detail);
        assert_eq!(cycle, 1002);
    }

    #[test]
    fn a_drive_stuck_in_one_state_times_out_while_enabling_without_fresh_feedback() {
        let config = ExecutorConfig {
            lost_frame_budget: u32::MAX,
            fault_reset: false,
            ..config()
        };
        let mut drives = drives_at_start();
        // Drive 3 shows Fault from cycle 3 on, then no frame is fresh any more.
        drives[3].fault_at = Some(3);
        let (r, _) = run(&config, drives, |st| st.fresh = st.cycle <= 6);
        assert_eq!(r.stop_reason, StopReason::DriveFault, "{}", r.detail);
        assert!(r.detail.contains("drive 3"), "{}", r.detail);
    }

    #[test]
    fn a_stop_while_enabling_holds_every_drive_where_it_is() {
        let mut drives = drives_at_start();
        // Drive 5 needs a fault reset, so the others are enabled first and wait for it.
        drives[5].state = State::Fault;
        let before: Vec<i32> = drives.iter().map(|d| d.position).collect();
        // Joint zero is elsewhere (a stop must not command it).
        assert!(before.iter().any(|&p| p != 0), "{before:?}");
        let (r, _, drives) = run_drives(&config(), drives, |st| st.stop_requested = st.cycle >= 9);
        assert_eq!(r.stop_reason, StopReason::StopRequested, "{}", r.detail);
        assert_eq!(r.cycles, 0);
        assert!(all_disabled(&r));
        let after: Vec<i32> = drives.iter().map(|d| d.position).collect();
        assert_eq!(after, before);
    }

    #[test]
    fn motion_while_enabling_is_checked_again_before_streaming() {
        let mut drives = drives_at_start();
        drives[1].pushed_at = Some((3, 100_000));
        let (r, _) = run(&config(), drives, |_| {});
        assert_eq!(r.stop_reason, StopReason::StartMismatch, "{}", r.detail);
        assert!(r.detail.contains("joint 1"), "{}", r.detail);
        assert_eq!(r.cycles, 0);
        assert!(all_disabled(&r));
    }
}
