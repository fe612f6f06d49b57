//! The interpolating quintic spline through joint waypoints: C^4, parameterized by
//! cumulative joint-space chord length, with the end conditions of [`super::SplineEnds`].
//!
//! Method. The unknowns are the slope v_k = q'(s_k) and curvature a_k = q''(s_k) at the
//! interior knots (at the end knots both are given by the end conditions). Given (y, v, a) at both ends, each
//! segment is the quintic Hermite interpolant, so the spline is C^2 by construction.
//! Requiring q''' and q'''' to be continuous at each interior knot gives two equations per
//! knot that involve only the neighbouring knots. These are, up to sign, the gradient of
//! the energy sum_k int (q''')^2 ds with respect to (v_k, a_k) (integrate by parts: a
//! variation of a_k sees the jump of q''', one of v_k the jump of q''''), so the system
//! is symmetric positive definite, banded with half-bandwidth 3 in the ordering
//! (v_1, a_1, v_2, a_2, ...), and the same for every joint: it is factored once by the
//! Jacobi-scaled banded Cholesky of [`super::banded`] and solved for each joint, O(K).
//!
//! On a segment of length h with slope d = (y_1 - y_0) / h, the Hermite quintic gives
//! q'''(s_k+)     = (60 d - 36 v_0 - 24 v_1) / h^2 - (9 a_0 - 3 a_1) / h,
//! q'''(s_{k+1}-) = (60 d - 24 v_0 - 36 v_1) / h^2 + (9 a_1 - 3 a_0) / h,
//! q''''(s_k+)    = (-360 d + 192 v_0 + 168 v_1) / h^3 + (36 a_0 - 24 a_1) / h^2,
//! q''''(s_{k+1}-)= (360 d - 168 v_0 - 192 v_1) / h^3 + (36 a_1 - 24 a_0) / h^2,
//! from which the rows below follow (L = segment left of the knot, R = right of it).

use super::ppoly::Pieces;
use crate::banded::SymBand;
use crate::error::{Error, Result};

/// Chords below this (rad) make a waypoint a repeat of its predecessor.
const MIN_CHORD_ABS: f64 = 1e-12;
/// Chords below this fraction of the total length make a waypoint a repeat.
const MIN_CHORD_REL: f64 = 1e-9;

/// Checks waypoints (n x dof, row-major) and returns their breakpoints: s_0 = 0 and the
/// cumulative joint-space chord lengths; errors as [`super::Path::from_waypoints`].
pub(crate) fn chord_breaks(waypoints: &[f64], n: usize, dof: usize) -> Result<Vec<f64>> {
    if n < 2 {
        return Err(Error::invalid(
            "n_waypoints",
            format!("needs at least 2 waypoints, got {n}"),
        ));
    }
    super::check_dof(dof)?;
    crate::validate::length("waypoints", waypoints, n * dof)?;
    if let Some(i) = waypoints.iter().position(|v| !v.is_finite()) {
        return Err(Error::invalid(
            format!("waypoints[{}][{}]", i / dof, i % dof),
            format!("must be finite, got {}", waypoints[i]),
        ));
    }
    let w = |i: usize, j: usize| waypoints[i * dof + j];

    let chords: Vec<f64> = (1..n)
        .map(|i| {
            (0..dof)
                .map(|j| (w(i, j) - w(i - 1, j)).powi(2))
                .sum::<f64>()
                .sqrt()
        })
        .collect();
    let total: f64 = chords.iter().sum();
    if !total.is_finite() {
        // Finite waypoints whose distances (or their sum) overflow: the first waypoint at
        // which the length of the path is no longer a number.
        let mut length = 0.0;
        let k = chords
            .iter()
            .position(|c| {
                length += c;
                !f64::is_finite(length)
            })
            .unwrap_or(0);
        return Err(Error::invalid(
            format!("waypoints[{}]", k + 1),
            format!(
                "is so far from waypoint {k} that the joint-space length of the path \
                 overflows (waypoints are joint positions, rad or m)"
            ),
        ));
    }
    let min_chord = MIN_CHORD_ABS.max(MIN_CHORD_REL * total);
    if let Some(k) = chords.iter().position(|&c| c < min_chord) {
        return Err(Error::Path {
            index: Some(k + 1),
            joint: None,
            detail: format!(
                "waypoint {} repeats waypoint {} (joint-space distance {:e} rad, below {:e}); \
             remove the duplicate",
                k + 1,
                k,
                chords[k],
                min_chord
            ),
        });
    }
    let mut breaks = Vec::with_capacity(n);
    breaks.push(0.0);
    for c in &chords {
        breaks.push(breaks[breaks.len() - 1] + c);
    }
    Ok(breaks)
}

