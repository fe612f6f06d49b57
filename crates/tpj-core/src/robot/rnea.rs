//! Recursive Newton-Euler inverse dynamics on the precomputed chain.
//!
//! Every body frame is the internal frame of [`super::urdf`] (joint axis = local z), so a
//! joint transform is the constant rotation `E` times `Rz(q)` (revolute) or `E` with the
//! origin moved by `q` along `E e_z` (prismatic). Quantities of body `i` are expressed in
//! its own frame: angular velocity `w`, angular acceleration `dw`, classical linear
//! acceleration `a` of the frame origin; wrenches are force `f` and moment `n` about the
//! frame origin. Gravity enters as a base acceleration of `-g`.
//!
//! The forward pass runs on the way down a recursion over the bodies and the backward
//! pass on the way back up, so that per-body state lives in stack frames: nothing is
//! allocated or zero-filled, whatever the number of joints (at most [`super::MAX_DOF`]).
//!
//! Several acceleration channels share one pass ([`Motion`]): the joint rotation
//! `R = E Rz(q)` is built once per body and applied to the vectors of all channels at
//! once, stored by coordinate ([`Stack`]) so that it vectorizes. Only the last channel
//! has a velocity; [`rnea`] uses one channel, [`path_dynamics`] two (`a` at rest, `b`
//! moving) plus a gravity channel `c` reduced to the subtree mass and first moment.

use nalgebra::{Matrix3, Vector3};

use super::spatial::BodyInertia;
use super::urdf::Body;

type V3 = Vector3<f64>;

/// The joint transform of one body at joint position `q`: the rotation `R = E Rz(q)`
/// (`R = E` for a prismatic joint), stored by columns, maps body coordinates to parent
/// coordinates; `p` is the body origin in the parent frame (m).
struct JointFrame {
    r: [V3; 3],
    p: V3,
}

impl JointFrame {
    #[inline(always)]
    fn new(body: &Body, q: f64) -> Self {
        let col = |k: usize| V3::new(body.e[(0, k)], body.e[(1, k)], body.e[(2, k)]);
        let (e0, e1, e2) = (col(0), col(1), col(2));
        if body.prismatic {
            JointFrame {
                r: [e0, e1, e2],
                p: body.p + e2 * q,
            }
        } else {
            let (sin, cos) = q.sin_cos();
            JointFrame {
                r: [e0 * cos + e1 * sin, e1 * cos - e0 * sin, e2],
                p: body.p,
            }
        }
    }

    /// Parent coordinates -> body coordinates: `R^T v`.
    #[inline(always)]
    fn to_body(&self, v: &V3) -> V3 {
        V3::new(self.r[0].dot(v), self.r[1].dot(v), self.r[2].dot(v))
    }

    /// Body coordinates -> parent coordinates: `R v`.
    #[inline(always)]
    fn to_parent(&self, v: &V3) -> V3 {
        self.r[0] * v.x + self.r[1] * v.y + self.r[2] * v.z
    }

    /// [`JointFrame::to_body`] of every column.
    #[inline(always)]
    fn stack_to_body<const K: usize>(&self, v: &Stack<K>) -> Stack<K> {
        let r = &self.r;
        Stack::map(|k| {
            let d = |c: &V3| c.x * v.x[k] + c.y * v.y[k] + c.z * v.z[k];
            [d(&r[0]), d(&r[1]), d(&r[2])]
        })
    }

    /// [`JointFrame::to_parent`] of every column.
    #[inline(always)]
    fn stack_to_parent<const K: usize>(&self, v: &Stack<K>) -> Stack<K> {
        let r = &self.r;
        Stack::map(|k| {
            let (x, y, z) = (v.x[k], v.y[k], v.z[k]);
            [
                r[0].x * x + r[1].x * y + r[2].x * z,
                r[0].y * x + r[1].y * y + r[2].y * z,
                r[0].z * x + r[1].z * y + r[2].z * z,
            ]
        })
    }

    /// Body wrenches moved to the parent frame, moments about the parent origin.
    #[inline(always)]
    fn wrench_to_parent<const K: usize>(&self, w: &Wrench<K>) -> Wrench<K> {
        let f = self.stack_to_parent(&w.f);
        Wrench {
            n: self.stack_to_parent(&w.n).add(&f.crossed_by(&self.p)),
            f,
        }
    }

