//! tpj's bus bring-up without its cyclic thread: a [`Master`] opens a [`Link`], configures
//! every CiA-402 drive for CSP with tpj's PDO mapping exactly as [`crate::Executor`] does
//! (`bus`), takes the bus to SAFE-OP and requests OP, and then leaves the process data to
//! its caller, one frame per [`Master::send`]. This is the bus of a host that steps a
//! [`crate::Cycle`] itself: a demonstration or test of the per-cycle API against emulated
//! drives, in the shape a SOEM application has (a process image in two byte arrays, one
//! block per drive, exchanged by the caller's cycle).
//!
//! The images: [`Master::outputs`] and [`Master::inputs`] hold every drive's outputs
//! (RxPDO) and inputs (TxPDO) back to back in drive order, each drive's block laid out as
//! its mapping ([`DriveImage`] has the byte offsets). A send copies the outputs into
//! ethercrab's image and runs one frame to its reply (or its timeout); a receive copies
//! the reply's inputs out.
//!
//! Lifetimes: ethercrab's frame storage is borrowed by the MainDevice and by the link
//! thread's TX/RX handles for as long as the master lives, so it is a heap allocation the
//! master owns by raw pointer and frees in [`Drop`] after the bus went to INIT, the
//! MainDevice was released and consumed and the link thread was joined.

use std::future::Future;
use std::mem::ManuallyDrop;
use std::pin::pin;
use std::ptr::NonNull;
use std::task::{Context, Poll, Waker};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use ethercrab::MainDevice;
use tpj_fieldbus::Link;

use crate::bus::{self, Bus, Exchanged, Storage};
use crate::config::ExecutorConfig;
use crate::drive::DriveInfo;
use crate::error::{Error, Result};
use crate::pdo_layout::Field;

/// Time allowed for taking the bus to INIT when the master is dropped.
const SHUTDOWN_TIMEOUT: Duration = Duration::from_secs(10);
/// Sleep between looks at a frame in flight.
const POLL_INTERVAL: Duration = Duration::from_micros(20);

/// Where one drive's objects lie in the master's images, bytes. `outputs` and `inputs`
/// are the offsets of the drive's block in [`Master::outputs`] and [`Master::inputs`];
/// each object's offset is from the start of its block (`None`: not mapped).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct DriveImage {
    pub outputs: usize,
    pub output_bytes: usize,
    pub inputs: usize,
    pub input_bytes: usize,
    /// Controlword 0x6040 (u16) and target position 0x607A (i32), in the outputs.
    pub controlword: usize,
    pub target_position: usize,
    /// Velocity offset 0x60B1 (i32) and torque offset 0x60B2 (i16), in the outputs.
    pub velocity_offset: Option<usize>,
    pub torque_offset: Option<usize>,
    /// Statusword 0x6041 (u16) and position actual 0x6064 (i32), in the inputs.
    pub statusword: usize,
    pub position_actual: usize,
    /// Velocity actual 0x606C (i32), torque actual 0x6077 (i16), error code 0x603F
    /// (u16), in the inputs.
    pub velocity_actual: Option<usize>,
    pub torque_actual: Option<usize>,
    pub error_code: Option<usize>,
}

/// An open bus whose process data the caller exchanges (see the module documentation).
pub struct Master {
    /// `None` only while dropping.
    bus: Option<Bus>,
    /// Borrows `*storage`; taken and released in `Drop` before the storage is freed.
    maindevice: ManuallyDrop<MainDevice<'static>>,
    link: Option<JoinHandle<()>>,
    /// From `Box::into_raw`; freed in `Drop`.
    storage: NonNull<Storage>,
    images: Vec<DriveImage>,
    outputs: Vec<u8>,
    inputs: Vec<u8>,
    /// The reply of the last send, `None` when it did not come back in time.
    last: Option<Exchanged>,
}

// SAFETY: the one field that is not `Send` by itself is the storage pointer, which stands
// for the `&'static Storage` the MainDevice and the link thread borrow; that reference is
// `Send` (ethercrab's `PduStorage` is `Sync`), as are the other fields (checked below).
unsafe impl Send for Master {}

const _: fn() = || {
    fn send<T: Send>() {}
    send::<&'static Storage>();
    send::<MainDevice<'static>>();
    send::<Bus>();
};

/// The byte offset of `field`, which must start on a byte.
fn byte_offset(field: Field, drive: &DriveInfo, k: usize) -> Result<usize> {
    if !field.bit_offset.is_multiple_of(8) {
        return Err(Error::Drive {
            drive: drive.id(k),
            object: None,
            detail: format!(
                "an object at bit {} of the image: not on a byte boundary",
                field.bit_offset
            ),
        });
    }
    Ok(field.bit_offset / 8)
}

