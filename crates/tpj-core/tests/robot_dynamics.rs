//! Physics checks of the robot model: closed-form dynamics of small arms, structural
//! identities (symmetry, positive definiteness, skew-symmetry of dM/dt - 2C, gravity as the
//! gradient of potential energy), path-dynamics consistency, and invariance of the
//! dynamics under re-description of the same robot (rotated frames, non-unit axes, fixed
//! joints lumped or pre-merged).

use nalgebra::{DMatrix, Matrix3, Rotation3, Vector3};
use tpj_core::Robot;
use tpj_core::robot::JointType;

// ---------------------------------------------------------------- helpers

/// xorshift64*: small deterministic generator for test states.
struct Rng(u64);

impl Rng {
    fn new(seed: u64) -> Self {
        Rng(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1)
    }
    fn next_u64(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }
    /// Uniform in [lo, hi).
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * ((self.next_u64() >> 11) as f64 / (1u64 << 53) as f64)
    }
    fn vec(&mut self, n: usize, lo: f64, hi: f64) -> Vec<f64> {
        (0..n).map(|_| self.uniform(lo, hi)).collect()
    }
    fn rotation(&mut self) -> Matrix3<f64> {
        let (r, p, y) = (
            self.uniform(-3.0, 3.0),
            self.uniform(-1.5, 1.5),
            self.uniform(-3.0, 3.0),
        );
        Rotation3::from_euler_angles(r, p, y).into_inner()
    }
}

/// Random joint positions inside the (finite part of the) joint limits.
fn random_q(robot: &Robot, rng: &mut Rng) -> Vec<f64> {
    robot
        .limits()
        .iter()
        .map(|l| rng.uniform(l.lower.max(-3.0), l.upper.min(3.0)))
        .collect()
}

/// `|a - b| <= tol * max(1, |a|, |b|)` elementwise, with a message naming the element.
fn assert_close(what: &str, a: &[f64], b: &[f64], tol: f64) {
    assert_eq!(a.len(), b.len(), "{what}: lengths differ");
    for (i, (x, y)) in a.iter().zip(b).enumerate() {
        let scale = 1f64.max(x.abs()).max(y.abs());
        assert!(
            (x - y).abs() <= tol * scale,
            "{what}[{i}]: {x} vs {y} (diff {:e})",
            (x - y).abs()
        );
    }
}

fn shipped(name: &str) -> Robot {
    let path = std::path::Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../.."))
        .join("robots")
        .join(name);
    Robot::from_urdf_file(&path, None, None).unwrap_or_else(|e| panic!("{name}: {e}"))
}

fn shipped_robots() -> Vec<(&'static str, Robot)> {
    ["ur5e.urdf", "panda.urdf", "industrial6.urdf"]
        .into_iter()
        .map(|n| (n, shipped(n)))
        .collect()
}

fn mass_matrix(robot: &Robot, q: &[f64]) -> DMatrix<f64> {
    let n = robot.dof();
    let mut m = vec![0.0; n * n];
    robot.mass_matrix(q, &mut m);
    DMatrix::from_row_slice(n, n, &m)
}

fn inverse_dynamics(robot: &Robot, q: &[f64], qd: &[f64], qdd: &[f64]) -> Vec<f64> {
    let mut tau = vec![0.0; robot.dof()];
    robot.inverse_dynamics(q, qd, qdd, &mut tau);
    tau
}

fn sign(x: f64) -> f64 {
    if x > 0.0 {
        1.0
    } else if x < 0.0 {
        -1.0
    } else {
        0.0
    }
}

/// C(q, qd) qd, from inverse dynamics minus gravity and friction.
fn coriolis(robot: &Robot, q: &[f64], qd: &[f64]) -> Vec<f64> {
    let n = robot.dof();
    let tau = inverse_dynamics(robot, q, qd, &vec![0.0; n]);
    let mut g = vec![0.0; n];
    robot.gravity_torques(q, &mut g);
    (0..n)
        .map(|i| tau[i] - g[i] - robot.limits()[i].friction * sign(qd[i]))
        .collect()
}

