//! Torque-limited TOPP baseline: closed-form cases, reachability vs clarabel, limit checks,
//! infeasibility reports. Synthetic problems go through `PathConstraints::from_coefficients`.

use tpj_core::constraints::{Limits, PathCoefficients, PathConstraints};
use tpj_core::topp::{self, Profile};
use tpj_core::{Error, LimitKind};

const INF: f64 = f64::INFINITY;

/// Per-grid-point coefficients of a synthetic problem, `N x dof` row-major.
struct Synthetic {
    grid: Vec<f64>,
    dof: usize,
    dq: Vec<f64>,
    ddq: Vec<f64>,
    a: Vec<f64>,
    b: Vec<f64>,
    c: Vec<f64>,
}

impl Synthetic {
    fn try_constraints(&self, limits: &Limits) -> tpj_core::Result<PathConstraints> {
        PathConstraints::from_coefficients(
            &PathCoefficients {
                grid: &self.grid,
                dof: self.dof,
                dq: &self.dq,
                ddq: &self.ddq,
                a: &self.a,
                b: &self.b,
                c: &self.c,
            },
            limits,
        )
    }

    fn constraints(&self, limits: &Limits) -> PathConstraints {
        self.try_constraints(limits).unwrap()
    }
}

fn uniform(n: usize, length: f64) -> Vec<f64> {
    (0..n).map(|i| length * i as f64 / (n - 1) as f64).collect()
}

/// One joint q = s with unit inertia and torque u + beta x (beta = 0: double integrator).
fn integrator(n: usize, length: f64, beta: f64) -> Synthetic {
    Synthetic {
        grid: uniform(n, length),
        dof: 1,
        dq: vec![1.0; n],
        ddq: vec![0.0; n],
        a: vec![1.0; n],
        b: vec![beta; n],
        c: vec![0.0; n],
    }
}

fn limits1(tau: f64, qd: f64, qdd: f64) -> Limits {
    Limits {
        tau_min: vec![-tau],
        tau_max: vec![tau],
        qd_max: vec![qd],
        qdd_max: vec![qdd],
    }
}

/// A two-joint arm-like problem: q = (sin s, 0.5 cos 2s) on s in [0, 3], a constant
/// coupled inertia, a velocity-dependent term and gravity-like c.
fn two_joint(n: usize) -> Synthetic {
    let grid = uniform(n, 3.0);
    let m = [[2.0, 0.3], [0.3, 1.0]];
    let mut s = Synthetic {
        grid: grid.clone(),
        dof: 2,
        dq: vec![],
        ddq: vec![],
        a: vec![],
        b: vec![],
        c: vec![],
    };
    for &si in &grid {
        let q = [si.sin(), 0.5 * (2.0 * si).cos()];
        let dq = [si.cos(), -(2.0 * si).sin()];
        let ddq = [-si.sin(), -2.0 * (2.0 * si).cos()];
        for j in 0..2 {
            let a = m[j][0] * dq[0] + m[j][1] * dq[1];
            // A Coriolis-like term quadratic in q'.
            let b = m[j][0] * ddq[0] + m[j][1] * ddq[1] + 0.2 * dq[0] * dq[1];
            let c = if j == 0 {
                5.0 * q[0].cos()
            } else {
                2.0 * q[1].sin()
            };
            s.dq.push(dq[j]);
            s.ddq.push(ddq[j]);
            s.a.push(a);
            s.b.push(b);
            s.c.push(c);
        }
    }
    s
}

fn two_joint_limits() -> Limits {
    Limits {
        tau_min: vec![-12.0, -6.0],
        tau_max: vec![12.0, 6.0],
        qd_max: vec![2.0, 3.0],
        qdd_max: vec![INF, 20.0],
    }
}

