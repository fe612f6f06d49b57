//! Joint jerk limits as bounds on the path jerk (Eq. 9-13 of the paper).
//!
//! Along the path, joint jerk is (Eq. 9)
//!
//! ```text
//! qddd_j = q'''_j sd^3 + 3 q''_j sd sdd + q'_j sddd
//! ```
//!
//! so |qddd_j| <= J_j bounds the path jerk sddd to an interval [eta, gamma] (Eq. 12-13)
//! through every joint whose q'_j is not zero. A joint with q'_j = 0 at this s (it stops
//! and reverses there) has no say on sddd: its jerk is q'''_j sd^3 + 3 q''_j sd sdd
//! whatever sddd is, so its limit bounds the *state* (sd, sdd) instead. Such joints are
//! detected by [`STATE_ROW_EPS`] and reported as a state violation when their jerk is
//! already past the limit; no division by a vanishing q'_j ever happens.

use crate::LimitKind;

/// A joint whose |q'_j| is at most this fraction of the largest |q'| at the same s is
/// treated as stationary: its jerk limit constrains (sd, sdd), not sddd.
pub const STATE_ROW_EPS: f64 = 1e-12;

/// A limit that the state (s, sd, sdd) itself violates, whatever the control is.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StateViolation {
    pub joint: usize,
    pub kind: LimitKind,
    /// How far past the limit, as a fraction of it (> 0).
    pub excess: f64,
}

/// The admissible path jerk [eta, gamma] (1/s^3, Eq. 12) at path velocity `sd` and
/// acceleration `sdd`, given q', 1 / q' (0 for a joint that is stationary by
/// [`STATE_ROW_EPS`]), q'', q''' at the current s and the per-joint limits `jerk_max`
/// (rad/s^3, > 0, may be +inf). Returns the interval or the joint whose limit the state
/// already violates (a stationary joint past its limit, or an empty interval).
pub fn path_jerk_bounds(
    dq: &[f64],
    inv_dq: &[f64],
    ddq: &[f64],
    dddq: &[f64],
    jerk_max: &[f64],
    sd: f64,
    sdd: f64,
) -> Result<(f64, f64), StateViolation> {
    let rows = JerkRows {
        dq,
        inv_dq,
        ddq,
        dddq,
        jerk_max,
        sd,
        sdd,
    };
    let (mut eta, mut gamma) = (f64::NEG_INFINITY, f64::INFINITY);
    let mut stationary_past_limit = false;
    for (_, limit, inv, rest) in rows.iter() {
        if inv == 0.0 {
            stationary_past_limit |= rest.abs() > limit;
            continue;
        }
        // An infinite limit gives an unbounded interval.
        let (u0, u1) = ((-limit - rest) * inv, (limit - rest) * inv);
        eta = eta.max(u0.min(u1));
        gamma = gamma.min(u0.max(u1));
    }
    if stationary_past_limit || eta > gamma {
        return Err(rows.violation());
    }
    Ok((eta, gamma))
}

/// The per-joint rows of Eq. 12 at one state.
struct JerkRows<'a> {
    dq: &'a [f64],
    inv_dq: &'a [f64],
    ddq: &'a [f64],
    dddq: &'a [f64],
    jerk_max: &'a [f64],
    sd: f64,
    sdd: f64,
}

impl JerkRows<'_> {
    /// Per joint: (joint, J_j, 1 / q'_j or 0, the state terms q'''_j sd^3 + 3 q''_j sd sdd).
    fn iter(&self) -> impl Iterator<Item = (usize, f64, f64, f64)> + '_ {
        let (sd3, c2) = (self.sd * self.sd * self.sd, 3.0 * self.sd * self.sdd);
        (0..self.dq.len()).map(move |j| {
            let rest = self.dddq[j] * sd3 + self.ddq[j] * c2;
            (j, self.jerk_max[j], self.inv_dq[j], rest)
        })
    }

    /// The joint that [`path_jerk_bounds`] found violated: the first stationary joint past
    /// its limit, or of the two joints whose intervals do not meet the one with the
    /// smaller |q'| (whose bound moved further).
    #[cold]
    fn violation(&self) -> StateViolation {
        let (mut eta, mut gamma) = (f64::NEG_INFINITY, f64::INFINITY);
        let (mut eta_joint, mut gamma_joint) = (0, 0);
        for (j, limit, inv, rest) in self.iter() {
            if inv == 0.0 {
                if rest.abs() > limit {
                    return StateViolation {
                        joint: j,
                        kind: LimitKind::Jerk,
                        excess: rest.abs() / limit - 1.0,
                    };
                }
                continue;
            }
            let (u0, u1) = ((-limit - rest) * inv, (limit - rest) * inv);
            if u0.min(u1) > eta {
                eta = u0.min(u1);
                eta_joint = j;
            }
            if u0.max(u1) < gamma {
                gamma = u0.max(u1);
                gamma_joint = j;
            }
        }
        let dq = self.dq;
        let joint = if dq[eta_joint].abs() < dq[gamma_joint].abs() {
            eta_joint
        } else {
            gamma_joint
        };
        let width = (gamma - eta).abs();
        StateViolation {
            joint,
            kind: LimitKind::Jerk,
            excess: width * dq[joint].abs() / self.jerk_max[joint].max(f64::MIN_POSITIVE),
        }
    }
}
