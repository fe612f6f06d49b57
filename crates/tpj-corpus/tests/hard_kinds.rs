//! The path kinds the jerk-limited planner once failed on, planned on every robot or the
//! shipped ones: the plan exists, keeps every limit at every 1 kHz sample and needs no
//! uniform slow-down.
//!
//! - Cubic splines with clamped ends (q' = 0 at both ends: every joint at rest whatever
//!   sdot is). Near such an end the joint velocity limits allow an sdot^2 that grows like
//!   1 / (s - s_end)^2; the bounded-jerk integration once extrapolated that cap along its
//!   tangent, which crossed zero within one step and stalled the integration at the end.
//! - Short moves (< 0.3 s), where the jerk limit, not the torque, sets the duration (6 to
//!   20 times the torque-limited one): the sweeps' budgets were multiples of the
//!   torque-limited duration and cut them off.
//! - Joints that reverse with Coulomb friction (robots of example-robot-data): at such a
//!   zero-inertia point the greedy torque-limited profile dropped to rest, and the jerk
//!   method refused a baseline at rest mid-path; it tracks the envelope of every
//!   torque-feasible profile now, which does not.
//! - Dense polylines (100-300 waypoints): the analytic jerk, checked at every sample, can
//!   peak between two of them, and the servo-rate jerk a drive sees (the mean over the
//!   period) exceeded the limit by up to 0.05% on four of them until the verification
//!   checked it too. Their servo samples fall inside the integration steps (which are cut
//!   at every waypoint), where the joint jerk curves away from its value at the step ends:
//!   the verification found it up to 0.09% over the limit there, no dent repaired it, and
//!   two of them took the uniform slow-down until the integration checked the jerk in the
//!   middle of its steps as well.

use std::sync::Arc;

use tpj_core::Method;
use tpj_core::plan::plan_details;
use tpj_corpus::{Case, Corpus, PathKind, Source};

/// Plans every case that `keep` selects and checks it (no uniform slow-down, T within
/// `max_ratio` of the torque-only plan); returns how many.
fn plan_all(keep: impl Fn(&Corpus, &Case) -> bool, max_ratio: f64) -> usize {
    let corpus = Corpus::generate().unwrap_or_else(|e| panic!("{e}"));
    let cases: Vec<&Case> = corpus.cases.iter().filter(|c| keep(&corpus, c)).collect();
    for case in &cases {
        let robot = corpus.robot(case);
        let path = Arc::new(case.path.build(robot.dof()).expect("corpus paths build"));
        let plan = |method| plan_details(robot, &path, &case.options(method, robot.dof()));
        let jerk = plan(Method::Jerk).unwrap_or_else(|e| panic!("{}: {e}", case.id));
        let torque = plan(Method::Torque).unwrap_or_else(|e| panic!("{}: {e}", case.id));
        let worst = case
            .worst_fraction(&jerk.trajectory, true, 1e-3)
            .unwrap_or_else(|e| panic!("{}: {e}", case.id));
        assert!(worst <= 1.0 + 1e-6, "{}: {worst} of a limit", case.id);
        let refinement = jerk.refinement.expect("a jerk plan reports its refinement");
        assert_eq!(refinement.scale, 1.0, "{}: slowed down uniformly", case.id);
        let ratio = jerk.trajectory.duration() / torque.trajectory.duration();
        assert!(
            (1.0..max_ratio).contains(&ratio),
            "{}: T / torque-only T = {ratio}",
            case.id
        );
    }
    cases.len()
}

#[test]
fn clamped_spline_ends_plan_within_every_limit() {
    let clamped = |corpus: &Corpus, c: &Case| {
        c.kind == PathKind::CubicClamped && corpus.robots[c.robot].0.source == Source::Shipped
    };
    // The jerk limit costs time, but not a multiple: these are 2-15 s moves.
    let n = plan_all(clamped, 1.3);
    assert_eq!(n, 12, "3 shipped robots x 4 paths");
}

#[test]
fn short_moves_plan_within_every_limit() {
    // On every robot: 0.005-0.03 s torque-limited moves that the jerk limit makes 6-20
    // times longer.
    let n = plan_all(|_, c| c.kind == PathKind::Short, 30.0);
    assert_eq!(n, 36, "9 robots x 4 paths");
}

#[test]
fn dense_polylines_keep_the_servo_rate_jerk() {
    let dense = |corpus: &Corpus, c: &Case| {
        c.kind == PathKind::DensePolyline && corpus.robots[c.robot].0.source == Source::Shipped
    };
    // 1.4-1.8 times the torque-limited duration: the corners of a polyline.
    let n = plan_all(dense, 2.0);
    assert_eq!(n, 12, "3 shipped robots x 4 paths");
}

/// The first tuning-half case on the UR5e (N = 500) of a clamped cubic spline, a dense
/// polyline and a pick and place: each within 3% of the converged convex reference
/// (`--method jerk-convex`, tracked and verified the same way), without the slow-down.
/// Measured 2026-12-24: 1.0026, 0.9954 and 0.9942 of it (the dense polyline 1.0288 before
/// the coarse convex guide was tracked without a lookahead).
#[test]
fn hard_kinds_plan_near_the_convex_reference() {
    let corpus = Corpus::generate().unwrap_or_else(|e| panic!("{e}"));
    for id in [
        "ur5e/cubic-clamped/0",
        "ur5e/dense-polyline/0",
        "ur5e/pick-place/0",
    ] {
        let case = corpus
            .cases
            .iter()
            .find(|c| c.id == id)
            .expect("in the corpus");
        assert_eq!(case.grid_points, 500, "{id}");
        let robot = corpus.robot(case);
        let path = Arc::new(case.path.build(robot.dof()).expect("corpus paths build"));
        let plan = |method| {
            plan_details(robot, &path, &case.options(method, robot.dof()))
                .unwrap_or_else(|e| panic!("{id}: {e}"))
        };
        let jerk = plan(Method::Jerk);
        let reference = plan(Method::JerkConvex);
        let refinement = jerk.refinement.expect("a jerk plan reports its refinement");
        assert_eq!(refinement.scale, 1.0, "{id}: slowed down uniformly");
        let ratio = jerk.trajectory.duration() / reference.trajectory.duration();
        assert!(ratio <= 1.03, "{id}: T / reference T = {ratio}");
    }
}

