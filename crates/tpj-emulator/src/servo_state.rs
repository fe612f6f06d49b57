//! The emulated drive's device control: the CiA-402 state machine as a drive runs it,
//! once per process-data cycle, on the controlword the master sent.
//!
//! - Power-up: Not ready to switch on until the first cycle, which completes the
//!   self-test and enters Switch on disabled (no command is taken in that cycle).
//! - Commands follow [`State::after`]; Fault reset acts only on the rising edge of
//!   controlword bit 7.
//! - Operation enabled needs cyclic synchronous position mode selected: Enable operation
//!   without it leaves the drive in Switched on, and leaving CSP while enabled returns
//!   it to Switched on.
//! - A fault goes straight to Fault (the fault reaction is instantaneous, Fault reaction
//!   active is never shown) with its error code; a fault reset clears the code.
//! - Quick stop behaves as quick stop option code 6: stop, then stay in Quick stop
//!   active until Disable voltage or Enable operation.
//! - A drive that ignores commands stays in Switch on disabled whatever it receives.

use tpj_fieldbus::cia402::{Command, State, controlword, statusword};

/// State machine, last controlword and active fault of one drive.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct DeviceControl {
    state: State,
    /// The previous cycle's controlword, for the fault-reset edge.
    previous_controlword: u16,
    ignore_commands: bool,
    /// 0x603F: the active fault's error code, 0 when none.
    error_code: u16,
    /// The active fault is a following error (statusword bit 13).
    following_error: bool,
}

impl DeviceControl {
    /// A drive at power-up; `ignore_commands` makes it never leave Switch on disabled.
    pub fn new(ignore_commands: bool) -> DeviceControl {
        DeviceControl {
            state: State::NotReadyToSwitchOn,
            previous_controlword: 0,
            ignore_commands,
            error_code: 0,
            following_error: false,
        }
    }

    /// The current state.
    pub fn state(&self) -> State {
        self.state
    }

    /// The active fault's error code (0x603F), 0 when none.
    pub fn error_code(&self) -> u16 {
        self.error_code
    }

    /// One cycle on `controlword` (`None`: the master's outputs are not valid, so no
    /// command is taken); `csp` is whether modes of operation selects CSP.
    pub fn cycle(&mut self, controlword: Option<u16>, csp: bool) {
        if self.state == State::NotReadyToSwitchOn {
            self.state = State::SwitchOnDisabled;
            self.previous_controlword = controlword.unwrap_or(0);
            return;
        }
        let Some(word) = controlword else { return };
        let rising_reset = word & !self.previous_controlword & controlword::FAULT_RESET != 0;
        self.previous_controlword = word;
        if self.ignore_commands {
            return;
        }
        let command = Command::decode(word);
        if command == Command::FaultReset && !rising_reset {
            return;
        }
        match self.state.after(command) {
            Some(State::OperationEnabled) if !csp => {}
            Some(next) => {
                if self.state == State::Fault {
                    self.error_code = 0;
                    self.following_error = false;
                }
                self.state = next;
            }
            None => {}
        }
        if self.state == State::OperationEnabled && !csp {
            self.state = State::SwitchedOn;
        }
    }

    /// A fault with `error_code`: the drive enters Fault now.
    pub fn fault(&mut self, error_code: u16, following_error: bool) {
        self.state = State::Fault;
        self.error_code = error_code;
        self.following_error = following_error;
    }

