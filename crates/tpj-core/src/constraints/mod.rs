//! Per-grid-point constraint coefficients of the path-parameterization problem
//! (Eq. 3-5 of the paper): torque, joint velocity and joint acceleration limits expressed
//! on (u, x) = (sddot, sdot^2).
//!
//! # Layout
//!
//! Every grid point carries the same `m` constraint *rows*, each of the form
//!
//! ```text
//! lo_k <= a_k u + b_k x + c_k <= hi_k        (u = sddot, x = sdot^2, both 1/s^2)
//! ```
//!
//! - rows `0..n` are the joint torques of Eq. (5): `a = M q'`, `b = M q'' + C(q, q') q'`,
//!   `c = g + F sign(q')`, bounds `[tau_min_j, tau_max_j]` (N·m or N; a bound may be
//!   infinite, in which case that side is simply absent);
//! - then one row per joint with a finite acceleration limit, in joint order:
//!   `a = q'_j`, `b = q''_j`, `c = 0`, bounds `[-qdd_max_j, qdd_max_j]` (rad/s^2);
//! - then one row per joint with a finite velocity limit, on the squared joint velocity
//!   qd_j^2 = q'_j^2 x: `a = 0`, `b = q'_j^2`, `c = 0`, bounds `[-inf, qd_max_j^2]`
//!   (rad^2/s^2); at the grid points the same limits are also kept as one upper bound,
//!   `x <= x_max = min_j (qd_max_j / |q'_j|)^2` over joints with `q'_j != 0` (`+inf` when
//!   no joint limits it), with the joint that sets it; the rows add what happens between
//!   grid points (see below).
//!
//! Coefficients are stored flat and row-major: row `k` at grid point `i` is entry
//! `i * m + k` of one array holding a, b, c there and at the midpoint of the segment that
//! starts there, so that the forms of a segment read two neighbouring entries. Each row
//! knows its joint and [`LimitKind`], so an infeasible plan can say which limit of which
//! joint could not be met.
//!
//! # Between grid points
//!
//! On segment i, from s_i to s_{i+1} = s_i + Δ_i, the planners keep u_i constant, so
//! x(s) = x_i + 2 (s - s_i) u_i and every row is a function f(s) = A(s) u_i + B(s) x_i + c(s)
//! with A = a + 2 (s - s_i) b, B = b. [`PathConstraints::segment_forms`] gives the linear
//! forms that the planners impose on (u_i, x_i) so that f stays within [lo, hi] on the
//! whole segment, not only at its ends: the values f_0, f_1 at both ends, and, with the
//! midpoint value f_m (a, b, c at the midpoint by cubic interpolation of the grid values
//! of one piece of the path, or by RNEA where a piece has fewer than four; see "Grid"),
//! the two forms f_m +- (f_0 - f_1) / 2. Together they bound the quadratic through f_0,
//! f_m, f_1, whose maximum is at most max(f_0, f_1) + max(0, f_m - (f_0 + f_1) / 2) (and
//! symmetrically its minimum). What remains is the cubic-and-higher part of f, third order
//! in Δ: docs/benchmarks.md reports the largest violation measured at 1 kHz.
//!
//! # Grid
//!
//! [`PathConstraints::build`] spreads `grid_points` points over `[s_start, s_end]` (both
//! ends included), uniformly, except that every breakpoint of the path where q''' jumps
//! ([`crate::Path::third_derivative_jumps`]) is a grid point and the pieces between them
//! are each uniform, their intervals shared out by length (more points than asked for
//! only when there are more such pieces than intervals). Given piecewise polynomials
//! are C^2 ([`crate::Path::from_ppoly`]), so a, b, c are continuous across a breakpoint,
//! but b's slope jumps with q''' (a cubic spline's knots): on a segment across such a
//! knot the quadratic bound above holds only to second order (up to 1.2% of a limit at
//! 1 kHz on the corpus's cubic splines), and with the knot on the grid, and no midpoint
//! stencil across it, it is third order again.
//! Waypoint splines are C^4: their grid is uniform.

pub(crate) mod coefficient_table;
pub(crate) mod jerk;
pub(crate) mod point;

use crate::error::{Error, LimitKind, Result};
use crate::{Path, Robot};

/// Per-joint limits used by a plan (length n each). `f64::INFINITY` = unconstrained
/// (for `tau_min`: `-inf`). Units: N·m, rad/s, rad/s^2.
#[derive(Debug, Clone, PartialEq)]
pub struct Limits {
    pub tau_min: Vec<f64>,
    pub tau_max: Vec<f64>,
    pub qd_max: Vec<f64>,
    pub qdd_max: Vec<f64>,
}

