//! Bus bring-up with ethercrab: discover the SubDevices, find the CiA-402 drives, and
//! configure each drive in PRE-OP by SDO (CSP mode, PDO mapping, interpolation period,
//! SYNC0), read back the mapping each drive ended up with, then SAFE-OP and a request
//! for OP (reached by the cyclic thread, which must exchange process data meanwhile).
//!
//! # Timeouts
//!
//! ethercrab's per-PDU timeout is [`Duration::MAX`], i.e. none: ethercrab never gives up
//! on a frame by itself, so a reply that comes late on a loaded machine is still
//! received normally instead of arriving for a released frame (which the links would
//! count and ignore). It also keeps the cyclic path free of the async-io timer that
//! every PDU would otherwise register, and with it of the allocations of its reactor.
//! Instead every bring-up step runs under [`BRING_UP_STEP`] (state changes under the
//! configured state timeout), and the cyclic thread abandons a frame itself after half
//! the link-loss window. The other ethercrab timeouts: mailbox echo 1 s and response
//! 2 s (SDOs on a busy machine), EEPROM 200 ms per word, wait-loop poll 500 µs.

use std::future::Future;
use std::time::Duration;

use ethercrab::subdevice_group::{DcConfiguration, HasDc, NoDc, Op, PreOp, PreOpPdi};
use ethercrab::{
    DcSupport, DcSync, DefaultLock, MainDevice, MainDeviceConfig, PduLoop, PduStorage,
    RetryBehaviour, SubDevice, SubDeviceGroup, SubDeviceRef, SubDeviceState, Timeouts,
};

use super::config::ExecutorConfig;
use super::drive::{DriveId, DriveInfo, ObjectAddress};
use super::pdo_layout::{self, DriveLayout, MappedEntry};
use crate::error::{Error, Result, SdoAccess};
use tpj_fieldbus::objects;

/// Most SubDevices on one bus.
pub const MAX_SUBDEVICES: usize = 64;
/// Capacity of ethercrab's process-image buffer, bytes (inputs and outputs). The image
/// actually used must also fit one frame: see [`check_fits_one_frame`].
pub const MAX_PDI: usize = 4096;
/// Frames in flight at once (ethercrab needs a power of two).
const MAX_FRAMES: usize = 16;
/// Largest data of one PDU in a frame, bytes: ethercrab's frame element holds one PDU
/// of this much (plus its header and working counter) after the Ethernet and EtherCAT
/// headers.
const PDU_DATA: usize = 1100;
/// Storage of one frame, sized for one PDU of [`PDU_DATA`] bytes.
const FRAME_DATA: usize = PduStorage::element_size(PDU_DATA);
/// Bytes a PDU takes in a frame besides its data: header (10) and working counter (2)
/// (ethercrab's `CreatedFrame::PDU_OVERHEAD_BYTES`, not public).
const PDU_OVERHEAD: usize = 12;
/// The PDU space of one frame: what `FRAME_DATA` holds after the Ethernet (14 bytes)
/// and EtherCAT (2 bytes) headers.
const FRAME_PDU_SPACE: usize = PDU_DATA + PDU_OVERHEAD;
/// Data of the AL status read ethercrab adds per SubDevice to every exchange.
const AL_STATUS_DATA: usize = 2;
/// Data of the FRMW of the DC system time ethercrab adds to every exchange with DC.
const DC_TIME_DATA: usize = 8;

/// Checks that one exchange fits one frame: the LRW of the whole image (`pdi_len`
/// bytes), an AL status read per SubDevice and, with DC, the system time read. The
/// cyclic thread polls an exchange once per cycle and ethercrab sends one frame per
/// poll, so an exchange of several frames would take several cycles.
pub fn check_fits_one_frame(pdi_len: usize, subdevices: usize, dc: bool) -> Result<()> {
    let lrw = if pdi_len > 0 {
        pdi_len + PDU_OVERHEAD
    } else {
        0
    };
    let states = subdevices * (AL_STATUS_DATA + PDU_OVERHEAD);
    let time = if dc { DC_TIME_DATA + PDU_OVERHEAD } else { 0 };
    let needed = lrw + states + time;
    if needed > FRAME_PDU_SPACE {
        return Err(Error::bus(format!(
            "the process image does not fit one frame: {pdi_len} bytes of image (+{PDU_OVERHEAD} \
             LRW header), {subdevices} AL status reads of {} bytes{} need {needed} bytes, \
             one frame holds {FRAME_PDU_SPACE}",
            AL_STATUS_DATA + PDU_OVERHEAD,
            if dc {
                format!(
                    " and the DC time read of {} bytes",
                    DC_TIME_DATA + PDU_OVERHEAD
                )
            } else {
                String::new()
            }
        )));
    }
    Ok(())
}

