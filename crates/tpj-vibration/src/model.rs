//! The flexible-joint arm: every joint is a motor (inertia B, link-side units) coupled to
//! its link through a torsional spring K and a viscous damper D in parallel (Spong's
//! reduced model, rotor gyroscopic coupling neglected):
//!
//! M(q) qdd + C(q, qd) qd + g(q) + F sign(qd) = K (theta - q) + D (theta_d - qd),
//! B theta_dd + K (theta - q) + D (theta_d - qd) = u,
//!
//! with q the link angles, theta the motor angles divided by the gear ratio (rad), u the
//! motor torques times the gear ratio (N·m), and K, D, B diagonal. The link side is the
//! rigid-body dynamics of the URDF ([`Robot::forward_dynamics`]).

use std::sync::Arc;

use tpj_core::Robot;
use tpj_core::error::{Error, Result};
use tpj_core::robot::MAX_DOF;

/// Drive of one joint, all link-side quantities (through the gear ratio N).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointDrive {
    /// Motor rotor inertia reflected to the link, B = J_rotor N^2, kg·m^2; finite, > 0.
    pub motor_inertia: f64,
    /// Torsional stiffness K between motor and link, N·m/rad; finite, > 0.
    pub stiffness: f64,
    /// Viscous damping D in parallel with the spring, N·m·s/rad; finite, >= 0.
    pub damping: f64,
}

/// Default drives of a 6-axis industrial arm with harmonic-drive joints, base to tip,
/// for the shipped `industrial6` (PUMA 560 link dynamics).
///
/// - Motor inertia: the PUMA 560's rotor inertias times its gear ratios squared (Jm =
///   200e-6 kg·m^2 at joints 1-3 and 33e-6 at 4-6, N = 62.61, 107.8, 53.71, 76.04, 71.92,
///   76.69; Corke and Armstrong-Hélouvry 1994, as in the Robotics Toolbox's `mdl_puma560`).
/// - Stiffness: the stiffness at the joint output with gear, bearings and link compliance
///   lumped, 3e4, 3e4, 1.5e4 N·m/rad at the main axes (a harmonic drive of the 100-150 N·m
///   class alone is stiffer, of the order of 1e5), chosen so that the arm's first natural
///   frequency with the motors held is 15.7 Hz at the end pose of `industrial6_fig6` (then
///   24 and 42 Hz), inside the 10-20 Hz aimed at for an industrial arm of this size. The wrist drives
///   (5e3, 5e3, 2e3 N·m/rad) move links without payload, so their modes lie above 250 Hz;
///   the flange sits at the wrist centre, which they do not move.
/// - Damping: 5% of critical (a lightly damped harmonic drive) for each joint alone at that
///   pose, D = 2 * 0.05 * sqrt(K M_jj), M_jj = 1.70, 2.42, 0.361, 1.77e-3, 6.42e-4, 4e-5
///   kg·m^2 the link inertia the joint moves.
pub const INDUSTRIAL6_DRIVES: [JointDrive; 6] = [
    drive(0.784, 3.0e4, 22.6),
    drive(2.325, 3.0e4, 26.9),
    drive(0.577, 1.5e4, 7.35),
    drive(0.191, 5.0e3, 0.298),
    drive(0.171, 5.0e3, 0.179),
    drive(0.194, 2.0e3, 0.0283),
];

const fn drive(motor_inertia: f64, stiffness: f64, damping: f64) -> JointDrive {
    JointDrive {
        motor_inertia,
        stiffness,
        damping,
    }
}

/// The state of the flexible-joint arm: link angles q and rates qd, motor angles theta
/// and rates theta_d (link side), rad and rad/s, n values each.
#[derive(Debug, Clone, PartialEq)]
pub struct FlexibleState {
    /// (q, qd, theta, theta_d), n values each: the vector the integrator advances.
    x: Vec<f64>,
}

impl FlexibleState {
    /// The state from its four parts (rad, rad/s). Panics unless all four have the same
    /// length.
    pub fn new(q: &[f64], qd: &[f64], theta: &[f64], theta_d: &[f64]) -> FlexibleState {
        let n = q.len();
        assert!(
            [qd.len(), theta.len(), theta_d.len()]
                .iter()
                .all(|&l| l == n),
            "FlexibleState::new: q, qd, theta, theta_d must have the same length"
        );
        FlexibleState {
            x: [q, qd, theta, theta_d].concat(),
        }
    }

    /// Number of joints n.
    pub fn dof(&self) -> usize {
        self.x.len() / 4
    }

    /// Link angles q, rad.
    pub fn q(&self) -> &[f64] {
        self.part(0)
    }

    /// Link rates qd, rad/s.
    pub fn qd(&self) -> &[f64] {
        self.part(1)
    }

    /// Motor angles theta (link side), rad.
    pub fn theta(&self) -> &[f64] {
        self.part(2)
    }

    /// Motor rates theta_d (link side), rad/s.
    pub fn theta_d(&self) -> &[f64] {
        self.part(3)
    }

    /// The whole state vector (q, qd, theta, theta_d).
    pub(crate) fn as_mut_slice(&mut self) -> &mut [f64] {
        &mut self.x
    }

    fn part(&self, k: usize) -> &[f64] {
        let n = self.dof();
        &self.x[k * n..(k + 1) * n]
    }
}

/// A robot whose joints are [`JointDrive`]s. Immutable.
#[derive(Debug, Clone)]
pub struct FlexibleJointModel {
    robot: Arc<Robot>,
    drives: Vec<JointDrive>,
}

