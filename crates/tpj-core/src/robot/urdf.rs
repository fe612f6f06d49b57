//! URDF -> serial chain: picks the chain between a base and a tip link, lumps every
//! fixed-joint descendant into the moving body it is rigidly attached to, collects the
//! side branches (see [`super::lumping`]), and precomputes the constant part of every
//! joint transform.
//!
//! Internal frames: body `i` (the child link of moving joint `i`) is expressed in its URDF
//! link frame rotated by a constant `Q_i` whose z axis is the joint axis, so that the joint
//! motion is always a rotation about / translation along local z. The base frame is the
//! base link's URDF frame, unrotated.

use std::collections::HashMap;

use nalgebra::{Matrix3, SymmetricEigen, Vector3};

use super::lumping::{Attach, Branch, Lumping, Mimic};
use super::spatial::{BodyInertia, Transform, frame_with_z};
use super::{JointLimit, JointType, MAX_DOF};
use crate::error::{Error, Result};

/// One moving joint and the rigid body it carries.
#[derive(Debug, Clone)]
pub(crate) struct Body {
    /// `true` for prismatic (translation along local z), `false` for rotation about it.
    pub prismatic: bool,
    /// Rotation from this body's internal frame at q = 0 to the parent's internal frame.
    pub e: Matrix3<f64>,
    /// Origin of this body's frame in the parent's internal frame at q = 0, m.
    pub p: Vector3<f64>,
    /// Lumped inertia in this body's internal frame (written by [`Lumping::apply`]).
    pub inertia: BodyInertia,
    /// Coulomb friction magnitude, N·m (N).
    pub friction: f64,
}

/// The serial chain read from a URDF.
#[derive(Debug, Clone)]
pub(crate) struct Chain {
    pub bodies: Vec<Body>,
    pub joint_names: Vec<String>,
    pub joint_types: Vec<JointType>,
    pub limits: Vec<JointLimit>,
    pub base_link: String,
    pub tip_link: String,
    /// Pose of the tip link frame in the last body's internal frame.
    pub tip: Transform,
    /// The parts of every body's inertia: own links, side branches, payload.
    pub lumping: Lumping,
}

fn urdf_err(msg: impl Into<String>) -> Error {
    Error::Urdf { detail: msg.into() }
}

fn check_finite(what: &str, values: &[f64]) -> Result<()> {
    if values.iter().all(|v| v.is_finite()) {
        Ok(())
    } else {
        Err(urdf_err(format!("{what} must be finite, got {values:?}")))
    }
}

fn origin(pose: &urdf_rs::Pose, what: &str) -> Result<Transform> {
    check_finite(&format!("{what} origin xyz"), &pose.xyz.0)?;
    check_finite(&format!("{what} origin rpy"), &pose.rpy.0)?;
    Ok(Transform::from_xyz_rpy(pose.xyz.0, pose.rpy.0))
}

/// The symmetric inertia matrix of URDF's (ixx, ixy, ixz, iyy, iyz, izz), kg·m^2.
pub(crate) fn inertia_matrix(i: [f64; 6]) -> Matrix3<f64> {
    let [ixx, ixy, ixz, iyy, iyz, izz] = i;
    Matrix3::new(
        ixx, ixy, ixz, //
        ixy, iyy, iyz, //
        ixz, iyz, izz,
    )
}

/// The principal moments of `i` when one is negative beyond rounding (not positive
/// semi-definite), else `None`.
pub(crate) fn negative_principal_moments(i: &Matrix3<f64>) -> Option<Vec<f64>> {
    let eig = SymmetricEigen::new(*i).eigenvalues;
    let scale = i.norm().max(f64::MIN_POSITIVE);
    eig.iter()
        .any(|&l| l < -1e-9 * scale)
        .then(|| eig.as_slice().to_vec())
}

