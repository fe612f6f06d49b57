//! Peer benchmark: tpj against the `copp` crate (TOPP2-RA, and TOPP3-SOCP/LP solved with
//! clarabel) in the same run, on random smooth paths of the 6-axis industrial arm and the
//! 7-axis Panda.
//!
//!     cargo bench --bench peers                  # 56 paths (28 per robot), N = 500
//!     cargo bench --bench peers -- --paths 10    # the first 10 paths (5 per robot)
//!     cargo bench --bench peers -- --grid 100    # another grid size
//!     cargo bench --bench peers -- --lp          # TOPP3-LP as well as TOPP3-SOCP
//!     cargo bench --bench peers -- --corpus --half tuning --paths 40
//!                                                # the robustness corpus' paths instead
//!
//! With `--corpus` the paths are the corpus' (`tpj_corpus`: 9 robots, 9 path kinds) on
//! the chosen grid size (`--grid`, default 500: the corpus' first two paths of each robot
//! and kind), in corpus order, optionally one half only, with the corpus' limits (URDF
//! torque and velocity, 250 rad/s^3); the convex reference (`Method::JerkConvex`) is then
//! compared with copp's TOPP3-SOCP as well, the two solving the same discretized
//! third-order problem.
//!
//! Both libraries see the same problem: each path is tpj's quintic spline through 4-6
//! random waypoints (fixed seeds) and copp gets q, q', q'', q''' of that spline at tpj's
//! own grid points (same N, same s values). The limits are the same: URDF torque and
//! velocity limits, 250 rad/s^3 of jerk per joint, and on half the paths acceleration
//! limits. The torque limits reach copp as general rows linear in (sdot^2, sddot):
//! tau = A sddot + B sdot^2 + C with A, B, C from tpj's RNEA at each grid point (its
//! `path_dynamics`); velocity, acceleration and jerk limits go through copp's own
//! `with_axial_*` rows.
//!
//! Timed per call, single-threaded, after a warm-up call on the same path: tpj's `plan`
//! (path evaluation, dynamics coefficients, passes, trajectory; for the jerk method also
//! the verification at 1 kHz) against copp's whole pipeline (path evaluation, the same
//! RNEA coefficients, building copp's constraints, the solver; for TOPP3 the TOPP2-RA
//! profile that its first linearization needs and every SCP iteration). Calls under 20 ms
//! are the median of repeated runs in the quietest of five batches (as `benches/plan.rs`),
//! longer ones the lower of two runs. Durations: for the torque-only pair both are
//! sum 2 ds / (sdot_i + sdot_i+1) on the grid (tpj's trajectory and copp's `s_to_t_topp2`
//! both compute exactly this); for the jerk-limited pair tpj's is the duration of the
//! trajectory it returns, copp's that of its TOPP3 profile by its own `s_to_t_topp3`.
//! Both jerk-limited results are sampled at 1 kHz (torque by RNEA, analytic joint jerk)
//! and checked against the limits.

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::Arc;
use std::time::Instant;

use copp::InterpolationMode;
use copp::robot::Robot as CoppRobot;
use copp::solver::topp2_ra::{
    ReachSet2OptionsBuilder, Topp2ProblemBuilder, s_to_t_topp2, topp2_ra,
};
use copp::solver::topp3_socp::{
    ClarabelOptions, ClarabelOptionsBuilder, LinearizationModeTopp3, Topp3ProblemBuilder,
    Topp3Profile, s_to_t_topp3, t_to_s_topp3, topp3_socp,
};
use nalgebra::DMatrix;
use tpj_core::constraints::{Limits, PathConstraints};
use tpj_core::metrics::Stats;
use tpj_core::{Method, Path, PlanOptions, Robot, Trajectory};

const ROOT: &str = env!("CARGO_MANIFEST_DIR");
/// Joint jerk limit on every joint, rad/s^3 (the paper's).
const JERK_MAX: f64 = 250.0;
/// Sampling period of the limit checks, s.
const SERVO: f64 = 1e-3;
/// Relative excess over a limit that still counts as within it (rounding).
const LIMIT_TOL: f64 = 1e-6;
/// SCP of copp's TOPP3: stop when the duration changes by less than this (relative)...
const SCP_TOL: f64 = 1e-4;
/// ... or after this many solves.
const SCP_MAX: usize = 10;

/// One benchmark problem: a robot, a path and the limits both planners get.
struct Case {
    /// The corpus case's id, or `random/<index>`.
    name: String,
    robot_name: String,
    /// Whether the limits include joint accelerations.
    accelerations: bool,
    robot: Arc<Robot>,
    path: Arc<Path>,
    limits: Limits,
    jerk: Vec<f64>,
}