/// What one constraint row limits: `lo <= a u + b x + c <= hi` at every grid point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ConstraintRow {
    /// The joint the row belongs to (0-based, base to tip).
    pub joint: usize,
    /// [`LimitKind::Torque`] (N·m / N), [`LimitKind::Acceleration`] (rad/s^2 / m/s^2) or
    /// [`LimitKind::Velocity`] (on the squared velocity, rad^2/s^2 / m^2/s^2).
    pub kind: LimitKind,
    /// Lower bound, possibly `-inf`.
    pub lo: f64,
    /// Upper bound, possibly `+inf`; `lo <= hi`.
    pub hi: f64,
}

/// Precomputed per-grid-point path data, for planning without a [`Robot`] and a [`Path`]
/// (tests, or a caller that has its own dynamics). Every array is `grid.len() x dof`,
/// row-major (the values of grid point `i` are at `i * dof .. (i + 1) * dof`).
#[derive(Debug, Clone, Copy)]
pub struct PathCoefficients<'a> {
    /// The grid s_0 < ... < s_{N-1}, N >= 2.
    pub grid: &'a [f64],
    /// Number of joints n >= 1.
    pub dof: usize,
    /// q'(s_i).
    pub dq: &'a [f64],
    /// q''(s_i).
    pub ddq: &'a [f64],
    /// Torque coefficient of sddot, `M q'` (N·m·s^2).
    pub a: &'a [f64],
    /// Torque coefficient of sdot^2, `M q'' + C(q, q') q'` (N·m·s^2).
    pub b: &'a [f64],
    /// Velocity-independent torque, `g + F sign(q')` (N·m).
    pub c: &'a [f64],
}

/// The coefficients of every constraint at every grid point s_0 < ... < s_{N-1}.
///
/// Invariants: `grid` is finite and strictly increasing with N >= 2; every coefficient is
/// finite; `x_max[i] > 0` (possibly `+inf`); every row has `lo <= hi` and at least one
/// finite bound or is a torque row (torque rows are always present, one per joint).
#[derive(Debug, Clone)]
pub struct PathConstraints {
    grid: Vec<f64>,
    dof: usize,
    rows: Vec<ConstraintRow>,
    /// N x m, row-major (the midpoint values of the last grid point are unused, 0).
    coefficients: Vec<RowCoefficients>,
    /// Upper bound on x from the joint velocity limits, per grid point (1/s^2).
    x_max: Vec<f64>,
    /// The joint setting `x_max[i]`, `None` when `x_max[i]` is infinite.
    x_max_joint: Vec<Option<usize>>,
    /// Per segment i, the bound on x_i from the velocity limits at s_i and inside the
    /// segment (the x-only midpoint form of [`velocity_midpoint_forms`]), with the joint
    /// that sets it (1/s^2; `+inf` and `None` when no joint limits it).
    x_segment_max: Vec<(f64, Option<usize>)>,
    /// Coulomb friction F of the joint of each row (N·m; 0 for rows other than torque).
    friction: Vec<f64>,
    /// sign(q'_j) at every grid point, N x dof, row-major.
    dq_sign: Vec<f64>,
}

/// The coefficients of one row at one grid point s_i: `[a, b, c]` there, and at the
/// midpoint of segment i by cubic interpolation of the grid values, where c is the
/// friction-free part c - F sign(q') (friction jumps where a joint reverses).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
struct RowCoefficients {
    at: [f64; 3],
    mid: [f64; 3],
}

/// [a, b, c] of `row` at one path point from the torque coefficients there (`torque`:
/// a, b, c per joint) and q', q'': the torque rows come first, one per joint, then the
/// acceleration rows (a = q'_j, b = q''_j) and the velocity rows (b = q'_j^2).
fn row_coefficients(row: &ConstraintRow, torque: [&[f64]; 3], dq: &[f64], ddq: &[f64]) -> [f64; 3] {
    let j = row.joint;
    match row.kind {
        LimitKind::Torque => [torque[0][j], torque[1][j], torque[2][j]],
        LimitKind::Velocity => [0.0, dq[j] * dq[j], 0.0],
        _ => [dq[j], ddq[j], 0.0],
    }
}

/// Smallest torque limit [`PathConstraints::build`] accepts, as a fraction of the largest
/// static torque |g + F sign(q')| on the grid. RNEA's rounding on the 6-axis arm is
/// about 3e-16 of that torque (1.4e-14 N·m on the vertical base joint, whose gravity
/// torque is exactly 0, against 45 N·m on the shoulder): at this floor it is 3e-8 of the
/// limit, far inside the jerk methods' verification tolerance of 1e-6.
pub const TORQUE_RESOLUTION: f64 = 1e-8;

/// Number of linear forms per row and segment in [`PathConstraints::segment_forms`].
pub const SEGMENT_FORMS: usize = 4;

/// A linear form `alpha u + beta x + gamma` in (u, x) = (sddot, sdot^2) of one segment.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Form {
    pub alpha: f64,
    pub beta: f64,
    pub gamma: f64,
    /// Uncertainty of the row's value, >= 0: it lies in [f - spread, f + spread], so the
    /// form is imposed as `lo <= f - spread` and `f + spread <= hi`. Nonzero only for the
    /// torque of a joint whose direction reverses on the segment: its Coulomb friction
    /// F sign(qd) takes both signs there, and `gamma` then holds the friction-free part.
    pub spread: f64,
}

