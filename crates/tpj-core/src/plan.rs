//! One plan: options, their validation, and the flow robot + path -> constraints ->
//! torque-limited baseline -> trajectory.

use std::sync::Arc;
use std::time::Instant;

use crate::constraints::{Limits, PathConstraints};
use crate::error::{Error, Result};
use crate::jerk::{self, JerkOptions, RefineStats};
use crate::topp::Profile;
use crate::trajectory::PlanTiming;
use crate::{Path, Robot, Trajectory, topp, validate};

/// Default number of grid points.
pub const DEFAULT_GRID_POINTS: usize = 500;

/// Servo period at which plans are verified by default, s (1 kHz).
pub const DEFAULT_SERVO_PERIOD: f64 = 1e-3;

/// Default step of the jerk-limited integration: 0, which means the servo period (one
/// constant path jerk per servo cycle). Finer steps were measured not to shorten plans
/// (56 random paths: median gap to the convex reference +0.28% at 0.25 ms and at 1 ms)
/// while costing time in proportion; longer ones (2 ms, 4 ms) slow down 3 and 11 of the
/// dense polylines of the corpus's tuning half (docs/jerk-tuning.md), and the step stays
/// at most the servo period.
pub const DEFAULT_INTEGRATION_STEP: f64 = 0.0;

/// Largest number of grid points a plan accepts (about 1 GB of coefficients on a 7-axis
/// arm): beyond it the request is an error, not an allocation failure.
pub const MAX_GRID_POINTS: usize = 5_000_000;

/// Which planner to run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Method {
    /// Torque (and velocity/acceleration) limits only: TOPP-RA, bang-bang profile.
    Torque,
    /// Torque and jerk limits: the torque-limited baseline refined by bounded-jerk
    /// integration and shooting over the whole profile ([`crate::jerk`]).
    Jerk,
    /// Torque and jerk limits, the convex reference: the third-order problem on the grid
    /// with the jerk limits linearized around the previous iterate, solved by a sequence
    /// of convex subproblems (a banded interior-point method, linear in the grid size)
    /// until the duration changes by less than 1e-4
    /// ([`crate::jerk::convex`]); its profile is then tracked and verified like
    /// [`Method::Jerk`]'s. Seconds rather than milliseconds: the yardstick of `Jerk`.
    JerkConvex,
}

/// Options of one plan. `None` limits mean: the URDF's limit (torque, velocity) or
/// unconstrained (acceleration, jerk). Each given array has one value per joint.
#[derive(Debug, Clone, PartialEq)]
pub struct PlanOptions {
    pub method: Method,
    /// Number of grid points N >= 2 along the path (more only when a given spline has more
    /// pieces with a jump of q''' between them than N - 1; see [`crate::constraints`]).
    pub grid_points: usize,
    /// Lower torque limits, N·m (default: -tau_max when tau_max is given, else -URDF effort).
    pub tau_min: Option<Vec<f64>>,
    /// Upper torque limits, N·m (default: URDF effort). Either side below
    /// [`crate::constraints::TORQUE_RESOLUTION`] of the path's largest static torque in
    /// magnitude is refused.
    pub tau_max: Option<Vec<f64>>,
    /// Joint velocity limits, rad/s (default: URDF velocity).
    pub qd_max: Option<Vec<f64>>,
    /// Joint acceleration limits, rad/s^2 (default: none).
    pub qdd_max: Option<Vec<f64>>,
    /// Joint jerk limits, rad/s^3, finite and > 0 (required by [`Method::Jerk`]).
    pub jerk_max: Option<Vec<f64>>,
    /// Servo period at which a jerk-limited plan is verified, s.
    pub servo_period: f64,
    /// Step of the jerk-limited integration, s (at most the servo period); 0 = the servo
    /// period.
    pub integration_step: f64,
    /// Path velocity sdot at the start and at the end (0 = rest).
    pub sdot_start: f64,
    pub sdot_end: f64,
    /// Lowest and highest joint positions, rad (m) (default: the URDF's lower and upper
    /// limits; infinite for continuous joints and where the URDF gives none).
    pub q_min: Option<Vec<f64>>,
    pub q_max: Option<Vec<f64>>,
    /// Whether the path is checked against the position limits before planning (default
    /// true; see [`crate::position_limits`]).
    pub check_position_limits: bool,
    /// The jerk methods' constants (default [`crate::jerk::Tuning::DEFAULT`], what tpj
    /// ships; studies of the planner change them, the C ABI does not).
    pub jerk_tuning: crate::jerk::Tuning,
}

impl Default for PlanOptions {
    fn default() -> Self {
        PlanOptions {
            method: Method::Torque,
            grid_points: DEFAULT_GRID_POINTS,
            tau_min: None,
            tau_max: None,
            qd_max: None,
            qdd_max: None,
            jerk_max: None,
            servo_period: DEFAULT_SERVO_PERIOD,
            integration_step: DEFAULT_INTEGRATION_STEP,
            sdot_start: 0.0,
            sdot_end: 0.0,
            q_min: None,
            q_max: None,
            check_position_limits: true,
            jerk_tuning: crate::jerk::Tuning::DEFAULT,
        }
    }
}

