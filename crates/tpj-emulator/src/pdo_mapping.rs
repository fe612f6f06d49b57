//! The device side of CoE PDO mapping (ETG.1000.6 §5.6.7.4): the sync manager PDO
//! assignment objects 0x1C12 (SM2, RxPDOs) and 0x1C13 (SM3, TxPDOs), the mapping objects
//! 0x1600.. and 0x1A00.., the process image layout they define, and packing objects
//! into and out of that image.
//!
//! A master remaps in PRE-OP with the standard sequence per object: write subindex 0 = 0,
//! write the entries 1..=n, write subindex 0 = n (or one complete-access download). Entry
//! writes need subindex 0 = 0 first. Every mapping entry names an object that exists, is
//! PDO-mappable in the object's direction and has the stated bit length; every assigned
//! PDO is a mapping object of the sync manager's direction. The image is the assigned
//! PDOs in assignment order, each its entries in subindex order, byte-aligned without
//! gaps (padding entries are not supported).

use std::ops::RangeInclusive;

use super::application::{AlState, SdoAbort, al_status_code};
use super::object_dictionary::{Access, Entry, Object, ObjectDictionary, PdoDirection, Scalar};
use tpj_fieldbus::objects::{RXPDO_MAPPING, SM2_PDO_ASSIGNMENT, SM3_PDO_ASSIGNMENT, TXPDO_MAPPING};

/// 0x0601_0003: subindex 0 must be 0 before the entries of a PDO object are written.
pub const SUBINDEX_0_NOT_ZERO: SdoAbort = SdoAbort(0x0601_0003);
/// 0x0604_0041: the object cannot be mapped into the PDO.
pub const NOT_MAPPABLE: SdoAbort = SdoAbort(0x0604_0041);

/// Mapping objects per direction: 0x1600, 0x1601 and 0x1A00, 0x1A01.
pub const MAPPING_OBJECTS: u8 = 2;
/// Entries a remappable mapping object can hold.
pub const MAPPING_CAPACITY: usize = 8;

/// One mapping entry (subindex 1.. of 0x16xx/0x1Axx, UNSIGNED32):
/// `index << 16 | sub_index << 8 | bit_len`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct MappingEntry {
    pub index: u16,
    pub sub_index: u8,
    pub bit_len: u8,
}

impl MappingEntry {
    /// The UNSIGNED32 value of this entry.
    pub fn encode(self) -> u32 {
        (u32::from(self.index) << 16) | (u32::from(self.sub_index) << 8) | u32::from(self.bit_len)
    }

    /// The entry an UNSIGNED32 mapping value names.
    pub fn decode(value: u32) -> MappingEntry {
        let [bit_len, sub_index, index_low, index_high] = value.to_le_bytes();
        MappingEntry {
            index: u16::from_le_bytes([index_low, index_high]),
            sub_index,
            bit_len,
        }
    }
}

/// Where one mapped object sits in a process image.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct MappedObject {
    pub index: u16,
    pub sub_index: u8,
    /// Byte offset in the image.
    pub offset: usize,
    /// Bytes.
    pub len: usize,
}

/// The assignment object and the first mapping object of a direction.
fn objects_of(direction: PdoDirection) -> (u16, u16) {
    match direction {
        PdoDirection::Rx => (SM2_PDO_ASSIGNMENT, RXPDO_MAPPING),
        PdoDirection::Tx => (SM3_PDO_ASSIGNMENT, TXPDO_MAPPING),
    }
}

/// Indices the mapping objects of a direction may have (0x1600..=0x17FF, 0x1A00..=0x1BFF).
fn mapping_range(direction: PdoDirection) -> RangeInclusive<u16> {
    let first = objects_of(direction).1;
    first..=first + 0x01FF
}

/// What a PDO communication-area object is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum PdoObject {
    Assignment(PdoDirection),
    Mapping(PdoDirection),
}