impl Form {
    fn combine(self, w: f64, other: Form) -> Form {
        Form {
            alpha: self.alpha + w * other.alpha,
            beta: self.beta + w * other.beta,
            gamma: self.gamma + w * other.gamma,
            spread: self.spread,
        }
    }
}

/// The first of the four grid points whose cubic interpolates the midpoint of segment `i`
/// (0 on grids of fewer than four points): of the stencils that contain the segment, the
/// centred one, else one shifted by a point, that has no kink strictly inside (a grid
/// point where the coefficients' slope may jump, `kink[p]`); `None` when each has one
/// (kinks less than three steps apart), and the midpoint must be evaluated.
fn midpoint_stencil(i: usize, kink: &[bool]) -> Option<usize> {
    let n = kink.len();
    if n < 4 {
        return Some(0);
    }
    let last_first = n - 4;
    [i.saturating_sub(1), i, i.saturating_sub(2)]
        .into_iter()
        .map(|first| first.min(last_first))
        .filter(|&first| first <= i && i < first + 3)
        .find(|&first| !kink[first + 1..first + 3].iter().any(|&k| k))
}

/// The weights w of the cubic interpolation at the midpoint of segment `i` through the
/// grid points `first..first + 4` (fewer on grids of fewer than four points; unused
/// weights are 0): the midpoint value of v is sum_l w_l v(first + l).
fn midpoint_weights(grid: &[f64], i: usize, first: usize) -> [f64; 4] {
    let width = grid.len().min(4);
    let s = 0.5 * (grid[i] + grid[i + 1]);
    let mut w = [0.0; 4];
    for (l, wl) in w.iter_mut().enumerate().take(width) {
        let (mut num, mut den) = (1.0, 1.0);
        for o in (0..width).filter(|&o| o != l) {
            num *= s - grid[first + o];
            den *= grid[first + l] - grid[first + o];
        }
        *wl = num / den;
    }
    w
}

/// A grid over [s0, s1] through the sorted interior `knots`, uniform on each piece between
/// them: `grid_points - 1` intervals (or one per piece where there are more pieces than
/// that) shared out in proportion to the pieces' lengths by largest remainder, at least
/// one each. Without knots it is the uniform grid; with a few, every step is within
/// 1 / (2 n_k) of the uniform one on a piece of n_k intervals. Strictly increasing, both
/// ends included; with it, which grid points are knots. O(K log K) in the number of
/// pieces.
fn grid_through(s0: f64, s1: f64, grid_points: usize, knots: &[f64]) -> (Vec<f64>, Vec<bool>) {
    let bounds: Vec<f64> = std::iter::once(s0)
        .chain(knots.iter().copied())
        .chain(std::iter::once(s1))
        .collect();
    let pieces = bounds.len() - 1;
    let total = (grid_points - 1).max(pieces);
    let quota: Vec<f64> = bounds
        .windows(2)
        .map(|w| total as f64 * (w[1] - w[0]) / (s1 - s0))
        .collect();
    let mut intervals: Vec<usize> = quota.iter().map(|q| (q.floor() as usize).max(1)).collect();
    let assigned: usize = intervals.iter().sum();
    // Order the pieces by how far their share is above what they got; the first ones get
    // an interval more when some are left, the last ones (with more than one) give one
    // back when the minimum of one took too many.
    let mut order: Vec<usize> = (0..pieces).collect();
    let remainder = |k: usize| quota[k] - intervals[k] as f64;
    order.sort_by(|&a, &b| remainder(b).total_cmp(&remainder(a)));
    if assigned < total {
        for &k in &order[..total - assigned] {
            intervals[k] += 1;
        }
    } else {
        let mut excess = assigned - total;
        for &k in order.iter().rev() {
            if excess == 0 {
                break;
            }
            if intervals[k] > 1 {
                intervals[k] -= 1;
                excess -= 1;
            }
        }
    }
    let mut grid = Vec::with_capacity(total + 1);
    let mut kink = Vec::with_capacity(total + 1);
    for (piece, (w, &n)) in bounds.windows(2).zip(&intervals).enumerate() {
        grid.extend((0..n).map(|i| w[0] + (w[1] - w[0]) * (i as f64 / n as f64)));
        kink.extend((0..n).map(|i| i == 0 && piece > 0));
    }
    grid.push(s1);
    kink.push(false);
    (grid, kink)
}

/// Largest ratio of the largest to the smallest q'_j^2 on a segment for which a velocity
/// row uses [`velocity_midpoint_forms`].
const FLAT_VELOCITY_ROW: f64 = 1.5;

