//! A small typed CoE object dictionary (ETG.1000.6 §5.6): objects addressed by index,
//! their entries by subindex, each entry with a data type, access rights, PDO
//! mappability and its value as little-endian bytes. It answers SDO upload and download,
//! single entries and complete access, with the abort codes of ETG.1000.6 Table 41.
//!
//! Two object layouts exist: a *variable* (VAR) is one value at subindex 0; a *record*
//! or *array* has subindex 0 as UNSIGNED8 "number of entries" and its entries at
//! subindices 1..=capacity. Complete access transfers subindex 0 as UNSIGNED8 followed by
//! one padding byte (ETG.1020 §12.2: subindex 0 is padded to 16 bits), then the entries
//! 1..=number of entries, each at its byte length, without gaps.

use std::collections::BTreeMap;
use std::ops::RangeInclusive;

use super::application::SdoAbort;

/// Basic CoE data types the drive's objects use (ETG.1000.6 Table 64).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DataType {
    Unsigned8,
    Unsigned16,
    Unsigned32,
    Integer8,
    Integer16,
    Integer32,
    /// VISIBLE_STRING: its length is the length of the stored value.
    VisibleString,
}

impl DataType {
    /// The integer a little-endian value of this type holds; `None` for strings or a
    /// value of the wrong length.
    fn integer(self, bytes: &[u8]) -> Option<i64> {
        match self {
            DataType::Unsigned8 => u8::from_le_slice(bytes).map(i64::from),
            DataType::Unsigned16 => u16::from_le_slice(bytes).map(i64::from),
            DataType::Unsigned32 => u32::from_le_slice(bytes).map(i64::from),
            DataType::Integer8 => i8::from_le_slice(bytes).map(i64::from),
            DataType::Integer16 => i16::from_le_slice(bytes).map(i64::from),
            DataType::Integer32 => i32::from_le_slice(bytes).map(i64::from),
            DataType::VisibleString => None,
        }
    }
}

/// A Rust integer type that stores one CoE basic data type.
pub trait Scalar: Copy {
    /// The CoE data type of this Rust type.
    const DATA_TYPE: DataType;
    /// Its little-endian bytes: an array of the type's size, on the stack.
    type Bytes: AsRef<[u8]>;
    /// The value as little-endian bytes (no allocation).
    fn le_bytes(self) -> Self::Bytes;
    /// The value of little-endian `bytes`; `None` unless they are exactly its length.
    fn from_le_slice(bytes: &[u8]) -> Option<Self>;
}

macro_rules! scalar {
    ($($t:ty => $d:ident),* $(,)?) => {$(
        impl Scalar for $t {
            const DATA_TYPE: DataType = DataType::$d;
            type Bytes = [u8; size_of::<$t>()];
            fn le_bytes(self) -> Self::Bytes {
                self.to_le_bytes()
            }
            fn from_le_slice(bytes: &[u8]) -> Option<Self> {
                bytes.try_into().ok().map(<$t>::from_le_bytes)
            }
        }
    )*};
}

scalar!(
    u8 => Unsigned8,
    u16 => Unsigned16,
    u32 => Unsigned32,
    i8 => Integer8,
    i16 => Integer16,
    i32 => Integer32,
);

/// SDO access rights of an entry (the device itself writes any entry).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Access {
    ReadOnly,
    ReadWrite,
}

/// The process-data direction an entry may be mapped into.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PdoDirection {
    /// Outputs, master to device (RxPDO, SM2).
    Rx,
    /// Inputs, device to master (TxPDO, SM3).
    Tx,
}

/// One entry (subindex) of an object.
#[derive(Debug, Clone, PartialEq)]
pub struct Entry {
    data_type: DataType,
    access: Access,
    pdo: Option<PdoDirection>,
    /// Allowed values for SDO downloads of integer entries; `None` = the whole type.
    range: Option<RangeInclusive<i64>>,
    /// The value, little-endian. Its length is the data type's (or the string's) and
    /// never changes after construction: every write copies into it in place
    /// ([`Entry::store`]), so writing a value never allocates.
    value: Vec<u8>,
}

impl Entry {
    /// An integer entry with an initial value, not PDO-mappable, any value allowed.
    pub fn new<T: Scalar>(access: Access, value: T) -> Entry {
        Entry {
            data_type: T::DATA_TYPE,
            access,
            pdo: None,
            range: None,
            value: value.le_bytes().as_ref().to_vec(),
        }
    }

