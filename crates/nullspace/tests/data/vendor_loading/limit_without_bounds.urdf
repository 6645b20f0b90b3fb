<?xml version="1.0"?>
<!-- Written for nullspace's tests (issue 11 §3): <limit> without lower/upper, as the wheel
     joints of centauro (revolute) and tiago (continuous) in example-robot-data. -->
<robot name="limits">
  <link name="base"/>
  <link name="wheel"><inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <link name="caster"><inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <link name="slider"><inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <joint name="wheel_joint" type="revolute"><parent link="base"/><child link="wheel"/><axis xyz="0 0 1"/><limit effort="35" velocity="20.0"/></joint>
  <joint name="caster_joint" type="continuous"><parent link="wheel"/><child link="caster"/><origin xyz="0.2 0 0"/><axis xyz="0 0 1"/><limit effort="6.0" velocity="10.15"/></joint>
  <joint name="slider_joint" type="prismatic"><parent link="caster"/><child link="slider"/><origin xyz="0.2 0 0"/><axis xyz="1 0 0"/><limit upper="0.3" effort="6.0" velocity="1"/></joint>
</robot>
