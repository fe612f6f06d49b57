//! The convex reference of the jerk-limited problem ("TOPP3" by sequential convex
//! programming): the yardstick that the fast planner of [`crate::jerk`] is measured
//! against. Each iteration is one convex subproblem, solved by the banded interior-point
//! method of `jerk::interior` (private) in time linear in the number of grid points.
//!
//! # Discretization
//!
//! On the grid s_0 < ... < s_{N-1} of a [`PathConstraints`], the variables are x_i = sdot^2
//! and u_i = sddot at the grid points, u piecewise linear in s, so that (exactly, for
//! linear u, since dx/ds = 2u)
//!
//! ```text
//! x_{i+1} = x_i + Δ_i (u_i + u_{i+1}),   Δ_i = s_{i+1} - s_i.
//! ```
//!
//! At every grid point the torque and acceleration rows hold, lo <= a_i u_i + b_i x_i + c_i
//! <= hi (the coefficients of the [`PathConstraints`], Coulomb friction included as
//! there), and 0 <= x_i, x_i / x_max_i <= 1 (the velocity limits). Unlike the
//! torque-only planners, nothing is imposed on these rows *between* grid points, so with
//! a jerk limit out of reach the result may be slightly (~0.5 % at N = 150) faster than
//! [`crate::topp::convex_min_time`].
//!
//! Joint jerk (Eq. 9) is qddd_j = q'''_j sd^3 + 3 q''_j sd sdd + q'_j sddd with
//! sddd = sd du/ds, i.e.
//!
//! ```text
//! qddd_j = sqrt(x) L_j,   L_j = q'''_j x + 3 q''_j u + q'_j du/ds,
//! ```
//!
//! limited at the sample points of [`JerkPoints`] (q', q'', q''' from [`Path::eval`]
//! there). The default, [`JerkPoints::Segments`], limits the jerk of the
//! piecewise-linear-u motion itself wherever it can peak: on every segment with its own
//! du/ds = (u_{i+1} - u_i) / Δ_i, at both of its grid points, at its midpoint (x_m = x_i +
//! Δ_i (3 u_i + u_{i+1}) / 4, u_m = (u_i + u_{i+1}) / 2, exact for linear u) and on both
//! sides of every path breakpoint inside it (where a spline's q''' jumps; x and u there
//! from the same exact relations). Sampled 20 times per segment, the result's own motion
//! is then within the jerk limit everywhere on the shipped paths (peak 1.000).
//! [`JerkPoints::Midpoints`] (the earlier default) samples the midpoints and every grid
//! point with the central difference of u instead: the jump of du/ds at a grid point is
//! invisible to it, and its results exceed the jerk limit between its samples by 20-30% on
//! the quintic splines and by 50-100% on the cubic ones (where it is also blind to the
//! breakpoints), for durations 0.1-0.9% shorter. [`JerkPoints::SegmentEnds`] samples only
//! both grid points of every segment (first order).
//!
//! # Rest ends
//!
//! Boundary: x_0 = x_start, x_{N-1} = x_end, u_0 = u_{N-1} = 0 (zero path acceleration at
//! both ends: where q' != 0 at an end, as for the default waypoint splines, a jump of sddot
//! there would be a jump of the joint accelerations q' sddot).
//!
//! From rest with q' != 0 the jerk limit bounds the path jerk itself, sddd <= J / |q'|,
//! and the optimal start is s ~ t^3: sddot ~ s^(1/3), x ~ s^(4/3), which linear u resolves
//! badly (du/ds is unbounded at s = 0, and the trapezoidal segment time is a third too
//! short): with linear u everywhere the durations still drift by 2-4 % between N = 200
//! and N = 4000. So by default ([`ConvexJerkOptions::cubic_rest_ends`]) the segment next
//! to such a rest end is that constant-path-jerk start: u = u_1 (s / Δ_0)^(1/3), hence
//! x_1 = 3/2 Δ_0 u_1, segment time 3 Δ_0 / sqrt(x_1), path jerk sqrt(x_1) u_1 / (3 Δ_0)
//! (joint jerk q' times it at s_0, and du/ds = u_1 / (3 Δ_0) at s_1), and its mirror image
//! at a rest end. The durations then converge with N (`industrial6_short`: 0.55808,
//! 0.55894, 0.55896 s at N = 100, 500, 1000; `industrial6_fig6`: 3.8153, 3.8147 s at
//! N = 500, 1000) as long as the jerk limit binds at the rest ends,
//! which [`ConvexJerk::rest_jerk_ratio`] reports (1 = binding). When it does not (a jerk
//! limit far out of reach, e.g. 5000 rad/s^3 at N <= 500 on the shipped short paths), the
//! model spreads a ramp that should be shorter over the whole end segment and is slow by
//! up to the time of that segment (+8 % at N = 100 with J = 1e9, decaying like
//! sqrt(Δ)); linear u (`cubic_rest_ends = false`) is as slow there.
//!
//! At a rest end where the path itself is stationary (every |q'_j| below [`STATIONARY`]
//! times the largest |q'| on the grid, as for a waypoint spline with q' = q'' = 0 at its
//! ends), the joint accelerations q'' x + q' u and jerks vanish whatever u is: u is left
//! free there and the end segment is linear.
//!
//! # Sequential convex programming (convex-concave procedure)
//!
//! |qddd_j| <= J_j is |L_j| <= J_j x^{-1/2}: not convex, but its right-hand side is a
//! *convex* function of x. Around the previous iterate (x̂ at the sample) it is replaced by
//! its tangent, which lies below it for every x > 0:
//!
//! ```text
//! |L_j| <= J_j x̂^{-1/2} (3/2 - x / (2 x̂))      (<= J_j x^{-1/2}),
//! ```
//!
//! two linear inequalities, written scaled as `± (sqrt(x̂) / J) L + x / (2 x̂) <= 3/2`.
//! Hence
//!
//! - every iterate satisfies the discrete jerk limit exactly (up to the solver
//!   tolerance), not only at convergence: the linearization is an *inner* approximation;
//! - the previous iterate is feasible for the next subproblem (the tangent is exact at
//!   x̂), so the durations never increase from the second iterate on, and the limit is a
//!   KKT point of the discrete nonconvex problem;
//! - it carries its own trust region: the bound vanishes at x = 3 x̂, so x grows at most
//!   threefold per iteration at a jerk sample. No further damping is needed.
//!
//! The first linearization point is the torque-limited reachability profile
//! ([`crate::topp::reachability`]), an upper bound of every feasible x, and from rest to
//! rest at most the motion under the uniform path jerk alone (the path jerk that the
//! tightest jerk limit allows where the path moves fastest in s, +j, -j, -j, +j for a
//! quarter of the time each): where the jerk limit dominates, the reachability profile
//! is up to hundreds of times too fast in x, the first subproblem's tangent at it is far
//! below J x^{-1/2} at the solution, and the iterates then climb to it at most threefold
//! in x per iteration (eight subproblems on a 0.13 s move whose torque-only duration is
//! 5.5 ms, two with the cap). x̂ is floored at [`X_HAT_FLOOR`] times its maximum. The
//! iteration stops once the next subproblem cannot shorten the duration by more than
//! [`ConvexJerkOptions::tolerance`] (relative): from the second subproblem on, its
//! interior-point solve stops as soon as its lower bound on the optimum (by convexity:
//! the duality gap and the dual residual over the range the rows allow each variable)
//! shows that, and the last iterate is the result; a subproblem solved to the end within
//! the tolerance of the last iterate also ends the iteration. The first subproblem is
//! solved loosely ([`ConvexJerkOptions::first_gap`]): its optimum is only the next
//! linearization point.
//!
//! # Objective
//!
//! Minimum time, as in the torque-only SOCP of `crate::topp`: minimize
//! sum_i 2 Δ_i / (sqrt(x_i) + sqrt(x_{i+1})) (3 Δ_i on a cubic end segment), a convex
//! function of x. That is the exact time of a constant-sddot segment, and a second-order
//! approximation for linear u; the reported durations are that sum for the result
//! ([`ConvexJerk::duration`]).

