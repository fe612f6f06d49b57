//! `TpjRobot`: a robot model loaded from a URDF.

use std::ffi::c_char;
use std::sync::Arc;

use crate::TpjStatus;
use crate::boundary::{
    Failure, call, clear_out, create, free_handle, input, optional_output, optional_str, output,
    reference, reference_mut,
};
use tpj_core::Error;
use tpj_core::Robot;

/// Opaque robot handle: a serial chain with dynamics and limits.
pub struct TpjRobot {
    pub(crate) robot: Arc<Robot>,
}

/// A new robot handle in `*out` from what `make` loads.
///
/// # Safety
/// `out` is NULL or writable.
unsafe fn load(
    out: *mut *mut TpjRobot,
    make: impl FnOnce() -> tpj_core::Result<Robot>,
) -> Result<TpjStatus, Failure> {
    // SAFETY: forwarded to the caller.
    unsafe {
        create(out, "robot", || {
            Ok(TpjRobot {
                robot: Arc::new(make()?),
            })
        })
    }
}

/// Loads the URDF file `path` and builds the chain from `base_link` to `tip_link` (NULL:
/// the root link, and the single leaf link). On success `*robot` is a new handle to free
/// with `tpj_robot_free`; on failure it is set to NULL.
///
/// # Safety
/// `path`, `base_link`, `tip_link` are NULL or NUL-terminated; `robot` is NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn tpj_robot_load_urdf(
    path: *const c_char,
    base_link: *const c_char,
    tip_link: *const c_char,
    robot: *mut *mut TpjRobot,
) -> TpjStatus {
    call("tpj_robot_load_urdf", || {
        // SAFETY: `robot` is NULL or writable by the caller's contract.
        unsafe { clear_out(robot) };
        // SAFETY: NUL-terminated or NULL by the caller's contract.
        let (file, base, tip) = unsafe {
            (
                optional_str(path, "path")?.ok_or(Failure::Null("path"))?,
                optional_str(base_link, "base_link")?,
                optional_str(tip_link, "tip_link")?,
            )
        };
        // SAFETY: `robot` is NULL or writable by the caller's contract.
        unsafe {
            load(robot, || {
                Robot::from_urdf_file(std::path::Path::new(file), base, tip)
            })
        }
    })
}

/// Parses `len` bytes of URDF XML at `xml` (no NUL needed) and builds the chain as
/// `tpj_robot_load_urdf` does.
///
/// # Safety
/// `xml` is NULL or points to `len` readable bytes; the other pointers as for
/// `tpj_robot_load_urdf`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn tpj_robot_parse_urdf(
    xml: *const c_char,
    len: usize,
    base_link: *const c_char,
    tip_link: *const c_char,
    robot: *mut *mut TpjRobot,
) -> TpjStatus {
    call("tpj_robot_parse_urdf", || {
        // SAFETY: `robot` is NULL or writable by the caller's contract.
        unsafe { clear_out(robot) };
        if xml.is_null() {
            return Err(Failure::Null("xml"));
        }
        // SAFETY: non-NULL, `len` readable bytes by the caller's contract.
        let bytes = unsafe { std::slice::from_raw_parts(xml.cast::<u8>(), len) };
        let text = std::str::from_utf8(bytes)
            .map_err(|e| Error::invalid("xml", format!("is not valid UTF-8: {e}")))?;
        // SAFETY: NUL-terminated or NULL by the caller's contract.
        let (base, tip) = unsafe {
            (
                optional_str(base_link, "base_link")?,
                optional_str(tip_link, "tip_link")?,
            )
        };
        // SAFETY: `robot` is NULL or writable by the caller's contract.
        unsafe { load(robot, || Robot::from_urdf_str(text, base, tip)) }
    })
}

/// Writes the number of moving joints of the chain to `*dof`.
///
/// # Safety
/// `robot` is NULL or a live handle; `dof` is NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn tpj_robot_dof(robot: *const TpjRobot, dof: *mut usize) -> TpjStatus {
    call("tpj_robot_dof", || {
        // SAFETY: checked for NULL; live by the caller's contract.
        let (robot, dof) = unsafe { (reference(robot, "robot")?, reference_mut(dof, "dof")?) };
        *dof = robot.robot.dof();
        Ok(TpjStatus::TPJ_OK)
    })
}

