//! The flexible-joint simulation: rigid limit, natural frequency of a spring-mass joint,
//! energy conservation, the mass matrix behind the forward dynamics, argument errors, and
//! convergence of the residual vibration in the integration step.

use std::sync::Arc;

use nalgebra::{DMatrix, DVector};
use tpj_core::trajectory::Knot;
use tpj_core::{Method, Path, PlanOptions, Robot, Trajectory};
use tpj_vibration::{FlexibleJointModel, FlexibleState, JointDrive, SimOptions, simulate};

/// One link turning about the vertical z axis (gravity along the axis does no work):
/// 2 kg at 0.3 m with 0.01 kg·m^2 about its centre, J = 0.01 + 2 * 0.3^2 = 0.19 kg·m^2.
const ONE_LINK: &str = r#"<robot name="one">
  <link name="base"/>
  <joint name="j" type="revolute">
    <parent link="base"/><child link="arm"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="50" velocity="3"/>
  </joint>
  <link name="arm">
    <inertial>
      <origin xyz="0.3 0 0"/><mass value="2"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/>
    </inertial>
  </link>
</robot>"#;

/// Link inertia of [`ONE_LINK`] about its axis, kg·m^2.
const ONE_LINK_INERTIA: f64 = 0.19;

/// A two-link arm swinging in the vertical x-z plane (axes along y), gravity -z.
const TWO_LINK: &str = r#"<robot name="two">
  <link name="base"/>
  <joint name="shoulder" type="revolute">
    <parent link="base"/><child link="upper"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3" upper="3" effort="60" velocity="3"/>
  </joint>
  <link name="upper">
    <inertial>
      <origin xyz="0.2 0 0"/><mass value="3"/>
      <inertia ixx="0.004" ixy="0" ixz="0" iyy="0.04" iyz="0" izz="0.04"/>
    </inertial>
  </link>
  <joint name="elbow" type="revolute">
    <parent link="upper"/><child link="fore"/>
    <origin xyz="0.4 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-3" upper="3" effort="30" velocity="3"/>
  </joint>
  <link name="fore">
    <inertial>
      <origin xyz="0.15 0 0"/><mass value="2"/>
      <inertia ixx="0.002" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.02"/>
    </inertial>
  </link>
  <joint name="tool" type="fixed">
    <parent link="fore"/><child link="tip"/><origin xyz="0.3 0 0"/>
  </joint>
  <link name="tip"/>
</robot>"#;

fn from_xml(xml: &str) -> Arc<Robot> {
    Arc::new(Robot::from_urdf_str(xml, None, None).unwrap())
}

fn drive(motor_inertia: f64, stiffness: f64, damping: f64) -> JointDrive {
    JointDrive {
        motor_inertia,
        stiffness,
        damping,
    }
}

fn mass_matrix(robot: &Robot, q: &[f64]) -> DMatrix<f64> {
    let n = robot.dof();
    let mut m = vec![0.0; n * n];
    robot.mass_matrix(q, &mut m);
    DMatrix::from_row_slice(n, n, &m)
}

/// Times (s) at which `x` crosses zero upwards, linearly interpolated between samples.
fn upward_zero_crossings(h: f64, x: &[f64]) -> Vec<f64> {
    x.windows(2)
        .enumerate()
        .filter(|(_, w)| w[0] < 0.0 && w[1] >= 0.0)
        .map(|(k, w)| h * (k as f64 + w[0] / (w[0] - w[1])))
        .collect()
}

/// The angular frequency (rad/s) of the free response of the one-link joint from a link
/// displaced by 0.01 rad, measured from the mean period between upward zero crossings of
/// the spring stretch over 2 s.
fn ringing_frequency(model: &FlexibleJointModel) -> f64 {
    let h = 1e-5;
    let mut state = FlexibleState::new(&[0.01], &[0.0], &[0.0], &[0.0]);
    let mut stretch = Vec::new();
    for _ in 0..200_000 {
        stretch.push(state.theta()[0] - state.q()[0]);
        model.step(&mut state, &[0.0], h).unwrap();
    }
    let crossings = upward_zero_crossings(h, &stretch);
    assert!(crossings.len() > 20, "too few periods: {}", crossings.len());
    let period = (crossings[crossings.len() - 1] - crossings[0]) / (crossings.len() - 1) as f64;
    2.0 * std::f64::consts::PI / period
}