use crate::Path;
use crate::constraints::PathConstraints;
use crate::error::{Error, LimitKind, Result};
use crate::path::BREAK_NUDGE;
use crate::topp::convex::Rows;
use crate::topp::{self, DEG_TOL, Profile};

use super::bounding_rows::bounding_rows;
use super::interior::{self, Subproblem};
use super::rest_to_rest::RestToRest;

/// Where x̂ is below this fraction of its largest value it is raised to it before the
/// jerk rows are linearized (the tangent stays an inner approximation, see the module
/// docs).
pub const X_HAT_FLOOR: f64 = 1e-9;

/// A rest end whose largest |q'_j| is below this fraction of the largest |q'| on the grid
/// is stationary: u is free there (module docs).
pub const STATIONARY: f64 = 1e-9;

/// Where the joint jerk is limited (module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum JerkPoints {
    /// The motion's own jerk where it can peak: at both grid points of every segment and
    /// at its midpoint, with the segment's du/ds, and on both sides of every path
    /// breakpoint inside a segment (where a spline's q''' jumps).
    #[default]
    Segments,
    /// At every segment midpoint (with the segment's du/ds) and at every grid point (with
    /// the mean of the slopes on both sides, the central difference of u): second order in
    /// the grid spacing, but blind to the jump of du/ds at a grid point.
    Midpoints,
    /// At both grid points of every segment, with the segment's du/ds: first order.
    SegmentEnds,
}

/// Options of [`solve_with`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ConvexJerkOptions {
    /// Most subproblems solved (>= 1).
    pub max_iterations: usize,
    /// Converged when |T_k - T_{k-1}| <= tolerance * T_k between two iterates.
    pub tolerance: f64,
    /// Where the jerk is limited.
    pub jerk_points: JerkPoints,
    /// Model the segment next to a rest end where the path moves (q' != 0) as the
    /// constant-path-jerk start s ~ t^3 (module docs); `false`: linear u there as
    /// everywhere else.
    pub cubic_rest_ends: bool,
    /// How far each subproblem is solved: its duality gap relative to its duration. The
    /// default, 1e-6, is a hundredth of the default `tolerance`. Measured with
    /// `solve_with` on each of the 162 cases of the corpus's tuning half (2026-12-24),
    /// `first_gap` equal to it: the Newton iterations summed read 12,912 with 1e-8,
    /// 12,111 with 1e-7, 11,406 with 1e-6 and 10,626 with 1e-5, the durations within 2e-5,
    /// 5e-7 and 5e-6 above those of 1e-8 (and up to 1e-4 below: a stop one subproblem
    /// later).
    pub gap: f64,
    /// How far the first subproblem is solved (its duality gap relative to its duration,
    /// at least `gap`): its optimum is no result, only the point the next linearization
    /// is taken at. The default, 1e-3, is ten times the default `tolerance`. In the same
    /// runs, with `gap` 1e-6, the first subproblems' Newton iterations summed 4,484 with
    /// 1e-6, 3,942 with 1e-4, 3,636 with 1e-3 and 3,180 with 1e-2 (on every row; the later
    /// ones, on about 40% of the rows, 6,922, 6,879, 6,891 and 7,207), the durations within
    /// 2e-5, 8e-5 and 5e-3 above those of 1e-6.
    pub first_gap: f64,
    /// Stop a subproblem as soon as its lower bound shows that it cannot shorten the last
    /// iterate by more than `tolerance` (module docs); `false`: every subproblem is solved
    /// to `gap`, and the sequence stops when two solved iterates differ by less than
    /// `tolerance`. In the same runs (1e-6, 1e-3) 42 of the 162 sequences ended at a
    /// certificate.
    pub certify: bool,
}

impl Default for ConvexJerkOptions {
    fn default() -> Self {
        ConvexJerkOptions {
            max_iterations: 30,
            tolerance: 1e-4,
            jerk_points: JerkPoints::default(),
            cubic_rest_ends: true,
            gap: 1e-6,
            first_gap: 1e-3,
            certify: true,
        }
    }
}

impl ConvexJerkOptions {
    /// The error of options out of range (named "options").
    fn check(&self) -> Result<()> {
        if self.max_iterations == 0
            || self.tolerance.is_nan()
            || self.tolerance < 0.0
            || !(self.gap.is_finite() && self.gap > 0.0)
            || !(self.first_gap.is_finite() && self.first_gap > 0.0)
        {
            return Err(Error::invalid(
                "options",
                format!(
                    "max_iterations must be >= 1, tolerance >= 0 and gap and first_gap finite \
                     and > 0, got {self:?}"
                ),
            ));
        }
        Ok(())
    }
}

