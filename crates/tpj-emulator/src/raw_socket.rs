//! Serves an [`EmulatedBus`] on a real network interface: tpj's raw socket for EtherCAT
//! frames (the executor's raw link uses the same) bound to the interface receives the
//! master's frames, the bus processes them and the returned ones are sent
//! back out of the same interface, one at a time in the order they came (a late reply,
//! see [`BusFaults::late_reply`](super::BusFaults::late_reply), holds back the ones
//! behind it, as on a physical ring). Frames whose source MAC has the
//! locally-administered bit set are the ring's own replies (seen again on the way out)
//! and are ignored; a reply the socket cannot take at once (send buffer full) is lost,
//! as on a congested wire.

use std::io;
use std::sync::atomic::{AtomicBool, Ordering};

use super::bus::EmulatedBus;
use tpj_fieldbus::InterfaceError;
use tpj_fieldbus::packet_socket::{self, MAX_FRAME, PacketSocket};

/// Longest wait for a frame before the stop flag is checked again, ms.
const STOP_CHECK_MS: i32 = 10;

/// Serves `bus` on `interface` until `stop` is set (checked at least every 10 ms, and
/// after a late reply's hold-back).
///
/// # Errors
/// [`InterfaceError`] naming the interface when the socket cannot be opened or bound
/// (no such interface, no permission: raw sockets need `CAP_NET_RAW`) or a receive or
/// send fails.
pub fn serve(
    interface: &str,
    bus: &mut EmulatedBus,
    stop: &AtomicBool,
) -> Result<(), InterfaceError> {
    let fail = |action: &'static str, source: io::Error| InterfaceError {
        interface: interface.to_string(),
        action,
        needs_cap_net_raw: false,
        source,
    };
    let socket = PacketSocket::open(interface)?;
    let mut buffer = vec![0u8; MAX_FRAME];
    while !stop.load(Ordering::Relaxed) {
        let received = socket
            .receive(&mut buffer)
            .map_err(|e| fail("receive failed", e))?;
        let Some(len) = received else {
            let mut entries = [packet_socket::poll_entry(&socket, libc::POLLIN)];
            packet_socket::wait(&mut entries, STOP_CHECK_MS).map_err(|e| fail("poll failed", e))?;
            continue;
        };
        let frame = &mut buffer[..len];
        if frame.get(6).is_none_or(|byte| byte & 0x02 != 0) || !bus.process(frame) {
            continue;
        }
        match socket.send(frame) {
            Ok(_) => {}
            Err(e) if e.kind() == io::ErrorKind::WouldBlock => {}
            Err(e) => return Err(fail("send failed", e)),
        }
    }
    Ok(())
}
