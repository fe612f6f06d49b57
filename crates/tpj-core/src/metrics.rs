//! Measurements of a trajectory at the servo rate, as a drive would see it: peak torque
//! and velocity per joint as fractions of their limits, peak acceleration and jerk
//! ([`Peaks`]), and the torque-rate statistics of Table III of the paper ([`Stats`]).
//!
//! Everything is computed on the servo cycles t_k = k dt, k = 0 .. M, of [`servo_times`]
//! (uniform intervals; t_M the first cycle at or after T, where the trajectory holds its
//! end state), with torques by RNEA ([`Trajectory::torque`]).
//!
//! Two jerks are reported. The *servo-rate* jerk is the difference of consecutive joint
//! accelerations divided by the sample interval: for a trajectory whose acceleration jumps
//! (the bang-bang baseline) this is the jerk the drive is commanded, and it grows as 1/dt;
//! for a jerk-limited trajectory it never exceeds the analytic jerk bound (mean value
//! theorem). The *analytic* jerk is qddd(t_k) of [`Trajectory::sample`] (Eq. 9 of the
//! paper), which is finite even where the acceleration jumps.

use crate::Trajectory;
use crate::constraints::Limits;
use crate::error::{Error, Result};
use crate::robot::MAX_DOF;

/// Smallest sampling period [`Stats::measure`] accepts, s.
pub const MIN_SAMPLE_PERIOD: f64 = 1e-6;
/// Largest sampling period [`Stats::measure`] accepts, s.
pub const MAX_SAMPLE_PERIOD: f64 = 1.0;

/// The servo cycles of an execution of a trajectory of `duration`: 0, dt, 2 dt, ..., up to
/// the first cycle at or after `duration` (that one is `duration` exactly when it lies
/// within 1e-12 of it). The intervals are uniform; a last cycle past the end samples the
/// end state the trajectory holds there. `dt` > 0 and `duration` >= 0 finite; the caller
/// keeps duration / dt to a number of samples it can afford (the CLI allows dt >= 1e-6 s).
pub fn servo_times(duration: f64, dt: f64) -> impl Iterator<Item = f64> {
    let steps = (duration / dt).ceil() as usize;
    let snap = move |t: f64| {
        if (t - duration).abs() <= 1e-12 * duration.max(1.0) {
            duration
        } else {
            t
        }
    };
    // A ratio a rounding above a whole number of periods: that whole number.
    let steps = if steps > 0 && snap((steps - 1) as f64 * dt) == duration {
        steps - 1
    } else {
        steps
    };
    (0..=steps).map(move |k| {
        let t = k as f64 * dt;
        if k == steps { snap(t) } else { t }
    })
}

/// Jerk chatter: summed over the joints, how many times a joint's analytic jerk jumps
/// from beyond +J/2 to beyond -J/2 (or back) between consecutive samples `dt` apart
/// ([`servo_times`]), J its limit in `jerk_max` (rad/s^3, one per joint). A plan that
/// rides its jerk limits changes sign between them over several samples; one whose
/// tracking answers every step with a jerk pulse swings at nearly every sample. Errors
/// name `jerk_max` (not one finite positive limit per joint) or `dt`
/// ([`check_sample_period`]).
pub fn jerk_swings(trajectory: &Trajectory, jerk_max: &[f64], dt: f64) -> Result<usize> {
    let n = trajectory.dof();
    crate::validate::length("jerk_max", jerk_max, n)?;
    crate::validate::positive("jerk_max", jerk_max)?;
    check_sample_period("dt", dt)?;
    let (mut jerk, mut previous) = ([0.0; MAX_DOF], [0.0; MAX_DOF]);
    let mut swings = 0;
    for (k, t) in servo_times(trajectory.duration(), dt).enumerate() {
        trajectory.sample(t, None, None, None, Some(&mut jerk[..n]));
        if k > 0 {
            swings += (0..n)
                .filter(|&j| {
                    let half = 0.5 * jerk_max[j];
                    jerk[j] * previous[j] < 0.0 && jerk[j].abs() > half && previous[j].abs() > half
                })
                .count();
        }
        previous = jerk;
    }
    Ok(swings)
}

/// Checks a sampling period: finite and in [[`MIN_SAMPLE_PERIOD`], [`MAX_SAMPLE_PERIOD`]]
/// s; the error names the argument `name`.
pub fn check_sample_period(name: &str, dt: f64) -> Result<()> {
    if dt.is_finite() && (MIN_SAMPLE_PERIOD..=MAX_SAMPLE_PERIOD).contains(&dt) {
        Ok(())
    } else {
        Err(Error::invalid(
            name,
            format!("must be in [{MIN_SAMPLE_PERIOD:e}, {MAX_SAMPLE_PERIOD}] s, got {dt}"),
        ))
    }
}

