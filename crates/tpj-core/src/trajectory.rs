//! The time-parameterized result of a plan: s(t) as piecewise-constant-jerk segments,
//! and q, qd, qdd, qddd, tau at any t in [0, T]. Sampling is real-time safe: no
//! allocation, no lock, O(log n) segment lookup. `Send + Sync`.
//!
//! - [`TimeLaw`]: s(t) alone, a sequence of [`Knot`]s with constant path jerk between
//!   them (usable without a robot, e.g. to verify a profile at servo rate).
//! - [`joint_state`]: the chain rule q(s(t)) -> q, qd, qdd, qddd (Eq. 2 and 9 of the paper).
//! - [`Trajectory`]: robot + path + time law, with joint torques by RNEA.

use std::sync::Arc;

use crate::error::{Error, Result};
use crate::robot::MAX_DOF;
use crate::topp::Profile;
use crate::{Path, Robot};

/// Path state at one instant: s, sdot, sddot, sdddot.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PathState {
    pub s: f64,
    pub sd: f64,
    pub sdd: f64,
    pub sddd: f64,
}

/// Where the planning time of a trajectory went, s (wall clock, measured by `plan`).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PlanTiming {
    /// Path evaluation and per-grid-point dynamics coefficients.
    pub coefficients: f64,
    /// The TOPP passes of the torque-limited baseline.
    pub passes: f64,
    /// The convex reference's sequential programme (`Method::JerkConvex` only; else 0).
    pub reference: f64,
    /// The jerk-limited refinement: guides, bounded-jerk integration, dents and
    /// verification (0 for the torque method).
    pub refinement: f64,
    /// Everything from the call to the returned trajectory.
    pub total: f64,
}

/// The start of one constant-jerk segment of s(t): at time `t` (s) the path is at `s`
/// (path units, rad for [`Path::from_waypoints`]) with path velocity `sd` (1/s), path
/// acceleration `sdd` (1/s^2), and on [t, t_next) the path jerk is the constant `sddd`
/// (1/s^3):
///
/// s(t + τ) = s + sd τ + sdd τ²/2 + sddd τ³/6.
///
/// `sdd` is the value just after `t` (the right limit): the path acceleration may jump
/// at a knot (it does at every knot of a torque-limited bang-bang profile). For the last
/// knot of a [`TimeLaw`], `t` is the duration T and (s, sd, sdd) the end state (sdd the
/// left limit); its `sddd` is not used.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Knot {
    pub t: f64,
    pub s: f64,
    pub sd: f64,
    pub sdd: f64,
    pub sddd: f64,
}

/// Relative tolerance of the continuity checks of [`TimeLaw::from_knots`].
pub const KNOT_TOLERANCE: f64 = 1e-6;

/// s(t) on [0, T]: piecewise cubic in t, constant jerk between knots. Immutable.
///
/// Invariants (checked by [`TimeLaw::from_knots`]): at least two knots, all values
/// finite, t_0 = 0, t strictly increasing; sd >= 0 at every knot; s non-decreasing; and
/// each segment, integrated to its end, meets the next knot in s and sd (within
/// [`KNOT_TOLERANCE`] of the path length and of the largest sd, respectively).
#[derive(Debug, Clone, PartialEq)]
pub struct TimeLaw {
    knots: Vec<Knot>,
}

