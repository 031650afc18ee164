<?xml version="1.0"?>
<!-- Valid but odd: a mimic joint. pyoptc ignores <mimic>: both are independent coordinates. -->
<robot name="odd_mimic">
  <link name="palm">
    <inertial>
      <mass value="0.5"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/>
    </inertial>
  </link>
  <link name="finger_left">
    <inertial>
      <origin xyz="0 0.01 0.04"/>
      <mass value="0.1"/>
      <inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.0001" iyz="0" izz="0.00002"/>
    </inertial>
  </link>
  <joint name="finger_left_joint" type="revolute">
    <parent link="palm"/>
    <child link="finger_left"/>
    <origin xyz="0 0.03 0.05"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1" upper="1" effort="2" velocity="1"/>
  </joint>
  <link name="finger_right">
    <inertial>
      <origin xyz="0 -0.01 0.04"/>
      <mass value="0.12"/>
      <inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.0001" iyz="0" izz="0.00002"/>
    </inertial>
  </link>
  <joint name="finger_right_joint" type="revolute">
    <parent link="palm"/>
    <child link="finger_right"/>
    <origin xyz="0 -0.03 0.05"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1" upper="1" effort="2" velocity="1"/>
    <mimic joint="finger_left_joint" multiplier="-1" offset="0.1"/>
  </joint>
</robot>
