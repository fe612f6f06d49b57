//! A primal-dual interior-point method for one subproblem of the convex reference
//! ([`super::convex`]), linear in the number of grid points per Newton step.
//!
//! # Problem
//!
//! Variables x_i = sdot^2 and u_i = sddot at the N grid points, stored interleaved as
//! v = (x_0, u_0, x_1, u_1, ...). Minimize the trapezoidal duration
//!
//! ```text
//! F(v) = sum_i c_i / (sqrt(x_i) + sqrt(x_{i+1}))      (c_i = 2 Δ_i, 3 Δ_i on a cubic end)
//! ```
//!
//! subject to linear equalities E v = e and inequalities G v <= h. F is convex (1/y is
//! convex and decreasing, sqrt(x_i) + sqrt(x_{i+1}) concave), so this is the same convex
//! programme as the SOCP with its rotated cones, without the auxiliary variables.
//!
//! # Method
//!
//! A primal-dual interior-point method with Mehrotra's predictor-corrector (Nocedal &
//! Wright, ch. 14.2 and 19; Boyd & Vandenberghe, ch. 11.7) on the optimality conditions
//!
//! ```text
//! grad F(v) + E^T w + G^T lambda = 0,   E v = e,   lambda_k s_k = 0,   s = h - G v > 0, lambda > 0,
//! ```
//!
//! with the primal steps kept strictly inside G v < h and the multipliers lambda > 0 (a
//! fraction [`BOUNDARY_FRACTION`] of the step to either boundary). Each iteration factors
//! one Newton matrix, hess F + G^T diag(lambda / s) G bordered by E, and solves with it
//! twice: the affine direction (complementarity target 0) and the corrector aimed at
//! sigma mu with sigma = (mu_affine / mu)^3, or sigma = 1 while the dual residual is
//! worth more than the gap (far from the central path), both with the affine direction's
//! second-order term. A step is kept in a wide neighbourhood of the central path
//! ([`NEIGHBOURHOOD`]). It stops once E v = e holds, the
//! complementarity gap lambda^T s is below [`Settings::gap`] times F, and so is what the
//! dual residual could change F by, or (with [`Settings::certify`]) once a lower bound
//! on the optimum reaches a given duration. Every row of the jerk-limited problem
//! touches the variables of one segment (two neighbouring grid points), and F couples
//! neighbours only, so with the variables and the equality multipliers ordered along the
//! path the Newton (KKT) matrix is banded with a half-bandwidth of a few entries: it is factored
//! by a banded LDL^T in O(N) (`crate::banded`). The KKT matrix is quasi-definite after a
//! small regularization of both diagonal blocks, so the factorization needs no pivoting;
//! iterative refinement against the unregularized matrix removes the regularization from
//! the step.
//!
//! The start is a primal point scaled into the interior and multipliers on the central
//! path of its own duration (lambda_k s_k = F / m), or, warm, those of the last
//! subproblem of the sequential programme (whose rows are the same, the jerk rows
//! relinearized), each kept within [[`WARM_FLOOR`], 1] of that central value
//! ([`Multipliers`]): from the second subproblem on, about a fifth fewer iterations.
//!
//! Variables fixed by an equality of one term (the end values) are held at their value
//! and leave the Newton system; rows that then involve no free variable are checked and
//! dropped.
//!
//! # Screening
//!
//! Most rows are far from binding: of the 20,000 of a 6-axis arm at N = 500, about 540
//! bind at the optimum. From a start inside every row that is near the solution (the
//! last iterate of the sequential programme, [`Settings::screen`]) only some take part:
//! those whose slack at the start is at most [`SCREEN`] of their scale, the rows of one
//! variable (the velocity bounds, which keep the reduced problem bounded), and for every
//! free variable the nearest row with a positive and the nearest with a negative
//! coefficient on it. The problem being convex, the minimizer over those rows is the
//! minimizer over all of them once it meets the others. Where it breaks some, they join,
//! with every row near the broken solution, and the solve starts again from the start;
//! where the method fails on a part of the rows, every row takes part (never on the
//! corpus's tuning half).

use crate::banded::{BandLdlt, SymBand};
use crate::topp::convex::Rows;

/// How far the method runs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Settings {
    /// Stop when the complementarity gap lambda^T s, and what the dual residual could
    /// still change F by, are below this fraction of the duration.
    pub gap: f64,
    /// Solve on the rows near the start first ([`solve`]): for a start near the solution,
    /// as the last iterate of the sequential programme is from its second subproblem on.
    pub screen: bool,
    /// Stop as soon as the optimum over every row is shown to be at least this duration
    /// (s): a lower bound from convexity (`lower_bound`: the duality gap and what the
    /// dual residual could change F by within the range each variable's rows allow)
    /// reaches it ([`Solution::certified`]). `None`: solve to [`Settings::gap`].
    pub certify: Option<f64>,
}

/// A solved subproblem.
#[derive(Debug, Clone, PartialEq)]
pub struct Solution {
    /// The minimizer, x and u interleaved as the start.
    pub v: Vec<f64>,
    /// Newton matrices factored (one per iteration), over the solves of the screening that
    /// finished.
    pub iterations: usize,
    /// The inequality rows the last solve took part with (module docs: screening).
    pub rows: usize,
    /// Whether the solve stopped at [`Settings::certify`]: `v` is then an interior point
    /// of the rows that took part, not the minimizer (and, screened, it may break others).
    pub certified: bool,
    /// The multipliers at `v`: the start of a neighbouring subproblem with the same rows.
    pub multipliers: Multipliers,
}

