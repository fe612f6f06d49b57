//! TOPP-RA (Pham & Pham 2018) on the first-order *interpolation* discretization.
//!
//! On segment i (from s_i to s_{i+1}, length Δ_i) the path acceleration u_i is constant and
//! x_{i+1} = x_i + 2 Δ_i u_i. Every constraint row holds at *both* ends of the segment with
//! the acceleration actually used there:
//!
//! ```text
//! at s_i:      lo <= a_i u_i + b_i x_i + c_i                          <= hi
//! at s_{i+1}:  lo <= (a_{i+1} + 2 Δ_i b_{i+1}) u_i + b_{i+1} x_i + c_{i+1} <= hi
//! ```
//!
//! and, in between, the two midpoint forms of [`PathConstraints::segment_forms`] that keep
//! the row within its bounds on the whole segment up to third-order terms; together with
//! 0 <= x_i <= x_max_i (joint velocities). So a grid point s_i (0 < i < N-1) is checked
//! with both u_{i-1} and u_i, i.e. on both sides of the acceleration step there.
//!
//! The backward pass computes the controllable sets K_i = [lo_i, hi_i] (the x_i from which
//! x_end can be reached at s_{N-1} within every limit), from K_{N-1} = {x_end}, by two
//! 2-variable LPs per stage (max and min x over the stage's half-planes plus
//! x + 2 Δ u in K_{i+1}; see [`super::seidel`]). The forward pass starts at x_start and picks
//! at every stage the largest u that keeps the rows and x_{i+1} in K_{i+1}, which is a 1-D
//! problem since x_i is known. Both passes run on buffers allocated once per call.
//!
//! Bounds that keep every LP finite (they do not change the solution):
//! - x <= [`X_CAP`] (or 10 max(x_start, x_end) if that is larger) where no velocity limit
//!   applies; a profile reaching it is unconstrained there (sdot up to 1e6 per unit of s);
//! - u in [(lo_{i+1} - x_hi)/(2Δ_i), (hi_{i+1} - x_lo)/(2Δ_i)], which x_i in [x_lo, x_hi]
//!   and x_{i+1} in K_{i+1} imply anyway.
//!
//! Degenerate rows: a row whose coefficients (of u and x) both vanish (relative to
//! [`DEG_TOL`] times its bound and constant) is a pure feasibility check on its constant
//! (a torque of a joint that does not move, e.g. at the ends of a waypoint path, where
//! q' = q'' = 0); a row whose u-coefficient is below [`DEG_TOL`] times its x-coefficient
//! is a bound on x and tightens the box instead of entering the LP.

use crate::constraints::{ConstraintRow, Form, PathConstraints, SEGMENT_FORMS};
use crate::error::{Error, LimitKind, Result};

use super::Profile;
use super::seidel::{Bounds, FEAS_TOL, HalfPlane, Lp2, NONE, Outcome, larger, smaller};

/// Upper bound on x (1/s^2) where no velocity limit bounds it (see the module docs).
pub const X_CAP: f64 = 1e12;

/// Relative size below which a row coefficient counts as zero (see the module docs).
pub const DEG_TOL: f64 = 1e-12;

/// Relative amount by which each upper end hi_i of a controllable set is lowered. Where
/// hi_i lies on the maximum-velocity curve the feasible u interval shrinks to a point, and
/// an x_i a rounding error above it makes the interval empty by ~1e-8 relative (steep
/// rows amplify it); aiming 1e-12 below keeps the greedy pass on feasible ground for a
/// time cost of the same 1e-12.
pub const K_MARGIN: f64 = 1e-12;

/// How a row (at one end of a segment) constrains (u, x).
#[derive(Debug, Clone, Copy, PartialEq)]
enum Shape {
    /// Neither u nor x: `lo <= c <= hi` must simply hold.
    Constant,
    /// Only x.
    XOnly,
    /// Both (or only u).
    General,
}

/// The smallest finite |bound| of a row (0 if none): the scale below which its
/// coefficients count as zero. Not the largest: with asymmetric limits (tau_min = -26,
/// tau_max = 1e20) a tolerance sized by the far bound would drop the near one.
fn bound_scale(row: &ConstraintRow) -> f64 {
    [row.lo, row.hi]
        .into_iter()
        .filter(|v| v.is_finite())
        .map(f64::abs)
        .reduce(f64::min)
        .unwrap_or(0.0)
}

