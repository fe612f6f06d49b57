//! The wire: an `AF_PACKET` raw socket bound to one network interface for EtherType
//! 0x88A4 (EtherCAT), nonblocking, with `poll(2)` to wait on it. The executor's raw link
//! and the emulator serving a network interface both reach the wire through it.
//!
//! Sending and receiving never block and never allocate: a call that cannot proceed at
//! once fails with [`io::ErrorKind::WouldBlock`] (send) or returns `None` (receive), and
//! the caller waits with [`wait`].

use std::ffi::CString;
use std::io;
use std::os::fd::{AsRawFd, FromRawFd, OwnedFd, RawFd};

/// The EtherType of EtherCAT frames (IEC 61158-4-12).
pub const ETHERTYPE: u16 = 0x88A4;

/// A network interface that could not be used for EtherCAT frames.
#[derive(Debug, thiserror::Error)]
#[error("{interface}: {action}: {source}{}", if *.needs_cap_net_raw { " (raw sockets need CAP_NET_RAW)" } else { "" })]
pub struct InterfaceError {
    /// The interface's name as given.
    pub interface: String,
    /// What failed, e.g. "cannot open a raw socket".
    pub action: &'static str,
    /// Whether the failure may be a missing `CAP_NET_RAW`.
    pub needs_cap_net_raw: bool,
    /// The operating system's error.
    #[source]
    pub source: io::Error,
}

/// Buffer for one received frame, bytes: larger than any Ethernet frame on a standard or
/// jumbo (9000-byte) MTU, so a received frame is never truncated.
pub const MAX_FRAME: usize = 9216;

/// A nonblocking raw socket for EtherCAT frames, bound to one interface.
#[derive(Debug)]
pub struct PacketSocket {
    fd: OwnedFd,
}

impl PacketSocket {
    /// Opens the socket on `interface` and binds it there.
    ///
    /// # Errors
    /// [`InterfaceError`] naming the interface when there is no such interface or the
    /// process may not open raw sockets (they need `CAP_NET_RAW`).
    pub fn open(interface: &str) -> Result<PacketSocket, InterfaceError> {
        Self::open_io(interface).map_err(|source| InterfaceError {
            interface: interface.to_string(),
            action: "cannot open a raw socket",
            needs_cap_net_raw: true,
            source,
        })
    }

    fn open_io(interface: &str) -> io::Result<PacketSocket> {
        let name =
            CString::new(interface).map_err(|_| io::Error::from(io::ErrorKind::InvalidInput))?;
        // SAFETY: `name` is a valid NUL-terminated string.
        let index = unsafe { libc::if_nametoindex(name.as_ptr()) };
        if index == 0 {
            return Err(io::Error::last_os_error());
        }
        let protocol = ETHERTYPE.to_be();
        // SAFETY: plain socket(2); the descriptor is owned right below.
        let fd = unsafe {
            libc::socket(
                libc::AF_PACKET,
                libc::SOCK_RAW | libc::SOCK_NONBLOCK | libc::SOCK_CLOEXEC,
                i32::from(protocol),
            )
        };
        if fd < 0 {
            return Err(io::Error::last_os_error());
        }
        // SAFETY: `fd` is a fresh descriptor nobody else owns.
        let fd = unsafe { OwnedFd::from_raw_fd(fd) };
        // SAFETY: all-zero is a valid sockaddr_ll.
        let mut address: libc::sockaddr_ll = unsafe { std::mem::zeroed() };
        address.sll_family = libc::AF_PACKET as u16;
        address.sll_protocol = protocol;
        address.sll_ifindex = index as i32;
        // SAFETY: `address` is a sockaddr_ll of the size passed.
        let bound = unsafe {
            libc::bind(
                fd.as_raw_fd(),
                (&raw const address).cast(),
                std::mem::size_of::<libc::sockaddr_ll>() as libc::socklen_t,
            )
        };
        if bound < 0 {
            return Err(io::Error::last_os_error());
        }
        // Our own frames need not come back to us on the way out (each would cost a
        // receive and a parse per frame); kernels before 4.20 lack the option and
        // deliver them, which both users of the socket filter anyway.
        let one: libc::c_int = 1;
        // SAFETY: `one` is a c_int of the size passed.
        let ignored = unsafe {
            libc::setsockopt(
                fd.as_raw_fd(),
                libc::SOL_PACKET,
                libc::PACKET_IGNORE_OUTGOING,
                (&raw const one).cast(),
                std::mem::size_of::<libc::c_int>() as libc::socklen_t,
            )
        };
        if ignored < 0 && io::Error::last_os_error().raw_os_error() != Some(libc::ENOPROTOOPT) {
            return Err(io::Error::last_os_error());
        }
        Ok(PacketSocket { fd })
    }

    /// Sends one whole Ethernet frame (without FCS); returns the bytes sent.
    /// [`io::ErrorKind::WouldBlock`] when the socket's send buffer is full.
    pub fn send(&self, frame: &[u8]) -> io::Result<usize> {
        // SAFETY: `frame` is valid for reads of its length for the whole call.
        let sent =
            unsafe { libc::send(self.fd.as_raw_fd(), frame.as_ptr().cast(), frame.len(), 0) };
        if sent < 0 {
            return Err(io::Error::last_os_error());
        }
        Ok(sent as usize)
    }

    /// Receives one waiting frame into `buffer` ([`MAX_FRAME`] bytes hold any); returns
    /// its length, or `None` when no frame is waiting.
    pub fn receive(&self, buffer: &mut [u8]) -> io::Result<Option<usize>> {
        loop {
            // SAFETY: `buffer` is valid for writes of its length for the whole call.
            let received = unsafe {
                libc::recv(
                    self.fd.as_raw_fd(),
                    buffer.as_mut_ptr().cast(),
                    buffer.len(),
                    0,
                )
            };
            if received >= 0 {
                return Ok(Some(received as usize));
            }
            let err = io::Error::last_os_error();
            match err.kind() {
                io::ErrorKind::WouldBlock => return Ok(None),
                io::ErrorKind::Interrupted => {}
                _ => return Err(err),
            }
        }
    }
}

impl AsRawFd for PacketSocket {
    fn as_raw_fd(&self) -> RawFd {
        self.fd.as_raw_fd()
    }
}

/// The `poll(2)` entry that waits for `events` (`POLLIN`, `POLLOUT`) on `fd`.
pub fn poll_entry(fd: &impl AsRawFd, events: libc::c_short) -> libc::pollfd {
    libc::pollfd {
        fd: fd.as_raw_fd(),
        events,
        revents: 0,
    }
}

/// Waits until one of `entries` is ready or `timeout_ms` milliseconds (>= 0) have passed,
/// filling each entry's `revents`; a wait interrupted by a signal returns like a timeout.
pub fn wait(entries: &mut [libc::pollfd], timeout_ms: i32) -> io::Result<()> {
    // SAFETY: `entries` is valid for reads and writes of its length for the whole call.
    let ready = unsafe {
        libc::poll(
            entries.as_mut_ptr(),
            entries.len() as libc::nfds_t,
            timeout_ms,
        )
    };
    if ready < 0 {
        let err = io::Error::last_os_error();
        if err.kind() != io::ErrorKind::Interrupted {
            return Err(err);
        }
        for entry in entries {
            entry.revents = 0;
        }
    }
    Ok(())
}
