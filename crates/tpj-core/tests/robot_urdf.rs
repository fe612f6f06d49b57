//! URDF loading: the shipped robots, chain selection, limits and friction, URDFs written
//! by other tools, and every load-time error.

use std::f64::consts::PI;

use tpj_core::robot::{JointType, MAX_DOF};
use tpj_core::{Error, Robot};

fn robot_path(name: &str) -> std::path::PathBuf {
    std::path::Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../.."))
        .join("robots")
        .join(name)
}

fn load(name: &str) -> Robot {
    Robot::from_urdf_file(&robot_path(name), None, None).unwrap_or_else(|e| panic!("{name}: {e}"))
}

fn err(xml: &str, base: Option<&str>, tip: Option<&str>) -> Error {
    match Robot::from_urdf_str(xml, base, tip) {
        Ok(_) => panic!("expected an error"),
        Err(e) => e,
    }
}

fn position(pose: &[[f64; 4]; 4]) -> [f64; 3] {
    [pose[0][3], pose[1][3], pose[2][3]]
}

fn assert_vec(what: &str, a: &[f64], b: &[f64], tol: f64) {
    assert_eq!(a.len(), b.len(), "{what}");
    for (x, y) in a.iter().zip(b) {
        assert!((x - y).abs() <= tol, "{what}: {a:?} vs {b:?}");
    }
}

/// A two-joint arm with a massive link: `{j1}`/`{j2}`/`{extra}` are spliced in.
fn arm(j1: &str, j2: &str, extra: &str) -> String {
    format!(
        r#"<robot name="arm">
  <link name="base"/>
  <link name="a"><inertial><origin xyz="0.2 0 0"/><mass value="1"/>
    <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <link name="b"><inertial><origin xyz="0.1 0 0"/><mass value="0.5"/>
    <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <joint name="j1" {j1}<parent link="base"/><child link="a"/></joint>
  <joint name="j2" {j2}<parent link="a"/><child link="b"/><origin xyz="0.4 0 0"/></joint>
  {extra}
</robot>"#
    )
}

const REV: &str =
    r#"type="revolute"><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="10" velocity="2"/>"#;

#[test]
fn shipped_robots_load_with_their_limits() {
    let ur = load("ur5e.urdf");
    assert_eq!(ur.dof(), 6);
    assert_eq!(ur.base_link(), "base_link");
    assert_eq!(ur.tip_link(), "tool0");
    assert_eq!(ur.joint_names()[0], "shoulder_pan_joint");
    let eff: Vec<f64> = ur.limits().iter().map(|l| l.effort).collect();
    assert_vec(
        "ur5e effort",
        &eff,
        &[150.0, 150.0, 150.0, 28.0, 28.0, 28.0],
        0.0,
    );
    for l in ur.limits() {
        assert!((l.velocity - PI).abs() < 1e-9);
        assert!((l.upper - 2.0 * PI).abs() < 1e-9 && (l.lower + 2.0 * PI).abs() < 1e-9);
    }
    // Published masses, the last one lumped from `flange` into wrist_3_link.
    assert_vec(
        "ur5e masses",
        &ur.body_masses(),
        &[3.761, 8.058, 2.846, 1.37, 1.3, 0.365],
        1e-12,
    );
    // DH forward kinematics at zero: x = a2 + a3, y = -(d4 + d6), z = d1 - d5.
    assert_vec(
        "ur5e tool0 at zero",
        &position(&ur.tip_pose(&[0.0; 6])),
        &[-0.8172, -0.2329, 0.0628],
        1e-12,
    );

    let panda = load("panda.urdf");
    assert_eq!(panda.dof(), 7);
    assert_eq!(panda.tip_link(), "panda_hand");
    let eff: Vec<f64> = panda.limits().iter().map(|l| l.effort).collect();
    assert_vec(
        "panda effort",
        &eff,
        &[87.0, 87.0, 87.0, 87.0, 12.0, 12.0, 12.0],
        0.0,
    );
    let vel: Vec<f64> = panda.limits().iter().map(|l| l.velocity).collect();
    assert_vec(
        "panda velocity",
        &vel,
        &[2.175, 2.175, 2.175, 2.175, 2.61, 2.61, 2.61],
        0.0,
    );
    // The hand (0.73 kg) is lumped into link 7.
    assert!((panda.body_masses()[6] - (0.735522 + 0.73)).abs() < 1e-12);
    // Flange at zero: x = a4 - a5... = 0.088, z = 0.333 + 0.316 + 0.384 - 0.107.
    assert_vec(
        "panda hand at zero",
        &position(&panda.tip_pose(&[0.0; 7])),
        &[0.088, 0.0, 0.926],
        1e-12,
    );

    let ind = load("industrial6.urdf");
    assert_eq!(ind.dof(), 6);
    assert_eq!(ind.tip_link(), "flange");
    let eff: Vec<f64> = ind.limits().iter().map(|l| l.effort).collect();
    assert_vec(
        "industrial6 effort",
        &eff,
        &[120.0, 120.0, 120.0, 42.0, 42.0, 20.0],
        0.0,
    );
    assert!(ind.limits().iter().all(|l| l.velocity == 3.0));
    // PUMA 560 at zero: x = a2 + a3, y = -d3, z = d4.
    assert_vec(
        "industrial6 flange at zero",
        &position(&ind.tip_pose(&[0.0; 6])),
        &[0.4521, -0.15005, 0.4318],
        1e-12,
    );
    for r in [&ur, &panda, &ind] {
        assert!(r.joint_types().iter().all(|t| *t == JointType::Revolute));
        assert_eq!(r.gravity(), [0.0, 0.0, -9.81]);
    }
}