    /// A read-only VISIBLE_STRING entry.
    pub fn visible_string(text: &str) -> Entry {
        Entry {
            data_type: DataType::VisibleString,
            access: Access::ReadOnly,
            pdo: None,
            range: None,
            value: text.as_bytes().to_vec(),
        }
    }

    /// This entry, PDO-mappable in `direction`.
    pub fn mappable(self, direction: PdoDirection) -> Entry {
        Entry {
            pdo: Some(direction),
            ..self
        }
    }

    /// This entry, with SDO downloads limited to `range`
    /// (abort [`SdoAbort::VALUE_RANGE`] outside it).
    pub fn range(self, range: RangeInclusive<i64>) -> Entry {
        Entry {
            range: Some(range),
            ..self
        }
    }

    /// The direction this entry may be mapped into, `None` if it is not PDO-mappable.
    pub fn pdo_direction(&self) -> Option<PdoDirection> {
        self.pdo
    }

    /// The value, little-endian.
    pub fn bytes(&self) -> &[u8] {
        &self.value
    }

    /// The value's length in bits (what a PDO mapping entry states).
    pub fn bit_len(&self) -> usize {
        self.value.len() * 8
    }

    /// Overwrites the value with `bytes` in place; ignored unless they are exactly its
    /// length. No access or range check.
    fn store(&mut self, bytes: &[u8]) {
        if bytes.len() == self.value.len() {
            self.value.copy_from_slice(bytes);
        }
    }

    /// Checks an SDO download of `data` into this entry: access, length and range.
    fn check_download(&self, data: &[u8]) -> Result<(), SdoAbort> {
        if self.access == Access::ReadOnly {
            return Err(SdoAbort::READ_ONLY);
        }
        if data.len() != self.value.len() {
            return Err(SdoAbort::LENGTH_MISMATCH);
        }
        match (&self.range, self.data_type.integer(data)) {
            (Some(range), Some(value)) if !range.contains(&value) => Err(SdoAbort::VALUE_RANGE),
            _ => Ok(()),
        }
    }
}

/// Whether an object is one value or has numbered entries.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Layout {
    /// VAR: the value is subindex 0.
    Variable,
    /// RECORD or ARRAY: subindex 0 is the number of entries (UNSIGNED8).
    Entries,
}

/// One object: its entries by subindex (position in `entries` = subindex).
#[derive(Debug, Clone, PartialEq)]
pub struct Object {
    layout: Layout,
    entries: Vec<Entry>,
}

impl Object {
    /// A VAR object.
    pub fn variable(entry: Entry) -> Object {
        Object {
            layout: Layout::Variable,
            entries: vec![entry],
        }
    }

    /// A RECORD with a read-only subindex 0 (its number of entries) and `entries` at
    /// subindices 1.. (at most 255).
    pub fn record(entries: Vec<Entry>) -> Object {
        let count = u8::try_from(entries.len()).unwrap_or(u8::MAX);
        Object::with_subindex0(Entry::new(Access::ReadOnly, count), entries)
    }

    /// An ARRAY of `capacity` = `entries.len()` (at most 255) entries whose subindex 0 is
    /// writable (0..=capacity) and now `count`.
    pub fn array(count: u8, entries: Vec<Entry>) -> Object {
        let capacity = u8::try_from(entries.len()).unwrap_or(u8::MAX);
        let subindex0 =
            Entry::new(Access::ReadWrite, count.min(capacity)).range(0..=i64::from(capacity));
        Object::with_subindex0(subindex0, entries)
    }

    fn with_subindex0(subindex0: Entry, mut entries: Vec<Entry>) -> Object {
        entries.truncate(usize::from(u8::MAX));
        entries.insert(0, subindex0);
        Object {
            layout: Layout::Entries,
            entries,
        }
    }

    /// The entry at `sub_index`.
    pub fn entry(&self, sub_index: u8) -> Option<&Entry> {
        self.entries.get(usize::from(sub_index))
    }

    /// The number of entries in use: subindex 0 of a record or array (never more than
    /// its capacity); 0 for a VAR.
    pub fn count(&self) -> u8 {
        match self.layout {
            Layout::Variable => 0,
            Layout::Entries => {
                let count = self.entries[0].value.first().copied().unwrap_or(0);
                count.min(self.capacity())
            }
        }
    }

    /// Subindices past 0 this object has.
    fn capacity(&self) -> u8 {
        u8::try_from(self.entries.len() - 1).unwrap_or(u8::MAX)
    }

