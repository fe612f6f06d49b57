//! Cubic splines through joint waypoints, in scipy's `PPoly` layout: what an upstream
//! planner typically hands over (`scipy.interpolate.CubicSpline(s, q, bc_type=...)` with
//! the same chord-length breakpoints). C^2, q''' jumps at the waypoints.
//!
//! The slopes m_i = q'(s_i) solve the tridiagonal system of C^2 continuity,
//! h_i m_(i-1) + 2 (h_(i-1) + h_i) m_i + h_(i-1) m_(i+1) = 3 (h_i d_(i-1) + h_(i-1) d_i)
//! (h_i the segment lengths, d_i the chord slopes), closed by the end conditions of
//! [`CubicEnds`]; one O(n) elimination per joint.

use super::quintic::chord_breaks;
use crate::error::{Error, Result};

/// The end conditions of a cubic spline, as scipy's `bc_type`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CubicEnds {
    /// q'' = 0 at both ends (`"natural"`).
    Natural,
    /// q' = 0 at both ends (`"clamped"`): the joints are at rest at the ends whatever
    /// sdot is there, so q(s(t)) starts and stops with zero joint velocity.
    Clamped,
    /// q''' continuous at the second and the second-to-last waypoint (`"not-a-knot"`,
    /// scipy's default): with three waypoints the parabola through them, with two the
    /// straight line.
    NotAKnot,
}

/// The breakpoints (chord lengths, as [`super::Path::from_waypoints`]) and the
/// coefficients, 4 x K x dof in C order, highest power first, of the cubic spline with
/// `ends` through `waypoints` (n x dof, row-major). Errors as
/// [`super::Path::from_waypoints`].
pub fn cubic_spline(
    waypoints: &[f64],
    n: usize,
    dof: usize,
    ends: CubicEnds,
) -> Result<(Vec<f64>, Vec<f64>)> {
    let breaks = chord_breaks(waypoints, n, dof)?;
    let k = n - 1;
    let h: Vec<f64> = breaks.windows(2).map(|b| b[1] - b[0]).collect();
    let y = |i: usize, j: usize| waypoints[i * dof + j];
    let mut coeffs = vec![0.0; 4 * k * dof];
    let at = |power: usize, seg: usize, j: usize| ((3 - power) * k + seg) * dof + j;
    let mut system = Tridiagonal::new(n);
    let mut slopes = vec![0.0; n];
    for j in 0..dof {
        let d: Vec<f64> = (0..k).map(|i| (y(i + 1, j) - y(i, j)) / h[i]).collect();
        system.fill(&h, &d, ends);
        system.solve(&mut slopes).map_err(|i| Error::Path {
            index: Some(i),
            joint: Some(j),
            detail: format!("the cubic spline system is singular at waypoint {i}"),
        })?;
        for seg in 0..k {
            let (m0, m1, hs) = (slopes[seg], slopes[seg + 1], h[seg]);
            coeffs[at(3, seg, j)] = (m0 + m1 - 2.0 * d[seg]) / (hs * hs);
            coeffs[at(2, seg, j)] = (3.0 * d[seg] - 2.0 * m0 - m1) / hs;
            coeffs[at(1, seg, j)] = m0;
            coeffs[at(0, seg, j)] = y(seg, j);
        }
    }
    Ok((breaks, coeffs))
}

/// The slope system: row i reads `lower[i] m_(i-1) + diag[i] m_i + upper[i] m_(i+1) =
/// rhs[i]`.
struct Tridiagonal {
    lower: Vec<f64>,
    diag: Vec<f64>,
    upper: Vec<f64>,
    rhs: Vec<f64>,
}

impl Tridiagonal {
    fn new(n: usize) -> Self {
        Tridiagonal {
            lower: vec![0.0; n],
            diag: vec![0.0; n],
            upper: vec![0.0; n],
            rhs: vec![0.0; n],
        }
    }

