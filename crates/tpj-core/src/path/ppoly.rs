//! Storage and evaluation of a piecewise polynomial q(s) and its first three derivatives.
//!
//! Layout (chosen for evaluation, not for input): for segment k, derivative order r in
//! 0..4 and joint j, one cell of [`CELL`] values holding the coefficients of q_j^(r) in
//! ascending powers of (s - s_k), zero-padded: `table[(k * 4 + r) * dof + j][p]`
//! multiplies (s - s_k)^p. An evaluation computes the powers of (s - s_k) once and then
//! takes fixed-length dot products (which the compiler unrolls and vectorizes); one
//! evaluation reads one contiguous block of 4 dof cells.

/// Highest polynomial degree a path piece may have.
pub const MAX_DEGREE: usize = 7;

/// Coefficients per cell: every power up to [`MAX_DEGREE`].
const CELL: usize = MAX_DEGREE + 1;

use crate::robot::MAX_DOF;

/// Number of derivative orders stored: q, q', q'', q'''.
const ORDERS: usize = 4;

/// The pieces of a path: breakpoints and precomputed derivative coefficients.
#[derive(Debug, Clone)]
pub(crate) struct Pieces {
    breaks: Vec<f64>,
    degree: usize,
    dof: usize,
    table: Vec<[f64; CELL]>,
}

impl Pieces {
    /// Builds the pieces from `ascending(k, j, p)`, the coefficient of (s - s_k)^p of joint
    /// j on segment k, p in 0..=degree. The caller has validated `breaks` (>= 2, finite,
    /// strictly increasing), `degree <= MAX_DEGREE` and `dof >= 1`.
    pub(crate) fn new(
        breaks: Vec<f64>,
        degree: usize,
        dof: usize,
        ascending: impl Fn(usize, usize, usize) -> f64,
    ) -> Pieces {
        debug_assert!(breaks.len() >= 2 && degree <= MAX_DEGREE && dof >= 1);
        let segments = breaks.len() - 1;
        let mut table = vec![[0.0; CELL]; segments * ORDERS * dof];
        for k in 0..segments {
            for j in 0..dof {
                let mut c = [0.0; CELL];
                for (p, cp) in c.iter_mut().enumerate().take(degree + 1) {
                    *cp = ascending(k, j, p);
                }
                for r in 0..ORDERS {
                    table[(k * ORDERS + r) * dof + j] = c;
                    // Differentiate: c'[p - 1] = p c[p].
                    for p in 1..CELL {
                        c[p - 1] = c[p] * p as f64;
                    }
                    c[CELL - 1] = 0.0;
                }
            }
        }
        Pieces {
            breaks,
            degree,
            dof,
            table,
        }
    }

    pub(crate) fn dof(&self) -> usize {
        self.dof
    }

    pub(crate) fn degree(&self) -> usize {
        self.degree
    }

    pub(crate) fn breaks(&self) -> &[f64] {
        &self.breaks
    }

    /// Rejects pieces whose values can overflow on their own segment: for every segment k
    /// of length h, h^degree and the bound sum_p |c_p| h^p of each of q, q', q'', q''' must
    /// be finite, which keeps every evaluation on the domain finite. The error names the
    /// segment, the joint and the derivative.
    pub(crate) fn check_bounded(&self) -> crate::Result<()> {
        for (k, b) in self.breaks.windows(2).enumerate() {
            let h = b[1] - b[0];
            let overflow = |r: usize, j: usize| crate::Error::Path {
                index: Some(k),
                joint: Some(j),
                detail: format!(
                    "{} of joint {j} overflows on segment {k} (s in [{}, {}]): breaks or \
                     coefficients too large to evaluate in double precision",
                    ["q", "q'", "q''", "q'''"][r],
                    b[0],
                    b[1]
                ),
            };
            if !h.powi(self.degree as i32).is_finite() {
                return Err(overflow(0, 0));
            }
            for r in 0..ORDERS {
                for j in 0..self.dof {
                    let cell = &self.table[(k * ORDERS + r) * self.dof + j];
                    let (mut bound, mut hp) = (0.0f64, 1.0);
                    for &c in &cell[..=self.degree] {
                        if c != 0.0 {
                            bound += c.abs() * hp;
                        }
                        hp *= h;
                    }
                    if !bound.is_finite() {
                        return Err(overflow(r, j));
                    }
                }
            }
        }
        Ok(())
    }

    /// Index k of the segment [s_k, s_{k+1}) holding `s` (the last segment for s >= s_K,
    /// the first for s < s_1). O(log K).
    fn segment(&self, s: f64) -> usize {
        let k = self.breaks.len() - 1;
        self.breaks[1..k].partition_point(|&b| b <= s)
    }

    /// Writes q^(r)(s) into `outs[r]` for each given output, s clamped to the domain.
    pub(crate) fn eval(&self, s: f64, outs: [Option<&mut [f64]>; ORDERS]) {
        let first = self.breaks[0];
        let last = self.breaks[self.breaks.len() - 1];
        let s = s.clamp(first, last);
        let k = self.segment(s);
        self.eval_piece(k, s - self.breaks[k], outs);
    }