    /// SDO upload of `sub_index` (or complete access from `sub_index` 0 or 1).
    pub fn upload(&self, sub_index: u8, complete_access: bool) -> Result<Vec<u8>, SdoAbort> {
        if !complete_access {
            return self
                .entry(sub_index)
                .map(|e| e.value.clone())
                .ok_or(SdoAbort::NO_SUBINDEX);
        }
        match (self.layout, sub_index) {
            (Layout::Variable, 0) => Ok(self.entries[0].value.clone()),
            (Layout::Variable, 1) => Err(SdoAbort::NO_SUBINDEX),
            (Layout::Entries, 0 | 1) => {
                let mut data = Vec::new();
                if sub_index == 0 {
                    data.extend([self.count(), 0]);
                }
                for entry in &self.entries[1..=usize::from(self.count())] {
                    data.extend_from_slice(&entry.value);
                }
                Ok(data)
            }
            _ => Err(SdoAbort::NO_COMPLETE_ACCESS),
        }
    }

    /// SDO download of `data` into `sub_index` (or complete access from 0 or 1).
    /// Nothing changes when it aborts.
    pub fn download(
        &mut self,
        sub_index: u8,
        complete_access: bool,
        data: &[u8],
    ) -> Result<(), SdoAbort> {
        if !complete_access || (self.layout == Layout::Variable && sub_index == 0) {
            let entry = self
                .entries
                .get_mut(usize::from(sub_index))
                .ok_or(SdoAbort::NO_SUBINDEX)?;
            entry.check_download(data)?;
            entry.store(data);
            return Ok(());
        }
        let (count, first, body) = match (self.layout, sub_index, data) {
            (Layout::Variable, 1, _) => return Err(SdoAbort::NO_SUBINDEX),
            (Layout::Entries, 0, [count, _padding, body @ ..]) => {
                let subindex0 = &self.entries[0];
                if subindex0.access == Access::ReadOnly && *count != self.count() {
                    return Err(SdoAbort::READ_ONLY);
                }
                if subindex0.access == Access::ReadWrite {
                    subindex0.check_download(&[*count])?;
                }
                (*count, 0, body)
            }
            (Layout::Entries, 0, _) => return Err(SdoAbort::LENGTH_MISMATCH),
            (Layout::Entries, 1, body) => (self.count(), 1, body),
            _ => return Err(SdoAbort::NO_COMPLETE_ACCESS),
        };
        let written = &self.entries[1..=usize::from(count)];
        let expected: usize = written.iter().map(|e| e.value.len()).sum();
        if body.len() != expected {
            return Err(SdoAbort::LENGTH_MISMATCH);
        }
        let mut offset = 0;
        for entry in written {
            let end = offset + entry.value.len();
            entry.check_download(&body[offset..end])?;
            offset = end;
        }
        let mut offset = 0;
        for entry in &mut self.entries[1..=usize::from(count)] {
            let end = offset + entry.value.len();
            entry.store(&body[offset..end]);
            offset = end;
        }
        if first == 0 {
            self.entries[0].store(&[count]);
        }
        Ok(())
    }
}

/// The object dictionary: objects by index.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ObjectDictionary {
    objects: BTreeMap<u16, Object>,
}

impl ObjectDictionary {
    /// An empty dictionary.
    pub fn new() -> ObjectDictionary {
        ObjectDictionary::default()
    }

    /// Adds (or replaces) the object at `index`.
    pub fn insert(&mut self, index: u16, object: Object) {
        self.objects.insert(index, object);
    }

    /// The object at `index`.
    pub fn object(&self, index: u16) -> Option<&Object> {
        self.objects.get(&index)
    }

    /// The entry `index:sub_index`.
    pub fn entry(&self, index: u16, sub_index: u8) -> Option<&Entry> {
        self.object(index)?.entry(sub_index)
    }

    /// The value of `index:sub_index` as `T` (decoded without allocating); `None` if
    /// absent or of another type.
    pub fn get<T: Scalar>(&self, index: u16, sub_index: u8) -> Option<T> {
        let entry = self.entry(index, sub_index)?;
        if entry.data_type != T::DATA_TYPE {
            return None;
        }
        T::from_le_slice(&entry.value)
    }

    /// The device's own write of `index:sub_index` (no access or range check), in place
    /// without allocating; ignored if the entry is absent or of another type.
    pub fn set<T: Scalar>(&mut self, index: u16, sub_index: u8, value: T) {
        let entry = self.entry_mut(index, sub_index);
        if let Some(entry) = entry.filter(|e| e.data_type == T::DATA_TYPE) {
            entry.store(value.le_bytes().as_ref());
        }
    }

