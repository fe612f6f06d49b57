//! The joint servo: a PD position loop on the motor side with velocity and torque
//! feedforward, computed once per servo period and held (zero-order hold), as a drive
//! with a motor encoder runs it.
//!
//! From the planned link motion (q_d, qd_d, qdd_d) and its torque tau_d (RNEA, gravity and
//! friction included) at the servo instant, per joint:
//!
//! theta_ref = q_d + tau_d / K,
//! u = tau_d + B qdd_d + Kp (theta_ref - theta) + Kd (qd_d - theta_d).
//!
//! theta_ref is the motor position that holds the planned link motion through the spring
//! (deflection compensation), so the arm comes to rest exactly at the planned end pose;
//! the feedforward tau_d + B qdd_d is what a rigid arm with the motor inertia needs. The
//! rate of the deflection (taudot_d / K) is not fed forward: the torque-only plan has no
//! torque rate where its torque jumps. Nothing in the loop knows the spring dynamics: what
//! the motion excites in the springs rings out after it ends.
//!
//! Gains from a bandwidth omega = 2 pi f and damping ratio zeta for the rigid inertia the
//! motor moves at low frequency, J_j = B_j + M_jj(q_0) at the start pose:
//! Kp = J omega^2, Kd = 2 zeta J omega (a critically damped second-order loop for
//! zeta = 1).

use super::model::{FlexibleJointModel, FlexibleState};
use tpj_core::error::{Error, Result};

/// The planned motion at one servo instant, one value per joint: q_d (rad), qd_d (rad/s),
/// qdd_d (rad/s^2), tau_d (N·m).
pub(crate) struct Reference<'a> {
    pub q: &'a [f64],
    pub qd: &'a [f64],
    pub qdd: &'a [f64],
    pub tau: &'a [f64],
}

/// The PD gains of every joint's servo.
#[derive(Debug, Clone, PartialEq)]
pub struct MotorServo {
    /// Position gain Kp per joint, N·m/rad.
    pub kp: Vec<f64>,
    /// Velocity gain Kd per joint, N·m·s/rad.
    pub kd: Vec<f64>,
}

impl MotorServo {
    /// Gains for a loop bandwidth of `bandwidth` Hz and damping ratio `damping_ratio`
    /// (both finite and > 0) on the rigid inertia B_j + M_jj(`q0`) of each joint.
    pub fn from_bandwidth(
        model: &FlexibleJointModel,
        q0: &[f64],
        bandwidth: f64,
        damping_ratio: f64,
    ) -> Result<MotorServo> {
        for (name, v) in [("bandwidth", bandwidth), ("damping_ratio", damping_ratio)] {
            if !(v.is_finite() && v > 0.0) {
                return Err(Error::invalid(
                    name,
                    format!("must be finite and > 0, got {v}"),
                ));
            }
        }
        let n = model.dof();
        tpj_core::validate::length("q0", q0, n)?;
        let mut m = vec![0.0; n * n];
        model.robot().mass_matrix(q0, &mut m);
        let omega = 2.0 * std::f64::consts::PI * bandwidth;
        let inertia: Vec<f64> = (0..n)
            .map(|j| model.drives()[j].motor_inertia + m[j * n + j])
            .collect();
        Ok(MotorServo {
            kp: inertia.iter().map(|j| j * omega * omega).collect(),
            kd: inertia
                .iter()
                .map(|j| 2.0 * damping_ratio * j * omega)
                .collect(),
        })
    }

    /// The motor torques `u` (N·m, link side) for `reference` at `state`.
    pub(crate) fn torque(
        &self,
        model: &FlexibleJointModel,
        reference: &Reference,
        state: &FlexibleState,
        u: &mut [f64],
    ) {
        let (theta, theta_d) = (state.theta(), state.theta_d());
        for (j, d) in model.drives().iter().enumerate() {
            let theta_ref = reference.q[j] + reference.tau[j] / d.stiffness;
            u[j] = reference.tau[j]
                + d.motor_inertia * reference.qdd[j]
                + self.kp[j] * (theta_ref - theta[j])
                + self.kd[j] * (reference.qd[j] - theta_d[j]);
        }
    }
}
