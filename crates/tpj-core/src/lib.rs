//! tpj's planner: near-time-optimal trajectories along a fixed joint path under joint
//! torque and jerk limits.
//!
//! The flow of one plan: a [`Robot`] (URDF, RNEA) and a [`Path`] (q(s) and its
//! derivatives) give, per grid point, the coefficients of [`constraints`]; [`topp`]
//! computes the torque-limited baseline profile; [`jerk`] turns it into a jerk-limited
//! one; a [`Trajectory`] samples the result at any time. [`plan()`] runs the whole flow,
//! [`metrics`] measures a result the way the paper's Table III does, [`io`] reads the
//! waypoint and piecewise-polynomial files the command line takes.

mod banded;
pub mod constraints;
pub mod error;
pub mod io;
pub mod jerk;
pub mod metrics;
pub mod path;
pub mod plan;
pub mod position_limits;
pub mod robot;
pub mod topp;
pub mod trajectory;
pub mod validate;

pub use error::{Error, LimitKind, Result};
pub use path::Path;
pub use plan::{Method, PlanOptions, plan};
pub use robot::Robot;
pub use trajectory::Trajectory;