impl TimeLaw {
    /// A time law from its knots; see the invariants on [`TimeLaw`]. Errors name the
    /// offending knot (`knots[k].t`, ...) as [`Error::InvalidArgument`].
    pub fn from_knots(knots: Vec<Knot>) -> Result<TimeLaw> {
        if knots.len() < 2 {
            return Err(Error::invalid(
                "knots",
                format!("needs at least 2 knots, got {}", knots.len()),
            ));
        }
        for (k, kn) in knots.iter().enumerate() {
            for (field, v) in [
                ("t", kn.t),
                ("s", kn.s),
                ("sd", kn.sd),
                ("sdd", kn.sdd),
                ("sddd", kn.sddd),
            ] {
                if !v.is_finite() {
                    return Err(Error::invalid(
                        format!("knots[{k}].{field}"),
                        format!("must be finite, got {v}"),
                    ));
                }
            }
        }
        if knots[0].t != 0.0 {
            return Err(Error::invalid(
                "knots[0].t",
                format!("must be 0, got {}", knots[0].t),
            ));
        }
        let length = knots[knots.len() - 1].s - knots[0].s;
        let tol_s = KNOT_TOLERANCE * length.abs().max(1e-300);
        let sd_scale = knots.iter().map(|k| k.sd.abs()).fold(0.0, f64::max);
        let tol_sd = KNOT_TOLERANCE * sd_scale.max(1e-300);
        for k in 0..knots.len() {
            if knots[k].sd < -tol_sd {
                return Err(Error::invalid(
                    format!("knots[{k}].sd"),
                    format!("must be >= 0, got {}", knots[k].sd),
                ));
            }
            if k == 0 {
                continue;
            }
            let (prev, next) = (&knots[k - 1], &knots[k]);
            if next.t <= prev.t {
                return Err(Error::invalid(
                    format!("knots[{k}].t"),
                    format!(
                        "{} is not greater than knots[{}].t = {}",
                        next.t,
                        k - 1,
                        prev.t
                    ),
                ));
            }
            let end = eval_segment(prev, next.t - prev.t);
            if next.s < prev.s - tol_s || (end.s - next.s).abs() > tol_s {
                return Err(Error::invalid(
                    format!("knots[{k}].s"),
                    format!(
                        "{} does not continue segment {} (which ends at s = {})",
                        next.s,
                        k - 1,
                        end.s
                    ),
                ));
            }
            if (end.sd - next.sd).abs() > tol_sd {
                return Err(Error::invalid(
                    format!("knots[{k}].sd"),
                    format!(
                        "{} does not continue segment {} (which ends at sd = {})",
                        next.sd,
                        k - 1,
                        end.sd
                    ),
                ));
            }
        }
        Ok(TimeLaw { knots })
    }

    /// The time law of a discretized profile (x_i = sdot^2 at grid points s_i, constant
    /// sddot on each grid segment); each segment is computed from its own endpoints, so
    /// s(t) meets every grid point, and the last one exactly at T, without drift:
    /// Δt_i = 2 Δ_i / (sqrt(x_i) + sqrt(x_{i+1})) and sddot_i = (sqrt(x_{i+1}) -
    /// sqrt(x_i)) / Δt_i, which equals u_i for a consistent profile. Tiny negative x
    /// (rounding) are taken as 0.
    ///
    /// Errors ([`Error::InvalidArgument`] naming `profile.*`): fewer than 2 grid points,
    /// lengths of x and u that do not match the grid, non-finite values, a grid that does
    /// not strictly increase, x < 0 beyond rounding; and a segment with x = 0 at both ends
    /// (the path would stall there: [`Error::Infeasible`] at that grid point).
    pub fn from_profile(profile: &Profile) -> Result<TimeLaw> {
        let n = profile.s.len();
        if n < 2 {
            return Err(Error::invalid(
                "profile.s",
                format!("needs at least 2 grid points, got {n}"),
            ));
        }
        crate::validate::length("profile.x", &profile.x, n)?;
        crate::validate::length("profile.u", &profile.u, n - 1)?;
        crate::validate::finite("profile.s", &profile.s)?;
        crate::validate::finite("profile.x", &profile.x)?;
        crate::validate::finite("profile.u", &profile.u)?;
        let x_scale = profile.x.iter().fold(0.0f64, |m, &x| m.max(x.abs()));
        let mut sd = Vec::with_capacity(n);
        for (i, &x) in profile.x.iter().enumerate() {
            if x < -1e-9 * x_scale.max(1.0) {
                return Err(Error::invalid(
                    format!("profile.x[{i}]"),
                    format!("squared path velocity must be >= 0, got {x}"),
                ));
            }
            sd.push(x.max(0.0).sqrt());
        }
        let mut knots = Vec::with_capacity(n);
        let mut t = 0.0;
        for i in 0..n - 1 {
            let ds = profile.s[i + 1] - profile.s[i];
            if ds <= 0.0 {
                return Err(Error::invalid(
                    format!("profile.s[{}]", i + 1),
                    format!(
                        "{} is not greater than profile.s[{i}] = {}",
                        profile.s[i + 1],
                        profile.s[i]
                    ),
                ));
            }
            let v = sd[i] + sd[i + 1];
            if v <= 0.0 {
                return Err(Error::Infeasible {
                    grid_point: i,
                    s: profile.s[i],
                    joint: None,
                    limit: None,
                    detail: format!(
                        "the profile has zero path velocity at both ends of segment {i} \
                         (s in [{}, {}]): the motion would stall",
                        profile.s[i],
                        profile.s[i + 1]
                    ),
                });
            }
            let dt = 2.0 * ds / v;
            knots.push(Knot {
                t,
                s: profile.s[i],
                sd: sd[i],
                sdd: (sd[i + 1] - sd[i]) / dt,
                sddd: 0.0,
            });
            t += dt;
        }
        let sdd_end = knots[n - 2].sdd;
        knots.push(Knot {
            t,
            s: profile.s[n - 1],
            sd: sd[n - 1],
            sdd: sdd_end,
            sddd: 0.0,
        });
        Ok(TimeLaw { knots })
    }

