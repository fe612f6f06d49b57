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
    for (k, kn) in knots.iter().enumerate() {
        let state = PathState {
            s: kn.s,
            sd: kn.sd,
            sdd: kn.sdd,
            sddd: kn.sddd,
        };
        // The end of the segment before differs from the knot only in its path jerk,
        // unless the knot sits on a breakpoint: then it is taken just short of the knot,
        // on the path piece that segment ran on.
        let i = breaks.partition_point(|&b| b < kn.s - near);
        let on_break = breaks.get(i).is_some_and(|&b| b <= kn.s + near);
        let before = (k > 0 && !on_break && kn.sd > 0.0).then(|| knots[k - 1].sddd);
        if k + 1 < knots.len() {
            check(kn.t, state, before, false, &mut qdd);
        } else if let Some(sddd) = before {
            check(kn.t, PathState { sddd, ..state }, None, false, &mut qdd);
        }
        if k > 0 && before.is_none() {
            let t = kn.t - 1e-9 * (kn.t - knots[k - 1].t);
            check(t, law.state(t).0, None, false, &mut qdd);
        }
    }
    for &b in &breaks[1..breaks.len() - 1] {
        let k = knots.partition_point(|kn| kn.s <= b);
        if k == 0 || k >= knots.len() {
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
