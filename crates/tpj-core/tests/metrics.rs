//! Trajectory statistics (`tpj_core::metrics::Stats`, Table III of the paper) on the 6-axis
//! industrial arm: the RMS torque rate and the ISTR against an independent computation
//! from `Trajectory::torque` samples, their relation, their behavior as dt shrinks (they
//! converge where the torque is continuous and grow as 1/dt where it jumps), the time
//! scaling law of rigid-body dynamics, and the peaks.
//!
//! Two trajectories along `robots/paths/industrial6_short.csv`: the torque-limited
//! time-optimal plan (`tpj_core::plan`, bang-bang: the path acceleration, hence the torque,
//! jumps at every grid point) and a rest-to-rest motion with piecewise-constant path jerk
//! +J, -J, +J (continuous path acceleration, hence continuous torque and bounded torque
//! rate), built directly from its knots.

use std::path::Path as FsPath;
use std::sync::Arc;

use tpj_core::constraints::Limits;
use tpj_core::metrics::{Peaks, Stats};
use tpj_core::trajectory::Knot;
use tpj_core::{Path, PlanOptions, Robot, Trajectory};

fn root() -> &'static FsPath {
    FsPath::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../.."))
}

fn load_robot() -> Robot {
    Robot::from_urdf_file(&root().join("robots/industrial6.urdf"), None, None).unwrap()
}

fn path() -> Arc<Path> {
    let w = tpj_core::io::read_waypoints_csv(&root().join("robots/paths/industrial6_short.csv"))
        .unwrap();
    Arc::new(Path::from_waypoints(&w.values, w.n, w.dof).unwrap())
}

fn limits(robot: &Robot) -> Limits {
    PlanOptions::default().limits(robot).unwrap()
}

/// The torque-limited time-optimal plan (N = 500, URDF limits).
fn planned(robot: &Arc<Robot>, path: &Arc<Path>) -> Trajectory {
    tpj_core::plan(robot, path, &PlanOptions::default()).unwrap()
}

/// Rest to rest along the whole path in `duration` s with path jerk +J on [0, T/4], -J on
/// [T/4, 3T/4], +J on [3T/4, T]: sddot rises to J T/4, falls to -J T/4 and returns to 0,
/// and the path length L = 2 J (T/4)^3 fixes J.
fn smooth(robot: &Arc<Robot>, path: &Arc<Path>, duration: f64) -> Trajectory {
    let (s0, l) = (path.s_start(), path.s_end() - path.s_start());
    let q = duration / 4.0;
    let j = l / (2.0 * q.powi(3));
    let knot = |t, s, sd, sdd, sddd| Knot {
        t,
        s,
        sd,
        sdd,
        sddd,
    };
    let knots = vec![
        knot(0.0, s0, 0.0, 0.0, j),
        knot(q, s0 + j * q.powi(3) / 6.0, j * q * q / 2.0, j * q, -j),
        knot(
            3.0 * q,
            s0 + l - j * q.powi(3) / 6.0,
            j * q * q / 2.0,
            -j * q,
            j,
        ),
        knot(duration, s0 + l, 0.0, 0.0, 0.0),
    ];
    Trajectory::from_segments(robot.clone(), path.clone(), knots).unwrap()
}

/// The servo cycles 0, dt, 2 dt, ... up to the first at or after T, computed here without
/// `servo_times`.
fn times(duration: f64, dt: f64) -> Vec<f64> {
    let mut t: Vec<f64> = (0..)
        .map(|k| k as f64 * dt)
        .take_while(|&t| t < duration * (1.0 - 1e-12))
        .collect();
    let next = t.len() as f64 * dt;
    t.push(if next - duration <= 1e-12 * duration {
        duration
    } else {
        next
    });
    t
}

/// Per joint (RMS torque rate, ISTR, largest squared rate) from `Trajectory::torque`.
fn reference_rates(tr: &Trajectory, dt: f64) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let n = tr.dof();
    let t = times(tr.duration(), dt);
    let tau: Vec<Vec<f64>> = t
        .iter()
        .map(|&t| {
            let mut v = vec![0.0; n];
            tr.torque(t, &mut v);
            v
        })
        .collect();
    let (mut sum, mut istr, mut worst) = (vec![0.0; n], vec![0.0; n], vec![0.0f64; n]);
    for k in 0..t.len() - 1 {
        let h = t[k + 1] - t[k];
        for j in 0..n {
            let rate = (tau[k + 1][j] - tau[k][j]) / h;
            sum[j] += rate * rate;
            istr[j] += rate * rate * h;
            worst[j] = worst[j].max(rate * rate);
        }
    }
    let m = (t.len() - 1) as f64;
    (sum.iter().map(|s| (s / m).sqrt()).collect(), istr, worst)
}

