//! Bounded-jerk integration in time (Section III.B.2 of the paper): from one end of the
//! path, constant path jerk on every step of `dt`, each step chosen to track the
//! [`Target`] profile as closely as the third-order admissible region allows, and every
//! step end checked against the torque, velocity, acceleration and jerk limits (the
//! torque and velocity also in the middle of a step that comes near them).
//!
//! # Frames
//!
//! A sweep runs *forward* from the start of the path or *backward* from its end (the
//! backward integration of the paper). Both are written once, in the sweep's own frame:
//! sigma = distance travelled from where the sweep starts (s - s_start forward,
//! s_end - s backward), v = sdot, a = d^2 sigma / d tau^2 (sddot forward, -sddot
//! backward) and j = d^3 sigma / d tau^3, which equals the forward-time path jerk sddd in
//! both directions. In the frame, the admissible acceleration is [beta, alpha] forward
//! and [-alpha, -beta] backward; the jerk interval [eta, gamma] is the same.
//!
//! # Tracking law
//!
//! With e = x_T - x the gap below the target (x = v^2, per unit sigma de/dsigma =
//! 2 (u_T - a)) and r the rate at which a can still fall (|eta| / v per unit sigma), the
//! gap can be closed without overshoot while a - u_T <= sqrt(r e): the step aims at
//! a = u_T + sqrt(kappa r e) (a linear law k e near e = 0, so the closed loop does not
//! chatter), clamped to the torque interval, and reaches it with the jerk the interval
//! [eta, gamma] allows. The target's corners are not anticipated by the law itself; where
//! that makes a later step fail, the caller dents the target and integrates again.

use super::Tuning;
use super::target::Target;
use crate::constraints::Limits;
use crate::constraints::coefficient_table::CoefficientTable;
use crate::constraints::jerk::StateViolation;
use crate::constraints::point::PointData;
use crate::path::BREAK_NUDGE;
use crate::trajectory::Knot;
use crate::{LimitKind, Path};

/// The limits one sweep works with. The tracking law uses `plan` limits; a step fails
/// when it leaves the (slightly wider) `check` limits, so that the law's aim at a bound
/// never fails on rounding.
pub struct Problem<'a> {
    /// The path dynamics, interpolated (the result is verified with exact RNEA).
    pub table: &'a CoefficientTable,
    pub path: &'a Path,
    pub plan: &'a Limits,
    pub plan_jerk: &'a [f64],
    pub check: &'a Limits,
    pub check_jerk: &'a [f64],
    /// Integration step, s.
    pub dt: f64,
    /// Largest |path jerk| a step uses, 1/s^3: where q' vanishes (the ends of a waypoint
    /// path) the jerk limits allow any path jerk, which one step of `dt` cannot follow.
    pub jerk_cap: f64,
    /// Most samples one sweep may hold: a sweep that creeps (sdot nearly 0 without
    /// stopping) fails as a stall instead of running on.
    pub max_samples: usize,
    /// Steps of one sweep over the path (at the longer of the baseline's duration and the
    /// jerk-limited move's floor): the unit of the sweeps' budgets.
    pub horizon_steps: usize,
    /// The refinement's constants.
    pub tuning: &'a Tuning,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Direction {
    Forward,
    Backward,
}

/// One state of a sweep, in its frame (see the module docs), and the jerk `j` of the
/// step that starts here (0 on the last sample).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    pub tau: f64,
    pub sigma: f64,
    pub v: f64,
    pub a: f64,
    pub j: f64,
}

/// Why a sweep could not continue, and where (path coordinate s).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Failure {
    pub s: f64,
    pub cause: Cause,
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Cause {
    /// A limit of a joint that no admissible jerk could keep.
    Limit(StateViolation),
    /// The profile went above the target by more than [`Tuning::ceiling_tolerance`].
    Ceiling,
    /// The path velocity reached zero before the end of the path.
    Stall,
}

/// How a successful sweep ended.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Outcome {
    /// sigma reached the stop distance given to [`Sweep::run`].
    Reached,
    /// A backward sweep has settled on the target (see [`Tuning::settle_steps`]).
    Settled,
    /// A forward sweep joins the landing profile from its last sample by two steps of
    /// length `h` and jerks `jerks`, ending exactly on landing knot `knot`.
    Landed {
        knot: usize,
        h: f64,
        jerks: [f64; 2],
    },
}

/// The backward sweep from the end, seen forward in time: where the forward sweep lands.
#[derive(Debug, Clone)]
pub struct Landing {
    /// Forward-time knots, t from 0, s increasing.
    pub knots: Vec<Knot>,
}