fn shape(alpha: f64, beta: f64, c: f64, row: &ConstraintRow) -> Shape {
    shape_scaled(alpha, beta, c, bound_scale(row))
}

/// [`shape`] with the row's [`bound_scale`] given.
fn shape_scaled(alpha: f64, beta: f64, c: f64, scale: f64) -> Shape {
    let t = DEG_TOL * (scale + c.abs());
    if alpha * alpha + beta * beta <= t * t {
        Shape::Constant
    } else if alpha.abs() <= DEG_TOL * beta.abs() {
        Shape::XOnly
    } else {
        Shape::General
    }
}

/// The forms of row `row` that a stage imposes: all of them, except for a velocity row,
/// whose values at the segment ends are already the bounds x_i <= x_max_i and
/// x_{i+1} <= x_max_{i+1} (the latter through K_{i+1}); only its midpoint forms add to them.
fn imposed_forms(row: &ConstraintRow) -> std::ops::Range<usize> {
    if row.kind == LimitKind::Velocity {
        2..SEGMENT_FORMS
    } else {
        0..SEGMENT_FORMS
    }
}

/// Whether a row with these coefficients involves neither u nor x (see the module docs).
pub(crate) fn is_constant(alpha: f64, beta: f64, c: f64, row: &ConstraintRow) -> bool {
    shape(alpha, beta, c, row) == Shape::Constant
}

/// LP slots per constraint row: an upper and a lower side of each segment form.
const SLOTS_PER_ROW: usize = 2 * SEGMENT_FORMS;

/// Slot layout of one stage's LP: row k has slots `SLOTS_PER_ROW k + 2 form + side` (the
/// forms of [`PathConstraints::segment_forms`]; side 0 = upper bound, 1 = lower bound),
/// then the two K_{i+1} slots.
fn slot(k: usize, form: usize, side: usize) -> usize {
    SLOTS_PER_ROW * k + 2 * form + side
}

/// What emptied a stage: an LP slot, or the velocity bound x <= x_max_i.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Culprit {
    Slot(usize),
    Velocity,
}

/// The per-call workspace: the LP and its box.
struct Stage {
    lp: Lp2,
    bounds: Bounds,
    m: usize,
    /// [`bound_scale`] of every row.
    scales: Vec<f64>,
    /// Whether x = x_lo (index 0) and x = x_hi (index 1) of the loaded box are feasible,
    /// when `load` could tell on the way.
    side_feasible: [Option<bool>; 2],
    /// The segment forms of every row of the stage at hand.
    forms: Vec<[Form; SEGMENT_FORMS]>,
}

impl Stage {
    fn new(pc: &PathConstraints) -> Stage {
        let m = pc.num_rows();
        Stage {
            lp: Lp2::new(SLOTS_PER_ROW * m + 2),
            bounds: Bounds::default(),
            m,
            scales: pc.rows().iter().map(bound_scale).collect(),
            side_feasible: [None; 2],
            forms: vec![[Form::default(); SEGMENT_FORMS]; m],
        }
    }