/// splitmix64: a small fixed-seed generator, so the paths are the same on every machine.
struct Rng(u64);

impl Rng {
    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1).
    fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// A quintic spline through 4-6 waypoints drawn uniformly from the middle 60% of each
/// joint's range.
fn random_path(robot: &Robot, seed: u64) -> Path {
    let mut rng = Rng(seed);
    let n = 4 + (rng.next_u64() % 3) as usize;
    let mut w = Vec::with_capacity(n * robot.dof());
    for _ in 0..n {
        for l in robot.limits() {
            let (lo, hi) = if l.lower.is_finite() && l.upper.is_finite() {
                (l.lower, l.upper)
            } else {
                (-std::f64::consts::PI, std::f64::consts::PI)
            };
            let (mid, half) = (0.5 * (lo + hi), 0.3 * (hi - lo));
            w.push(mid + half * (2.0 * rng.uniform() - 1.0));
        }
    }
    Path::from_waypoints(&w, n, robot.dof()).expect("random waypoints make a path")
}

/// The benchmark cases: `count` paths, alternating between the two robots; paths 2, 3
/// of every four also have acceleration limits (without them the torque limits bind,
/// with them mostly the acceleration limits).
fn cases(count: usize) -> Vec<Case> {
    let load = |file: &str| {
        let urdf = format!("{ROOT}/robots/{file}");
        Arc::new(Robot::from_urdf_file(std::path::Path::new(&urdf), None, None).expect("robot"))
    };
    let robots: [(&'static str, Arc<Robot>, Vec<f64>); 2] = [
        // Acceleration limits: 10 rad/s^2 on the arm joints, 20 on the wrist.
        (
            "industrial6",
            load("industrial6.urdf"),
            vec![10.0, 10.0, 10.0, 20.0, 20.0, 20.0],
        ),
        // The Panda's data-sheet acceleration limits.
        (
            "panda",
            load("panda.urdf"),
            vec![15.0, 7.5, 10.0, 12.5, 15.0, 20.0, 20.0],
        ),
    ];
    (0..count)
        .map(|i| {
            let (name, robot, qdd_max) = &robots[i % 2];
            let accelerations = (i / 2) % 2 == 1;
            let path = Arc::new(random_path(robot, 0x7e57_0000 + i as u64));
            let options = PlanOptions {
                qdd_max: accelerations.then(|| qdd_max.clone()),
                ..PlanOptions::default()
            };
            Case {
                name: format!("random/{i}"),
                robot_name: (*name).to_owned(),
                accelerations,
                robot: robot.clone(),
                path,
                limits: options.limits(robot).expect("limits"),
                jerk: vec![JERK_MAX; robot.dof()],
            }
        })
        .collect()
}

/// The corpus' cases on `grid` points (of `half` only, if given), the first `count`.
fn corpus_cases(count: usize, grid: usize, half: Option<&str>) -> Vec<Case> {
    let corpus = tpj_corpus::Corpus::generate().unwrap_or_else(|e| panic!("{e}"));
    corpus
        .cases
        .iter()
        .filter(|c| c.grid_points == grid && half.is_none_or(|h| c.half.name() == h))
        .take(count)
        .map(|c| {
            let robot = corpus.robot(c).clone();
            let path = Arc::new(c.path.build(robot.dof()).expect("corpus paths build"));
            let options = c.options(Method::Torque, robot.dof());
            Case {
                name: c.id.clone(),
                robot_name: corpus.robots[c.robot].0.name.to_owned(),
                accelerations: false,
                limits: options.limits(&robot).expect("limits"),
                jerk: vec![JERK_MAX; robot.dof()],
                robot,
                path,
            }
        })
        .collect()
}

/// tpj's plan options for `case` on `grid_points` points.
fn tpj_options(case: &Case, method: Method, grid_points: usize) -> PlanOptions {
    PlanOptions {
        method,
        grid_points,
        tau_min: Some(case.limits.tau_min.clone()),
        tau_max: Some(case.limits.tau_max.clone()),
        qd_max: Some(case.limits.qd_max.clone()),
        qdd_max: case.accelerations.then(|| case.limits.qdd_max.clone()),
        jerk_max: (method != Method::Torque).then(|| case.jerk.clone()),
        ..PlanOptions::default()
    }
}

/// copp's constraints for `case` on `grid`: the path's derivatives there, the velocity,
/// acceleration and (with `jerk`) jerk limits through copp's own rows, and the torque
/// limits as general second-order rows with tpj's RNEA coefficients.
fn copp_robot(case: &Case, grid: &[f64], jerk: bool) -> Result<CoppRobot<usize>, String> {
    let (n, dof) = (grid.len(), case.robot.dof());
    let zeros = || DMatrix::<f64>::zeros(dof, n);
    let (mut q, mut dq, mut ddq, mut dddq) = (zeros(), zeros(), zeros(), zeros());
    // copp's variables are (sdot^2, sddot): tau = B sdot^2 + A sddot + C, so the row of
    // sdot^2 takes tpj's b = M q'' + C(q, q') q' and the row of sddot tpj's a = M q'.
    let (mut on_x, mut on_u, mut upper, mut lower) = (zeros(), zeros(), zeros(), zeros());
    let mut c = vec![0.0; dof];
    for (i, &s) in grid.iter().enumerate() {
        let r = i * dof..(i + 1) * dof;
        case.path.eval(
            s,
            Some(&mut q.as_mut_slice()[r.clone()]),
            Some(&mut dq.as_mut_slice()[r.clone()]),
            Some(&mut ddq.as_mut_slice()[r.clone()]),
            jerk.then(|| &mut dddq.as_mut_slice()[r.clone()]),
        );
        case.robot.path_dynamics(
            &q.as_slice()[r.clone()],
            &dq.as_slice()[r.clone()],
            &ddq.as_slice()[r.clone()],
            &mut on_u.as_mut_slice()[r.clone()],
            &mut on_x.as_mut_slice()[r.clone()],
            &mut c,
        );
        for j in 0..dof {
            upper[(j, i)] = case.limits.tau_max[j] - c[j];
            lower[(j, i)] = case.limits.tau_min[j] - c[j];
        }
    }
    let neg = |v: &[f64]| v.iter().map(|x| -x).collect::<Vec<f64>>();
    let (qd_min, qdd_min, jerk_min) = (
        neg(&case.limits.qd_max),
        neg(&case.limits.qdd_max),
        neg(&case.jerk),
    );
    let e = |e: copp::diag::ConstraintError| e.to_string();
    let mut robot = CoppRobot::with_capacity(dof, n);
    robot
        .with_s(grid)
        .map_err(e)?
        .with_q(
            &q.as_view(),
            &dq.as_view(),
            &ddq.as_view(),
            jerk.then(|| dddq.as_view()).as_ref(),
            0,
        )
        .map_err(e)?
        .with_axial_velocity(
            (case.limits.qd_max.as_slice(), n),
            (qd_min.as_slice(), n),
            0,
        )
        .map_err(e)?;
    if case.accelerations {
        robot
            .with_axial_acceleration(
                (case.limits.qdd_max.as_slice(), n),
                (qdd_min.as_slice(), n),
                0,
            )
            .map_err(e)?;
    }
    robot
        .constraints
        .with_constraint_2order(&on_x.as_view(), &on_u.as_view(), &upper.as_view(), 0, false)
        .map_err(e)?
        .with_constraint_2order(&on_x.as_view(), &on_u.as_view(), &lower.as_view(), 0, true)
        .map_err(e)?;
    if jerk {
        robot
            .with_axial_jerk((case.jerk.as_slice(), n), (jerk_min.as_slice(), n), 0)
            .map_err(e)?;
    }
    Ok(robot)
}

/// copp's TOPP2-RA profile sdot^2 at the grid points.
fn copp_topp2(robot: &CoppRobot<usize>, n: usize) -> Result<Vec<f64>, String> {
    let problem = Topp2ProblemBuilder::new(robot, (0, n - 1), (0.0, 0.0))
        .build()
        .map_err(|e| e.to_string())?;
    let options = ReachSet2OptionsBuilder::new()
        .build()
        .map_err(|e| e.to_string())?;
    topp2_ra(&problem, &options).map_err(|e| e.to_string())
}

/// Which of copp's third-order solvers.
#[derive(Clone, Copy, PartialEq)]
enum Topp3Backend {
    Socp,
    Lp,
}

/// The result of copp's third-order pipeline.
struct CoppJerk {
    profile: Topp3Profile,
    duration: f64,
    iterations: usize,
    /// Wall time of the constraints and TOPP2-RA, and of the SCP solves, s.
    split: (f64, f64),
}

/// copp's TOPP3 as its documentation does it: TOPP2-RA, its profile as the bound on
/// sdot^2 and as the first linearization point, then SCP (each solve linearized at the
/// previous one, adaptively from the second on) until the duration changes by less than
/// [`SCP_TOL`] or [`SCP_MAX`] solves. A failure after the first solve keeps the last
/// profile.
fn copp_topp3(case: &Case, grid: &[f64], backend: Topp3Backend) -> Result<CoppJerk, String> {
    let started = Instant::now();
    let n = grid.len();
    let mut robot = copp_robot(case, grid, true)?;
    let a_ra = copp_topp2(&robot, n)?;
    robot
        .constraints
        .amax_substitute(&a_ra, 0)
        .map_err(|e| e.to_string())?;
    let options: ClarabelOptions = ClarabelOptionsBuilder::new()
        .allow_almost_solved(true)
        .build()
        .map_err(|e| e.to_string())?;
    let prepared = started.elapsed().as_secs_f64();
    let mut best: Option<CoppJerk> = None;
    for iteration in 1..=SCP_MAX {
        let solved = {
            let (a_lin, mode) = match &best {
                None => (a_ra.as_slice(), LinearizationModeTopp3::Direct),
                Some(b) => (
                    b.profile.a.as_slice(),
                    LinearizationModeTopp3::GivenFeasibleAdaptive(b.profile.b.as_slice()),
                ),
            };
            Topp3ProblemBuilder::new(&mut robot, 0, a_lin, (0.0, 0.0), (0.0, 0.0))
                .with_linearization_mode(mode)
                .build_with_linearization()
                .and_then(|problem| match backend {
                    Topp3Backend::Socp => topp3_socp(&problem, &options),
                    Topp3Backend::Lp => copp::solver::topp3_lp::topp3_lp(&problem, &options),
                })
                .and_then(|profile| {
                    let (t, _) = s_to_t_topp3(grid, profile.as_parts(), 0.0)?;
                    Ok((profile, t))
                })
        };
        match (solved, &best) {
            (Ok((profile, duration)), previous) => {
                let change = previous
                    .as_ref()
                    .map(|p| (p.duration - duration).abs() / duration);
                best = Some(CoppJerk {
                    profile,
                    duration,
                    iterations: iteration,
                    split: (prepared, started.elapsed().as_secs_f64() - prepared),
                });
                if change.is_some_and(|c| c < SCP_TOL) {
                    break;
                }
            }
            (Err(e), None) => return Err(e.to_string()),
            (Err(_), Some(_)) => break,
        }
    }
    best.ok_or_else(|| "no iteration".to_string())
}

/// The largest fraction of each limit used at 1 kHz: torque, velocity, acceleration, jerk
/// (the worst joint and sample).
#[derive(Clone, Copy, Default)]
struct Usage {
    tau: f64,
    qd: f64,
    qdd: f64,
    jerk: f64,
}

impl Usage {
    fn within(&self) -> bool {
        [self.tau, self.qd, self.qdd, self.jerk]
            .iter()
            .all(|&f| f <= 1.0 + LIMIT_TOL)
    }

    fn max(self, o: Usage) -> Usage {
        Usage {
            tau: self.tau.max(o.tau),
            qd: self.qd.max(o.qd),
            qdd: self.qdd.max(o.qdd),
            jerk: self.jerk.max(o.jerk),
        }
    }
}

/// tpj's own measurement of a trajectory at 1 kHz ([`Stats`]): torque by RNEA, velocity,
/// acceleration, and the larger of the analytic and the servo-rate joint jerk.
fn tpj_usage(traj: &Trajectory, case: &Case) -> Usage {
    let st = Stats::measure(traj, &case.limits, Some(&case.jerk), SERVO).expect("stats");
    let worst = |v: &[f64]| v.iter().copied().fold(0.0, f64::max);
    let per =
        |v: &[f64], l: &[f64]| worst(&v.iter().zip(l).map(|(a, b)| a / b).collect::<Vec<_>>());
    Usage {
        tau: worst(&st.peaks.tau_fraction),
        qd: worst(&st.peaks.qd_fraction),
        qdd: per(&st.peaks.qdd_abs, &case.limits.qdd_max),
        jerk: per(&st.jerk_abs, &case.jerk).max(per(&st.peaks.jerk_abs, &case.jerk)),
    }
}

/// Path state (sdot, sddot, sdddot) of copp's TOPP3 profile at `s`, by its own model:
/// between two ordinary grid points sddot is linear in s (so sdot^2 is quadratic and
/// c = sdddot / sdot constant), anchored at the left point except on the last ordinary
/// interval (anchored at the right one); on a stationary end interval, the path jerk is
/// constant (s - s_0 ~ t^3).
fn copp_state(grid: &[f64], p: &Topp3Profile, s: f64) -> (f64, f64, f64) {
    let n = grid.len() - 1;
    let (head, tail) = p.num_stationary;
    let k = grid.partition_point(|&g| g <= s).clamp(1, n) - 1;
    // Constant path jerk j from rest over the distance d to a grid point whose sdot^2 is
    // a: s = j t^3 / 6, reaching it at t = 3 d / sqrt(a); sigma is the distance from rest.
    let stationary = |a: f64, d: f64, sigma: f64| {
        let j = 2.0 * a.powf(1.5) / (9.0 * d * d);
        let t = (6.0 * sigma.max(0.0) / j).cbrt();
        (0.5 * j * t * t, j * t, j)
    };
    if k < head {
        return stationary(p.a[k + 1], grid[k + 1] - grid[0], s - grid[0]);
    }
    if k >= n - tail {
        let (sd, sdd, sddd) = stationary(p.a[k], grid[n] - grid[k], grid[n] - s);
        return (sd, -sdd, sddd);
    }
    let ds = grid[k + 1] - grid[k];
    let c = (p.b[k + 1] - p.b[k]) / ds;
    let (a, b) = if k + 1 == n - tail {
        let back = grid[k + 1] - s;
        (
            p.a[k + 1] - 2.0 * p.b[k + 1] * back + c * back * back,
            p.b[k + 1] - c * back,
        )
    } else {
        let ahead = s - grid[k];
        (
            p.a[k] + 2.0 * p.b[k] * ahead + c * ahead * ahead,
            p.b[k] + c * ahead,
        )
    };
    let sd = a.max(0.0).sqrt();
    (sd, b, c * sd)
}

/// copp's TOPP3 trajectory sampled at 1 kHz (its own `t_to_s_topp3`), checked as tpj's:
/// joint velocity, acceleration and analytic jerk from the path state, torque by RNEA.
fn copp_usage(case: &Case, grid: &[f64], p: &Topp3Profile) -> Result<Usage, String> {
    let (_, t_s) = s_to_t_topp3(grid, p.as_parts(), 0.0).map_err(|e| e.to_string())?;
    let samples = t_to_s_topp3(
        grid,
        p.as_parts(),
        &t_s,
        InterpolationMode::UniformTimeGrid(0.0, SERVO, true),
    )
    .map_err(|e| e.to_string())?;
    let n = case.robot.dof();
    let l = &case.limits;
    let (mut q, mut d1, mut d2, mut d3) = (vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    let (mut qd, mut qdd, mut tau) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    let mut u = Usage::default();
    for &s in &samples {
        if !s.is_finite() {
            return Err(format!("t_to_s_topp3 gave s = {s}"));
        }
        let (sd, sdd, sddd) = copp_state(grid, p, s);
        case.path
            .eval(s, Some(&mut q), Some(&mut d1), Some(&mut d2), Some(&mut d3));
        for j in 0..n {
            qd[j] = d1[j] * sd;
            qdd[j] = d1[j] * sdd + d2[j] * sd * sd;
            let jerk = d1[j] * sddd + 3.0 * d2[j] * sd * sdd + d3[j] * sd * sd * sd;
            u.qd = u.qd.max(qd[j].abs() / l.qd_max[j]);
            u.qdd = u.qdd.max(qdd[j].abs() / l.qdd_max[j]);
            u.jerk = u.jerk.max(jerk.abs() / case.jerk[j]);
        }
        case.robot.inverse_dynamics(&q, &qd, &qdd, &mut tau);
        for ((&t, &lo), &hi) in tau.iter().zip(&l.tau_min).zip(&l.tau_max) {
            u.tau = u.tau.max(tpj_core::metrics::limit_fraction(t, lo, hi));
        }
    }
    Ok(u)
}

/// Wall time of one call of `f`, s. The caller has warmed `f` up. Calls under 20 ms: the
/// median of repeated runs in the quietest of five batches (each at least 10 runs and
/// 50 ms); longer ones: the lower of two runs.
fn seconds(mut f: impl FnMut()) -> f64 {
    let mut once = || {
        let t = Instant::now();
        f();
        t.elapsed().as_secs_f64()
    };
    let first = once();
    if first > 0.02 {
        return first.min(once());
    }
    let mut best = f64::INFINITY;
    for _ in 0..5 {
        let mut times = Vec::new();
        let started = Instant::now();
        while times.len() < 10 || started.elapsed().as_secs_f64() < 0.05 {
            times.push(once());
        }
        times.sort_by(f64::total_cmp);
        best = best.min(times[times.len() / 2]);
    }
    best
}

/// Runs `f`, turning a panic into an error so that one planner failing on one path is
/// counted, not fatal.
fn guarded<T>(f: impl FnOnce() -> Result<T, String>) -> Result<T, String> {
    catch_unwind(AssertUnwindSafe(f)).unwrap_or_else(|p| {
        let what = p
            .downcast_ref::<String>()
            .cloned()
            .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
            .unwrap_or_default();
        Err(format!("panicked: {what}"))
    })
}

/// One planner's result on one path.
#[derive(Clone, Copy)]
struct Run {
    seconds: f64,
    duration: f64,
    usage: Option<Usage>,
    /// copp's TOPP3: SCP solves, and the split of the last timed run (constraints and
    /// TOPP2-RA, solves), s.
    iterations: usize,
    split: (f64, f64),
}

impl Run {
    fn new(seconds: f64, duration: f64) -> Run {
        Run {
            seconds,
            duration,
            usage: None,
            iterations: 0,
            split: (0.0, 0.0),
        }
    }
}

/// Results of one planner over all paths (`None` = failed), with the failures' messages.
struct Column {
    name: &'static str,
    runs: Vec<Option<Run>>,
    errors: Vec<String>,
}

impl Column {
    fn new(name: &'static str) -> Column {
        Column {
            name,
            runs: Vec::new(),
            errors: Vec::new(),
        }
    }

    fn push(&mut self, path: usize, r: Result<Run, String>) {
        match r {
            Ok(run) => self.runs.push(Some(run)),
            Err(e) => {
                self.errors.push(format!("path {path}: {e}"));
                self.runs.push(None);
            }
        }
    }
}

fn median(mut v: Vec<f64>) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    let m = v.len() / 2;
    if v.len() % 2 == 1 {
        v[m]
    } else {
        0.5 * (v[m - 1] + v[m])
    }
}

fn fmt_time(s: f64) -> String {
    if s < 0.1 {
        format!("{:.3} ms", s * 1e3)
    } else {
        format!("{s:.3} s")
    }
}

/// One markdown row comparing tpj's column `a` with copp's column `b` on the paths that
/// `keep` selects: failures of each, then medians over the paths both planned.
fn compare_row(label: &str, a: &Column, b: &Column, keep: &dyn Fn(usize) -> bool) -> String {
    let picked = || (0..a.runs.len()).filter(|&i| keep(i));
    let failed = |c: &Column| picked().filter(|&i| c.runs[i].is_none()).count();
    let both: Vec<(Run, Run)> = picked()
        .filter_map(|i| Some((a.runs[i]?, b.runs[i]?)))
        .collect();
    let col = |f: &dyn Fn(&(Run, Run)) -> f64| median(both.iter().map(f).collect());
    let ratio_t: Vec<f64> = both.iter().map(|(x, y)| x.duration / y.duration).collect();
    let (lo, hi) = ratio_t
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &r| {
            (l.min(r), h.max(r))
        });
    format!(
        "| {label} | {} | {} / {} | {} | {} | {:.1}x | {:.4} s | {:.4} s | {:+.3}% | {:+.3}% .. {:+.3}% |",
        both.len(),
        failed(a),
        failed(b),
        fmt_time(col(&|(x, _)| x.seconds)),
        fmt_time(col(&|(_, y)| y.seconds)),
        col(&|(x, y)| y.seconds / x.seconds),
        col(&|(x, _)| x.duration),
        col(&|(_, y)| y.duration),
        (median(ratio_t) - 1.0) * 100.0,
        (lo - 1.0) * 100.0,
        (hi - 1.0) * 100.0,
    )
}

