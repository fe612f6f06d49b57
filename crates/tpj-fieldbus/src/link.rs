//! A [`Link`] carries the frames of an ethercrab MainDevice to a bus and back: a network
//! interface (the executor's raw link) or the in-process emulated drives. The executor
//! runs whichever it is given on a thread of its own, so neither knows the other.

use ethercrab::{PduRx, PduTx};

/// Moves frames between ethercrab's frame queue and a bus.
pub trait Link: Send {
    /// The interface's name, for messages (`eth0`, `sim:6`).
    fn name(&self) -> &str;

    /// Carries frames between `tx`/`rx` and the bus until ethercrab asks the loop to
    /// exit (`MainDevice::release_all`). Frames that arrive after the master gave up on
    /// them are ignored: the link goes on.
    fn run(&mut self, tx: PduTx<'_>, rx: PduRx<'_>);
}
