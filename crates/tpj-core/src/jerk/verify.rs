//! Verification of an assembled trajectory against the limits it was planned for, as the
//! drives will see it: joint torque by RNEA (not the linearized coefficients), joint
//! velocity, acceleration and analytic jerk, at every servo sample and at both sides of
//! every path breakpoint crossed (where a spline's q''' jumps); velocity, acceleration
//! and jerk also at both sides of every knot of the time law, where the path jerk
//! switches. Torque is continuous in time and nothing distinguishes a knot for it (the
//! integration has checked it there, with the exact dynamics of each step end), so the
//! knots skip the RNEA, which would otherwise be most of the cost of verifying.
//!
//! Between two servo samples the analytic jerk can peak above both; what a drive that is
//! commanded every period sees of it is the servo-rate jerk (qdd(t_k+1) - qdd(t_k)) / dt,
//! the mean of the analytic jerk over the period, which is checked too (at the middle of
//! the period).

use crate::constraints::Limits;
use crate::metrics::servo_times;
use crate::path::BREAK_NUDGE;
use crate::robot::MAX_DOF;
use crate::trajectory::{PathState, joint_state};
use crate::{LimitKind, Trajectory};

/// Relative tolerance of the verification (tighter than the 1e-6 that callers are
/// promised; the planner keeps margins well inside it).
pub const VERIFY_TOLERANCE: f64 = 1e-7;

/// A limit exceeded at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Violation {
    pub t: f64,
    pub s: f64,
    pub sd: f64,
    pub joint: usize,
    pub kind: LimitKind,
    /// |value| / limit (> 1 + [`VERIFY_TOLERANCE`]).
    pub ratio: f64,
}