/// The markdown table of the `count` paths where tpj's column `a` is longest against
/// copp's `b` (T tpj / copp, of the paths both planned), with both times and whether
/// copp's profile keeps every limit at every 1 kHz sample.
fn worst_table(label: &str, a: &Column, b: &Column, cases: &[Case], count: usize) -> String {
    let mut both: Vec<(usize, Run, Run)> = (0..a.runs.len())
        .filter_map(|i| Some((i, a.runs[i]?, b.runs[i]?)))
        .collect();
    both.sort_by(|x, y| (y.1.duration / y.2.duration).total_cmp(&(x.1.duration / x.2.duration)));
    let mut out = format!(
        "{label}, the {count} paths with the largest T tpj / copp:\n\n| path | tpj time | copp \
         time | tpj T | copp T | T tpj / copp - 1 | copp within every limit at 1 kHz |\n\
         |---|---:|---:|---:|---:|---:|---|\n"
    );
    for (i, x, y) in both.iter().take(count) {
        out += &format!(
            "| {} | {} | {} | {:.4} s | {:.4} s | {:+.3}% | {} |\n",
            cases[*i].name,
            fmt_time(x.seconds),
            fmt_time(y.seconds),
            x.duration,
            y.duration,
            (x.duration / y.duration - 1.0) * 100.0,
            y.usage
                .map_or("-", |u| if u.within() { "yes" } else { "no" }),
        );
    }
    out
}

