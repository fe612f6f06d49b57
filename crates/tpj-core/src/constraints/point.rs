//! The limits at one arbitrary path point: what an integrator in time needs when its
//! steps land between grid points. The path derivatives are exact at that s; the
//! torque coefficients come from the interpolating
//! [`super::coefficient_table::CoefficientTable`] (its tests check it against RNEA at
//! the same s).

use super::Limits;
use super::jerk::{STATE_ROW_EPS, StateViolation, path_jerk_bounds};
use crate::LimitKind;
use crate::robot::MAX_DOF;

/// The path and its dynamics at one s: q and its first three derivatives, and the torque
/// coefficients a = M q', b = M q'' + C q', c = g + F sign(q') (Eq. 3-4), each `dof` long.
#[derive(Debug, Clone, Copy)]
pub struct PointData {
    pub s: f64,
    pub dof: usize,
    pub dq: [f64; MAX_DOF],
    pub ddq: [f64; MAX_DOF],
    pub dddq: [f64; MAX_DOF],
    pub a: [f64; MAX_DOF],
    pub b: [f64; MAX_DOF],
    pub c: [f64; MAX_DOF],
    /// 1 / q'_j and 1 / a_j, or 0 where |q'_j| (|a_j|) is at most [`STATE_ROW_EPS`] of the
    /// largest over the joints: a stationary joint, a torque row that sddot does not move.
    pub inv_dq: [f64; MAX_DOF],
    pub inv_a: [f64; MAX_DOF],
}

/// 1 / v, or 0 where |v| is at most `eps`.
fn inverse_or_zero(v: f64, eps: f64) -> f64 {
    if v.abs() <= eps { 0.0 } else { 1.0 / v }
}

impl PointData {
    /// All values 0 at `s`, for `dof` joints (filled in by the constructors).
    pub(crate) fn zeroed(s: f64, dof: usize) -> PointData {
        PointData {
            s,
            dof,
            dq: [0.0; MAX_DOF],
            ddq: [0.0; MAX_DOF],
            dddq: [0.0; MAX_DOF],
            a: [0.0; MAX_DOF],
            b: [0.0; MAX_DOF],
            c: [0.0; MAX_DOF],
            inv_dq: [0.0; MAX_DOF],
            inv_a: [0.0; MAX_DOF],
        }
    }

    /// Fills `inv_dq` and `inv_a` from q' and a (the constructors' last step).
    pub(crate) fn finish(&mut self) {
        let n = self.dof;
        let scale = |v: &[f64]| v.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        let eps_dq = STATE_ROW_EPS * scale(&self.dq[..n]).max(f64::MIN_POSITIVE);
        let eps_a = STATE_ROW_EPS * scale(&self.a[..n]).max(f64::MIN_POSITIVE);
        for j in 0..n {
            self.inv_dq[j] = inverse_or_zero(self.dq[j], eps_dq);
            self.inv_a[j] = inverse_or_zero(self.a[j], eps_a);
        }
    }

    /// Evaluates `path` and the path dynamics of `robot` at `s` (clamped to the domain)
    /// directly by RNEA: the reference the coefficient table's tests check it against.
    /// Never allocates.
    #[cfg(test)]
    pub fn new(robot: &crate::Robot, path: &crate::Path, s: f64) -> PointData {
        let n = path.dof();
        let mut p = PointData::zeroed(s, n);
        let mut q = [0.0; MAX_DOF];
        path.eval(
            s,
            Some(&mut q[..n]),
            Some(&mut p.dq[..n]),
            Some(&mut p.ddq[..n]),
            Some(&mut p.dddq[..n]),
        );
        robot.path_dynamics(
            &q[..n],
            &p.dq[..n],
            &p.ddq[..n],
            &mut p.a[..n],
            &mut p.b[..n],
            &mut p.c[..n],
        );
        p.finish();
        p
    }

