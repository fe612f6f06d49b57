<?xml version="1.0"?>
<!--
  Universal Robots UR5e, 6 revolute joints, for tpj.

  Kinematics: UR's published DH parameters for the UR5e ("DH parameters for calculations
  of kinematics and dynamics", Universal Robots support article):
    d = 0.1625, 0, 0, 0.1333, 0.0997, 0.0996 m;  a = 0, -0.425, -0.3922, 0, 0, 0 m;
    alpha = pi/2, 0, 0, pi/2, -pi/2, 0.
  Dynamics: the masses (3.761, 8.058, 2.846, 1.37, 1.3, 0.365 kg) and centres of mass of
  the same UR article, given there in DH frame i; here each link frame is DH frame i-1
  rotated by q_i, so the COM is (a_i, 0, d_i) + Rx(alpha_i) c_i and the inertial frame is
  rotated by rpy = (alpha_i, 0, 0) to keep the inertia in DH frame i.
  Inertias about the COM: the diagonal cylinder approximations of the UR ROS description
  (ur_description, ur5e physical_parameters.yaml), with the cylinder axis along the link
  (x for the upper arm and forearm, the joint axis of the next joint for the shoulder and
  wrists).
  Limits: UR5e datasheet, +-360 deg per joint, 180 deg/s (pi rad/s) per joint; torque
  150 N m (base, shoulder, elbow) and 28 N m (wrists). No friction data is published.

  Tip: `tool0` (the only leaf). The last link's mass sits on `flange` (fixed joint at
  d6 along z of wrist_3_link), so loading lumps it into wrist_3_link.
-->
<robot name="ur5e">
  <link name="base_link"/>
  <joint name="shoulder_pan_joint" type="revolute">
    <parent link="base_link"/>
    <child link="shoulder_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.28318530717959" upper="6.28318530717959" effort="150" velocity="3.14159265358979"/>
  </joint>
  <link name="shoulder_link">
    <inertial>
      <origin xyz="0 -0.00193 0.13689" rpy="1.5707963267949 0 0"/>
      <mass value="3.761"/>
      <inertia ixx="0.010267495893" ixy="0" ixz="0" iyy="0.00666" iyz="0" izz="0.010267495893"/>
    </inertial>
  </link>
  <joint name="shoulder_lift_joint" type="revolute">
    <parent link="shoulder_link"/>
    <child link="upper_arm_link"/>
    <origin xyz="0 0 0.1625" rpy="1.5707963267949 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.28318530717959" upper="6.28318530717959" effort="150" velocity="3.14159265358979"/>
  </joint>
  <link name="upper_arm_link">
    <inertial>
      <origin xyz="-0.2125 0 0.11336" rpy="0 0 0"/>
      <mass value="8.058"/>
      <inertia ixx="0.0151074" ixy="0" ixz="0" iyy="0.133885781862" iyz="0" izz="0.133885781862"/>
    </inertial>
  </link>
  <joint name="elbow_joint" type="revolute">
    <parent link="upper_arm_link"/>
    <child link="forearm_link"/>
    <origin xyz="-0.425 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.28318530717959" upper="6.28318530717959" effort="150" velocity="3.14159265358979"/>
  </joint>
  <link name="forearm_link">
    <inertial>
      <origin xyz="-0.2422 0 0.0265" rpy="0 0 0"/>
      <mass value="2.846"/>
      <inertia ixx="0.004095" ixy="0" ixz="0" iyy="0.031216803616" iyz="0" izz="0.031216803616"/>
    </inertial>
  </link>
  <joint name="wrist_1_joint" type="revolute">
    <parent link="forearm_link"/>
    <child link="wrist_1_link"/>
    <origin xyz="-0.3922 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.28318530717959" upper="6.28318530717959" effort="28" velocity="3.14159265358979"/>
  </joint>
  <link name="wrist_1_link">
    <inertial>
      <origin xyz="0 -0.01634 0.1315" rpy="1.5707963267949 0 0"/>
      <mass value="1.37"/>
      <inertia ixx="0.00255989897604" ixy="0" ixz="0" iyy="0.00255989897604" iyz="0" izz="0.0021942"/>
    </inertial>
  </link>
  <joint name="wrist_2_joint" type="revolute">
    <parent link="wrist_1_link"/>
    <child link="wrist_2_link"/>
    <origin xyz="0 0 0.1333" rpy="1.5707963267949 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.28318530717959" upper="6.28318530717959" effort="28" velocity="3.14159265358979"/>
  </joint>
  <link name="wrist_2_link">
    <inertial>
      <origin xyz="0 0.01634 0.0979" rpy="-1.5707963267949 0 0"/>
      <mass value="1.3"/>
      <inertia ixx="0.00255989897604" ixy="0" ixz="0" iyy="0.00255989897604" iyz="0" izz="0.0021942"/>
    </inertial>
  </link>
  <joint name="wrist_3_joint" type="revolute">
    <parent link="wrist_2_link"/>
    <child link="wrist_3_link"/>
    <origin xyz="0 0 0.0997" rpy="-1.5707963267949 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.28318530717959" upper="6.28318530717959" effort="28" velocity="3.14159265358979"/>
  </joint>
  <link name="wrist_3_link"/>
  <joint name="wrist_3_flange_joint" type="fixed">
    <parent link="wrist_3_link"/>
    <child link="flange"/>
    <origin xyz="0 0 0.0996" rpy="0 0 0"/>
  </joint>
  <link name="flange">
    <inertial>
      <origin xyz="0 0 -0.001159" rpy="0 0 0"/>
      <mass value="0.365"/>
      <inertia ixx="9.8968955e-05" ixy="0" ixz="0" iyy="9.8968955e-05" iyz="0" izz="0.0001321171875"/>
    </inertial>
  </link>
  <joint name="flange_tool0_joint" type="fixed">
    <parent link="flange"/>
    <child link="tool0"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <link name="tool0"/>
</robot>
