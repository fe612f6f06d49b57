//! `TpjPlanOptions` and `tpj_plan`.

use crate::TpjStatus;
use crate::boundary::{Failure, call, create, optional_input, reference};
use crate::path::TpjPath;
use crate::robot::TpjRobot;
use crate::struct_size::{self, Versioned};
use crate::trajectory::TpjTrajectory;
use tpj_core::Error;
use tpj_core::plan::{
    DEFAULT_GRID_POINTS, DEFAULT_INTEGRATION_STEP, DEFAULT_SERVO_PERIOD, Method, PlanOptions,
};

/// Torque-limited time-optimal baseline (TOPP-RA with Seidel LPs): bang-bang torque.
pub const TPJ_METHOD_TORQUE: i32 = 0;
/// Torque- and jerk-limited near-time-optimal planning (the paper's method).
pub const TPJ_METHOD_JERK: i32 = 1;
/// Torque- and jerk-limited planning by sequential convex programming (a banded
/// interior-point method): the slow reference that `TPJ_METHOD_JERK` is measured against.
pub const TPJ_METHOD_JERK_CONVEX: i32 = 2;

/// Options of `tpj_plan`. Fill with `tpj_plan_options_default`, then change fields.
/// Every limit array is NULL (the default) or holds one value per joint:
/// NULL `tau_max` means the URDF effort, NULL `tau_min` means -tau_max, NULL `qd_max` the
/// URDF velocity limit,
/// NULL `qdd_max` and `jerk_max` no limit. Arrays are read during `tpj_plan` only.
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct TpjPlanOptions {
    /// `sizeof(TpjPlanOptions)` as the caller's tpj.h has it, set by
    /// `tpj_plan_options_init` (docs/c-api.md, "struct_size"): nothing beyond it is read.
    pub struct_size: u32,
    /// `TPJ_METHOD_TORQUE`, `TPJ_METHOD_JERK` or `TPJ_METHOD_JERK_CONVEX`; any other value
    /// is `TPJ_ERR_UNSUPPORTED`.
    pub method: i32,
    /// Number of grid points along the path, >= 2 (default 500). A given spline's knots
    /// (where q''' jumps) are grid points; more than this only when it has more pieces
    /// than `grid_points - 1`.
    pub grid_points: u32,
    /// Lower torque limits, N*m, each < 0.
    pub tau_min: *const f64,
    /// Upper torque limits, N*m, each > 0. Both sides must be at least 1e-8 of the largest
    /// static torque (gravity and friction) along the path in magnitude: below that the
    /// rounding of the dynamics is no longer small against the limit, and the limit is
    /// `TPJ_ERR_INVALID_ARGUMENT`.
    pub tau_max: *const f64,
    /// Joint velocity limits, rad/s, each > 0.
    pub qd_max: *const f64,
    /// Joint acceleration limits, rad/s^2, each > 0.
    pub qdd_max: *const f64,
    /// Joint jerk limits, rad/s^3, each finite and > 0 (required by the jerk methods).
    pub jerk_max: *const f64,
    /// Path velocity ds/dt at the start, >= 0 (default 0: start at rest).
    pub sdot_start: f64,
    /// Path velocity ds/dt at the end, >= 0 (default 0: stop at rest).
    pub sdot_end: f64,
    /// Servo period at which a jerk-limited plan is verified, s (default 0.001).
    pub servo_period: f64,
    /// Step of the jerk-limited integration, s, at most `servo_period`; 0 (the default)
    /// means `servo_period`.
    pub integration_step: f64,
    /// Lowest joint positions, rad (m), `dof` values (NULL: the URDF's lower limits;
    /// -INFINITY for none). The path is checked against them, at its waypoints and wherever
    /// it extremizes between them; leaving the range is `TPJ_ERR_PATH` naming the joint,
    /// s and the amount. Added in 0.2: a 0.1 caller's smaller struct gets the defaults.
    pub q_min: *const f64,
    /// Highest joint positions, rad (m), `dof` values (NULL: the URDF's upper limits;
    /// INFINITY for none).
    pub q_max: *const f64,
    /// 1 (the default): check the path against the position limits; 0: do not (the arm
    /// must then keep the path within its range some other way).
    pub check_position_limits: i32,
}

impl TpjPlanOptions {
    fn default_value() -> TpjPlanOptions {
        TpjPlanOptions {
            struct_size: std::mem::size_of::<TpjPlanOptions>() as u32,
            method: TPJ_METHOD_TORQUE,
            grid_points: DEFAULT_GRID_POINTS as u32,
            tau_min: std::ptr::null(),
            tau_max: std::ptr::null(),
            qd_max: std::ptr::null(),
            qdd_max: std::ptr::null(),
            jerk_max: std::ptr::null(),
            sdot_start: 0.0,
            sdot_end: 0.0,
            servo_period: DEFAULT_SERVO_PERIOD,
            integration_step: DEFAULT_INTEGRATION_STEP,
            q_min: std::ptr::null(),
            q_max: std::ptr::null(),
            check_position_limits: 1,
        }
    }

