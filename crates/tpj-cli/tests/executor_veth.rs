//! The executor on a real network interface. A veth pair joins the test (executor side,
//! the raw-socket link) to a network namespace where `tpj emulate` serves six emulated
//! drives on the other end; the shipped Fig. 6-like path is planned with jerk limits and
//! executed across it, while tshark captures the executor's end and then decodes the
//! capture as EtherCAT.
//!
//! Needs root (network namespaces, raw sockets) and iproute2; without them the test says
//! so and passes without running. tshark is installed by the test command; without it
//! the capture part is skipped with a message.

#[path = "../../../tests/support/industrial6.rs"]
mod industrial6;
#[path = "../../../tests/support/veth.rs"]
mod veth;

use std::path::Path as FsPath;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use tpj_core::{Method, PlanOptions};
use tpj_ethercat::{ExecutorConfig, StopReason};

/// tshark capturing one interface into a file; stopped (and the file flushed) on drop.
struct Capture(Child);

impl Capture {
    /// Starts tshark on `interface` writing `file`; `None` when tshark is not installed.
    fn start(interface: &str, file: &FsPath) -> Option<Capture> {
        let child = Command::new("tshark")
            .args(["-q", "-i", interface, "-w"])
            .arg(file)
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .ok()?;
        // tshark is ready once it has opened the interface and the file.
        let deadline = Instant::now() + Duration::from_secs(20);
        while Instant::now() < deadline && !file.exists() {
            std::thread::sleep(Duration::from_millis(50));
        }
        std::thread::sleep(Duration::from_millis(300));
        Some(Capture(child))
    }
}

impl Drop for Capture {
    fn drop(&mut self) {
        veth::interrupt(&mut self.0);
    }
}

/// tshark's decoding of `file` with display filter `filter`, one line per frame with
/// the given fields.
fn decode(file: &FsPath, filter: &str, fields: &[&str]) -> Vec<String> {
    let mut cmd = Command::new("tshark");
    cmd.arg("-r").arg(file).args(["-Y", filter, "-T", "fields"]);
    for f in fields {
        cmd.args(["-e", f]);
    }
    let out = cmd.output().expect("tshark runs");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout)
        .lines()
        .map(str::to_string)
        .collect()
}

#[test]
#[expect(
    clippy::too_many_lines,
    reason = "one end-to-end run and every check of its capture"
)]
fn the_shipped_path_executes_over_veth_and_the_frames_decode_as_ethercat() {
    let mut veth = match veth::Veth::create("tpj") {
        Ok(v) => v,
        Err(why) => {
            eprintln!("SKIPPED: the veth test needs root and iproute2: {why}");
            return;
        }
    };
    let jerk_limited = PlanOptions {
        method: Method::Jerk,
        jerk_max: Some(vec![250.0; 6]),
        ..PlanOptions::default()
    };
    let trajectory = industrial6::plan("industrial6_fig6.csv", &jerk_limited);
    // The emulated drives power up where the trajectory starts.
    veth.emulate(&industrial6::sim_at_start(6, &trajectory, &[]));
    let capture_dir = std::env::temp_dir().join(format!("tpj-veth-{}", std::process::id()));
    std::fs::create_dir_all(&capture_dir).unwrap();
    let capture_file = capture_dir.join("executor.pcapng");
    let capture = Capture::start(&veth.master_end, &capture_file);

    let config = ExecutorConfig {
        settle_time: 0.3,
        // A shared 2-core machine: scheduling delays are not what this test is about.
        overrun_budget: u32::MAX,
        overrun_run: u32::MAX,
        lost_frame_budget: 50,
        ..ExecutorConfig::default()
    };
    let executor = veth.open(&config);
    assert_eq!(executor.drives().len(), 6);
    let report = executor
        .execute(&trajectory, executor.cycles_to_record(&trajectory))
        .unwrap();
    executor.close();
    assert_eq!(
        report.stop_reason,
        StopReason::Completed,
        "{}",
        report.detail
    );
    let rec = report.recording.as_ref().expect("recorded");
    let expected_cycles = ((trajectory.duration() + 0.3) / 1e-3).floor() as usize;
    assert!(
        rec.cycles + 2 >= expected_cycles,
        "{} cycles recorded, {expected_cycles} expected",
        rec.cycles
    );
    // The drives followed: at the end of the settle time every joint is at the
    // trajectory's end, and on the way the lag was real but within the limit.
    let mut q_end = [0.0; 6];
    trajectory.sample(trajectory.duration(), Some(&mut q_end), None, None, None);
    let last = &rec.actual_position[(rec.cycles - 1) * 6..rec.cycles * 6];
    for j in 0..6 {
        assert!(
            (last[j] - q_end[j]).abs() < 1e-3,
            "joint {j}: {} vs {}",
            last[j],
            q_end[j]
        );
    }
    assert!(report.max_following_error.0 > 1e-5 && report.max_following_error.0 < 0.05);
    eprintln!(
        "veth: {} cycles, period mean {:.1} us max {:.1} us, jitter p99 {:.1} us max {:.1} us, \
         tpj work mean {:.2} us, lost frames {}",
        report.cycles,
        report.period_mean_ns / 1e3,
        report.period_max_ns / 1e3,
        report.jitter_p99_ns / 1e3,
        report.jitter_max_ns / 1e3,
        report.work_mean_ns / 1e3,
        report.lost_frames.total
    );

    let Some(capture) = capture else {
        eprintln!("SKIPPED the capture check: tshark is not installed");
        return;
    };
    drop(capture); // stops tshark, which flushes the file
    drop(veth);
    let frames = decode(&capture_file, "ecat", &["frame.number"]);
    assert!(
        frames.len() > 2 * expected_cycles,
        "only {} EtherCAT frames captured",
        frames.len()
    );
    let malformed = decode(
        &capture_file,
        "_ws.malformed || _ws.expert.severity == error",
        &["frame.number"],
    );
    assert!(malformed.is_empty(), "malformed frames: {malformed:?}");
    // Process data: an LRW (command 12) datagram every cycle; bring-up: CoE SDOs
    // through the mailbox.
    let commands = decode(&capture_file, "ecat", &["ecat.cmd"]);
    let lrw = commands
        .iter()
        .filter(|c| c.split(',').any(|c| c == "12" || c == "0x0c"))
        .count();
    assert!(
        lrw >= expected_cycles,
        "{lrw} LRW frames, {expected_cycles} cycles"
    );
    let sdo = decode(&capture_file, "ecat_mailbox.coe", &["frame.number"]);
    assert!(!sdo.is_empty(), "no CoE mailbox frames decoded");
    eprintln!(
        "tshark: {} EtherCAT frames, {lrw} with LRW, {} with CoE, none malformed",
        frames.len(),
        sdo.len()
    );
    let _ = std::fs::remove_dir_all(&capture_dir);
}
