//! The jerk-limited planner (`Method::Jerk`) on every shipped robot and path, both as
//! waypoints (quintic spline) and as the natural cubic spline of the same waypoints
//! (`robots/paths/cubic/*.json`, whose q''' jumps at every waypoint): every 1 kHz sample
//! within every limit, q, qd, qdd continuous, a huge jerk limit giving back the torque
//! baseline, lower jerk limits never giving shorter trajectories, the integration step
//! following the servo period by default, and bad jerk limits rejected by name.

use std::path::{Path as FsPath, PathBuf};
use std::sync::Arc;

use tpj_core::constraints::{Limits, PathConstraints};
use tpj_core::metrics::{limit_fraction, servo_times};
use tpj_core::{Error, Method, Path, PlanOptions, Robot, Trajectory};

/// The promised tolerance, relative to each limit.
const TOL: f64 = 1e-6;

/// The paper's jerk limit, rad/s^3, on every joint.
const JERK: f64 = 250.0;

/// (name, robot, path) for every shipped waypoint file and its cubic spline.
fn cases() -> Vec<(String, Arc<Robot>, Arc<Path>)> {
    let root = FsPath::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../..")).join("robots");
    let mut csvs: Vec<PathBuf> = std::fs::read_dir(root.join("paths"))
        .unwrap()
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.extension().and_then(|e| e.to_str()) == Some("csv"))
        .collect();
    csvs.sort();
    let mut out = vec![];
    for csv in csvs {
        let stem = csv.file_stem().unwrap().to_str().unwrap().to_owned();
        let robot_name = stem.split('_').next().unwrap();
        let robot = Arc::new(
            Robot::from_urdf_file(&root.join(format!("{robot_name}.urdf")), None, None).unwrap(),
        );
        let w = tpj_core::io::read_waypoints_csv(&csv).unwrap();
        let quintic = Path::from_waypoints(&w.values, w.n, w.dof).unwrap();
        out.push((
            format!("{stem} (quintic)"),
            robot.clone(),
            Arc::new(quintic),
        ));
        let p =
            tpj_core::io::read_ppoly_json(&root.join(format!("paths/cubic/{stem}.json"))).unwrap();
        let cubic = Path::from_ppoly(&p.breaks, &p.coeffs, p.degree, p.dof).unwrap();
        out.push((format!("{stem} (cubic)"), robot, Arc::new(cubic)));
    }
    assert_eq!(out.len(), 14, "seven shipped paths, two forms each");
    out
}

/// The shipped case called `name` (e.g. "industrial6_fig6 (quintic)").
fn case(name: &str) -> (String, Arc<Robot>, Arc<Path>) {
    cases()
        .into_iter()
        .find(|(n, ..)| n == name)
        .unwrap_or_else(|| panic!("no case {name}"))
}

/// Plans `robot` along `path` with `options` and asserts every limit (torque, velocity,
/// acceleration, jerk, servo-rate jerk) at every 1 kHz sample; `what` names the plan.
fn plan_within_every_limit(
    what: &str,
    robot: &Arc<Robot>,
    path: &Arc<Path>,
    options: &PlanOptions,
) -> Trajectory {
    let n = robot.dof();
    let limits = options.limits(robot).unwrap();
    let jerk = options.jerk_max.clone().unwrap();
    let t = tpj_core::plan(robot, path, options).unwrap_or_else(|e| panic!("{what}: {e}"));
    let (peaks, fd) = sampled_peaks(&t, &limits, &jerk[..n]);
    for p in peaks.into_iter().chain([fd]) {
        assert!(p <= 1.0 + TOL, "{what}: a limit reaches {p}");
    }
    t
}

fn jerk_options(n: usize, jerk: f64) -> PlanOptions {
    PlanOptions {
        method: Method::Jerk,
        jerk_max: Some(vec![jerk; n]),
        ..PlanOptions::default()
    }
}

