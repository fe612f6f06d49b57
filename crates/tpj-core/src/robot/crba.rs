//! The joint-space inertia matrix M(q) by the composite-rigid-body algorithm (CRBA), in
//! one pass over the chain instead of one RNEA per column.
//!
//! Composite inertias run from the tip to the base: body i together with everything beyond
//! it, rigid, about the origin of frame i. A unit rate of joint i moves that composite with
//! angular velocity z (revolute; momentum f = z x h, moment n = I_o z about the origin) or
//! velocity z (prismatic; f = m z, n = h x z), z = local z; column i of M is that momentum
//! carried down the chain, M_ji its component along joint j's axis (j <= i). No allocation.

use nalgebra::Vector3;

use super::MAX_DOF;
use super::spatial::{BodyInertia, Transform};
use super::urdf::Body;

/// Writes M(q) row-major into `out` (n x n); `q` and `out` as checked by the caller.
pub(crate) fn crba(bodies: &[Body], q: &[f64], out: &mut [f64]) {
    let n = bodies.len();
    let mut frames = [Transform::identity(); MAX_DOF];
    for (f, (b, &qi)) in frames.iter_mut().zip(bodies.iter().zip(q)) {
        *f = super::body_transform(b, qi);
    }
    let mut composite = [BodyInertia::zero(); MAX_DOF];
    for i in (0..n).rev() {
        composite[i] = if i + 1 < n {
            bodies[i]
                .inertia
                .add(&composite[i + 1].transformed(&frames[i + 1]))
        } else {
            bodies[i].inertia
        };
    }
    let z = Vector3::z();
    let along_axis =
        |b: &Body, f: &Vector3<f64>, m: &Vector3<f64>| if b.prismatic { f.z } else { m.z };
    for i in 0..n {
        let c = &composite[i];
        let (mut f, mut m) = if bodies[i].prismatic {
            (z * c.mass, c.h.cross(&z))
        } else {
            (z.cross(&c.h), c.rot * z)
        };
        out[i * n + i] = along_axis(&bodies[i], &f, &m);
        for j in (0..i).rev() {
            // From frame j + 1 to frame j, moment about the origin of frame j.
            let t = &frames[j + 1];
            f = t.rot * f;
            m = t.rot * m + t.trans.cross(&f);
            let v = along_axis(&bodies[j], &f, &m);
            out[j * n + i] = v;
            out[i * n + j] = v;
        }
    }
}
