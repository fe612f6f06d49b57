//! The executor: owns the bus thread, which brings the bus up, runs the cyclic loop from
//! open to close and takes the bus down again; executions are handed to it and their
//! reports handed back.
//!
//! Lifetimes: the bus thread owns ethercrab's frame storage (a `Box`), and everything
//! that borrows it — the MainDevice, the group, the link thread moving frames (a scoped
//! thread) — lives and ends inside that thread's scope, so the storage is freed only
//! after all of them are gone; the borrow checker enforces it, no leak, no `'static`.

use std::panic::{self, AssertUnwindSafe};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex, OnceLock, PoisonError, mpsc};
use std::thread::JoinHandle;
use std::time::Duration;

use super::bus::{self, Storage};
use super::config::ExecutorConfig;
use super::cyclic::{self, Request};
use super::drive::DriveInfo;
use super::execution::Execution;
use super::link;
use super::raw_link::RawLink;
use super::realtime;
use super::report::ExecReport;
use crate::error::{Error, Result};
use ethercrab::MainDevice;
use tpj_core::Trajectory;
use tpj_fieldbus::Link;

/// State shared between the executor's callers and the bus thread.
#[derive(Debug, Default)]
struct Control {
    /// The stop flag of the `execute` in progress (`None`: none is). Installed before the
    /// execution is built and removed when `execute` returns, so a `stop` belongs to
    /// exactly one execution: the one running when it takes this lock.
    current: Mutex<Option<Arc<AtomicBool>>>,
    /// Why the bus thread failed (a panic in the cyclic loop); set once, before the
    /// thread lets go of its requests, so every later `execute` fails with it.
    failure: OnceLock<String>,
    /// Tests: the cyclic loop panics in the next execution.
    #[cfg(test)]
    panic_in_cycle: AtomicBool,
}

impl Control {
    fn current(&self) -> std::sync::MutexGuard<'_, Option<Arc<AtomicBool>>> {
        // Nothing panics while holding the lock; a poisoned one is still consistent.
        self.current.lock().unwrap_or_else(PoisonError::into_inner)
    }

    /// The error of an `execute` that finds the bus thread gone.
    fn gone(&self) -> Error {
        Error::bus(match self.failure.get() {
            Some(failure) => failure.clone(),
            None => "the bus thread has ended".to_string(),
        })
    }
}

/// Ends the `execute` in progress when dropped, however it ends: removes its stop flag.
struct BusyGuard<'a>(&'a Control);

impl Drop for BusyGuard<'_> {
    fn drop(&mut self) {
        *self.0.current() = None;
    }
}