/// The frame storage ethercrab's MainDevice and TX/RX handles share.
pub type Storage = PduStorage<MAX_FRAMES, FRAME_DATA>;

/// Longest time one bring-up step (discovery, one SDO, one mapping) may take.
pub const BRING_UP_STEP: Duration = Duration::from_secs(10);

/// Delay of the first SYNC0 pulse after DC configuration.
const SYNC0_START_DELAY: Duration = Duration::from_millis(100);
/// SM2 synchronisation parameters (ETG.1020); subindex 1 is the synchronisation type.
const SM2_SYNCHRONISATION: u16 = 0x1C32;
/// Synchronisation type: synchronous with DC SYNC0.
const SYNC_TYPE_DC_SYNC0: u16 = 2;
/// FRMW frames that align the DC clocks during discovery.
const DC_STATIC_SYNC_ITERATIONS: u32 = 2000;

/// A group in OP, with or without distributed clocks.
pub enum OpGroup {
    Free(SubDeviceGroup<MAX_SUBDEVICES, MAX_PDI, DefaultLock, Op, NoDc>),
    Synced(SubDeviceGroup<MAX_SUBDEVICES, MAX_PDI, DefaultLock, Op, HasDc>),
}

/// The SubDevices (bus positions) not in OP in one exchange, with their AL states,
/// drives or not. `Copy` and allocation-free (a bit per SubDevice).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NotOp {
    /// Bit i: SubDevice i is not in OP.
    mask: u64,
    /// AL state of each SubDevice; meaningful where `mask` has its bit.
    states: [SubDeviceState; MAX_SUBDEVICES],
}

const _: () = assert!(MAX_SUBDEVICES <= u64::BITS as usize);

impl Default for NotOp {
    /// Every SubDevice in OP.
    fn default() -> NotOp {
        NotOp {
            mask: 0,
            states: [SubDeviceState::Op; MAX_SUBDEVICES],
        }
    }
}

impl NotOp {
    /// From the AL states of the SubDevices in bus order.
    pub fn from_states(states: &[SubDeviceState]) -> NotOp {
        let mut not_op = NotOp::default();
        for (i, &s) in states.iter().enumerate().take(MAX_SUBDEVICES) {
            not_op.states[i] = s;
            if s != SubDeviceState::Op {
                not_op.mask |= 1 << i;
            }
        }
        not_op
    }

    /// Some SubDevice is not in OP.
    pub fn any(&self) -> bool {
        self.mask != 0
    }

    /// SubDevice `subdevice`'s AL state when it is not in OP.
    pub fn state(&self, subdevice: usize) -> Option<SubDeviceState> {
        (subdevice < MAX_SUBDEVICES && self.mask & (1 << subdevice) != 0)
            .then(|| self.states[subdevice])
    }

    /// Every SubDevice not in OP, with its state, in bus order.
    pub fn iter(&self) -> impl Iterator<Item = (usize, SubDeviceState)> + '_ {
        (0..MAX_SUBDEVICES).filter_map(|i| self.state(i).map(|s| (i, s)))
    }

    /// The first SubDevice not in OP, with its state.
    pub fn first(&self) -> Option<(usize, SubDeviceState)> {
        self.iter().next()
    }

    /// Names every SubDevice not in OP with its state, e.g. `SubDevice 2 (EK1100) in
    /// SAFE-OP, ...`; `names` are the SubDevice names in bus order ([`Bus::subdevices`]).
    pub fn describe(&self, names: &[String]) -> String {
        let all: Vec<String> = self
            .iter()
            .map(|(i, s)| match names.get(i) {
                Some(name) => format!("SubDevice {i} ({name}) is in {s}"),
                None => format!("SubDevice {i} is in {s}"),
            })
            .collect();
        all.join(", ")
    }
}

/// What one process-data exchange returned.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Exchanged {
    /// Working counter of the LRW.
    pub working_counter: u16,
    /// Every SubDevice not in OP, from the AL status reads of the frame.
    pub not_op: NotOp,
    /// With DC: time since the last SYNC0 when the frame passed the reference clock, ns.
    pub sync0_phase_ns: Option<u64>,
}

