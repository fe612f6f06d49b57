//! Measurements of a trajectory at the servo rate, as a drive would see it: peak torque
//! and velocity per joint as fractions of their limits, peak acceleration and jerk.
//!
//! Jerk is measured as the difference of consecutive joint accelerations divided by the
//! servo period: for a trajectory whose acceleration jumps (the bang-bang baseline) this
//! is the jerk the drive is commanded; for a jerk-limited trajectory it never exceeds the
//! analytic jerk bound (mean value theorem).

use crate::Trajectory;
use crate::constraints::Limits;

/// Sample times 0, dt, 2 dt, ... up to and including exactly `duration` (the last interval
/// may be shorter than dt). `dt` > 0 and `duration` >= 0 finite; the caller keeps
/// duration / dt to a number of samples it can afford (the CLI allows dt >= 1e-6 s).
pub fn servo_times(duration: f64, dt: f64) -> impl Iterator<Item = f64> {
    let full = (duration / dt).floor() as usize;
    let last_is_grid = (full as f64 * dt - duration).abs() <= 1e-12 * duration.max(1.0);
    let steps = if last_is_grid { full } else { full + 1 };
    (0..=steps).map(move |k| if k == steps { duration } else { k as f64 * dt })
}

/// The fraction of a two-sided limit [lo, hi] (lo < 0 < hi) that `v` uses.
pub fn limit_fraction(v: f64, lo: f64, hi: f64) -> f64 {
    if v >= 0.0 { v / hi } else { v / lo }
}

/// Per-joint peaks of a trajectory sampled every `dt`.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Peaks {
    /// Sampling period, s.
    pub dt: f64,
    /// Number of samples.
    pub samples: usize,
    /// Peak |tau|, N·m.
    pub tau_abs: Vec<f64>,
    /// Peak of tau / tau_max (tau >= 0) or tau / tau_min (tau < 0): 1 = at the limit.
    pub tau_fraction: Vec<f64>,
    /// Peak |qd| / qd_max.
    pub qd_fraction: Vec<f64>,
    /// Peak |qdd|, rad/s^2.
    pub qdd_abs: Vec<f64>,
    /// Peak servo-rate jerk |qdd(t_k+1) - qdd(t_k)| / (t_k+1 - t_k), rad/s^3.
    pub jerk_abs: Vec<f64>,
}

impl Peaks {
    /// Samples `trajectory` every `dt` (see [`servo_times`]) against `limits`.
    pub fn measure(trajectory: &Trajectory, limits: &Limits, dt: f64) -> Peaks {
        let n = trajectory.dof();
        let mut p = Peaks {
            dt,
            samples: 0,
            tau_abs: vec![0.0; n],
            tau_fraction: vec![0.0; n],
            qd_fraction: vec![0.0; n],
            qdd_abs: vec![0.0; n],
            jerk_abs: vec![0.0; n],
        };
        let (mut qd, mut qdd, mut qdd_prev, mut tau) =
            (vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        let mut t_prev = f64::NAN;
        for t in servo_times(trajectory.duration(), dt) {
            trajectory.sample(t, None, Some(&mut qd), Some(&mut qdd), None);
            trajectory.torque(t, &mut tau);
            for j in 0..n {
                p.tau_abs[j] = p.tau_abs[j].max(tau[j].abs());
                p.tau_fraction[j] = p.tau_fraction[j].max(limit_fraction(
                    tau[j],
                    limits.tau_min[j],
                    limits.tau_max[j],
                ));
                p.qd_fraction[j] = p.qd_fraction[j].max(qd[j].abs() / limits.qd_max[j]);
                p.qdd_abs[j] = p.qdd_abs[j].max(qdd[j].abs());
                if p.samples > 0 && t > t_prev {
                    p.jerk_abs[j] = p.jerk_abs[j].max((qdd[j] - qdd_prev[j]).abs() / (t - t_prev));
                }
            }
            std::mem::swap(&mut qdd, &mut qdd_prev);
            t_prev = t;
            p.samples += 1;
        }
        p
    }
}

#[cfg(test)]
mod tests {
    use super::servo_times;

    #[test]
    fn servo_times_end_exactly_at_the_duration() {
        let t: Vec<f64> = servo_times(0.0025, 0.001).collect();
        assert_eq!(t, vec![0.0, 0.001, 0.002, 0.0025]);
        let t: Vec<f64> = servo_times(0.003, 0.001).collect();
        assert_eq!(t.len(), 4);
        assert_eq!(*t.last().unwrap(), 0.003);
        assert_eq!(servo_times(0.0, 0.001).collect::<Vec<_>>(), vec![0.0]);
    }
}
