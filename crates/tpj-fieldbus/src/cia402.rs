//! The CiA-402 drive state machine (IEC 61800-7-201 Fig. 5): states as the statusword
//! shows them, and the controlword commands that move between them. The executor uses
//! it to bring drives to Operation enabled and back; the emulated servo uses it to
//! behave like one.

/// A state of the CiA-402 power drive state machine.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum State {
    NotReadyToSwitchOn,
    SwitchOnDisabled,
    ReadyToSwitchOn,
    SwitchedOn,
    OperationEnabled,
    QuickStopActive,
    FaultReactionActive,
    Fault,
    /// A statusword bit pattern that IEC 61800-7-201 Table 30 leaves undefined: the
    /// drive's state is not known (it may be enabled).
    Unknown,
}

/// Statusword bits.
pub mod statusword {
    pub const READY_TO_SWITCH_ON: u16 = 1 << 0;
    pub const SWITCHED_ON: u16 = 1 << 1;
    pub const OPERATION_ENABLED: u16 = 1 << 2;
    pub const FAULT: u16 = 1 << 3;
    pub const VOLTAGE_ENABLED: u16 = 1 << 4;
    /// Low while a quick stop is active.
    pub const QUICK_STOP: u16 = 1 << 5;
    pub const SWITCH_ON_DISABLED: u16 = 1 << 6;
    pub const WARNING: u16 = 1 << 7;
    pub const REMOTE: u16 = 1 << 9;
    pub const TARGET_REACHED: u16 = 1 << 10;
    pub const INTERNAL_LIMIT_ACTIVE: u16 = 1 << 11;
    /// In CSP: the drive follows the target position.
    pub const TARGET_FOLLOWED: u16 = 1 << 12;
    /// In CSP: following error.
    pub const FOLLOWING_ERROR: u16 = 1 << 13;
}

/// Controlword bits.
pub mod controlword {
    pub const SWITCH_ON: u16 = 1 << 0;
    pub const ENABLE_VOLTAGE: u16 = 1 << 1;
    /// Low requests a quick stop.
    pub const QUICK_STOP: u16 = 1 << 2;
    pub const ENABLE_OPERATION: u16 = 1 << 3;
    /// A rising edge resets a fault.
    pub const FAULT_RESET: u16 = 1 << 7;
    pub const HALT: u16 = 1 << 8;
}

/// Error codes (0x603F) of drive faults (the CiA 301 / IEC 61800-7-201 error code table).
pub mod error_code {
    /// Communication (e.g. the master's outputs were lost while enabled).
    pub const COMMUNICATION: u16 = 0x7500;
    /// Following error: the position fell too far behind the target.
    pub const FOLLOWING_ERROR: u16 = 0x8611;
}

/// A device-control command, as the controlword encodes it (IEC 61800-7-201 Table 6).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Command {
    /// 0bxxxx_x110: to Ready to switch on.
    Shutdown,
    /// 0bxxxx_0111: to Switched on (also "disable operation" from Operation enabled).
    SwitchOn,
    /// 0bxxxx_1111: to Operation enabled.
    EnableOperation,
    /// 0bxxxx_xx0x: to Switch on disabled.
    DisableVoltage,
    /// 0bxxxx_x01x: to Quick stop active (from Operation enabled) or Switch on disabled.
    QuickStop,
    /// Bit 7 set: from Fault to Switch on disabled on its rising edge.
    FaultReset,
}

impl Command {
    /// The controlword that issues this command (bit 7 only for `FaultReset`).
    pub fn controlword(self) -> u16 {
        use controlword::*;
        match self {
            Command::Shutdown => ENABLE_VOLTAGE | QUICK_STOP,
            Command::SwitchOn => SWITCH_ON | ENABLE_VOLTAGE | QUICK_STOP,
            Command::EnableOperation => SWITCH_ON | ENABLE_VOLTAGE | QUICK_STOP | ENABLE_OPERATION,
            Command::DisableVoltage => 0,
            Command::QuickStop => ENABLE_VOLTAGE,
            Command::FaultReset => FAULT_RESET,
        }
    }

    /// The command a controlword encodes (the drive's reading of it). Fault reset is
    /// edge-triggered: the drive compares bit 7 with the previous controlword itself.
    pub fn decode(word: u16) -> Command {
        use controlword::*;
        if word & FAULT_RESET != 0 {
            Command::FaultReset
        } else if word & ENABLE_VOLTAGE == 0 {
            Command::DisableVoltage
        } else if word & QUICK_STOP == 0 {
            Command::QuickStop
        } else if word & SWITCH_ON == 0 {
            Command::Shutdown
        } else if word & ENABLE_OPERATION == 0 {
            Command::SwitchOn
        } else {
            Command::EnableOperation
        }
    }
}

impl State {
    /// The state a statusword reports (the masks of IEC 61800-7-201 Table 30).
    pub fn from_statusword(word: u16) -> State {
        match (word & 0x004F, word & 0x006F) {
            (0x0000, _) => State::NotReadyToSwitchOn,
            (0x0040, _) => State::SwitchOnDisabled,
            (0x000F, _) => State::FaultReactionActive,
            (0x0008, _) => State::Fault,
            (_, 0x0021) => State::ReadyToSwitchOn,
            (_, 0x0023) => State::SwitchedOn,
            (_, 0x0027) => State::OperationEnabled,
            (_, 0x0007) => State::QuickStopActive,
            // Bit patterns the table leaves undefined.
            _ => State::Unknown,
        }
    }