/// Writes the URDF limits of each joint (arrays of `dof` doubles, any may be NULL):
/// position range (rad or m; -inf/+inf for continuous joints), velocity (rad/s),
/// effort (N*m) and Coulomb friction (N*m). A limit the URDF does not give is +inf.
///
/// # Safety
/// `robot` is NULL or a live handle; every non-NULL array has `dof` writable doubles.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn tpj_robot_limits(
    robot: *const TpjRobot,
    lower: *mut f64,
    upper: *mut f64,
    velocity: *mut f64,
    effort: *mut f64,
    friction: *mut f64,
) -> TpjStatus {
    call("tpj_robot_limits", || {
        // SAFETY: checked for NULL; live by the caller's contract.
        let robot = unsafe { reference(robot, "robot") }?;
        let limits = robot.robot.limits();
        let n = limits.len();
        type Field = fn(&tpj_core::robot::JointLimit) -> f64;
        let fields: [(*mut f64, Field); 5] = [
            (lower, |l| l.lower),
            (upper, |l| l.upper),
            (velocity, |l| l.velocity),
            (effort, |l| l.effort),
            (friction, |l| l.friction),
        ];
        for (ptr, field) in fields {
            // SAFETY: NULL or `dof` writable doubles by the caller's contract.
            if let Some(out) = unsafe { optional_output(ptr, n) } {
                for (o, l) in out.iter_mut().zip(limits) {
                    *o = field(l);
                }
            }
        }
        Ok(TpjStatus::TPJ_OK)
    })
}

/// Sets the gravity vector in the base frame, m/s^2 (default {0, 0, -9.81}). Trajectories
/// planned before keep the gravity they were planned with.
///
/// # Safety
/// `robot` is NULL or a live handle not used by another thread during the call; `gravity`
/// is NULL or 3 readable doubles.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn tpj_robot_set_gravity(
    robot: *mut TpjRobot,
    gravity: *const f64,
) -> TpjStatus {
    call("tpj_robot_set_gravity", || {
        // SAFETY: checked for NULL; live and exclusive by the caller's contract.
        let (robot, g) = unsafe {
            (
                reference_mut(robot, "robot")?,
                input(gravity, 3, "gravity")?,
            )
        };
        tpj_core::validate::finite("gravity", g)?;
        Arc::make_mut(&mut robot.robot).set_gravity([g[0], g[1], g[2]]);
        Ok(TpjStatus::TPJ_OK)
    })
}

/// Inverse dynamics by RNEA: tau = M(q) qdd + C(q, qd) qd + g(q) + F sign(qd), N*m.
/// Each array has `dof` doubles. Does not allocate.
///
/// # Safety
/// `robot` is NULL or a live handle; `q`, `qd`, `qdd` are NULL or `dof` readable doubles;
/// `tau` is NULL or `dof` writable doubles.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn tpj_robot_inverse_dynamics(
    robot: *const TpjRobot,
    q: *const f64,
    qd: *const f64,
    qdd: *const f64,
    tau: *mut f64,
) -> TpjStatus {
    call("tpj_robot_inverse_dynamics", || {
        // SAFETY: checked for NULL; sizes by the caller's contract.
        let robot = unsafe { reference(robot, "robot") }?;
        let n = robot.robot.dof();
        // SAFETY: as above.
        let (q, qd, qdd, tau) = unsafe {
            (
                input(q, n, "q")?,
                input(qd, n, "qd")?,
                input(qdd, n, "qdd")?,
                output(tau, n, "tau")?,
            )
        };
        for (name, v) in [("q", q), ("qd", qd), ("qdd", qdd)] {
            tpj_core::validate::finite(name, v)?;
        }
        robot.robot.inverse_dynamics(q, qd, qdd, tau);
        // Finite inputs can still overflow (a URDF with lengths or masses near 1e300, or a
        // state far out): an error rather than inf or NaN torques with TPJ_OK.
        if let Some(j) = tau.iter().position(|t| !t.is_finite()) {
            return Err(Error::invalid(
                "q, qd, qdd",
                format!(
                    "give a torque that overflows double precision (tau[{j}] = {}): the state \
                     or the robot's masses, inertias and lengths are too large",
                    tau[j]
                ),
            )
            .into());
        }
        Ok(TpjStatus::TPJ_OK)
    })
}

/// Frees a robot handle; NULL is a no-op. Trajectories planned with it stay valid.
///
/// # Safety
/// `robot` is NULL or a live handle, not used after this call.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn tpj_robot_free(robot: *mut TpjRobot) {
    // SAFETY: forwarded to the caller.
    unsafe { free_handle(robot) }
}