/// The inertia of one link in its own frame (zero when it has no `<inertial>`).
fn link_inertia(link: &urdf_rs::Link) -> Result<BodyInertia> {
    let inertial = &link.inertial;
    let m = inertial.mass.value;
    let i = &inertial.inertia;
    let what = format!("link `{}` inertial", link.name);
    check_finite(&format!("{what} mass"), &[m])?;
    check_finite(
        &format!("{what} inertia"),
        &[i.ixx, i.ixy, i.ixz, i.iyy, i.iyz, i.izz],
    )?;
    if m < 0.0 {
        return Err(urdf_err(format!("{what}: mass must be >= 0, got {m}")));
    }
    let i_com = inertia_matrix([i.ixx, i.ixy, i.ixz, i.iyy, i.iyz, i.izz]);
    if let Some(moments) = negative_principal_moments(&i_com) {
        return Err(urdf_err(format!(
            "{what}: inertia tensor is not positive semi-definite (principal moments {moments:?})"
        )));
    }
    let pose = origin(&inertial.origin, &what)?;
    Ok(BodyInertia::from_com(m, &i_com, &pose))
}

fn joint_limit(j: &urdf_rs::Joint, ty: JointType) -> Result<JointLimit> {
    let l = &j.limit;
    let what = format!("joint `{}` limit", j.name);
    for (name, v) in [
        ("lower", l.lower),
        ("upper", l.upper),
        ("velocity", l.velocity),
        ("effort", l.effort),
    ] {
        if v.is_nan() {
            return Err(urdf_err(format!("{what}: {name} is NaN")));
        }
    }
    for (name, v) in [("velocity", l.velocity), ("effort", l.effort)] {
        if v < 0.0 {
            return Err(urdf_err(format!("{what}: {name} must be >= 0, got {v}")));
        }
    }
    let unbounded = |v: f64| if v == 0.0 { f64::INFINITY } else { v };
    let (lower, upper) = match ty {
        JointType::Continuous => (f64::NEG_INFINITY, f64::INFINITY),
        // URDF 1.0 readers give 0/0 for a missing <limit>: treat it as no position limit.
        _ if l.lower == 0.0 && l.upper == 0.0 => (f64::NEG_INFINITY, f64::INFINITY),
        _ => (l.lower, l.upper),
    };
    if lower > upper {
        return Err(urdf_err(format!(
            "{what}: lower ({lower}) is above upper ({upper})"
        )));
    }
    let friction = j.dynamics.as_ref().map_or(0.0, |d| d.friction);
    if !(friction.is_finite() && friction >= 0.0) {
        return Err(urdf_err(format!(
            "joint `{}` dynamics: friction must be finite and >= 0, got {friction}",
            j.name
        )));
    }
    Ok(JointLimit {
        lower,
        upper,
        velocity: unbounded(l.velocity),
        effort: unbounded(l.effort),
        friction,
    })
}

/// The link tree of a URDF: names, parent joint of every link, child joints of every link.
struct Tree<'a> {
    model: &'a urdf_rs::Robot,
    index: HashMap<&'a str, usize>,
    parent_joint: Vec<Option<usize>>,
    child_joints: Vec<Vec<usize>>,
}

impl<'a> Tree<'a> {
    fn new(model: &'a urdf_rs::Robot) -> Result<Self> {
        if model.links.is_empty() {
            return Err(urdf_err("the robot has no <link>"));
        }
        let mut index = HashMap::new();
        for (i, l) in model.links.iter().enumerate() {
            if index.insert(l.name.as_str(), i).is_some() {
                return Err(urdf_err(format!("link `{}` is defined twice", l.name)));
            }
        }
        let n = model.links.len();
        let mut parent_joint = vec![None; n];
        let mut child_joints = vec![Vec::new(); n];
        for (ji, j) in model.joints.iter().enumerate() {
            let find = |name: &str, role: &str| {
                index.get(name).copied().ok_or_else(|| {
                    urdf_err(format!(
                        "joint `{}` names {role} link `{name}`, which is not defined",
                        j.name
                    ))
                })
            };
            let p = find(&j.parent.link, "parent")?;
            let c = find(&j.child.link, "child")?;
            if let Some(other) = parent_joint[c] {
                let other: &urdf_rs::Joint = &model.joints[other];
                return Err(urdf_err(format!(
                    "link `{}` is the child of two joints (`{}` and `{}`)",
                    j.child.link, other.name, j.name
                )));
            }
            parent_joint[c] = Some(ji);
            child_joints[p].push(ji);
        }
        let tree = Tree {
            model,
            index,
            parent_joint,
            child_joints,
        };
        // With one parent per link, a cycle is the only way to walk up more than n steps.
        for start in 0..n {
            let mut link = start;
            let mut steps = 0;
            while let Some(j) = tree.parent_joint[link] {
                link = tree.parent_link(j);
                steps += 1;
                if steps > n {
                    return Err(urdf_err(format!(
                        "the joints form a cycle through link `{}`",
                        model.links[start].name
                    )));
                }
            }
        }
        Ok(tree)
    }