    /// The state bits of the statusword for this state (bits 0-3, 5, 6); the caller adds
    /// voltage enabled, remote, target reached and the mode-specific bits.
    pub fn statusword_bits(self) -> u16 {
        match self {
            State::NotReadyToSwitchOn => 0x0000,
            State::SwitchOnDisabled => 0x0040,
            State::ReadyToSwitchOn => 0x0021,
            State::SwitchedOn => 0x0023,
            State::OperationEnabled => 0x0027,
            State::QuickStopActive => 0x0007,
            State::FaultReactionActive => 0x000F,
            State::Fault => 0x0008,
            // Ready to switch on without Quick stop: no state of the table.
            State::Unknown => 0x0001,
        }
    }

    /// The command that moves a drive in this state one step toward Operation enabled
    /// (`fault_reset` allows leaving Fault), or `None` when it is there or cannot get
    /// there by a command (Not ready to switch on, Fault reaction active, Fault without
    /// reset, Unknown).
    pub fn command_toward_enabled(self, fault_reset: bool) -> Option<Command> {
        match self {
            State::SwitchOnDisabled => Some(Command::Shutdown),
            State::ReadyToSwitchOn => Some(Command::SwitchOn),
            State::SwitchedOn => Some(Command::EnableOperation),
            State::QuickStopActive => Some(Command::DisableVoltage),
            State::Fault if fault_reset => Some(Command::FaultReset),
            State::OperationEnabled
            | State::NotReadyToSwitchOn
            | State::FaultReactionActive
            | State::Fault
            | State::Unknown => None,
        }
    }

    /// The state a drive in this state enters on `command` (IEC 61800-7-201 Fig. 5
    /// transitions 2-12, 15, 16); `None` when the command does not apply here.
    pub fn after(self, command: Command) -> Option<State> {
        use Command::*;
        use State::*;
        match (self, command) {
            (SwitchOnDisabled, Shutdown) => Some(ReadyToSwitchOn),
            (ReadyToSwitchOn, SwitchOn) => Some(SwitchedOn),
            (ReadyToSwitchOn | SwitchedOn | OperationEnabled, DisableVoltage) => {
                Some(SwitchOnDisabled)
            }
            (ReadyToSwitchOn | SwitchedOn, QuickStop) => Some(SwitchOnDisabled),
            (SwitchedOn | OperationEnabled, Shutdown) => Some(ReadyToSwitchOn),
            (SwitchedOn, EnableOperation) => Some(OperationEnabled),
            (OperationEnabled, SwitchOn) => Some(SwitchedOn),
            (OperationEnabled, QuickStop) => Some(QuickStopActive),
            (QuickStopActive, DisableVoltage) => Some(SwitchOnDisabled),
            (QuickStopActive, EnableOperation) => Some(OperationEnabled),
            (Fault, FaultReset) => Some(SwitchOnDisabled),
            _ => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const ALL: [State; 9] = [
        State::NotReadyToSwitchOn,
        State::SwitchOnDisabled,
        State::ReadyToSwitchOn,
        State::SwitchedOn,
        State::OperationEnabled,
        State::QuickStopActive,
        State::FaultReactionActive,
        State::Fault,
        State::Unknown,
    ];

    #[test]
    fn statusword_round_trips_with_the_other_bits_set() {
        for state in ALL {
            let extra = statusword::VOLTAGE_ENABLED | statusword::REMOTE | statusword::WARNING;
            assert_eq!(
                State::from_statusword(state.statusword_bits() | extra),
                state
            );
        }
    }

    #[test]
    fn undefined_statuswords_are_unknown() {
        // Patterns outside Table 30, e.g. Ready to switch on or Switched on without the
        // Quick stop bit, or Switched on without Ready to switch on.
        for word in [0x0001, 0x0002, 0x0006, 0x0003, 0x0041, 0x004F] {
            assert_eq!(State::from_statusword(word), State::Unknown, "{word:#06x}");
        }
        for command in [
            Command::Shutdown,
            Command::SwitchOn,
            Command::EnableOperation,
            Command::DisableVoltage,
            Command::QuickStop,
            Command::FaultReset,
        ] {
            assert_eq!(State::Unknown.after(command), None);
        }
    }

    #[test]
    fn commands_decode_from_their_controlwords() {
        use Command::*;
        for c in [
            Shutdown,
            SwitchOn,
            EnableOperation,
            DisableVoltage,
            QuickStop,
            FaultReset,
        ] {
            assert_eq!(Command::decode(c.controlword()), c);
        }
    }

    #[test]
    fn following_the_commands_reaches_operation_enabled_from_every_commandable_state() {
        for start in ALL {
            let mut state = start;
            for _ in 0..6 {
                match state.command_toward_enabled(true) {
                    Some(c) => state = state.after(c).expect("the suggested command applies"),
                    None => break,
                }
            }
            let reachable = !matches!(
                start,
                State::NotReadyToSwitchOn | State::FaultReactionActive | State::Unknown
            );
            assert_eq!(
                state == State::OperationEnabled,
                reachable,
                "from {start:?}"
            );
        }
    }
}