// ------------------------------------------------- a tiny URDF writer for tests

fn fmt3(v: &Vector3<f64>) -> String {
    format!("{:e} {:e} {:e}", v.x, v.y, v.z)
}

fn rpy(r: &Matrix3<f64>) -> String {
    let (a, b, c) = Rotation3::from_matrix_unchecked(*r).euler_angles();
    format!("{a:e} {b:e} {c:e}")
}

/// mass, COM, orientation of the inertial frame, inertia about the COM in that frame.
type Inertial = (f64, Vector3<f64>, Matrix3<f64>, Matrix3<f64>);

#[derive(Clone)]
struct TLink {
    name: String,
    inertial: Option<Inertial>,
}

#[derive(Clone)]
struct TJoint {
    name: String,
    ty: &'static str,
    parent: String,
    child: String,
    xyz: Vector3<f64>,
    rot: Matrix3<f64>,
    axis: Vector3<f64>,
    extra: String,
}

fn write_urdf(links: &[TLink], joints: &[TJoint]) -> String {
    let mut s = String::from("<?xml version=\"1.0\"?>\n<robot name=\"test\">\n");
    for l in links {
        match &l.inertial {
            None => s += &format!("  <link name=\"{}\"/>\n", l.name),
            Some((m, c, r, i)) => {
                s += &format!(
                    "  <link name=\"{}\"><inertial><origin xyz=\"{}\" rpy=\"{}\"/><mass value=\"{m:e}\"/>\
                     <inertia ixx=\"{:e}\" ixy=\"{:e}\" ixz=\"{:e}\" iyy=\"{:e}\" iyz=\"{:e}\" izz=\"{:e}\"/>\
                     </inertial></link>\n",
                    l.name,
                    fmt3(c),
                    rpy(r),
                    i[(0, 0)],
                    i[(0, 1)],
                    i[(0, 2)],
                    i[(1, 1)],
                    i[(1, 2)],
                    i[(2, 2)]
                )
            }
        }
    }
    for j in joints {
        s += &format!(
            "  <joint name=\"{}\" type=\"{}\"><parent link=\"{}\"/><child link=\"{}\"/>\
             <origin xyz=\"{}\" rpy=\"{}\"/><axis xyz=\"{}\"/>{}</joint>\n",
            j.name,
            j.ty,
            j.parent,
            j.child,
            fmt3(&j.xyz),
            rpy(&j.rot),
            fmt3(&j.axis),
            j.extra
        );
    }
    s + "</robot>\n"
}

fn spd_inertia(rng: &mut Rng) -> Matrix3<f64> {
    let r = rng.rotation();
    let d = Matrix3::from_diagonal(&Vector3::new(
        rng.uniform(0.01, 0.1),
        rng.uniform(0.01, 0.1),
        rng.uniform(0.01, 0.1),
    ));
    r * d * r.transpose()
}

/// A spatial serial arm with `n` moving joints (revolute, plus one prismatic) and generic
/// origins, axes and inertias, rooted at `base`.
fn generic_arm(n: usize, seed: u64) -> (Vec<TLink>, Vec<TJoint>) {
    let mut rng = Rng::new(seed);
    let mut links = vec![TLink {
        name: "base".into(),
        inertial: None,
    }];
    let mut joints = Vec::new();
    for i in 0..n {
        let name = format!("l{i}");
        links.push(TLink {
            name: name.clone(),
            inertial: Some((
                rng.uniform(0.5, 3.0),
                Vector3::from_vec(rng.vec(3, -0.2, 0.2)),
                rng.rotation(),
                spd_inertia(&mut rng),
            )),
        });
        joints.push(TJoint {
            name: format!("j{i}"),
            ty: if i == 2 { "prismatic" } else { "revolute" },
            parent: links[i].name.clone(),
            child: name,
            xyz: Vector3::from_vec(rng.vec(3, -0.3, 0.3)),
            rot: rng.rotation(),
            axis: Vector3::from_vec(rng.vec(3, -1.0, 1.0)),
            extra: format!(
                "<limit lower=\"-2\" upper=\"2\" effort=\"100\" velocity=\"2\"/><dynamics friction=\"{}\"/>",
                0.1 * i as f64
            ),
        });
    }
    (links, joints)
}