    fn parent_link(&self, joint: usize) -> usize {
        let parent = &self.model.joints[joint].parent.link;
        self.index[parent.as_str()]
    }

    fn child_link(&self, joint: usize) -> usize {
        self.index[self.model.joints[joint].child.link.as_str()]
    }

    fn name(&self, link: usize) -> &str {
        &self.model.links[link].name
    }

    fn lookup(&self, name: &str) -> Result<usize> {
        self.index
            .get(name)
            .copied()
            .ok_or_else(|| Error::UnknownLink {
                name: name.to_owned(),
                known: self.names(0..self.model.links.len()),
            })
    }

    fn names(&self, links: impl IntoIterator<Item = usize>) -> String {
        links
            .into_iter()
            .map(|l| self.name(l))
            .collect::<Vec<_>>()
            .join(", ")
    }

    /// Joints from `base` down to `tip`, or `None` when `tip` is not below `base`.
    fn path(&self, base: usize, tip: usize) -> Option<Vec<usize>> {
        let mut joints = Vec::new();
        let mut link = tip;
        while link != base {
            let j = self.parent_joint[link]?;
            joints.push(j);
            link = self.parent_link(j);
        }
        joints.reverse();
        Some(joints)
    }

    fn is_moving(&self, joint: usize) -> bool {
        self.model.joints[joint].joint_type != urdf_rs::JointType::Fixed
    }

    /// Leaves below `base` reached through at least one moving joint.
    fn tip_candidates(&self, base: usize) -> Vec<usize> {
        let mut out = Vec::new();
        let mut stack = vec![(base, false)];
        while let Some((link, moved)) = stack.pop() {
            let children = &self.child_joints[link];
            if children.is_empty() && moved {
                out.push(link);
            }
            for &j in children.iter().rev() {
                stack.push((self.child_link(j), moved || self.is_moving(j)));
            }
        }
        out
    }

    /// Inertia of `link` and all its fixed-joint descendants except the one reached by
    /// joint `skip`, expressed in the frame in which `link` sits at `pose`. Moving joints
    /// below (except `skip`) start side branches, pushed to `branches` hanging on
    /// `attach`; floating and planar joints off the chain are locked at their origin.
    fn lumped(
        &self,
        link: usize,
        pose: &Transform,
        skip: Option<usize>,
        attach: Attach,
        branches: &mut Vec<Branch>,
    ) -> Result<BodyInertia> {
        let mut sum = link_inertia(&self.model.links[link])?.transformed(pose);
        for &j in &self.child_joints[link] {
            if Some(j) == skip {
                continue;
            }
            let joint = &self.model.joints[j];
            let what = format!("joint `{}`", joint.name);
            let child_pose = pose.compose(&origin(&joint.origin, &what)?);
            let moving = match joint.joint_type {
                urdf_rs::JointType::Revolute => Some((false, JointType::Revolute)),
                urdf_rs::JointType::Continuous => Some((false, JointType::Continuous)),
                urdf_rs::JointType::Prismatic => Some((true, JointType::Prismatic)),
                _ => None,
            };
            let Some((prismatic, ty)) = moving else {
                let lumped =
                    self.lumped(self.child_link(j), &child_pose, None, attach, branches)?;
                sum = sum.add(&lumped);
                continue;
            };
            let limit = joint_limit(joint, ty)?;
            let k = branches.len();
            branches.push(Branch {
                name: joint.name.clone(),
                attach,
                origin: child_pose,
                axis: nalgebra::Unit::new_normalize(unit_axis(joint, &what)?),
                prismatic,
                lower: limit.lower,
                upper: limit.upper,
                inertia: BodyInertia::zero(),
                position: Branch::default_position(limit.lower, limit.upper),
                mimic: None,
            });
            let inertia = self.lumped(
                self.child_link(j),
                &Transform::identity(),
                None,
                Attach::Branch(k),
                branches,
            )?;
            branches[k].inertia = inertia;
        }
        Ok(sum)
    }