/// The midpoint forms of a velocity row (b = q'_j^2 at [start, end, mid], finite bound
/// `hi` = qd_max^2, which the forms compare with) written on the squared-velocity limit X(s) = hi / b(s) instead of on
/// b x: with g = X - x, quadratic through its values at the ends and the midpoint, g >= 0
/// on the segment when g_0, g_1 >= 0 (the velocity bounds at the grid points) and
/// g_m -+ (g_0 - g_1) / 2 >= 0, i.e. x_i <= X_m + (X_0 - X_1) / 2 and
/// x_{i+1} = x_i + 2 Δ u_i <= X_m - (X_0 - X_1) / 2. The same third-order bound as the
/// generic forms on b x, but monotone in u: the forms on b x have a u-coefficient
/// Δ (b_m - b_1) that nearly cancels where b is flat, and then let a huge deceleration
/// buy a slightly higher x_i (the greedy pass takes it and crashes to x = 0 at the next
/// grid point). Where b varies by more than [`FLAT_VELOCITY_ROW`] on the segment that
/// coefficient does not cancel, while X = hi / b may curve too much for its quadratic
/// model (near q'_j = 0, X grows without bound): the generic forms apply there (`None`).
fn velocity_midpoint_forms(half: f64, b: [f64; 3]) -> Option<[Form; 2]> {
    let [b0, b1, bm] = b;
    let (least, most) = (b0.min(b1).min(bm), b0.max(b1).max(bm));
    if !(least > 0.0 && most <= FLAT_VELOCITY_ROW * least) {
        return None;
    }
    // X_m +- (X_0 - X_1) / 2 = hi (p +- q) / (p b_m) with X = hi / b, p = 2 b_0 b_1 and
    // q = b_m (b_1 - b_0): the forms are beta x <= hi with beta = p b_m / (p +- q).
    let (p, q) = (2.0 * b0 * b1, bm * (b1 - b0));
    let (start, end) = (p + q, p - q);
    if !(start > 0.0 && end > 0.0) {
        return None;
    }
    let (b_start, b_end) = (p * bm / start, p * bm / end);
    Some([
        Form {
            alpha: 0.0,
            beta: b_start,
            gamma: 0.0,
            spread: 0.0,
        },
        Form {
            alpha: 4.0 * half * b_end,
            beta: b_end,
            gamma: 0.0,
            spread: 0.0,
        },
    ])
}

/// The segment forms of one row from its values at the segment start, end and midpoint
/// (`a`, `b`, `c` each as [start, end, mid]; the midpoint c without friction), the half
/// segment length and the friction terms [F sign(q') at start, at end, F].
#[inline(always)]
fn forms_of(
    half: f64,
    a: [f64; 3],
    b: [f64; 3],
    c: [f64; 3],
    friction: [f64; 3],
) -> [Form; SEGMENT_FORMS] {
    let [f0, f1, f] = friction;
    // Friction keeps one sign on the segment unless the joint reverses (or stops) there.
    let (c0, c1, c_mid, spread) = if f0 == f1 {
        (c[0], c[1], c[2] + f0, 0.0)
    } else {
        (c[0] - f0, c[1] - f1, c[2], f)
    };
    let start = Form {
        alpha: a[0],
        beta: b[0],
        gamma: c0,
        spread,
    };
    let end = Form {
        alpha: a[1] + 4.0 * half * b[1],
        beta: b[1],
        gamma: c1,
        spread,
    };
    let middle = Form {
        alpha: a[2] + 2.0 * half * b[2],
        beta: b[2],
        gamma: c_mid,
        spread,
    };
    let slope = start.combine(-1.0, end);
    [
        start,
        end,
        middle.combine(0.5, slope),
        middle.combine(-0.5, slope),
    ]
}

