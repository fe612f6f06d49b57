//! The torque-limited baseline on every shipped robot and path (`robots/<robot>.urdf`,
//! `robots/paths/<robot>_<name>.csv`): limits hold at both ends of every segment, the
//! reachability and clarabel durations agree, and the planned trajectory keeps torque
//! (by RNEA) and joint velocity within the limits between grid points too, sampled far
//! denser than the servo rate. Also a release-mode timing run (ignored).

use std::path::{Path as FsPath, PathBuf};
use std::sync::Arc;
use std::time::Instant;

use tpj_core::constraints::PathConstraints;
use tpj_core::metrics::limit_fraction;
use tpj_core::topp;
use tpj_core::{Path, PlanOptions, Robot};

/// Every (urdf, csv) pair shipped in `robots/`.
fn cases() -> Vec<(PathBuf, PathBuf)> {
    let root = FsPath::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../..")).join("robots");
    let mut out = vec![];
    let Ok(dir) = std::fs::read_dir(root.join("paths")) else {
        return out;
    };
    for entry in dir.flatten() {
        let csv = entry.path();
        if csv.extension().and_then(|e| e.to_str()) != Some("csv") {
            continue;
        }
        let stem = csv.file_stem().unwrap().to_str().unwrap().to_owned();
        let robot = stem.split('_').next().unwrap();
        let urdf = root.join(format!("{robot}.urdf"));
        if urdf.exists() {
            out.push((urdf, csv));
        }
    }
    out.sort();
    out
}

fn load_path(csv: &FsPath) -> Path {
    let w = tpj_core::io::read_waypoints_csv(csv).unwrap();
    Path::from_waypoints(&w.values, w.n, w.dof).unwrap()
}

fn setup(urdf: &FsPath, csv: &FsPath, n: usize) -> PathConstraints {
    let robot = Robot::from_urdf_file(urdf, None, None).unwrap();
    let path = load_path(csv);
    let limits = PlanOptions::default().limits(&robot).unwrap();
    PathConstraints::build(&robot, &path, &limits, n).unwrap()
}

/// Largest violation of any row (relative to its bound) at either end of any segment.
fn worst_violation(pc: &PathConstraints, p: &topp::Profile) -> f64 {
    let mut worst: f64 = 0.0;
    for i in 0..pc.num_points() - 1 {
        for (x, pt) in [(p.x[i], i), (p.x[i + 1], i + 1)] {
            for (k, row) in pc.rows().iter().enumerate() {
                let [a, b, c] = pc.abc(pt, k);
                let v = a * p.u[i] + b * x + c;
                // Relative to the largest finite bound (velocity rows have lo = -inf).
                let scale = [row.lo, row.hi]
                    .iter()
                    .filter(|b| b.is_finite())
                    .fold(0.0_f64, |m, b| m.max(b.abs()));
                worst = worst.max((v - row.hi).max(row.lo - v) / scale);
            }
        }
    }
    for i in 0..pc.num_points() {
        worst = worst.max((p.x[i] - pc.x_max(i)) / pc.x_max(i));
    }
    worst
}

/// On every shipped path, at N = 100 and at the default N = 500: the greedy profile keeps
/// every row, stays in the controllable sets and matches the clarabel optimum of the same
/// discretized problem to 0.5% at N = 100 and to 1e-4 at N = 500 (measured: up to 1.5e-3
/// and 5e-6). The greedy pass is optimal where a lower x_i never allows a higher x_{i+1};
/// on coarse segments where the torque rows' acceleration capacity falls steeply with x
/// it is not, which is the N = 100 gap. A discretization whose forms let the greedy pass
/// trade a huge deceleration for a slightly higher x (and then crash to x = 0) was
/// 7.7e-4 off at N = 500 and 5% at N = 100.
#[test]
fn shipped_robots_limits_hold_and_match_clarabel() {
    let cases = cases();
    assert_eq!(cases.len(), 7, "the seven shipped robot/path pairs");
    for ((urdf, csv), n) in cases
        .iter()
        .flat_map(|c| [100, tpj_core::plan::DEFAULT_GRID_POINTS].map(|n| (c, n)))
    {
        let pc = setup(urdf, csv, n);
        let ra = topp::reachability(&pc, 0.0, 0.0).unwrap();
        let viol = worst_violation(&pc, &ra);
        assert!(viol <= 1e-9, "{}: violation {viol:e}", csv.display());
        let (lo, hi) = topp::controllable_sets(&pc, 0.0).unwrap();
        for i in 0..pc.num_points() {
            let tol = 1e-9 * (1.0 + hi[i]);
            assert!(ra.x[i] >= lo[i] - tol && ra.x[i] <= hi[i] + tol);
        }
        let cv = topp::convex_min_time(&pc, 0.0, 0.0).unwrap();
        let (tr, tc) = (ra.duration(), cv.duration());
        let gap = (tr - tc) / tc;
        println!(
            "{} N = {n}: T reachability {tr:.6} s, clarabel {tc:.6} s, gap {gap:.2e}, worst violation {viol:.1e}",
            csv.file_name().unwrap().to_string_lossy()
        );
        assert!(tr.is_finite() && tr > 0.0);
        let tolerance = if n < tpj_core::plan::DEFAULT_GRID_POINTS {
            5e-3
        } else {
            1e-4
        };
        assert!(
            gap.abs() < tolerance,
            "{} N = {n}: {tr} vs {tc}",
            csv.display()
        );
    }
}

