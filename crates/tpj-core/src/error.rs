//! The planner's error type. Every variant names what is wrong (argument, joint, grid
//! point, waypoint, limit) as fields and in its message; the C ABI maps each variant to
//! one `TpjStatus`.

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

    /// The URDF is not valid XML, not a robot, or describes no usable serial chain;
    /// `detail` names the link or joint concerned.
    #[error("URDF: {detail}")]
    Urdf { detail: String },

    /// A base or tip link name that the URDF does not contain.
    #[error("unknown link `{name}` (the URDF has: {known})")]
    UnknownLink { name: String, known: String },

    /// The joint path is malformed (repeated waypoints, non-increasing breakpoints, ...).
    /// `index` is the waypoint, breakpoint or segment concerned and `joint` the joint,
    /// where the problem has one.
    #[error("path: {detail}")]
    Path {
        index: Option<usize>,
        joint: Option<usize>,
        detail: String,
    },

    /// The path takes joint `joint` to `position` at `s`, beyond its position limit
    /// `limit` (the lower one when `position < limit`). Shown as a path error.
    #[error(
        "path: joint {joint} reaches {position} at s = {s:.6}, {} its position limit {limit} \
         by {:.3e} (the path overshoots between waypoints, or a waypoint is outside the range)",
        if .position < .limit { "below" } else { "above" },
        (.position - .limit).abs()
    )]
    PositionLimit {
        joint: usize,
        s: f64,
        position: f64,
        limit: f64,
    },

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

    /// The request is well formed but asks for something this build or method does not
    /// do; `option` names the setting concerned.
    #[error("unsupported: {detail}")]
    Unsupported {
        option: &'static str,
        detail: String,
    },

    /// A numerical solver failed (not an infeasibility of the problem itself);
    /// `solver` names it (`clarabel`, `forward dynamics`).
    #[error("solver: {detail}")]
    Solver {
        solver: &'static str,
        detail: String,
    },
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

    /// Shorthand for an [`Error::Path`] about the path as a whole.
    pub fn path(detail: impl Into<String>) -> Self {
        Error::Path {
            index: None,
            joint: None,
            detail: detail.into(),
        }
    }

    /// The same error with `prefix` before the name of an invalid argument (`config->`
    /// and `cpu` give `config->cpu`), so that it names the argument as a caller of
    /// another layer spells it; any other error unchanged.
    pub fn with_argument_prefix(self, prefix: &str) -> Self {
        match self {
            Error::InvalidArgument { name, reason } => Error::InvalidArgument {
                name: format!("{prefix}{name}"),
                reason,
            },
            other => other,
        }
    }
}

/// `Result` with the crate's [`Error`].
pub type Result<T> = std::result::Result<T, Error>;
