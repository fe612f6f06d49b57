//! The executor on a real network interface. A veth pair joins the test (executor side,
//! ethercrab's raw socket) to a network namespace where `tpj emulate` serves six emulated
//! drives on the other end; the shipped 6-axis path is planned and executed across it,
//! while tshark captures the executor's side and then decodes the capture as EtherCAT.
//!
//! Needs root (network namespaces, raw sockets) and iproute2; without them the test says
//! so and passes without running. tshark is installed by the test command; without it
//! the capture part is skipped with a message.

use std::path::Path as FsPath;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use tpj::exec::{Executor, ExecutorConfig, StopReason};
use tpj::{Method, Path, PlanOptions, Robot};

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

/// Runs `ip` with `args`; true when it succeeded.
fn ip(args: &[&str]) -> bool {
    Command::new("ip")
        .args(args)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|s| s.success())
}

/// The namespace, the veth pair and the processes of one test; all removed on drop,
/// also when the test fails.
struct Setup {
    namespace: String,
    master_end: String,
    children: Vec<Child>,
}

impl Drop for Setup {
    fn drop(&mut self) {
        for child in &mut self.children {
            // SIGINT lets tpj emulate and tshark finish cleanly.
            // SAFETY: plain kill(2) of our own child.
            unsafe { libc::kill(child.id() as libc::pid_t, libc::SIGINT) };
            let deadline = Instant::now() + Duration::from_secs(5);
            while Instant::now() < deadline {
                if let Ok(Some(_)) = child.try_wait() {
                    break;
                }
                std::thread::sleep(Duration::from_millis(20));
            }
            let _ = child.kill();
            let _ = child.wait();
        }
        ip(&["link", "del", &self.master_end]);
        ip(&["netns", "del", &self.namespace]);
    }
}

/// Creates the namespace and the veth pair, or says why it cannot.
fn setup() -> Result<Setup, String> {
    // SAFETY: geteuid has no preconditions.
    if unsafe { libc::geteuid() } != 0 {
        return Err("not root: network namespaces and raw sockets need root".into());
    }
    if !ip(&["-V"]) {
        return Err("iproute2 (`ip`) is not installed".into());
    }
    let id = std::process::id() % 100_000;
    let setup = Setup {
        namespace: format!("tpjns{id}"),
        master_end: format!("tpjm{id}"),
        children: Vec::new(),
    };
    let sub_end = format!("tpjs{id}");
    let ns = setup.namespace.as_str();
    let steps: [&[&str]; 5] = [
        &["netns", "add", ns],
        &[
            "link",
            "add",
            &setup.master_end,
            "type",
            "veth",
            "peer",
            "name",
            &sub_end,
            "netns",
            ns,
        ],
        &["link", "set", &setup.master_end, "up"],
        &["-n", ns, "link", "set", &sub_end, "up"],
        &["-n", ns, "link", "set", "lo", "up"],
    ];
    for step in steps {
        if !ip(step) {
            return Err(format!("`ip {}` failed (no permission?)", step.join(" ")));
        }
    }
    Ok(setup)
}

