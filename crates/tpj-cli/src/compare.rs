//! `tpj compare`: every method tpj has on the same robot, path and limits, side by side in
//! the paper's Table III layout (plus planning time, duration and peaks), as text or JSON,
//! and the plots of [`super::plots`].

use std::path::PathBuf;

use tpj_core::metrics::Stats;
use tpj_core::plan::PlanDetails;
use tpj_core::{Error, Method, PlanOptions};

use super::{Format, PlanArgs, load, paired_options, plots};

#[derive(clap::Args)]
pub(crate) struct CompareArgs {
    #[command(flatten)]
    plan: PlanArgs,
    /// Do not write the plots (by default they go to --out, or to ./tpj-compare).
    #[arg(long)]
    no_plots: bool,
}

/// Where the plots go when neither --out nor --no-plots is given.
const DEFAULT_PLOT_DIR: &str = "tpj-compare";

/// One method's row of the comparison.
#[derive(serde::Serialize)]
struct MethodRow {
    method: &'static str,
    planning_ms: f64,
    duration_s: f64,
    /// Duration relative to the torque-only optimum, percent.
    duration_vs_torque_pct: f64,
    /// Per joint, peak |tau| / limit over the samples.
    peak_torque_fraction: Vec<f64>,
    /// Per joint, peak servo-rate |jerk| / limit over the samples.
    peak_jerk_fraction: Vec<f64>,
    /// Per joint, RMS torque rate, N·m/s.
    rms_torque_rate: Vec<f64>,
    /// Per joint, integral of the squared torque rate, N²·m²/s.
    istr: Vec<f64>,
    /// Per joint, reduction of the RMS torque rate relative to torque-only, percent.
    rms_torque_rate_reduction_pct: Vec<f64>,
    /// Per joint, reduction of ISTR relative to torque-only, percent.
    istr_reduction_pct: Vec<f64>,
}

/// The whole comparison, as `--format json` prints it.
#[derive(serde::Serialize)]
struct Comparison {
    robot: String,
    path: String,
    joints: Vec<String>,
    /// Sampling period of every metric, s.
    dt: f64,
    jerk_max: Vec<f64>,
    methods: Vec<MethodRow>,
    /// Files written (SVG and PNG), empty with --no-plots.
    plots: Vec<String>,
}

fn reduction(base: &[f64], value: &[f64]) -> Vec<f64> {
    base.iter()
        .zip(value)
        .map(|(b, v)| 100.0 * (1.0 - v / b))
        .collect()
}

fn row(method: &'static str, st: &Stats, base: &Stats, jerk_max: &[f64]) -> MethodRow {
    MethodRow {
        method,
        planning_ms: st.planning_time * 1e3,
        duration_s: st.duration,
        duration_vs_torque_pct: 100.0 * (st.duration / base.duration - 1.0),
        peak_torque_fraction: st.peaks.tau_fraction.clone(),
        // Servo-rate jerk, as the drives see it (the analytic jerk of a bang-bang
        // profile misses its acceleration steps).
        peak_jerk_fraction: st
            .peaks
            .jerk_abs
            .iter()
            .zip(jerk_max)
            .map(|(p, l)| p / l)
            .collect(),
        rms_torque_rate: st.rms_torque_rate.clone(),
        istr: st.istr.clone(),
        rms_torque_rate_reduction_pct: reduction(&base.rms_torque_rate, &st.rms_torque_rate),
        istr_reduction_pct: reduction(&base.istr, &st.istr),
    }
}

