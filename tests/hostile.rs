//! Hostile input through the C ABI, called exactly as a C program would call it: the
//! `extern "C"` functions of `tpj::ffi` with random and malformed arguments (NaN, inf,
//! 1e300, denormals, repeated waypoints, wrong sizes, unknown methods, bad `struct_size`,
//! NULL pointers) and random URDF text.
//!
//! Every property checks the contract of the boundary: each call returns a status and
//! never `TPJ_ERR_PANIC` (a panic caught at the boundary is a bug inside tpj); an error
//! status comes with a message of its own, prefixed with the function name (a message
//! left by an earlier call does not count); an out-handle is NULL after a failure; and
//! every trajectory that is returned keeps the limits it was planned under, with every
//! sampled value finite: a jerk-method plan within 1e-6 at every sample of its servo
//! period (1 ms by default), a torque-method plan at every 1 ms sample within the looser
//! bound of [`torque_method_tolerance`]. Jerk plans draw valid limits from plausible
//! magnitudes only ([`Options::keep_jerk_plans_cheap`]).
//!
//! The properties run a fixed number of cases from a fixed seed, so a run is repeatable;
//! `PROPTEST_CASES=N` and `PROPTEST_RNG_SEED=S` explore further. Each minimal input a
//! property has found is kept as a plain `#[test]` at the end of this file.

use std::ffi::{CStr, CString};
use std::ptr;
use std::sync::mpsc;
use std::time::Duration;

use proptest::collection::vec;
use proptest::prelude::*;
use proptest::test_runner::Config;

use tpj::TpjStatus;
use tpj::path::{
    TpjPath, tpj_path_dof, tpj_path_domain, tpj_path_eval, tpj_path_free, tpj_path_from_ppoly,
    tpj_path_from_waypoints,
};
use tpj::plan::{
    TPJ_METHOD_JERK, TPJ_METHOD_JERK_CONVEX, TPJ_METHOD_TORQUE, TpjPlanOptions, tpj_plan,
    tpj_plan_options_init,
};
use tpj::robot::{
    TpjRobot, tpj_robot_dof, tpj_robot_free, tpj_robot_inverse_dynamics, tpj_robot_joint_name,
    tpj_robot_limits, tpj_robot_parse_urdf, tpj_robot_set_gravity, tpj_robot_set_payload,
};
use tpj::stats::{
    TPJ_MAX_DOF, TpjStatsOptions, TpjTrajectoryStats, tpj_stats_options_init, tpj_trajectory_stats,
};
use tpj::trajectory::{
    TpjTrajectory, tpj_trajectory_dof, tpj_trajectory_duration, tpj_trajectory_free,
    tpj_trajectory_sample, tpj_trajectory_torque,
};

// ---------------------------------------------------------------------------------------
// The boundary contract
// ---------------------------------------------------------------------------------------

/// Relative tolerance on every limit of a returned trajectory.
const TOL: f64 = 1e-6;

/// Least tolerance of the torque method (see [`torque_method_tolerance`]).
const TORQUE_METHOD_FLOOR: f64 = 0.2;

/// The servo period at which returned trajectories are sampled, s.
const DT: f64 = 1e-3;

/// At most this many samples per trajectory: a longer one is sampled this many times at
/// even spacing instead of every `DT` (hostile limits can make T huge).
const MAX_SAMPLES: usize = 100_000;

/// Longest a single case may take before it counts as a hang, s (the slowest take about
/// 2 s on an idle machine).
const DEADLINE: f64 = 120.0;

#[path = "support/boundary_contract.rs"]
mod boundary_contract;
#[path = "support/proptest_config.rs"]
mod proptest_config;
use boundary_contract::{check_handle, ffi, garbage, last_error, succeeded};

/// Owns a robot handle.
struct Robot(*mut TpjRobot);
/// Owns a path handle.
struct PathHandle(*mut TpjPath);
/// Owns a trajectory handle.
struct Traj(*mut TpjTrajectory);

impl Drop for Robot {
    fn drop(&mut self) {
        // SAFETY: a handle of tpj_robot_parse_urdf (or NULL), freed once.
        unsafe { tpj_robot_free(self.0) }
    }
}
impl Drop for PathHandle {
    fn drop(&mut self) {
        // SAFETY: a handle of a path constructor (or NULL), freed once.
        unsafe { tpj_path_free(self.0) }
    }
}
impl Drop for Traj {
    fn drop(&mut self) {
        // SAFETY: a handle of tpj_plan (or NULL), freed once.
        unsafe { tpj_trajectory_free(self.0) }
    }
}

/// Runs `f` on its own thread; a panic of `f` is passed on. If `f` takes longer than
/// `seconds` (a hang is a bug too), prints `what` (the input) and ends the test process
/// at once: shrinking a hang would take as long again for every attempt.
fn within_deadline<R: Send + 'static>(
    seconds: f64,
    what: impl std::fmt::Debug,
    f: impl FnOnce() -> R + Send + 'static,
) -> R {
    let (tx, rx) = mpsc::channel();
    let worker = std::thread::spawn(move || {
        let r = f();
        let _ = tx.send(());
        r
    });
    match rx.recv_timeout(Duration::from_secs_f64(seconds)) {
        Ok(()) | Err(mpsc::RecvTimeoutError::Disconnected) => match worker.join() {
            Ok(r) => r,
            Err(panic) => std::panic::resume_unwind(panic),
        },
        Err(mpsc::RecvTimeoutError::Timeout) => {
            eprintln!("a case did not finish within {seconds} s: {what:#?}");
            std::process::exit(101)
        }
    }
}

/// The proptest configuration of this file's properties (see `proptest_config`).
fn config(cases: u32) -> Config {
    proptest_config::config(cases, 20_261_212, 256)
}

// ---------------------------------------------------------------------------------------
// Robots
// ---------------------------------------------------------------------------------------

/// A planar two-link arm (joints about y, gravity along -z) with friction on joint 2.
const ARM2: &str = r#"<?xml version="1.0"?>
<robot name="arm2">
  <link name="base"/>
  <joint name="j1" type="revolute">
    <parent link="base"/><child link="l1"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-3" upper="3" effort="40" velocity="3"/>
  </joint>
  <link name="l1">
    <inertial><origin xyz="0.25 0 0" rpy="0 0 0"/><mass value="2"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.05" iyz="0" izz="0.05"/></inertial>
  </link>
  <joint name="j2" type="revolute">
    <parent link="l1"/><child link="l2"/>
    <origin xyz="0.5 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-3" upper="3" effort="15" velocity="4"/>
    <dynamics damping="0" friction="0.5"/>
  </joint>
  <link name="l2">
    <inertial><origin xyz="0.2 0 0" rpy="0 0 0"/><mass value="1"/>
      <inertia ixx="0.005" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.02"/></inertial>
  </link>
</robot>
"#;

/// Three joints of three kinds: a revolute base about z, a continuous shoulder about y
/// and a prismatic stage along x, with a fixed tool.
const ARM3: &str = r#"<?xml version="1.0"?>
<robot name="arm3">
  <link name="base"/>
  <joint name="yaw" type="revolute">
    <parent link="base"/><child link="l1"/>
    <origin xyz="0 0 0.2" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-2.5" upper="2.5" effort="30" velocity="2"/>
  </joint>
  <link name="l1">
    <inertial><origin xyz="0 0 0.05" rpy="0 0 0"/><mass value="3"/>
      <inertia ixx="0.02" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.03"/></inertial>
  </link>
  <joint name="pitch" type="continuous">
    <parent link="l1"/><child link="l2"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit effort="25" velocity="2.5"/>
  </joint>
  <link name="l2">
    <inertial><origin xyz="0.2 0 0" rpy="0 0 0"/><mass value="1.5"/>
      <inertia ixx="0.004" ixy="0.001" ixz="0" iyy="0.03" iyz="0" izz="0.03"/></inertial>
  </link>
  <joint name="reach" type="prismatic">
    <parent link="l2"/><child link="l3"/>
    <origin xyz="0.4 0 0" rpy="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="-0.1" upper="0.3" effort="60" velocity="0.5"/>
  </joint>
  <link name="l3">
    <inertial><origin xyz="0.05 0 0" rpy="0 0 0"/><mass value="0.5"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
  </link>
  <joint name="tool_mount" type="fixed">
    <parent link="l3"/><child link="tool"/><origin xyz="0.1 0 0" rpy="0 0 0"/>
  </joint>
  <link name="tool">
    <inertial><mass value="0.2"/>
      <inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.0001" iyz="0" izz="0.0001"/></inertial>
  </link>
</robot>
"#;

/// The shipped 6-axis arm.
fn industrial6() -> String {
    let file = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("robots/industrial6.urdf");
    std::fs::read_to_string(file).expect("robots/industrial6.urdf")
}

/// Which robot a case plans on.
#[derive(Debug, Clone, Copy)]
enum Which {
    Arm2,
    Arm3,
    Industrial6,
}

impl Which {
    fn dof(self) -> usize {
        match self {
            Which::Arm2 => 2,
            Which::Arm3 => 3,
            Which::Industrial6 => 6,
        }
    }

    fn load(self) -> Robot {
        let xml = match self {
            Which::Arm2 => ARM2.to_owned(),
            Which::Arm3 => ARM3.to_owned(),
            Which::Industrial6 => industrial6(),
        };
        let robot = parse_urdf(xml.as_bytes(), None, None);
        assert!(!robot.0.is_null(), "{self:?} must load: {}", last_error());
        robot
    }
}

fn which() -> impl Strategy<Value = Which> {
    prop_oneof![
        5 => Just(Which::Arm2),
        4 => Just(Which::Arm3),
        1 => Just(Which::Industrial6),
    ]
}

/// Parses URDF bytes through the C ABI, checking the contract; the handle is NULL on
/// failure.
fn parse_urdf(xml: &[u8], base: Option<&CStr>, tip: Option<&CStr>) -> Robot {
    let mut out = garbage();
    let name = |s: Option<&CStr>| s.map_or(ptr::null(), CStr::as_ptr);
    let status = ffi("tpj_robot_parse_urdf", || {
        // SAFETY: `xml` has `len` readable bytes; names are NULL or NUL-terminated.
        unsafe {
            tpj_robot_parse_urdf(
                xml.as_ptr().cast(),
                xml.len(),
                name(base),
                name(tip),
                &mut out,
            )
        }
    });
    check_handle("tpj_robot_parse_urdf", status, out);
    Robot(out)
}

