//! The link on a network interface: one thread moves frames between ethercrab's frame
//! queue and a [`PacketSocket`], waiting with `poll(2)` on the socket and on an
//! `eventfd` that ethercrab's TX waker signals when it queues a frame.
//!
//! Each round: register the waker, end if the MainDevice was released, send every
//! queued frame, hand every frame waiting on the socket to ethercrab, then wait for the
//! socket or the eventfd. A received frame that ethercrab refuses — typically the late
//! reply to a frame the cyclic loop already gave up on, which no longer matches a frame
//! in flight — is counted and ignored, so one late reply never ends the link; so is a
//! failed send (the frame stays queued and is sent again after [`RETRY_MS`]). The counts
//! are reported on stderr when the link ends.
//!
//! No allocation per frame or per wake-up: the receive buffer is allocated at open, the
//! waker once per run (an `Arc` whose wake-ups write the eventfd; registering it again
//! only clones the `Arc`), and the poll entries live on the stack.

use std::io;
use std::os::fd::{AsRawFd, FromRawFd, OwnedFd, RawFd};
use std::sync::Arc;
use std::task::{Wake, Waker};

use ethercrab::{PduRx, PduTx};

use tpj_fieldbus::packet_socket::{self, MAX_FRAME, PacketSocket};
use tpj_fieldbus::{InterfaceError, Link};

/// Longest wait when nothing happens, ms: a safety net only, every frame ethercrab
/// queues wakes the link at once.
const IDLE_MS: i32 = 100;
/// Wait before a failed send is tried again, ms.
const RETRY_MS: i32 = 1;

/// An `eventfd` the TX waker signals; the link's poll wakes up on it.
struct WakeFd(OwnedFd);

impl WakeFd {
    fn new() -> io::Result<WakeFd> {
        // SAFETY: plain eventfd(2); the descriptor is owned right below.
        let fd = unsafe { libc::eventfd(0, libc::EFD_NONBLOCK | libc::EFD_CLOEXEC) };
        if fd < 0 {
            return Err(io::Error::last_os_error());
        }
        // SAFETY: `fd` is a fresh descriptor nobody else owns.
        Ok(WakeFd(unsafe { OwnedFd::from_raw_fd(fd) }))
    }

    /// Makes the eventfd readable (adds 1 to its counter).
    fn signal(&self) {
        let one = 1u64;
        // SAFETY: `one` is valid for reads of 8 bytes. A full counter (EAGAIN) is
        // readable already, so the result needs no check.
        unsafe { libc::write(self.0.as_raw_fd(), (&raw const one).cast(), 8) };
    }

    /// Resets the counter to 0 (not readable until the next signal).
    fn clear(&self) {
        let mut count = 0u64;
        // SAFETY: `count` is valid for writes of 8 bytes. Nothing to read (EAGAIN) means
        // already clear.
        unsafe { libc::read(self.0.as_raw_fd(), (&raw mut count).cast(), 8) };
    }
}

impl AsRawFd for WakeFd {
    fn as_raw_fd(&self) -> RawFd {
        self.0.as_raw_fd()
    }
}

impl Wake for WakeFd {
    fn wake(self: Arc<Self>) {
        self.signal();
    }

    fn wake_by_ref(self: &Arc<Self>) {
        self.signal();
    }
}

/// What the link counted and ignored, reported when it ends.
#[derive(Debug, Default)]
struct Ignored {
    /// Received frames ethercrab refused (late replies to frames given up on, malformed
    /// frames).
    refused: u64,
    /// Sends that failed (the frame was sent again later).
    sends: u64,
    /// Receives that failed.
    receives: u64,
}

/// An open link on a network interface, ready to run.
pub struct RawLink {
    interface: String,
    socket: PacketSocket,
    wake: Arc<WakeFd>,
    /// Receive buffer, [`MAX_FRAME`] bytes.
    buffer: Box<[u8]>,
}

impl RawLink {
    /// Opens the raw socket on `interface` and the eventfd.
    ///
    /// # Errors
    /// [`InterfaceError`] naming the interface (see [`PacketSocket::open`]).
    pub fn open(interface: &str) -> Result<RawLink, InterfaceError> {
        let socket = PacketSocket::open(interface)?;
        let wake = WakeFd::new().map_err(|source| InterfaceError {
            interface: interface.to_string(),
            action: "cannot create an eventfd",
            needs_cap_net_raw: false,
            source,
        })?;
        Ok(RawLink {
            interface: interface.to_string(),
            socket,
            wake: Arc::new(wake),
            buffer: vec![0u8; MAX_FRAME].into_boxed_slice(),
        })
    }

    /// Sends every queued frame; stops at the first failed send (that frame stays
    /// queued) with its error.
    fn send_queued(&self, tx: &mut PduTx<'_>) -> io::Result<()> {
        while let Some(frame) = tx.next_sendable_frame() {
            let mut failure = None;
            let sent = frame.send_blocking(|data| {
                self.socket.send(data).map_err(|e| {
                    failure = Some(e);
                    ethercrab::error::Error::SendFrame
                })
            });
            if sent.is_err() {
                return Err(failure.unwrap_or_else(|| io::ErrorKind::WriteZero.into()));
            }
        }
        Ok(())
    }

    /// Hands every frame waiting on the socket to ethercrab, counting what it refuses.
    fn receive_waiting(&mut self, rx: &mut PduRx<'_>, ignored: &mut Ignored) {
        loop {
            match self.socket.receive(&mut self.buffer) {
                Ok(Some(len)) => {
                    if rx.receive_frame(&self.buffer[..len]).is_err() {
                        ignored.refused += 1;
                    }
                }
                Ok(None) => return,
                Err(_) => {
                    ignored.receives += 1;
                    return;
                }
            }
        }
    }

    fn report(&self, ignored: &Ignored) {
        let Ignored {
            refused,
            sends,
            receives,
        } = *ignored;
        if refused + sends + receives > 0 {
            eprintln!(
                "tpj: link {}: ignored {refused} received frames ethercrab refused (late \
                 replies to frames given up on, or malformed), {sends} failed sends (sent \
                 again), {receives} failed receives",
                self.interface
            );
        }
    }
}

impl Link for RawLink {
    fn name(&self) -> &str {
        &self.interface
    }

    /// Moves frames between `tx`/`rx` and the interface until the MainDevice is released
    /// (`MainDevice::release_all`), then reports what it ignored, if anything.
    fn run(&mut self, mut tx: PduTx<'_>, mut rx: PduRx<'_>) {
        let waker = Waker::from(Arc::clone(&self.wake));
        let mut ignored = Ignored::default();
        loop {
            tx.replace_waker(&waker);
            if tx.should_exit() {
                break;
            }
            let (writable, timeout) = match self.send_queued(&mut tx) {
                Ok(()) => (0, IDLE_MS),
                Err(e) if e.kind() == io::ErrorKind::WouldBlock => (libc::POLLOUT, IDLE_MS),
                Err(_) => {
                    ignored.sends += 1;
                    (0, RETRY_MS)
                }
            };
            self.receive_waiting(&mut rx, &mut ignored);
            let mut entries = [
                packet_socket::poll_entry(&self.socket, libc::POLLIN | writable),
                packet_socket::poll_entry(self.wake.as_ref(), libc::POLLIN),
            ];
            if packet_socket::wait(&mut entries, timeout).is_err() {
                // poll(2) fails only without kernel memory; do not spin meanwhile.
                std::thread::sleep(std::time::Duration::from_millis(RETRY_MS as u64));
            }
            if entries[1].revents != 0 {
                self.wake.clear();
            }
        }
        self.report(&ignored);
    }
}