/// Largest violation (relative to the limit) allowed between grid points at the default
/// N = 500: the midpoint forms leave a third-order remainder; measured at most 2.7e-6 for
/// torque and 1.2e-7 for velocity on the shipped paths (without them: 2.5% and 0.9%).
const TORQUE_BETWEEN: f64 = 1e-4;
const VELOCITY_BETWEEN: f64 = 1e-4;

/// Plans `robot` along `path` with the default options and returns the peak torque and
/// velocity fractions of their limits, sampled at 20 kHz with torques by RNEA: every grid
/// segment is sampled many times, including the last ones, traversed in a few ms.
fn dense_peaks(robot: Robot, path: Path) -> (f64, f64) {
    let (robot, path) = (Arc::new(robot), Arc::new(path));
    let options = PlanOptions::default();
    let limits = options.limits(&robot).unwrap();
    let traj = tpj_core::plan(&robot, &path, &options).unwrap();
    let n = robot.dof();
    let (mut tau, mut qd) = (vec![0.0; n], vec![0.0; n]);
    let (mut worst_tau, mut worst_qd): (f64, f64) = (0.0, 0.0);
    let steps = (traj.duration() * 20_000.0) as usize;
    for k in 0..=steps {
        let t = traj.duration() * k as f64 / steps as f64;
        traj.sample(t, None, Some(&mut qd), None, None);
        traj.torque(t, &mut tau);
        for j in 0..n {
            worst_tau = worst_tau.max(limit_fraction(tau[j], limits.tau_min[j], limits.tau_max[j]));
            worst_qd = worst_qd.max(qd[j].abs() / limits.qd_max[j]);
        }
    }
    (worst_tau, worst_qd)
}

#[test]
fn shipped_plans_keep_limits_between_grid_points() {
    let cases = cases();
    assert_eq!(cases.len(), 7, "the seven shipped robot/path pairs");
    for (urdf, csv) in &cases {
        let robot = Robot::from_urdf_file(urdf, None, None).unwrap();
        let (worst_tau, worst_qd) = dense_peaks(robot, load_path(csv));
        println!(
            "{}: peak |tau|/limit {worst_tau:.7}, peak |qd|/limit {worst_qd:.7}",
            csv.file_name().unwrap().to_string_lossy()
        );
        assert!(
            worst_tau <= 1.0 + TORQUE_BETWEEN,
            "{}: torque {worst_tau}",
            csv.display()
        );
        assert!(
            worst_qd <= 1.0 + VELOCITY_BETWEEN,
            "{}: velocity {worst_qd}",
            csv.display()
        );
        assert!(
            worst_tau > 0.999,
            "{}: no torque limit is active ({worst_tau})",
            csv.display()
        );
    }
}

/// Coulomb friction F sign(qd) jumps by 2F where a joint reverses, between grid points:
/// the torque limits still hold there (without accounting for it the shoulder exceeded
/// its limit by 8% on this path with F = 8 N·m).
#[test]
fn friction_reversals_keep_torque_limits() {
    let root = FsPath::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../..")).join("robots");
    let xml = std::fs::read_to_string(root.join("industrial6.urdf"))
        .unwrap()
        .replace("</joint>", "<dynamics friction=\"8\"/></joint>");
    let robot = Robot::from_urdf_str(&xml, None, None).unwrap();
    assert!(robot.limits().iter().all(|l| l.friction == 8.0));
    let path = load_path(&root.join("paths/industrial6_fig6.csv"));
    let (worst_tau, _) = dense_peaks(robot, path);
    println!("industrial6_fig6 with friction 8 N·m: peak |tau|/limit {worst_tau:.7}");
    assert!(worst_tau <= 1.0 + TORQUE_BETWEEN, "torque {worst_tau}");
    assert!(worst_tau > 0.999, "no torque limit is active ({worst_tau})");
}

