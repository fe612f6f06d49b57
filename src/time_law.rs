//! The time law of a trajectory: the path state s(t), sdot, sddot, sdddot at a time, and
//! its inverse, the time at which the path reaches a given s (to time-stamp the original
//! waypoints, as a time-parameterization plugin must).
//!
//! s is the path parameter in the path's own units, on the domain `tpj_path_domain`
//! reports: for a path from waypoints, the joint-space arc of the chords, waypoint k at
//! the sum of the Euclidean distances |w_i+1 - w_i| (rad) of the chords before it; for a
//! piecewise polynomial, its breakpoints' variable.

use crate::TpjStatus;
use crate::boundary::{Failure, call, reference, reference_mut};
use crate::trajectory::{TpjTrajectory, check_time, clamped_status};
use tpj_core::Error;

/// The path state at time `t` (s): `s` (path units), `sdot` (1/s), `sddot` (1/s^2),
/// `sdddot` (1/s^3); any output may be NULL. The end-state rule and the clamping of
/// `tpj_trajectory_sample` apply (`TPJ_CLAMPED` outside [0, T]). Real-time safe.
///
/// # Safety
/// `trajectory` is NULL or a live handle; each non-NULL output is one writable double.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn tpj_trajectory_path_state(
    trajectory: *const TpjTrajectory,
    t: f64,
    s: *mut f64,
    sdot: *mut f64,
    sddot: *mut f64,
    sdddot: *mut f64,
) -> TpjStatus {
    call("tpj_trajectory_path_state", || {
        // SAFETY: checked for NULL; live by the caller's contract.
        let traj = &unsafe { reference(trajectory, "trajectory") }?.trajectory;
        check_time(t)?;
        let (state, clamped) = traj.path_state(t);
        for (out, value) in [
            (s, state.s),
            (sdot, state.sd),
            (sddot, state.sdd),
            (sdddot, state.sddd),
        ] {
            // SAFETY: NULL or one writable double by the caller's contract.
            if let Some(out) = unsafe { out.as_mut() } {
                *out = value;
            }
        }
        Ok(clamped_status(clamped))
    })
}

/// The first time `*t` (s) at which the path reaches `s` (path units): the monotone
/// inverse of s(t). `s` outside the path's domain is clamped (t = 0 before it, T after
/// it) and `TPJ_CLAMPED` returned; where the path rests at `s` for a while, the earliest
/// such time. NaN `s` is `TPJ_ERR_INVALID_ARGUMENT`. Real-time safe, O(log n).
///
/// # Safety
/// `trajectory` is NULL or a live handle; `t` is NULL or one writable double.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn tpj_trajectory_time_at(
    trajectory: *const TpjTrajectory,
    s: f64,
    t: *mut f64,
) -> TpjStatus {
    call("tpj_trajectory_time_at", || {
        // SAFETY: checked for NULL; live and writable by the caller's contract.
        let (traj, t) = unsafe {
            (
                &reference(trajectory, "trajectory")?.trajectory,
                reference_mut(t, "t")?,
            )
        };
        if s.is_nan() {
            return Err(Failure::from(Error::invalid("s", "is NaN")));
        }
        let (time, clamped) = traj.time_at(s);
        *t = time;
        Ok(clamped_status(clamped))
    })
}
