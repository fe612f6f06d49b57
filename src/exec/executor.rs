//! The executor: owns the bus thread, which brings the bus up, runs the cyclic loop from
//! open to close and takes the bus down again; executions are handed to it and their
//! reports handed back.
//!
//! Lifetimes: the bus thread owns ethercrab's frame storage (a `Box`), and everything
//! that borrows it — the MainDevice, the group, the link thread moving frames (a scoped
//! thread) — lives and ends inside that thread's scope, so the storage is freed only
//! after all of them are gone; the borrow checker enforces it, no leak, no `'static`.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, mpsc};
use std::thread::JoinHandle;
use std::time::Duration;

use super::bus::{self, Storage};
use super::config::ExecutorConfig;
use super::cyclic::{self, Request};
use super::execution::Execution;
use super::link::LinkSpec;
use super::report::ExecReport;
use crate::Trajectory;
use crate::error::{Error, Result};

/// A CiA-402 drive the executor found on the bus, as configured.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct DriveInfo {
    /// Name from the SubDevice's SII.
    pub name: String,
    /// Position among all SubDevices on the bus (0 = first after the MainDevice).
    pub subdevice: usize,
    /// Configured station address.
    pub address: u16,
    /// Identity (0x1018 / SII).
    pub vendor_id: u32,
    pub product_code: u32,
    pub revision: u32,
    pub serial: u32,
    /// False when the drive refused tpj's PDO mapping and kept its own (fixed) one.
    pub remapped: bool,
    /// Which optional objects its process image carries: 0x60B1, 0x60B2 (outputs),
    /// 0x606C, 0x6077, 0x603F (inputs).
    pub velocity_offset: bool,
    pub torque_offset: bool,
    pub velocity_actual: bool,
    pub torque_actual: bool,
    pub error_code: bool,
    /// Synchronised by DC SYNC0 at the cycle period.
    pub distributed_clocks: bool,
}

impl std::fmt::Display for DriveInfo {
    /// One line: name, address, identity, mapping, optional objects, DC.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let optional: Vec<&str> = [
            (self.velocity_offset, "0x60B1"),
            (self.torque_offset, "0x60B2"),
            (self.velocity_actual, "0x606C"),
            (self.torque_actual, "0x6077"),
            (self.error_code, "0x603F"),
        ]
        .iter()
        .filter_map(|&(mapped, name)| mapped.then_some(name))
        .collect();
        write!(
            f,
            "{} at {:#06x} (SubDevice {}, vendor {:#010x}, product {:#010x}, revision {}, \
             serial {}): {} mapping, optional objects [{}], {}",
            self.name,
            self.address,
            self.subdevice,
            self.vendor_id,
            self.product_code,
            self.revision,
            self.serial,
            if self.remapped {
                "tpj's"
            } else {
                "its own (fixed)"
            },
            optional.join(", "),
            if self.distributed_clocks {
                "DC SYNC0"
            } else {
                "free run"
            }
        )
    }
}

/// Flags shared between the executor's callers and the bus thread.
#[derive(Debug, Default)]
pub struct Control {
    /// Set by `stop`, read every cycle by the running execution.
    pub stop: AtomicBool,
    /// An `execute` is in progress.
    busy: AtomicBool,
}

/// Clears the busy flag when an `execute` ends, however it ends.
struct BusyGuard<'a>(&'a AtomicBool);

impl Drop for BusyGuard<'_> {
    fn drop(&mut self) {
        self.0.store(false, Ordering::Release);
    }
}

/// Stack of the bus thread: ethercrab's bring-up futures hold whole groups by value.
const BUS_THREAD_STACK: usize = 16 << 20;
/// Time allowed for taking the bus to INIT at close.
const SHUTDOWN_TIMEOUT: Duration = Duration::from_secs(10);

