//! Forward dynamics: the joint accelerations that given joint torques produce,
//! qdd = M(q)^-1 (tau - C(q, qd) qd - g(q) - F sign(qd)).

use nalgebra::{DMatrix, DVector};

use super::{MAX_DOF, Robot};
use crate::error::{Error, Result};

impl Robot {
    /// Joint accelerations `qdd` (rad/s^2; m/s^2 for prismatic joints) under the joint
    /// torques `tau` (N·m; N) at state (`q`, `qd`): M(q) qdd = tau - C(q, qd) qd - g(q) -
    /// F sign(qd), with M(q) from [`Robot::mass_matrix`] (CRBA) and the bias from
    /// [`Robot::inverse_dynamics`] at qdd = 0, solved by a Cholesky factorization.
    ///
    /// Errors: [`Error::Solver`] when M(q) is not positive definite (a joint that moves no
    /// inertia, named in the message). Panics if a slice length is not n.
    pub fn forward_dynamics(
        &self,
        q: &[f64],
        qd: &[f64],
        tau: &[f64],
        qdd: &mut [f64],
    ) -> Result<()> {
        let n = self.dof();
        self.check_len(
            "forward_dynamics",
            &[q.len(), qd.len(), tau.len(), qdd.len()],
        );
        // Row-major into a column-major matrix: M is symmetric, so the same matrix.
        let mut m = DMatrix::zeros(n, n);
        self.mass_matrix(q, m.as_mut_slice());
        let mut bias = [0.0; MAX_DOF];
        self.inverse_dynamics(q, qd, &[0.0; MAX_DOF][..n], &mut bias[..n]);
        let mut rhs = DVector::from_iterator(n, tau.iter().zip(&bias).map(|(t, b)| t - b));
        let Some(chol) = m.cholesky() else {
            let mut m = DMatrix::zeros(n, n);
            self.mass_matrix(q, m.as_mut_slice());
            let j = (0..n)
                .min_by(|&a, &b| m[(a, a)].total_cmp(&m[(b, b)]))
                .unwrap_or(0);
            return Err(Error::Solver {
                solver: "forward dynamics",
                detail: format!(
                    "forward dynamics: the mass matrix M(q) is not positive definite at q = \
                 {q:?} (smallest diagonal entry {:e}, joint {j} `{}`; a joint that moves no \
                 inertia has 0 there)",
                    m[(j, j)],
                    self.joint_names()[j]
                ),
            });
        };
        chol.solve_mut(&mut rhs);
        qdd.copy_from_slice(rhs.as_slice());
        Ok(())
    }
}
