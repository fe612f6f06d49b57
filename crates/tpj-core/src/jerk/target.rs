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
        if (s - self.center).abs() >= self.width {
            return (1.0, 0.0);
        }
        let r = (s - self.center) / self.width;
        let (sin, cos) = (FRAC_PI_2 * r).sin_cos();
        let phi = cos * cos;
        let dphi = -2.0 * cos * sin * FRAC_PI_2 / self.width;
        (1.0 - self.depth * phi, -self.depth * dphi)
    }
}

/// The time that `dents` add to `profile` (x at its grid points lowered by their product),
/// as a fraction of its duration. Each dent visits only the grid points it covers.
pub fn dent_cost(profile: &Profile, dents: &[Dent]) -> f64 {
    let mut x = profile.x.clone();
    for d in dents {
        let first = profile.s.partition_point(|&s| s <= d.center - d.width);
        for (i, &s) in profile.s.iter().enumerate().skip(first) {
            if s >= d.center + d.width {
                break;
            }
            x[i] *= d.factor(s).0;
        }
    }
    let dented = Profile {
        s: profile.s.clone(),
        x,
        u: profile.u.clone(),
    };
    dented.duration() / profile.duration() - 1.0
}

/// The baseline x*(s) >= 0, u*(s) = x*'(s) / 2 on its grid, and the dents.
#[derive(Debug, Clone)]
pub struct Target {
    s: Vec<f64>,
    x: Vec<f64>,
    u: Vec<f64>,
    /// The guide on the same grid (at most the baseline), and its segment slopes / 2:
    /// what the integration tracks (x linear on each segment, sddot linear between the
    /// segments' midpoints, [`Target::guide`]).
    guide_x: Vec<f64>,
    guide_u: Vec<f64>,
    /// See [`Target::first_valley`].
    first_valley: f64,
    /// 1 / the mean grid spacing, for [`Target::segment`].
    inv_spacing: f64,
    lookahead_braking: f64,
    dents: Vec<Dent>,
}

impl Target {
    /// The undented target of `baseline` with the baseline itself as its guide, tracked
    /// with `lookahead_braking` ([`super::Tuning::braking_cornered`] or
    /// [`super::Tuning::braking_jerk_limited`]).
    pub fn new(baseline: &Profile, lookahead_braking: f64) -> Target {
        Target::with_guide(baseline, baseline.x.clone(), lookahead_braking)
    }

    /// The undented target of `baseline` with the guide `guide_x` (x on the baseline's
    /// grid, each at most the baseline's), tracked with `lookahead_braking` in (0, 1], or
    /// infinite: no lookahead.
    pub fn with_guide(baseline: &Profile, guide_x: Vec<f64>, lookahead_braking: f64) -> Target {
        let s = &baseline.s;
        let spacing = (s[s.len() - 1] - s[0]) / (s.len() - 1) as f64;
        let guide_u = (0..s.len() - 1)
            .map(|i| 0.5 * (guide_x[i + 1] - guide_x[i]) / (s[i + 1] - s[i]))
            .collect();
        let first_valley = (1..guide_x.len() - 1)
            .find(|&i| guide_x[i] <= guide_x[i - 1] && guide_x[i] < guide_x[i + 1])
            .map_or(s[s.len() - 1], |i| s[i]);
        Target {
            s: s.clone(),
            x: baseline.x.clone(),
            u: baseline.u.clone(),
            guide_x,
            first_valley,
            guide_u,
            inv_spacing: 1.0 / spacing,
            lookahead_braking,
            dents: Vec::new(),
        }
    }

