//! What the dynamics see of each moving body: its own links, the side branches locked on
//! it, and on the last body the tip payload.
//!
//! A side branch starts with a moving joint that is not on the chain (a gripper finger, a
//! tool changer's slide). The planner does not move it: it is locked at a stated position
//! (default 0, or the nearest limit when 0 is outside them), and everything below it is
//! lumped into the body it hangs from, so its mass is carried and not dropped. A branch
//! joint whose URDF `<mimic>` names another branch joint follows it
//! (`q = multiplier * q_master + offset`).
//!
//! Frames: every inertia here is kept in the URDF link frame of its body, and rotated
//! into the body's internal frame (z along the joint axis) only when the bodies are
//! rebuilt, so that changing a branch position or the payload re-lumps exactly.

use nalgebra::{Matrix3, Rotation3, Unit, Vector3};

use super::spatial::{BodyInertia, Transform};
use super::urdf::Body;
use crate::error::{Error, Result};

/// Where a side branch hangs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Attach {
    /// On moving body `i` of the chain (its link frame).
    Body(usize),
    /// On the child link of an earlier branch joint (its link frame).
    Branch(usize),
}

/// A branch joint that copies another one: `q = multiplier * q_master + offset`.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Mimic {
    pub master: usize,
    pub multiplier: f64,
    pub offset: f64,
}

/// One moving joint off the chain, with the rigid links below it up to the next one.
#[derive(Debug, Clone)]
pub(crate) struct Branch {
    pub name: String,
    pub attach: Attach,
    /// Pose of the joint frame in the link frame it hangs from, at position 0.
    pub origin: Transform,
    /// Unit joint axis in the joint frame.
    pub axis: Unit<Vector3<f64>>,
    pub prismatic: bool,
    /// Position limits, rad (m); infinite when the URDF gives none.
    pub lower: f64,
    pub upper: f64,
    /// The child link and its fixed-joint descendants, in the child link frame.
    pub inertia: BodyInertia,
    /// The stated position, rad (m); ignored when `mimic` is set.
    pub position: f64,
    pub mimic: Option<Mimic>,
}

impl Branch {
    /// The default locked position: 0, or the nearest limit when 0 is outside them.
    pub fn default_position(lower: f64, upper: f64) -> f64 {
        0.0_f64.clamp(lower, upper)
    }

    fn motion(&self, q: f64) -> Transform {
        if self.prismatic {
            Transform {
                rot: Matrix3::identity(),
                trans: self.axis.into_inner() * q,
            }
        } else {
            Transform {
                rot: Rotation3::from_axis_angle(&self.axis, q).into_inner(),
                trans: Vector3::zeros(),
            }
        }
    }
}

/// The parts of every body's inertia, and how to put them together.
#[derive(Debug, Clone)]
pub(crate) struct Lumping {
    /// Per body: its child link and fixed-joint descendants, in the URDF link frame.
    pub rigid: Vec<BodyInertia>,
    /// Per body: the rotation from its internal frame to its URDF link frame.
    pub frames: Vec<Matrix3<f64>>,
    /// Side branches, every one after the branch it hangs from.
    pub branches: Vec<Branch>,
    /// The tip payload in the tip link frame (zero when none is set).
    pub payload: BodyInertia,
}

impl Lumping {
    /// The position branch `k` is locked at, rad (m).
    pub fn position(&self, k: usize) -> f64 {
        let b = &self.branches[k];
        match b.mimic {
            Some(m) => m.multiplier * self.branches[m.master].position + m.offset,
            None => b.position,
        }
    }

    /// Writes every body's inertia (internal frame) from its parts; `tip` is the pose of
    /// the tip link frame in the last body's internal frame.
    pub fn apply(&self, bodies: &mut [Body], tip: &Transform) {
        let mut sums = self.rigid.clone();
        let mut poses: Vec<(usize, Transform)> = Vec::with_capacity(self.branches.len());
        for (k, b) in self.branches.iter().enumerate() {
            let (body, parent) = match b.attach {
                Attach::Body(i) => (i, Transform::identity()),
                Attach::Branch(p) => poses[p],
            };
            let pose = parent
                .compose(&b.origin)
                .compose(&b.motion(self.position(k)));
            sums[body] = sums[body].add(&b.inertia.transformed(&pose));
            poses.push((body, pose));
        }
        for ((body, sum), frame) in bodies.iter_mut().zip(&sums).zip(&self.frames) {
            body.inertia = sum.rotated_into(frame);
        }
        if let Some(last) = bodies.last_mut() {
            last.inertia = last.inertia.add(&self.payload.transformed(tip));
        }
    }

    /// The index of branch joint `name`; an unknown name is an error listing them.
    pub fn find(&self, name: &str) -> Result<usize> {
        self.branches
            .iter()
            .position(|b| b.name == name)
            .ok_or_else(|| {
                let known: Vec<&str> = self.branches.iter().map(|b| b.name.as_str()).collect();
                Error::invalid(
                    "joint",
                    if known.is_empty() {
                        format!("`{name}` is not a branch joint: the robot has no side branches")
                    } else {
                        format!(
                            "`{name}` is not a branch joint (the branch joints are {})",
                            known.join(", ")
                        )
                    },
                )
            })
    }

    /// Locks branch joint `name` at `position`, rad (m). Errors name the joint: unknown
    /// (listing the branch joints), a mimic joint (set its master), a non-finite
    /// position, or one outside the joint's URDF limits.
    pub fn set_position(&mut self, name: &str, position: f64) -> Result<()> {
        let k = self.find(name)?;
        let b = &mut self.branches[k];
        if let Some(m) = b.mimic {
            let master = &self.branches[m.master].name;
            return Err(Error::invalid(
                "joint",
                format!("branch joint `{name}` mimics `{master}`: set `{master}` instead"),
            ));
        }
        if !position.is_finite() {
            return Err(Error::invalid(
                "position",
                format!("must be finite, got {position}"),
            ));
        }
        if position < b.lower || position > b.upper {
            return Err(Error::invalid(
                "position",
                format!(
                    "{position} is outside the limits [{}, {}] of branch joint `{name}`",
                    b.lower, b.upper
                ),
            ));
        }
        b.position = position;
        Ok(())
    }
}
