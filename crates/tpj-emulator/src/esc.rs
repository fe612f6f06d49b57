//! One emulated EtherCAT SubDevice controller (ESC): 64 KiB of memory (registers below
//! 0x1000, process RAM above), the EtherCAT-side access rules of the registers, the
//! FMMUs and SyncManagers, the SII EEPROM, the AL state machine and, over the PDI, the
//! device [`Application`].
//!
//! Frames reach an ESC as physical accesses (`physical`, addressed by the datagram's
//! register offset) and logical accesses (`logical`, through the FMMUs). Both report
//! whether the read and the write part took effect; the frame layer turns that into the
//! working counter. After a frame has passed, [`Esc::end_of_frame`] runs what the
//! application does between frames: AL state changes, the mailbox, the process-data
//! exchange.
//!
//! SyncManager rules (ETG.1000.4 §6.7) for EtherCAT accesses overlapping an enabled SM:
//! - mailbox, master writes (SM0): writable only while empty; a write reaching its last
//!   byte makes it full. Not readable.
//! - mailbox, master reads (SM1): readable only while full; a read reaching its last
//!   byte empties it. Not writable.
//! - buffered (process data, SM2/SM3): the inputs (master reads) are accessible only in
//!   SAFE-OP and OP, the outputs (master writes) only in OP: the application keeps the
//!   outputs SyncManager deactivated until SAFE-OP → OP and again from OP → SAFE-OP, so
//!   in SAFE-OP an LRW counts only its read (+1, not +3).
//!
//! An access fails as a whole when a rule refuses it or when it touches no existing
//! byte; a failed access leaves memory and frame data alone.

use super::al::{self, Decision, INVALID_MAILBOX_CONFIGURATION};
use super::application::{AlState, Application};
use super::dc::{DcUnit, FrameTiming};
use super::frame;
use super::mailbox::Mailbox;
use super::registers::*;
use super::sii::{self, CommandEffect, Eeprom, ReadSize};

/// ESC memory size, bytes (the whole 16-bit physical address space).
const MEMORY_SIZE: usize = 0x1_0000;
/// AL status bit 4: error indication.
const AL_ERROR: u8 = 0x10;
/// SyncManager status bit 3: mailbox full.
const SM_MAILBOX_FULL: u8 = 0x08;
/// SyncManager activate bit 0: enabled.
const SM_ENABLE: u8 = 0x01;
/// DL control bit 24: the station alias is a valid FPxx address.
const DL_CONTROL_ALIAS: u8 = 0x01;
/// DL status: PDI operational, PDI watchdog not expired, link/communication on port 0,
/// loops of ports 2 and 3 closed; and port 1 either open with communication or closed.
const DL_STATUS_BASE: u16 = 0x0001 | 0x0002 | 0x0010 | 0x0200 | 0x1000 | 0x4000;
const DL_STATUS_PORT1_OPEN: u16 = 0x0020 | 0x0800;
const DL_STATUS_PORT1_CLOSED: u16 = 0x0400;

/// How the read part of an EtherCAT access puts memory into the frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ReadMode {
    /// No read part.
    None,
    /// Memory replaces the frame data.
    Replace,
    /// Memory is OR-ed into the frame data (broadcasts).
    Or,
}

/// How an EtherCAT access combines frame data and memory.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PhysicalOp {
    pub read: ReadMode,
    /// The frame's data, as it arrived at this ESC, is written to memory.
    pub write: bool,
}

/// Which parts of an access took effect.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Access {
    pub read: bool,
    pub written: bool,
}

/// A SyncManager's configuration as the master wrote it.
#[derive(Debug, Clone, Copy)]
struct SyncManager {
    /// Register address of its status byte.
    status: u16,
    start: u32,
    len: u32,
    mailbox: bool,
    master_writes: bool,
}