#[test]
fn missing_file_is_an_io_error() {
    let e = Robot::from_urdf_file(&robot_path("no_such_robot.urdf"), None, None).unwrap_err();
    assert!(matches!(e, Error::Io { .. }), "{e}");
    assert!(e.to_string().contains("no_such_robot.urdf"));
}

#[test]
fn urdf_from_other_tools_loads() {
    // Meshes, materials, transmissions, gazebo tags, collision geometry, calibration,
    // safety controllers, mimic-free extras and comments are all ignored.
    let extra = r#"
  <material name="blue"><color rgba="0 0 1 1"/></material>
  <transmission name="t1">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="j1"><hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface></joint>
    <actuator name="m1"><mechanicalReduction>50</mechanicalReduction></actuator>
  </transmission>
  <gazebo reference="a"><material>Gazebo/Blue</material></gazebo>
  <gazebo><plugin name="ros_control" filename="libgazebo_ros_control.so"/></gazebo>
  <!-- a comment -->"#;
    let xml = arm(REV, REV, extra).replace(
        r#"<link name="base"/>"#,
        r#"<link name="base"><visual><origin xyz="0 0 0.1" rpy="0 0 1"/><geometry>
             <mesh filename="package://some_description/meshes/base.dae" scale="0.001 0.001 0.001"/>
           </geometry><material name="blue"/></visual>
           <collision><geometry><cylinder radius="0.1" length="0.2"/></geometry></collision></link>"#,
    );
    let r = Robot::from_urdf_str(&xml, None, None).unwrap();
    assert_eq!(r.dof(), 2);
    assert_eq!(r.tip_link(), "b");
}

