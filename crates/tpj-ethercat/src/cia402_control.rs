//! Driving one CiA-402 drive through its state machine, one controlword per cycle:
//! toward Operation enabled (Switch-on disabled → Ready to switch on → Switched on →
//! Operation enabled, with an optional fault reset), and back down (disable operation,
//! then disable voltage, or a quick stop). Each transition must complete within the state
//! timeout, counted in cycles from the last state change. A drive whose statusword is
//! [`State::Unknown`] is never taken as enabled nor as stopped: it is commanded as if it
//! might be enabled until it shows a known state or times out.

use tpj_fieldbus::cia402::{Command, State, controlword, statusword};

/// Where a drive is heading.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Goal {
    /// Operation enabled.
    Enabled,
    /// Out of Operation enabled through Disable operation, then Disable voltage: ends in
    /// Switch-on disabled (or Fault).
    Disabled,
    /// Quick stop (the drive's own deceleration), then Disable voltage.
    QuickStopped,
}

/// What one step decided.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Progress {
    /// Still on the way; keep stepping.
    Moving,
    /// The goal is reached.
    Reached,
    /// The drive stayed in `State` for longer than the timeout.
    TimedOut(State),
    /// The drive is in Fault and may not (or could not) be reset.
    Faulted,
}

/// The controller of one drive: remembers the last state, since when, and the previous
/// controlword (a fault reset needs a rising edge of bit 7).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct DriveControl {
    state: Option<State>,
    since_cycle: u64,
    last_controlword: u16,
}

impl Default for DriveControl {
    fn default() -> Self {
        DriveControl::new()
    }
}

impl DriveControl {
    /// A controller that has seen nothing yet.
    pub const fn new() -> DriveControl {
        DriveControl {
            state: None,
            since_cycle: 0,
            last_controlword: 0,
        }
    }

    /// Restarts the timeout at `cycle` (a new goal).
    pub fn restart(&mut self, cycle: u64) {
        self.state = None;
        self.since_cycle = cycle;
    }

    /// The state of the last step (`None` before the first since [`DriveControl::restart`])
    /// and the cycles from the step that saw it change (or from the restart) to `cycle`.
    pub fn dwell(&self, cycle: u64) -> (Option<State>, u64) {
        (self.state, cycle.saturating_sub(self.since_cycle))
    }

    /// The controlword of the last step (0 before the first): what a cycle without fresh
    /// feedback sends again.
    pub fn last_controlword(&self) -> u16 {
        self.last_controlword
    }

    /// One cycle toward `goal` given the drive's `statusword`; returns the controlword to
    /// send and the progress. `timeout_cycles` bounds each state's dwell; `fault_reset`
    /// allows leaving Fault on the way to Operation enabled.
    pub fn step(
        &mut self,
        goal: Goal,
        statusword: u16,
        cycle: u64,
        timeout_cycles: u64,
        fault_reset: bool,
    ) -> (u16, Progress) {
        let state = State::from_statusword(statusword);
        if self.state != Some(state) {
            self.state = Some(state);
            self.since_cycle = cycle;
        }
        let timed_out = cycle.saturating_sub(self.since_cycle) > timeout_cycles;
        let (word, progress) = match goal {
            Goal::Enabled => self.toward_enabled(state, fault_reset),
            Goal::Disabled => Self::toward_disabled(state),
            Goal::QuickStopped => Self::toward_quick_stopped(state, statusword),
        };
        self.last_controlword = word;
        match progress {
            Progress::Moving if timed_out => (word, Progress::TimedOut(state)),
            other => (word, other),
        }
    }

    fn toward_enabled(&self, state: State, fault_reset: bool) -> (u16, Progress) {
        match state {
            State::OperationEnabled => (Command::EnableOperation.controlword(), Progress::Reached),
            State::Fault if !fault_reset => (0, Progress::Faulted),
            _ => match state.command_toward_enabled(fault_reset) {
                // Alternate 0 and bit 7 so the drive sees a rising edge.
                Some(Command::FaultReset)
                    if self.last_controlword & controlword::FAULT_RESET != 0 =>
                {
                    (0, Progress::Moving)
                }
                Some(command) => (command.controlword(), Progress::Moving),
                // Not ready to switch on / fault reaction active: the drive moves on by
                // itself (or times out).
                None => (0, Progress::Moving),
            },
        }
    }

    fn toward_disabled(state: State) -> (u16, Progress) {
        match state {
            // Disable operation first, so the drive stops at its target and holds.
            State::OperationEnabled => (Command::SwitchOn.controlword(), Progress::Moving),
            State::SwitchOnDisabled | State::NotReadyToSwitchOn | State::Fault => {
                (Command::DisableVoltage.controlword(), Progress::Reached)
            }
            // Unknown and the others: disable voltage until a known state shows.
            _ => (Command::DisableVoltage.controlword(), Progress::Moving),
        }
    }

