//! Where each CiA-402 object lies in one drive's process image, from the PDO mapping the
//! drive actually ended up with (read back by SDO after configuration, since a drive may
//! have refused the remap; see `bus`): the SM2 assignment 0x1C12 lists the RxPDOs
//! (outputs), SM3's 0x1C13 the TxPDOs (inputs), and each PDO mapping object its entries
//! in image order.
//!
//! Controlword, target position, statusword and position actual are mandatory; velocity
//! and torque offset, velocity and torque actual and the error code are optional and
//! simply unavailable when not mapped.

use crate::drive::DriveId;
use crate::error::{Error, Result};
use tpj_fieldbus::objects;

/// One entry of a PDO mapping object (`index << 16 | sub_index << 8 | bit_length`);
/// index 0 is padding of `bits` bits.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct MappedEntry {
    pub index: u16,
    pub sub_index: u8,
    pub bits: u8,
}

impl MappedEntry {
    /// The entry a mapping object's subindex value encodes.
    pub fn from_raw(raw: u32) -> MappedEntry {
        MappedEntry {
            index: (raw >> 16) as u16,
            sub_index: (raw >> 8) as u8,
            bits: raw as u8,
        }
    }

    /// The mapping object value of this entry.
    pub fn raw(self) -> u32 {
        u32::from(self.index) << 16 | u32::from(self.sub_index) << 8 | u32::from(self.bits)
    }
}

/// Where one object lies in a drive's inputs or outputs: bit offset from the start of
/// that drive's image and bit length (8, 16 or 32: the object's type size).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Field {
    pub bit_offset: usize,
    pub bits: u8,
}

impl Field {
    /// The field's value, little-endian as EtherCAT transfers it; 0 when `image` is too
    /// short (a layout is checked against the image size when the bus is opened).
    pub fn read(self, image: &[u8]) -> u32 {
        let mut value = 0u64;
        let first = self.bit_offset / 8;
        let last = (self.bit_offset + usize::from(self.bits)).div_ceil(8);
        let Some(bytes) = image.get(first..last) else {
            return 0;
        };
        for (i, &b) in bytes.iter().enumerate() {
            value |= u64::from(b) << (8 * i);
        }
        ((value >> (self.bit_offset % 8)) & mask(self.bits)) as u32
    }

    /// Writes `value` (its low `bits` bits) into the field; nothing when `image` is too
    /// short.
    pub fn write(self, image: &mut [u8], value: u32) {
        let first = self.bit_offset / 8;
        let last = (self.bit_offset + usize::from(self.bits)).div_ceil(8);
        let Some(bytes) = image.get_mut(first..last) else {
            return;
        };
        let shift = self.bit_offset % 8;
        let field_mask = mask(self.bits) << shift;
        let mut word = 0u64;
        for (i, &b) in bytes.iter().enumerate() {
            word |= u64::from(b) << (8 * i);
        }
        word = (word & !field_mask) | ((u64::from(value) << shift) & field_mask);
        for (i, b) in bytes.iter_mut().enumerate() {
            *b = (word >> (8 * i)) as u8;
        }
    }
}

fn mask(bits: u8) -> u64 {
    (1u64 << bits) - 1
}

/// The objects tpj uses in one drive's outputs (RxPDO) and inputs (TxPDO).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct DriveLayout {
    pub controlword: Field,
    pub target_position: Field,
    pub velocity_offset: Option<Field>,
    pub torque_offset: Option<Field>,
    pub statusword: Field,
    pub position_actual: Field,
    pub velocity_actual: Option<Field>,
    pub torque_actual: Option<Field>,
    pub error_code: Option<Field>,
    /// Size of the mapped outputs and inputs, bytes (rounded up).
    pub output_bytes: usize,
    pub input_bytes: usize,
}

/// Object index and bit length of each object tpj looks for, with its name for messages.
struct Wanted {
    index: u16,
    bits: u8,
    name: &'static str,
}