/// An open EtherCAT bus with its CiA-402 drives in OP and the cyclic thread running.
/// `Send + Sync`: `execute` and `stop` may be called from any thread.
pub struct Executor {
    config: ExecutorConfig,
    drives: Vec<DriveInfo>,
    control: Arc<Control>,
    requests: Option<mpsc::Sender<Request>>,
    thread: Option<JoinHandle<Result<()>>>,
}

impl Executor {
    /// Opens the bus on `interface` — `sim:N...` for N emulated drives in-process (see
    /// `emulator::faults::SimSpec::parse`), anything else a network interface opened as
    /// a raw socket — configures every CiA-402 drive for CSP, brings the bus to OP and
    /// starts the cyclic thread. Errors: `InvalidArgument` for a bad configuration or
    /// `sim:` name, `EtherCat` naming interface, drive and object otherwise.
    pub fn open(interface: &str, config: &ExecutorConfig) -> Result<Executor> {
        config.validate(None)?;
        let link = LinkSpec::parse(interface)?;
        let control = Arc::new(Control::default());
        let (ready_tx, ready_rx) = mpsc::sync_channel(1);
        let (requests_tx, requests_rx) = mpsc::channel();
        let thread = {
            let config = config.clone();
            let control = Arc::clone(&control);
            std::thread::Builder::new()
                .name("tpj-ethercat".to_string())
                .stack_size(BUS_THREAD_STACK)
                .spawn(move || bus_thread(link, config, control, requests_rx, ready_tx))
                .map_err(|e| Error::EtherCat(format!("starting the bus thread: {e}")))?
        };
        match ready_rx.recv() {
            Ok(Ok(drives)) => Ok(Executor {
                config: config.clone(),
                drives,
                control,
                requests: Some(requests_tx),
                thread: Some(thread),
            }),
            Ok(Err(e)) => {
                drop(requests_tx);
                let _ = thread.join();
                Err(e)
            }
            Err(_) => {
                drop(requests_tx);
                let ended = match thread.join() {
                    Ok(Err(e)) => e.to_string(),
                    Ok(Ok(())) => "without an error".to_string(),
                    Err(_) => "by a panic".to_string(),
                };
                Err(Error::EtherCat(format!(
                    "{interface}: the bus thread ended during bring-up {ended}"
                )))
            }
        }
    }

    /// Cycles an execution of `trajectory` runs when it completes or stops while frames
    /// flow: streaming and the settle time, a stop ramp, two state transitions of at
    /// most the state timeout, and a margin. A stop under heavy frame loss can take
    /// longer (the ramp advances only with commands sent): record more to keep all of it.
    pub fn cycles_to_record(&self, trajectory: &Trajectory) -> usize {
        let c = &self.config;
        let cycles = c
            .cycles(trajectory.duration() + c.settle_time)
            .saturating_add(c.cycles(c.stop_ramp_time))
            .saturating_add(c.cycles(c.state_timeout).saturating_mul(2))
            .saturating_add(16);
        usize::try_from(cycles).unwrap_or(usize::MAX)
    }

    /// The CiA-402 drives on the bus, in bus order (drive i of the joint map).
    pub fn drives(&self) -> &[DriveInfo] {
        &self.drives
    }

    /// Streams `trajectory` (see `execution` for the phases and stops) and returns its
    /// report; blocks until the drives are disabled again. The first `record_cycles`
    /// cycles' commanded and actual values are recorded (0: none; buffers allocated
    /// before the first cycle; [`Executor::cycles_to_record`] covers a whole run). Err only before anything moves: a bad trajectory or
    /// joint map (`InvalidArgument`), a drive count that does not match the trajectory or
    /// a bus that is down (`EtherCat`), another `execute` running (`Busy`). Every started
    /// execution, including a refused start, is `Ok` with its `stop_reason`.
    pub fn execute(&self, trajectory: &Trajectory, record_cycles: usize) -> Result<ExecReport> {
        if self.control.busy.swap(true, Ordering::AcqRel) {
            return Err(Error::Busy(
                "another execute is running on this executor".to_string(),
            ));
        }
        let _busy = BusyGuard(&self.control.busy);
        let execution = Execution::new(trajectory, &self.config, &self.drives, record_cycles)?;
        let gone = || Error::EtherCat("the bus thread has ended".to_string());
        let requests = self.requests.as_ref().ok_or_else(gone)?;
        let (reply_tx, reply_rx) = mpsc::sync_channel(1);
        self.control.stop.store(false, Ordering::Release);
        requests
            .send(Request {
                execution: Box::new(execution),
                reply: reply_tx,
            })
            .map_err(|_| gone())?;
        reply_rx.recv().map_err(|_| gone())?
    }

