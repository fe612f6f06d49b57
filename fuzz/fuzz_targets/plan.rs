//! `tpj_plan` through the C ABI with inputs decoded from the fuzz bytes: a robot (the
//! 2- and 3-joint arms of the URDF corpus or the shipped industrial6), a waypoint matrix
//! (any size, hostile values), and `TpjPlanOptions` (any method, struct size, grid size,
//! limits, path velocities, periods), or NULL options.
//!
//! Property: every call returns a status, never a panic or crash; an error comes with its
//! own message and a NULL handle; a plan that succeeds was given valid arguments, and its
//! trajectory is finite and keeps its limits at every sample: the jerk methods within
//! 1e-6 (relative) of torque, velocity, acceleration and jerk at every servo sample; the
//! torque method (limits met at the grid points, a remainder in between that shrinks with
//! the grid step) at every 1 ms sample within 20%, or 20 (K / (N - 1))^2 for N grid points
//! on K waypoint segments where the grid is coarse, which catches a limit ignored or
//! applied to the wrong side. A violation aborts (a crash for the fuzzer).
//!
//! Jerk plans cost about 0.1-1 s; their grids are capped at 30 points and their valid
//! limits and periods kept to plausible magnitudes (invalid values pass unchanged), so
//! that an execution stays well under a second.

#![no_main]

mod common;

use std::ptr;
use std::sync::OnceLock;

use common::{check_handle, ffi, garbage, number, numbers, succeeded};
use libfuzzer_sys::arbitrary::{Result, Unstructured};
use libfuzzer_sys::fuzz_target;
use tpj::TpjStatus;
use tpj::path::{TpjPath, tpj_path_free, tpj_path_from_waypoints};
use tpj::plan::{
    TPJ_METHOD_JERK, TPJ_METHOD_JERK_CONVEX, TPJ_METHOD_TORQUE, TpjPlanOptions, tpj_plan,
    tpj_plan_options_init,
};
use tpj::robot::{TpjRobot, tpj_robot_limits, tpj_robot_parse_urdf};
use tpj::stats::TPJ_MAX_DOF;
use tpj::trajectory::{
    TpjTrajectory, tpj_trajectory_duration, tpj_trajectory_free, tpj_trajectory_sample,
    tpj_trajectory_torque,
};

/// The robots a case plans on, and their dof.
const ROBOTS: [(&str, usize); 3] = [
    (include_str!("../corpus/urdf/arm2.urdf"), 2),
    (include_str!("../corpus/urdf/arm3.urdf"), 3),
    (include_str!("../../robots/industrial6.urdf"), 6),
];

/// Relative tolerance of the jerk methods on every limit at every servo sample.
const JERK_METHOD_TOLERANCE: f64 = 1e-6;
/// Least relative tolerance of the torque method (see the module docs).
const TORQUE_METHOD_TOLERANCE: f64 = 0.2;
/// Sampling period of torque-method trajectories, s.
const DT: f64 = 1e-3;
/// At most this many samples per trajectory (a longer one is sampled at even spacing).
const MAX_SAMPLES: f64 = 200_000.0;

/// A loaded robot handle (parsed once; only read afterwards).
struct Loaded(*mut TpjRobot);
// SAFETY: the handles are never written after loading; TpjRobot may be read from any
// thread.
unsafe impl Send for Loaded {}
// SAFETY: as above.
unsafe impl Sync for Loaded {}

fn robots() -> &'static [Loaded] {
    static ROBOTS_LOADED: OnceLock<Vec<Loaded>> = OnceLock::new();
    ROBOTS_LOADED.get_or_init(|| {
        ROBOTS
            .iter()
            .map(|(xml, _)| {
                let mut robot = ptr::null_mut();
                // SAFETY: `xml` has `len` readable bytes; NULL link names are the defaults.
                let status = unsafe {
                    tpj_robot_parse_urdf(
                        xml.as_ptr().cast(),
                        xml.len(),
                        ptr::null(),
                        ptr::null(),
                        &mut robot,
                    )
                };
                assert_eq!(
                    status,
                    TpjStatus::TPJ_OK,
                    "{}",
                    common::boundary_contract::last_error()
                );
                Loaded(robot)
            })
            .collect()
    })
}

/// A decoded case: everything a C caller passes to `tpj_plan` (the option arrays owned
/// here, pointed to by `c`).
#[derive(Debug)]
struct Case {
    robot: usize,
    dof: usize,
    n_waypoints: usize,
    path_dof: usize,
    waypoints: Vec<f64>,
    null_options: bool,
    arrays: [Option<Vec<f64>>; 5],
    c: TpjPlanOptions,
}

