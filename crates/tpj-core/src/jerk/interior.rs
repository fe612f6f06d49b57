//! A log-barrier interior-point method for one subproblem of the convex reference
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
//! The barrier method (Boyd & Vandenberghe, ch. 11): for growing t, minimize
//! t F(v) - sum_k log(h_k - g_k v) subject to E v = e by Newton's method with an
//! infeasible start (ch. 10.3), until the duality gap m / t (m inequality rows) is below
//! [`Settings::gap`] times F. Every row of the jerk-limited problem touches the variables
//! of one segment (two neighbouring grid points), and F couples neighbours only, so with
//! the variables and the equality multipliers ordered along the path the Newton (KKT)
//! matrix is banded with a half-bandwidth of a few entries: it is factored by a banded
//! LDL^T in O(N) (`crate::banded`). The KKT matrix is quasi-definite after a small
//! regularization of both diagonal blocks, so the factorization needs no pivoting;
//! iterative refinement against the unregularized matrix removes the regularization from
//! the step.
//!
//! Variables fixed by an equality of one term (the end values) are held at their value
//! and leave the Newton system; rows that then involve no free variable are checked and
//! dropped.

use crate::banded::SymBand;
use crate::topp::convex::Rows;

/// How far the barrier method runs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Settings {
    /// Stop when the duality gap m / t is below this fraction of the duration.
    pub gap: f64,
}

/// Factor on t between two centerings: within the 10-20 the barrier method's literature
/// recommends (Boyd & Vandenberghe, 11.3.3), not tuned; it takes 60-110 Newton steps per
/// subproblem on the shipped paths and the corpus.
const T_GROWTH: f64 = 16.0;
/// Most Newton steps of one centering.
const MAX_NEWTON: usize = 60;
/// A centering ends when half the squared Newton decrement is below this.
const DECREMENT: f64 = 1e-8;
/// Fraction of the largest step to the boundary of the inequalities that is taken.
const BOUNDARY_FRACTION: f64 = 0.99;
/// Relative regularization of the two diagonal blocks of the KKT matrix.
const REGULARIZATION: f64 = 1e-13;
/// Iterative-refinement sweeps per Newton step.
const REFINEMENTS: usize = 2;