/// The result of the sequential convex programme.
#[derive(Debug, Clone, PartialEq)]
pub struct ConvexJerk {
    /// The last iterate: x at the grid points, u per segment = the average of the two grid
    /// values (so x_{i+1} = x_i + 2 Δ_i u_i as in every [`Profile`]), except on a cubic
    /// end segment, where it is the u of that relation.
    pub profile: Profile,
    /// sddot at the grid points (piecewise linear in s), length N.
    pub u_grid: Vec<f64>,
    /// Subproblems solved: those of [`ConvexJerk::durations`] and, when the last one only
    /// showed that it could not improve on them, that one.
    pub iterations: usize,
    /// The duration ([`ConvexJerk::duration`]) of each iterate, s.
    pub durations: Vec<f64>,
    /// Iterations (Newton matrices factored) of the interior-point method in each
    /// subproblem.
    pub newton_iterations: Vec<usize>,
    /// Whether the sequence converged: its last subproblem could not shorten the last
    /// iterate by more than the tolerance (relative), shown by its lower bound or by its
    /// solution.
    pub converged: bool,
    /// Duration of the torque-limited reachability profile, s.
    pub torque_duration: f64,
    /// At a cubic rest end (start, end; `None` elsewhere): the joint jerk there, the
    /// largest |q'_j| times the constant path jerk of the end segment, as a fraction of
    /// J_j. 1 when the jerk limit binds right from rest (the cubic model is then the exact
    /// optimal start); well below 1 when the limit is out of reach there, and the model,
    /// which spreads the ramp of sddot over the whole segment, is slower than the
    /// discretized optimum (module docs).
    pub rest_jerk_ratio: [Option<f64>; 2],
    /// Whether the first and the last segment are cubic rest ends ([`Segment`]).
    cubic_ends: [bool; 2],
}

impl ConvexJerk {
    /// (x, u) of the result's own motion at s (clamped to the grid): u linear between
    /// the grid values `u_grid` and x = x_i + 2 ∫ u ds quadratic on each segment, except
    /// on a cubic rest end, where u ~ (distance to the end)^(1/3) and x ~ that^(4/3).
    /// Unlike x linear between grid points, its u is continuous, and its du/ds and hence
    /// its jerk are those the jerk rows bound.
    pub fn at(&self, s: f64) -> (f64, f64) {
        let (grid, x, u) = (&self.profile.s, &self.profile.x, &self.u_grid);
        let n = grid.len();
        let i = grid.partition_point(|&g| g <= s).clamp(1, n - 1) - 1;
        let d = grid[i + 1] - grid[i];
        let r = ((s - grid[i]) / d).clamp(0.0, 1.0);
        if i == 0 && self.cubic_ends[0] {
            return (x[1] * r.powf(4.0 / 3.0), u[1] * r.cbrt());
        }
        if i == n - 2 && self.cubic_ends[1] {
            let q = 1.0 - r;
            return (x[n - 2] * q.powf(4.0 / 3.0), u[n - 2] * q.cbrt());
        }
        let ds = r * d;
        let du = u[i + 1] - u[i];
        let xs = x[i] + 2.0 * ds * (u[i] + 0.5 * du * r);
        (xs.max(0.0), u[i] + du * r)
    }

    /// Duration of the result, s: [`Profile::duration`], with the exact time 3 Δ / sqrt(x)
    /// (rather than 2 Δ / sqrt(x)) of a cubic end segment.
    pub fn duration(&self) -> f64 {
        self.durations[self.durations.len() - 1]
    }
}

/// [`solve_with`] with the default options (at most 30 iterations, 1e-4 relative, gap 1e-6,
/// the first subproblem's 1e-3, [`JerkPoints::Segments`], cubic rest ends).
pub fn solve(
    pc: &PathConstraints,
    path: &Path,
    jerk_max: &[f64],
    x_start: f64,
    x_end: f64,
) -> Result<ConvexJerk> {
    solve_with(
        pc,
        path,
        jerk_max,
        x_start,
        x_end,
        &ConvexJerkOptions::default(),
    )
}

/// The minimum-time profile on the grid of `pc` (built from `path`) under its torque,
/// velocity and acceleration rows and the joint jerk limits `jerk_max` (rad/s^3, one per
/// joint, > 0, `+inf` = none), from squared path velocity `x_start` to `x_end`, by
/// sequential convex programming (module docs).
///
/// Not converging within `options.max_iterations` is not an error: see
/// [`ConvexJerk::converged`]. Errors: [`Error::InvalidArgument`] (lengths, limits, end
/// values, fewer than 4 grid points, options); [`Error::Infeasible`] when the
/// torque-limited problem already is (from [`topp::reachability`], naming the grid point
/// and joint), for a row that no u and x can meet, or when a subproblem has no strictly
/// feasible point (naming the grid point of the row where that shows); [`Error::Solver`]
/// when the interior-point method fails numerically.
pub fn solve_with(
    pc: &PathConstraints,
    path: &Path,
    jerk_max: &[f64],
    x_start: f64,
    x_end: f64,
    options: &ConvexJerkOptions,
) -> Result<ConvexJerk> {
    check_inputs(pc, path, jerk_max, x_start, x_end)?;
    let n = pc.num_points();
    options.check()?;
    let base = topp::reachability(pc, x_start, x_end)?;
    let torque_duration = base.duration();
    let ends = end_kinds(pc, path, x_start, x_end, options.cubic_rest_ends);
    let model = Model { ends, n };
    let static_rows = StaticRows::new(pc, &model, x_start, x_end)?;
    let samples = jerk_samples(pc, path, &model, options.jerk_points);
    let time = model.segment_times(pc.grid());
    let rest_to_rest = (x_start == 0.0 && x_end == 0.0)
        .then(|| RestToRest::along(path, pc.grid(), jerk_max))
        .filter(|motion| motion.duration() > 0.0 && motion.duration().is_finite());
    let mut z_hat = first_point(&base, rest_to_rest.as_ref());
    let mut durations: Vec<f64> = Vec::new();
    let mut newton_iterations = Vec::new();
    let mut converged = false;
    let mut last = None;
    // The last subproblem's multipliers: the next one's start with the last iterate.
    let mut multipliers = None;
    for _ in 0..options.max_iterations {
        let inequalities = static_rows.with_jerk(&samples, jerk_max, &z_hat);
        let subproblem = Subproblem {
            n,
            time: &time,
            equalities: &static_rows.zero,
            inequalities: &inequalities,
        };
        // From the second iteration on the start is the last iterate, feasible for this
        // subproblem (module docs).
        let settings = interior::Settings {
            gap: if durations.is_empty() {
                options.gap.max(options.first_gap)
            } else {
                options.gap
            },
            screen: !durations.is_empty(),
            certify: durations
                .last()
                .filter(|_| options.certify)
                .map(|t| t * (1.0 - options.tolerance)),
        };
        let solution = interior::solve(&subproblem, &z_hat, multipliers.as_ref(), settings)
            .map_err(|f| subproblem_failed(pc, &static_rows, &f))?;
        newton_iterations.push(solution.iterations);
        if solution.certified {
            converged = true;
            break;
        }
        multipliers = Some(solution.multipliers);
        let z = solution.v;
        let (profile, u_grid, duration) = extract(pc, &model, &z, x_start, x_end);
        if let Some(&prev) = durations.last() {
            converged = (duration - prev).abs() <= options.tolerance * duration;
        }
        durations.push(duration);
        z_hat = z;
        last = Some((profile, u_grid));
        if converged {
            break;
        }
    }
    let (profile, u_grid) = last.expect("max_iterations >= 1");
    let rest_jerk_ratio = rest_jerk_ratios(pc, path, &model, jerk_max, &profile.x, &u_grid);
    Ok(ConvexJerk {
        profile,
        u_grid,
        iterations: newton_iterations.len(),
        durations,
        newton_iterations,
        converged,
        torque_duration,
        rest_jerk_ratio,
        cubic_ends: [
            model.segment(0) != Segment::Linear,
            model.segment(n - 2) != Segment::Linear,
        ],
    })
}