/// The multipliers of a solved subproblem, by row of its [`Subproblem`]: a warm start for
/// the next subproblem of the sequential programme, whose rows are the same ones (the
/// jerk rows relinearized).
#[derive(Debug, Clone, PartialEq)]
pub struct Multipliers {
    /// lambda of every inequality row (0 on the rows that took no part).
    pub inequalities: Vec<f64>,
    /// w of every equality row.
    pub equalities: Vec<f64>,
}

/// Most iterations (Newton matrices factored) of one solve.
const MAX_ITERATIONS: usize = 200;
/// Fraction of the largest step to the boundary of the slacks, and of the multipliers,
/// that is taken: the textbook value (Nocedal & Wright, 14.2), not tuned.
const BOUNDARY_FRACTION: f64 = 0.99;
/// The wide neighbourhood of the central path that a step is kept in (halved until it
/// is, at most [`NEIGHBOURHOOD_HALVINGS`] times): no product lambda_k s_k below this
/// fraction of their mean (Nocedal & Wright, 14.1: their gamma, 1e-3), not tuned. It
/// rarely binds: on the shipped short and Fig. 6 paths the iterations differ by at most
/// 4% between this and no neighbourhood at all.
const NEIGHBOURHOOD: f64 = 1e-3;
/// At most this many halvings of a step for [`NEIGHBOURHOOD`] (a step of 1e-9 of the
/// Newton direction).
const NEIGHBOURHOOD_HALVINGS: usize = 30;
/// A start without multipliers is first scaled toward rest by this factor (then halved
/// until strictly inside): a feasible start loses only 5% of its speed. Measured before
/// the warm starts ([`WARM_START_SCALE`]), when the last iterate of the sequential
/// programme was such a start: against a factor of 0.5, on the corpus's tuning half
/// (`cargo bench -p tpj-corpus --bench corpus -- --half tuning --reference`, one run
/// each, 2026-12-24) the reference's median time is 0.202 s against 0.232 s, its total
/// 66.3 s against 71.7 s and the coarse convex guides' 5.9 s against 6.3 s, with all 162
/// converged either way; on the shipped short and Fig. 6 paths at N = 500 it saves 8-14%
/// of the iterations (90-120 per plan against 98-132).
const START_SCALE: f64 = 0.9;
/// With the multipliers of the last subproblem ([`solve`]'s `warm`), the start is scaled
/// toward rest by this factor instead of [`START_SCALE`]: its slacks and multipliers are
/// then near the last optimum's, which the relinearized jerk rows move little from the
/// second subproblem on. Chosen with [`WARM_FLOOR`] on the convex references of the
/// corpus's tuning half at every grid (`jerk::convex::solve` on each of its 162 cases,
/// 2026-12-25), by the Newton iterations summed, 10,464 with cold starts (3,474 of them in
/// the first subproblems, which have no multipliers to start from): with the floors
/// 1e-3 / 1e-2 / 1e-1, 0.97 reads 10,429 / 9,580 / 9,335, 0.99 9,559 / 8,947 / 9,095 and
/// 0.999 8,856 / 8,897 / 9,096. 0.99, the textbook fraction of [`BOUNDARY_FRACTION`], is
/// within 1% of the fewest and keeps ten times 0.999's room to the boundary. Every
/// duration is that of the cold starts to 7e-5.
const WARM_START_SCALE: f64 = 0.99;
/// A warm start's multipliers are those of the last subproblem, each held between this
/// fraction of and the cold start's own lambda_k = F / (m s_k), so that no product
/// lambda_k s_k exceeds the cold start's (a row that bound the last optimum and whose
/// tangent moved, as after the first subproblem, has a large multiplier and now a large
/// slack: uncapped, a start of erd-ur10/long/2 at N = 100 has a gap of 55 F and takes no
/// step) nor falls below this fraction of it. See [`WARM_START_SCALE`] for the
/// measurement.
const WARM_FLOOR: f64 = 1e-2;
/// Relative regularization of the two diagonal blocks of the KKT matrix.
const REGULARIZATION: f64 = 1e-13;
/// Iterative-refinement sweeps per Newton step. On the convex references of the corpus's
/// tuning half (`jerk::convex::solve` on each of its 162 cases, 2026-12-24), against 2:
/// with 1 the Newton iterations summed are 0.2% more, every duration the same to 6e-6
/// but one whose sequence stopped a subproblem apart (8e-5), and the whole run 0.90x the
/// time (five alternating runs, measured before the certificate took the variables'
/// ranges); with none, one subproblem does not converge in [`MAX_ITERATIONS`].
const REFINEMENTS: usize = 1;
/// Screening (module docs) takes a row when its slack at the start is at most this
/// fraction of its scale |h_k| + sum_c |g_kc v_c|. Chosen on the convex references of the
/// corpus's tuning half (`jerk::convex::solve` on each of its 162 cases, 2026-12-24), by
/// rows times Newton iterations summed, against 542.6 M (11,201 iterations) with every
/// row: 0.5 452.4 M (11,612), 0.3 386.1 M (12,344), 0.1 331.6 M (12,933), 0.03 307.2 M
/// (14,527), 0.01 300.1 M (16,088). With a Newton matrix costing about as much as 10 rows
/// per grid point, 0.1 and 0.03 cost the same (68% and 66% of every row) and 0.1 starts
/// over less often. (That was before the rows of one variable were always taken, which
/// keeps the reduced problem bounded: with them 0.1 reads 345.7 M, 12,958 iterations.)
/// Every duration is that of the whole problem to 3e-8.
const SCREEN: f64 = 0.1;

/// Why the method stopped without a solution.
#[derive(Debug, Clone, PartialEq)]
pub enum Failure {
    /// No scaling of the start point toward v = 0 is strictly inside row `row` of the
    /// inequalities (0-based in their order), or a row without free variables fails.
    NoInteriorPoint { row: usize },
    /// A Newton system could not be factored, or no solution within [`MAX_ITERATIONS`].
    Numerical { detail: String },
}

