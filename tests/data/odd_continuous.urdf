<?xml version="1.0"?>
<!-- Valid but odd: continuous joints (no limits), mixed with a revolute joint. -->
<robot name="odd_continuous">
  <link name="base_link">
    <inertial>
      <mass value="4.0"/>
      <inertia ixx="0.05" ixy="0" ixz="0" iyy="0.05" iyz="0" izz="0.05"/>
    </inertial>
  </link>
  <link name="wheel">
    <inertial>
      <origin xyz="0.03 0 0.01"/>
      <mass value="1.0"/>
      <inertia ixx="0.004" ixy="0" ixz="0" iyy="0.007" iyz="0" izz="0.004"/>
    </inertial>
  </link>
  <joint name="wheel_joint" type="continuous">
    <parent link="base_link"/>
    <child link="wheel"/>
    <origin xyz="0 0.2 0" rpy="0 0 0.3"/>
    <axis xyz="0 1 0"/>
  </joint>
  <link name="arm">
    <inertial>
      <origin xyz="0.2 0 0"/>
      <mass value="0.6"/>
      <inertia ixx="0.0005" ixy="0" ixz="0" iyy="0.008" iyz="0" izz="0.008"/>
    </inertial>
  </link>
  <joint name="arm_joint" type="revolute">
    <parent link="wheel"/>
    <child link="arm"/>
    <origin xyz="0.1 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.5" upper="1.5" effort="10" velocity="2"/>
  </joint>
  <link name="spinner">
    <inertial>
      <origin xyz="0 0.02 0.05"/>
      <mass value="0.3"/>
      <inertia ixx="0.0003" ixy="0" ixz="0" iyy="0.0003" iyz="0" izz="0.0002"/>
    </inertial>
  </link>
  <joint name="spinner_joint" type="continuous">
    <parent link="arm"/>
    <child link="spinner"/>
    <origin xyz="0.4 0 0"/>
    <axis xyz="1 0 0"/>
  </joint>
</robot>