/// Most samples [`Stats::measure`] takes: about 28 hours of trajectory at 1 kHz, a minute
/// or two of computing. A longer trajectory or a finer `dt` is refused rather than left to
/// run for days.
pub const MAX_SAMPLES: f64 = 1e8;

/// Checks that sampling `duration` every `dt` takes at most [`MAX_SAMPLES`] samples; the
/// error names the argument `name`.
pub fn check_sample_count(name: &str, duration: f64, dt: f64) -> Result<()> {
    let samples = duration / dt;
    if samples <= MAX_SAMPLES {
        Ok(())
    } else {
        Err(Error::invalid(
            name,
            format!(
                "samples the trajectory of {duration} s {samples:.3e} times, more than \
                 {MAX_SAMPLES:e}: use a larger sampling period"
            ),
        ))
    }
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
    ///
    /// `dt` > 0 finite and `limits` of `trajectory.dof()` values each are the caller's to
    /// ensure; [`Stats::measure`] checks them and measures these peaks too.
    pub fn measure(trajectory: &Trajectory, limits: &Limits, dt: f64) -> Peaks {
        Stats::sample(trajectory, limits, None, dt).peaks
    }
}

/// Per-joint statistics of a trajectory sampled every `dt`, as in Table III of the paper
/// (RMS torque rate and integrated squared torque rate), with the [`Peaks`] of the same
/// samples.
///
/// With the servo cycles t_0 = 0 < t_1 < ... < t_M ([`servo_times`]: t_M the first at or
/// after T), h_k = t_{k+1} - t_k (dt, but for a last cycle that lands exactly on T) and
/// tau_k = tau(t_k) by RNEA, the torque rate on interval k is the finite difference
/// taudot_k = (tau_{k+1} - tau_k) / h_k (N·m/s), and per joint
///
/// - RMS torque rate = sqrt((1/M) sum_k taudot_k^2), N·m/s (the mean over the M
///   intervals; RMS^2 M dt = ISTR where the intervals are all dt);
/// - ISTR = sum_k taudot_k^2 h_k, N^2·m^2/s (the integral of taudot^2 over the cycles).
///
/// The cycles past the motion see its end state, at rest for a rest-to-rest plan: the
/// step from a braking torque to the static one at T counts like any other switch.
///
/// Where the torque jumps (a bang-bang profile switching), taudot_k ~ jump / dt, so both
/// grow without bound as dt shrinks; for a trajectory with continuous torque (bounded
/// jerk) they converge to the integrals of the true torque rate.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Stats {
    /// Peaks of the same samples (servo-rate jerk in `peaks.jerk_abs`).
    pub peaks: Peaks,
    /// Duration T of the trajectory, s.
    pub duration: f64,
    /// Wall-clock planning time recorded by `plan` ([`Trajectory::timing`]`.total`), s;
    /// 0 for a trajectory not built by `plan`.
    pub planning_time: f64,
    /// Per joint, RMS of the finite-difference torque rate over the sample intervals,
    /// N·m/s. 0 when there is no interval (T = 0).
    pub rms_torque_rate: Vec<f64>,
    /// Per joint, the integrated squared torque rate sum_k taudot_k^2 h_k, N^2·m^2/s.
    pub istr: Vec<f64>,
    /// Per joint, peak analytic jerk |qddd(t_k)| over the samples, rad/s^3.
    pub jerk_abs: Vec<f64>,
    /// Per joint, `jerk_abs / jerk_max`; `None` when no jerk limit was given.
    pub jerk_fraction: Option<Vec<f64>>,
}

impl Stats {
    /// Samples `trajectory` every `dt` (see [`servo_times`]); `limits` give the torque
    /// and velocity fractions, `jerk_max` (rad/s^3, one per joint, optional) the jerk
    /// fractions.
    ///
    /// Errors ([`Error::InvalidArgument`]): `dt` not finite or outside [1e-6, 1] s, or
    /// more than [`MAX_SAMPLES`] samples (naming `dt`), a `limits` array or `jerk_max` without one value per joint, a
    /// `jerk_max` value not finite and > 0. Allocates only the returned vectors.
    pub fn measure(
        trajectory: &Trajectory,
        limits: &Limits,
        jerk_max: Option<&[f64]>,
        dt: f64,
    ) -> Result<Stats> {
        check_sample_period("dt", dt)?;
        check_sample_count("dt", trajectory.duration(), dt)?;
        let n = trajectory.dof();
        for (name, v) in [
            ("tau_min", &limits.tau_min),
            ("tau_max", &limits.tau_max),
            ("qd_max", &limits.qd_max),
        ] {
            crate::validate::length(name, v, n)?;
        }
        if let Some(jerk_max) = jerk_max {
            crate::validate::length("jerk_max", jerk_max, n)?;
            crate::validate::positive("jerk_max", jerk_max)?;
        }
        Ok(Stats::sample(trajectory, limits, jerk_max, dt))
    }