impl PlanOptions {
    /// The position range these options give on `robot`: `q_min`, `q_max` or the URDF's,
    /// checked (n values each, not NaN, `q_min[j] < q_max[j]`; infinite values allowed).
    pub fn position_range(&self, robot: &Robot) -> Result<(Vec<f64>, Vec<f64>)> {
        let n = robot.dof();
        let urdf = robot.limits();
        let given = |name: &str, v: &Option<Vec<f64>>, default: &dyn Fn(usize) -> f64| match v {
            Some(v) => {
                validate::length(name, v, n)?;
                if let Some(j) = v.iter().position(|x| x.is_nan()) {
                    return Err(Error::invalid(format!("{name}[{j}]"), "is NaN"));
                }
                Ok(v.clone())
            }
            None => Ok((0..n).map(default).collect::<Vec<f64>>()),
        };
        let lower = given("q_min", &self.q_min, &|j| urdf[j].lower)?;
        let upper = given("q_max", &self.q_max, &|j| urdf[j].upper)?;
        if let Some(j) = (0..n).find(|&j| lower[j] >= upper[j]) {
            return Err(Error::invalid(
                format!("q_min[{j}]"),
                format!("{} is not below q_max[{j}] = {}", lower[j], upper[j]),
            ));
        }
        Ok((lower, upper))
    }

    /// The per-joint limits these options give on `robot`, checked: each array has n
    /// finite values (defaults from the URDF may be infinite), maxima > 0, minima < 0.
    pub fn limits(&self, robot: &Robot) -> Result<Limits> {
        let n = robot.dof();
        let urdf = robot.limits();
        let given = |name: &str, v: &Option<Vec<f64>>, default: &dyn Fn(usize) -> f64| match v {
            Some(v) => {
                validate::length(name, v, n)?;
                validate::finite(name, v)?;
                Ok(v.clone())
            }
            None => Ok((0..n).map(default).collect::<Vec<f64>>()),
        };
        let tau_max = given("tau_max", &self.tau_max, &|j| urdf[j].effort)?;
        let tau_min = given("tau_min", &self.tau_min, &|j| -tau_max[j])?;
        let qd_max = given("qd_max", &self.qd_max, &|j| urdf[j].velocity)?;
        let qdd_max = given("qdd_max", &self.qdd_max, &|_| f64::INFINITY)?;
        for (name, v) in [
            ("tau_max", &tau_max),
            ("qd_max", &qd_max),
            ("qdd_max", &qdd_max),
        ] {
            if let Some(j) = v.iter().position(|&x| x <= 0.0) {
                return Err(Error::invalid(
                    format!("{name}[{j}]"),
                    format!("must be > 0, got {}", v[j]),
                ));
            }
        }
        if let Some(j) = tau_min.iter().position(|&x| x >= 0.0) {
            return Err(Error::invalid(
                format!("tau_min[{j}]"),
                format!("must be < 0, got {}", tau_min[j]),
            ));
        }
        if let Some(jerk) = &self.jerk_max {
            validate::length("jerk_max", jerk, n)?;
            validate::positive("jerk_max", jerk)?;
        }
        // Without any finite limit the time-optimal motion is instantaneous: say so rather
        // than return a duration set by numerical caps.
        let bounded = |v: &[f64]| v.iter().any(|x| x.is_finite());
        if !(bounded(&tau_max) || bounded(&tau_min) || bounded(&qd_max) || bounded(&qdd_max)) {
            return Err(Error::invalid(
                "limits",
                "no joint has a finite torque, velocity or acceleration limit (the URDF gives \
                 none and none was passed), so nothing bounds the motion",
            ));
        }
        Ok(Limits {
            tau_min,
            tau_max,
            qd_max,
            qdd_max,
        })
    }

    /// The step of the jerk-limited integration, s: `integration_step`, or the servo
    /// period where that is 0.
    pub fn step(&self) -> f64 {
        if self.integration_step == 0.0 {
            self.servo_period
        } else {
            self.integration_step
        }
    }

    fn check_scalars(&self) -> Result<()> {
        // Rest to rest needs an interior grid point to move at all.
        let least = if self.sdot_start == 0.0 && self.sdot_end == 0.0 {
            3
        } else {
            2
        };
        if self.grid_points < least || self.grid_points > MAX_GRID_POINTS {
            return Err(Error::invalid(
                "grid_points",
                format!(
                    "must be in [{least}, {MAX_GRID_POINTS}]{}, got {}",
                    if least == 3 {
                        " for a rest-to-rest plan"
                    } else {
                        ""
                    },
                    self.grid_points
                ),
            ));
        }
        if !(self.servo_period.is_finite() && (1e-6..=1.0).contains(&self.servo_period)) {
            return Err(Error::invalid(
                "servo_period",
                format!("must be in [1e-6, 1] s, got {}", self.servo_period),
            ));
        }
        if self.integration_step != 0.0
            && !(self.integration_step.is_finite()
                && self.integration_step >= 1e-6
                && self.integration_step <= self.servo_period)
        {
            return Err(Error::invalid(
                "integration_step",
                format!(
                    "must be 0 (the servo period) or in [1e-6 s, servo_period = {} s], got {}",
                    self.servo_period, self.integration_step
                ),
            ));
        }
        for (name, v) in [("sdot_start", self.sdot_start), ("sdot_end", self.sdot_end)] {
            if !v.is_finite() || v < 0.0 {
                return Err(Error::invalid(
                    name,
                    format!("must be finite and >= 0, got {v}"),
                ));
            }
        }
        Ok(())
    }
}