impl PathConstraints {
    /// Evaluates the path and the robot's path dynamics at `grid_points` points spread
    /// over the path's domain and builds every constraint row.
    pub fn build(
        robot: &Robot,
        path: &Path,
        limits: &Limits,
        grid_points: usize,
    ) -> crate::Result<PathConstraints> {
        let n = robot.dof();
        crate::validate::same_joints(path, robot)?;
        if grid_points < 2 {
            return Err(Error::invalid(
                "grid_points",
                format!("must be >= 2, got {grid_points}"),
            ));
        }
        let (s0, s1) = (path.s_start(), path.s_end());
        if !(s0.is_finite() && s1.is_finite() && s1 > s0) {
            return Err(Error::path(format!(
                "domain [{s0}, {s1}] is not a finite, non-empty interval"
            )));
        }
        let (grid, kink) = grid_through(s0, s1, grid_points, &path.third_derivative_jumps());
        let mut pc = Self::allocate(grid, n, limits)?;
        let urdf = robot.limits();
        for (f, row) in pc.friction.iter_mut().zip(&pc.rows) {
            if row.kind == LimitKind::Torque {
                *f = urdf[row.joint].friction;
            }
        }
        let mut q = vec![0.0; n];
        let mut dq = vec![0.0; n];
        let mut ddq = vec![0.0; n];
        let (mut a, mut b, mut c) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        for i in 0..pc.grid.len() {
            path.eval(
                pc.grid[i],
                Some(&mut q),
                Some(&mut dq),
                Some(&mut ddq),
                None,
            );
            robot.path_dynamics(&q, &dq, &ddq, &mut a, &mut b, &mut c);
            pc.push_point([&a, &b, &c], &dq, &ddq, limits);
        }
        pc.check_finite()?;
        pc.check_torque_resolution()?;
        pc.release_end_friction();
        for i in pc.fill_midpoint_coefficients(&kink) {
            let s = 0.5 * (pc.grid[i] + pc.grid[i + 1]);
            path.eval(s, Some(&mut q), Some(&mut dq), Some(&mut ddq), None);
            robot.path_dynamics(&q, &dq, &ddq, &mut a, &mut b, &mut c);
            let m = pc.rows.len();
            for (k, row) in pc.rows.iter().enumerate() {
                let mut mid = row_coefficients(row, [&a, &b, &c], &dq, &ddq);
                mid[2] -= pc.friction[k] * crate::robot::sign(dq[row.joint]);
                pc.coefficients[i * m + k].mid = mid;
            }
        }
        pc.fill_segment_velocity_bounds();
        Ok(pc)
    }

    /// Builds the constraints from precomputed per-grid-point coefficients: the way to plan
    /// on dynamics computed elsewhere, or on synthetic problems (a double integrator is
    /// `dof = 1, dq = 1, ddq = 0, a = 1, b = 0, c = 0`). Rows are laid out as in
    /// [`PathConstraints::build`].
    pub fn from_coefficients(
        coefficients: &PathCoefficients<'_>,
        limits: &Limits,
    ) -> Result<PathConstraints> {
        let PathCoefficients {
            grid,
            dof,
            dq,
            ddq,
            a,
            b,
            c,
        } = *coefficients;
        if dof == 0 {
            return Err(Error::invalid("dof", "must be >= 1"));
        }
        if grid.len() < 2 {
            return Err(Error::invalid(
                "grid",
                format!("needs >= 2 points, got {}", grid.len()),
            ));
        }
        crate::validate::finite("grid", grid)?;
        if let Some(i) = grid.windows(2).position(|w| w[1] <= w[0]) {
            return Err(Error::invalid(
                format!("grid[{}]", i + 1),
                format!("must be > grid[{i}] = {}, got {}", grid[i], grid[i + 1]),
            ));
        }
        let len = grid.len() * dof;
        for (name, v) in [("dq", dq), ("ddq", ddq), ("a", a), ("b", b), ("c", c)] {
            crate::validate::length(name, v, len)?;
            crate::validate::finite(name, v)?;
        }
        let mut pc = Self::allocate(grid.to_vec(), dof, limits)?;
        for i in 0..grid.len() {
            let src = i * dof..(i + 1) * dof;
            let torque = [&a[src.clone()], &b[src.clone()], &c[src.clone()]];
            pc.push_point(torque, &dq[src.clone()], &ddq[src], limits);
        }
        let unfilled = pc.fill_midpoint_coefficients(&vec![false; grid.len()]);
        debug_assert!(
            unfilled.is_empty(),
            "without kinks every midpoint has a stencil"
        );
        pc.fill_segment_velocity_bounds();
        Ok(pc)
    }

    /// Checks `limits` against `dof` and allocates every array (no coefficients yet: the
    /// grid points are pushed in order by [`PathConstraints::push_point`]).
    fn allocate(grid: Vec<f64>, dof: usize, limits: &Limits) -> Result<PathConstraints> {
        for (name, v) in [
            ("tau_min", &limits.tau_min),
            ("tau_max", &limits.tau_max),
            ("qd_max", &limits.qd_max),
            ("qdd_max", &limits.qdd_max),
        ] {
            crate::validate::length(name, v, dof)?;
            if let Some(j) = v.iter().position(|x| x.is_nan()) {
                return Err(Error::invalid(format!("{name}[{j}]"), "must not be NaN"));
            }
        }
        for j in 0..dof {
            let (lo, hi) = (limits.tau_min[j], limits.tau_max[j]);
            if lo > hi {
                return Err(Error::invalid(
                    format!("tau_min[{j}]"),
                    format!("must be <= tau_max[{j}] = {hi}, got {lo}"),
                ));
            }
            for (name, v) in [("qd_max", limits.qd_max[j]), ("qdd_max", limits.qdd_max[j])] {
                if v <= 0.0 {
                    return Err(Error::invalid(
                        format!("{name}[{j}]"),
                        format!("must be > 0, got {v}"),
                    ));
                }
            }
        }
        // One row per joint with a finite limit of each kind, kind by kind.
        let mut rows = Vec::new();
        for kind in [
            LimitKind::Torque,
            LimitKind::Acceleration,
            LimitKind::Velocity,
        ] {
            for j in 0..dof {
                let (lo, hi) = match kind {
                    LimitKind::Torque => (limits.tau_min[j], limits.tau_max[j]),
                    LimitKind::Acceleration => (-limits.qdd_max[j], limits.qdd_max[j]),
                    _ => (f64::NEG_INFINITY, limits.qd_max[j].powi(2)),
                };
                // Torque rows are always present (the layout promises rows 0..n).
                if kind == LimitKind::Torque || hi.is_finite() {
                    rows.push(ConstraintRow {
                        joint: j,
                        kind,
                        lo,
                        hi,
                    });
                }
            }
        }
        let n_points = grid.len();
        let rows_len = rows.len();
        let len = n_points * rows_len;
        Ok(PathConstraints {
            grid,
            dof,
            coefficients: Vec::with_capacity(len),
            x_max: vec![f64::INFINITY; n_points],
            x_max_joint: vec![None; n_points],
            x_segment_max: Vec::new(),
            friction: vec![0.0; rows_len],
            dq_sign: vec![0.0; n_points * dof],
            rows,
        })
    }