    /// Loads stage i: rows (all, or only `only`) on segment i, the box, and
    /// x + 2 Δ u in `next` = [lo, hi]. Errs when a constant row fails or the box is empty.
    #[expect(
        clippy::too_many_lines,
        reason = "the backward and forward reachability passes share their per-stage state"
    )]
    fn load(
        &mut self,
        pc: &PathConstraints,
        i: usize,
        next: (f64, f64),
        x_cap: f64,
        only: Option<usize>,
    ) -> std::result::Result<(), Culprit> {
        let grid = pc.grid();
        let two = 2.0 * (grid[i + 1] - grid[i]);
        let mut x_lo = 0.0;
        let mut x_hi = pc.x_segment_max(i).0.min(x_cap);
        let sides_x = [x_lo, x_hi];
        // The u interval of the row half-planes at x = x_lo and x = x_hi as they start, for
        // the quick optimality test of `extreme_x` (valid while no row moves the box).
        let mut side_u = [(f64::NEG_INFINITY, f64::INFINITY); 2];
        let (mut lo_src, mut hi_src) = (Culprit::Velocity, Culprit::Velocity);
        self.lp.clear();
        pc.segment_forms_into(i, &mut self.forms);
        for (k, row) in pc.rows().iter().enumerate() {
            if only.is_some_and(|o| o != k) {
                continue;
            }
            let forms = self.forms[k];
            let scale = self.scales[k];
            for form in imposed_forms(row) {
                let f = forms[form];
                let sh = shape_scaled(f.alpha, f.beta, f.gamma, scale);
                if sh == Shape::General {
                    // Both sides share 1/alpha, also for the u interval at the box sides.
                    let r = 1.0 / f.alpha;
                    for (side, bound, sign) in [(0, row.hi, 1.0), (1, row.lo, -1.0)] {
                        if !bound.is_finite() {
                            continue;
                        }
                        let hp = HalfPlane {
                            alpha: sign * f.alpha,
                            beta: sign * f.beta,
                            gamma: sign * (bound - f.gamma) - f.spread,
                        };
                        let rs = sign * r;
                        for (interval, x) in side_u.iter_mut().zip(sides_x) {
                            let u = (hp.gamma - hp.beta * x) * rs;
                            if rs > 0.0 {
                                interval.1 = smaller(interval.1, u);
                            } else {
                                interval.0 = larger(interval.0, u);
                            }
                        }
                        self.lp.set(slot(k, form, side), hp);
                    }
                    continue;
                }
                for (side, bound, sign) in [(0, row.hi, 1.0), (1, row.lo, -1.0)] {
                    if !bound.is_finite() {
                        continue;
                    }
                    let s = slot(k, form, side);
                    let gamma = sign * (bound - f.gamma) - f.spread;
                    if sh == Shape::Constant {
                        if gamma < -FEAS_TOL * (bound.abs() + f.gamma.abs()) {
                            return Err(Culprit::Slot(s));
                        }
                        continue;
                    }
                    // Only x: sign beta x <= gamma.
                    let (beta, v) = (sign * f.beta, gamma / (sign * f.beta));
                    if beta > 0.0 && v < x_hi {
                        x_hi = v;
                        hi_src = Culprit::Slot(s);
                    } else if beta < 0.0 && v > x_lo {
                        x_lo = v;
                        lo_src = Culprit::Slot(s);
                    }
                }
            }
        }
        if x_lo > x_hi {
            if x_lo - x_hi > FEAS_TOL * (x_lo.abs() + x_hi.abs()) {
                return Err(if hi_src == Culprit::Velocity {
                    lo_src
                } else {
                    hi_src
                });
            }
            let mid = 0.5 * (x_lo + x_hi);
            x_lo = mid;
            x_hi = mid;
        }
        let ks = SLOTS_PER_ROW * self.m;
        self.lp.set(
            ks,
            HalfPlane {
                alpha: two,
                beta: 1.0,
                gamma: next.1,
            },
        );
        self.lp.set(
            ks + 1,
            HalfPlane {
                alpha: -two,
                beta: -1.0,
                gamma: -next.0,
            },
        );
        self.bounds = Bounds {
            u_lo: (next.0 - x_hi) / two,
            u_hi: (next.1 - x_lo) / two,
            x_lo,
            x_hi,
        };
        // At either side of the box, the K_{i+1} half-planes and the u box bound u to
        // [(lo_{i+1} - x) / 2Δ, (hi_{i+1} - x) / 2Δ] within [u_lo, u_hi].
        self.side_feasible = [None; 2];
        if [x_lo, x_hi] == sides_x {
            for (side, ((lo, hi), x)) in side_u.into_iter().zip(sides_x).enumerate() {
                let lo = lo.max((next.0 - x) / two).max(self.bounds.u_lo);
                let hi = hi.min((next.1 - x) / two).min(self.bounds.u_hi);
                self.side_feasible[side] = Some(lo <= hi);
            }
        }
        Ok(())
    }

    /// Max (`dir = 1`) or min (`dir = -1`) of x over the loaded stage. The side of the box
    /// in that direction is tried first (x = 0 for the minimum, the velocity limit for the
    /// maximum, both common): when some u makes it feasible, it is the optimum and no LP is
    /// solved.
    fn extreme_x(&mut self, dir: f64, warm: [usize; 2]) -> Outcome {
        let bounds = self.bounds;
        let (side, index) = if dir > 0.0 {
            (bounds.x_hi, 1)
        } else {
            (bounds.x_lo, 0)
        };
        let feasible =
            self.side_feasible[index].unwrap_or_else(|| self.lp.feasible_at(side, &bounds));
        if feasible {
            return Outcome::Optimal {
                u: f64::NAN,
                x: side,
                active: warm,
            };
        }
        self.lp.maximize([0.0, dir], &bounds, warm)
    }
}