    /// The one sampling loop behind [`Stats::measure`] and [`Peaks::measure`]; arguments
    /// as checked by `measure`.
    fn sample(
        trajectory: &Trajectory,
        limits: &Limits,
        jerk_max: Option<&[f64]>,
        dt: f64,
    ) -> Stats {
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
        let mut sum_rate2 = vec![0.0; n];
        let mut istr = vec![0.0; n];
        let mut jerk_abs = vec![0.0; n];
        // The current and the previous sample, on the stack (dof <= MAX_DOF).
        let [mut qd, mut qddd] = [[0.0; MAX_DOF]; 2];
        let [mut qdd, mut qdd_prev, mut tau, mut tau_prev] = [[0.0; MAX_DOF]; 4];
        let mut t_prev = f64::NAN;
        let mut intervals = 0usize;
        for t in servo_times(trajectory.duration(), dt) {
            trajectory.sample(
                t,
                None,
                Some(&mut qd[..n]),
                Some(&mut qdd[..n]),
                Some(&mut qddd[..n]),
            );
            trajectory.torque(t, &mut tau[..n]);
            let h = t - t_prev; // NaN at the first sample
            let interval = p.samples > 0 && h > 0.0;
            for j in 0..n {
                p.tau_abs[j] = p.tau_abs[j].max(tau[j].abs());
                p.tau_fraction[j] = p.tau_fraction[j].max(limit_fraction(
                    tau[j],
                    limits.tau_min[j],
                    limits.tau_max[j],
                ));
                p.qd_fraction[j] = p.qd_fraction[j].max(qd[j].abs() / limits.qd_max[j]);
                p.qdd_abs[j] = p.qdd_abs[j].max(qdd[j].abs());
                jerk_abs[j] = f64::max(jerk_abs[j], qddd[j].abs());
                if interval {
                    p.jerk_abs[j] = p.jerk_abs[j].max((qdd[j] - qdd_prev[j]).abs() / h);
                    let rate = (tau[j] - tau_prev[j]) / h;
                    sum_rate2[j] += rate * rate;
                    istr[j] += rate * rate * h;
                }
            }
            if interval {
                intervals += 1;
            }
            std::mem::swap(&mut qdd, &mut qdd_prev);
            std::mem::swap(&mut tau, &mut tau_prev);
            t_prev = t;
            p.samples += 1;
        }
        let rms_torque_rate = sum_rate2
            .iter()
            .map(|&s| {
                if intervals > 0 {
                    (s / intervals as f64).sqrt()
                } else {
                    0.0
                }
            })
            .collect();
        let jerk_fraction =
            jerk_max.map(|m| jerk_abs.iter().zip(m).map(|(&a, &l)| a / l).collect());
        Stats {
            peaks: p,
            duration: trajectory.duration(),
            planning_time: trajectory.timing().total,
            rms_torque_rate,
            istr,
            jerk_abs,
            jerk_fraction,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::{check_sample_period, servo_times};

    #[test]
    fn servo_times_are_uniform_cycles_up_to_the_first_at_or_after_the_end() {
        let t: Vec<f64> = servo_times(0.0025, 0.001).collect();
        assert_eq!(t, vec![0.0, 0.001, 0.002, 0.003]);
        let t: Vec<f64> = servo_times(0.003, 0.001).collect();
        assert_eq!(t.len(), 4);
        assert_eq!(*t.last().unwrap(), 0.003);
        // A duration a rounding off a whole number of periods ends on it exactly.
        for duration in [0.3, 0.7, 1.1, 3.0000000000000004, 2.9999999999999996] {
            let t: Vec<f64> = servo_times(duration, 0.1).collect();
            assert_eq!(*t.last().unwrap(), duration, "{duration}: {t:?}");
            assert!(t[t.len() - 2] < duration - 0.05, "{duration}: {t:?}");
        }
        assert_eq!(servo_times(0.0, 0.001).collect::<Vec<_>>(), vec![0.0]);
    }

    #[test]
    fn sample_periods_outside_the_range_are_rejected_by_name() {
        assert!(check_sample_period("dt", 1e-6).is_ok());
        assert!(check_sample_period("dt", 1.0).is_ok());
        for bad in [0.0, -1e-3, 9e-7, 1.5, f64::NAN, f64::INFINITY] {
            let e = check_sample_period("options->dt", bad)
                .unwrap_err()
                .to_string();
            assert!(e.contains("options->dt"), "{e}");
        }
    }
}