impl Master {
    /// Opens the bus on `link`, configures every CiA-402 drive with `config`'s period,
    /// distributed clocks and state timeout (its other settings are the caller's
    /// business), takes it to SAFE-OP and requests OP, which the drives reach once
    /// process data flows ([`Master::all_op`]). Errors as [`crate::Executor::open_on`]'s
    /// bring-up, and a drive whose objects do not start on byte boundaries.
    pub fn open_on(link: Box<dyn Link>, config: &ExecutorConfig) -> Result<Master> {
        config.validate(None)?;
        let interface = link.name().to_string();
        let storage = NonNull::from(Box::leak(Box::new(Storage::new())));
        // SAFETY: just allocated; it lives until `Drop` (or the error path below) frees it,
        // after everything that borrows it is gone.
        let shared: &'static Storage = unsafe { storage.as_ref() };
        let Ok((tx, rx, pdu_loop)) = shared.try_split() else {
            // SAFETY: nothing borrows the storage: the split failed.
            drop(unsafe { Box::from_raw(storage.as_ptr()) });
            return Err(Error::bus("the frame storage is already split"));
        };
        let maindevice = bus::main_device(pdu_loop, config);
        let mut link = link;
        let thread = std::thread::Builder::new()
            .name("tpj-master-link".to_string())
            .spawn(move || link.run(tx, rx));
        let mut master = Master {
            bus: None,
            maindevice: ManuallyDrop::new(maindevice),
            link: None,
            storage,
            images: Vec::new(),
            outputs: Vec::new(),
            inputs: Vec::new(),
            last: None,
        };
        // From here on `Drop` releases everything, whatever fails.
        master.link =
            Some(thread.map_err(|e| Error::bus(format!("starting the link thread: {e}")))?);
        let up =
            futures_lite::future::block_on(bus::bring_up(&master.maindevice, &interface, config))?;
        let (mut outputs, mut inputs) = (0, 0);
        for (k, d) in up.drives.iter().enumerate() {
            let (l, info) = (&d.layout, &d.info);
            let at = |f: Field| byte_offset(f, info, k);
            let optional = |f: Option<Field>| f.map(at).transpose();
            master.images.push(DriveImage {
                outputs,
                output_bytes: l.output_bytes,
                inputs,
                input_bytes: l.input_bytes,
                controlword: at(l.controlword)?,
                target_position: at(l.target_position)?,
                velocity_offset: optional(l.velocity_offset)?,
                torque_offset: optional(l.torque_offset)?,
                statusword: at(l.statusword)?,
                position_actual: at(l.position_actual)?,
                velocity_actual: optional(l.velocity_actual)?,
                torque_actual: optional(l.torque_actual)?,
                error_code: optional(l.error_code)?,
            });
            outputs += l.output_bytes;
            inputs += l.input_bytes;
        }
        master.outputs = vec![0; outputs];
        master.inputs = vec![0; inputs];
        master.bus = Some(up);
        Ok(master)
    }

    /// The CiA-402 drives, in bus order.
    pub fn drives(&self) -> Vec<DriveInfo> {
        self.bus
            .iter()
            .flat_map(|b| b.drives.iter().map(|d| d.info.clone()))
            .collect()
    }

    /// Where drive `k`'s objects lie in the images; `None` when there is no drive `k`.
    pub fn image(&self, k: usize) -> Option<DriveImage> {
        self.images.get(k).copied()
    }

    /// The output image, written by the caller and sent by [`Master::send`].
    pub fn outputs(&mut self) -> &mut [u8] {
        &mut self.outputs
    }

    /// The input image as the last [`Master::receive`] left it.
    pub fn inputs(&self) -> &[u8] {
        &self.inputs
    }

    /// Working counter of a frame every SubDevice answered.
    pub fn expected_working_counter(&self) -> u16 {
        self.bus.as_ref().map_or(0, |b| b.expected_working_counter)
    }

    /// True when the last frame came back and every SubDevice was in OP.
    pub fn all_op(&self) -> bool {
        self.last.is_some_and(|x| !x.not_op.any())
    }

    /// Copies the output image into the frame and runs one process-data exchange until
    /// its reply, or for at most `timeout` (the frame is then lost, and a reply that
    /// still comes is ignored). True when the reply came.
    pub fn send(&mut self, timeout: Duration) -> bool {
        self.last = None;
        let Some(bus) = self.bus.as_ref() else {
            return false;
        };
        let maindevice: &MainDevice<'_> = &self.maindevice;
        for (d, image) in bus.drives.iter().zip(&self.images) {
            let block = &self.outputs[image.outputs..image.outputs + image.output_bytes];
            bus.group.with_outputs(maindevice, d.info.subdevice, |o| {
                let n = o.len().min(block.len());
                o[..n].copy_from_slice(&block[..n]);
            });
        }
        let mut frame = pin!(bus.group.exchange(maindevice));
        let start = Instant::now();
        self.last = loop {
            match frame.as_mut().poll(&mut Context::from_waker(Waker::noop())) {
                Poll::Ready(reply) => break reply.ok(),
                Poll::Pending if start.elapsed() >= timeout => break None,
                Poll::Pending => std::thread::sleep(POLL_INTERVAL),
            }
        };
        self.last.is_some()
    }