    /// The share of the braking rate, in (0, 1], that the sweep's lookahead plans with on
    /// this target; infinite where the sweep does not look ahead.
    pub fn lookahead_braking(&self) -> f64 {
        self.lookahead_braking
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

    /// (x*, u*) of the baseline at s (clamped to the grid), without dents: the ceiling.
    pub fn baseline(&self, s: f64) -> (f64, f64) {
        self.interpolate(&self.x, &self.u, s)
    }

    /// The guide at s, without dents: what is tracked. Its x is linear on each grid
    /// segment; its sddot, the tracking law's feed-forward, is linear between the
    /// segments' midpoints rather than each segment's slope, which steps at every grid
    /// point (the law would answer each step with a jerk pulse: on the Fig. 6 path 88
    /// swings of the jerk from +J/2 to -J/2 between 1 kHz samples against 32, and a 6%
    /// larger RMS torque rate, for 0.04% of duration).
    pub fn guide(&self, s: f64) -> (f64, f64) {
        let i = self.segment(s);
        let (x, _) = self.interpolate_on(i, &self.guide_x, &self.guide_u, s);
        let r = ((s - self.s[i]) / (self.s[i + 1] - self.s[i])).clamp(0.0, 1.0) - 0.5;
        let g = &self.guide_u;
        let u = if r < 0.0 && i > 0 {
            g[i] + (g[i] - g[i - 1]) * r
        } else if r > 0.0 && i + 1 < g.len() {
            g[i] + (g[i + 1] - g[i]) * r
        } else {
            g[i]
        };
        (x, u)
    }

    /// The grid segment i holding s (the first or last one beyond the grid): guessed from
    /// the mean spacing, exact on a uniform grid, corrected by a search otherwise.
    fn segment(&self, s: f64) -> usize {
        let n = self.s.len();
        let guess = ((s - self.s[0]) * self.inv_spacing).max(0.0) as usize;
        let i = guess.min(n - 2);
        let holds = |i: usize| (i == 0 || self.s[i] <= s) && (i == n - 2 || s < self.s[i + 1]);
        if holds(i) {
            return i;
        }
        match self.s.partition_point(|&g| g <= s) {
            0 => 0,
            k => (k - 1).min(n - 2),
        }
    }

    /// The s of the guide's first interior local minimum (where the stretch that rises
    /// from the start ends), or the end of the path. On a move dominated by the jerk
    /// limit the guide (the baseline capped by the rest-to-rest motion) rises from the
    /// start where the baseline itself may already have had a valley.
    pub fn first_valley(&self) -> f64 {
        self.first_valley
    }

    /// The x of [`Self::guide`] alone (what the sweep's lookahead reads).
    pub fn guide_x(&self, s: f64) -> f64 {
        self.interpolate(&self.guide_x, &self.guide_u, s).0
    }

    /// x linear on each grid segment with slope 2 u.
    fn interpolate(&self, x: &[f64], u: &[f64], s: f64) -> (f64, f64) {
        self.interpolate_on(self.segment(s), x, u, s)
    }

    /// [`Self::interpolate`] on grid segment `i` (the one holding s).
    fn interpolate_on(&self, i: usize, x: &[f64], u: &[f64], s: f64) -> (f64, f64) {
        let ds = (s - self.s[i]).clamp(0.0, self.s[i + 1] - self.s[i]);
        ((x[i] + 2.0 * u[i] * ds).max(0.0), u[i])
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

#[cfg(test)]
mod tests {
    use super::{Dent, Profile, Target, dent_cost};

    /// `dent_cost`, which visits only the grid points a dent covers, equals the time that
    /// the target's own dent factor at every grid point adds (overlapping dents, and one
    /// beyond the grid).
    #[test]
    fn dent_cost_is_the_time_the_dents_add() {
        let n = 401;
        let s: Vec<f64> = (0..n).map(|i| i as f64 / (n - 1) as f64).collect();
        let x: Vec<f64> = s.iter().map(|s| 1.0 + 0.5 * (6.0 * s).sin()).collect();
        let u = (0..n - 1)
            .map(|i| 0.5 * (x[i + 1] - x[i]) / (s[i + 1] - s[i]))
            .collect();
        let profile = Profile { s, x, u };
        assert_eq!(dent_cost(&profile, &[]), 0.0);
        let dents = [
            Dent {
                center: 0.3,
                width: 0.1,
                depth: 0.2,
            },
            Dent {
                center: 0.35,
                width: 0.05,
                depth: 0.1,
            },
            Dent {
                center: 0.9,
                width: 0.2,
                depth: 0.4,
            },
            Dent {
                center: 2.0,
                width: 0.5,
                depth: 0.5,
            },
        ];
        let mut target = Target::new(&profile, 0.5);
        dents.iter().for_each(|&d| target.push(d));
        let x = (profile.s.iter().zip(&profile.x))
            .map(|(&s, &x)| x * target.dent_factor(s).0)
            .collect();
        let dented = Profile {
            x,
            ..profile.clone()
        };
        let expected = dented.duration() / profile.duration() - 1.0;
        let cost = dent_cost(&profile, &dents);
        assert!(
            cost > 0.01 && (cost - expected).abs() <= 1e-14,
            "{cost} against {expected}"
        );
    }
}
