//! Cubic splines with clamped ends (q' = 0 at both ends: every joint at rest whatever
//! sdot is) on the shipped robots: the jerk-limited plan exists, keeps every limit at
//! every 1 kHz sample and needs no uniform slow-down. Near such an end the joint velocity
//! limits allow an sdot^2 that grows like 1 / (s - s_end)^2; the bounded-jerk integration
//! once extrapolated that cap along its tangent, which crossed zero within one step and
//! stalled the integration at the end (panda/cubic-clamped/2, ur5e/cubic-clamped/2 and
//! two more of these cases failed).

use std::sync::Arc;

use tpj_core::Method;
use tpj_core::plan::plan_details;
use tpj_corpus::{Corpus, PathKind, Source};

#[test]
fn clamped_spline_ends_plan_within_every_limit() {
    let corpus = Corpus::generate().unwrap_or_else(|e| panic!("{e}"));
    let cases: Vec<_> = corpus
        .cases
        .iter()
        .filter(|c| {
            c.kind == PathKind::CubicClamped && corpus.robots[c.robot].0.source == Source::Shipped
        })
        .collect();
    assert_eq!(cases.len(), 12, "3 shipped robots x 4 paths");
    for case in cases {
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
        // The jerk limit costs time, but not a multiple: these are 2-15 s moves.
        let ratio = jerk.trajectory.duration() / torque.trajectory.duration();
        assert!(
            (1.0..1.3).contains(&ratio),
            "{}: T / torque-only T = {ratio}",
            case.id
        );
    }
}
