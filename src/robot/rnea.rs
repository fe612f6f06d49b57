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

use nalgebra::{Matrix3, Vector3};

use super::spatial::BodyInertia;
use super::urdf::Body;

type V3 = Vector3<f64>;

/// The joint transform of one body at joint position `q`: `R = E Rz(q)` (identity Rz for
/// a prismatic joint) maps body coordinates to parent coordinates, `p` is the body
/// origin in the parent frame.
struct JointFrame<'a> {
    e: &'a Matrix3<f64>,
    cos: f64,
    sin: f64,
    p: V3,
}

impl<'a> JointFrame<'a> {
    #[inline(always)]
    fn new(body: &'a Body, q: f64) -> Self {
        if body.prismatic {
            JointFrame {
                e: &body.e,
                cos: 1.0,
                sin: 0.0,
                p: body.p + body.e.column(2) * q,
            }
        } else {
            let (sin, cos) = q.sin_cos();
            JointFrame {
                e: &body.e,
                cos,
                sin,
                p: body.p,
            }
        }
    }

    /// Parent coordinates -> body coordinates: `R^T v`.
    #[inline(always)]
    fn to_body(&self, v: &V3) -> V3 {
        let u = self.e.tr_mul(v);
        V3::new(
            self.cos * u.x + self.sin * u.y,
            -self.sin * u.x + self.cos * u.y,
            u.z,
        )
    }

    /// Body coordinates -> parent coordinates: `R v`.
    #[inline(always)]
    fn to_parent(&self, v: &V3) -> V3 {
        let u = V3::new(
            self.cos * v.x - self.sin * v.y,
            self.sin * v.x + self.cos * v.y,
            v.z,
        );
        self.e * u
    }

    /// A body wrench moved to the parent frame, moment about the parent origin.
    #[inline(always)]
    fn wrench_to_parent(&self, w: &Wrench) -> Wrench {
        let f = self.to_parent(&w.f);
        Wrench {
            n: self.to_parent(&w.n) + self.p.cross(&f),
            f,
        }
    }
}

/// Force (N) and moment about the frame origin (N·m).
#[derive(Clone, Copy)]
struct Wrench {
    f: V3,
    n: V3,
}

impl Wrench {
    #[inline(always)]
    fn add(&self, o: &Wrench) -> Wrench {
        Wrench {
            f: self.f + o.f,
            n: self.n + o.n,
        }
    }

    /// The generalized force along the joint axis (local z).
    #[inline(always)]
    fn joint_force(&self, prismatic: bool) -> f64 {
        if prismatic { self.f.z } else { self.n.z }
    }
}

/// Velocity and acceleration state of one body frame.
#[derive(Clone, Copy)]
struct Motion {
    w: V3,
    dw: V3,
    a: V3,
}

/// Full Newton-Euler step: the motion of a body from its parent's and the joint rates.
#[inline(always)]
fn propagate(body: &Body, fr: &JointFrame, parent: &Motion, qd: f64, qdd: f64) -> Motion {
    let p = &fr.p;
    let a_o = parent.a + parent.dw.cross(p) + parent.w.cross(&parent.w.cross(p));
    let w_in = fr.to_body(&parent.w);
    let dw_in = fr.to_body(&parent.dw);
    let a_in = fr.to_body(&a_o);
    if body.prismatic {
        // 2 w x (z qd) with z = e_z.
        let cor = V3::new(w_in.y, -w_in.x, 0.0) * (2.0 * qd);
        Motion {
            w: w_in,
            dw: dw_in,
            a: a_in + cor + V3::new(0.0, 0.0, qdd),
        }
    } else {
        Motion {
            w: V3::new(w_in.x, w_in.y, w_in.z + qd),
            // w_in x (z qd) + z qdd
            dw: dw_in + V3::new(w_in.y * qd, -w_in.x * qd, qdd),
            a: a_in,
        }
    }
}