/// Every row at both ends of every segment, the velocity bound and the dynamics, to
/// 1e-9 of the row's bound; returns the largest relative violation.
fn check_limits(pc: &PathConstraints, p: &Profile) -> f64 {
    let n = pc.num_points();
    assert_eq!(p.s, pc.grid());
    assert_eq!(p.x.len(), n);
    assert_eq!(p.u.len(), n - 1);
    let mut worst: f64 = 0.0;
    for i in 0..n - 1 {
        let d = p.s[i + 1] - p.s[i];
        let x_next = p.x[i] + 2.0 * d * p.u[i];
        assert!(
            (x_next - p.x[i + 1]).abs() <= 1e-9 * (1.0 + p.x[i + 1].abs()),
            "dynamics at segment {i}: {x_next} vs {}",
            p.x[i + 1]
        );
        for (end, pt) in [(p.x[i], i), (p.x[i + 1], i + 1)] {
            for (k, row) in pc.rows().iter().enumerate() {
                let [a, b, c] = pc.abc(pt, k);
                let v = a * p.u[i] + b * end + c;
                let scale = [row.lo, row.hi]
                    .iter()
                    .filter(|b| b.is_finite())
                    .fold(0.0_f64, |m, b| m.max(b.abs()));
                let viol = (v - row.hi).max(row.lo - v).max(0.0) / scale.max(1e-300);
                assert!(
                    viol <= 1e-9,
                    "segment {i} point {pt} row {k} ({row:?}): {v} outside, rel {viol:e}"
                );
                worst = worst.max(viol);
            }
        }
        // The midpoint forms, which bound each row between the two ends.
        for (k, row) in pc.rows().iter().enumerate() {
            for f in &pc.segment_forms(i, k)[2..] {
                let v = f.alpha * p.u[i] + f.beta * p.x[i] + f.gamma;
                let scale = [row.lo, row.hi]
                    .iter()
                    .filter(|b| b.is_finite())
                    .fold(0.0_f64, |m, b| m.max(b.abs()));
                let viol =
                    (v + f.spread - row.hi).max(row.lo - v + f.spread).max(0.0) / scale.max(1e-300);
                assert!(
                    viol <= 1e-9,
                    "segment {i} row {k} midpoint form: rel {viol:e}"
                );
            }
        }
    }
    for i in 0..n {
        assert!(p.x[i] >= 0.0, "x[{i}] = {}", p.x[i]);
        assert!(
            p.x[i] <= pc.x_max(i) * (1.0 + 1e-9),
            "x[{i}] = {} > x_max {}",
            p.x[i],
            pc.x_max(i)
        );
    }
    worst
}

/// x_i in K_i (to 1e-9 relative) for the controllable sets of the backward pass.
fn check_in_controllable(pc: &PathConstraints, p: &Profile, x_end: f64) {
    let (lo, hi) = topp::controllable_sets(pc, x_end).unwrap();
    for i in 0..p.x.len() {
        let tol = 1e-9 * (1.0 + hi[i].abs());
        assert!(
            p.x[i] >= lo[i] - tol && p.x[i] <= hi[i] + tol,
            "x[{i}] = {} outside K = [{}, {}]",
            p.x[i],
            lo[i],
            hi[i]
        );
    }
}

