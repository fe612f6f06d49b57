//! The controlled stop along the path: instead of streaming the trajectory at time
//! `tau = t`, the executor lets trajectory time advance at a rate `r(t)` that goes
//! smoothly from 1 to 0 over the ramp time `T_r`:
//!
//! r(u) = 1 - (10u³ - 15u⁴ + 6u⁵),  u = (t - t_0) / T_r in [0, 1]
//!
//! so `r(0) = 1`, `r(1) = 0` and `r'`, `r''` vanish at both ends: the commanded motion
//! stays on the path, and joint velocity, acceleration and jerk stay continuous and
//! bounded (|r'| <= 1.875 / T_r, |r''| <= 5.78 / T_r²). With q(τ) the trajectory,
//! q̇ = q'(τ) r, q̈ = q''(τ) r² + q'(τ) ṙ, and the jerk adds 3 q'' r ṙ + q' r̈. The
//! trajectory advances `T_r / 2` of its own time during the ramp (and stops early, at
//! rest, if it reaches its end).

use tpj_core::trajectory::PathState;

/// A stop ramp that starts at trajectory time `tau_start` and lasts `duration` s.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StopRamp {
    tau_start: f64,
    duration: f64,
}

/// Trajectory time and its rate of advance at one instant of a ramp.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RampPoint {
    /// Trajectory time, s.
    pub tau: f64,
    /// dτ/dt (1 at the start, 0 at the end).
    pub rate: f64,
    /// d²τ/dt², 1/s.
    pub rate_d: f64,
    /// d³τ/dt³, 1/s².
    pub rate_dd: f64,
}

impl StopRamp {
    /// A ramp from trajectory time `tau_start` over `duration` s (> 0).
    pub fn new(tau_start: f64, duration: f64) -> StopRamp {
        StopRamp {
            tau_start,
            duration,
        }
    }

    /// The ramp `elapsed` s after its start; clamped to the end (rate 0) beyond it.
    pub fn at(&self, elapsed: f64) -> RampPoint {
        let d = self.duration;
        let u = (elapsed / d).clamp(0.0, 1.0);
        let (u2, u3) = (u * u, u * u * u);
        RampPoint {
            // ∫ r: u - 2.5u⁴ + 3u⁵ - u⁶, scaled by the duration.
            tau: self.tau_start + d * (u - u3 * u * (2.5 - 3.0 * u + u2)),
            rate: 1.0 - u3 * (10.0 - 15.0 * u + 6.0 * u2),
            rate_d: -30.0 * u2 * (1.0 - u) * (1.0 - u) / d,
            rate_dd: -60.0 * u * (1.0 - 3.0 * u + 2.0 * u2) / (d * d),
        }
    }

    /// True once `elapsed` reaches the end of the ramp.
    pub fn finished(&self, elapsed: f64) -> bool {
        elapsed >= self.duration
    }
}

impl RampPoint {
    /// The path state seen in real time when the trajectory's path state at `self.tau`
    /// is `at_tau` and trajectory time advances at this point's rate (chain rule).
    pub fn compose(&self, at_tau: &PathState) -> PathState {
        let (r, rd, rdd) = (self.rate, self.rate_d, self.rate_dd);
        PathState {
            s: at_tau.s,
            sd: at_tau.sd * r,
            sdd: at_tau.sdd * r * r + at_tau.sd * rd,
            sddd: at_tau.sddd * r * r * r + 3.0 * at_tau.sdd * r * rd + at_tau.sd * rdd,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rate_goes_from_one_to_zero_with_its_derivatives_vanishing_at_both_ends() {
        let ramp = StopRamp::new(2.0, 0.2);
        let start = ramp.at(0.0);
        assert_eq!(
            (start.tau, start.rate, start.rate_d, start.rate_dd),
            (2.0, 1.0, 0.0, 0.0)
        );
        let end = ramp.at(0.2);
        assert!((end.tau - 2.1).abs() < 1e-12, "advances T_r / 2");
        assert_eq!((end.rate, end.rate_d), (0.0, 0.0));
        assert!(end.rate_dd.abs() < 1e-9);
        assert_eq!(ramp.at(5.0), end);
        assert!(!ramp.finished(0.1999) && ramp.finished(0.2));
    }

    #[test]
    fn derivatives_match_finite_differences_and_stay_within_the_documented_bounds() {
        let d = 0.3;
        let ramp = StopRamp::new(0.0, d);
        let h = 1e-6;
        let mut max_rd = 0.0f64;
        let mut max_rdd = 0.0f64;
        for i in 1..300 {
            let t = d * f64::from(i) / 300.0;
            let (a, p, b) = (ramp.at(t - h), ramp.at(t), ramp.at(t + h));
            assert!(((b.tau - a.tau) / (2.0 * h) - p.rate).abs() < 1e-6);
            assert!(((b.rate - a.rate) / (2.0 * h) - p.rate_d).abs() < 1e-4);
            assert!(((b.rate_d - a.rate_d) / (2.0 * h) - p.rate_dd).abs() < 1e-2);
            assert!((0.0..=1.0).contains(&p.rate));
            max_rd = max_rd.max(p.rate_d.abs());
            max_rdd = max_rdd.max(p.rate_dd.abs());
        }
        assert!(max_rd <= 1.875 / d + 1e-9);
        assert!(max_rdd <= 5.78 / (d * d));
    }

    #[test]
    fn composing_applies_the_chain_rule() {
        let p = RampPoint {
            tau: 1.0,
            rate: 0.5,
            rate_d: -2.0,
            rate_dd: 3.0,
        };
        let s = PathState {
            s: 0.7,
            sd: 2.0,
            sdd: 4.0,
            sddd: 8.0,
        };
        let c = p.compose(&s);
        assert_eq!(c.s, 0.7);
        assert_eq!(c.sd, 1.0);
        assert_eq!(c.sdd, 4.0 * 0.25 + 2.0 * -2.0);
        assert_eq!(c.sddd, 8.0 * 0.125 + 3.0 * 4.0 * 0.5 * -2.0 + 2.0 * 3.0);
    }
}