impl OpGroup {
    /// One process-data exchange: the whole image in one frame (bring-up checks that it
    /// fits, [`check_fits_one_frame`]) with each SubDevice's AL status, plus the DC time
    /// with DC.
    pub async fn exchange(
        &self,
        maindevice: &MainDevice<'_>,
    ) -> std::result::Result<Exchanged, ethercrab::error::Error> {
        match self {
            OpGroup::Free(g) => {
                let r = g.tx_rx(maindevice).await?;
                Ok(Exchanged {
                    working_counter: r.working_counter,
                    not_op: NotOp::from_states(&r.subdevice_states),
                    sync0_phase_ns: None,
                })
            }
            OpGroup::Synced(g) => {
                let r = g.tx_rx_dc(maindevice).await?;
                Ok(Exchanged {
                    working_counter: r.working_counter,
                    not_op: NotOp::from_states(&r.subdevice_states),
                    sync0_phase_ns: Some(r.extra.cycle_start_offset.as_nanos() as u64),
                })
            }
        }
    }

    /// Runs `f` on SubDevice `index`'s inputs; `None` when there is no such SubDevice.
    /// ethercrab locks the image per SubDevice (it has no group-wide accessor). Must not
    /// be called while an exchange is in flight (the exchange holds the image).
    pub fn with_inputs<R>(
        &self,
        maindevice: &MainDevice<'_>,
        index: usize,
        f: impl FnOnce(&[u8]) -> R,
    ) -> Option<R> {
        match self {
            OpGroup::Free(g) => Some(f(&g.subdevice(maindevice, index).ok()?.inputs_raw())),
            OpGroup::Synced(g) => Some(f(&g.subdevice(maindevice, index).ok()?.inputs_raw())),
        }
    }

    /// Runs `f` on SubDevice `index`'s outputs; `None` when there is no such SubDevice.
    /// Same conditions as [`OpGroup::with_inputs`].
    pub fn with_outputs<R>(
        &self,
        maindevice: &MainDevice<'_>,
        index: usize,
        f: impl FnOnce(&mut [u8]) -> R,
    ) -> Option<R> {
        match self {
            OpGroup::Free(g) => Some(f(&mut g
                .subdevice(maindevice, index)
                .ok()?
                .outputs_raw_mut())),
            OpGroup::Synced(g) => Some(f(&mut g
                .subdevice(maindevice, index)
                .ok()?
                .outputs_raw_mut())),
        }
    }

    /// Brings the group back to INIT (OP → SAFE-OP → PRE-OP → INIT).
    pub async fn into_init(self, maindevice: &MainDevice<'_>) -> Result<()> {
        let fail = |e: ethercrab::error::Error| Error::bus(format!("going to INIT: {e}"));
        match self {
            OpGroup::Free(g) => {
                let g = g.into_safe_op(maindevice).await.map_err(fail)?;
                let g = g.into_pre_op(maindevice).await.map_err(fail)?;
                g.into_init(maindevice).await.map_err(fail)?;
            }
            OpGroup::Synced(g) => {
                let g = g.into_safe_op(maindevice).await.map_err(fail)?;
                let g = g.into_pre_op(maindevice).await.map_err(fail)?;
                g.into_init(maindevice).await.map_err(fail)?;
            }
        }
        Ok(())
    }
}

/// One CiA-402 drive found on the bus.
#[derive(Debug, Clone)]
pub struct Drive {
    /// What the executor reports about it.
    pub info: DriveInfo,
    /// Where its objects lie in its process image.
    pub layout: DriveLayout,
}

/// The bus after bring-up: the group on its way to OP (requested) and the drives.
pub struct Bus {
    pub group: OpGroup,
    pub drives: Vec<Drive>,
    /// Name of every SubDevice, drive or not, in bus order.
    pub subdevices: Vec<String>,
    /// Working counter of a healthy LRW: 1 per SubDevice with inputs, 2 per SubDevice
    /// with outputs.
    pub expected_working_counter: u16,
}

/// ethercrab's MainDevice with the timeouts documented at the top of this module.
pub fn main_device<'sto>(pdu_loop: PduLoop<'sto>, config: &ExecutorConfig) -> MainDevice<'sto> {
    MainDevice::new(
        pdu_loop,
        Timeouts {
            state_transition: Duration::try_from_secs_f64(config.state_timeout)
                .unwrap_or(Duration::MAX),
            pdu: Duration::MAX,
            eeprom: Duration::from_millis(200),
            wait_loop_delay: Duration::from_micros(500),
            mailbox_echo: Duration::from_secs(1),
            mailbox_response: Duration::from_secs(2),
        },
        MainDeviceConfig {
            dc_static_sync_iterations: if config.distributed_clocks {
                DC_STATIC_SYNC_ITERATIONS
            } else {
                0
            },
            retry_behaviour: RetryBehaviour::None,
        },
    )
}

