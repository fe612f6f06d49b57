//! Jerk-limited near-time-optimal planning: the refinement of the torque-limited baseline
//! under joint jerk limits (Section III of the paper), applied to the whole profile.
//!
//! # Method
//!
//! 1. **Target.** The torque-limited baseline x*(s), the envelope of every
//!    torque-feasible profile ([`crate::topp::reachable_envelope`]), bounds each of them
//!    from above; it is the `target::Target` that the integration tracks (on a move
//!    dominated by the jerk limit, capped by the rest-to-rest motion under the uniform
//!    path jerk, `rest_to_rest`). Where the jerk limit costs much
//!    ([`Tuning::guide_penalty`]) the convex reference solved on a coarse grid is
//!    planned as a guide too ([`Guide::CoarseConvex`]), tracked without a lookahead;
//!    it gives up when it falls behind the first, the shorter result is kept.
//! 2. **Bounded-jerk integration** (`sweep`): in time, with a constant path jerk on
//!    every step of `dt` (by default the servo period), each step tracking the target
//!    as closely as the torque interval [beta, alpha] and the jerk interval [eta, gamma]
//!    (Eq. 7 and 13) allow, every step end checked against all limits. A *backward* sweep
//!    runs from the end of the path (rest, zero path acceleration) until it has settled on
//!    the target; the *forward* sweep runs from the start (rest, zero path acceleration)
//!    and lands on the backward one, ending exactly on one of its knots.
//! 3. **Shooting.** Tracking cannot anticipate: where the target turns faster than the
//!    jerk limits can follow (every alpha->beta switch, MVC tangent points, torque arcs
//!    whose own jerk exceeds the limit, a stationary joint whose jerk bounds the state),
//!    a later step fails. The failed stretch is integrated again under a *dent*, a smooth
//!    local lowering of the target around the failure, whose depth is found by bisection:
//!    the shallowest dent under which the sweep passes the stretch, so the profile stays as
//!    close to the baseline as the limits allow. Dents widen when no depth works.
//! 4. **Verification and repair** (`verify`): the assembled trajectory is checked at
//!    every servo sample, at every knot and at every path breakpoint, with RNEA for the
//!    torque; every violation gets a dent (one inside the last repair's dent is left to
//!    it, [`Tuning::repair_depth_gain`]) and the plan is integrated again,
//!    until nothing is violated. Should some stretch admit no dent at all, the whole
//!    target is lowered uniformly ([`Tuning::global_scales`]) and the refinement starts over; only
//!    when that fails too is the plan infeasible.
//!
//! The paper's sigmoid fusion (Eq. 21-22) blends two profiles that meet at different
//! accelerations and cannot by itself keep the jerk bounded; here the forward sweep
//! instead tracks the backward one and joins it at equal s, sdot and sddot, so no blending
//! is needed and the bounds hold by construction at every step.

mod bounding_rows;
pub mod convex;
mod interior;
mod rest_to_rest;
mod sweep;
mod target;
mod tuning;

pub use target::Dent;
mod verify;

use std::sync::Arc;
use std::time::Instant;

use crate::constraints::coefficient_table::CoefficientTable;
use crate::constraints::{Limits, PathConstraints};
use crate::error::{Error, Result};
use crate::topp::Profile;
use crate::trajectory::Knot;
use crate::{LimitKind, Path, Robot, Trajectory};
use rest_to_rest::RestToRest;
use sweep::{Cause, Direction, Failure, Landing, Outcome, Problem, Sample, Sweep};
use target::Target;
pub use tuning::Tuning;

/// A profile the integration tracks (below the baseline; dents lower it further).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum Guide {
    /// The torque-limited baseline itself; from rest to rest, where the rest-to-rest
    /// motion under the uniform path jerk (`rest_to_rest`) takes longer than the
    /// baseline, the baseline capped by that motion, tracked as a jerk-limited profile
    /// ([`Tuning::braking_jerk_limited`]).
    #[default]
    Baseline,
    /// The convex reference ([`convex`]) solved loosely on a coarse grid
    /// ([`Tuning::convex_guide_points`]), below the baseline, tracked with the lookahead planning
    /// with `braking` of the braking rate (`Target::lookahead_braking`), or without a
    /// lookahead where `braking` is infinite.
    CoarseConvex { braking: f64 },
}