    /// Resolves the `<mimic>` tags of branch joints whose master is a branch joint that
    /// does not mimic in turn; any other mimic is ignored (the joint is locked on its own).
    fn link_mimics(&self, branches: &mut [Branch]) {
        let index: HashMap<&str, usize> = branches
            .iter()
            .enumerate()
            .map(|(k, b)| (b.name.as_str(), k))
            .collect();
        let mimics: Vec<Option<Mimic>> = branches
            .iter()
            .map(|b| {
                let joint = self.model.joints.iter().find(|j| j.name == b.name)?;
                let m = joint.mimic.as_ref()?;
                let master = *index.get(m.joint.as_str())?;
                let master_joint = self.model.joints.iter().find(|j| j.name == m.joint)?;
                master_joint.mimic.is_none().then_some(Mimic {
                    master,
                    multiplier: m.multiplier.unwrap_or(1.0),
                    offset: m.offset.unwrap_or(0.0),
                })
            })
            .collect();
        for (b, m) in branches.iter_mut().zip(mimics) {
            b.mimic = m;
        }
    }
}

/// The joint's axis, finite and nonzero (not yet normalized).
fn unit_axis(joint: &urdf_rs::Joint, what: &str) -> Result<Vector3<f64>> {
    let axis = Vector3::from(joint.axis.xyz.0);
    check_finite(&format!("{what} axis"), axis.as_slice())?;
    if axis.norm() < 1e-12 {
        return Err(urdf_err(format!("{what} has a zero axis")));
    }
    Ok(axis)
}

