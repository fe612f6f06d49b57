//! The one error type of the crate. Every variant names what is wrong (argument, joint,
//! grid point, limit) in its message; the C ABI maps each variant to one `TpjStatus`.

/// Which limit of a joint a constraint row comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LimitKind {
    /// Joint torque (or force, for a prismatic joint), N·m or N.
    Torque,
    /// Joint velocity, rad/s or m/s.
    Velocity,
    /// Joint acceleration, rad/s^2 or m/s^2.
    Acceleration,
    /// Joint jerk, rad/s^3 or m/s^3.
    Jerk,
}

impl std::fmt::Display for LimitKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            LimitKind::Torque => "torque",
            LimitKind::Velocity => "velocity",
            LimitKind::Acceleration => "acceleration",
            LimitKind::Jerk => "jerk",
        })
    }
}

/// Everything that can go wrong in tpj.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// An argument is malformed: wrong length, NaN/inf, non-positive limit, ...
    /// `name` is the argument (e.g. `tau_max[3]`, `waypoints[2][1]`).
    #[error("invalid argument `{name}`: {reason}")]
    InvalidArgument { name: String, reason: String },

    /// A file could not be read or written.
    #[error("{path}: {source}")]
    Io {
        path: String,
        #[source]
        source: std::io::Error,
    },

    /// The URDF is not valid XML, not a robot, or describes no usable serial chain.
    #[error("URDF: {0}")]
    Urdf(String),

    /// A base or tip link name that the URDF does not contain.
    #[error("unknown link `{name}` (the URDF has: {known})")]
    UnknownLink { name: String, known: String },

    /// The joint path is malformed (repeated waypoints, non-increasing breakpoints, ...).
    #[error("path: {0}")]
    Path(String),

    /// No parameterization satisfies the limits. `grid_point` is the first grid index
    /// (in planning order) where the feasible set is empty, `joint` the limiting joint.
    #[error(
        "infeasible at grid point {grid_point} (s = {s:.6}){}: {detail}",
        joint_suffix(*joint, *limit)
    )]
    Infeasible {
        grid_point: usize,
        s: f64,
        joint: Option<usize>,
        limit: Option<LimitKind>,
        detail: String,
    },

    /// The request is well formed but asks for something this build does not do.
    #[error("unsupported: {0}")]
    Unsupported(String),

    /// A numerical solver failed (not an infeasibility of the problem itself).
    #[error("solver: {0}")]
    Solver(String),

    /// The EtherCAT bus could not be opened or configured: no such interface, wrong
    /// number of drives, an SDO or PDO configuration a drive refused, a missing mandatory
    /// object, an AL state not reached. The message names the drive and the object.
    #[error("EtherCAT: {0}")]
    EtherCat(String),

    /// The executor is already executing a trajectory (from another thread).
    #[error("busy: {0}")]
    Busy(String),
}

fn joint_suffix(joint: Option<usize>, limit: Option<LimitKind>) -> String {
    match (joint, limit) {
        (Some(j), Some(k)) => format!(", limited by joint {j} {k}"),
        (Some(j), None) => format!(", limited by joint {j}"),
        _ => String::new(),
    }
}

impl Error {
    /// Shorthand for [`Error::InvalidArgument`].
    pub fn invalid(name: impl Into<String>, reason: impl Into<String>) -> Self {
        Error::InvalidArgument {
            name: name.into(),
            reason: reason.into(),
        }
    }
}

/// `Result` with the crate's [`Error`].
pub type Result<T> = std::result::Result<T, Error>;