    /// The admissible path acceleration [beta, alpha] (Eq. 6-7, plus the joint
    /// acceleration limits) at squared path velocity `x`, or the limit that `x` itself
    /// violates (a joint velocity limit, a torque that no sddot can bring into range, or
    /// beta > alpha: x is above the maximum velocity curve here).
    pub fn accel_bounds(&self, limits: &Limits, x: f64) -> Result<(f64, f64), StateViolation> {
        let n = self.dof;
        let (mut beta, mut alpha) = (f64::NEG_INFINITY, f64::INFINITY);
        // One pass without bookkeeping (the integrator's hot path); which joint and limit
        // is found again only when the state violates one.
        let mut violated = false;
        for j in 0..n {
            violated |= self.dq[j] * self.dq[j] * x > limits.qd_max[j] * limits.qd_max[j];
            for (k, r, lo, hi) in self.accel_rows(limits, j, x) {
                if k == 0.0 {
                    violated |= r > hi || r < lo;
                    continue;
                }
                let (u0, u1) = ((lo - r) * k, (hi - r) * k);
                beta = beta.max(u0.min(u1));
                alpha = alpha.min(u0.max(u1));
            }
        }
        if violated || beta > alpha {
            return Err(self.accel_violation(limits, x));
        }
        Ok((beta, alpha))
    }

    /// The torque and acceleration rows of joint `j` at x as (1 / coefficient of sddot,
    /// or 0 where sddot does not move the row; the rest of the row; its bounds), so that
    /// each bounds sddot to (lo - r) k .. (hi - r) k.
    #[inline]
    fn accel_rows(&self, limits: &Limits, j: usize, x: f64) -> [(f64, f64, f64, f64); 2] {
        [
            (
                self.inv_a[j],
                self.b[j] * x + self.c[j],
                limits.tau_min[j],
                limits.tau_max[j],
            ),
            (
                self.inv_dq[j],
                self.ddq[j] * x,
                -limits.qdd_max[j],
                limits.qdd_max[j],
            ),
        ]
    }

    /// The limit that x violates where [`Self::accel_bounds`] found one: a joint
    /// velocity, a row that sddot does not move, or, for beta > alpha, the torque row
    /// that sets alpha (else the row that sets beta), with the excess as a fraction of it.
    #[cold]
    fn accel_violation(&self, limits: &Limits, x: f64) -> StateViolation {
        let violation = |joint, kind, excess| StateViolation {
            joint,
            kind,
            excess,
        };
        let kinds = [LimitKind::Torque, LimitKind::Acceleration];
        let (mut beta, mut alpha) = (f64::NEG_INFINITY, f64::INFINITY);
        let (mut beta_of, mut alpha_of) = ((0, LimitKind::Torque), (0, LimitKind::Torque));
        for j in 0..self.dof {
            if self.dq[j] * self.dq[j] * x > limits.qd_max[j] * limits.qd_max[j] {
                let excess = self.dq[j].abs() * x.sqrt() / limits.qd_max[j] - 1.0;
                return violation(j, LimitKind::Velocity, excess);
            }
            for ((k, r, lo, hi), kind) in self.accel_rows(limits, j, x).into_iter().zip(kinds) {
                if k == 0.0 {
                    if r > hi {
                        return violation(j, kind, r / hi - 1.0);
                    } else if r < lo {
                        return violation(j, kind, r / lo - 1.0);
                    }
                    continue;
                }
                let (u0, u1) = ((lo - r) * k, (hi - r) * k);
                if u0.min(u1) > beta {
                    beta = u0.min(u1);
                    beta_of = (j, kind);
                }
                if u0.max(u1) < alpha {
                    alpha = u0.max(u1);
                    alpha_of = (j, kind);
                }
            }
        }
        let (joint, kind) = if alpha_of.1 == LimitKind::Torque {
            alpha_of
        } else {
            beta_of
        };
        let width = (beta - alpha).max(0.0) * self.a[joint].abs();
        let scale = limits.tau_max[joint].abs().min(limits.tau_min[joint].abs());
        violation(joint, kind, width / scale.max(f64::MIN_POSITIVE))
    }