/// Compares the greedy profile with the clarabel optimum of the same discrete problem:
/// the clarabel profile lies in the controllable sets (it is feasible, so the backward
/// pass must not have cut it off); the greedy one is pointwise >= it up to the SOCP's
/// accuracy (1e-5 of the peak x) plus 0.5 Δ_max x_peak: where a row with b != 0 makes the
/// largest reachable x_{i+1} *decrease* with x_i (near the maximum-velocity curve), the
/// greedy choice is the pointwise maximum only to first order in Δ. The durations agree;
/// returns their relative gap.
fn compare_with_clarabel(pc: &PathConstraints, x_start: f64, x_end: f64) -> f64 {
    let ra = topp::reachability(pc, x_start, x_end).unwrap();
    let cv = topp::convex_min_time(pc, x_start, x_end).unwrap();
    let (lo, hi) = topp::controllable_sets(pc, x_end).unwrap();
    let x_scale = ra.x.iter().fold(0.0_f64, |m, v| m.max(*v));
    let d_max = pc
        .grid()
        .windows(2)
        .fold(0.0_f64, |m, w| m.max(w[1] - w[0]));
    let tol = 1e-5 * x_scale;
    for i in 0..ra.x.len() {
        assert!(
            cv.x[i] >= lo[i] - tol && cv.x[i] <= hi[i] + tol,
            "clarabel x[{i}] = {} outside K = [{}, {}]",
            cv.x[i],
            lo[i],
            hi[i]
        );
        assert!(
            ra.x[i] >= cv.x[i] - tol - 0.5 * d_max * x_scale,
            "x[{i}]: reachability {} < clarabel {}",
            ra.x[i],
            cv.x[i]
        );
    }
    let (tr, tc) = (ra.duration(), cv.duration());
    let gap = (tr - tc).abs() / tc;
    assert!(gap < 5e-3, "durations {tr} vs {tc}");
    gap
}

#[test]
fn double_integrator_converges_to_bang_bang() {
    let (length, acc) = (2.0_f64, 3.0);
    let exact = 2.0 * (length / acc).sqrt();
    let mut last = INF;
    for n in [10, 100, 1000] {
        let pc = integrator(n, length, 0.0).constraints(&limits1(acc, INF, INF));
        let p = topp::reachability(&pc, 0.0, 0.0).unwrap();
        check_limits(&pc, &p);
        let err = (p.duration() - exact).abs() / exact;
        assert!(
            err < last,
            "n = {n}: error {err} did not decrease from {last}"
        );
        last = err;
        // Bang-bang: full acceleration, then full deceleration (one switching segment).
        let switches = p.u.windows(2).filter(|w| w[0] > 0.0 && w[1] < 0.0).count();
        assert_eq!(switches, 1);
        assert!(p.u.iter().all(|u| u.abs() <= acc * (1.0 + 1e-12)));
        // topp::K_MARGIN (1e-12 in x) shows up as ~N * 1e-12 in u on the braking side.
        let full =
            p.u.iter()
                .filter(|u| (u.abs() - acc).abs() < 1e-6 * acc)
                .count();
        assert!(full >= n - 3, "n = {n}: only {full} saturated segments");
    }
    assert!(last < 1e-3, "error at N = 1000: {last}");
}

#[test]
fn odd_grid_double_integrator_is_exact() {
    // With the switch point on the grid, constant-u segments reproduce the optimum.
    let (length, acc) = (1.0_f64, 2.0);
    let pc = integrator(101, length, 0.0).constraints(&limits1(acc, INF, INF));
    let p = topp::reachability(&pc, 0.0, 0.0).unwrap();
    let exact = 2.0 * (length / acc).sqrt();
    assert!(
        // Exact up to topp::K_MARGIN.
        (p.duration() - exact).abs() < 1e-10 * exact,
        "{}",
        p.duration()
    );
}

#[test]
fn velocity_limit_gives_trapezoid() {
    let (length, acc, v) = (4.0, 2.0, 1.5);
    assert!(length >= v * v / acc);
    let exact = length / v + v / acc;
    let pc = integrator(1001, length, 0.0).constraints(&limits1(acc, v, INF));
    let p = topp::reachability(&pc, 0.0, 0.0).unwrap();
    check_limits(&pc, &p);
    let err = (p.duration() - exact).abs() / exact;
    assert!(err < 1e-3, "trapezoid {} vs {exact}", p.duration());
    let cruising =
        p.x.iter()
            .filter(|&&x| (x - v * v).abs() < 1e-9 * v * v)
            .count();
    assert!(cruising > 500, "cruise phase has {cruising} points");
    compare_with_clarabel(&pc, 0.0, 0.0);
}