/// Within 1e-4 (the issue asks for 1%): the step of 1e-5 s is under 1/5000 of a period.
#[test]
fn a_spring_mass_joint_rings_at_its_natural_frequency() {
    let (k, b, j) = (1.0e3, 0.1, ONE_LINK_INERTIA);
    // Two-mass: motor and link swing against each other.
    let model = FlexibleJointModel::new(from_xml(ONE_LINK), vec![drive(b, k, 0.0)]).unwrap();
    let expected = (k * (1.0 / b + 1.0 / j)).sqrt();
    let measured = ringing_frequency(&model);
    assert!(
        (measured / expected - 1.0).abs() < 1e-4,
        "two-mass: measured {measured} rad/s, expected {expected} rad/s"
    );
    // Motor held by a very large inertia: the link alone on the spring.
    let held = FlexibleJointModel::new(from_xml(ONE_LINK), vec![drive(1e9, k, 0.0)]).unwrap();
    let expected = (k / j).sqrt();
    let measured = ringing_frequency(&held);
    assert!(
        (measured / expected - 1.0).abs() < 1e-4,
        "motor held: measured {measured} rad/s, expected {expected} rad/s"
    );
}

#[test]
fn energy_is_conserved_without_damping_and_control() {
    let robot = from_xml(TWO_LINK);
    let model = FlexibleJointModel::new(
        robot.clone(),
        vec![drive(0.3, 2.0e3, 0.0), drive(0.1, 8.0e2, 0.0)],
    )
    .unwrap();
    // Let go from a pose the springs do not hold: the arm falls and swings.
    let mut state = FlexibleState::new(&[0.3, -0.5], &[0.5, 0.0], &[0.32, -0.45], &[0.0, 1.0]);
    let e0 = model.energy(&state);
    let h = 1e-4;
    let (mut drift, mut swing) = (0.0f64, 0.0f64);
    for _ in 0..30_000 {
        model.step(&mut state, &[0.0, 0.0], h).unwrap();
        let e = model.energy(&state);
        drift = drift.max((e - e0).abs());
        let qd = DVector::from_row_slice(state.qd());
        swing = swing.max(0.5 * qd.dot(&(mass_matrix(&robot, state.q()) * &qd)));
    }
    assert!(
        swing > 1.0,
        "the arm should swing (peak link kinetic energy {swing} J)"
    );
    assert!(
        drift < 1e-8 * swing,
        "energy drifts by {drift:e} J over 3 s (peak link kinetic energy {swing} J)"
    );
}

#[test]
fn mass_matrix_is_spd_and_its_columns_are_rnea_accelerations() {
    let industrial = Robot::from_urdf_file(
        std::path::Path::new(concat!(
            concat!(env!("CARGO_MANIFEST_DIR"), "/../.."),
            "/robots/industrial6.urdf"
        )),
        None,
        None,
    )
    .unwrap();
    let poses: [(&Robot, Vec<f64>); 3] = [
        (&from_xml(TWO_LINK), vec![0.4, -1.1]),
        (&industrial, vec![0.1, 1.2, -0.7, 0.4, 0.9, -0.3]),
        (&industrial, vec![-1.0, 0.5, -1.5, -0.6, 0.2, 0.8]),
    ];
    for (robot, q) in &poses {
        let n = robot.dof();
        let m = mass_matrix(robot, q);
        assert!(
            (&m - m.transpose()).norm() < 1e-12 * m.norm(),
            "M not symmetric"
        );
        let eig = m.clone().symmetric_eigen().eigenvalues;
        assert!(
            eig.iter().all(|&l| l > 0.0),
            "M not positive definite: {eig}"
        );
        let zero = vec![0.0; n];
        let mut bias = vec![0.0; n];
        robot.inverse_dynamics(q, &zero, &zero, &mut bias);
        for k in 0..n {
            let mut unit = vec![0.0; n];
            unit[k] = 1.0;
            let mut tau = vec![0.0; n];
            robot.inverse_dynamics(q, &zero, &unit, &mut tau);
            for i in 0..n {
                let column = tau[i] - bias[i];
                assert!(
                    (column - m[(i, k)]).abs() < 1e-12 * m.norm(),
                    "M[{i}][{k}] = {} but RNEA gives {column}",
                    m[(i, k)]
                );
            }
        }
        // Forward dynamics inverts inverse dynamics.
        let qd: Vec<f64> = (0..n).map(|j| 0.3 - 0.2 * j as f64).collect();
        let qdd: Vec<f64> = (0..n).map(|j| 1.0 + 0.5 * j as f64).collect();
        let mut tau = vec![0.0; n];
        robot.inverse_dynamics(q, &qd, &qdd, &mut tau);
        let mut back = vec![0.0; n];
        robot.forward_dynamics(q, &qd, &tau, &mut back).unwrap();
        for j in 0..n {
            assert!(
                (back[j] - qdd[j]).abs() < 1e-9,
                "qdd[{j}] {} != {}",
                back[j],
                qdd[j]
            );
        }
    }
}