impl Landing {
    /// The backward sweep's samples as forward knots.
    pub fn from_backward(samples: &[Sample], s_end: f64) -> Landing {
        let total = samples.last().map_or(0.0, |z| z.tau);
        let knots = (0..samples.len())
            .rev()
            .map(|i| {
                let z = &samples[i];
                Knot {
                    t: total - z.tau,
                    s: s_end - z.sigma,
                    sd: z.v,
                    sdd: -z.a,
                    sddd: if i > 0 { samples[i - 1].j } else { 0.0 },
                }
            })
            .collect();
        Landing { knots }
    }

    fn first_s(&self) -> f64 {
        self.knots[0].s
    }

    /// (x, sdd) of the landing profile at s >= its first knot, linear between knots.
    fn at(&self, s: f64) -> (f64, f64) {
        // A backward sweep that took no step (it starts where it stops) is its end state.
        if let [only] = self.knots.as_slice() {
            return (only.sd * only.sd, only.sdd);
        }
        let k = self
            .knots
            .partition_point(|kn| kn.s <= s)
            .clamp(1, self.knots.len() - 1);
        let (k0, k1) = (&self.knots[k - 1], &self.knots[k]);
        let w = if k1.s > k0.s {
            ((s - k0.s) / (k1.s - k0.s)).clamp(0.0, 1.0)
        } else {
            1.0
        };
        let v = k0.sd + w * (k1.sd - k0.sd);
        (v * v, k0.sdd + w * (k1.sdd - k0.sdd))
    }
}

/// The admissible frame acceleration and path jerk at a state (plan limits, or check
/// limits where the state is outside the plan limits): computed at the end of one step,
/// they start the next.
#[derive(Debug, Clone, Copy)]
struct Intervals {
    accel: (f64, f64),
    jerk: (f64, f64),
}

/// One integration over the path in one direction.
pub struct Sweep<'a> {
    pub problem: &'a Problem<'a>,
    pub direction: Direction,
    pub target: &'a Target,
    /// Forward sweeps only: the profile to join near the end.
    pub landing: Option<&'a Landing>,
}

/// The state after `dt` of constant jerk `j` (exact: s is cubic in time).
fn advance(z: &Sample, j: f64, dt: f64) -> Sample {
    Sample {
        tau: z.tau + dt,
        sigma: z.sigma + dt * (z.v + dt * (0.5 * z.a + dt * j / 6.0)),
        v: z.v + dt * (z.a + 0.5 * dt * j),
        a: z.a + dt * j,
        j: 0.0,
    }
}

/// Whether the path velocity falls below 0 within a step of jerk `j` and length `h`
/// from `z` (v + a t + j t^2 / 2 is lowest at its end or at its vertex): the path would
/// run backwards there.
fn reverses(z: &Sample, j: f64, h: f64) -> bool {
    let t_vertex = if j > 0.0 { -z.a / j } else { f64::NAN };
    let at = |t: f64| z.v + t * (z.a + 0.5 * t * j);
    at(h) < 0.0 || (t_vertex > 0.0 && t_vertex < h && at(t_vertex) < 0.0)
}

/// The smallest h in `range` with b h - c h^2 = d (b > 0, d > 0), if any: the length of
/// the two landing steps that cover the distance d (see `Sweep::try_land`).
fn bridge_length(c: f64, b: f64, d: f64, range: (f64, f64)) -> Option<f64> {
    let (lo, hi) = range;
    // Roots of c h^2 - b h + d = 0, in the cancellation-free form.
    let disc = b * b - 4.0 * c * d;
    if disc < 0.0 {
        return None;
    }
    let q = 0.5 * (b + disc.sqrt());
    let mut roots = [d / q, if c != 0.0 { q / c } else { f64::INFINITY }];
    roots.sort_by(f64::total_cmp);
    roots.into_iter().find(|h| (lo..=hi).contains(h))
}

/// The aim a - u_T for a gap e >= 0 that a can close at rate `rate` per unit sigma,
/// with linear gain `gain` near 0, planning with `kappa` of the rate.
fn approach(e: f64, rate: f64, gain: f64, kappa: f64) -> f64 {
    let e_lin = kappa * rate / (gain * gain);
    if rate > 0.0 && e > e_lin {
        (kappa * rate * e).sqrt()
    } else {
        gain * e
    }
}

