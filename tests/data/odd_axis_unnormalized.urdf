<?xml version="1.0"?>
<!-- Valid but odd: joint axes that are not unit vectors ("0 0 2", "0 3 4", "2 0 0").
     They must be normalized: results must equal the "0 0 1", "0 0.6 0.8", "1 0 0" version. -->
<robot name="odd_axis_unnormalized">
  <link name="base_link">
    <inertial>
      <mass value="1.0"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/>
    </inertial>
  </link>
  <link name="link1">
    <inertial>
      <origin xyz="0.15 0 0.02"/>
      <mass value="1.0"/>
      <inertia ixx="0.002" ixy="0" ixz="0" iyy="0.008" iyz="0" izz="0.009"/>
    </inertial>
  </link>
  <joint name="yaw" type="revolute">
    <parent link="base_link"/>
    <child link="link1"/>
    <origin xyz="0 0 0.1"/>
    <axis xyz="0 0 2"/>
    <limit lower="-3" upper="3" effort="10" velocity="2"/>
  </joint>
  <link name="link2">
    <inertial>
      <origin xyz="0.1 0.01 0"/>
      <mass value="0.7"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.004" iyz="0" izz="0.004"/>
    </inertial>
  </link>
  <joint name="tilted" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0.3 0 0"/>
    <axis xyz="0 3 4"/>
    <limit lower="-3" upper="3" effort="10" velocity="2"/>
  </joint>
  <link name="link3">
    <inertial>
      <origin xyz="0.05 0 0"/>
      <mass value="0.5"/>
      <inertia ixx="0.0005" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/>
    </inertial>
  </link>
  <joint name="slide" type="prismatic">
    <parent link="link2"/>
    <child link="link3"/>
    <origin xyz="0.2 0 0"/>
    <axis xyz="2 0 0"/>
    <limit lower="-0.1" upper="0.3" effort="10" velocity="1"/>
  </joint>
</robot>