#[test]
fn limits_defaults_and_friction() {
    let j1 = r#"type="continuous"><axis xyz="0 0 1"/><dynamics damping="0.1" friction="1.5"/>"#;
    let j2 = r#"type="revolute"><axis xyz="0 1 0"/><limit lower="-0.5" upper="2" effort="0" velocity="0"/>"#;
    let r = Robot::from_urdf_str(&arm(j1, j2, ""), None, None).unwrap();
    let l = r.limits();
    assert_eq!(
        r.joint_types(),
        [JointType::Continuous, JointType::Revolute]
    );
    assert_eq!((l[0].lower, l[0].upper), (f64::NEG_INFINITY, f64::INFINITY));
    assert_eq!(l[0].velocity, f64::INFINITY);
    assert_eq!(l[0].effort, f64::INFINITY);
    assert_eq!(l[0].friction, 1.5);
    assert_eq!((l[1].lower, l[1].upper), (-0.5, 2.0));
    assert_eq!(
        (l[1].velocity, l[1].effort, l[1].friction),
        (f64::INFINITY, f64::INFINITY, 0.0)
    );

    // URDF 1.2 semantics: omitted limit attributes mean no limit.
    let xml = arm(
        r#"type="revolute"><axis xyz="0 0 1"/><limit effort="7"/>"#,
        REV,
        "",
    )
    .replace(
        r#"<robot name="arm">"#,
        r#"<robot name="arm" version="1.2">"#,
    );
    let r = Robot::from_urdf_str(&xml, None, None).unwrap();
    assert_eq!(r.limits()[0].velocity, f64::INFINITY);
    assert_eq!(r.limits()[0].effort, 7.0);
    assert_eq!(r.limits()[0].lower, f64::NEG_INFINITY);

    // URDF 1.0 requires velocity in <limit>: the error says so.
    let xml = arm(
        r#"type="revolute"><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="7"/>"#,
        REV,
        "",
    );
    let e = err(&xml, None, None);
    assert!(
        matches!(e, Error::Urdf { .. })
            && e.to_string()
                .contains("joint `j1` lacks its required velocity"),
        "{e}"
    );
}

#[test]
fn base_and_tip_can_be_chosen() {
    // Chain base -> a -> b; choosing tip `a` gives one joint, base `a` the other.
    let xml = arm(REV, REV, "");
    let r = Robot::from_urdf_str(&xml, None, Some("a")).unwrap();
    assert_eq!(r.joint_names(), ["j1"]);
    let r = Robot::from_urdf_str(&xml, Some("a"), None).unwrap();
    assert_eq!(r.joint_names(), ["j2"]);
    assert_eq!(r.base_link(), "a");
    // A leaf rigidly attached to the base is not a tip candidate.
    let extra = r#"<link name="pedestal"/><joint name="p" type="fixed"><parent link="base"/><child link="pedestal"/></joint>"#;
    let r = Robot::from_urdf_str(&arm(REV, REV, extra), None, None).unwrap();
    assert_eq!(r.tip_link(), "b");
}

#[test]
fn unknown_links_are_named() {
    let xml = arm(REV, REV, "");
    for (base, tip, bad) in [(Some("nope"), None, "nope"), (None, Some("tool9"), "tool9")] {
        let e = err(&xml, base, tip);
        match &e {
            Error::UnknownLink { name, known } => {
                assert_eq!(name, bad);
                assert!(known.contains("base") && known.contains("b"), "{known}");
            }
            other => panic!("expected UnknownLink, got {other}"),
        }
        assert!(e.to_string().contains(bad));
    }
}

#[test]
fn ambiguous_tip_names_the_leaves() {
    let extra = r#"<link name="left"><inertial><mass value="0.1"/>
      <inertia ixx="1e-4" ixy="0" ixz="0" iyy="1e-4" iyz="0" izz="1e-4"/></inertial></link>
      <joint name="jl" type="prismatic"><parent link="a"/><child link="left"/><axis xyz="0 1 0"/>
        <limit lower="0" upper="0.04" effort="20" velocity="0.2"/></joint>"#;
    let xml = arm(REV, REV, extra);
    let e = err(&xml, None, None);
    let msg = e.to_string();
    assert!(matches!(e, Error::Urdf { .. }), "{msg}");
    assert!(
        msg.contains("ambiguous") && msg.contains("left") && msg.contains('b'),
        "{msg}"
    );
    // With the tip named, the moving side branch is locked and lumped into its parent.
    let r = Robot::from_urdf_str(&xml, None, Some("b")).unwrap();
    assert_eq!(r.joint_names(), ["j1", "j2"]);
    assert_eq!(r.branch_joints().collect::<Vec<_>>(), ["jl"]);
    assert_eq!(r.body_masses(), [1.1, 0.5]);
}

fn assert_urdf_error(xml: &str, tip: Option<&str>, needle: &str) {
    let e = err(xml, None, tip);
    assert!(
        matches!(e, Error::Urdf { .. }),
        "expected Error::Urdf, got {e}"
    );
    assert!(
        e.to_string().contains(needle),
        "`{e}` does not mention `{needle}`"
    );
}

