<?xml version="1.0"?>
<!-- Valid but odd: links without <inertial> (massless) attached by fixed joints,
     including a massless link in the middle of the chain that carries a movable joint. -->
<robot name="odd_massless_fixed">
  <link name="base_link">
    <inertial>
      <origin xyz="0 0 0.05"/>
      <mass value="3.0"/>
      <inertia ixx="0.02" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.03"/>
    </inertial>
  </link>
  <link name="mount"/>
  <joint name="mount_joint" type="fixed">
    <parent link="base_link"/>
    <child link="mount"/>
    <origin xyz="0.05 0 0.2" rpy="0 0 0.5"/>
  </joint>
  <link name="arm">
    <inertial>
      <origin xyz="0.2 0 0"/>
      <mass value="1.2"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.016" iyz="0" izz="0.016"/>
    </inertial>
  </link>
  <joint name="shoulder" type="revolute">
    <parent link="mount"/>
    <child link="arm"/>
    <origin xyz="0 0 0.05"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" effort="50" velocity="3"/>
  </joint>
  <link name="tool_frame"/>
  <joint name="tool_joint" type="fixed">
    <parent link="arm"/>
    <child link="tool_frame"/>
    <origin xyz="0.4 0 0" rpy="0.3 0 0"/>
  </joint>
  <link name="sensor"/>
  <joint name="sensor_joint" type="fixed">
    <parent link="tool_frame"/>
    <child link="sensor"/>
    <origin xyz="0 0.05 0"/>
  </joint>
  <link name="forearm">
    <inertial>
      <origin xyz="0.15 0 0"/>
      <mass value="0.8"/>
      <inertia ixx="0.0008" ixy="0" ixz="0" iyy="0.006" iyz="0" izz="0.006"/>
    </inertial>
  </link>
  <joint name="elbow" type="revolute">
    <parent link="tool_frame"/>
    <child link="forearm"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.5" upper="2.5" effort="30" velocity="4"/>
  </joint>
  <link name="tip"/>
  <joint name="tip_joint" type="fixed">
    <parent link="forearm"/>
    <child link="tip"/>
    <origin xyz="0.3 0 0"/>
  </joint>
</robot>
