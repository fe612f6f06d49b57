//! The discretized minimum-time problem of [`super::reachability()`] (the same segment
//! forms of every row, same bounds 0 <= x_i <= x_max_i) as a second-order
//! cone program solved by clarabel. It is slower than the reachability passes and used as
//! an independent cross-check of them.
//!
//! Variables, interleaved per grid point so the constraint matrix is banded: `x_i`
//! (sdot^2), `y_i` (<= sqrt(x_i)) and, per segment, `t_i` (its time). The path acceleration
//! is eliminated, u_i = (x_{i+1} - x_i) / (2 Δ_i): near the ends of a waypoint path q' -> 0
//! and u reaches 1e5 1/s^2 and more, and keeping it as a variable leaves the interior-point
//! solution visibly suboptimal (3e-4 relative in time) although clarabel reports success.
//! Likewise the velocity bounds are written `x_i / x_max_i <= 1`: x_max reaches 1e8..1e30
//! next to the ends (q' -> 0) and as a right-hand side it wrecks the solver's scaling
//! (durations 2-4 % too long at N = 5000 while reporting success). With both measures the
//! SOCP agrees with the reachability passes to ~1e-4 at N <= 500 on the shipped robots;
//! at N = 5000 on short paths it still ends up to ~1.5 % too slow (status `AlmostSolved`,
//! accepted) — it is a cross-check, not the planner.
//!
//! ```text
//! minimize   sum t_i
//! subject to x_0 = x_start, x_{N-1} = x_end, with u_i = (x_{i+1} - x_i) / (2 Δ_i):
//!            lo <= alpha u_i + beta x_i + gamma -+ spread <= hi   for every segment form
//!            0 <= x_i, x_i / x_max_i <= 1
//!            y_i^2 <= x_i                 as ||(2 y_i, x_i - 1)|| <= x_i + 1
//!            t_i (y_i + y_{i+1}) >= 2 Δ_i as ||(2 sqrt(2 Δ_i), t_i - w_i)|| <= t_i + w_i,
//!                                           w_i = y_i + y_{i+1}
//! ```
//!
//! (For the form at s_{i+1} this is `a_{i+1} u_i + b_{i+1} x_{i+1} + c_{i+1}`.) At the
//! optimum y_i = sqrt(x_i) and
//! t_i = 2 Δ_i / (sqrt(x_i) + sqrt(x_{i+1})), the exact segment time of constant sddot.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT,
};

use crate::constraints::PathConstraints;
use crate::error::{Error, Result};

use super::Profile;

/// Column of x_i, y_i, t_i.
fn col_x(i: usize) -> usize {
    3 * i
}
fn col_y(i: usize) -> usize {
    3 * i + 1
}
fn col_t(i: usize) -> usize {
    3 * i + 2
}

/// Appends the second-order cones of a minimum-time objective over n grid points,
/// y_i <= sqrt(x_i) and t_i (y_i + y_{i+1}) >= `bound(i)` (2 Δ_i for a segment of constant
/// sddot), with the columns of x_i, y_i, t_i given by `cols`, and returns every cone of the
/// problem: `n_zero` equalities and `n_nonneg` inequalities first (rows already pushed),
/// then these. Shared with the jerk-limited reference ([`crate::jerk::convex`]).
pub(crate) fn push_time_cones(
    rows: &mut Rows,
    n: usize,
    n_zero: usize,
    n_nonneg: usize,
    cols: [fn(usize) -> usize; 3],
    bound: impl Fn(usize) -> f64,
) -> Vec<SupportedConeT<f64>> {
    let [col_x, col_y, col_t] = cols;
    for i in 0..n {
        rows.push(&[(col_x(i), -1.0)], 1.0);
        rows.push(&[(col_y(i), -2.0)], 0.0);
        rows.push(&[(col_x(i), -1.0)], -1.0);
    }
    for i in 0..n - 1 {
        let (t, y0, y1) = (col_t(i), col_y(i), col_y(i + 1));
        rows.push(&[(t, -1.0), (y0, -1.0), (y1, -1.0)], 0.0);
        rows.push(&[], 2.0 * bound(i).sqrt());
        rows.push(&[(t, -1.0), (y0, 1.0), (y1, 1.0)], 0.0);
    }
    let mut cones = Vec::with_capacity(2 * n + 1);
    cones.push(SupportedConeT::ZeroConeT(n_zero));
    cones.push(SupportedConeT::NonnegativeConeT(n_nonneg));
    // Pushed one by one: memcheck reports the optimized copy loop of
    // `extend(repeat_n(..))` over this enum as branching on its uninitialised padding.
    for _ in 0..2 * n - 1 {
        cones.push(SupportedConeT::SecondOrderConeT(3));
    }
    cones
}