pub(crate) fn compare(args: &CompareArgs) -> Result<(), Error> {
    let plan_args = &args.plan;
    if args.no_plots && plan_args.out.is_some() {
        return Err(Error::invalid("--no-plots", "contradicts --out"));
    }
    let loaded = load(plan_args)?;
    let (robot, path) = (&loaded.robot, &loaded.path);
    let (torque, jerk, jerk_max) = paired_options(plan_args, robot.dof())?;
    let convex = PlanOptions {
        method: Method::JerkConvex,
        ..jerk.clone()
    };
    let limits = torque.limits(robot)?;
    let details = |options: &PlanOptions| tpj_core::plan::plan_details(robot, path, options);
    let plans = [
        ("torque-only (TOPP-RA)", details(&torque)?),
        ("jerk-limited", details(&jerk)?),
        ("convex reference", details(&convex)?),
    ];
    let stats = plans
        .iter()
        .map(|(_, p)| Stats::measure(&p.trajectory, &limits, Some(&jerk_max), plan_args.dt))
        .collect::<Result<Vec<Stats>, Error>>()?;
    let methods = plans
        .iter()
        .zip(&stats)
        .map(|((name, _), st)| row(name, st, &stats[0], &jerk_max))
        .collect();
    let plot_dir = match (&plan_args.out, args.no_plots) {
        (_, true) => None,
        (Some(dir), false) => Some(dir.clone()),
        (None, false) => Some(PathBuf::from(DEFAULT_PLOT_DIR)),
    };
    let files = match &plot_dir {
        Some(dir) => write_plots(dir, &plans, &limits, &jerk_max, plan_args.dt)?,
        None => Vec::new(),
    };
    let comparison = Comparison {
        robot: loaded.urdf.display().to_string(),
        path: loaded.path_file.display().to_string(),
        joints: robot.joint_names().to_vec(),
        dt: plan_args.dt,
        jerk_max,
        methods,
        plots: files,
    };
    let out = match plan_args.format {
        Format::Text => text(&comparison),
        Format::Json => {
            serde_json::to_string_pretty(&comparison).expect("comparison serializes") + "\n"
        }
    };
    // A closed stdout (`tpj compare | head`) is not an error of the comparison.
    let _ = std::io::Write::write_all(&mut std::io::stdout().lock(), out.as_bytes());
    Ok(())
}

fn write_plots(
    dir: &std::path::Path,
    plans: &[(&str, PlanDetails); 3],
    limits: &tpj_core::constraints::Limits,
    jerk_max: &[f64],
    dt: f64,
) -> Result<Vec<String>, Error> {
    let inputs = plots::Inputs {
        torque: &plans[0].1,
        jerk: &plans[1].1,
        convex: &plans[2].1,
        limits,
        jerk_max,
        dt,
    };
    let files = plots::write(dir, &inputs)?;
    Ok(files.iter().map(|f| f.display().to_string()).collect())
}

/// A markdown table: one row per method, `cell` formats one value of the row.
fn table(header: &str, c: &Comparison, values: impl Fn(&MethodRow) -> Vec<String>) -> String {
    let n = c.joints.len();
    let joints: String = (1..=n).map(|j| format!(" J{j} |")).collect();
    let rule: String = (0..n).map(|_| "---:|").collect();
    let mut out = format!("\n{header}\n\n| Method |{joints}\n|---|{rule}\n");
    for m in &c.methods {
        let cells: String = values(m).iter().map(|v| format!(" {v} |")).collect();
        out += &format!("| {} |{cells}\n", m.method);
    }
    out
}

fn text(c: &Comparison) -> String {
    let limits: Vec<String> = c.jerk_max.iter().map(|j| format!("{j}")).collect();
    let mut out = format!(
        "{} on {}, samples every {} s, jerk limit {} rad/s^3\n\n\
         | Method | planning | duration | vs torque-only |\n|---|---:|---:|---:|\n",
        c.path,
        c.robot,
        c.dt,
        limits.join(", ")
    );
    for m in &c.methods {
        out += &format!(
            "| {} | {:.1} ms | {:.4} s | {:+.2}% |\n",
            m.method, m.planning_ms, m.duration_s, m.duration_vs_torque_pct
        );
    }
    let fixed = |v: &[f64]| v.iter().map(|x| format!("{x:.3}")).collect::<Vec<_>>();
    let with_reduction = |v: &[f64], r: &[f64], first: bool| {
        v.iter()
            .zip(r)
            .map(|(x, r)| match first {
                true => format!("{x:.3e}"),
                false => format!("{x:.3e} ({r:.1}%)"),
            })
            .collect::<Vec<_>>()
    };
    out += &table("Peak |tau| / limit", c, |m| fixed(&m.peak_torque_fraction));
    out += &table("Peak servo-rate |jerk| / limit", c, |m| {
        fixed(&m.peak_jerk_fraction)
    });
    let first = c.methods.first().map(|m| m.method);
    out += &table(
        "(A) RMS torque rate, N·m/s, reduction relative to torque-only",
        c,
        |m| {
            with_reduction(
                &m.rms_torque_rate,
                &m.rms_torque_rate_reduction_pct,
                Some(m.method) == first,
            )
        },
    );
    out += &table(
        "(B) ISTR (integral of torque rate squared), N²·m²/s, reduction relative to torque-only",
        c,
        |m| with_reduction(&m.istr, &m.istr_reduction_pct, Some(m.method) == first),
    );
    if !c.plots.is_empty() {
        out += &format!("\nplots: {}\n", c.plots.join(", "));
    }
    out
}
