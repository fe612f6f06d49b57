//! `tpj`: command-line front end of the planner.
//!
//! `tpj plan` with no arguments plans the shipped default robot and path
//! (`robots/industrial6.urdf`, `robots/paths/industrial6_fig6.csv`).

mod compare;
mod execute;
mod plots;
mod robots_dir;
mod simulate;

use std::path::{Path as FsPath, PathBuf};
use std::process::ExitCode;
use std::sync::Arc;

use clap::{Parser, Subcommand, ValueEnum};
use robots_dir::robots_dir;
use tpj_core::jerk::GuideOutcome;
use tpj_core::metrics::{Peaks, servo_times};
use tpj_core::{Error, Method, Path, PlanOptions, Robot, Trajectory};

/// The default robot and path, in the robots directory ([`robots_dir()`]).
const DEFAULT_URDF: &str = "industrial6.urdf";
const DEFAULT_WAYPOINTS: &str = "paths/industrial6_fig6.csv";

#[derive(Parser)]
#[command(
    name = "tpj",
    version,
    about = "Time-optimal trajectories along a fixed joint path under torque (and jerk) limits"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Plan a trajectory and report its duration, planning time and limit usage.
    Plan(Box<PlanArgs>),
    /// Write a cubic spline (natural, clamped or not-a-knot ends) through joint waypoints
    /// as PPoly JSON (for --ppoly).
    Spline(SplineArgs),
    /// Plan with every method (torque-only, jerk-limited, convex reference) on the same
    /// inputs and print them side by side: planning time, duration, peak torque and jerk
    /// per joint, and the paper's Table III (RMS torque rate and ISTR per joint, sampled
    /// every --dt, with their reductions relative to torque-only); the jerk limit
    /// defaults to 250 rad/s^3 on every joint, --method is ignored. Also writes the plots
    /// into --out DIR (default ./tpj-compare) as SVG and PNG: path_velocity,
    /// torque_jerk, velocity_acceleration.
    Compare(Box<compare::CompareArgs>),
    /// Plan, execute the plan on a flexible-joint model of the arm (motor, spring and
    /// damper per joint, motor-side PD servo every --dt) and print the residual vibration
    /// of the end effector after the motion: RMS, peak and settling time into ±0.5 mm.
    Simulate(Box<simulate::SimulateArgs>),
    /// Plan, stream the plan to CiA-402 drives in CSP mode over EtherCAT (--interface: a
    /// network interface, or sim:N for N emulated drives in-process) and print the
    /// executor's report: cycles, period and jitter, tpj's CPU time per cycle, lost
    /// frames, following error, why it stopped. Ctrl-C stops the motion (a ramp down along
    /// the path, drives disabled). Exits 1 unless the motion completed.
    Execute(Box<execute::ExecuteArgs>),
    /// Serve emulated CiA-402 drives on a network interface until SIGINT or SIGTERM, for
    /// a dry run of `tpj execute` on the other end of a cable or veth pair.
    Emulate(execute::EmulateArgs),
}

/// The paper's jerk limit (Section IV.A), rad/s^3, used by `compare` by default.
const PAPER_JERK_LIMIT: f64 = 250.0;

/// The torque-only and the jerk-limited options of `compare` (and `simulate --compare`)
/// and their jerk limits: --jerk-max, or the paper's limit on every joint.
fn paired_options(
    args: &PlanArgs,
    n: usize,
) -> Result<(PlanOptions, PlanOptions, Vec<f64>), Error> {
    let mut torque = options(args, n)?;
    torque.method = Method::Torque;
    let jerk_max = torque
        .jerk_max
        .clone()
        .unwrap_or_else(|| vec![PAPER_JERK_LIMIT; n]);
    let jerk = PlanOptions {
        method: Method::Jerk,
        jerk_max: Some(jerk_max.clone()),
        ..torque.clone()
    };
    Ok((torque, jerk, jerk_max))
}

#[derive(clap::Args)]
struct SplineArgs {
    /// Joint waypoints, CSV, one row per waypoint, optional header.
    #[arg(long)]
    waypoints: PathBuf,
    /// Output JSON file {"breaks": [...], "c": [...]} (scipy PPoly layout).
    #[arg(long)]
    out: PathBuf,
    /// End conditions, as scipy's `bc_type`: natural (q'' = 0), clamped (q' = 0: the
    /// joints at rest at the ends) or not-a-knot.
    #[arg(long, value_enum, default_value_t = Ends::Natural)]
    ends: Ends,
}

