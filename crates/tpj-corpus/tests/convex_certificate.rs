//! The convex reference's certificate (`ConvexJerkOptions::certify`) on the corpus case
//! where a lower bound from the dual residual's first-order effect alone was wrong: on
//! industrial6/cubic-clamped/3 at N = 2000 it certified the second subproblem at
//! 1.1788 s, whose optimum is 1.1413 s, and the sequence stopped 5% above its limit
//! (1.1201 s). The bound over the variables' ranges does not stop it there.

use tpj_core::Method;
use tpj_core::constraints::PathConstraints;
use tpj_core::jerk::convex::{self, ConvexJerkOptions};
use tpj_corpus::Corpus;

#[test]
fn the_certificate_does_not_stop_a_clamped_spline_early() {
    let corpus = Corpus::generate().unwrap_or_else(|e| panic!("{e}"));
    let case = corpus
        .cases
        .iter()
        .find(|c| c.id == "industrial6/cubic-clamped/3" && c.grid_points == 2000)
        .expect("the corpus has the case");
    let robot = corpus.robot(case);
    let dof = robot.dof();
    let path = case.path.build(dof).expect("corpus paths build");
    let options = case.options(Method::JerkConvex, dof);
    let limits = options.limits(robot).unwrap();
    let jerk = options.jerk_max.clone().unwrap();
    let pc = PathConstraints::build(robot, &path, &limits, case.grid_points).unwrap();
    let certified = convex::solve(&pc, &path, &jerk, 0.0, 0.0).unwrap();
    let solved = ConvexJerkOptions {
        certify: false,
        ..Default::default()
    };
    let solved = convex::solve_with(&pc, &path, &jerk, 0.0, 0.0, &solved).unwrap();
    println!(
        "certified {:.6} s {:?}, solved to the end {:.6} s {:?}",
        certified.duration(),
        certified.durations,
        solved.duration(),
        solved.durations
    );
    assert!(certified.converged && solved.converged);
    let rel = certified.duration() / solved.duration() - 1.0;
    assert!(rel.abs() <= 1e-4, "{rel:e}");
}