/// Rows of a linear system in compressed form: row r holds `col[ptr[r]..ptr[r + 1]]`.
struct Compressed {
    ptr: Vec<usize>,
    col: Vec<usize>,
    val: Vec<f64>,
    rhs: Vec<f64>,
}

impl Compressed {
    /// The rows of `rows` (entries of one row pushed together, in row order, as
    /// [`Rows::push`] does).
    fn of(rows: &Rows) -> Compressed {
        let m = rows.b.len();
        let mut ptr = vec![0; m + 1];
        for &r in &rows.i {
            ptr[r + 1] += 1;
        }
        for r in 0..m {
            ptr[r + 1] += ptr[r];
        }
        debug_assert!(rows.i.windows(2).all(|w| w[0] <= w[1]), "rows in order");
        Compressed {
            ptr,
            col: rows.j.clone(),
            val: rows.v.clone(),
            rhs: rows.b.clone(),
        }
    }

    fn len(&self) -> usize {
        self.rhs.len()
    }

    fn row(&self, r: usize) -> impl Iterator<Item = (usize, f64)> + '_ {
        let span = self.ptr[r]..self.ptr[r + 1];
        self.col[span.clone()]
            .iter()
            .copied()
            .zip(self.val[span].iter().copied())
    }

    fn dot(&self, r: usize, v: &[f64]) -> f64 {
        self.row(r).map(|(c, a)| a * v[c]).sum()
    }

    /// The rows' columns and values by runs (`runs[g]..runs[g + 1]`) of rows over the
    /// same columns: the columns once, then each row's values in their order.
    fn by_runs<'s>(&'s self, runs: &'s [usize]) -> impl Iterator<Item = Run<'s>> + 's {
        runs.windows(2).map(|g| {
            let (first, last) = (g[0], g[1]);
            debug_assert!(
                (first..last).all(|k| self.ptr[k + 1] - self.ptr[k]
                    == self.ptr[first + 1] - self.ptr[first]),
                "a run's rows have one width"
            );
            Run {
                rows: first..last,
                cols: &self.col[self.ptr[first]..self.ptr[first + 1]],
                vals: &self.val[self.ptr[first]..self.ptr[last]],
            }
        })
    }

    /// out_k = g_k v for every row k.
    fn products(&self, runs: &[usize], v: &[f64], out: &mut [f64], buf: &mut Vec<f64>) {
        for run in self.by_runs(runs) {
            buf.clear();
            buf.extend(run.cols.iter().map(|&c| v[c]));
            let rows = run.vals.chunks_exact(run.cols.len());
            for (o, row) in out[run.rows].iter_mut().zip(rows) {
                *o = row.iter().zip(buf.iter()).map(|(a, x)| a * x).sum();
            }
        }
    }

    /// out[pos[c]] += sum_k y_k g_kc: the transposed product, into the positions `pos`
    /// of the columns.
    fn add_transposed(
        &self,
        runs: &[usize],
        pos: &[usize],
        y: &[f64],
        out: &mut [f64],
        buf: &mut Vec<f64>,
    ) {
        for run in self.by_runs(runs) {
            buf.clear();
            buf.resize(run.cols.len(), 0.0);
            let rows = run.vals.chunks_exact(run.cols.len());
            for (yk, row) in y[run.rows].iter().zip(rows) {
                for (b, a) in buf.iter_mut().zip(row) {
                    *b += a * yk;
                }
            }
            for (&c, b) in run.cols.iter().zip(buf.iter()) {
                out[pos[c]] += b;
            }
        }
    }
}

/// Consecutive rows over the same columns (see [`Compressed::by_runs`]).
struct Run<'s> {
    rows: std::ops::Range<usize>,
    cols: &'s [usize],
    vals: &'s [f64],
}

/// The subproblem on `n` grid points: `time[i]` = c_i of segment i, `equalities` (E v = e)
/// and `inequalities` (G v <= h), their columns in the interleaved layout (x_i at 2 i,
/// u_i at 2 i + 1).
pub struct Subproblem<'a> {
    pub n: usize,
    pub time: &'a [f64],
    pub equalities: &'a Rows,
    pub inequalities: &'a Rows,
}

/// The duration F(v) (infinite where a segment has x = 0 at both ends).
pub(super) fn duration(time: &[f64], v: &[f64]) -> f64 {
    time.iter()
        .enumerate()
        .map(|(i, c)| c / (v[2 * i].max(0.0).sqrt() + v[2 * i + 2].max(0.0).sqrt()))
        .sum()
}

/// The KKT unknowns' order and the band they need: the variables along the path, each
/// linked equality's multiplier right after the last variable it touches.
struct Layout {
    pos_var: Vec<usize>,
    pos_eq: Vec<usize>,
    size: usize,
    width: usize,
}

impl Layout {
    fn new(
        nv: usize,
        eq: &Compressed,
        linked: &[usize],
        ineq: &Compressed,
        rows: &[usize],
    ) -> Layout {
        let mut last_var: Vec<(usize, usize)> = linked
            .iter()
            .map(|&r| (eq.row(r).map(|(c, _)| c).max().unwrap_or(0), r))
            .collect();
        last_var.sort_unstable();
        let mut pos_var = vec![0; nv];
        let mut pos_eq = vec![0; eq.len()];
        let (mut next, mut e) = (0, 0);
        for (c, pos) in pos_var.iter_mut().enumerate() {
            *pos = next;
            next += 1;
            while e < last_var.len() && last_var[e].0 == c {
                pos_eq[last_var[e].1] = next;
                next += 1;
                e += 1;
            }
        }
        // F couples x_i and x_{i+1}.
        let mut width = (0..nv / 2)
            .skip(1)
            .map(|i| pos_var[2 * i] - pos_var[2 * i - 2])
            .max()
            .unwrap_or(0);
        for &r in rows {
            let cols = ineq.row(r).map(|(c, _)| pos_var[c]);
            let (lo, hi) = cols.fold((usize::MAX, 0), |(lo, hi), p| (lo.min(p), hi.max(p)));
            width = width.max(hi.saturating_sub(lo));
        }
        for &r in linked {
            for (c, _) in eq.row(r) {
                width = width.max(pos_var[c].abs_diff(pos_eq[r]));
            }
        }
        Layout {
            pos_var,
            pos_eq,
            size: next,
            width,
        }
    }
}