/// `--ends` of `tpj spline`.
#[derive(Clone, Copy, clap::ValueEnum)]
enum Ends {
    Natural,
    Clamped,
    NotAKnot,
}

fn spline(args: &SplineArgs) -> Result<(), Error> {
    let w = tpj_core::io::read_waypoints_csv(&args.waypoints)?;
    use tpj_core::path::cubic::{CubicEnds, cubic_spline};
    let ends = match args.ends {
        Ends::Natural => CubicEnds::Natural,
        Ends::Clamped => CubicEnds::Clamped,
        Ends::NotAKnot => CubicEnds::NotAKnot,
    };
    let (breaks, coeffs) = cubic_spline(&w.values, w.n, w.dof, ends)?;
    let k = breaks.len() - 1;
    let c: Vec<Vec<&[f64]>> = (0..4)
        .map(|m| {
            (0..k)
                .map(|seg| &coeffs[(m * k + seg) * w.dof..][..w.dof])
                .collect()
        })
        .collect();
    let json = serde_json::json!({ "breaks": breaks, "c": c });
    std::fs::write(&args.out, json.to_string() + "\n").map_err(|source| Error::Io {
        path: args.out.display().to_string(),
        source,
    })
}

#[derive(Clone, Copy, ValueEnum)]
enum MethodArg {
    Torque,
    Jerk,
    JerkConvex,
}

#[derive(Clone, Copy, ValueEnum, PartialEq)]
enum Format {
    Text,
    Json,
}

#[derive(clap::Args)]
struct PlanArgs {
    /// Robot URDF (default: the shipped 6-axis industrial arm, industrial6.urdf in the
    /// robots directory).
    #[arg(long)]
    urdf: Option<PathBuf>,
    /// Where the shipped robots and paths are (default: $TPJ_ROBOTS_DIR, else
    /// share/tpj/robots of the install prefix, else ./robots).
    #[arg(long)]
    robots_dir: Option<PathBuf>,
    /// Base link of the chain (default: the URDF's root link).
    #[arg(long)]
    base: Option<String>,
    /// Tip link of the chain (default: the single leaf link).
    #[arg(long)]
    tip: Option<String>,
    /// Joint waypoints, CSV, one row per waypoint, optional header (default: the shipped
    /// Fig. 6-like path when neither --waypoints nor --ppoly is given).
    #[arg(long, conflicts_with = "ppoly")]
    waypoints: Option<PathBuf>,
    /// Piecewise polynomial path, JSON {"breaks": [...], "c": [...]} in scipy PPoly layout.
    #[arg(long)]
    ppoly: Option<PathBuf>,
    /// Upper torque limits, N·m: one value for all joints or one per joint.
    #[arg(long, value_delimiter = ',', allow_negative_numbers = true)]
    tau_max: Option<Vec<f64>>,
    /// Lower torque limits, N·m (default: -tau_max, or -URDF effort).
    #[arg(long, value_delimiter = ',', allow_negative_numbers = true)]
    tau_min: Option<Vec<f64>>,
    /// Joint velocity limits, rad/s (default: URDF velocity).
    #[arg(long, value_delimiter = ',', allow_negative_numbers = true)]
    qd_max: Option<Vec<f64>>,
    /// Joint acceleration limits, rad/s^2 (default: none).
    #[arg(long, value_delimiter = ',', allow_negative_numbers = true)]
    qdd_max: Option<Vec<f64>>,
    /// Joint jerk limits, rad/s^3 (method jerk).
    #[arg(long, value_delimiter = ',', allow_negative_numbers = true)]
    jerk_max: Option<Vec<f64>>,
    /// Lowest joint positions, rad (default: URDF lower limits; inf for none).
    #[arg(long, value_delimiter = ',', allow_negative_numbers = true)]
    q_min: Option<Vec<f64>>,
    /// Highest joint positions, rad (default: URDF upper limits).
    #[arg(long, value_delimiter = ',', allow_negative_numbers = true)]
    q_max: Option<Vec<f64>>,
    /// Plan without checking the path against the position limits.
    #[arg(long)]
    no_position_check: bool,
    /// Number of grid points along the path.
    #[arg(long, default_value_t = tpj_core::plan::DEFAULT_GRID_POINTS)]
    gridpoints: usize,
    /// Planner.
    #[arg(long, value_enum, default_value = "torque")]
    method: MethodArg,
    /// Sampling period of the output and of the limit report, and the servo period at
    /// which a jerk-limited plan is verified, s (1e-6 to 1).
    #[arg(long, default_value_t = 0.001, allow_negative_numbers = true)]
    dt: f64,
    /// Step of the jerk-limited integration, s (default: --dt).
    #[arg(long, allow_negative_numbers = true)]
    integration_step: Option<f64>,
    /// plan: write the sampled trajectory here as CSV (t, q, qd, qdd, qddd, tau per
    /// joint); compare: write the plots into this directory (SVG and PNG).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Summary format on stdout.
    #[arg(long, value_enum, default_value = "text")]
    format: Format,
}