    /// The segments' interior velocity bounds, from the midpoint coefficients.
    fn fill_segment_velocity_bounds(&mut self) {
        let (n, m) = (self.grid.len(), self.rows.len());
        let velocity_rows: Vec<usize> = (0..m)
            .filter(|&k| self.rows[k].kind == LimitKind::Velocity)
            .collect();
        self.x_segment_max = (0..n - 1)
            .map(|i| {
                let half = 0.5 * (self.grid[i + 1] - self.grid[i]);
                let bound = |&k: &usize| {
                    let (here, next) = (
                        &self.coefficients[i * m + k],
                        &self.coefficients[(i + 1) * m + k],
                    );
                    let b = [here.at[1], next.at[1], here.mid[1]];
                    // The x-only form beta x <= hi, or nothing (generic forms).
                    let x = velocity_midpoint_forms(half, b)
                        .map_or(f64::INFINITY, |forms| self.rows[k].hi / forms[0].beta);
                    (x, Some(self.rows[k].joint))
                };
                velocity_rows.iter().map(bound).fold(
                    (self.x_max[i], self.x_max_joint[i]),
                    |least, b| {
                        if b.0 < least.0 { b } else { least }
                    },
                )
            })
            .collect();
    }

    /// Fills a, b, c at the segment midpoints by cubic interpolation of the grid values (c
    /// without its friction term), on stencils that straddle no `kink`
    /// ([`midpoint_stencil`]); returns the segments without one, left for the caller to
    /// evaluate.
    fn fill_midpoint_coefficients(&mut self, kink: &[bool]) -> Vec<usize> {
        let (m, n, dof) = (self.rows.len(), self.grid.len(), self.dof);
        let mut unfilled = Vec::new();
        for i in 0..n - 1 {
            let Some(first) = midpoint_stencil(i, kink) else {
                unfilled.push(i);
                continue;
            };
            let w = midpoint_weights(&self.grid, i, first);
            // Unused weights (grids of fewer than 4 points) are 0.
            let points = std::array::from_fn::<_, 4, _>(|l| (first + l).min(n - 1));
            for k in 0..m {
                let (f, joint) = (self.friction[k], self.rows[k].joint);
                let mut mid = [0.0; 3];
                for (&p, wl) in points.iter().zip(w) {
                    let [a, b, c] = self.coefficients[p * m + k].at;
                    let friction = if f == 0.0 {
                        0.0
                    } else {
                        f * self.dq_sign[p * dof + joint]
                    };
                    mid[0] += wl * a;
                    mid[1] += wl * b;
                    mid[2] += wl * (c - friction);
                }
                self.coefficients[i * m + k].mid = mid;
            }
        }
        unfilled
    }

    /// At the first and the last grid point a plan may be at rest, where Coulomb friction
    /// takes any value in [-F, F] (RNEA gives 0 at qd = 0): their c loses the friction
    /// term and sign(q') becomes 0, so that the end segments carry the friction as a
    /// spread of F (see [`Form::spread`]) and hold for either sign and for none.
    fn release_end_friction(&mut self) {
        let (n, m, dof) = (self.grid.len(), self.rows.len(), self.dof);
        for i in [0, n - 1] {
            for k in 0..m {
                let f = self.friction_term(i, k);
                self.coefficients[i * m + k].at[2] -= f;
            }
            self.dq_sign[i * dof..(i + 1) * dof].fill(0.0);
        }
    }

    /// The friction term F sign(q') of row `k` at grid point `i` (0 for non-torque rows).
    fn friction_term(&self, i: usize, k: usize) -> f64 {
        let f = self.friction[k];
        if f == 0.0 {
            0.0
        } else {
            f * self.dq_sign[i * self.dof + self.rows[k].joint]
        }
    }