/// Options of the jerk-limited refinement.
#[derive(Debug, Clone, PartialEq)]
pub struct JerkOptions {
    /// Joint jerk limits, rad/s^3, one per joint, > 0.
    pub jerk_max: Vec<f64>,
    /// Integration step, s (> 0).
    pub dt: f64,
    /// Servo period at which the result is verified, s.
    pub servo_period: f64,
    /// Path velocity at the start and end, 1/s.
    pub sdot_start: f64,
    pub sdot_end: f64,
    /// Whether the profile handed to [`refine`] is jerk-limited already (the converged
    /// convex reference of [`crate::Method::JerkConvex`]) rather than the torque-limited
    /// baseline: it sets how the lookahead brakes on it ([`Tuning::braking_jerk_limited`]).
    pub baseline_jerk_limited: bool,
    /// The refinement's constants ([`Tuning::DEFAULT`] unless a study of the planner
    /// changes them).
    pub tuning: Tuning,
}

/// What the refinement did, for reports.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct RefineStats {
    /// The dents of the target that produced the result, in the order they were added
    /// (center and half-width in path units, depth relative to the guide's x).
    pub dents: Vec<Dent>,
    /// Integration and verification rounds of the last target tried.
    pub rounds: usize,
    /// Integration steps taken in all, trials included.
    pub steps: usize,
    /// The factor on the baseline's x of the target that produced the result (1 unless
    /// the last resort of [`Tuning::global_scales`] was needed).
    pub scale: f64,
    /// The guide that produced the result.
    pub guide: Guide,
    /// The value of `steps` at which the guide being planned gives up: each gets
    /// [`Tuning::step_budget`] times the steps of one sweep over the baseline, so that a plan that
    /// cannot be repaired fails in bounded time.
    pub step_limit: usize,
    /// Every guide planned, in order, over all scales: what became of it and its time.
    pub guide_runs: Vec<GuideRun>,
    /// The convex subproblems of the coarse convex guide (0 when it was not needed) and
    /// their wall time, s.
    pub convex_iterations: usize,
    pub convex_seconds: f64,
    /// Set when the guide being planned gives up behind the best plan so far.
    fell_behind: bool,
}

/// One guide planned by [`refine`] (an entry of [`RefineStats::guide_runs`]).
#[derive(Debug, Clone, PartialEq)]
pub struct GuideRun {
    pub guide: Guide,
    /// The factor on the baseline's x it was planned at ([`RefineStats::scale`]).
    pub scale: f64,
    /// Wall time, s: integration, dents and verification (the coarse convex profile's
    /// own is [`RefineStats::convex_seconds`]).
    pub seconds: f64,
    pub outcome: GuideOutcome,
}

/// What became of a guide.
#[derive(Debug, Clone, PartialEq)]
pub enum GuideOutcome {
    /// Planned and verified: the duration of its trajectory, s.
    Planned { duration: f64 },
    /// Given up as soon as it fell behind the best plan so far ([`Tuning::behind`]): the
    /// pruning of the portfolio, not a failure.
    Behind,
    /// It failed: no dent made the integration pass, the repairs of the verification did
    /// not converge, its step budget ran out, or the coarse convex guide's convex
    /// problem failed. The error.
    Failed { error: String },
}

fn shrink(limits: &Limits, margin: f64) -> Limits {
    let f = |v: &Vec<f64>| v.iter().map(|x| x * (1.0 - margin)).collect();
    Limits {
        tau_min: f(&limits.tau_min),
        tau_max: f(&limits.tau_max),
        qd_max: f(&limits.qd_max),
        qdd_max: f(&limits.qdd_max),
    }
}