    /// The statusword (0x6041): the state's bits; remote (always: the drive is
    /// controlled over the bus); voltage enabled in Ready to switch on, Switched on,
    /// Operation enabled and Quick stop active; target followed in Operation enabled in
    /// CSP; following error while that fault is active.
    pub fn statusword(&self, csp: bool) -> u16 {
        let mut word = self.state.statusword_bits() | statusword::REMOTE;
        if matches!(
            self.state,
            State::ReadyToSwitchOn
                | State::SwitchedOn
                | State::OperationEnabled
                | State::QuickStopActive
        ) {
            word |= statusword::VOLTAGE_ENABLED;
        }
        if self.state == State::OperationEnabled && csp {
            word |= statusword::TARGET_FOLLOWED;
        }
        if self.following_error {
            word |= statusword::FOLLOWING_ERROR;
        }
        word
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use tpj_fieldbus::cia402::error_code;

    fn powered(ignore_commands: bool) -> DeviceControl {
        let mut control = DeviceControl::new(ignore_commands);
        assert_eq!(control.state(), State::NotReadyToSwitchOn);
        control.cycle(Some(Command::Shutdown.controlword()), true);
        assert_eq!(
            control.state(),
            State::SwitchOnDisabled,
            "no command at power-up"
        );
        control
    }

    fn enabled() -> DeviceControl {
        let mut control = powered(false);
        for c in [
            Command::Shutdown,
            Command::SwitchOn,
            Command::EnableOperation,
        ] {
            control.cycle(Some(c.controlword()), true);
        }
        control
    }

    #[test]
    fn shutdown_switch_on_enable_operation_reaches_operation_enabled() {
        let mut control = powered(false);
        assert_eq!(control.statusword(true), 0x0240);
        let steps = [
            (Command::Shutdown, State::ReadyToSwitchOn, 0x0231),
            (Command::SwitchOn, State::SwitchedOn, 0x0233),
            (Command::EnableOperation, State::OperationEnabled, 0x1237),
            (Command::SwitchOn, State::SwitchedOn, 0x0233),
            (Command::EnableOperation, State::OperationEnabled, 0x1237),
            (Command::QuickStop, State::QuickStopActive, 0x0217),
            (Command::DisableVoltage, State::SwitchOnDisabled, 0x0240),
        ];
        for (command, state, word) in steps {
            control.cycle(Some(command.controlword()), true);
            assert_eq!(control.state(), state, "{command:?}");
            assert_eq!(control.statusword(true), word, "{command:?}");
            assert_eq!(State::from_statusword(word), state);
        }
    }

    #[test]
    fn enabling_needs_csp() {
        let mut control = powered(false);
        for c in [
            Command::Shutdown,
            Command::SwitchOn,
            Command::EnableOperation,
        ] {
            control.cycle(Some(c.controlword()), false);
        }
        assert_eq!(control.state(), State::SwitchedOn);
        let mut control = enabled();
        control.cycle(Some(Command::EnableOperation.controlword()), false);
        assert_eq!(control.state(), State::SwitchedOn, "left CSP");
    }

    #[test]
    fn fault_reset_needs_a_rising_edge_of_bit_7() {
        let mut control = enabled();
        control.fault(error_code::FOLLOWING_ERROR, true);
        assert_eq!(control.state(), State::Fault);
        assert_eq!(control.statusword(true), 0x2208);
        assert_eq!(control.error_code(), error_code::FOLLOWING_ERROR);
        let enable = Command::EnableOperation.controlword();
        let reset = enable | controlword::FAULT_RESET;
        control.cycle(Some(enable), true);
        assert_eq!(control.state(), State::Fault, "commands do not leave Fault");
        control.cycle(Some(reset), true);
        assert_eq!(control.state(), State::SwitchOnDisabled);
        assert_eq!(
            (control.error_code(), control.statusword(true)),
            (0, 0x0240)
        );
        control.fault(0x1234, false);
        control.cycle(Some(reset), true);
        assert_eq!(control.state(), State::Fault, "bit 7 held high: no edge");
        control.cycle(None, true);
        control.cycle(Some(reset), true);
        assert_eq!(
            control.state(),
            State::Fault,
            "invalid outputs are no edge either"
        );
        control.cycle(Some(enable), true);
        control.cycle(Some(reset), true);
        assert_eq!(control.state(), State::SwitchOnDisabled);
    }

    #[test]
    fn invalid_outputs_take_no_command() {
        let mut control = powered(false);
        control.cycle(None, true);
        assert_eq!(control.state(), State::SwitchOnDisabled);
    }

    #[test]
    fn a_stuck_drive_ignores_every_command() {
        let mut control = powered(true);
        for c in [
            Command::Shutdown,
            Command::SwitchOn,
            Command::EnableOperation,
            Command::FaultReset,
            Command::Shutdown,
        ] {
            control.cycle(Some(c.controlword()), true);
            assert_eq!(control.state(), State::SwitchOnDisabled);
        }
    }
}
