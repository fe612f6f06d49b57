//! The SubDevice Information Interface (SII, ETG.1000.6 §5.4 and ETG.2010): the EEPROM
//! image of an emulated CiA-402 device and the ESC's EEPROM interface registers
//! 0x0500..=0x050F through which the master reads (and writes) it.
//!
//! Image layout, in 16-bit words: 0x00..=0x07 ESC configuration (PDI control, station
//! alias at word 4, CRC-8 checksum at word 7), 0x08..=0x0F identity, 0x18..=0x1C standard
//! mailbox offsets/sizes and supported protocols, 0x3E size, 0x3F version, and from word
//! 0x40 the categories: strings, general, FMMU, SyncManager, end.

use super::application::Identity;

/// Word address of the configured station alias.
pub const ALIAS_WORD: usize = 4;
/// Physical start address of the receive mailbox (SM0, master -> device).
pub const MAILBOX_OUT_START: u16 = 0x1000;
/// Physical start address of the send mailbox (SM1, device -> master).
pub const MAILBOX_IN_START: u16 = 0x1080;
/// Size of each mailbox, bytes.
pub const MAILBOX_SIZE: u16 = 128;
/// Physical start address of the outputs (SM2, RxPDO image).
pub const OUTPUTS_START: u16 = 0x1100;
/// Physical start address of the inputs (SM3, TxPDO image).
pub const INPUTS_START: u16 = 0x1800;

/// SII category types (ETG.2010 Table 4).
const CATEGORY_STRINGS: u16 = 10;
const CATEGORY_GENERAL: u16 = 30;
const CATEGORY_FMMU: u16 = 40;
const CATEGORY_SYNC_MANAGER: u16 = 41;
const CATEGORY_END: u16 = 0xFFFF;

/// Mailbox protocols word (0x1C): CoE.
const MAILBOX_PROTOCOL_COE: u16 = 0x0004;
/// General category CoE details: SDO, PDO assignment, PDO configuration, complete access.
/// SDO information is not offered.
const COE_DETAILS: u8 = 0x01 | 0x04 | 0x08 | 0x20;
/// PDI control word 0: 8-bit asynchronous microcontroller interface.
const PDI_TYPE_ASYNC_8BIT: u16 = 0x0008;

/// SyncManager control bytes (register 0x0804): mode bits 0..1 (0b10 mailbox, 0b00
/// buffered), direction bits 2..3 (0b01 master writes), bit 5 PDI interrupt, bit 6
/// watchdog.
const SM_CONTROL_MAILBOX_OUT: u8 = 0x26;
const SM_CONTROL_MAILBOX_IN: u8 = 0x22;
const SM_CONTROL_OUTPUTS: u8 = 0x64;
const SM_CONTROL_INPUTS: u8 = 0x20;

/// The SII EEPROM image as bytes (little-endian words).
pub fn image(identity: &Identity, outputs_len: usize, inputs_len: usize) -> Vec<u8> {
    let mut words = vec![0u16; 0x40];
    words[0] = PDI_TYPE_ASYNC_8BIT;
    put_u32(&mut words, 0x08, identity.vendor_id);
    put_u32(&mut words, 0x0A, identity.product_code);
    put_u32(&mut words, 0x0C, identity.revision);
    put_u32(&mut words, 0x0E, identity.serial);
    words[0x18] = MAILBOX_OUT_START;
    words[0x19] = MAILBOX_SIZE;
    words[0x1A] = MAILBOX_IN_START;
    words[0x1B] = MAILBOX_SIZE;
    words[0x1C] = MAILBOX_PROTOCOL_COE;
    words[0x3F] = 1;
    let mut bytes: Vec<u8> = words.iter().flat_map(|w| w.to_le_bytes()).collect();

    // Strings: count, then length-prefixed ASCII strings; string 1 is the device name.
    let name: Vec<u8> = identity
        .name
        .bytes()
        .map(|b| if b.is_ascii() { b } else { b'?' })
        .take(255)
        .collect();
    let mut strings = vec![1, name.len() as u8];
    strings.extend_from_slice(&name);
    push_category(&mut bytes, CATEGORY_STRINGS, &strings);

    // General: group/image/order/name string indices, CoE details, flags, ports.
    let mut general = [0u8; 32];
    general[2] = 1; // order string: the device name (what masters show as its name)
    general[3] = 1; // name string
    general[5] = COE_DETAILS;
    push_category(&mut bytes, CATEGORY_GENERAL, &general);

    // FMMU usage: FMMU0 outputs, FMMU1 inputs, FMMU2 mailbox state.
    push_category(&mut bytes, CATEGORY_FMMU, &[0x01, 0x02, 0x03, 0x00]);

    let mut sync_managers = Vec::with_capacity(32);
    for (start, len, control, usage) in [
        (MAILBOX_OUT_START, MAILBOX_SIZE, SM_CONTROL_MAILBOX_OUT, 1u8),
        (MAILBOX_IN_START, MAILBOX_SIZE, SM_CONTROL_MAILBOX_IN, 2),
        (OUTPUTS_START, outputs_len as u16, SM_CONTROL_OUTPUTS, 3),
        (INPUTS_START, inputs_len as u16, SM_CONTROL_INPUTS, 4),
    ] {
        sync_managers.extend_from_slice(&start.to_le_bytes());
        sync_managers.extend_from_slice(&len.to_le_bytes());
        sync_managers.extend_from_slice(&[control, 0, 0x01, usage]);
    }
    push_category(&mut bytes, CATEGORY_SYNC_MANAGER, &sync_managers);
    bytes.extend_from_slice(&CATEGORY_END.to_le_bytes());
    bytes.extend_from_slice(&[0xFF, 0xFF]);

    // Size word: EEPROM size in KiBit minus 1, at least 2 KiBit.
    let kibit = (bytes.len() * 8).div_ceil(1024).max(2);
    bytes[0x3E * 2..0x3E * 2 + 2].copy_from_slice(&((kibit - 1) as u16).to_le_bytes());
    let checksum = crc8(&bytes[..14]);
    bytes[14] = checksum;
    bytes
}