#[test]
fn malformed_and_unsupported_urdfs_are_rejected() {
    assert_urdf_error("<robot name='x'><link name='a'>", None, "XML");
    assert_urdf_error("not xml at all", None, "XML");
    // No inertia anywhere on the chain.
    let massless = arm(REV, REV, "")
        .replace(r#"<mass value="1"/>"#, r#"<mass value="0"/>"#)
        .replace(r#"<mass value="0.5"/>"#, r#"<mass value="0"/>"#)
        .replace(
            r#"ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01""#,
            r#"ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0""#,
        );
    assert_urdf_error(&massless, None, "inertia-less");
    let no_inertial = r#"<robot name="r"><link name="a"/><link name="b"/>
      <joint name="j" type="continuous"><parent link="a"/><child link="b"/></joint></robot>"#;
    assert_urdf_error(no_inertial, None, "inertia-less");
    // A single massless link is fine.
    let one_massless = arm(REV, REV, "").replace(r#"<mass value="0.5"/>"#, r#"<mass value="0"/>"#);
    assert!(Robot::from_urdf_str(&one_massless, None, None).is_ok());

    let zero_axis = r#"type="revolute"><axis xyz="0 0 0"/><limit lower="-1" upper="1" effort="10" velocity="2"/>"#;
    assert_urdf_error(&arm(REV, zero_axis, ""), None, "zero axis");
    assert_urdf_error(&arm(r#"type="floating">"#, REV, ""), None, "floating");
    assert_urdf_error(&arm(REV, r#"type="planar">"#, ""), None, "planar");
    let only_fixed = arm(r#"type="fixed">"#, r#"type="fixed">"#, "");
    assert_urdf_error(&only_fixed, Some("b"), "no moving joint");
    assert_urdf_error(&arm(REV, REV, ""), Some("base"), "no moving joint");
    let negative = arm(REV, REV, "").replace(r#"<mass value="1"/>"#, r#"<mass value="-1"/>"#);
    assert_urdf_error(&negative, None, "mass");
    let bad_limit = r#"type="revolute"><axis xyz="0 0 1"/><limit lower="1" upper="-1" effort="10" velocity="2"/>"#;
    assert_urdf_error(&arm(bad_limit, REV, ""), None, "lower");
    let bad_friction = format!("{REV}<dynamics friction=\"-2\"/>");
    assert_urdf_error(&arm(REV, &bad_friction, ""), None, "friction");
    let dangling = arm(REV, REV, "").replace(r#"<parent link="a"/>"#, r#"<parent link="ghost"/>"#);
    assert_urdf_error(&dangling, None, "ghost");
}

#[test]
fn tip_must_be_below_base() {
    let e = err(&arm(REV, REV, ""), Some("b"), Some("a"));
    assert!(matches!(e, Error::Urdf { .. }));
    assert!(e.to_string().contains("not below"), "{e}");
}

#[test]
fn chains_longer_than_max_dof_are_rejected() {
    let mut xml = String::from("<robot name='long'><link name='l0'/>");
    for i in 1..=MAX_DOF + 1 {
        xml += &format!(
            "<link name='l{i}'><inertial><mass value='1'/><inertia ixx='0.1' ixy='0' ixz='0' iyy='0.1' iyz='0' izz='0.1'/></inertial></link>\
             <joint name='j{i}' type='continuous'><parent link='l{}'/><child link='l{i}'/><axis xyz='0 0 1'/><origin xyz='0.1 0 0'/></joint>",
            i - 1
        );
    }
    xml += "</robot>";
    let e = err(&xml, None, None);
    assert!(e.to_string().contains(&MAX_DOF.to_string()), "{e}");
    // Exactly MAX_DOF is fine.
    let r = Robot::from_urdf_str(&xml, None, Some(&format!("l{MAX_DOF}"))).unwrap();
    assert_eq!(r.dof(), MAX_DOF);
    let mut tau = vec![0.0; MAX_DOF];
    let z = vec![0.0; MAX_DOF];
    r.inverse_dynamics(&z, &z, &z, &mut tau);
}
