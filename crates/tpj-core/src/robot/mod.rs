//! Robot model: a serial kinematic chain read from a URDF, its spatial inertias and
//! limits, and inverse dynamics by the recursive Newton-Euler algorithm (RNEA).
//!
//! `inverse_dynamics` and `path_dynamics` never allocate (they run in the sampling path);
//! chains longer than [`MAX_DOF`] are rejected at load time.
//!
//! # Which URDF chain
//!
//! The chain runs from a base link (default: the root of the link tree) to a tip link
//! (default: the only leaf below the base that is reached through at least one moving
//! joint; when there are several, loading fails and names them). Supported joints on the
//! chain are revolute, continuous, prismatic and fixed; floating, planar and spherical
//! joints on the chain are rejected.
//!
//! - Every link rigidly attached to a moving body through fixed joints (on the chain or
//!   in side branches hanging off it) is lumped into that body: the dynamics see one rigid
//!   body per moving joint. Links rigidly attached to the base do not move and are ignored.
//! - Side branches that start with a moving joint not on the chain (a gripper finger, a
//!   second arm) are locked at a stated position (default 0, or the nearest limit when 0
//!   is outside them; [`Robot::set_branch_position`]) and lumped, with everything below
//!   them, into the body they hang from. A branch joint with a `<mimic>` of another branch
//!   joint follows it. Floating and planar joints off the chain are locked at their
//!   origin. Branches hanging from links rigidly attached to the base are ignored (they
//!   never move).
//! - A tip payload ([`Robot::set_payload`]) is one more rigid body on the tip link.
//! - Joint axes need not be unit vectors (they are normalized); a zero axis is an error.
//! - Links without `<inertial>` are massless. A massless link is fine, but a chain with no
//!   mass and no inertia at all is rejected; a joint with nothing massive beyond it gets an
//!   identically zero row in `M`, `C` and `g`.
//! - A revolute or prismatic joint whose limits read `lower = upper = 0` (what URDF 1.0
//!   gives for a missing `<limit>`) has no position limit; continuous joints never have.
//! - Visuals, collisions, materials, transmissions, `gazebo` and other tags are ignored.
//!
//! # Frames and units
//!
//! Gravity, positions and poses are in the base link frame. SI units: m, kg, rad, s,
//! N·m (N for prismatic joints).

use nalgebra::Vector3;

mod crba;
mod forward;
mod lumping;
mod rnea;

pub(crate) use rnea::sign;
mod spatial;
mod urdf;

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
    /// Lowest position, rad (m); `-inf` for continuous joints or when the URDF gives none.
    pub lower: f64,
    /// Highest position, rad (m); `+inf` for continuous joints or when the URDF gives none.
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
    chain: urdf::Chain,
    gravity: Vector3<f64>,
}

impl Robot {
    /// Loads a URDF file; `base`/`tip` default to the root link and the single leaf.
    ///
    /// See the module documentation for how the chain is chosen and lumped. Errors:
    /// [`crate::Error::Io`] (unreadable file), [`crate::Error::UnknownLink`] (a `base` or
    /// `tip` the URDF lacks, listing the links it has), [`crate::Error::Urdf`] (malformed
    /// XML, ambiguous tip, unsupported joint on the chain, zero axis, invalid inertia or
    /// limits, no moving joint, more than [`MAX_DOF`] moving joints, no inertia at all).
    pub fn from_urdf_file(
        path: &std::path::Path,
        base: Option<&str>,
        tip: Option<&str>,
    ) -> crate::Result<Robot> {
        let text = std::fs::read_to_string(path).map_err(|source| crate::Error::Io {
            path: path.display().to_string(),
            source,
        })?;
        Robot::from_urdf_str(&text, base, tip)
    }