/// The URDF limits of a loaded robot: (velocity, effort), `dof` values each.
fn urdf_limits(robot: &Robot, dof: usize) -> (Vec<f64>, Vec<f64>) {
    let (mut lo, mut hi, mut vel, mut eff, mut fr) = (
        vec![0.0; dof],
        vec![0.0; dof],
        vec![0.0; dof],
        vec![0.0; dof],
        vec![0.0; dof],
    );
    let status = ffi("tpj_robot_limits", || {
        // SAFETY: every array has `dof` writable doubles.
        unsafe {
            tpj_robot_limits(
                robot.0,
                lo.as_mut_ptr(),
                hi.as_mut_ptr(),
                vel.as_mut_ptr(),
                eff.as_mut_ptr(),
                fr.as_mut_ptr(),
            )
        }
    });
    assert_eq!(status, TpjStatus::TPJ_OK);
    for j in 0..dof {
        assert!(
            !lo[j].is_nan() && !hi[j].is_nan() && lo[j] <= hi[j],
            "joint {j} range"
        );
        assert!(
            vel[j] > 0.0 && eff[j] > 0.0,
            "joint {j}: {} {}",
            vel[j],
            eff[j]
        );
        assert!(
            fr[j].is_finite() && fr[j] >= 0.0,
            "joint {j} friction {}",
            fr[j]
        );
    }
    (vel, eff)
}

// ---------------------------------------------------------------------------------------
// Numbers
// ---------------------------------------------------------------------------------------

/// The special values every hostile number is drawn from now and then.
const SPECIALS: [f64; 16] = [
    f64::NAN,
    f64::INFINITY,
    f64::NEG_INFINITY,
    1e300,
    -1e300,
    f64::MAX,
    1e155,
    1e-300,
    -1e-300,
    5e-324,
    f64::MIN_POSITIVE,
    0.0,
    -0.0,
    1e-13,
    1e10,
    -1e10,
];

fn special() -> impl Strategy<Value = f64> {
    proptest::sample::select(SPECIALS.to_vec())
}

/// Mostly a joint angle in [-3, 3], sometimes a special value.
fn hostile() -> impl Strategy<Value = f64> {
    prop_oneof![6 => -3.0..3.0f64, 1 => special()]
}

/// A limit array of `dof` values: mostly plausible magnitudes in [lo, hi] (negated for a
/// lower limit), sometimes with special values mixed in.
fn limit_array(dof: usize, lo: f64, hi: f64, negative: bool) -> BoxedStrategy<Vec<f64>> {
    let sign = if negative { -1.0 } else { 1.0 };
    prop_oneof![
        4 => vec(lo..hi, dof).prop_map(move |v| v.iter().map(|x| sign * x).collect()),
        1 => vec(prop_oneof![3 => (lo..hi).prop_map(move |x| sign * x), 1 => special()], dof),
    ]
    .boxed()
}

fn optional_limit(dof: usize, lo: f64, hi: f64, negative: bool) -> BoxedStrategy<Option<Vec<f64>>> {
    prop_oneof![
        2 => Just(None),
        3 => limit_array(dof, lo, hi, negative).prop_map(Some),
    ]
    .boxed()
}

// ---------------------------------------------------------------------------------------
// Paths
// ---------------------------------------------------------------------------------------

/// A waypoint matrix as a C caller passes it: `n` rows of `dof` values (both possibly 0 or
/// out of range), or NULL.
#[derive(Debug, Clone)]
struct Waypoints {
    n: usize,
    dof: usize,
    values: Vec<f64>,
    null: bool,
}

/// Edits that make rows repeat their predecessor (exactly, or within 1e-13), scale them to
/// 1e300, or make them all the same.
#[derive(Debug, Clone, Copy)]
enum RowEdit {
    Repeat(usize),
    AlmostRepeat(usize),
    Huge(usize),
}

fn row_edit() -> impl Strategy<Value = RowEdit> {
    prop_oneof![
        (1..8usize).prop_map(RowEdit::Repeat),
        (1..8usize).prop_map(RowEdit::AlmostRepeat),
        (0..8usize).prop_map(RowEdit::Huge),
    ]
}

/// Waypoints for a robot of `dof` joints: mostly that many columns with plausible angles
/// and 2-6 rows; sometimes 0 or 1 rows, 0 or more than `TPJ_MAX_DOF` columns, special
/// values, repeated rows, or a NULL pointer.
fn waypoints(dof: usize) -> impl Strategy<Value = Waypoints> {
    let dofs = prop_oneof![
        12 => Just(dof),
        1 => Just(0usize),
        1 => Just(1usize),
        1 => TPJ_MAX_DOF + 1..TPJ_MAX_DOF + 4,
    ];
    let rows = prop_oneof![1 => 0..2usize, 8 => 2..7usize];
    (rows, dofs).prop_flat_map(|(n, dof)| {
        let element = prop_oneof![12 => -2.0..2.0f64, 1 => hostile()];
        (
            vec(element, n * dof),
            vec(row_edit(), 0..2),
            proptest::bool::weighted(0.03),
        )
            .prop_map(move |(mut values, edits, null)| {
                for edit in edits {
                    match edit {
                        RowEdit::Repeat(i) | RowEdit::AlmostRepeat(i) if i < n => {
                            for j in 0..dof {
                                let prev = values[(i - 1) * dof + j];
                                values[i * dof + j] = match edit {
                                    RowEdit::Repeat(_) => prev,
                                    _ => prev + 1e-13,
                                };
                            }
                        }
                        RowEdit::Huge(i) if i < n => {
                            for j in 0..dof {
                                values[i * dof + j] *= 1e300;
                            }
                        }
                        _ => {}
                    }
                }
                Waypoints {
                    n,
                    dof,
                    values,
                    null,
                }
            })
    })
}

/// Builds the path of `w` through `tpj_path_from_waypoints`, checking the contract.
fn path_from_waypoints(w: &Waypoints) -> PathHandle {
    let mut out = garbage();
    let data = if w.null {
        ptr::null()
    } else {
        w.values.as_ptr()
    };
    let status = ffi("tpj_path_from_waypoints", || {
        // SAFETY: `data` is NULL or has n * dof readable doubles.
        unsafe { tpj_path_from_waypoints(data, w.n, w.dof, &mut out) }
    });
    check_handle("tpj_path_from_waypoints", status, out);
    if succeeded(status) {
        assert!(
            w.n >= 2 && (1..=TPJ_MAX_DOF).contains(&w.dof),
            "a path of {} waypoints of {} joints was accepted",
            w.n,
            w.dof
        );
        assert!(
            w.values.iter().all(|v| v.is_finite()),
            "non-finite waypoints accepted: {:?}",
            w.values
        );
    }
    PathHandle(out)
}

/// A piecewise polynomial as a C caller passes it to `tpj_path_from_ppoly`.
#[derive(Debug, Clone)]
struct Ppoly {
    breaks: Vec<f64>,
    coeffs: Vec<f64>,
    degree: usize,
    dof: usize,
}

impl Ppoly {
    /// Doubles `tpj_path_from_ppoly` reads from `coeffs` for these sizes, if it reads any.
    fn coeffs_needed(&self) -> usize {
        (self.degree + 1) * self.breaks.len().saturating_sub(1) * self.dof
    }
}

/// A ppoly for `dof` joints: mostly a C^2 one (the Taylor coefficients of one global
/// polynomial at every break, so every break is continuous), sometimes perturbed, with
/// unsorted, repeated or special breaks, a degree above 7, or a wrong `dof`.
fn ppoly(dof: usize) -> impl Strategy<Value = Ppoly> {
    ppoly_with(
        dof,
        prop_oneof![1 => -1e-3..1e-3f64, 1 => special()].boxed(),
    )
}

/// [`ppoly`] with the perturbations of single coefficients drawn from `noise`.
fn ppoly_with(dof: usize, noise: BoxedStrategy<f64>) -> impl Strategy<Value = Ppoly> {
    let dofs = prop_oneof![10 => Just(dof), 1 => Just(0usize), 1 => Just(TPJ_MAX_DOF + 1)];
    let degrees = prop_oneof![10 => 0..=7usize, 1 => 8..12usize];
    (1..6usize, degrees, dofs).prop_flat_map(move |(n_breaks, degree, dof)| {
        let gaps = vec(prop_oneof![8 => 0.05..1.0f64, 1 => special()], n_breaks);
        let global = vec(-2.0..2.0f64, (degree + 1) * dof);
        let noise = vec((0..64usize, noise.clone()), 0..2);
        (gaps, global, noise).prop_map(move |(gaps, global, noise)| {
            let mut breaks = Vec::with_capacity(n_breaks);
            let mut s = gaps[0].abs() - 0.5;
            for g in &gaps {
                breaks.push(s);
                s += g;
            }
            let segments = n_breaks.saturating_sub(1);
            let mut coeffs = vec![0.0; (degree + 1) * segments * dof];
            for k in 0..segments {
                let x = breaks[k] - breaks[0];
                for j in 0..dof {
                    // Taylor coefficients at x of sum_p global[p] (s - s_0)^p.
                    for p in 0..=degree {
                        let mut c = 0.0;
                        for q in p..=degree {
                            c += global[q * dof + j]
                                * binomial(q, p)
                                * if q > p { x.powi((q - p) as i32) } else { 1.0 };
                        }
                        let m = degree - p;
                        coeffs[(m * segments + k) * dof + j] = c;
                    }
                }
            }
            for (i, v) in noise {
                if let Some(c) = coeffs.get_mut(i) {
                    *c += v;
                }
            }
            Ppoly {
                breaks,
                coeffs,
                degree,
                dof,
            }
        })
    })
}

fn binomial(n: usize, k: usize) -> f64 {
    (0..k).fold(1.0, |acc, i| acc * (n - i) as f64 / (i + 1) as f64)
}

/// Builds the path of `p` through `tpj_path_from_ppoly`, checking the contract.
fn path_from_ppoly(p: &Ppoly) -> PathHandle {
    let mut out = garbage();
    // The C caller's buffer holds what the sizes it passes say (at least one double).
    let mut coeffs = p.coeffs.clone();
    coeffs.resize(p.coeffs_needed().max(1), 0.0);
    let status = ffi("tpj_path_from_ppoly", || {
        // SAFETY: `breaks` has n_breaks doubles, `coeffs` as many as the sizes require.
        unsafe {
            tpj_path_from_ppoly(
                p.breaks.as_ptr(),
                p.breaks.len(),
                coeffs.as_ptr(),
                p.degree,
                p.dof,
                &mut out,
            )
        }
    });
    check_handle("tpj_path_from_ppoly", status, out);
    if succeeded(status) {
        assert!(p.breaks.windows(2).all(|w| w[0] < w[1]), "{:?}", p.breaks);
        assert!(p.breaks.iter().chain(&coeffs).all(|v| v.is_finite()));
        assert!(p.degree <= 7 && (1..=TPJ_MAX_DOF).contains(&p.dof));
    }
    PathHandle(out)
}

