<?xml version="1.0"?>
<!-- Valid but odd: <inertial> origins with rpy rotations and full (off-diagonal) inertia tensors. -->
<robot name="odd_inertial_rpy">
  <link name="base_link">
    <inertial>
      <origin xyz="0 0 0.1" rpy="0.2 0.1 -0.3"/>
      <mass value="2.0"/>
      <inertia ixx="0.03" ixy="0.001" ixz="-0.002" iyy="0.04" iyz="0.003" izz="0.05"/>
    </inertial>
  </link>
  <link name="link1">
    <inertial>
      <origin xyz="0.1 0.02 -0.03" rpy="0.3 -0.5 1.1"/>
      <mass value="1.5"/>
      <inertia ixx="0.004" ixy="0.0005" ixz="0.0002" iyy="0.02" iyz="-0.0007" izz="0.021"/>
    </inertial>
  </link>
  <joint name="joint1" type="revolute">
    <parent link="base_link"/>
    <child link="link1"/>
    <origin xyz="0 0 0.2"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="20" velocity="2"/>
  </joint>
  <link name="link2">
    <inertial>
      <origin xyz="0.12 -0.01 0.02" rpy="-1.2 0.4 2.0"/>
      <mass value="0.9"/>
      <inertia ixx="0.002" ixy="-0.0003" ixz="0.0001" iyy="0.011" iyz="0.0002" izz="0.0105"/>
    </inertial>
  </link>
  <joint name="joint2" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0.25 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-3" upper="3" effort="20" velocity="2"/>
  </joint>
  <link name="link3">
    <inertial>
      <origin xyz="0.05 0.05 0.05" rpy="1.5707963267948966 0 0.7"/>
      <mass value="0.4"/>
      <inertia ixx="0.0006" ixy="0" ixz="0" iyy="0.0009" iyz="0" izz="0.0011"/>
    </inertial>
  </link>
  <joint name="joint3" type="revolute">
    <parent link="link2"/>
    <child link="link3"/>
    <origin xyz="0.2 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3" upper="3" effort="20" velocity="2"/>
  </joint>
</robot>
