//! Runs an [`EmulatedBus`] as the network of an ethercrab `MainDevice` in the calling
//! thread: every frame ethercrab sends goes around the emulated ring and, unless lost,
//! back into ethercrab's receive path. No allocation per frame.
//!
//! [`SimLink`] is the same as a [`Link`] an executor can be opened on: `sim:N...` names
//! the bus ([`SimSpec::parse`]). Or directly:
//! `std::thread::spawn(move || in_process::run(&mut bus, tx, rx))` with the `PduTx`/`PduRx`
//! of a `'static` `PduStorage`; the thread ends when the `MainDevice` is released with
//! `release_all`.

use std::sync::Arc;
use std::task::{Wake, Waker};
use std::thread::{self, Thread};
use std::time::Duration;

use ethercrab::{PduRx, PduTx};

use tpj_fieldbus::Link;

use super::bus::EmulatedBus;
use super::faults::{SimSpec, SpecError};

/// Longest idle wait between checks for frames, in case a wake-up is missed.
const IDLE_PARK: Duration = Duration::from_millis(1);
/// Initial frame buffer: a full Ethernet frame without FCS.
const FRAME_BUFFER: usize = 1514;

/// Wakes the link's thread when ethercrab has a frame to send.
struct Unpark(Thread);

impl Wake for Unpark {
    fn wake(self: Arc<Self>) {
        self.0.unpark();
    }

    fn wake_by_ref(self: &Arc<Self>) {
        self.0.unpark();
    }
}

/// Carries frames between ethercrab and `bus` until ethercrab asks the TX/RX loop to
/// exit (`MainDevice::release_all`); returns the handles, released for reuse.
///
/// A late reply ([`BusFaults::late_reply`](super::BusFaults::late_reply)) stalls this
/// thread for its delay, and the frames queued meanwhile wait behind it, as they would
/// behind a descheduled link thread. Frames the master receives after it gave up
/// waiting for them (ethercrab refuses them: they match no frame in flight) are
/// ignored, as a NIC's late frames would be: the link goes on.
pub fn run<'sto>(
    bus: &mut EmulatedBus,
    mut tx: PduTx<'sto>,
    mut rx: PduRx<'sto>,
) -> (PduTx<'sto>, PduRx<'sto>) {
    let waker = Waker::from(Arc::new(Unpark(thread::current())));
    let mut buffer = vec![0u8; FRAME_BUFFER];
    loop {
        tx.replace_waker(&waker);
        if tx.should_exit() {
            return (tx.release(), rx.release());
        }
        let mut idle = true;
        while let Some(frame) = tx.next_sendable_frame() {
            idle = false;
            if buffer.len() < frame.len() {
                buffer.resize(frame.len(), 0);
            }
            let sent = frame.send_blocking(|data| {
                buffer[..data.len()].copy_from_slice(data);
                Ok(data.len())
            });
            let Ok(len) = sent else {
                continue;
            };
            if bus.process(&mut buffer[..len]) {
                // A reply to a frame given up on is refused: not an error of the link.
                let _ = rx.receive_frame(&buffer[..len]);
            }
        }
        if idle {
            thread::park_timeout(IDLE_PARK);
        }
    }
}

/// The emulated bus a `sim:` interface name describes, as a [`Link`].
pub struct SimLink {
    name: String,
    bus: EmulatedBus,
}

impl SimLink {
    /// The bus `sim:N...` describes (syntax: [`SimSpec::parse`]).
    ///
    /// # Errors
    /// [`SpecError`] quoting the malformed part of `name`.
    pub fn parse(name: &str) -> Result<SimLink, SpecError> {
        let spec = SimSpec::parse(name)?;
        Ok(SimLink {
            name: name.to_string(),
            bus: EmulatedBus::from_spec(&spec),
        })
    }
}

impl Link for SimLink {
    fn name(&self) -> &str {
        &self.name
    }

    fn run(&mut self, tx: PduTx<'_>, rx: PduRx<'_>) {
        run(&mut self.bus, tx, rx);
    }
}