impl PdoObject {
    fn of(index: u16) -> Option<PdoObject> {
        [PdoDirection::Rx, PdoDirection::Tx]
            .into_iter()
            .find_map(|direction| {
                if index == objects_of(direction).0 {
                    Some(PdoObject::Assignment(direction))
                } else {
                    mapping_range(direction)
                        .contains(&index)
                        .then_some(PdoObject::Mapping(direction))
                }
            })
    }

    /// Checks one entry value written into an object of this kind against `od`.
    fn check(self, od: &ObjectDictionary, value: &Entry) -> Result<(), SdoAbort> {
        match self {
            PdoObject::Assignment(direction) => {
                let pdo = u16::from_le_slice(value.bytes()).ok_or(SdoAbort::VALUE_RANGE)?;
                let exists = mapping_range(direction).contains(&pdo) && od.object(pdo).is_some();
                exists.then_some(()).ok_or(SdoAbort::VALUE_RANGE)
            }
            PdoObject::Mapping(direction) => {
                let mapping = u32::from_le_slice(value.bytes()).map(MappingEntry::decode);
                let mappable = mapping.is_some_and(|m| {
                    od.entry(m.index, m.sub_index).is_some_and(|e| {
                        e.pdo_direction() == Some(direction)
                            && e.bit_len() == usize::from(m.bit_len)
                    })
                });
                mappable.then_some(()).ok_or(NOT_MAPPABLE)
            }
        }
    }
}

/// The entries 1..=count of a list object (assignment or mapping) as `T`.
fn listed<T: Scalar>(od: &ObjectDictionary, index: u16) -> Vec<T> {
    od.object(index)
        .map(|object| {
            (1..=object.count())
                .filter_map(|sub| object.entry(sub))
                .filter_map(|entry| T::from_le_slice(entry.bytes()))
                .collect()
        })
        .unwrap_or_default()
}

/// The process image layout the PDO objects in the dictionary define.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct PdoMapping {
    rx: Vec<MappedObject>,
    tx: Vec<MappedObject>,
}

impl PdoMapping {
    /// Adds the PDO objects to `od`: the first mapping object of each direction holds the
    /// defaults that exist in `od` (others are skipped) and is assigned; the second is
    /// empty and unassigned. With `fixed`, every PDO object is a read-only record holding
    /// just what it maps (a device with a fixed mapping), so downloads abort with
    /// [`SdoAbort::READ_ONLY`].
    pub fn install(
        od: &mut ObjectDictionary,
        rx_defaults: &[(u16, u8)],
        tx_defaults: &[(u16, u8)],
        fixed: bool,
    ) -> PdoMapping {
        for (direction, defaults) in [
            (PdoDirection::Rx, rx_defaults),
            (PdoDirection::Tx, tx_defaults),
        ] {
            let (assignment, first) = objects_of(direction);
            let mapped: Vec<u32> = defaults
                .iter()
                .filter_map(|&(index, sub_index)| {
                    let entry = od.entry(index, sub_index)?;
                    let bit_len = u8::try_from(entry.bit_len()).ok()?;
                    Some(
                        MappingEntry {
                            index,
                            sub_index,
                            bit_len,
                        }
                        .encode(),
                    )
                })
                .collect();
            if fixed {
                od.insert(first, list_record(&mapped));
                od.insert(assignment, list_record(&[first]));
            } else {
                for n in 0..u16::from(MAPPING_OBJECTS) {
                    let entries = if n == 0 { mapped.as_slice() } else { &[] };
                    od.insert(first + n, list_array(entries, MAPPING_CAPACITY));
                }
                od.insert(
                    assignment,
                    list_array(&[first], usize::from(MAPPING_OBJECTS)),
                );
            }
        }
        let mut mapping = PdoMapping::default();
        mapping.update(od);
        mapping
    }