    /// The Rust options these C options stand for, on a robot with `dof` joints.
    ///
    /// # Safety
    /// Every non-NULL array has `dof` readable doubles.
    unsafe fn to_options(self, dof: usize) -> Result<PlanOptions, Failure> {
        let method = match self.method {
            TPJ_METHOD_TORQUE => Method::Torque,
            TPJ_METHOD_JERK => Method::Jerk,
            TPJ_METHOD_JERK_CONVEX => Method::JerkConvex,
            // Valid for some tpj.h perhaps, but not a method of this build.
            other => {
                return Err(Error::Unsupported {
                    option: "options->method",
                    detail: format!(
                        "`options->method`: unknown method {other} (this libtpj has \
                         TPJ_METHOD_TORQUE = 0, TPJ_METHOD_JERK = 1, TPJ_METHOD_JERK_CONVEX = 2)"
                    ),
                }
                .into());
            }
        };
        // SAFETY: NULL or `dof` readable doubles by the caller's contract.
        let array = |p: *const f64| unsafe { optional_input(p, dof) }.map(<[f64]>::to_vec);
        Ok(PlanOptions {
            method,
            grid_points: self.grid_points as usize,
            tau_min: array(self.tau_min),
            tau_max: array(self.tau_max),
            qd_max: array(self.qd_max),
            qdd_max: array(self.qdd_max),
            jerk_max: array(self.jerk_max),
            sdot_start: self.sdot_start,
            sdot_end: self.sdot_end,
            servo_period: self.servo_period,
            integration_step: self.integration_step,
            q_min: array(self.q_min),
            q_max: array(self.q_max),
            check_position_limits: match self.check_position_limits {
                0 => false,
                1 => true,
                other => {
                    return Err(Error::invalid(
                        "options->check_position_limits",
                        format!("is {other}; it must be 0 or 1"),
                    )
                    .into());
                }
            },
            jerk_tuning: tpj_core::jerk::Tuning::DEFAULT,
        })
    }
}

// SAFETY: repr(C), begins with `struct_size: u32`; integers, floats and raw pointers.
unsafe impl Versioned for TpjPlanOptions {
    // 0.1.0 ended before `q_min`; 0.2.0 added the position limits.
    const RELEASED_SIZES: &'static [usize] = &[
        std::mem::offset_of!(TpjPlanOptions, q_min),
        std::mem::size_of::<TpjPlanOptions>(),
    ];
    const ARGUMENT: &'static str = "options";
    const INIT: &'static str = "tpj_plan_options_init";
}

/// Fills the caller's `size` bytes at `options` with the defaults (torque method, 500 grid
/// points, URDF limits, rest to rest) and `struct_size = size`, never writing past them;
/// pass `sizeof *options` (the header's `tpj_plan_options_default(options)` does). A size
/// below the first release's is `TPJ_ERR_INVALID_ARGUMENT`.
///
/// # Safety
/// `options` is NULL or `size` writable bytes aligned for `TpjPlanOptions`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn tpj_plan_options_init(
    options: *mut TpjPlanOptions,
    size: usize,
) -> TpjStatus {
    call("tpj_plan_options_init", || {
        if options.is_null() {
            return Err(Failure::Null("options"));
        }
        // SAFETY: non-NULL, `size` writable bytes by the caller's contract.
        unsafe { struct_size::init(options, size, &TpjPlanOptions::default_value()) }?;
        Ok(TpjStatus::TPJ_OK)
    })
}

/// Plans a trajectory of `robot` along `path` (`options` NULL = defaults). On success
/// `*trajectory` is a new handle to free with `tpj_trajectory_free`; on failure it is NULL
/// and `tpj_last_error` says why (for `TPJ_ERR_INFEASIBLE`: which grid point and joint).
///
/// # Safety
/// `robot`, `path` are NULL or live handles; `options` is NULL or a filled struct whose
/// arrays hold `dof` doubles; `trajectory` is NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn tpj_plan(
    robot: *const TpjRobot,
    path: *const TpjPath,
    options: *const TpjPlanOptions,
    trajectory: *mut *mut TpjTrajectory,
) -> TpjStatus {
    call("tpj_plan", || {
        // SAFETY: `trajectory` is NULL or writable; the rest as documented above.
        unsafe {
            create(trajectory, "trajectory", || {
                let (robot, path) = (reference(robot, "robot")?, reference(path, "path")?);
                let c_options = if options.is_null() {
                    TpjPlanOptions::default_value()
                } else {
                    struct_size::read(options, TpjPlanOptions::default_value())?
                };
                let options = c_options.to_options(robot.robot.dof())?;
                let details = tpj_core::plan::plan_details(&robot.robot, &path.path, &options)?;
                let report = crate::plan_report::TpjPlanReport::of(&details);
                Ok(TpjTrajectory {
                    trajectory: details.trajectory,
                    report,
                })
            })
        }
    })
}
