//! `TpjStatsOptions`, `TpjTrajectoryStats` and `tpj_trajectory_stats`: per-joint
//! statistics of a planned trajectory sampled at the servo rate (Table III of the paper),
//! computed by [`tpj_core::metrics::Stats`].

use crate::TpjStatus;
use crate::boundary::{Failure, call, optional_input, reference};
use crate::struct_size::{self, Versioned};
use crate::trajectory::TpjTrajectory;
use tpj_core::PlanOptions;
use tpj_core::metrics::{Stats, check_sample_count, check_sample_period};
use tpj_core::plan::DEFAULT_SERVO_PERIOD;

/// Largest number of joints of a robot, and the length of the per-joint arrays of
/// `TpjTrajectoryStats` (only the first `dof` entries are meaningful).
pub const TPJ_MAX_DOF: usize = 32;

// The header's constant is the crate's limit.
const _: () = assert!(TPJ_MAX_DOF == tpj_core::robot::MAX_DOF);

/// Options of `tpj_trajectory_stats`. Fill with `tpj_stats_options_default`, then change
/// fields. Pass the limits the trajectory was planned with: every limit array is NULL (the
/// default) or holds one value per joint; NULL `tau_max` means the URDF effort, NULL
/// `tau_min` means -tau_max, NULL `qd_max` the URDF velocity limit, NULL `jerk_max` no
/// jerk limit (the jerk fractions are then NaN). Arrays are read during the call only.
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct TpjStatsOptions {
    /// `sizeof(TpjStatsOptions)` as the caller's tpj.h has it, set by
    /// `tpj_stats_options_init` (docs/c-api.md, "struct_size"): nothing beyond it is read.
    pub struct_size: u32,
    /// Sampling period, s, finite and in [1e-6, 1] (default 0.001: 1 kHz).
    pub dt: f64,
    /// Lower torque limits, N*m, each < 0.
    pub tau_min: *const f64,
    /// Upper torque limits, N*m, each > 0.
    pub tau_max: *const f64,
    /// Joint velocity limits, rad/s, each > 0.
    pub qd_max: *const f64,
    /// Joint jerk limits, rad/s^3, each finite and > 0.
    pub jerk_max: *const f64,
}

/// Per-joint statistics of a trajectory sampled at the servo cycles t_k = 0, dt, 2 dt, ...
/// up to the first at or after T (where a rest-to-rest plan is at rest), filled by
/// `tpj_trajectory_stats`. Torques are by RNEA
/// (as `tpj_trajectory_torque`). With h_k = t_{k+1} - t_k and tau_k = tau(t_k), the
/// torque rate of interval k is taudot_k = (tau_{k+1} - tau_k) / h_k. Entries `dof` and
/// beyond of every array are NaN.
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct TpjTrajectoryStats {
    /// `sizeof(TpjTrajectoryStats)` as the caller's tpj.h has it, set by
    /// `tpj_trajectory_stats_init`: nothing beyond it is written.
    pub struct_size: u32,
    /// Number of joints: the valid length of each array.
    pub dof: u32,
    /// Sampling period used, s.
    pub dt: f64,
    /// Number of samples (intervals + 1).
    pub samples: usize,
    /// Duration T of the trajectory, s.
    pub duration: f64,
    /// Wall-clock time `tpj_plan` took to plan the trajectory, s (0 for a trajectory not
    /// made by `tpj_plan`).
    pub planning_time: f64,
    /// Peak |tau|, N*m.
    pub tau_abs: [f64; TPJ_MAX_DOF],
    /// Peak of tau / tau_max (tau >= 0) or tau / tau_min (tau < 0): 1 = at the limit.
    pub tau_fraction: [f64; TPJ_MAX_DOF],
    /// Peak |qd| / qd_max.
    pub qd_fraction: [f64; TPJ_MAX_DOF],
    /// Peak |qdd|, rad/s^2.
    pub qdd_abs: [f64; TPJ_MAX_DOF],
    /// Peak analytic jerk |qddd(t_k)| (as `tpj_trajectory_sample` gives it), rad/s^3.
    pub jerk_abs: [f64; TPJ_MAX_DOF],
    /// `jerk_abs / jerk_max`; NaN when no jerk limit was given.
    pub jerk_fraction: [f64; TPJ_MAX_DOF],
    /// Peak servo-rate jerk |qdd(t_{k+1}) - qdd(t_k)| / h_k, rad/s^3: what a drive
    /// commanded every dt sees (grows as 1/dt where the acceleration jumps).
    pub servo_jerk_abs: [f64; TPJ_MAX_DOF],
    /// RMS torque rate sqrt((1/M) sum_k taudot_k^2) over the M intervals, N*m/s.
    pub rms_torque_rate: [f64; TPJ_MAX_DOF],
    /// Integrated squared torque rate (ISTR) sum_k taudot_k^2 h_k, N^2*m^2/s.
    pub istr: [f64; TPJ_MAX_DOF],
}