impl Stage {
    /// The u interval that every row allows on segment `i` when x_i = `x`. Forms that do
    /// not involve u are skipped: they are conditions on x_i, which K_i already enforces.
    fn u_interval(&mut self, pc: &PathConstraints, i: usize, x: f64) -> (f64, f64) {
        let (mut lo, mut hi) = (f64::NEG_INFINITY, f64::INFINITY);
        pc.segment_forms_into(i, &mut self.forms);
        for (k, row) in pc.rows().iter().enumerate() {
            let forms = &self.forms[k];
            for f in &forms[imposed_forms(row)] {
                if shape_scaled(f.alpha, f.beta, f.gamma, self.scales[k]) != Shape::General {
                    continue;
                }
                let rest = f.beta * x + f.gamma;
                let r = 1.0 / f.alpha;
                let (l, h) = (
                    (row.lo - rest + f.spread) * r,
                    (row.hi - rest - f.spread) * r,
                );
                let (l, h) = if f.alpha > 0.0 { (l, h) } else { (h, l) };
                lo = larger(lo, l);
                hi = smaller(hi, h);
            }
        }
        (lo, hi)
    }
}

/// Rejects a negative or non-finite squared path velocity.
pub(crate) fn check_x(name: &str, v: f64) -> Result<()> {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        Err(Error::invalid(
            name,
            format!("must be finite and >= 0, got {v}"),
        ))
    }
}

/// The x cap used for a plan with these end values.
fn x_cap(x_start: f64, x_end: f64) -> f64 {
    X_CAP.max(10.0 * x_start.max(x_end))
}

/// Controllable sets and the active half-planes of the last (stage 0) max-x LP.
struct Backward {
    lo: Vec<f64>,
    hi: Vec<f64>,
    /// The u of the vertex where the max-x LP of stage i found hi_i, NaN when no LP was
    /// solved (hi_i at a side of the box, where u is not unique).
    u_at_hi: Vec<f64>,
    active0: [usize; 2],
    /// The workspace of the backward pass, reused by the forward pass.
    stage: Stage,
}

/// The backward pass: K_i = [lo_i, hi_i] from K_{N-1} = {x_end}.
fn backward(pc: &PathConstraints, x_end: f64, x_cap: f64) -> Result<Backward> {
    let n = pc.num_points();
    check_end(pc, x_end)?;
    let mut k_lo = vec![0.0; n];
    let mut k_hi = vec![0.0; n];
    let mut u_at_hi = vec![f64::NAN; n];
    k_lo[n - 1] = x_end;
    k_hi[n - 1] = x_end;
    let mut stage = Stage::new(pc);
    let (mut warm_max, mut warm_min) = ([NONE; 2], [NONE; 2]);
    for i in (0..n - 1).rev() {
        let next = (k_lo[i + 1], k_hi[i + 1]);
        if let Err(c) = stage.load(pc, i, next, x_cap, None) {
            return Err(diagnose(pc, i, next, x_cap, c));
        }
        let hi = match stage.extreme_x(1.0, warm_max) {
            Outcome::Optimal { u, x, active } => {
                warm_max = active;
                u_at_hi[i] = u;
                x
            }
            Outcome::Infeasible { culprit } => {
                return Err(diagnose(pc, i, next, x_cap, Culprit::Slot(culprit)));
            }
        };
        let lo = match stage.extreme_x(-1.0, warm_min) {
            Outcome::Optimal { x, active, .. } => {
                warm_min = active;
                x
            }
            Outcome::Infeasible { culprit } => {
                return Err(diagnose(pc, i, next, x_cap, Culprit::Slot(culprit)));
            }
        };
        let b = stage.bounds;
        // K_MARGIN keeps the forward pass strictly inside the feasible set (see its docs).
        let (mut lo, mut hi) = (lo.max(b.x_lo), (hi * (1.0 - K_MARGIN)).min(b.x_hi));
        if lo > hi {
            let mid = 0.5 * (lo + hi);
            lo = mid;
            hi = mid;
        }
        k_lo[i] = lo;
        k_hi[i] = hi;
    }
    Ok(Backward {
        lo: k_lo,
        hi: k_hi,
        u_at_hi,
        active0: warm_max,
        stage,
    })
}