impl SyncManager {
    /// SyncManager `index` if it is enabled with a non-zero length.
    fn at(memory: &[u8], index: u16) -> Option<SyncManager> {
        let base = SM_BASE + index * SM_LEN;
        let control = memory[usize::from(base + 4)];
        let len = u32::from(read_u16(memory, base + 2));
        (memory[usize::from(base + 6)] & SM_ENABLE != 0 && len > 0).then(|| SyncManager {
            status: base + 5,
            start: u32::from(read_u16(memory, base)),
            len,
            mailbox: control & 0x03 == 0x02,
            master_writes: (control >> 2) & 0x03 == 0x01,
        })
    }

    /// Its buffer in ESC memory (clipped to the memory).
    fn buffer(&self) -> std::ops::Range<usize> {
        let end = (self.start + self.len).min(MEMORY_SIZE as u32);
        self.start as usize..end as usize
    }

    fn overlaps(&self, start: u32, end: u32) -> bool {
        start < self.start + self.len && self.start < end
    }

    fn last_byte_in(&self, start: u32, end: u32) -> bool {
        (start..end).contains(&(self.start + self.len - 1))
    }
}

/// The enabled SyncManagers.
fn sync_managers(memory: &[u8]) -> impl Iterator<Item = SyncManager> + '_ {
    (0..SYNC_MANAGERS).filter_map(|index| SyncManager::at(memory, index))
}

/// An FMMU's configuration (registers 0x06n0..=0x06nC) as bit ranges.
#[derive(Debug, Clone)]
struct Fmmu {
    /// Logical bits it maps, absolute (byte * 8 + bit).
    logical: std::ops::Range<u64>,
    /// First physical bit, absolute.
    physical_bit: u64,
    read: bool,
    write: bool,
}

impl Fmmu {
    /// FMMU `index` if it is enabled and maps at least one bit.
    fn at(memory: &[u8], index: u16) -> Option<Fmmu> {
        let base = FMMU_BASE + index * FMMU_LEN;
        let byte = |offset: u16| memory[usize::from(base + offset)];
        if byte(12) & 0x01 == 0 {
            return None;
        }
        let start = u64::from(read_u32(memory, base)) * 8 + u64::from(byte(6) & 0x07);
        let len = u64::from(read_u16(memory, base + 4));
        let last = (u64::from(read_u32(memory, base)) + len.checked_sub(1)?) * 8
            + u64::from(byte(7) & 0x07);
        (last >= start).then(|| Fmmu {
            logical: start..last + 1,
            physical_bit: u64::from(read_u16(memory, base + 8)) * 8 + u64::from(byte(10) & 0x07),
            read: byte(11) & 0x01 != 0,
            write: byte(11) & 0x02 != 0,
        })
    }
}

/// Byte index and bit mask of absolute bit `bit`.
fn split_bit(bit: u64) -> (usize, u8) {
    ((bit / 8) as usize, 1 << (bit % 8))
}

/// One emulated ESC with its application.
pub struct Esc {
    memory: Box<[u8]>,
    eeprom: Eeprom,
    app: Box<dyn Application>,
    mailbox: Mailbox,
    dc: Option<DcUnit>,
    /// AL control was written during the current frame.
    al_control_written: bool,
    /// The current frame accessed a process-data SyncManager.
    process_data_accessed: bool,
    /// A mailbox response waiting for the send mailbox to empty.
    pending_response: Option<Vec<u8>>,
    /// Process-data exchanges since the ESC entered SAFE-OP.
    exchanges: u64,
    /// Copy of the outputs handed to the application; reserved for the SM2 length on
    /// entering SAFE-OP, so process-data exchanges never allocate.
    outputs: Vec<u8>,
    /// Copy of the frame data a physical access brought; created with room for the
    /// largest datagram, so accesses from frames never allocate.
    arrived: Vec<u8>,
}