/// Checks a live path: its dof, a finite non-empty domain, and finite values at hostile
/// parameters (a NaN s is an error, s outside the domain is clamped).
fn check_path(path: &PathHandle, dof: usize, probes: &[f64]) {
    let mut n = 0usize;
    let status = ffi("tpj_path_dof", || {
        // SAFETY: live handle, writable out.
        unsafe { tpj_path_dof(path.0, &mut n) }
    });
    assert_eq!((status, n), (TpjStatus::TPJ_OK, dof));
    let (mut s0, mut s1) = (f64::NAN, f64::NAN);
    let status = ffi("tpj_path_domain", || {
        // SAFETY: live handle, writable outs.
        unsafe { tpj_path_domain(path.0, &mut s0, &mut s1) }
    });
    assert_eq!(status, TpjStatus::TPJ_OK);
    assert!(
        s0.is_finite() && s1.is_finite() && s0 < s1,
        "path domain [{s0}, {s1}]"
    );
    let mut out = [[0.0; TPJ_MAX_DOF]; 4];
    for &r in probes.iter().chain(&[0.0, 0.5, 1.0]) {
        let s = if r.is_finite() && (0.0..=1.0).contains(&r) {
            s0 + r * (s1 - s0)
        } else {
            r
        };
        let [q, dq, ddq, dddq] = &mut out;
        let status = ffi("tpj_path_eval", || {
            // SAFETY: live handle; each array has at least dof writable doubles.
            unsafe {
                tpj_path_eval(
                    path.0,
                    s,
                    q.as_mut_ptr(),
                    dq.as_mut_ptr(),
                    ddq.as_mut_ptr(),
                    dddq.as_mut_ptr(),
                )
            }
        });
        if s.is_nan() {
            assert_eq!(status, TpjStatus::TPJ_ERR_INVALID_ARGUMENT);
            continue;
        }
        let expected = if s < s0 || s > s1 {
            TpjStatus::TPJ_CLAMPED
        } else {
            TpjStatus::TPJ_OK
        };
        assert_eq!(status, expected, "tpj_path_eval at s = {s}");
        for (order, values) in out.iter().enumerate() {
            assert!(
                values[..dof].iter().all(|v| v.is_finite()),
                "derivative {order} of the path at s = {s} is not finite: {:?}",
                &values[..dof]
            );
        }
    }
}

// ---------------------------------------------------------------------------------------
// Plan options
// ---------------------------------------------------------------------------------------

/// The options a C caller passes to `tpj_plan` (arrays owned here, pointed to at call
/// time), or NULL.
#[derive(Debug, Clone)]
struct Options {
    null: bool,
    struct_size: Option<u32>,
    method: i32,
    grid_points: u32,
    tau_min: Option<Vec<f64>>,
    tau_max: Option<Vec<f64>>,
    qd_max: Option<Vec<f64>>,
    qdd_max: Option<Vec<f64>>,
    jerk_max: Option<Vec<f64>>,
    sdot_start: f64,
    sdot_end: f64,
    servo_period: f64,
    integration_step: f64,
    /// `check_position_limits` (on but in the regressions about other checks, whose paths
    /// leave their robots' range).
    check_position_limits: bool,
}

impl Options {
    /// The C struct, from `tpj_plan_options_init` and the fields of `self`.
    fn to_c(&self) -> TpjPlanOptions {
        // SAFETY: all-zero bytes are a valid TpjPlanOptions (numbers and NULL pointers).
        let mut c = unsafe { std::mem::zeroed::<TpjPlanOptions>() };
        let status = ffi("tpj_plan_options_init", || {
            // SAFETY: writable struct.
            unsafe { tpj_plan_options_init(&mut c, std::mem::size_of::<TpjPlanOptions>()) }
        });
        assert_eq!(status, TpjStatus::TPJ_OK);
        assert_eq!(
            c.struct_size as usize,
            std::mem::size_of::<TpjPlanOptions>()
        );
        let array = |v: &Option<Vec<f64>>| v.as_ref().map_or(ptr::null(), |v| v.as_ptr());
        if let Some(size) = self.struct_size {
            c.struct_size = size;
        }
        c.method = self.method;
        c.grid_points = self.grid_points;
        c.tau_min = array(&self.tau_min);
        c.tau_max = array(&self.tau_max);
        c.qd_max = array(&self.qd_max);
        c.qdd_max = array(&self.qdd_max);
        c.jerk_max = array(&self.jerk_max);
        c.sdot_start = self.sdot_start;
        c.sdot_end = self.sdot_end;
        c.servo_period = self.servo_period;
        c.integration_step = self.integration_step;
        c.check_position_limits = i32::from(self.check_position_limits);
        c
    }

    /// NULL options: the defaults.
    fn defaults() -> Options {
        Options {
            null: true,
            struct_size: None,
            method: TPJ_METHOD_TORQUE,
            grid_points: 0,
            tau_min: None,
            tau_max: None,
            qd_max: None,
            qdd_max: None,
            jerk_max: None,
            sdot_start: 0.0,
            sdot_end: 0.0,
            servo_period: 0.0,
            integration_step: 0.0,
            check_position_limits: true,
        }
    }

    /// Keeps every valid (finite, positive) magnitude of a jerk plan within a range that
    /// plans in about a second: a jerk plan costs time in proportion to T /
    /// integration_step, and a tiny valid limit (a jerk limit of 1e-10 takes two minutes
    /// to be found infeasible) would make a property take hours. Invalid values pass
    /// unchanged, to be rejected.
    fn keep_jerk_plans_cheap(&mut self) {
        let plausible = |v: f64, lo: f64, hi: f64| {
            if v.is_finite() && v != 0.0 {
                v.signum() * v.abs().clamp(lo, hi)
            } else {
                v
            }
        };
        let ranges = [(5.0, 1e4), (5.0, 1e4), (0.3, 1e3), (3.0, 1e5), (50.0, 1e7)];
        let arrays = [
            &mut self.tau_min,
            &mut self.tau_max,
            &mut self.qd_max,
            &mut self.qdd_max,
            &mut self.jerk_max,
        ];
        for (array, (lo, hi)) in arrays.into_iter().zip(ranges) {
            for v in array.iter_mut().flatten() {
                *v = plausible(*v, lo, hi);
            }
        }
        let positive = |v: f64, lo: f64, hi: f64| if v > 0.0 { plausible(v, lo, hi) } else { v };
        self.servo_period = positive(self.servo_period, 5e-4, 1.0);
        self.integration_step = positive(self.integration_step, 1e-4, 1.0);
        self.sdot_start = positive(self.sdot_start, 1e-3, 10.0);
        self.sdot_end = positive(self.sdot_end, 1e-3, 10.0);
    }

    fn is_jerk(&self) -> bool {
        !self.null && matches!(self.method, TPJ_METHOD_JERK | TPJ_METHOD_JERK_CONVEX)
    }
}

/// A struct size other than the real one: smaller, larger, 0 or huge.
/// A `struct_size` the library must refuse: below its struct and no released size. (A
/// larger size would claim memory this struct does not have: the C suite's struct_sizes
/// test gives real larger structs.)
fn wrong_size() -> impl Strategy<Value = u32> {
    let real = std::mem::size_of::<TpjPlanOptions>() as u32;
    let first = std::mem::offset_of!(TpjPlanOptions, q_min) as u32;
    prop_oneof![
        Just(0u32),
        1..first,
        first + 1..real,
        Just(first - 8),
        Just(real - 8),
    ]
}

/// A path velocity at an end: mostly 0 (rest), sometimes moving, sometimes hostile.
fn sdot() -> impl Strategy<Value = f64> {
    prop_oneof![8 => Just(0.0), 2 => 0.0..1.5f64, 1 => -1.0..0.0f64, 1 => special()]
}

/// Plan options for a robot of `dof` joints, the methods drawn with the weights
/// `torque : jerk : convex : unknown`. Three in five are valid throughout (so that many
/// plans succeed and get their limits checked); the others mix in what must be rejected:
/// NaN, inf, 0 and negative values, wrong struct sizes, out-of-range periods and grids,
/// NULL options. Jerk plans get at most `jerk_grid` grid points and limits that keep the
/// duration within seconds, so that a property stays cheap.
fn options(dof: usize, weights: [u32; 4], jerk_grid: u32) -> impl Strategy<Value = Options> {
    prop_oneof![
        3 => options_of(dof, weights, jerk_grid, false),
        2 => options_of(dof, weights, jerk_grid, true),
    ]
}

/// One of `arms`, drawn with their weights; arms of weight 0 are left out.
fn weighted<T: std::fmt::Debug + 'static>(arms: Vec<(u32, BoxedStrategy<T>)>) -> BoxedStrategy<T> {
    let arms: Vec<_> = arms.into_iter().filter(|(w, _)| *w > 0).collect();
    proptest::strategy::Union::new_weighted(arms).boxed()
}

/// [`options`], all valid or (`hostile`) with invalid values mixed in.
#[expect(
    clippy::too_many_lines,
    reason = "one test of every argument of one C function"
)]
fn options_of(
    dof: usize,
    weights: [u32; 4],
    jerk_grid: u32,
    hostile: bool,
) -> BoxedStrategy<Options> {
    let h = u32::from(hostile);
    let method = weighted(vec![
        (weights[0], Just(TPJ_METHOD_TORQUE).boxed()),
        (weights[1], Just(TPJ_METHOD_JERK).boxed()),
        (weights[2], Just(TPJ_METHOD_JERK_CONVEX).boxed()),
        (
            weights[3] * h,
            prop_oneof![Just(-1i32), Just(3i32), any::<i32>()].boxed(),
        ),
    ]);
    let grid = weighted(vec![
        (h, (0..4u32).boxed()),
        (10, (4..=jerk_grid).boxed()),
        (h, Just(u32::MAX).boxed()),
        (h, (5_000_001..=u32::MAX).boxed()),
    ]);
    let torque_grid = weighted(vec![
        (8, (3..=400u32).boxed()),
        (h, (0..3u32).boxed()),
        (h, (5_000_001..=u32::MAX).boxed()),
    ]);
    let bad_periods = [f64::NAN, f64::INFINITY, 0.0, -1e-3, 1.5, 1e-7];
    let servo = weighted(vec![
        (8, Just(1e-3).boxed()),
        (2, (5e-4..2e-3f64).boxed()),
        (1, Just(1.0).boxed()),
        (h, proptest::sample::select(bad_periods.to_vec()).boxed()),
    ]);
    let bad_fractions = [f64::NAN, f64::INFINITY, 0.0, -1.0, 2.0, 1e-9];
    let step_fraction = weighted(vec![
        (8, Just(0.25).boxed()),
        (2, (0.25..1.0f64).boxed()),
        (h, proptest::sample::select(bad_fractions.to_vec()).boxed()),
    ]);
    let limit = |lo: f64, hi: f64, negative: bool| {
        if hostile {
            optional_limit(dof, lo, hi, negative)
        } else {
            let sign = if negative { -1.0 } else { 1.0 };
            proptest::option::of(
                vec(lo..hi, dof).prop_map(move |v| v.iter().map(|x| sign * x).collect()),
            )
            .boxed()
        }
    };
    let limits = (
        limit(5.0, 80.0, true),
        limit(5.0, 80.0, false),
        limit(0.5, 4.0, false),
        limit(5.0, 60.0, false),
        weighted(vec![
            (h, Just(None).boxed()),
            (
                6,
                if hostile {
                    limit_array(dof, 50.0, 2000.0, false)
                } else {
                    vec(50.0..2000.0f64, dof).boxed()
                }
                .prop_map(Some)
                .boxed(),
            ),
        ]),
    );
    let sdot = move || {
        if hostile {
            sdot().boxed()
        } else {
            prop_oneof![8 => Just(0.0), 2 => 0.0..1.5f64].boxed()
        }
    };
    (
        (
            proptest::bool::weighted(if hostile { 0.1 } else { 0.0 }),
            weighted(vec![
                (15, Just(None).boxed()),
                (h, wrong_size().prop_map(Some).boxed()),
            ]),
            method,
            grid,
            torque_grid,
        ),
        limits,
        (sdot(), sdot(), servo, step_fraction),
    )
        .prop_map(
            |(
                (null, struct_size, method, grid, torque_grid),
                (tau_min, tau_max, qd_max, qdd_max, jerk_max),
                (sdot_start, sdot_end, servo_period, fraction),
            )| {
                let grid_points = if method == TPJ_METHOD_TORQUE {
                    torque_grid
                } else {
                    grid
                };
                let mut o = Options {
                    null,
                    struct_size,
                    method,
                    grid_points,
                    tau_min,
                    tau_max,
                    qd_max,
                    qdd_max,
                    jerk_max,
                    sdot_start,
                    sdot_end,
                    servo_period,
                    integration_step: servo_period * fraction,
                    check_position_limits: true,
                };
                if o.is_jerk() {
                    o.keep_jerk_plans_cheap();
                }
                o
            },
        )
        .boxed()
}

