<?xml version="1.0"?>
<!-- Written for nullspace's tests (issue 11 §3): c mimics b, b mimics a (a mimic chain), plus
     an independent wrist joint w. -->
<robot name="mimic_chain">
  <link name="base"/>
  <link name="la"><inertial><mass value="1"/><origin xyz="0.5 0 0"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.02"/></inertial></link>
  <link name="lb"><inertial><mass value="1"/><origin xyz="0.5 0 0"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.02"/></inertial></link>
  <link name="lc"><inertial><mass value="1"/><origin xyz="0.5 0 0"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.02"/></inertial></link>
  <link name="lw"><inertial><mass value="0.5"/><origin xyz="0.1 0 0"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <joint name="a" type="revolute"><parent link="base"/><child link="la"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <joint name="b" type="revolute"><parent link="la"/><child link="lb"/><origin xyz="1 0 0"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="1" velocity="1"/><mimic joint="a" multiplier="2" offset="0.1"/></joint>
  <joint name="c" type="revolute"><parent link="lb"/><child link="lc"/><origin xyz="1 0 0"/><axis xyz="0 1 0"/><limit lower="-3" upper="3" effort="1" velocity="1"/><mimic joint="b" multiplier="-3" offset="0.2"/></joint>
  <joint name="w" type="revolute"><parent link="lc"/><child link="lw"/><origin xyz="1 0 0"/><axis xyz="1 0 0"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
</robot>