/// Largest |value| / limit at the 1 kHz samples over torque (RNEA), velocity,
/// acceleration and analytic jerk, and the largest servo-rate jerk |qdd(t+dt) - qdd(t)| / dt
/// over the jerk limit (which a C^2 trajectory with bounded jerk can never exceed).
fn sampled_peaks(t: &Trajectory, limits: &Limits, jerk: &[f64]) -> ([f64; 4], f64) {
    let n = t.dof();
    let (mut qd, mut qdd, mut qddd, mut tau) =
        (vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    let mut prev: Option<(f64, Vec<f64>)> = None;
    let (mut peaks, mut fd) = ([0.0f64; 4], 0.0f64);
    for time in servo_times(t.duration(), 1e-3) {
        t.sample(time, None, Some(&mut qd), Some(&mut qdd), Some(&mut qddd));
        t.torque(time, &mut tau);
        for j in 0..n {
            peaks[0] = peaks[0].max(limit_fraction(tau[j], limits.tau_min[j], limits.tau_max[j]));
            peaks[1] = peaks[1].max(qd[j].abs() / limits.qd_max[j]);
            peaks[2] = peaks[2].max(qdd[j].abs() / limits.qdd_max[j]);
            peaks[3] = peaks[3].max(qddd[j].abs() / jerk[j]);
            if let Some((t0, q0)) = &prev {
                fd = fd.max((qdd[j] - q0[j]).abs() / (time - t0) / jerk[j]);
            }
        }
        prev = Some((time, qdd.clone()));
    }
    (peaks, fd)
}

/// q, qd, qdd continuous: at every knot of the time law the two sides agree.
fn assert_continuous(name: &str, t: &Trajectory) {
    let n = t.dof();
    let knots = t.time_law().knots();
    let (mut a, mut b) = (
        [vec![0.0; n], vec![0.0; n], vec![0.0; n]],
        [vec![0.0; n], vec![0.0; n], vec![0.0; n]],
    );
    for k in 1..knots.len() - 1 {
        let tk = knots[k].t;
        let eps = 1e-9 * (tk - knots[k - 1].t);
        let [q0, qd0, qdd0] = &mut a;
        t.sample(tk - eps, Some(q0), Some(qd0), Some(qdd0), None);
        let [q1, qd1, qdd1] = &mut b;
        t.sample(tk, Some(q1), Some(qd1), Some(qdd1), None);
        for (order, (l, r)) in a.iter().zip(&b).enumerate() {
            for j in 0..n {
                let scale = 1.0 + l[j].abs().max(r[j].abs());
                assert!(
                    (l[j] - r[j]).abs() <= 1e-5 * scale,
                    "{name}: derivative {order} of joint {j} jumps at knot {k} (t = {tk}): {} -> {}",
                    l[j],
                    r[j]
                );
            }
        }
    }
}

#[test]
fn every_shipped_path_keeps_every_limit_at_1khz() {
    for (name, robot, path) in cases() {
        let n = robot.dof();
        let options = jerk_options(n, JERK);
        let limits = options.limits(&robot).unwrap();
        let baseline = tpj_core::plan(&robot, &path, &PlanOptions::default()).unwrap();
        let t = tpj_core::plan(&robot, &path, &options).unwrap_or_else(|e| panic!("{name}: {e}"));
        let (peaks, fd) = sampled_peaks(&t, &limits, &[JERK; 32][..n]);
        println!(
            "{name}: T = {:.4} s (torque-only {:.4} s, +{:.1}%), peaks tau {:.7} qd {:.7} jerk {:.7}, \
             servo-rate jerk {:.7}",
            t.duration(),
            baseline.duration(),
            100.0 * (t.duration() / baseline.duration() - 1.0),
            peaks[0],
            peaks[1],
            peaks[3],
            fd
        );
        for (what, p) in ["torque", "velocity", "acceleration", "jerk"]
            .iter()
            .zip(peaks)
        {
            assert!(p <= 1.0 + TOL, "{name}: {what} reaches {p} of its limit");
        }
        assert!(
            fd <= 1.0 + TOL,
            "{name}: servo-rate jerk reaches {fd} of the limit"
        );
        assert!(
            peaks[3] > 0.99,
            "{name}: the jerk limit is never active ({})",
            peaks[3]
        );
        assert!(
            t.duration() >= baseline.duration() * (1.0 - 1e-3),
            "{name}: faster than the torque optimum"
        );
        assert_continuous(&name, &t);
    }
}

/// A coarse grid (N = 100, toppra's usual size) on the Fig. 6-like path, quintic and
/// cubic: the plan succeeds and keeps every limit at 1 kHz. (Its baseline once crashed
/// to sdot = 0 at an interior grid point, which no jerk-limited profile can follow.)
#[test]
fn a_coarse_grid_plans_within_every_limit() {
    for (name, robot, path) in cases().into_iter().filter(|(n, ..)| n.contains("fig6")) {
        let options = PlanOptions {
            grid_points: 100,
            ..jerk_options(robot.dof(), JERK)
        };
        let t = plan_within_every_limit(&format!("{name} at N = 100"), &robot, &path, &options);
        println!("{name} at N = 100: T = {:.4} s", t.duration());
        assert_continuous(&name, &t);
    }
}

#[test]
fn a_huge_jerk_limit_gives_back_the_torque_baseline() {
    for (name, robot, path) in cases() {
        let n = robot.dof();
        let baseline = tpj_core::plan(&robot, &path, &PlanOptions::default()).unwrap();
        let t = tpj_core::plan(&robot, &path, &jerk_options(n, 1e9)).unwrap();
        let gap = t.duration() / baseline.duration() - 1.0;
        println!(
            "{name}: jerk 1e9 {:.5} s vs torque-only {:.5} s ({:+.3}%)",
            t.duration(),
            baseline.duration(),
            100.0 * gap
        );
        assert!(gap.abs() <= 0.01, "{name}: {gap}");
    }
}

#[test]
fn lower_jerk_limits_never_shorten_the_trajectory() {
    for (name, robot, path) in cases()
        .into_iter()
        .filter(|(name, ..)| name.contains("short"))
    {
        let n = robot.dof();
        let mut last = 0.0;
        for jerk in [4000.0, 1000.0, 500.0, 250.0] {
            let t = tpj_core::plan(&robot, &path, &jerk_options(n, jerk)).unwrap();
            println!("{name}: jerk {jerk} -> {:.5} s", t.duration());
            assert!(
                t.duration() >= last * (1.0 - 1e-3),
                "{name}: jerk {jerk} gave {} < {last}",
                t.duration()
            );
            last = t.duration();
        }
    }
}

/// Low jerk limits on a pick-and-place path: 100 and 50 rad/s^3 still plan within every
/// limit at 1 kHz (50 only through the coarse convex guide) and neither is faster than
/// the plan at the next higher limit.
#[test]
fn low_jerk_limits_still_plan_within_every_limit() {
    let (name, robot, path) = case("industrial6_pick (quintic)");
    let mut last = 0.0;
    for jerk in [250.0, 100.0, 50.0] {
        let options = jerk_options(robot.dof(), jerk);
        let t = plan_within_every_limit(&format!("{name} at jerk {jerk}"), &robot, &path, &options);
        println!("{name}: jerk {jerk} -> {:.4} s", t.duration());
        assert!(
            t.duration() >= last,
            "{name}: jerk {jerk} gave {} < {last}",
            t.duration()
        );
        last = t.duration();
    }
}

/// `integration_step` 0 (the default) integrates in steps of the servo period: the same
/// trajectory as that step given explicitly, and a different one at another servo period
/// (where the default follows it) or another explicit step.
#[test]
fn the_default_integration_step_is_the_servo_period() {
    let (name, robot, path) = case("industrial6_short (quintic)");
    let plan = |servo_period: f64, integration_step: f64| {
        let options = PlanOptions {
            servo_period,
            integration_step,
            ..jerk_options(robot.dof(), JERK)
        };
        let t = tpj_core::plan(&robot, &path, &options).unwrap_or_else(|e| panic!("{name}: {e}"));
        let knots = t.time_law().knots();
        (t.duration(), knots.len(), knots[1].t)
    };
    assert_eq!(PlanOptions::default().integration_step, 0.0);
    let by_default = plan(1e-3, 0.0);
    assert_eq!(by_default, plan(1e-3, 1e-3), "{name}");
    assert_eq!(
        by_default.2, 1e-3,
        "{name}: the first step is one servo period"
    );
    let half = plan(5e-4, 0.0);
    assert_eq!(half, plan(5e-4, 5e-4), "{name}");
    assert_ne!(
        half, by_default,
        "{name}: the step follows the servo period"
    );
    assert_ne!(plan(1e-3, 5e-4), by_default, "{name}");
}

#[test]
fn bad_jerk_limits_name_the_joint() {
    let (_, robot, path) = cases().swap_remove(0);
    let n = robot.dof();
    let message = |options: &PlanOptions| match tpj_core::plan(&robot, &path, options) {
        Err(e @ Error::InvalidArgument { .. }) => e.to_string(),
        other => panic!("expected an invalid argument, got {other:?}"),
    };
    let missing = PlanOptions {
        method: Method::Jerk,
        ..PlanOptions::default()
    };
    assert!(message(&missing).contains("jerk_max"));
    for bad in [0.0, -250.0, f64::NAN, f64::INFINITY] {
        let mut jerk = vec![JERK; n];
        jerk[3] = bad;
        let options = PlanOptions {
            jerk_max: Some(jerk),
            ..jerk_options(n, JERK)
        };
        let m = message(&options);
        assert!(m.contains("jerk_max[3]"), "{bad}: {m}");
    }
    let short = PlanOptions {
        jerk_max: Some(vec![JERK; n - 1]),
        ..jerk_options(n, JERK)
    };
    assert!(message(&short).contains("jerk_max"));
}

/// The jerk of the Fig. 6 plan does not chatter between its limits: summed over the
/// joints, a joint's jerk jumps from beyond +J/2 to beyond -J/2 (or back) between
/// consecutive 1 kHz samples fewer than 60 times in the 3.8 s (29 on the coarse convex
/// guide tracked without a lookahead that it is planned on, 2026-12-24; 132 with the
/// lookahead at 0.7 of the braking rate, 277 when that guide's sddot also stepped at each
/// of its grid points).
#[test]
fn fig6_jerk_does_not_chatter() {
    let (name, robot, path) = case("industrial6_fig6 (quintic)");
    let n = robot.dof();
    let t = tpj_core::plan(&robot, &path, &jerk_options(n, JERK)).unwrap();
    let swings = tpj_core::metrics::jerk_swings(&t, &vec![JERK; n], 1e-3).unwrap();
    println!("{name}: {swings} jerk swings between +-J/2");
    assert!(swings < 60, "{name}: {swings} jerk swings between +-J/2");
}

/// On the Fig. 6 path the first guide plans within 15% of the torque-only plan (no other
/// guide would be tried for that), but its dents lower the baseline by more than
/// `Tuning::dent_cost` of its duration: the coarse convex guide is planned too, and it
/// is shorter (3.8397 s against 3.8642 s, measured 2026-12-25). Without the rule the
/// baseline's plan is kept alone.
#[test]
fn deep_dents_plan_the_coarse_convex_guide() {
    use tpj_core::jerk::{Guide, GuideOutcome};
    let (name, robot, path) = case("industrial6_fig6 (quintic)");
    let n = robot.dof();
    let planned = |run: &tpj_core::jerk::GuideRun| match run.outcome {
        GuideOutcome::Planned { duration } => duration,
        _ => panic!("{name}: {run:?}"),
    };
    let mut options = jerk_options(n, JERK);
    let details = tpj_core::plan::plan_details(&robot, &path, &options).unwrap();
    let torque = tpj_core::plan(&robot, &path, &PlanOptions::default()).unwrap();
    let runs = &details.refinement.as_ref().unwrap().guide_runs;
    assert_eq!(runs[0].guide, Guide::Baseline, "{name}: {runs:?}");
    let first = planned(&runs[0]);
    assert!(first < options.jerk_tuning.guide_penalty * torque.duration());
    let convex = runs
        .iter()
        .find(|r| matches!(r.guide, Guide::CoarseConvex { .. }))
        .unwrap_or_else(|| panic!("{name}: no coarse convex guide in {runs:?}"));
    let kept = details.trajectory.duration();
    assert!(
        planned(convex) < first && kept == planned(convex),
        "{name}: {runs:?}"
    );

    options.jerk_tuning.dent_cost = 1e9;
    let alone = tpj_core::plan::plan_details(&robot, &path, &options).unwrap();
    let runs = &alone.refinement.as_ref().unwrap().guide_runs;
    assert_eq!(runs.len(), 1, "{name}: {runs:?}");
    assert_eq!(alone.trajectory.duration(), first);
}

#[test]
fn fig6_torque_rate_falls_as_in_table_iii() {
    let (_, robot, path) = case("industrial6_fig6 (quintic)");
    let n = robot.dof();
    let limits = PlanOptions::default().limits(&robot).unwrap();
    let jerk = vec![JERK; n];
    let stats = |options: &PlanOptions| {
        let t = tpj_core::plan(&robot, &path, options).unwrap();
        tpj_core::metrics::Stats::measure(&t, &limits, Some(&jerk), 1e-3).unwrap()
    };
    let (base, refined) = (
        stats(&PlanOptions::default()),
        stats(&jerk_options(n, JERK)),
    );
    for j in 0..3 {
        let rms = 1.0 - refined.rms_torque_rate[j] / base.rms_torque_rate[j];
        let istr = 1.0 - refined.istr[j] / base.istr[j];
        println!(
            "J{}: RMS torque rate -{:.1}%, ISTR -{:.1}%",
            j + 1,
            100.0 * rms,
            100.0 * istr
        );
        assert!(rms >= 0.4, "joint {j}: RMS torque rate only {rms} lower");
        assert!(istr >= 0.6, "joint {j}: ISTR only {istr} lower");
    }
    // The torque-only profile is what the jerk limit is for: far past it at 1 kHz.
    let base_jerk = (0..n)
        .map(|j| base.peaks.jerk_abs[j] / JERK)
        .fold(0.0, f64::max);
    assert!(
        base_jerk > 10.0,
        "torque-only servo-rate jerk only {base_jerk} of the limit"
    );
}

/// The gap of the fast planner to the converged convex reference (`jerk::convex`) on the
/// same grid (N = 500) with `jerk` rad/s^3 on every joint, on every shipped path, printed
/// and held within (-1%, `most`]: never faster than the optimum of (nearly) the same
/// problem, and never further from it than `most`.
fn assert_near_the_convex_reference(jerk: f64, most: f64) {
    for (name, robot, path) in cases() {
        let n = robot.dof();
        let options = jerk_options(n, jerk);
        let limits = options.limits(&robot).unwrap();
        let pc =
            tpj_core::constraints::PathConstraints::build(&robot, &path, &limits, 500).unwrap();
        let jerk_max = vec![jerk; n];
        let reference = tpj_core::jerk::convex::solve(&pc, &path, &jerk_max, 0.0, 0.0).unwrap();
        assert!(
            reference.converged,
            "{name}: the convex reference did not converge"
        );
        let t = tpj_core::plan(&robot, &path, &options).unwrap();
        let gap = t.duration() / reference.duration() - 1.0;
        println!(
            "{name} at {jerk} rad/s^3: shooting {:.4} s, convex {:.4} s ({} iterations), \
             gap {:+.2}%",
            t.duration(),
            reference.duration(),
            reference.iterations,
            100.0 * gap
        );
        assert!(
            gap > -0.01,
            "{name}: shooting beats the convex reference by {gap}"
        );
        assert!(
            gap <= most,
            "{name}: {:.2}% slower than the convex reference",
            100.0 * gap
        );
    }
}

/// The target: within 3% of the convex reference at 250 rad/s^3 on every shipped
/// path (the README lists the gaps).
#[test]
fn shooting_is_near_the_convex_reference() {
    assert_near_the_convex_reference(JERK, 0.03);
}

/// At a lower and a higher jerk limit the gaps are larger (up to 3.7% at 100 rad/s^3, on
/// the cubic `industrial6_fig6`; a version before 2026-12-22 was 29% off on
/// `panda_pick`): held to 5%.
#[test]
fn shooting_is_near_the_convex_reference_at_100_rad_s3() {
    assert_near_the_convex_reference(100.0, 0.05);
}

/// At 500 rad/s^3 the cubic `industrial6_pick` is 5.1% above the reference (1.6749 s
/// against 1.5934 s), held to 5.5%: it was 4.9% while the grid straddled the spline's
/// knots; the plan is 0.1% shorter since, the reference 0.3% (the grid through the knots,
/// the jerk rows at a knot on the grid with the right piece's q''').
#[test]
fn shooting_is_near_the_convex_reference_at_500_rad_s3() {
    assert_near_the_convex_reference(500.0, 0.055);
}

/// A plan that starts and ends moving (sdot = 1.3) on a 3-point grid of the 2-joint arm
/// of the fuzz corpus, found by the fuzzer: the forward sweep cannot land on the backward
/// one, and no slow-down helps. It is refused as infeasible naming where and what binds,
/// not the step budget or a scaled target failing at the start; it once took 14 s, each
/// dent trial running to the end of the path without landing and counting as passed. A
/// dent two grid spacings (the path's length) on either side repairs joint 1's velocity
/// mid-path (s = 3.97), and what binds is the landing at the end, under the
/// torque-limited profile (grid point 2). On 50 grid points the same plan succeeds.
#[test]
fn a_sweep_that_cannot_land_names_the_binding_limit() {
    let root = FsPath::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../.."));
    let robot = Arc::new(
        Robot::from_urdf_file(&root.join("fuzz/corpus/urdf/arm2.urdf"), None, None).unwrap(),
    );
    let waypoints = [1.49969, 0.00046, -1.61724, 0.90239, 1.73870, -0.84184];
    let path = Arc::new(Path::from_waypoints(&waypoints, 3, 2).unwrap());
    let options = |grid_points: usize| PlanOptions {
        method: Method::Jerk,
        grid_points,
        tau_max: Some(vec![20.38, 43.91]),
        qd_max: Some(vec![3.926, 0.6018]),
        qdd_max: Some(vec![10.26, 44.91]),
        jerk_max: Some(vec![529.4, 1324.3]),
        servo_period: 0.0018,
        integration_step: 1e-4,
        sdot_start: 1.3,
        sdot_end: 1.3,
        ..PlanOptions::default()
    };
    match tpj_core::plan(&robot, &path, &options(3)) {
        Err(Error::Infeasible {
            grid_point, detail, ..
        }) => {
            assert_eq!(grid_point, 2);
            assert!(
                detail.contains("meets the torque-limited velocity profile"),
                "{detail}"
            );
        }
        other => panic!("expected infeasible, got {other:?}"),
    }
    plan_within_every_limit("arm2 moving ends, 50 points", &robot, &path, &options(50));
}

/// A grid so coarse (24 points on a 17 rad path of the 6-axis arm, found by the fuzzer)
/// that the greedy torque-limited profile comes to rest mid-path (sdot^2 = 8e-12 at grid
/// point 17), while the envelope of every torque-feasible profile, which the jerk method
/// tracks and checks against, does not: the jerk method plans it within every limit, as on
/// 50 points.
#[test]
fn a_greedy_profile_at_rest_mid_path_still_plans() {
    let root = FsPath::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../.."));
    let robot =
        Arc::new(Robot::from_urdf_file(&root.join("robots/industrial6.urdf"), None, None).unwrap());
    let waypoints = [
        [0.0, -0.96617, -0.14176, 0.35550, 1.93542, 0.66459],
        [-1.27831, -1.26360, 0.0, -1.94568, -1.18712, -0.71513],
        [0.79423, -0.91374, 0.14841, 1.57513, 0.81907, 0.89329],
        [0.22739, 1.66461, 1.60082, 0.53532, -0.33323, 0.65580],
        [-0.05045, -0.30277, -0.22696, -0.05399, 2.0, 2.0],
    ];
    let path = Arc::new(Path::from_waypoints(waypoints.as_flattened(), 5, 6).unwrap());
    let options = |grid_points: usize| PlanOptions {
        grid_points,
        tau_min: Some(vec![-26.14, -5.077, -75.59, -75.59, -75.59, -75.59]),
        jerk_max: Some(vec![862.6, 1344.7, 170.1, 164.7, 164.7, 164.7]),
        // A fuzz-found path that leaves the arm's range; this test is about the stop.
        check_position_limits: false,
        ..jerk_options(6, JERK)
    };
    let limits = options(24).limits(&robot).unwrap();
    let pc = PathConstraints::build(&robot, &path, &limits, 24).unwrap();
    let greedy = tpj_core::topp::reachability(&pc, 0.0, 0.0).unwrap();
    let envelope = tpj_core::topp::reachable_envelope(&pc, 0.0, 0.0).unwrap();
    let top = greedy.x.iter().copied().fold(0.0, f64::max);
    assert!(greedy.x[17] < 1e-9 * top, "greedy x[17] = {}", greedy.x[17]);
    assert!(
        envelope.x[17] > 1e-3 * top,
        "envelope x[17] = {}",
        envelope.x[17]
    );
    for (i, (g, e)) in greedy.x.iter().zip(&envelope.x).enumerate() {
        assert!(
            *e >= g * (1.0 - 1e-9),
            "grid point {i}: envelope {e} below greedy {g}"
        );
    }
    plan_within_every_limit("industrial6 coarse, 24 points", &robot, &path, &options(24));
    plan_within_every_limit("industrial6 coarse, 50 points", &robot, &path, &options(50));
}

/// A moving end state that the planner's limit margin excludes: the joint whose velocity
/// limit binds at the end of `industrial6_short` at 0.99997 of it (the torque-limited
/// baseline allows that; the jerk-limited integration keeps 1e-4 inside every limit). On a baseline without
/// an interior valley (3 grid points, rising to the end) the integration back from the end
/// cannot take a step, so no forward integration can join it: the refinement says so at
/// once, naming the joint and its velocity limit, instead of running the forward
/// integration to the end of the path and denting it there, for every guide and scale
/// (8.5 s on a 3-point grid with a moving end that the fuzzer found).
#[test]
fn an_end_state_inside_the_limit_margin_is_named() {
    let (_, robot, path) = case("industrial6_short (quintic)");
    let n = robot.dof();
    let limits = PlanOptions::default().limits(&robot).unwrap();
    let mut dq = vec![0.0; n];
    path.eval(path.s_end(), None, Some(&mut dq), None, None);
    let (joint, sd_max) = (0..n)
        .map(|j| (j, limits.qd_max[j] / dq[j].abs()))
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .unwrap();
    let sdot_end = 0.99997 * sd_max;
    let (s0, s1) = (path.s_start(), path.s_end());
    let s = vec![s0, 0.5 * (s0 + s1), s1];
    let x = vec![0.0, 0.5 * sdot_end * sdot_end, sdot_end * sdot_end];
    let u = (0..2)
        .map(|i| 0.5 * (x[i + 1] - x[i]) / (s[i + 1] - s[i]))
        .collect();
    let baseline = tpj_core::topp::Profile { s, x, u };
    let options = tpj_core::jerk::JerkOptions {
        jerk_max: vec![JERK; n],
        dt: 1e-3,
        servo_period: 1e-3,
        sdot_start: 0.0,
        sdot_end,
        baseline_jerk_limited: false,
        tuning: tpj_core::jerk::Tuning::DEFAULT,
    };
    match tpj_core::jerk::refine(&robot, &path, &limits, &baseline, &options) {
        Err(Error::Infeasible {
            joint: j,
            limit,
            detail,
            ..
        }) => {
            assert_eq!(
                (j, limit),
                (Some(joint), Some(tpj_core::LimitKind::Velocity))
            );
            assert!(detail.contains("cannot take a step"), "{detail}");
        }
        other => panic!(
            "expected infeasible, got {:?}",
            other.map(|(t, _)| t.duration())
        ),
    }
}