    /// Body mass and first moment moved to the parent frame, about the parent origin.
    #[inline(always)]
    fn mass_moment_to_parent(&self, m: &MassMoment) -> MassMoment {
        MassMoment {
            mass: m.mass,
            h: self.to_parent(&m.h) + self.p * m.mass,
        }
    }
}

/// `K` vectors of one frame stored by coordinate, so that one rotation or cross product
/// applies to all of them as a 3 x K matrix product that vectorizes over the columns.
#[derive(Clone, Copy)]
struct Stack<const K: usize> {
    x: [f64; K],
    y: [f64; K],
    z: [f64; K],
}

impl<const K: usize> Stack<K> {
    const ZERO: Self = Stack {
        x: [0.0; K],
        y: [0.0; K],
        z: [0.0; K],
    };

    /// `v` in column `k`, zero elsewhere.
    #[inline(always)]
    fn only(k: usize, v: &V3) -> Self {
        Self::map(|j| if j == k { [v.x, v.y, v.z] } else { [0.0; 3] })
    }

    /// `z[k]` along local z in every column `k`.
    #[inline(always)]
    fn along_z(z: &[f64; K]) -> Self {
        Stack {
            x: [0.0; K],
            y: [0.0; K],
            z: *z,
        }
    }

    /// Column-wise `f(x, y, z)` for every column.
    #[inline(always)]
    fn map(f: impl Fn(usize) -> [f64; 3]) -> Self {
        let mut s = Self::ZERO;
        for k in 0..K {
            [s.x[k], s.y[k], s.z[k]] = f(k);
        }
        s
    }

    #[inline(always)]
    fn add(&self, o: &Self) -> Self {
        Self::map(|k| [self.x[k] + o.x[k], self.y[k] + o.y[k], self.z[k] + o.z[k]])
    }

    #[inline(always)]
    fn scale(&self, s: f64) -> Self {
        Self::map(|k| [self.x[k] * s, self.y[k] * s, self.z[k] * s])
    }

    /// `col_k x v` for every column.
    #[inline(always)]
    fn cross(&self, v: &V3) -> Self {
        Self::map(|k| {
            [
                self.y[k] * v.z - self.z[k] * v.y,
                self.z[k] * v.x - self.x[k] * v.z,
                self.x[k] * v.y - self.y[k] * v.x,
            ]
        })
    }

    /// `v x col_k` for every column.
    #[inline(always)]
    fn crossed_by(&self, v: &V3) -> Self {
        Self::map(|k| {
            [
                v.y * self.z[k] - v.z * self.y[k],
                v.z * self.x[k] - v.x * self.z[k],
                v.x * self.y[k] - v.y * self.x[k],
            ]
        })
    }

    /// `m col_k` for every column.
    #[inline(always)]
    fn mul_by(&self, m: &Matrix3<f64>) -> Self {
        Self::map(|k| {
            let r =
                |i: usize| m[(i, 0)] * self.x[k] + m[(i, 1)] * self.y[k] + m[(i, 2)] * self.z[k];
            [r(0), r(1), r(2)]
        })
    }
}

/// `K` wrenches: forces (N) and moments about the frame origin (N·m), by column.
#[derive(Clone, Copy)]
struct Wrench<const K: usize> {
    f: Stack<K>,
    n: Stack<K>,
}

impl<const K: usize> Wrench<K> {
    #[inline(always)]
    fn add(&self, o: &Self) -> Self {
        Wrench {
            f: self.f.add(&o.f),
            n: self.n.add(&o.n),
        }
    }

    /// The generalized force along the joint axis (local z) of wrench `k`.
    #[inline(always)]
    fn joint_force(&self, k: usize, prismatic: bool) -> f64 {
        if prismatic { self.f.z[k] } else { self.n.z[k] }
    }
}