    /// Asks a running `execute` to stop (controlled stop, `StopRequested`). Any thread;
    /// a no-op when nothing is executing.
    pub fn stop(&self) {
        if self.control.busy.load(Ordering::Acquire) {
            self.control.stop.store(true, Ordering::Release);
        }
    }

    /// Takes the bus to INIT, ends the cyclic and link threads and frees everything
    /// (as dropping does). A SubDevice that does not reach INIT is reported on stderr;
    /// the next `open` resets the bus anyway.
    pub fn close(self) {}
}

impl Drop for Executor {
    fn drop(&mut self) {
        // Closing the request channel ends the cyclic loop at its next idle cycle.
        self.requests = None;
        let ended = match self.thread.take().map(JoinHandle::join) {
            Some(Ok(result)) => result,
            Some(Err(_)) => Err(Error::EtherCat("the bus thread panicked".to_string())),
            None => Ok(()),
        };
        if let Err(e) = ended {
            eprintln!("tpj: closing the executor: {e}");
        }
    }
}

/// The bus thread: bring-up, cyclic loop, shutdown (see the module documentation).
fn bus_thread(
    link: LinkSpec,
    config: ExecutorConfig,
    control: Arc<Control>,
    requests: mpsc::Receiver<Request>,
    ready: mpsc::SyncSender<Result<Vec<DriveInfo>>>,
) -> Result<()> {
    let storage = Box::new(Storage::new());
    let Ok((tx, rx, pdu_loop)) = storage.try_split() else {
        let e = Error::EtherCat("the frame storage is already split".to_string());
        let _ = ready.send(Err(e));
        return Ok(());
    };
    let maindevice = bus::main_device(pdu_loop, &config);
    std::thread::scope(|scope| {
        let result = match link.spawn(scope, tx, rx, config.realtime_priority) {
            Err(e) => {
                let _ = ready.send(Err(e));
                Ok(())
            }
            Ok(()) => {
                let up = futures_lite::future::block_on(bus::bring_up(
                    &maindevice,
                    link.name(),
                    &config,
                ));
                match up {
                    Err(e) => {
                        let _ = ready.send(Err(e));
                        Ok(())
                    }
                    Ok(up) => {
                        for w in cyclic::apply_realtime(&config) {
                            eprintln!("tpj: cyclic thread: {w}; continuing without it");
                        }
                        if cyclic::run(&maindevice, &up, &config, &control, &requests, ready) {
                            let down =
                                bus::deadline(SHUTDOWN_TIMEOUT, up.group.into_init(&maindevice));
                            futures_lite::future::block_on(down).unwrap_or_else(|| {
                                Err(Error::EtherCat(format!(
                                    "taking the bus to INIT: no answer within {} s",
                                    SHUTDOWN_TIMEOUT.as_secs()
                                )))
                            })
                        } else {
                            Err(Error::EtherCat(format!(
                                "{}: the link is down; the bus was not taken to INIT",
                                link.name()
                            )))
                        }
                    }
                }
            }
        };
        // SAFETY: the group is gone (into_init consumed it) and the returned PduLoop is
        // dropped at once, never used with any group; release_all also tells the link
        // thread to end, which the scope then joins.
        let _released = unsafe { maindevice.release_all() };
        result
    })
}