/// Minimizes F over the subproblem from `start` (x, u interleaved, 2 n values), which
/// need not be feasible: it is projected onto E v = e and then scaled toward v = 0
/// (keeping the fixed variables) until it is strictly inside every inequality. The
/// solution is returned in the same layout.
pub fn solve(
    sub: &Subproblem,
    start: &[f64],
    warm: Option<&Multipliers>,
    settings: Settings,
) -> Result<Solution, Failure> {
    let nv = 2 * sub.n;
    let eq = Compressed::of(sub.equalities);
    let ineq_all = Compressed::of(sub.inequalities);
    // A warm start belongs to a subproblem with the same rows (`Multipliers`).
    debug_assert!(warm.is_none_or(|w| {
        w.inequalities.len() == ineq_all.len() && w.equalities.len() == eq.len()
    }));

    // Fixed variables: equalities of one term.
    let mut fixed: Vec<Option<f64>> = vec![None; nv];
    let mut linked = Vec::new();
    for r in 0..eq.len() {
        let mut terms = eq.row(r);
        match (terms.next(), terms.next()) {
            (Some((c, a)), None) => fixed[c] = Some(eq.rhs[r] / a),
            _ => linked.push(r),
        }
    }
    let free = |c: usize| fixed[c].is_none();
    let mut v: Vec<f64> = start.to_vec();
    for (vi, f) in v.iter_mut().zip(&fixed) {
        if let Some(f) = f {
            *vi = *f;
        }
    }
    // Rows without a free variable are constant: checked, then dropped.
    let mut rows = Vec::with_capacity(ineq_all.len());
    for r in 0..ineq_all.len() {
        if ineq_all.row(r).any(|(c, _)| free(c)) {
            rows.push(r);
        } else if ineq_all.dot(r, &v) > ineq_all.rhs[r] * (1.0 + 1e-12) + 1e-12 {
            return Err(Failure::NoInteriorPoint { row: r });
        }
    }
    let layout = Layout::new(nv, &eq, &linked, &ineq_all, &rows);
    let bounds = if settings.certify.is_some() {
        variable_box(&ineq_all, &rows, &fixed)
    } else {
        Vec::new()
    };
    let setup = Setup {
        sub,
        eq,
        ineq: ineq_all,
        fixed,
        linked,
        layout,
        bounds,
    };
    // Screening (module docs): the relative slack of every row at v (indexed by row),
    // at most 0 where v breaks it.
    let closeness = |v: &[f64]| -> Vec<f64> {
        let ineq = &setup.ineq;
        let mut out = vec![f64::INFINITY; ineq.len()];
        for &r in &rows {
            let scale: f64 =
                ineq.rhs[r].abs() + ineq.row(r).map(|(c, a)| (a * v[c]).abs()).sum::<f64>();
            out[r] = (ineq.rhs[r] - ineq.dot(r, v)) / scale.max(f64::MIN_POSITIVE);
        }
        out
    };
    let at_start = if settings.screen {
        closeness(&v)
    } else {
        Vec::new()
    };
    let inside = settings.screen && rows.iter().all(|&r| at_start[r] > 0.0);
    let mut taking = if inside {
        near_rows(&setup, &rows, &at_start)
    } else {
        vec![true; setup.ineq.len()]
    };
    let mut iterations = 0;
    loop {
        let kept: Vec<usize> = rows.iter().copied().filter(|&r| taking[r]).collect();
        let solution = match solve_on(&setup, &kept, v.clone(), warm, settings) {
            // A part of the rows the method cannot solve says nothing of all of them.
            Err(_) if kept.len() < rows.len() => {
                taking.fill(true);
                continue;
            }
            solved => solved?,
        };
        iterations += solution.iterations;
        let at_solution = if kept.len() < rows.len() && !solution.certified {
            closeness(&solution.v)
        } else {
            Vec::new()
        };
        // Fewer rows bound the optimum from below too: a certificate holds for all.
        if solution.certified
            || kept.len() == rows.len()
            || rows.iter().all(|&r| taking[r] || at_solution[r] > 0.0)
        {
            return Ok(Solution {
                iterations,
                ..solution
            });
        }
        // The broken rows (at most 0) join with every row near the broken solution.
        for &r in &rows {
            taking[r] |= at_solution[r] <= SCREEN;
        }
    }
}

/// The rows a screened solve starts with (module docs), by row: those of one free
/// variable, those whose relative slack `closeness` at the start is at most [`SCREEN`],
/// and per free variable the nearest row with a positive and with a negative coefficient
/// on it.
fn near_rows(setup: &Setup, rows: &[usize], closeness: &[f64]) -> Vec<bool> {
    let mut taking = vec![false; setup.ineq.len()];
    let mut nearest = vec![[(f64::INFINITY, usize::MAX); 2]; setup.fixed.len()];
    for &r in rows {
        let c_r = closeness[r];
        let mut free_columns = 0;
        for (c, a) in setup.ineq.row(r).filter(|&(c, _)| setup.fixed[c].is_none()) {
            free_columns += 1;
            let side = &mut nearest[c][usize::from(a > 0.0)];
            if c_r < side.0 {
                *side = (c_r, r);
            }
        }
        taking[r] = free_columns == 1 || c_r <= SCREEN;
    }
    for &(_, r) in nearest.iter().flatten() {
        if r != usize::MAX {
            taking[r] = true;
        }
    }
    taking
}

