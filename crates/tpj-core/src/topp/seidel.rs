//! Two-variable linear programs, `optimize cost · (u, x)` subject to half-planes
//! `alpha u + beta x <= gamma` and a finite box, by Seidel's incremental algorithm.
//!
//! The half-planes are added one by one in a fixed (deterministic) order; while the
//! current optimum satisfies the next half-plane nothing happens, otherwise the new
//! optimum lies on that half-plane's boundary line and is found by a one-dimensional LP
//! over the half-planes already added (and the box). Seidel's method randomizes the order
//! to get expected O(m) time; here the order is deterministic instead, with the two
//! half-planes active at the previous solve tried first (warm start): along a path the
//! active set rarely changes between neighbouring grid points, so almost every other
//! half-plane is already satisfied and the solve costs O(m).
//!
//! Tolerances (all relative, dimensionless):
//! - a half-plane counts as satisfied when its violation `alpha u + beta x - gamma` is at
//!   most [`FEAS_TOL`] times `|alpha u| + |beta x| + |gamma|`;
//! - two lines are parallel when the sine of their angle is below [`PAR_TOL`];
//! - an empty one-dimensional interval `[lo, hi]` is accepted (at its midpoint) when it is
//!   empty by less than [`FEAS_TOL`] times the size of the numbers involved.

/// Relative feasibility tolerance of a half-plane (see the module docs).
pub(crate) const FEAS_TOL: f64 = 1e-12;

/// Lines whose unit normals have a cross product below this are parallel.
pub(crate) const PAR_TOL: f64 = 1e-12;

/// "No half-plane" (the box, or nothing yet) in active sets and warm starts.
pub(crate) const NONE: usize = usize::MAX;

/// The larger of two finite numbers: one `maxsd`, without `f64::max`'s NaN handling,
/// which the hot loops of the passes do not need (every input is validated finite). With
/// `f64::max`/`min` there the passes take 10% longer (0.224 against 0.203 ms at N = 500).
#[inline(always)]
pub(crate) fn larger(a: f64, b: f64) -> f64 {
    if a > b { a } else { b }
}

/// The smaller of two finite numbers (see [`larger`]).
#[inline(always)]
pub(crate) fn smaller(a: f64, b: f64) -> f64 {
    if a < b { a } else { b }
}

/// One half-plane `alpha u + beta x <= gamma`.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub(crate) struct HalfPlane {
    pub alpha: f64,
    pub beta: f64,
    pub gamma: f64,
}

impl HalfPlane {
    /// Whether `(u, x)` satisfies the half-plane within [`FEAS_TOL`].
    fn holds(&self, u: f64, x: f64) -> bool {
        let (au, bx) = (self.alpha * u, self.beta * x);
        au + bx - self.gamma <= FEAS_TOL * (au.abs() + bx.abs() + self.gamma.abs())
    }
}

/// The box `u_lo <= u <= u_hi`, `x_lo <= x <= x_hi`; finite, non-empty.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub(crate) struct Bounds {
    pub u_lo: f64,
    pub u_hi: f64,
    pub x_lo: f64,
    pub x_hi: f64,
}

/// Result of one solve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Outcome {
    /// An optimal vertex and the (up to two) half-planes defining it ([`NONE`] = box).
    Optimal { u: f64, x: f64, active: [usize; 2] },
    /// Infeasible; `culprit` is the half-plane whose addition emptied the feasible set.
    Infeasible { culprit: usize },
}

/// A 2-variable LP over the half-planes of one stage, each known by a slot number (its
/// identity across stages, for warm starts and for naming an infeasible one). Allocates
/// only in [`Lp2::new`]. Half-planes are stored as given (every test is scale-invariant);
/// only the boundary line of a 1-D subproblem is normalized, when one is solved.
#[derive(Debug, Clone)]
pub(crate) struct Lp2 {
    /// The half-planes of the current stage, in insertion order: the first `len` entries.
    planes: Vec<HalfPlane>,
    /// The slot of each half-plane (first `len` entries).
    slots: Vec<usize>,
    /// Number of half-planes present.
    len: usize,
    /// Processing order of the current solve: positions in `planes`.
    order: Vec<usize>,
}