/// The same robot with every moving link frame rotated by a constant rotation and every
/// axis rescaled: a different description of identical physics.
fn redescribe(links: &[TLink], joints: &[TJoint], seed: u64) -> (Vec<TLink>, Vec<TJoint>) {
    let mut rng = Rng::new(seed);
    let mut rots = std::collections::HashMap::new();
    rots.insert(links[0].name.clone(), Matrix3::identity());
    for l in &links[1..] {
        rots.insert(l.name.clone(), rng.rotation());
    }
    let new_links = links
        .iter()
        .map(|l| {
            let r = rots[&l.name];
            TLink {
                name: l.name.clone(),
                inertial: l
                    .inertial
                    .map(|(m, c, ri, i)| (m, r.transpose() * c, r.transpose() * ri, i)),
            }
        })
        .collect();
    let new_joints = joints
        .iter()
        .map(|j| {
            let rp = rots[&j.parent];
            let rc = rots[&j.child];
            TJoint {
                xyz: rp.transpose() * j.xyz,
                rot: rp.transpose() * j.rot * rc,
                axis: rc.transpose() * j.axis * rng.uniform(0.2, 5.0),
                ..j.clone()
            }
        })
        .collect();
    (new_links, new_joints)
}

// ------------------------------------------------------- closed-form arms

const L1: f64 = 0.7;
const LC1: f64 = 0.3;
const LC2: f64 = 0.25;
const M1: f64 = 2.5;
const M2: f64 = 1.3;
const I1: f64 = 0.11;
const I2: f64 = 0.07;
const F1: f64 = 0.4;
const G0: f64 = 9.81;

/// Two-link planar arm in the x-y plane (axes z), gravity along -y. Link 2's COM frame is
/// tilted about z, which leaves izz unchanged, and joint 1 has Coulomb friction F1.
fn two_link_urdf() -> String {
    format!(
        r#"<robot name="two_link">
  <link name="base"/>
  <link name="link1">
    <inertial><origin xyz="{LC1} 0 0"/><mass value="{M1}"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="{I1}"/></inertial>
  </link>
  <link name="link2">
    <inertial><origin xyz="{LC2} 0 0" rpy="0 0 0.7"/><mass value="{M2}"/>
      <inertia ixx="0.03" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="{I2}"/></inertial>
  </link>
  <joint name="shoulder" type="revolute">
    <parent link="base"/><child link="link1"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="50" velocity="3"/>
    <dynamics damping="0.3" friction="{F1}"/>
  </joint>
  <joint name="elbow" type="continuous">
    <parent link="link1"/><child link="link2"/><origin xyz="{L1} 0 0"/><axis xyz="0 0 1"/>
  </joint>
</robot>"#
    )
}

fn two_link() -> Robot {
    let mut r = Robot::from_urdf_str(&two_link_urdf(), None, None).unwrap();
    r.set_gravity([0.0, -G0, 0.0]);
    r
}

/// Closed-form (M, C qd, g) of the two-link arm.
fn two_link_closed_form(q: &[f64], qd: &[f64]) -> ([[f64; 2]; 2], [f64; 2], [f64; 2]) {
    let (c2, s2) = (q[1].cos(), q[1].sin());
    let m11 = M1 * LC1 * LC1 + I1 + M2 * (L1 * L1 + LC2 * LC2 + 2.0 * L1 * LC2 * c2) + I2;
    let m12 = M2 * (LC2 * LC2 + L1 * LC2 * c2) + I2;
    let m22 = M2 * LC2 * LC2 + I2;
    let h = M2 * L1 * LC2 * s2;
    let cqd = [
        -h * (2.0 * qd[0] * qd[1] + qd[1] * qd[1]),
        h * qd[0] * qd[0],
    ];
    let g = [
        (M1 * LC1 + M2 * L1) * G0 * q[0].cos() + M2 * LC2 * G0 * (q[0] + q[1]).cos(),
        M2 * LC2 * G0 * (q[0] + q[1]).cos(),
    ];
    ([[m11, m12], [m12, m22]], cqd, g)
}