/// The argument errors of [`solve_with`] (lengths, limits, end values, grid points).
fn check_inputs(
    pc: &PathConstraints,
    path: &Path,
    jerk_max: &[f64],
    x_start: f64,
    x_end: f64,
) -> Result<()> {
    let n = pc.num_points();
    let dof = pc.dof();
    if path.dof() != dof {
        return Err(Error::invalid(
            "path",
            format!("has {} joints, the constraints {dof}", path.dof()),
        ));
    }
    crate::validate::length("jerk_max", jerk_max, dof)?;
    if let Some(j) = jerk_max.iter().position(|v| v.is_nan() || *v <= 0.0) {
        return Err(Error::invalid(
            format!("jerk_max[{j}]"),
            format!("must be > 0, got {}", jerk_max[j]),
        ));
    }
    for (name, v) in [("x_start", x_start), ("x_end", x_end)] {
        if !(v.is_finite() && v >= 0.0) {
            return Err(Error::invalid(
                name,
                format!("must be finite and >= 0, got {v}"),
            ));
        }
    }
    if n < 4 {
        return Err(Error::invalid(
            "grid_points",
            format!("the jerk-limited convex reference needs >= 4, got {n}"),
        ));
    }
    Ok(())
}

/// Variables per grid point, interleaved so the Newton systems are banded: x_i, u_i
/// (the layout of [`interior`]).
const VARS: usize = 2;
fn col_x(i: usize) -> usize {
    VARS * i
}
fn col_u(i: usize) -> usize {
    VARS * i + 1
}

/// The error of a subproblem the interior-point method could not solve: infeasible at the
/// grid point of the first row without an interior, a solver failure otherwise.
fn subproblem_failed(
    pc: &PathConstraints,
    rows: &StaticRows,
    failure: &interior::Failure,
) -> Error {
    match failure {
        interior::Failure::NoInteriorPoint { row } => {
            // The static rows come first; each names its grid point.
            let point = rows.nonneg_point.get(*row).copied();
            let i = point.unwrap_or(0);
            Error::Infeasible {
                grid_point: i,
                s: pc.grid()[i],
                joint: None,
                limit: None,
                detail: match point {
                    Some(_) => format!(
                        "the jerk-limited subproblem has no strictly feasible point: row {row} \
                         (a torque, acceleration or velocity limit at grid point {i}) is \
                         violated even near rest"
                    ),
                    None => format!(
                        "the jerk-limited subproblem has no strictly feasible point: jerk \
                         row {row} is violated even near rest"
                    ),
                },
            }
        }
        interior::Failure::Numerical { detail } => Error::Solver {
            solver: "interior-point",
            detail: detail.clone(),
        },
    }
}

/// A linear expression in the variables: (column, coefficient) pairs, columns distinct.
type Terms = Vec<(usize, f64)>;

fn eval_terms(terms: &[(usize, f64)], z: &[f64]) -> f64 {
    terms.iter().map(|&(c, v)| v * z[c]).sum()
}

/// Adds `w * terms` into `acc`, merging equal columns.
fn add_terms(acc: &mut Terms, w: f64, terms: &[(usize, f64)]) {
    for &(c, v) in terms {
        match acc.iter_mut().find(|(col, _)| *col == c) {
            Some(entry) => entry.1 += w * v,
            None => acc.push((c, w * v)),
        }
    }
}

/// How an end of the path is treated (module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum End {
    /// x > 0 there: u = 0, linear u next to it.
    Moving,
    /// Rest where the path is stationary: u free, linear u next to it.
    Stationary,
    /// Rest where the path moves: u = 0, linear u next to it.
    Linear,
    /// Rest where the path moves: u = 0, the constant-path-jerk start next to it.
    Cubic,
}

/// The model of u on one segment.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Segment {
    /// u linear in s.
    Linear,
    /// Segment 0 after a cubic rest start: u = u_1 (s / Δ)^(1/3), x = x_1 (s / Δ)^(4/3).
    CubicStart,
    /// Segment N-2 before a cubic rest end, the mirror image.
    CubicEnd,
}

/// The treatment of both ends on N grid points.
struct Model {
    ends: [End; 2],
    n: usize,
}

impl Model {
    fn segment(&self, i: usize) -> Segment {
        if i == 0 && self.ends[0] == End::Cubic {
            Segment::CubicStart
        } else if i == self.n - 2 && self.ends[1] == End::Cubic {
            Segment::CubicEnd
        } else {
            Segment::Linear
        }
    }

    /// Whether x is fixed to 0 at grid point `p`.
    fn at_rest(&self, p: usize) -> bool {
        (p == 0 && self.ends[0] != End::Moving) || (p == self.n - 1 && self.ends[1] != End::Moving)
    }

    /// Segment time = factor Δ / (sqrt(x_i) + sqrt(x_{i+1})).
    fn time_factor(&self, i: usize) -> f64 {
        match self.segment(i) {
            Segment::Linear => 2.0,
            _ => 3.0,
        }
    }

    /// factor Δ_i of every segment of `grid`: the c_i of the subproblems' objective.
    fn segment_times(&self, grid: &[f64]) -> Vec<f64> {
        (0..self.n - 1)
            .map(|i| self.time_factor(i) * (grid[i + 1] - grid[i]))
            .collect()
    }
}

/// The first linearization point as a variable vector: at each grid point the slower of
/// the reachability profile `base` (u at a grid point the average of its segments' u)
/// and, from rest to rest, the motion under the uniform path jerk (`x` and `u` of
/// `rest_to_rest` there). It is also the first start point (the interior-point method
/// scales it into the interior).
fn first_point(base: &Profile, rest_to_rest: Option<&RestToRest>) -> Vec<f64> {
    let n = base.x.len();
    let mut z = vec![0.0; VARS * n];
    for i in 0..n {
        z[col_x(i)] = base.x[i];
        if i > 0 && i < n - 1 {
            z[col_u(i)] = 0.5 * (base.u[i - 1] + base.u[i]);
        }
        if let Some(motion) = rest_to_rest {
            let (x, u) = motion.at(base.s[i] - base.s[0]);
            if x < base.x[i] {
                z[col_x(i)] = x;
                z[col_u(i)] = u;
            }
        }
    }
    z
}