/// Why the barrier method stopped without a solution.
#[derive(Debug, Clone, PartialEq)]
pub enum Failure {
    /// No scaling of the start point toward v = 0 is strictly inside row `row` of the
    /// inequalities (0-based in their order), or a row without free variables fails.
    NoInteriorPoint { row: usize },
    /// A Newton system could not be factored or a centering did not converge.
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
#[expect(
    clippy::too_many_lines,
    reason = "the barrier method's set-up and its two loops, read in one place"
)]
pub fn solve(sub: &Subproblem, start: &[f64], settings: Settings) -> Result<Vec<f64>, Failure> {
    let nv = 2 * sub.n;
    let eq = Compressed::of(sub.equalities);
    let ineq_all = Compressed::of(sub.inequalities);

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
    let slack = |r: usize, v: &[f64]| ineq_all.rhs[r] - ineq_all.dot(r, v);
    let layout = Layout::new(nv, &eq, &linked, &ineq_all, &rows);
    let Layout {
        ref pos_var,
        ref pos_eq,
        size,
        width,
    } = layout;
    let mut kkt = SymBand::zeros(size, width);
    let mut rhs = vec![0.0; size];
    let mut step = vec![0.0; size];
    let mut scratch = vec![0.0; size];

    // Adds E (linked rows, free columns) and the identity of the fixed variables to `kkt`;
    // factors it with both diagonal blocks regularized; solves K d = rhs into `step`,
    // refined against the unregularized K.
    let mut refine = vec![0.0; size];
    let mut solve_kkt = |kkt: &mut SymBand, rhs: &[f64], step: &mut [f64]| -> Result<(), Failure> {
        for &r in &linked {
            for (c, a) in eq.row(r) {
                if free(c) {
                    kkt.add(pos_eq[r], pos_var[c], a);
                }
            }
        }
        // Each diagonal entry regularized relative to its own scale: a variable's by its
        // diagonal, a multiplier's by its row's Schur complement sum_c a_c^2 / H_cc.
        let diag: Vec<f64> = (0..nv)
            .map(|c| kkt.get(pos_var[c], pos_var[c]).abs().max(f64::MIN_POSITIVE))
            .collect();
        for (c, &p) in pos_var.iter().enumerate() {
            if !free(c) {
                kkt.add(p, p, 1.0);
            }
        }
        let mut regularized = kkt.clone();
        for (c, &p) in pos_var.iter().enumerate() {
            if free(c) {
                regularized.add(p, p, REGULARIZATION * diag[c]);
            }
        }
        for &r in &linked {
            let schur: f64 = eq
                .row(r)
                .filter(|&(c, _)| free(c))
                .map(|(c, a)| a * a / diag[c])
                .sum();
            regularized.add(pos_eq[r], pos_eq[r], -REGULARIZATION * schur);
        }
        let factor = regularized.ldlt().map_err(|row| Failure::Numerical {
            detail: format!("the Newton system has a zero pivot at row {row}"),
        })?;
        step.copy_from_slice(rhs);
        factor.solve(step);
        for _ in 0..REFINEMENTS {
            kkt.multiply(step, &mut refine);
            for (s, r) in refine.iter_mut().zip(rhs) {
                *s = r - *s;
            }
            factor.solve(&mut refine);
            for (s, d) in step.iter_mut().zip(&refine) {
                *s += d;
            }
        }
        Ok(())
    };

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
        kkt.clear();
        rhs.fill(0.0);
        for (c, &p) in pos_var.iter().enumerate() {
            if free(c) {
                let weight = sigma(c).powi(-2);
                kkt.add(p, p, weight);
                rhs[p] = weight * v[c];
            }
        }
        for &r in &linked {
            let fixed_part: f64 = eq
                .row(r)
                .filter(|&(c, _)| !free(c))
                .map(|(c, a)| a * v[c])
                .sum();
            rhs[pos_eq[r]] = eq.rhs[r] - fixed_part;
        }
        solve_kkt(&mut kkt, &rhs, &mut step)?;
        for (c, &p) in pos_var.iter().enumerate() {
            if free(c) {
                v[c] = step[p];
            }
        }
    }
    // Scaled at least halfway to rest: every slack is then at least half its value at
    // v = 0 (and x half its value), whatever the start's own slacks, so even a start on
    // the boundary (the last iterate) begins well inside.
    let base = v.clone();
    let mut scale = 1.0;
    loop {
        scale *= 0.5;
        for c in (0..nv).filter(|&c| free(c)) {
            v[c] = scale * base[c];
        }
        match rows.iter().find(|&&r| slack(r, &v) <= 0.0) {
            None => break,
            Some(&r) if scale < 1e-15 => return Err(Failure::NoInteriorPoint { row: r }),
            Some(_) => {}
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
    for &r in &rows {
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
    // pair in registers before they reach the band.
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
    let slacks = |v: &[f64], out: &mut [f64]| {
        for (k, s) in out.iter_mut().enumerate() {
            *s = active.rhs[k] - active.dot(k, v);
        }
    };
    let m = active.len();
    let mut s_now = vec![0.0; m];
    let mut s_trial = vec![0.0; m];
    let mut inv_s2 = vec![0.0; m];
    slacks(&v, &mut s_now);

    // The first centering at a duality gap of the start's own duration.
    let mut t = m as f64 / duration(sub.time, &v).max(f64::MIN_POSITIVE);
    let mut w = vec![0.0; eq.len()];
    let mut grad = vec![0.0; nv];
    let mut line = vec![0.0; size];

    // The residual of the centering problem at (v, w) with slacks `s`: t grad F + grad phi
    // + E^T w (free variables) and E v - e (linked rows), in KKT order; its norm.
    let residual =
        |t: f64, v: &[f64], s: &[f64], w: &[f64], out: &mut [f64], grad: &mut [f64]| -> f64 {
            gradient(sub.time, v, grad);
            out.fill(0.0);
            for c in (0..nv).filter(|&c| free(c)) {
                out[pos_var[c]] = t * grad[c];
            }
            for (k, &sk) in s.iter().enumerate() {
                for (c, a) in active.row(k) {
                    out[pos_var[c]] += a / sk;
                }
            }
            for &r in &linked {
                let mut ev = -eq.rhs[r];
                for (c, a) in eq.row(r) {
                    ev += a * v[c];
                    if free(c) {
                        out[pos_var[c]] += a * w[r];
                    }
                }
                out[pos_eq[r]] = ev;
            }
            out.iter().map(|x| x * x).sum::<f64>().sqrt()
        };
    // The barrier objective t F(v) - sum log(s) (infinite outside the interior).
    let barrier = |t: f64, v: &[f64], s: &[f64]| -> f64 {
        if s.iter().any(|&sk| sk <= 0.0) {
            return f64::INFINITY;
        }
        // The logarithm of products of 8 slacks: an eighth of the logarithms, and no
        // product leaves the range of a double (slacks lie within 1e-30 .. 1e30).
        let log_sum: f64 = s.chunks(8).map(|c| c.iter().product::<f64>().ln()).sum();
        t * duration(sub.time, v) - log_sum
    };

    loop {
        // Centering at t.
        let mut converged = false;
        let mut psi = barrier(t, &v, &s_now);
        for _ in 0..MAX_NEWTON {
            let norm = residual(t, &v, &s_now, &w, &mut rhs, &mut grad);
            // The KKT matrix: t hess F + G^T diag(1/s^2) G on the free variables, E.
            kkt.clear();
            hessian(sub.time, &v, t, |a, b, h| {
                if free(a) && free(b) {
                    kkt.add(pos_var[a], pos_var[b], h);
                }
            });
            for (sk, inv) in s_now.iter().zip(inv_s2.iter_mut()) {
                *inv = 1.0 / (sk * sk);
            }
            for group in groups.windows(2) {
                let (first, last) = (group[0], group[1]);
                let width = active.ptr[first + 1] - active.ptr[first];
                for p in 0..width {
                    let ca = pos_var[active.col[active.ptr[first] + p]];
                    for q in 0..=p {
                        let cb = pos_var[active.col[active.ptr[first] + q]];
                        let h: f64 = (first..last)
                            .zip(&inv_s2[first..last])
                            .map(|(k, inv)| {
                                let row = active.ptr[k];
                                active.val[row + p] * active.val[row + q] * inv
                            })
                            .sum();
                        // A column twice in one row meets itself twice off the diagonal.
                        kkt.add(ca, cb, if ca == cb && p != q { 2.0 * h } else { h });
                    }
                }
            }
            for r in rhs.iter_mut() {
                *r = -*r;
            }
            solve_kkt(&mut kkt, &rhs, &mut step)?;
            let dv: Vec<f64> = (0..nv)
                .map(|c| if free(c) { step[pos_var[c]] } else { 0.0 })
                .collect();
            // The Newton decrement dv^T H dv (H: the free block of the KKT matrix).
            line.fill(0.0);
            for c in 0..nv {
                line[pos_var[c]] = dv[c];
            }
            kkt.multiply(&line, &mut scratch);
            let decrement: f64 = (0..nv)
                .filter(|&c| free(c))
                .map(|c| dv[c] * scratch[pos_var[c]])
                .sum::<f64>()
                .abs();
            let primal_ok = linked
                .iter()
                .all(|&r| rhs[pos_eq[r]].abs() <= 1e-9 * (1.0 + eq.rhs[r].abs()));
            // Centered: by the decrement, or where the rest of the centering could gain at
            // most a thousandth of the target gap in duration (at large t rounding limits
            // the decrement before it reaches DECREMENT).
            let near = 0.5 * decrement / t <= 1e-3 * settings.gap * duration(sub.time, &v);
            if primal_ok && (0.5 * decrement <= DECREMENT || near) {
                converged = true;
                break;
            }
            // Largest step that keeps every slack positive.
            let mut alpha_max = f64::INFINITY;
            for (k, &sk) in s_now.iter().enumerate() {
                let ds = active.dot(k, &dv);
                if ds > 0.0 {
                    alpha_max = alpha_max.min(sk / ds);
                }
            }
            let mut alpha = (BOUNDARY_FRACTION * alpha_max).min(1.0);
            let mut dw = vec![0.0; eq.len()];
            for &r in &linked {
                dw[r] = step[pos_eq[r]];
            }
            let mut trial_v = v.clone();
            let mut trial_w = w.clone();
            // Backtracking: on the residual while E v = e is not met yet (the infeasible
            // start), on the barrier objective (Armijo) once it is.
            let mut trial_psi;
            loop {
                for c in 0..nv {
                    trial_v[c] = v[c] + alpha * dv[c];
                }
                for r in 0..eq.len() {
                    trial_w[r] = w[r] + alpha * dw[r];
                }
                slacks(&trial_v, &mut s_trial);
                trial_psi = barrier(t, &trial_v, &s_trial);
                let accepted = if primal_ok {
                    trial_psi < psi && trial_psi <= psi - 0.01 * alpha * decrement
                } else {
                    trial_psi.is_finite()
                        && residual(t, &trial_v, &s_trial, &trial_w, &mut scratch, &mut grad)
                            <= (1.0 - 0.01 * alpha) * norm
                };
                if accepted || alpha < 1e-12 {
                    break;
                }
                alpha *= 0.5;
            }
            if alpha < 1e-12 {
                // No decrease that rounding can see: the point is within decrement / 2t
                // of the center in duration, which is accepted when far below the gap.
                converged =
                    primal_ok && 0.5 * decrement / t <= 0.1 * settings.gap * duration(sub.time, &v);
                break;
            }
            v.copy_from_slice(&trial_v);
            w.copy_from_slice(&trial_w);
            std::mem::swap(&mut s_now, &mut s_trial);
            psi = trial_psi;
        }
        if !converged {
            return Err(Failure::Numerical {
                detail: format!(
                    "a centering did not converge in {MAX_NEWTON} Newton steps at t = {t:.3e}"
                ),
            });
        }
        if m as f64 / t <= settings.gap * duration(sub.time, &v) {
            return Ok(v);
        }
        t *= T_GROWTH;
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

/// The Hessian of F, times `t`, entry by entry into `add(a, b, value)` (a >= b counted
/// once; a = b on the diagonal).
fn hessian(time: &[f64], v: &[f64], t: f64, mut add: impl FnMut(usize, usize, f64)) {
    for (i, &c) in time.iter().enumerate() {
        let (p, q) = (v[2 * i].max(0.0).sqrt(), v[2 * i + 2].max(0.0).sqrt());
        let s = p + q;
        let c = t * c;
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
