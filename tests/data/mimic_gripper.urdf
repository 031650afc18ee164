<?xml version="1.0"?>
<!-- A gripper with mimic joints (tests/model/test_mimic.py): a wrist, two prismatic fingers coupled
     with multiplier -1 and an offset, a revolute knuckle following the wrist (multiplier 0.5, offset
     0.1, tilted axis) and a tip following the knuckle (a chain: tip -> knuckle -> wrist). -->
<robot name="mimic_gripper">
  <link name="base">
    <inertial><mass value="1.0"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
  </link>
  <link name="palm">
    <inertial><origin xyz="0.01 0 0.03" rpy="0.1 0 0"/><mass value="0.6"/>
      <inertia ixx="0.002" ixy="0.0001" ixz="0" iyy="0.003" iyz="0" izz="0.0015"/></inertial>
  </link>
  <joint name="wrist" type="revolute">
    <parent link="base"/><child link="palm"/><origin xyz="0 0 0.2" rpy="0.2 -0.1 0.3"/>
    <axis xyz="0 0 1"/><limit lower="-2" upper="2" effort="10" velocity="3"/>
  </joint>
  <link name="finger_a">
    <inertial><origin xyz="0 0.01 0.04"/><mass value="0.1"/>
      <inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.0001" iyz="0" izz="0.00002"/></inertial>
  </link>
  <joint name="finger_a_joint" type="prismatic">
    <parent link="palm"/><child link="finger_a"/><origin xyz="0 0.03 0.05"/>
    <axis xyz="0 1 0"/><limit lower="0" upper="0.04" effort="20" velocity="0.2"/>
  </joint>
  <link name="finger_b">
    <inertial><origin xyz="0 -0.01 0.04"/><mass value="0.12"/>
      <inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.0001" iyz="0" izz="0.00002"/></inertial>
  </link>
  <joint name="finger_b_joint" type="prismatic">
    <parent link="palm"/><child link="finger_b"/><origin xyz="0 -0.03 0.05"/>
    <axis xyz="0 1 0"/><limit lower="-0.05" upper="0.01" effort="20" velocity="0.2"/>
    <mimic joint="finger_a_joint" multiplier="-1" offset="0.005"/>
  </joint>
  <link name="knuckle">
    <inertial><origin xyz="0.02 0 0.01"/><mass value="0.08"/>
      <inertia ixx="0.00005" ixy="0" ixz="0" iyy="0.00006" iyz="0" izz="0.00004"/></inertial>
  </link>
  <joint name="knuckle_joint" type="revolute">
    <parent link="palm"/><child link="knuckle"/><origin xyz="0.03 0 0.06" rpy="0 0.4 0"/>
    <axis xyz="0.6 0 0.8"/><limit lower="-1" upper="1" effort="5" velocity="2"/>
    <mimic joint="wrist" multiplier="0.5" offset="0.1"/>
  </joint>
  <link name="tip">
    <inertial><origin xyz="0.015 0 0"/><mass value="0.03"/>
      <inertia ixx="0.00001" ixy="0" ixz="0" iyy="0.00001" iyz="0" izz="0.00001"/></inertial>
  </link>
  <joint name="tip_joint" type="revolute">
    <parent link="knuckle"/><child link="tip"/><origin xyz="0.04 0 0"/>
    <axis xyz="0 1 0"/><limit lower="-1.5" upper="1.5" effort="5" velocity="2"/>
    <mimic joint="knuckle_joint" multiplier="2"/>
  </joint>
  <link name="tool"/>
  <joint name="tool_joint" type="fixed"><parent link="tip"/><child link="tool"/><origin xyz="0.03 0 0"/></joint>
</robot>