    /// Parses URDF XML text; `base`/`tip` as in [`Robot::from_urdf_file`].
    pub fn from_urdf_str(xml: &str, base: Option<&str>, tip: Option<&str>) -> crate::Result<Robot> {
        let model = urdf_rs::read_from_string(xml).map_err(|e| {
            let hint = match joint_limit_without_velocity(xml) {
                Some(joint) => format!(
                    " (the <limit> of joint `{joint}` lacks its required velocity attribute; \
                     velocity=\"0\" means no limit)"
                ),
                None => String::new(),
            };
            crate::Error::Urdf {
                detail: format!("cannot parse the URDF XML: {e}{hint}"),
            }
        })?;
        Ok(Robot {
            chain: urdf::build(&model, base, tip)?,
            gravity: Vector3::new(0.0, 0.0, -9.81),
        })
    }

    /// Number of moving joints n.
    pub fn dof(&self) -> usize {
        self.chain.bodies.len()
    }

    /// Names of the moving joints, base to tip.
    pub fn joint_names(&self) -> &[String] {
        &self.chain.joint_names
    }

    /// Names of the side-branch joints locked on the chain (see the module docs), in URDF
    /// order of discovery from base to tip.
    pub fn branch_joints(&self) -> impl Iterator<Item = &str> {
        self.chain.lumping.branches.iter().map(|b| b.name.as_str())
    }

    /// The position branch joint `name` is locked at, rad (m); a mimic joint reports the
    /// position it follows. An unknown name is [`crate::Error::InvalidArgument`] listing
    /// the branch joints.
    pub fn branch_position(&self, name: &str) -> crate::Result<f64> {
        let lumping = &self.chain.lumping;
        Ok(lumping.position(lumping.find(name)?))
    }

    /// Locks side-branch joint `name` at `position`, rad (m), and re-lumps its body.
    ///
    /// Errors ([`crate::Error::InvalidArgument`]): `name` is not a branch joint (the
    /// message lists them), mimics another joint (set that one), or `position` is not
    /// finite or outside the joint's URDF limits.
    pub fn set_branch_position(&mut self, name: &str, position: f64) -> crate::Result<()> {
        self.chain.lumping.set_position(name, position)?;
        self.relump();
        Ok(())
    }

    /// Sets the payload carried by the tip link, replacing any earlier one (mass 0 removes
    /// it, whatever `com` and `inertia` say): `mass` in kg, `com` the centre of mass in the tip link frame (m), `inertia` the
    /// inertia about the COM in the tip link's axes, kg·m^2, in URDF order
    /// (ixx, ixy, ixz, iyy, iyz, izz).
    ///
    /// Errors ([`crate::Error::InvalidArgument`] naming `mass`, `com` or `inertia`): a
    /// non-finite value, a negative mass, an inertia that is not positive semi-definite.
    pub fn set_payload(
        &mut self,
        mass: f64,
        com: [f64; 3],
        inertia: [f64; 6],
    ) -> crate::Result<()> {
        crate::validate::finite("mass", &[mass])?;
        crate::validate::finite("com", &com)?;
        crate::validate::finite("inertia", &inertia)?;
        if mass < 0.0 {
            return Err(crate::Error::invalid(
                "mass",
                format!("must be >= 0 kg, got {mass}"),
            ));
        }
        if mass == 0.0 {
            self.chain.lumping.payload = spatial::BodyInertia::zero();
            self.relump();
            return Ok(());
        }
        let i_com = urdf::inertia_matrix(inertia);
        if let Some(moments) = urdf::negative_principal_moments(&i_com) {
            return Err(crate::Error::invalid(
                "inertia",
                format!("is not positive semi-definite (principal moments {moments:?} kg·m^2)"),
            ));
        }
        let pose = spatial::Transform {
            rot: nalgebra::Matrix3::identity(),
            trans: Vector3::from(com),
        };
        self.chain.lumping.payload = spatial::BodyInertia::from_com(mass, &i_com, &pose);
        self.relump();
        Ok(())
    }

