//! Which of one grid point's torque and acceleration rows bound its admissible region.
//!
//! At grid point i every torque and acceleration limit is a row a u + b x <= r in the
//! point's own two variables (x = sdot^2, u = sddot), and with 0 <= x <= x_max they
//! cut out a convex polygon. Of the 2 x dof rows of each kind only the few that are
//! edges of that polygon can ever bind: each of the others is implied by them, at this
//! point, whatever the rest of the problem couples to it. The convex reference leaves
//! the implied rows out of its subproblems, which changes their feasible set in nothing
//! and their cost per interior-point iteration in proportion to the rows.
//!
//! A row with a > 0 bounds u from above by the line u = m x + c (m = -b / a, c = r / a),
//! one with a < 0 from below by the same line. An upper row is an edge only where its
//! line is the lowest of the upper lines for some x in [0, x_max] (a lower row: the
//! highest of the lower ones); that is a one-dimensional interval test against every
//! other line of its side. The test keeps a row whenever it cannot show it implied: near
//! ties are kept (a relative slack of [`SLACK`]), rows with a = 0 and every row of a
//! point whose x_max is not below [`X_RANGE`] are kept.

/// Relative slack of the comparison of two lines: a line within it of the lowest one is
/// kept, so that rounding never drops a row that bounds the region.
const SLACK: f64 = 1e-9;

/// Above this x_max (1/s^2) the range of x is too wide for a relative slack (where q'
/// vanishes x_max reaches 1e30): every row is kept.
const X_RANGE: f64 = 1e12;

/// For each row (a, b, r) of one grid point, whether it may bound the region
/// {(x, u) : 0 <= x <= `x_max`, a u + b x <= r for every row}; the rows marked `false` are
/// implied by those marked `true` and the range of x. O(rows^2).
pub(crate) fn bounding_rows(rows: &[[f64; 3]], x_max: f64) -> Vec<bool> {
    let mut keep = vec![true; rows.len()];
    if x_max.is_nan() || x_max >= X_RANGE {
        return keep;
    }
    // Each row's line (m, c) and side: +1 bounds u from above, -1 from below, 0 bounds x
    // only (a = 0).
    let lines: Vec<(f64, f64, f64)> = rows
        .iter()
        .map(|&[a, b, r]| {
            let side = if a > 0.0 {
                1.0
            } else if a < 0.0 {
                -1.0
            } else {
                0.0
            };
            (-b / a, r / a, side)
        })
        .collect();
    for (k, &(m_k, c_k, side)) in lines.iter().enumerate() {
        if side == 0.0 {
            continue;
        }
        // The x in [lo, hi] where line k is the lowest upper line (the highest lower one):
        // side (m_k - m_l) x <= side (c_l - c_k) + slack for every other line l.
        let (mut lo, mut hi) = (0.0_f64, x_max);
        for (l, &(m_l, c_l, side_l)) in lines.iter().enumerate() {
            if l == k || side_l != side {
                continue;
            }
            let slack = SLACK * (c_k.abs() + c_l.abs() + (m_k.abs() + m_l.abs()) * x_max);
            let (d, e) = (side * (m_k - m_l), side * (c_l - c_k) + slack);
            if d > 0.0 {
                hi = hi.min(e / d);
            } else if d < 0.0 {
                lo = lo.max(e / d);
            } else if e < 0.0 {
                hi = f64::NEG_INFINITY;
            }
            if lo > hi {
                break;
            }
        }
        keep[k] = lo <= hi;
    }
    keep
}

#[cfg(test)]
mod tests {
    use super::bounding_rows;
    use proptest::prelude::*;

    /// The feasible u interval at x under the rows marked in `keep` (every row when `None`).
    fn u_range(rows: &[[f64; 3]], keep: Option<&[bool]>, x: f64) -> (f64, f64) {
        let (mut lo, mut hi) = (f64::NEG_INFINITY, f64::INFINITY);
        for (k, &[a, b, r]) in rows.iter().enumerate() {
            if keep.is_some_and(|keep| !keep[k]) || a == 0.0 {
                continue;
            }
            let bound = (r - b * x) / a;
            if a > 0.0 {
                hi = hi.min(bound);
            } else {
                lo = lo.max(bound);
            }
        }
        (lo, hi)
    }

    /// Three upper rows of which the middle one is everywhere above the other two, and
    /// two lower rows of which one is everywhere below the other: the two dominated rows
    /// go, the rest stay.
    #[test]
    fn drops_the_lines_that_never_reach_the_envelope() {
        // Upper: u <= 1 + x, u <= 3 - x (both edges on [0, 2], crossing at x = 1), u <= 3
        // (above both there). Lower: u >= -1, u >= -5 + x (below -1 on [0, 2]).
        let rows = [
            [1.0, -1.0, 1.0],
            [1.0, 1.0, 3.0],
            [1.0, 0.0, 3.0],
            [-1.0, 0.0, 1.0],
            [-1.0, 1.0, 5.0],
        ];
        assert_eq!(bounding_rows(&rows, 2.0), [true, true, false, true, false]);
        // Over [0, 10] the lower line -5 + x rises above -1 (from x = 4): it stays.
        assert_eq!(bounding_rows(&rows, 10.0), [true, true, false, true, true]);
    }

    proptest! {
        /// Over random rows, the u interval that the kept rows allow equals the one that
        /// every row allows, at every x of the range: nothing that binds is dropped.
        #[test]
        fn kept_rows_cut_out_the_same_region(
            rows in prop::collection::vec(
                (-5.0..5.0_f64, -5.0..5.0_f64, -5.0..5.0_f64)
                    .prop_filter("a row bounds u", |r| r.0.abs() > 1e-3),
                1..16,
            ),
            x_max in 0.1..10.0_f64,
        ) {
            let rows: Vec<[f64; 3]> = rows.iter().map(|&(a, b, r)| [a, b, r]).collect();
            let keep = bounding_rows(&rows, x_max);
            for i in 0..=200 {
                let x = x_max * f64::from(i) / 200.0;
                let (lo, hi) = u_range(&rows, None, x);
                let (k_lo, k_hi) = u_range(&rows, Some(&keep), x);
                let same = |a: f64, b: f64| a == b || (a - b).abs() <= 1e-9 * (1.0 + a.abs());
                prop_assert!(same(lo, k_lo), "x {x}: {lo} against {k_lo}");
                prop_assert!(same(hi, k_hi), "x {x}: {hi} against {k_hi}");
            }
        }
    }
}