/// What [`solve`] sets up once for the solves on screened rows ([`solve_on`]).
struct Setup<'a> {
    sub: &'a Subproblem<'a>,
    eq: Compressed,
    ineq: Compressed,
    fixed: Vec<Option<f64>>,
    linked: Vec<usize>,
    layout: Layout,
    /// Per variable, an interval that holds it at every feasible point ([`variable_box`]).
    bounds: Vec<(f64, f64)>,
}

/// Per variable, an interval that holds it at every point of the inequality rows `rows`:
/// from the rows of one free variable (x >= 0 and the velocity bounds), then from the
/// rows of two (the torque and acceleration rows, over the other's interval); infinite
/// where no row bounds it. A fixed variable's interval is its value.
fn variable_box(ineq: &Compressed, rows: &[usize], fixed: &[Option<f64>]) -> Vec<(f64, f64)> {
    let mut bounds: Vec<(f64, f64)> = fixed
        .iter()
        .map(|f| f.map_or((f64::NEG_INFINITY, f64::INFINITY), |v| (v, v)))
        .collect();
    for width in [1, 2] {
        for &r in rows {
            let terms: Vec<(usize, f64)> = ineq.row(r).collect();
            let free: Vec<usize> = (0..terms.len())
                .filter(|&t| fixed[terms[t].0].is_none())
                .collect();
            if free.len() != width {
                continue;
            }
            for &t in &free {
                let (c, a) = terms[t];
                // a v_c <= h - sum of the others, at most h - their least value.
                let rest: f64 = (0..terms.len())
                    .filter(|&o| o != t)
                    .map(|o| {
                        let (k, b) = terms[o];
                        let (lo, hi) = bounds[k];
                        (b * lo).min(b * hi)
                    })
                    .sum();
                let limit = (ineq.rhs[r] - rest) / a;
                if limit.is_nan() {
                    continue;
                }
                let bound = &mut bounds[c];
                if a > 0.0 {
                    bound.1 = bound.1.min(limit);
                } else if a < 0.0 {
                    bound.0 = bound.0.max(limit);
                }
            }
        }
    }
    bounds
}