/// `fut`'s output, or `None` when it takes longer than `limit` (it is dropped then).
pub async fn deadline<T>(limit: Duration, fut: impl Future<Output = T>) -> Option<T> {
    let timeout = async {
        async_io::Timer::after(limit).await;
        None
    };
    futures_lite::future::or(async { Some(fut.await) }, timeout).await
}

/// `fut` with a time limit; `what` names the step in the error.
pub async fn within<T>(
    what: impl FnOnce() -> String,
    limit: Duration,
    fut: impl Future<Output = std::result::Result<T, ethercrab::error::Error>>,
) -> Result<T> {
    match deadline(limit, fut).await {
        Some(Ok(v)) => Ok(v),
        Some(Err(e)) => Err(Error::bus(format!("{}: {e}", what()))),
        None => Err(Error::bus(format!(
            "{}: no answer within {:.1} s",
            what(),
            limit.as_secs_f64()
        ))),
    }
}

/// An SDO read of `index:sub` under [`BRING_UP_STEP`]; errors name drive and object.
async fn sdo_read<T, S>(sd: &SubDeviceRef<'_, S>, drive: &DriveId, index: u16, sub: u8) -> Result<T>
where
    T: ethercrab::EtherCrabWireReadSized,
    S: std::ops::Deref<Target = SubDevice>,
{
    sdo(drive, index, sub, SdoAccess::Read, sd.sdo_read(index, sub)).await
}

/// An SDO write of `index:sub` under [`BRING_UP_STEP`]; errors name drive and object.
async fn sdo_write<T, S>(
    sd: &SubDeviceRef<'_, S>,
    drive: &DriveId,
    index: u16,
    sub: u8,
    value: T,
) -> Result<()>
where
    T: ethercrab::EtherCrabWireWrite,
    S: std::ops::Deref<Target = SubDevice>,
{
    sdo(
        drive,
        index,
        sub,
        SdoAccess::Write,
        sd.sdo_write(index, sub, value),
    )
    .await
}

/// `access` of `index:sub` under [`BRING_UP_STEP`], its failure an [`Error::Sdo`].
async fn sdo<T>(
    drive: &DriveId,
    index: u16,
    subindex: u8,
    access: SdoAccess,
    fut: impl Future<Output = std::result::Result<T, ethercrab::error::Error>>,
) -> Result<T> {
    let detail = match deadline(BRING_UP_STEP, fut).await {
        Some(Ok(v)) => return Ok(v),
        Some(Err(e)) => e.to_string(),
        None => format!("no answer within {:.1} s", BRING_UP_STEP.as_secs_f64()),
    };
    Err(Error::Sdo {
        drive: drive.clone(),
        object: ObjectAddress { index, subindex },
        access,
        detail,
    })
}

/// The value/exponent pair of 0x60C2 for a period of `ns`: `value * 10^exponent` s, the
/// coarsest exact one with value <= 255, else the finest rounded one with value <= 255.
pub fn interpolation_period(ns: u64) -> (u8, i8) {
    let unit = |exponent: i8| 10u64.pow((9 + i32::from(exponent)) as u32);
    if let Some(e) = (-9i8..=0)
        .rev()
        .find(|&e| ns.is_multiple_of(unit(e)) && ns / unit(e) <= 255)
    {
        return ((ns / unit(e)) as u8, e);
    }
    (-9i8..=0)
        .map(|e| ((ns as f64 / unit(e) as f64).round(), e))
        .find(|&(v, _)| v <= 255.0)
        .map_or((255, 0), |(v, e)| (v.max(1.0) as u8, e))
}

/// Reads back the entries of every PDO assigned in `assignment` (0x1C12 or 0x1C13), in
/// image order. Errors name the drive and the object that could not be read.
async fn read_assigned<S>(
    sd: &SubDeviceRef<'_, S>,
    drive: &DriveId,
    assignment: u16,
) -> Result<Vec<MappedEntry>>
where
    S: std::ops::Deref<Target = SubDevice>,
{
    let mut entries = Vec::new();
    for pdo in assigned_pdos(sd, drive, assignment).await? {
        let count: u8 = sdo_read(sd, drive, pdo, 0).await?;
        for j in 1..=count {
            let raw: u32 = sdo_read(sd, drive, pdo, j).await?;
            entries.push(MappedEntry::from_raw(raw));
        }
    }
    Ok(entries)
}

/// True when the SubDevice is a CiA-402 drive that can run CSP: 0x6502 has the CSP bit,
/// or (without a readable 0x6502) its RxPDO mapping carries a controlword.
async fn is_csp_drive<S>(sd: &SubDeviceRef<'_, S>, name: &DriveId) -> bool
where
    S: std::ops::Deref<Target = SubDevice>,
{
    match sdo_read::<u32, S>(sd, name, objects::SUPPORTED_DRIVE_MODES, 0).await {
        Ok(modes) => modes & (1 << 7) != 0,
        Err(_) => read_assigned(sd, name, objects::SM2_PDO_ASSIGNMENT)
            .await
            .is_ok_and(|e| e.iter().any(|e| e.index == objects::CONTROLWORD)),
    }
}

/// The mapping tpj asks for, with the optional objects the drive's dictionary has.
async fn wanted_mapping<S>(
    sd: &SubDeviceRef<'_, S>,
    name: &DriveId,
) -> (Vec<MappedEntry>, Vec<MappedEntry>)
where
    S: std::ops::Deref<Target = SubDevice>,
{
    let entry = |index, bits| MappedEntry {
        index,
        sub_index: 0,
        bits,
    };
    let mut outputs = vec![
        entry(objects::CONTROLWORD, 16),
        entry(objects::TARGET_POSITION, 32),
    ];
    let mut inputs = vec![
        entry(objects::STATUSWORD, 16),
        entry(objects::POSITION_ACTUAL, 32),
    ];
    let exists32 = async |index| sdo_read::<i32, S>(sd, name, index, 0).await.is_ok();
    let exists16 = async |index| sdo_read::<u16, S>(sd, name, index, 0).await.is_ok();
    if exists32(objects::VELOCITY_OFFSET).await {
        outputs.push(entry(objects::VELOCITY_OFFSET, 32));
    }
    if exists16(objects::TORQUE_OFFSET).await {
        outputs.push(entry(objects::TORQUE_OFFSET, 16));
    }
    if exists32(objects::VELOCITY_ACTUAL).await {
        inputs.push(entry(objects::VELOCITY_ACTUAL, 32));
    }
    if exists16(objects::TORQUE_ACTUAL).await {
        inputs.push(entry(objects::TORQUE_ACTUAL, 16));
    }
    if exists16(objects::ERROR_CODE).await {
        inputs.push(entry(objects::ERROR_CODE, 16));
    }
    (outputs, inputs)
}

/// How far a [`remap`] changed the drive before it failed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Changed {
    /// Not at all (the first write was refused).
    Nothing,
    /// The assignment was cleared; the mapping object is intact.
    Assignment,
    /// The mapping object was cleared too (and maybe partly written).
    Mapping,
}

/// Writes one PDO mapping object and assigns it alone to its sync manager, with the
/// standard sequence: clear the assignment, clear the mapping, write the entries, set
/// the entry count, assign the PDO, set the assignment count. On failure, how far it got.
async fn remap<S>(
    sd: &SubDeviceRef<'_, S>,
    name: &DriveId,
    assignment: u16,
    pdo: u16,
    entries: &[MappedEntry],
) -> std::result::Result<(), Changed>
where
    S: std::ops::Deref<Target = SubDevice>,
{
    let refused = |changed| move |_: Error| changed;
    sdo_write(sd, name, assignment, 0, 0u8)
        .await
        .map_err(refused(Changed::Nothing))?;
    sdo_write(sd, name, pdo, 0, 0u8)
        .await
        .map_err(refused(Changed::Assignment))?;
    let refused = refused(Changed::Mapping);
    for (i, e) in entries.iter().enumerate() {
        sdo_write(sd, name, pdo, i as u8 + 1, e.raw())
            .await
            .map_err(refused)?;
    }
    sdo_write(sd, name, pdo, 0, entries.len() as u8)
        .await
        .map_err(refused)?;
    sdo_write(sd, name, assignment, 1, pdo)
        .await
        .map_err(refused)?;
    sdo_write(sd, name, assignment, 0, 1u8)
        .await
        .map_err(refused)
}

/// The PDOs assigned in `assignment` now (to restore them after a refused remap).
async fn assigned_pdos<S>(
    sd: &SubDeviceRef<'_, S>,
    name: &DriveId,
    assignment: u16,
) -> Result<Vec<u16>>
where
    S: std::ops::Deref<Target = SubDevice>,
{
    let count: u8 = sdo_read(sd, name, assignment, 0).await?;
    let mut pdos = Vec::with_capacity(usize::from(count));
    for i in 1..=count {
        pdos.push(sdo_read(sd, name, assignment, i).await?);
    }
    Ok(pdos)
}

/// The raw entries of mapping object `pdo` now (to restore them after a refused remap).
async fn mapping_entries<S>(sd: &SubDeviceRef<'_, S>, name: &DriveId, pdo: u16) -> Result<Vec<u32>>
where
    S: std::ops::Deref<Target = SubDevice>,
{
    let count: u8 = sdo_read(sd, name, pdo, 0).await?;
    let mut entries = Vec::with_capacity(usize::from(count));
    for i in 1..=count {
        entries.push(sdo_read(sd, name, pdo, i).await?);
    }
    Ok(entries)
}

/// Writes `values` back as the list object `index` (subindex 0 cleared, the values,
/// then the count): a PDO assignment or mapping. Errors name drive and object.
async fn restore_list<S, T>(
    sd: &SubDeviceRef<'_, S>,
    name: &DriveId,
    index: u16,
    values: &[T],
) -> Result<()>
where
    S: std::ops::Deref<Target = SubDevice>,
    T: ethercrab::EtherCrabWireWrite + Copy,
{
    let restoring = |e: Error| match e {
        Error::Sdo {
            drive,
            object,
            access,
            detail,
        } => Error::Sdo {
            drive,
            object,
            access,
            detail: format!("{detail} (restoring {index:#06x} after a refused remap)"),
        },
        other => other,
    };
    sdo_write(sd, name, index, 0, 0u8)
        .await
        .map_err(restoring)?;
    for (i, &v) in values.iter().enumerate() {
        sdo_write(sd, name, index, i as u8 + 1, v)
            .await
            .map_err(restoring)?;
    }
    sdo_write(sd, name, index, 0, values.len() as u8)
        .await
        .map_err(restoring)
}

/// Remaps `pdo` and its `assignment` to `entries`; true when the drive took it. A drive
/// that refuses gets back the mapping and the assignment it had (read first; a drive
/// whose objects cannot be read is left alone); a failed restore is an error.
async fn try_remap<S>(
    sd: &SubDeviceRef<'_, S>,
    name: &DriveId,
    assignment: u16,
    pdo: u16,
    entries: &[MappedEntry],
) -> Result<bool>
where
    S: std::ops::Deref<Target = SubDevice>,
{
    let (Ok(assigned), Ok(mapped)) = (
        assigned_pdos(sd, name, assignment).await,
        mapping_entries(sd, name, pdo).await,
    ) else {
        return Ok(false);
    };
    let changed = match remap(sd, name, assignment, pdo, entries).await {
        Ok(()) => return Ok(true),
        Err(changed) => changed,
    };
    if changed == Changed::Mapping {
        restore_list(sd, name, pdo, &mapped).await?;
    }
    if changed != Changed::Nothing {
        restore_list(sd, name, assignment, &assigned).await?;
    }
    Ok(false)
}

/// Configures one drive in PRE-OP and returns what it ended up with.
async fn configure_drive<S>(
    sd: &mut SubDeviceRef<'_, S>,
    index: usize,
    subdevice: usize,
    config: &ExecutorConfig,
) -> Result<Drive>
where
    S: std::ops::DerefMut<Target = SubDevice>,
{
    let name = DriveId {
        index,
        name: sd.name().to_string(),
        address: sd.configured_address(),
    };
    sdo_write(sd, &name, objects::MODES_OF_OPERATION, 0, objects::MODE_CSP).await?;

    // Remap; a drive that refuses keeps (or gets back) its own mapping.
    let (outputs, inputs) = wanted_mapping(sd, &name).await;
    let mut remapped = true;
    for (assignment, pdo, entries) in [
        (
            objects::SM2_PDO_ASSIGNMENT,
            objects::RXPDO_MAPPING,
            &outputs,
        ),
        (objects::SM3_PDO_ASSIGNMENT, objects::TXPDO_MAPPING, &inputs),
    ] {
        remapped &= try_remap(sd, &name, assignment, pdo, entries).await?;
    }

    let (value, exponent) = interpolation_period(config.cycle_period_ns);
    // Optional on drives that take the period from SYNC0 alone.
    let _ = sdo_write(sd, &name, objects::INTERPOLATION_TIME_PERIOD, 1, value).await;
    let _ = sdo_write(sd, &name, objects::INTERPOLATION_TIME_PERIOD, 2, exponent).await;

    let dc = config.distributed_clocks
        && matches!(sd.dc_support(), DcSupport::Bits32 | DcSupport::Bits64);
    if dc {
        sd.set_dc_sync(DcSync::Sync0);
        // Where the drive has the SM2 synchronisation object at all.
        let _ = sdo_write(sd, &name, SM2_SYNCHRONISATION, 1, SYNC_TYPE_DC_SYNC0).await;
    }

    let rx = read_assigned(sd, &name, objects::SM2_PDO_ASSIGNMENT).await?;
    let tx = read_assigned(sd, &name, objects::SM3_PDO_ASSIGNMENT).await?;
    let layout = pdo_layout::compute(&name, &rx, &tx)?;
    let identity = sd.identity();
    Ok(Drive {
        info: DriveInfo {
            name: sd.name().to_string(),
            subdevice,
            address: sd.configured_address(),
            vendor_id: identity.vendor_id,
            product_code: identity.product_id,
            revision: identity.revision,
            serial: identity.serial,
            remapped,
            velocity_offset: layout.velocity_offset.is_some(),
            torque_offset: layout.torque_offset.is_some(),
            velocity_actual: layout.velocity_actual.is_some(),
            torque_actual: layout.torque_actual.is_some(),
            error_code: layout.error_code.is_some(),
            distributed_clocks: dc,
        },
        layout,
    })
}

/// PRE-OP with the image configured → SAFE-OP → OP requested; `limit` bounds each.
async fn into_op<DC>(
    group: SubDeviceGroup<MAX_SUBDEVICES, MAX_PDI, DefaultLock, PreOpPdi, DC>,
    maindevice: &MainDevice<'_>,
    limit: Duration,
) -> Result<SubDeviceGroup<MAX_SUBDEVICES, MAX_PDI, DefaultLock, Op, DC>> {
    let what = |w: &str| {
        let w = w.to_string();
        move || w
    };
    let group = within(
        what("PRE-OP -> SAFE-OP"),
        limit,
        group.into_safe_op(maindevice),
    )
    .await?;
    within(
        what("requesting OP"),
        limit,
        group.request_into_op(maindevice),
    )
    .await
}

/// Checks every drive's layout against the image ethercrab configured and that one
/// exchange fits one frame, and sums the expected working counter.
fn check_images<DC>(
    group: &SubDeviceGroup<MAX_SUBDEVICES, MAX_PDI, DefaultLock, PreOpPdi, DC>,
    maindevice: &MainDevice<'_>,
    drives: &[Drive],
    dc: bool,
) -> Result<u16> {
    let mut working_counter = 0u16;
    let mut pdi_len = 0;
    for (i, sd) in group.iter(maindevice).enumerate() {
        let io = sd.io_raw();
        let (inputs, outputs) = (io.inputs().len(), io.outputs().len());
        pdi_len += inputs + outputs;
        working_counter += u16::from(inputs > 0) + 2 * u16::from(outputs > 0);
        if let Some((k, d)) = drives
            .iter()
            .enumerate()
            .find(|(_, d)| d.info.subdevice == i)
        {
            d.layout.check_image(&d.info.id(k), outputs, inputs)?;
        }
    }
    check_fits_one_frame(pdi_len, group.len(), dc)?;
    Ok(working_counter)
}

/// Discovers and configures the bus on `interface` (named in errors) and requests OP.
pub async fn bring_up(
    maindevice: &MainDevice<'_>,
    interface: &str,
    config: &ExecutorConfig,
) -> Result<Bus> {
    let mut group: SubDeviceGroup<MAX_SUBDEVICES, MAX_PDI, DefaultLock, PreOp> = within(
        || format!("{interface}: discovering SubDevices"),
        BRING_UP_STEP,
        maindevice.init_single_group(ethercrab::std::ethercat_now),
    )
    .await?;
    if group.is_empty() {
        return Err(Error::bus(format!("{interface}: no SubDevice answered")));
    }

    let mut drives = Vec::new();
    for (subdevice, mut sd) in group.iter_mut(maindevice).enumerate() {
        // Errors while probing are not reported: the SubDevice is then no CSP drive.
        let probe = DriveId {
            index: subdevice,
            name: sd.name().to_string(),
            address: sd.configured_address(),
        };
        if is_csp_drive(&sd, &probe).await {
            let index = drives.len();
            drives.push(configure_drive(&mut sd, index, subdevice, config).await?);
        }
    }
    if drives.is_empty() {
        return Err(Error::bus(format!(
            "{interface}: {} SubDevices but no CiA-402 drive with CSP (0x6502 bit 7)",
            group.len()
        )));
    }
    if let Some((joint, j)) = config
        .joints
        .iter()
        .enumerate()
        .find(|(_, j)| j.drive >= drives.len())
    {
        return Err(Error::NoSuchDrive {
            joint,
            drive: j.drive,
            drives: drives.len(),
        });
    }

    // A state change may take the state timeout; every step has a bound besides.
    let state_timeout = Duration::try_from_secs_f64(config.state_timeout).unwrap_or(Duration::MAX);
    let limit = BRING_UP_STEP.saturating_add(state_timeout);
    let group = within(
        || "configuring the process image".to_string(),
        limit,
        group.into_pre_op_pdi(maindevice),
    )
    .await?;
    let dc = drives.iter().any(|d| d.info.distributed_clocks);
    let expected_working_counter = check_images(&group, maindevice, &drives, dc)?;
    let subdevices = group
        .iter(maindevice)
        .map(|sd| sd.name().to_string())
        .collect();

    let period = Duration::from_nanos(config.cycle_period_ns);
    let group = if dc {
        let dc = DcConfiguration {
            start_delay: SYNC0_START_DELAY,
            sync0_period: period,
            sync0_shift: period / 2,
        };
        let group = within(
            || "configuring SYNC0".to_string(),
            limit,
            group.configure_dc_sync(maindevice, dc),
        )
        .await?;
        OpGroup::Synced(into_op(group, maindevice, limit).await?)
    } else {
        OpGroup::Free(into_op(group, maindevice, limit).await?)
    };
    Ok(Bus {
        group,
        drives,
        subdevices,
        expected_working_counter,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_exchange_must_fit_one_frame() {
        // 1112 bytes of PDUs: the LRW (data + 12) and 14 per SubDevice (+ 20 with DC).
        assert!(check_fits_one_frame(0, 64, true).is_ok());
        assert!(check_fits_one_frame(1100, 0, false).is_ok());
        assert!(check_fits_one_frame(1100 - 14, 1, false).is_ok());
        assert!(check_fits_one_frame(1100 - 14 + 1, 1, false).is_err());
        assert!(check_fits_one_frame(1100 - 14 - 20, 1, true).is_ok());
        let Err(Error::Bus { detail: e }) = check_fits_one_frame(1100 - 14 - 19, 1, true) else {
            panic!("fits");
        };
        assert!(e.contains("1067 bytes of image"), "{e}");
        assert!(e.contains("need 1113 bytes, one frame holds 1112"), "{e}");
        // Six drives of 26 bytes each fit easily.
        assert!(check_fits_one_frame(6 * 26, 6, true).is_ok());
    }

    #[test]
    fn not_op_names_every_subdevice_out_of_op() {
        use SubDeviceState::{Op, PreOp, SafeOp};
        let all_op = NotOp::from_states(&[Op, Op]);
        assert!(!all_op.any());
        assert_eq!(all_op.first(), None);
        assert_eq!(all_op, NotOp::default());
        let some = NotOp::from_states(&[Op, SafeOp, Op, PreOp]);
        assert!(some.any());
        assert_eq!(some.first(), Some((1, SafeOp)));
        assert_eq!(some.state(0), None);
        assert_eq!(some.state(3), Some(PreOp));
        assert_eq!(some.state(MAX_SUBDEVICES), None);
        assert_eq!(some.iter().collect::<Vec<_>>(), [(1, SafeOp), (3, PreOp)]);
        let names = ["a".to_string(), "coupler".to_string()];
        assert_eq!(
            some.describe(&names),
            format!("SubDevice 1 (coupler) is in {SafeOp}, SubDevice 3 is in {PreOp}")
        );
    }

    #[test]
    fn interpolation_period_is_exact_when_it_can_be() {
        assert_eq!(interpolation_period(1_000_000), (1, -3));
        assert_eq!(interpolation_period(500_000), (5, -4));
        assert_eq!(interpolation_period(250_000), (25, -5));
        assert_eq!(interpolation_period(125_000), (125, -6));
        assert_eq!(interpolation_period(4_000_000), (4, -3));
        assert_eq!(interpolation_period(2_000_000_000), (2, 0));
        // 1.234567 ms has no exact form with value <= 255: 123 * 10^-5 s.
        assert_eq!(interpolation_period(1_234_567), (123, -5));
    }
}