/// A limit array: NULL, or `dof` values mostly in [lo, hi].
fn limit(u: &mut Unstructured, dof: usize, lo: f64, hi: f64) -> Result<Option<Vec<f64>>> {
    Ok(if u.ratio(2, 5)? {
        None
    } else {
        Some(numbers(u, dof, lo, hi)?)
    })
}

/// Keeps a valid (finite, positive) magnitude within [lo, hi], for the cost of jerk plans;
/// an invalid one passes unchanged, to be rejected.
fn plausible(v: f64, lo: f64, hi: f64) -> f64 {
    if v.is_finite() && v > 0.0 {
        v.clamp(lo, hi)
    } else {
        v
    }
}

fn decode(u: &mut Unstructured) -> Result<Case> {
    let robot = u.choose_index(ROBOTS.len())?;
    let dof = ROBOTS[robot].1;
    let n_waypoints = u.int_in_range(0..=6)?;
    let path_dof = if u.ratio(1, 12)? {
        u.int_in_range(0..=TPJ_MAX_DOF + 2)?
    } else {
        dof
    };
    let waypoints = numbers(u, n_waypoints * path_dof, -2.0, 2.0)?;
    let null_options = u.ratio(1, 32)?;
    let method = match u.int_in_range(0u8..=19)? {
        0..=11 => TPJ_METHOD_TORQUE,
        12..=17 => TPJ_METHOD_JERK,
        18 => TPJ_METHOD_JERK_CONVEX,
        _ => u.arbitrary()?,
    };
    let jerk = method == TPJ_METHOD_JERK || method == TPJ_METHOD_JERK_CONVEX;
    let mut c = unsafe_default();
    if u.ratio(1, 16)? {
        c.struct_size = u.arbitrary()?;
    }
    c.method = method;
    c.grid_points = match u.int_in_range(0u8..=15)? {
        0 => u.arbitrary()?,
        1 => u.int_in_range(0..=3)?,
        _ if jerk => u.int_in_range(3..=30)?,
        _ => u.int_in_range(3..=400)?,
    };
    let mut arrays = [
        limit(u, dof, -80.0, -5.0)?,
        limit(u, dof, 5.0, 80.0)?,
        limit(u, dof, 0.5, 4.0)?,
        limit(u, dof, 5.0, 60.0)?,
        limit(u, dof, 50.0, 2000.0)?,
    ];
    let sdot = |u: &mut Unstructured| -> Result<f64> {
        Ok(if u.ratio(2, 3)? {
            0.0
        } else {
            number(u, 0.0, 1.5)?
        })
    };
    c.sdot_start = sdot(u)?;
    c.sdot_end = sdot(u)?;
    if u.ratio(1, 3)? {
        c.servo_period = number(u, 5e-4, 2e-3)?;
        c.integration_step = c.servo_period * number(u, 0.25, 1.0)?;
    }
    if jerk {
        // Jerk plans cost time in proportion to T / integration_step: keep valid values
        // at magnitudes that plan in well under a second.
        let ranges = [(5.0, 1e4), (5.0, 1e4), (0.3, 1e3), (3.0, 1e5), (50.0, 1e7)];
        for (array, (lo, hi)) in arrays.iter_mut().zip(ranges) {
            for v in array.iter_mut().flatten() {
                *v = v.signum() * plausible(v.abs(), lo, hi);
            }
        }
        c.servo_period = plausible(c.servo_period, 5e-4, 1.0);
        c.integration_step = plausible(c.integration_step, 1e-4, 1.0);
        c.sdot_start = plausible(c.sdot_start, 1e-3, 10.0);
        c.sdot_end = plausible(c.sdot_end, 1e-3, 10.0);
    }
    let pointer = |a: &Option<Vec<f64>>| a.as_ref().map_or(ptr::null(), |v| v.as_ptr());
    c.tau_min = pointer(&arrays[0]);
    c.tau_max = pointer(&arrays[1]);
    c.qd_max = pointer(&arrays[2]);
    c.qdd_max = pointer(&arrays[3]);
    c.jerk_max = pointer(&arrays[4]);
    Ok(Case {
        robot,
        dof,
        n_waypoints,
        path_dof,
        waypoints,
        null_options,
        arrays,
        c,
    })
}

/// The options `tpj_plan_options_init` fills.
fn unsafe_default() -> TpjPlanOptions {
    // SAFETY: all-zero bytes are a valid TpjPlanOptions (numbers and NULL pointers); the
    // default function then fills it.
    let mut c = unsafe { std::mem::zeroed::<TpjPlanOptions>() };
    // SAFETY: a writable struct.
    let status = unsafe { tpj_plan_options_init(&mut c, std::mem::size_of::<TpjPlanOptions>()) };
    assert_eq!(status, TpjStatus::TPJ_OK);
    c
}