fn assert_rel(what: &str, got: f64, want: f64, tol: f64) {
    assert!(
        (got - want).abs() <= tol * want.abs().max(1e-300),
        "{what}: got {got}, want {want} (relative tolerance {tol})"
    );
}

#[test]
fn rms_torque_rate_and_istr_are_the_sampled_finite_differences_of_the_torque() {
    let robot = Arc::new(load_robot());
    let path = path();
    let dt = 1e-3;
    for tr in [planned(&robot, &path), smooth(&robot, &path, 0.7003)] {
        let stats = Stats::measure(&tr, &limits(&robot), None, dt).unwrap();
        let (rms, istr, _) = reference_rates(&tr, dt);
        assert_eq!(stats.peaks.samples, times(tr.duration(), dt).len());
        for j in 0..tr.dof() {
            assert_rel(&format!("ISTR joint {j}"), stats.istr[j], istr[j], 1e-12);
            assert_rel(
                &format!("RMS joint {j}"),
                stats.rms_torque_rate[j],
                rms[j],
                1e-12,
            );
        }
        assert_eq!(stats.duration, tr.duration());
        assert_eq!(stats.planning_time, tr.timing().total);
    }
    // A planned trajectory records how long planning took; the time-optimal plan moves
    // the shoulder, so its torque rate is far from zero (N·m/s, Table III scale).
    let tr = planned(&robot, &path);
    let stats = Stats::measure(&tr, &limits(&robot), None, dt).unwrap();
    assert!(stats.planning_time > 0.0 && stats.planning_time < 10.0);
    assert!(
        stats.rms_torque_rate[0] > 100.0,
        "{:?}",
        stats.rms_torque_rate
    );
}

#[test]
fn rms_squared_times_duration_is_the_istr_for_uniform_intervals() {
    let robot = Arc::new(load_robot());
    let path = path();
    let lim = limits(&robot);
    // T a multiple of dt: every interval is dt, and RMS^2 T = (1/M) sum r^2 * M dt = ISTR.
    let tr = smooth(&robot, &path, 1.0);
    let s = Stats::measure(&tr, &lim, None, 1e-3).unwrap();
    assert_eq!(s.peaks.samples, 1001);
    for j in 0..tr.dof() {
        let r = s.rms_torque_rate[j];
        assert_rel(&format!("joint {j}"), r * r * s.duration, s.istr[j], 1e-9);
    }
    // The plan's T is not a multiple of dt: the cycles still are, M dt exceeds T by less
    // than dt, and RMS^2 T differs from the ISTR by less than dt / T of it (the bound
    // below keeps a one-interval margin as well).
    let tr = planned(&robot, &path);
    let dt = 1e-3;
    let s = Stats::measure(&tr, &lim, None, dt).unwrap();
    let (_, _, worst) = reference_rates(&tr, dt);
    for (j, worst) in worst.iter().enumerate() {
        let r = s.rms_torque_rate[j];
        let gap = (r * r * s.duration - s.istr[j]).abs();
        let bound = s.istr[j] * dt / s.duration + worst * dt;
        assert!(
            gap <= bound,
            "joint {j}: |RMS^2 T - ISTR| = {gap} > {bound}"
        );
        assert!(
            gap > 0.0,
            "joint {j}: non-uniform intervals yet RMS^2 T == ISTR"
        );
    }
}

#[test]
fn continuous_torque_gives_a_torque_rate_that_converges_as_dt_halves() {
    let robot = Arc::new(load_robot());
    let path = path();
    let lim = limits(&robot);
    let tr = smooth(&robot, &path, 1.0);
    let coarse = Stats::measure(&tr, &lim, None, 1e-3).unwrap();
    let fine = Stats::measure(&tr, &lim, None, 5e-4).unwrap();
    // The torque is C^0 with a piecewise-continuous rate: the finite differences converge
    // at first order in dt; measured 1e-5 relative between 1 ms and 0.5 ms.
    for j in 0..tr.dof() {
        assert_rel(
            &format!("RMS joint {j}"),
            fine.rms_torque_rate[j],
            coarse.rms_torque_rate[j],
            1e-3,
        );
        assert_rel(
            &format!("ISTR joint {j}"),
            fine.istr[j],
            coarse.istr[j],
            2e-3,
        );
    }
}