impl Esc {
    /// The ESC in front of `app`. `port1_open`: another ESC follows on port 1; `dc`: it
    /// has distributed clocks, its local clock `power_on` ns ahead of the time base;
    /// `read_size`: bytes per SII read command.
    pub fn new(
        app: Box<dyn Application>,
        port1_open: bool,
        dc: Option<u64>,
        read_size: ReadSize,
    ) -> Esc {
        let (outputs_len, inputs_len) = app.process_data_len();
        let eeprom = Eeprom::new(
            sii::image(&app.identity(), outputs_len, inputs_len),
            read_size,
        );
        let mut esc = Esc {
            memory: vec![0u8; MEMORY_SIZE].into_boxed_slice(),
            eeprom,
            app,
            mailbox: Mailbox::default(),
            dc: dc.map(DcUnit::new),
            al_control_written: false,
            process_data_accessed: false,
            pending_response: None,
            exchanges: 0,
            outputs: Vec::new(),
            arrived: Vec::with_capacity(frame::MAX_DATAGRAM_DATA),
        };
        let features = if esc.dc.is_some() {
            FEATURE_DC | FEATURE_DC_64 | FEATURE_DC_SYNC
        } else {
            0
        };
        let dl_status = DL_STATUS_BASE
            | if port1_open {
                DL_STATUS_PORT1_OPEN
            } else {
                DL_STATUS_PORT1_CLOSED
            };
        let pdi = esc.eeprom.word(0).to_le_bytes();
        let m = &mut esc.memory[..];
        m[usize::from(TYPE)] = 0x11;
        m[usize::from(REVISION)] = 0x01;
        write_le(m, BUILD, &1u16.to_le_bytes());
        m[usize::from(FMMU_COUNT)] = FMMUS as u8;
        m[usize::from(SM_COUNT)] = SYNC_MANAGERS as u8;
        m[usize::from(RAM_SIZE)] = RAM_KIB as u8;
        m[usize::from(PORT_DESCRIPTOR)] = 0x0F;
        write_le(m, FEATURES, &features.to_le_bytes());
        write_le(m, DL_CONTROL, &[0x01, 0, 0, 0]);
        write_le(m, DL_STATUS, &dl_status.to_le_bytes());
        m[usize::from(AL_STATUS)] = AlState::Init as u8;
        write_le(m, PDI_CONTROL, &pdi);
        write_le(m, WATCHDOG_DIVIDER, &0x09C2u16.to_le_bytes());
        write_le(m, WATCHDOG_PDI, &1000u16.to_le_bytes());
        write_le(m, WATCHDOG_PROCESS_DATA, &1000u16.to_le_bytes());
        m[usize::from(WATCHDOG_STATUS)] = 0x01;
        m[usize::from(SII_CONFIG) + 2] = esc.eeprom.control_register();
        esc.load_alias();
        esc
    }

    /// Current AL state (AL status bits 0..3).
    pub fn al_state(&self) -> AlState {
        al::state_from_code(self.memory[usize::from(AL_STATUS)] & 0x0F).unwrap_or(AlState::Init)
    }

    /// Whether configured-address commands with address `adp` address this ESC.
    pub fn station_matches(&self, adp: u16) -> bool {
        let alias_enabled = self.memory[usize::from(DL_CONTROL) + 3] & DL_CONTROL_ALIAS != 0;
        adp == read_u16(&self.memory, STATION_ADDRESS)
            || (alias_enabled && adp == read_u16(&self.memory, STATION_ALIAS))
    }

    fn load_alias(&mut self) {
        let alias = self.eeprom.word(sii::ALIAS_WORD);
        write_le(&mut self.memory, STATION_ALIAS, &alias.to_le_bytes());
    }