/// The interior-point iteration of [`solve`] on the inequalities `rows` only, from `v`
/// (the fixed variables at their values).
#[expect(
    clippy::too_many_lines,
    reason = "the method's start and its iteration, read in one place"
)]
fn solve_on(
    setup: &Setup,
    rows: &[usize],
    mut v: Vec<f64>,
    warm: Option<&Multipliers>,
    settings: Settings,
) -> Result<Solution, Failure> {
    let Setup {
        sub,
        ref eq,
        ineq: ref ineq_all,
        ref fixed,
        ref linked,
        ref layout,
        ref bounds,
    } = *setup;
    let nv = 2 * sub.n;
    let free = |c: usize| fixed[c].is_none();
    let slack = |r: usize, v: &[f64]| ineq_all.rhs[r] - ineq_all.dot(r, v);
    let Layout {
        ref pos_var,
        ref pos_eq,
        size,
        width,
    } = *layout;
    let mut newton = Newton {
        eq,
        linked,
        fixed,
        layout,
        kkt: SymBand::zeros(size, width),
        factor: None,
        refine: vec![0.0; size],
    };
    let mut rhs = vec![0.0; size];
    let mut step = vec![0.0; size];
    // The start: the point of E v = e nearest to it in relative terms (least squares,
    // each x_i weighted by 1 / x_i^2 so that small ones stay positive, each u by the
    // largest |u|; the fixed variables kept), then the free variables scaled toward 0
    // until strictly interior. Where every fixed value and right-hand side is 0 (rest to
    // rest) scaling keeps E v = e.
    if !linked.is_empty() {
        let x_top = (0..sub.n).map(|i| v[2 * i].abs()).fold(0.0_f64, f64::max);
        let u_top = (0..sub.n)
            .map(|i| v[2 * i + 1].abs())
            .fold(0.0_f64, f64::max);
        let sigma = |c: usize| {
            if c.is_multiple_of(2) {
                v[c].abs().max(1e-9 * x_top).max(f64::MIN_POSITIVE)
            } else {
                u_top.max(1.0)
            }
        };
        newton.kkt.clear();
        rhs.fill(0.0);
        for (c, &p) in pos_var.iter().enumerate() {
            if free(c) {
                let weight = sigma(c).powi(-2);
                newton.kkt.add(p, p, weight);
                rhs[p] = weight * v[c];
            }
        }
        for &r in linked {
            let fixed_part: f64 = eq
                .row(r)
                .filter(|&(c, _)| !free(c))
                .map(|(c, a)| a * v[c])
                .sum();
            rhs[pos_eq[r]] = eq.rhs[r] - fixed_part;
        }
        newton.factor()?;
        newton.solve(&rhs, &mut step);
        for (c, &p) in pos_var.iter().enumerate() {
            if free(c) {
                v[c] = step[p];
            }
        }
    }
    // Scaled toward rest by START_SCALE (WARM_START_SCALE), then halved until strictly
    // inside: a slack is then at least 1 - scale of its value at v = 0 whatever the
    // start's own, so even a start on the boundary (the last iterate) begins inside.
    let base = v.clone();
    let mut scale = if warm.is_some() {
        WARM_START_SCALE
    } else {
        START_SCALE
    };
    loop {
        for c in (0..nv).filter(|&c| free(c)) {
            v[c] = scale * base[c];
        }
        match rows.iter().find(|&&r| slack(r, &v) <= 0.0) {
            None => break,
            Some(&r) if scale < 1e-15 => return Err(Failure::NoInteriorPoint { row: r }),
            Some(_) => scale *= 0.5,
        }
    }
    // The active inequalities as h_k - g_k v >= 0 over the free variables only (the
    // fixed ones folded into h_k), with the KKT positions of their columns.
    let mut active = Compressed {
        ptr: vec![0],
        col: Vec::new(),
        val: Vec::new(),
        rhs: Vec::with_capacity(rows.len()),
    };
    for &r in rows {
        let mut h = ineq_all.rhs[r];
        for (c, a) in ineq_all.row(r) {
            if free(c) {
                active.col.push(c);
                active.val.push(a);
            } else {
                h -= a * v[c];
            }
        }
        active.rhs.push(h);
        active.ptr.push(active.col.len());
    }
    // Runs of consecutive rows over the same columns in the same order (the jerk rows of
    // one sample point: both signs, every joint): their Hessian terms are summed pair by
    // pair before they reach the band, and products with them load each column once.
    let mut groups = vec![0];
    for k in 1..=rows.len() {
        let same = k < rows.len() && {
            let (a, b) = (
                active.ptr[k - 1]..active.ptr[k],
                active.ptr[k]..active.ptr[k + 1],
            );
            active.col[a] == active.col[b]
        };
        if !same {
            groups.push(k);
        }
    }
    let m = active.len();
    let mut buf = Vec::new();
    let mut s = vec![0.0; m];
    active.products(&groups, &v, &mut s, &mut buf);
    for (sk, h) in s.iter_mut().zip(&active.rhs) {
        *sk = h - *sk;
    }
    if let Some(k) = s.iter().position(|&sk| sk <= 0.0) {
        return Err(Failure::NoInteriorPoint { row: rows[k] });
    }
    // The start on the central path of its own duration: lambda_k s_k = F / m (where a
    // barrier method with t = m / F would centre first).
    let mu_start = duration(sub.time, &v).max(f64::MIN_POSITIVE) / m.max(1) as f64;
    // Warm: the last subproblem's multipliers, each within [WARM_FLOOR, 1] of that.
    let mut lambda: Vec<f64> = match warm {
        Some(warm) => rows
            .iter()
            .zip(&s)
            .map(|(&r, &sk)| warm.inequalities[r].clamp(WARM_FLOOR * mu_start / sk, mu_start / sk))
            .collect(),
        None => s.iter().map(|&sk| mu_start / sk).collect(),
    };
    let mut w = warm.map_or_else(|| vec![0.0; eq.len()], |warm| warm.equalities.clone());
    let mut grad = vec![0.0; nv];
    let mut newton_rhs = vec![0.0; size];
    let mut dual = vec![0.0; size];
    let mut dv = vec![0.0; nv];
    let (mut ds_affine, mut dl_affine) = (vec![0.0; m], vec![0.0; m]);
    let (mut ds, mut dl, mut target) = (vec![0.0; m], vec![0.0; m], vec![0.0; m]);
    let mut weight = vec![0.0; m];
    let mut scaled = vec![0.0; m];
    for iteration in 0..MAX_ITERATIONS {
        // The Newton right-hand side without the inequalities' part: -(grad F + E^T w)
        // at the free variables, -(E v - e) at the linked rows.
        gradient(sub.time, &v, &mut grad);
        newton_rhs.fill(0.0);
        for c in (0..nv).filter(|&c| free(c)) {
            newton_rhs[pos_var[c]] = -grad[c];
        }
        let mut primal_ok = true;
        // w^T (E v - e), a term of the lower bound below.
        let mut equality_term = 0.0;
        for &r in linked {
            let mut ev = -eq.rhs[r];
            for (c, a) in eq.row(r) {
                ev += a * v[c];
                if free(c) {
                    newton_rhs[pos_var[c]] -= a * w[r];
                }
            }
            newton_rhs[pos_eq[r]] = -ev;
            equality_term += w[r] * ev;
            primal_ok &= ev.abs() <= 1e-9 * (1.0 + eq.rhs[r].abs());
        }
        // The dual residual grad F + E^T w + G^T lambda at the free variables.
        dual.fill(0.0);
        active.add_transposed(&groups, pos_var, &lambda, &mut dual, &mut buf);
        for c in (0..nv).filter(|&c| free(c)) {
            dual[pos_var[c]] -= newton_rhs[pos_var[c]];
        }
        let gap: f64 = lambda.iter().zip(&s).map(|(l, sk)| l * sk).sum();
        let goal = settings.gap * duration(sub.time, &v);
        let mu = gap / m.max(1) as f64;

        // The Newton matrix: hess F + G^T diag(lambda / s) G on the free variables, E.
        newton.kkt.clear();
        hessian(sub.time, &v, |a, b, h| {
            if free(a) && free(b) {
                newton.kkt.add(pos_var[a], pos_var[b], h);
            }
        });
        for ((wk, lk), sk) in weight.iter_mut().zip(&lambda).zip(&s) {
            *wk = lk / sk;
        }
        for run in active.by_runs(&groups) {
            let width = run.cols.len();
            let weights = &weight[run.rows];
            for p in 0..width {
                let ca = pos_var[run.cols[p]];
                for q in 0..=p {
                    let cb = pos_var[run.cols[q]];
                    let h: f64 = run
                        .vals
                        .chunks_exact(width)
                        .zip(weights)
                        .map(|(row, wk)| row[p] * row[q] * wk)
                        .sum();
                    // A column twice in one row meets itself twice off the diagonal.
                    newton
                        .kkt
                        .add(ca, cb, if ca == cb && p != q { 2.0 * h } else { h });
                }
            }
        }
        newton.factor()?;

        // The directions for a complementarity target tau (lambda_k s_k -> tau_k, `None`:
        // tau = 0, the affine direction):
        // (hess F + G^T D G) dv + E^T dw = -(grad F + E^T w + G^T (tau / s)),
        // E dv = -(E v - e); ds = -G dv, dlambda = (tau - lambda s - lambda ds) / s.
        let mut directions =
            |target: Option<&[f64]>, ds: &mut [f64], dl: &mut [f64], dv: &mut [f64]| {
                rhs.copy_from_slice(&newton_rhs);
                if let Some(target) = target {
                    for ((y, tk), sk) in scaled.iter_mut().zip(target).zip(&s) {
                        *y = -tk / sk;
                    }
                    active.add_transposed(&groups, pos_var, &scaled, &mut rhs, &mut buf);
                }
                newton.solve(&rhs, &mut step);
                for (c, d) in dv.iter_mut().enumerate() {
                    *d = if free(c) { step[pos_var[c]] } else { 0.0 };
                }
                active.products(&groups, dv, ds, &mut buf);
                for k in 0..m {
                    ds[k] = -ds[k];
                    let tau = target.map_or(0.0, |t| t[k]);
                    dl[k] = (tau - lambda[k] * (s[k] + ds[k])) / s[k];
                }
            };
        // Mehrotra's predictor: the affine direction (tau = 0) and how far it could go
        // sets the centering sigma; the corrector aims at sigma mu with the predictor's
        // second-order term.
        directions(None, &mut ds_affine, &mut dl_affine, &mut dv);
        // What the dual residual changes F by along the affine step, the step to the
        // solution: optimal when that, and the complementarity gap lambda^T s (the
        // duality gap at a dual feasible point), are below the goal and E v = e.
        let dual_error: f64 = (0..nv)
            .filter(|&c| free(c))
            .map(|c| (dual[pos_var[c]] * dv[c]).abs())
            .sum();
        let certified = settings.certify.is_some_and(|bound| {
            lower_bound(
                duration(sub.time, &v) - gap + equality_term,
                &v,
                bounds,
                |c| free(c).then(|| dual[pos_var[c]]),
            ) >= bound
        });
        if certified || (primal_ok && gap <= goal && dual_error <= goal) {
            let mut inequalities = vec![0.0; ineq_all.len()];
            for (&r, &l) in rows.iter().zip(&lambda) {
                inequalities[r] = l;
            }
            return Ok(Solution {
                v,
                iterations: iteration + 1,
                rows: rows.len(),
                certified,
                multipliers: Multipliers {
                    inequalities,
                    equalities: w,
                },
            });
        }
        let alpha_p = to_boundary(&s, &ds_affine).min(1.0);
        let alpha_d = to_boundary(&lambda, &dl_affine).min(1.0);
        let mu_affine = (0..m)
            .map(|k| (s[k] + alpha_p * ds_affine[k]) * (lambda[k] + alpha_d * dl_affine[k]))
            .sum::<f64>()
            / m.max(1) as f64;
        // Far from the central path (the dual residual worth more than the gap) the
        // step re-centres at the same mu, as a barrier method's centering would: on
        // the shipped paths Mehrotra's sigma there shrinks mu while F is still far from
        // its optimum, and the steps stall at a few percent of the way to the boundary.
        let sigma = if dual_error > gap {
            1.0
        } else {
            (mu_affine / mu).powi(3).min(1.0)
        };
        for k in 0..m {
            target[k] = sigma * mu - ds_affine[k] * dl_affine[k];
        }
        directions(Some(&target), &mut ds, &mut dl, &mut dv);
        let mut alpha_p = (BOUNDARY_FRACTION * to_boundary(&s, &ds)).min(1.0);
        let mut alpha_d = (BOUNDARY_FRACTION * to_boundary(&lambda, &dl)).min(1.0);
        // Kept in the wide neighbourhood of the central path: no product lambda_k s_k
        // below NEIGHBOURHOOD times their mean after the step.
        for _ in 0..NEIGHBOURHOOD_HALVINGS {
            let products = (0..m).map(|k| (s[k] + alpha_p * ds[k]) * (lambda[k] + alpha_d * dl[k]));
            let (least, sum) = products.fold((f64::INFINITY, 0.0), |(lo, sum), p| {
                (if p < lo { p } else { lo }, sum + p)
            });
            if least >= NEIGHBOURHOOD * sum / m.max(1) as f64 {
                break;
            }
            alpha_p *= 0.5;
            alpha_d *= 0.5;
        }
        for (vc, d) in v.iter_mut().zip(&dv) {
            *vc += alpha_p * d;
        }
        for &r in linked {
            w[r] += alpha_p * step[pos_eq[r]];
        }
        for (lk, d) in lambda.iter_mut().zip(&dl) {
            *lk += alpha_d * d;
        }
        // s = h - G v moves linearly: updated along ds it stays positive (and drifts from
        // h - G v by rounding only).
        for (sk, d) in s.iter_mut().zip(&ds) {
            *sk += alpha_p * d;
        }
    }
    Err(Failure::Numerical {
        detail: format!("the primal-dual method did not converge in {MAX_ITERATIONS} iterations"),
    })
}

