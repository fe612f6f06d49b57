//! `TpjTrajectory`: the planned trajectory, sampled from real-time loops.

use crate::TpjStatus;
use crate::boundary::{
    Failure, call, free_handle, optional_output, output, reference, reference_mut,
};
use tpj_core::Error;
use tpj_core::Trajectory;

/// Opaque trajectory handle. Immutable: may be sampled from several threads at once.
pub struct TpjTrajectory {
    pub(crate) trajectory: Trajectory,
    /// What `tpj_plan` did to make it (`tpj_trajectory_plan_report`); the default for a
    /// trajectory made elsewhere.
    pub(crate) report: crate::plan_report::TpjPlanReport,
}

/// A handle for a trajectory planned in Rust (for Rust code that hands trajectories to C).
impl From<Trajectory> for TpjTrajectory {
    fn from(trajectory: Trajectory) -> Self {
        TpjTrajectory {
            trajectory,
            report: crate::plan_report::TpjPlanReport::empty(),
        }
    }
}

pub(crate) fn clamped_status(clamped: bool) -> TpjStatus {
    if clamped {
        TpjStatus::TPJ_CLAMPED
    } else {
        TpjStatus::TPJ_OK
    }
}

pub(crate) fn check_time(t: f64) -> Result<(), Failure> {
    if t.is_nan() {
        return Err(Error::invalid("t", "is NaN").into());
    }
    Ok(())
}

/// Writes the duration T of the trajectory, s.
///
/// # Safety
/// `trajectory` is NULL or a live handle; `duration` is NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn tpj_trajectory_duration(
    trajectory: *const TpjTrajectory,
    duration: *mut f64,
) -> TpjStatus {
    call("tpj_trajectory_duration", || {
        // SAFETY: checked for NULL; live and writable by the caller's contract.
        let (t, d) = unsafe {
            (
                reference(trajectory, "trajectory")?,
                reference_mut(duration, "duration")?,
            )
        };
        *d = t.trajectory.duration();
        Ok(TpjStatus::TPJ_OK)
    })
}

/// Writes the number of joints of the trajectory.
///
/// # Safety
/// `trajectory` is NULL or a live handle; `dof` is NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn tpj_trajectory_dof(
    trajectory: *const TpjTrajectory,
    dof: *mut usize,
) -> TpjStatus {
    call("tpj_trajectory_dof", || {
        // SAFETY: checked for NULL; live and writable by the caller's contract.
        let (t, d) = unsafe {
            (
                reference(trajectory, "trajectory")?,
                reference_mut(dof, "dof")?,
            )
        };
        *d = t.trajectory.dof();
        Ok(TpjStatus::TPJ_OK)
    })
}

/// Joint position, velocity, acceleration and jerk at time `t` (s), each `dof` doubles;
/// any output may be NULL. `t` outside [0, T] is clamped and `TPJ_CLAMPED` returned.
/// End-state rule: at t <= 0 and t >= T the trajectory holds its start and its end, with
/// zero path acceleration and jerk; a plan from rest to rest (the default) is at rest
/// there, qd = qdd = qddd = 0, and `tpj_trajectory_torque` gives the static torque (as
/// `tpj_robot_inverse_dynamics` with zero velocity and acceleration).
/// Real-time safe: no allocation, lock or I/O on success; O(log n) in the trajectory
/// length. Safe to call from several threads on one handle.
///
/// # Safety
/// `trajectory` is NULL or a live handle; each non-NULL array has `dof` writable doubles.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn tpj_trajectory_sample(
    trajectory: *const TpjTrajectory,
    t: f64,
    q: *mut f64,
    qd: *mut f64,
    qdd: *mut f64,
    qddd: *mut f64,
) -> TpjStatus {
    call("tpj_trajectory_sample", || {
        // SAFETY: checked for NULL; live by the caller's contract.
        let traj = &unsafe { reference(trajectory, "trajectory") }?.trajectory;
        check_time(t)?;
        let n = traj.dof();
        // SAFETY: NULL or `dof` writable doubles by the caller's contract.
        let (q, qd, qdd, qddd) = unsafe {
            (
                optional_output(q, n),
                optional_output(qd, n),
                optional_output(qdd, n),
                optional_output(qddd, n),
            )
        };
        Ok(clamped_status(traj.sample(t, q, qd, qdd, qddd)))
    })
}

