//! `tpj simulate`: plan, execute the plan on the flexible-joint model of the arm under its
//! servo, and print the residual vibration after the motion (the paper's Table V).

use std::time::Instant;

use tpj_core::{Error, Method, PlanOptions};
use tpj_vibration::{
    FlexibleJointModel, JointDrive, ResidualVibration, SimOptions, simulate as run,
};

use super::{Format, Loaded, PlanArgs, load, options, paired_options, per_joint};

#[derive(clap::Args)]
pub(crate) struct SimulateArgs {
    #[command(flatten)]
    plan: PlanArgs,
    /// Joint stiffness K, N·m/rad: one value or one per joint (default: the drives of
    /// `tpj_vibration::INDUSTRIAL6_DRIVES`).
    #[arg(long, value_delimiter = ',', allow_negative_numbers = true)]
    stiffness: Option<Vec<f64>>,
    /// Joint damping D, N·m·s/rad: one value or one per joint (default as --stiffness).
    #[arg(long, value_delimiter = ',', allow_negative_numbers = true)]
    damping: Option<Vec<f64>>,
    /// Motor inertia B (link side), kg·m^2: one value or one per joint (default as
    /// --stiffness).
    #[arg(long, value_delimiter = ',', allow_negative_numbers = true)]
    motor_inertia: Option<Vec<f64>>,
    /// Time simulated after the motion ends, s.
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
    settle: f64,
    /// RK4 integration step, s; divides the servo period --dt.
    #[arg(long, default_value_t = 1e-4, allow_negative_numbers = true)]
    step: f64,
    /// Servo loop bandwidth, Hz (PD on the motor side, critically damped).
    #[arg(long, default_value_t = 10.0, allow_negative_numbers = true)]
    bandwidth: f64,
    /// Simulate the torque-only and the jerk-limited plan (--jerk-max, default 250 rad/s^3
    /// on every joint) side by side; --method is ignored.
    #[arg(long)]
    compare: bool,
}

/// One simulated plan, for the report.
#[derive(serde::Serialize)]
struct Row {
    method: &'static str,
    duration_s: f64,
    simulation_ms: f64,
    residual: ResidualVibration,
}

pub(crate) fn simulate(args: &SimulateArgs) -> Result<(), Error> {
    let plan_args = &args.plan;
    if plan_args.out.is_some() {
        return Err(Error::invalid("--out", "is not used by `tpj simulate`"));
    }
    let loaded = load(plan_args)?;
    let n = loaded.robot.dof();
    let defaults = FlexibleJointModel::with_default_drives(loaded.robot.clone())?;
    let stiffness = per_joint("stiffness", &args.stiffness, n)?;
    let damping = per_joint("damping", &args.damping, n)?;
    let motor_inertia = per_joint("motor-inertia", &args.motor_inertia, n)?;
    let drives = defaults
        .drives()
        .iter()
        .enumerate()
        .map(|(j, d)| JointDrive {
            motor_inertia: motor_inertia.as_ref().map_or(d.motor_inertia, |v| v[j]),
            stiffness: stiffness.as_ref().map_or(d.stiffness, |v| v[j]),
            damping: damping.as_ref().map_or(d.damping, |v| v[j]),
        })
        .collect();
    let model = FlexibleJointModel::new(loaded.robot.clone(), drives)?;
    let sim_options = SimOptions {
        servo_period: plan_args.dt,
        step: args.step,
        settle: args.settle,
        bandwidth: args.bandwidth,
        ..SimOptions::default()
    };
    let plans: Vec<(&'static str, PlanOptions)> = if args.compare {
        let (torque, jerk, _) = paired_options(plan_args, n)?;
        vec![("torque-only (TOPP-RA)", torque), ("jerk-limited", jerk)]
    } else {
        let options = options(plan_args, n)?;
        let name = match options.method {
            Method::Torque => "torque-only (TOPP-RA)",
            Method::Jerk => "jerk-limited",
            Method::JerkConvex => "jerk-limited (convex reference)",
        };
        vec![(name, options)]
    };
    let mut rows = Vec::new();
    for (method, options) in &plans {
        let trajectory = tpj_core::plan(&loaded.robot, &loaded.path, options)?;
        let started = Instant::now();
        let sim = run(&model, &trajectory, &sim_options)?;
        rows.push(Row {
            method,
            duration_s: trajectory.duration(),
            simulation_ms: started.elapsed().as_secs_f64() * 1e3,
            residual: sim.residual,
        });
    }
    let report = match plan_args.format {
        Format::Json => serde_json::to_string_pretty(&rows).expect("rows serialize") + "\n",
        Format::Text => text(&loaded, &model, &sim_options, &rows),
    };
    let _ = std::io::Write::write_all(&mut std::io::stdout().lock(), report.as_bytes());
    Ok(())
}

fn text(loaded: &Loaded, model: &FlexibleJointModel, sim: &SimOptions, rows: &[Row]) -> String {
    let list = |f: fn(&JointDrive) -> f64| {
        let v: Vec<String> = model.drives().iter().map(|d| format!("{}", f(d))).collect();
        v.join(", ")
    };
    let mut out = format!(
        "{} on {}\ndrives     K = {} N·m/rad; D = {} N·m·s/rad; B = {} kg·m^2\n\
         servo      PD + feedforward on the motor side, {} Hz, every {} s; RK4 step {} s; \
         settle {} s\n\n\
         | Method | duration | residual RMS | residual peak | settling (±{} mm) | simulation |\n\
         |---|---:|---:|---:|---:|---:|\n",
        loaded.path_file.display(),
        loaded.urdf.display(),
        list(|d| d.stiffness),
        list(|d| d.damping),
        list(|d| d.motor_inertia),
        sim.bandwidth,
        sim.servo_period,
        sim.step,
        sim.settle,
        sim.band * 1e3,
    );
    for r in rows {
        let settling = r
            .residual
            .settling_time
            .map_or(format!("> {} s", sim.settle), |t| format!("{t:.3} s"));
        out += &format!(
            "| {} | {:.4} s | {:.4} mm | {:.4} mm | {settling} | {:.0} ms |\n",
            r.method,
            r.duration_s,
            r.residual.rms * 1e3,
            r.residual.peak * 1e3,
            r.simulation_ms,
        );
    }
    out
}
