//! The classical fixed-step fourth-order Runge-Kutta method (RK4) on the state of a
//! [`FlexibleJointModel`], with the motor torques held over the step.

use super::model::{FlexibleJointModel, FlexibleState};
use tpj_core::error::{Error, Result};

/// Work vectors of one RK4 step (four slopes and a trial state), reused across steps.
pub(crate) struct Rk4 {
    k: [Vec<f64>; 4],
    trial: Vec<f64>,
}

impl Rk4 {
    /// Work space for a model of `dof` joints.
    pub(crate) fn new(dof: usize) -> Rk4 {
        let v = || vec![0.0; 4 * dof];
        Rk4 {
            k: [v(), v(), v(), v()],
            trial: v(),
        }
    }

    /// Advances `state` by `h` seconds under the motor torques `u` (N·m, link side).
    /// Errors: those of [`FlexibleJointModel`]'s forward dynamics, and
    /// [`Error::Solver`] if the state is no longer finite (the step is too long for the
    /// stiffest mode: RK4 is stable for omega h < 2.8).
    pub(crate) fn step(
        &mut self,
        model: &FlexibleJointModel,
        state: &mut FlexibleState,
        u: &[f64],
        h: f64,
    ) -> Result<()> {
        let x = state.as_mut_slice();
        let [k1, k2, k3, k4] = &mut self.k;
        model.derivative(x, u, k1)?;
        axpy(&mut self.trial, x, 0.5 * h, k1);
        model.derivative(&self.trial, u, k2)?;
        axpy(&mut self.trial, x, 0.5 * h, k2);
        model.derivative(&self.trial, u, k3)?;
        axpy(&mut self.trial, x, h, k3);
        model.derivative(&self.trial, u, k4)?;
        for i in 0..x.len() {
            x[i] += h / 6.0 * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i]);
        }
        if x.iter().all(|v| v.is_finite()) {
            Ok(())
        } else {
            Err(Error::Solver {
                solver: "RK4",
                detail: format!(
                    "the flexible-joint simulation diverged (step {h} s): the step is too \
                     long for the stiffest joint mode (RK4 needs omega * step < 2.8)"
                ),
            })
        }
    }
}

impl FlexibleJointModel {
    /// Advances `state` by one RK4 step of `h` seconds (finite, > 0) under the motor
    /// torques `u` (N·m, link side, one per joint) held over the step: the free or
    /// open-loop response of the arm. [`super::simulate`] closes the servo loop instead.
    ///
    /// Errors: [`Error::InvalidArgument`] for a state or `u` of the wrong length, a
    /// non-finite `u` or a bad `h`; those of the step itself.
    pub fn step(&self, state: &mut FlexibleState, u: &[f64], h: f64) -> Result<()> {
        let n = self.dof();
        if state.dof() != n {
            return Err(Error::invalid(
                "state",
                format!("has {} joints but the model has {n}", state.dof()),
            ));
        }
        tpj_core::validate::length("u", u, n)?;
        tpj_core::validate::finite("u", u)?;
        if !(h.is_finite() && h > 0.0) {
            return Err(Error::invalid(
                "h",
                format!("must be finite and > 0 s, got {h}"),
            ));
        }
        Rk4::new(n).step(self, state, u, h)
    }
}

/// `out = x + a * k`.
fn axpy(out: &mut [f64], x: &[f64], a: f64, k: &[f64]) {
    for ((o, &xi), &ki) in out.iter_mut().zip(x).zip(k) {
        *o = xi + a * ki;
    }
}