    /// A physical access of `data.len()` bytes at `address` (bytes beyond 0xFFFF are
    /// not accessed).
    pub fn physical(
        &mut self,
        op: PhysicalOp,
        address: u16,
        data: &mut [u8],
        timing: FrameTiming,
    ) -> Access {
        let start = u32::from(address);
        let end = (start + data.len() as u32).min(MEMORY_SIZE as u32);
        let data = &mut data[..(end - start) as usize];
        let access = self.permit(start, end, op.read != ReadMode::None, op.write, timing);
        let mut arrived = std::mem::take(&mut self.arrived);
        arrived.clear();
        arrived.extend_from_slice(data);
        let dc = self.dc.is_some();
        for (offset, byte) in data.iter_mut().enumerate() {
            let at = start as usize + offset;
            let old = self.memory[at];
            if access.written {
                let mask = ecat_write_mask(at as u16, dc).unwrap_or(0);
                self.memory[at] = (old & !mask) | (arrived[offset] & mask);
            }
            if access.read {
                *byte = match op.read {
                    ReadMode::Or => *byte | old,
                    _ => old,
                };
            }
        }
        self.accessed(start, end, access);
        if access.written {
            self.written(start, end, &arrived, timing);
        }
        self.arrived = arrived;
        access
    }

    /// A logical access of `data.len()` bytes at logical address `address` through every
    /// enabled FMMU whose direction the command has (`read`: LRD, LRW; `write`: LWR,
    /// LRW), bit-exact: FMMU bits outside its logical start/end bits are untouched.
    /// Writing FMMUs go first, so a read and a write FMMU on the same logical bytes
    /// exchange them.
    pub fn logical(
        &mut self,
        address: u32,
        data: &mut [u8],
        read: bool,
        write: bool,
        timing: FrameTiming,
    ) -> Access {
        let mut total = Access::default();
        let frame_bits = u64::from(address) * 8..(u64::from(address) + data.len() as u64) * 8;
        for writing_pass in [true, false] {
            for index in 0..FMMUS {
                let Some(fmmu) = Fmmu::at(&self.memory, index) else {
                    continue;
                };
                let reads = read && fmmu.read;
                let writes = write && fmmu.write;
                if writes != writing_pass || !(reads || writes) {
                    continue;
                }
                let lo = frame_bits.start.max(fmmu.logical.start);
                let hi = frame_bits.end.min(fmmu.logical.end);
                if lo >= hi {
                    continue;
                }
                let physical = fmmu.physical_bit + (lo - fmmu.logical.start);
                let first = (physical / 8) as u32;
                let end = (physical + (hi - lo)).div_ceil(8).min(MEMORY_SIZE as u64) as u32;
                let access = self.permit(first, end, reads, writes, timing);
                if !(access.read || access.written) {
                    continue;
                }
                for bit in 0..(hi - lo) {
                    let (frame_byte, frame_mask) = split_bit(lo + bit - frame_bits.start);
                    let (memory_byte, memory_mask) = split_bit(physical + bit);
                    let Some(&old) = self.memory.get(memory_byte) else {
                        break;
                    };
                    let frame_value = data[frame_byte] & frame_mask != 0;
                    if access.written
                        && ecat_write_mask(memory_byte as u16, self.dc.is_some())
                            .is_some_and(|mask| mask & memory_mask != 0)
                    {
                        self.memory[memory_byte] = if frame_value {
                            old | memory_mask
                        } else {
                            old & !memory_mask
                        };
                    }
                    if access.read {
                        if old & memory_mask != 0 {
                            data[frame_byte] |= frame_mask;
                        } else {
                            data[frame_byte] &= !frame_mask;
                        }
                    }
                }
                self.accessed(first, end, access);
                if access.written {
                    self.written(first, end, &[], timing);
                }
                total.read |= access.read;
                total.written |= access.written;
            }
        }
        total
    }