#[test]
fn two_link_matches_closed_form() {
    let robot = two_link();
    assert_eq!(robot.dof(), 2);
    assert_eq!(
        robot.joint_types(),
        [JointType::Revolute, JointType::Continuous]
    );
    let mut rng = Rng::new(1);
    for _ in 0..50 {
        let q = rng.vec(2, -3.0, 3.0);
        let qd = rng.vec(2, -2.0, 2.0);
        let qdd = rng.vec(2, -5.0, 5.0);
        let (m, cqd, g) = two_link_closed_form(&q, &qd);
        let expect: Vec<f64> = (0..2)
            .map(|i| {
                m[i][0] * qdd[0]
                    + m[i][1] * qdd[1]
                    + cqd[i]
                    + g[i]
                    + if i == 0 { F1 * sign(qd[0]) } else { 0.0 }
            })
            .collect();
        assert_close(
            "tau",
            &inverse_dynamics(&robot, &q, &qd, &qdd),
            &expect,
            1e-9,
        );
        let mm = mass_matrix(&robot, &q);
        assert_close(
            "M",
            mm.as_slice(),
            &[m[0][0], m[1][0], m[0][1], m[1][1]],
            1e-9,
        );
        let mut gt = vec![0.0; 2];
        robot.gravity_torques(&q, &mut gt);
        assert_close("g", &gt, &g, 1e-9);
        assert_close("C qd", &coriolis(&robot, &q, &qd), &cqd, 1e-9);
    }
    // Friction: sign(0) = 0, so at rest only gravity remains.
    let q = [0.3, -0.4];
    let (_, _, g) = two_link_closed_form(&q, &[0.0, 0.0]);
    assert_close(
        "rest",
        &inverse_dynamics(&robot, &q, &[0.0; 2], &[0.0; 2]),
        &g,
        1e-9,
    );
}

/// Revolute joint about z, then a prismatic joint along link 1's x (written as a non-unit
/// axis), carrying a body whose COM is on the prismatic axis: a polar arm.
#[test]
fn prismatic_polar_arm_matches_closed_form() {
    let (m1, lc1, i1, m2, i2) = (1.7, 0.2, 0.05, 0.9, 0.02);
    let xml = format!(
        r#"<robot name="polar">
  <link name="base"/>
  <link name="arm"><inertial><origin xyz="{lc1} 0 0"/><mass value="{m1}"/>
    <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="{i1}"/></inertial></link>
  <link name="slider"><inertial><mass value="{m2}"/>
    <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="{i2}"/></inertial></link>
  <joint name="turn" type="continuous"><parent link="base"/><child link="arm"/>
    <axis xyz="0 0 1"/></joint>
  <joint name="extend" type="prismatic"><parent link="arm"/><child link="slider"/>
    <axis xyz="2.5 0 0"/><limit lower="0.1" upper="1.5" effort="200" velocity="1"/>
    <dynamics friction="3"/></joint>
</robot>"#
    );
    let mut robot = Robot::from_urdf_str(&xml, None, None).unwrap();
    robot.set_gravity([0.0, -G0, 0.0]);
    assert_eq!(robot.joint_types()[1], JointType::Prismatic);
    let mut rng = Rng::new(2);
    for _ in 0..30 {
        let q = [rng.uniform(-3.0, 3.0), rng.uniform(0.1, 1.5)];
        let qd = rng.vec(2, -2.0, 2.0);
        let qdd = rng.vec(2, -5.0, 5.0);
        let (c1, s1) = (q[0].cos(), q[0].sin());
        let r = q[1];
        let tau1 = (m1 * lc1 * lc1 + i1 + i2 + m2 * r * r) * qdd[0]
            + 2.0 * m2 * r * qd[0] * qd[1]
            + (m1 * lc1 + m2 * r) * G0 * c1;
        let tau2 = m2 * qdd[1] - m2 * r * qd[0] * qd[0] + m2 * G0 * s1 + 3.0 * sign(qd[1]);
        assert_close(
            "tau",
            &inverse_dynamics(&robot, &q, &qd, &qdd),
            &[tau1, tau2],
            1e-9,
        );
    }
}

