//! Serves an [`EmulatedBus`] on a real network interface: an `AF_PACKET` raw socket
//! bound to the interface for EtherType 0x88A4 receives the master's frames, the bus
//! processes them and the returned ones are sent back out of the same interface.
//! Frames whose source MAC has the locally-administered bit set are the ring's own
//! replies (seen again on the way out) and are ignored.

use std::ffi::CString;
use std::io;
use std::os::fd::{AsRawFd, FromRawFd, OwnedFd};
use std::sync::atomic::{AtomicBool, Ordering};

use super::bus::EmulatedBus;
use super::frame::ETHERTYPE;
use crate::Error;

/// How long one receive waits before the stop flag is checked again.
const RECEIVE_TIMEOUT_US: libc::suseconds_t = 10_000;
/// Receive buffer: larger than any frame on a standard or jumbo MTU.
const BUFFER: usize = 9216;

/// Serves `bus` on `interface` until `stop` is set (checked at least every 10 ms).
///
/// # Errors
/// [`Error::EtherCat`] naming the interface when the socket cannot be opened or bound
/// (no such interface, no permission: raw sockets need `CAP_NET_RAW`) or a receive or
/// send fails.
pub fn serve(interface: &str, bus: &mut EmulatedBus, stop: &AtomicBool) -> Result<(), Error> {
    let fail = |what: &str, err: io::Error| Error::EtherCat(format!("{interface}: {what}: {err}"));
    let socket = open(interface).map_err(|e| fail("cannot open a raw socket", e))?;
    let mut buffer = vec![0u8; BUFFER];
    while !stop.load(Ordering::Relaxed) {
        // SAFETY: `buffer` is valid for writes of its length for the whole call.
        let received = unsafe {
            libc::recv(
                socket.as_raw_fd(),
                buffer.as_mut_ptr().cast(),
                buffer.len(),
                0,
            )
        };
        if received < 0 {
            let err = io::Error::last_os_error();
            match err.kind() {
                io::ErrorKind::WouldBlock
                | io::ErrorKind::TimedOut
                | io::ErrorKind::Interrupted => {
                    continue;
                }
                _ => return Err(fail("receive failed", err)),
            }
        }
        let frame = &mut buffer[..received as usize];
        if frame.get(6).is_none_or(|byte| byte & 0x02 != 0) || !bus.process(frame) {
            continue;
        }
        // SAFETY: `frame` is valid for reads of its length for the whole call.
        let sent = unsafe { libc::send(socket.as_raw_fd(), frame.as_ptr().cast(), frame.len(), 0) };
        if sent < 0 {
            return Err(fail("send failed", io::Error::last_os_error()));
        }
    }
    Ok(())
}

/// A raw socket for EtherCAT frames bound to `interface`, with a receive timeout.
fn open(interface: &str) -> io::Result<OwnedFd> {
    let name = CString::new(interface).map_err(|_| io::Error::from(io::ErrorKind::InvalidInput))?;
    // SAFETY: `name` is a valid NUL-terminated string.
    let index = unsafe { libc::if_nametoindex(name.as_ptr()) };
    if index == 0 {
        return Err(io::Error::last_os_error());
    }
    let protocol = ETHERTYPE.to_be();
    // SAFETY: plain socket(2); the descriptor is owned right below.
    let fd = unsafe { libc::socket(libc::AF_PACKET, libc::SOCK_RAW, i32::from(protocol)) };
    if fd < 0 {
        return Err(io::Error::last_os_error());
    }
    // SAFETY: `fd` is a fresh descriptor nobody else owns.
    let socket = unsafe { OwnedFd::from_raw_fd(fd) };
    // SAFETY: all-zero is a valid sockaddr_ll.
    let mut address: libc::sockaddr_ll = unsafe { std::mem::zeroed() };
    address.sll_family = libc::AF_PACKET as u16;
    address.sll_protocol = protocol;
    address.sll_ifindex = index as i32;
    // SAFETY: `address` is a sockaddr_ll of the size passed.
    let bound = unsafe {
        libc::bind(
            socket.as_raw_fd(),
            (&raw const address).cast(),
            std::mem::size_of::<libc::sockaddr_ll>() as libc::socklen_t,
        )
    };
    if bound < 0 {
        return Err(io::Error::last_os_error());
    }
    let timeout = libc::timeval {
        tv_sec: 0,
        tv_usec: RECEIVE_TIMEOUT_US,
    };
    // SAFETY: `timeout` is a timeval of the size passed.
    let set = unsafe {
        libc::setsockopt(
            socket.as_raw_fd(),
            libc::SOL_SOCKET,
            libc::SO_RCVTIMEO,
            (&raw const timeout).cast(),
            std::mem::size_of::<libc::timeval>() as libc::socklen_t,
        )
    };
    if set < 0 {
        return Err(io::Error::last_os_error());
    }
    Ok(socket)
}