/// Starts tshark on `interface` writing `file`; `None` when tshark is not installed.
fn start_capture(interface: &str, file: &FsPath) -> Option<Child> {
    let child = Command::new("tshark")
        .args(["-q", "-i", interface, "-w"])
        .arg(file)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .ok()?;
    // tshark is ready once it has opened the interface and the file.
    let deadline = Instant::now() + Duration::from_secs(20);
    while Instant::now() < deadline && !file.exists() {
        std::thread::sleep(Duration::from_millis(50));
    }
    std::thread::sleep(Duration::from_millis(300));
    Some(child)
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

/// The jerk-limited plan of the shipped Fig. 6-like path of the 6-axis arm.
fn plan_fig6() -> tpj::Trajectory {
    let robot = std::sync::Arc::new(
        Robot::from_urdf_file(
            FsPath::new(&format!("{ROOT}/robots/industrial6.urdf")),
            None,
            None,
        )
        .unwrap(),
    );
    let w = tpj::io::read_waypoints_csv(FsPath::new(&format!(
        "{ROOT}/robots/paths/industrial6_fig6.csv"
    )))
    .unwrap();
    let path = std::sync::Arc::new(Path::from_waypoints(&w.values, w.n, w.dof).unwrap());
    let options = PlanOptions {
        method: Method::Jerk,
        jerk_max: Some(vec![250.0; 6]),
        ..PlanOptions::default()
    };
    tpj::plan(&robot, &path, &options).unwrap()
}

#[test]
fn the_shipped_path_executes_over_veth_and_the_frames_decode_as_ethercat() {
    let mut setup = match setup() {
        Ok(s) => s,
        Err(why) => {
            eprintln!("SKIPPED: the veth test needs root and iproute2: {why}");
            return;
        }
    };
    let tpj = env!("CARGO_BIN_EXE_tpj");
    let trajectory = plan_fig6();
    let mut q0 = [0.0; 6];
    trajectory.sample(0.0, Some(&mut q0), None, None, None);
    // The emulated drives power up where the trajectory starts.
    let offsets: Vec<String> = q0
        .iter()
        .enumerate()
        .map(|(d, q)| format!("offset={d}:{q}"))
        .collect();
    let drives = format!("sim:6?{}", offsets.join("&"));
    let sub_end = setup.master_end.replacen("tpjm", "tpjs", 1);
    let emulator = Command::new("ip")
        .args(["netns", "exec", &setup.namespace, tpj, "emulate"])
        .args(["--interface", &sub_end, "--drives", &drives])
        .stdout(Stdio::null())
        .spawn()
        .expect("ip netns exec starts tpj emulate");
    setup.children.push(emulator);
    let capture_dir = std::env::temp_dir().join(format!("tpj-veth-{}", std::process::id()));
    std::fs::create_dir_all(&capture_dir).unwrap();
    let capture = capture_dir.join("executor.pcapng");
    let tshark = start_capture(&setup.master_end, &capture);
    let capturing = tshark.is_some();
    setup.children.extend(tshark);

    let config = ExecutorConfig {
        settle_time: 0.3,
        // A shared 2-core machine: scheduling delays are not what this test is about.
        overrun_budget: u32::MAX,
        lost_frame_budget: 50,
        ..ExecutorConfig::default()
    };
    // The emulator may take a moment to open its socket.
    let deadline = Instant::now() + Duration::from_secs(30);
    let executor = loop {
        match Executor::open(&setup.master_end, &config) {
            Ok(e) => break e,
            Err(e) if Instant::now() < deadline => {
                eprintln!("waiting for the emulator: {e}");
                std::thread::sleep(Duration::from_millis(200));
            }
            Err(e) => panic!("the executor does not open the veth end: {e}"),
        }
    };
    assert_eq!(executor.drives().len(), 6);
    let report = executor.execute(&trajectory, true).unwrap();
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
        report.lost_frames
    );

    if !capturing {
        eprintln!("SKIPPED the capture check: tshark is not installed");
        return;
    }
    drop(setup); // stops tshark (and the emulator), which flushes the capture
    let frames = decode(&capture, "ecat", &["frame.number"]);
    assert!(
        frames.len() > 2 * expected_cycles,
        "only {} EtherCAT frames captured",
        frames.len()
    );
    let malformed = decode(
        &capture,
        "_ws.malformed || _ws.expert.severity == error",
        &["frame.number"],
    );
    assert!(malformed.is_empty(), "malformed frames: {malformed:?}");
    // Process data: LRW (command 12) datagrams every cycle; bring-up: the SII EEPROM
    // interface and CoE SDOs through the mailbox.
    let commands = decode(&capture, "ecat", &["ecat.cmd"]);
    let lrw = commands
        .iter()
        .filter(|c| c.split(',').any(|c| c == "12" || c == "0x0c"))
        .count();
    assert!(
        lrw >= expected_cycles,
        "{lrw} LRW frames, {expected_cycles} cycles"
    );
    let sdo = decode(&capture, "ecat_mailbox.coe", &["frame.number"]);
    assert!(!sdo.is_empty(), "no CoE mailbox frames decoded");
    eprintln!(
        "tshark: {} EtherCAT frames, {lrw} with LRW, {} with CoE, none malformed",
        frames.len(),
        sdo.len()
    );
    let _ = std::fs::remove_dir_all(&capture_dir);
}