/// Builds the chain from `base` (default: the root link) to `tip` (default: the only leaf
/// reached through a moving joint).
#[expect(
    clippy::too_many_lines,
    reason = "the chain walk from base to tip, one joint type per arm of one match"
)]
pub(crate) fn build(
    model: &urdf_rs::Robot,
    base: Option<&str>,
    tip: Option<&str>,
) -> Result<Chain> {
    let tree = Tree::new(model)?;
    let base = match base {
        Some(name) => tree.lookup(name)?,
        None => {
            let roots: Vec<usize> = (0..model.links.len())
                .filter(|&l| tree.parent_joint[l].is_none())
                .collect();
            match roots.as_slice() {
                [root] => *root,
                _ => {
                    return Err(urdf_err(format!(
                        "the URDF has {} root links ({}); choose the base link",
                        roots.len(),
                        tree.names(roots.iter().copied())
                    )));
                }
            }
        }
    };
    let tip = match tip {
        Some(name) => tree.lookup(name)?,
        None => {
            let leaves = tree.tip_candidates(base);
            match leaves.as_slice() {
                [leaf] => *leaf,
                [] => {
                    return Err(urdf_err(format!(
                        "no moving joint below base link `{}`",
                        tree.name(base)
                    )));
                }
                _ => {
                    return Err(urdf_err(format!(
                        "the tip link is ambiguous: the chain from `{}` has several leaves ({}); choose the tip link",
                        tree.name(base),
                        tree.names(leaves.iter().copied())
                    )));
                }
            }
        }
    };
    let path = tree.path(base, tip).ok_or_else(|| {
        urdf_err(format!(
            "tip link `{}` is not below base link `{}`",
            tree.name(tip),
            tree.name(base)
        ))
    })?;

    let mut chain = Chain {
        bodies: Vec::new(),
        joint_names: Vec::new(),
        joint_types: Vec::new(),
        limits: Vec::new(),
        base_link: tree.name(base).to_owned(),
        tip_link: tree.name(tip).to_owned(),
        tip: Transform::identity(),
        lumping: Lumping {
            rigid: Vec::new(),
            frames: Vec::new(),
            branches: Vec::new(),
            payload: BodyInertia::zero(),
        },
    };
    // Link-frame inertia of the current body (None while still rigidly on the base),
    // the rotation Q of its internal frame, and the pose of the current link in it.
    let mut current: Option<BodyInertia> = None;
    let mut q_parent = Matrix3::identity();
    let mut acc = Transform::identity();
    for (k, &j) in path.iter().enumerate() {
        let joint = &model.joints[j];
        let what = format!("joint `{}`", joint.name);
        let t_origin = acc.compose(&origin(&joint.origin, &what)?);
        let ty = match joint.joint_type {
            urdf_rs::JointType::Fixed => None,
            urdf_rs::JointType::Revolute => Some(JointType::Revolute),
            urdf_rs::JointType::Continuous => Some(JointType::Continuous),
            urdf_rs::JointType::Prismatic => Some(JointType::Prismatic),
            ref other => {
                let other = format!("{other:?}").to_lowercase();
                return Err(urdf_err(format!(
                    "{what} on the chain is {other}; only revolute, continuous, prismatic and fixed joints are supported"
                )));
            }
        };
        match ty {
            None => acc = t_origin,
            Some(ty) => {
                let axis = unit_axis(joint, &what)?;
                if chain.bodies.len() == MAX_DOF {
                    return Err(urdf_err(format!(
                        "the chain has more than {MAX_DOF} moving joints"
                    )));
                }
                if let Some(prev) = current.take() {
                    chain.lumping.rigid.push(prev);
                    chain.lumping.frames.push(q_parent);
                }
                let q_this = frame_with_z(&axis);
                let limit = joint_limit(joint, ty)?;
                chain.bodies.push(Body {
                    prismatic: ty == JointType::Prismatic,
                    e: q_parent.transpose() * t_origin.rot * q_this,
                    p: q_parent.transpose() * t_origin.trans,
                    inertia: BodyInertia::zero(),
                    friction: limit.friction,
                });
                chain.joint_names.push(joint.name.clone());
                chain.joint_types.push(ty);
                chain.limits.push(limit);
                q_parent = q_this;
                acc = Transform::identity();
                current = Some(BodyInertia::zero());
            }
        }
        let link = tree.child_link(j);
        if let Some(sum) = current.as_mut() {
            let skip = path.get(k + 1).copied();
            let attach = Attach::Body(chain.bodies.len() - 1);
            let lumped = tree.lumped(link, &acc, skip, attach, &mut chain.lumping.branches)?;
            *sum = sum.add(&lumped);
        }
    }
    if let Some(prev) = current {
        chain.lumping.rigid.push(prev);
        chain.lumping.frames.push(q_parent);
    }
    if chain.bodies.is_empty() {
        return Err(urdf_err(format!(
            "the chain from `{}` to `{}` has no moving joint",
            chain.base_link, chain.tip_link
        )));
    }
    chain.tip = Transform {
        rot: q_parent.transpose() * acc.rot,
        trans: q_parent.transpose() * acc.trans,
    };
    tree.link_mimics(&mut chain.lumping.branches);
    chain.lumping.apply(&mut chain.bodies, &chain.tip);
    let inert = chain
        .bodies
        .iter()
        .all(|b| b.inertia.mass == 0.0 && b.inertia.rot.iter().all(|&v| v == 0.0));
    if inert {
        return Err(urdf_err(format!(
            "inertia-less URDF: no link moved by the chain from `{}` to `{}` has mass or inertia \
             (missing or zero <inertial>), so its dynamics would be identically zero",
            chain.base_link, chain.tip_link
        )));
    }
    Ok(chain)
}