// ---------------------------------------------------------------------------------------
// Planning and the limits of a returned trajectory
// ---------------------------------------------------------------------------------------

/// The limits a trajectory was planned under, per joint: the given arrays, else the URDF.
#[derive(Debug, Clone)]
struct Limits {
    tau_min: Vec<f64>,
    tau_max: Vec<f64>,
    qd_max: Vec<f64>,
    qdd_max: Vec<f64>,
    jerk_max: Option<Vec<f64>>,
}

impl Limits {
    fn of(robot: &Robot, dof: usize, o: &Options) -> Limits {
        let (velocity, effort) = urdf_limits(robot, dof);
        let given = |v: &Option<Vec<f64>>| if o.null { None } else { v.clone() };
        let tau_max = given(&o.tau_max).unwrap_or(effort);
        let tau_min = given(&o.tau_min).unwrap_or_else(|| tau_max.iter().map(|t| -t).collect());
        Limits {
            tau_min,
            tau_max,
            qd_max: given(&o.qd_max).unwrap_or(velocity),
            qdd_max: given(&o.qdd_max).unwrap_or(vec![f64::INFINITY; dof]),
            jerk_max: if o.is_jerk() {
                given(&o.jerk_max)
            } else {
                None
            },
        }
    }
}

/// Plans through `tpj_plan`, checking the contract; the handle is NULL on failure.
fn plan(robot: &Robot, path: &PathHandle, o: &Options) -> (TpjStatus, Traj) {
    let c = o.to_c();
    let options: *const TpjPlanOptions = if o.null { ptr::null() } else { &c };
    let mut out = garbage();
    let status = ffi("tpj_plan", || {
        // SAFETY: live handles; the option arrays live in `o` and have dof doubles.
        unsafe { tpj_plan(robot.0, path.0, options, &mut out) }
    });
    check_handle("tpj_plan", status, out);
    (status, Traj(out))
}

/// What a successful plan must have been given: everything `tpj_plan` documents as
/// required, checked here independently of the library.
fn assert_plan_was_valid(o: &Options, l: &Limits, path_dof: usize, robot_dof: usize) {
    assert_eq!(path_dof, robot_dof, "a path of another dof was planned on");
    if o.null {
        return;
    }
    let real = std::mem::size_of::<TpjPlanOptions>() as u32;
    assert_eq!(
        o.struct_size.unwrap_or(real),
        real,
        "a wrong struct_size was accepted"
    );
    assert!(
        (0..=2).contains(&o.method),
        "unknown method {} accepted",
        o.method
    );
    assert!(o.grid_points >= 2 && o.grid_points <= 5_000_000);
    for (name, v) in [("sdot_start", o.sdot_start), ("sdot_end", o.sdot_end)] {
        assert!(v.is_finite() && v >= 0.0, "{name} = {v} accepted");
    }
    assert!(
        o.servo_period.is_finite() && (1e-6..=1.0).contains(&o.servo_period),
        "servo_period = {} accepted",
        o.servo_period
    );
    assert!(
        o.integration_step == 0.0
            || (o.integration_step.is_finite()
                && o.integration_step >= 1e-6
                && o.integration_step <= o.servo_period),
        "integration_step = {} accepted",
        o.integration_step
    );
    let finite = |name: &str, v: &Option<Vec<f64>>| {
        if let Some(v) = v {
            assert!(v.iter().all(|x| x.is_finite()), "{name} = {v:?} accepted");
        }
    };
    finite("tau_min", &o.tau_min);
    finite("tau_max", &o.tau_max);
    finite("qd_max", &o.qd_max);
    finite("qdd_max", &o.qdd_max);
    assert!(
        l.tau_max.iter().all(|&t| t > 0.0),
        "tau_max {:?}",
        l.tau_max
    );
    assert!(
        l.tau_min.iter().all(|&t| t < 0.0),
        "tau_min {:?}",
        l.tau_min
    );
    assert!(l.qd_max.iter().all(|&t| t > 0.0), "qd_max {:?}", l.qd_max);
    assert!(
        l.qdd_max.iter().all(|&t| t > 0.0),
        "qdd_max {:?}",
        l.qdd_max
    );
    if o.is_jerk() {
        let jerk = o.jerk_max.as_ref().expect("a jerk plan without jerk_max");
        assert!(jerk.iter().all(|j| j.is_finite() && *j > 0.0), "{jerk:?}");
    }
}

/// How far one quantity of one joint went beyond each side of its limit [lo, hi] over the
/// samples (absolute), and its largest |value|.
#[derive(Debug, Clone, Copy, Default)]
struct Peak {
    above: f64,
    below: f64,
    largest: f64,
}

impl Peak {
    fn add(&mut self, v: f64, lo: f64, hi: f64) {
        self.above = self.above.max(v - hi);
        self.below = self.below.max(lo - v);
        self.largest = self.largest.max(v.abs());
    }

    /// The excess over each side relative to the larger of that bound and the largest
    /// |value| (a limit of 1e-308 next to a motion of tens is judged on the scale of the
    /// motion), less an absolute 1e-300 for values that are zero up to denormal rounding.
    fn relative(&self, lo: f64, hi: f64) -> f64 {
        let side = |over: f64, bound: f64| (over - 1e-300).max(0.0) / bound.abs().max(self.largest);
        side(self.above, hi).max(side(self.below, lo))
    }
}

/// The worst relative excess over each limit (torque, velocity, acceleration, jerk) seen
/// when a trajectory is sampled at 1 kHz.
#[derive(Debug, Clone, Copy, Default)]
struct Excess {
    torque: f64,
    velocity: f64,
    acceleration: f64,
    jerk: f64,
}

/// Samples a returned trajectory every `DT` (and at T) and checks that its duration is
/// finite and positive, every sampled value finite, sampling inside [0, T] returns
/// `TPJ_OK`, and returns the worst excess over each limit.
fn sample_limits(traj: &Traj, dof: usize, l: &Limits, period: f64) -> Excess {
    let mut n = 0usize;
    // SAFETY: live handle, writable out.
    let status = ffi("tpj_trajectory_dof", || unsafe {
        tpj_trajectory_dof(traj.0, &mut n)
    });
    assert_eq!((status, n), (TpjStatus::TPJ_OK, dof));
    let mut duration = f64::NAN;
    // SAFETY: live handle, writable out.
    let status = ffi("tpj_trajectory_duration", || unsafe {
        tpj_trajectory_duration(traj.0, &mut duration)
    });
    assert_eq!(status, TpjStatus::TPJ_OK);
    assert!(
        duration.is_finite() && duration > 0.0,
        "a trajectory of duration {duration} was returned"
    );
    let full = (duration / period).floor();
    let (count, step) = if full < MAX_SAMPLES as f64 {
        (full as usize + 1, period)
    } else {
        (MAX_SAMPLES, duration / (MAX_SAMPLES - 1) as f64)
    };
    let mut peaks = [[Peak::default(); 4]; TPJ_MAX_DOF];
    let mut state = [[0.0; TPJ_MAX_DOF]; 5];
    for k in 0..=count {
        let t = if k == count {
            duration
        } else {
            (k as f64 * step).min(duration)
        };
        let [q, qd, qdd, qddd, tau] = &mut state;
        // SAFETY: live handle; each array has at least dof writable doubles.
        let sampled = unsafe {
            tpj_trajectory_sample(
                traj.0,
                t,
                q.as_mut_ptr(),
                qd.as_mut_ptr(),
                qdd.as_mut_ptr(),
                qddd.as_mut_ptr(),
            )
        };
        // SAFETY: as above.
        let torqued = unsafe { tpj_trajectory_torque(traj.0, t, tau.as_mut_ptr()) };
        assert_eq!(
            (sampled, torqued),
            (TpjStatus::TPJ_OK, TpjStatus::TPJ_OK),
            "sampling at t = {t} in [0, {duration}]: {}",
            last_error()
        );
        for (what, values) in ["q", "qd", "qdd", "qddd", "tau"].iter().zip(&state) {
            assert!(
                values[..dof].iter().all(|v| v.is_finite()),
                "{what}(t = {t}) is not finite: {:?}",
                &values[..dof]
            );
        }
        for (j, p) in peaks.iter_mut().enumerate().take(dof) {
            p[0].add(state[4][j], l.tau_min[j], l.tau_max[j]);
            p[1].add(state[1][j], -l.qd_max[j], l.qd_max[j]);
            p[2].add(state[2][j], -l.qdd_max[j], l.qdd_max[j]);
            let jerk = l.jerk_max.as_ref().map_or(f64::INFINITY, |v| v[j]);
            p[3].add(state[3][j], -jerk, jerk);
        }
    }
    let mut worst = Excess::default();
    for (j, p) in peaks.iter().enumerate().take(dof) {
        let jerk = l.jerk_max.as_ref().map_or(f64::INFINITY, |v| v[j]);
        worst.torque = worst.torque.max(p[0].relative(l.tau_min[j], l.tau_max[j]));
        worst.velocity = worst.velocity.max(p[1].relative(-l.qd_max[j], l.qd_max[j]));
        worst.acceleration = worst
            .acceleration
            .max(p[2].relative(-l.qdd_max[j], l.qdd_max[j]));
        worst.jerk = worst.jerk.max(p[3].relative(-jerk, jerk));
    }
    worst
}

