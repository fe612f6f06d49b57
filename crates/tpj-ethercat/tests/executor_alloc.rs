//! No allocation in the steady state of an in-process execution, in any thread: a
//! counting global allocator counts allocations per thread (by kernel thread id, without
//! allocating) while the executor streams a trajectory to six emulated drives (`sim:6`).
//!
//! # The steady-state window
//!
//! The test thread reads every thread's count at `t0` = `t_call` + 25 % and at `t1` =
//! `t_call` + 75 % of the trajectory's duration, where `t_call` is taken just before the
//! thread that calls `execute` is started. The bus is in OP (`open` returned), and the
//! window lies inside the Stream phase (drives enabled) before the end of the motion,
//! which the test checks from the report afterwards by the cyclic thread's schedule:
//! cycle k of the stream starts no earlier than its deadline on the absolute period
//! grid, which only skips whole periods and is nudged by at most period/1000 per cycle,
//! and `execute` returns (`t_return`) after the last cycle. So with `N` streamed cycles,
//! streaming began before `t_return - (N - 2) period + N period / 1000`, and the motion,
//! the first `m` cycles of the stream, lasts at least until
//! `t_call + 0.999 m period - period`.
//!
//! # What must not allocate in it
//!
//! Every thread of the process: the executor's cyclic thread ("tpj-ethercat"), the link
//! thread running the emulated ring of ESCs and servos ("tpj-ethercat-link", which the
//! kernel shortens to "tpj-ethercat-li"), the thread waiting in `execute`, the test
//! harness and anything else. Only this test runs in this binary.
//!
//! The test can fail: in the middle of the window the test thread makes exactly one
//! allocation of its own, and its count must show exactly that one. (While the emulated
//! servo wrote its dictionary through an allocating setter, the link thread showed 36
//! allocations per cycle here: six drives, six writes each.)

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicI32, AtomicU64, Ordering};
use std::time::{Duration, Instant};

use tpj_core::PlanOptions;
use tpj_ethercat::{ExecutorConfig, StopReason};

#[path = "../../../tests/support/industrial6.rs"]
mod industrial6;

struct Counting;

/// Threads counted separately; later threads would share the last slot (the test checks
/// that none did).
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

/// Every slot's thread id (0: unused) and count so far; allocates nothing.
fn snapshot() -> [(i32, u64); SLOTS] {
    std::array::from_fn(|s| {
        (
            TIDS[s].load(Ordering::SeqCst),
            COUNTS[s].load(Ordering::SeqCst),
        )
    })
}

/// The calling thread's kernel thread id.
fn gettid() -> i32 {
    // SAFETY: gettid has no preconditions.
    unsafe { libc::gettid() }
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

/// Sleeps until `instant` (at once if it has passed).
fn sleep_until(instant: Instant) {
    std::thread::sleep(instant.saturating_duration_since(Instant::now()));
}

#[test]
#[expect(
    clippy::too_many_lines,
    reason = "one allocation-counted execution and its checks"
)]
fn steady_state_cycles_do_not_allocate_in_any_thread() {
    let options = PlanOptions {
        grid_points: 200,
        ..PlanOptions::default()
    };
    let trajectory = industrial6::plan("industrial6_pick.csv", &options);
    let interface = industrial6::sim_at_start(6, &trajectory, &[]);
    let config = ExecutorConfig {
        settle_time: 0.2,
        overrun_budget: u32::MAX,
        overrun_run: u32::MAX,
        lost_frame_budget: u32::MAX,
        link_loss_cycles: 1000,
        ..ExecutorConfig::default()
    };
    let executor = industrial6::open_sim(&interface, &config).unwrap();

    let duration = Duration::from_secs_f64(trajectory.duration());
    let test_thread = gettid();
    let (report, t_call, t_return, before, after, t0, t1, names) = std::thread::scope(|s| {
        let t_call = Instant::now();
        let run = std::thread::Builder::new()
            .name("tpj-execute".to_string())
            .spawn_scoped(s, || {
                let report = executor.execute(&trajectory, executor.cycles_to_record(&trajectory));
                (report, Instant::now())
            })
            .unwrap();
        sleep_until(t_call + duration / 4);
        let (before, t0) = (snapshot(), Instant::now());
        sleep_until(t_call + duration / 2);
        // The one allocation the window must show, in the test thread.
        drop(std::hint::black_box(Box::new(0u64)));
        sleep_until(t_call + duration * 3 / 4);
        let (after, t1) = (snapshot(), Instant::now());
        // Named while every thread of the execution still runs.
        let names: Vec<String> = after.iter().map(|&(tid, _)| thread_name(tid)).collect();
        let (report, t_return) = run.join().unwrap();
        (
            report.unwrap(),
            t_call,
            t_return,
            before,
            after,
            t0,
            t1,
            names,
        )
    });
    executor.close();
    assert_eq!(
        report.stop_reason,
        StopReason::Completed,
        "{}",
        report.detail
    );

    // The window lies inside the motion (see the module documentation).
    let period = config.period();
    let recording = report.recording.as_ref().unwrap();
    let streamed = report.cycles as f64;
    assert_eq!(
        recording.cycles as u64, report.cycles,
        "every cycle recorded"
    );
    let motion_cycles = recording.time[..recording.cycles]
        .iter()
        .position(|&t| t >= trajectory.duration())
        .unwrap_or(recording.cycles) as f64;
    let since_call = |t: Instant| t.duration_since(t_call).as_secs_f64();
    let streaming_began_by =
        since_call(t_return) - (streamed - 2.0) * period + streamed * period / 1000.0;
    let motion_lasts_until = motion_cycles * period * 0.999 - period;
    eprintln!(
        "window {:.3} .. {:.3} s after the call; streaming began by {streaming_began_by:.3} s, \
         the motion lasted at least until {motion_lasts_until:.3} s",
        since_call(t0),
        since_call(t1)
    );
    assert!(
        streaming_began_by <= since_call(t0),
        "the window starts before streaming"
    );
    assert!(
        motion_lasts_until >= since_call(t1),
        "the window ends after the motion"
    );

    let cycles = (t1 - t0).as_secs_f64() / period;
    let mut seen_cyclic = false;
    let mut seen_link = false;
    let mut allocating = Vec::new();
    let mut canary = None;
    for ((&(tid, count), &(tid_before, earlier)), name) in after.iter().zip(&before).zip(&names) {
        if tid == 0 {
            continue;
        }
        let n = count - if tid_before == tid { earlier } else { 0 };
        eprintln!("{name} ({tid}): {n} allocations in about {cycles:.0} cycles");
        seen_cyclic |= name == "tpj-ethercat";
        seen_link |= name == "tpj-ethercat-li";
        if tid == test_thread {
            canary = Some(n);
        } else if n > 0 {
            allocating.push(format!("{name}: {n} ({:.2} per cycle)", n as f64 / cycles));
        }
    }
    eprintln!(
        "work mean {:.2} us max {:.2} us per cycle",
        report.work_mean_ns / 1e3,
        report.work_max_ns / 1e3
    );
    assert_eq!(
        after[SLOTS - 1].0,
        0,
        "too many threads to count them apart"
    );
    assert_eq!(
        canary,
        Some(1),
        "the test thread's one allocation in the window is counted"
    );
    assert!(
        seen_cyclic && seen_link,
        "the cyclic and the link thread are counted (both allocate at start-up)"
    );
    assert!(
        allocating.is_empty(),
        "threads allocated in the steady state: {allocating:?}"
    );
}