    /// SDO download through the PDO rules: PDO objects (0x1C12, 0x1C13, 0x16xx, 0x1Axx)
    /// change only in PRE-OP and only to a valid mapping, and the image layout follows;
    /// any other object is an ordinary dictionary download. Nothing changes on abort.
    pub fn sdo_download(
        &mut self,
        od: &mut ObjectDictionary,
        index: u16,
        sub_index: u8,
        complete_access: bool,
        data: &[u8],
        al_state: AlState,
    ) -> Result<(), SdoAbort> {
        let Some(kind) = PdoObject::of(index) else {
            return od.download(index, sub_index, complete_access, data);
        };
        let current = od.object(index).ok_or(SdoAbort::NO_OBJECT)?;
        let mut candidate = current.clone();
        candidate.download(sub_index, complete_access, data)?;
        if al_state != AlState::PreOp {
            return Err(SdoAbort::DEVICE_STATE);
        }
        let single_entry = !complete_access && sub_index != 0;
        if single_entry && current.count() != 0 {
            return Err(SUBINDEX_0_NOT_ZERO);
        }
        let checked = if single_entry {
            sub_index..=sub_index
        } else {
            1..=candidate.count()
        };
        for sub in checked {
            let entry = candidate.entry(sub).ok_or(SdoAbort::NO_SUBINDEX)?;
            kind.check(od, entry)?;
        }
        od.insert(index, candidate);
        self.update(od);
        Ok(())
    }

    /// Recomputes both image layouts from the assignment and mapping objects in `od`.
    fn update(&mut self, od: &ObjectDictionary) {
        for direction in [PdoDirection::Rx, PdoDirection::Tx] {
            let mut offset = 0;
            let mut layout = Vec::new();
            for pdo in listed::<u16>(od, objects_of(direction).0) {
                for m in listed::<u32>(od, pdo).into_iter().map(MappingEntry::decode) {
                    if let Some(entry) = od.entry(m.index, m.sub_index) {
                        let len = entry.bytes().len();
                        layout.push(MappedObject {
                            index: m.index,
                            sub_index: m.sub_index,
                            offset,
                            len,
                        });
                        offset += len;
                    }
                }
            }
            match direction {
                PdoDirection::Rx => self.rx = layout,
                PdoDirection::Tx => self.tx = layout,
            }
        }
    }

    /// The mapped objects of a direction, in image order (the tests read them).
    #[cfg(test)]
    pub fn objects(&self, direction: PdoDirection) -> &[MappedObject] {
        match direction {
            PdoDirection::Rx => &self.rx,
            PdoDirection::Tx => &self.tx,
        }
    }

    /// Bytes of the RxPDO (SM2) and TxPDO (SM3) images.
    pub fn image_lengths(&self) -> (usize, usize) {
        let len = |objects: &[MappedObject]| objects.last().map_or(0, |m| m.offset + m.len);
        (len(&self.rx), len(&self.tx))
    }

    /// Checks the SM2/SM3 lengths a master configured against the mapping, as the
    /// transition to SAFE-OP does: AL status code 0x001D (outputs) or 0x001E (inputs).
    pub fn check_sync_managers(&self, sm2_len: usize, sm3_len: usize) -> Result<(), u16> {
        let (rx_len, tx_len) = self.image_lengths();
        if sm2_len != rx_len {
            Err(al_status_code::INVALID_OUTPUT_CONFIGURATION)
        } else if sm3_len != tx_len {
            Err(al_status_code::INVALID_INPUT_CONFIGURATION)
        } else {
            Ok(())
        }
    }

    /// Copies the RxPDO image into the mapped objects; objects beyond a short image keep
    /// their values.
    pub fn unpack_outputs(&self, od: &mut ObjectDictionary, outputs: &[u8]) {
        for m in &self.rx {
            if let Some(bytes) = outputs.get(m.offset..m.offset + m.len) {
                od.set_bytes(m.index, m.sub_index, bytes);
            }
        }
    }

    /// Copies the mapped objects into the TxPDO image, as far as it is long.
    pub fn pack_inputs(&self, od: &ObjectDictionary, inputs: &mut [u8]) {
        for m in &self.tx {
            if let Some(entry) = od.entry(m.index, m.sub_index) {
                for (dst, src) in inputs.iter_mut().skip(m.offset).zip(entry.bytes()) {
                    *dst = *src;
                }
            }
        }
    }
}