fn put_u32(words: &mut [u16], at: usize, value: u32) {
    words[at] = value as u16;
    words[at + 1] = (value >> 16) as u16;
}

/// Appends category `kind` with `data` padded to whole words.
fn push_category(bytes: &mut Vec<u8>, kind: u16, data: &[u8]) {
    let words = data.len().div_ceil(2);
    bytes.extend_from_slice(&kind.to_le_bytes());
    bytes.extend_from_slice(&(words as u16).to_le_bytes());
    bytes.extend_from_slice(data);
    bytes.resize(bytes.len() + words * 2 - data.len(), 0);
}

/// The SII checksum: CRC-8, polynomial 0x07, initial value 0xFF, over words 0..=6.
pub fn crc8(data: &[u8]) -> u8 {
    data.iter().fold(0xFF, |crc, &byte| {
        (0..8).fold(crc ^ byte, |c, _| {
            if c & 0x80 != 0 {
                (c << 1) ^ 0x07
            } else {
                c << 1
            }
        })
    })
}

/// SII control/status (0x0502) bits: low byte.
const CONTROL_WRITE_ENABLE: u8 = 0x01;
const CONTROL_READ_8_BYTES: u8 = 0x40;
/// SII control/status high byte (0x0503).
const COMMAND_READ: u8 = 0x01;
const COMMAND_WRITE: u8 = 0x02;
const COMMAND_RELOAD: u8 = 0x04;
const STATUS_COMMAND_ERROR: u8 = 0x20;
/// SII configuration (0x0500) bit 0: the PDI owns the EEPROM interface.
const CONFIG_PDI_OWNS: u8 = 0x01;

/// Bytes one read command loads into the data registers 0x0508.. (4 or 8).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ReadSize {
    Bytes4,
    Bytes8,
}

/// The EEPROM behind the SII interface registers.
#[derive(Debug, Clone)]
pub struct Eeprom {
    bytes: Vec<u8>,
    read_size: ReadSize,
}

/// What an SII command changed beyond the interface registers.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CommandEffect {
    None,
    /// A reload command: the ESC reloads its configuration (station alias) from the image.
    Reload,
}

impl Eeprom {
    /// An EEPROM holding `bytes`; reads load `read_size` bytes at a time.
    pub fn new(bytes: Vec<u8>, read_size: ReadSize) -> Eeprom {
        Eeprom { bytes, read_size }
    }

    /// Word `address` of the image; 0xFFFF (erased) beyond its end.
    pub fn word(&self, address: usize) -> u16 {
        let byte = |i: usize| self.bytes.get(i).copied().unwrap_or(0xFF);
        u16::from_le_bytes([byte(address * 2), byte(address * 2 + 1)])
    }

    /// The initial value of the control/status register 0x0502 (read size bit).
    pub fn control_register(&self) -> u8 {
        match self.read_size {
            ReadSize::Bytes4 => 0,
            ReadSize::Bytes8 => CONTROL_READ_8_BYTES,
        }
    }

