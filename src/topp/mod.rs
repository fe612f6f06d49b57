//! Torque-limited time-optimal path parameterization (the baseline of Section III.A):
//! the reachability form (TOPP-RA) with a 2-variable Seidel LP, and a convex formulation
//! solved with clarabel used as an independent cross-check. CONTRACT signatures below.

use crate::constraints::PathConstraints;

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
    pub fn duration(&self) -> f64 {
        todo!()
    }
}

/// TOPP-RA: backward pass of controllable sets, forward greedy pass. `x_start`, `x_end`
/// are the squared path velocities at the ends (0 for rest to rest).
pub fn reachability(pc: &PathConstraints, x_start: f64, x_end: f64) -> crate::Result<Profile> {
    todo!()
}

/// The same discretized problem as a minimum-time SOCP solved with clarabel.
pub fn convex_min_time(pc: &PathConstraints, x_start: f64, x_end: f64) -> crate::Result<Profile> {
    todo!()
}