/// A read-only record listing `values`.
fn list_record<T: Scalar>(values: &[T]) -> Object {
    Object::record(
        values
            .iter()
            .map(|&v| Entry::new(Access::ReadOnly, v))
            .collect(),
    )
}

/// A writable array of `capacity` entries, the first `values.len()` in use.
fn list_array<T: Scalar + Default>(values: &[T], capacity: usize) -> Object {
    let entries = (0..capacity.max(values.len()))
        .map(|i| {
            Entry::new(
                Access::ReadWrite,
                values.get(i).copied().unwrap_or_default(),
            )
        })
        .collect();
    Object::array(u8::try_from(values.len()).unwrap_or(u8::MAX), entries)
}

#[cfg(test)]
mod tests {
    use super::*;
    use tpj_fieldbus::objects::{
        CONTROLWORD, MOTOR_RATED_TORQUE, POSITION_ACTUAL, STATUSWORD, TARGET_POSITION,
    };

    fn dictionary() -> ObjectDictionary {
        let mut od = ObjectDictionary::new();
        let rw = |v| Object::variable(Entry::new(Access::ReadWrite, v));
        od.insert(
            CONTROLWORD,
            Object::variable(Entry::new(Access::ReadWrite, 0u16).mappable(PdoDirection::Rx)),
        );
        od.insert(
            TARGET_POSITION,
            Object::variable(Entry::new(Access::ReadWrite, 0i32).mappable(PdoDirection::Rx)),
        );
        od.insert(
            STATUSWORD,
            Object::variable(Entry::new(Access::ReadOnly, 0u16).mappable(PdoDirection::Tx)),
        );
        od.insert(
            POSITION_ACTUAL,
            Object::variable(Entry::new(Access::ReadOnly, 0i32).mappable(PdoDirection::Tx)),
        );
        od.insert(MOTOR_RATED_TORQUE, rw(1000u32));
        od
    }

    fn installed(fixed: bool) -> (ObjectDictionary, PdoMapping) {
        let mut od = dictionary();
        let mapping = PdoMapping::install(
            &mut od,
            &[(CONTROLWORD, 0), (TARGET_POSITION, 0), (0x60B1, 0)],
            &[(STATUSWORD, 0), (POSITION_ACTUAL, 0)],
            fixed,
        );
        (od, mapping)
    }

    fn entry(index: u16, bit_len: u8) -> [u8; 4] {
        MappingEntry {
            index,
            sub_index: 0,
            bit_len,
        }
        .encode()
        .to_le_bytes()
    }

    fn write(
        od: &mut ObjectDictionary,
        mapping: &mut PdoMapping,
        index: u16,
        sub: u8,
        data: &[u8],
    ) -> Result<(), SdoAbort> {
        mapping.sdo_download(od, index, sub, false, data, AlState::PreOp)
    }

    #[test]
    fn mapping_entries_round_trip() {
        let m = MappingEntry {
            index: 0x607A,
            sub_index: 3,
            bit_len: 32,
        };
        assert_eq!(m.encode(), 0x607A_0320);
        assert_eq!(MappingEntry::decode(0x607A_0320), m);
    }

    #[test]
    fn defaults_skip_absent_objects_and_define_the_images() {
        let (od, mapping) = installed(false);
        assert_eq!(mapping.image_lengths(), (6, 6));
        assert_eq!(od.upload(RXPDO_MAPPING, 0, false), Ok(vec![2]));
        assert_eq!(
            od.upload(RXPDO_MAPPING, 2, false),
            Ok(0x607A_0020u32.to_le_bytes().to_vec())
        );
        assert_eq!(
            od.upload(SM2_PDO_ASSIGNMENT, 1, false),
            Ok(vec![0x00, 0x16])
        );
        assert_eq!(
            od.upload(SM3_PDO_ASSIGNMENT, 0, true),
            Ok(vec![1, 0, 0x00, 0x1A])
        );
        assert_eq!(od.upload(RXPDO_MAPPING + 1, 0, false), Ok(vec![0]));
        assert_eq!(
            mapping.objects(PdoDirection::Tx)[1],
            MappedObject {
                index: POSITION_ACTUAL,
                sub_index: 0,
                offset: 2,
                len: 4
            }
        );
    }

