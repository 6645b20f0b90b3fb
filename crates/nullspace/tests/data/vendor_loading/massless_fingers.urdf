<?xml version="1.0"?>
<!-- Written for nullspace's tests (issue 11 §3): a 2R arm whose two gripper fingers carry no
     <inertial> (as bravo7_gripper in example-robot-data): B(q) is singular. -->
<robot name="massless_fingers">
  <link name="base"/>
  <link name="l1"><inertial><mass value="2"/><origin xyz="0.2 0 0"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.02"/></inertial></link>
  <link name="l2"><inertial><mass value="1"/><origin xyz="0.15 0 0"/><inertia ixx="0.005" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <link name="finger_a"/>
  <link name="finger_b"/>
  <joint name="shoulder" type="revolute"><parent link="base"/><child link="l1"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="10" velocity="2"/></joint>
  <joint name="elbow" type="revolute"><parent link="l1"/><child link="l2"/><origin xyz="0.4 0 0"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="10" velocity="2"/></joint>
  <joint name="finger_a_joint" type="prismatic"><parent link="l2"/><child link="finger_a"/><origin xyz="0.3 0 0"/><axis xyz="0 1 0"/><limit lower="0" upper="0.04" effort="10" velocity="0.2"/></joint>
  <joint name="finger_b_joint" type="prismatic"><parent link="l2"/><child link="finger_b"/><origin xyz="0.3 0 0"/><axis xyz="0 -1 0"/><limit lower="0" upper="0.04" effort="10" velocity="0.2"/></joint>
</robot>
