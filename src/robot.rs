//! `TpjRobot`: a robot model loaded from a URDF.

use std::ffi::c_char;
use std::sync::Arc;

use crate::TpjStatus;
use crate::boundary::{
    Failure, call, clear_out, create, free_handle, input, optional_output, optional_str, output,
    reference, reference_mut, write_text,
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
/// Nothing that hangs off the chain is dropped: links on fixed joints are lumped into the
/// moving body they are attached to, and side branches (moving joints off the chain, such
/// as gripper fingers) are locked at position 0 (or the nearest limit when 0 is outside
/// them; see `tpj_robot_set_branch_position`) and lumped, with everything below them,
/// into the body they hang from. A tip payload is set with `tpj_robot_set_payload`.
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

/// The body of every name function: the name `pick` chooses on `robot` (with what it is,
/// for the messages), copied to `buffer` and `length` as [`write_text`] does.
///
/// # Safety
/// `robot` is NULL or a live handle; `buffer` is NULL or `len` writable bytes; `length` is
/// NULL or writable.
unsafe fn copy_name(
    function: &str,
    robot: *const TpjRobot,
    (buffer, len, length): (*mut c_char, usize, *mut usize),
    pick: impl FnOnce(&Robot) -> tpj_core::Result<(String, String)>,
) -> TpjStatus {
    call(function, || {
        // SAFETY: checked for NULL; live by the caller's contract.
        let robot = unsafe { reference(robot, "robot") }?;
        let (name, what) = pick(&robot.robot)?;
        // SAFETY: forwarded to the caller.
        unsafe { write_text(&name, &what, buffer, len, length) }
    })
}

/// Copies the URDF name of moving joint `index` (0 = nearest the base, the order of every
/// joint array of the API) NUL-terminated into `buffer` of `len` bytes, and its length
/// without the NUL to `*length` (`length` may be NULL). Call with `buffer = NULL, len = 0`
/// to learn the length. A buffer too small is `TPJ_ERR_INVALID_ARGUMENT` (the message says
/// the size needed) and holds the empty string; an `index` >= dof too.
///
/// # Safety
/// `robot` is NULL or a live handle; `buffer` is NULL or `len` writable bytes; `length` is
/// NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn tpj_robot_joint_name(
    robot: *const TpjRobot,
    index: usize,
    buffer: *mut c_char,
    len: usize,
    length: *mut usize,
) -> TpjStatus {
    // SAFETY: forwarded to the caller.
    unsafe {
        copy_name("tpj_robot_joint_name", robot, (buffer, len, length), |r| {
            let names = r.joint_names();
            let name = names.get(index).ok_or_else(|| {
                Error::invalid(
                    "index",
                    format!("is {index}, the robot has {} joints", names.len()),
                )
            })?;
            Ok((name.clone(), format!("the name of joint {index}")))
        })
    }
}

/// Copies the name of the chain's base link (the frame of gravity and poses) as
/// `tpj_robot_joint_name` copies a joint name.
///
/// # Safety
/// As for `tpj_robot_joint_name`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn tpj_robot_base_link(
    robot: *const TpjRobot,
    buffer: *mut c_char,
    len: usize,
    length: *mut usize,
) -> TpjStatus {
    // SAFETY: forwarded to the caller.
    unsafe {
        copy_name("tpj_robot_base_link", robot, (buffer, len, length), |r| {
            Ok((r.base_link().to_owned(), "the base link name".to_owned()))
        })
    }
}

/// Copies the name of the chain's tip link (the frame of the payload) as
/// `tpj_robot_joint_name` copies a joint name.
///
/// # Safety
/// As for `tpj_robot_joint_name`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn tpj_robot_tip_link(
    robot: *const TpjRobot,
    buffer: *mut c_char,
    len: usize,
    length: *mut usize,
) -> TpjStatus {
    // SAFETY: forwarded to the caller.
    unsafe {
        copy_name("tpj_robot_tip_link", robot, (buffer, len, length), |r| {
            Ok((r.tip_link().to_owned(), "the tip link name".to_owned()))
        })
    }
}

/// Writes the number of side-branch joints to `*count`: moving joints off the chain (a
/// gripper's fingers), which tpj locks at a position and lumps, with every link below
/// them, into the body they hang from. See `tpj_robot_set_branch_position`.
///
/// # Safety
/// `robot` is NULL or a live handle; `count` is NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn tpj_robot_branch_count(
    robot: *const TpjRobot,
    count: *mut usize,
) -> TpjStatus {
    call("tpj_robot_branch_count", || {
        // SAFETY: checked for NULL; live by the caller's contract.
        let (robot, count) =
            unsafe { (reference(robot, "robot")?, reference_mut(count, "count")?) };
        *count = robot.robot.branch_joints().count();
        Ok(TpjStatus::TPJ_OK)
    })
}

/// Copies the URDF name of side-branch joint `index` (0 <= index < the branch count) as
/// `tpj_robot_joint_name` copies a joint name.
///
/// # Safety
/// As for `tpj_robot_joint_name`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn tpj_robot_branch_joint_name(
    robot: *const TpjRobot,
    index: usize,
    buffer: *mut c_char,
    len: usize,
    length: *mut usize,
) -> TpjStatus {
    // SAFETY: forwarded to the caller.
    unsafe {
        copy_name(
            "tpj_robot_branch_joint_name",
            robot,
            (buffer, len, length),
            |r| {
                let count = r.branch_joints().count();
                let name = r.branch_joints().nth(index).ok_or_else(|| {
                    Error::invalid(
                        "index",
                        format!("is {index}, the robot has {count} branch joints"),
                    )
                })?;
                Ok((name.to_owned(), format!("the name of branch joint {index}")))
            },
        )
    }
}