/// What [`plan_details`] computed on the way to the trajectory, for plots and reports.
#[derive(Debug, Clone)]
pub struct PlanDetails {
    /// The trajectory [`plan`] returns.
    pub trajectory: Trajectory,
    /// The constraint coefficients on the grid (for [`topp::accel_bounds`] and
    /// [`topp::max_velocity_curve`]).
    pub constraints: PathConstraints,
    /// The torque-limited baseline: x = sdot^2 (1/s^2) at the grid points, sddot on the
    /// segments: the reachability profile, and for [`Method::Jerk`] the envelope of every
    /// torque-feasible profile ([`topp::reachable_envelope`]). For [`Method::JerkConvex`]
    /// the tracked target was the convex profile.
    pub baseline: Profile,
    /// What the jerk-limited refinement did (its dents among it); `None` for
    /// [`Method::Torque`].
    pub refinement: Option<RefineStats>,
    /// The convex subproblems the reference solved ([`Method::JerkConvex`] only).
    pub reference_iterations: Option<usize>,
}

/// Plans a trajectory of `robot` along `path` under `options`.
pub fn plan(robot: &Arc<Robot>, path: &Arc<Path>, options: &PlanOptions) -> Result<Trajectory> {
    plan_details(robot, path, options).map(|d| d.trajectory)
}

/// [`plan`], returning with the trajectory the grid constraints, the baseline profile and
/// the refinement's record. Errors as [`plan`].
pub fn plan_details(
    robot: &Arc<Robot>,
    path: &Arc<Path>,
    options: &PlanOptions,
) -> Result<PlanDetails> {
    let started = Instant::now();
    options.check_scalars()?;
    crate::validate::same_joints(path, robot)?;
    let limits = options.limits(robot)?;
    // After the arguments, so that a bad argument is named first.
    if options.check_position_limits {
        let (lower, upper) = options.position_range(robot)?;
        crate::position_limits::check(path, &lower, &upper)?;
    }
    let jerk_max = match (options.method, &options.jerk_max) {
        (Method::Torque, _) => None,
        (_, None) => {
            return Err(Error::invalid(
                "jerk_max",
                "is required by the jerk methods (one limit per joint, rad/s^3)",
            ));
        }
        (_, Some(j)) => Some(j.clone()),
    };
    let constraints = PathConstraints::build(robot, path, &limits, options.grid_points)?;
    let coefficients_done = Instant::now();
    let (x_start, x_end) = (
        options.sdot_start * options.sdot_start,
        options.sdot_end * options.sdot_end,
    );
    // The jerk method tracks below, and checks against, the envelope of every
    // torque-feasible profile; the torque method's result is the greedy profile itself
    // (the two are the same except at a zero-inertia point, `topp::reachable_envelope`).
    let profile = if options.method == Method::Jerk {
        topp::reachable_envelope(&constraints, x_start, x_end)?
    } else {
        topp::reachability(&constraints, x_start, x_end)?
    };
    let passes_done = Instant::now();
    let mut reference_done = passes_done;
    let mut reference_iterations = None;
    let (trajectory, refinement) = match jerk_max {
        None => (
            Trajectory::from_profile(robot.clone(), path.clone(), &profile)?,
            None,
        ),
        Some(jerk_max) => {
            let convex;
            let profile = match options.method {
                Method::JerkConvex => {
                    let solved =
                        jerk::convex::solve(&constraints, path, &jerk_max, x_start, x_end)?;
                    reference_iterations = Some(solved.iterations);
                    reference_done = Instant::now();
                    convex = solved.profile;
                    &convex
                }
                _ => &profile,
            };
            let jerk_options = JerkOptions {
                jerk_max,
                dt: options.step(),
                servo_period: options.servo_period,
                sdot_start: options.sdot_start,
                sdot_end: options.sdot_end,
                baseline_jerk_limited: options.method == Method::JerkConvex,
                tuning: options.jerk_tuning.clone(),
            };
            let (trajectory, stats) = jerk::refine(robot, path, &limits, profile, &jerk_options)?;
            (trajectory, Some(stats))
        }
    };
    let done = Instant::now();
    let timing = PlanTiming {
        coefficients: (coefficients_done - started).as_secs_f64(),
        passes: (passes_done - coefficients_done).as_secs_f64(),
        reference: (reference_done - passes_done).as_secs_f64(),
        refinement: if refinement.is_some() {
            (done - reference_done).as_secs_f64()
        } else {
            0.0
        },
        total: (done - started).as_secs_f64(),
    };
    Ok(PlanDetails {
        trajectory: trajectory.with_timing(timing),
        constraints,
        baseline: profile,
        refinement,
        reference_iterations,
    })
}
