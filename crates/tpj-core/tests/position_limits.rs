//! The path is checked against the joints' position limits before planning: at the
//! segment ends and wherever q_j(s) extremizes between them, naming joint, s and amount.

use std::path::Path as FsPath;
use std::sync::Arc;

use tpj_core::{Error, Path, PlanOptions, Robot};

fn ur5e() -> Arc<Robot> {
    let root = FsPath::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../.."));
    Arc::new(Robot::from_urdf_file(&root.join("robots/ur5e.urdf"), None, None).unwrap())
}

/// One cubic segment on [0, 1] per joint: joint 0 is q0(s) = peak - 4 (peak - base) (s - 1/2)^2
/// (its ends at `base`, its top at s = 1/2), the others hold still at 0.3.
fn arch(base: f64, peak: f64) -> Path {
    let a = peak - base;
    // Highest power first: (cubic, quadratic, linear, constant) per joint.
    let mut coeffs = vec![0.0; 4 * 6];
    let c = |m: usize, j: usize| m * 6 + j;
    coeffs[c(1, 0)] = -4.0 * a;
    coeffs[c(2, 0)] = 4.0 * a;
    coeffs[c(3, 0)] = base;
    for j in 1..6 {
        coeffs[c(3, j)] = 0.3;
    }
    Path::from_ppoly(&[0.0, 1.0], &coeffs, 3, 6).unwrap()
}

#[test]
fn an_overshoot_between_the_ends_is_named_with_its_joint_s_and_amount() {
    let robot = ur5e();
    let upper = robot.limits()[0].upper;
    let path = Arc::new(arch(6.0, upper + 3e-4));
    let e = path.joint_extremes()[0];
    assert!(
        (e.max.1 - 0.5).abs() < 1e-9 && (e.max.0 - (upper + 3e-4)).abs() < 1e-12,
        "{e:?}"
    );
    match tpj_core::plan(&robot, &path, &PlanOptions::default()) {
        Err(Error::PositionLimit {
            joint,
            s,
            position,
            limit,
        }) => {
            assert_eq!((joint, limit), (0, upper));
            assert!((s - 0.5).abs() < 1e-9 && (position - limit - 3e-4).abs() < 1e-12);
        }
        other => panic!("expected a position-limit error, got {other:?}"),
    }
    let message = tpj_core::plan(&robot, &path, &PlanOptions::default())
        .unwrap_err()
        .to_string();
    assert!(
        message.contains("joint 0")
            && message.contains("s = 0.500000")
            && message.contains("by 3.000e-4"),
        "{message}"
    );
    // The old behaviour, asked for explicitly; or a wider range given by the caller.
    let unchecked = PlanOptions {
        check_position_limits: false,
        ..PlanOptions::default()
    };
    assert!(tpj_core::plan(&robot, &path, &unchecked).is_ok());
    let wider = PlanOptions {
        q_max: Some(vec![7.0; 6]),
        ..PlanOptions::default()
    };
    assert!(tpj_core::plan(&robot, &path, &wider).is_ok());
    // A caller's narrower range is checked too, on the lower side as well.
    let dip = Arc::new(arch(0.5, -0.2));
    let narrow = PlanOptions {
        q_min: Some(vec![-0.1; 6]),
        ..PlanOptions::default()
    };
    match tpj_core::plan(&robot, &dip, &narrow) {
        Err(Error::PositionLimit {
            joint: 0, limit, ..
        }) => assert_eq!(limit, -0.1),
        other => panic!("expected the lower limit, got {other:?}"),
    }
    assert!(tpj_core::plan(&robot, &dip, &PlanOptions::default()).is_ok());
}

#[test]
fn a_path_within_its_range_plans_and_bad_ranges_are_named() {
    let robot = ur5e();
    let path = Arc::new(arch(1.0, 2.0));
    assert!(tpj_core::plan(&robot, &path, &PlanOptions::default()).is_ok());
    for (options, needle) in [
        (
            PlanOptions {
                q_min: Some(vec![0.0; 5]),
                ..PlanOptions::default()
            },
            "q_min",
        ),
        (
            PlanOptions {
                q_max: Some(vec![f64::NAN; 6]),
                ..PlanOptions::default()
            },
            "q_max[0]",
        ),
        (
            PlanOptions {
                q_min: Some(vec![3.0; 6]),
                q_max: Some(vec![3.0; 6]),
                ..PlanOptions::default()
            },
            "q_min[0]",
        ),
    ] {
        let e = tpj_core::plan(&robot, &path, &options)
            .unwrap_err()
            .to_string();
        assert!(e.contains(needle), "{needle}: {e}");
    }
}

/// Every shipped path is within its robot's URDF range (the check refuses none of them).
#[test]
fn the_shipped_paths_are_within_their_ranges() {
    let root = FsPath::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../.."));
    for entry in std::fs::read_dir(root.join("robots/paths")).unwrap() {
        let file = entry.unwrap().path();
        if file.extension().is_none_or(|e| e != "csv") {
            continue;
        }
        let name = file.file_stem().unwrap().to_str().unwrap().to_string();
        let robot_name = name.split('_').next().unwrap();
        let robot =
            Robot::from_urdf_file(&root.join(format!("robots/{robot_name}.urdf")), None, None)
                .unwrap();
        let w = tpj_core::io::read_waypoints_csv(&file).unwrap();
        let path = Path::from_waypoints(&w.values, w.n, w.dof).unwrap();
        let (lower, upper) = PlanOptions::default().position_range(&robot).unwrap();
        tpj_core::position_limits::check(&path, &lower, &upper)
            .unwrap_or_else(|e| panic!("{name}: {e}"));
    }
}