/// Sparse rows of `A z + s = b`, collected as triplets (never dense). Also used by the
/// jerk-limited convex reference ([`crate::jerk::convex`]).
#[derive(Default)]
pub(crate) struct Rows {
    pub(crate) i: Vec<usize>,
    pub(crate) j: Vec<usize>,
    pub(crate) v: Vec<f64>,
    pub(crate) b: Vec<f64>,
}

impl Rows {
    /// Appends one row `sum v_j z_j + s = rhs`.
    pub(crate) fn push(&mut self, entries: &[(usize, f64)], rhs: f64) {
        let r = self.b.len();
        for &(j, v) in entries {
            if v != 0.0 {
                self.i.push(r);
                self.j.push(j);
                self.v.push(v);
            }
        }
        self.b.push(rhs);
    }
}

/// The SOCP data `A z + s = b, s in cones`.
pub(crate) struct Problem {
    pub(crate) a: CscMatrix<f64>,
    pub(crate) b: Vec<f64>,
    pub(crate) cones: Vec<SupportedConeT<f64>>,
}

/// Builds the SOCP (see the module docs), or the infeasibility of a constant row.
fn assemble(pc: &PathConstraints, x_start: f64, x_end: f64) -> Result<Problem> {
    let n = pc.num_points();
    let grid = pc.grid();
    let mut rows = Rows::default();

    // Zero cone: boundary values.
    rows.push(&[(col_x(0), 1.0)], x_start);
    rows.push(&[(col_x(n - 1), 1.0)], x_end);
    let n_zero = rows.b.len();

    // Nonnegative cone: velocity bounds and the limit rows at both segment ends.
    for i in 0..n {
        rows.push(&[(col_x(i), -1.0)], 0.0);
        let xm = pc.x_max(i);
        if xm.is_finite() {
            rows.push(&[(col_x(i), 1.0 / xm)], 1.0);
        }
    }
    for i in 0..n - 1 {
        let inv_two = 0.5 / (grid[i + 1] - grid[i]);
        for (k, row) in pc.rows().iter().enumerate() {
            for f in pc.segment_forms(i, k) {
                // Forms without u and x (to DEG_TOL, as in the reachability passes) are checks.
                if super::reachability::is_constant(f.alpha, f.beta, f.gamma, row) {
                    let c = f.gamma;
                    if c + f.spread > row.hi || c - f.spread < row.lo {
                        return Err(Error::Infeasible {
                            grid_point: i,
                            s: grid[i],
                            joint: Some(row.joint),
                            limit: Some(row.kind),
                            detail: format!(
                                "joint {} {} limit [{}, {}] cannot be met at rest: the static \
                                 term is {c}",
                                row.joint, row.kind, row.lo, row.hi
                            ),
                        });
                    }
                    continue;
                }
                // alpha u_i + beta x_i with u_i = (x_{i+1} - x_i) / (2 Δ_i).
                let (ci, cn) = (f.beta - f.alpha * inv_two, f.alpha * inv_two);
                let (xi, xn) = (col_x(i), col_x(i + 1));
                if row.hi.is_finite() {
                    rows.push(&[(xi, ci), (xn, cn)], row.hi - f.gamma - f.spread);
                }
                if row.lo.is_finite() {
                    rows.push(&[(xi, -ci), (xn, -cn)], f.gamma - f.spread - row.lo);
                }
            }
        }
    }
    let n_nonneg = rows.b.len() - n_zero;

    let cones = push_time_cones(&mut rows, n, n_zero, n_nonneg, [col_x, col_y, col_t], |i| {
        2.0 * (grid[i + 1] - grid[i])
    });
    let m_rows = rows.b.len();
    Ok(Problem {
        a: CscMatrix::new_from_triplets(m_rows, 3 * n - 1, rows.i, rows.j, rows.v),
        b: rows.b,
        cones,
    })
}