    /// q, q', q'', q''' (`[side][order][joint]`, the first `dof` entries) at interior
    /// breakpoint `k` (1 <= k < K), from the piece on its left (side 0) and on its right
    /// (side 1).
    pub(crate) fn sides_at(&self, k: usize) -> [[[f64; MAX_DOF]; ORDERS]; 2] {
        let mut sides = [[[0.0; MAX_DOF]; ORDERS]; 2];
        let ends = [(k - 1, self.breaks[k] - self.breaks[k - 1]), (k, 0.0)];
        for (side, (piece, t)) in sides.iter_mut().zip(ends) {
            self.eval_piece(piece, t, side.each_mut().map(|o| Some(&mut o[..self.dof])));
        }
        sides
    }

    /// Writes the derivatives of piece `k` at `t = s - s_k` (not clamped: t = s_{k+1} - s_k
    /// gives the limit from the left at s_{k+1}).
    pub(crate) fn eval_piece(&self, k: usize, t: f64, outs: [Option<&mut [f64]>; ORDERS]) {
        // Powers above the degree multiply zero coefficients: left at 0, an overflowing
        // t^p cannot turn into 0 * inf = NaN.
        let mut powers = [0.0; CELL];
        powers[0] = 1.0;
        for p in 1..=self.degree {
            powers[p] = powers[p - 1] * t;
        }
        let block = &self.table[k * ORDERS * self.dof..][..ORDERS * self.dof];
        for (cells, out) in block.chunks_exact(self.dof).zip(outs) {
            let Some(out) = out else { continue };
            for (value, cell) in out[..self.dof].iter_mut().zip(cells) {
                *value = dot(cell, &powers);
            }
        }
    }
}

impl Pieces {
    /// Per joint, the lowest and highest q_j over the whole domain, each with the s where
    /// it occurs: on every segment the ends and the zeros of q'_j inside it, each found by
    /// bisection of a sign change of q'_j on a subdivision of the segment into 8 x degree
    /// parts (two zeros closer than one part, a bump of second order in its width, can be
    /// missed). One sweep evaluates every joint at once. Not for the real-time path:
    /// O(segments x degree) evaluations, and a bisection where a q'_j changes sign.
    pub(crate) fn joint_extremes(&self) -> Vec<Extremes> {
        let n = self.dof;
        let start = (f64::INFINITY, self.breaks[0]);
        let mut e = vec![
            Extremes {
                min: start,
                max: (f64::NEG_INFINITY, self.breaks[0]),
            };
            n
        ];
        let parts = 8 * self.degree.max(1);
        let (mut q, mut d0, mut d1) = ([0.0; MAX_DOF], [0.0; MAX_DOF], [0.0; MAX_DOF]);
        for k in 0..self.breaks.len() - 1 {
            let (s_k, h) = (self.breaks[k], self.breaks[k + 1] - self.breaks[k]);
            // q and q' of every joint at t (q' into `d`).
            let eval = |t: f64, q: &mut [f64; MAX_DOF], d: &mut [f64; MAX_DOF]| {
                self.eval_piece(k, t, [Some(&mut q[..n]), Some(&mut d[..n]), None, None]);
            };
            eval(0.0, &mut q, &mut d0);
            e.iter_mut().zip(&q).for_each(|(e, &q)| e.consider(q, s_k));
            for i in 1..=parts {
                let t1 = h * i as f64 / parts as f64;
                eval(t1, &mut q, &mut d1);
                e.iter_mut()
                    .zip(&q)
                    .for_each(|(e, &q)| e.consider(q, s_k + t1));
                let t0 = h * (i - 1) as f64 / parts as f64;
                for j in (0..n).filter(|&j| d0[j] * d1[j] < 0.0) {
                    let (mut lo, mut hi) = (t0, t1);
                    let (mut qm, mut dm) = ([0.0; MAX_DOF], [0.0; MAX_DOF]);
                    for _ in 0..60 {
                        let mid = 0.5 * (lo + hi);
                        eval(mid, &mut qm, &mut dm);
                        if dm[j] * d0[j] > 0.0 {
                            lo = mid;
                        } else {
                            hi = mid;
                        }
                    }
                    let t = 0.5 * (lo + hi);
                    eval(t, &mut qm, &mut dm);
                    e[j].consider(qm[j], s_k + t);
                }
                d0 = d1;
            }
        }
        e
    }
}

/// The range of one joint over a path: (value, s) of its lowest and highest position.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Extremes {
    pub min: (f64, f64),
    pub max: (f64, f64),
}

impl Extremes {
    fn consider(&mut self, q: f64, s: f64) {
        if q < self.min.0 {
            self.min = (q, s);
        }
        if q > self.max.0 {
            self.max = (q, s);
        }
    }
}

/// sum_p a[p] b[p], in two interleaved partial sums (shorter dependency chain).
#[inline(always)]
fn dot(a: &[f64; CELL], b: &[f64; CELL]) -> f64 {
    let mut even = 0.0;
    let mut odd = 0.0;
    for p in (0..CELL).step_by(2) {
        even += a[p] * b[p];
        odd += a[p + 1] * b[p + 1];
    }
    even + odd
}
