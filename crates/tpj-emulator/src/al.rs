//! The application-layer state machine of an ESC (ETG.1000.6 §6.4): which AL control
//! writes (register 0x0120: requested state in bits 0..3, error acknowledge in bit 4) lead
//! to which state changes, before the device application is asked.

use super::application::{AlState, al_status_code};

/// AL status code 0x0012: unknown requested state.
pub const UNKNOWN_REQUESTED_STATE: u16 = 0x0012;
/// AL status code 0x0013: bootstrap not supported.
pub const BOOTSTRAP_NOT_SUPPORTED: u16 = 0x0013;
/// AL status code 0x0016: invalid mailbox configuration (PRE-OP).
pub const INVALID_MAILBOX_CONFIGURATION: u16 = 0x0016;
/// AL status code 0x001B: sync manager watchdog (the process data stopped coming).
pub const SM_WATCHDOG: u16 = 0x001B;

/// AL control bit 4: the master acknowledges the error indication.
const ERROR_ACKNOWLEDGE: u16 = 0x0010;

/// The AL state with register code `code` (AL status/control bits 0..3).
pub fn state_from_code(code: u8) -> Option<AlState> {
    Some(match code {
        1 => AlState::Init,
        2 => AlState::PreOp,
        3 => AlState::Bootstrap,
        4 => AlState::SafeOp,
        8 => AlState::Op,
        _ => return None,
    })
}

/// What an AL control write asks of the ESC.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Decision {
    /// Nothing happens: the error indication is set and was not acknowledged.
    Ignore,
    /// Stay in the current state (clearing an acknowledged error).
    Stay,
    /// The transition is allowed by the state machine; the ESC and the application may
    /// still refuse it.
    Change(AlState),
    /// Refused with this AL status code; the state stays.
    Refuse(u16),
}

/// The decision for AL control value `control` in state `current`; `error` is the AL
/// status error indication. An acknowledged error is cleared whatever the decision.
pub fn decide(current: AlState, error: bool, control: u16) -> Decision {
    let acknowledged = control & ERROR_ACKNOWLEDGE != 0;
    if error && !acknowledged {
        return Decision::Ignore;
    }
    let Some(requested) = state_from_code((control & 0x0F) as u8) else {
        return Decision::Refuse(UNKNOWN_REQUESTED_STATE);
    };
    use AlState::*;
    match (current, requested) {
        (from, to) if from == to => Decision::Stay,
        (_, Init) | (SafeOp | Op, PreOp) | (Op, SafeOp) | (PreOp, SafeOp) | (SafeOp, Op) => {
            Decision::Change(requested)
        }
        (Init, PreOp) => Decision::Change(PreOp),
        (Init, Bootstrap) => Decision::Refuse(BOOTSTRAP_NOT_SUPPORTED),
        _ => Decision::Refuse(al_status_code::INVALID_STATE_CHANGE),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use AlState::*;

    #[test]
    fn transitions() {
        assert_eq!(decide(Init, false, 0x02), Decision::Change(PreOp));
        assert_eq!(decide(PreOp, false, 0x04), Decision::Change(SafeOp));
        assert_eq!(decide(SafeOp, false, 0x08), Decision::Change(Op));
        assert_eq!(decide(Op, false, 0x01), Decision::Change(Init));
        assert_eq!(decide(Op, false, 0x02), Decision::Change(PreOp));
        assert_eq!(decide(Op, false, 0x04), Decision::Change(SafeOp));
        assert_eq!(decide(PreOp, false, 0x02), Decision::Stay);
        assert_eq!(decide(Init, false, 0x04), Decision::Refuse(0x0011));
        assert_eq!(decide(Init, false, 0x08), Decision::Refuse(0x0011));
        assert_eq!(decide(PreOp, false, 0x08), Decision::Refuse(0x0011));
        assert_eq!(decide(Init, false, 0x03), Decision::Refuse(0x0013));
        assert_eq!(decide(PreOp, false, 0x03), Decision::Refuse(0x0011));
        assert_eq!(decide(Init, false, 0x05), Decision::Refuse(0x0012));
        assert_eq!(decide(Init, false, 0x00), Decision::Refuse(0x0012));
    }

    #[test]
    fn error_needs_acknowledge() {
        assert_eq!(decide(PreOp, true, 0x04), Decision::Ignore);
        assert_eq!(decide(PreOp, true, 0x01), Decision::Ignore);
        assert_eq!(decide(PreOp, true, 0x14), Decision::Change(SafeOp));
        assert_eq!(decide(PreOp, true, 0x12), Decision::Stay);
        assert_eq!(decide(Op, true, 0x11), Decision::Change(Init));
    }
}
