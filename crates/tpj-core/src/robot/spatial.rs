//! Rigid-body helpers: rotations from URDF roll-pitch-yaw, rigid transforms, and the
//! inertia of a body summarised about the origin of the frame it is expressed in.
//!
//! Conventions: a [`Transform`] `T_ab` maps coordinates in frame `b` to frame `a`
//! (`p_a = R p_b + t`); lengths in m, masses in kg, inertias in kg·m^2.

use nalgebra::{Matrix3, Rotation3, Vector3};

/// Rotation matrix of URDF roll-pitch-yaw angles (rad): `R = Rz(yaw) Ry(pitch) Rx(roll)`.
pub(crate) fn rpy_matrix(rpy: [f64; 3]) -> Matrix3<f64> {
    let [r, p, y] = rpy;
    (Rotation3::from_axis_angle(&Vector3::z_axis(), y)
        * Rotation3::from_axis_angle(&Vector3::y_axis(), p)
        * Rotation3::from_axis_angle(&Vector3::x_axis(), r))
    .into_inner()
}

/// A proper rotation whose third column is the unit vector `axis`, so that rotations and
/// translations along `axis` become rotations and translations along local z.
pub(crate) fn frame_with_z(axis: &Vector3<f64>) -> Matrix3<f64> {
    let z = axis.normalize();
    // Pick the coordinate axis least aligned with z to build an orthonormal basis.
    let helper = if z.x.abs() <= z.y.abs() && z.x.abs() <= z.z.abs() {
        Vector3::x()
    } else if z.y.abs() <= z.z.abs() {
        Vector3::y()
    } else {
        Vector3::z()
    };
    let x = helper.cross(&z).normalize();
    let y = z.cross(&x);
    Matrix3::from_columns(&[x, y, z])
}

/// A rigid transform `p_parent = rot * p_child + trans`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Transform {
    pub rot: Matrix3<f64>,
    pub trans: Vector3<f64>,
}

impl Transform {
    pub fn identity() -> Self {
        Transform {
            rot: Matrix3::identity(),
            trans: Vector3::zeros(),
        }
    }

    /// The transform of a URDF `<origin xyz rpy>`.
    pub fn from_xyz_rpy(xyz: [f64; 3], rpy: [f64; 3]) -> Self {
        Transform {
            rot: rpy_matrix(rpy),
            trans: Vector3::from(xyz),
        }
    }

    /// `self * other`: first `other`, then `self` (frames compose left to right).
    pub fn compose(&self, other: &Transform) -> Transform {
        Transform {
            rot: self.rot * other.rot,
            trans: self.rot * other.trans + self.trans,
        }
    }

    /// Maps a point from the child frame to the parent frame.
    pub fn apply(&self, p: &Vector3<f64>) -> Vector3<f64> {
        self.rot * p + self.trans
    }
}

/// Inertia of a rigid body about the origin of the frame it is expressed in.
///
/// `mass` (kg), first moment `h = mass * com` (kg·m) and rotational inertia `rot`
/// about the frame origin (kg·m^2). Sums of bodies rigidly attached to the same frame
/// are plain component-wise sums, which is what lumping fixed joints needs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct BodyInertia {
    pub mass: f64,
    pub h: Vector3<f64>,
    pub rot: Matrix3<f64>,
}

impl BodyInertia {
    pub fn zero() -> Self {
        BodyInertia {
            mass: 0.0,
            h: Vector3::zeros(),
            rot: Matrix3::zeros(),
        }
    }

    /// A body of `mass` whose inertia about its COM is `i_com`, with COM frame placed at
    /// `pose` (rotation and COM position) in the frame of expression.
    pub fn from_com(mass: f64, i_com: &Matrix3<f64>, pose: &Transform) -> Self {
        let c = pose.trans;
        let i_c = pose.rot * i_com * pose.rot.transpose();
        // Parallel-axis theorem: I_o = I_c + m (|c|^2 1 - c c^T).
        let i_o = i_c + (Matrix3::identity() * c.norm_squared() - c * c.transpose()) * mass;
        BodyInertia {
            mass,
            h: c * mass,
            rot: i_o,
        }
    }

    /// The same body expressed in a frame `a`, given `t_ab` from this body's frame `b`.
    pub fn transformed(&self, t_ab: &Transform) -> BodyInertia {
        let r = t_ab.rot;
        let t = t_ab.trans;
        // Shift back to the COM, rotate, then shift to the new origin.
        let rot_b = r * self.rot * r.transpose();
        let h_rot = r * self.h;
        // I_a = R I_b R^T + m(|t|^2 1 - t t^T) - ([t][h] + [h][t]) with h the rotated
        // first moment: written out via the skew matrices below.
        let skew_t = t.cross_matrix();
        let skew_h = h_rot.cross_matrix();
        let rot = rot_b - (skew_t * skew_h + skew_h * skew_t) - skew_t * skew_t * self.mass;
        BodyInertia {
            mass: self.mass,
            h: h_rot + t * self.mass,
            rot,
        }
    }

    pub fn add(&self, other: &BodyInertia) -> BodyInertia {
        BodyInertia {
            mass: self.mass + other.mass,
            h: self.h + other.h,
            rot: self.rot + other.rot,
        }
    }

    /// Expressed in a rotated frame with the same origin: `q` maps the new frame to this.
    pub fn rotated_into(&self, q: &Matrix3<f64>) -> BodyInertia {
        BodyInertia {
            mass: self.mass,
            h: q.transpose() * self.h,
            rot: q.transpose() * self.rot * q,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rpy_is_z_y_x() {
        let r = rpy_matrix([0.3, -0.2, 1.1]);
        let expect = Rotation3::from_euler_angles(0.3, -0.2, 1.1).into_inner();
        assert!((r - expect).norm() < 1e-14);
    }

    #[test]
    fn transformed_matches_from_com() {
        let i_com = Matrix3::new(0.3, 0.01, 0.02, 0.01, 0.2, 0.03, 0.02, 0.03, 0.1);
        let com = Transform::from_xyz_rpy([0.1, -0.2, 0.3], [0.4, 0.5, 0.6]);
        let t = Transform::from_xyz_rpy([1.0, 2.0, -0.5], [-0.7, 0.2, 0.9]);
        let a = BodyInertia::from_com(2.5, &i_com, &com).transformed(&t);
        let b = BodyInertia::from_com(2.5, &i_com, &t.compose(&com));
        assert!((a.h - b.h).norm() < 1e-12);
        assert!((a.rot - b.rot).norm() < 1e-12);
    }

    #[test]
    fn frame_with_z_is_proper() {
        for axis in [
            Vector3::new(0.0, 0.0, 1.0),
            Vector3::new(1.0, 0.0, 0.0),
            Vector3::new(0.3, -2.0, 0.5),
        ] {
            let q = frame_with_z(&axis);
            assert!((q.transpose() * q - Matrix3::identity()).norm() < 1e-14);
            assert!((q.determinant() - 1.0).abs() < 1e-14);
            assert!((q.column(2) - axis.normalize()).norm() < 1e-14);
        }
    }
}