    fn toward_quick_stopped(state: State, word: u16) -> (u16, Progress) {
        match state {
            // In Quick stop active, "target reached" says the drive has come to rest; a
            // drive whose quick stop option code keeps it there is then disabled.
            State::QuickStopActive if word & statusword::TARGET_REACHED != 0 => {
                (Command::DisableVoltage.controlword(), Progress::Moving)
            }
            // Unknown may be Operation enabled: a quick stop stops it there and disables
            // it anywhere else.
            State::OperationEnabled
            | State::QuickStopActive
            | State::FaultReactionActive
            | State::Unknown => (Command::QuickStop.controlword(), Progress::Moving),
            State::SwitchOnDisabled | State::NotReadyToSwitchOn | State::Fault => {
                (Command::DisableVoltage.controlword(), Progress::Reached)
            }
            _ => (Command::DisableVoltage.controlword(), Progress::Moving),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A drive that obeys the controlword in one cycle (the state machine of cia402.rs).
    fn obey(state: State, word: u16, previous: u16) -> State {
        let command = Command::decode(word);
        if command == Command::FaultReset && previous & controlword::FAULT_RESET != 0 {
            return state;
        }
        state.after(command).unwrap_or(state)
    }

    fn run(start: State, goal: Goal, fault_reset: bool) -> (State, Progress, u64) {
        let mut c = DriveControl::new();
        let mut state = start;
        let mut previous = 0;
        for cycle in 0..50 {
            let sw = state.statusword_bits() | statusword::TARGET_REACHED;
            let (word, p) = c.step(goal, sw, cycle, 10, fault_reset);
            if p != Progress::Moving {
                return (state, p, cycle);
            }
            state = obey(state, word, previous);
            previous = word;
        }
        (state, Progress::Moving, 50)
    }

    #[test]
    fn enabling_walks_the_state_machine() {
        let (state, p, cycles) = run(State::SwitchOnDisabled, Goal::Enabled, false);
        assert_eq!((state, p), (State::OperationEnabled, Progress::Reached));
        assert_eq!(cycles, 3);
    }

    #[test]
    fn a_fault_is_reset_only_when_allowed() {
        let (state, p, _) = run(State::Fault, Goal::Enabled, true);
        assert_eq!((state, p), (State::OperationEnabled, Progress::Reached));
        assert_eq!(run(State::Fault, Goal::Enabled, false).1, Progress::Faulted);
    }

    #[test]
    fn a_stuck_drive_times_out_naming_its_state() {
        let mut c = DriveControl::new();
        let sw = State::SwitchOnDisabled.statusword_bits();
        for cycle in 0..=10 {
            assert_eq!(
                c.step(Goal::Enabled, sw, cycle, 10, true).1,
                Progress::Moving
            );
        }
        assert_eq!(
            c.step(Goal::Enabled, sw, 11, 10, true).1,
            Progress::TimedOut(State::SwitchOnDisabled)
        );
    }

    #[test]
    fn dwell_counts_from_the_last_state_change() {
        let mut c = DriveControl::new();
        c.restart(5);
        assert_eq!(c.dwell(9), (None, 4));
        let sw = State::SwitchOnDisabled.statusword_bits();
        c.step(Goal::Enabled, sw, 10, 10, false);
        c.step(Goal::Enabled, sw, 12, 10, false);
        assert_eq!(c.dwell(20), (Some(State::SwitchOnDisabled), 10));
    }

    #[test]
    fn an_unknown_statusword_is_never_reached_and_times_out() {
        let sw = State::Unknown.statusword_bits();
        for goal in [Goal::Enabled, Goal::Disabled, Goal::QuickStopped] {
            let mut c = DriveControl::new();
            for cycle in 0..=10 {
                assert_eq!(c.step(goal, sw, cycle, 10, true).1, Progress::Moving);
            }
            assert_eq!(
                c.step(goal, sw, 11, 10, true).1,
                Progress::TimedOut(State::Unknown),
                "{goal:?}"
            );
        }
    }

    #[test]
    fn disabling_and_quick_stopping_end_switch_on_disabled() {
        let (state, p, _) = run(State::OperationEnabled, Goal::Disabled, false);
        assert_eq!((state, p), (State::SwitchOnDisabled, Progress::Reached));
        let (state, p, _) = run(State::OperationEnabled, Goal::QuickStopped, false);
        assert_eq!((state, p), (State::SwitchOnDisabled, Progress::Reached));
    }
}