    /// Copies `bytes` into `index:sub_index` as received by process data (no access or
    /// range check), in place without allocating; ignored if the entry is absent or
    /// `bytes` is not its length.
    pub fn set_bytes(&mut self, index: u16, sub_index: u8, bytes: &[u8]) {
        if let Some(entry) = self.entry_mut(index, sub_index) {
            entry.store(bytes);
        }
    }

    fn entry_mut(&mut self, index: u16, sub_index: u8) -> Option<&mut Entry> {
        self.objects
            .get_mut(&index)?
            .entries
            .get_mut(usize::from(sub_index))
    }

    /// SDO upload (see [`Object::upload`]).
    pub fn upload(
        &self,
        index: u16,
        sub_index: u8,
        complete_access: bool,
    ) -> Result<Vec<u8>, SdoAbort> {
        self.object(index)
            .ok_or(SdoAbort::NO_OBJECT)?
            .upload(sub_index, complete_access)
    }

    /// SDO download (see [`Object::download`]).
    pub fn download(
        &mut self,
        index: u16,
        sub_index: u8,
        complete_access: bool,
        data: &[u8],
    ) -> Result<(), SdoAbort> {
        self.objects
            .get_mut(&index)
            .ok_or(SdoAbort::NO_OBJECT)?
            .download(sub_index, complete_access, data)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const VAR: u16 = 0x2000;
    const RECORD: u16 = 0x2001;
    const ARRAY: u16 = 0x2002;

    fn dictionary() -> ObjectDictionary {
        let mut od = ObjectDictionary::new();
        od.insert(
            VAR,
            Object::variable(Entry::new(Access::ReadWrite, -5i16).range(-100..=100)),
        );
        od.insert(
            RECORD,
            Object::record(vec![
                Entry::new(Access::ReadOnly, 0x1122_3344u32),
                Entry::new(Access::ReadWrite, 7u8),
            ]),
        );
        od.insert(
            ARRAY,
            Object::array(1, vec![Entry::new(Access::ReadWrite, 0xAABBu16); 3]),
        );
        od.insert(0x2003, Object::variable(Entry::visible_string("name")));
        od
    }

    #[test]
    fn uploads_single_entries_little_endian() {
        let od = dictionary();
        assert_eq!(od.upload(VAR, 0, false), Ok(vec![0xFB, 0xFF]));
        assert_eq!(od.upload(RECORD, 0, false), Ok(vec![2]));
        assert_eq!(
            od.upload(RECORD, 1, false),
            Ok(vec![0x44, 0x33, 0x22, 0x11])
        );
        assert_eq!(od.upload(0x2003, 0, false), Ok(b"name".to_vec()));
        assert_eq!(od.get::<i16>(VAR, 0), Some(-5));
        assert_eq!(od.get::<u16>(VAR, 0), None, "another type");
    }

    #[test]
    fn complete_access_upload_pads_subindex_0_and_stops_at_the_count() {
        let od = dictionary();
        assert_eq!(
            od.upload(RECORD, 0, true),
            Ok(vec![2, 0, 0x44, 0x33, 0x22, 0x11, 7])
        );
        assert_eq!(
            od.upload(RECORD, 1, true),
            Ok(vec![0x44, 0x33, 0x22, 0x11, 7])
        );
        assert_eq!(od.upload(ARRAY, 0, true), Ok(vec![1, 0, 0xBB, 0xAA]));
        assert_eq!(od.upload(VAR, 0, true), Ok(vec![0xFB, 0xFF]));
    }

    #[test]
    fn upload_aborts() {
        let od = dictionary();
        assert_eq!(od.upload(0x3000, 0, false), Err(SdoAbort::NO_OBJECT));
        assert_eq!(od.upload(RECORD, 3, false), Err(SdoAbort::NO_SUBINDEX));
        assert_eq!(od.upload(VAR, 1, false), Err(SdoAbort::NO_SUBINDEX));
        assert_eq!(od.upload(VAR, 1, true), Err(SdoAbort::NO_SUBINDEX));
        assert_eq!(
            od.upload(RECORD, 2, true),
            Err(SdoAbort::NO_COMPLETE_ACCESS)
        );
    }

    #[test]
    fn downloads_single_entries() {
        let mut od = dictionary();
        assert_eq!(od.download(VAR, 0, false, &[100, 0]), Ok(()));
        assert_eq!(od.get::<i16>(VAR, 0), Some(100));
        assert_eq!(od.download(RECORD, 2, false, &[9]), Ok(()));
        assert_eq!(od.get::<u8>(RECORD, 2), Some(9));
    }

    #[test]
    fn download_aborts_and_leaves_the_value() {
        let mut od = dictionary();
        let before = od.clone();
        let cases: [(u16, u8, bool, &[u8], SdoAbort); 11] = [
            (0x3000, 0, false, &[0], SdoAbort::NO_OBJECT),
            (RECORD, 3, false, &[0], SdoAbort::NO_SUBINDEX),
            (RECORD, 1, false, &[0; 4], SdoAbort::READ_ONLY),
            (RECORD, 0, false, &[2], SdoAbort::READ_ONLY),
            (0x2003, 0, false, b"name", SdoAbort::READ_ONLY),
            (VAR, 0, false, &[1], SdoAbort::LENGTH_MISMATCH),
            (VAR, 0, false, &[1, 0, 0], SdoAbort::LENGTH_MISMATCH),
            (VAR, 0, false, &[101, 0], SdoAbort::VALUE_RANGE),
            (VAR, 0, false, &[0x9B, 0xFF], SdoAbort::VALUE_RANGE),
            (ARRAY, 0, false, &[4], SdoAbort::VALUE_RANGE),
            (ARRAY, 0, true, &[3], SdoAbort::LENGTH_MISMATCH),
        ];
        for (index, sub, ca, data, abort) in cases {
            assert_eq!(
                od.download(index, sub, ca, data),
                Err(abort),
                "{index:#06x}:{sub} ca={ca} {data:?}"
            );
        }
        assert_eq!(od, before);
    }

    #[test]
    fn complete_access_download() {
        let mut od = dictionary();
        assert_eq!(
            od.download(ARRAY, 0, true, &[2, 0, 1, 0, 2, 0]),
            Ok(()),
            "count and entries"
        );
        assert_eq!(od.upload(ARRAY, 0, true), Ok(vec![2, 0, 1, 0, 2, 0]));
        assert_eq!(od.download(ARRAY, 1, true, &[3, 0, 4, 0]), Ok(()));
        assert_eq!(od.get::<u16>(ARRAY, 2), Some(4));
        assert_eq!(
            od.download(ARRAY, 1, true, &[3, 0]),
            Err(SdoAbort::LENGTH_MISMATCH)
        );
        assert_eq!(
            od.download(ARRAY, 0, true, &[4, 0, 1, 0, 2, 0, 3, 0, 4, 0]),
            Err(SdoAbort::VALUE_RANGE),
            "more entries than the capacity"
        );
        assert_eq!(
            od.download(RECORD, 0, true, &[2, 0, 0, 0, 0, 0, 1]),
            Err(SdoAbort::READ_ONLY),
            "subindex 1 is read-only"
        );
        assert_eq!(
            od.download(RECORD, 0, true, &[1, 0, 0, 0, 0, 0]),
            Err(SdoAbort::READ_ONLY),
            "changing a read-only count"
        );
        assert_eq!(od.download(VAR, 0, true, &[1, 0]), Ok(()));
        assert_eq!(
            od.download(VAR, 1, true, &[1, 0]),
            Err(SdoAbort::NO_SUBINDEX)
        );
        assert_eq!(
            od.download(ARRAY, 2, true, &[1, 0]),
            Err(SdoAbort::NO_COMPLETE_ACCESS)
        );
    }

    #[test]
    fn device_writes_bypass_access_but_not_types() {
        let mut od = dictionary();
        let storage = od.entry(RECORD, 1).unwrap().bytes().as_ptr();
        od.set(RECORD, 1, 5u32);
        assert_eq!(od.get::<u32>(RECORD, 1), Some(5));
        let entry = od.entry(RECORD, 1).unwrap();
        assert_eq!(entry.bytes().as_ptr(), storage, "written in place");
        od.set(RECORD, 1, 5u16);
        od.set_bytes(RECORD, 1, &[1, 2]);
        od.set(0x3000, 0, 1u8);
        assert_eq!(od.get::<u32>(RECORD, 1), Some(5));
        od.set_bytes(RECORD, 1, &[1, 0, 0, 0]);
        assert_eq!(od.get::<u32>(RECORD, 1), Some(1));
    }
}
