<?xml version="1.0"?>
<!-- Written for nullspace's tests (issue 11 §3): each link carries one kind of inertia found
     in the example-robot-data URDFs. Values copied from the vendor files named below. -->
<robot name="nonphysical" xmlns:xacro="http://www.ros.org/wiki/xacro">
  <!-- anymal_b_simple / go1 / b1: dummy inertia on the fixed root, all six entries 1e-6 -->
  <link name="base">
    <inertial>
      <mass value="1e-6"/>
      <inertia ixx="1e-6" ixy="1e-6" ixz="1e-6" iyy="1e-6" iyz="1e-6" izz="1e-6"/>
    </inertial>
  </link>
  <!-- icub head: round-off off-diagonal entry on an otherwise zero inertia -->
  <link name="shoulder">
    <inertial>
      <mass value="1.33687"/>
      <origin xyz="0.0185 -0.1108 6.78454e-18" rpy="0 -0 0"/>
      <inertia ixx="0" ixy="0" ixz="2.40741e-35" iyy="0" iyz="0" izz="0"/>
    </inertial>
  </link>
  <!-- pr2 sensor_mount_link: 1e-3 + 1e-3 < 1e-2 -->
  <link name="upper_arm">
    <inertial>
      <mass value="0.05"/>
      <origin rpy="0 0 0" xyz="0.1 0 0"/>
      <inertia ixx="0.001" ixy="0.0" ixz="0.0" iyy="0.001" iyz="0.0" izz="0.01"/>
    </inertial>
  </link>
  <!-- tiago base_antenna_left_link: not positive semi-definite on a 1e-6 kg dummy -->
  <link name="forearm">
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <mass value="0.000001"/>
      <inertia ixx="0.00000002371" ixy="0.00000006119" ixz="0.00000001179" iyy="0.00000002833" iyz="0.00000000774" izz="0.00000003849"/>
    </inertial>
  </link>
  <!-- bolt FL_FOOT: rotational inertia without mass -->
  <link name="foot">
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 0.00035767"/>
      <mass value="0.00000000"/>
      <inertia ixx="0.00000057" ixy="0.0" ixz="0.0" iyy="0.00000084" iyz="0.0" izz="0.00000053"/>
    </inertial>
  </link>
  <link name="hand">
    <inertial>
      <mass value="0.8"/>
      <origin rpy="0.1 0.2 0.3" xyz="0.05 0.01 0"/>
      <inertia ixx="0.002" ixy="0.0001" ixz="0" iyy="0.003" iyz="0" izz="0.004"/>
    </inertial>
  </link>
  <joint name="j1" type="revolute">
    <parent link="base"/><child link="shoulder"/><axis xyz="0 0 1"/>
    <limit lower="-2" upper="2" effort="10" velocity="2"/>
  </joint>
  <joint name="j2" type="revolute">
    <parent link="shoulder"/><child link="upper_arm"/><origin xyz="0 0 0.3" rpy="1.5707963267948966 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-2" upper="2" effort="10" velocity="2"/>
  </joint>
  <joint name="j3" type="revolute">
    <parent link="upper_arm"/><child link="forearm"/><origin xyz="0.4 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-2" upper="2" effort="10" velocity="2"/>
  </joint>
  <joint name="j4" type="revolute">
    <parent link="forearm"/><child link="foot"/><origin xyz="0.3 0 0"/><axis xyz="1 0 0"/>
    <limit lower="-2" upper="2" effort="10" velocity="2"/>
  </joint>
  <joint name="j5" type="revolute">
    <parent link="foot"/><child link="hand"/><origin xyz="0.1 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" effort="10" velocity="2"/>
  </joint>
</robot>