    /// Copies the inputs of the last reply into the input image and returns its working
    /// counter; `None` (the image unchanged) when the last send got no reply. A drive's
    /// block is zeros until the drive has written its inputs once: the emulated drives
    /// write them after each frame from SAFE-OP on, so the first frame reads zeros.
    pub fn receive(&mut self) -> Option<u16> {
        let last = self.last?;
        let bus = self.bus.as_ref()?;
        for (d, image) in bus.drives.iter().zip(&self.images) {
            let block = &mut self.inputs[image.inputs..image.inputs + image.input_bytes];
            bus.group
                .with_inputs(&self.maindevice, d.info.subdevice, |i| {
                    let n = i.len().min(block.len());
                    block[..n].copy_from_slice(&i[..n]);
                });
        }
        Some(last.working_counter)
    }
}

impl Drop for Master {
    /// Takes the bus to INIT (best effort, a failure on stderr), releases the MainDevice,
    /// joins the link thread and frees the frame storage.
    fn drop(&mut self) {
        if let Some(bus) = self.bus.take() {
            let down = bus::deadline(SHUTDOWN_TIMEOUT, bus.group.into_init(&self.maindevice));
            match futures_lite::future::block_on(down) {
                Some(Ok(())) => {}
                Some(Err(e)) => eprintln!("tpj: closing the master: {e}"),
                None => eprintln!("tpj: closing the master: the bus did not reach INIT"),
            }
        }
        // SAFETY: taken once, here; the field is not used after.
        let maindevice = unsafe { ManuallyDrop::take(&mut self.maindevice) };
        {
            // SAFETY: the group is gone (consumed by `into_init` or never built), so
            // nothing uses this MainDevice's frames again; the returned PduLoop ends with
            // this block. Releasing tells the link thread to end.
            let _released = unsafe { maindevice.release_all() };
        }
        if let Some(link) = self.link.take() {
            let _ = link.join();
        }
        // SAFETY: from `Box::into_raw` (`Box::leak`) in `open_on`; the MainDevice and its
        // PduLoop are dropped and the link thread, which held the TX/RX handles, has
        // ended: nothing borrows the storage any more.
        drop(unsafe { Box::from_raw(self.storage.as_ptr()) });
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use tpj_emulator::SimLink;

    #[test]
    fn emulated_drives_reach_op_with_tpjs_mapping_and_answer_in_the_image() {
        let link = SimLink::parse("sim:2?offset=1:0.5").unwrap();
        let mut master = Master::open_on(Box::new(link), &ExecutorConfig::default()).unwrap();
        assert_eq!(master.drives().len(), 2);
        // Controlword, target position, velocity and torque offset; statusword, position,
        // velocity, torque actual and error code: 12 and 14 bytes per drive.
        let second = master.image(1).unwrap();
        assert_eq!((second.outputs, second.output_bytes), (12, 12));
        assert_eq!((second.inputs, second.input_bytes), (14, 14));
        assert_eq!((second.controlword, second.target_position), (0, 2));
        assert_eq!(
            (second.velocity_offset, second.torque_offset),
            (Some(6), Some(10))
        );
        assert_eq!((second.statusword, second.position_actual), (0, 2));
        assert_eq!(
            (
                second.velocity_actual,
                second.torque_actual,
                second.error_code
            ),
            (Some(6), Some(10), Some(12))
        );
        assert!(master.image(2).is_none());
        assert_eq!((master.outputs().len(), master.inputs().len()), (24, 28));
        let mut op = false;
        for _ in 0..2000 {
            op = master.send(Duration::from_secs(1)) && master.all_op();
            if op {
                break;
            }
            std::thread::sleep(Duration::from_millis(1));
        }
        assert!(op, "the bus did not reach OP");
        for _ in 0..10 {
            assert!(master.send(Duration::from_secs(1)));
            assert_eq!(master.receive(), Some(master.expected_working_counter()));
        }
        let at = |image: &[u8], offset: usize| {
            i32::from_le_bytes(image[offset..][..4].try_into().unwrap())
        };
        let counts = (0.5 * 1_048_576.0 / std::f64::consts::TAU) as i32;
        assert!((at(master.inputs(), 14 + 2) - counts).abs() <= 1);
        assert_eq!(at(master.inputs(), 2), 0);
    }
}