/// Tolerance of the torque method on a grid of `grid_points` along a path of `pieces`
/// polynomial pieces, relative. Its profile meets every limit at the grid points; in
/// between, the limits hold up to a remainder that shrinks with the grid step (README,
/// "Limits between grid points"). The random paths drawn here start, stop and reverse
/// joints within a piece, often on grids of a few points per piece, where the remainder
/// reaches tens of percent; and up to 0.8% was seen at N = 59-225 where a velocity bound
/// qd_max^2 / q'^2 changes by orders of magnitude within one grid segment. So the torque
/// method is held to 20 (K / (N - 1))^2 for K pieces and at least `TORQUE_METHOD_FLOOR`
/// (40 000 random cases over eight seeds stay within it): enough to catch a limit ignored
/// or applied to the wrong side, not the remainder itself. The jerk methods verify every
/// servo sample and are held to `TOL`.
fn torque_method_tolerance(grid_points: u32, pieces: usize) -> f64 {
    let per_piece = f64::from(grid_points.max(2) - 1) / pieces.max(1) as f64;
    TORQUE_METHOD_FLOOR.max(20.0 / (per_piece * per_piece))
}

/// Checks that a returned trajectory keeps its limits: the jerk methods at every sample of
/// their servo period, the torque method at every 1 ms.
fn assert_within_limits(traj: &Traj, dof: usize, pieces: usize, l: &Limits, o: &Options) {
    let period = if o.is_jerk() { o.servo_period } else { DT };
    let worst = sample_limits(traj, dof, l, period);
    let tol = if o.is_jerk() {
        TOL
    } else {
        torque_method_tolerance(if o.null { 500 } else { o.grid_points }, pieces)
    };
    for (what, e) in [
        ("torque", worst.torque),
        ("velocity", worst.velocity),
        ("acceleration", worst.acceleration),
        ("jerk", worst.jerk),
    ] {
        assert!(
            e <= tol,
            "the {what} limit is exceeded by {e:e} (relative) at a sample"
        );
    }
}

/// Hostile sample times: NaN, infinities, negative, beyond T, and inside [0, T].
fn check_hostile_times(traj: &Traj, dof: usize, times: &[f64]) {
    let mut duration = 0.0;
    // SAFETY: live handle, writable out.
    unsafe { tpj_trajectory_duration(traj.0, &mut duration) };
    let mut state = [[0.0; TPJ_MAX_DOF]; 5];
    for &r in times {
        // r in [0, 1] is a fraction of T; anything else is used as it is.
        let t = if (0.0..=1.0).contains(&r) {
            r * duration
        } else {
            r
        };
        let [q, qd, qdd, qddd, tau] = &mut state;
        let sampled = ffi("tpj_trajectory_sample", || {
            // SAFETY: live handle; arrays of at least dof doubles.
            unsafe {
                tpj_trajectory_sample(
                    traj.0,
                    t,
                    q.as_mut_ptr(),
                    qd.as_mut_ptr(),
                    qdd.as_mut_ptr(),
                    qddd.as_mut_ptr(),
                )
            }
        });
        let torqued = ffi("tpj_trajectory_torque", || {
            // SAFETY: live handle; at least dof doubles.
            unsafe { tpj_trajectory_torque(traj.0, t, tau.as_mut_ptr()) }
        });
        let expected = if t.is_nan() {
            TpjStatus::TPJ_ERR_INVALID_ARGUMENT
        } else if (0.0..=duration).contains(&t) {
            TpjStatus::TPJ_OK
        } else {
            TpjStatus::TPJ_CLAMPED
        };
        assert_eq!((sampled, torqued), (expected, expected), "at t = {t}");
        if succeeded(expected) {
            for values in &state {
                assert!(values[..dof].iter().all(|v| v.is_finite()), "at t = {t}");
            }
        }
    }
    // A NULL handle or output is an error, not a crash.
    let null = ffi("tpj_trajectory_torque", || {
        // SAFETY: NULL output is allowed and rejected.
        unsafe { tpj_trajectory_torque(traj.0, 0.0, ptr::null_mut()) }
    });
    assert_eq!(null, TpjStatus::TPJ_ERR_NULL_POINTER);
    let null = ffi("tpj_trajectory_sample", || {
        // SAFETY: NULL handle is allowed and rejected.
        unsafe {
            tpj_trajectory_sample(
                ptr::null(),
                0.0,
                ptr::null_mut(),
                ptr::null_mut(),
                ptr::null_mut(),
                ptr::null_mut(),
            )
        }
    });
    assert_eq!(null, TpjStatus::TPJ_ERR_NULL_POINTER);
}

/// One whole case: robot, waypoint path, options; plans and checks everything. Returns
/// the status of the plan.
fn plan_case(which: Which, w: &Waypoints, o: &Options) -> TpjStatus {
    let robot = which.load();
    let path = path_from_waypoints(w);
    if path.0.is_null() {
        return TpjStatus::TPJ_ERR_PATH;
    }
    check_path(&path, w.dof, &[]);
    plan_on(&robot, which.dof(), &path, (w.dof, w.n - 1), o)
}

/// Plans `path` (of `shape.0` joints and `shape.1` pieces) on `robot` and checks the
/// result.
fn plan_on(
    robot: &Robot,
    dof: usize,
    path: &PathHandle,
    (path_dof, pieces): (usize, usize),
    o: &Options,
) -> TpjStatus {
    // Arrays are only valid for the robot's dof; a path of another dof is still planned
    // on (and must be rejected) with these same options.
    let (status, traj) = plan(robot, path, o);
    if succeeded(status) {
        let limits = Limits::of(robot, dof, o);
        assert_plan_was_valid(o, &limits, path_dof, dof);
        assert_within_limits(&traj, dof, pieces, &limits, o);
    }
    status
}

// ---------------------------------------------------------------------------------------
// Trajectory statistics
// ---------------------------------------------------------------------------------------

/// `TpjStatsOptions` as a C caller fills them.
#[derive(Debug, Clone)]
struct StatsOptions {
    null: bool,
    struct_size: Option<u32>,
    stats_size: Option<u32>,
    dt: f64,
    tau_min: Option<Vec<f64>>,
    tau_max: Option<Vec<f64>>,
    qd_max: Option<Vec<f64>>,
    jerk_max: Option<Vec<f64>>,
}

fn stats_options(dof: usize) -> impl Strategy<Value = StatsOptions> {
    let dt = prop_oneof![
        6 => Just(1e-3),
        3 => 1e-3..1.0f64,
        1 => prop_oneof![
            Just(f64::NAN), Just(f64::INFINITY), Just(0.0), Just(-1e-3), Just(1.5), Just(1e-7),
            Just(1.0)
        ],
    ];
    let size = |real: usize| {
        prop_oneof![
            12 => Just(None),
            // Refused sizes only: a larger one would claim memory the struct does not have.
            1 => prop_oneof![Just(0u32), 1..real as u32].prop_map(Some),
        ]
    };
    (
        proptest::bool::weighted(0.1),
        size(std::mem::size_of::<TpjStatsOptions>()),
        size(std::mem::size_of::<TpjTrajectoryStats>()),
        dt,
        optional_limit(dof, 5.0, 80.0, true),
        optional_limit(dof, 5.0, 80.0, false),
        optional_limit(dof, 0.5, 4.0, false),
        optional_limit(dof, 50.0, 2000.0, false),
    )
        .prop_map(
            |(null, struct_size, stats_size, dt, tau_min, tau_max, qd_max, jerk_max)| {
                StatsOptions {
                    null,
                    struct_size,
                    stats_size,
                    dt,
                    tau_min,
                    tau_max,
                    qd_max,
                    jerk_max,
                }
            },
        )
}

/// Calls `tpj_trajectory_stats` with `s` and checks the contract: an error leaves
/// `*stats` as it was; a success reports the trajectory's dof and duration, finite peaks,
/// NaN padding beyond dof.
fn check_stats(traj: &Traj, dof: usize, s: &StatsOptions) {
    // SAFETY: zeroed then filled by the default function.
    let mut c = unsafe { std::mem::zeroed::<TpjStatsOptions>() };
    // SAFETY: writable struct.
    let status = ffi("tpj_stats_options_init", || unsafe {
        tpj_stats_options_init(&mut c, std::mem::size_of::<TpjStatsOptions>())
    });
    assert_eq!(status, TpjStatus::TPJ_OK);
    let array = |v: &Option<Vec<f64>>| v.as_ref().map_or(ptr::null(), |v| v.as_ptr());
    if let Some(size) = s.struct_size {
        c.struct_size = size;
    }
    c.dt = s.dt;
    c.tau_min = array(&s.tau_min);
    c.tau_max = array(&s.tau_max);
    c.qd_max = array(&s.qd_max);
    c.jerk_max = array(&s.jerk_max);
    let options: *const TpjStatsOptions = if s.null { ptr::null() } else { &c };
    // SAFETY: all-zero bytes are a valid TpjTrajectoryStats (plain numbers).
    let mut stats = unsafe { std::mem::zeroed::<TpjTrajectoryStats>() };
    let real = std::mem::size_of::<TpjTrajectoryStats>() as u32;
    stats.struct_size = s.stats_size.unwrap_or(real);
    stats.duration = -7.0;
    let status = ffi("tpj_trajectory_stats", || {
        // SAFETY: live handle; options NULL or filled; stats a whole writable struct.
        unsafe { tpj_trajectory_stats(traj.0, options, &mut stats) }
    });
    if !succeeded(status) {
        assert_eq!(stats.duration, -7.0, "a failing call wrote *stats");
        return;
    }
    assert_eq!(stats.struct_size, real);
    assert_eq!(stats.dof as usize, dof);
    assert!(stats.duration.is_finite() && stats.duration > 0.0);
    assert!(stats.samples >= 2);
    for (what, a) in [
        ("tau_abs", &stats.tau_abs),
        ("tau_fraction", &stats.tau_fraction),
        ("qd_fraction", &stats.qd_fraction),
        ("qdd_abs", &stats.qdd_abs),
        ("jerk_abs", &stats.jerk_abs),
        ("servo_jerk_abs", &stats.servo_jerk_abs),
        ("rms_torque_rate", &stats.rms_torque_rate),
        ("istr", &stats.istr),
    ] {
        assert!(
            a[..dof].iter().all(|v| !v.is_nan()),
            "{what}: {:?}",
            &a[..dof]
        );
        assert!(a[dof..].iter().all(|v| v.is_nan()), "{what} padding");
    }
}

// ---------------------------------------------------------------------------------------
// URDF text
// ---------------------------------------------------------------------------------------