    #[test]
    fn pack_and_unpack_follow_the_layout() {
        let (mut od, mapping) = installed(false);
        mapping.unpack_outputs(&mut od, &[0x0F, 0x00, 0x78, 0x56, 0x34, 0x12]);
        assert_eq!(od.get::<u16>(CONTROLWORD, 0), Some(0x000F));
        assert_eq!(od.get::<i32>(TARGET_POSITION, 0), Some(0x1234_5678));
        od.set(STATUSWORD, 0, 0x0237u16);
        od.set(POSITION_ACTUAL, 0, -2i32);
        let mut inputs = [0u8; 6];
        mapping.pack_inputs(&od, &mut inputs);
        assert_eq!(inputs, [0x37, 0x02, 0xFE, 0xFF, 0xFF, 0xFF]);
        let mut short = [0u8; 3];
        mapping.pack_inputs(&od, &mut short);
        assert_eq!(short, [0x37, 0x02, 0xFE]);
        mapping.unpack_outputs(&mut od, &[0x06, 0x00, 1]);
        assert_eq!(od.get::<u16>(CONTROLWORD, 0), Some(0x0006));
        assert_eq!(od.get::<i32>(TARGET_POSITION, 0), Some(0x1234_5678));
    }

    #[test]
    fn the_standard_remap_sequence_changes_the_images() {
        let (mut od, mut mapping) = installed(false);
        let (od, mapping) = (&mut od, &mut mapping);
        // RxPDO: target position first, then the controlword.
        write(od, mapping, RXPDO_MAPPING, 0, &[0]).unwrap();
        write(od, mapping, RXPDO_MAPPING, 1, &entry(TARGET_POSITION, 32)).unwrap();
        write(od, mapping, RXPDO_MAPPING, 2, &entry(CONTROLWORD, 16)).unwrap();
        write(od, mapping, RXPDO_MAPPING, 0, &[2]).unwrap();
        // TxPDO: statusword only, in 0x1A01 assigned instead of 0x1A00.
        let second = TXPDO_MAPPING + 1;
        write(od, mapping, second, 1, &entry(STATUSWORD, 16)).unwrap();
        write(od, mapping, second, 0, &[1]).unwrap();
        write(od, mapping, SM3_PDO_ASSIGNMENT, 0, &[0]).unwrap();
        write(od, mapping, SM3_PDO_ASSIGNMENT, 1, &second.to_le_bytes()).unwrap();
        write(od, mapping, SM3_PDO_ASSIGNMENT, 0, &[1]).unwrap();
        assert_eq!(mapping.image_lengths(), (6, 2));
        mapping.unpack_outputs(od, &[0x78, 0x56, 0x34, 0x12, 0x0F, 0x00]);
        assert_eq!(od.get::<i32>(TARGET_POSITION, 0), Some(0x1234_5678));
        assert_eq!(od.get::<u16>(CONTROLWORD, 0), Some(0x000F));
        assert_eq!(mapping.check_sync_managers(6, 2), Ok(()));
        // Both TxPDOs assigned, by one complete-access download.
        let both = [2, 0, 0x01, 0x1A, 0x00, 0x1A];
        mapping
            .sdo_download(od, SM3_PDO_ASSIGNMENT, 0, true, &both, AlState::PreOp)
            .unwrap();
        assert_eq!(mapping.image_lengths(), (6, 8));
        assert_eq!(mapping.objects(PdoDirection::Tx)[2].offset, 4);
    }

