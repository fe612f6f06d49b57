//! Starting from where the arm actually is. Before anything is enabled, every joint's
//! actual position must be within the start tolerance of the trajectory's start, or the
//! execution is refused. Within it, the remaining difference δ is blended out of the
//! commands over the start blend time `T_b`:
//!
//! q_cmd(t) = q(t) + δ · (1 - w(t / T_b)),  w(u) = 10u³ - 15u⁴ + 6u⁵ (u clamped to [0, 1])
//!
//! where δ is the target each drive held while it was enabled (its actual position on
//! reaching Operation enabled) minus the start, checked against the tolerance again
//! together with the actual positions just before streaming; so the first command
//! equals the held target (nothing jumps) and the correction's velocity, acceleration
//! and jerk are bounded by |δ| times 1.875 / T_b, 5.78 / T_b² and 60 / T_b³.

/// The first joint farther than `tolerance` from its start: `(joint, actual, expected)`.
pub fn first_mismatch(actual: &[f64], start: &[f64], tolerance: f64) -> Option<(usize, f64, f64)> {
    actual
        .iter()
        .zip(start)
        .enumerate()
        .find(|(_, (a, s))| (*a - *s).abs() > tolerance || !a.is_finite())
        .map(|(j, (&a, &s))| (j, a, s))
}

/// The weight of the start difference `elapsed` s after the first streamed sample: 1 at
/// the start, 0 from `blend_time` on (0 immediately when `blend_time` is 0).
pub fn blend_weight(elapsed: f64, blend_time: f64) -> f64 {
    if blend_time <= 0.0 {
        return 0.0;
    }
    let u = (elapsed / blend_time).clamp(0.0, 1.0);
    1.0 - u * u * u * (10.0 - 15.0 * u + 6.0 * u * u)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_first_joint_beyond_the_tolerance_is_named() {
        let start = [0.0, 1.0, 2.0];
        assert_eq!(first_mismatch(&[0.005, 1.0, 2.0], &start, 0.01), None);
        assert_eq!(
            first_mismatch(&[0.0, 1.2, 2.5], &start, 0.01),
            Some((1, 1.2, 1.0))
        );
        assert_eq!(
            first_mismatch(&[f64::NAN, 1.0, 2.0], &start, 0.01).map(|m| m.0),
            Some(0)
        );
    }

    #[test]
    fn the_blend_weight_goes_smoothly_from_one_to_zero() {
        assert_eq!(blend_weight(0.0, 0.1), 1.0);
        assert_eq!(blend_weight(0.1, 0.1), 0.0);
        assert_eq!(blend_weight(1.0, 0.1), 0.0);
        assert!((blend_weight(0.05, 0.1) - 0.5).abs() < 1e-12);
        assert_eq!(blend_weight(0.0, 0.0), 0.0);
    }
}