/// A number as URDF text: plausible, or hostile (NaN, inf, out of f64 range, negative,
/// zero, garbage, empty).
fn urdf_number(lo: f64, hi: f64) -> impl Strategy<Value = String> {
    prop_oneof![
        5 => (lo..hi).prop_map(|v| format!("{v}")),
        1 => proptest::sample::select(vec![
            "NaN", "nan", "inf", "-inf", "1e300", "-1e300", "1e200", "1e155", "-1e155", "1e400",
            "-1e400", "0", "-0", "-1", "1e-320", "", "abc", "1 2", "0x10", "+5", "1e308",
            "179769313486231570000000000000",
        ])
        .prop_map(str::to_owned),
    ]
}

fn urdf_triple(lo: f64, hi: f64) -> impl Strategy<Value = String> {
    prop_oneof![
        10 => (urdf_number(lo, hi), urdf_number(lo, hi), urdf_number(lo, hi))
            .prop_map(|(a, b, c)| format!("{a} {b} {c}")),
        1 => proptest::sample::select(vec!["0 0 0", "", "1 2", "1 2 3 4", "nan nan nan"])
            .prop_map(str::to_owned),
    ]
}

/// One link and the joint to its parent, as URDF text.
#[derive(Debug, Clone)]
struct UrdfLink {
    joint_type: String,
    origin_xyz: String,
    origin_rpy: String,
    axis: String,
    limit: Option<[String; 4]>,
    friction: Option<String>,
    inertial: Option<(String, [String; 6], String)>,
}

fn urdf_link() -> impl Strategy<Value = UrdfLink> {
    let joint_type = proptest::sample::select(vec![
        "revolute",
        "revolute",
        "revolute",
        "continuous",
        "prismatic",
        "fixed",
        "floating",
        "planar",
        "spherical",
        "bogus",
    ])
    .prop_map(str::to_owned);
    let limit = proptest::option::weighted(
        0.85,
        (
            urdf_number(-3.0, 0.0),
            urdf_number(0.0, 3.0),
            urdf_number(1.0, 100.0),
            urdf_number(0.5, 5.0),
        )
            .prop_map(|(a, b, c, d)| [a, b, c, d]),
    );
    let inertia = (
        urdf_number(0.001, 0.1),
        urdf_number(-0.01, 0.01),
        urdf_number(-0.01, 0.01),
        urdf_number(0.001, 0.1),
        urdf_number(-0.01, 0.01),
        urdf_number(0.001, 0.1),
    )
        .prop_map(|(a, b, c, d, e, f)| [a, b, c, d, e, f]);
    let inertial = proptest::option::weighted(
        0.85,
        (urdf_number(0.1, 10.0), inertia, urdf_triple(-0.3, 0.3)),
    );
    (
        joint_type,
        urdf_triple(-0.5, 0.5),
        urdf_triple(-3.2, 3.2),
        prop_oneof![4 => urdf_triple(-1.0, 1.0), 1 => Just("0 0 0".to_owned())],
        limit,
        proptest::option::weighted(0.2, urdf_number(0.0, 2.0)),
        inertial,
    )
        .prop_map(
            |(joint_type, origin_xyz, origin_rpy, axis, limit, friction, inertial)| UrdfLink {
                joint_type,
                origin_xyz,
                origin_rpy,
                axis,
                limit,
                friction,
                inertial,
            },
        )
}

/// A serial chain of links as URDF text.
fn urdf_text(links: &[UrdfLink]) -> String {
    let mut xml =
        String::from("<?xml version=\"1.0\"?>\n<robot name=\"hostile\">\n<link name=\"l0\"/>\n");
    for (i, l) in links.iter().enumerate() {
        let i = i + 1;
        xml += &format!(
            "<joint name=\"j{i}\" type=\"{}\"><parent link=\"l{}\"/><child link=\"l{i}\"/>\
             <origin xyz=\"{}\" rpy=\"{}\"/><axis xyz=\"{}\"/>",
            l.joint_type,
            i - 1,
            l.origin_xyz,
            l.origin_rpy,
            l.axis
        );
        if let Some([lower, upper, effort, velocity]) = &l.limit {
            xml += &format!(
                "<limit lower=\"{lower}\" upper=\"{upper}\" effort=\"{effort}\" velocity=\"{velocity}\"/>"
            );
        }
        if let Some(f) = &l.friction {
            xml += &format!("<dynamics friction=\"{f}\"/>");
        }
        xml += "</joint>\n";
        xml += &format!("<link name=\"l{i}\">");
        if let Some((mass, i6, com)) = &l.inertial {
            xml += &format!(
                "<inertial><origin xyz=\"{com}\" rpy=\"0 0 0\"/><mass value=\"{mass}\"/>\
                 <inertia ixx=\"{}\" ixy=\"{}\" ixz=\"{}\" iyy=\"{}\" iyz=\"{}\" izz=\"{}\"/></inertial>",
                i6[0], i6[1], i6[2], i6[3], i6[4], i6[5]
            );
        }
        xml += "</link>\n";
    }
    xml += "</robot>\n";
    xml
}

/// A link name as a C string: a name of the chain, an unknown one, empty, or bytes that
/// are not UTF-8.
fn link_name() -> impl Strategy<Value = Option<CString>> {
    prop_oneof![
        6 => Just(None),
        2 => (0..5usize).prop_map(|i| Some(CString::new(format!("l{i}")).unwrap())),
        1 => Just(Some(CString::new("nowhere").unwrap())),
        1 => Just(Some(CString::new("").unwrap())),
        1 => Just(Some(CString::new(vec![0xff, 0xfe, b'l']).unwrap())),
    ]
}

/// A robot state for inverse dynamics: mostly plausible, sometimes hostile.
fn robot_state(dof: usize) -> impl Strategy<Value = [Vec<f64>; 3]> {
    (
        vec(hostile(), dof),
        vec(prop_oneof![6 => -5.0..5.0f64, 1 => special()], dof),
        vec(prop_oneof![6 => -50.0..50.0f64, 1 => special()], dof),
    )
        .prop_map(|(q, qd, qdd)| [q, qd, qdd])
}

/// A tip payload (mass, com, inertia): mostly plausible, sometimes hostile.
type Payload = (f64, [f64; 3], [f64; 6]);

fn payload() -> impl Strategy<Value = Payload> {
    let value = |lo: f64, hi: f64| prop_oneof![8 => lo..hi, 1 => hostile()];
    (
        prop_oneof![2 => Just(0.0), 6 => 0.0..20.0f64, 1 => hostile()],
        [value(-0.2, 0.2), value(-0.2, 0.2), value(-0.2, 0.2)],
        [
            value(0.0, 0.1),
            value(-0.01, 0.01),
            value(-0.01, 0.01),
            value(0.0, 0.1),
            value(-0.01, 0.01),
            value(0.0, 0.1),
        ],
    )
}

/// Every joint name of `robot` copies out whole: the length query, then a buffer of
/// exactly that length plus the NUL.
fn check_joint_names(robot: &Robot, dof: usize) {
    for i in 0..dof {
        let mut len = usize::MAX;
        // SAFETY: live handle; a NULL buffer of length 0 asks for the length only.
        let status = ffi("tpj_robot_joint_name", || unsafe {
            tpj_robot_joint_name(robot.0, i, ptr::null_mut(), 0, &mut len)
        });
        assert_eq!(status, TpjStatus::TPJ_OK);
        let mut buf = vec![1 as std::ffi::c_char; len + 1];
        // SAFETY: live handle; `len + 1` writable bytes.
        let status = ffi("tpj_robot_joint_name", || unsafe {
            tpj_robot_joint_name(robot.0, i, buf.as_mut_ptr(), buf.len(), ptr::null_mut())
        });
        assert_eq!(status, TpjStatus::TPJ_OK);
        // SAFETY: NUL-terminated within `buf` on success.
        let name = unsafe { CStr::from_ptr(buf.as_ptr()) };
        assert_eq!(name.to_bytes().len(), len, "joint {i}: {name:?}");
    }
}

/// Checks a robot that loaded: its dof, limits and joint names, and inverse dynamics at
/// `states` (up to its dof): finite torques for finite, plausible inputs; an error naming
/// the argument for non-finite ones; never a panic. Also sets a hostile gravity and
/// payload (a negative or non-finite mass is always refused).
fn check_robot(robot: &Robot, states: &[[Vec<f64>; 3]], gravity: [f64; 3], payload: Payload) {
    let mut dof = 0usize;
    // SAFETY: live handle, writable out.
    let status = ffi("tpj_robot_dof", || unsafe {
        tpj_robot_dof(robot.0, &mut dof)
    });
    assert_eq!(status, TpjStatus::TPJ_OK);
    assert!((1..=TPJ_MAX_DOF).contains(&dof), "dof {dof}");
    urdf_limits(robot, dof);
    check_joint_names(robot, dof);
    let (mass, com, inertia) = payload;
    let status = ffi("tpj_robot_set_payload", || {
        // SAFETY: live handle used by this thread only; 3 and 6 readable doubles.
        unsafe { tpj_robot_set_payload(robot.0, mass, com.as_ptr(), inertia.as_ptr()) }
    });
    if !(mass.is_finite() && mass >= 0.0) {
        assert_eq!(status, TpjStatus::TPJ_ERR_INVALID_ARGUMENT, "mass {mass}");
    }
    let plausible_payload =
        succeeded(status) && mass <= 20.0 && com.iter().chain(&inertia).all(|v| v.abs() <= 1.0);
    let status = ffi("tpj_robot_set_gravity", || {
        // SAFETY: live handle used by this thread only; 3 readable doubles.
        unsafe { tpj_robot_set_gravity(robot.0, gravity.as_ptr()) }
    });
    assert_eq!(
        succeeded(status),
        gravity.iter().all(|g| g.is_finite()),
        "gravity {gravity:?}"
    );
    let plausible = |v: &[f64], bound: f64| v.iter().all(|x| x.abs() <= bound);
    for [q, qd, qdd] in states {
        let mut tau = vec![0.0; dof];
        let pad = |v: &Vec<f64>| {
            let mut v = v.clone();
            v.resize(dof, 0.1);
            v
        };
        let (q, qd, qdd) = (pad(q), pad(qd), pad(qdd));
        let status = ffi("tpj_robot_inverse_dynamics", || {
            // SAFETY: live handle; each array has dof doubles.
            unsafe {
                tpj_robot_inverse_dynamics(
                    robot.0,
                    q.as_ptr(),
                    qd.as_ptr(),
                    qdd.as_ptr(),
                    tau.as_mut_ptr(),
                )
            }
        });
        let finite_in = [&q, &qd, &qdd]
            .iter()
            .all(|v| v.iter().all(|x| x.is_finite()));
        if !finite_in {
            assert_eq!(status, TpjStatus::TPJ_ERR_INVALID_ARGUMENT);
            continue;
        }
        if succeeded(status)
            && plausible(&q, 10.0)
            && plausible(&qd, 10.0)
            && plausible(&qdd, 100.0)
            && gravity.iter().all(|g| g.abs() <= 100.0)
            && (plausible_payload || mass == 0.0)
        {
            assert!(
                tau.iter().all(|t| t.is_finite()),
                "inverse dynamics gave {tau:?} at q = {q:?}, qd = {qd:?}, qdd = {qdd:?}"
            );
        }
    }
}

