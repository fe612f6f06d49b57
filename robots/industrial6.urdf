<?xml version="1.0"?>
<!--
  "industrial6": a 6-axis industrial arm for tpj. It stands in for the Siasun T12A of the
  torque-and-jerk TOPP paper, whose dynamic parameters are not published: the kinematics
  and link dynamics are those of the Unimation PUMA 560, the torque limits those of the
  paper's Table I.

  Kinematics: PUMA 560 standard DH parameters as in Corke & Armstrong-Helouvry, "A search
  for consensus among model parameters reported for the PUMA 560 robot" (ICRA 1994) and
  Corke's Robotics Toolbox model mdl_puma560:
    d = 0, 0, 0.15005, 0.4318, 0, 0 m;  a = 0, 0.4318, 0.0203, 0, 0, 0 m;
    alpha = pi/2, 0, -pi/2, pi/2, -pi/2, 0.
  Dynamics: link masses (link 1: none given, 17.4, 4.8, 0.82, 0.34, 0.09 kg), centres of
  mass and principal inertias about the COM in DH frame i from Armstrong, Khatib & Burdick,
  "The explicit dynamic model and inertial parameters of the PUMA 560 arm" (ICRA 1986), as
  tabulated by Corke & Armstrong-Helouvry 1994 (link 1 carries only its 0.35 kg m^2 about
  the joint-1 axis). Each link frame is DH frame i-1 rotated by q_i: COM =
  (a_i, 0, d_i) + Rx(alpha_i) r_i, inertial rpy = (alpha_i, 0, 0).
  Not modelled: motor rotor inertia and gear friction (URDF has no armature term), so the
  wrist inertia is that of the links alone.
  Limits: torque 120, 120, 120, 42, 42, 20 N m (the paper's Table I), velocity 3 rad/s for
  every joint, position ranges of the PUMA 560 (-160..160, -45..225, -225..45, -110..170,
  -100..100, -266..266 deg). Gravity torques peak near 46 N m at joint 2 and 9 N m at
  joint 3 over this range.

  Tip: `flange` (the only leaf), attached to link_6 by a fixed joint.
-->
<robot name="industrial6">
  <link name="base_link"/>
  <joint name="joint_1" type="revolute">
    <parent link="base_link"/>
    <child link="link_1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.79252680319093" upper="2.79252680319093" effort="120" velocity="3.0"/>
  </joint>
  <link name="link_1">
    <inertial>
      <origin xyz="0 0 0" rpy="1.5707963267949 0 0"/>
      <mass value="0"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0.35" iyz="0" izz="0"/>
    </inertial>
  </link>
  <joint name="joint_2" type="revolute">
    <parent link="link_1"/>
    <child link="link_2"/>
    <origin xyz="0 0 0" rpy="1.5707963267949 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.785398163397448" upper="3.92699081698724" effort="120" velocity="3.0"/>
  </joint>
  <link name="link_2">
    <inertial>
      <origin xyz="0.068 0.006 0.2275" rpy="0 0 0"/>
      <mass value="17.4"/>
      <inertia ixx="0.13" ixy="0" ixz="0" iyy="0.524" iyz="0" izz="0.539"/>
    </inertial>
  </link>
  <joint name="joint_3" type="revolute">
    <parent link="link_2"/>
    <child link="link_3"/>
    <origin xyz="0.4318 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.92699081698724" upper="0.785398163397448" effort="120" velocity="3.0"/>
  </joint>
  <link name="link_3">
    <inertial>
      <origin xyz="0 0.07 0.16415" rpy="-1.5707963267949 0 0"/>
      <mass value="4.8"/>
      <inertia ixx="0.066" ixy="0" ixz="0" iyy="0.086" iyz="0" izz="0.0125"/>
    </inertial>
  </link>
  <joint name="joint_4" type="revolute">
    <parent link="link_3"/>
    <child link="link_4"/>
    <origin xyz="0.0203 0 0.15005" rpy="-1.5707963267949 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.91986217719376" upper="2.96705972839036" effort="42" velocity="3.0"/>
  </joint>
  <link name="link_4">
    <inertial>
      <origin xyz="0 0 0.4508" rpy="1.5707963267949 0 0"/>
      <mass value="0.82"/>
      <inertia ixx="0.0018" ixy="0" ixz="0" iyy="0.0013" iyz="0" izz="0.0018"/>
    </inertial>
  </link>
  <joint name="joint_5" type="revolute">
    <parent link="link_4"/>
    <child link="link_5"/>
    <origin xyz="0 0 0.4318" rpy="1.5707963267949 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.74532925199433" upper="1.74532925199433" effort="42" velocity="3.0"/>
  </joint>
  <link name="link_5">
    <inertial>
      <origin xyz="0 0 0" rpy="-1.5707963267949 0 0"/>
      <mass value="0.34"/>
      <inertia ixx="0.0003" ixy="0" ixz="0" iyy="0.0004" iyz="0" izz="0.0003"/>
    </inertial>
  </link>
  <joint name="joint_6" type="revolute">
    <parent link="link_5"/>
    <child link="link_6"/>
    <origin xyz="0 0 0" rpy="-1.5707963267949 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-4.64257581030492" upper="4.64257581030492" effort="20" velocity="3.0"/>
  </joint>
  <link name="link_6">
    <inertial>
      <origin xyz="0 0 0.032" rpy="0 0 0"/>
      <mass value="0.09"/>
      <inertia ixx="0.00015" ixy="0" ixz="0" iyy="0.00015" iyz="0" izz="4e-05"/>
    </inertial>
  </link>
  <joint name="flange_joint" type="fixed">
    <parent link="link_6"/>
    <child link="flange"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <link name="flange"/>
</robot>