/// The two-link arm's path through three waypoints.
fn two_link_path() -> Arc<Path> {
    let waypoints = [0.0, 0.0, 0.6, -0.4, 1.0, 0.3];
    Arc::new(Path::from_waypoints(&waypoints, 3, 2).unwrap())
}

/// The torque-only (bang-bang) plan of the two-link arm along [`two_link_path`].
fn two_link_plan(robot: &Arc<Robot>) -> Trajectory {
    let options = PlanOptions {
        method: Method::Torque,
        tau_max: Some(vec![40.0, 15.0]),
        ..PlanOptions::default()
    };
    tpj_core::plan(robot, &two_link_path(), &options).unwrap()
}

/// A smooth rest-to-rest motion along [`two_link_path`] in 4 `tau` seconds: path jerk +J,
/// -J, +J for tau, 2 tau, tau, with J such that it ends at the end of the path.
fn s_curve(robot: &Arc<Robot>, tau: f64) -> Trajectory {
    let path = two_link_path();
    let length = path.s_end() - path.s_start();
    let j = length / (2.0 * tau.powi(3));
    let knot = |t, s, sd, sdd, sddd| Knot {
        t,
        s,
        sd,
        sdd,
        sddd,
    };
    let knots = vec![
        knot(0.0, 0.0, 0.0, 0.0, j),
        knot(tau, j * tau.powi(3) / 6.0, j * tau * tau / 2.0, j * tau, -j),
        knot(
            3.0 * tau,
            length - j * tau.powi(3) / 6.0,
            j * tau * tau / 2.0,
            -j * tau,
            j,
        ),
        knot(4.0 * tau, length, 0.0, 0.0, 0.0),
    ];
    let shifted = knots
        .into_iter()
        .map(|k| Knot {
            s: k.s + path.s_start(),
            ..k
        })
        .collect();
    Trajectory::from_segments(robot.clone(), path, shifted).unwrap()
}

#[test]
fn stiff_joints_follow_the_rigid_plan() {
    let robot = from_xml(TWO_LINK);
    let trajectory = s_curve(&robot, 0.3);
    // The largest distance (rad) of the link angles from the plan (held at its end after
    // T) over the whole run, and the residual vibration.
    let run = |drives: Vec<JointDrive>, step: f64| {
        let model = FlexibleJointModel::new(robot.clone(), drives).unwrap();
        let options = SimOptions {
            step,
            settle: 0.2,
            ..SimOptions::default()
        };
        let sim = simulate(&model, &trajectory, &options).unwrap();
        let mut worst = 0.0f64;
        let mut planned = [0.0; 2];
        for (k, &t) in sim.time.iter().enumerate() {
            trajectory.sample(t, Some(&mut planned), None, None, None);
            for (q, p) in sim.q[2 * k..2 * k + 2].iter().zip(&planned) {
                worst = worst.max((q - p).abs());
            }
        }
        (worst, sim.residual)
    };
    // Fastest mode sqrt(K (1/B + 1/J)) is about 1.6e5 rad/s: omega * step = 1.6 < 2.8.
    let (worst, stiff) = run(vec![drive(0.3, 1e9, 0.0), drive(0.1, 1e9, 0.0)], 1e-5);
    // What is left is the servo's sampling: torques held for 1 ms.
    assert!(
        worst < 1e-4,
        "link angles stray {worst:e} rad from the plan"
    );
    assert!(stiff.peak < 2e-5, "residual peak {} m", stiff.peak);
    assert_eq!(stiff.settling_time, Some(0.0));
    // Soft joints leave the plan and ring after it.
    let (soft_worst, soft) = run(vec![drive(0.3, 2e3, 0.0), drive(0.1, 5e2, 0.0)], 1e-4);
    assert!(
        soft_worst > 20.0 * worst,
        "{soft_worst:e} rad vs {worst:e} rad"
    );
    assert!(soft.peak > 20.0 * stiff.peak, "{soft:?} vs {stiff:?}");
}