    /// The rows for segment lengths `h` and chord slopes `d` (n - 1 each) under `ends`.
    fn fill(&mut self, h: &[f64], d: &[f64], ends: CubicEnds) {
        let n = self.diag.len();
        let last = n - 1;
        for i in 1..last {
            self.lower[i] = h[i];
            self.diag[i] = 2.0 * (h[i - 1] + h[i]);
            self.upper[i] = h[i - 1];
            self.rhs[i] = 3.0 * (h[i] * d[i - 1] + h[i - 1] * d[i]);
        }
        let mut row = |i: usize, lower: f64, diag: f64, upper: f64, rhs: f64| {
            (self.lower[i], self.diag[i], self.upper[i], self.rhs[i]) = (lower, diag, upper, rhs);
        };
        match ends {
            CubicEnds::Clamped => {
                row(0, 0.0, 1.0, 0.0, 0.0);
                row(last, 0.0, 1.0, 0.0, 0.0);
            }
            // With two waypoints the natural spline is the line, as with three the
            // not-a-knot one is the parabola: both ends then take the chord's slope
            // (n = 2) or the parabola's (n = 3).
            CubicEnds::NotAKnot if n <= 3 => {
                let (first, end) = end_slopes_of_parabola(h, d);
                row(0, 0.0, 1.0, 0.0, first);
                row(last, 0.0, 1.0, 0.0, end);
            }
            CubicEnds::Natural => {
                row(0, 0.0, 2.0, 1.0, 3.0 * d[0]);
                row(last, 1.0, 2.0, 0.0, 3.0 * d[last - 1]);
            }
            CubicEnds::NotAKnot => {
                let (h0, h1) = (h[0], h[1]);
                let (ha, hb) = (h[last - 1], h[last - 2]);
                row(
                    0,
                    0.0,
                    h1,
                    h0 + h1,
                    ((h0 + 2.0 * (h0 + h1)) * h1 * d[0] + h0 * h0 * d[1]) / (h0 + h1),
                );
                row(
                    last,
                    ha + hb,
                    hb,
                    0.0,
                    (ha * ha * d[last - 2] + (2.0 * (ha + hb) + ha) * hb * d[last - 1]) / (ha + hb),
                );
            }
        }
    }

    /// Solves into `x` by elimination without pivoting (the rows of every end condition
    /// keep the pivots positive for increasing breaks); `Err(i)` when pivot i vanishes.
    fn solve(&mut self, x: &mut [f64]) -> std::result::Result<(), usize> {
        let n = self.diag.len();
        for i in 1..n {
            let pivot = self.diag[i - 1];
            if pivot.abs() < f64::MIN_POSITIVE {
                return Err(i - 1);
            }
            let f = self.lower[i] / pivot;
            self.diag[i] -= f * self.upper[i - 1];
            self.rhs[i] -= f * self.rhs[i - 1];
        }
        if self.diag[n - 1].abs() < f64::MIN_POSITIVE {
            return Err(n - 1);
        }
        x[n - 1] = self.rhs[n - 1] / self.diag[n - 1];
        for i in (0..n - 1).rev() {
            x[i] = (self.rhs[i] - self.upper[i] * x[i + 1]) / self.diag[i];
        }
        Ok(())
    }
}

/// The end slopes of the interpolant of degree n - 1 through n = 2 or 3 points (segment
/// lengths `h`, chord slopes `d`): the chord's, or the parabola's.
fn end_slopes_of_parabola(h: &[f64], d: &[f64]) -> (f64, f64) {
    match (h, d) {
        ([h0, h1], [d0, d1]) => {
            // p'(s) of the parabola through the three points, at both ends.
            let curvature = (d1 - d0) / (h0 + h1);
            (d0 - curvature * h0, d1 + curvature * h1)
        }
        (_, [d0]) => (*d0, *d0),
        _ => unreachable!("called for two or three waypoints"),
    }
}
