<robot name="tree">
  <link name="root"><inertial><mass value="2"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>
  <link name="a"><inertial><origin xyz="0 0.1 0"/><mass value="1"/><inertia ixx="0.02" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.02"/></inertial><visual><geometry><box size="0.1 0.1 0.1"/></geometry></visual></link>
  <link name="b"><inertial><mass value="1"/><inertia ixx="0.02" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.02"/></inertial><collision><geometry><cylinder radius="0.1" length="0.2"/></geometry></collision></link>
  <link name="c"><inertial><mass value="0.1"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial></link>
  <joint name="ja" type="continuous"><parent link="root"/><child link="a"/><axis xyz="0 1 0"/></joint>
  <joint name="jb" type="revolute"><parent link="root"/><child link="b"/><origin xyz="0 0 1"/><axis xyz="0.6 0.8 0"/><limit lower="-1" upper="1" effort="10" velocity="1"/></joint>
  <joint name="jc" type="revolute"><parent link="b"/><child link="c"/><origin rpy="1.57 0 0"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="10" velocity="1"/><mimic joint="jb"/></joint>
</robot>