/// `n` samples at t_i = t0 + i * dt (s), i = 0 .. n-1, the same values as `n` calls of
/// `tpj_trajectory_sample` and `tpj_trajectory_torque` at those times: each output is NULL
/// (skipped) or `n * dof` doubles, row-major (sample i's joint j at `i * dof + j`).
/// Returns `TPJ_CLAMPED` when any t_i was clamped. Real-time safe: no allocation.
/// `t0` NaN, `dt` not finite, or `n * dof` beyond the address space is
/// `TPJ_ERR_INVALID_ARGUMENT`.
///
/// # Safety
/// `trajectory` is NULL or a live handle; each non-NULL array has `n * dof` writable
/// doubles.
#[unsafe(no_mangle)]
#[allow(clippy::too_many_arguments)]
pub unsafe extern "C" fn tpj_trajectory_sample_n(
    trajectory: *const TpjTrajectory,
    t0: f64,
    dt: f64,
    n: usize,
    q: *mut f64,
    qd: *mut f64,
    qdd: *mut f64,
    qddd: *mut f64,
    tau: *mut f64,
) -> TpjStatus {
    call("tpj_trajectory_sample_n", || {
        // SAFETY: checked for NULL; live by the caller's contract.
        let traj = &unsafe { reference(trajectory, "trajectory") }?.trajectory;
        if t0.is_nan() {
            return Err(Error::invalid("t0", "is NaN").into());
        }
        if !dt.is_finite() {
            return Err(Error::invalid("dt", format!("must be finite, got {dt}")).into());
        }
        let dof = traj.dof();
        let len = n.checked_mul(dof).ok_or_else(|| {
            Error::invalid(
                "n",
                format!("{n} samples of {dof} joints overflow the address space"),
            )
        })?;
        // SAFETY: NULL or `n * dof` writable doubles by the caller's contract.
        let [mut q, mut qd, mut qdd, mut qddd, mut tau] =
            unsafe { [q, qd, qdd, qddd, tau].map(|p| optional_output(p, len)) };
        let mut clamped = false;
        for i in 0..n {
            let t = t0 + i as f64 * dt;
            let outs = [
                row(&mut q, i, dof),
                row(&mut qd, i, dof),
                row(&mut qdd, i, dof),
                row(&mut qddd, i, dof),
            ];
            clamped |= match row(&mut tau, i, dof) {
                Some(tau) => traj.sample_with_torque(t, outs, tau),
                None => {
                    let [q, qd, qdd, qddd] = outs;
                    traj.sample(t, q, qd, qdd, qddd)
                }
            };
        }
        Ok(clamped_status(clamped))
    })
}

/// Row `i` (`dof` values) of an optional row-major output.
fn row<'a>(out: &'a mut Option<&mut [f64]>, i: usize, dof: usize) -> Option<&'a mut [f64]> {
    out.as_deref_mut().map(|o| &mut o[i * dof..(i + 1) * dof])
}

/// Joint torques at time `t` (s), N*m, by RNEA on the planned robot (gravity and Coulomb
/// friction included); `dof` doubles. Clamping as in `tpj_trajectory_sample`. Real-time
/// safe.
///
/// # Safety
/// `trajectory` is NULL or a live handle; `tau` is NULL or `dof` writable doubles.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn tpj_trajectory_torque(
    trajectory: *const TpjTrajectory,
    t: f64,
    tau: *mut f64,
) -> TpjStatus {
    call("tpj_trajectory_torque", || {
        // SAFETY: checked for NULL; live by the caller's contract.
        let traj = &unsafe { reference(trajectory, "trajectory") }?.trajectory;
        check_time(t)?;
        // SAFETY: checked for NULL; `dof` writable doubles by the caller's contract.
        let tau = unsafe { output(tau, traj.dof(), "tau") }?;
        Ok(clamped_status(traj.torque(t, tau)))
    })
}

/// Frees a trajectory handle; NULL is a no-op.
///
/// # Safety
/// `trajectory` is NULL or a live handle, not used by any thread after this call.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn tpj_trajectory_free(trajectory: *mut TpjTrajectory) {
    // SAFETY: forwarded to the caller.
    unsafe { free_handle(trajectory) }
}