/// See [`super::controllable_sets`].
pub(crate) fn controllable_sets(pc: &PathConstraints, x_end: f64) -> Result<(Vec<f64>, Vec<f64>)> {
    check_x("x_end", x_end)?;
    let k = backward(pc, x_end, x_cap(0.0, x_end))?;
    Ok((k.lo, k.hi))
}

/// The ends checked and the backward pass run, with `x_start` checked against K_0: what
/// both forward passes ([`solve`], [`envelope`]) start from.
fn backward_from(pc: &PathConstraints, x_start: f64, x_end: f64) -> Result<Backward> {
    check_x("x_start", x_start)?;
    check_x("x_end", x_end)?;
    let k = backward(pc, x_end, x_cap(x_start, x_end))?;
    check_start(pc, x_start, k.lo[0], k.hi[0], k.active0)?;
    Ok(k)
}

/// See [`super::reachability`].
pub(crate) fn solve(pc: &PathConstraints, x_start: f64, x_end: f64) -> Result<Profile> {
    let n = pc.num_points();
    let grid = pc.grid();
    let mut k = backward_from(pc, x_start, x_end)?;
    let (k_lo, k_hi) = (k.lo, k.hi);

    // Forward pass: greedy largest u.
    let mut x = vec![0.0; n];
    let mut u = vec![0.0; n - 1];
    x[0] = x_start;
    for i in 0..n - 1 {
        let two = 2.0 * (grid[i + 1] - grid[i]);
        let xi = x[i];
        let (ui, next) = if i + 2 == n {
            ((x_end - xi) / two, x_end)
        } else if xi == k_hi[i] && k.u_at_hi[i].is_finite() {
            // On the upper end of K_i, 1e-12 below the vertex of the stage's max-x LP, the
            // feasible u shrink to that vertex's u: the LP has already found the step
            // (kept in K_{i+1} and x >= 0, which the vertex, at x = hi_i, meets to rounding).
            let ui = k.u_at_hi[i]
                .min((k_hi[i + 1] - xi) / two)
                .max((k_lo[i + 1] - xi) / two)
                .max(-xi / two);
            (ui, (xi + two * ui).max(0.0))
        } else {
            let (r_lo, r_hi) = k.stage.u_interval(pc, i, xi);
            // Rows are hard; membership of K_{i+1} is kept up to rounding. An interval
            // empty by rounding (x_i on the maximum-velocity curve) splits the excess.
            let ui = if r_lo > r_hi {
                0.5 * (r_lo + r_hi)
            } else {
                r_hi.min((k_hi[i + 1] - xi) / two).max(r_lo)
            };
            let next = xi + two * ui;
            if next < 0.0 {
                (-xi / two, 0.0)
            } else {
                (ui, next)
            }
        };
        u[i] = ui;
        x[i + 1] = next;
    }
    Ok(Profile {
        s: grid.to_vec(),
        x,
        u,
    })
}

/// See [`super::reachable_envelope`].
pub(crate) fn envelope(pc: &PathConstraints, x_start: f64, x_end: f64) -> Result<Profile> {
    let n = pc.num_points();
    let grid = pc.grid();
    let mut k = backward_from(pc, x_start, x_end)?;
    // F_{i+1}.hi = max x_i + 2 Δ u over the stage's rows with x_i in K_i, x_i <= F_i.hi
    // and x_{i+1} in K_{i+1}: the largest x that any profile from the start reaches there
    // (F's lower end is not needed for an upper bound, and dropping it only widens F).
    let mut x = vec![0.0; n];
    x[0] = x_start;
    // The previous stage's optimal vertex, to start the next LP from.
    let mut warm = [NONE; 2];
    for i in 0..n - 1 {
        let two = 2.0 * (grid[i + 1] - grid[i]);
        let next = (k.lo[i + 1], k.hi[i + 1]);
        x[i + 1] = if i + 2 == n {
            x_end
        } else if k
            .stage
            .load(pc, i, next, x_cap(x_start, x_end), None)
            .is_err()
        {
            // Loaded by the backward pass already: it cannot fail now; keep the bound.
            k.hi[i + 1]
        } else {
            let mut bounds = k.stage.bounds;
            bounds.x_lo = bounds.x_lo.max(k.lo[i]);
            bounds.x_hi = bounds.x_hi.min(x[i]);
            if bounds.x_lo > bounds.x_hi {
                bounds.x_lo = bounds.x_hi;
            }
            match k.stage.lp.maximize([two, 1.0], &bounds, warm) {
                Outcome::Optimal { u, x: xi, active } => {
                    warm = active;
                    (xi + two * u).clamp(0.0, k.hi[i + 1])
                }
                Outcome::Infeasible { .. } => k.hi[i + 1].min(x[i] + two * bounds.u_hi.max(0.0)),
            }
        };
    }
    let u = (0..n - 1)
        .map(|i| (x[i + 1] - x[i]) / (2.0 * (grid[i + 1] - grid[i])))
        .collect();
    Ok(Profile {
        s: grid.to_vec(),
        x,
        u,
    })
}