/// Velocity and acceleration state of one body frame in `K` channels that share one
/// velocity: the last channel moves with angular velocity `w`, the others are at rest
/// (zero velocity, so without velocity products). Column `k` of `dw` and `a` is the
/// angular acceleration and the classical linear acceleration of the frame origin in
/// channel `k`.
#[derive(Clone, Copy)]
struct Motion<const K: usize> {
    w: V3,
    dw: Stack<K>,
    a: Stack<K>,
}

impl<const K: usize> Motion<K> {
    /// The moving channel.
    const MOVING: usize = K - 1;

    /// Newton-Euler step: the motion of a body from its parent's, for joint velocity `qd`
    /// in the moving channel and joint acceleration `qdd[k]` in channel `k`.
    #[inline(always)]
    fn propagate(&self, prismatic: bool, fr: &JointFrame, qd: f64, qdd: &[f64; K]) -> Self {
        // Whole-stack updates only: writing single lanes of a stack stalls the vector
        // loads that follow (store forwarding).
        let p = &fr.p;
        let a_o = self
            .a
            .add(&self.dw.cross(p))
            .add(&Stack::only(Self::MOVING, &self.w.cross(&self.w.cross(p))));
        let w_in = fr.to_body(&self.w);
        let dw_in = fr.stack_to_body(&self.dw);
        let a_in = fr.stack_to_body(&a_o);
        let joint = Stack::along_z(qdd);
        // Velocity product of the moving channel with the joint rate z qd, z = e_z.
        let w_x_z = V3::new(w_in.y * qd, -w_in.x * qd, 0.0);
        if prismatic {
            // Coriolis 2 w x (z qd).
            let coriolis = Stack::only(Self::MOVING, &(w_x_z * 2.0));
            Motion {
                w: w_in,
                dw: dw_in,
                a: a_in.add(&joint).add(&coriolis),
            }
        } else {
            Motion {
                w: w_in + V3::new(0.0, 0.0, qd),
                dw: dw_in.add(&joint).add(&Stack::only(Self::MOVING, &w_x_z)),
                a: a_in,
            }
        }
    }

    /// Newton-Euler wrenches of one body: the force/moment it needs in each channel.
    #[inline(always)]
    fn wrench(&self, i: &BodyInertia) -> Wrench<K> {
        let w = &self.w;
        let f = self.a.scale(i.mass).add(&self.dw.cross(&i.h));
        let n = self.dw.mul_by(&i.rot).add(&self.a.crossed_by(&i.h));
        Wrench {
            f: f.add(&Stack::only(Self::MOVING, &w.cross(&w.cross(&i.h)))),
            n: n.add(&Stack::only(Self::MOVING, &w.cross(&(i.rot * w)))),
        }
    }
}

/// Mass (kg) and first moment of mass about the frame origin (kg·m) of a set of bodies.
/// Under one common acceleration `a` (no rotation) they need the wrench
/// `f = mass a`, `n = h x a`.
#[derive(Clone, Copy)]
struct MassMoment {
    mass: f64,
    h: V3,
}

impl MassMoment {
    #[inline(always)]
    fn add(&self, o: &MassMoment) -> MassMoment {
        MassMoment {
            mass: self.mass + o.mass,
            h: self.h + o.h,
        }
    }

    /// The generalized force along the joint axis (local z) to hold the set under the
    /// common acceleration `a`.
    #[inline(always)]
    fn joint_force(&self, prismatic: bool, a: &V3) -> f64 {
        if prismatic {
            self.mass * a.z
        } else {
            self.h.x * a.y - self.h.y * a.x
        }
    }
}

/// `sign(x)` with `sign(0) = 0`.
#[inline(always)]
pub(crate) fn sign(x: f64) -> f64 {
    if x > 0.0 {
        1.0
    } else if x < 0.0 {
        -1.0
    } else {
        0.0
    }
}

/// RNEA without friction: `tau = M qdd + C qd + g` for base acceleration `-gravity`.
pub(crate) fn rnea(
    bodies: &[Body],
    gravity: &V3,
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
    tau: &mut [f64],
) {
    let base = Motion {
        w: V3::zeros(),
        dw: Stack::ZERO,
        a: Stack::map(|_| (-gravity).into()),
    };
    rnea_rec(bodies, 0, q, qd, qdd, &base, tau);
}

