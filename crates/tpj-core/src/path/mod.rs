//! Joint-space paths q(s): a piecewise polynomial with analytic derivatives, built from
//! joint waypoints (interpolating quintic spline, C^4) or given directly in scipy `PPoly`
//! layout.
//!
//! - `ppoly`: storage of the pieces and their evaluation (q, q', q'', q''').
//! - `quintic`: the C^4 quintic spline through waypoints, chord-length parameterized.
//! - `banded`: the small banded SPD solver the spline uses.

mod ppoly;
mod quintic;

pub mod cubic;

use crate::error::{Error, Result};
use crate::robot::MAX_DOF;
use crate::validate;

pub use ppoly::{Extremes, MAX_DEGREE};

/// Relative distance (of the path length) from a breakpoint at which the piece on one
/// side of it is evaluated, or within which a point counts as on the breakpoint (where a
/// spline's q''' jumps).
pub const BREAK_NUDGE: f64 = 1e-12;

/// A joint path q(s), s in [s_start, s_end]. Immutable, `Send + Sync`.
///
/// Internally a piecewise polynomial of one degree (<= [`MAX_DEGREE`]) on every segment
/// [s_k, s_{k+1}] and joint, stored with the coefficients of q, q', q'', q''' precomputed
/// so that [`Path::eval`] is a binary search plus Horner evaluations, without allocation.
#[derive(Debug, Clone)]
pub struct Path {
    pieces: ppoly::Pieces,
}

/// End conditions of the waypoint spline ([`Path::from_waypoints_with`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum SplineEnds {
    /// q' at each end is the direction of the end chord (unit length, as everywhere along
    /// the chords) and q'' = 0. The default: the path keeps moving through its ends, so
    /// sdot stays of the order of the joint speeds there and the jerk limits constrain
    /// the path jerk (rather than, through q' = 0, the state) right up to the ends. With
    /// two waypoints it is the straight line q(s) = w_0 + (w_1 - w_0) s / s_end.
    #[default]
    Chord,
    /// q' = q'' = 0 at both ends: the joints stop at the ends whatever sdot does. With two
    /// waypoints it is the quintic "smoothstep" q(s) = w_0 + (w_1 - w_0)
    /// (10 r^3 - 15 r^4 + 6 r^5), r = s / s_end. Near the ends sdot grows without bound
    /// for the same joint speed, which makes the jerk-limited problem ill-conditioned.
    Rest,
}

impl Path {
    /// Interpolating spline through `waypoints` (row-major, `n_waypoints x dof`) with the
    /// default end conditions, [`SplineEnds::Chord`]; see [`Path::from_waypoints_with`].
    pub fn from_waypoints(
        waypoints: &[f64],
        n_waypoints: usize,
        dof: usize,
    ) -> crate::Result<Path> {
        Self::from_waypoints_with(waypoints, n_waypoints, dof, SplineEnds::Chord)
    }

    /// Interpolating spline through `waypoints` (row-major, `n_waypoints x dof`).
    ///
    /// The spline is a quintic on every segment between consecutive waypoints, C^4 on the
    /// whole domain (q, q', q'', q''' and q'''' are continuous at the waypoints), with the
    /// end conditions `ends` at the first and the last waypoint. Either way the joints are
    /// at rest at both ends of a plan that starts and stops with sdot = sddot = 0.
    ///
    /// **Domain of s:** s is the cumulative Euclidean chord length in joint space, in rad
    /// (m for prismatic joints): s_0 = 0 at the first waypoint and
    /// s_k = s_{k-1} + |w_k - w_{k-1}|_2, so [`Path::s_end`] is the length of the joint-space
    /// polygon through the waypoints and [`Path::breaks`] are the s of the waypoints.
    ///
    /// Errors: `n_waypoints < 2` ([`Error::InvalidArgument`] naming `n_waypoints`),
    /// `dof` not in 1..=[`MAX_DOF`] (naming `dof`), a length other than
    /// `n_waypoints * dof` (naming `waypoints`), a non-finite value (naming
    /// `waypoints[i][j]`), and a waypoint that repeats its predecessor, i.e. whose chord is
    /// below 1e-12 rad or below 1e-9 of the total length ([`Error::Path`] with both indices).
    pub fn from_waypoints_with(
        waypoints: &[f64],
        n_waypoints: usize,
        dof: usize,
        ends: SplineEnds,
    ) -> crate::Result<Path> {
        let pieces = quintic::interpolate(waypoints, n_waypoints, dof, ends)?;
        pieces.check_bounded()?;
        Ok(Path { pieces })
    }

