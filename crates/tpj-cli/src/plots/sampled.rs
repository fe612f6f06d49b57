//! A trajectory sampled at the servo rate, per joint, as the plots over time show it.

use tpj_core::Trajectory;
use tpj_core::constraints::Limits;
use tpj_core::metrics::{limit_fraction, servo_times};

/// The (t in s, value) points of one joint.
pub type Series = Vec<(f64, f64)>;

/// Per-joint series of one trajectory on the samples of [`servo_times`].
pub struct Sampled {
    /// tau / tau_max where tau >= 0, tau / |tau_min| where tau < 0 (signed, 1 = limit).
    pub torque: Vec<Series>,
    /// Servo-rate jerk (qdd(t_k+1) - qdd(t_k)) / (t_k+1 - t_k) over jerk_max, at the
    /// middle of each sample interval.
    pub jerk: Vec<Series>,
    /// Joint velocity, rad/s.
    pub velocity: Vec<Series>,
    /// Joint acceleration, rad/s^2.
    pub acceleration: Vec<Series>,
}

impl Sampled {
    /// Samples `trajectory` every `dt` s; `limits` and `jerk_max` (rad/s^3) normalize.
    pub fn new(trajectory: &Trajectory, limits: &Limits, jerk_max: &[f64], dt: f64) -> Sampled {
        let n = trajectory.dof();
        let series = || vec![Vec::new(); n];
        let mut out = Sampled {
            torque: series(),
            jerk: series(),
            velocity: series(),
            acceleration: series(),
        };
        let (mut qd, mut qdd, mut tau) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        let mut previous: Option<(f64, Vec<f64>)> = None;
        for t in servo_times(trajectory.duration(), dt) {
            trajectory.sample(t, None, Some(&mut qd), Some(&mut qdd), None);
            trajectory.torque(t, &mut tau);
            for j in 0..n {
                let fraction = limit_fraction(tau[j], limits.tau_min[j], limits.tau_max[j]);
                out.torque[j].push((t, fraction.copysign(tau[j])));
                out.velocity[j].push((t, qd[j]));
                out.acceleration[j].push((t, qdd[j]));
            }
            if let Some((t0, qdd0)) = &previous
                && t > *t0
            {
                for j in 0..n {
                    let rate = (qdd[j] - qdd0[j]) / (t - t0);
                    out.jerk[j].push((0.5 * (t0 + t), rate / jerk_max[j]));
                }
            }
            previous = Some((t, qdd.clone()));
        }
        out
    }
}
