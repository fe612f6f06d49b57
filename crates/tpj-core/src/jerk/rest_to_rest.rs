//! The rest-to-rest motion over the whole path under one path jerk bound alone: +j, -j,
//! -j, +j for a quarter of its duration each, the fastest such motion. Its duration sets
//! the sweeps' budgets on short moves (`super::refine`), and its profile caps the convex
//! reference's first linearization point (`super::convex`).

use crate::Path;

/// The path jerk that the tightest jerk limit allows where the path moves fastest in s
/// (1/s^3): min_j J_j / max |q'_j(s)| over the points `grid`, state terms aside.
fn uniform_path_jerk(path: &Path, grid: &[f64], jerk_max: &[f64]) -> f64 {
    let mut dq = vec![0.0; path.dof()];
    let mut dq_max = 0.0f64;
    for &s in grid {
        path.eval(s, None, Some(&mut dq), None, None);
        dq_max = dq.iter().fold(dq_max, |m, d| m.max(d.abs()));
    }
    let j_min = jerk_max.iter().copied().fold(f64::INFINITY, f64::min);
    j_min / dq_max.max(f64::MIN_POSITIVE)
}

/// The motion over a path length `length` (> 0) from rest to rest under the path jerk
/// bound `jerk` (1/s^3, > 0). With q = T / 4 it covers j q^3 / 6 in its first quarter and
/// half the length, j q^3, in the first two; the second half mirrors the first.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct RestToRest {
    length: f64,
    jerk: f64,
}

impl RestToRest {
    #[cfg(test)]
    fn new(length: f64, jerk: f64) -> RestToRest {
        RestToRest { length, jerk }
    }

    /// The motion over the whole of `path` under its uniform path jerk, the largest |q'|
    /// taken at the points `grid` (the planning grid).
    pub(crate) fn along(path: &Path, grid: &[f64], jerk_max: &[f64]) -> RestToRest {
        RestToRest {
            length: path.s_end() - path.s_start(),
            jerk: uniform_path_jerk(path, grid, jerk_max),
        }
    }

    /// The path jerk bound j, 1/s^3.
    pub(crate) fn jerk(&self) -> f64 {
        self.jerk
    }

    /// Its duration T = (32 L / j)^(1/3), s.
    pub(crate) fn duration(&self) -> f64 {
        (32.0 * self.length / self.jerk).cbrt()
    }

    /// (sdot^2, sddot) once it has covered the distance `d` (clamped to [0, L]).
    pub(crate) fn at(&self, d: f64) -> (f64, f64) {
        let (length, j) = (self.length, self.jerk);
        let d = d.clamp(0.0, length);
        if d > 0.5 * length {
            let (x, u) = self.at(length - d);
            return (x, -u);
        }
        let q = 0.25 * self.duration();
        let first = j * q.powi(3) / 6.0;
        if d <= first {
            let t = (6.0 * d / j).cbrt();
            return ((0.5 * j * t * t).powi(2), j * t);
        }
        // The second quarter, r = t - q: s = s_q + v_q r + a_q r^2 / 2 - j r^3 / 6 rises
        // with r on [0, q] (sdot > 0): found by bisection.
        let (v_q, a_q) = (0.5 * j * q * q, j * q);
        let covered = |r: f64| first + v_q * r + 0.5 * a_q * r * r - j * r.powi(3) / 6.0;
        let (mut lo, mut hi) = (0.0, q);
        for _ in 0..64 {
            let mid = 0.5 * (lo + hi);
            if covered(mid) < d {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        let r = 0.5 * (lo + hi);
        let sdot = v_q + a_q * r - 0.5 * j * r * r;
        (sdot * sdot, a_q - j * r)
    }
}

#[cfg(test)]
mod tests {
    use super::RestToRest;

    /// The profile is that of the motion integrated in time under the path jerk +j, -j,
    /// -j, +j (exact steps of constant jerk), which ends at rest at the path's end.
    #[test]
    fn the_profile_is_the_motion_under_the_path_jerk() {
        let (length, j) = (0.7, 40.0);
        let motion = RestToRest::new(length, j);
        let steps = 40_000;
        let dt = motion.duration() / steps as f64;
        let (mut s, mut sd, mut sdd) = (0.0f64, 0.0f64, 0.0f64);
        for k in 0..steps {
            let jerk = match 4 * k / steps {
                0 | 3 => j,
                _ => -j,
            };
            s += sd * dt + 0.5 * sdd * dt * dt + jerk * dt.powi(3) / 6.0;
            sd += sdd * dt + 0.5 * jerk * dt * dt;
            sdd += jerk * dt;
            if length - s < 1e-6 {
                // The integration's own rounding of s is no longer small against L - s.
                continue;
            }
            let (x, u) = motion.at(s);
            assert!(
                (x.sqrt() - sd).abs() <= 1e-9 && (u - sdd).abs() <= 1e-9,
                "at s = {s}: ({}, {u}) against ({sd}, {sdd})",
                x.sqrt()
            );
        }
        assert!((s - length).abs() < 1e-12 && sd.abs() < 1e-12 && sdd.abs() < 1e-9);
    }
}