/// The treatment of the start and the end ([`End`]): rest ends where the path is
/// stationary ([`STATIONARY`]) leave u free.
fn end_kinds(pc: &PathConstraints, path: &Path, x_start: f64, x_end: f64, cubic: bool) -> [End; 2] {
    let mut dq = vec![0.0; pc.dof()];
    let speeds: Vec<f64> = pc
        .grid()
        .iter()
        .map(|&s| {
            path.eval(s, None, Some(&mut dq), None, None);
            dq.iter().fold(0.0_f64, |m, v| m.max(v.abs()))
        })
        .collect();
    let scale = speeds.iter().fold(0.0_f64, |m, &v| m.max(v));
    let kind = |x: f64, speed: f64| {
        if x > 0.0 {
            End::Moving
        } else if speed <= STATIONARY * scale {
            End::Stationary
        } else if cubic {
            End::Cubic
        } else {
            End::Linear
        }
    };
    [
        kind(x_start, speeds[0]),
        kind(x_end, speeds[speeds.len() - 1]),
    ]
}

/// One place where the joint jerk sqrt(x) (q''' x + 3 q'' u + q' du/ds) is limited: x, u
/// and du/ds there as linear expressions, and the path derivatives there.
struct Sample {
    x: Terms,
    u: Terms,
    slope: Terms,
    /// q', q'', q''' per joint.
    dq: Vec<f64>,
    ddq: Vec<f64>,
    dddq: Vec<f64>,
}

/// du/ds on segment `i` next to its grid point `i + side` (side 0 or 1), in the model of
/// the segment. (Next to the rest end of a cubic segment du/ds is unbounded; its jerk
/// sample is [`rest_sample`].)
fn end_slope(model: &Model, grid: &[f64], i: usize, side: usize) -> Terms {
    let d = grid[i + 1] - grid[i];
    match (model.segment(i), side) {
        (Segment::CubicStart, _) => vec![(col_u(i + 1), 1.0 / (3.0 * d))],
        (Segment::CubicEnd, _) => vec![(col_u(i), -1.0 / (3.0 * d))],
        _ => vec![(col_u(i), -1.0 / d), (col_u(i + 1), 1.0 / d)],
    }
}

/// The jerk at the rest end of cubic segment `i`: there sd = 0 and the path jerk is the
/// constant sqrt(x) |u| / (3 Δ) of the segment (x, u at its other end), so the joint jerk
/// is q' times it.
fn rest_sample(model: &Model, grid: &[f64], i: usize, dq: Vec<f64>) -> Sample {
    let other = if model.segment(i) == Segment::CubicStart {
        i + 1
    } else {
        i
    };
    let dof = dq.len();
    Sample {
        x: vec![(col_x(other), 1.0)],
        u: Vec::new(),
        slope: end_slope(model, grid, i, 0),
        dq,
        ddq: vec![0.0; dof],
        dddq: vec![0.0; dof],
    }
}

/// The jerk samples of `scheme` (see [`JerkPoints`]), without the grid points where x is
/// fixed to 0 (but with the rest ends of cubic segments).
fn jerk_samples(
    pc: &PathConstraints,
    path: &Path,
    model: &Model,
    scheme: JerkPoints,
) -> Vec<Sample> {
    let n = pc.num_points();
    let dof = pc.dof();
    let grid = pc.grid();
    let derivatives = |s: f64| {
        let (mut d1, mut d2, mut d3) = (vec![0.0; dof], vec![0.0; dof], vec![0.0; dof]);
        path.eval(s, None, Some(&mut d1), Some(&mut d2), Some(&mut d3));
        (d1, d2, d3)
    };
    // A grid point on a breakpoint (the grid runs through a spline's knots, where q'''
    // jumps) ends the segment before it with the left piece's derivatives.
    let nudge = BREAK_NUDGE * (grid[n - 1] - grid[0]);
    let breaks = path.breaks();
    let on_break = |s: f64| breaks.binary_search_by(|b| b.total_cmp(&s)).is_ok();
    let at_point = |p: usize, slope: Terms, ending: bool| {
        let s = if ending && on_break(grid[p]) {
            grid[p] - nudge
        } else {
            grid[p]
        };
        let (dq, ddq, dddq) = derivatives(s);
        Sample {
            x: vec![(col_x(p), 1.0)],
            u: vec![(col_u(p), 1.0)],
            slope,
            dq,
            ddq,
            dddq,
        }
    };
    let mut out = Vec::new();
    for i in 0..n - 1 {
        let linear = model.segment(i) == Segment::Linear;
        for side in [0, 1] {
            let p = i + side;
            if model.at_rest(p) {
                if !linear {
                    out.push(rest_sample(model, grid, i, derivatives(grid[p]).0));
                }
            } else if scheme != JerkPoints::Midpoints || !linear {
                // Midpoints: only a cubic segment's own slope at its moving end.
                out.push(at_point(p, end_slope(model, grid, i, side), side == 1));
            }
        }
        if scheme == JerkPoints::SegmentEnds || !linear {
            continue;
        }
        // At fraction w of a linear segment, its derivatives taken at s: x exact for
        // linear u (x = x_i + 2 integral of u), u and du/ds of the segment. (w and s are
        // both given so that the midpoint row is exact to the bit: the coarse convex
        // guide uses it, and the plans tracking it are sensitive to its last bits.)
        let inside = |w: f64, s: f64| {
            let d = grid[i + 1] - grid[i];
            let (dq, ddq, dddq) = derivatives(s);
            Sample {
                x: vec![
                    (col_x(i), 1.0),
                    (col_u(i), d * (2.0 * w - w * w)),
                    (col_u(i + 1), d * w * w),
                ],
                u: vec![(col_u(i), 1.0 - w), (col_u(i + 1), w)],
                slope: end_slope(model, grid, i, 0),
                dq,
                ddq,
                dddq,
            }
        };
        out.push(inside(0.5, 0.5 * (grid[i] + grid[i + 1])));
        if scheme == JerkPoints::Segments {
            let d = grid[i + 1] - grid[i];
            for &b in breaks.iter().filter(|&&b| b > grid[i] && b < grid[i + 1]) {
                for s in [b - nudge, b] {
                    out.push(inside((s - grid[i]) / d, s));
                }
            }
        }
    }
    if scheme == JerkPoints::Midpoints {
        // Every grid point, du/ds the mean of the slopes on both sides (one-sided at the
        // ends of the grid): the central difference on linear segments.
        for p in (0..n).filter(|&p| !model.at_rest(p)) {
            let mut sides = Vec::new();
            if p > 0 {
                sides.push(end_slope(model, grid, p - 1, 1));
            }
            if p + 1 < n {
                sides.push(end_slope(model, grid, p, 0));
            }
            let mut slope = Terms::new();
            for side in &sides {
                add_terms(&mut slope, 1.0 / sides.len() as f64, side);
            }
            out.push(at_point(p, slope, false));
        }
    }
    out
}