// ----------------------------------------------------- structural identities

fn all_test_robots() -> Vec<(String, Robot)> {
    let mut out: Vec<(String, Robot)> = shipped_robots()
        .into_iter()
        .map(|(n, r)| (n.to_owned(), r))
        .collect();
    out.push(("two_link".into(), two_link()));
    let (l, j) = generic_arm(5, 7);
    out.push((
        "generic5".into(),
        Robot::from_urdf_str(&write_urdf(&l, &j), None, None).unwrap(),
    ));
    out
}

#[test]
fn mass_matrix_is_symmetric_positive_definite() {
    let mut rng = Rng::new(3);
    for (name, robot) in all_test_robots() {
        for _ in 0..20 {
            let q = random_q(&robot, &mut rng);
            let m = mass_matrix(&robot, &q);
            let scale = m.amax();
            assert!(
                (&m - m.transpose()).amax() <= 1e-9 * scale,
                "{name}: M not symmetric"
            );
            let eig = m.clone().symmetric_eigen().eigenvalues;
            assert!(eig.min() > 0.0, "{name}: M not positive definite: {eig}");
            assert!(m.cholesky().is_some(), "{name}: Cholesky failed");
        }
    }
}

#[test]
fn inverse_dynamics_is_mass_matrix_times_acceleration_plus_bias() {
    let mut rng = Rng::new(4);
    for (name, robot) in all_test_robots() {
        let n = robot.dof();
        for _ in 0..10 {
            let q = random_q(&robot, &mut rng);
            let qd = rng.vec(n, -2.0, 2.0);
            let qdd = rng.vec(n, -5.0, 5.0);
            let bias = inverse_dynamics(&robot, &q, &qd, &vec![0.0; n]);
            let m = mass_matrix(&robot, &q);
            let mq = &m * nalgebra::DVector::from_vec(qdd.clone());
            let expect: Vec<f64> = (0..n).map(|i| mq[i] + bias[i]).collect();
            assert_close(
                &name,
                &inverse_dynamics(&robot, &q, &qd, &qdd),
                &expect,
                1e-9,
            );
        }
    }
}

#[test]
fn energy_identity_dm_minus_2c_is_skew() {
    let mut rng = Rng::new(5);
    for (name, robot) in all_test_robots() {
        let n = robot.dof();
        for _ in 0..10 {
            let q = random_q(&robot, &mut rng);
            let qd = rng.vec(n, -2.0, 2.0);
            let h = 1e-6;
            let qp: Vec<f64> = (0..n).map(|i| q[i] + h * qd[i]).collect();
            let qm: Vec<f64> = (0..n).map(|i| q[i] - h * qd[i]).collect();
            let mdot = (mass_matrix(&robot, &qp) - mass_matrix(&robot, &qm)) / (2.0 * h);
            let v = nalgebra::DVector::from_vec(qd.clone());
            let c = nalgebra::DVector::from_vec(coriolis(&robot, &q, &qd));
            let lhs = v.dot(&(&mdot * &v));
            let rhs = 2.0 * v.dot(&c);
            // Each side is d/dt of 2x the kinetic energy; compare with an FD-sized tolerance.
            let scale = lhs.abs().max(rhs.abs()).max(1e-3);
            assert!(
                (lhs - rhs).abs() <= 1e-6 * scale,
                "{name}: qd^T dM qd = {lhs}, 2 qd^T C qd = {rhs}"
            );
        }
    }
}

