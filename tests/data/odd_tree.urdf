<?xml version="1.0"?>
<!-- Valid but odd: a branching tree (head + two arms) with rpy joint origins. -->
<robot name="odd_tree">
  <link name="torso">
    <inertial>
      <origin xyz="0 0 0.3"/>
      <mass value="8.0"/>
      <inertia ixx="0.3" ixy="0" ixz="0" iyy="0.25" iyz="0" izz="0.1"/>
    </inertial>
  </link>
  <link name="head">
    <inertial>
      <origin xyz="0.02 0 0.1"/>
      <mass value="1.5"/>
      <inertia ixx="0.008" ixy="0" ixz="0" iyy="0.008" iyz="0" izz="0.006"/>
    </inertial>
  </link>
  <joint name="neck" type="revolute">
    <parent link="torso"/>
    <child link="head"/>
    <origin xyz="0 0 0.6" rpy="0 0.1 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.5" upper="1.5" effort="5" velocity="2"/>
  </joint>
  <link name="l_upper">
    <inertial>
      <origin xyz="0 0 -0.15"/>
      <mass value="1.2"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.001"/>
    </inertial>
  </link>
  <joint name="l_shoulder" type="revolute">
    <parent link="torso"/>
    <child link="l_upper"/>
    <origin xyz="0 0.2 0.5" rpy="0.4 -0.2 0.3"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3" upper="3" effort="40" velocity="3"/>
  </joint>
  <link name="l_lower">
    <inertial>
      <origin xyz="0 0 -0.12"/>
      <mass value="0.8"/>
      <inertia ixx="0.006" ixy="0.0002" ixz="0" iyy="0.006" iyz="0" izz="0.0008"/>
    </inertial>
  </link>
  <joint name="l_elbow" type="revolute">
    <parent link="l_upper"/>
    <child link="l_lower"/>
    <origin xyz="0 0 -0.3" rpy="0 0 1.2"/>
    <axis xyz="1 0 0"/>
    <limit lower="-2.5" upper="0" effort="20" velocity="3"/>
  </joint>
  <link name="l_hand"/>
  <joint name="l_wrist_fixed" type="fixed">
    <parent link="l_lower"/>
    <child link="l_hand"/>
    <origin xyz="0 0 -0.25" rpy="0.5 0.5 0"/>
  </joint>
  <link name="r_upper">
    <inertial>
      <origin xyz="0 0 -0.15"/>
      <mass value="1.1"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.001"/>
    </inertial>
  </link>
  <joint name="r_shoulder" type="revolute">
    <parent link="torso"/>
    <child link="r_upper"/>
    <origin xyz="0 -0.2 0.5" rpy="-0.4 -0.2 -0.3"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3" upper="3" effort="40" velocity="3"/>
  </joint>
  <link name="r_lower">
    <inertial>
      <origin xyz="0 0 -0.12"/>
      <mass value="0.7"/>
      <inertia ixx="0.006" ixy="0" ixz="0.0001" iyy="0.006" iyz="0" izz="0.0008"/>
    </inertial>
  </link>
  <joint name="r_elbow" type="prismatic">
    <parent link="r_upper"/>
    <child link="r_lower"/>
    <origin xyz="0 0 -0.3" rpy="1.0 0 -0.5"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.1" upper="0.1" effort="100" velocity="0.5"/>
  </joint>
  <link name="r_hand">
    <inertial>
      <origin xyz="0 0 -0.05"/>
      <mass value="0.3"/>
      <inertia ixx="0.0004" ixy="0" ixz="0" iyy="0.0004" iyz="0" izz="0.0002"/>
    </inertial>
  </link>
  <joint name="r_wrist" type="continuous">
    <parent link="r_lower"/>
    <child link="r_hand"/>
    <origin xyz="0 0 -0.25" rpy="0 1.0 0"/>
    <axis xyz="0 0 1"/>
  </joint>
</robot>