impl Sweep<'_> {
    /// Total path length.
    pub fn length(&self) -> f64 {
        self.problem.path.s_end() - self.problem.path.s_start()
    }

    /// Path coordinate of a frame distance.
    pub fn s_of(&self, sigma: f64) -> f64 {
        let path = self.problem.path;
        match self.direction {
            Direction::Forward => (path.s_start() + sigma).min(path.s_end()),
            Direction::Backward => (path.s_end() - sigma).max(path.s_start()),
        }
    }

    /// Frame distance of a path coordinate.
    pub fn sigma_of(&self, s: f64) -> f64 {
        let path = self.problem.path;
        match self.direction {
            Direction::Forward => s - path.s_start(),
            Direction::Backward => path.s_end() - s,
        }
    }

    fn to_forward(&self, a: f64) -> f64 {
        match self.direction {
            Direction::Forward => a,
            Direction::Backward => -a,
        }
    }

    fn point(&self, sigma: f64) -> PointData {
        self.problem
            .table
            .point(self.problem.path, self.s_of(sigma))
    }

    /// [`Self::point`] written into `p` (see [`CoefficientTable::fill`]).
    fn fill(&self, sigma: f64, p: &mut PointData) {
        self.problem
            .table
            .fill(self.problem.path, self.s_of(sigma), p);
    }

    /// [`PointData::jerk_accel_bounds`] narrowed by
    /// [`PointData::jerk_room_accel_bounds`] (where that leaves anything), in the frame.
    fn jerk_guide(&self, p: &PointData, v: f64) -> (f64, f64) {
        let jerk = self.problem.plan_jerk;
        let (lo, hi) = p.jerk_accel_bounds(jerk, v);
        let (r_lo, r_hi) = p.jerk_room_accel_bounds(jerk, v, self.problem.tuning.jerk_room_share);
        let (lo, hi) = if lo.max(r_lo) <= hi.min(r_hi) {
            (lo.max(r_lo), hi.min(r_hi))
        } else {
            (lo, hi)
        };
        match self.direction {
            Direction::Forward => (lo, hi),
            Direction::Backward => (-hi, -lo),
        }
    }

    /// The admissible frame acceleration at x under `limits`.
    fn accel_bounds(&self, p: &PointData, limits: &Limits, x: f64) -> Result<(f64, f64), Failure> {
        let (beta, alpha) = p.accel_bounds(limits, x).map_err(|v| Failure {
            s: p.s,
            cause: Cause::Limit(v),
        })?;
        Ok(match self.direction {
            Direction::Forward => (beta, alpha),
            Direction::Backward => (-alpha, -beta),
        })
    }

    fn jerk_bounds(&self, p: &PointData, jerk: &[f64], z: &Sample) -> Result<(f64, f64), Failure> {
        let cap = self.problem.jerk_cap;
        p.jerk_bounds(jerk, z.v, self.to_forward(z.a))
            .map(|(eta, gamma)| {
                // Narrow the interval to the cap where it reaches into it; an interval wholly
                // beyond the cap (the path needs that much jerk) stays as it is.
                let (lo, hi) = (eta.max(-cap), gamma.min(cap));
                if lo <= hi { (lo, hi) } else { (eta, gamma) }
            })
            .map_err(|v| Failure {
                s: p.s,
                cause: Cause::Limit(v),
            })
    }

    /// The target (x_T, u_T) in the frame at sigma, capped by the joint velocity limits
    /// and the jerk cap at `p` and, forward, by the landing profile.
    fn target(&self, sigma: f64, p: &PointData) -> (f64, f64) {
        let (x, u, _) = self.target_and_source(sigma, p);
        (x, u)
    }

    /// [`Self::target`], and whether the undented baseline is what sets it (rather than a
    /// cap, the landing profile or a dent).
    fn target_and_source(&self, sigma: f64, p: &PointData) -> (f64, f64, bool) {
        let s = self.s_of(sigma);
        let (mut x, mut u) = self.target.guide(s);
        let x_base = x;
        let (x_vel, dx_vel) = p.x_velocity_max_slope(self.problem.plan, s - p.s);
        if x_vel < x {
            (x, u) = (x_vel, 0.5 * dx_vel);
        }
        let x_jerk = p.x_jerk_cap(
            self.problem.plan_jerk,
            self.problem.tuning.jerk_room_share,
            x,
        );
        if x_jerk < x {
            (x, u) = (x_jerk, 0.0);
        }
        if let Some(landing) = self.landing
            && s >= landing.first_s()
        {
            let (xb, ab) = landing.at(s);
            if xb < x {
                (x, u) = (xb, ab);
            }
        }
        let (f, df) = self.target.dent_factor(s);
        (
            x * f,
            self.to_forward(u * f + 0.5 * x * df),
            x == x_base && f == 1.0,
        )
    }

    /// `cap`, lowered to the largest frame acceleration from which, lowering it at
    /// `kappa rate` per unit sigma (kappa = [`Target::lookahead_braking`]), the profile
    /// stays below the (dented) baseline and landing profile at the lookahead distances
    /// v dt 2^k, k < [`Tuning::lookahead`]: x + 2 a d - kappa rate d^2 <= x_T(sigma + d). This is
    /// what anticipates the target's corners (an alpha -> beta switch of the baseline, the
    /// start of a velocity limit) that the local law cannot. With an infinite kappa (a
    /// jerk-limited guide that anticipates its own corners) nothing is looked ahead at.
    ///
    /// The caller clamps the result to at least `floor`, so the search stops once it is
    /// below that. A distance is skipped, without evaluating the target there, where
    /// even x_T = 0 would not lower the bound: x_T >= 0 and the bound is monotone in it,
    /// so the result is the same value. Together the two save 44% of the target
    /// evaluations on `industrial6_fig6` and 61% on `industrial6_pick`.
    fn lookahead_bound(&self, z: &Sample, rate: f64, cap: f64, floor: f64) -> f64 {
        if self.target.lookahead_braking() == f64::INFINITY {
            return cap;
        }
        let x = z.v * z.v;
        let step = z.v.max(self.problem.tuning.v_floor) * self.problem.dt;
        let braking = self.target.lookahead_braking() * rate;
        // As `cap.min(bound)` would: a NaN cap is ignored.
        let mut bound = cap.min(f64::INFINITY);
        let mut d = step;
        for _ in 0..self.problem.tuning.lookahead {
            let sigma = z.sigma + d;
            if sigma > self.length() || bound < floor {
                break;
            }
            if (0.0 - x + braking * d * d) / (2.0 * d) >= bound {
                d *= 2.0;
                continue;
            }
            let s = self.s_of(sigma);
            let mut xt = self.target.guide_x(s);
            if let Some(landing) = self.landing
                && s >= landing.first_s()
            {
                xt = xt.min(landing.at(s).0);
            }
            xt *= self.target.dent_factor(s).0;
            bound = bound.min((xt - x + braking * d * d) / (2.0 * d));
            d *= 2.0;
        }
        bound
    }

    /// The undented baseline, and forward the landing profile: being above it means
    /// failing further on.
    fn ceiling(&self, sigma: f64, p: &PointData) -> f64 {
        let s = self.s_of(sigma);
        let mut x = self.target.baseline(s).0;
        x = x.min(p.x_velocity_max_slope(self.problem.plan, 0.0).0);
        if let Some(landing) = self.landing
            && s >= landing.first_s()
        {
            x = x.min(landing.at(s).0);
        }
        x
    }

    /// Integrates from the last of `samples` (which must not be empty), appending one
    /// sample per step, until sigma reaches `sigma_stop`, a backward sweep settles, or a
    /// forward sweep lands. On failure the samples up to the last good one are kept.
    ///
    /// A step that fails is retried at half its length, down to `dt / 2^max_halvings` ([`Tuning::max_halvings`]),
    /// before the failure is reported: where the path degenerates (q' -> 0 at the ends of
    /// a waypoint path) the jerk interval moves too fast for a full step.
    pub fn run(&self, samples: &mut Vec<Sample>, sigma_stop: f64) -> Result<Outcome, Failure> {
        let length = self.length();
        let mut z = *samples.last().expect("a sweep starts from a sample");
        // The path data where the step starts and ends, and in its middle: kept in place
        // and swapped by reference (each is sized for `MAX_DOF` joints).
        let mut buffers = [PointData::zeroed(0.0, 0); 3];
        let [here, there, middle] = &mut buffers;
        self.fill(z.sigma, here);
        let (mut p, mut p1) = (here, there);
        let mut start = None;
        let mut settled = 0;
        while z.sigma < sigma_stop.min(length) {
            if samples.len() > self.problem.max_samples {
                return Err(Failure {
                    s: p.s,
                    cause: Cause::Stall,
                });
            }
            let here = match start {
                Some(intervals) => intervals,
                None => self.intervals(p, &z)?,
            };
            let mut h = self.problem.dt;
            let (z1, j, next) = loop {
                match self.step(&z, p, here, h, p1, middle) {
                    Ok(done) => break done,
                    Err(_)
                        if h > self.problem.dt
                            / f64::from(1u32 << self.problem.tuning.max_halvings) =>
                    {
                        h *= 0.5
                    }
                    Err(f) => return Err(f),
                }
            };
            if let Some(landed) = self.try_land(&z, p, here.jerk) {
                return Ok(landed);
            }
            samples.last_mut().expect("not empty").j = j;
            samples.push(z1);
            if self.direction == Direction::Backward && self.landing.is_none() {
                let (xt1, ut1, on_baseline) = self.target_and_source(z1.sigma, p1);
                let x1 = z1.v * z1.v;
                let close = on_baseline
                    && (xt1 - x1).abs() <= self.problem.tuning.settle_gap * xt1
                    && (z1.a - ut1).abs()
                        <= self.problem.tuning.settle_gap.sqrt() * (ut1.abs() + 1.0);
                settled = if close { settled + 1 } else { 0 };
                if settled >= self.problem.tuning.settle_steps {
                    return Ok(Outcome::Settled);
                }
            }
            z = z1;
            start = next;
            std::mem::swap(&mut p, &mut p1);
        }
        Ok(Outcome::Reached)
    }

    /// The admissible frame acceleration and path jerk at `z` (path data `p`) under the
    /// plan limits, or under the check limits where the state is outside the plan limits
    /// (it ended the last step inside the check limits only).
    fn intervals(&self, p: &PointData, z: &Sample) -> Result<Intervals, Failure> {
        let (pr, x) = (self.problem, z.v * z.v);
        Ok(Intervals {
            accel: self
                .accel_bounds(p, pr.plan, x)
                .or_else(|_| self.accel_bounds(p, pr.check, x))?,
            jerk: self
                .jerk_bounds(p, pr.plan_jerk, z)
                .or_else(|_| self.jerk_bounds(p, pr.check_jerk, z))?,
        })
    }

    /// One step of length `h` from `z` (path data `p`, and the intervals `start` there):
    /// the state it ends in, its jerk and the intervals at its end when they hold for the
    /// next step, with the path data to start the next step from written to `p1`
    /// (`scratch` is overwritten); or why it fails.
    #[expect(
        clippy::too_many_lines,
        reason = "one bounded-jerk integration step and its checks, read in one place"
    )]
    fn step(
        &self,
        z: &Sample,
        p: &PointData,
        start: Intervals,
        h: f64,
        p1: &mut PointData,
        scratch: &mut PointData,
    ) -> Result<(Sample, f64, Option<Intervals>), Failure> {
        let pr = self.problem;
        let length = self.length();
        let Intervals {
            accel: (lo, hi),
            jerk: (eta, gamma),
        } = start;
        // Aim at the target where this step ends.
        let v_next = z.v + z.a * h;
        let sigma_next = z.sigma + h * (z.v + 0.5 * h * z.a);
        let (xt, ut) = self.target(sigma_next, p);
        let e = xt - v_next * v_next;
        let vv = z.v.max(self.problem.tuning.v_floor);
        let gain = self.problem.tuning.linear_gain / (vv * self.problem.dt);
        let aim = if e >= 0.0 {
            approach(e, (-eta).max(0.0) / vv, gain, self.problem.tuning.kappa)
        } else {
            -approach(-e, gamma.max(0.0) / vv, gain, self.problem.tuning.kappa)
        };
        let (g_lo, g_hi) = self.jerk_guide(p, z.v);
        // Keep off the edges of the jerk-feasible accelerations: at an edge the jerk
        // interval is a point, and riding it traps the state (the one admissible jerk
        // drives sddot past the edge as it moves).
        let width = g_hi - g_lo;
        let (g_lo, g_hi) = if width.is_finite() {
            let back = self.problem.tuning.guide_backoff * width.max(0.0);
            (g_lo + back, (g_hi - back).max(g_lo + back))
        } else {
            (g_lo, g_hi)
        };
        let a_aim = self
            .lookahead_bound(z, (-eta).max(0.0) / vv, ut + aim, g_lo)
            .max(g_lo)
            .min(g_hi)
            .max(lo)
            .min(hi);
        let mut j = ((a_aim - z.a) / h).clamp(eta, gamma);
        let (mut z1, mut leaving) = self.end_of(z, j, h, p1);
        // The jerk must also be admissible where the step ends.
        let end_bounds = |p1: &PointData, z1: &Sample| {
            self.jerk_bounds(p1, pr.plan_jerk, z1)
                .or_else(|_| self.jerk_bounds(p1, pr.check_jerk, z1))
        };
        let (eta1, gamma1) = end_bounds(p1, &z1)?;
        let (lo_j, hi_j) = (eta.max(eta1), gamma.min(gamma1));
        // Whether the step was re-aimed after the intervals at its end were taken.
        let mut moved = false;
        if (j < eta1 || j > gamma1) && lo_j <= hi_j {
            j = j.clamp(lo_j, hi_j);
            (z1, leaving) = self.end_of(z, j, h, p1);
            moved = true;
        }
        // So must the acceleration: the torque interval moves along the step (with s and
        // x), by more than the margin between plan and check limits on a long step. The
        // step is re-aimed once at the interval where it ends, as far as the jerk allows.
        let end_accel = self.accel_bounds(p1, pr.plan, z1.v * z1.v);
        if let Ok((lo1, hi1)) = end_accel
            && (z1.a > hi1 || z1.a < lo1)
            && lo_j <= hi_j
        {
            let length = z1.tau - z.tau;
            j = ((z1.a.clamp(lo1, hi1) - z.a) / length).clamp(lo_j, hi_j);
            (z1, leaving) = self.end_of(z, j, h, p1);
            moved = true;
        }
        // And in its middle, unless the jerk is well inside the intervals at both ends (the
        // end's interval is that of the first aim: after a re-aim it is not known, and the
        // middle is checked):
        // the joint jerk under a constant path jerk curves along the step with the state
        // and the path's derivatives, and the verification samples it anywhere in a step
        // (the servo samples fall inside the steps after a cut at a path breakpoint). The
        // step is re-aimed into the check interval there, as far as the end allows.
        let clearance = self.problem.tuning.mid_check_clearance;
        let inside = |j: f64, lo: f64, hi: f64| {
            let m = clearance * (hi - lo);
            j >= lo + m && j <= hi - m
        };
        // The middle of the final step once its path data are in `scratch`.
        let mut middle = None;
        if moved || !(inside(j, eta, gamma) && inside(j, eta1, gamma1)) {
            let mut mid = advance(z, j, 0.5 * (z1.tau - z.tau));
            self.fill(mid.sigma, scratch);
            let (mut m_eta, mut m_gamma) = self.jerk_bounds(scratch, pr.check_jerk, &mid)?;
            if (j < m_eta || j > m_gamma) && lo_j.max(m_eta) <= hi_j.min(m_gamma) {
                j = j.clamp(lo_j.max(m_eta), hi_j.min(m_gamma));
                (z1, leaving) = self.end_of(z, j, h, p1);
                moved = true;
                mid = advance(z, j, 0.5 * (z1.tau - z.tau));
                self.fill(mid.sigma, scratch);
                (m_eta, m_gamma) = self.jerk_bounds(scratch, pr.check_jerk, &mid)?;
            }
            if j < m_eta || j > m_gamma {
                return Err(self.jerk_failure(scratch, &mid, j));
            }
            middle = Some(mid);
        }
        let (c_eta, c_gamma) = self.jerk_bounds(p1, pr.check_jerk, &z1)?;
        if j < c_eta || j > c_gamma {
            return Err(self.jerk_failure(p1, &z1, j));
        }
        let taken = z1.tau - z.tau;
        if (z1.v <= 0.0 || reverses(z, j, taken)) && z1.sigma < length {
            return Err(Failure {
                s: p1.s,
                cause: Cause::Stall,
            });
        }
        let (lo1, hi1) = self.check_torque(p1, &z1)?;
        // The torque is not monotone along a step (x and the coefficients curve with s),
        // and between samples the verification would find what the step ends miss: the
        // middle of the step is checked too, unless both ends are well clear of the
        // limits: the path acceleration of the torque and acceleration limits, sdot of
        // the joint velocity limits.
        let clear = |p: &PointData, z: &Sample, lo: f64, hi: f64| {
            let m = clearance * (hi - lo);
            let x_max = p.x_velocity_max_slope(pr.check, 0.0).0;
            z.a >= lo + m && z.a <= hi - m && z.v * z.v <= (1.0 - clearance) * x_max
        };
        if !(clear(p, z, lo, hi) && clear(p1, &z1, lo1, hi1)) {
            let mid = middle.unwrap_or_else(|| {
                let mid = advance(z, j, 0.5 * taken);
                self.fill(mid.sigma, scratch);
                mid
            });
            self.check_torque(scratch, &mid)?;
        }
        let x1 = z1.v * z1.v;
        let ceiling = self.ceiling(z1.sigma, p1);
        if x1
            > ceiling * (1.0 + self.problem.tuning.ceiling_tolerance)
                + f64::EPSILON * ceiling.max(1.0)
        {
            return Err(Failure {
                s: p1.s,
                cause: Cause::Ceiling,
            });
        }
        // Where the step ends on a breakpoint, the next one starts on the next piece.
        if let Some(s) = leaving {
            self.problem.table.fill(self.problem.path, s, p1);
        }
        let next = match (moved || leaving.is_some(), end_accel) {
            (false, Ok(accel)) => Some(Intervals {
                accel,
                jerk: (eta1, gamma1),
            }),
            _ => None,
        };
        Ok((z1, j, next))
    }

    /// Whether state `z` (path data `p`) is within the check limits of torque, velocity and
    /// acceleration; the admissible frame acceleration there when it is.
    fn check_torque(&self, p: &PointData, z: &Sample) -> Result<(f64, f64), Failure> {
        let x = z.v * z.v;
        let (lo, hi) = self.accel_bounds(p, self.problem.check, x)?;
        if z.a > hi || z.a < lo {
            return Err(Failure {
                s: p.s,
                cause: Cause::Limit(self.torque_violation(p, x, self.to_forward(z.a))),
            });
        }
        Ok((lo, hi))
    }

    /// The end of a step of jerk `j` and length `h` from `z`, cut short where it would
    /// cross a path breakpoint (where a spline's q''' jumps): the state and, when the step
    /// ends on a breakpoint, the s at which the next step's path data are taken (on the
    /// next piece). The path data to check the state against (on the piece the step ran
    /// on) are written to `p1`.
    fn end_of(&self, z: &Sample, j: f64, h: f64, p1: &mut PointData) -> (Sample, Option<f64>) {
        let z1 = advance(z, j, h);
        let path = self.problem.path;
        let breaks = path.breaks();
        let interior = &breaks[1..breaks.len() - 1];
        let (s0, s1) = (self.s_of(z.sigma), self.s_of(z1.sigma));
        let nudge = BREAK_NUDGE * (path.s_end() - path.s_start());
        // A breakpoint the step starts on (to rounding) is behind it.
        let crossed = match self.direction {
            Direction::Forward => {
                let first = interior.partition_point(|&b| b <= s0 + nudge);
                interior.get(first).copied().filter(|&b| b < s1)
            }
            Direction::Backward => interior[..interior.partition_point(|&b| b < s0 - nudge)]
                .last()
                .copied()
                .filter(|&b| b > s1),
        };
        let Some(b) = crossed else {
            self.fill(z1.sigma, p1);
            return (z1, None);
        };
        let sigma_b = self.sigma_of(b);
        let (mut h_lo, mut h_hi) = (0.0, h);
        for _ in 0..60 {
            let mid = 0.5 * (h_lo + h_hi);
            if advance(z, j, mid).sigma < sigma_b {
                h_lo = mid;
            } else {
                h_hi = mid;
            }
        }
        let mut end = advance(z, j, h_hi);
        end.sigma = sigma_b;
        let (arriving, leaving) = match self.direction {
            Direction::Forward => (b - nudge, b),
            Direction::Backward => (b + nudge, b - nudge),
        };
        self.problem.table.fill(path, arriving, p1);
        (end, Some(leaving))
    }

    /// Forward sweeps near the landing profile: a bridge of two constant-jerk steps of
    /// equal length h (at most [`Tuning::landing_steps`] integration steps) from `z` that ends
    /// exactly (s, sdot, sddot) on a landing knot, if one with admissible jerks (checked at
    /// both ends of both steps) exists; `None` to go on. `(eta0, gamma0)` is the jerk
    /// interval at `z` that the step from it used.
    ///
    /// For a given h the two jerks follow linearly from the end sdot and sddot; with them
    /// the end s is quadratic in h, and h is its smallest root in range ([`bridge_length`])
    /// at which the end s matches.
    fn try_land(&self, z: &Sample, p: &PointData, (eta0, gamma0): (f64, f64)) -> Option<Outcome> {
        let landing = self.landing?;
        if self.direction != Direction::Forward {
            return None;
        }
        let s0 = self.s_of(z.sigma);
        if s0 < landing.first_s() {
            return None;
        }
        let dt = self.problem.dt;
        // Only where the landing profile is within what a bridge can reach: over both of
        // its steps (at most 2 H) the path velocity moves by at most 2 H |a| + 2 H^2 j
        // with |j| <= the larger jerk bound here, and the landing profile's by about
        // 2 H |a_b|.
        let (xb, ab) = landing.at(s0);
        let bridge = 2.0 * self.problem.tuning.landing_steps * dt;
        let jerk = eta0.abs().max(gamma0.abs());
        if (xb.sqrt() - z.v).abs() > bridge * (z.a.abs() + ab.abs() + 0.5 * jerk * bridge) {
            return None;
        }
        // Candidate knots from two steps ahead to about 2 `landing_steps` steps ahead.
        let first = landing.knots.partition_point(|kn| kn.s <= s0 + z.v * dt);
        let last = landing
            .knots
            .partition_point(|kn| kn.s <= s0 + 2.0 * self.problem.tuning.landing_steps * z.v * dt)
            .min(landing.knots.len());
        let stride = ((last - first) / 16).max(1);
        for k in (first..last).step_by(stride) {
            let kn = &landing.knots[k];
            let jerks = |h: f64| {
                // a_k = a + (j1 + j2) h; v_k = v + 2 a h + (3 j1 + j2) h^2 / 2.
                let sum = (kn.sdd - z.a) / h;
                let weighted = 2.0 * (kn.sd - z.v - 2.0 * z.a * h) / (h * h);
                let j1 = 0.5 * (weighted - sum);
                (j1, sum - j1)
            };
            // With those jerks the bridge ends at s0 + (v + v_k) h - (a_k - a) h^2 / 3: h is
            // the smallest root of that quadratic = s_k within the allowed lengths.
            let Some(h) = bridge_length(
                (kn.sdd - z.a) / 3.0,
                z.v + kn.sd,
                kn.s - s0,
                (0.25 * dt, self.problem.tuning.landing_steps * dt),
            ) else {
                continue;
            };
            let (j1, j2) = jerks(h);
            // Cheap rejection before evaluating the path: beyond the jerk interval here.
            if j1 < eta0 || j1 > gamma0 {
                continue;
            }
            let mid = advance(z, j1, h);
            let p_mid = self.point(mid.sigma);
            let end = advance(&mid, j2, h);
            let p_end = self.point(end.sigma);
            let pr = self.problem;
            let admissible = |pt: &PointData, st: &Sample, j: f64| {
                self.jerk_bounds(pt, pr.plan_jerk, st)
                    .is_ok_and(|(eta, gamma)| j >= eta && j <= gamma)
            };
            let torque_ok = |pt: &PointData, st: &Sample| {
                self.accel_bounds(pt, pr.plan, st.v * st.v)
                    .is_ok_and(|(lo, hi)| st.a >= lo && st.a <= hi)
            };
            if admissible(p, z, j1)
                && admissible(&p_mid, &mid, j1)
                && admissible(&p_mid, &mid, j2)
                && admissible(&p_end, &end, j2)
                && torque_ok(&p_mid, &mid)
                && mid.v > 0.0
                && !reverses(z, j1, h)
                && !reverses(&mid, j2, h)
            {
                return Some(Outcome::Landed {
                    knot: k,
                    h,
                    jerks: [j1, j2],
                });
            }
        }
        None
    }

    /// The failure of a step whose jerk `j` is outside the check-limit interval at its
    /// end `z`: the joint whose jerk exceeds its limit the most.
    fn jerk_failure(&self, p: &PointData, z: &Sample, j: f64) -> Failure {
        let a = self.to_forward(z.a);
        let mut worst = StateViolation {
            joint: 0,
            kind: LimitKind::Jerk,
            excess: f64::NEG_INFINITY,
        };
        for k in 0..p.dof {
            let jerk = p.dddq[k] * z.v.powi(3) + 3.0 * p.ddq[k] * z.v * a + p.dq[k] * j;
            let excess = jerk.abs() / self.problem.check_jerk[k] - 1.0;
            if excess > worst.excess {
                worst.joint = k;
                worst.excess = excess;
            }
        }
        Failure {
            s: p.s,
            cause: Cause::Limit(worst),
        }
    }

    /// The torque or acceleration row that forward sddot `a` violates at x.
    fn torque_violation(&self, p: &PointData, x: f64, a: f64) -> StateViolation {
        let lim = self.problem.check;
        let mut worst = StateViolation {
            joint: 0,
            kind: LimitKind::Torque,
            excess: f64::NEG_INFINITY,
        };
        for j in 0..p.dof {
            let tau = p.a[j] * a + p.b[j] * x + p.c[j];
            let qdd = p.dq[j] * a + p.ddq[j] * x;
            for (value, lo, hi, kind) in [
                (tau, lim.tau_min[j], lim.tau_max[j], LimitKind::Torque),
                (
                    qdd,
                    -lim.qdd_max[j],
                    lim.qdd_max[j],
                    LimitKind::Acceleration,
                ),
            ] {
                let excess = if value > hi {
                    value / hi - 1.0
                } else if value < lo {
                    value / lo - 1.0
                } else {
                    continue;
                };
                if excess > worst.excess {
                    worst = StateViolation {
                        joint: j,
                        kind,
                        excess,
                    };
                }
            }
        }
        worst
    }
}
