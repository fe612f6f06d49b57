//! The corpus is what its documentation says: 9 robots (3 shipped, 6 from
//! example-robot-data), 9 path kinds, 4 paths each, every path within its robot's
//! position limits, the same on every run, and two halves that each hold every robot,
//! kind and grid size.

use std::collections::HashSet;

use tpj_corpus::{Corpus, Half, PathKind, Source};

#[test]
fn the_corpus_is_complete_deterministic_and_split_evenly() {
    let corpus = Corpus::generate().unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(corpus.robots.len(), 9);
    let foreign = corpus
        .robots
        .iter()
        .filter(|(r, _)| r.source == Source::ExampleRobotData)
        .count();
    assert!(foreign >= 3, "{foreign} robots from other tools");
    assert_eq!(
        corpus.cases.len(),
        9 * PathKind::ALL.len() * 4,
        "no case dropped"
    );
    let ids: HashSet<&str> = corpus.cases.iter().map(|c| c.id.as_str()).collect();
    assert_eq!(ids.len(), corpus.cases.len(), "ids are unique");

    for half in [Half::Tuning, Half::HeldOut] {
        let of = |f: &dyn Fn(&tpj_corpus::Case) -> String| -> HashSet<String> {
            corpus
                .cases
                .iter()
                .filter(|c| c.half == half)
                .map(f)
                .collect()
        };
        assert_eq!(
            of(&|c| c.robot.to_string()).len(),
            9,
            "{half:?}: every robot"
        );
        assert_eq!(
            of(&|c| c.kind.name().to_owned()).len(),
            PathKind::ALL.len(),
            "{half:?}: every kind"
        );
        assert_eq!(
            of(&|c| c.grid_points.to_string()).len(),
            3,
            "{half:?}: every grid size"
        );
    }

    // Every path builds, stays within the position limits, and has what its kind says.
    for case in &corpus.cases {
        let robot = corpus.robot(case);
        let path = case
            .path
            .build(robot.dof())
            .unwrap_or_else(|e| panic!("{}: {e}", case.id));
        let (lower, upper): (Vec<f64>, Vec<f64>) =
            robot.limits().iter().map(|l| (l.lower, l.upper)).unzip();
        tpj_core::position_limits::check(&path, &lower, &upper)
            .unwrap_or_else(|e| panic!("{}: {e}", case.id));
        let n = case.path.waypoints();
        let expected = match case.kind {
            PathKind::DensePolyline => (100..=310).contains(&n),
            PathKind::Long => n == 30,
            PathKind::TwoWaypoint | PathKind::Short => n == 2,
            PathKind::PickPlace => n == 6,
            _ => (3..=7).contains(&n),
        };
        assert!(expected, "{}: {n} waypoints", case.id);
        if case.kind == PathKind::CubicClamped {
            let mut dq = vec![0.0; robot.dof()];
            for s in [path.s_start(), path.s_end()] {
                path.eval(s, None, Some(&mut dq), None, None);
                assert!(
                    dq.iter().all(|v| v.abs() < 1e-12),
                    "{}: q'({s}) = {dq:?}",
                    case.id
                );
            }
        }
    }

    let again = Corpus::generate().unwrap();
    for (a, b) in corpus.cases.iter().zip(&again.cases) {
        assert!(
            a.id == b.id && a.path == b.path && a.grid_points == b.grid_points,
            "{} is drawn again the same",
            a.id
        );
    }
}

/// Every dense polyline turns at 4-6 corners: the sparse path of its corners has that many
/// waypoints, each one of the polyline's own, and both share their ends.
#[test]
fn every_dense_polyline_has_its_corners() {
    let corpus = Corpus::generate().unwrap_or_else(|e| panic!("{e}"));
    let mut checked = 0;
    for case in corpus
        .cases
        .iter()
        .filter(|c| c.kind == PathKind::DensePolyline)
    {
        let dof = corpus.robot(case).dof();
        let tpj_corpus::PathSpec::Waypoints { values, n } = &case.path else {
            panic!("{}: a dense polyline is waypoints", case.id);
        };
        let Some(tpj_corpus::PathSpec::Waypoints { values: c, n: m }) = case.path.corners(dof)
        else {
            panic!("{}: no corners", case.id);
        };
        assert!(
            (4..=6).contains(&m),
            "{}: {m} corners of {n} waypoints",
            case.id
        );
        assert_eq!(&c[..dof], &values[..dof], "{}", case.id);
        assert_eq!(&c[(m - 1) * dof..], &values[(n - 1) * dof..], "{}", case.id);
        for corner in c.chunks(dof) {
            assert!(values.chunks(dof).any(|w| w == corner), "{}", case.id);
        }
        checked += 1;
    }
    assert_eq!(checked, 36);
}