impl TpjStatsOptions {
    fn default_value() -> TpjStatsOptions {
        TpjStatsOptions {
            struct_size: std::mem::size_of::<TpjStatsOptions>() as u32,
            dt: DEFAULT_SERVO_PERIOD,
            tau_min: std::ptr::null(),
            tau_max: std::ptr::null(),
            qd_max: std::ptr::null(),
            jerk_max: std::ptr::null(),
        }
    }
}

impl TpjTrajectoryStats {
    /// The C view of `stats`, arrays padded with NaN.
    fn from_stats(stats: &Stats) -> TpjTrajectoryStats {
        let array = |v: Option<&[f64]>| {
            let mut a = [f64::NAN; TPJ_MAX_DOF];
            if let Some(v) = v {
                a[..v.len()].copy_from_slice(v);
            }
            a
        };
        let p = &stats.peaks;
        TpjTrajectoryStats {
            struct_size: std::mem::size_of::<TpjTrajectoryStats>() as u32,
            dof: p.tau_abs.len() as u32,
            dt: p.dt,
            samples: p.samples,
            duration: stats.duration,
            planning_time: stats.planning_time,
            tau_abs: array(Some(&p.tau_abs)),
            tau_fraction: array(Some(&p.tau_fraction)),
            qd_fraction: array(Some(&p.qd_fraction)),
            qdd_abs: array(Some(&p.qdd_abs)),
            jerk_abs: array(Some(&stats.jerk_abs)),
            jerk_fraction: array(stats.jerk_fraction.as_deref()),
            servo_jerk_abs: array(Some(&p.jerk_abs)),
            rms_torque_rate: array(Some(&stats.rms_torque_rate)),
            istr: array(Some(&stats.istr)),
        }
    }
}

// SAFETY: repr(C), begins with `struct_size: u32`; integers, floats and raw pointers.
unsafe impl Versioned for TpjStatsOptions {
    const RELEASED_SIZES: &'static [usize] = &[std::mem::size_of::<TpjStatsOptions>()];
    const ARGUMENT: &'static str = "options";
    const INIT: &'static str = "tpj_stats_options_init";
}

// SAFETY: repr(C), begins with `struct_size: u32`; integers and floats.
unsafe impl Versioned for TpjTrajectoryStats {
    const RELEASED_SIZES: &'static [usize] = &[std::mem::size_of::<TpjTrajectoryStats>()];
    const ARGUMENT: &'static str = "stats";
    const INIT: &'static str = "tpj_trajectory_stats_init";
}

/// Fills the caller's `size` bytes at `options` with the defaults (dt = 0.001 s, URDF
/// limits, no jerk limit) and `struct_size = size`, never writing past them; pass
/// `sizeof *options` (the header's `tpj_stats_options_default(options)` does).
///
/// # Safety
/// `options` is NULL or `size` writable bytes aligned for `TpjStatsOptions`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn tpj_stats_options_init(
    options: *mut TpjStatsOptions,
    size: usize,
) -> TpjStatus {
    call("tpj_stats_options_init", || {
        if options.is_null() {
            return Err(Failure::Null("options"));
        }
        // SAFETY: non-NULL, `size` writable bytes by the caller's contract.
        unsafe { struct_size::init(options, size, &TpjStatsOptions::default_value()) }?;
        Ok(TpjStatus::TPJ_OK)
    })
}

