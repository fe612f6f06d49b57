//! Bring your own master: tpj's execution stepped by a host's own real-time cycle, with
//! the host's own bus and process image. The same [`Execution`] state machine that
//! [`crate::Executor`] runs on tpj's bus (start check and blend, CiA-402 enabling, CSP
//! set-points, following error and fault handling, stop ramps), fed by the host's
//! feedback and writing the host's commands, in drive units (counts, counts/s, per
//! mille of rated torque) converted with the configuration's [`crate::JointDrive`]s.
//!
//! [`Cycle::step`] allocates nothing, takes no lock and makes no system call; the report
//! ([`Cycle::report`], which allocates) is for after the end. [`CycleStop`] asks a
//! running execution to stop from any thread.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use tpj_core::Trajectory;

use crate::config::ExecutorConfig;
use crate::drive::DriveInfo;
use crate::error::{Error, Result};
use crate::execution::{CycleStatus, DriveCommand, DriveFeedback, Execution, ExecutionPhase};
use crate::report::ExecReport;
use crate::stop_reason::StopReason;
use crate::timing::TimingSummary;

/// Where an execution stepped by the host is after one step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CycleState {
    pub phase: ExecutionPhase,
    /// Trajectory time of the command just written, s (0 before streaming).
    pub time: f64,
    /// Why it stops or stopped (`None` while nothing stops it; `Completed` at the end of
    /// a completed execution).
    pub stop_reason: Option<StopReason>,
}

/// Asks the execution of a [`Cycle`] to stop (a ramp along the path, then disable);
/// cloneable, callable from any thread.
#[derive(Debug, Clone)]
pub struct CycleStop(Arc<AtomicBool>);

impl CycleStop {
    pub fn request(&self) {
        self.0.store(true, Ordering::Release);
    }
}

/// One execution of a trajectory on the host's drives.
pub struct Cycle {
    execution: Option<Execution>,
    /// The feedback of the last step, kept for the report.
    feedback: Vec<DriveFeedback>,
    stop: Arc<AtomicBool>,
    cycle: u64,
    silent_cycles: u32,
    done: bool,
}

impl Cycle {
    /// An execution of `trajectory` on `drives` CiA-402 drives in the host's bus order,
    /// with `config`'s joint map, limits and timeouts (its real-time and bus settings are
    /// the host's business and ignored). The host is assumed to map the velocity and
    /// torque offsets; it reports per step which inputs it has. Errors as
    /// [`crate::Executor::execute`]'s set-up: the configuration, the joint map against
    /// `drives`.
    pub fn new(trajectory: &Trajectory, config: &ExecutorConfig, drives: usize) -> Result<Cycle> {
        if drives == 0 {
            return Err(Error::invalid(
                "drives",
                "is 0; a cycle steps at least one drive",
            ));
        }
        let infos: Vec<DriveInfo> = (0..drives).map(DriveInfo::of_host).collect();
        Ok(Cycle {
            execution: Some(Execution::new(trajectory, config, &infos, 0)?),
            feedback: vec![DriveFeedback::default(); drives],
            stop: Arc::new(AtomicBool::new(false)),
            cycle: 0,
            silent_cycles: 0,
            done: false,
        })
    }

    /// Number of drives the cycle steps.
    pub fn drives(&self) -> usize {
        self.feedback.len()
    }

    /// A handle that asks this execution to stop.
    pub fn stop_handle(&self) -> CycleStop {
        CycleStop(self.stop.clone())
    }

    /// One servo cycle: `fresh` says whether `feedback` (one entry per drive) came in
    /// this cycle with the expected working counter, `overruns` how many deadlines the
    /// host missed since the last step; `commands` (one per drive) receives what to send.
    /// After the end the commands hold the drives disabled where they are.
    ///
    /// # Panics
    /// When `feedback` or `commands` do not have one entry per drive (the C face checks
    /// the lengths it is given).
    pub fn step(
        &mut self,
        fresh: bool,
        overruns: u32,
        feedback: &[DriveFeedback],
        commands: &mut [DriveCommand],
    ) -> CycleState {
        let n = self.feedback.len();
        assert!(
            feedback.len() == n && commands.len() == n,
            "one feedback and one command per drive"
        );
        if fresh {
            self.feedback.copy_from_slice(feedback);
            self.silent_cycles = 0;
        } else {
            self.silent_cycles = self.silent_cycles.saturating_add(1);
        }
        self.cycle += 1;
        let status = CycleStatus {
            cycle: self.cycle,
            fresh,
            silent_cycles: self.silent_cycles,
            can_send: true,
            overruns,
            not_op: None,
            stop_requested: self.stop.load(Ordering::Acquire),
        };
        let execution = self.execution.as_mut().expect("kept until the report");
        if !self.done {
            self.done = execution.step(&status, &self.feedback, commands);
        } else {
            for (c, fb) in commands.iter_mut().zip(&self.feedback) {
                *c = DriveCommand::idle(fb);
            }
        }
        let (phase, time, stop_reason) = execution.progress();
        CycleState {
            phase: if self.done {
                ExecutionPhase::Done
            } else {
                phase
            },
            time,
            stop_reason: stop_reason.or(self.done.then_some(StopReason::Completed)),
        }
    }