/// One markdown row of the 1 kHz limit check of a jerk-limited column.
fn usage_row(c: &Column) -> String {
    let used: Vec<Usage> = c.runs.iter().flatten().filter_map(|r| r.usage).collect();
    let within = used.iter().filter(|u| u.within()).count();
    let worst = used.iter().fold(Usage::default(), |w, &u| w.max(u));
    let over = |f: &dyn Fn(&Usage) -> f64| used.iter().filter(|u| f(u) > 1.0 + LIMIT_TOL).count();
    format!(
        "| {} | {within} / {} | {:.4} ({}) | {:.4} ({}) | {:.4} ({}) | {:.4} ({}) |",
        c.name,
        used.len(),
        worst.tau,
        over(&|u| u.tau),
        worst.qd,
        over(&|u| u.qd),
        worst.qdd,
        over(&|u| u.qdd),
        worst.jerk,
        over(&|u| u.jerk),
    )
}

#[derive(clap::Parser)]
struct Args {
    /// Number of paths (random ones; with --corpus, the first of the corpus' cases).
    #[arg(long, default_value_t = 56)]
    paths: usize,
    /// Grid points.
    #[arg(long, default_value_t = 500)]
    grid: usize,
    /// TOPP3-LP as well as TOPP3-SOCP.
    #[arg(long)]
    lp: bool,
    /// The robustness corpus' paths instead of random ones, and the convex reference.
    #[arg(long)]
    corpus: bool,
    /// With --corpus: only this half (tuning or held-out).
    #[arg(long)]
    half: Option<String>,
    /// `cargo bench` passes this; ignored.
    #[arg(long, hide = true)]
    bench: bool,
}