fn gravity() -> impl Strategy<Value = [f64; 3]> {
    prop_oneof![
        6 => Just([0.0, 0.0, -9.81]),
        2 => [-20.0..20.0f64, -20.0..20.0f64, -20.0..20.0f64],
        1 => [hostile(), hostile(), hostile()],
    ]
}

// ---------------------------------------------------------------------------------------
// The properties
// ---------------------------------------------------------------------------------------

proptest! {
    #![proptest_config(config(1000))]

    /// Any waypoint matrix (any size, any values, NULL) gives a status; an accepted one
    /// has finite values, at least two rows and a valid dof, and a path that evaluates to
    /// finite values anywhere (NaN s rejected, s outside the domain clamped).
    #[test]
    fn waypoint_paths_are_checked(
        w in waypoints(3),
        probes in vec(prop_oneof![3 => 0.0..1.0f64, 1 => special(), 1 => -10.0..10.0f64], 0..6),
    ) {
        let path = path_from_waypoints(&w);
        if !path.0.is_null() {
            check_path(&path, w.dof, &probes);
        }
    }

    /// Any ppoly (any breaks, coefficients, degree, dof) gives a status; an accepted one
    /// is C^2 with sorted finite breaks and evaluates to finite values anywhere.
    #[test]
    fn ppoly_paths_are_checked(
        p in ppoly(2),
        probes in vec(prop_oneof![3 => 0.0..1.0f64, 1 => special()], 0..6),
    ) {
        let path = path_from_ppoly(&p);
        if !path.0.is_null() {
            check_path(&path, p.dof, &probes);
        }
    }
}

proptest! {
    #![proptest_config(config(1500))]

    /// Torque-method plans (and unknown methods, bad struct sizes, NULL options) on a
    /// random robot and waypoint path: a status, never a panic; a returned trajectory was
    /// given valid arguments and keeps its limits at every 1 ms sample.
    #[test]
    fn torque_plans_keep_their_limits(
        (which, w, o) in which().prop_flat_map(|r| {
            (Just(r), waypoints(r.dof()), options(r.dof(), [10, 0, 0, 1], 60))
        }),
    ) {
        let what = (which, w.clone(), o.clone());
        within_deadline(DEADLINE, what, move || { plan_case(which, &w, &o); });
    }
}

proptest! {
    #![proptest_config(config(250))]

    /// Jerk-method plans (the fast method, a few convex ones) on a random robot and path
    /// with coarse grids: a status, never a panic; a returned trajectory keeps torque,
    /// velocity, acceleration and jerk limits at every servo sample.
    #[test]
    fn jerk_plans_keep_their_limits(
        (which, w, o) in prop_oneof![Just(Which::Arm2), Just(Which::Arm3)].prop_flat_map(|r| {
            (Just(r), waypoints(r.dof()), options(r.dof(), [0, 8, 1, 0], 60))
        }),
    ) {
        let what = (which, w.clone(), o.clone());
        within_deadline(DEADLINE, what, move || { plan_case(which, &w, &o); });
    }
}

proptest! {
    #![proptest_config(config(400))]

    /// Plans on random ppoly paths (stationary, linear, degree-7, perturbed): a status,
    /// never a panic, and a returned trajectory within its limits.
    #[test]
    fn ppoly_plans_keep_their_limits(
        p in ppoly_with(2, prop_oneof![
            4 => -1e-3..1e-3f64,
            1 => proptest::sample::select(vec![f64::NAN, f64::INFINITY, 1e300, 1e-300]),
        ].boxed()),
        o in options(2, [10, 1, 0, 0], 40),
    ) {
        within_deadline(DEADLINE, (p.clone(), o.clone()), move || {
            let robot = Which::Arm2.load();
            let path = path_from_ppoly(&p);
            if !path.0.is_null() {
                plan_on(&robot, 2, &path, (p.dof, p.breaks.len() - 1), &o);
            }
        });
    }

    /// A planned trajectory sampled at hostile times (NaN is an error, outside [0, T]
    /// clamped, finite values otherwise) and measured with hostile statistics options
    /// (wrong sizes, bad dt, bad limits are errors that leave `*stats` alone).
    #[test]
    fn sampling_and_statistics_are_checked(
        w in waypoints(2),
        times in vec(prop_oneof![2 => 0.0..=1.0f64, 1 => special(), 1 => -5.0..5.0f64], 1..8),
        s in stats_options(2),
    ) {
        within_deadline(DEADLINE, (w.clone(), times.clone(), s.clone()), move || {
            sample_and_measure(&w, &times, &s)
        });
    }
}

/// The body of `sampling_and_statistics_are_checked`.
fn sample_and_measure(w: &Waypoints, times: &[f64], s: &StatsOptions) {
    let robot = Which::Arm2.load();
    let path = path_from_waypoints(w);
    if path.0.is_null() || w.dof != 2 {
        return;
    }
    let (status, traj) = plan(&robot, &path, &Options::defaults());
    if succeeded(status) {
        check_hostile_times(&traj, 2, times);
        check_stats(&traj, 2, s);
    }
}

proptest! {
    #![proptest_config(config(2000))]

    /// Random bytes, and random bytes spliced into a valid URDF, give a status, never a
    /// panic; a robot that loads has a valid dof, sane limits and finite dynamics.
    #[test]
    fn urdf_bytes_are_checked(
        bytes in vec(any::<u8>(), 0..200),
        at in 0..2000usize,
        cut in proptest::option::of(0..2000usize),
        states in vec(robot_state(3), 0..3),
    ) {
        let _ = parse_urdf(&bytes, None, None);
        let mut xml = ARM3.as_bytes().to_vec();
        let at = at.min(xml.len());
        xml.splice(at..at, bytes.iter().copied());
        if let Some(cut) = cut {
            xml.truncate(cut);
        }
        let robot = parse_urdf(&xml, None, None);
        if !robot.0.is_null() {
            check_robot(&robot, &states, [0.0, 0.0, -9.81], (0.0, [0.0; 3], [0.0; 6]));
        }
    }

    /// Structurally valid URDF chains with hostile numbers (NaN, inf, 1e400, negative or
    /// zero mass, indefinite inertia, zero axis, huge origins, unsupported joint types)
    /// and hostile base/tip names: a status, never a panic; a robot that loads has sane
    /// limits and finite dynamics at plausible states.
    #[test]
    fn urdf_numbers_are_checked(
        links in vec(urdf_link(), 0..5),
        base in link_name(),
        tip in link_name(),
        states in vec(robot_state(5), 1..4),
        g in gravity(),
        load in payload(),
    ) {
        let xml = urdf_text(&links);
        let robot = parse_urdf(xml.as_bytes(), base.as_deref(), tip.as_deref());
        if !robot.0.is_null() {
            check_robot(&robot, &states, g, load);
        }
    }
}

// ---------------------------------------------------------------------------------------
// Fixed cases
// ---------------------------------------------------------------------------------------

/// Sizes whose product overflows are rejected before anything is read.
#[test]
fn overflowing_sizes_are_rejected() {
    let one = [0.0f64];
    let w = Waypoints {
        n: usize::MAX,
        dof: 2,
        values: one.to_vec(),
        null: false,
    };
    let mut out = garbage();
    let status = ffi("tpj_path_from_waypoints", || {
        // SAFETY: the sizes overflow, so nothing is read.
        unsafe { tpj_path_from_waypoints(w.values.as_ptr(), w.n, w.dof, &mut out) }
    });
    assert_eq!(status, TpjStatus::TPJ_ERR_INVALID_ARGUMENT);
    check_handle("tpj_path_from_waypoints", status, out);
    let breaks = [0.0, 1.0, 2.0];
    let mut out = garbage();
    let status = ffi("tpj_path_from_ppoly", || {
        // SAFETY: the degree is rejected before `coeffs` is read.
        unsafe { tpj_path_from_ppoly(breaks.as_ptr(), 3, one.as_ptr(), usize::MAX, 2, &mut out) }
    });
    assert_eq!(status, TpjStatus::TPJ_ERR_INVALID_ARGUMENT);
    check_handle("tpj_path_from_ppoly", status, out);
}

/// Every NULL argument of the constructors and of `tpj_plan` is an error naming it.
#[test]
fn null_arguments_are_named() {
    let robot = Which::Arm2.load();
    let w = [0.0, 0.0, 1.0, 0.5];
    let mut path = garbage();
    // SAFETY: valid arguments.
    let status = unsafe { tpj_path_from_waypoints(w.as_ptr(), 2, 2, &mut path) };
    assert_eq!(status, TpjStatus::TPJ_OK);
    let path = PathHandle(path);
    let mut traj = garbage();
    for (robot, path, out) in [
        (ptr::null(), path.0.cast_const(), &mut traj as *mut _),
        (robot.0.cast_const(), ptr::null(), &mut traj as *mut _),
        (robot.0.cast_const(), path.0.cast_const(), ptr::null_mut()),
    ] {
        let status = ffi("tpj_plan", || {
            // SAFETY: NULL arguments are allowed and rejected.
            unsafe { tpj_plan(robot, path, ptr::null(), out) }
        });
        assert_eq!(status, TpjStatus::TPJ_ERR_NULL_POINTER);
    }
    let status = ffi("tpj_robot_parse_urdf", || {
        // SAFETY: NULL xml is allowed and rejected.
        unsafe { tpj_robot_parse_urdf(ptr::null(), 10, ptr::null(), ptr::null(), ptr::null_mut()) }
    });
    assert_eq!(status, TpjStatus::TPJ_ERR_NULL_POINTER);
}

// ---------------------------------------------------------------------------------------
// Regressions: the minimal inputs that found bugs
// ---------------------------------------------------------------------------------------