/// Newton-Euler wrench of one body: the force/moment it needs for its motion.
#[inline(always)]
fn body_wrench(i: &BodyInertia, m: &Motion) -> Wrench {
    let iw = i.rot * m.w;
    Wrench {
        f: m.a * i.mass + m.dw.cross(&i.h) + m.w.cross(&m.w.cross(&i.h)),
        n: i.rot * m.dw + m.w.cross(&iw) + i.h.cross(&m.a),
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
        dw: V3::zeros(),
        a: -gravity,
    };
    rnea_rec(bodies, 0, q, qd, qdd, &base, tau);
}

fn rnea_rec(
    bodies: &[Body],
    i: usize,
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
    parent: &Motion,
    tau: &mut [f64],
) -> Wrench {
    let body = &bodies[i];
    let fr = JointFrame::new(body, q[i]);
    let m = propagate(body, &fr, parent, qd[i], qdd[i]);
    let mut w = body_wrench(&body.inertia, &m);
    if i + 1 < bodies.len() {
        w = w.add(&rnea_rec(bodies, i + 1, q, qd, qdd, &m, tau));
    }
    tau[i] = w.joint_force(body.prismatic);
    fr.wrench_to_parent(&w)
}

/// Base-side state of the three channels of [`path_dynamics`].
#[derive(Clone, Copy)]
struct PathMotion {
    /// `a` channel: zero velocity, acceleration q'. Angular and linear acceleration.
    dw_a: V3,
    a_a: V3,
    /// `b` channel: velocity q', acceleration q''.
    b: Motion,
    /// `c` channel: gravity only (linear acceleration of the frame origin).
    a_c: V3,
}

struct PathWrench {
    a: Wrench,
    b: Wrench,
    c: Wrench,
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
        dw_a: V3::zeros(),
        a_a: V3::zeros(),
        b: Motion {
            w: V3::zeros(),
            dw: V3::zeros(),
            a: V3::zeros(),
        },
        a_c: -gravity,
    };
    let (a, b, c) = out;
    path_rec(bodies, 0, q, dq, ddq, &base, a, b, c);
}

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
    let p = &fr.p;

    // a channel: w = 0 everywhere, so no velocity products.
    let dw_in = fr.to_body(&parent.dw_a);
    let a_in = fr.to_body(&(parent.a_a + parent.dw_a.cross(p)));
    let (dw_a, a_a) = if body.prismatic {
        (dw_in, a_in + V3::new(0.0, 0.0, dq[i]))
    } else {
        (dw_in + V3::new(0.0, 0.0, dq[i]), a_in)
    };
    let wa = Wrench {
        f: a_a * inertia.mass + dw_a.cross(&inertia.h),
        n: inertia.rot * dw_a + inertia.h.cross(&a_a),
    };

    // b channel: the full step with velocity q' and acceleration q''.
    let mb = propagate(body, &fr, &parent.b, dq[i], ddq[i]);
    let wb = body_wrench(inertia, &mb);

    // c channel: a static body under gravity.
    let a_c = fr.to_body(&parent.a_c);
    let wc = Wrench {
        f: a_c * inertia.mass,
        n: inertia.h.cross(&a_c),
    };

    let mut w = PathWrench {
        a: wa,
        b: wb,
        c: wc,
    };
    if i + 1 < bodies.len() {
        let here = PathMotion {
            dw_a,
            a_a,
            b: mb,
            a_c,
        };
        let child = path_rec(bodies, i + 1, q, dq, ddq, &here, a, b, c);
        w.a = w.a.add(&child.a);
        w.b = w.b.add(&child.b);
        w.c = w.c.add(&child.c);
    }
    a[i] = w.a.joint_force(body.prismatic);
    b[i] = w.b.joint_force(body.prismatic);
    c[i] = w.c.joint_force(body.prismatic);
    PathWrench {
        a: fr.wrench_to_parent(&w.a),
        b: fr.wrench_to_parent(&w.b),
        c: fr.wrench_to_parent(&w.c),
    }
}