    /// The [`SEGMENT_FORMS`] linear forms in (u_i, x_i) that row `k` imposes on segment
    /// `i` (each within the row's [lo, hi]): its value at s_i, at s_{i+1} (where
    /// x = x_i + 2 Δ_i u_i), and the two midpoint forms that bound it in between (module
    /// docs; for a velocity row where q'_j^2 is flat, the two on X - x described there, the
    /// first of them x-only). Computed on demand from the stored coefficients (a few
    /// flops).
    #[inline]
    pub fn segment_forms(&self, i: usize, k: usize) -> [Form; SEGMENT_FORMS] {
        let m = self.rows.len();
        let (here, next) = (
            &self.coefficients[i * m + k],
            &self.coefficients[(i + 1) * m + k],
        );
        let f = self.friction[k];
        let (f0, f1) = if f == 0.0 {
            (0.0, 0.0)
        } else {
            (self.friction_term(i, k), self.friction_term(i + 1, k))
        };
        let column = |l: usize| [here.at[l], next.at[l], here.mid[l]];
        let half = 0.5 * (self.grid[i + 1] - self.grid[i]);
        let mut forms = forms_of(half, column(0), column(1), column(2), [f0, f1, f]);
        let row = &self.rows[k];
        if row.kind == LimitKind::Velocity
            && let Some(mid) = velocity_midpoint_forms(half, column(1))
        {
            forms[2..].copy_from_slice(&mid);
        }
        forms
    }

    /// [`PathConstraints::segment_forms`] of every row of segment `i` at once, into `out`
    /// (length m): the same values, for the passes that need all of them.
    pub fn segment_forms_into(&self, i: usize, out: &mut [[Form; SEGMENT_FORMS]]) {
        let m = self.rows.len();
        for (k, out) in out[..m].iter_mut().enumerate() {
            *out = self.segment_forms(i, k);
        }
    }

    /// Appends the next grid point `i`: its torque rows from `torque` = [a, b, c] (length
    /// dof each), its acceleration and velocity rows and its velocity bound from q', q''.
    fn push_point(&mut self, torque: [&[f64]; 3], dq: &[f64], ddq: &[f64], limits: &Limits) {
        let m = self.rows.len();
        let i = self.coefficients.len() / m;
        for (sign, &d) in self.dq_sign[i * self.dof..(i + 1) * self.dof]
            .iter_mut()
            .zip(dq)
        {
            *sign = crate::robot::sign(d);
        }
        for k in 0..m {
            let at = row_coefficients(&self.rows[k], torque, dq, ddq);
            self.coefficients
                .push(RowCoefficients { at, mid: [0.0; 3] });
        }
        let mut x_max = f64::INFINITY;
        let mut joint = None;
        for (j, (&qd, &dqj)) in limits.qd_max.iter().zip(dq).enumerate() {
            if qd.is_finite() && dqj != 0.0 {
                let v = (qd / dqj.abs()).powi(2);
                if v < x_max {
                    x_max = v;
                    joint = Some(j);
                }
            }
        }
        self.x_max[i] = x_max;
        self.x_max_joint[i] = joint;
    }

    /// Rejects non-finite dynamics coefficients, naming the grid point and joint.
    fn check_finite(&self) -> Result<()> {
        let m = self.rows.len();
        for (l, name) in ["a", "b", "c"].into_iter().enumerate() {
            let value = |idx: usize| self.coefficients[idx].at[l];
            if let Some(idx) = (0..self.coefficients.len()).find(|&idx| !value(idx).is_finite()) {
                let (i, k) = (idx / m, idx % m);
                return Err(Error::invalid(
                    "path",
                    format!(
                        "{name} coefficient of joint {} {} is {} at grid point {i} (s = {})",
                        self.rows[k].joint,
                        self.rows[k].kind,
                        value(idx),
                        self.grid[i]
                    ),
                ));
            }
        }
        Ok(())
    }

    /// Rejects a finite torque limit smaller than [`TORQUE_RESOLUTION`] times the largest
    /// static torque |c| on the grid, naming it: RNEA leaves rounding of that order on
    /// every joint's torque (see [`TORQUE_RESOLUTION`]), so a limit that small could
    /// neither be met nor verified at the servo samples.
    fn check_torque_resolution(&self) -> Result<()> {
        let m = self.rows.len();
        let static_torque = (0..self.coefficients.len())
            .filter(|&idx| self.rows[idx % m].kind == LimitKind::Torque)
            .fold(0.0f64, |most, idx| {
                most.max(self.coefficients[idx].at[2].abs())
            });
        let floor = TORQUE_RESOLUTION * static_torque;
        for row in self.rows.iter().filter(|r| r.kind == LimitKind::Torque) {
            for (name, bound) in [("tau_min", row.lo), ("tau_max", row.hi)] {
                if bound.abs() < floor {
                    return Err(Error::invalid(
                        format!("{name}[{}]", row.joint),
                        format!(
                            "{bound:e} N·m is below the resolution of this robot's torques on \
                             this path, {floor:.1e} N·m ({TORQUE_RESOLUTION:e} of its largest \
                             static torque, {static_torque:.3} N·m): the rounding of the \
                             dynamics alone would exceed it"
                        ),
                    ));
                }
            }
        }
        Ok(())
    }

