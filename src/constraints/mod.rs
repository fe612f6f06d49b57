//! Per-grid-point constraint coefficients of the path-parameterization problem
//! (Eq. 3-5 of the paper): torque, joint velocity and joint acceleration limits expressed
//! on (u, x) = (sddot, sdot^2). CONTRACT signatures below are used by `plan` and `topp`.

use crate::{Path, Robot};

/// Per-joint limits used by a plan (length n each). `f64::INFINITY` = unconstrained
/// (for `tau_min`: `-inf`). Units: N·m, rad/s, rad/s^2.
#[derive(Debug, Clone, PartialEq)]
pub struct Limits {
    pub tau_min: Vec<f64>,
    pub tau_max: Vec<f64>,
    pub qd_max: Vec<f64>,
    pub qdd_max: Vec<f64>,
}

/// The coefficients of every constraint at every grid point s_0 < ... < s_{N-1}.
#[derive(Debug, Clone)]
pub struct PathConstraints {
    // internals owned by src/constraints/
}

impl PathConstraints {
    /// Evaluates the path and the robot's path dynamics at `grid_points` points spread
    /// over the path's domain and builds every constraint row.
    pub fn build(
        robot: &Robot,
        path: &Path,
        limits: &Limits,
        grid_points: usize,
    ) -> crate::Result<PathConstraints> {
        todo!()
    }

    /// The grid s_0 < ... < s_{N-1}.
    pub fn grid(&self) -> &[f64] {
        todo!()
    }
}