impl FlexibleJointModel {
    /// The model of `robot` with one drive per joint, base to tip.
    ///
    /// Errors ([`Error::InvalidArgument`] naming the parameter and the joint): not one
    /// drive per joint; a motor inertia or stiffness not finite and > 0; a damping not
    /// finite and >= 0.
    pub fn new(robot: Arc<Robot>, drives: Vec<JointDrive>) -> Result<FlexibleJointModel> {
        let n = robot.dof();
        if drives.len() != n {
            return Err(Error::invalid(
                "drives",
                format!("has {} drives but the robot has {n} joints", drives.len()),
            ));
        }
        for (j, d) in drives.iter().enumerate() {
            let joint = &robot.joint_names()[j];
            for (name, v, unit, zero_ok) in [
                ("motor_inertia", d.motor_inertia, "kg·m^2", false),
                ("stiffness", d.stiffness, "N·m/rad", false),
                ("damping", d.damping, "N·m·s/rad", true),
            ] {
                let ok = v.is_finite() && (v > 0.0 || (zero_ok && v == 0.0));
                if !ok {
                    let need = if zero_ok { ">= 0" } else { "> 0" };
                    return Err(Error::invalid(
                        format!("{name}[{j}]"),
                        format!("joint `{joint}`: must be finite and {need} {unit}, got {v}"),
                    ));
                }
            }
        }
        Ok(FlexibleJointModel { robot, drives })
    }

    /// The model with [`INDUSTRIAL6_DRIVES`]: joint j takes entry j, joints beyond the
    /// sixth take the last (wrist) entry.
    pub fn with_default_drives(robot: Arc<Robot>) -> Result<FlexibleJointModel> {
        let drives = (0..robot.dof())
            .map(|j| INDUSTRIAL6_DRIVES[j.min(5)])
            .collect();
        FlexibleJointModel::new(robot, drives)
    }

    /// The rigid link-side robot.
    pub fn robot(&self) -> &Arc<Robot> {
        &self.robot
    }

    /// The drives, base to tip.
    pub fn drives(&self) -> &[JointDrive] {
        &self.drives
    }

    /// Number of joints n.
    pub fn dof(&self) -> usize {
        self.drives.len()
    }

    /// The state at rest at link angles `q` (rad, n values) with the springs holding
    /// gravity: theta = q + g(q) / K.
    pub fn rest_state(&self, q: &[f64]) -> FlexibleState {
        let n = self.dof();
        let mut g = [0.0; MAX_DOF];
        self.robot.gravity_torques(q, &mut g[..n]);
        let theta: Vec<f64> = (0..n)
            .map(|j| q[j] + g[j] / self.drives[j].stiffness)
            .collect();
        FlexibleState::new(q, &vec![0.0; n], &theta, &vec![0.0; n])
    }

    /// Time derivative `dx` of the state vector `x` = (q, qd, theta, theta_d) under the
    /// motor torques `u` (N·m, link side).
    pub(crate) fn derivative(&self, x: &[f64], u: &[f64], dx: &mut [f64]) -> Result<()> {
        let n = self.dof();
        let (q, rest) = x.split_at(n);
        let (qd, rest) = rest.split_at(n);
        let (theta, theta_d) = rest.split_at(n);
        let mut spring = [0.0; MAX_DOF];
        for (j, d) in self.drives.iter().enumerate() {
            spring[j] = d.stiffness * (theta[j] - q[j]) + d.damping * (theta_d[j] - qd[j]);
        }
        let (dq, rest) = dx.split_at_mut(n);
        let (qdd, rest) = rest.split_at_mut(n);
        let (dtheta, theta_dd) = rest.split_at_mut(n);
        dq.copy_from_slice(qd);
        dtheta.copy_from_slice(theta_d);
        self.robot.forward_dynamics(q, qd, &spring[..n], qdd)?;
        for (j, d) in self.drives.iter().enumerate() {
            theta_dd[j] = (u[j] - spring[j]) / d.motor_inertia;
        }
        Ok(())
    }

    /// Total mechanical energy of `state`, J: link kinetic energy qd^T M(q) qd / 2, motor
    /// kinetic energy sum B theta_d^2 / 2, spring energy sum K (theta - q)^2 / 2 and the
    /// links' gravitational potential -sum m_i g . c_i (c_i the centres of mass). Without
    /// damping, friction and motor torques it is constant along the motion.
    pub fn energy(&self, state: &FlexibleState) -> f64 {
        let n = self.dof();
        let (q, qd) = (state.q(), state.qd());
        let mut m = vec![0.0; n * n];
        self.robot.mass_matrix(q, &mut m);
        let mut kinetic = 0.0;
        for i in 0..n {
            for j in 0..n {
                kinetic += 0.5 * qd[i] * m[i * n + j] * qd[j];
            }
        }
        let mut com = vec![[0.0; 3]; n];
        self.robot.com_positions(q, &mut com);
        let g = self.robot.gravity();
        let potential: f64 = self
            .robot
            .body_masses()
            .iter()
            .zip(&com)
            .map(|(m, c)| -m * (g[0] * c[0] + g[1] * c[1] + g[2] * c[2]))
            .sum();
        let drives: f64 = self
            .drives
            .iter()
            .enumerate()
            .map(|(j, d)| {
                let stretch = state.theta()[j] - q[j];
                0.5 * d.motor_inertia * state.theta_d()[j].powi(2)
                    + 0.5 * d.stiffness * stretch * stretch
            })
            .sum();
        kinetic + potential + drives
    }
}