    /// The report of the ended execution (cycles, following error, faults, why it
    /// stopped; no timing, which is the host's), once [`CycleState::phase`] is `Done`;
    /// `None` before, and after the report was taken.
    pub fn report(&mut self) -> Option<ExecReport> {
        if !self.done {
            return None;
        }
        let execution = self.execution.take()?;
        Some(execution.finish(TimingSummary::default(), &self.feedback))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_trajectory;
    use tpj_fieldbus::cia402::{Command, State};

    /// A host's drive: obeys the controlword at once, follows the target when enabled.
    #[derive(Clone, Copy)]
    struct Drive {
        state: State,
        position: i32,
    }

    impl Drive {
        fn feedback(&self) -> DriveFeedback {
            DriveFeedback {
                statusword: self.state.statusword_bits(),
                position: self.position,
                velocity: None,
                torque: None,
                error_code: Some(0),
            }
        }

        fn apply(&mut self, c: &DriveCommand) {
            if self.state == State::OperationEnabled {
                self.position = c.target;
            }
            self.state = self
                .state
                .after(Command::decode(c.controlword))
                .unwrap_or(self.state);
        }
    }

    fn at_start(config: &ExecutorConfig) -> Vec<Drive> {
        let t = test_trajectory::short();
        let mut q = vec![0.0; t.dof()];
        t.sample(0.0, Some(&mut q), None, None, None);
        config
            .joint_map(t.dof())
            .iter()
            .zip(&q)
            .map(|(j, &q)| Drive {
                state: State::SwitchOnDisabled,
                position: j.position_to_counts(q),
            })
            .collect()
    }

    /// What a step must overwrite: no drive is ever sent this.
    const UNWRITTEN: DriveCommand = DriveCommand {
        controlword: 0xFFFF,
        target: i32::MIN,
        velocity_offset: i32::MIN,
        torque_offset: i16::MIN,
    };

    /// What [`run`] saw: per step the cycle's state and the drives' states after they
    /// took the step's commands, and the report.
    struct Run {
        states: Vec<CycleState>,
        drive_states: Vec<Vec<State>>,
        report: ExecReport,
    }

    /// Steps until done (at most 5000 cycles); `stop_at`: request a stop then; `lost`:
    /// the cycles whose reply is lost (the drives took the frame's commands, the host
    /// has no fresh feedback). The host's command buffer holds [`UNWRITTEN`] before each
    /// step, as the C face's does, and every step must fill it.
    fn run(config: &ExecutorConfig, stop_at: Option<u64>, lost: &dyn Fn(u64) -> bool) -> Run {
        let t = test_trajectory::short();
        let mut cycle = Cycle::new(t, config, t.dof()).unwrap();
        let stop = cycle.stop_handle();
        let mut drives = at_start(config);
        let mut commands = vec![UNWRITTEN; drives.len()];
        let (mut states, mut drive_states) = (Vec::new(), Vec::new());
        let mut feedback: Vec<DriveFeedback> = drives.iter().map(Drive::feedback).collect();
        for k in 0..5000u64 {
            if Some(k) == stop_at {
                stop.request();
            }
            let fresh = !lost(k);
            if fresh {
                feedback = drives.iter().map(Drive::feedback).collect();
            }
            commands.fill(UNWRITTEN);
            let state = cycle.step(fresh, 0, &feedback, &mut commands);
            assert!(
                !commands.contains(&UNWRITTEN),
                "cycle {k} ({:?}, fresh {fresh}) left a command unwritten",
                state.phase
            );
            for (d, c) in drives.iter_mut().zip(&commands) {
                d.apply(c);
            }
            states.push(state);
            drive_states.push(drives.iter().map(|d| d.state).collect());
            if state.phase == ExecutionPhase::Done {
                break;
            }
        }
        Run {
            states,
            drive_states,
            report: cycle.report().expect("done"),
        }
    }

    fn config() -> ExecutorConfig {
        ExecutorConfig {
            settle_time: 0.05,
            ..ExecutorConfig::default()
        }
    }

    #[test]
    fn a_host_stepped_execution_enables_moves_and_completes() {
        let Run { states, report, .. } = run(&config(), None, &|_| false);
        let phases: Vec<ExecutionPhase> = states.iter().map(|s| s.phase).collect();
        // The start check passes within the first step (its feedback is fresh).
        assert_eq!(phases[0], ExecutionPhase::Enabling);
        for p in [
            ExecutionPhase::Enabling,
            ExecutionPhase::Moving,
            ExecutionPhase::Settling,
            ExecutionPhase::Disabling,
            ExecutionPhase::Done,
        ] {
            assert!(phases.contains(&p), "{p:?} missing");
        }
        let last = states.last().unwrap();
        assert_eq!(last.stop_reason, Some(StopReason::Completed));
        let duration = test_trajectory::short().duration();
        assert!(
            (last.time - duration).abs() < 1e-9,
            "{} vs {duration}",
            last.time
        );
        assert_eq!(
            report.stop_reason,
            StopReason::Completed,
            "{}",
            report.detail
        );
        // Time advances one period per step while moving.
        let moving: Vec<f64> = states
            .iter()
            .filter(|s| s.phase == ExecutionPhase::Moving)
            .map(|s| s.time)
            .collect();
        assert!(
            moving
                .windows(2)
                .all(|w| (w[1] - w[0] - 1e-3).abs() < 1e-12)
        );
    }

    #[test]
    fn a_stop_request_ends_in_the_ramp_with_the_drives_disabled() {
        let Run { states, report, .. } = run(&config(), Some(150), &|_| false);
        assert!(states.iter().any(|s| s.phase == ExecutionPhase::Stopping));
        assert_eq!(
            report.stop_reason,
            StopReason::StopRequested,
            "{}",
            report.detail
        );
        assert!(
            report
                .final_statuswords
                .iter()
                .all(|&sw| State::from_statusword(sw) == State::SwitchOnDisabled)
        );
    }

    /// The enabling sequence's states, in order: a drive that goes back along it was
    /// sent a command that undid a step.
    fn rank(state: State) -> u8 {
        match state {
            State::SwitchOnDisabled => 0,
            State::ReadyToSwitchOn => 1,
            State::SwitchedOn => 2,
            State::OperationEnabled => 3,
            other => panic!("{other:?} while enabling"),
        }
    }

    #[test]
    fn a_lost_reply_while_enabling_repeats_the_last_command() {
        // One reply in 12 lost (within the default budget of 10 per 100 cycles), at each
        // offset, so that every step of the CiA-402 sequence meets a lost reply once.
        for offset in 0..12 {
            let run = run(&config(), None, &|k| k % 12 == offset);
            let enabling = run.states.iter().take_while(|s| {
                matches!(
                    s.phase,
                    ExecutionPhase::StartCheck | ExecutionPhase::Enabling
                )
            });
            let mut reached = vec![0u8; run.drive_states[0].len()];
            for (k, (_, drives)) in enabling.zip(&run.drive_states).enumerate() {
                for (&state, r) in drives.iter().zip(&mut reached) {
                    let now = rank(state);
                    assert!(now >= *r, "offset {offset}, cycle {k}: {state:?}");
                    *r = now;
                }
            }
            assert!(reached.iter().all(|&r| r == 3), "offset {offset}");
            assert_eq!(
                run.report.stop_reason,
                StopReason::Completed,
                "offset {offset}: {}",
                run.report.detail
            );
        }
    }

    #[test]
    fn a_host_that_loses_every_frame_loses_the_link() {
        let t = test_trajectory::short();
        let config = config();
        let mut cycle = Cycle::new(t, &config, t.dof()).unwrap();
        let feedback = vec![DriveFeedback::default(); t.dof()];
        let mut commands = vec![DriveCommand::default(); t.dof()];
        let mut last = None;
        for _ in 0..100 {
            let s = cycle.step(false, 0, &feedback, &mut commands);
            last = Some(s);
            if s.phase == ExecutionPhase::Done {
                break;
            }
        }
        assert_eq!(last.unwrap().stop_reason, Some(StopReason::LinkLost));
        assert!(Cycle::new(t, &config, 0).is_err());
    }
}