#[test]
fn torque_jumps_of_the_bang_bang_plan_make_the_istr_grow_as_one_over_dt() {
    let robot = Arc::new(load_robot());
    let path = path();
    let lim = limits(&robot);
    let tr = planned(&robot, &path);
    // Grid segments last about T / N = 0.8 ms; well below that every torque jump at a grid
    // point lands in one interval and contributes jump^2 / dt to the ISTR, which then
    // doubles when dt halves; the RMS, sqrt(ISTR / (M dt)), grows by sqrt(2).
    let a = Stats::measure(&tr, &lim, None, 1e-4).unwrap();
    let b = Stats::measure(&tr, &lim, None, 5e-5).unwrap();
    for j in 0..tr.dof() {
        let ratio = b.istr[j] / a.istr[j];
        assert!(
            (1.8..=2.2).contains(&ratio),
            "joint {j}: ISTR(dt/2) / ISTR(dt) = {ratio}"
        );
        let ratio = b.rms_torque_rate[j] / a.rms_torque_rate[j];
        assert!(
            (1.34..=1.48).contains(&ratio),
            "joint {j}: RMS(dt/2) / RMS(dt) = {ratio}"
        );
    }
    // And the torque-continuous motion has a torque rate orders of magnitude lower at
    // the servo rate on the joint that moves most, though both move the same path.
    let s = Stats::measure(&smooth(&robot, &path, 1.0), &lim, None, 1e-3).unwrap();
    let p = Stats::measure(&tr, &lim, None, 1e-3).unwrap();
    assert!(p.rms_torque_rate[0] > 20.0 * s.rms_torque_rate[0]);
}

#[test]
fn the_statistics_follow_the_time_scaling_of_rigid_body_dynamics() {
    // Without gravity (and the arm has no friction), tau = M(q) qdd + C(q, qd) qd: run the
    // same path twice as slowly and tau scales by 1/4, the torque rate by 1/8, the ISTR
    // (integral over twice the time) by 1/32, the jerk by 1/8; sampled at twice the dt,
    // the samples are the same path points.
    let mut robot = load_robot();
    robot.set_gravity([0.0, 0.0, 0.0]);
    let robot = Arc::new(robot);
    let path = path();
    let lim = limits(&robot);
    let jerk_max = vec![500.0; robot.dof()];
    let fast = Stats::measure(&smooth(&robot, &path, 0.8), &lim, Some(&jerk_max), 1e-3).unwrap();
    let slow = Stats::measure(&smooth(&robot, &path, 1.6), &lim, Some(&jerk_max), 2e-3).unwrap();
    assert_eq!(fast.peaks.samples, slow.peaks.samples);
    let (jf, js) = (
        fast.jerk_fraction.as_ref().unwrap(),
        slow.jerk_fraction.as_ref().unwrap(),
    );
    for j in 0..robot.dof() {
        let tol = 1e-7;
        let name = |what| format!("{what} joint {j}");
        assert_rel(&name("ISTR"), slow.istr[j], fast.istr[j] / 32.0, tol);
        assert_rel(
            &name("RMS"),
            slow.rms_torque_rate[j],
            fast.rms_torque_rate[j] / 8.0,
            tol,
        );
        assert_rel(
            &name("|tau|"),
            slow.peaks.tau_abs[j],
            fast.peaks.tau_abs[j] / 4.0,
            tol,
        );
        assert_rel(&name("jerk"), slow.jerk_abs[j], fast.jerk_abs[j] / 8.0, tol);
        assert_rel(&name("jerk fraction"), js[j], jf[j] / 8.0, tol);
        assert_rel(
            &name("servo jerk"),
            slow.peaks.jerk_abs[j],
            fast.peaks.jerk_abs[j] / 8.0,
            tol,
        );
    }
}