/// Every instant (see the module docs) where `trajectory` exceeds `limits` or `jerk_max`
/// (the worst joint and limit at each), in time order.
pub fn violations(
    trajectory: &Trajectory,
    limits: &Limits,
    jerk_max: &[f64],
    servo_period: f64,
) -> Vec<Violation> {
    let law = trajectory.time_law();
    let knots = law.knots();
    let path = trajectory.path();
    let mut found = Vec::new();
    let n = trajectory.dof();
    let mut qdd = [0.0; MAX_DOF];
    let mut check =
        |t: f64, state: PathState, before: Option<f64>, torque: bool, qdd: &mut [f64]| {
            if let Some(v) =
                check_state(trajectory, limits, jerk_max, t, &state, before, torque, qdd)
            {
                found.push(v);
            }
        };
    let mut previous: Option<(f64, [f64; MAX_DOF])> = None;
    let mut servo_rate = Vec::new();
    for t in servo_times(trajectory.duration(), servo_period) {
        let state = law.state(t).0;
        check(t, state, None, true, &mut qdd);
        if let Some((t0, qdd0)) = previous
            && t > t0
        {
            let h = t - t0;
            let worst = (0..n)
                .map(|j| ((qdd[j] - qdd0[j]).abs() / h / jerk_max[j], j))
                .fold((0.0, 0), |a, b| if b.0 > a.0 { b } else { a });
            if worst.0 > 1.0 + VERIFY_TOLERANCE {
                let mid = 0.5 * (t0 + t);
                let at = law.state(mid).0;
                servo_rate.push(Violation {
                    t: mid,
                    s: at.s,
                    sd: at.sd,
                    joint: worst.1,
                    kind: LimitKind::Jerk,
                    ratio: worst.0,
                });
            }
        }
        previous = Some((t, qdd));
    }
    let breaks = path.breaks();
    let near = BREAK_NUDGE * (path.s_end() - path.s_start());
    // The breakpoint within `near` of s, if any: a step cut at a breakpoint ends on it
    // only to the rounding of its s.
    let break_at = |s: f64| {
        let i = breaks.partition_point(|&b| b < s - near);
        breaks.get(i).copied().filter(|&b| b <= s + near)
    };
    for (k, kn) in knots.iter().enumerate() {
        let on_break = break_at(kn.s);
        // On a breakpoint each segment is evaluated on the path piece it runs on: the one
        // that starts at the knot on the piece after, the one that ends there on the
        // piece before (rounding may put the knot a hair on either side, where the other
        // segment's path jerk would meet the wrong piece's q''').
        let state = PathState {
            s: on_break.map_or(kn.s, |b| (b + near).min(path.s_end())),
            sd: kn.sd,
            sdd: kn.sdd,
            sddd: kn.sddd,
        };
        // The end of the segment before differs from the knot only in its path jerk,
        // unless the knot sits on a breakpoint: then it is taken just short of the knot.
        let before = (k > 0 && on_break.is_none() && kn.sd > 0.0).then(|| knots[k - 1].sddd);
        let torque = on_break.is_some();
        if k + 1 < knots.len() {
            check(kn.t, state, before, torque, &mut qdd);
        } else if let Some(sddd) = before {
            check(kn.t, PathState { sddd, ..state }, None, false, &mut qdd);
        }
        if k > 0 && before.is_none() {
            let t = kn.t - 1e-9 * (kn.t - knots[k - 1].t);
            let mut end = law.state(t).0;
            if let Some(b) = on_break {
                end.s = end.s.min(b - near).max(path.s_start());
            }
            check(t, end, None, torque, &mut qdd);
        }
    }
    for &b in &breaks[1..breaks.len() - 1] {
        let k = knots.partition_point(|kn| kn.s <= b);
        if k == 0 || k >= knots.len() {
            continue;
        }
        // A knot on the breakpoint has had both sides checked above.
        if [k - 1, k].iter().any(|&i| (knots[i].s - b).abs() <= near) {
            continue;
        }
        let (mut lo, mut hi) = (knots[k - 1].t, knots[k].t);
        for _ in 0..60 {
            let mid = 0.5 * (lo + hi);
            if law.state(mid).0.s < b {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        // Just before and just after the crossing: each side on its own piece and its
        // own segment of the time law.
        check(lo, law.state(lo).0, None, true, &mut qdd);
        check(hi, law.state(hi).0, None, true, &mut qdd);
    }
    found.extend(servo_rate);
    found.sort_by(|a, b| a.t.total_cmp(&b.t));
    found
}

/// The worst limit exceeded at one path state, if any (torque only when `torque`); with
/// `before`, the joint jerk also for that path jerk (the segment that ends at a knot).
/// The joint accelerations there are left in `qdd`.
#[allow(clippy::too_many_arguments)]
fn check_state(
    trajectory: &Trajectory,
    limits: &Limits,
    jerk_max: &[f64],
    t: f64,
    state: &PathState,
    before: Option<f64>,
    torque: bool,
    qdd: &mut [f64],
) -> Option<Violation> {
    let n = trajectory.dof();
    let path = trajectory.path();
    let (mut q, mut qd, mut qddd, mut tau) = (
        [0.0; MAX_DOF],
        [0.0; MAX_DOF],
        [0.0; MAX_DOF],
        [0.0; MAX_DOF],
    );
    // Without the torque, q is not needed.
    joint_state(
        path,
        state,
        torque.then_some(&mut q[..n]),
        Some(&mut qd[..n]),
        Some(&mut qdd[..n]),
        Some(&mut qddd[..n]),
    );
    if torque {
        trajectory
            .robot()
            .inverse_dynamics(&q[..n], &qd[..n], &qdd[..n], &mut tau[..n]);
    }
    if let Some(sddd) = before {
        // qddd is affine in the path jerk, with slope q' = qd / sd.
        for j in 0..n {
            let other = qddd[j] + qd[j] / state.sd * (sddd - state.sddd);
            if other.abs() > qddd[j].abs() {
                qddd[j] = other;
            }
        }
    }
    let mut worst: Option<Violation> = None;
    for j in 0..n {
        let tau_limit = if tau[j] >= 0.0 {
            limits.tau_max[j]
        } else {
            -limits.tau_min[j]
        };
        for (value, limit, kind) in [
            (tau[j].abs(), tau_limit, LimitKind::Torque),
            (qd[j].abs(), limits.qd_max[j], LimitKind::Velocity),
            (qdd[j].abs(), limits.qdd_max[j], LimitKind::Acceleration),
            (qddd[j].abs(), jerk_max[j], LimitKind::Jerk),
        ] {
            // Nearly every value is inside its limit, where the ratio is at most 1: it is
            // only taken beyond.
            if value <= limit {
                continue;
            }
            let ratio = value / limit;
            if ratio > 1.0 + VERIFY_TOLERANCE && worst.is_none_or(|w| ratio > w.ratio) {
                worst = Some(Violation {
                    t,
                    s: state.s,
                    sd: state.sd,
                    joint: j,
                    kind,
                    ratio,
                });
            }
        }
    }
    worst
}

#[cfg(test)]
mod tests {
    use std::sync::Arc;

    use super::violations;
    use crate::constraints::Limits;
    use crate::trajectory::Knot;
    use crate::{LimitKind, Path, Robot, Trajectory};

    /// A 6-joint path whose joint 0 runs at q' = 0.3 on [0, 1] (q''' = 0) and bends on
    /// [1, 2] (q''' = 3), the other joints still; at constant sdot = 1 across s = 1, then
    /// path jerk `sddd` from a knot `offset` off the breakpoint (as rounding leaves a step
    /// cut there). Joint 0's jerk is 0 before it and 3 + 0.3 sddd after.
    fn across_the_breakpoint(sddd: f64, offset: f64) -> Trajectory {
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots");
        let robot = Robot::from_urdf_file(&root.join("industrial6.urdf"), None, None).unwrap();
        let (dof, pieces, degree) = (6, 2, 3);
        // coeffs[(m * K + k) * dof + j], highest power first.
        let mut coeffs = vec![0.0; (degree + 1) * pieces * dof];
        let mut set = |m: usize, k: usize, v: f64| coeffs[(m * pieces + k) * dof] = v;
        set(2, 0, 0.3); // piece 0: 0.3 s
        set(0, 1, 0.5); // piece 1: 0.3 + 0.3 t + 0.5 t^3
        set(2, 1, 0.3);
        set(3, 1, 0.3);
        let path = Path::from_ppoly(&[0.0, 1.0, 2.0], &coeffs, degree, dof).unwrap();
        let b = 1.0 + offset;
        let start = Knot {
            t: 0.0,
            s: 0.0,
            sd: 1.0,
            sdd: 0.0,
            sddd: 0.0,
        };
        let on = Knot {
            t: b,
            s: b,
            sd: 1.0,
            sdd: 0.0,
            sddd,
        };
        let h = 0.01;
        let end = Knot {
            t: b + h,
            s: b + h + sddd * h * h * h / 6.0,
            sd: 1.0 + 0.5 * sddd * h * h,
            sdd: sddd * h,
            sddd: 0.0,
        };
        Trajectory::from_segments(Arc::new(robot), Arc::new(path), vec![start, on, end]).unwrap()
    }

    /// The ratios of the jerk limit (10 on every joint) reported within 1 ms of s = 1.
    fn jerk_violations(trajectory: &Trajectory) -> Vec<f64> {
        let limits = Limits {
            tau_min: vec![-1e6; 6],
            tau_max: vec![1e6; 6],
            qd_max: vec![1e6; 6],
            qdd_max: vec![f64::INFINITY; 6],
        };
        // The synthetic trajectory stops short with sdot > 0 (its last state reads
        // sddot = 0 there): only what is reported about the knot on the breakpoint.
        violations(trajectory, &limits, &[10.0; 6], 1e-3)
            .iter()
            .filter(|v| v.kind == LimitKind::Jerk && (v.t - 1.0).abs() < 1e-3)
            .map(|v| v.ratio)
            .collect()
    }

    /// With sddd = -40 the jerk is 0 before s = 1 and -9 after (limit 10): nothing to
    /// report, whichever side of the breakpoint rounding put the knot; paired with the
    /// other segment's path jerk, the other piece's q''' would read 12.
    #[test]
    fn a_knot_on_a_breakpoint_is_checked_on_each_piece() {
        for offset in [-1e-15, 0.0, 1e-15] {
            let found = jerk_violations(&across_the_breakpoint(-40.0, offset));
            assert!(found.is_empty(), "offset {offset}: {found:?}");
        }
        // At -80 the jerk after it is -21: reported, at 2.1 of the limit.
        let found = jerk_violations(&across_the_breakpoint(-80.0, -1e-15));
        assert!(found.iter().any(|r| (r - 2.1).abs() < 1e-3), "{found:?}");
    }
}