/// Sets up the caller's `size` bytes at `stats` for `tpj_trajectory_stats`: zeroed, with
/// `struct_size = size`, never writing past them; pass `sizeof *stats` (the header's
/// `tpj_trajectory_stats_setup(stats)` macro does).
///
/// # Safety
/// `stats` is NULL or `size` writable bytes aligned for `TpjTrajectoryStats`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn tpj_trajectory_stats_init(
    stats: *mut TpjTrajectoryStats,
    size: usize,
) -> TpjStatus {
    call("tpj_trajectory_stats_init", || {
        if stats.is_null() {
            return Err(Failure::Null("stats"));
        }
        // SAFETY: all-zero is a valid TpjTrajectoryStats (integers and floats).
        let zeroed: TpjTrajectoryStats = unsafe { std::mem::zeroed() };
        // SAFETY: non-NULL, `size` writable bytes by the caller's contract.
        unsafe { struct_size::init(stats, size, &zeroed) }?;
        Ok(TpjStatus::TPJ_OK)
    })
}

/// Samples `trajectory` every `options->dt` and writes its per-joint statistics to
/// `*stats` (`options` NULL = defaults): peak torque, velocity and jerk as fractions of
/// their limits, the RMS torque rate and the ISTR (see `TpjTrajectoryStats`), the
/// duration and the planning time, no further than `stats->struct_size` (set up with
/// `tpj_trajectory_stats_init`); a bad size, a `dt` that is not finite or outside
/// [1e-6, 1] s, or a bad limit is `TPJ_ERR_INVALID_ARGUMENT` naming it, and `*stats` is
/// then left as it was (only its `struct_size` is read).
///
/// Not for the real-time loop: it evaluates the trajectory and RNEA at every sample
/// (T / dt of them) and allocates.
///
/// # Safety
/// `trajectory` is NULL or a live handle; `options` is NULL or a filled struct whose
/// arrays hold `dof` doubles; `stats` is NULL or a writable `TpjTrajectoryStats`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn tpj_trajectory_stats(
    trajectory: *const TpjTrajectory,
    options: *const TpjStatsOptions,
    stats: *mut TpjTrajectoryStats,
) -> TpjStatus {
    call("tpj_trajectory_stats", || {
        // SAFETY: checked for NULL; live by the caller's contract.
        let traj = &unsafe { reference(trajectory, "trajectory") }?.trajectory;
        if stats.is_null() {
            return Err(Failure::Null("stats"));
        }
        // SAFETY: non-NULL and, by the caller's contract, a struct that starts with its
        // `uint32_t struct_size`: checked now, written only after everything succeeded.
        unsafe { struct_size::caller_size(stats.cast_const()) }?;
        let options = if options.is_null() {
            TpjStatsOptions::default_value()
        } else {
            // SAFETY: non-NULL; its `struct_size` bytes readable by the caller's contract.
            unsafe { struct_size::read(options, TpjStatsOptions::default_value()) }?
        };
        check_sample_period("options->dt", options.dt)?;
        check_sample_count("options->dt", traj.duration(), options.dt)?;
        let robot = traj.robot();
        let n = robot.dof();
        // SAFETY: NULL or `dof` readable doubles by the caller's contract.
        let array = |p: *const f64| unsafe { optional_input(p, n) };
        let limits = PlanOptions {
            tau_min: array(options.tau_min).map(<[f64]>::to_vec),
            tau_max: array(options.tau_max).map(<[f64]>::to_vec),
            qd_max: array(options.qd_max).map(<[f64]>::to_vec),
            ..PlanOptions::default()
        }
        .limits(robot)?;
        let measured = Stats::measure(traj, &limits, array(options.jerk_max), options.dt)?;
        // SAFETY: non-NULL; its `struct_size` bytes writable by the caller's contract.
        unsafe { struct_size::write(stats, &TpjTrajectoryStats::from_stats(&measured)) }?;
        Ok(TpjStatus::TPJ_OK)
    })
}
