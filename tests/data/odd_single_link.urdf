<?xml version="1.0"?>
<!-- Valid but odd: a single link, no joints at all (nq = nv = 0). -->
<robot name="odd_single_link">
  <link name="only_link">
    <inertial>
      <origin xyz="0.1 0.2 0.3" rpy="0 0 0"/>
      <mass value="2.5"/>
      <inertia ixx="0.1" ixy="0" ixz="0" iyy="0.2" iyz="0" izz="0.25"/>
    </inertial>
  </link>
</robot>