/// Writes the position side-branch joint `joint` is locked at to `*position`, rad (m).
/// The default is 0, or the nearest URDF limit when 0 is outside them; a joint with a
/// `<mimic>` of another branch joint follows it.
///
/// # Safety
/// `robot` is NULL or a live handle; `joint` is NULL or NUL-terminated; `position` is NULL
/// or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn tpj_robot_branch_position(
    robot: *const TpjRobot,
    joint: *const c_char,
    position: *mut f64,
) -> TpjStatus {
    call("tpj_robot_branch_position", || {
        // SAFETY: checked for NULL; live, NUL-terminated and writable by the caller's
        // contract.
        let (robot, name, position) = unsafe {
            (
                reference(robot, "robot")?,
                optional_str(joint, "joint")?.ok_or(Failure::Null("joint"))?,
                reference_mut(position, "position")?,
            )
        };
        *position = robot.robot.branch_position(name)?;
        Ok(TpjStatus::TPJ_OK)
    })
}

/// Locks side-branch joint `joint` at `position`, rad (m), and re-lumps the body it hangs
/// from. Errors: `joint` is not a branch joint (the message lists them) or mimics another
/// one (set that one), `position` is not finite or outside the joint's URDF limits.
/// Trajectories planned before keep the dynamics they were planned with.
///
/// # Safety
/// `robot` is NULL or a live handle not used by another thread during the call; `joint`
/// is NULL or NUL-terminated.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn tpj_robot_set_branch_position(
    robot: *mut TpjRobot,
    joint: *const c_char,
    position: f64,
) -> TpjStatus {
    call("tpj_robot_set_branch_position", || {
        // SAFETY: checked for NULL; live, exclusive and NUL-terminated by the caller's
        // contract.
        let (robot, name) = unsafe {
            (
                reference_mut(robot, "robot")?,
                optional_str(joint, "joint")?.ok_or(Failure::Null("joint"))?,
            )
        };
        Arc::make_mut(&mut robot.robot).set_branch_position(name, position)?;
        Ok(TpjStatus::TPJ_OK)
    })
}

/// Sets the payload the tip link carries, replacing any earlier one: `mass` in kg,
/// `com` (3 doubles) its centre of mass in the tip link frame, m, `inertia` (6 doubles)
/// its inertia about the centre of mass in the tip link's axes, kg*m^2, in URDF order
/// ixx, ixy, ixz, iyy, iyz, izz. Mass 0 removes the payload (`com` and `inertia` are not
/// read and may be NULL). Errors name `mass` (negative or not finite), `com` or `inertia`
/// (not finite, or not positive semi-definite). Trajectories planned before keep the
/// dynamics they were planned with.
///
/// # Safety
/// `robot` is NULL or a live handle not used by another thread during the call; `com` is
/// NULL or 3 readable doubles, `inertia` NULL or 6.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn tpj_robot_set_payload(
    robot: *mut TpjRobot,
    mass: f64,
    com: *const f64,
    inertia: *const f64,
) -> TpjStatus {
    call("tpj_robot_set_payload", || {
        // SAFETY: checked for NULL; live and exclusive by the caller's contract.
        let robot = unsafe { reference_mut(robot, "robot") }?;
        let (com, inertia) = if mass == 0.0 {
            ([0.0; 3], [0.0; 6])
        } else {
            // SAFETY: checked for NULL; sizes by the caller's contract.
            let (com, inertia) = unsafe { (input(com, 3, "com")?, input(inertia, 6, "inertia")?) };
            (
                <[f64; 3]>::try_from(com).expect("3 doubles"),
                <[f64; 6]>::try_from(inertia).expect("6 doubles"),
            )
        };
        Arc::make_mut(&mut robot.robot).set_payload(mass, com, inertia)?;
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
        no_overflow("q, qd, qdd", "tau", tau)
    })
}

/// Finite inputs can still overflow (a URDF with lengths or masses near 1e300, or a state
/// far out): an error naming the inputs and the first non-finite output rather than inf
/// or NaN with `TPJ_OK`.
fn no_overflow(inputs: &str, output: &str, values: &[f64]) -> Result<TpjStatus, Failure> {
    match values.iter().position(|v| !v.is_finite()) {
        None => Ok(TpjStatus::TPJ_OK),
        Some(j) => Err(Error::invalid(
            inputs,
            format!(
                "give a {output} that overflows double precision ({output}[{j}] = {}): the \
                 state or the robot's masses, inertias and lengths are too large",
                values[j]
            ),
        )
        .into()),
    }
}

/// Joint-space inertia matrix M(q) by the composite-rigid-body algorithm, row-major
/// into `mass` (`dof * dof` doubles, `mass[i * dof + j]` = M_ij), kg*m^2 (kg for
/// prismatic rows and columns): the matrix of `tpj_robot_inverse_dynamics`'s
/// M(q) qdd term, symmetric. Does not allocate.
///
/// # Safety
/// `robot` is NULL or a live handle; `q` is NULL or `dof` readable doubles; `mass` is
/// NULL or `dof * dof` writable doubles.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn tpj_robot_mass_matrix(
    robot: *const TpjRobot,
    q: *const f64,
    mass: *mut f64,
) -> TpjStatus {
    call("tpj_robot_mass_matrix", || {
        // SAFETY: checked for NULL; sizes by the caller's contract.
        let robot = unsafe { reference(robot, "robot") }?;
        let n = robot.robot.dof();
        // SAFETY: as above.
        let (q, mass) = unsafe { (input(q, n, "q")?, output(mass, n * n, "mass")?) };
        tpj_core::validate::finite("q", q)?;
        robot.robot.mass_matrix(q, mass);
        no_overflow("q", "mass", mass)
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
