//! Side branches and the tip payload: a robot with a branch locked at a position, or with a
//! payload set through the API, has the inverse dynamics of the equivalent URDF in which
//! that branch joint (or an extra payload link) is written as a fixed joint.

use tpj_core::{Error, Robot};

fn shipped(name: &str) -> String {
    let path =
        std::path::Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../../robots")).join(name);
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// Deterministic states spread over the joint space: q, qd, qdd of sample `k`.
fn state(n: usize, k: usize) -> [Vec<f64>; 3] {
    let f = |scale: f64, phase: f64| {
        (0..n)
            .map(|i| scale * (1.7 * (k as f64) + 0.9 * (i as f64) + phase).sin())
            .collect::<Vec<_>>()
    };
    [f(2.5, 0.0), f(1.5, 1.0), f(4.0, 2.0)]
}

/// Asserts equal inverse dynamics (relative 1e-12) at 20 states, and equal body masses.
fn assert_same_dynamics(what: &str, a: &Robot, b: &Robot) {
    let n = a.dof();
    assert_eq!(n, b.dof(), "{what}: dof");
    for (ma, mb) in a.body_masses().iter().zip(b.body_masses()) {
        assert!(
            (ma - mb).abs() <= 1e-12 * ma.max(1.0),
            "{what}: masses {ma} vs {mb}"
        );
    }
    for k in 0..20 {
        let [q, qd, qdd] = state(n, k);
        let (mut ta, mut tb) = (vec![0.0; n], vec![0.0; n]);
        a.inverse_dynamics(&q, &qd, &qdd, &mut ta);
        b.inverse_dynamics(&q, &qd, &qdd, &mut tb);
        for (j, (x, y)) in ta.iter().zip(&tb).enumerate() {
            let scale = 1f64.max(x.abs()).max(y.abs());
            assert!(
                (x - y).abs() <= 1e-12 * scale,
                "{what}: state {k} joint {j}: {x} vs {y}"
            );
        }
    }
}

const INERTIA: &str =
    r#"<inertia ixx="2e-3" ixy="1e-4" ixz="-2e-4" iyy="3e-3" iyz="5e-5" izz="1e-3"/>"#;

/// A 3-joint arm whose second body carries a gripper: `wrist` is the XML linking `l2` to
/// the `palm` link, `f1` and `f2` the joints' tags from `type=` up to their parent and
/// child links (palm to finger1 and finger2).
fn gripper_arm(wrist: &str, f1: &str, f2: &str) -> String {
    format!(
        r#"<robot name="gripper_arm">
  <link name="base"/>
  <link name="l1"><inertial><origin xyz="0 0 0.2"/><mass value="3"/>{INERTIA}</inertial></link>
  <link name="l2"><inertial><origin xyz="0.2 0 0"/><mass value="2"/>{INERTIA}</inertial></link>
  <link name="l3"><inertial><origin xyz="0.1 0.02 0"/><mass value="1"/>{INERTIA}</inertial></link>
  <link name="palm"><inertial><origin xyz="0.03 0 0.01" rpy="0.2 0 0.1"/><mass value="0.6"/>{INERTIA}</inertial></link>
  <link name="finger1"><inertial><origin xyz="0 0.01 0.04"/><mass value="0.2"/>{INERTIA}</inertial></link>
  <link name="finger2"><inertial><origin xyz="0 -0.01 0.04"/><mass value="0.25"/>{INERTIA}</inertial></link>
  <joint name="j1" type="revolute"><axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="100" velocity="2"/>
    <parent link="base"/><child link="l1"/></joint>
  <joint name="j2" type="revolute"><axis xyz="0 1 0"/><limit lower="-3" upper="3" effort="100" velocity="2"/>
    <parent link="l1"/><child link="l2"/><origin xyz="0 0 0.4"/></joint>
  <joint name="j3" type="revolute"><axis xyz="0 1 0"/><limit lower="-3" upper="3" effort="100" velocity="2"/>
    <parent link="l2"/><child link="l3"/><origin xyz="0.4 0 0"/></joint>
  {wrist}
  <joint name="f1" type={f1}<parent link="palm"/><child link="finger1"/></joint>
  <joint name="f2" type={f2}<parent link="palm"/><child link="finger2"/></joint>
</robot>"#
    )
}

const WRIST_ORIGIN: &str = r#"<origin xyz="0.2 0.05 0.03" rpy="0.1 -0.2 0.3"/>"#;

/// The gripper with a revolute wrist `wr` (axis z) and prismatic fingers, `f2` mimicking
/// `f1` with multiplier -1.
fn moving_gripper() -> String {
    gripper_arm(
        &format!(
            r#"<joint name="wr" type="revolute">{WRIST_ORIGIN}<axis xyz="0 0 1"/>
    <limit lower="-2" upper="2" effort="5" velocity="1"/><parent link="l2"/><child link="palm"/></joint>"#
        ),
        r#""prismatic"><origin xyz="0.05 0 0.02"/><axis xyz="0 1 0"/><limit lower="0" upper="0.04" effort="20" velocity="0.2"/>"#,
        r#""prismatic"><origin xyz="0.05 0 0.02"/><axis xyz="0 1 0"/><limit lower="-0.04" upper="0" effort="20" velocity="0.2"/><mimic joint="f1" multiplier="-1"/>"#,
    )
}

/// The same gripper with its joints written as fixed ones at wrist angle `w` (rad) and
/// finger opening `f` (m).
fn fixed_gripper(w: f64, f: f64) -> String {
    gripper_arm(
        &format!(
            r#"<link name="wr_mid"/>
  <joint name="wr" type="fixed">{WRIST_ORIGIN}<parent link="l2"/><child link="wr_mid"/></joint>
  <joint name="wr_rot" type="fixed"><origin rpy="0 0 {w}"/><parent link="wr_mid"/><child link="palm"/></joint>"#
        ),
        &format!(r#""fixed"><origin xyz="0.05 {f} 0.02"/>"#),
        &format!(r#""fixed"><origin xyz="0.05 {} 0.02"/>"#, -f),
    )
}

#[test]
fn branches_are_locked_at_their_positions_and_lumped() {
    let mut robot = Robot::from_urdf_str(&moving_gripper(), None, Some("l3")).unwrap();
    assert_eq!(robot.joint_names(), ["j1", "j2", "j3"]);
    assert_eq!(
        robot.branch_joints().collect::<Vec<_>>(),
        ["wr", "f1", "f2"]
    );
    // Defaults: 0, which is inside every branch joint's limits here.
    let fixed = Robot::from_urdf_str(&fixed_gripper(0.0, 0.0), None, Some("l3")).unwrap();
    assert_same_dynamics("default positions", &robot, &fixed);
    let l2_mass = robot.body_masses()[1];
    assert!(
        (l2_mass - (2.0 + 0.6 + 0.2 + 0.25)).abs() < 1e-12,
        "{l2_mass}"
    );

    robot.set_branch_position("wr", 0.7).unwrap();
    robot.set_branch_position("f1", 0.03).unwrap();
    assert_eq!(
        robot.branch_position("f2").unwrap(),
        -0.03,
        "the mimic follows"
    );
    let fixed = Robot::from_urdf_str(&fixed_gripper(0.7, 0.03), None, Some("l3")).unwrap();
    assert_same_dynamics("wrist 0.7 rad, fingers 0.03 m", &robot, &fixed);
}

#[test]
fn a_default_position_outside_the_limits_is_the_nearest_limit() {
    let xml = moving_gripper().replace(r#"lower="0" upper="0.04""#, r#"lower="0.01" upper="0.04""#);
    let robot = Robot::from_urdf_str(&xml, None, Some("l3")).unwrap();
    assert_eq!(robot.branch_position("f1").unwrap(), 0.01);
    assert_eq!(robot.branch_position("f2").unwrap(), -0.01);
    let fixed = Robot::from_urdf_str(&fixed_gripper(0.0, 0.01), None, Some("l3")).unwrap();
    assert_same_dynamics("fingers at their lower limit", &robot, &fixed);
}

#[test]
fn bad_branch_positions_name_the_joint() {
    let mut robot = Robot::from_urdf_str(&moving_gripper(), None, Some("l3")).unwrap();
    let cases: [(&str, f64, &[&str]); 5] = [
        ("j2", 0.0, &["`j2` is not a branch joint", "wr, f1, f2"]),
        ("f2", 0.0, &["`f2` mimics `f1`", "set `f1`"]),
        (
            "f1",
            0.05,
            &["0.05 is outside the limits [0, 0.04]", "`f1`"],
        ),
        ("wr", f64::NAN, &["position", "finite"]),
        ("nope", 0.0, &["`nope`"]),
    ];
    for (name, position, needles) in cases {
        let e = robot.set_branch_position(name, position).unwrap_err();
        let msg = e.to_string();
        assert!(matches!(e, Error::InvalidArgument { .. }), "{msg}");
        for needle in needles {
            assert!(msg.contains(needle), "{name}: {msg}");
        }
    }
    assert_eq!(
        robot.branch_position("f1").unwrap(),
        0.0,
        "a failed call changes nothing"
    );
    let mut ur = Robot::from_urdf_str(&shipped("ur5e.urdf"), None, None).unwrap();
    let msg = ur.set_branch_position("x", 0.0).unwrap_err().to_string();
    assert!(msg.contains("no side branches"), "{msg}");
}

#[test]
fn the_payload_is_a_rigid_body_on_the_tip_link() {
    let urdf = shipped("ur5e.urdf");
    let mut robot = Robot::from_urdf_str(&urdf, None, None).unwrap();
    let tip = robot.tip_link().to_owned();
    let (mass, com, inertia) = (
        3.5,
        [0.01, -0.02, 0.08],
        [0.02, 0.001, -0.002, 0.03, 0.0005, 0.015],
    );
    robot.set_payload(mass, com, inertia).unwrap();
    let [ixx, ixy, ixz, iyy, iyz, izz] = inertia;
    let payload_link = format!(
        r#"<link name="payload"><inertial><origin xyz="{} {} {}"/><mass value="{mass}"/>
      <inertia ixx="{ixx}" ixy="{ixy}" ixz="{ixz}" iyy="{iyy}" iyz="{iyz}" izz="{izz}"/></inertial></link>
    <joint name="payload_joint" type="fixed"><parent link="{tip}"/><child link="payload"/></joint>
    </robot>"#,
        com[0], com[1], com[2]
    );
    let with_link = urdf.replace("</robot>", &payload_link);
    let reference = Robot::from_urdf_str(&with_link, None, Some(&tip)).unwrap();
    assert_same_dynamics("payload", &robot, &reference);

    // A new payload replaces the old one; mass 0 removes it.
    robot.set_payload(0.0, [0.0; 3], [0.0; 6]).unwrap();
    let bare = Robot::from_urdf_str(&urdf, None, None).unwrap();
    assert_same_dynamics("payload removed", &robot, &bare);
}

#[test]
fn bad_payloads_name_the_argument() {
    let mut robot = Robot::from_urdf_str(&shipped("ur5e.urdf"), None, None).unwrap();
    let ok_inertia = [1e-3, 0.0, 0.0, 1e-3, 0.0, 1e-3];
    let cases: [(f64, [f64; 3], [f64; 6], &str); 4] = [
        (-1.0, [0.0; 3], ok_inertia, "mass"),
        (f64::INFINITY, [0.0; 3], ok_inertia, "mass"),
        (1.0, [0.0, f64::NAN, 0.0], ok_inertia, "com"),
        (
            1.0,
            [0.0; 3],
            [1e-3, 0.0, 0.0, -1e-3, 0.0, 1e-3],
            "positive semi-definite",
        ),
    ];
    for (mass, com, inertia, needle) in cases {
        let msg = robot
            .set_payload(mass, com, inertia)
            .unwrap_err()
            .to_string();
        assert!(msg.contains(needle), "{needle}: {msg}");
    }
    let bare = Robot::from_urdf_str(&shipped("ur5e.urdf"), None, None).unwrap();
    assert_same_dynamics("failed calls change nothing", &robot, &bare);
}
