//! A witness of the host's own stalls, for tests that run the executor on a shared
//! machine: one thread pinned to each CPU, under SCHED_FIFO one level above the
//! executor's threads, wakes every [`PERIOD`] and records how late it woke. Nothing in
//! the process can delay it (it outranks tpj, and the CPU hogs of a test are not
//! real-time), so a late wake-up is time the kernel or the hypervisor took from that CPU
//! (a virtual CPU descheduled by its host shows as steal time): time no executor could
//! have used.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

/// Sleep of each witness thread between wake-ups: well below [`STALL`], so every stall
/// of that length is seen.
const PERIOD: Duration = Duration::from_micros(200);
/// A wake-up at least this late is a stall of the host, ns: half the 1 ms servo period,
/// which a frame must come back within.
pub const STALL: u64 = 500_000;

/// What the witnesses saw since they were last [`HostStalls::take`]n.
#[derive(Clone, Copy, Debug, Default)]
pub struct Seen {
    /// Wake-ups at least [`STALL`] late, on all CPUs.
    pub stalls: u64,
    /// The latest wake-up, ns.
    pub worst_ns: u64,
}

/// Counters one witness thread adds to.
#[derive(Default)]
struct Counters {
    stalls: AtomicU64,
    worst_ns: AtomicU64,
}

/// The witness threads, one per CPU, until dropped.
pub struct HostStalls {
    counters: Vec<Arc<Counters>>,
    done: Arc<AtomicBool>,
    threads: Vec<JoinHandle<()>>,
    /// Why the witnesses could not run at their priority, if so.
    pub warning: Option<String>,
}

impl HostStalls {
    /// Starts one witness per CPU at SCHED_FIFO `priority`.
    pub fn start(priority: i32) -> HostStalls {
        let cpus = std::thread::available_parallelism().map_or(1, |n| n.get());
        let done = Arc::new(AtomicBool::new(false));
        let (warn_tx, warn_rx) = std::sync::mpsc::channel();
        let mut counters = Vec::new();
        let mut threads = Vec::new();
        for cpu in 0..cpus {
            let c = Arc::new(Counters::default());
            counters.push(c.clone());
            let (done, warn_tx) = (done.clone(), warn_tx.clone());
            threads.push(std::thread::spawn(move || {
                let set_up = tpj_ethercat::pin_to_cpu(cpu)
                    .and_then(|()| tpj_ethercat::fifo_priority(priority));
                if let Err(w) = set_up {
                    let _ = warn_tx.send(w);
                }
                drop(warn_tx);
                while !done.load(Ordering::Relaxed) {
                    let asleep = Instant::now();
                    std::thread::sleep(PERIOD);
                    let late = asleep.elapsed().saturating_sub(PERIOD).as_nanos() as u64;
                    if late >= STALL {
                        c.stalls.fetch_add(1, Ordering::Relaxed);
                    }
                    c.worst_ns.fetch_max(late, Ordering::Relaxed);
                }
            }));
        }
        drop(warn_tx);
        let warnings: Vec<String> = warn_rx.iter().collect();
        HostStalls {
            counters,
            done,
            threads,
            warning: (!warnings.is_empty()).then(|| warnings.join("; ")),
        }
    }

    /// What the witnesses saw since the last call, and starts counting afresh.
    pub fn take(&self) -> Seen {
        self.counters.iter().fold(Seen::default(), |seen, c| Seen {
            stalls: seen.stalls + c.stalls.swap(0, Ordering::Relaxed),
            worst_ns: seen.worst_ns.max(c.worst_ns.swap(0, Ordering::Relaxed)),
        })
    }
}

impl Drop for HostStalls {
    fn drop(&mut self) {
        self.done.store(true, Ordering::Relaxed);
        for t in self.threads.drain(..) {
            let _ = t.join();
        }
    }
}