/// The jerk-limited trajectory of `robot` along `path` from the torque-limited
/// `baseline` (on the same limits). Errors: [`Error::Infeasible`] naming the path point,
/// joint and limit where no dent makes the integration pass.
#[expect(
    clippy::too_many_lines,
    reason = "the jerk method's stages in order, read in one place"
)]
pub fn refine(
    robot: &Arc<Robot>,
    path: &Arc<Path>,
    limits: &Limits,
    baseline: &Profile,
    options: &JerkOptions,
) -> Result<(Trajectory, RefineStats)> {
    let tuning = &options.tuning;
    let max_sweep_steps = tuning.max_sweep_steps;
    let sweep_steps = baseline.duration() / options.dt;
    if sweep_steps.is_nan() || sweep_steps > max_sweep_steps {
        return Err(Error::Unsupported {
            option: "integration_step",
            detail: format!(
                "`integration_step`: the torque-limited baseline lasts {:.6e} s, {sweep_steps:.3e} \
             steps of integration_step = {} s, more than the {max_sweep_steps:e} a \
             jerk-limited plan may take (its time and memory grow with the duration over the \
             step); plan a shorter path or use a larger integration_step",
                baseline.duration(),
                options.dt
            ),
        });
    }
    check_no_interior_stop(baseline, tuning.stop_fraction)?;
    // The budgets of the sweeps (their length, the steps of repair) are multiples of one
    // sweep over the path: at least the baseline's duration, and at least the time of the
    // rest-to-rest move under the jerk limit alone, which on short moves is the longer one
    // by up to 20x (and the baseline's duration alone cut their sweeps off).
    let rest_to_rest = RestToRest::along(path, &baseline.s, &options.jerk_max);
    let horizon = baseline.duration().max(rest_to_rest.duration());
    let horizon_steps = ((horizon / options.dt).min(max_sweep_steps) as usize).max(1);
    let plan = shrink(limits, tuning.limit_margin);
    let check = shrink(limits, 0.5 * tuning.limit_margin);
    let jerk_of = |m: f64| -> Vec<f64> { options.jerk_max.iter().map(|j| j * (1.0 - m)).collect() };
    let (plan_jerk, check_jerk) = (
        jerk_of(tuning.jerk_margin),
        jerk_of(0.5 * tuning.jerk_margin),
    );
    let table = CoefficientTable::new(robot, path);
    let problem = Problem {
        table: &table,
        path,
        plan: &plan,
        plan_jerk: &plan_jerk,
        check: &check,
        check_jerk: &check_jerk,
        dt: options.dt,
        jerk_cap: tuning.jerk_cap_factor * rest_to_rest.jerk(),
        max_samples: tuning.max_sweep_length * horizon_steps,
        horizon_steps,
        tuning,
    };
    let mut stats = RefineStats::default();
    let mut failure = None;
    // The coarse convex profile, solved when a guide first needs it (or why it cannot be
    // had).
    let mut coarse_convex: Option<std::result::Result<convex::ConvexJerk, String>> = None;
    let baseline_braking = if options.baseline_jerk_limited {
        tuning.braking_jerk_limited
    } else {
        tuning.braking_cornered
    };
    // From rest to rest, the duration of the rest-to-rest motion under the uniform path
    // jerk estimates what a move dominated by the jerk limit lasts (no bound: the path
    // jerk allowed is larger where |q'| is below its largest).
    let at_rest = options.sdot_start == 0.0 && options.sdot_end == 0.0;
    let jerk_estimate = if at_rest {
        rest_to_rest.duration()
    } else {
        0.0
    };
    for &scale in &tuning.global_scales {
        stats.scale = scale;
        let scaled = Profile {
            s: baseline.s.clone(),
            x: baseline.x.iter().map(|x| x * scale).collect(),
            u: baseline.u.iter().map(|u| u * scale).collect(),
        };
        // Every guide is planned and verified; the shortest result is kept, and a guide
        // gives up as soon as it falls behind the best one so far (`Bound::behind`).
        let mut best: Option<(Trajectory, RefineStats)> = None;
        for guide in tuning.guides {
            // Dents that cost much say the baseline has valleys that a jerk-limited
            // profile spreads wider; a jerk-limited baseline (the converged reference) is
            // such a profile already, and is tracked alone unless it comes out slow.
            let dents_cheap = |r: &RefineStats| {
                options.baseline_jerk_limited
                    || target::dent_cost(&scaled, &r.dents) <= tuning.dent_cost
            };
            if let Some((b, r)) = &best
                && ((b.duration() <= tuning.guide_penalty * scaled.duration().max(jerk_estimate)
                    && dents_cheap(r))
                    || (matches!(guide, Guide::CoarseConvex { .. }) && r.dents.is_empty()))
            {
                continue;
            }
            let target = match guide {
                // A move that the rest-to-rest motion takes longer than the torque-limited
                // baseline is dominated by the jerk limit: the baseline, hundreds of times
                // too fast in x there, is capped by that motion, a jerk-limited profile.
                Guide::Baseline
                    if at_rest
                        && !options.baseline_jerk_limited
                        && rest_to_rest.duration() > scaled.duration() =>
                {
                    let x = (scaled.s.iter().zip(&scaled.x))
                        .map(|(&s, &x)| rest_to_rest.at(s - path.s_start()).0.min(x))
                        .collect();
                    Target::with_guide(&scaled, x, tuning.braking_jerk_limited)
                }
                Guide::Baseline => Target::new(&scaled, baseline_braking),
                // A convex guide that cannot be had (the coarse problem fails) fails.
                Guide::CoarseConvex { braking } => {
                    let profile = coarse_convex.get_or_insert_with(|| {
                        let started = Instant::now();
                        let solved =
                            coarse_convex_profile(robot, path, limits, options, baseline.s.len());
                        stats.convex_seconds = started.elapsed().as_secs_f64();
                        stats.convex_iterations = solved.as_ref().map_or(0, |c| c.iterations);
                        solved.map_err(|e| e.to_string())
                    });
                    match profile {
                        Ok(profile) => convex_guide(profile, &scaled, braking),
                        Err(error) => {
                            stats.guide_runs.push(GuideRun {
                                guide,
                                scale,
                                seconds: 0.0,
                                outcome: GuideOutcome::Failed {
                                    error: format!("the coarse convex profile: {error}"),
                                },
                            });
                            continue;
                        }
                    }
                }
            };
            let mut run = RefineStats {
                guide,
                ..stats.clone()
            };
            let started = Instant::now();
            let best_law = best.as_ref().map_or(Vec::new(), |(b, _)| {
                let knots = b.time_law().knots();
                knots.iter().map(|kn| (kn.s, kn.t)).collect()
            });
            let bound = Bound {
                baseline: &scaled,
                best_law,
                behind: tuning.behind,
            };
            let result = refine_target(
                robot, path, limits, &problem, &bound, target, options, &mut run,
            );
            stats.steps = run.steps;
            let outcome = match &result {
                Ok(t) => GuideOutcome::Planned {
                    duration: t.duration(),
                },
                Err(_) if run.fell_behind => GuideOutcome::Behind,
                Err(e) => GuideOutcome::Failed {
                    error: e.to_string(),
                },
            };
            stats.guide_runs.push(GuideRun {
                guide,
                scale,
                seconds: started.elapsed().as_secs_f64(),
                outcome,
            });
            match result {
                Ok(t)
                    if best
                        .as_ref()
                        .is_none_or(|(b, _)| t.duration() < b.duration()) =>
                {
                    best = Some((t, run));
                }
                Ok(_) => {}
                // The first failure is reported: that of the full-scale baseline, where
                // the limits bite (a scaled target below a moving start or end state fails
                // right there, which says nothing).
                Err(e @ Error::Infeasible { .. }) => {
                    failure.get_or_insert(e);
                }
                Err(e) => return Err(e),
            }
        }
        if let Some((trajectory, mut run)) = best {
            run.steps = stats.steps;
            run.guide_runs = stats.guide_runs;
            run.convex_iterations = stats.convex_iterations;
            run.convex_seconds = stats.convex_seconds;
            return Ok((trajectory, run));
        }
    }
    Err(failure.expect("at least one scale is tried"))
}

