//! Robot model: a serial kinematic chain read from a URDF, its spatial inertias and
//! limits, and inverse dynamics by the recursive Newton-Euler algorithm (RNEA).
//!
//! CONTRACT (the rest of the crate relies on exactly these signatures):
//! - no allocation in `inverse_dynamics` / `path_dynamics` (they run in the sampling
//!   path); chains longer than [`MAX_DOF`] are rejected at load time.

/// Largest number of moving joints a chain may have (stack buffers in RNEA).
pub const MAX_DOF: usize = 32;

/// Type of a moving joint of the chain.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JointType {
    /// Rotation about the joint axis, bounded by position limits (rad).
    Revolute,
    /// Rotation about the joint axis without position limits (rad).
    Continuous,
    /// Translation along the joint axis (m).
    Prismatic,
}

/// Limits of one moving joint, from the URDF `<limit>` and `<dynamics>` tags.
/// Units: rad (m), rad/s (m/s), N·m (N). Missing values are `-inf`/`+inf`.
#[derive(Debug, Clone, PartialEq)]
pub struct JointLimit {
    pub lower: f64,
    pub upper: f64,
    /// Maximum |qd|; `+inf` when the URDF gives none (or gives 0).
    pub velocity: f64,
    /// Maximum |tau|; `+inf` when the URDF gives none (or gives 0).
    pub effort: f64,
    /// Coulomb friction magnitude F: friction torque is F·sign(qd).
    pub friction: f64,
}

/// A serial chain with dynamics. Immutable after loading except for gravity.
#[derive(Debug, Clone)]
pub struct Robot {
    // internals owned by src/robot/
}

impl Robot {
    /// Loads a URDF file; `base`/`tip` default to the root link and the single leaf.
    pub fn from_urdf_file(
        path: &std::path::Path,
        base: Option<&str>,
        tip: Option<&str>,
    ) -> crate::Result<Robot> {
        todo!()
    }

    /// Parses URDF XML text; `base`/`tip` as in [`Robot::from_urdf_file`].
    pub fn from_urdf_str(xml: &str, base: Option<&str>, tip: Option<&str>) -> crate::Result<Robot> {
        todo!()
    }

    /// Number of moving joints n.
    pub fn dof(&self) -> usize {
        todo!()
    }

    /// Names of the moving joints, base to tip.
    pub fn joint_names(&self) -> &[String] {
        todo!()
    }

    /// Per-joint limits, base to tip.
    pub fn limits(&self) -> &[JointLimit] {
        todo!()
    }

    /// Gravity acceleration in the base frame, m/s^2 (default (0, 0, -9.81)).
    pub fn gravity(&self) -> [f64; 3] {
        todo!()
    }

    /// Sets gravity in the base frame, m/s^2.
    pub fn set_gravity(&mut self, g: [f64; 3]) {
        todo!()
    }

    /// tau = M(q) qdd + C(q, qd) qd + g(q) + F sign(qd). All slices have length n.
    pub fn inverse_dynamics(&self, q: &[f64], qd: &[f64], qdd: &[f64], tau: &mut [f64]) {
        todo!()
    }

    /// The path-dynamics coefficients of Eq. (3) at one path point, in one pass:
    /// a = M(q) q', b = M(q) q'' + C(q, q') q', c = g(q) + F sign(q'),
    /// so that tau = a sddot + b sdot^2 + c for sdot > 0. All slices have length n.
    pub fn path_dynamics(
        &self,
        q: &[f64],
        dq: &[f64],
        ddq: &[f64],
        a: &mut [f64],
        b: &mut [f64],
        c: &mut [f64],
    ) {
        todo!()
    }
}