    /// The grid s_0 < ... < s_{N-1}.
    pub fn grid(&self) -> &[f64] {
        &self.grid
    }

    /// Number of grid points N.
    pub fn num_points(&self) -> usize {
        self.grid.len()
    }

    /// Number of joints n.
    pub fn dof(&self) -> usize {
        self.dof
    }

    /// Number of constraint rows m per grid point (n torque rows, then the acceleration and
    /// the velocity rows).
    pub fn num_rows(&self) -> usize {
        self.rows.len()
    }

    /// What each row limits, length m.
    pub fn rows(&self) -> &[ConstraintRow] {
        &self.rows
    }

    /// The coefficients `[a, b, c]` of row `k` at grid point `i`: of u, of x, and the
    /// constant term (for torque rows of a built problem: g + F sign(q'), without the
    /// friction at the two end points).
    pub fn abc(&self, i: usize, k: usize) -> [f64; 3] {
        self.coefficients[i * self.rows.len() + k].at
    }

    /// Upper bound on x = sdot^2 at grid point `i` from the joint velocity limits
    /// (1/s^2, `+inf` when unconstrained).
    pub fn x_max(&self, i: usize) -> f64 {
        self.x_max[i]
    }

    /// The joint whose velocity limit sets [`PathConstraints::x_max`] at grid point `i`.
    pub fn x_max_joint(&self, i: usize) -> Option<usize> {
        self.x_max_joint[i]
    }

    /// Upper bound on x_i that the joint velocity limits impose on segment `i` (`i` <
    /// N - 1), with the joint that sets it (1/s^2; `+inf` and `None` when none): the
    /// smaller of [`PathConstraints::x_max`] at s_i and the x-only one of the segment's
    /// velocity forms (also among [`PathConstraints::segment_forms`]), so that a pass can
    /// start from a box that already holds it.
    pub fn x_segment_max(&self, i: usize) -> (f64, Option<usize>) {
        self.x_segment_max[i]
    }
}

#[cfg(test)]
mod tests {
    use super::{grid_through, midpoint_stencil};

    #[test]
    fn the_grid_runs_through_the_knots_uniform_on_each_piece() {
        let knots = [0.237, 0.5, 0.731];
        let (grid, kink) = grid_through(0.0, 1.0, 101, &knots);
        assert_eq!(grid.len(), 101, "N stays what was asked for");
        assert!(knots.iter().all(|k| grid.contains(k)));
        let flagged: Vec<f64> = grid
            .iter()
            .zip(&kink)
            .filter(|p| *p.1)
            .map(|p| *p.0)
            .collect();
        assert_eq!(flagged, knots, "exactly the knots are flagged");
        assert_eq!((grid[0], grid[100]), (0.0, 1.0));
        for w in grid.windows(2) {
            let step = w[1] - w[0];
            assert!((step / 0.01 - 1.0).abs() < 0.03, "step {step} of 0.01");
        }
        assert_eq!(grid_through(0.0, 2.0, 5, &[]).0, [0.0, 0.5, 1.0, 1.5, 2.0]);
    }

    #[test]
    fn more_pieces_than_intervals_get_one_interval_each() {
        let knots = [0.41, 0.42, 0.43, 0.99];
        let (grid, kink) = grid_through(0.0, 1.0, 4, &knots);
        assert_eq!(grid, [0.0, 0.41, 0.42, 0.43, 0.99, 1.0]);
        assert_eq!(kink, [false, true, true, true, true, false]);
        let (grid, _) = grid_through(0.0, 1.0, 11, &knots);
        assert_eq!(grid.len(), 11);
        assert!(knots.iter().all(|k| grid.contains(k)));
        assert!(grid.windows(2).all(|w| w[1] > w[0]));
    }

    #[test]
    fn midpoint_stencils_straddle_no_kink() {
        let mut kink = vec![false; 12];
        kink[5] = true;
        for i in 0..11 {
            let first = midpoint_stencil(i, &kink).expect("kinks 5 apart leave a stencil");
            assert!(first <= i && i < first + 3, "the stencil holds segment {i}");
            assert!(!kink[first + 1..first + 3].contains(&true), "segment {i}");
        }
        kink[7] = true;
        assert_eq!(midpoint_stencil(5, &kink), None, "kinks 2 apart: evaluated");
        assert_eq!(midpoint_stencil(6, &kink), None);
        assert_eq!(midpoint_stencil(2, &kink), Some(1));
    }
}
