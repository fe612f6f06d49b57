//! Distributed clocks (ETG.1000.4 §6.8, ESC datasheet section I ch. 9) of one ESC.
//!
//! Time base: every instant is nanoseconds on one process-wide monotonic clock
//! ([`now_ns`], `CLOCK_MONOTONIC` through [`Instant`]). Each ESC's local time is that
//! instant plus a per-ESC constant (ESCs power up at different times; none drifts). The
//! bus gives each ESC the instants a frame passes its ports ([`FrameTiming`]): device k of
//! N sees a frame `k` hop delays after the first and, if its port 1 is open, sees it come
//! back `2 (N - 1) - k` hop delays after the first saw it.
//!
//! Registers (all little-endian, in ESC memory):
//! - 0x0900..=0x090F port 0..3 receive times (32 bit, local time), latched by any write
//!   to 0x0900; 0x0918 receive time of the processing unit (64 bit, port 0).
//! - 0x0910 system time (64 bit) = local time + system time offset (0x0920). A write of
//!   a value (by ARMW/FRMW from the reference clock, or any write) feeds the time
//!   control loop: the written time plus the system time delay (0x0928) is compared with
//!   the own system time, the difference is stored in 0x092C (bit 31 set when the own
//!   time is smaller) and the offset corrected by it at once (the clocks do not drift, so
//!   no speed correction is needed; 0x0930..=0x0935 are plain storage).
//! - 0x0980 cycle unit control, 0x0981 activation (bit 0 cyclic operation, bit 1 SYNC0,
//!   bit 2 SYNC1), 0x0990 start time (64 bit; reads back the next SYNC0 pulse while
//!   SYNC0 runs), 0x09A0 SYNC0 cycle time, 0x09A4 SYNC1 cycle time (32 bit, ns).

use std::sync::OnceLock;
use std::time::Instant;

use super::registers::{read_u32, read_u64, write_le};

const PORT0_RECEIVE_TIME: u16 = 0x0900;
const SYSTEM_TIME: u16 = 0x0910;
const PROCESSING_UNIT_RECEIVE_TIME: u16 = 0x0918;
const SYSTEM_TIME_OFFSET: u16 = 0x0920;
const SYSTEM_TIME_DELAY: u16 = 0x0928;
const SYSTEM_TIME_DIFFERENCE: u16 = 0x092C;
const SYNC_ACTIVATION: u16 = 0x0981;
const START_TIME: u16 = 0x0990;
const SYNC0_CYCLE_TIME: u16 = 0x09A0;

/// Activation bits: cyclic operation and SYNC0 generation.
const ACTIVATE_CYCLIC: u8 = 0x01;
const ACTIVATE_SYNC0: u8 = 0x02;

/// Nanoseconds since the first call, on the monotonic clock shared by all ESCs.
pub fn now_ns() -> u64 {
    static EPOCH: OnceLock<Instant> = OnceLock::new();
    EPOCH.get_or_init(Instant::now).elapsed().as_nanos() as u64
}

/// When one frame passes one ESC, ns on the [`now_ns`] time base.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FrameTiming {
    /// The frame's first bit enters port 0.
    pub arrival: u64,
    /// The frame comes back through port 1; `None` when port 1 is closed (last ESC).
    pub returned: Option<u64>,
}

/// The DC unit of one ESC.
#[derive(Debug, Clone)]
pub struct DcUnit {
    /// Local time minus the instant, ns (wrapping).
    local_offset: u64,
    /// Start time of cyclic operation as last written to 0x0990.
    start_time: u64,
}

impl DcUnit {
    /// The DC unit of the ESC powered up `power_on` ns before the time base's origin.
    pub fn new(power_on: u64) -> DcUnit {
        DcUnit {
            local_offset: power_on,
            start_time: 0,
        }
    }

    fn local_time(&self, instant: u64) -> u64 {
        instant.wrapping_add(self.local_offset)
    }

    fn system_time(&self, memory: &[u8], instant: u64) -> u64 {
        self.local_time(instant)
            .wrapping_add(read_u64(memory, SYSTEM_TIME_OFFSET))
    }

    /// Updates the registers whose value depends on time (system time, next SYNC0
    /// pulse) before the master reads them at `instant`.
    pub fn refresh(&self, memory: &mut [u8], instant: u64) {
        let system_time = self.system_time(memory, instant);
        write_le(memory, SYSTEM_TIME, &system_time.to_le_bytes());
        let cycle = u64::from(read_u32(memory, SYNC0_CYCLE_TIME));
        let active = memory[usize::from(SYNC_ACTIVATION)] & (ACTIVATE_CYCLIC | ACTIVATE_SYNC0)
            == ACTIVATE_CYCLIC | ACTIVATE_SYNC0;
        let start = if active && cycle > 0 && system_time >= self.start_time {
            self.start_time + ((system_time - self.start_time) / cycle + 1) * cycle
        } else {
            self.start_time
        };
        write_le(memory, START_TIME, &start.to_le_bytes());
    }