/// A per-joint list given as one value (for all joints) or one value per joint.
fn per_joint(name: &str, v: &Option<Vec<f64>>, dof: usize) -> Result<Option<Vec<f64>>, Error> {
    match v.as_deref() {
        None => Ok(None),
        Some([one]) => Ok(Some(vec![*one; dof])),
        Some(list) if list.len() == dof => Ok(Some(list.to_vec())),
        Some(list) => Err(Error::invalid(
            format!("--{name}"),
            format!("has {} values; give 1 or {dof} (one per joint)", list.len()),
        )),
    }
}

struct Loaded {
    robot: Arc<Robot>,
    path: Arc<Path>,
    urdf: PathBuf,
    path_file: PathBuf,
}

fn load(args: &PlanArgs) -> Result<Loaded, Error> {
    let default = |file: &str| -> Result<PathBuf, Error> {
        Ok(robots_dir(args.robots_dir.as_deref())?.join(file))
    };
    let urdf = match &args.urdf {
        Some(urdf) => urdf.clone(),
        None => default(DEFAULT_URDF)?,
    };
    let robot = Robot::from_urdf_file(&urdf, args.base.as_deref(), args.tip.as_deref())?;
    let (path, path_file) = match (&args.waypoints, &args.ppoly) {
        (_, Some(file)) => {
            let p = tpj_core::io::read_ppoly_json(file)?;
            (
                Path::from_ppoly(&p.breaks, &p.coeffs, p.degree, p.dof)?,
                file.clone(),
            )
        }
        (file, None) => {
            let file = match file {
                Some(file) => file.clone(),
                None => default(DEFAULT_WAYPOINTS)?,
            };
            let w = tpj_core::io::read_waypoints_csv(&file)?;
            (Path::from_waypoints(&w.values, w.n, w.dof)?, file)
        }
    };
    Ok(Loaded {
        robot: Arc::new(robot),
        path: Arc::new(path),
        urdf,
        path_file,
    })
}

fn options(args: &PlanArgs, dof: usize) -> Result<PlanOptions, Error> {
    let tau_max = per_joint("tau-max", &args.tau_max, dof)?;
    let tau_min = per_joint("tau-min", &args.tau_min, dof)?;
    Ok(PlanOptions {
        method: match args.method {
            MethodArg::Torque => Method::Torque,
            MethodArg::Jerk => Method::Jerk,
            MethodArg::JerkConvex => Method::JerkConvex,
        },
        grid_points: args.gridpoints,
        tau_min,
        tau_max,
        qd_max: per_joint("qd-max", &args.qd_max, dof)?,
        qdd_max: per_joint("qdd-max", &args.qdd_max, dof)?,
        jerk_max: per_joint("jerk-max", &args.jerk_max, dof)?,
        servo_period: args.dt,
        integration_step: args.integration_step.unwrap_or(0.0),
        q_min: per_joint("q-min", &args.q_min, dof)?,
        q_max: per_joint("q-max", &args.q_max, dof)?,
        check_position_limits: !args.no_position_check,
        ..PlanOptions::default()
    })
}

fn write_csv(file: &FsPath, trajectory: &Trajectory, dt: f64) -> Result<(), Error> {
    let io_error = |e: csv::Error| Error::Io {
        path: file.display().to_string(),
        source: e.into(),
    };
    let mut w = csv::Writer::from_path(file).map_err(io_error)?;
    let n = trajectory.dof();
    let mut header = vec!["t".to_string()];
    for quantity in ["q", "qd", "qdd", "qddd", "tau"] {
        header.extend((0..n).map(|j| format!("{quantity}{j}")));
    }
    w.write_record(&header).map_err(io_error)?;
    let mut row = vec![0.0; 1 + 5 * n];
    for t in servo_times(trajectory.duration(), dt) {
        row[0] = t;
        let (q, rest) = row[1..].split_at_mut(n);
        let (qd, rest) = rest.split_at_mut(n);
        let (qdd, rest) = rest.split_at_mut(n);
        let (qddd, tau) = rest.split_at_mut(n);
        trajectory.sample(t, Some(q), Some(qd), Some(qdd), Some(qddd));
        trajectory.torque(t, tau);
        w.write_record(row.iter().map(|v| format!("{v:.9e}")))
            .map_err(io_error)?;
    }
    w.flush().map_err(|source| Error::Io {
        path: file.display().to_string(),
        source,
    })
}