#[test]
fn acceleration_limit_is_like_a_smaller_torque_limit() {
    let (length, acc) = (2.0_f64, 1.25);
    let exact = 2.0 * (length / acc).sqrt();
    let pc = integrator(1001, length, 0.0).constraints(&limits1(10.0, INF, acc));
    assert_eq!(pc.num_rows(), 2);
    let p = topp::reachability(&pc, 0.0, 0.0).unwrap();
    check_limits(&pc, &p);
    assert!((p.duration() - exact).abs() < 1e-3 * exact);
    compare_with_clarabel(&pc, 0.0, 0.0);
}

/// u + beta x in [-A, A], rest to rest over [0, L]: accelerate on u = A - beta x,
/// x = (A/beta)(1 - e^{-2 beta s}), decelerate on u = -A - beta x,
/// x = (A/beta)(e^{2 beta (L - s)} - 1); they meet at e^{-2 beta s*} = 2 / (1 + e^{2 beta L}),
/// and T = [acosh(e^{beta s*}) + atan(sqrt(e^{2 beta (L - s*)} - 1))] / sqrt(A beta).
fn constant_b_time(length: f64, acc: f64, beta: f64) -> f64 {
    let s_star = -(2.0 / (1.0 + (2.0 * beta * length).exp())).ln() / (2.0 * beta);
    let t_acc = (beta * s_star).exp().acosh();
    let t_dec = ((2.0 * beta * (length - s_star)).exp() - 1.0).sqrt().atan();
    (t_acc + t_dec) / (acc * beta).sqrt()
}

#[test]
fn constant_b_closed_form() {
    let (length, acc, beta) = (1.5, 2.0, 0.8);
    let exact = constant_b_time(length, acc, beta);
    let mut last = INF;
    for n in [50, 500, 5000] {
        let pc = integrator(n, length, beta).constraints(&limits1(acc, INF, INF));
        let p = topp::reachability(&pc, 0.0, 0.0).unwrap();
        check_limits(&pc, &p);
        let err = (p.duration() - exact).abs() / exact;
        assert!(err < last, "n = {n}: {err} vs {last}");
        last = err;
    }
    assert!(last < 1e-3, "constant b: error {last} at N = 5000");
    let pc = integrator(500, length, beta).constraints(&limits1(acc, INF, INF));
    compare_with_clarabel(&pc, 0.0, 0.0);
}

#[test]
fn nonzero_end_velocities() {
    let (length, acc) = (1.0, 1.0);
    let (x0, x1) = (0.5_f64, 0.25_f64);
    // Accelerate from x0, decelerate to x1: x0 + 2 A s* = x1 + 2 A (L - s*).
    let s_star = (x1 - x0 + 2.0 * acc * length) / (4.0 * acc);
    let peak = x0 + 2.0 * acc * s_star;
    let exact = (peak.sqrt() - x0.sqrt()) / acc + (peak.sqrt() - x1.sqrt()) / acc;
    let pc = integrator(2001, length, 0.0).constraints(&limits1(acc, INF, INF));
    let p = topp::reachability(&pc, x0, x1).unwrap();
    check_limits(&pc, &p);
    assert_eq!(p.x[0], x0);
    assert_eq!(*p.x.last().unwrap(), x1);
    assert!((p.duration() - exact).abs() < 1e-3 * exact);
    compare_with_clarabel(&pc, x0, x1);
}

#[test]
fn two_joint_limits_hold_and_match_clarabel() {
    for n in [50, 200, 1000] {
        let pc = two_joint(n).constraints(&two_joint_limits());
        let p = topp::reachability(&pc, 0.0, 0.0).unwrap();
        check_limits(&pc, &p);
        check_in_controllable(&pc, &p, 0.0);
        let gap = compare_with_clarabel(&pc, 0.0, 0.0);
        println!(
            "two-joint N = {n}: T = {:.6} s, gap to clarabel {gap:.2e}",
            p.duration()
        );
        assert!(gap < 1e-4, "gap {gap}");
        // Some torque limit is saturated somewhere (it is a torque-limited problem): at a
        // segment end or by one of the forms that bound the torque inside a segment.
        let saturated = (0..n - 1).any(|i| {
            (0..2).any(|j| {
                pc.segment_forms(i, j).iter().any(|f| {
                    let tau = f.alpha * p.u[i] + f.beta * p.x[i] + f.gamma;
                    (tau.abs() - [12.0, 6.0][j]).abs() < 1e-6
                })
            })
        });
        assert!(saturated);
    }
}