    /// Whether an access to `start..end` may read and write, by the existence of its
    /// bytes and the SyncManager rules; refreshes time-dependent registers before a read.
    fn permit(
        &mut self,
        start: u32,
        end: u32,
        read: bool,
        write: bool,
        timing: FrameTiming,
    ) -> Access {
        let dc = self.dc.is_some();
        if !(start..end).any(|a| ecat_write_mask(a as u16, dc).is_some()) {
            return Access::default();
        }
        let state = self.al_state();
        let inputs_open = matches!(state, AlState::SafeOp | AlState::Op);
        let outputs_open = state == AlState::Op;
        let mut access = Access {
            read,
            written: write,
        };
        for sm in sync_managers(&self.memory).filter(|sm| sm.overlaps(start, end)) {
            let full = self.memory[usize::from(sm.status)] & SM_MAILBOX_FULL != 0;
            match (sm.mailbox, sm.master_writes) {
                (true, true) => {
                    access.read = false;
                    access.written &= !full;
                }
                (true, false) => {
                    access.read &= full;
                    access.written = false;
                }
                (false, master_writes) => {
                    let open = if master_writes {
                        outputs_open
                    } else {
                        inputs_open
                    };
                    access.read &= open;
                    access.written &= open;
                }
            }
        }
        if access.read
            && let Some(dc) = &self.dc
            && start <= u32::from(DC_LAST)
            && end > u32::from(DC_FIRST)
        {
            dc.refresh(&mut self.memory, timing.arrival);
        }
        access
    }

    /// SyncManager bookkeeping after a permitted access to `start..end`.
    fn accessed(&mut self, start: u32, end: u32, access: Access) {
        for index in 0..SYNC_MANAGERS {
            let Some(sm) =
                SyncManager::at(&self.memory, index).filter(|sm| sm.overlaps(start, end))
            else {
                continue;
            };
            let status = usize::from(sm.status);
            match (sm.mailbox, sm.master_writes) {
                (true, true) if access.written && sm.last_byte_in(start, end) => {
                    self.memory[status] |= SM_MAILBOX_FULL;
                }
                (true, false) if access.read && sm.last_byte_in(start, end) => {
                    self.memory[status] &= !SM_MAILBOX_FULL;
                }
                (false, _) => self.process_data_accessed = true,
                _ => {}
            }
        }
    }

    /// Register side effects of a write to `start..end`; `arrived` is the frame data as
    /// it arrived (empty for writes through FMMUs, which cannot feed the DC unit).
    fn written(&mut self, start: u32, end: u32, arrived: &[u8], timing: FrameTiming) {
        let hit = |register: u16| (start..end).contains(&u32::from(register));
        if hit(AL_CONTROL) {
            self.al_control_written = true;
        }
        if hit(SII_CONFIG) {
            // Bit 1 ("reset PDI access") acts once and reads back 0.
            self.memory[usize::from(SII_CONFIG)] &= 0x01;
        }
        if hit(SII_CONFIG + 3) {
            let base = usize::from(SII_CONFIG);
            let mut registers = [0u8; 16];
            registers.copy_from_slice(&self.memory[base..base + 16]);
            let effect = self.eeprom.command(&mut registers);
            self.memory[base..base + 16].copy_from_slice(&registers);
            if effect == CommandEffect::Reload {
                self.load_alias();
            }
        }
        for index in 0..SYNC_MANAGERS {
            let base = SM_BASE + index * SM_LEN;
            // A new configuration or (de)activation empties the SyncManager.
            if (0..=6).filter(|&o| o != 5).any(|o| hit(base + o)) {
                self.memory[usize::from(base + 5)] = 0;
            }
        }
        if let Some(dc) = &mut self.dc
            && start <= u32::from(DC_LAST)
            && end > u32::from(DC_FIRST)
        {
            dc.written(&mut self.memory, start as u16, arrived, timing);
        }
    }

    /// What the application does after a frame has passed: act on a written AL control,
    /// serve the mailbox, exchange process data if the frame carried this ESC's.
    pub fn end_of_frame(&mut self) {
        if std::mem::take(&mut self.al_control_written) {
            self.al_control();
        }
        self.serve_mailbox();
        if std::mem::take(&mut self.process_data_accessed) {
            self.exchange();
        }
    }