/// One body of [`rnea`]: forward step, then the bodies beyond, then the joint force of
/// body `i`; returns the wrench of bodies `i..` in the parent frame.
fn rnea_rec(
    bodies: &[Body],
    i: usize,
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
    parent: &Motion<1>,
    tau: &mut [f64],
) -> Wrench<1> {
    let body = &bodies[i];
    let fr = JointFrame::new(body, q[i]);
    let m = parent.propagate(body.prismatic, &fr, qd[i], &[qdd[i]]);
    let mut w = m.wrench(&body.inertia);
    if i + 1 < bodies.len() {
        w = w.add(&rnea_rec(bodies, i + 1, q, qd, qdd, &m, tau));
    }
    tau[i] = w.joint_force(0, body.prismatic);
    fr.wrench_to_parent(&w)
}

/// Channel of `a = M q'` in [`path_dynamics`]: at rest, joint accelerations q'.
const CHANNEL_A: usize = 0;
/// Channel of `b = M q'' + C(q, q') q'`: joint velocities q', accelerations q''.
const CHANNEL_B: usize = 1;

/// Base-side state of the three channels of [`path_dynamics`].
#[derive(Clone, Copy)]
struct PathMotion {
    /// The `a` and `b` channels.
    ab: Motion<2>,
    /// `c` channel: every body at rest under gravity, linear acceleration `-g` (m/s^2).
    c: V3,
}

/// Tip-side result of the three channels of [`path_dynamics`] for the bodies from one
/// body to the tip: the wrenches of the `a` and `b` channels and the mass and first
/// moment that the `c` channel needs.
struct PathWrench {
    ab: Wrench<2>,
    c: MassMoment,
}

/// The coefficients `a = M q'`, `b = M q'' + C(q, q') q'`, `c = g` (no friction) of the
/// path dynamics, in one recursion that shares the joint transforms between the three.
pub(crate) fn path_dynamics(
    bodies: &[Body],
    gravity: &V3,
    q: &[f64],
    dq: &[f64],
    ddq: &[f64],
    out: (&mut [f64], &mut [f64], &mut [f64]),
) {
    let base = PathMotion {
        ab: Motion {
            w: V3::zeros(),
            dw: Stack::ZERO,
            a: Stack::ZERO,
        },
        c: -gravity,
    };
    let (a, b, c) = out;
    path_rec(bodies, 0, q, dq, ddq, &base, a, b, c);
}

/// One body of [`path_dynamics`]: forward step, then the bodies beyond, then the joint
/// forces of body `i`; returns the [`PathWrench`] of bodies `i..` in the parent frame.
#[allow(clippy::too_many_arguments)]
fn path_rec(
    bodies: &[Body],
    i: usize,
    q: &[f64],
    dq: &[f64],
    ddq: &[f64],
    parent: &PathMotion,
    a: &mut [f64],
    b: &mut [f64],
    c: &mut [f64],
) -> PathWrench {
    let body = &bodies[i];
    let inertia = &body.inertia;
    let fr = JointFrame::new(body, q[i]);
    let mut qdd = [0.0; 2];
    qdd[CHANNEL_A] = dq[i];
    qdd[CHANNEL_B] = ddq[i];
    let here = PathMotion {
        ab: parent.ab.propagate(body.prismatic, &fr, dq[i], &qdd),
        c: fr.to_body(&parent.c),
    };
    let mut w = PathWrench {
        ab: here.ab.wrench(inertia),
        c: MassMoment {
            mass: inertia.mass,
            h: inertia.h,
        },
    };
    if i + 1 < bodies.len() {
        let child = path_rec(bodies, i + 1, q, dq, ddq, &here, a, b, c);
        w.ab = w.ab.add(&child.ab);
        w.c = w.c.add(&child.c);
    }
    a[i] = w.ab.joint_force(CHANNEL_A, body.prismatic);
    b[i] = w.ab.joint_force(CHANNEL_B, body.prismatic);
    c[i] = w.c.joint_force(body.prismatic, &here.c);
    PathWrench {
        ab: fr.wrench_to_parent(&w.ab),
        c: fr.mass_moment_to_parent(&w.c),
    }
}