/// Checks K_{N-1} = {x_end}: x_end within the velocity bound, and some u meets every row
/// at s_{N-1}.
fn check_end(pc: &PathConstraints, x_end: f64) -> Result<()> {
    let n = pc.num_points();
    let s = pc.grid()[n - 1];
    let x_max = pc.x_max(n - 1);
    if x_end > x_max * (1.0 + FEAS_TOL) {
        return Err(Error::Infeasible {
            grid_point: n - 1,
            s,
            joint: pc.x_max_joint(n - 1),
            limit: Some(LimitKind::Velocity),
            detail: format!(
                "sdot_end = {:.6} 1/s exceeds the joint velocity limit there (at most {:.6} 1/s)",
                x_end.sqrt(),
                x_max.sqrt()
            ),
        });
    }
    for (k, row) in pc.rows().iter().enumerate() {
        let [a, b, c] = pc.abc(n - 1, k);
        // A row involving u can always be met by some u; only the others can fail here.
        if shape(a, b, c, row) == Shape::General {
            continue;
        }
        let v = b * x_end + c;
        let tol = FEAS_TOL * (v.abs() + bound_scale(row));
        if v < row.lo - tol || v > row.hi + tol {
            return Err(row_error(pc, n - 1, k, x_end, RowContext::Alone));
        }
    }
    Ok(())
}

/// Checks x_start in K_0.
fn check_start(
    pc: &PathConstraints,
    x_start: f64,
    lo: f64,
    hi: f64,
    active: [usize; 2],
) -> Result<()> {
    let s = pc.grid()[0];
    // Relative to the size of K_0 (its lower end may be a rounding error above 0).
    let tol = 1e-9 * hi.max(x_start);
    if x_start > hi + tol {
        let (x_velocity, velocity_joint) = pc.x_segment_max(0);
        let (joint, limit) = if x_start > x_velocity {
            (velocity_joint, Some(LimitKind::Velocity))
        } else {
            match active.iter().find(|&&a| a < SLOTS_PER_ROW * pc.num_rows()) {
                Some(&a) => {
                    let row = pc.rows()[a / SLOTS_PER_ROW];
                    (Some(row.joint), Some(row.kind))
                }
                None => (None, None),
            }
        };
        return Err(Error::Infeasible {
            grid_point: 0,
            s,
            joint,
            limit,
            detail: format!(
                "sdot_start = {:.6} 1/s is too large: at most {:.6} 1/s can be brought to \
                 sdot_end within the limits",
                x_start.sqrt(),
                hi.sqrt()
            ),
        });
    }
    if x_start < lo - tol {
        return Err(Error::Infeasible {
            grid_point: 0,
            s,
            joint: None,
            limit: None,
            detail: format!(
                "sdot_start = {:.6} 1/s is too small: at least {:.6} 1/s is needed to reach \
                 sdot_end within the limits",
                x_start.sqrt(),
                lo.sqrt()
            ),
        });
    }
    Ok(())
}

/// How an infeasible row was found.
#[derive(Debug, Clone, Copy, PartialEq)]
enum RowContext {
    /// The row alone cannot hold (whatever x is reachable downstream).
    Alone,
    /// The row alone cannot hold with x_{i+1} in K_{i+1] = [lo, hi].
    Downstream(f64, f64),
    /// Only together with other rows.
    Combined,
}

