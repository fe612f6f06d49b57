//! `tpj execute`: plan, stream the plan to CiA-402 drives over EtherCAT and print the
//! report; `tpj emulate`: serve emulated drives on a network interface, for a dry run of
//! `tpj execute` from another machine or network namespace.

use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};

use tpj_core::Error;
use tpj_emulator::{EmulatedBus, SimLink, SimSpec, raw_socket};
use tpj_ethercat::{ExecReport, Executor, ExecutorConfig};

use super::{Format, PlanArgs, load, options};

#[derive(clap::Args)]
pub(crate) struct ExecuteArgs {
    #[command(flatten)]
    plan: PlanArgs,
    /// EtherCAT network interface (raw socket, needs CAP_NET_RAW), or `sim:N[?faults]`
    /// for N emulated drives in-process (see the README for the fault options). Emulated
    /// drives power up where the trajectory starts unless the name sets `offset=`.
    #[arg(long, default_value = "sim:6")]
    interface: String,
    /// Servo period, s.
    #[arg(long, default_value_t = 0.001, allow_negative_numbers = true)]
    period: f64,
    /// Time the final position is held after the motion while feedback is recorded, s.
    #[arg(long, default_value_t = 0.5, allow_negative_numbers = true)]
    settle: f64,
    /// Largest distance of a joint from the trajectory's start accepted before moving, rad.
    #[arg(long, default_value_t = 0.01, allow_negative_numbers = true)]
    start_tolerance: f64,
    /// Following error limit of every joint, rad.
    #[arg(long, allow_negative_numbers = true)]
    following_error: Option<f64>,
    /// SCHED_FIFO priority of the cyclic thread and its link thread (1-99).
    #[arg(long, default_value_t = ExecutorConfig::default().realtime_priority)]
    rt_priority: i32,
    /// Run without the real-time setup (SCHED_FIFO, mlockall) that is on by default.
    #[arg(long)]
    no_realtime: bool,
    /// CPU to pin the cyclic thread to.
    #[arg(long)]
    cpu: Option<i32>,
    /// Missed deadlines tolerated within any --fault-window before the motion is stopped.
    #[arg(long, default_value_t = ExecutorConfig::default().overrun_budget)]
    overrun_budget: u32,
    /// Consecutive missed deadlines tolerated before the motion is stopped.
    #[arg(long, default_value_t = ExecutorConfig::default().overrun_run)]
    overrun_run: u32,
    /// Lost frames tolerated within any --fault-window before the motion is stopped.
    #[arg(long, default_value_t = ExecutorConfig::default().lost_frame_budget)]
    lost_frame_budget: u32,
    /// Consecutive lost frames tolerated before the motion is stopped.
    #[arg(long, default_value_t = ExecutorConfig::default().lost_frame_run)]
    lost_frame_run: u32,
    /// The window of the budgets, s.
    #[arg(long, default_value_t = ExecutorConfig::default().fault_window)]
    fault_window: f64,
    /// Do not use distributed clocks even where the drives support them.
    #[arg(long)]
    no_dc: bool,
    /// Write every cycle's commanded and actual position, velocity and torque here (CSV).
    #[arg(long)]
    record: Option<PathBuf>,
}