fuzz_target!(|data: &[u8]| {
    let mut u = Unstructured::new(data);
    if let Ok(case) = decode(&mut u) {
        if print_cases() {
            eprintln!("{case:#?}");
        }
        run(&case);
    }
});

/// Whether `TPJ_FUZZ_PRINT` is set: then every decoded case is printed before it runs (to
/// read what a crash or timeout input stands for).
fn print_cases() -> bool {
    static PRINT: OnceLock<bool> = OnceLock::new();
    *PRINT.get_or_init(|| std::env::var_os("TPJ_FUZZ_PRINT").is_some())
}

fn run(case: &Case) {
    let mut path: *mut TpjPath = garbage();
    let status = ffi("tpj_path_from_waypoints", || {
        // SAFETY: `waypoints` has n_waypoints * path_dof doubles.
        unsafe {
            tpj_path_from_waypoints(
                case.waypoints.as_ptr(),
                case.n_waypoints,
                case.path_dof,
                &mut path,
            )
        }
    });
    check_handle("tpj_path_from_waypoints", status, path);
    if !succeeded(status) {
        return;
    }
    assert!(
        case.waypoints.iter().all(|v| v.is_finite()),
        "non-finite waypoints accepted"
    );
    let robot = robots()[case.robot].0;
    let options: *const TpjPlanOptions = if case.null_options {
        ptr::null()
    } else {
        &case.c
    };
    let mut traj: *mut TpjTrajectory = garbage();
    let status = ffi("tpj_plan", || {
        // SAFETY: live handles; the option arrays live in `case` and hold dof doubles.
        unsafe { tpj_plan(robot, path, options, &mut traj) }
    });
    check_handle("tpj_plan", status, traj);
    if succeeded(status) {
        check_valid(case);
        check_trajectory(case, robot, traj);
        // SAFETY: a live handle, freed once.
        unsafe { tpj_trajectory_free(traj) };
    }
    // SAFETY: a live handle, freed once.
    unsafe { tpj_path_free(path) };
}

/// What a plan that succeeded must have been given (checked here, independently of the
/// library).
fn check_valid(case: &Case) {
    assert_eq!(
        case.path_dof, case.dof,
        "a path of another dof was planned on"
    );
    if case.null_options {
        return;
    }
    let c = &case.c;
    assert_eq!(
        c.struct_size as usize,
        std::mem::size_of::<TpjPlanOptions>()
    );
    assert!((0..=2).contains(&c.method), "method {}", c.method);
    assert!(
        (2..=5_000_000).contains(&c.grid_points),
        "{}",
        c.grid_points
    );
    for v in [c.sdot_start, c.sdot_end] {
        assert!(v.is_finite() && v >= 0.0, "sdot {v} accepted");
    }
    assert!(c.servo_period.is_finite() && (1e-6..=1.0).contains(&c.servo_period));
    // 0 means the servo period.
    assert!(
        c.integration_step == 0.0
            || (c.integration_step.is_finite()
                && c.integration_step >= 1e-6
                && c.integration_step <= c.servo_period)
    );
    for (k, array) in case.arrays.iter().enumerate().take(4) {
        for &v in array.iter().flatten() {
            assert!(v.is_finite(), "limit array {k} has {v}");
            assert!(
                if k == 0 { v < 0.0 } else { v > 0.0 },
                "limit array {k} has {v}"
            );
        }
    }
    if c.method != TPJ_METHOD_TORQUE {
        let jerk = case.arrays[4].as_ref().expect("jerk plan without jerk_max");
        assert!(jerk.iter().all(|j| j.is_finite() && *j > 0.0), "{jerk:?}");
    }
}