/// [`ConvexJerk::rest_jerk_ratio`] of a solution.
fn rest_jerk_ratios(
    pc: &PathConstraints,
    path: &Path,
    model: &Model,
    jerk_max: &[f64],
    x: &[f64],
    u: &[f64],
) -> [Option<f64>; 2] {
    let n = pc.num_points();
    let grid = pc.grid();
    let mut dq = vec![0.0; pc.dof()];
    let mut ratio = |i: usize, rest: usize, moving: usize| {
        if model.segment(i) == Segment::Linear {
            return None;
        }
        // sd du/ds = sqrt(x) |u| / (3 Δ) at the moving end, constant on the segment.
        let path_jerk = x[moving].sqrt() * u[moving].abs() / (3.0 * (grid[i + 1] - grid[i]));
        path.eval(grid[rest], None, Some(&mut dq), None, None);
        Some(
            dq.iter()
                .zip(jerk_max)
                .map(|(d, j)| d.abs() * path_jerk / j)
                .fold(0.0, f64::max),
        )
    };
    [ratio(0, 0, 1), ratio(n - 2, n - 1, n - 2)]
}

/// The rows that do not depend on the linearization point: equalities (boundary values,
/// trapezoid), then the inequalities of the torque, acceleration and velocity limits.
struct StaticRows {
    zero: Rows,
    nonneg: Rows,
    /// The grid point of each row of `nonneg`.
    nonneg_point: Vec<usize>,
}

impl StaticRows {
    fn new(pc: &PathConstraints, model: &Model, x_start: f64, x_end: f64) -> Result<StaticRows> {
        let n = pc.num_points();
        let grid = pc.grid();
        let mut zero = Rows::default();
        zero.push(&[(col_x(0), 1.0)], x_start);
        zero.push(&[(col_x(n - 1), 1.0)], x_end);
        for (p, end) in [(0, model.ends[0]), (n - 1, model.ends[1])] {
            if end != End::Stationary {
                zero.push(&[(col_u(p), 1.0)], 0.0);
            }
        }
        for i in 0..n - 1 {
            let d = grid[i + 1] - grid[i];
            match model.segment(i) {
                // x_1 = 3/2 Δ u_1 (x_0 = 0), x_{N-2} = -3/2 Δ u_{N-2} (x_{N-1} = 0).
                Segment::CubicStart => {
                    zero.push(&[(col_x(i + 1), 1.0), (col_u(i + 1), -1.5 * d)], 0.0)
                }
                Segment::CubicEnd => zero.push(&[(col_x(i), 1.0), (col_u(i), 1.5 * d)], 0.0),
                Segment::Linear => zero.push(
                    &[
                        (col_x(i + 1), 1.0),
                        (col_x(i), -1.0),
                        (col_u(i), -d),
                        (col_u(i + 1), -d),
                    ],
                    0.0,
                ),
            }
        }
        let mut nonneg = Rows::default();
        let mut nonneg_point = Vec::new();
        let mut point_rows = Vec::new();
        for (i, &s) in grid.iter().enumerate() {
            nonneg.push(&[(col_x(i), -1.0)], 0.0);
            // As a coefficient, not a right-hand side: x_max may reach 1e30 where q' -> 0.
            let xm = pc.x_max(i);
            if xm.is_finite() {
                nonneg.push(&[(col_x(i), 1.0 / xm)], 1.0);
            }
            // The torque and acceleration rows a u_i + b x_i <= r, of which only those that
            // bound the point's region take part (`bounding_rows`).
            point_rows.clear();
            for (k, row) in pc.rows().iter().enumerate() {
                // Velocity rows at the grid points are x_i <= x_max_i.
                if row.kind == LimitKind::Velocity {
                    continue;
                }
                let [a, b, c] = pc.abc(i, k);
                let scale = [row.lo, row.hi]
                    .iter()
                    .filter(|v| v.is_finite())
                    .fold(0.0_f64, |m, v| m.max(v.abs()));
                let tol = DEG_TOL * (scale + c.abs());
                if a * a + b * b <= tol * tol {
                    if c > row.hi || c < row.lo {
                        return Err(Error::Infeasible {
                            grid_point: i,
                            s,
                            joint: Some(row.joint),
                            limit: Some(row.kind),
                            detail: format!(
                                "joint {} {} limit [{}, {}] cannot be met whatever the motion: \
                                 the static term is {c}",
                                row.joint, row.kind, row.lo, row.hi
                            ),
                        });
                    }
                    continue;
                }
                if row.hi.is_finite() {
                    point_rows.push([a, b, row.hi - c]);
                }
                if row.lo.is_finite() {
                    point_rows.push([-a, -b, c - row.lo]);
                }
            }
            let (xi, ui) = (col_x(i), col_u(i));
            for (&[a, b, r], keep) in point_rows.iter().zip(bounding_rows(&point_rows, xm)) {
                if keep {
                    nonneg.push(&[(ui, a), (xi, b)], r);
                }
            }
            nonneg_point.resize(nonneg.b.len(), i);
        }
        Ok(StaticRows {
            zero,
            nonneg,
            nonneg_point,
        })
    }

    /// The inequalities of one iteration: the static ones, then the jerk rows of
    /// `samples` linearized at `z_hat` (x and u of the previous iterate).
    fn with_jerk(&self, samples: &[Sample], jerk_max: &[f64], z_hat: &[f64]) -> Rows {
        let mut rows = Rows::default();
        append(&mut rows, &self.nonneg);

        let x_hat: Vec<f64> = samples.iter().map(|s| eval_terms(&s.x, z_hat)).collect();
        let floor = X_HAT_FLOOR * x_hat.iter().fold(0.0_f64, |m, &v| m.max(v));
        let mut entries = Terms::new();
        for (sample, &xh) in samples.iter().zip(&x_hat) {
            let xh = xh.max(floor).max(f64::MIN_POSITIVE);
            let (sq, half_inv) = (xh.sqrt(), 0.5 / xh);
            for (j, &limit) in jerk_max.iter().enumerate() {
                if limit == f64::INFINITY {
                    continue;
                }
                let w = sq / limit;
                for sign in [1.0, -1.0] {
                    // sign w (q''' x + 3 q'' u + q' du/ds) + x / (2 x̂) <= 3/2.
                    entries.clear();
                    add_terms(
                        &mut entries,
                        sign * w * sample.dddq[j] + half_inv,
                        &sample.x,
                    );
                    add_terms(&mut entries, sign * w * 3.0 * sample.ddq[j], &sample.u);
                    add_terms(&mut entries, sign * w * sample.dq[j], &sample.slope);
                    rows.push(&entries, 1.5);
                }
            }
        }
        rows
    }
}

/// Appends the rows of `other` below those of `rows`.
fn append(rows: &mut Rows, other: &Rows) {
    let offset = rows.b.len();
    rows.i.extend(other.i.iter().map(|r| r + offset));
    rows.j.extend_from_slice(&other.j);
    rows.v.extend_from_slice(&other.v);
    rows.b.extend_from_slice(&other.b);
}

