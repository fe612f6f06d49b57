//! Natural cubic spline through joint waypoints, in scipy's `PPoly` layout: what an
//! upstream planner typically hands over (`scipy.interpolate.CubicSpline(s, q,
//! bc_type="natural")` with the same chord-length breakpoints). C^2, q''' jumps at every
//! waypoint, q'' = 0 at both ends.

use super::banded::SymBand;
use super::quintic::chord_breaks;
use crate::error::{Error, Result};

/// The breakpoints (chord lengths, as [`super::Path::from_waypoints`]) and the
/// coefficients, 4 x K x dof in C order, highest power first, of the natural cubic spline
/// through `waypoints` (n x dof, row-major). Errors as [`super::Path::from_waypoints`].
pub fn natural_cubic(waypoints: &[f64], n: usize, dof: usize) -> Result<(Vec<f64>, Vec<f64>)> {
    let breaks = chord_breaks(waypoints, n, dof)?;
    let k = n - 1;
    let h: Vec<f64> = breaks.windows(2).map(|b| b[1] - b[0]).collect();
    let y = |i: usize, j: usize| waypoints[i * dof + j];
    // Second derivatives m_i at the waypoints, m_0 = m_{n-1} = 0:
    // h_{i-1} m_{i-1} + 2 (h_{i-1} + h_i) m_i + h_i m_{i+1} = 6 (slope_i - slope_{i-1}).
    let mut m = vec![0.0; n * dof];
    if n > 2 {
        let interior = n - 2;
        let mut a = SymBand::zeros(interior, 1);
        for r in 0..interior {
            a.add(r, r, 2.0 * (h[r] + h[r + 1]));
            if r + 1 < interior {
                a.add(r + 1, r, h[r + 1]);
            }
        }
        let factor = a.factor().map_err(|i| Error::Path {
            index: Some(i + 1),
            joint: None,
            detail: format!("cubic spline system is singular at waypoint {}", i + 1),
        })?;
        let mut rhs = vec![0.0; interior];
        for j in 0..dof {
            for (r, value) in rhs.iter_mut().enumerate() {
                let i = r + 1;
                let right = (y(i + 1, j) - y(i, j)) / h[i];
                let left = (y(i, j) - y(i - 1, j)) / h[i - 1];
                *value = 6.0 * (right - left);
            }
            factor.solve(&mut rhs);
            for (r, value) in rhs.iter().enumerate() {
                m[(r + 1) * dof + j] = *value;
            }
        }
    }
    let mut coeffs = vec![0.0; 4 * k * dof];
    let at = |power: usize, seg: usize, j: usize| ((3 - power) * k + seg) * dof + j;
    for seg in 0..k {
        for j in 0..dof {
            let (m0, m1) = (m[seg * dof + j], m[(seg + 1) * dof + j]);
            let hs = h[seg];
            coeffs[at(3, seg, j)] = (m1 - m0) / (6.0 * hs);
            coeffs[at(2, seg, j)] = 0.5 * m0;
            coeffs[at(1, seg, j)] = (y(seg + 1, j) - y(seg, j)) / hs - hs * (2.0 * m0 + m1) / 6.0;
            coeffs[at(0, seg, j)] = y(seg, j);
        }
    }
    Ok((breaks, coeffs))
}