/// Samples the trajectory and checks every value finite and every limit kept (see the
/// module docs).
fn check_trajectory(case: &Case, robot: *const TpjRobot, traj: *const TpjTrajectory) {
    let dof = case.dof;
    let mut velocity = [0.0; TPJ_MAX_DOF];
    let mut effort = [0.0; TPJ_MAX_DOF];
    // SAFETY: live handle; NULL or dof writable doubles.
    let status = unsafe {
        tpj_robot_limits(
            robot,
            ptr::null_mut(),
            ptr::null_mut(),
            velocity.as_mut_ptr(),
            effort.as_mut_ptr(),
            ptr::null_mut(),
        )
    };
    assert_eq!(status, TpjStatus::TPJ_OK);
    let given = |k: usize| {
        if case.null_options {
            None
        } else {
            case.arrays[k].as_deref()
        }
    };
    let tau_max: Vec<f64> = given(1).map_or(effort[..dof].to_vec(), <[f64]>::to_vec);
    let tau_min: Vec<f64> = given(0).map_or(tau_max.iter().map(|t| -t).collect(), <[f64]>::to_vec);
    let qd_max: Vec<f64> = given(2).map_or(velocity[..dof].to_vec(), <[f64]>::to_vec);
    let qdd_max: Vec<f64> = given(3).map_or(vec![f64::INFINITY; dof], <[f64]>::to_vec);
    let jerk_method = !case.null_options && case.c.method != TPJ_METHOD_TORQUE;
    let jerk_max: Vec<f64> = match given(4) {
        Some(j) if jerk_method => j.to_vec(),
        _ => vec![f64::INFINITY; dof],
    };
    let (period, tolerance) = if jerk_method {
        (case.c.servo_period, JERK_METHOD_TOLERANCE)
    } else {
        let grid = if case.null_options {
            500
        } else {
            case.c.grid_points
        };
        let per_piece = f64::from(grid - 1) / (case.n_waypoints - 1) as f64;
        (
            DT,
            TORQUE_METHOD_TOLERANCE.max(20.0 / (per_piece * per_piece)),
        )
    };

    let mut duration = f64::NAN;
    // SAFETY: live handle, writable out.
    let status = unsafe { tpj_trajectory_duration(traj, &mut duration) };
    assert_eq!(status, TpjStatus::TPJ_OK);
    assert!(
        duration.is_finite() && duration > 0.0,
        "duration {duration}"
    );
    let full = (duration / period).floor();
    let (count, step) = if full < MAX_SAMPLES {
        (full as usize + 1, period)
    } else {
        (MAX_SAMPLES as usize, duration / (MAX_SAMPLES - 1.0))
    };
    // Per joint and quantity (torque, velocity, acceleration, jerk): the largest excess
    // above and below the limit, and the largest |value|.
    let mut peaks = [[[0.0f64; 3]; 4]; TPJ_MAX_DOF];
    let mut state = [[0.0f64; TPJ_MAX_DOF]; 5];
    for k in 0..=count {
        let t = if k == count {
            duration
        } else {
            (k as f64 * step).min(duration)
        };
        let [q, qd, qdd, qddd, tau] = &mut state;
        // SAFETY: live handle; every array has at least dof writable doubles.
        let sampled = unsafe {
            tpj_trajectory_sample(
                traj,
                t,
                q.as_mut_ptr(),
                qd.as_mut_ptr(),
                qdd.as_mut_ptr(),
                qddd.as_mut_ptr(),
            )
        };
        // SAFETY: as above.
        let torqued = unsafe { tpj_trajectory_torque(traj, t, tau.as_mut_ptr()) };
        assert_eq!(
            (sampled, torqued),
            (TpjStatus::TPJ_OK, TpjStatus::TPJ_OK),
            "t = {t}"
        );
        for values in &state {
            assert!(
                values[..dof].iter().all(|v| v.is_finite()),
                "t = {t}: {values:?}"
            );
        }
        for j in 0..dof {
            let sides = [
                (state[4][j], tau_min[j], tau_max[j]),
                (state[1][j], -qd_max[j], qd_max[j]),
                (state[2][j], -qdd_max[j], qdd_max[j]),
                (state[3][j], -jerk_max[j], jerk_max[j]),
            ];
            for (p, (v, lo, hi)) in peaks[j].iter_mut().zip(sides) {
                p[0] = p[0].max(v - hi);
                p[1] = p[1].max(lo - v);
                p[2] = p[2].max(v.abs());
            }
        }
    }
    for j in 0..dof {
        let bounds = [
            (tau_min[j], tau_max[j]),
            (-qd_max[j], qd_max[j]),
            (-qdd_max[j], qdd_max[j]),
            (-jerk_max[j], jerk_max[j]),
        ];
        for (what, (p, (lo, hi))) in ["torque", "velocity", "acceleration", "jerk"]
            .iter()
            .zip(peaks[j].iter().zip(bounds))
        {
            // Relative to the larger of the bound and the largest |value| (a limit of
            // 1e-308 next to a motion of tens is judged on the scale of the motion), less
            // an absolute 1e-300 for values that are zero up to denormal rounding.
            let relative = |over: f64, bound: f64| (over - 1e-300).max(0.0) / bound.abs().max(p[2]);
            let excess = relative(p[0], hi).max(relative(p[1], lo));
            assert!(
                excess <= tolerance,
                "joint {j}: the {what} limit [{lo}, {hi}] is exceeded by {excess:e} (relative)"
            );
        }
    }
}