    /// The largest squared path velocity that the joint velocity limits allow at
    /// s + `ds` (`+inf` when none binds), and its derivative along s, 1/s^2 per unit s (0
    /// when no limit binds), with q' taken to first order from here: (qd_max_j /
    /// (q'_j + q''_j ds))^2 for the binding joint j. Exact at `ds` = 0; near a point where
    /// q' vanishes (a stationary end) it follows the 1 / ds^2 growth that a tangent of x
    /// itself would cut through zero.
    pub fn x_velocity_max_slope(&self, limits: &Limits, ds: f64) -> (f64, f64) {
        let mut best = (f64::INFINITY, 0.0);
        for j in 0..self.dof {
            let dq = self.dq[j] + self.ddq[j] * ds;
            if dq == 0.0 {
                continue;
            }
            let x = (limits.qd_max[j] / dq).powi(2);
            if x < best.0 {
                best = (x, -2.0 * x * self.ddq[j] / dq);
            }
        }
        best
    }

    /// Per joint, J_k + |q'_k| share j_room: the jerk that the state terms of joint k may
    /// take when path jerk uses `share` of what the other joints allow, j_room (the
    /// smallest J_l / |q'_l| over l != k).
    fn jerk_budgets(&self, jerk_max: &[f64], share: f64) -> [f64; MAX_DOF] {
        let n = self.dof;
        // The two smallest J_l / |q'_l| (path jerk authority of joint l), with their joints.
        let (mut first, mut second) = ((f64::INFINITY, usize::MAX), f64::INFINITY);
        for (l, (&limit, dq)) in jerk_max[..n].iter().zip(&self.dq).enumerate() {
            let room = limit / dq.abs();
            if room < first.0 {
                second = first.0;
                first = (room, l);
            } else if room < second {
                second = room;
            }
        }
        let mut out = [f64::INFINITY; MAX_DOF];
        for k in 0..n {
            let room = if k == first.1 { second } else { first.0 };
            let extra = self.dq[k].abs() * share * room;
            // 0 * inf where q'_k = 0 or no other joint limits the path jerk.
            out[k] = jerk_max[k] + if extra.is_nan() { 0.0 } else { extra };
        }
        out
    }

    /// The path accelerations sdd at path velocity `sd` for which every joint's state
    /// terms, q'''_k sd^3 + 3 q''_k sd sdd, stay within its budget of
    /// `Self::jerk_budgets` with `share` of the path-jerk room, as [lo, hi] (lo > hi:
    /// none). With `share` < 1 the path jerk is never forced to one sign by some joint's
    /// state terms: a state inside keeps room to raise and to lower sdd.
    pub fn jerk_room_accel_bounds(&self, jerk_max: &[f64], sd: f64, share: f64) -> (f64, f64) {
        let budgets = self.jerk_budgets(jerk_max, share);
        let (mut lo, mut hi) = (f64::NEG_INFINITY, f64::INFINITY);
        for (k, &budget) in budgets[..self.dof].iter().enumerate() {
            let k1 = 3.0 * self.ddq[k] * sd;
            let r0 = self.dddq[k] * sd * sd * sd;
            if !budget.is_finite() {
                continue;
            }
            if k1 == 0.0 {
                if r0.abs() > budget {
                    return (f64::INFINITY, f64::NEG_INFINITY);
                }
                continue;
            }
            let (u0, u1) = ((-budget - r0) / k1, (budget - r0) / k1);
            let (u0, u1) = if k1 > 0.0 { (u0, u1) } else { (u1, u0) };
            lo = lo.max(u0);
            hi = hi.min(u1);
        }
        (lo, hi)
    }