/// A lower bound on the optimum over every row (the screened ones too). F is convex, so
/// at the optimum v*, F(v*) >= F(v) + grad F(v)^T (v* - v), and grad F = r - E^T w -
/// G^T lambda with r the dual residual; with E v* = e and G v* <= h (and lambda >= 0,
/// zero on the rows left out) that is at least F(v) - lambda^T s + w^T (E v - e) + r^T
/// (v* - v), whose last term is bounded below over the interval of each variable
/// (`bounds`). `base` is the sum of the first three terms; `residual` gives r at a free
/// variable.
fn lower_bound(
    base: f64,
    v: &[f64],
    bounds: &[(f64, f64)],
    residual: impl Fn(usize) -> Option<f64>,
) -> f64 {
    let mut bound = base;
    for (c, (&vc, &(lo, hi))) in v.iter().zip(bounds).enumerate() {
        match residual(c) {
            Some(r) if r > 0.0 => bound += r * (lo - vc),
            Some(r) if r < 0.0 => bound += r * (hi - vc),
            _ => {}
        }
    }
    bound
}

/// The largest step alpha with x + alpha dx >= 0 (infinite when dx >= 0). A select
/// rather than a branch on the sign of each dx, and a plain comparison rather than
/// `f64::min`'s NaN handling (x > 0, dx finite): the same result, without a
/// data-dependent branch per row.
fn to_boundary(x: &[f64], dx: &[f64]) -> f64 {
    x.iter()
        .zip(dx)
        .map(|(&xk, &d)| if d < 0.0 { -xk / d } else { f64::INFINITY })
        .fold(f64::INFINITY, |least, t| if t < least { t } else { least })
}

