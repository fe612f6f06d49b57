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

/// A 2-variable LP with a fixed number of half-plane slots, each on or off. Allocates
/// only in [`Lp2::new`]. Invariant: every half-plane that is on has a unit normal
/// (`alpha^2 + beta^2 = 1`, ensured by [`Lp2::set`]).
#[derive(Debug, Clone)]
pub(crate) struct Lp2 {
    /// The half-planes, indexed by slot.
    planes: Vec<HalfPlane>,
    /// Whether each slot takes part in the next solve.
    pub on: Vec<bool>,
    /// Processing order of the current solve (capacity = number of slots).
    order: Vec<usize>,
}

impl Lp2 {
    /// An LP with `slots` half-plane slots, all off.
    pub fn new(slots: usize) -> Lp2 {
        Lp2 {
            planes: vec![HalfPlane::default(); slots],
            on: vec![false; slots],
            order: Vec::with_capacity(slots),
        }
    }

    /// Turns slot `slot` on with the half-plane `h` (scaled to a unit normal; `h` must have
    /// a nonzero normal).
    pub fn set(&mut self, slot: usize, h: HalfPlane) {
        let r = (h.alpha * h.alpha + h.beta * h.beta).sqrt();
        self.planes[slot] = HalfPlane {
            alpha: h.alpha / r,
            beta: h.beta / r,
            gamma: h.gamma / r,
        };
        self.on[slot] = true;
    }

    /// Optimizes `cost · (u, x)` (maximizes) over the box and the slots that are on,
    /// trying the slots in `warm` first. Ties are broken towards larger u, then larger x.
    pub fn maximize(&mut self, cost: [f64; 2], bounds: &Bounds, warm: [usize; 2]) -> Outcome {
        self.order.clear();
        for w in warm {
            if w < self.on.len() && self.on[w] && !self.order.contains(&w) {
                self.order.push(w);
            }
        }
        for k in 0..self.on.len() {
            if self.on[k] && k != warm[0] && k != warm[1] {
                self.order.push(k);
            }
        }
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
                    active = [k, other];
                }
                None => return Outcome::Infeasible { culprit: k },
            }
        }
        Outcome::Optimal { u, x, active }
    }

    /// The 1-D LP on the boundary line of `order[pos]` over the box and `order[..pos]`:
    /// the optimal point and the half-plane bounding it there ([`NONE`] = box), or `None`
    /// when the line misses the feasible set.
    fn on_line(&self, pos: usize, cost: [f64; 2], bounds: &Bounds) -> Option<(f64, f64, usize)> {
        let h = self.planes[self.order[pos]];
        let (na, nb, g) = (h.alpha, h.beta, h.gamma);
        // Line: p(t) = p0 + t d, p0 = g n (closest point to the origin), d = n rotated.
        let (p0u, p0x) = (g * na, g * nb);
        let (du, dx) = (-nb, na);
        let mut lo = f64::NEG_INFINITY;
        let mut hi = f64::INFINITY;
        let (mut lo_id, mut hi_id) = (NONE, NONE);
        // Applies `coef * t <= rhs` (`scale` sizes the tolerance); false when it cannot hold.
        // (Every normal, box sides included, is a unit vector, as is d.)
        let mut cut = |coef: f64, rhs: f64, scale: f64, id: usize| -> bool {
            if coef.abs() <= PAR_TOL {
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
        let box_ok = cut(du, bounds.u_hi - p0u, bounds.u_hi.abs() + p0u.abs(), NONE)
            && cut(-du, p0u - bounds.u_lo, bounds.u_lo.abs() + p0u.abs(), NONE)
            && cut(dx, bounds.x_hi - p0x, bounds.x_hi.abs() + p0x.abs(), NONE)
            && cut(-dx, p0x - bounds.x_lo, bounds.x_lo.abs() + p0x.abs(), NONE);
        if !box_ok {
            return None;
        }
        for &j in &self.order[..pos] {
            let p = self.planes[j];
            let (ap, bp) = (p.alpha * p0u, p.beta * p0x);
            let coef = p.alpha * du + p.beta * dx;
            let scale = p.gamma.abs() + ap.abs() + bp.abs();
            if !cut(coef, p.gamma - ap - bp, scale, j) {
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