/// Plans with the plan options, executes on `--interface` and prints the report; a run
/// that did not complete is an error naming why (after the report is printed). SIGINT
/// or SIGTERM during the motion stops it with the executor's controlled stop.
pub(crate) fn execute(args: &ExecuteArgs) -> Result<(), Box<dyn std::error::Error>> {
    let plan_args = &args.plan;
    if plan_args.out.is_some() {
        return Err(Error::invalid("--out", "is not used by `tpj execute` (see --record)").into());
    }
    let loaded = load(plan_args)?;
    let plan_options = options(plan_args, loaded.robot.dof())?;
    let trajectory = tpj_core::plan(&loaded.robot, &loaded.path, &plan_options)?;
    let mut config = ExecutorConfig {
        cycle_period_ns: period_ns(args.period)?,
        settle_time: args.settle,
        start_tolerance: args.start_tolerance,
        distributed_clocks: !args.no_dc,
        overrun_budget: args.overrun_budget,
        overrun_run: args.overrun_run,
        lost_frame_budget: args.lost_frame_budget,
        lost_frame_run: args.lost_frame_run,
        fault_window: args.fault_window,
        realtime_priority: if args.no_realtime {
            0
        } else {
            args.rt_priority
        },
        cpu: args.cpu.unwrap_or(-1),
        lock_memory: !args.no_realtime,
        ..ExecutorConfig::default()
    };
    if let Some(limit) = args.following_error {
        config.joints = (0..trajectory.dof())
            .map(|j| tpj_ethercat::JointDrive {
                drive: j,
                following_error_limit: limit,
                ..Default::default()
            })
            .collect();
    }
    let interface = at_start(&args.interface, &trajectory);
    let executor = if interface.starts_with("sim:") {
        Executor::open_on(Box::new(SimLink::parse(&interface)?), &config)?
    } else {
        Executor::open(&interface, &config)?
    };
    let record_cycles = match args.record {
        Some(_) => executor.cycles_to_record(&trajectory),
        None => 0,
    };
    // Ctrl-C (or SIGTERM) stops the motion the controlled way: a ramp down along the
    // path, the drives disabled, then the report.
    install_stop_handler();
    let finished = AtomicBool::new(false);
    let report = std::thread::scope(|scope| {
        scope.spawn(|| {
            while !finished.load(Ordering::Acquire) {
                if STOP.load(Ordering::Acquire) {
                    eprintln!("tpj execute: stopping (ramp down along the path)");
                    executor.stop();
                    return;
                }
                std::thread::sleep(std::time::Duration::from_millis(10));
            }
        });
        let report = executor.execute(&trajectory, record_cycles);
        finished.store(true, Ordering::Release);
        report
    })?;
    if let (Some(file), Some(recording)) = (&args.record, &report.recording) {
        write_record(file, recording)?;
    }
    let text = match plan_args.format {
        Format::Text => text(&args.interface, &executor, &report, trajectory.duration()),
        Format::Json => json(&args.interface, &report, trajectory.duration()),
    };
    executor.close();
    let _ = std::io::Write::write_all(&mut std::io::stdout().lock(), text.as_bytes());
    match report.stop_reason {
        tpj_ethercat::StopReason::Completed => Ok(()),
        _ => Err(format!("EtherCAT: {}", report.detail).into()),
    }
}

/// A `sim:` name whose drives power up at the trajectory's start (`offset=` of every
/// joint), unless it places them itself; any other interface as it is.
fn at_start(interface: &str, trajectory: &tpj_core::Trajectory) -> String {
    if !interface.starts_with("sim:") || interface.contains("offset=") {
        return interface.to_string();
    }
    let mut q = vec![0.0; trajectory.dof()];
    trajectory.sample(0.0, Some(&mut q), None, None, None);
    let offsets: Vec<String> = q
        .iter()
        .enumerate()
        .map(|(d, q)| format!("offset={d}:{q}"))
        .collect();
    let separator = if interface.contains('?') { '&' } else { '?' };
    format!("{interface}{separator}{}", offsets.join("&"))
}

fn period_ns(period: f64) -> Result<u64, Error> {
    if !(period.is_finite() && (1e-4..=0.1).contains(&period)) {
        return Err(Error::invalid(
            "--period",
            format!("must be between 0.0001 and 0.1 s, got {period}"),
        ));
    }
    Ok((period * 1e9).round() as u64)
}

/// "N (longest run R, worst window W)" of a report's fault counts.
fn faults(f: &tpj_ethercat::FaultSummary) -> String {
    format!(
        "{} (longest run {}, worst window {})",
        f.total, f.longest_run, f.worst_window
    )
}

fn text(interface: &str, executor: &Executor, r: &ExecReport, duration: f64) -> String {
    let drives: Vec<String> = executor.drives().iter().map(|d| d.to_string()).collect();
    format!(
        "interface        {interface}\ndrives           {}\ntrajectory       {duration:.4} s\n\
         stop             {:?}: {}\ncycles           {}\n\
         period           mean {:.1} us, max {:.1} us\n\
         jitter           p99 {:.1} us, max {:.1} us\n\
         tpj work/cycle   mean {:.2} us, max {:.2} us (CPU time)\n\
         overruns         {}\nlost frames      {}\n\
         following error  max {:.6} rad (joint {})\nfirst fault      {}\n",
        drives.join("\n                 "),
        r.stop_reason,
        r.detail,
        r.cycles,
        r.period_mean_ns / 1e3,
        r.period_max_ns / 1e3,
        r.jitter_p99_ns / 1e3,
        r.jitter_max_ns / 1e3,
        r.work_mean_ns / 1e3,
        r.work_max_ns / 1e3,
        faults(&r.overruns),
        faults(&r.lost_frames),
        r.max_following_error.0,
        r.max_following_error.1,
        r.first_fault.map_or("none".to_string(), |f| format!(
            "drive {} statusword {:#06x} error code {}",
            f.drive,
            f.statusword,
            f.error_code
                .map_or("unavailable".to_string(), |c| format!("{c:#06x}"))
        )),
    )
}

