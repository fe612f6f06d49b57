//! Torque-limited time-optimal path parameterization (the baseline of Section III.A):
//! the reachability form (TOPP-RA) with a 2-variable Seidel LP, and a convex formulation
//! solved with clarabel used as an independent cross-check.
//!
//! Both solve the same discretized problem (Eq. 14-15 of the paper, in the first-order
//! *interpolation* form): u_i = sddot is constant on segment [s_i, s_{i+1}], and every
//! torque / acceleration / velocity row holds on the whole segment with that u_i, through
//! the forms of [`crate::constraints::PathConstraints::segment_forms`]: its value at both
//! ends,
//!
//! ```text
//! at s_i:      lo <= a_i u_i + b_i x_i + c_i                               <= hi
//! at s_{i+1}:  lo <= (a_{i+1} + 2 Δ_i b_{i+1}) u_i + b_{i+1} x_i + c_{i+1} <= hi
//! ```
//!
//! and two midpoint forms that bound it in between; with 0 <= x_i <= x_max_i. Where no velocity limit bounds x it is capped at [`X_CAP`]
//! (1/s^2); rows whose coefficients vanish (relative to [`DEG_TOL`]) are checks on their
//! constant term or bounds on x alone. Files: `reachability.rs` (the two passes and the
//! infeasibility diagnosis), `seidel.rs` (the 2-variable LP), `convex.rs` (clarabel),
//! `admissible.rs` (alpha, beta and the maximum velocity curve, for plots).

mod admissible;
pub(crate) mod convex;
mod reachability;
mod seidel;

use crate::constraints::PathConstraints;

pub use admissible::{accel_bounds, max_velocity_curve};
pub use reachability::{DEG_TOL, K_MARGIN, X_CAP};

/// A discretized profile: x_i = sdot^2 at the grid points, u_i = sddot constant on
/// segment [s_i, s_{i+1}], so x_{i+1} = x_i + 2 (s_{i+1} - s_i) u_i.
#[derive(Debug, Clone, PartialEq)]
pub struct Profile {
    /// Grid s_0 < ... < s_{N-1}.
    pub s: Vec<f64>,
    /// Squared path velocity at each grid point, length N.
    pub x: Vec<f64>,
    /// Path acceleration on each segment, length N - 1.
    pub u: Vec<f64>,
}

impl Profile {
    /// Traversal time sum 2 Δ_i / (sqrt(x_i) + sqrt(x_{i+1})), s.
    ///
    /// That is the exact time of a constant-sddot segment; it is finite when x_i or x_{i+1}
    /// is positive (so rest at either end is fine), and the whole duration is `+inf` if
    /// some segment has x = 0 at both ends (the path never gets moving there). Negative x
    /// (rounding) counts as 0.
    pub fn duration(&self) -> f64 {
        let mut t = 0.0;
        for i in 0..self.s.len().saturating_sub(1) {
            let v = self.x[i].max(0.0).sqrt() + self.x[i + 1].max(0.0).sqrt();
            if v <= 0.0 {
                return f64::INFINITY;
            }
            t += 2.0 * (self.s[i + 1] - self.s[i]) / v;
        }
        t
    }
}

/// TOPP-RA: backward pass of controllable sets, forward greedy pass. `x_start`, `x_end`
/// are the squared path velocities at the ends (0 for rest to rest).
///
/// Errors: [`crate::Error::Infeasible`] naming the grid point whose controllable set is
/// empty (the first one met going backwards from the end) and the joint and limit kind
/// responsible, or grid point 0 when `x_start` is outside K_0 (sdot_start too large or
/// too small); [`crate::Error::InvalidArgument`] for a negative or non-finite `x_start` /
/// `x_end`.
pub fn reachability(pc: &PathConstraints, x_start: f64, x_end: f64) -> crate::Result<Profile> {
    reachability::solve(pc, x_start, x_end)
}

/// The upper envelope of every profile the limits allow on the grid: at each grid point
/// the least of the controllable set's top (from where the end can still be reached) and
/// the reachable set's top (the largest x that any profile from the start reaches there,
/// one 2-variable LP per stage over the whole of the previous reachable set). The greedy
/// profile of [`reachability`] is the envelope wherever the discrete problem has a
/// pointwise-largest profile; where it has none (a zero-inertia point: a joint that
/// reverses with Coulomb friction, whose torque row barely depends on sddot, lets the
/// greedy pass reach a top of K_i from which only a full stop continues) the greedy profile
/// drops to rest while the envelope does not. The envelope itself need not be a feasible
/// profile; it bounds every feasible one from above. Errors as [`reachability`].
pub fn reachable_envelope(
    pc: &PathConstraints,
    x_start: f64,
    x_end: f64,
) -> crate::Result<Profile> {
    reachability::envelope(pc, x_start, x_end)
}

/// The controllable sets K_i = [lo_i, hi_i] of the backward pass (squared path
/// velocities, 1/s^2, from which `x_end` can be reached at the end of the path within every
/// limit), as two vectors of length N. Errors as [`reachability`].
pub fn controllable_sets(pc: &PathConstraints, x_end: f64) -> crate::Result<(Vec<f64>, Vec<f64>)> {
    reachability::controllable_sets(pc, x_end)
}

/// The same discretized problem as a minimum-time SOCP solved with clarabel.
///
/// Errors: [`crate::Error::Infeasible`] (grid point unknown, reported as 0) when clarabel
/// proves the problem infeasible, or naming the grid point and joint of a row that cannot
/// hold whatever u and x are; [`crate::Error::Solver`] for any other solver failure.
pub fn convex_min_time(pc: &PathConstraints, x_start: f64, x_end: f64) -> crate::Result<Profile> {
    convex::solve(pc, x_start, x_end)
}