    #[test]
    fn invalid_mappings_abort_and_change_nothing() {
        let (mut od, mut mapping) = installed(false);
        let before = (od.clone(), mapping.clone());
        let (od, mapping) = (&mut od, &mut mapping);
        let rx = RXPDO_MAPPING;
        assert_eq!(
            write(od, mapping, rx, 1, &entry(CONTROLWORD, 16)),
            Err(SUBINDEX_0_NOT_ZERO)
        );
        let empty = RXPDO_MAPPING + 1;
        let cases: [(u16, [u8; 4], SdoAbort); 6] = [
            (empty, entry(STATUSWORD, 16), NOT_MAPPABLE),
            (empty, entry(0x6077, 16), NOT_MAPPABLE),
            (empty, entry(MOTOR_RATED_TORQUE, 32), NOT_MAPPABLE),
            (empty, entry(CONTROLWORD, 32), NOT_MAPPABLE),
            (TXPDO_MAPPING + 1, entry(TARGET_POSITION, 32), NOT_MAPPABLE),
            (SM2_PDO_ASSIGNMENT, [0; 4], SdoAbort::LENGTH_MISMATCH),
        ];
        for (index, data, abort) in cases {
            assert_eq!(
                write(od, mapping, index, 1, &data),
                Err(abort),
                "{index:#x}"
            );
        }
        assert_eq!(
            write(od, mapping, empty, 0, &[9]),
            Err(SdoAbort::VALUE_RANGE)
        );
        assert_eq!(
            write(od, mapping, empty, 0, &[1]),
            Err(NOT_MAPPABLE),
            "its entry 1 is empty"
        );
        assert_eq!(write(od, mapping, SM2_PDO_ASSIGNMENT, 0, &[0]), Ok(()));
        for pdo in [0x1A00u16, 0x1602, 0x1234] {
            assert_eq!(
                write(od, mapping, SM2_PDO_ASSIGNMENT, 1, &pdo.to_le_bytes()),
                Err(SdoAbort::VALUE_RANGE),
                "{pdo:#x}"
            );
        }
        assert_eq!(write(od, mapping, SM2_PDO_ASSIGNMENT, 0, &[1]), Ok(()));
        assert_eq!(
            write(od, mapping, 0x1602, 0, &[0]),
            Err(SdoAbort::NO_OBJECT)
        );
        for state in [AlState::Init, AlState::SafeOp, AlState::Op] {
            assert_eq!(
                mapping.sdo_download(od, rx, 0, false, &[0], state),
                Err(SdoAbort::DEVICE_STATE)
            );
        }
        assert_eq!((od.clone(), mapping.clone()), before);
    }

    #[test]
    fn other_objects_download_normally() {
        let (mut od, mut mapping) = installed(false);
        let data = 5u32.to_le_bytes();
        for state in [AlState::PreOp, AlState::Op] {
            let r = mapping.sdo_download(&mut od, MOTOR_RATED_TORQUE, 0, false, &data, state);
            assert_eq!(r, Ok(()));
        }
        let r = mapping.sdo_download(&mut od, STATUSWORD, 0, false, &[0, 0], AlState::PreOp);
        assert_eq!(r, Err(SdoAbort::READ_ONLY));
    }

    #[test]
    fn a_fixed_mapping_refuses_every_write() {
        let (mut od, mut mapping) = installed(true);
        assert_eq!(mapping.image_lengths(), (6, 6));
        assert_eq!(od.object(RXPDO_MAPPING + 1), None);
        for (index, sub, data) in [
            (RXPDO_MAPPING, 0, &[0u8][..]),
            (RXPDO_MAPPING, 1, &entry(CONTROLWORD, 16)[..]),
            (TXPDO_MAPPING, 0, &[0]),
            (SM2_PDO_ASSIGNMENT, 0, &[0]),
            (SM3_PDO_ASSIGNMENT, 1, &[0x00, 0x1A]),
        ] {
            assert_eq!(
                write(&mut od, &mut mapping, index, sub, data),
                Err(SdoAbort::READ_ONLY)
            );
        }
        assert_eq!(od.upload(TXPDO_MAPPING, 0, false), Ok(vec![2]));
    }

    #[test]
    fn sync_manager_lengths_must_match_the_images() {
        let (_, mapping) = installed(false);
        assert_eq!(mapping.check_sync_managers(6, 6), Ok(()));
        assert_eq!(mapping.check_sync_managers(12, 6), Err(0x001D));
        assert_eq!(mapping.check_sync_managers(6, 0), Err(0x001E));
    }
}
