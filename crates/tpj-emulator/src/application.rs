//! The boundary between an emulated EtherCAT SubDevice controller (ESC: frames,
//! registers, SII EEPROM, mailbox, AL state machine, FMMU/SyncManager process data) and
//! the device application behind it (for the drives: the CiA-402 servo). A real ESC talks
//! to its application over the PDI; here it is this trait.

/// Identity written to the SII EEPROM and the CoE identity object 0x1018.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Identity {
    /// EtherCAT vendor ID.
    pub vendor_id: u32,
    /// Product code.
    pub product_code: u32,
    /// Revision number.
    pub revision: u32,
    /// Serial number.
    pub serial: u32,
    /// Device name (SII string and 0x1008).
    pub name: String,
}

/// EtherCAT application-layer state (AL status register 0x0130, low nibble).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum AlState {
    Init = 1,
    PreOp = 2,
    Bootstrap = 3,
    SafeOp = 4,
    Op = 8,
}

/// A CoE SDO abort code (ETG.1000.6 Table 41), e.g. 0x0602_0000 "object does not exist".
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SdoAbort(pub u32);

impl SdoAbort {
    /// 0x0602_0000: the object does not exist in the object dictionary.
    pub const NO_OBJECT: SdoAbort = SdoAbort(0x0602_0000);
    /// 0x0609_0011: the subindex does not exist.
    pub const NO_SUBINDEX: SdoAbort = SdoAbort(0x0609_0011);
    /// 0x0601_0002: attempt to write a read-only object.
    pub const READ_ONLY: SdoAbort = SdoAbort(0x0601_0002);
    /// 0x0607_0010: data type does not match, length of service parameter does not match.
    pub const LENGTH_MISMATCH: SdoAbort = SdoAbort(0x0607_0010);
    /// 0x0609_0030: value range of parameter exceeded.
    pub const VALUE_RANGE: SdoAbort = SdoAbort(0x0609_0030);
    /// 0x0800_0022: data cannot be transferred because of the present device state
    /// (e.g. a PDO remap outside PRE-OP).
    pub const DEVICE_STATE: SdoAbort = SdoAbort(0x0800_0022);
    /// 0x0601_0004: complete access is not supported for this object.
    pub const NO_COMPLETE_ACCESS: SdoAbort = SdoAbort(0x0601_0004);
}

/// AL status codes (register 0x0134) an application may refuse a state change with.
pub mod al_status_code {
    /// 0x001D: invalid output configuration (RxPDO mapping / SM2 length).
    pub const INVALID_OUTPUT_CONFIGURATION: u16 = 0x001D;
    /// 0x001E: invalid input configuration (TxPDO mapping / SM3 length).
    pub const INVALID_INPUT_CONFIGURATION: u16 = 0x001E;
    /// 0x0011: invalid requested state change.
    pub const INVALID_STATE_CHANGE: u16 = 0x0011;
}

/// The device application behind one emulated ESC. Called only from the thread that
/// processes frames; must not block.
pub trait Application: Send {
    /// Identity for the SII EEPROM and 0x1018.
    fn identity(&self) -> Identity;

    /// CoE SDO upload (master reads) of `index:sub_index`. With `complete_access`,
    /// `sub_index` is 0 or 1 and the result is all subindices from there on, packed as
    /// CoE complete access defines it.
    fn sdo_upload(
        &mut self,
        index: u16,
        sub_index: u8,
        complete_access: bool,
    ) -> Result<Vec<u8>, SdoAbort>;

    /// CoE SDO download (master writes) of `index:sub_index`; `al_state` is the ESC's
    /// current AL state, so the application can refuse a remap outside PRE-OP.
    fn sdo_download(
        &mut self,
        index: u16,
        sub_index: u8,
        complete_access: bool,
        data: &[u8],
        al_state: AlState,
    ) -> Result<(), SdoAbort>;

    /// Bytes of the RxPDO image (master -> device, SM2) and of the TxPDO image
    /// (device -> master, SM3) under the current mapping.
    fn process_data_len(&self) -> (usize, usize);

    /// A requested AL state change from `from` to `to`; the application may refuse it with
    /// an AL status code (e.g. the SM2 length the master configured does not match the
    /// RxPDO mapping: the ESC passes both lengths it saw).
    fn request_state(
        &mut self,
        from: AlState,
        to: AlState,
        sm2_len: usize,
        sm3_len: usize,
    ) -> Result<(), u16>;

    /// One process-data exchange, once per frame that carries this device's process data
    /// (in SAFE-OP and OP; `outputs_valid` is false in SAFE-OP, where the master's outputs
    /// must be ignored). `outputs` is the RxPDO image the master just wrote; the
    /// application fills `inputs`, the TxPDO image the master reads with the next frame
    /// (so feedback lags one cycle, as on a real drive). `cycle` counts exchanges since
    /// the bus reached SAFE-OP.
    fn exchange(&mut self, outputs: &[u8], outputs_valid: bool, inputs: &mut [u8], cycle: u64);
}
