//! Everything real-time of the executor's threads in one place: the clocks the cyclic
//! loop keeps time by (`CLOCK_MONOTONIC`, thread CPU time), the absolute sleep to the
//! next cycle, and the scheduling settings (SCHED_FIFO, CPU affinity, `mlockall`) with a
//! warning, not an error, when the process may not use them.

use crate::config::ExecutorConfig;

/// Nanoseconds of `clock`.
fn clock_ns(clock: libc::clockid_t) -> u64 {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: `ts` is a valid, writable timespec.
    unsafe { libc::clock_gettime(clock, &mut ts) };
    ts.tv_sec as u64 * 1_000_000_000 + ts.tv_nsec as u64
}

/// `CLOCK_MONOTONIC`, ns.
pub fn monotonic_ns() -> u64 {
    clock_ns(libc::CLOCK_MONOTONIC)
}

/// CPU time of the calling thread, ns.
pub fn thread_cpu_ns() -> u64 {
    clock_ns(libc::CLOCK_THREAD_CPUTIME_ID)
}

/// Sleeps until `deadline_ns` on `CLOCK_MONOTONIC` (absolute, so sleeping never
/// accumulates drift); returns at once when it has passed.
pub fn sleep_until(deadline_ns: u64) {
    let ts = libc::timespec {
        tv_sec: (deadline_ns / 1_000_000_000) as libc::time_t,
        tv_nsec: (deadline_ns % 1_000_000_000) as libc::c_long,
    };
    loop {
        // SAFETY: `ts` is a valid timespec; no remaining-time output with TIMER_ABSTIME.
        let rc = unsafe {
            libc::clock_nanosleep(
                libc::CLOCK_MONOTONIC,
                libc::TIMER_ABSTIME,
                &ts,
                std::ptr::null_mut(),
            )
        };
        if rc != libc::EINTR {
            return;
        }
    }
}

/// The SCHED_FIFO priority the executor's threads run at by default: above the threaded
/// interrupt handlers of a PREEMPT_RT kernel (50), below the kernel's own per-CPU
/// threads (99).
pub const DEFAULT_PRIORITY: i32 = 80;

/// Stack the cyclic thread touches before its first cycle, bytes: its pages are then
/// resident (and locked, with `mlockall`), so no cycle takes a page fault on the stack.
const PREFAULT_STACK: usize = 256 * 1024;

/// Touches [`PREFAULT_STACK`] bytes of the calling thread's stack.
#[inline(never)]
pub fn prefault_stack() {
    let mut stack = [0u8; PREFAULT_STACK];
    // One write per page, kept by black_box.
    for page in stack.chunks_mut(4096) {
        page[0] = 1;
    }
    std::hint::black_box(&mut stack);
}

/// Applies the real-time settings to the calling thread and touches its stack; returns
/// one warning line naming every setting the process may not use (the loop then runs
/// without it), or `None` when all took.
pub fn apply_realtime(config: &ExecutorConfig) -> Option<String> {
    prefault_stack();
    let mut warnings = Vec::new();
    let os_error = || std::io::Error::last_os_error();
    if config.lock_memory {
        // SAFETY: plain system call.
        if unsafe { libc::mlockall(libc::MCL_CURRENT | libc::MCL_FUTURE) } != 0 {
            warnings.push(format!("mlockall failed: {}", os_error()));
        }
    }
    if config.cpu >= 0
        && let Err(w) = pin_to_cpu(config.cpu as usize)
    {
        warnings.push(w);
    }
    if let Err(w) = fifo_priority(config.realtime_priority) {
        warnings.push(w);
    }
    (!warnings.is_empty()).then(|| {
        format!(
            "real-time setup not permitted: {}; running without it (grant CAP_SYS_NICE and \
             CAP_IPC_LOCK or rtprio and memlock limits, or turn it off: realtime_priority 0, \
             lock_memory 0)",
            warnings.join("; ")
        )
    })
}

/// Pins the calling thread to CPU `cpu`; the warning when the process may not, or the
/// CPU is beyond `CPU_SETSIZE`.
pub fn pin_to_cpu(cpu: usize) -> std::result::Result<(), String> {
    // SAFETY: a zeroed cpu_set_t is an empty set; CPU_SET stays within it for any CPU
    // below CPU_SETSIZE (checked).
    let rc = unsafe {
        let mut set: libc::cpu_set_t = std::mem::zeroed();
        if cpu >= libc::CPU_SETSIZE as usize {
            -1
        } else {
            libc::CPU_SET(cpu, &mut set);
            libc::sched_setaffinity(0, std::mem::size_of::<libc::cpu_set_t>(), &set)
        }
    };
    if rc != 0 {
        return Err(format!(
            "pinning to CPU {cpu} failed: {}",
            std::io::Error::last_os_error()
        ));
    }
    Ok(())
}

/// Puts the calling thread under SCHED_FIFO at `priority` (nothing for 0); the warning
/// when the process may not.
pub fn fifo_priority(priority: i32) -> std::result::Result<(), String> {
    if priority <= 0 {
        return Ok(());
    }
    let param = libc::sched_param {
        sched_priority: priority,
    };
    // SAFETY: `param` is valid; pid 0 is the calling thread.
    if unsafe { libc::sched_setscheduler(0, libc::SCHED_FIFO, &param) } != 0 {
        return Err(format!(
            "SCHED_FIFO priority {priority} failed: {}",
            std::io::Error::last_os_error()
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn realtime_settings_degrade_with_a_warning() {
        // On a thread of its own, so the test thread keeps its scheduling.
        let warnings = std::thread::spawn(|| {
            // Without the scheduling settings, which an unprivileged test may not use.
            let plain = ExecutorConfig {
                realtime_priority: 0,
                lock_memory: false,
                ..ExecutorConfig::default()
            };
            let pinned = ExecutorConfig {
                cpu: 0,
                ..plain.clone()
            };
            let impossible = ExecutorConfig {
                cpu: libc::CPU_SETSIZE,
                ..plain
            };
            (apply_realtime(&pinned), apply_realtime(&impossible))
        })
        .join()
        .unwrap();
        assert_eq!(warnings.0, None);
        let w = warnings.1.expect("a warning");
        assert!(w.contains("CPU") && w.contains("running without it"), "{w}");
    }

    #[test]
    fn sleeping_until_a_past_deadline_returns_at_once() {
        let before = monotonic_ns();
        sleep_until(before.saturating_sub(1_000_000));
        sleep_until(before + 100_000);
        assert!(monotonic_ns() >= before + 100_000);
        assert!(thread_cpu_ns() > 0);
    }
}