const CONTROLWORD: Wanted = Wanted {
    index: objects::CONTROLWORD,
    bits: 16,
    name: "controlword",
};
const TARGET_POSITION: Wanted = Wanted {
    index: objects::TARGET_POSITION,
    bits: 32,
    name: "target position",
};
const VELOCITY_OFFSET: Wanted = Wanted {
    index: objects::VELOCITY_OFFSET,
    bits: 32,
    name: "velocity offset",
};
const TORQUE_OFFSET: Wanted = Wanted {
    index: objects::TORQUE_OFFSET,
    bits: 16,
    name: "torque offset",
};
const STATUSWORD: Wanted = Wanted {
    index: objects::STATUSWORD,
    bits: 16,
    name: "statusword",
};
const POSITION_ACTUAL: Wanted = Wanted {
    index: objects::POSITION_ACTUAL,
    bits: 32,
    name: "position actual value",
};
const VELOCITY_ACTUAL: Wanted = Wanted {
    index: objects::VELOCITY_ACTUAL,
    bits: 32,
    name: "velocity actual value",
};
const TORQUE_ACTUAL: Wanted = Wanted {
    index: objects::TORQUE_ACTUAL,
    bits: 16,
    name: "torque actual value",
};
const ERROR_CODE: Wanted = Wanted {
    index: objects::ERROR_CODE,
    bits: 16,
    name: "error code",
};

/// Locates `wanted` (subindex 0) among `entries`; `Ok(None)` when it is not mapped, an
/// error naming drive and object when it is mapped with the wrong size.
fn locate(
    drive: &DriveId,
    pdo: &str,
    entries: &[MappedEntry],
    wanted: &Wanted,
) -> Result<Option<Field>> {
    let mut bit_offset = 0usize;
    for e in entries {
        if e.index == wanted.index && e.sub_index == 0 {
            if e.bits != wanted.bits {
                return Err(Error::Drive {
                    drive: drive.clone(),
                    object: Some(wanted.index),
                    detail: format!(
                        "{pdo} maps {:#06x} {} with {} bits; it has {}",
                        wanted.index, wanted.name, e.bits, wanted.bits
                    ),
                });
            }
            return Ok(Some(Field {
                bit_offset,
                bits: e.bits,
            }));
        }
        bit_offset += usize::from(e.bits);
    }
    Ok(None)
}

/// Like [`locate`], but a missing object is an error naming drive and object.
fn require(drive: &DriveId, pdo: &str, entries: &[MappedEntry], wanted: &Wanted) -> Result<Field> {
    locate(drive, pdo, entries, wanted)?.ok_or_else(|| Error::Drive {
        drive: drive.clone(),
        object: Some(wanted.index),
        detail: format!(
            "the {pdo} mapping has no {:#06x} {} (mandatory for CSP)",
            wanted.index, wanted.name
        ),
    })
}

/// Total size of `entries`, bytes, rounded up.
fn image_bytes(entries: &[MappedEntry]) -> usize {
    entries
        .iter()
        .map(|e| usize::from(e.bits))
        .sum::<usize>()
        .div_ceil(8)
}

/// The layout of a drive whose outputs are the RxPDO entries `outputs` and inputs the
/// TxPDO entries `inputs`, each in image order (all assigned PDOs concatenated).
/// `drive` names the drive in errors.
pub fn compute(
    drive: &DriveId,
    outputs: &[MappedEntry],
    inputs: &[MappedEntry],
) -> Result<DriveLayout> {
    const RX: &str = "RxPDO";
    const TX: &str = "TxPDO";
    Ok(DriveLayout {
        controlword: require(drive, RX, outputs, &CONTROLWORD)?,
        target_position: require(drive, RX, outputs, &TARGET_POSITION)?,
        velocity_offset: locate(drive, RX, outputs, &VELOCITY_OFFSET)?,
        torque_offset: locate(drive, RX, outputs, &TORQUE_OFFSET)?,
        statusword: require(drive, TX, inputs, &STATUSWORD)?,
        position_actual: require(drive, TX, inputs, &POSITION_ACTUAL)?,
        velocity_actual: locate(drive, TX, inputs, &VELOCITY_ACTUAL)?,
        torque_actual: locate(drive, TX, inputs, &TORQUE_ACTUAL)?,
        error_code: locate(drive, TX, inputs, &ERROR_CODE)?,
        output_bytes: image_bytes(outputs),
        input_bytes: image_bytes(inputs),
    })
}