#[test]
fn gravity_is_gradient_of_potential_energy() {
    let mut rng = Rng::new(6);
    for (name, robot) in all_test_robots() {
        let n = robot.dof();
        let masses = robot.body_masses();
        let g = Vector3::from(robot.gravity());
        let potential = |q: &[f64]| {
            let mut com = vec![[0.0; 3]; n];
            robot.com_positions(q, &mut com);
            -(0..n)
                .map(|i| masses[i] * g.dot(&Vector3::from(com[i])))
                .sum::<f64>()
        };
        for _ in 0..10 {
            let q = random_q(&robot, &mut rng);
            let mut gt = vec![0.0; n];
            robot.gravity_torques(&q, &mut gt);
            let h = 1e-6;
            let grad: Vec<f64> = (0..n)
                .map(|i| {
                    let mut qp = q.clone();
                    let mut qm = q.clone();
                    qp[i] += h;
                    qm[i] -= h;
                    (potential(&qp) - potential(&qm)) / (2.0 * h)
                })
                .collect();
            assert_close(&format!("{name} g"), &gt, &grad, 1e-6);
        }
    }
}

#[test]
fn path_dynamics_reproduces_inverse_dynamics() {
    let mut rng = Rng::new(8);
    for (name, robot) in all_test_robots() {
        let n = robot.dof();
        for k in 0..20 {
            let q = random_q(&robot, &mut rng);
            let mut dq = rng.vec(n, -1.5, 1.5);
            if k == 0 {
                dq[0] = 0.0; // a joint at rest along the path: no friction sign
            }
            let ddq = rng.vec(n, -3.0, 3.0);
            let (mut a, mut b, mut c) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
            robot.path_dynamics(&q, &dq, &ddq, &mut a, &mut b, &mut c);
            // a = M q', c = g + F sign(q').
            let m = mass_matrix(&robot, &q);
            let mdq = &m * nalgebra::DVector::from_vec(dq.clone());
            assert_close(&format!("{name} a"), &a, mdq.as_slice(), 1e-9);
            let mut g = vec![0.0; n];
            robot.gravity_torques(&q, &mut g);
            let gf: Vec<f64> = (0..n)
                .map(|i| g[i] + robot.limits()[i].friction * sign(dq[i]))
                .collect();
            assert_close(&format!("{name} c"), &c, &gf, 1e-9);
            for _ in 0..3 {
                let sd = rng.uniform(0.01, 3.0);
                let sdd = rng.uniform(-5.0, 5.0);
                let qd: Vec<f64> = dq.iter().map(|v| v * sd).collect();
                let qdd: Vec<f64> = (0..n).map(|i| ddq[i] * sd * sd + dq[i] * sdd).collect();
                let tau = inverse_dynamics(&robot, &q, &qd, &qdd);
                let pd: Vec<f64> = (0..n).map(|i| a[i] * sdd + b[i] * sd * sd + c[i]).collect();
                assert_close(&format!("{name} tau"), &pd, &tau, 1e-9);
            }
        }
    }
}

// ------------------------------------------------ invariance under re-description

fn assert_same_dynamics(what: &str, a: &Robot, b: &Robot, seed: u64) {
    assert_eq!(a.dof(), b.dof());
    let n = a.dof();
    let mut rng = Rng::new(seed);
    for _ in 0..20 {
        let q = random_q(a, &mut rng);
        let qd = rng.vec(n, -2.0, 2.0);
        let qdd = rng.vec(n, -5.0, 5.0);
        assert_close(
            what,
            &inverse_dynamics(a, &q, &qd, &qdd),
            &inverse_dynamics(b, &q, &qd, &qdd),
            1e-9,
        );
    }
}

#[test]
fn rotated_frames_rpy_and_non_unit_axes_give_the_same_dynamics() {
    let (links, joints) = generic_arm(5, 11);
    let a = Robot::from_urdf_str(&write_urdf(&links, &joints), None, None).unwrap();
    let (l2, j2) = redescribe(&links, &joints, 12);
    let b = Robot::from_urdf_str(&write_urdf(&l2, &j2), None, None).unwrap();
    assert_same_dynamics("redescribed", &a, &b, 13);
    // Same tip pose too (the tip frame itself is rotated by its link's rotation).
    let q = [0.1, -0.4, 0.3, 1.0, -0.7];
    let (pa, pb) = (a.tip_pose(&q), b.tip_pose(&q));
    for r in 0..3 {
        assert!((pa[r][3] - pb[r][3]).abs() < 1e-12, "tip position differs");
    }
}

