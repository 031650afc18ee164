<?xml version="1.0"?>
<!-- pybullet_data-style: a <cdf> collision geometry and a mesh scale of 4 numbers -->
<robot name="concave_box">
  <link name="base">
    <inertial>
      <mass value="0"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/>
    </inertial>
  </link>
  <joint name="slide" type="prismatic">
    <parent link="base"/><child link="box"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1" upper="1" effort="10" velocity="1"/>
  </joint>
  <link name="box">
    <inertial>
      <origin xyz="0.1 0 0"/>
      <mass value="2.0"/>
      <inertia ixx="0.1" ixy="0" ixz="0" iyy="0.2" iyz="0" izz="0.25"/>
    </inertial>
    <visual>
      <geometry><mesh filename="concave_box.obj" scale="0.1 0.1 0.1 1"/></geometry>
    </visual>
    <collision concave="yes">
      <geometry><cdf filename="concave_box.cdf"/></geometry>
    </collision>
  </link>
  <joint name="hinge" type="revolute">
    <parent link="box"/><child link="lid"/>
    <origin xyz="0 0 0.2" rpy="0 0.3 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1" upper="1" effort="10" velocity="1"/>
  </joint>
  <link name="lid">
    <inertial>
      <origin xyz="0 0 0.05"/>
      <mass value="0.5"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.015"/>
    </inertial>
    <visual><geometry><box size="0.2 0.2 0.01"/></geometry><material name="undefined_color"/></visual>
  </link>
</robot>