/// Two short moves (tuning half; dominated by the jerk limit, 10.9 and 24.7 times their
/// torque-only plans) plan on their first guide, the baseline capped by the rest-to-rest
/// motion under the uniform path jerk, without the coarse convex guide, and within 1% of
/// the converged convex reference (0.9959 and 0.9907 of it, measured 2026-12-24):
/// - erd-ur3/short/0 (N = 500): the baseline alone failed as a guide (the forward
///   integration never landed on the one back from the end);
/// - industrial6/short/2 (N = 2000): the integration back from the end stalled just short
///   of the start, on the capped guide's rise there, and was dented like a failure
///   elsewhere (no dent passed) while the first rise was taken from the baseline, whose
///   own first valley lies before that point; the coarse convex guide's plan was 3.5%
///   longer than the reference.
#[test]
fn a_move_dominated_by_the_jerk_limit_plans_on_its_first_guide() {
    use tpj_core::jerk::{Guide, GuideOutcome};
    let corpus = Corpus::generate().unwrap_or_else(|e| panic!("{e}"));
    for id in ["erd-ur3/short/0", "industrial6/short/2"] {
        let case = corpus
            .cases
            .iter()
            .find(|c| c.id == id)
            .expect("in the corpus");
        let robot = corpus.robot(case);
        let path = Arc::new(case.path.build(robot.dof()).expect("corpus paths build"));
        let plan = |method| {
            plan_details(robot, &path, &case.options(method, robot.dof()))
                .unwrap_or_else(|e| panic!("{id}: {e}"))
        };
        let (jerk, torque, reference) = (
            plan(Method::Jerk),
            plan(Method::Torque),
            plan(Method::JerkConvex),
        );
        assert!(jerk.trajectory.duration() > 5.0 * torque.trajectory.duration());
        let refinement = jerk.refinement.expect("a jerk plan reports its refinement");
        assert_eq!(refinement.guide, Guide::Baseline, "{id}: {refinement:?}");
        assert!(
            matches!(
                refinement.guide_runs[0].outcome,
                GuideOutcome::Planned { .. }
            ),
            "{id}: {refinement:?}"
        );
        assert_eq!(refinement.convex_iterations, 0, "{id}: {refinement:?}");
        let ratio = jerk.trajectory.duration() / reference.trajectory.duration();
        assert!(ratio <= 1.01, "{id}: T / reference T = {ratio}");
    }
}

#[test]
fn zero_inertia_friction_reversals_plan() {
    let ids = [
        "erd-panda/dense-polyline/3",
        "erd-z1/cubic-clamped/0",
        "erd-z1/long/1",
    ];
    let n = plan_all(|_, c| ids.contains(&c.id.as_str()), 2.0);
    assert_eq!(n, 3);
}

/// The torque method on every cubic spline of the corpus (clamped, natural and not-a-knot
/// ends, on every robot) at every 1 kHz sample: within every torque and velocity limit up
/// to the third-order remainder of its forms between grid points, held to
/// 1e-2 (100 / N)^3 of the limit (measured here at most 1.4e-3 at N = 100, 3.6e-5 at
/// N = 500 and nothing at N = 2000). A cubic spline's third derivative jumps at its
/// knots, where the torque rows' coefficients have a kink: with the knots off the grid
/// the overshoot was second order (3e-3 at N = 500, up to 1.2% of the limit), and the
/// grid now runs through them.
#[test]
fn torque_plans_of_cubic_splines_keep_their_limits_between_grid_points() {
    let corpus = Corpus::generate().unwrap_or_else(|e| panic!("{e}"));
    let cubic: Vec<&Case> = corpus
        .cases
        .iter()
        .filter(|c| c.kind.cubic_ends().is_some())
        .collect();
    let mut worst = (0.0, "");
    for case in &cubic {
        let robot = corpus.robot(case);
        let path = Arc::new(case.path.build(robot.dof()).expect("corpus paths build"));
        let options = case.options(Method::Torque, robot.dof());
        let plan =
            plan_details(robot, &path, &options).unwrap_or_else(|e| panic!("{}: {e}", case.id));
        let excess = case
            .worst_fraction(&plan.trajectory, false, 1e-3)
            .unwrap_or_else(|e| panic!("{}: {e}", case.id))
            - 1.0;
        let remainder = 1e-2 * (100.0 / case.grid_points as f64).powi(3);
        assert!(
            excess <= remainder,
            "{} (N = {}): {excess:e} over a limit, beyond the remainder {remainder:e}",
            case.id,
            case.grid_points
        );
        if excess > worst.0 {
            worst = (excess, case.id.as_str());
        }
    }
    println!(
        "{} cubic splines, largest excess {:e} ({})",
        cubic.len(),
        worst.0,
        worst.1
    );
    assert_eq!(cubic.len(), 108, "9 robots x 3 end conditions x 4 paths");
}