/// The Newton (KKT) system in the order of a [`Layout`]. The caller fills the variables'
/// block of `kkt`; [`Newton::factor`] adds E (linked rows, free columns) and the identity
/// of the fixed variables and factors it with both diagonal blocks regularized;
/// [`Newton::solve`] solves with that factor, refined against the unregularized matrix.
struct Newton<'a> {
    eq: &'a Compressed,
    linked: &'a [usize],
    fixed: &'a [Option<f64>],
    layout: &'a Layout,
    kkt: SymBand,
    factor: Option<BandLdlt>,
    refine: Vec<f64>,
}

impl Newton<'_> {
    fn factor(&mut self) -> Result<(), Failure> {
        let (eq, fixed) = (self.eq, self.fixed);
        let Layout {
            pos_var, pos_eq, ..
        } = self.layout;
        let free = |c: usize| fixed[c].is_none();
        for &r in self.linked {
            for (c, a) in eq.row(r) {
                if free(c) {
                    self.kkt.add(pos_eq[r], pos_var[c], a);
                }
            }
        }
        // Each diagonal entry regularized relative to its own scale: a variable's by its
        // diagonal, a multiplier's by its row's Schur complement sum_c a_c^2 / H_cc.
        let diag: Vec<f64> = (0..fixed.len())
            .map(|c| {
                self.kkt
                    .get(pos_var[c], pos_var[c])
                    .abs()
                    .max(f64::MIN_POSITIVE)
            })
            .collect();
        for (c, &p) in pos_var.iter().enumerate() {
            if !free(c) {
                self.kkt.add(p, p, 1.0);
            }
        }
        let mut regularized = self.kkt.clone();
        for (c, &p) in pos_var.iter().enumerate() {
            if free(c) {
                regularized.add(p, p, REGULARIZATION * diag[c]);
            }
        }
        for &r in self.linked {
            let schur: f64 = eq
                .row(r)
                .filter(|&(c, _)| free(c))
                .map(|(c, a)| a * a / diag[c])
                .sum();
            regularized.add(pos_eq[r], pos_eq[r], -REGULARIZATION * schur);
        }
        self.factor = Some(regularized.ldlt().map_err(|row| Failure::Numerical {
            detail: format!("the Newton system has a zero pivot at row {row}"),
        })?);
        Ok(())
    }

    /// Solves K step = rhs with the last factor (of [`Newton::factor`]).
    fn solve(&mut self, rhs: &[f64], step: &mut [f64]) {
        let factor = self.factor.as_ref().expect("the Newton system is factored");
        step.copy_from_slice(rhs);
        factor.solve(step);
        for _ in 0..REFINEMENTS {
            self.kkt.multiply(step, &mut self.refine);
            for (s, r) in self.refine.iter_mut().zip(rhs) {
                *s = r - *s;
            }
            factor.solve(&mut self.refine);
            for (s, d) in step.iter_mut().zip(&self.refine) {
                *s += d;
            }
        }
    }
}

/// The gradient of F at v (x entries; u entries 0).
fn gradient(time: &[f64], v: &[f64], out: &mut [f64]) {
    out.fill(0.0);
    for (i, &c) in time.iter().enumerate() {
        let (p, q) = (v[2 * i].max(0.0).sqrt(), v[2 * i + 2].max(0.0).sqrt());
        let s = p + q;
        // d/dx_i of c / (sqrt x_i + sqrt x_{i+1}) = -c / (2 sqrt(x_i) S^2).
        if p > 0.0 {
            out[2 * i] -= c / (2.0 * p * s * s);
        }
        if q > 0.0 {
            out[2 * i + 2] -= c / (2.0 * q * s * s);
        }
    }
}

/// The Hessian of F entry by entry into `add(a, b, value)` (a >= b counted once; a = b
/// on the diagonal).
fn hessian(time: &[f64], v: &[f64], mut add: impl FnMut(usize, usize, f64)) {
    for (i, &c) in time.iter().enumerate() {
        let (p, q) = (v[2 * i].max(0.0).sqrt(), v[2 * i + 2].max(0.0).sqrt());
        let s = p + q;
        if p > 0.0 {
            add(
                2 * i,
                2 * i,
                c * (2.0 * p + s) / (4.0 * p.powi(3) * s.powi(3)),
            );
        }
        if q > 0.0 {
            add(
                2 * i + 2,
                2 * i + 2,
                c * (2.0 * q + s) / (4.0 * q.powi(3) * s.powi(3)),
            );
        }
        if p > 0.0 && q > 0.0 {
            add(2 * i + 2, 2 * i, c / (2.0 * p * q * s.powi(3)));
        }
    }
}