/// Names the row (joint and limit kind) responsible for an empty K_i. Runs only on
/// failure, so it may allocate: first each row alone (x free within the velocity bounds),
/// then each row alone against K_{i+1}, then the LP's own culprit.
fn diagnose(
    pc: &PathConstraints,
    i: usize,
    next: (f64, f64),
    x_cap: f64,
    culprit: Culprit,
) -> Error {
    let m = pc.num_rows();
    let free = (0.0, pc.x_max(i + 1).min(x_cap));
    let mut stage = Stage::new(pc);
    for (target, ctx) in [
        (free, RowContext::Alone),
        (next, RowContext::Downstream(next.0, next.1)),
    ] {
        for k in 0..m {
            let feasible = stage.load(pc, i, target, x_cap, Some(k)).is_ok()
                && matches!(stage.extreme_x(1.0, [NONE; 2]), Outcome::Optimal { .. });
            if !feasible {
                return row_error(pc, i, k, 0.0, ctx);
            }
        }
    }
    match culprit {
        Culprit::Slot(s) if s < SLOTS_PER_ROW * m => {
            row_error(pc, i, s / SLOTS_PER_ROW, 0.0, RowContext::Combined)
        }
        _ => Error::Infeasible {
            grid_point: i,
            s: pc.grid()[i],
            joint: pc.x_segment_max(i).1,
            limit: Some(LimitKind::Velocity),
            detail: format!(
                "the joint velocity limits (sdot^2 <= {:.6e}) and the limits on the rest of the \
                 path (sdot^2 in [{:.6e}, {:.6e}] at s = {:.6}) cannot be met together",
                pc.x_segment_max(i).0,
                next.0,
                next.1,
                pc.grid()[i + 1]
            ),
        },
    }
}

/// The error for row `k` failing at grid point `i` (`x` is used for the end point only).
fn row_error(pc: &PathConstraints, i: usize, k: usize, x: f64, ctx: RowContext) -> Error {
    let row = pc.rows()[k];
    let unit = match row.kind {
        LimitKind::Torque => "N·m",
        _ => "rad/s^2",
    };
    let grid = pc.grid();
    let name = match row.kind {
        LimitKind::Velocity => {
            format!("joint {} velocity limit {} rad/s", row.joint, row.hi.sqrt())
        }
        _ => format!(
            "joint {} {} limit [{}, {}] {unit}",
            row.joint, row.kind, row.lo, row.hi
        ),
    };
    // The static part c (gravity, friction) outside the limits, at s_i or s_{i+1}.
    let static_fail = (i..(i + 2).min(grid.len())).find_map(|p| {
        let c = pc.abc(p, k)[2];
        (c > row.hi || c < row.lo).then_some((p, c))
    });
    let detail = match (ctx, static_fail) {
        (RowContext::Alone | RowContext::Combined, Some((p, c)))
            if row.kind == LimitKind::Torque =>
        {
            let [a, b, _] = pc.abc(p, k);
            let moving = a != 0.0 || b != 0.0;
            format!(
                "{name} cannot be met at rest at s = {:.6}: gravity and friction need {c:.6} {unit}{}",
                grid[p],
                if moving {
                    ", and no admissible path acceleration compensates it"
                } else {
                    ""
                }
            )
        }
        (RowContext::Alone, _) if i + 1 == grid.len() => format!(
            "{name} cannot be met at the end of the path (s = {:.6}) with sdot_end = {:.6} 1/s",
            grid[i],
            x.sqrt()
        ),
        (RowContext::Alone, _) => format!(
            "{name} cannot be met on segment [{:.6}, {:.6}] for any admissible path velocity",
            grid[i],
            grid[i + 1]
        ),
        (RowContext::Downstream(lo, hi), _) => format!(
            "{name} cannot be met on segment [{:.6}, {:.6}] while reaching sdot in \
             [{:.6}, {:.6}] 1/s at s = {:.6}, as the rest of the path requires",
            grid[i],
            grid[i + 1],
            lo.sqrt(),
            hi.sqrt(),
            grid[i + 1]
        ),
        (RowContext::Combined, _) => format!(
            "{name} and the other limits cannot be met together on segment [{:.6}, {:.6}]",
            grid[i],
            grid[i + 1]
        ),
    };
    Error::Infeasible {
        grid_point: i,
        s: grid[i],
        joint: Some(row.joint),
        limit: Some(row.kind),
        detail,
    }
}