#[test]
fn duration_handles_rest_and_stall() {
    let p = Profile {
        s: vec![0.0, 1.0, 2.0],
        x: vec![0.0, 4.0, 0.0],
        u: vec![2.0, -2.0],
    };
    assert!((p.duration() - 2.0).abs() < 1e-15);
    let stalled = Profile {
        s: vec![0.0, 1.0],
        x: vec![0.0, 0.0],
        u: vec![0.0],
    };
    assert_eq!(stalled.duration(), INF);
}

#[test]
fn gravity_beyond_torque_limit_names_point_and_joint() {
    let n = 50;
    let mut syn = two_joint(n);
    let bad = 20..=30;
    for i in bad.clone() {
        syn.a[2 * i + 1] = 1e-6;
        syn.b[2 * i + 1] = 0.0;
        syn.c[2 * i + 1] = 7.5; // tau_max[1] = 6
    }
    let pc = syn.constraints(&two_joint_limits());
    match topp::reachability(&pc, 0.0, 0.0) {
        Err(Error::Infeasible {
            grid_point,
            s,
            joint,
            limit,
            detail,
        }) => {
            assert_eq!(grid_point, *bad.end(), "{detail}");
            assert_eq!(s, pc.grid()[grid_point]);
            assert_eq!(joint, Some(1), "{detail}");
            assert_eq!(limit, Some(LimitKind::Torque));
            assert!(detail.contains("gravity"), "{detail}");
            assert!(detail.contains("7.5"), "{detail}");
        }
        other => panic!("expected infeasible, got {other:?}"),
    }
    match topp::convex_min_time(&pc, 0.0, 0.0) {
        Err(Error::Infeasible { .. }) => {}
        other => panic!("expected infeasible, got {other:?}"),
    }
}

#[test]
fn gravity_at_rest_at_path_end() {
    // A joint that does not move at the last point (q' = q'' = 0) but whose static torque
    // exceeds the limit there: K_{N-1} is empty.
    let n = 20;
    let mut syn = integrator(n, 1.0, 0.0);
    syn.a[n - 1] = 0.0;
    syn.c[n - 1] = 12.0;
    let pc = syn.constraints(&limits1(10.0, INF, INF));
    match topp::reachability(&pc, 0.0, 0.0) {
        Err(Error::Infeasible {
            grid_point,
            joint,
            limit,
            detail,
            ..
        }) => {
            assert_eq!(grid_point, n - 1);
            assert_eq!(joint, Some(0));
            assert_eq!(limit, Some(LimitKind::Torque));
            assert!(detail.contains("at rest"), "{detail}");
            let msg = Error::Infeasible {
                grid_point,
                s: 1.0,
                joint,
                limit,
                detail,
            }
            .to_string();
            assert!(msg.contains("joint 0 torque"), "{msg}");
        }
        other => panic!("expected infeasible, got {other:?}"),
    }
}

