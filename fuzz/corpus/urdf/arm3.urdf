<?xml version="1.0"?>
<robot name="arm3">
  <link name="base"/>
  <joint name="yaw" type="revolute">
    <parent link="base"/><child link="l1"/>
    <origin xyz="0 0 0.2" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-2.5" upper="2.5" effort="30" velocity="2"/>
  </joint>
  <link name="l1">
    <inertial><origin xyz="0 0 0.05" rpy="0 0 0"/><mass value="3"/>
      <inertia ixx="0.02" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.03"/></inertial>
  </link>
  <joint name="pitch" type="continuous">
    <parent link="l1"/><child link="l2"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit effort="25" velocity="2.5"/>
  </joint>
  <link name="l2">
    <inertial><origin xyz="0.2 0 0" rpy="0 0 0"/><mass value="1.5"/>
      <inertia ixx="0.004" ixy="0.001" ixz="0" iyy="0.03" iyz="0" izz="0.03"/></inertial>
  </link>
  <joint name="reach" type="prismatic">
    <parent link="l2"/><child link="l3"/>
    <origin xyz="0.4 0 0" rpy="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="-0.1" upper="0.3" effort="60" velocity="0.5"/>
  </joint>
  <link name="l3">
    <inertial><origin xyz="0.05 0 0" rpy="0 0 0"/><mass value="0.5"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
  </link>
  <joint name="tool_mount" type="fixed">
    <parent link="l3"/><child link="tool"/><origin xyz="0.1 0 0" rpy="0 0 0"/>
  </joint>
  <link name="tool">
    <inertial><mass value="0.2"/>
      <inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.0001" iyz="0" izz="0.0001"/></inertial>
  </link>
</robot>