/// Refuses a baseline that comes to rest at an interior grid point (x at most
/// `stop_fraction` of its largest x), naming the point: every target lies below the
/// baseline, and the sweeps, which fail where the path velocity reaches zero before the
/// end, cannot stop and restart there. The baseline of [`crate::Method::Jerk`] is the
/// envelope of every torque-feasible profile (`topp::reachable_envelope`), which rests
/// only where every profile must; the greedy profile alone also drops to rest at
/// zero-inertia points (a 24-point grid of a 17 rad path, whose greedy profile reached
/// x = 8e-12 mid-path, plans on the envelope).
fn check_no_interior_stop(baseline: &Profile, stop_fraction: f64) -> Result<()> {
    let n = baseline.x.len();
    let fastest = baseline.x.iter().copied().fold(0.0f64, f64::max);
    let Some(i) = (1..n.saturating_sub(1)).find(|&i| baseline.x[i] <= stop_fraction * fastest)
    else {
        return Ok(());
    };
    Err(Error::Infeasible {
        grid_point: i,
        s: baseline.s[i],
        joint: None,
        limit: None,
        detail: format!(
            "the torque-limited profile comes to rest at grid point {i} (sdot^2 = {:.3e} \
             1/s^2, {fastest:.3e} at its fastest), and the jerk-limited integration cannot \
             stop and restart in the middle of the path; more grid points give a less \
             conservative profile between them",
            baseline.x[i]
        ),
    })
}

/// The baseline a guide is planned on, and the best trajectory planned so far, which the
/// guide gives up on as soon as it falls behind it by more than `behind` of its
/// duration at the same path position (dents only ever lower the target, so a sweep
/// that is behind rarely catches up; giving up early is what keeps a third guide cheap).
struct Bound<'a> {
    baseline: &'a Profile,
    /// (s, t) at the knots of the best trajectory so far, s increasing; empty before the
    /// first guide has been planned.
    best_law: Vec<(f64, f64)>,
    /// [`Tuning::behind`].
    behind: f64,
}

impl Bound<'_> {
    /// The best trajectory's time at path position s (linear between its knots).
    fn best_time_at(&self, s: f64) -> f64 {
        let law = &self.best_law;
        let i = law
            .partition_point(|&(p, _)| p <= s)
            .clamp(1, law.len() - 1);
        let ((s0, t0), (s1, t1)) = (law[i - 1], law[i]);
        let w = if s1 > s0 {
            ((s - s0) / (s1 - s0)).clamp(0.0, 1.0)
        } else {
            1.0
        };
        t0 + w * (t1 - t0)
    }

    /// The best duration so far (infinite before the first guide).
    fn best(&self) -> f64 {
        self.best_law.last().map_or(f64::INFINITY, |&(_, t)| t)
    }

    /// Whether the sweep in `direction` that has reached sample `z` (at path position
    /// `s`) is behind the best trajectory by more than [`Tuning::behind`]: forward, in the time
    /// from the start to s; backward, in the time from s to the end.
    fn behind(&self, direction: Direction, z: &Sample, s: f64) -> bool {
        if self.best_law.is_empty() {
            return false;
        }
        let (total, at) = (self.best(), self.best_time_at(s));
        let best = match direction {
            Direction::Forward => at,
            Direction::Backward => total - at,
        };
        z.tau - best > self.behind * total
    }
}