fn json(interface: &str, r: &ExecReport, duration: f64) -> String {
    let value = serde_json::json!({
        "interface": interface,
        "trajectory_s": duration,
        "stop_reason": format!("{:?}", r.stop_reason),
        "detail": r.detail,
        "cycles": r.cycles,
        "period_mean_ns": r.period_mean_ns,
        "period_max_ns": r.period_max_ns,
        "jitter_p99_ns": r.jitter_p99_ns,
        "jitter_max_ns": r.jitter_max_ns,
        "work_mean_ns": r.work_mean_ns,
        "work_max_ns": r.work_max_ns,
        "overruns": r.overruns.total,
        "overruns_longest_run": r.overruns.longest_run,
        "overruns_worst_window": r.overruns.worst_window,
        "lost_frames": r.lost_frames.total,
        "lost_frames_longest_run": r.lost_frames.longest_run,
        "lost_frames_worst_window": r.lost_frames.worst_window,
        "max_following_error_rad": r.max_following_error.0,
        "max_following_error_joint": r.max_following_error.1,
        "first_fault": r.first_fault.map(|f| serde_json::json!({
            "drive": f.drive, "statusword": f.statusword, "error_code": f.error_code,
        })),
    });
    serde_json::to_string_pretty(&value).expect("report serializes") + "\n"
}

fn write_record(file: &std::path::Path, rec: &tpj_ethercat::Recording) -> Result<(), Error> {
    let io_error = |e: csv::Error| Error::Io {
        path: file.display().to_string(),
        source: e.into(),
    };
    let mut w = csv::Writer::from_path(file).map_err(io_error)?;
    let n = rec.dof;
    let columns = ["q_cmd", "qd_cmd", "tau_cmd", "q_act", "qd_act", "tau_act"];
    let mut header = vec!["t".to_string()];
    for c in columns {
        header.extend((0..n).map(|j| format!("{c}{j}")));
    }
    w.write_record(&header).map_err(io_error)?;
    let series = [
        &rec.commanded_position,
        &rec.commanded_velocity,
        &rec.commanded_torque,
        &rec.actual_position,
        &rec.actual_velocity,
        &rec.actual_torque,
    ];
    for k in 0..rec.cycles {
        let mut row = vec![format!("{:.6}", rec.time[k])];
        for s in series {
            row.extend(s[k * n..(k + 1) * n].iter().map(|v| format!("{v:.9e}")));
        }
        w.write_record(&row).map_err(io_error)?;
    }
    w.flush().map_err(|source| Error::Io {
        path: file.display().to_string(),
        source,
    })
}

#[derive(clap::Args)]
pub(crate) struct EmulateArgs {
    /// Network interface to serve the emulated drives on (raw socket, needs CAP_NET_RAW).
    #[arg(long)]
    interface: String,
    /// The drives and injected faults, as for `tpj execute --interface sim:...`.
    #[arg(long, default_value = "sim:6")]
    drives: String,
    /// SCHED_FIFO priority of the serving thread (1-99): the emulated drives stand in for
    /// hardware that does not share the host's CPU, so by default they run below the
    /// executor's threads (80) and above everything else.
    #[arg(long, default_value_t = 70)]
    rt_priority: i32,
    /// Serve at normal scheduling priority.
    #[arg(long)]
    no_realtime: bool,
}

/// Set by SIGINT/SIGTERM: `tpj execute` stops the motion, `tpj emulate` stops serving.
static STOP: AtomicBool = AtomicBool::new(false);

extern "C" fn request_stop(_: libc::c_int) {
    STOP.store(true, Ordering::SeqCst);
}

/// Routes SIGINT and SIGTERM to [`STOP`].
fn install_stop_handler() {
    let handler: extern "C" fn(libc::c_int) = request_stop;
    // SAFETY: the handler only stores to an atomic, which is async-signal-safe.
    unsafe {
        libc::signal(libc::SIGINT, handler as libc::sighandler_t);
        libc::signal(libc::SIGTERM, handler as libc::sighandler_t);
    }
}

/// Serves emulated drives on `--interface` until SIGINT or SIGTERM.
pub(crate) fn emulate(args: &EmulateArgs) -> Result<(), Box<dyn std::error::Error>> {
    let spec = SimSpec::parse(&args.drives)?;
    let mut bus = EmulatedBus::from_spec(&spec);
    install_stop_handler();
    if !args.no_realtime
        && let Err(w) = tpj_ethercat::fifo_priority(args.rt_priority)
    {
        eprintln!("tpj emulate: {w}; serving at normal priority");
    }
    eprintln!(
        "tpj emulate: {} emulated drives on {}",
        spec.drives, args.interface
    );
    Ok(raw_socket::serve(&args.interface, &mut bus, &STOP)?)
}