#[derive(serde::Serialize)]
struct Summary<'a> {
    robot: String,
    path: String,
    dof: usize,
    joints: &'a [String],
    method: &'static str,
    grid_points: usize,
    duration_s: f64,
    planning_ms: f64,
    coefficients_ms: f64,
    passes_ms: f64,
    /// The convex reference's programme (method jerk-convex; else 0) and its subproblems.
    reference_ms: f64,
    reference_iterations: Option<usize>,
    /// The jerk-limited refinement (0 for the torque method).
    refinement_ms: f64,
    /// Limits used (JSON null = unconstrained).
    tau_min: &'a [f64],
    tau_max: &'a [f64],
    qd_max: &'a [f64],
    qdd_max: &'a [f64],
    jerk_max: Option<Vec<f64>>,
    peaks: &'a Peaks,
    jerk_fraction: Option<Vec<f64>>,
    /// What the jerk-limited refinement did (absent for the torque method).
    refinement: Option<Refinement>,
}

/// The jerk-limited refinement's stages, for reports: which guide gave the result, how
/// many dents and verification rounds it took, how many integration steps in all, and
/// whether the last resort (a uniform slow-down of the guide) was needed.
#[derive(serde::Serialize)]
struct Refinement {
    guide: String,
    dents: usize,
    rounds: usize,
    integration_steps: usize,
    /// Factor on the guide's sdot^2 (1 unless the last resort was taken).
    scale: f64,
    slowed_down: bool,
    /// Every guide planned, in order, with its scale, wall time and outcome.
    guides: Vec<GuideRun>,
    /// The coarse convex guide's subproblems (0 when it was not needed) and their time.
    convex_iterations: usize,
    convex_ms: f64,
}

#[derive(serde::Serialize)]
struct GuideRun {
    guide: String,
    scale: f64,
    ms: f64,
    /// "planned", "behind" (given up behind a better plan) or "failed".
    outcome: &'static str,
    /// The planned duration, s.
    #[serde(skip_serializing_if = "Option::is_none")]
    duration_s: Option<f64>,
    /// Why it failed.
    #[serde(skip_serializing_if = "Option::is_none")]
    error: Option<String>,
}

impl Refinement {
    fn of(stats: &tpj_core::jerk::RefineStats) -> Refinement {
        Refinement {
            guide: format!("{:?}", stats.guide),
            dents: stats.dents.len(),
            rounds: stats.rounds,
            integration_steps: stats.steps,
            scale: stats.scale,
            slowed_down: stats.scale < 1.0,
            guides: stats
                .guide_runs
                .iter()
                .map(|run| {
                    let (outcome, duration_s, error) = match &run.outcome {
                        GuideOutcome::Planned { duration } => ("planned", Some(*duration), None),
                        GuideOutcome::Behind => ("behind", None, None),
                        GuideOutcome::Failed { error } => ("failed", None, Some(error.clone())),
                    };
                    GuideRun {
                        guide: format!("{:?}", run.guide),
                        scale: run.scale,
                        ms: run.seconds * 1e3,
                        outcome,
                        duration_s,
                        error,
                    }
                })
                .collect(),
            convex_iterations: stats.convex_iterations,
            convex_ms: stats.convex_seconds * 1e3,
        }
    }
}

