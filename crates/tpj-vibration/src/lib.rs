//! Residual vibration by simulation: a planned trajectory executed by a flexible-joint
//! model of the arm under a servo loop, and the end effector's motion after the plan ends.
//!
//! - [`model`]: the arm with a motor, spring and damper at every joint
//!   ([`FlexibleJointModel`], [`JointDrive`], defaults in [`INDUSTRIAL6_DRIVES`]);
//! - [`servo`]: the motor-side PD loop with velocity and torque feedforward
//!   ([`MotorServo`]);
//! - [`rk4`]: the fixed-step RK4 integration of the continuous dynamics;
//! - [`vibration`]: the residual-vibration summary ([`ResidualVibration`]).
//!
//! [`simulate`] starts the arm at rest at the path's start (springs holding gravity), runs
//! the servo every `servo_period` with its torques held over the period, integrates the
//! dynamics with RK4 at `step`, through the motion of duration T and a settle period after
//! it with the reference held at the end pose, and records every servo instant. The end
//! effector position is the forward kinematics of the link angles ([`Robot::tip_pose`]).

pub mod model;
pub mod rk4;
pub mod servo;
pub mod vibration;

pub use model::{FlexibleJointModel, FlexibleState, INDUSTRIAL6_DRIVES, JointDrive};
pub use servo::MotorServo;
pub use vibration::{ResidualVibration, SETTLING_BAND};

use rk4::Rk4;
use servo::Reference;
use tpj_core::error::{Error, Result};
use tpj_core::robot::MAX_DOF;
use tpj_core::{Robot, Trajectory};

/// Options of [`simulate`].
#[derive(Debug, Clone, PartialEq)]
pub struct SimOptions {
    /// Servo period, s: the controller runs and its output is held this long (default
    /// 1 ms).
    pub servo_period: f64,
    /// Integration step, s; divides the servo period into a whole number of steps
    /// (default 0.1 ms).
    pub step: f64,
    /// Time simulated after the end of the motion, s, >= 0 (default 1 s).
    pub settle: f64,
    /// Half-width of the settling band, m (default [`SETTLING_BAND`], 0.5 mm).
    pub band: f64,
    /// Servo loop bandwidth, Hz (default 10 Hz; see [`MotorServo::from_bandwidth`]).
    pub bandwidth: f64,
    /// Servo loop damping ratio (default 1, critically damped).
    pub damping_ratio: f64,
}

impl Default for SimOptions {
    fn default() -> Self {
        SimOptions {
            servo_period: 1e-3,
            step: 1e-4,
            settle: 1.0,
            band: SETTLING_BAND,
            bandwidth: 10.0,
            damping_ratio: 1.0,
        }
    }
}

/// A simulated execution: the state at every servo instant t_k = k servo_period from 0
/// to T + settle, and its residual vibration.
#[derive(Debug, Clone, PartialEq)]
pub struct Simulation {
    /// Duration T of the planned motion, s.
    pub duration: f64,
    /// Sample times, s.
    pub time: Vec<f64>,
    /// Link angles q at every sample, rad, row-major (samples x dof).
    pub q: Vec<f64>,
    /// Motor angles theta (link side) at every sample, rad, row-major (samples x dof).
    pub theta: Vec<f64>,
    /// End-effector (tip link origin) position at every sample, base frame, m.
    pub tip: Vec<[f64; 3]>,
    /// Final commanded tip position (at the planned end pose), m.
    pub tip_target: [f64; 3],
    /// Distance of the tip from `tip_target` at every sample, m.
    pub deviation: Vec<f64>,
    /// The residual vibration after T.
    pub residual: ResidualVibration,
}