    /// Executes the command the master just wrote to 0x0503. `registers` is the
    /// interface block 0x0500..=0x050F of ESC memory (already holding the written
    /// bytes); commands complete at once, so busy (0x0503 bit 7) never reads back set.
    /// A command while the PDI owns the interface, an invalid combination of command
    /// bits or a write without write enable sets the command error bit.
    pub fn command(&mut self, registers: &mut [u8; 16]) -> CommandEffect {
        let command = registers[3] & (COMMAND_READ | COMMAND_WRITE | COMMAND_RELOAD);
        let write_enabled = registers[2] & CONTROL_WRITE_ENABLE != 0;
        registers[3] &= !(COMMAND_READ | COMMAND_WRITE | COMMAND_RELOAD | STATUS_COMMAND_ERROR);
        registers[2] = self.control_register();
        if command == 0 {
            return CommandEffect::None;
        }
        let address =
            u32::from_le_bytes([registers[4], registers[5], registers[6], registers[7]]) as usize;
        let owned_by_pdi = registers[0] & CONFIG_PDI_OWNS != 0;
        match command {
            _ if owned_by_pdi => registers[3] |= STATUS_COMMAND_ERROR,
            COMMAND_READ => {
                let len = match self.read_size {
                    ReadSize::Bytes4 => 4,
                    ReadSize::Bytes8 => 8,
                };
                for (i, out) in registers[8..8 + len].iter_mut().enumerate() {
                    *out = self.bytes.get(address * 2 + i).copied().unwrap_or(0xFF);
                }
            }
            COMMAND_WRITE if write_enabled && address * 2 + 1 < self.bytes.len() => {
                self.bytes[address * 2] = registers[8];
                self.bytes[address * 2 + 1] = registers[9];
            }
            COMMAND_RELOAD => return CommandEffect::Reload,
            _ => registers[3] |= STATUS_COMMAND_ERROR,
        }
        CommandEffect::None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn identity() -> Identity {
        Identity {
            vendor_id: 0x1122_3344,
            product_code: 0x5566_7788,
            revision: 3,
            serial: 42,
            name: "Drive".into(),
        }
    }

    #[test]
    fn image_layout() {
        let bytes = image(&identity(), 12, 14);
        let eeprom = Eeprom::new(bytes.clone(), ReadSize::Bytes8);
        assert_eq!(eeprom.word(0x08), 0x3344);
        assert_eq!(eeprom.word(0x09), 0x1122);
        assert_eq!(eeprom.word(0x0E), 42);
        assert_eq!(eeprom.word(0x18), MAILBOX_OUT_START);
        assert_eq!(eeprom.word(0x1B), MAILBOX_SIZE);
        assert_eq!(eeprom.word(0x1C), 0x0004);
        assert_eq!(bytes[14], crc8(&bytes[..14]));
        // CRC-8 (0x07, init 0xFF) of "123456789", and of a real device's words 0..=6.
        assert_eq!(crc8(b"123456789"), 0xFB);
        assert_eq!(crc8(&[4, 1, 0, 0, 0, 0, 0xFF, 0, 0, 0, 0, 0, 0, 0]), 0xE2);
        // First category: strings, 4 words: count 1, length 5, "Drive", padding.
        assert_eq!(eeprom.word(0x40), 10);
        assert_eq!(eeprom.word(0x41), 4);
        assert_eq!(&bytes[0x84..0x8B], &[1, 5, b'D', b'r', b'i', b'v', b'e']);
        // Then general (16 words), FMMU (2), SyncManager (16), end.
        assert_eq!(eeprom.word(0x46), 30);
        assert_eq!(eeprom.word(0x47), 16);
        assert_eq!(eeprom.word(0x58), 40);
        assert_eq!(eeprom.word(0x5C), 41);
        assert_eq!(eeprom.word(0x5D), 16);
        // SM2: outputs at 0x1100, 12 bytes, buffered, master writes.
        let sm2 = 0x5E * 2 + 16;
        assert_eq!(&bytes[sm2..sm2 + 8], &[0x00, 0x11, 12, 0, 0x64, 0, 1, 3]);
        assert_eq!(eeprom.word(0x6E), 0xFFFF);
        assert_eq!(eeprom.word(0x7FFF), 0xFFFF, "erased beyond the image");
    }

    #[test]
    fn interface_commands() {
        let mut eeprom = Eeprom::new(image(&identity(), 0, 0), ReadSize::Bytes4);
        let mut regs = [0u8; 16];
        regs[3] = COMMAND_READ;
        regs[4] = 0x08;
        assert_eq!(eeprom.command(&mut regs), CommandEffect::None);
        assert_eq!(&regs[8..12], &[0x44, 0x33, 0x22, 0x11]);
        assert_eq!(
            &regs[12..16],
            &[0; 4],
            "4-byte reads leave the upper data alone"
        );
        assert_eq!(regs[3], 0);

        // A write without write enable fails, with it succeeds.
        regs[3] = COMMAND_WRITE;
        regs[4] = ALIAS_WORD as u8;
        regs[8] = 0x34;
        regs[9] = 0x12;
        eeprom.command(&mut regs);
        assert_eq!(regs[3], STATUS_COMMAND_ERROR);
        assert_eq!(eeprom.word(ALIAS_WORD), 0);
        regs[2] = CONTROL_WRITE_ENABLE;
        regs[3] = COMMAND_WRITE;
        eeprom.command(&mut regs);
        assert_eq!(regs[3], 0);
        assert_eq!(regs[2], 0, "write enable clears after the command");
        assert_eq!(eeprom.word(ALIAS_WORD), 0x1234);

        // While the PDI owns the interface every command fails.
        regs[0] = CONFIG_PDI_OWNS;
        regs[3] = COMMAND_READ;
        eeprom.command(&mut regs);
        assert_eq!(regs[3], STATUS_COMMAND_ERROR);

        regs[0] = 0;
        regs[3] = COMMAND_RELOAD;
        assert_eq!(eeprom.command(&mut regs), CommandEffect::Reload);
        regs[3] = COMMAND_READ | COMMAND_WRITE;
        eeprom.command(&mut regs);
        assert_eq!(regs[3], STATUS_COMMAND_ERROR);
    }
}
