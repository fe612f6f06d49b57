//! Residual vibration after a motion ends, as in Table V of the paper: how far the end
//! effector strays from its final commanded position after the motion's duration T, and
//! when it enters a band around it for good.

/// Half-width of the settling band of the paper's Table V (±0.5 mm), m.
pub const SETTLING_BAND: f64 = 0.5e-3;

/// The residual vibration of one simulated motion, measured on the samples at t >= T
/// (T the planned duration) of the end effector's distance d(t) (m) from its final
/// commanded position.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct ResidualVibration {
    /// RMS of d(t) over the samples from T to the end of the settle period, m.
    pub rms: f64,
    /// Largest d(t) from T on, m.
    pub peak: f64,
    /// Half-width of the settling band, m.
    pub band: f64,
    /// Time after T after which d(t) stays within the band, s: the first sample of the
    /// last run of samples inside it, minus T (0 if d never leaves the band after T).
    /// `None` when the last sample is still outside (not settled within the settle period).
    pub settling_time: Option<f64>,
}

impl ResidualVibration {
    /// Measures the samples `(time, distance)` (s, m; time increasing) from `end` (T, s)
    /// on against a band of half-width `band` (m). No sample at or after T gives zeros
    /// and a settling time of 0.
    pub fn measure(time: &[f64], distance: &[f64], end: f64, band: f64) -> ResidualVibration {
        let first = time.partition_point(|&t| t < end);
        let (time, distance) = (&time[first..], &distance[first..]);
        let peak = distance.iter().copied().fold(0.0, f64::max);
        let rms = if distance.is_empty() {
            0.0
        } else {
            (distance.iter().map(|d| d * d).sum::<f64>() / distance.len() as f64).sqrt()
        };
        let settling_time = match distance.iter().rposition(|&d| d > band) {
            None => Some(0.0),
            Some(k) if k + 1 < time.len() => Some(time[k + 1] - end),
            Some(_) => None,
        };
        ResidualVibration {
            rms,
            peak,
            band,
            settling_time,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::ResidualVibration;

    #[test]
    fn settling_time_is_the_start_of_the_last_run_inside_the_band() {
        let time = [0.0, 1.0, 2.0, 3.0, 4.0, 5.0];
        let d = [9.0, 2.0, 0.5, 3.0, 0.5, 0.2];
        let r = ResidualVibration::measure(&time, &d, 1.0, 1.0);
        assert_eq!(r.settling_time, Some(3.0));
        assert_eq!(r.peak, 3.0);
        let rms = ((4.0 + 0.25 + 9.0 + 0.25 + 0.04) / 5.0f64).sqrt();
        assert!((r.rms - rms).abs() < 1e-15);
        let never = ResidualVibration::measure(&time, &[0.0, 0.0, 0.0, 0.0, 0.0, 2.0], 1.0, 1.0);
        assert_eq!(never.settling_time, None);
        let inside = ResidualVibration::measure(&time, &[5.0, 0.1, 0.1, 0.1, 0.1, 0.1], 1.0, 1.0);
        assert_eq!(inside.settling_time, Some(0.0));
    }
}
