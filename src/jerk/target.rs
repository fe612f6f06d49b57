//! The velocity profile that the bounded-jerk integration tracks.
//!
//! It starts as the torque-limited baseline x*(s) = sdot^2 (piecewise linear in s, slope
//! 2 u_i on grid segment i), which bounds every torque-feasible profile from above (the
//! integration caps it further by the exact velocity limits and a jerk cap at each s), and
//! is lowered by *dents* wherever tracking it under the jerk limits failed: a dent is a
//! smooth, local relative reduction `x -> x (1 - depth phi((s - center) / width))` with
//! phi(r) = cos^2(pi r / 2) on |r| <= 1 (C^1, zero outside), found by bisection on its
//! depth (the shooting of the paper's Algorithm 1, with the depth as the shot parameter).

use std::f64::consts::FRAC_PI_2;

use crate::topp::Profile;

/// One local lowering of the target (s and width in path units, depth in (0, 1)).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Dent {
    pub center: f64,
    pub width: f64,
    pub depth: f64,
}

impl Dent {
    /// (1 - depth phi, d/ds of it) at s.
    fn factor(&self, s: f64) -> (f64, f64) {
        let r = (s - self.center) / self.width;
        if r.abs() >= 1.0 {
            return (1.0, 0.0);
        }
        let (sin, cos) = (FRAC_PI_2 * r).sin_cos();
        let phi = cos * cos;
        let dphi = -2.0 * cos * sin * FRAC_PI_2 / self.width;
        (1.0 - self.depth * phi, -self.depth * dphi)
    }
}

/// The baseline x*(s) >= 0, u*(s) = x*'(s) / 2 on its grid, and the dents.
#[derive(Debug, Clone)]
pub struct Target {
    s: Vec<f64>,
    x: Vec<f64>,
    u: Vec<f64>,
    dents: Vec<Dent>,
}

impl Target {
    /// The undented target: the baseline profile itself.
    pub fn new(baseline: &Profile) -> Target {
        Target {
            s: baseline.s.clone(),
            x: baseline.x.clone(),
            u: baseline.u.clone(),
            dents: Vec::new(),
        }
    }

    /// The dents added so far, in the order they were added.
    pub fn dents(&self) -> &[Dent] {
        &self.dents
    }

    pub fn push(&mut self, dent: Dent) {
        self.dents.push(dent);
    }

    pub fn pop(&mut self) -> Option<Dent> {
        self.dents.pop()
    }

    /// (x*, u*) of the baseline at s (clamped to the grid), without dents.
    pub fn baseline(&self, s: f64) -> (f64, f64) {
        let n = self.s.len();
        let i = match self.s.partition_point(|&g| g <= s) {
            0 => 0,
            k => (k - 1).min(n - 2),
        };
        let ds = (s - self.s[i]).clamp(0.0, self.s[i + 1] - self.s[i]);
        ((self.x[i] + 2.0 * self.u[i] * ds).max(0.0), self.u[i])
    }

    /// The product of the dents at s and its derivative along s: the target is any
    /// upper profile (x, u) times it, x f and u f + x f' / 2.
    pub fn dent_factor(&self, s: f64) -> (f64, f64) {
        let (mut f, mut df) = (1.0, 0.0);
        for d in &self.dents {
            let (g, dg) = d.factor(s);
            df = df * g + f * dg;
            f *= g;
        }
        (f, df)
    }
}