impl Lp2 {
    /// An LP with room for `slots` half-planes, numbered `0..slots`, none present.
    pub fn new(slots: usize) -> Lp2 {
        Lp2 {
            planes: vec![HalfPlane::default(); slots],
            slots: vec![NONE; slots],
            len: 0,
            order: Vec::with_capacity(slots),
        }
    }

    /// Removes every half-plane.
    pub fn clear(&mut self) {
        self.len = 0;
    }

    /// Adds the half-plane `h` as slot `slot` (`h` must have a nonzero normal; a slot is
    /// added at most once between two [`Lp2::clear`]s).
    #[inline]
    pub fn set(&mut self, slot: usize, h: HalfPlane) {
        let at = self.len;
        self.planes[at] = h;
        self.slots[at] = slot;
        self.len = at + 1;
    }

    /// Whether some u in the box satisfies every half-plane at this `x` (exactly, without
    /// tolerance: a `false` near the boundary is for [`Lp2::maximize`] to settle). O(m),
    /// cheaper than a solve: a quick test for an optimum at a side of the box.
    pub fn feasible_at(&self, x: f64, bounds: &Bounds) -> bool {
        let (mut lo, mut hi) = (bounds.u_lo, bounds.u_hi);
        for h in &self.planes[..self.len] {
            let rest = h.gamma - h.beta * x;
            if h.alpha > 0.0 {
                hi = smaller(hi, rest / h.alpha);
            } else if h.alpha < 0.0 {
                lo = larger(lo, rest / h.alpha);
            } else if rest < 0.0 {
                return false;
            }
        }
        lo <= hi
    }

    /// Optimizes `cost · (u, x)` (maximizes) over the box and the half-planes present,
    /// trying the slots in `warm` first. Ties are broken towards larger u, then larger x.
    /// Active sets and culprits are slot numbers.
    pub fn maximize(&mut self, cost: [f64; 2], bounds: &Bounds, warm: [usize; 2]) -> Outcome {
        self.order.clear();
        // The warm slots' positions, by a scan: cheaper than keeping a slot index up to
        // date on every `set`, since most stages solve no LP.
        let present = &self.slots[..self.len];
        let warm_pos = warm.map(|w| present.iter().position(|&s| s == w).unwrap_or(NONE));
        for (n, &w) in warm_pos.iter().enumerate() {
            if w != NONE && (n == 0 || w != warm_pos[0]) {
                self.order.push(w);
            }
        }
        self.order
            .extend((0..self.len).filter(|&p| p != warm_pos[0] && p != warm_pos[1]));
        let mut u = if cost[0] >= 0.0 {
            bounds.u_hi
        } else {
            bounds.u_lo
        };
        let mut x = if cost[1] >= 0.0 {
            bounds.x_hi
        } else {
            bounds.x_lo
        };
        let mut active = [NONE, NONE];
        for pos in 0..self.order.len() {
            let k = self.order[pos];
            if self.planes[k].holds(u, x) {
                continue;
            }
            match self.on_line(pos, cost, bounds) {
                Some((nu, nx, other)) => {
                    u = nu;
                    x = nx;
                    active = [self.slots[k], other];
                }
                None => {
                    return Outcome::Infeasible {
                        culprit: self.slots[k],
                    };
                }
            }
        }
        Outcome::Optimal { u, x, active }
    }