/// Integration and verification rounds on `target`, a guide of `bound.baseline` (the
/// baseline itself, or scaled down by [`refine`]'s last resort).
#[allow(clippy::too_many_arguments)]
fn refine_target(
    robot: &Arc<Robot>,
    path: &Arc<Path>,
    limits: &Limits,
    problem: &Problem,
    bound: &Bound,
    mut target: Target,
    options: &JerkOptions,
    stats: &mut RefineStats,
) -> Result<Trajectory> {
    let baseline = bound.baseline;
    let tuning = problem.tuning;
    stats.step_limit = stats.steps + tuning.step_budget * problem.horizon_steps;
    let mut last = None;
    for round in 0..tuning.max_rounds {
        stats.rounds = round + 1;
        let knots = integrate(problem, &mut target, options, bound, stats)?;
        let trajectory = Trajectory::from_segments(robot.clone(), path.clone(), knots)?;
        let found =
            verify::violations(&trajectory, limits, &options.jerk_max, options.servo_period);
        stats.dents = target.dents().to_vec();
        let Some(&first) = found.first() else {
            return Ok(trajectory);
        };
        last = Some(first);
        let mut last_s = f64::NEG_INFINITY;
        for v in &found {
            let width = dent_width(tuning, tuning.repair_width_time, v.sd, baseline);
            if v.s - last_s < width {
                continue;
            }
            last_s = v.s;
            let depth = tuning.repair_depth_gain * (v.ratio - 1.0) + tuning.depth_resolution;
            target.push(Dent {
                center: v.s,
                width,
                depth: depth.min(tuning.max_depth),
            });
        }
    }
    let v = last.expect("a round that found nothing has returned");
    Err(infeasible(
        baseline,
        v.s,
        Some(v.joint),
        Some(v.kind),
        format!(
            "after {} rounds of repair the trajectory still reaches {:.6} of the \
             limit at t = {:.6} s",
            tuning.max_rounds, v.ratio, v.t
        ),
    ))
}

/// The convex reference on [`Tuning::convex_guide_points`] points (at least
/// [`Tuning::convex_guide_points_per_piece`] times the path's pieces, at most the plan's
/// `grid_points`), solved loosely.
fn coarse_convex_profile(
    robot: &Robot,
    path: &Path,
    limits: &Limits,
    options: &JerkOptions,
    grid_points: usize,
) -> Result<convex::ConvexJerk> {
    let tuning = &options.tuning;
    let pieces = path.breaks().len() - 1;
    let points = tuning
        .convex_guide_points
        .max(tuning.convex_guide_points_per_piece * pieces)
        .min(grid_points);
    let coarse = PathConstraints::build(robot, path, limits, points)?;
    let solve_options = convex::ConvexJerkOptions {
        tolerance: tuning.convex_guide_tolerance,
        jerk_points: tuning.convex_guide_rows,
        gap: tuning.convex_guide_gap,
        first_gap: tuning.convex_guide_gap,
        certify: false,
        ..Default::default()
    };
    let (x0, x1) = (options.sdot_start.powi(2), options.sdot_end.powi(2));
    convex::solve_with(&coarse, path, &options.jerk_max, x0, x1, &solve_options)
}

/// The target of [`Guide::CoarseConvex`] on the grid of `baseline`: the coarse convex
/// solution's own motion ([`convex::ConvexJerk::at`]: x quadratic and sddot linear
/// between its grid points), capped by `baseline`, tracked with `braking`.
fn convex_guide(coarse: &convex::ConvexJerk, baseline: &Profile, braking: f64) -> Target {
    let guide = baseline
        .s
        .iter()
        .zip(&baseline.x)
        .map(|(&p, &xb)| coarse.at(p).0.min(xb))
        .collect();
    Target::with_guide(baseline, guide, braking)
}

/// A dent's first half-width (path units): the path travelled in `time` (s) at `sdot`,
/// and at least [`Tuning::dent_width_spacings`] grid spacings of `baseline`.
fn dent_width(tuning: &Tuning, time: f64, sdot: f64, baseline: &Profile) -> f64 {
    (time * sdot).max(tuning.dent_width_spacings * grid_spacing(baseline))
}