    /// The knots, the last one at t = T.
    pub fn knots(&self) -> &[Knot] {
        &self.knots
    }

    /// Total duration T, s.
    pub fn duration(&self) -> f64 {
        self.knots[self.knots.len() - 1].t
    }

    /// The path state at `t`, O(log n), no allocation. Inside (0, T), the constant-jerk
    /// segment that holds `t` (at a knot, the segment starting there). At and outside the
    /// ends the boundary is held: for `t <= 0` (and NaN) the start's (s, sd), for `t >= T`
    /// the end's, with sdd = sddd = 0, so that a plan from rest to rest is at rest there
    /// (no braking acceleration held past the end, no starting one before it). The bool
    /// says that `t` was outside [0, T] (or NaN) and clamped.
    pub fn state(&self, t: f64) -> (PathState, bool) {
        let last = self.knots.len() - 1;
        let end = self.knots[last].t;
        let held = |k: &Knot| PathState {
            s: k.s,
            sd: k.sd,
            sdd: 0.0,
            sddd: 0.0,
        };
        if t >= end {
            return (held(&self.knots[last]), t > end);
        }
        if t.is_nan() || t <= 0.0 {
            return (held(&self.knots[0]), t != 0.0);
        }
        let k = self.knots[1..last].partition_point(|kn| kn.t <= t);
        (eval_segment(&self.knots[k], t - self.knots[k].t), false)
    }

    /// The first time at which the path reaches `s` (path units): the inverse of s(t),
    /// which never decreases. `s` outside [s(0), s(T)] is clamped (t = 0 or T) and the
    /// bool says so; NaN gives t = 0, clamped. Where the path rests at `s` for a while
    /// (sd = 0 over an interval) the earliest such time. O(log n) plus a bracketed Newton
    /// iteration on one cubic segment; no allocation.
    pub fn time_at(&self, s: f64) -> (f64, bool) {
        let last = self.knots.len() - 1;
        let (first, end) = (&self.knots[0], &self.knots[last]);
        if s.is_nan() || s < first.s {
            return (0.0, true);
        }
        if s > end.s {
            return (end.t, true);
        }
        if s == first.s {
            return (0.0, false);
        }
        // The first segment whose end reaches s.
        let k = self.knots[1..].partition_point(|kn| kn.s < s);
        let knot = &self.knots[k];
        let length = self.knots[k + 1].t - knot.t;
        (knot.t + segment_time_at(knot, length, s), false)
    }
}

/// The τ in [0, `length`] at which `knot`'s segment reaches `s` (s(0) < s <= s(length),
/// s non-decreasing on the segment): Newton steps kept inside a shrinking bracket,
/// bisection where a step would leave it.
fn segment_time_at(knot: &Knot, length: f64, s: f64) -> f64 {
    let (mut lo, mut hi) = (0.0, length);
    let mut tau = 0.5 * length;
    for _ in 0..100 {
        let st = eval_segment(knot, tau);
        let residual = st.s - s;
        if residual < 0.0 {
            lo = tau;
        } else {
            hi = tau;
        }
        if residual == 0.0 || hi - lo <= f64::EPSILON * length.max(f64::MIN_POSITIVE) {
            break;
        }
        let newton = tau - residual / st.sd;
        tau = if st.sd > 0.0 && newton > lo && newton < hi {
            newton
        } else {
            0.5 * (lo + hi)
        };
    }
    hi.min(tau.max(lo))
}