    /// The 1-D LP on the boundary line of `order[pos]` over the box and `order[..pos]`:
    /// the optimal point and the half-plane bounding it there ([`NONE`] = box), or `None`
    /// when the line misses the feasible set.
    fn on_line(&self, pos: usize, cost: [f64; 2], bounds: &Bounds) -> Option<(f64, f64, usize)> {
        let h = self.planes[self.order[pos]];
        let r = h.alpha.hypot(h.beta);
        let (na, nb, g) = (h.alpha / r, h.beta / r, h.gamma / r);
        // Line: p(t) = p0 + t d, p0 = g n (closest point to the origin), d = n rotated.
        let (p0u, p0x) = (g * na, g * nb);
        let (du, dx) = (-nb, na);
        let mut lo = f64::NEG_INFINITY;
        let mut hi = f64::INFINITY;
        let (mut lo_id, mut hi_id) = (NONE, NONE);
        // Applies `coef * t <= rhs` (`scale` sizes the tolerance, `norm2` is the squared
        // normal of the half-plane, 1 for the box sides); false when it cannot hold.
        // (d is a unit vector.)
        let mut cut = |coef: f64, rhs: f64, scale: f64, norm2: f64, id: usize| -> bool {
            if coef * coef <= PAR_TOL * PAR_TOL * norm2 {
                return rhs >= -FEAS_TOL * scale;
            }
            let t = rhs / coef;
            if coef > 0.0 {
                if t < hi {
                    hi = t;
                    hi_id = id;
                }
            } else if t > lo {
                lo = t;
                lo_id = id;
            }
            true
        };
        let box_ok = cut(
            du,
            bounds.u_hi - p0u,
            bounds.u_hi.abs() + p0u.abs(),
            1.0,
            NONE,
        ) && cut(
            -du,
            p0u - bounds.u_lo,
            bounds.u_lo.abs() + p0u.abs(),
            1.0,
            NONE,
        ) && cut(
            dx,
            bounds.x_hi - p0x,
            bounds.x_hi.abs() + p0x.abs(),
            1.0,
            NONE,
        ) && cut(
            -dx,
            p0x - bounds.x_lo,
            bounds.x_lo.abs() + p0x.abs(),
            1.0,
            NONE,
        );
        if !box_ok {
            return None;
        }
        for &j in &self.order[..pos] {
            let p = self.planes[j];
            let (ap, bp) = (p.alpha * p0u, p.beta * p0x);
            let coef = p.alpha * du + p.beta * dx;
            let scale = p.gamma.abs() + ap.abs() + bp.abs();
            let norm2 = p.alpha * p.alpha + p.beta * p.beta;
            if !cut(coef, p.gamma - ap - bp, scale, norm2, self.slots[j]) {
                return None;
            }
        }
        if lo > hi {
            let size = lo.abs() + hi.abs() + p0u.abs() + p0x.abs();
            if lo - hi > FEAS_TOL * size {
                return None;
            }
            let t = 0.5 * (lo + hi);
            lo = t;
            hi = t;
        }
        let slope = cost[0] * du + cost[1] * dx;
        let (t, id) = if slope >= -PAR_TOL * (cost[0].abs() + cost[1].abs()) {
            (hi, hi_id)
        } else {
            (lo, lo_id)
        };
        Some((p0u + t * du, p0x + t * dx, id))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn unit_box() -> Bounds {
        Bounds {
            u_lo: -10.0,
            u_hi: 10.0,
            x_lo: 0.0,
            x_hi: 10.0,
        }
    }

    #[test]
    fn box_only_optimum_is_a_corner() {
        let mut lp = Lp2::new(1);
        let r = lp.maximize([0.0, 1.0], &unit_box(), [NONE, NONE]);
        assert_eq!(
            r,
            Outcome::Optimal {
                u: 10.0,
                x: 10.0,
                active: [NONE, NONE]
            }
        );
    }

    #[test]
    fn two_planes_vertex() {
        // u + x <= 4, -u + x <= 2: max x at u = 1, x = 3.
        let mut lp = Lp2::new(2);
        lp.set(
            0,
            HalfPlane {
                alpha: 1.0,
                beta: 1.0,
                gamma: 4.0,
            },
        );
        lp.set(
            1,
            HalfPlane {
                alpha: -1.0,
                beta: 1.0,
                gamma: 2.0,
            },
        );
        for warm in [[NONE, NONE], [1, 0], [0, 1]] {
            match lp.maximize([0.0, 1.0], &unit_box(), warm) {
                Outcome::Optimal { u, x, .. } => {
                    assert!(
                        (u - 1.0).abs() < 1e-12 && (x - 3.0).abs() < 1e-12,
                        "{u} {x}"
                    );
                }
                o => panic!("{o:?}"),
            }
        }
    }

    #[test]
    fn contradictory_parallel_planes_are_infeasible() {
        // x <= 1 and x >= 2.
        let mut lp = Lp2::new(2);
        lp.set(
            0,
            HalfPlane {
                alpha: 0.0,
                beta: 1.0,
                gamma: 1.0,
            },
        );
        lp.set(
            1,
            HalfPlane {
                alpha: 0.0,
                beta: -2.0,
                gamma: -4.0,
            },
        );
        assert_eq!(
            lp.maximize([0.0, 1.0], &unit_box(), [NONE, NONE]),
            Outcome::Infeasible { culprit: 1 }
        );
    }
}