#[test]
fn peaks_torque_fraction_and_jerks() {
    let robot = Arc::new(load_robot());
    let path = path();
    let lim = limits(&robot);
    let dt = 1e-3;
    let tr = planned(&robot, &path);
    let jerk_max = [250.0, 250.0, 250.0, 500.0, 500.0, 500.0];
    let s = Stats::measure(&tr, &lim, Some(&jerk_max), dt).unwrap();
    // The same samples as `Peaks`: one measurement, not two that could drift apart.
    assert_eq!(s.peaks, Peaks::measure(&tr, &lim, dt));
    // Time-optimal: some joint rides its torque limit, and none exceeds it (the planner's
    // between-grid-point bound, README: within 3e-6).
    let worst = s.peaks.tau_fraction.iter().cloned().fold(0.0, f64::max);
    assert!(
        worst > 0.999 && worst <= 1.0 + 1e-4,
        "{:?}",
        s.peaks.tau_fraction
    );
    // Analytic jerk: the largest |qddd(t_k)| of `Trajectory::sample`, and its fraction.
    let n = tr.dof();
    let mut qddd = vec![0.0; n];
    let mut peak = vec![0.0f64; n];
    for t in times(tr.duration(), dt) {
        tr.sample(t, None, None, None, Some(&mut qddd));
        for j in 0..n {
            peak[j] = peak[j].max(qddd[j].abs());
        }
    }
    assert_eq!(s.jerk_abs, peak);
    let fraction = s.jerk_fraction.as_ref().unwrap();
    for j in 0..n {
        assert_eq!(fraction[j], peak[j] / jerk_max[j]);
        // The bang-bang plan steps its acceleration at every grid point: the servo-rate
        // jerk (steps / dt) dwarfs the analytic jerk between the steps (measured > 100x).
        assert!(
            s.peaks.jerk_abs[j] > 20.0 * s.jerk_abs[j],
            "joint {j}: servo-rate jerk {} vs analytic {}",
            s.peaks.jerk_abs[j],
            s.jerk_abs[j]
        );
    }
    // Continuous acceleration: the servo-rate jerk is a mean of the analytic jerk over one
    // interval, so the two peaks agree up to the variation of qddd within dt.
    let sm = Stats::measure(&smooth(&robot, &path, 1.0), &lim, None, dt).unwrap();
    assert!(sm.jerk_fraction.is_none());
    for j in 0..n {
        assert_rel(
            &format!("smooth jerk joint {j}"),
            sm.peaks.jerk_abs[j],
            sm.jerk_abs[j],
            1e-3,
        );
    }
}

#[test]
fn bad_arguments_are_rejected_by_name() {
    let robot = Arc::new(load_robot());
    let path = path();
    let lim = limits(&robot);
    let tr = planned(&robot, &path);
    let message = |jerk: Option<&[f64]>, dt: f64| {
        Stats::measure(&tr, &lim, jerk, dt).unwrap_err().to_string()
    };
    for dt in [0.0, -1e-3, 5e-7, 1.5, f64::NAN, f64::INFINITY] {
        let m = message(None, dt);
        assert!(m.contains("`dt`"), "{m}");
    }
    assert!(message(Some(&[1.0; 5]), 1e-3).contains("jerk_max"));
    let m = message(Some(&[1.0, 0.0, 1.0, 1.0, 1.0, 1.0]), 1e-3);
    assert!(m.contains("jerk_max[1]"), "{m}");
    let mut short = lim.clone();
    short.tau_max.pop();
    let m = Stats::measure(&tr, &short, None, 1e-3)
        .unwrap_err()
        .to_string();
    assert!(m.contains("tau_max"), "{m}");

    let swings = |jerk: &[f64], dt: f64| {
        tpj_core::metrics::jerk_swings(&tr, jerk, dt)
            .unwrap_err()
            .to_string()
    };
    for dt in [0.0, -1e-3, f64::NAN] {
        let m = swings(&[250.0; 6], dt);
        assert!(m.contains("`dt`"), "{m}");
    }
    assert!(swings(&[250.0; 5], 1e-3).contains("jerk_max"));
    let m = swings(&[250.0, 250.0, -1.0, 250.0, 250.0, 250.0], 1e-3);
    assert!(m.contains("jerk_max[2]"), "{m}");
    assert!(tpj_core::metrics::jerk_swings(&tr, &[250.0; 6], 1e-3).is_ok());
}