/// The message of a panic payload.
fn panic_message(payload: &(dyn std::any::Any + Send)) -> String {
    let message = payload
        .downcast_ref::<&str>()
        .copied()
        .or_else(|| payload.downcast_ref::<String>().map(String::as_str))
        .unwrap_or("(no message)");
    format!("internal error in the cyclic thread: {message}")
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
    /// Opens the bus on the network interface `interface` (a raw socket: needs
    /// `CAP_NET_RAW`), configures every CiA-402 drive for CSP, brings the bus to OP and
    /// starts the cyclic thread. Errors: `Core(InvalidArgument)` for a bad configuration,
    /// the other variants of [`Error`] naming interface, drive and object.
    pub fn open(interface: &str, config: &ExecutorConfig) -> Result<Executor> {
        config.validate(None)?;
        if interface.is_empty() {
            return Err(Error::invalid("interface", "is empty"));
        }
        Self::open_on(Box::new(RawLink::open(interface)?), config)
    }

    /// Like [`open`](Self::open), on any [`Link`]: emulated drives in-process, or a bus
    /// of the caller's own.
    pub fn open_on(link: Box<dyn Link>, config: &ExecutorConfig) -> Result<Executor> {
        config.validate(None)?;
        let interface = link.name().to_string();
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
                .map_err(|e| Error::bus(format!("starting the bus thread: {e}")))?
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
                Err(Error::bus(format!(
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
    /// before the first cycle; [`Executor::cycles_to_record`] covers a whole run).
    ///
    /// Err before anything moves: a bad trajectory or joint map (`Core(InvalidArgument)`,
    /// `NoSuchDrive`), a drive count that does not match the trajectory (`DriveCount`) or a
    /// bus that is down (`LinkDown`, `Bus`),
    /// another `execute` running (`Busy`). Every started execution, including a refused
    /// start, is `Ok` with its `stop_reason` — except when the cyclic thread itself fails
    /// (a panic, i.e. a bug in tpj): then this execution, possibly in motion, gets
    /// `Bus { detail: "internal error in the cyclic thread: ..." }` once the bus thread has sent
    /// disable-voltage commands (best effort) and taken the bus toward INIT, and every
    /// later `execute` fails with the same error at once.
    pub fn execute(&self, trajectory: &Trajectory, record_cycles: usize) -> Result<ExecReport> {
        let stop = Arc::new(AtomicBool::new(false));
        {
            let mut current = self.control.current();
            if current.is_some() {
                return Err(Error::Busy);
            }
            *current = Some(Arc::clone(&stop));
        }
        let _busy = BusyGuard(&self.control);
        if self.control.failure.get().is_some() {
            return Err(self.control.gone());
        }
        let execution = Execution::new(trajectory, &self.config, &self.drives, record_cycles)?;
        let requests = self.requests.as_ref().ok_or_else(|| self.control.gone())?;
        let (reply_tx, reply_rx) = mpsc::sync_channel(1);
        requests
            .send(Request {
                execution: Box::new(execution),
                stop,
                #[cfg(test)]
                panic: self.control.panic_in_cycle.load(Ordering::Relaxed),
                reply: reply_tx,
            })
            .map_err(|_| self.control.gone())?;
        // The bus thread replies, or drops the request (and with it `reply_tx`) when it
        // ends or unwinds: this never waits for a thread that is gone.
        reply_rx.recv().map_err(|_| self.control.gone())?
    }

    /// Asks the running `execute` to stop (controlled stop, `StopRequested`). Any thread.
    /// The stop belongs to the execution in progress when it is called (including one
    /// still being prepared, which then stops at its first cycle); a no-op when nothing
    /// is executing — it is not remembered for a later `execute`.
    pub fn stop(&self) {
        if let Some(stop) = self.control.current().as_ref() {
            stop.store(true, Ordering::Release);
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
            Some(Err(_)) => Err(Error::bus("the bus thread panicked")),
            None => Ok(()),
        };
        if let Err(e) = ended {
            eprintln!("tpj: closing the executor: {e}");
        }
    }
}

/// The bus thread: bring-up, cyclic loop, shutdown (see the module documentation).
/// A panic anywhere in the scope is caught so the links are always released (they end
/// only then, and the scope waits for them); see [`Executor::execute`] for what a panic
/// of the cyclic loop does to a running execution.
fn bus_thread(
    mut link: Box<dyn Link>,
    config: ExecutorConfig,
    control: Arc<Control>,
    requests: mpsc::Receiver<Request>,
    ready: mpsc::SyncSender<Result<Vec<DriveInfo>>>,
) -> Result<()> {
    let storage = Box::new(Storage::new());
    let Ok((tx, rx, pdu_loop)) = storage.try_split() else {
        let e = Error::bus("the frame storage is already split");
        let _ = ready.send(Err(e));
        return Ok(());
    };
    let maindevice = bus::main_device(pdu_loop, &config);
    let interface = link.name().to_string();
    std::thread::scope(|scope| {
        let result = match link::spawn(scope, &mut *link, tx, rx, config.realtime_priority) {
            Err(e) => {
                let _ = ready.send(Err(e));
                Ok(())
            }
            Ok(()) => panic::catch_unwind(AssertUnwindSafe(|| {
                run_bus(&maindevice, &interface, &config, &control, &requests, ready)
            }))
            .unwrap_or_else(|payload| {
                // A panic outside the cyclic loop (bring-up, shutdown): the opener or the
                // callers see the thread end.
                let failure = panic_message(&*payload);
                let _ = control.failure.set(failure.clone());
                Err(Error::bus(failure))
            }),
        };
        // SAFETY: `run_bus` has returned or unwound, so the group is gone: consumed by
        // `into_init` (or dropped with its future when that timed out), or dropped with
        // the bus when the link is down, bring-up failed or anything panicked. A frame
        // may still be in flight in those cases: the storage outlives the links, and a
        // late reply is an error the link ignores. The returned PduLoop is dropped at
        // once, never used with any group. release_all also tells the link threads to
        // end, which the scope then joins.
        let _released = unsafe { maindevice.release_all() };
        result
    })
}

/// Bring-up, the cyclic loop and the shutdown, inside the links' scope.
fn run_bus(
    maindevice: &MainDevice<'_>,
    interface: &str,
    config: &ExecutorConfig,
    control: &Control,
    requests: &mpsc::Receiver<Request>,
    ready: mpsc::SyncSender<Result<Vec<DriveInfo>>>,
) -> Result<()> {
    let up = futures_lite::future::block_on(bus::bring_up(maindevice, interface, config));
    let up = match up {
        Err(e) => {
            let _ = ready.send(Err(e));
            return Ok(());
        }
        Ok(up) => up,
    };
    if let Some(w) = realtime::apply_realtime(config) {
        eprintln!("tpj: executor threads: {w}");
    }
    // Outside the loop, so a panicking loop leaves the running request here to answer.
    let mut job = None;
    let ran = panic::catch_unwind(AssertUnwindSafe(|| {
        cyclic::run(maindevice, &up, config, requests, ready, &mut job)
    }));
    let failure = match ran {
        Ok(false) => {
            return Err(Error::bus(format!(
                "{interface}: the link is down; the bus was not taken to INIT"
            )));
        }
        Ok(true) => None,
        Err(payload) => {
            let failure = panic_message(&*payload);
            // Before answering or letting go of `requests`: later callers see it.
            let _ = control.failure.set(failure.clone());
            eprintln!("tpj: {failure}; disabling the drives and taking the bus to INIT");
            cyclic::disable_all(maindevice, &up, config);
            if let Some(request) = job.take() {
                let _ = request.reply.send(Err(Error::bus(failure.clone())));
            }
            Some(failure)
        }
    };
    let down = bus::deadline(SHUTDOWN_TIMEOUT, up.group.into_init(maindevice));
    let down = futures_lite::future::block_on(down).unwrap_or_else(|| {
        Err(Error::bus(format!(
            "taking the bus to INIT: no answer within {} s",
            SHUTDOWN_TIMEOUT.as_secs()
        )))
    });
    match failure {
        Some(failure) => Err(Error::bus(failure)),
        None => down,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::StopReason;

    fn trajectory() -> &'static Trajectory {
        crate::test_trajectory::short()
    }

    /// A `sim:6` bus whose drives start where `t` starts.
    fn sim_at_start(t: &Trajectory) -> String {
        let mut q = vec![0.0; t.dof()];
        t.sample(0.0, Some(&mut q), None, None, None);
        let offsets: Vec<String> = q
            .iter()
            .enumerate()
            .map(|(d, q)| format!("offset={d}:{q}"))
            .collect();
        format!("sim:6?{}", offsets.join("&"))
    }

    fn open_sim(name: &str) -> Executor {
        let link = tpj_emulator::SimLink::parse(name).unwrap();
        Executor::open_on(Box::new(link), &config()).unwrap()
    }

    /// Tolerant of a loaded test machine.
    fn config() -> ExecutorConfig {
        ExecutorConfig {
            settle_time: 0.05,
            overrun_budget: u32::MAX,
            overrun_run: u32::MAX,
            lost_frame_budget: 1000,
            link_loss_cycles: 200,
            ..ExecutorConfig::default()
        }
    }

    #[test]
    fn executor_is_send_and_sync() {
        fn check<T: Send + Sync>() {}
        check::<Executor>();
    }

    #[test]
    fn a_stop_with_nothing_running_is_not_remembered() {
        let t = trajectory();
        let executor = open_sim(&sim_at_start(t));
        executor.stop();
        let report = executor.execute(t, 0).unwrap();
        assert_eq!(report.stop_reason, StopReason::Completed, "{report:?}");
    }

    #[test]
    fn a_panic_in_the_cyclic_loop_fails_the_execution_and_closes() {
        let t = trajectory();
        let executor = open_sim(&sim_at_start(t));
        executor
            .control
            .panic_in_cycle
            .store(true, Ordering::Relaxed);
        let internal = |r: Result<ExecReport>| match r {
            Err(Error::Bus { detail: m }) => {
                assert!(
                    m.contains("internal error in the cyclic thread: injected by a test"),
                    "{m}"
                );
            }
            other => panic!("{other:?}"),
        };
        internal(executor.execute(t, 0));
        // Later executions fail at once, and closing ends every thread (no hang).
        internal(executor.execute(t, 0));
        executor.stop();
        executor.close();
    }
}