/// The state `tau` seconds after `knot`, on its constant-jerk segment.
#[inline]
fn eval_segment(knot: &Knot, tau: f64) -> PathState {
    let j = knot.sddd;
    PathState {
        s: knot.s + tau * (knot.sd + tau * (0.5 * knot.sdd + tau * j / 6.0)),
        sd: knot.sd + tau * (knot.sdd + 0.5 * tau * j),
        sdd: knot.sdd + tau * j,
        sddd: j,
    }
}

/// Joint position, velocity, acceleration and jerk for the path state `state` on `path`:
/// q = q(s), qd = q' sd, qdd = q'' sd² + q' sdd, qddd = q''' sd³ + 3 q'' sd sdd + q' sddd
/// (Eq. 2 and 9 of the paper). Any output may be `None`; each given slice holds at least
/// `path.dof()` values. No allocation (stack buffers of [`MAX_DOF`]).
pub fn joint_state(
    path: &Path,
    state: &PathState,
    q: Option<&mut [f64]>,
    qd: Option<&mut [f64]>,
    qdd: Option<&mut [f64]>,
    qddd: Option<&mut [f64]>,
) {
    let n = path.dof();
    let mut d1 = [0.0; MAX_DOF];
    let mut d2 = [0.0; MAX_DOF];
    let mut d3 = [0.0; MAX_DOF];
    let need1 = qd.is_some() || qdd.is_some() || qddd.is_some();
    let need2 = qdd.is_some() || qddd.is_some();
    let need3 = qddd.is_some();
    path.eval(
        state.s,
        q,
        need1.then_some(&mut d1[..n]),
        need2.then_some(&mut d2[..n]),
        need3.then_some(&mut d3[..n]),
    );
    let PathState { sd, sdd, sddd, .. } = *state;
    if let Some(qd) = qd {
        for (o, &a) in qd[..n].iter_mut().zip(&d1[..n]) {
            *o = a * sd;
        }
    }
    if let Some(qdd) = qdd {
        let sd2 = sd * sd;
        for j in 0..n {
            qdd[j] = d2[j] * sd2 + d1[j] * sdd;
        }
    }
    if let Some(qddd) = qddd {
        let sd3 = sd * sd * sd;
        let c2 = 3.0 * sd * sdd;
        for j in 0..n {
            qddd[j] = d3[j] * sd3 + d2[j] * c2 + d1[j] * sddd;
        }
    }
}

/// An immutable trajectory along a path.
#[derive(Debug, Clone)]
pub struct Trajectory {
    robot: Arc<Robot>,
    path: Arc<Path>,
    law: TimeLaw,
    timing: PlanTiming,
}

impl Trajectory {
    /// A trajectory from a discretized profile (constant sddot on each grid segment).
    /// Errors: those of [`TimeLaw::from_profile`], a path whose dof differs from the
    /// robot's, and a profile grid outside the path's domain.
    pub fn from_profile(
        robot: Arc<Robot>,
        path: Arc<Path>,
        profile: &Profile,
    ) -> Result<Trajectory> {
        Self::new(robot, path, TimeLaw::from_profile(profile)?)
    }

    /// A trajectory from piecewise-constant-jerk segments (as a jerk-limited planner
    /// builds them); `knots` must satisfy the invariants of [`TimeLaw`], and their s must
    /// lie in the path's domain.
    pub fn from_segments(
        robot: Arc<Robot>,
        path: Arc<Path>,
        knots: Vec<Knot>,
    ) -> Result<Trajectory> {
        Self::new(robot, path, TimeLaw::from_knots(knots)?)
    }