/// Mass, COM and COM inertia of several bodies given as (mass, com, inertia about com)
/// in a common frame.
fn merge(parts: &[(f64, Vector3<f64>, Matrix3<f64>)]) -> (f64, Vector3<f64>, Matrix3<f64>) {
    let m: f64 = parts.iter().map(|p| p.0).sum();
    let c = parts.iter().map(|p| p.1 * p.0).sum::<Vector3<f64>>() / m;
    let i = parts
        .iter()
        .map(|(mi, ci, ii)| {
            let d = ci - c;
            ii + (Matrix3::identity() * d.norm_squared() - d * d.transpose()) * *mi
        })
        .sum();
    (m, c, i)
}

#[test]
fn fixed_joint_lumping_equals_pre_merged_links() {
    let mut rng = Rng::new(21);
    let (mut links, mut joints) = generic_arm(3, 20);
    // Split link l1 into l1 + a rigid sub-tree: l1 -> l1a (fixed) -> l1b (fixed), and
    // l1 -> l1c (fixed, a side branch). Insert a fixed joint between base and j0 too.
    let body = |rng: &mut Rng| {
        (
            rng.uniform(0.2, 1.0),
            Vector3::from_vec(rng.vec(3, -0.2, 0.2)),
            rng.rotation(),
            spd_inertia(rng),
        )
    };
    let pose = |rng: &mut Rng| (Vector3::from_vec(rng.vec(3, -0.3, 0.3)), rng.rotation());
    let fixed =
        |name: &str, parent: &str, child: &str, (xyz, rot): (Vector3<f64>, Matrix3<f64>)| TJoint {
            name: name.into(),
            ty: "fixed",
            parent: parent.into(),
            child: child.into(),
            xyz,
            rot,
            axis: Vector3::x(),
            extra: String::new(),
        };
    let (pa, pb, pc) = (pose(&mut rng), pose(&mut rng), pose(&mut rng));
    let (ba, bb, bc) = (body(&mut rng), body(&mut rng), body(&mut rng));
    let mut split_links = links.clone();
    let mut split_joints = joints.clone();
    for (name, b) in [("l1a", ba), ("l1b", bb), ("l1c", bc)] {
        split_links.push(TLink {
            name: name.into(),
            inertial: Some(b),
        });
    }
    split_joints.push(fixed("fa", "l1", "l1a", pa));
    split_joints.push(fixed("fb", "l1a", "l1b", pb));
    split_joints.push(fixed("fc", "l1", "l1c", pc));
    // A moving side branch off l1 that is not on the chain: locked at position 0 and
    // lumped into l1 like a fixed joint there.
    let finger = body(&mut rng);
    let finger_pose = (Vector3::new(0.1, 0.0, 0.0), Matrix3::identity());
    split_links.push(TLink {
        name: "finger".into(),
        inertial: Some(finger),
    });
    split_joints.push(TJoint {
        name: "finger_joint".into(),
        ty: "prismatic",
        parent: "l1".into(),
        child: "finger".into(),
        xyz: Vector3::new(0.1, 0.0, 0.0),
        rot: Matrix3::identity(),
        axis: Vector3::x(),
        extra: "<limit lower=\"0\" upper=\"0.04\" effort=\"20\" velocity=\"0.2\"/>".into(),
    });
    // A fixed joint between the base and the first moving joint: base -> mount -> j0.
    let pm = pose(&mut rng);
    split_links.push(TLink {
        name: "mount".into(),
        inertial: Some(body(&mut rng)),
    });
    split_joints.push(fixed("fm", "base", "mount", pm));
    split_joints[0].parent = "mount".into();

    // Pre-merged: l1 carries everything, j0's origin is the composition.
    let (m0, c0, r0, i0) = links[2].inertial.unwrap();
    let in_l1 = |(m, c, r, i): Inertial, (xyz, rot): (Vector3<f64>, Matrix3<f64>)| {
        (m, xyz + rot * c, rot * r * i * (rot * r).transpose())
    };
    let pab = (pa.0 + pa.1 * pb.0, pa.1 * pb.1);
    let merged = merge(&[
        (m0, c0, r0 * i0 * r0.transpose()),
        in_l1(ba, pa),
        in_l1(bb, pab),
        in_l1(bc, pc),
        in_l1(finger, finger_pose),
    ]);
    links[2].inertial = Some((merged.0, merged.1, Matrix3::identity(), merged.2));
    let j0 = &mut joints[0];
    j0.xyz = pm.0 + pm.1 * j0.xyz;
    j0.rot = pm.1 * j0.rot;

    let tip = Some("l2");
    let split = Robot::from_urdf_str(&write_urdf(&split_links, &split_joints), None, tip).unwrap();
    let premerged = Robot::from_urdf_str(&write_urdf(&links, &joints), None, tip).unwrap();
    assert_eq!(split.joint_names(), premerged.joint_names());
    assert_close(
        "masses",
        &split.body_masses(),
        &premerged.body_masses(),
        1e-12,
    );
    assert_same_dynamics("lumped", &split, &premerged, 22);
}

