//! The ESC register map (ETG.1000.4 §6, ESC datasheet section II): addresses, the
//! capabilities this ESC reports, and which bytes exist and which bits the EtherCAT side
//! may write. Process RAM follows the registers at 0x1000.

/// ESC type (0x0000, UNSIGNED8).
pub const TYPE: u16 = 0x0000;
/// ESC revision (0x0001, UNSIGNED8).
pub const REVISION: u16 = 0x0001;
/// ESC build (0x0002, UNSIGNED16).
pub const BUILD: u16 = 0x0002;
/// Number of supported FMMUs (0x0004, UNSIGNED8).
pub const FMMU_COUNT: u16 = 0x0004;
/// Number of supported SyncManagers (0x0005, UNSIGNED8).
pub const SM_COUNT: u16 = 0x0005;
/// Process RAM size in KiB (0x0006, UNSIGNED8).
pub const RAM_SIZE: u16 = 0x0006;
/// Port descriptor (0x0007): 2 bits per port, 0b11 = MII/RMII.
pub const PORT_DESCRIPTOR: u16 = 0x0007;
/// ESC features supported (0x0008, UNSIGNED16).
pub const FEATURES: u16 = 0x0008;
/// Configured station address (0x0010, UNSIGNED16), set by the master.
pub const STATION_ADDRESS: u16 = 0x0010;
/// Configured station alias (0x0012, UNSIGNED16), loaded from SII word 4.
pub const STATION_ALIAS: u16 = 0x0012;
/// DL control (0x0100, UNSIGNED32); bit 24 enables the station alias for FPxx.
pub const DL_CONTROL: u16 = 0x0100;
/// DL status (0x0110, UNSIGNED16).
pub const DL_STATUS: u16 = 0x0110;
/// AL control (0x0120, UNSIGNED16): requested state (bits 0..3), error acknowledge (bit 4).
pub const AL_CONTROL: u16 = 0x0120;
/// AL status (0x0130, UNSIGNED16): state (bits 0..3), error indication (bit 4).
pub const AL_STATUS: u16 = 0x0130;
/// AL status code (0x0134, UNSIGNED16).
pub const AL_STATUS_CODE: u16 = 0x0134;
/// PDI control (0x0140, UNSIGNED8), loaded from SII word 0.
pub const PDI_CONTROL: u16 = 0x0140;
/// Watchdog divider (0x0400, UNSIGNED16), in 40 ns units minus 2.
pub const WATCHDOG_DIVIDER: u16 = 0x0400;
/// PDI watchdog time (0x0410, UNSIGNED16), in watchdog divider units.
pub const WATCHDOG_PDI: u16 = 0x0410;
/// Process data (SyncManager) watchdog time (0x0420, UNSIGNED16).
pub const WATCHDOG_PROCESS_DATA: u16 = 0x0420;
/// Process data watchdog status (0x0440): bit 0 = 1 while not expired.
pub const WATCHDOG_STATUS: u16 = 0x0440;
/// SII EEPROM interface (0x0500..=0x050F), see [`super::sii`].
pub const SII_CONFIG: u16 = 0x0500;
/// First FMMU (0x0600); FMMU n is at `FMMU_BASE + 16 n`.
pub const FMMU_BASE: u16 = 0x0600;
/// Bytes per FMMU register set.
pub const FMMU_LEN: u16 = 16;
/// First SyncManager (0x0800); SM n is at `SM_BASE + 8 n`.
pub const SM_BASE: u16 = 0x0800;
/// Bytes per SyncManager register set.
pub const SM_LEN: u16 = 8;
/// First byte of the distributed clocks registers.
pub const DC_FIRST: u16 = 0x0900;
/// Last byte of the distributed clocks registers.
pub const DC_LAST: u16 = 0x09FF;
/// First byte of process RAM.
pub const RAM_START: u16 = 0x1000;

/// FMMUs this ESC has.
pub const FMMUS: u16 = 8;
/// SyncManagers this ESC has.
pub const SYNC_MANAGERS: u16 = 8;
/// Process RAM, KiB (0x1000..0x3000).
pub const RAM_KIB: u16 = 8;

/// ESC feature bit 2: distributed clocks supported.
pub const FEATURE_DC: u16 = 1 << 2;
/// ESC feature bit 3: 64-bit DC system time.
pub const FEATURE_DC_64: u16 = 1 << 3;
/// ESC feature bit 8: enhanced DC SYNC activation.
pub const FEATURE_DC_SYNC: u16 = 1 << 8;