    /// A trajectory from a time law on `path` for `robot`.
    pub fn new(robot: Arc<Robot>, path: Arc<Path>, law: TimeLaw) -> Result<Trajectory> {
        crate::validate::same_joints(&path, &robot)?;
        let tol = KNOT_TOLERANCE * (path.s_end() - path.s_start());
        let knots = law.knots();
        if let Some(k) = knots
            .iter()
            .position(|k| k.s < path.s_start() - tol || k.s > path.s_end() + tol)
        {
            return Err(Error::invalid(
                format!("knots[{k}].s"),
                format!(
                    "{} is outside the path domain [{}, {}]",
                    knots[k].s,
                    path.s_start(),
                    path.s_end()
                ),
            ));
        }
        Ok(Trajectory {
            robot,
            path,
            law,
            timing: PlanTiming::default(),
        })
    }

    /// Attaches the planning time (set once by `plan`, before the trajectory is shared).
    pub fn with_timing(self, timing: PlanTiming) -> Trajectory {
        Trajectory { timing, ..self }
    }

    /// The planning time recorded by `plan` (zero when built directly).
    pub fn timing(&self) -> PlanTiming {
        self.timing
    }

    /// The robot this trajectory is for.
    pub fn robot(&self) -> &Arc<Robot> {
        &self.robot
    }

    /// The path this trajectory follows.
    pub fn path(&self) -> &Arc<Path> {
        &self.path
    }

    /// s(t) of this trajectory.
    pub fn time_law(&self) -> &TimeLaw {
        &self.law
    }

    /// Total duration T, s.
    pub fn duration(&self) -> f64 {
        self.law.duration()
    }

    /// Number of joints.
    pub fn dof(&self) -> usize {
        self.path.dof()
    }

    /// The path state at `t`; `t` outside [0, T] is clamped, and the bool says so.
    pub fn path_state(&self, t: f64) -> (PathState, bool) {
        self.law.state(t)
    }

    /// The first time at which the path reaches `s`; see [`TimeLaw::time_at`].
    pub fn time_at(&self, s: f64) -> (f64, bool) {
        self.law.time_at(s)
    }

    /// Joint q, qd, qdd, qddd at `t` (any output may be `None`); returns true when `t`
    /// was clamped into [0, T].
    ///
    /// Units rad, rad/s, rad/s², rad/s³ (m... for prismatic joints); each given slice
    /// holds at least `dof` values. No allocation, no lock; O(log n).
    pub fn sample(
        &self,
        t: f64,
        q: Option<&mut [f64]>,
        qd: Option<&mut [f64]>,
        qdd: Option<&mut [f64]>,
        qddd: Option<&mut [f64]>,
    ) -> bool {
        let (state, clamped) = self.law.state(t);
        joint_state(&self.path, &state, q, qd, qdd, qddd);
        clamped
    }

    /// Joint torque at `t` by RNEA (gravity and Coulomb friction included); returns true
    /// when `t` was clamped.
    ///
    /// N·m (N for prismatic joints); `tau` holds at least `dof` values. No allocation.
    pub fn torque(&self, t: f64, tau: &mut [f64]) -> bool {
        self.sample_with_torque(t, [None, None, None, None], tau)
    }

    /// [`Trajectory::sample`] into `outs` (q, qd, qdd, qddd; any `None`) and
    /// [`Trajectory::torque`] into `tau`, from one evaluation of the time law and the path;
    /// the same values as the two calls. No allocation.
    pub fn sample_with_torque(
        &self,
        t: f64,
        outs: [Option<&mut [f64]>; 4],
        tau: &mut [f64],
    ) -> bool {
        let n = self.dof();
        let [q_out, qd_out, qdd_out, qddd_out] = outs;
        let [mut q, mut qd, mut qdd] = [[0.0; MAX_DOF]; 3];
        let clamped = self.sample(
            t,
            Some(&mut q[..n]),
            Some(&mut qd[..n]),
            Some(&mut qdd[..n]),
            qddd_out,
        );
        self.robot
            .inverse_dynamics(&q[..n], &qd[..n], &qdd[..n], &mut tau[..n]);
        for (out, value) in [(q_out, &q), (qd_out, &qd), (qdd_out, &qdd)] {
            if let Some(out) = out {
                out[..n].copy_from_slice(&value[..n]);
            }
        }
        clamped
    }
}