    /// Rebuilds every body's inertia after a branch position or the payload changed.
    fn relump(&mut self) {
        let chain = &mut self.chain;
        chain.lumping.apply(&mut chain.bodies, &chain.tip);
    }

    /// Per-joint limits, base to tip.
    pub fn limits(&self) -> &[JointLimit] {
        &self.chain.limits
    }

    /// Gravity acceleration in the base frame, m/s^2 (default (0, 0, -9.81)).
    pub fn gravity(&self) -> [f64; 3] {
        self.gravity.into()
    }

    /// Sets gravity in the base frame, m/s^2 (finite values; not checked here).
    pub fn set_gravity(&mut self, g: [f64; 3]) {
        self.gravity = Vector3::from(g);
    }

    /// tau = M(q) qdd + C(q, qd) qd + g(q) + F sign(qd). All slices have length n.
    ///
    /// Units: rad, rad/s, rad/s^2 in; N·m out (m, m/s, m/s^2 and N for prismatic
    /// joints); sign(0) = 0. Does not allocate. Panics if a slice length is not n.
    pub fn inverse_dynamics(&self, q: &[f64], qd: &[f64], qdd: &[f64], tau: &mut [f64]) {
        let lens = [q.len(), qd.len(), qdd.len(), tau.len()];
        self.check_len("inverse_dynamics", &lens);
        rnea::rnea(&self.chain.bodies, &self.gravity, q, qd, qdd, tau);
        for ((t, b), &v) in tau.iter_mut().zip(&self.chain.bodies).zip(qd) {
            *t += b.friction * rnea::sign(v);
        }
    }

    /// The path-dynamics coefficients of Eq. (3) at one path point, in one pass:
    /// a = M(q) q', b = M(q) q'' + C(q, q') q', c = g(q) + F sign(q'),
    /// so that tau = a sddot + b sdot^2 + c for sdot > 0. All slices have length n.
    ///
    /// `dq` = q'(s), `ddq` = q''(s); a and b in N·m per unit of sddot and sdot^2, c in N·m.
    /// One recursion computes the three (joint transforms and sin/cos shared). Friction
    /// uses sign(q'), which is sign(qd) for sdot > 0. Does not allocate. Panics if a slice
    /// length is not n.
    pub fn path_dynamics(
        &self,
        q: &[f64],
        dq: &[f64],
        ddq: &[f64],
        a: &mut [f64],
        b: &mut [f64],
        c: &mut [f64],
    ) {
        let lens = [q.len(), dq.len(), ddq.len(), a.len(), b.len(), c.len()];
        self.check_len("path_dynamics", &lens);
        rnea::path_dynamics(&self.chain.bodies, &self.gravity, q, dq, ddq, (a, b, c));
        for ((ci, body), &v) in c.iter_mut().zip(&self.chain.bodies).zip(dq) {
            *ci += body.friction * rnea::sign(v);
        }
    }

    /// Moving joint types, base to tip.
    pub fn joint_types(&self) -> &[JointType] {
        &self.chain.joint_types
    }

    /// Name of the base link (the fixed frame of gravity, poses and COM positions).
    pub fn base_link(&self) -> &str {
        &self.chain.base_link
    }

    /// Name of the tip link.
    pub fn tip_link(&self) -> &str {
        &self.chain.tip_link
    }

    /// Joint-space inertia matrix M(q), kg·m^2 (kg for prismatic rows/columns), written
    /// row-major into `out` (length n·n), by the composite-rigid-body algorithm. Column j
    /// equals the RNEA torque of a unit acceleration of joint j at rest without gravity;
    /// M is symmetric positive definite when every joint moves some inertia. Does not
    /// allocate.
    pub fn mass_matrix(&self, q: &[f64], out: &mut [f64]) {
        let n = self.dof();
        self.check_len("mass_matrix", &[q.len()]);
        assert_eq!(out.len(), n * n, "mass_matrix: out must have n*n values");
        crba::crba(&self.chain.bodies, q, out);
    }