/// The bits of byte `address` the EtherCAT side may write, or `None` when the byte does
/// not exist (an access that touches only such bytes leaves the working counter
/// unchanged). `dc`: the ESC has distributed clocks.
pub fn ecat_write_mask(address: u16, dc: bool) -> Option<u8> {
    let fmmu_end = FMMU_BASE + FMMUS * FMMU_LEN;
    let sm_end = SM_BASE + SYNC_MANAGERS * SM_LEN;
    let ram_end = RAM_START as u32 + RAM_KIB as u32 * 1024;
    Some(match address {
        0x0000..=0x000F => 0,
        0x0010..=0x0011 => 0xFF,
        0x0012..=0x0013 => 0,
        0x0100..=0x0103 | 0x0108..=0x0109 => 0xFF,
        0x0110..=0x0111 | 0x0130..=0x0135 | 0x0140..=0x0141 | 0x0150..=0x0153 => 0,
        0x0120..=0x0121 => 0xFF,
        0x0200..=0x0201 => 0xFF,
        0x0204..=0x0207 | 0x0210..=0x0211 | 0x0220..=0x0223 => 0,
        // Error counters: a write clears them, and they never count here.
        0x0300..=0x0313 => 0,
        0x0400..=0x0401 | 0x0410..=0x0411 | 0x0420..=0x0421 => 0xFF,
        0x0440..=0x0443 => 0,
        // SII: owner and reset-access bits; write enable; command bits; address; data.
        0x0500 => 0x03,
        0x0501 => 0,
        0x0502 => 0x01,
        0x0503 => 0x07,
        0x0504..=0x050F => 0xFF,
        a if (FMMU_BASE..fmmu_end).contains(&a) => 0xFF,
        a if (SM_BASE..sm_end).contains(&a) => match (a - SM_BASE) % SM_LEN {
            0..=4 => 0xFF,
            // Activate: enable, repeat request, latch events.
            6 => 0xC3,
            // Status and PDI control belong to the ESC and its application.
            _ => 0,
        },
        a if (DC_FIRST..=DC_LAST).contains(&a) => {
            if !dc {
                return None;
            }
            match a {
                // Port receive times (a write latches them), system time (a write feeds
                // the time control loop), receive time of the processing unit.
                0x0900..=0x091F => 0,
                0x0920..=0x092B => 0xFF,
                0x092C..=0x092F => 0,
                0x0930..=0x0931 | 0x0934..=0x0935 => 0xFF,
                0x0932..=0x0933 => 0,
                0x0980..=0x0981 => 0xFF,
                0x0982..=0x0984 | 0x098E..=0x098F => 0,
                0x0990..=0x0997 => 0xFF,
                0x0998..=0x099F => 0,
                0x09A0..=0x09A7 => 0xFF,
                _ => return None,
            }
        }
        a if (RAM_START as u32..ram_end).contains(&(a as u32)) => 0xFF,
        _ => return None,
    })
}

/// `N` bytes of ESC memory from `address` (bytes past the end of `memory` read as 0).
fn bytes<const N: usize>(memory: &[u8], address: u16) -> [u8; N] {
    let mut out = [0u8; N];
    for (i, byte) in out.iter_mut().enumerate() {
        *byte = memory.get(usize::from(address) + i).copied().unwrap_or(0);
    }
    out
}

/// The little-endian UNSIGNED16 at `address`.
pub fn read_u16(memory: &[u8], address: u16) -> u16 {
    u16::from_le_bytes(bytes(memory, address))
}

/// The little-endian UNSIGNED32 at `address`.
pub fn read_u32(memory: &[u8], address: u16) -> u32 {
    u32::from_le_bytes(bytes(memory, address))
}

/// The little-endian UNSIGNED64 at `address`.
pub fn read_u64(memory: &[u8], address: u16) -> u64 {
    u64::from_le_bytes(bytes(memory, address))
}

/// Stores `data` at `address` (bytes past the end of `memory` are dropped).
pub fn write_le(memory: &mut [u8], address: u16, data: &[u8]) {
    let start = usize::from(address).min(memory.len());
    let end = (start + data.len()).min(memory.len());
    memory[start..end].copy_from_slice(&data[..end - start]);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn map_matches_the_capabilities() {
        assert_eq!(ecat_write_mask(TYPE, true), Some(0));
        assert_eq!(ecat_write_mask(STATION_ADDRESS, true), Some(0xFF));
        assert_eq!(ecat_write_mask(AL_STATUS, true), Some(0));
        assert_eq!(ecat_write_mask(0x0680, true), None, "FMMU 8 does not exist");
        assert_eq!(ecat_write_mask(0x0670, true), Some(0xFF));
        assert_eq!(ecat_write_mask(0x0805, true), Some(0), "SM status");
        assert_eq!(ecat_write_mask(0x0840, true), None, "SM 8 does not exist");
        assert_eq!(ecat_write_mask(0x0900, true), Some(0));
        assert_eq!(ecat_write_mask(0x0900, false), None);
        assert_eq!(ecat_write_mask(0x0920, false), None);
        assert_eq!(ecat_write_mask(0x2FFF, true), Some(0xFF));
        assert_eq!(ecat_write_mask(0x3000, true), None);
        assert_eq!(ecat_write_mask(0xFFFF, true), None);
    }
}