/// Builds the quintic spline pieces; see [`super::Path::from_waypoints`].
pub(crate) fn interpolate(
    waypoints: &[f64],
    n: usize,
    dof: usize,
    ends: super::SplineEnds,
) -> Result<Pieces> {
    let breaks = chord_breaks(waypoints, n, dof)?;
    let w = |i: usize, j: usize| waypoints[i * dof + j];
    // Segment lengths as the evaluation sees them (breaks differences, not raw chords),
    // so that every piece meets the next waypoint exactly at its breakpoint.
    let h: Vec<f64> = breaks.windows(2).map(|b| b[1] - b[0]).collect();

    // v[i * dof + j], a[i * dof + j]: knot slopes and curvatures; at the end knots the
    // curvature is zero and the slope zero or the direction of the end chord.
    let mut v = vec![0.0; n * dof];
    let mut a = vec![0.0; n * dof];
    if ends == super::SplineEnds::Chord {
        for j in 0..dof {
            v[j] = (w(1, j) - w(0, j)) / h[0];
            v[(n - 1) * dof + j] = (w(n - 1, j) - w(n - 2, j)) / h[n - 2];
        }
    }
    let interior = n - 2;
    if interior > 0 {
        let mut m = SymBand::zeros(2 * interior, 3);
        for k in 1..=interior {
            let (hl, hr) = (h[k - 1], h[k]);
            let (iv, ia) = (2 * (k - 1), 2 * (k - 1) + 1);
            m.add(iv, iv, 192.0 * (hl.powi(-3) + hr.powi(-3)));
            m.add(ia, iv, 36.0 * (hr.powi(-2) - hl.powi(-2)));
            m.add(ia, ia, 9.0 * (1.0 / hl + 1.0 / hr));
            if k < interior {
                let (jv, ja) = (iv + 2, ia + 2);
                m.add(jv, iv, 168.0 * hr.powi(-3));
                m.add(ja, iv, -24.0 * hr.powi(-2));
                m.add(jv, ia, 24.0 * hr.powi(-2));
                m.add(ja, ia, -3.0 / hr);
            }
        }
        let chol = m.factor().map_err(|row| Error::Path {
            index: Some(row / 2 + 1),
            joint: None,
            detail: format!(
                "the spline system is numerically singular at waypoint {} (chord lengths \
                     too uneven?)",
                row / 2 + 1
            ),
        })?;
        let mut rhs = vec![0.0; 2 * interior];
        for j in 0..dof {
            for k in 1..=interior {
                let (hl, hr) = (h[k - 1], h[k]);
                let dl = (w(k, j) - w(k - 1, j)) / hl;
                let dr = (w(k + 1, j) - w(k, j)) / hr;
                rhs[2 * (k - 1)] = 360.0 * (dl / hl.powi(3) + dr / hr.powi(3));
                rhs[2 * (k - 1) + 1] = 60.0 * (dr / (hr * hr) - dl / (hl * hl));
            }
            // The known end slopes, moved to the right-hand side (the end curvatures are 0).
            let (v_first, v_last) = (v[j], v[(n - 1) * dof + j]);
            rhs[0] -= 168.0 * h[0].powi(-3) * v_first;
            rhs[1] -= -24.0 * h[0].powi(-2) * v_first;
            let last = 2 * (interior - 1);
            rhs[last] -= 168.0 * h[n - 2].powi(-3) * v_last;
            rhs[last + 1] -= 24.0 * h[n - 2].powi(-2) * v_last;
            chol.solve(&mut rhs);
            for k in 1..=interior {
                v[k * dof + j] = rhs[2 * (k - 1)];
                a[k * dof + j] = rhs[2 * (k - 1) + 1];
            }
        }
    }

    Ok(Pieces::new(breaks, 5, dof, |k, j, p| {
        let hk = h[k];
        let (y0, y1) = (w(k, j), w(k + 1, j));
        let (v0, v1) = (v[k * dof + j], v[(k + 1) * dof + j]);
        let (a0, a1) = (a[k * dof + j], a[(k + 1) * dof + j]);
        let d = (y1 - y0) / hk;
        match p {
            0 => y0,
            1 => v0,
            2 => 0.5 * a0,
            3 => (20.0 * d - 8.0 * v1 - 12.0 * v0 - (3.0 * a0 - a1) * hk) / (2.0 * hk * hk),
            4 => {
                (-30.0 * d + 14.0 * v1 + 16.0 * v0 + (3.0 * a0 - 2.0 * a1) * hk)
                    / (2.0 * hk.powi(3))
            }
            _ => (12.0 * d - 6.0 * (v1 + v0) - (a0 - a1) * hk) / (2.0 * hk.powi(4)),
        }
    }))
}