    /// Gravity torques g(q), N·m (N): the torques that hold the arm at rest at `q`,
    /// without friction. Does not allocate.
    pub fn gravity_torques(&self, q: &[f64], out: &mut [f64]) {
        let n = self.dof();
        self.check_len("gravity_torques", &[q.len(), out.len()]);
        let zero = [0.0; MAX_DOF];
        rnea::rnea(
            &self.chain.bodies,
            &self.gravity,
            q,
            &zero[..n],
            &zero[..n],
            out,
        );
    }

    /// Mass of each moving body, kg: the child link of each moving joint together with
    /// everything lumped into it through fixed joints. Base to tip.
    pub fn body_masses(&self) -> Vec<f64> {
        self.chain.bodies.iter().map(|b| b.inertia.mass).collect()
    }

    /// Centre of mass of each moving body (as in [`Robot::body_masses`]) in the base frame
    /// at `q`, m; a massless body reports its frame origin. `out` has length n.
    pub fn com_positions(&self, q: &[f64], out: &mut [[f64; 3]]) {
        self.check_len("com_positions", &[q.len(), out.len()]);
        let mut pose = spatial::Transform::identity();
        for ((body, &qi), o) in self.chain.bodies.iter().zip(q).zip(out.iter_mut()) {
            pose = pose.compose(&body_transform(body, qi));
            let i = &body.inertia;
            let local = if i.mass > 0.0 {
                i.h / i.mass
            } else {
                Vector3::zeros()
            };
            *o = pose.apply(&local).into();
        }
    }

    /// Pose of the tip link frame in the base frame at `q`, as a row-major homogeneous
    /// 4x4 matrix (rotation in the upper-left 3x3, position in m in the last column).
    pub fn tip_pose(&self, q: &[f64]) -> [[f64; 4]; 4] {
        self.check_len("tip_pose", &[q.len()]);
        let mut pose = spatial::Transform::identity();
        for (body, &qi) in self.chain.bodies.iter().zip(q) {
            pose = pose.compose(&body_transform(body, qi));
        }
        let pose = pose.compose(&self.chain.tip);
        let mut m = [[0.0; 4]; 4];
        for (r, row) in m.iter_mut().enumerate().take(3) {
            for (c, v) in row.iter_mut().enumerate().take(3) {
                *v = pose.rot[(r, c)];
            }
            row[3] = pose.trans[r];
        }
        m[3][3] = 1.0;
        m
    }

    /// Panics unless every joint vector has length n (a caller bug, not a data error).
    fn check_len(&self, what: &str, lens: &[usize]) {
        let n = self.dof();
        assert!(
            lens.iter().all(|&l| l == n),
            "{what}: every joint vector must have length dof = {n}, got lengths {lens:?}"
        );
    }
}

/// The transform of one body frame in its parent's frame at joint position `q`.
fn body_transform(body: &urdf::Body, q: f64) -> spatial::Transform {
    if body.prismatic {
        spatial::Transform {
            rot: body.e,
            trans: body.p + body.e.column(2) * q,
        }
    } else {
        let rz = nalgebra::Rotation3::from_axis_angle(&Vector3::z_axis(), q);
        spatial::Transform {
            rot: body.e * rz.matrix(),
            trans: body.p,
        }
    }
}

/// The first joint whose `<limit>` has no `velocity` attribute, which URDF requires (a
/// common slip in hand-written files that urdf-rs reports only as a missing field).
fn joint_limit_without_velocity(xml: &str) -> Option<String> {
    let doc = roxmltree::Document::parse(xml).ok()?;
    doc.descendants()
        .filter(|n| n.has_tag_name("joint"))
        .find(|joint| {
            joint
                .children()
                .any(|c| c.has_tag_name("limit") && c.attribute("velocity").is_none())
        })
        .map(|joint| joint.attribute("name").unwrap_or("(unnamed)").to_string())
}