    /// A given piecewise polynomial, scipy `PPoly` layout: `breaks` s_0 < ... < s_K,
    /// `coeffs` of shape (degree+1) x K x dof flattened in C order, highest power first,
    /// in powers of (s - s_k).
    ///
    /// That is, on segment k (s in [s_k, s_{k+1}]) joint j is
    /// q_j(s) = sum_{m=0}^{degree} coeffs[(m * K + k) * dof + j] (s - s_k)^(degree - m),
    /// exactly what `scipy.interpolate.PPoly(c, x)` evaluates for `c.shape ==
    /// (degree + 1, K, dof)` and `x == breaks`. The domain of s is [s_0, s_K].
    ///
    /// Errors: `dof` not in 1..=[`MAX_DOF`], `degree` > [`MAX_DEGREE`], fewer than two or
    /// non-finite `breaks` ([`Error::InvalidArgument`]); breaks that do not strictly
    /// increase ([`Error::Path`] naming the index); a `coeffs` length other than
    /// (degree + 1) K dof, or a non-finite coefficient ([`Error::InvalidArgument`]).
    pub fn from_ppoly(
        breaks: &[f64],
        coeffs: &[f64],
        degree: usize,
        dof: usize,
    ) -> crate::Result<Path> {
        check_dof(dof)?;
        if degree > MAX_DEGREE {
            return Err(Error::invalid(
                "degree",
                format!("must be <= {MAX_DEGREE}, got {degree}"),
            ));
        }
        if breaks.len() < 2 {
            return Err(Error::invalid(
                "breaks",
                format!("needs at least 2 values, got {}", breaks.len()),
            ));
        }
        validate::finite("breaks", breaks)?;
        if let Some(k) = (1..breaks.len()).find(|&k| breaks[k] <= breaks[k - 1]) {
            return Err(Error::Path {
                index: Some(k),
                joint: None,
                detail: format!(
                    "breaks[{k}] = {} is not greater than breaks[{}] = {}",
                    breaks[k],
                    k - 1,
                    breaks[k - 1]
                ),
            });
        }
        let segments = breaks.len() - 1;
        validate::length("coeffs", coeffs, (degree + 1) * segments * dof)?;
        validate::finite("coeffs", coeffs)?;
        let pieces = ppoly::Pieces::new(breaks.to_vec(), degree, dof, |k, j, p| {
            coeffs[((degree - p) * segments + k) * dof + j]
        });
        pieces.check_bounded()?;
        check_continuity(&pieces)?;
        Ok(Path { pieces })
    }

    /// Number of joints.
    pub fn dof(&self) -> usize {
        self.pieces.dof()
    }

    /// First path coordinate s_0.
    pub fn s_start(&self) -> f64 {
        self.pieces.breaks()[0]
    }

    /// Last path coordinate s_K.
    pub fn s_end(&self) -> f64 {
        *self.pieces.breaks().last().expect("at least two breaks")
    }

    /// Per joint, the lowest and highest position over the domain, with the s of each
    /// (the segment ends and the zeros of q'_j between them). Not real-time safe.
    pub fn joint_extremes(&self) -> Vec<Extremes> {
        self.pieces.joint_extremes()
    }

    /// Breakpoints s_0 < ... < s_K.
    pub fn breaks(&self) -> &[f64] {
        self.pieces.breaks()
    }

    /// The interior breakpoints where q''' jumps (by more than 1e-8 of its size, as
    /// [`Path::from_ppoly`] tests q, q', q''): there the torque rows' coefficient b has a
    /// kink, so a planning grid that straddles one bounds the rows between grid points
    /// only to second order in the step. Empty for [`Path::from_waypoints`] (C^4). O(K).
    pub fn third_derivative_jumps(&self) -> Vec<f64> {
        let (dof, breaks) = (self.pieces.dof(), self.pieces.breaks());
        (1..breaks.len() - 1)
            .filter(|&k| {
                let [left, right] = self.pieces.sides_at(k);
                (0..dof).any(|j| jumps(left[3][j], right[3][j]))
            })
            .map(|k| breaks[k])
            .collect()
    }

    /// Polynomial degree of every piece (5 for [`Path::from_waypoints`]).
    pub fn degree(&self) -> usize {
        self.pieces.degree()
    }

    /// q(s), q'(s), q''(s), q'''(s) into the slices given (each `dof` long). s outside the
    /// domain is clamped to it. Never allocates.
    ///
    /// At a breakpoint s_k the segment to its right is used (the last segment at s_K), so
    /// derivatives that jump there (only possible for [`Path::from_ppoly`] input) take their
    /// right-hand value. Each output slice must hold at least `dof` values; only the first
    /// `dof` are written. A NaN `s` gives NaN outputs.
    pub fn eval(
        &self,
        s: f64,
        q: Option<&mut [f64]>,
        dq: Option<&mut [f64]>,
        ddq: Option<&mut [f64]>,
        dddq: Option<&mut [f64]>,
    ) {
        self.pieces.eval(s, [q, dq, ddq, dddq]);
    }
}

/// `dof` is in 1..=MAX_DOF.
fn check_dof(dof: usize) -> Result<()> {
    if (1..=MAX_DOF).contains(&dof) {
        Ok(())
    } else {
        Err(Error::invalid(
            "dof",
            format!("must be in 1..={MAX_DOF}, got {dof}"),
        ))
    }
}

/// Rejects a piecewise polynomial whose q, q' or q'' jumps at an interior breakpoint (to
/// 1e-8 relative): a jump in q or q' is a corner that cannot be followed without stopping,
/// and a jump in q'' a torque step that the planner's smooth model of the path would miss.
/// The third derivative may jump (as in a cubic spline).
fn check_continuity(pieces: &ppoly::Pieces) -> Result<()> {
    let (dof, breaks) = (pieces.dof(), pieces.breaks());
    for (k, &at) in breaks.iter().enumerate().take(breaks.len() - 1).skip(1) {
        let [left, right] = pieces.sides_at(k);
        for (order, what) in ["q", "q'", "q''"].into_iter().enumerate() {
            let (l, r) = (&left[order], &right[order]);
            if let Some(j) = (0..dof).find(|&j| jumps(l[j], r[j])) {
                return Err(Error::Path {
                    index: Some(k),
                    joint: Some(j),
                    detail: format!(
                        "{what} of joint {j} jumps at breaks[{k}] = {} (from {} to {}): the \
                         path must be C^2 (q, q', q'' continuous) to be time-parameterized",
                        at, l[j], r[j]
                    ),
                });
            }
        }
    }
    Ok(())
}

/// Whether the one-sided values `l` and `r` of a derivative at a breakpoint differ by more
/// than rounding: 1e-8 of 1 + the larger magnitude.
fn jumps(l: f64, r: f64) -> bool {
    (l - r).abs() > 1e-8 * (1.0 + l.abs().max(r.abs()))
}