/// Threads of this process (Linux), to show that every call ran on one.
fn threads() -> Option<usize> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("Threads:"))?;
    line["Threads:".len()..].trim().parse().ok()
}

#[expect(
    clippy::too_many_lines,
    reason = "the report's tables, one after the other"
)]
fn main() {
    let args = <Args as clap::Parser>::parse();
    let n = args.grid.max(10);
    let cases = if args.corpus {
        corpus_cases(args.paths, n, args.half.as_deref())
    } else {
        cases(args.paths.max(1))
    };
    let started = Instant::now();
    let mut torque = Column::new("tpj Torque");
    let mut ra = Column::new("copp TOPP2-RA");
    let mut jerk = Column::new("tpj Jerk");
    let mut socp = Column::new("copp TOPP3-SOCP");
    let mut lp = Column::new("copp TOPP3-LP");
    let mut reference = Column::new("tpj JerkConvex");
    let mut max_threads = threads().unwrap_or(0);
    for (i, case) in cases.iter().enumerate() {
        // tpj's own grid, handed to copp as it is.
        let grid = PathConstraints::build(&case.robot, &case.path, &case.limits, n)
            .expect("grid")
            .grid()
            .to_vec();
        let plan_tpj = |options: &PlanOptions| {
            tpj_core::plan(&case.robot, &case.path, options).map_err(|e| e.to_string())
        };

        let options = tpj_options(case, Method::Torque, n);
        torque.push(
            i,
            guarded(|| {
                let traj = plan_tpj(&options)?;
                let seconds = seconds(|| {
                    std::hint::black_box(plan_tpj(&options).ok());
                });
                Ok(Run::new(seconds, traj.duration()))
            }),
        );
        ra.push(
            i,
            guarded(|| {
                let plan = || copp_topp2(&copp_robot(case, &grid, false)?, n);
                let a = plan()?;
                let (duration, _) = s_to_t_topp2(&grid, &a, 0.0).map_err(|e| e.to_string())?;
                let seconds = seconds(|| {
                    std::hint::black_box(plan().ok());
                });
                Ok(Run::new(seconds, duration))
            }),
        );

        let options = tpj_options(case, Method::Jerk, n);
        jerk.push(
            i,
            guarded(|| {
                let traj = plan_tpj(&options)?;
                let seconds = seconds(|| {
                    std::hint::black_box(plan_tpj(&options).ok());
                });
                Ok(Run {
                    usage: Some(tpj_usage(&traj, case)),
                    ..Run::new(seconds, traj.duration())
                })
            }),
        );
        let third = |column: &mut Column, backend| {
            column.push(
                i,
                guarded(|| {
                    let r = copp_topp3(case, &grid, backend)?;
                    let mut split = (0.0, 0.0);
                    let seconds = seconds(|| {
                        if let Ok(again) = copp_topp3(case, &grid, backend) {
                            split = again.split;
                        }
                    });
                    Ok(Run {
                        usage: Some(copp_usage(case, &grid, &r.profile)?),
                        iterations: r.iterations,
                        split,
                        ..Run::new(seconds, r.duration)
                    })
                }),
            )
        };
        third(&mut socp, Topp3Backend::Socp);
        if args.corpus {
            let options = tpj_options(case, Method::JerkConvex, n);
            reference.push(
                i,
                guarded(|| {
                    let started = Instant::now();
                    let traj = plan_tpj(&options)?;
                    Ok(Run {
                        usage: Some(tpj_usage(&traj, case)),
                        ..Run::new(started.elapsed().as_secs_f64(), traj.duration())
                    })
                }),
            );
        }
        if args.lp {
            third(&mut lp, Topp3Backend::Lp);
        }
        max_threads = max_threads.max(threads().unwrap_or(0));
        eprintln!(
            "path {i:2} ({}, {} waypoints{}): done at {:.0} s",
            case.robot_name,
            case.path.breaks().len(),
            if case.accelerations {
                ", acceleration limits"
            } else {
                ""
            },
            started.elapsed().as_secs_f64()
        );
    }

    let with_acc = cases.iter().filter(|c| c.accelerations).count();
    let mut robots: Vec<&str> = cases.iter().map(|c| c.robot_name.as_str()).collect();
    robots.sort_unstable();
    robots.dedup();
    let (date, machine) = tpj_corpus::run_stamp();
    println!(
        "tpj vs copp {} on {date}, {machine}: {} {} paths ({}; {with_acc} of them with \
         acceleration limits), N = {n} grid points, jerk limit {JERK_MAX} rad/s^3 per joint",
        copp_version(),
        cases.len(),
        if args.corpus { "corpus" } else { "random" },
        robots.join(", "),
    );
    println!();
    let mut pairs = vec![
        ("Torque vs TOPP2-RA", &torque, &ra),
        ("Jerk vs TOPP3-SOCP", &jerk, &socp),
    ];
    if args.lp {
        pairs.push(("Jerk vs TOPP3-LP", &jerk, &lp));
    }
    if args.corpus {
        pairs.push(("JerkConvex vs TOPP3-SOCP", &reference, &socp));
    }
    let header = "| tpj vs copp | paths | failures tpj / copp | tpj time | copp time | copp time / tpj time | tpj T | copp T | T tpj / copp - 1 | range |\n|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|";
    println!("{header}");
    for (label, a, b) in &pairs {
        println!("{}", compare_row(label, a, b, &|_| true));
    }
    println!();
    println!(
        "Times per call, T = trajectory duration; medians (of times, durations and per-path \
         ratios) over the paths both planned."
    );
    println!();
    println!("By robot and limits:");
    println!();
    println!("{header}");
    for (label, a, b) in &pairs {
        for &robot in &robots {
            for acc in [false, true] {
                let keep = |i: usize| cases[i].robot_name == robot && cases[i].accelerations == acc;
                if (0..cases.len()).any(keep) {
                    let limits = if acc { "with qdd limits" } else { "torque" };
                    let label = format!("{label}, {robot}, {limits}");
                    println!("{}", compare_row(&label, a, b, &keep));
                }
            }
        }
    }
    println!();
    println!(
        "| jerk-limited, sampled at 1 kHz | within all limits | peak torque / limit (paths over) | peak velocity | peak acceleration | peak jerk |"
    );
    println!("|---|---:|---:|---:|---:|---:|");
    let mut thirds = vec![&jerk, &socp];
    if args.lp {
        thirds.push(&lp);
    }
    if args.corpus {
        thirds.push(&reference);
    }
    for c in &thirds {
        println!("{}", usage_row(c));
    }
    println!();
    for (label, a, b) in pairs.iter().skip(1) {
        println!("{}", worst_table(label, a, b, &cases, 10));
    }
    for c in thirds.iter().skip(1).filter(|c| c.name.starts_with("copp")) {
        let runs: Vec<&Run> = c.runs.iter().flatten().collect();
        let med = |f: &dyn Fn(&Run) -> f64| median(runs.iter().map(|r| f(r)).collect());
        println!(
            "{}: median {} SCP solves per plan (stopping at a change of T below {SCP_TOL:e}, at \
             most {SCP_MAX}); of its time, constraints and TOPP2-RA {}, the solves {} ({} per solve)",
            c.name,
            med(&|r| r.iterations as f64),
            fmt_time(med(&|r| r.split.0)),
            fmt_time(med(&|r| r.split.1)),
            fmt_time(med(&|r| r.split.1 / r.iterations.max(1) as f64)),
        );
    }
    for c in [&torque, &ra, &jerk, &socp, &lp, &reference] {
        for e in &c.errors {
            println!("{} failed on {e}", c.name);
        }
    }
    println!();
    println!(
        "Threads in the process: at most {max_threads}. Whole run: {:.0} s.",
        started.elapsed().as_secs_f64()
    );
}

/// The copp version this bench was built against (from Cargo's lock file).
fn copp_version() -> String {
    let lock = std::fs::read_to_string(format!("{ROOT}/Cargo.lock")).unwrap_or_default();
    let mut lines = lock.lines();
    while let Some(l) = lines.next() {
        if l == "name = \"copp\""
            && let Some(v) = lines.next().and_then(|v| v.strip_prefix("version = "))
        {
            return v.trim_matches('"').to_string();
        }
    }
    "(version unknown)".to_string()
}