/// A constructor that rejects its arguments before it gets to build a handle still sets
/// the out-handle to NULL (they were left as the caller had them: NULL waypoints, too few
/// breaks, NULL or non-UTF-8 XML, a NULL file name).
#[test]
fn regression_out_handle_is_null_after_an_early_failure() {
    let mut path: *mut TpjPath = garbage();
    // SAFETY: NULL waypoints are allowed and rejected.
    let status = unsafe { tpj_path_from_waypoints(ptr::null(), 0, 3, &mut path) };
    assert_eq!(status, TpjStatus::TPJ_ERR_NULL_POINTER);
    assert!(path.is_null());
    let one = [0.0];
    let mut path: *mut TpjPath = garbage();
    // SAFETY: one readable break; nothing more is read.
    let status = unsafe { tpj_path_from_ppoly(one.as_ptr(), 1, one.as_ptr(), 3, 2, &mut path) };
    assert_eq!(status, TpjStatus::TPJ_ERR_INVALID_ARGUMENT);
    assert!(path.is_null());
    for xml in [None, Some(&b"<robot \xff>"[..])] {
        let mut robot: *mut TpjRobot = garbage();
        let (ptr, len) = xml.map_or((ptr::null(), 0), |x| (x.as_ptr().cast(), x.len()));
        // SAFETY: NULL or `len` readable bytes.
        let status =
            unsafe { tpj_robot_parse_urdf(ptr, len, ptr::null(), ptr::null(), &mut robot) };
        assert_ne!(status, TpjStatus::TPJ_OK);
        assert!(robot.is_null(), "{status:?}");
    }
    let mut robot: *mut TpjRobot = garbage();
    // SAFETY: a NULL file name is allowed and rejected.
    let status = unsafe {
        tpj::robot::tpj_robot_load_urdf(ptr::null(), ptr::null(), ptr::null(), &mut robot)
    };
    assert_eq!(status, TpjStatus::TPJ_ERR_NULL_POINTER);
    assert!(robot.is_null());
}

/// Finite waypoints whose joint-space distance overflows (1e299 rad apart) gave a path
/// with the domain [0, inf] whose values were NaN; they are rejected, naming the waypoint.
#[test]
fn regression_waypoints_whose_length_overflows_are_rejected() {
    let w = Waypoints {
        n: 2,
        dof: 2,
        values: vec![0.0, 1.136109049740054e299, 0.0, 0.0],
        null: false,
    };
    let path = path_from_waypoints(&w);
    assert!(path.0.is_null());
    let message = last_error();
    assert!(message.contains("`waypoints[1]`"), "{message}");
}

/// A constant ppoly on [1e300, 2e300] evaluated to NaN (0 * inf: the powers of s - s_k
/// above the degree overflowed); it evaluates to its constant. A ppoly whose values do
/// overflow on a segment is rejected, naming the segment.
#[test]
fn regression_ppoly_values_stay_finite_or_are_rejected() {
    let p = Ppoly {
        breaks: vec![1e300, 2e300],
        coeffs: vec![0.25, -0.5],
        degree: 0,
        dof: 2,
    };
    let path = path_from_ppoly(&p);
    assert!(!path.0.is_null(), "{}", last_error());
    check_path(&path, 2, &[0.9798575898067291, 0.57, 1.0]);
    let mut q = [0.0; 2];
    // SAFETY: live handle, 2 writable doubles.
    unsafe {
        tpj_path_eval(
            path.0,
            1.9e300,
            q.as_mut_ptr(),
            ptr::null_mut(),
            ptr::null_mut(),
            ptr::null_mut(),
        )
    };
    assert_eq!(q, [0.25, -0.5]);
    let p = Ppoly {
        breaks: vec![0.0, 1e200],
        coeffs: vec![1.0, 1.0, 0.0, 0.0, 0.0, 0.0],
        degree: 2,
        dof: 2,
    };
    let path = path_from_ppoly(&p);
    assert!(path.0.is_null());
    let message = last_error();
    assert!(message.contains("overflows on segment 0"), "{message}");
}

/// With tau_max = 1e20 (finite, valid) next to tau_min = -26.6 on joint 0, the torque
/// baseline ignored tau_min: joint 0 reached -130 N m. The tolerance below which a row's
/// coefficients count as zero was sized by the row's largest bound (1e20 * 1e-12 = 1e8),
/// so the torque row was taken for a constant; it is now sized by the smallest bound.
#[test]
fn regression_a_huge_upper_torque_limit_keeps_the_lower_one() {
    let w = Waypoints {
        n: 2,
        dof: 3,
        values: vec![
            0.0,
            0.0,
            0.585132345383515,
            -0.2058951693286737,
            0.0,
            0.4774975356714258,
        ],
        null: false,
    };
    let o = Options {
        null: false,
        struct_size: None,
        method: TPJ_METHOD_TORQUE,
        grid_points: 106,
        tau_min: Some(vec![
            -26.566832737979283,
            -60.11473757888987,
            -53.70554955460103,
        ]),
        tau_max: Some(vec![1e20, 1e20, 66.9052623883937]),
        qd_max: None,
        qdd_max: None,
        jerk_max: None,
        sdot_start: 0.0,
        sdot_end: 0.0,
        servo_period: 1e-3,
        integration_step: 2.5e-4,
        // Its path leaves the robot's range; this regression is about another check.
        check_position_limits: false,
    };
    let robot = Which::Arm3.load();
    let path = path_from_waypoints(&w);
    let (status, traj) = plan(&robot, &path, &o);
    assert_eq!(status, TpjStatus::TPJ_OK, "{}", last_error());
    let limits = Limits::of(&robot, 3, &o);
    let worst = sample_limits(&traj, 3, &limits, DT);
    assert!(worst.torque < 1e-3, "{worst:?}");
}

/// A jerk plan along a 1e10 rad path (a baseline of 5e9 s) integrated towards 2e9
/// samples, hours of time and tens of GB; it is refused at once, naming integration_step.
#[test]
fn regression_a_jerk_plan_too_long_to_integrate_is_refused() {
    let w = Waypoints {
        n: 2,
        dof: 3,
        values: vec![0.2094, 0.5935, 1.3392, 1e10, -1.5591, 1.0248],
        null: false,
    };
    let o = Options {
        null: false,
        struct_size: None,
        method: TPJ_METHOD_JERK,
        grid_points: 58,
        tau_min: None,
        tau_max: None,
        qd_max: None,
        qdd_max: Some(vec![9.7, 32.4, 30.0]),
        jerk_max: Some(vec![595.9, 160.2, 1424.3]),
        sdot_start: 0.8073,
        sdot_end: 0.6005,
        servo_period: 1e-3,
        integration_step: 2.68e-4,
        // Its path leaves the robot's range; this regression is about another check.
        check_position_limits: false,
    };
    let status = within_deadline(DEADLINE, "a 1e10 rad path", move || {
        let robot = Which::Arm3.load();
        let path = path_from_waypoints(&w);
        plan(&robot, &path, &o).0
    });
    assert_eq!(status, TpjStatus::TPJ_ERR_UNSUPPORTED);
}

/// A URDF with a joint origin 1e300 m away loaded, and its inverse dynamics at an ordinary
/// state returned TPJ_OK with inf torques; an overflowing torque is an error naming the
/// state arguments.
#[test]
fn regression_overflowing_inverse_dynamics_is_an_error() {
    let xml = ARM2.replace(
        r#"<origin xyz="0.5 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/>"#,
        r#"<origin xyz="1e300 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/>"#,
    );
    assert_ne!(xml, ARM2);
    let robot = parse_urdf(xml.as_bytes(), None, None);
    assert!(!robot.0.is_null(), "{}", last_error());
    let (q, qd, qdd) = ([0.7, 0.7], [-1.5, -1.5], [3.0, 3.0]);
    let mut tau = [0.0; 2];
    let status = ffi("tpj_robot_inverse_dynamics", || {
        // SAFETY: live handle; 2 doubles each.
        unsafe {
            tpj_robot_inverse_dynamics(
                robot.0,
                q.as_ptr(),
                qd.as_ptr(),
                qdd.as_ptr(),
                tau.as_mut_ptr(),
            )
        }
    });
    assert_eq!(status, TpjStatus::TPJ_ERR_INVALID_ARGUMENT);
    assert!(last_error().contains("overflows"), "{}", last_error());
}

/// Statistics of a trajectory of 3e9 s (a 1e10 rad path) at 1 kHz ran for days (3e12
/// samples); more than 1e8 samples are refused, naming the sampling period.
#[test]
fn regression_statistics_of_a_huge_trajectory_are_refused() {
    let (status, message) = within_deadline(DEADLINE, "a 1e10 rad path", || {
        let robot = Which::Arm2.load();
        let w = Waypoints {
            n: 2,
            dof: 2,
            values: vec![0.0, 0.0, 1e10, 0.0],
            null: false,
        };
        let path = path_from_waypoints(&w);
        // Its path leaves the robot's range; this regression is about the statistics.
        let unchecked = Options {
            null: false,
            grid_points: 500,
            servo_period: 1e-3,
            check_position_limits: false,
            ..Options::defaults()
        };
        let (status, traj) = plan(&robot, &path, &unchecked);
        assert_eq!(status, TpjStatus::TPJ_OK, "{}", last_error());
        // SAFETY: all-zero bytes are a valid TpjTrajectoryStats.
        let mut stats = unsafe { std::mem::zeroed::<TpjTrajectoryStats>() };
        stats.struct_size = std::mem::size_of::<TpjTrajectoryStats>() as u32;
        let status = ffi("tpj_trajectory_stats", || {
            // SAFETY: live handle, default options, a whole writable struct.
            unsafe { tpj_trajectory_stats(traj.0, ptr::null(), &mut stats) }
        });
        (status, last_error())
    });
    assert_eq!(status, TpjStatus::TPJ_ERR_INVALID_ARGUMENT);
    assert!(message.contains("`options->dt`"), "{message}");
}

/// A jerk plan on a short straight ppoly ending in motion (sdot_end = 1.3) panicked
/// ("min > max" in the landing profile of the forward sweep): the backward sweep took no
/// step, so the landing had a single knot. Now a status (it is infeasible: with these jerk
/// limits sdot = 1.3 cannot be reached within the 0.05 of path).
#[test]
fn regression_a_landing_of_one_knot_does_not_panic() {
    let p = Ppoly {
        breaks: vec![-0.45, -0.4],
        coeffs: vec![0.0, 0.0, 0.0, 0.0, 0.0, 1.3343164037909798, 0.0, 0.0],
        degree: 3,
        dof: 2,
    };
    let o = Options {
        null: false,
        struct_size: None,
        method: TPJ_METHOD_JERK,
        grid_points: 11,
        tau_min: None,
        tau_max: Some(vec![57.6518361484224, 52.56501537881213]),
        qd_max: None,
        qdd_max: None,
        jerk_max: Some(vec![925.7685886562294, 241.34809891820655]),
        sdot_start: 0.0,
        sdot_end: 1.2990275427062967,
        servo_period: 1e-3,
        integration_step: 2.5e-4,
        // Its path leaves the robot's range; this regression is about another check.
        check_position_limits: false,
    };
    let robot = Which::Arm2.load();
    let path = path_from_ppoly(&p);
    let status = plan_on(&robot, 2, &path, (2, 1), &o);
    assert!(
        matches!(status, TpjStatus::TPJ_OK | TpjStatus::TPJ_ERR_INFEASIBLE),
        "{status:?}: {}",
        last_error()
    );
}