fn text(s: &Summary) -> String {
    let mut out = format!(
        "robot      {} ({} joints)\npath       {}\nmethod     {}, {} grid points\n\
         duration   {:.6} s\nplanning   {:.3} ms (coefficients {:.3} ms, TOPP passes {:.3} ms{}{})\n\
         samples    {} every {} s\n\n",
        s.robot,
        s.dof,
        s.path,
        s.method,
        s.grid_points,
        s.duration_s,
        s.planning_ms,
        s.coefficients_ms,
        s.passes_ms,
        s.reference_iterations.map_or(String::new(), |k| format!(
            ", convex reference {:.3} ms in {k} subproblems",
            s.reference_ms
        )),
        if s.refinement.is_some() {
            format!(", refinement {:.3} ms", s.refinement_ms)
        } else {
            String::new()
        },
        s.peaks.samples,
        s.peaks.dt
    );
    if let Some(r) = &s.refinement {
        let tried: Vec<String> = r
            .guides
            .iter()
            .map(|g| format!("{} {:.1} ms {}", g.guide, g.ms, g.outcome))
            .collect();
        out += &format!(
            "refinement guide {}, {} dents, {} rounds, {} integration steps{}\n\
             guides     {}{}\n\n",
            r.guide,
            r.dents,
            r.rounds,
            r.integration_steps,
            if r.slowed_down {
                format!(
                    ", SLOWED DOWN to {} of the guide's sdot^2 (last resort)",
                    r.scale
                )
            } else {
                String::new()
            },
            tried.join(", "),
            if r.convex_iterations > 0 {
                format!(
                    " (coarse convex guide: {} subproblems, {:.1} ms)",
                    r.convex_iterations, r.convex_ms
                )
            } else {
                String::new()
            }
        );
    }
    out += &format!(
        "{:<18} {:>11} {:>9} {:>9} {:>14} {:>10}\n",
        "joint", "|tau| N·m", "tau/lim", "qd/lim", "|jerk| rad/s^3", "jerk/lim"
    );
    for j in 0..s.dof {
        let jerk_fraction = s
            .jerk_fraction
            .as_ref()
            .map_or("-".to_string(), |f| format!("{:.3}", f[j]));
        out += &format!(
            "{:<18} {:>11.3} {:>9.4} {:>9.4} {:>14.1} {:>10}\n",
            s.joints[j],
            s.peaks.tau_abs[j],
            s.peaks.tau_fraction[j],
            s.peaks.qd_fraction[j],
            s.peaks.jerk_abs[j],
            jerk_fraction
        );
    }
    out
}

fn plan(args: &PlanArgs) -> Result<(), Error> {
    if !(args.dt > 0.0 && args.dt.is_finite()) {
        return Err(Error::invalid(
            "--dt",
            format!("must be > 0, got {}", args.dt),
        ));
    }
    let loaded = load(args)?;
    let options = options(args, loaded.robot.dof())?;
    let details = tpj_core::plan::plan_details(&loaded.robot, &loaded.path, &options)?;
    let trajectory = details.trajectory;
    let limits = options.limits(&loaded.robot)?;
    let peaks = Peaks::measure(&trajectory, &limits, args.dt);
    if let Some(file) = &args.out {
        write_csv(file, &trajectory, args.dt)?;
    }
    let timing = trajectory.timing();
    let summary = Summary {
        robot: loaded.urdf.display().to_string(),
        path: loaded.path_file.display().to_string(),
        dof: loaded.robot.dof(),
        joints: loaded.robot.joint_names(),
        method: match options.method {
            Method::Torque => "torque",
            Method::Jerk => "jerk",
            Method::JerkConvex => "jerk-convex",
        },
        grid_points: options.grid_points,
        duration_s: trajectory.duration(),
        planning_ms: timing.total * 1e3,
        coefficients_ms: timing.coefficients * 1e3,
        passes_ms: timing.passes * 1e3,
        reference_ms: timing.reference * 1e3,
        reference_iterations: details.reference_iterations,
        refinement_ms: timing.refinement * 1e3,
        tau_min: &limits.tau_min,
        tau_max: &limits.tau_max,
        qd_max: &limits.qd_max,
        qdd_max: &limits.qdd_max,
        jerk_fraction: options
            .jerk_max
            .as_ref()
            .map(|m| peaks.jerk_abs.iter().zip(m).map(|(p, l)| p / l).collect()),
        jerk_max: options.jerk_max.clone(),
        peaks: &peaks,
        refinement: details.refinement.as_ref().map(Refinement::of),
    };
    let report = match args.format {
        Format::Text => text(&summary),
        Format::Json => serde_json::to_string_pretty(&summary).expect("summary serializes") + "\n",
    };
    // A closed stdout (`tpj plan | head`) is not an error of the plan.
    let _ = std::io::Write::write_all(&mut std::io::stdout().lock(), report.as_bytes());
    Ok(())
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result: Result<(), Box<dyn std::error::Error>> = match &cli.command {
        Command::Plan(args) => plan(args).map_err(Into::into),
        Command::Spline(args) => spline(args).map_err(Into::into),
        Command::Compare(args) => compare::compare(args).map_err(Into::into),
        Command::Simulate(args) => simulate::simulate(args).map_err(Into::into),
        Command::Execute(args) => execute::execute(args),
        Command::Emulate(args) => execute::emulate(args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("tpj: {e}");
            ExitCode::FAILURE
        }
    }
}
