//! The admissible region at the grid points (the paper's Fig. 1): the path accelerations
//! [beta, alpha] that the torque and acceleration rows allow at a squared path velocity,
//! and the maximum velocity curve, the largest squared path velocity at which that
//! interval is not empty.
//!
//! These read the rows at the grid point alone (not the segment forms the passes impose),
//! so they describe the continuous problem sampled at s_i; the velocity rows are left out,
//! being [`PathConstraints::x_max`] already.

use crate::LimitKind;
use crate::constraints::PathConstraints;

use super::DEG_TOL;

/// How one row at one grid point bounds (u, x).
enum Bound {
    /// u <= p + q x.
    Upper(f64, f64),
    /// u >= p + q x.
    Lower(f64, f64),
    /// x <= this (a row in x alone).
    XMax(f64),
}

/// The bounds of the torque and acceleration rows at grid point `i`.
fn bounds(pc: &PathConstraints, i: usize) -> Vec<Bound> {
    let mut out = Vec::new();
    for (k, row) in pc.rows().iter().enumerate() {
        if row.kind == LimitKind::Velocity {
            continue;
        }
        let [a, b, c] = pc.abc(i, k);
        let limit_scale = [row.lo, row.hi]
            .iter()
            .filter(|v| v.is_finite())
            .fold(0.0_f64, |m, v| m.max(v.abs()));
        if a.hypot(b) <= DEG_TOL * (limit_scale + c.abs()) {
            // A joint that does not move: the row is a constant, nothing to bound.
            continue;
        }
        if a.abs() <= DEG_TOL * b.abs() {
            // b x + c within [lo, hi]; only the side that caps x from above matters here.
            let cap = if b > 0.0 { row.hi } else { row.lo };
            if cap.is_finite() {
                out.push(Bound::XMax((cap - c) / b));
            }
            continue;
        }
        let line = |limit: f64| ((limit - c) / a, -b / a);
        for (limit, upper) in [(row.hi, a > 0.0), (row.lo, a < 0.0)] {
            if limit.is_finite() {
                let (p, q) = line(limit);
                out.push(if upper {
                    Bound::Upper(p, q)
                } else {
                    Bound::Lower(p, q)
                });
            }
        }
    }
    out
}

/// The path accelerations (beta, alpha) (1/s^2) that the torque and acceleration rows
/// allow at grid point `i` with x = sdot^2 (1/s^2): beta the least, alpha the largest,
/// +-inf where no row bounds that side; beta > alpha above the
/// [`max_velocity_curve`].
pub fn accel_bounds(pc: &PathConstraints, i: usize, x: f64) -> (f64, f64) {
    let (mut beta, mut alpha) = (f64::NEG_INFINITY, f64::INFINITY);
    for bound in bounds(pc, i) {
        match bound {
            Bound::Upper(p, q) => alpha = alpha.min(p + q * x),
            Bound::Lower(p, q) => beta = beta.max(p + q * x),
            Bound::XMax(_) => {}
        }
    }
    (beta, alpha)
}

/// The maximum velocity curve of the torque and acceleration rows: at every grid point
/// the largest x = sdot^2 (1/s^2) at which [`accel_bounds`] is not empty and every row
/// in x alone holds, `+inf` where none bounds it (length N). alpha - beta is concave in
/// x, so the admissible x form an interval and this is its upper end (negative where not
/// even rest is admissible). The joint velocity limits are [`PathConstraints::x_max`].
pub fn max_velocity_curve(pc: &PathConstraints) -> Vec<f64> {
    (0..pc.num_points())
        .map(|i| {
            let bounds = bounds(pc, i);
            let mut x_max = f64::INFINITY;
            for upper in &bounds {
                match *upper {
                    Bound::XMax(x) => x_max = x_max.min(x),
                    Bound::Upper(pu, qu) => {
                        for lower in &bounds {
                            // p_u + q_u x >= p_l + q_l x caps x where the gap closes.
                            if let Bound::Lower(pl, ql) = *lower
                                && qu < ql
                            {
                                x_max = x_max.min((pu - pl) / (ql - qu));
                            }
                        }
                    }
                    Bound::Lower(..) => {}
                }
            }
            x_max
        })
        .collect()
}
