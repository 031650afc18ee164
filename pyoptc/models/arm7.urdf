<?xml version="1.0"?>
<!-- A generic 7-DOF anthropomorphic arm shipped with pyoptc (pyoptc.models.path("arm7")).
     Shoulder (yaw, pitch, roll), elbow (pitch), wrist (roll, pitch, roll); z up, the arm points
     straight up at q = 0: shoulder at 0.34 m, upper arm 0.40 m, forearm 0.40 m, wrist to tool 0.13 m.
     Proportions and joint limits are those of a typical 7-kg-payload collaborative arm.
     Inertias: every link is a solid cylinder of mass m, radius r and length L along its z axis,
     centre of mass at L/2:  Ixx = Iyy = m (3 r^2 + L^2) / 12,  Izz = m r^2 / 2  (about the centre
     of mass). (name, L, r, m): base (0.15, 0.10, 5.0), link1 (0.19, 0.07, 4.0),
     link2 (0.21, 0.07, 4.0), link3 (0.19, 0.06, 3.0), link4 (0.21, 0.06, 2.7),
     link5 (0.19, 0.05, 1.7), link6 (0.08, 0.05, 1.8), link7 (0.05, 0.04, 0.3). -->
<robot name="arm7">
  <link name="base_link">
    <inertial><origin xyz="0 0 0.075"/><mass value="5.0"/><inertia ixx="0.021875" ixy="0" ixz="0" iyy="0.021875" iyz="0" izz="0.025"/></inertial>
  </link>
  <joint name="joint1" type="revolute">
    <parent link="base_link"/><child link="link1"/>
    <origin xyz="0 0 0.15"/><axis xyz="0 0 1"/>
    <limit lower="-2.96" upper="2.96" effort="176" velocity="1.71"/>
  </joint>
  <link name="link1">
    <inertial><origin xyz="0 0 0.095"/><mass value="4"/><inertia ixx="0.0169333" ixy="0" ixz="0" iyy="0.0169333" iyz="0" izz="0.0098"/></inertial>
  </link>
  <joint name="joint2" type="revolute">
    <parent link="link1"/><child link="link2"/>
    <origin xyz="0 0 0.19"/><axis xyz="0 1 0"/>
    <limit lower="-2.09" upper="2.09" effort="176" velocity="1.71"/>
  </joint>
  <link name="link2">
    <inertial><origin xyz="0 0 0.105"/><mass value="4"/><inertia ixx="0.0196" ixy="0" ixz="0" iyy="0.0196" iyz="0" izz="0.0098"/></inertial>
  </link>
  <joint name="joint3" type="revolute">
    <parent link="link2"/><child link="link3"/>
    <origin xyz="0 0 0.21"/><axis xyz="0 0 1"/>
    <limit lower="-2.96" upper="2.96" effort="110" velocity="1.75"/>
  </joint>
  <link name="link3">
    <inertial><origin xyz="0 0 0.095"/><mass value="3"/><inertia ixx="0.011725" ixy="0" ixz="0" iyy="0.011725" iyz="0" izz="0.0054"/></inertial>
  </link>
  <joint name="joint4" type="revolute">
    <parent link="link3"/><child link="link4"/>
    <origin xyz="0 0 0.19"/><axis xyz="0 1 0"/>
    <limit lower="-2.09" upper="2.09" effort="110" velocity="2.27"/>
  </joint>
  <link name="link4">
    <inertial><origin xyz="0 0 0.105"/><mass value="2.7"/><inertia ixx="0.0123525" ixy="0" ixz="0" iyy="0.0123525" iyz="0" izz="0.00486"/></inertial>
  </link>
  <joint name="joint5" type="revolute">
    <parent link="link4"/><child link="link5"/>
    <origin xyz="0 0 0.21"/><axis xyz="0 0 1"/>
    <limit lower="-2.96" upper="2.96" effort="110" velocity="2.44"/>
  </joint>
  <link name="link5">
    <inertial><origin xyz="0 0 0.095"/><mass value="1.7"/><inertia ixx="0.00617667" ixy="0" ixz="0" iyy="0.00617667" iyz="0" izz="0.002125"/></inertial>
  </link>
  <joint name="joint6" type="revolute">
    <parent link="link5"/><child link="link6"/>
    <origin xyz="0 0 0.19"/><axis xyz="0 1 0"/>
    <limit lower="-2.09" upper="2.09" effort="40" velocity="3.14"/>
  </joint>
  <link name="link6">
    <inertial><origin xyz="0 0 0.04"/><mass value="1.8"/><inertia ixx="0.002085" ixy="0" ixz="0" iyy="0.002085" iyz="0" izz="0.00225"/></inertial>
  </link>
  <joint name="joint7" type="revolute">
    <parent link="link6"/><child link="link7"/>
    <origin xyz="0 0 0.08"/><axis xyz="0 0 1"/>
    <limit lower="-3.05" upper="3.05" effort="40" velocity="3.14"/>
  </joint>
  <link name="link7">
    <inertial><origin xyz="0 0 0.025"/><mass value="0.3"/><inertia ixx="0.0001825" ixy="0" ixz="0" iyy="0.0001825" iyz="0" izz="0.00024"/></inertial>
  </link>
  <joint name="tool_joint" type="fixed">
    <parent link="link7"/><child link="tool"/>
    <origin xyz="0 0 0.05"/>
  </joint>
  <link name="tool"/>
</robot>