/// Executes `trajectory` on `model` under the servo of `options` and measures the residual
/// vibration after it (see the module documentation).
///
/// Errors ([`Error::InvalidArgument`] naming the option): a servo period, step or band not
/// finite and > 0, a step that does not divide the servo period, a settle time not finite
/// and >= 0, a bad bandwidth or damping ratio, a trajectory for a different number of
/// joints; [`Error::Solver`] if the integration diverges or M(q) is singular.
pub fn simulate(
    model: &FlexibleJointModel,
    trajectory: &Trajectory,
    options: &SimOptions,
) -> Result<Simulation> {
    let n = model.dof();
    if trajectory.dof() != n {
        return Err(Error::invalid(
            "trajectory",
            format!("has {} joints but the model has {n}", trajectory.dof()),
        ));
    }
    let substeps = options.substeps()?;
    let robot = model.robot();
    let end = trajectory.duration();
    let mut q_end = [0.0; MAX_DOF];
    trajectory.sample(end, Some(&mut q_end[..n]), None, None, None);
    let mut g_end = [0.0; MAX_DOF];
    robot.gravity_torques(&q_end[..n], &mut g_end[..n]);
    let tip_target = tip_position(robot, &q_end[..n]);
    let mut q0 = [0.0; MAX_DOF];
    trajectory.sample(0.0, Some(&mut q0[..n]), None, None, None);
    let servo =
        MotorServo::from_bandwidth(model, &q0[..n], options.bandwidth, options.damping_ratio)?;
    let mut state = model.rest_state(&q0[..n]);
    let mut rk4 = Rk4::new(n);
    let h = options.servo_period / substeps as f64;
    let ticks = ((end + options.settle) / options.servo_period).ceil() as usize;
    let mut sim = Simulation {
        duration: end,
        time: Vec::with_capacity(ticks + 1),
        q: Vec::with_capacity((ticks + 1) * n),
        theta: Vec::with_capacity((ticks + 1) * n),
        tip: Vec::with_capacity(ticks + 1),
        tip_target,
        deviation: Vec::with_capacity(ticks + 1),
        residual: ResidualVibration::measure(&[], &[], 0.0, options.band),
    };
    let [mut q, mut qd, mut qdd, mut tau, mut u] = [[0.0; MAX_DOF]; 5];
    for k in 0..=ticks {
        let t = k as f64 * options.servo_period;
        let tip = tip_position(robot, state.q());
        sim.time.push(t);
        sim.q.extend_from_slice(state.q());
        sim.theta.extend_from_slice(state.theta());
        sim.tip.push(tip);
        sim.deviation.push(distance(&tip, &tip_target));
        if k == ticks {
            break;
        }
        let reference = if t < end {
            trajectory.sample(
                t,
                Some(&mut q[..n]),
                Some(&mut qd[..n]),
                Some(&mut qdd[..n]),
                None,
            );
            trajectory.torque(t, &mut tau[..n]);
            Reference {
                q: &q[..n],
                qd: &qd[..n],
                qdd: &qdd[..n],
                tau: &tau[..n],
            }
        } else {
            // At rest at the end pose from T on.
            Reference {
                q: &q_end[..n],
                qd: &[0.0; MAX_DOF][..n],
                qdd: &[0.0; MAX_DOF][..n],
                tau: &g_end[..n],
            }
        };
        servo.torque(model, &reference, &state, &mut u[..n]);
        for _ in 0..substeps {
            rk4.step(model, &mut state, &u[..n], h)?;
        }
    }
    sim.residual = ResidualVibration::measure(&sim.time, &sim.deviation, end, options.band);
    Ok(sim)
}

impl SimOptions {
    /// Checks the options; returns the number of integration steps per servo period.
    fn substeps(&self) -> Result<usize> {
        for (name, v) in [
            ("servo_period", self.servo_period),
            ("step", self.step),
            ("band", self.band),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(Error::invalid(
                    name,
                    format!("must be finite and > 0, got {v}"),
                ));
            }
        }
        if !(self.settle.is_finite() && self.settle >= 0.0) {
            return Err(Error::invalid(
                "settle",
                format!("must be finite and >= 0 s, got {}", self.settle),
            ));
        }
        let ratio = self.servo_period / self.step;
        let substeps = ratio.round();
        if substeps < 1.0 || (ratio - substeps).abs() > 1e-9 * ratio {
            return Err(Error::invalid(
                "step",
                format!(
                    "must divide the servo period {} s into a whole number of steps, got {} s",
                    self.servo_period, self.step
                ),
            ));
        }
        Ok(substeps as usize)
    }
}

/// Tip link origin at link angles `q`, base frame, m.
fn tip_position(robot: &Robot, q: &[f64]) -> [f64; 3] {
    let pose = robot.tip_pose(q);
    [pose[0][3], pose[1][3], pose[2][3]]
}

fn distance(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}
