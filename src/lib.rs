//! tpj: near-time-optimal trajectories along a fixed joint path under joint torque and
//! jerk limits.
//!
//! The flow of one plan (see `DESIGN.md` and the README):
//! [`robot::Robot`] (URDF, RNEA) and [`path::Path`] (q(s) and its derivatives) give, per
//! grid point, the coefficients of [`constraints`]; [`topp`] computes the torque-limited
//! baseline profile; [`trajectory::Trajectory`] samples the result at any time.
//! [`plan::plan`] runs the whole flow; [`ffi`] is the C face of it; [`simulate`] executes a
//! plan on a flexible-joint model of the arm and measures its residual vibration;
//! [`exec`] streams a trajectory to CiA-402 drives over EtherCAT.

pub mod constraints;
pub mod error;
pub mod exec;
pub mod ffi;
pub mod io;
pub mod jerk;
pub mod metrics;
pub mod path;
pub mod plan;
pub mod robot;
pub mod simulate;
pub mod topp;
pub mod trajectory;
pub mod validate;

pub use error::{Error, LimitKind, Result};
pub use path::Path;
pub use plan::{Method, PlanOptions, plan};
pub use robot::Robot;
pub use trajectory::Trajectory;