    /// Drops from OP to SAFE-OP with the error indication and AL status `code`, as the
    /// application does when its process-data watchdog expires (no effect outside OP).
    pub fn fall_to_safe_op(&mut self, code: u16) {
        if self.al_state() != AlState::Op {
            return;
        }
        self.memory[usize::from(AL_STATUS)] = AlState::SafeOp as u8 | AL_ERROR;
        write_le(&mut self.memory, AL_STATUS_CODE, &code.to_le_bytes());
    }

    fn al_control(&mut self) {
        let control = read_u16(&self.memory, AL_CONTROL);
        let status = usize::from(AL_STATUS);
        let from = self.al_state();
        let error = self.memory[status] & AL_ERROR != 0;
        let decision = al::decide(from, error, control);
        if decision == Decision::Ignore {
            return;
        }
        // The error indication was acknowledged (or there was none).
        self.memory[status] &= !AL_ERROR;
        write_le(&mut self.memory, AL_STATUS_CODE, &[0, 0]);
        let outcome = match decision {
            Decision::Ignore | Decision::Stay => return,
            Decision::Refuse(code) => Err(code),
            Decision::Change(to) => self.check_transition(from, to).map(|()| to),
        };
        match outcome {
            Ok(to) => {
                if from == AlState::Init && to == AlState::PreOp {
                    self.mailbox.reset();
                }
                if to == AlState::Init {
                    self.pending_response = None;
                }
                if from == AlState::PreOp && to == AlState::SafeOp {
                    self.exchanges = 0;
                    let (outputs, _) = self.process_data_sms();
                    self.outputs.clear();
                    self.outputs
                        .reserve(outputs.map_or(0, |sm| sm.buffer().len()));
                }
                self.memory[status] = to as u8;
            }
            Err(code) => {
                self.memory[status] |= AL_ERROR;
                write_le(&mut self.memory, AL_STATUS_CODE, &code.to_le_bytes());
            }
        }
    }

    /// The ESC's own conditions for a transition, then the application's.
    fn check_transition(&mut self, from: AlState, to: AlState) -> Result<(), u16> {
        if from == AlState::Init && to == AlState::PreOp && !self.mailbox_configured() {
            return Err(INVALID_MAILBOX_CONFIGURATION);
        }
        let (outputs, inputs) = self.process_data_sms();
        let len = |sm: Option<SyncManager>| sm.map_or(0, |sm| sm.len as usize);
        self.app.request_state(from, to, len(outputs), len(inputs))
    }

    /// SM0 and SM1 are the mailboxes the SII describes.
    fn mailbox_configured(&self) -> bool {
        let is = |index: u16, start: u16, master_writes: bool| {
            SyncManager::at(&self.memory, index).is_some_and(|sm| {
                sm.mailbox
                    && sm.master_writes == master_writes
                    && sm.start == u32::from(start)
                    && sm.len == u32::from(sii::MAILBOX_SIZE)
            })
        };
        is(0, sii::MAILBOX_OUT_START, true) && is(1, sii::MAILBOX_IN_START, false)
    }

    /// The enabled buffered SyncManagers for outputs (master writes) and inputs.
    fn process_data_sms(&self) -> (Option<SyncManager>, Option<SyncManager>) {
        let find = |writes: bool| {
            sync_managers(&self.memory).find(|sm| !sm.mailbox && sm.master_writes == writes)
        };
        (find(true), find(false))
    }

