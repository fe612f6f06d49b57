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
    let sd3 = sd * sd * sd;
    let c2 = 3.0 * sd * sdd;
    let (mut eta, mut gamma) = (f64::NEG_INFINITY, f64::INFINITY);
    let mut stationary_past_limit = false;
    for j in 0..dq.len() {
        let (limit, inv) = (jerk_max[j], inv_dq[j]);
        let rest = dddq[j] * sd3 + ddq[j] * c2;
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
        return Err(jerk_violation(dq, inv_dq, ddq, dddq, jerk_max, sd, sdd));
    }
    Ok((eta, gamma))
}

/// The joint that [`path_jerk_bounds`] found violated: the first stationary joint past
/// its limit, or of the two joints whose intervals do not meet the one with the smaller
/// |q'| (whose bound moved further).
#[cold]
fn jerk_violation(
    dq: &[f64],
    inv_dq: &[f64],
    ddq: &[f64],
    dddq: &[f64],
    jerk_max: &[f64],
    sd: f64,
    sdd: f64,
) -> StateViolation {
    let sd3 = sd * sd * sd;
    let c2 = 3.0 * sd * sdd;
    let (mut eta, mut gamma) = (f64::NEG_INFINITY, f64::INFINITY);
    let (mut eta_joint, mut gamma_joint) = (0, 0);
    for j in 0..dq.len() {
        let (limit, inv) = (jerk_max[j], inv_dq[j]);
        let rest = dddq[j] * sd3 + ddq[j] * c2;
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
    let joint = if dq[eta_joint].abs() < dq[gamma_joint].abs() {
        eta_joint
    } else {
        gamma_joint
    };
    let width = (gamma - eta).abs();
    StateViolation {
        joint,
        kind: LimitKind::Jerk,
        excess: width * dq[joint].abs() / jerk_max[joint].max(f64::MIN_POSITIVE),
    }
}