/// `cargo test --release --test topp_robots -- --ignored --nocapture`
#[test]
#[ignore]
fn timing() {
    let cases = cases();
    for (urdf, csv) in &cases {
        let robot = Robot::from_urdf_file(urdf, None, None).unwrap();
        let path = load_path(csv);
        let limits = PlanOptions::default().limits(&robot).unwrap();
        for n in [100, 500, 5000] {
            let reps = if n == 5000 { 20 } else { 200 };
            let t0 = Instant::now();
            let mut pc = None;
            for _ in 0..reps {
                pc = Some(PathConstraints::build(&robot, &path, &limits, n).unwrap());
            }
            let build = t0.elapsed().as_secs_f64() / reps as f64;
            let pc = pc.unwrap();
            let t0 = Instant::now();
            let mut p = None;
            for _ in 0..reps {
                p = Some(topp::reachability(&pc, 0.0, 0.0).unwrap());
            }
            let passes = t0.elapsed().as_secs_f64() / reps as f64;
            let t0 = Instant::now();
            let cv = topp::convex_min_time(&pc, 0.0, 0.0);
            let socp = t0.elapsed().as_secs_f64();
            let tr = p.unwrap().duration();
            let versus = match cv {
                Ok(cv) => {
                    let tc = cv.duration();
                    format!("T {tr:.6} vs {tc:.6} (gap {:.1e})", (tr - tc) / tc)
                }
                Err(e) => format!("T {tr:.6}, clarabel failed: {e}"),
            };
            println!(
                "{} N = {n}: build {:.1} us, reachability {:.1} us, clarabel {:.1} ms; {versus}",
                csv.file_name().unwrap().to_string_lossy(),
                build * 1e6,
                passes * 1e6,
                socp * 1e3,
            );
        }
    }
}

/// A torque limit below the resolution of the dynamics (1e-8 of the largest static torque
/// on the path; RNEA rounds the vertical base joint's exactly-zero gravity torque to about
/// 1e-14 N·m) is refused by name, on either side. A small limit above it is planned on
/// and kept between grid points as tightly as the default limits are.
#[test]
fn torque_limits_below_the_dynamics_resolution_are_named() {
    let root = FsPath::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../..")).join("robots");
    let robot =
        Arc::new(Robot::from_urdf_file(&root.join("industrial6.urdf"), None, None).unwrap());
    let path = Arc::new(load_path(&root.join("paths/industrial6_fig6.csv")));
    let effort: Vec<f64> = robot.limits().iter().map(|l| l.effort).collect();
    let with = |side: usize, joint: usize, value: f64| {
        let mut bounds = [
            effort.iter().map(|e| -e).collect::<Vec<_>>(),
            effort.clone(),
        ];
        bounds[side][joint] = value;
        let [tau_min, tau_max] = bounds;
        PlanOptions {
            tau_min: Some(tau_min),
            tau_max: Some(tau_max),
            ..PlanOptions::default()
        }
    };
    for (side, joint, value, name) in [
        (1, 0, 2.7e-251, "tau_max[0]"),
        (1, 0, 1e-9, "tau_max[0]"),
        (0, 5, -1e-12, "tau_min[5]"),
    ] {
        match tpj_core::plan(&robot, &path, &with(side, joint, value)) {
            Err(tpj_core::Error::InvalidArgument {
                name: argument,
                reason: message,
            }) => {
                assert_eq!(argument, name, "{message}");
                assert!(message.contains("resolution"), "{message}");
            }
            other => panic!("{name} = {value}: {other:?}"),
        }
    }
    let small = 1e-5;
    let options = with(1, 0, small);
    let traj = tpj_core::plan(&robot, &path, &options).unwrap();
    let mut tau = vec![0.0; robot.dof()];
    let mut peak = f64::NEG_INFINITY;
    for k in 0..=20_000 {
        traj.torque(traj.duration() * f64::from(k) / 20_000.0, &mut tau);
        peak = peak.max(tau[0]);
    }
    println!(
        "tau_max[0] = {small} N·m: peak tau_0 {peak:e} N·m, duration {:.1} s",
        traj.duration()
    );
    assert!(peak <= small * (1.0 + TORQUE_BETWEEN), "peak tau_0 {peak}");
    assert!(
        peak > 0.999 * small,
        "the small limit is not active ({peak})"
    );
}
