//! The emulated EtherCAT ring: N ESCs in a line, each with its device application,
//! processing frames in place as the physical ring would, with the bus faults of a
//! [`BusFaults`] injected.
//!
//! Topology: the master is connected to port 0 of ESC 0; ESC k's port 1 leads to ESC
//! k + 1; the last ESC closes its port 1 and sends the frame back. A frame enters ESC k
//! `k` hop delays after ESC 0 and comes back through its port 1 `2 (N - 1) - k` hop
//! delays after ESC 0 saw it (see the `dc` module).
//!
//! Process-data cycles: every frame with a logical datagram counts, from the first such
//! frame that finds every ESC in OP (cycle 0) on, whatever the states afterwards. The
//! faults apply to these cycles: from `link_loss_at` on no frame passes at all; with
//! `drop_every` = K, the frames of cycles `drop_from`, `drop_from + K`, ... pass the ring
//! (the devices see them) but are lost on the way back; `late_reply` = (C, delay) holds
//! the returning frame of cycle C back for the delay: [`EmulatedBus::process`] sleeps
//! that long before it returns, so nothing else passes meanwhile (frames do not overtake
//! on a ring) and whoever carries the frames stalls, as the link thread of a loaded
//! master does; `safe_op_at` = (D, C) drops ESC D to SAFE-OP with an error just before
//! the frame of cycle C reaches it.

use super::al;
use super::application::{AlState, Application};
use super::dc::{FrameTiming, now_ns};
use super::esc::Esc;
use super::faults::{BusFaults, SimSpec};
use super::frame;
use super::servo::Servo;
use super::sii::ReadSize;

/// Propagation delay from one ESC to the next, ns.
pub const HOP_DELAY_NS: u64 = 150;
/// The local clock of ESC k is `(k + 1) * POWER_ON_SPACING_NS` ns ahead of the time base.
const POWER_ON_SPACING_NS: u64 = 1_000_003;
/// Source MAC byte 0 bit 1 (locally administered): the first SubDevice sets it in every
/// frame it returns, which is how the master tells its own frames from returned ones.
const MAC_LOCAL_BIT: u8 = 0x02;

/// The emulated ring of ESCs.
pub struct EmulatedBus {
    escs: Vec<Esc>,
    faults: BusFaults,
    /// Process-data cycles counted so far; `None` until the first one in OP.
    cycles: Option<u64>,
    /// The link was lost (a fault): no frame passes any more.
    link_lost: bool,
}

impl EmulatedBus {
    /// A ring of one ESC per application, in bus order, with `faults`. ESCs at even
    /// positions load 8 bytes per SII read command, those at odd positions 4.
    pub fn new(applications: Vec<Box<dyn Application>>, faults: BusFaults) -> EmulatedBus {
        let count = applications.len();
        let escs = applications
            .into_iter()
            .enumerate()
            .map(|(position, app)| {
                let dc = (!faults.no_dc).then_some((position as u64 + 1) * POWER_ON_SPACING_NS);
                let read_size = if position % 2 == 0 {
                    ReadSize::Bytes8
                } else {
                    ReadSize::Bytes4
                };
                Esc::new(app, position + 1 < count, dc, read_size)
            })
            .collect();
        EmulatedBus {
            escs,
            faults,
            cycles: None,
            link_lost: false,
        }
    }

    /// The bus a `sim:` interface name describes: `spec.drives` emulated CiA-402 servos.
    pub fn from_spec(spec: &SimSpec) -> EmulatedBus {
        let servos = (0..spec.drives)
            .map(|i| {
                let faults = spec.servos.get(i).cloned().unwrap_or_default();
                Box::new(Servo::new(i, faults)) as Box<dyn Application>
            })
            .collect();
        EmulatedBus::new(servos, spec.bus.clone())
    }

    /// Number of ESCs on the ring.
    pub fn len(&self) -> usize {
        self.escs.len()
    }

    /// Whether the ring has no ESC.
    pub fn is_empty(&self) -> bool {
        self.escs.is_empty()
    }

    /// AL state of the ESC at `position`.
    pub fn al_state(&self, position: usize) -> Option<AlState> {
        self.escs.get(position).map(Esc::al_state)
    }

    /// Process-data cycles since the first process-data frame in OP.
    pub fn process_data_cycles(&self) -> u64 {
        self.cycles.unwrap_or(0)
    }

    /// Sends one Ethernet frame around the ring, processing it in place. Returns whether
    /// it comes back to the master; a frame that is not a well-formed EtherCAT frame is
    /// lost, as is one that meets a bus fault. Returns only when the frame is back: after
    /// the delay of a late reply (the calling thread sleeps), at once otherwise.
    pub fn process(&mut self, frame: &mut [u8]) -> bool {
        let Some(range) = frame::datagrams(frame) else {
            return false;
        };
        let process_data = frame::has_logical(&frame[range.clone()]);
        if process_data
            && self.cycles.is_none()
            && self.escs.iter().all(|esc| esc.al_state() == AlState::Op)
        {
            self.cycles = Some(0);
        }
        let cycle = self.cycles.filter(|_| process_data);
        if let Some(cycle) = cycle {
            self.cycles = Some(cycle + 1);
            if self.faults.link_loss_at.is_some_and(|at| cycle >= at) {
                self.link_lost = true;
            }
            for &(position, at) in &self.faults.safe_op_at {
                if at == cycle
                    && let Some(esc) = self.escs.get_mut(position)
                {
                    esc.fall_to_safe_op(al::SM_WATCHDOG);
                }
            }
        }
        if self.link_lost {
            return false;
        }
        let start = now_ns();
        let last = self.escs.len().saturating_sub(1) as u64;
        let payload = &mut frame[range];
        for (position, esc) in self.escs.iter_mut().enumerate() {
            let k = position as u64;
            let timing = FrameTiming {
                arrival: start + k * HOP_DELAY_NS,
                returned: (k < last).then(|| start + (2 * last - k) * HOP_DELAY_NS),
            };
            frame::process(esc, payload, timing);
            esc.end_of_frame();
        }
        frame[6] |= MAC_LOCAL_BIT;
        let dropped = cycle.is_some_and(|cycle| {
            let BusFaults {
                drop_every,
                drop_from,
                ..
            } = self.faults;
            drop_every > 0 && cycle >= drop_from && (cycle - drop_from) % drop_every == 0
        });
        if !dropped
            && let (Some(cycle), Some((late, delay))) = (cycle, self.faults.late_reply)
            && cycle == late
        {
            std::thread::sleep(delay);
        }
        !dropped
    }
}