fn grid_spacing(baseline: &Profile) -> f64 {
    let s = &baseline.s;
    (s[s.len() - 1] - s[0]) / (s.len() - 1) as f64
}

fn infeasible(
    baseline: &Profile,
    s: f64,
    joint: Option<usize>,
    limit: Option<LimitKind>,
    detail: String,
) -> Error {
    let grid_point = baseline
        .s
        .partition_point(|&g| g < s)
        .min(baseline.s.len() - 1);
    Error::Infeasible {
        grid_point,
        s,
        joint,
        limit,
        detail,
    }
}

/// Backward sweep, forward sweep landing on it, assembled into knots.
fn integrate(
    problem: &Problem,
    target: &mut Target,
    options: &JerkOptions,
    bound: &Bound,
    stats: &mut RefineStats,
) -> Result<Vec<Knot>> {
    let path = problem.path;
    let (backward, _) = sweep_with_repair(
        problem,
        Direction::Backward,
        None,
        options.sdot_end,
        target,
        bound,
        stats,
    )?;
    let landing = Landing::from_backward(&backward, path.s_end());
    let (forward, outcome) = sweep_with_repair(
        problem,
        Direction::Forward,
        Some(&landing),
        options.sdot_start,
        target,
        bound,
        stats,
    )?;
    let Outcome::Landed { knot, h, jerks } = outcome else {
        unreachable!("sweep_with_repair only returns a forward sweep that landed")
    };
    let mut knots: Vec<Knot> = forward
        .iter()
        .map(|z| Knot {
            t: z.tau,
            s: path.s_start() + z.sigma,
            sd: z.v,
            sdd: z.a,
            sddd: z.j,
        })
        .collect();
    let last = knots.last_mut().expect("a sweep has samples");
    last.sddd = jerks[0];
    let z = forward.last().expect("a sweep has samples");
    let mid = Knot {
        t: last.t + h,
        s: last.s + h * (last.sd + h * (0.5 * last.sdd + h * jerks[0] / 6.0)),
        sd: last.sd + h * (last.sdd + 0.5 * h * jerks[0]),
        sdd: last.sdd + h * jerks[0],
        sddd: jerks[1],
    };
    debug_assert_eq!(z.tau, last.t);
    knots.push(mid);
    let offset = mid.t + h - landing.knots[knot].t;
    knots.extend(landing.knots[knot..].iter().map(|kn| Knot {
        t: kn.t + offset,
        ..*kn
    }));
    Ok(knots)
}

/// One sweep, with dents added to `target` wherever it fails, until it ends: a backward
/// sweep settled on the target or at the start, a forward sweep landed. It gives up as
/// soon as it is [`Bound::behind`] the best guide.
fn sweep_with_repair(
    problem: &Problem,
    direction: Direction,
    landing: Option<&Landing>,
    v_start: f64,
    target: &mut Target,
    bound: &Bound,
    stats: &mut RefineStats,
) -> Result<(Vec<Sample>, Outcome)> {
    let baseline = bound.baseline;
    let mut samples = vec![Sample {
        tau: 0.0,
        sigma: 0.0,
        v: v_start,
        a: 0.0,
        j: 0.0,
    }];
    loop {
        let sweep = Sweep {
            problem,
            direction,
            target,
            landing,
        };
        let before = samples.len();
        let result = sweep.run(&mut samples, f64::INFINITY);
        stats.steps += samples.len() - before;
        let s_last = sweep.s_of(samples.last().map_or(0.0, |z| z.sigma));
        if let Some(z) = samples.last()
            && bound.behind(direction, z, s_last)
        {
            stats.fell_behind = true;
            return Err(infeasible(
                baseline,
                s_last,
                None,
                None,
                format!(
                    "this guide falls behind one already planned ({:.6} s)",
                    bound.best()
                ),
            ));
        }
        if stats.steps > stats.step_limit {
            let s = s_last;
            return Err(infeasible(
                baseline,
                s,
                None,
                None,
                format!(
                    "jerk-limited integration gave up after {} steps of repair (the budget \
                     is {} sweeps over the path)",
                    stats.steps, problem.tuning.step_budget
                ),
            ));
        }
        let failure = match result {
            Ok(Outcome::Reached) if direction == Direction::Forward => Failure {
                s: problem.path.s_end(),
                cause: Cause::Ceiling,
            },
            Ok(outcome) => return Ok((samples, outcome)),
            Err(f) => f,
        };
        if target.dents().len() >= problem.tuning.max_dents {
            return Err(failure_error(baseline, &failure, "too many repairs"));
        }
        // On the guide's first rise from the start, the forward sweep takes over: it lands
        // on the backward profile before this point (the paper's S*). Elsewhere a failure
        // of the backward sweep is repaired like any other.
        let ends_here = direction == Direction::Backward && failure.s <= target.first_valley();
        if ends_here {
            // A backward sweep that stalled on its way to the start (it braked to rest
            // before s = 0 while tracking the vanishing target there) would leave the
            // forward sweep a landing profile at rest to run into: it ends at its
            // fastest sample instead, where the forward sweep lands from below.
            if failure.cause == Cause::Stall {
                let fastest = samples
                    .iter()
                    .enumerate()
                    .max_by(|a, b| a.1.v.total_cmp(&b.1.v))
                    .map_or(0, |(i, _)| i);
                samples.truncate(fastest + 1);
                if let Some(z) = samples.last_mut() {
                    z.j = 0.0;
                }
            }
            // A landing profile of one sample (the end state, where the sweep could not
            // take a step) is one the forward sweep can never land on: `Sweep::try_land`
            // bridges to a knot ahead of it. Without this it ran to the end of the path
            // and was dented there, for every guide and scale (8.5 s on a 3-point grid
            // with a moving end, found by the fuzzer); the backward failure is the cause.
            if samples.len() < 2 {
                return Err(failure_error(
                    baseline,
                    &failure,
                    "the integration back from the end state cannot take a step, so no \
                     forward integration can join it",
                ));
            }
            return Ok((samples, Outcome::Reached));
        }
        let widenings = problem.tuning.max_widenings;
        dent(
            problem,
            direction,
            landing,
            target,
            &mut samples,
            &failure,
            baseline,
            stats,
            widenings,
        )?;
    }
}