#[test]
fn residual_vibration_converges_when_the_step_is_halved() {
    let robot = Arc::new(
        Robot::from_urdf_file(
            std::path::Path::new(concat!(
                concat!(env!("CARGO_MANIFEST_DIR"), "/../.."),
                "/robots/industrial6.urdf"
            )),
            None,
            None,
        )
        .unwrap(),
    );
    let w = tpj_core::io::read_waypoints_csv(std::path::Path::new(concat!(
        concat!(env!("CARGO_MANIFEST_DIR"), "/../.."),
        "/robots/paths/industrial6_short.csv"
    )))
    .unwrap();
    let path = Arc::new(Path::from_waypoints(&w.values, w.n, w.dof).unwrap());
    let options = PlanOptions {
        tau_max: Some(vec![120.0, 120.0, 120.0, 42.0, 42.0, 20.0]),
        ..PlanOptions::default()
    };
    let trajectory = tpj_core::plan(&robot, &path, &options).unwrap();
    let model = FlexibleJointModel::with_default_drives(robot).unwrap();
    let run = |step: f64| {
        let options = SimOptions {
            step,
            ..SimOptions::default()
        };
        simulate(&model, &trajectory, &options).unwrap().residual
    };
    let (coarse, fine) = (run(1e-4), run(5e-5));
    assert!(
        coarse.peak > 1e-4,
        "the torque-only plan should ring: {coarse:?}"
    );
    for (what, a, b) in [
        ("rms", coarse.rms, fine.rms),
        ("peak", coarse.peak, fine.peak),
    ] {
        assert!(
            (a / b - 1.0).abs() < 0.01,
            "{what}: {a:e} m at 0.1 ms, {b:e} m at 0.05 ms"
        );
    }
}

#[test]
fn bad_drive_parameters_are_named() {
    let robot = from_xml(TWO_LINK);
    let cases = [
        (
            vec![drive(0.3, 1e3, 1.0), drive(0.1, 0.0, 1.0)],
            "stiffness[1]",
            "elbow",
        ),
        (
            vec![drive(0.3, -1e3, 1.0), drive(0.1, 1e3, 1.0)],
            "stiffness[0]",
            "shoulder",
        ),
        (
            vec![drive(0.3, 1e3, f64::NAN), drive(0.1, 1e3, 1.0)],
            "damping[0]",
            "shoulder",
        ),
        (
            vec![drive(0.3, 1e3, 1.0), drive(0.0, 1e3, 1.0)],
            "motor_inertia[1]",
            "elbow",
        ),
        (vec![drive(0.3, 1e3, 1.0)], "drives", "2 joints"),
    ];
    for (drives, name, detail) in cases {
        let e = FlexibleJointModel::new(robot.clone(), drives)
            .unwrap_err()
            .to_string();
        assert!(e.contains(name) && e.contains(detail), "{e}");
    }
    // A trajectory for another robot.
    let one = FlexibleJointModel::new(from_xml(ONE_LINK), vec![drive(0.1, 1e3, 0.0)]).unwrap();
    let e = simulate(&one, &two_link_plan(&robot), &SimOptions::default())
        .unwrap_err()
        .to_string();
    assert!(e.contains("trajectory") && e.contains("2 joints"), "{e}");
    let model = FlexibleJointModel::new(
        robot.clone(),
        vec![drive(0.3, 1e3, 1.0), drive(0.1, 1e3, 1.0)],
    )
    .unwrap();
    let bad_step = SimOptions {
        step: 3e-4,
        ..SimOptions::default()
    };
    let e = simulate(&model, &two_link_plan(&robot), &bad_step)
        .unwrap_err()
        .to_string();
    assert!(e.contains("step"), "{e}");
}