impl DriveLayout {
    /// Checks the layout against the process image ethercrab configured for the drive
    /// (`outputs`, `inputs` bytes); an error names the drive when the mapping does not fit.
    pub fn check_image(&self, drive: &DriveId, outputs: usize, inputs: usize) -> Result<()> {
        if self.output_bytes > outputs || self.input_bytes > inputs {
            return Err(Error::Drive {
                drive: drive.clone(),
                object: None,
                detail: format!(
                    "the PDO mapping needs {} output and {} input bytes but the process \
                     image has {outputs} and {inputs}",
                    self.output_bytes, self.input_bytes
                ),
            });
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn drive(index: usize, name: &str) -> DriveId {
        DriveId {
            index,
            name: name.to_string(),
            address: 0x1000 + index as u16,
        }
    }

    fn e(index: u16, bits: u8) -> MappedEntry {
        MappedEntry {
            index,
            sub_index: 0,
            bits,
        }
    }

    #[test]
    fn offsets_follow_the_mapping_order_including_padding() {
        let outputs = [e(0x6040, 16), e(0x607A, 32), e(0x60B2, 16)];
        let inputs = [
            e(0x6041, 16),
            e(0, 8), // padding
            e(0x6061, 8),
            e(0x6064, 32),
            e(0x606C, 32),
        ];
        let l = compute(&drive(0, "D"), &outputs, &inputs).unwrap();
        assert_eq!(l.controlword.bit_offset, 0);
        assert_eq!(l.target_position.bit_offset, 16);
        assert_eq!(l.torque_offset.unwrap().bit_offset, 48);
        assert_eq!(l.velocity_offset, None);
        assert_eq!(l.statusword.bit_offset, 0);
        assert_eq!(l.position_actual.bit_offset, 32);
        assert_eq!(l.velocity_actual.unwrap().bit_offset, 64);
        assert_eq!((l.torque_actual, l.error_code), (None, None));
        assert_eq!((l.output_bytes, l.input_bytes), (8, 12));
        assert!(l.check_image(&drive(0, "D"), 8, 12).is_ok());
        let err = l
            .check_image(&drive(0, "D"), 8, 10)
            .unwrap_err()
            .to_string();
        assert!(err.contains("drive 0"), "{err}");
    }

    #[test]
    fn a_missing_mandatory_object_names_drive_and_object() {
        let outputs = [e(0x6040, 16), e(0x607A, 32)];
        let inputs = [e(0x6041, 16), e(0x606C, 32)];
        let err = compute(&drive(3, "X"), &outputs, &inputs)
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("drive 3 (X at 0x1003)") && err.contains("0x6064"),
            "{err}"
        );
        let err = compute(&drive(3, "X"), &outputs[..1], &inputs)
            .unwrap_err()
            .to_string();
        assert!(err.contains("0x607a"), "{err}");
    }

    #[test]
    fn a_wrongly_sized_object_is_an_error() {
        let outputs = [e(0x6040, 8), e(0x607A, 32)];
        let inputs = [e(0x6041, 16), e(0x6064, 32)];
        let err = compute(&drive(1, "D"), &outputs, &inputs)
            .unwrap_err()
            .to_string();
        assert!(err.contains("0x6040") && err.contains("8 bits"), "{err}");
    }

    #[test]
    fn fields_read_and_write_little_endian_at_any_bit_offset() {
        let mut image = [0u8; 8];
        let aligned = Field {
            bit_offset: 16,
            bits: 32,
        };
        aligned.write(&mut image, 0x1234_5678);
        assert_eq!(image[2..6], [0x78, 0x56, 0x34, 0x12]);
        assert_eq!(aligned.read(&image), 0x1234_5678);
        let odd = Field {
            bit_offset: 3,
            bits: 16,
        };
        odd.write(&mut image, 0xBEEF);
        assert_eq!(odd.read(&image), 0xBEEF);
        // The neighbouring bits are untouched.
        assert_eq!(image[0] & 0b111, 0);
        let past_end = Field {
            bit_offset: 60,
            bits: 16,
        };
        assert_eq!(past_end.read(&image), 0);
        past_end.write(&mut image, 0xFFFF);
        assert_eq!(MappedEntry::from_raw(0x6064_0020), e(0x6064, 32));
        assert_eq!(e(0x6064, 32).raw(), 0x6064_0020);
    }
}
