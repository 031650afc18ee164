<?xml version="1.0"?>
<!-- Craig's planar two-link arm (Introduction to Robotics, 3rd ed., section 6.7) standing in
     the vertical x-z plane: links of 1.0 m and 0.8 m, rods of 2.0 kg and 1.5 kg (center of
     mass at mid-length, small radial inertia), revolute joints about -y so that positive
     angles lift the arm against the default gravity [0, 0, -9.81]. q = 0: arm horizontal
     along +x. The frame "tool" is at the tip. -->
<robot name="two_link_arm">
  <link name="base"/>
  <joint name="shoulder" type="revolute">
    <parent link="base"/>
    <child link="upper_arm"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-3.1416" upper="3.1416" effort="60" velocity="6"/>
    <dynamics damping="0.1" friction="0.05"/>
  </joint>
  <link name="upper_arm">
    <inertial>
      <origin xyz="0.5 0 0"/>
      <mass value="2.0"/>
      <inertia ixx="0.0005" ixy="0" ixz="0" iyy="0.1669" iyz="0" izz="0.1669"/>
    </inertial>
  </link>
  <joint name="elbow" type="revolute">
    <parent link="upper_arm"/>
    <child link="forearm"/>
    <origin xyz="1.0 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-2.8" upper="2.8" effort="30" velocity="8"/>
    <dynamics damping="0.05" friction="0.02"/>
  </joint>
  <link name="forearm">
    <inertial>
      <origin xyz="0.4 0 0"/>
      <mass value="1.5"/>
      <inertia ixx="0.0003" ixy="0" ixz="0" iyy="0.0801" iyz="0" izz="0.0801"/>
    </inertial>
  </link>
  <joint name="forearm_to_tool" type="fixed">
    <parent link="forearm"/>
    <child link="tool"/>
    <origin xyz="0.8 0 0"/>
  </joint>
  <link name="tool"/>
</robot>
