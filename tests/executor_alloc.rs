//! No allocation in the steady-state cycles of an execution: a counting global allocator
//! counts per thread (by kernel thread id, without allocating) while the executor
//! streams a trajectory to six emulated drives; between two instants well inside the
//! motion the executor's cyclic thread ("tpj-ethercat") must not allocate, nor any other
//! thread of the process but the emulator's link thread, which stands in for the
//! network and drives (its own count is reported). Only this test runs in this binary,
//! and the test thread only sleeps between the two readings.

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::Arc;
use std::sync::atomic::{AtomicI32, AtomicU64, Ordering};
use std::time::{Duration, Instant};

use tpj::exec::{Executor, ExecutorConfig, StopReason};
use tpj::{Path, PlanOptions, Robot};

struct Counting;

/// Threads counted separately; later threads share the last slot.
const SLOTS: usize = 64;
static TIDS: [AtomicI32; SLOTS] = [const { AtomicI32::new(0) }; SLOTS];
static COUNTS: [AtomicU64; SLOTS] = [const { AtomicU64::new(0) }; SLOTS];

/// Counts one allocation of the calling thread.
fn count() {
    // SAFETY: gettid has no preconditions.
    let tid = unsafe { libc::gettid() };
    for slot in 0..SLOTS {
        let owner = match TIDS[slot].load(Ordering::Relaxed) {
            0 => TIDS[slot]
                .compare_exchange(0, tid, Ordering::Relaxed, Ordering::Relaxed)
                .map_or_else(|other| other, |_| tid),
            owner => owner,
        };
        if owner == tid || slot == SLOTS - 1 {
            COUNTS[slot].fetch_add(1, Ordering::Relaxed);
            return;
        }
    }
}

/// Every counted thread's id and count so far.
fn snapshot() -> Vec<(i32, u64)> {
    (0..SLOTS)
        .map(|s| {
            (
                TIDS[s].load(Ordering::SeqCst),
                COUNTS[s].load(Ordering::SeqCst),
            )
        })
        .filter(|&(tid, _)| tid != 0)
        .collect()
}

/// The kernel's name of thread `tid` of this process (at most 15 characters).
fn thread_name(tid: i32) -> String {
    std::fs::read_to_string(format!("/proc/self/task/{tid}/comm"))
        .map(|s| s.trim().to_string())
        .unwrap_or_else(|_| format!("thread {tid} (ended)"))
}

// SAFETY: forwards to the system allocator, only counting.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count();
        // SAFETY: forwarded with the caller's guarantees.
        unsafe { System.alloc(layout) }
    }

    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        count();
        // SAFETY: forwarded with the caller's guarantees.
        unsafe { System.alloc_zeroed(layout) }
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count();
        // SAFETY: forwarded with the caller's guarantees.
        unsafe { System.realloc(ptr, layout, new_size) }
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: forwarded with the caller's guarantees.
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static ALLOCATOR: Counting = Counting;

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

#[test]
fn steady_state_cycles_do_not_allocate() {
    let urdf = format!("{ROOT}/robots/industrial6.urdf");
    let robot = Arc::new(Robot::from_urdf_file(std::path::Path::new(&urdf), None, None).unwrap());
    let csv = format!("{ROOT}/robots/paths/industrial6_pick.csv");
    let w = tpj::io::read_waypoints_csv(std::path::Path::new(&csv)).unwrap();
    let path = Arc::new(Path::from_waypoints(&w.values, w.n, w.dof).unwrap());
    let options = PlanOptions {
        grid_points: 200,
        ..PlanOptions::default()
    };
    let trajectory = tpj::plan(&robot, &path, &options).unwrap();
    let mut q = [0.0; 6];
    trajectory.sample(0.0, Some(&mut q), None, None, None);
    let offsets: Vec<String> = q
        .iter()
        .enumerate()
        .map(|(d, q)| format!("offset={d}:{q}"))
        .collect();
    let interface = format!("sim:6?{}", offsets.join("&"));
    let config = ExecutorConfig {
        settle_time: 0.2,
        overrun_budget: u32::MAX,
        lost_frame_budget: u32::MAX,
        link_loss_cycles: 1000,
        ..ExecutorConfig::default()
    };
    let executor = Executor::open(&interface, &config).unwrap();

    let duration = trajectory.duration();
    let (report, before, after, window) = std::thread::scope(|s| {
        let run = s.spawn(|| executor.execute(&trajectory, true));
        // Well after enabling and well before the end.
        std::thread::sleep(Duration::from_secs_f64(duration * 0.25));
        let (before, t0) = (snapshot(), Instant::now());
        std::thread::sleep(Duration::from_secs_f64(duration * 0.5));
        let (after, t1) = (snapshot(), Instant::now());
        let report = run.join().unwrap().unwrap();
        (report, before, after, t1 - t0)
    });
    assert_eq!(
        report.stop_reason,
        StopReason::Completed,
        "{}",
        report.detail
    );
    let cycles = window.as_secs_f64() / config.period();
    // SAFETY: gettid has no preconditions.
    let test_thread = unsafe { libc::gettid() };
    let mut cyclic_thread_seen = false;
    let mut others = Vec::new();
    for &(tid, count) in &after {
        let earlier = before.iter().find(|b| b.0 == tid).map_or(0, |b| b.1);
        let name = thread_name(tid);
        let n = count - earlier;
        eprintln!(
            "{name}: {n} allocations in {:.0} ms of streaming (about {cycles:.0} cycles)",
            window.as_secs_f64() * 1e3
        );
        if name == "tpj-ethercat" {
            cyclic_thread_seen = true;
            assert_eq!(
                n, 0,
                "the cyclic thread allocated during {cycles:.0} cycles"
            );
        } else if name != "tpj-ethercat-li" && tid != test_thread && n > 0 {
            others.push((name, n));
        }
    }
    executor.close();
    eprintln!(
        "work mean {:.2} us max {:.2} us per cycle",
        report.work_mean_ns / 1e3,
        report.work_max_ns / 1e3
    );
    assert!(
        cyclic_thread_seen,
        "the cyclic thread never allocated, not even at open"
    );
    assert!(others.is_empty(), "other threads allocated: {others:?}");
}