/// Adds the shallowest dent under which the sweep passes the stretch around `failure`,
/// leaving in `samples` the sweep integrated to the end of that stretch. The dent is
/// [`Tuning::dent_width_time`] of travel at the failure's sdot wide, and at least
/// [`Tuning::dent_width_spacings`] grid spacings; its width doubles up to `widenings - 1`
/// times when no depth works, and not beyond twice the path's length.
#[allow(clippy::too_many_arguments)]
fn dent(
    problem: &Problem,
    direction: Direction,
    landing: Option<&Landing>,
    target: &mut Target,
    samples: &mut Vec<Sample>,
    failure: &Failure,
    baseline: &Profile,
    stats: &mut RefineStats,
    widenings: usize,
) -> Result<()> {
    let v_f = samples.last().map_or(0.0, |z| z.v);
    let tuning = problem.tuning;
    let mut width = dent_width(tuning, tuning.dent_width_time, v_f, baseline);
    for _ in 0..widenings {
        let sigma_f = Sweep {
            problem,
            direction,
            target,
            landing,
        }
        .sigma_of(failure.s);
        let keep = samples
            .partition_point(|z| z.sigma < sigma_f - width)
            .max(1);
        let mut attempt = |target: &mut Target, depth: f64| -> Option<Vec<Sample>> {
            if stats.steps > stats.step_limit {
                return None;
            }
            target.push(Dent {
                center: failure.s,
                width,
                depth,
            });
            // The trial continues from the last kept sample (which gets its step's jerk).
            let mut trial = vec![samples[keep - 1]];
            let sweep = Sweep {
                problem,
                direction,
                target,
                landing,
            };
            // A forward trial that runs to the end of the path without landing has not
            // passed: that is the failure `sweep_with_repair` repairs there.
            let ok = match sweep.run(&mut trial, sigma_f + tuning.pass_margin * width) {
                Ok(Outcome::Reached) => {
                    direction == Direction::Backward
                        || trial.last().is_some_and(|z| z.sigma < sweep.length())
                }
                Ok(_) => true,
                Err(_) => false,
            };
            stats.steps += trial.len() - 1;
            target.pop();
            ok.then_some(trial)
        };
        let Some((depth, best)) =
            shallowest_depth(tuning.max_depth, tuning.depth_resolution, |d| {
                attempt(target, d)
            })
        else {
            // A dent twice as wide as the path lowers all of it nearly uniformly: wider
            // ones are the global scales' business ([`Tuning::global_scales`]).
            if width >= 2.0 * (problem.path.s_end() - problem.path.s_start()) {
                break;
            }
            width *= 2.0;
            continue;
        };
        target.push(Dent {
            center: failure.s,
            width,
            depth,
        });
        samples.truncate(keep - 1);
        samples.extend(best);
        // The stretch's last step carries no jerk yet: the sweep continues from it.
        if let Some(z) = samples.last_mut() {
            z.j = 0.0;
        }
        return Ok(());
    }
    Err(failure_error(
        baseline,
        failure,
        "no slow-down around this point keeps the jerk-limited profile within the limits",
    ))
}