#[test]
fn sdot_start_too_large() {
    // Without a velocity limit: x_start = 3 cannot be stopped within L = 1 at A = 1 (max 2).
    let pc = integrator(101, 1.0, 0.0).constraints(&limits1(1.0, INF, INF));
    let (_, hi) = topp::controllable_sets(&pc, 0.0).unwrap();
    assert!((hi[0] - 2.0).abs() < 1e-9, "K_0 hi = {}", hi[0]);
    match topp::reachability(&pc, 3.0, 0.0) {
        Err(Error::Infeasible {
            grid_point,
            joint,
            limit,
            detail,
            ..
        }) => {
            assert_eq!(grid_point, 0);
            assert!(detail.contains("sdot_start"), "{detail}");
            assert!(detail.contains("too large"), "{detail}");
            assert_eq!(
                (joint, limit),
                (Some(0), Some(LimitKind::Torque)),
                "{detail}"
            );
        }
        other => panic!("expected infeasible, got {other:?}"),
    }
    assert!(topp::reachability(&pc, 1.99, 0.0).is_ok());
    // Above the velocity limit at s_0.
    let pc = integrator(101, 1.0, 0.0).constraints(&limits1(1.0, 1.0, INF));
    match topp::reachability(&pc, 1.21, 0.0) {
        Err(Error::Infeasible {
            grid_point: 0,
            joint: Some(0),
            limit: Some(LimitKind::Velocity),
            ..
        }) => {}
        other => panic!("expected velocity infeasibility, got {other:?}"),
    }
}

#[test]
fn sdot_end_above_velocity_limit() {
    let n = 11;
    let pc = integrator(n, 1.0, 0.0).constraints(&limits1(1.0, 1.0, INF));
    match topp::reachability(&pc, 0.0, 4.0) {
        Err(Error::Infeasible {
            grid_point,
            limit: Some(LimitKind::Velocity),
            ..
        }) => assert_eq!(grid_point, n - 1),
        other => panic!("expected velocity infeasibility, got {other:?}"),
    }
}

#[test]
fn invalid_inputs_are_rejected() {
    let syn = integrator(1, 1.0, 0.0);
    let r = syn.try_constraints(&limits1(1.0, INF, INF));
    assert!(matches!(r, Err(Error::InvalidArgument { .. })), "{r:?}");
    let syn = integrator(5, 1.0, 0.0);
    let r = syn.try_constraints(&two_joint_limits());
    assert!(matches!(r, Err(Error::InvalidArgument { .. })), "{r:?}");
    let pc = syn.constraints(&limits1(1.0, INF, INF));
    assert!(matches!(
        topp::reachability(&pc, -1.0, 0.0),
        Err(Error::InvalidArgument { .. })
    ));
    assert!(matches!(
        topp::reachability(&pc, 0.0, f64::NAN),
        Err(Error::InvalidArgument { .. })
    ));
}

#[test]
fn constraint_layout_and_velocity_bound() {
    let pc = two_joint(30).constraints(&two_joint_limits());
    // Two torque rows, one acceleration row (joint 1 only has a finite qdd limit), then
    // one squared-velocity row per joint.
    assert_eq!(pc.num_rows(), 5);
    assert_eq!(pc.rows()[2].joint, 1);
    assert_eq!(pc.rows()[2].kind, LimitKind::Acceleration);
    assert_eq!(pc.rows()[2].hi, 20.0);
    for (k, (joint, limit)) in [(3, (0, 2.0)), (4, (1, 3.0))] {
        assert_eq!(pc.rows()[k].joint, joint);
        assert_eq!(pc.rows()[k].kind, LimitKind::Velocity);
        assert_eq!(pc.rows()[k].hi, limit * limit);
    }
    let i = 7;
    let s = pc.grid()[i];
    let dq = [s.cos(), -(2.0 * s).sin()];
    let expect = (2.0 / dq[0].abs()).powi(2).min((3.0 / dq[1].abs()).powi(2));
    assert!((pc.x_max(i) - expect).abs() < 1e-12 * expect);
    let joint = if (2.0 / dq[0].abs()) < (3.0 / dq[1].abs()) {
        0
    } else {
        1
    };
    assert_eq!(pc.x_max_joint(i), Some(joint));
    assert_eq!(pc.abc(i, 2)[0], dq[1]);
    assert_eq!(pc.abc(i, 4)[..2], [0.0, dq[1] * dq[1]]);
}