    /// Side effects of the master writing `data` at `address` (the bytes it may write
    /// are already in `memory`).
    pub fn written(&mut self, memory: &mut [u8], address: u16, data: &[u8], timing: FrameTiming) {
        let end = u32::from(address) + data.len() as u32;
        let covers = |register: u16, len: u32| {
            u32::from(address) <= u32::from(register) && u32::from(register) + len <= end
        };
        if covers(PORT0_RECEIVE_TIME, 1) {
            let arrival = self.local_time(timing.arrival);
            let returned = timing.returned.map_or(0, |t| self.local_time(t));
            write_le(memory, PORT0_RECEIVE_TIME, &(arrival as u32).to_le_bytes());
            write_le(
                memory,
                PORT0_RECEIVE_TIME + 4,
                &(returned as u32).to_le_bytes(),
            );
            write_le(memory, PORT0_RECEIVE_TIME + 8, &[0; 8]);
            write_le(memory, PROCESSING_UNIT_RECEIVE_TIME, &arrival.to_le_bytes());
        }
        if covers(SYSTEM_TIME, 4) {
            let at = usize::from(SYSTEM_TIME - address);
            let delay = u64::from(read_u32(memory, SYSTEM_TIME_DELAY));
            let own = self.system_time(memory, timing.arrival);
            // A 32-bit write compares the low halves; the difference is signed.
            let difference = if covers(SYSTEM_TIME, 8) {
                let received = u64::from_le_bytes(data[at..at + 8].try_into().unwrap_or([0; 8]));
                received.wrapping_add(delay).wrapping_sub(own) as i64
            } else {
                let received = u32::from_le_bytes(data[at..at + 4].try_into().unwrap_or([0; 4]));
                i64::from(received.wrapping_add(delay as u32).wrapping_sub(own as u32) as i32)
            };
            let offset = read_u64(memory, SYSTEM_TIME_OFFSET).wrapping_add(difference as u64);
            write_le(memory, SYSTEM_TIME_OFFSET, &offset.to_le_bytes());
            let magnitude = difference.unsigned_abs().min(0x7FFF_FFFF) as u32;
            let sign = if difference > 0 { 0x8000_0000 } else { 0 };
            write_le(
                memory,
                SYSTEM_TIME_DIFFERENCE,
                &(magnitude | sign).to_le_bytes(),
            );
        }
        if u32::from(address) < u32::from(START_TIME) + 8 && end > u32::from(START_TIME) {
            self.start_time = read_u64(memory, START_TIME);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn memory() -> Vec<u8> {
        vec![0u8; 0x10000]
    }

    #[test]
    fn latch_system_time_and_control_loop() {
        let mut mem = memory();
        let mut dc = DcUnit::new(5_000);
        let timing = FrameTiming {
            arrival: 1_000,
            returned: Some(1_600),
        };
        dc.written(&mut mem, 0x0900, &[0; 4], timing);
        assert_eq!(read_u32(&mem, 0x0900), 6_000);
        assert_eq!(read_u32(&mem, 0x0904), 6_600);
        assert_eq!(read_u64(&mem, 0x0918), 6_000);

        // Offset 0: system time = local time.
        dc.refresh(&mut mem, 2_000);
        assert_eq!(read_u64(&mem, 0x0910), 7_000);
        // The master writes an offset, then the reference's time arrives 40 ns "late".
        write_le(&mut mem, 0x0920, &1_000u64.to_le_bytes());
        write_le(&mut mem, 0x0928, &40u32.to_le_bytes());
        let received = 8_000u64;
        let timing = FrameTiming {
            arrival: 2_000,
            returned: None,
        };
        dc.written(&mut mem, 0x0910, &received.to_le_bytes(), timing);
        // Own system time was 8_000; the reference says 8_040: 40 ns behind, corrected.
        assert_eq!(read_u32(&mem, 0x092C), 0x8000_0000 | 40);
        assert_eq!(read_u64(&mem, 0x0920), 1_040);
        dc.refresh(&mut mem, 2_000);
        assert_eq!(read_u64(&mem, 0x0910), 8_040);
        // A 32-bit write ahead of the own time corrects downwards.
        dc.written(
            &mut mem,
            0x0910,
            &(8_040u32 - 100 - 40).to_le_bytes(),
            timing,
        );
        assert_eq!(read_u32(&mem, 0x092C), 100);
        assert_eq!(read_u64(&mem, 0x0920), 940);
    }

    #[test]
    fn sync0_start_reads_back_the_next_pulse() {
        let mut mem = memory();
        let mut dc = DcUnit::new(0);
        let timing = FrameTiming {
            arrival: 0,
            returned: None,
        };
        write_le(&mut mem, 0x0990, &10_000u64.to_le_bytes());
        dc.written(&mut mem, 0x0990, &10_000u64.to_le_bytes(), timing);
        write_le(&mut mem, 0x09A0, &1_000u32.to_le_bytes());
        dc.refresh(&mut mem, 12_500);
        assert_eq!(read_u64(&mem, 0x0990), 10_000, "not active yet");
        mem[0x0981] = 0x03;
        dc.refresh(&mut mem, 12_500);
        assert_eq!(read_u64(&mem, 0x0990), 13_000);
        dc.refresh(&mut mem, 9_000);
        assert_eq!(read_u64(&mem, 0x0990), 10_000, "first pulse still ahead");
    }
}
