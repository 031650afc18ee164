<?xml version="1.0"?>
<!-- Valid but odd: a vertical prismatic joint carrying a pendulum. -->
<robot name="odd_prismatic">
  <link name="base_link">
    <inertial>
      <mass value="10.0"/>
      <inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/>
    </inertial>
  </link>
  <link name="carriage">
    <inertial>
      <origin xyz="0 0 0.02"/>
      <mass value="2.0"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/>
    </inertial>
  </link>
  <joint name="slider" type="prismatic">
    <parent link="base_link"/>
    <child link="carriage"/>
    <origin xyz="0 0 0.5"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.5" upper="0.5" effort="200" velocity="1.5"/>
  </joint>
  <link name="pendulum">
    <inertial>
      <origin xyz="0 0 -0.3"/>
      <mass value="0.5"/>
      <inertia ixx="0.004" ixy="0" ixz="0" iyy="0.004" iyz="0" izz="0.0001"/>
    </inertial>
  </link>
  <joint name="pivot" type="revolute">
    <parent link="carriage"/>
    <child link="pendulum"/>
    <origin xyz="0.1 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-3.1" upper="3.1" effort="5" velocity="6"/>
  </joint>
  <link name="slider2_link">
    <inertial>
      <origin xyz="0.01 0 0"/>
      <mass value="0.2"/>
      <inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.0001" iyz="0" izz="0.0001"/>
    </inertial>
  </link>
  <joint name="slider2" type="prismatic">
    <parent link="pendulum"/>
    <child link="slider2_link"/>
    <origin xyz="0 0 -0.6" rpy="0.4 0.2 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.2" upper="0.2" effort="20" velocity="1"/>
  </joint>
</robot>