/// The shallowest depth in (0, `max_depth`] at which `passes` returns a trial, to
/// `resolution`, with that trial; `None` when even `max_depth` does not pass (tried
/// first: it says whether any depth can at this width). Then the depths are tried from
/// the shallow end, `resolution` doubling up to `max_depth`, and bisected between the last
/// that failed and the first that passed until they are within 1.5 `resolution`: where
/// passing is monotone in the depth and `max_depth` is `resolution` times a power of 2,
/// this is the depth a bisection of [0, max_depth] finds, in 2 trials when the dent is
/// the shallowest (most are) where the bisection takes 1 + log2(max_depth / resolution).
fn shallowest_depth<T>(
    max_depth: f64,
    resolution: f64,
    mut passes: impl FnMut(f64) -> Option<T>,
) -> Option<(f64, T)> {
    let mut best = passes(max_depth)?;
    // At least 1e-12 of the deepest: one that is not positive cannot hang the search.
    let resolution = resolution.max(1e-12 * max_depth);
    let (mut lo, mut hi) = (0.0, max_depth);
    let mut depth = resolution;
    while depth < max_depth {
        if let Some(trial) = passes(depth) {
            (hi, best) = (depth, trial);
            break;
        }
        lo = depth;
        depth *= 2.0;
    }
    while hi - lo > 1.5 * resolution {
        let mid = 0.5 * (lo + hi);
        match passes(mid) {
            Some(trial) => (hi, best) = (mid, trial),
            None => lo = mid,
        }
    }
    Some((hi, best))
}

fn failure_error(baseline: &Profile, failure: &Failure, why: &str) -> Error {
    let (joint, limit, what) = match failure.cause {
        Cause::Limit(v) => (Some(v.joint), Some(v.kind), "a joint limit"),
        Cause::Ceiling => (None, None, "the torque-limited velocity profile"),
        Cause::Stall => (None, None, "a stop of the path velocity"),
    };
    infeasible(
        baseline,
        failure.s,
        joint,
        limit,
        format!("jerk-limited integration meets {what}: {why}"),
    )
}

#[cfg(test)]
mod tests {
    use super::shallowest_depth;

    /// The bisection of [0, max_depth] in `halvings` steps, on the same predicate.
    fn bisected(max_depth: f64, halvings: usize, threshold: f64) -> Option<f64> {
        if max_depth < threshold {
            return None;
        }
        let (mut lo, mut hi) = (0.0, max_depth);
        for _ in 0..halvings {
            let mid = 0.5 * (lo + hi);
            if mid >= threshold { hi = mid } else { lo = mid }
        }
        Some(hi)
    }

    /// The depth found and the trials taken for a dent that passes from `threshold` on.
    fn search(max_depth: f64, resolution: f64, threshold: f64) -> (Option<f64>, usize) {
        let mut trials = 0;
        let found = shallowest_depth(max_depth, resolution, |d| {
            trials += 1;
            (d >= threshold).then_some(d)
        });
        if let Some((depth, trial)) = found {
            assert_eq!(depth, trial, "the trial returned is the one at the depth");
        }
        (found.map(|(d, _)| d), trials)
    }

    #[test]
    fn the_depth_search_finds_what_bisection_finds_in_fewer_trials_for_shallow_dents() {
        let resolution = 0.6 / 32.0;
        for k in 0..=700 {
            let threshold = 1e-4 + f64::from(k) * 1e-3;
            // On a grid of `resolution` times a power of 2: the bisection's depth.
            let (found, trials) = search(0.6, resolution, threshold);
            assert_eq!(found, bisected(0.6, 5, threshold), "threshold {threshold}");
            match found {
                None => assert_eq!(trials, 1, "only the deepest is tried when it fails"),
                Some(_) if threshold <= resolution => assert_eq!(trials, 2),
                // One trial at the deepest, at most 5 doublings and 4 bisections.
                Some(_) => assert!(trials <= 10, "{trials} trials"),
            }
            // A resolution that is not positive neither hangs nor misses the threshold.
            for bad in [0.0, -1.0, f64::NAN] {
                let (found, _) = search(0.6, bad, threshold);
                assert!(found.is_none_or(|d| d >= threshold && d - threshold < 1e-11));
            }
            // Deeper than the grid reaches: within the resolution above the threshold.
            let (found, trials) = search(0.8, resolution, threshold);
            match found {
                None => assert!(threshold > 0.8 && trials == 1),
                Some(depth) => {
                    assert!(depth >= threshold && depth - threshold < 1.5 * resolution);
                    assert!(trials <= 12, "{trials} trials");
                    if threshold <= 0.6 {
                        assert_eq!(found, bisected(0.6, 5, threshold));
                    }
                }
            }
        }
    }
}