/// The profile, the grid values of u and the duration of a solution vector.
fn extract(
    pc: &PathConstraints,
    model: &Model,
    z: &[f64],
    x_start: f64,
    x_end: f64,
) -> (Profile, Vec<f64>, f64) {
    let n = pc.num_points();
    let grid = pc.grid();
    let mut x: Vec<f64> = (0..n).map(|i| z[col_x(i)].max(0.0)).collect();
    x[0] = x_start;
    x[n - 1] = x_end;
    let mut u_grid: Vec<f64> = (0..n).map(|i| z[col_u(i)]).collect();
    // u_0, u_{N-1} are 0 (by a zero-cone row) unless free at a stationary end.
    for (p, end) in [(0, model.ends[0]), (n - 1, model.ends[1])] {
        if end != End::Stationary {
            u_grid[p] = 0.0;
        }
    }
    let mut u: Vec<f64> = u_grid.windows(2).map(|w| 0.5 * (w[0] + w[1])).collect();
    let mut extra = 0.0;
    for (i, ui) in u.iter_mut().enumerate() {
        if model.segment(i) != Segment::Linear {
            let d = grid[i + 1] - grid[i];
            *ui = (x[i + 1] - x[i]) / (2.0 * d);
            // 3 Δ / sqrt(x) rather than the 2 Δ / sqrt(x) of Profile::duration.
            extra += d / x[i].max(x[i + 1]).sqrt();
        }
    }
    let profile = Profile {
        s: grid.to_vec(),
        x,
        u,
    };
    let duration = profile.duration() + extra;
    (profile, u_grid, duration)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::topp::convex::{SolverAccuracy, push_time_cones, run_linear};
    use crate::{PlanOptions, Robot};
    use clarabel::algebra::CscMatrix;

    /// The same subproblem as the clarabel SOCP of the time cones (t_i (y_i + y_{i+1}) at
    /// least c_i, y_i^2 at most x_i; variables x, y, u, t per point): its optimal duration,
    /// rest to rest.
    fn clarabel_duration(sub: &Subproblem) -> f64 {
        let n = sub.n;
        // x_i, u_i of the interleaved layout at 4 i, 4 i + 2; y_i, t_i at 4 i + 1, 4 i + 3.
        let wide = |c: usize| 4 * (c / 2) + 2 * (c % 2);
        let mut rows = Rows::default();
        for (src, _) in [(sub.equalities, 0), (sub.inequalities, 1)] {
            let mut r = 0;
            let mut entries = Vec::new();
            for k in 0..=src.i.len() {
                if k == src.i.len() || src.i[k] != r {
                    // Flush every row up to src.i[k] (rows without entries included).
                    let end = if k == src.i.len() {
                        src.b.len()
                    } else {
                        src.i[k]
                    };
                    while r < end {
                        rows.push(&entries, src.b[r]);
                        entries.clear();
                        r += 1;
                    }
                }
                if k < src.i.len() {
                    entries.push((wide(src.j[k]), src.v[k]));
                }
            }
        }
        let (n_zero, n_nonneg) = (sub.equalities.b.len(), sub.inequalities.b.len());
        let cols: [fn(usize) -> usize; 3] = [|i| 4 * i, |i| 4 * i + 1, |i| 4 * i + 3];
        let cones = push_time_cones(&mut rows, n, n_zero, n_nonneg, cols, |i| sub.time[i]);
        let m = rows.b.len();
        let problem = crate::topp::convex::Problem {
            a: CscMatrix::new_from_triplets(m, 4 * n - 1, rows.i, rows.j, rows.v),
            b: rows.b,
            cones,
        };
        let mut q = vec![0.0; 4 * n - 1];
        for i in 0..n - 1 {
            q[4 * i + 3] = 1.0;
        }
        let z = run_linear(&q, &problem, 0.0, SolverAccuracy::TIGHT).unwrap();
        // The duration of clarabel's x with the end values set exactly, as `extract`
        // does: clarabel meets x_0 = 0 to its feasibility tolerance only (4e-8 here), and
        // near sdot = 0 that much x changes the first segment's time by 5e-5 of the total.
        let mut v: Vec<f64> = (0..2 * n).map(|c| z[wide(c)]).collect();
        v[0] = 0.0;
        v[2 * (n - 1)] = 0.0;
        interior::duration(sub.time, &v)
    }

    /// A shipped move (`robots/paths/<name>.csv`) on `industrial6` with its default limits.
    fn shipped_move(name: &str) -> (Robot, Path, crate::constraints::Limits) {
        let root = std::path::Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../../robots"));
        let robot = Robot::from_urdf_file(&root.join("industrial6.urdf"), None, None).unwrap();
        let w = crate::io::read_waypoints_csv(&root.join(format!("paths/{name}.csv"))).unwrap();
        let path = Path::from_waypoints(&w.values, w.n, w.dof).unwrap();
        let limits = PlanOptions::default().limits(&robot).unwrap();
        (robot, path, limits)
    }

    /// The shipped short move on `industrial6` with its default limits.
    fn short_move() -> (Robot, Path, crate::constraints::Limits) {
        shipped_move("industrial6_short")
    }

    /// On the shipped pick-and-place move, where the torque limits bind, the subproblems
    /// keep about a fifth of the torque rows (`bounding_rows`), and every row they leave
    /// out holds at the converged reference all the same: it is the optimum of the
    /// problem with every row.
    #[test]
    fn the_torque_rows_left_out_hold_at_the_reference() {
        let (robot, path, limits) = shipped_move("industrial6_pick");
        let n = 200;
        let pc = PathConstraints::build(&robot, &path, &limits, n).unwrap();
        let reference = solve(&pc, &path, &vec![250.0; pc.dof()], 0.0, 0.0).unwrap();
        let model = Model {
            ends: end_kinds(&pc, &path, 0.0, 0.0, true),
            n,
        };
        let kept = StaticRows::new(&pc, &model, 0.0, 0.0)
            .unwrap()
            .nonneg
            .b
            .len();
        let (mut every, mut near_limit) = (0, 0);
        for i in 0..n {
            let (x, u) = (reference.profile.x[i], reference.u_grid[i]);
            for (k, row) in pc.rows().iter().enumerate() {
                if row.kind == LimitKind::Velocity {
                    continue;
                }
                every += usize::from(row.lo.is_finite()) + usize::from(row.hi.is_finite());
                let [a, b, c] = pc.abc(i, k);
                let value = a * u + b * x + c;
                let scale = row.lo.abs().max(row.hi.abs());
                assert!(
                    value <= row.hi + 1e-9 * scale && value >= row.lo - 1e-9 * scale,
                    "grid point {i}, joint {} {}: {value} outside [{}, {}]",
                    row.joint,
                    row.kind,
                    row.lo,
                    row.hi
                );
                near_limit += usize::from((row.hi - value).min(value - row.lo) <= 1e-3 * scale);
            }
        }
        // The rows of one variable (x >= 0, x <= x_max) are kept besides; 466 of the 2,400
        // torque rows remain, and 11 of them are within 1e-3 of their limit.
        let kept_torque = kept.saturating_sub(2 * n);
        assert!(
            kept_torque * 4 < every,
            "{kept_torque} of {every} rows kept"
        );
        assert!(near_limit > 0, "no torque row near its limit");
    }

    /// Three iterations of the sequential programme on the shipped short move, each
    /// subproblem solved by the interior-point method and, independently, by clarabel:
    /// the optimal durations agree to 1e-9, the second and third solved on a part of
    /// their rows (screening from the last iterate) and the first on all of them. A
    /// lower bound just below their optimum is certified early, one above it never. With
    /// the last subproblem's multipliers as a warm start, the second and third reach the
    /// same optimum.
    #[test]
    fn the_interior_point_method_agrees_with_clarabel() {
        let (robot, path, limits) = short_move();
        let n = 120;
        let pc = PathConstraints::build(&robot, &path, &limits, n).unwrap();
        let jerk = vec![250.0; pc.dof()];
        let base = topp::reachability(&pc, 0.0, 0.0).unwrap();
        let model = Model {
            ends: end_kinds(&pc, &path, 0.0, 0.0, true),
            n,
        };
        let static_rows = StaticRows::new(&pc, &model, 0.0, 0.0).unwrap();
        let samples = jerk_samples(&pc, &path, &model, JerkPoints::Segments);
        let time = model.segment_times(pc.grid());
        // From the reachability profile: the first subproblems, far from the solution.
        let mut z_hat = first_point(&base, None);
        let mut multipliers = None;
        for iteration in 0..3 {
            let inequalities = static_rows.with_jerk(&samples, &jerk, &z_hat);
            let sub = Subproblem {
                n,
                time: &time,
                equalities: &static_rows.zero,
                inequalities: &inequalities,
            };
            let settings = interior::Settings {
                gap: 1e-10,
                screen: iteration > 0,
                certify: None,
            };
            let solution = interior::solve(&sub, &z_hat, None, settings).unwrap();
            let all = inequalities.b.len();
            println!("iteration {iteration}: {} of {all} rows", solution.rows);
            // The screen keeps fewer than 5/8 of the rows (2,696 of 4,764 on the second
            // subproblem), half of what the subproblem would have with every torque row
            // (5,964): the rows that cannot bind are gone already.
            if iteration == 0 {
                assert!(solution.rows > all / 2, "{} of {all} rows", solution.rows);
            } else {
                assert!(
                    solution.rows * 8 < all * 5,
                    "{} of {all} rows",
                    solution.rows
                );
            }
            let z = solution.v.clone();
            let ours = interior::duration(&time, &z);
            if iteration > 0 {
                // A bound 1e-4 below the optimum is certified before the end; one above
                // it never is.
                let below = interior::Settings {
                    certify: Some(ours * (1.0 - 1e-4)),
                    ..settings
                };
                let early = interior::solve(&sub, &z_hat, None, below).unwrap();
                assert!(early.certified, "iteration {iteration}");
                assert!(early.iterations < solution.iterations);
                let above = interior::Settings {
                    certify: Some(ours * (1.0 + 1e-6)),
                    ..settings
                };
                let full = interior::solve(&sub, &z_hat, None, above).unwrap();
                assert!(!full.certified, "iteration {iteration}");
                assert_eq!(full.v, z);
                // From a start far inside (x and u at a quarter, still on E v = e from
                // rest to rest), the rows near it are not those at the solution: the ones
                // it breaks join, and the result is the same.
                let far: Vec<f64> = z_hat.iter().map(|v| 0.25 * v).collect();
                let again = interior::solve(&sub, &far, None, settings).unwrap();
                let from_far = interior::duration(&time, &again.v);
                assert!(
                    (from_far - ours).abs() <= 1e-9 * ours,
                    "{from_far} against {ours}"
                );
            }
            if let Some(warm) = &multipliers {
                let warm = interior::solve(&sub, &z_hat, Some(warm), settings).unwrap();
                let from_warm = interior::duration(&time, &warm.v);
                println!(
                    "iteration {iteration}: {} Newton iterations cold, {} warm",
                    solution.iterations, warm.iterations
                );
                assert!(
                    (from_warm - ours).abs() <= 1e-9 * ours,
                    "iteration {iteration}: {from_warm} warm against {ours}"
                );
            }
            let theirs = clarabel_duration(&sub);
            assert!(
                (ours - theirs).abs() <= 1e-9 * theirs,
                "iteration {iteration}: {ours} s against clarabel's {theirs} s"
            );
            z_hat = z;
            multipliers = Some(solution.multipliers);
        }
    }

    /// The result's own motion ([`ConvexJerk::at`]) passes through its grid values, its
    /// u is continuous and dx/ds = 2u (central differences), cubic rest ends included.
    #[test]
    fn the_motion_at_s_is_the_models() {
        let (robot, path, limits) = short_move();
        let pc = PathConstraints::build(&robot, &path, &limits, 40).unwrap();
        let c = solve(&pc, &path, &vec![250.0; pc.dof()], 0.0, 0.0).unwrap();
        assert_eq!(c.cubic_ends, [true, true]);
        let grid = pc.grid();
        let n = grid.len();
        let scale_u = c.u_grid.iter().fold(0.0f64, |m, u| m.max(u.abs()));
        for i in 1..n - 1 {
            let (x, u) = c.at(grid[i]);
            assert!(
                (x - c.profile.x[i]).abs() <= 1e-12 * (1.0 + x),
                "x at grid point {i}"
            );
            assert!(
                (u - c.u_grid[i]).abs() <= 1e-12 * scale_u,
                "u at grid point {i}"
            );
            let below = c.at(grid[i] - 1e-9 * (grid[i] - grid[i - 1])).1;
            assert!(
                (below - u).abs() <= 1e-6 * scale_u,
                "u jumps at grid point {i}"
            );
        }
        for i in 0..n - 1 {
            for r in [0.25, 0.5, 0.75] {
                let d = grid[i + 1] - grid[i];
                let (s, h) = (grid[i] + r * d, 1e-5 * d);
                let slope = (c.at(s + h).0 - c.at(s - h).0) / (2.0 * h);
                let u = c.at(s).1;
                assert!(
                    (slope - 2.0 * u).abs() <= 1e-5 * scale_u,
                    "segment {i} at {r}: dx/ds {slope} against 2u {}",
                    2.0 * u
                );
            }
        }
    }
}