#[test]
fn industrial6_gravity_stays_well_below_torque_limits() {
    let robot = shipped("industrial6.urdf");
    let mut rng = Rng::new(30);
    let mut worst = [0.0f64; 6];
    for _ in 0..2000 {
        let q = random_q(&robot, &mut rng);
        let mut g = vec![0.0; 6];
        robot.gravity_torques(&q, &mut g);
        for i in 0..6 {
            worst[i] = worst[i].max(g[i].abs());
        }
    }
    let effort: Vec<f64> = robot.limits().iter().map(|l| l.effort).collect();
    assert!(worst[1] < 0.5 * effort[1], "joint 2 gravity {}", worst[1]);
    assert!(worst[2] < 0.5 * effort[2], "joint 3 gravity {}", worst[2]);
    // A meaningful load: the shoulder does carry the arm.
    assert!(worst[1] > 10.0);
}

/// Release-mode timing: `cargo test --release --test robot_dynamics -- --ignored --nocapture`.
/// Reports the best of 50 batches, so that other processes on the machine inflate it less.
#[test]
#[ignore]
fn timing_path_and_inverse_dynamics() {
    fn best_ns(mut f: impl FnMut(usize)) -> f64 {
        let batch = 5_000;
        (0..50)
            .map(|b| {
                let t = std::time::Instant::now();
                for k in 0..batch {
                    f(b * batch + k);
                }
                t.elapsed().as_nanos() as f64 / batch as f64
            })
            .fold(f64::INFINITY, f64::min)
    }
    for (name, robot) in shipped_robots() {
        let n = robot.dof();
        let mut rng = Rng::new(40);
        let states: Vec<[Vec<f64>; 3]> = (0..64)
            .map(|_| {
                [
                    random_q(&robot, &mut rng),
                    rng.vec(n, -1.0, 1.0),
                    rng.vec(n, -1.0, 1.0),
                ]
            })
            .collect();
        let (mut a, mut b, mut c) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        let pd = best_ns(|k| {
            let s = &states[k % states.len()];
            robot.path_dynamics(&s[0], &s[1], &s[2], &mut a, &mut b, &mut c);
            std::hint::black_box((&a, &b, &c));
        });
        let id = best_ns(|k| {
            let s = &states[k % states.len()];
            robot.inverse_dynamics(&s[0], &s[1], &s[2], &mut a);
            std::hint::black_box(&a);
        });
        println!("{name}: path_dynamics {pd:.0} ns/call, inverse_dynamics {id:.0} ns/call");
    }
}
