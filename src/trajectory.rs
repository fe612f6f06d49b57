//! The time-parameterized result of a plan: s(t) as piecewise-constant-jerk segments,
//! and q, qd, qdd, qddd, tau at any t in [0, T]. Sampling is real-time safe: no
//! allocation, no lock, O(log n) segment lookup. `Send + Sync`.

use std::sync::Arc;

use crate::topp::Profile;
use crate::{Path, Robot};

/// Path state at one instant: s, sdot, sddot, sdddot.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PathState {
    pub s: f64,
    pub sd: f64,
    pub sdd: f64,
    pub sddd: f64,
}

/// Where the planning time of a trajectory went, s (wall clock, measured by `plan`).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PlanTiming {
    /// Path evaluation and per-grid-point dynamics coefficients.
    pub coefficients: f64,
    /// The TOPP passes (and, later, the jerk refinement).
    pub passes: f64,
    /// Everything from the call to the returned trajectory.
    pub total: f64,
}

/// An immutable trajectory along a path.
#[derive(Debug, Clone)]
pub struct Trajectory {
    // internals owned by src/trajectory.rs
}

impl Trajectory {
    /// A trajectory from a discretized profile (constant sddot on each grid segment).
    pub fn from_profile(robot: Arc<Robot>, path: Arc<Path>, profile: &Profile) -> Trajectory {
        todo!()
    }

    /// Attaches the planning time (set once by `plan`, before the trajectory is shared).
    pub fn with_timing(self, timing: PlanTiming) -> Trajectory {
        todo!()
    }

    /// The planning time recorded by `plan` (zero when built directly).
    pub fn timing(&self) -> PlanTiming {
        todo!()
    }

    /// Total duration T, s.
    pub fn duration(&self) -> f64 {
        todo!()
    }

    /// Number of joints.
    pub fn dof(&self) -> usize {
        todo!()
    }

    /// The path state at `t`; `t` outside [0, T] is clamped, and the bool says so.
    pub fn path_state(&self, t: f64) -> (PathState, bool) {
        todo!()
    }

    /// Joint q, qd, qdd, qddd at `t` (any output may be `None`); returns true when `t`
    /// was clamped into [0, T].
    pub fn sample(
        &self,
        t: f64,
        q: Option<&mut [f64]>,
        qd: Option<&mut [f64]>,
        qdd: Option<&mut [f64]>,
        qddd: Option<&mut [f64]>,
    ) -> bool {
        todo!()
    }

    /// Joint torque at `t` by RNEA (gravity and Coulomb friction included); returns true
    /// when `t` was clamped.
    pub fn torque(&self, t: f64, tau: &mut [f64]) -> bool {
        todo!()
    }
}