    /// Takes a request out of the receive mailbox (once the previous response is out)
    /// and puts a pending response into the empty send mailbox.
    fn serve_mailbox(&mut self) {
        let state = self.al_state();
        if state == AlState::Init || !self.mailbox_configured() {
            return;
        }
        let (Some(receive), Some(send)) = (
            SyncManager::at(&self.memory, 0),
            SyncManager::at(&self.memory, 1),
        ) else {
            return;
        };
        let full =
            |memory: &[u8], sm: &SyncManager| memory[usize::from(sm.status)] & SM_MAILBOX_FULL != 0;
        if self.pending_response.is_none() && full(&self.memory, &receive) {
            let request = self.memory[receive.buffer()].to_vec();
            self.memory[usize::from(receive.status)] &= !SM_MAILBOX_FULL;
            self.pending_response =
                self.mailbox
                    .request(&request, self.app.as_mut(), state, send.len as usize);
        }
        if !full(&self.memory, &send)
            && let Some(response) = self.pending_response.take()
        {
            let buffer = &mut self.memory[send.buffer()];
            let len = response.len().min(buffer.len());
            buffer[..len].copy_from_slice(&response[..len]);
            buffer[len..].fill(0);
            self.memory[usize::from(send.status)] |= SM_MAILBOX_FULL;
        }
    }