/// Solves one SOCP; the primal solution, or the error its status means.
fn run(pc: &PathConstraints, problem: &Problem) -> Result<Vec<f64>> {
    let n = pc.num_points();
    let mut q = vec![0.0; 3 * n - 1];
    for i in 0..n - 1 {
        q[col_t(i)] = 1.0;
    }
    run_linear(&q, problem, pc.grid()[0], SolverAccuracy::TIGHT)
}

/// How far clarabel takes each SOCP.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SolverAccuracy {
    /// Absolute and relative duality gap and feasibility tolerance.
    pub tolerance: f64,
    /// Iterative refinement of every KKT solve.
    pub refinement: bool,
}

impl SolverAccuracy {
    /// What a reference needs: 1e-10, refined.
    pub const TIGHT: SolverAccuracy = SolverAccuracy {
        tolerance: 1e-10,
        refinement: true,
    };
}

/// Minimizes `q . z` subject to `problem` with clarabel to `accuracy`; the primal
/// solution, or the error its status means (`s0`, the first grid point, is the placeholder
/// location of an infeasibility). Also used by [`crate::jerk::convex`].
pub(crate) fn run_linear(
    q: &[f64],
    problem: &Problem,
    s0: f64,
    accuracy: SolverAccuracy,
) -> Result<Vec<f64>> {
    let n_var = q.len();
    let p = CscMatrix::zeros((n_var, n_var));
    let settings = DefaultSettingsBuilder::default()
        .verbose(false)
        .max_iter(500)
        .tol_gap_abs(accuracy.tolerance)
        .tol_gap_rel(accuracy.tolerance)
        .tol_feas(accuracy.tolerance)
        .iterative_refinement_enable(accuracy.refinement)
        .build()
        .map_err(|e| clarabel_failed(format!("settings: {e}")))?;
    let mut solver = DefaultSolver::new(&p, q, &problem.a, &problem.b, &problem.cones, settings)
        .map_err(|e| clarabel_failed(format!("setup: {e}")))?;
    solver.solve();
    let status = solver.solution.status;
    match status {
        // InsufficientProgress: stalled at the tolerances asked (1e-10), which the rows
        // scaled by x_max near the ends can prevent; the iterate is kept, and callers
        // compare its duration against the reachability passes.
        SolverStatus::Solved | SolverStatus::AlmostSolved | SolverStatus::InsufficientProgress
            if solver.solution.x.iter().all(|v| v.is_finite()) =>
        {
            Ok(solver.solution.x)
        }
        SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible => {
            Err(Error::Infeasible {
                grid_point: 0,
                s: s0,
                joint: None,
                limit: None,
                detail: "the convex (clarabel) formulation is primal infeasible; it cannot tell \
                         where, so grid point 0 is a placeholder"
                    .into(),
            })
        }
        other => Err(clarabel_failed(format!("stopped with status {other:?}"))),
    }
}

/// An [`Error::Solver`] from clarabel.
fn clarabel_failed(detail: String) -> Error {
    Error::Solver {
        solver: "clarabel",
        detail: format!("clarabel {detail}"),
    }
}

/// See [`super::convex_min_time`].
pub(crate) fn solve(pc: &PathConstraints, x_start: f64, x_end: f64) -> Result<Profile> {
    super::reachability::check_x("x_start", x_start)?;
    super::reachability::check_x("x_end", x_end)?;
    let n = pc.num_points();
    let grid = pc.grid();
    let z = run(pc, &assemble(pc, x_start, x_end)?)?;
    let mut x: Vec<f64> = (0..n).map(|i| z[col_x(i)].max(0.0)).collect();
    x[0] = x_start;
    x[n - 1] = x_end;
    let u = (0..n - 1)
        .map(|i| (x[i + 1] - x[i]) / (2.0 * (grid[i + 1] - grid[i])))
        .collect();
    Ok(Profile {
        s: grid.to_vec(),
        x,
        u,
    })
}