    /// The path accelerations sdd at path velocity `sd` for which the jerk interval
    /// [eta, gamma] of [`Self::jerk_bounds`] is not empty, as [lo, hi] (lo > hi: none, sd is
    /// too high here).
    ///
    /// Every joint k with q'_k != 0 bounds sddd to [L_k, U_k], both affine in sdd through
    /// the state term r_k = q'''_k sd^3 + 3 q''_k sd sdd; the interval is not empty iff
    /// L_k <= U_l for every pair (k, l), one linear inequality in sdd per pair. A
    /// stationary joint adds |r_k| <= J_k directly.
    pub fn jerk_accel_bounds(&self, jerk_max: &[f64], sd: f64) -> (f64, f64) {
        let n = self.dof;
        let sd3 = sd * sd * sd;
        let (mut lo, mut hi) = (f64::NEG_INFINITY, f64::INFINITY);
        let mut bound = |c0: f64, c1: f64| {
            // c0 + c1 sdd <= 0
            if c1 > 0.0 {
                hi = hi.min(-c0 / c1);
            } else if c1 < 0.0 {
                lo = lo.max(-c0 / c1);
            } else if c0 > 0.0 {
                (lo, hi) = (f64::INFINITY, f64::NEG_INFINITY);
            }
        };
        // Affine forms (constant, coefficient of sdd) of L_k and U_k.
        let mut lower = [(0.0, 0.0); MAX_DOF];
        let mut upper = [(0.0, 0.0); MAX_DOF];
        let mut moving = [false; MAX_DOF];
        for k in 0..n {
            let limit = jerk_max[k];
            if limit == f64::INFINITY {
                continue;
            }
            let (r0, r1) = (self.dddq[k] * sd3, 3.0 * self.ddq[k] * sd);
            let inv = self.inv_dq[k];
            if inv == 0.0 {
                bound(r0 - limit, r1);
                bound(-r0 - limit, -r1);
                continue;
            }
            moving[k] = true;
            let a = ((-limit - r0) * inv, -r1 * inv);
            let b = ((limit - r0) * inv, -r1 * inv);
            (lower[k], upper[k]) = if inv > 0.0 { (a, b) } else { (b, a) };
        }
        for k in (0..n).filter(|&k| moving[k]) {
            for l in (0..n).filter(|&l| moving[l] && l != k) {
                bound(lower[k].0 - upper[l].0, lower[k].1 - upper[l].1);
            }
        }
        (lo, hi)
    }

    /// A squared path velocity up to which the geometric jerk term leaves room for every
    /// joint, 1/s^2, or `x_limit` when that is lower: each joint k keeps
    /// |q'''_k| sd^3 <= J_k + |q'_k| j_room, where j_room is the path jerk that the other
    /// joints' limits leave (min over l != k of J_l / |q'_l|). Where every q' vanishes (the
    /// ends of a waypoint path) or one joint stops and reverses, this is what bounds sd;
    /// elsewhere path jerk can cancel the state terms and the bound is loose. A guide for
    /// tracking, not a limit: the jerk interval itself ([`Self::jerk_bounds`]) is what
    /// steps are checked against.
    ///
    /// The cap is taken at zero path acceleration on purpose. Adding the
    /// 3 |q''_k| sd |sdd| term at the tracker's own sdd closes a loop: a lower cap makes
    /// the tracker brake, braking raises |sdd|, and a larger |sdd| lowers the cap again,
    /// which ran away into deep dents next to joint reversals.
    pub fn x_jerk_cap(&self, jerk_max: &[f64], share: f64, x_limit: f64) -> f64 {
        let budgets = self.jerk_budgets(jerk_max, share);
        let mut x_cap = x_limit.max(0.0);
        for (&budget, dddq) in budgets[..self.dof].iter().zip(&self.dddq) {
            let c3 = dddq.abs();
            if budget.is_finite() && c3 * x_cap * x_cap.sqrt() > budget {
                x_cap = (budget.max(0.0) / c3).cbrt().powi(2);
            }
        }
        x_cap
    }

    /// The admissible path jerk [eta, gamma] at (sd, sdd) (Eq. 12); see
    /// [`path_jerk_bounds`].
    pub fn jerk_bounds(
        &self,
        jerk_max: &[f64],
        sd: f64,
        sdd: f64,
    ) -> Result<(f64, f64), StateViolation> {
        let n = self.dof;
        path_jerk_bounds(
            &self.dq[..n],
            &self.inv_dq[..n],
            &self.ddq[..n],
            &self.dddq[..n],
            jerk_max,
            sd,
            sdd,
        )
    }
}