    /// One process-data exchange with the application (SAFE-OP and OP).
    fn exchange(&mut self) {
        let state = self.al_state();
        if !matches!(state, AlState::SafeOp | AlState::Op) {
            return;
        }
        let (outputs, inputs) = self.process_data_sms();
        let range = |sm: Option<SyncManager>| sm.map_or(0..0, |sm| sm.buffer());
        self.outputs.clear();
        self.outputs.extend_from_slice(&self.memory[range(outputs)]);
        let cycle = self.exchanges;
        self.exchanges += 1;
        let inputs = &mut self.memory[range(inputs)];
        self.app
            .exchange(&self.outputs, state == AlState::Op, inputs, cycle);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io_device::IoDevice;

    const TIMING: FrameTiming = FrameTiming {
        arrival: 0,
        returned: None,
    };

    fn esc() -> Esc {
        Esc::new(Box::new(IoDevice::new(1)), false, Some(0), ReadSize::Bytes8)
    }

    fn write(esc: &mut Esc, address: u16, data: &[u8]) -> Access {
        let mut data = data.to_vec();
        let op = PhysicalOp {
            read: ReadMode::None,
            write: true,
        };
        let access = esc.physical(op, address, &mut data, TIMING);
        esc.end_of_frame();
        access
    }

    fn read(esc: &mut Esc, address: u16, len: usize) -> (Access, Vec<u8>) {
        let mut data = vec![0; len];
        let op = PhysicalOp {
            read: ReadMode::Replace,
            write: false,
        };
        let access = esc.physical(op, address, &mut data, TIMING);
        esc.end_of_frame();
        (access, data)
    }

    /// SyncManager register block: start, length, control, status, activate, PDI control.
    fn sm(start: u16, len: u16, control: u8) -> Vec<u8> {
        let mut sm = start.to_le_bytes().to_vec();
        sm.extend_from_slice(&len.to_le_bytes());
        sm.extend_from_slice(&[control, 0, 1, 0]);
        sm
    }

    fn al_status(esc: &mut Esc) -> (u8, u16) {
        let (_, status) = read(esc, AL_STATUS, 6);
        (status[0], u16::from_le_bytes([status[4], status[5]]))
    }

    #[test]
    fn al_state_machine_refuses_and_acknowledges() {
        let mut esc = esc();
        // INIT -> SAFE-OP is not a valid transition.
        write(&mut esc, AL_CONTROL, &[0x04, 0]);
        assert_eq!(al_status(&mut esc), (0x11, 0x0011));
        // Without acknowledge a new request is ignored; with it the error clears.
        write(&mut esc, AL_CONTROL, &[0x02, 0]);
        assert_eq!(al_status(&mut esc), (0x11, 0x0011));
        // PRE-OP needs the mailbox SyncManagers.
        write(&mut esc, AL_CONTROL, &[0x12, 0]);
        assert_eq!(al_status(&mut esc), (0x11, 0x0016));
        write(
            &mut esc,
            SM_BASE,
            &sm(sii::MAILBOX_OUT_START, sii::MAILBOX_SIZE, 0x26),
        );
        write(
            &mut esc,
            SM_BASE + 8,
            &sm(sii::MAILBOX_IN_START, sii::MAILBOX_SIZE, 0x22),
        );
        write(&mut esc, AL_CONTROL, &[0x12, 0]);
        assert_eq!(al_status(&mut esc), (0x02, 0));
        assert_eq!(esc.al_state(), AlState::PreOp);
        // The application refuses SAFE-OP without process data SyncManagers.
        write(&mut esc, AL_CONTROL, &[0x04, 0]);
        assert_eq!(al_status(&mut esc), (0x12, 0x001D));
        write(&mut esc, SM_BASE + 16, &sm(sii::OUTPUTS_START, 4, 0x64));
        write(&mut esc, SM_BASE + 24, &sm(sii::INPUTS_START, 6, 0x20));
        write(&mut esc, AL_CONTROL, &[0x14, 0]);
        assert_eq!(al_status(&mut esc), (0x04, 0));
        write(&mut esc, AL_CONTROL, &[0x01, 0]);
        assert_eq!(al_status(&mut esc), (0x01, 0));
    }

    #[test]
    fn mailbox_sync_managers() {
        let mut esc = esc();
        write(
            &mut esc,
            SM_BASE,
            &sm(sii::MAILBOX_OUT_START, sii::MAILBOX_SIZE, 0x26),
        );
        write(
            &mut esc,
            SM_BASE + 8,
            &sm(sii::MAILBOX_IN_START, sii::MAILBOX_SIZE, 0x22),
        );
        // The send mailbox is empty: not readable; the receive mailbox is not readable.
        assert_eq!(
            read(&mut esc, sii::MAILBOX_IN_START, 128).0,
            Access::default()
        );
        assert_eq!(
            read(&mut esc, sii::MAILBOX_OUT_START, 4).0,
            Access::default()
        );
        // In INIT the request is not served: the receive mailbox stays full.
        let mut request = vec![10, 0, 0, 0, 0, 0x13, 0x00, 0x20, 0x40, 0x18, 0x10, 4];
        request.resize(128, 0);
        assert!(write(&mut esc, sii::MAILBOX_OUT_START, &request).written);
        assert_eq!(read(&mut esc, SM_BASE + 5, 1).1, [SM_MAILBOX_FULL]);
        assert_eq!(
            write(&mut esc, sii::MAILBOX_OUT_START, &request),
            Access::default()
        );
        // In PRE-OP it is: the response (serial number 1) waits in the send mailbox.
        write(&mut esc, AL_CONTROL, &[0x02, 0]);
        assert_eq!(read(&mut esc, SM_BASE + 5, 1).1, [0]);
        assert_eq!(read(&mut esc, SM_BASE + 13, 1).1, [SM_MAILBOX_FULL]);
        // Not writable by the master; a read short of the last byte leaves it full.
        assert_eq!(
            write(&mut esc, sii::MAILBOX_IN_START, &[0]),
            Access::default()
        );
        let (access, head) = read(&mut esc, sii::MAILBOX_IN_START, 16);
        assert!(access.read);
        assert_eq!(&head[6..16], &[0x00, 0x30, 0x43, 0x18, 0x10, 4, 1, 0, 0, 0]);
        assert_eq!(read(&mut esc, SM_BASE + 13, 1).1, [SM_MAILBOX_FULL]);
        let (access, _) = read(&mut esc, sii::MAILBOX_IN_START, 128);
        assert!(access.read);
        assert_eq!(read(&mut esc, SM_BASE + 13, 1).1, [0]);
        // Process data areas are closed before SAFE-OP.
        write(&mut esc, SM_BASE + 24, &sm(sii::INPUTS_START, 6, 0x20));
        assert_eq!(read(&mut esc, sii::INPUTS_START, 6).0, Access::default());
        assert!(
            read(&mut esc, sii::INPUTS_START + 6, 2).0.read,
            "RAM after SM3"
        );
    }
}
