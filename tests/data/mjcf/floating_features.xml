<!-- A floating body (free joint, posed away from the origin) with legs: several joints in one body,
     ref, armature, a site, and a static body beside it (left out, with a warning). -->
<mujoco model="floating_features">
  <option gravity="0 0 -9.81"/>
  <default>
    <joint armature="0.01" damping="0.1" range="-60 60"/>
    <geom density="500"/>
  </default>
  <worldbody>
    <body name="pedestal" pos="2 0 0"><geom type="box" size="0.1 0.1 0.1"/></body>
    <body name="torso" pos="0.1 -0.2 0.8" quat="0.95 0.1 -0.2 0.2">
      <freejoint name="root"/>
      <geom type="box" size="0.2 0.1 0.05"/>
      <site name="imu" pos="0 0 0.05"/>
      <body name="left_leg" pos="0 0.1 -0.05">
        <joint name="l_hip_x" type="hinge" axis="1 0 0" pos="0 0 0.01"/>
        <joint name="l_hip_y" type="hinge" axis="0 1 0" ref="10"/>
        <geom type="capsule" fromto="0 0 0 0 0 -0.3" size="0.03"/>
        <body name="left_shin" pos="0 0 -0.3">
          <joint name="l_knee" type="hinge" axis="0 1 0" ref="-20"/>
          <geom type="capsule" fromto="0 0 0 0 0 -0.3" size="0.025"/>
          <site name="left_foot" pos="0 0 -0.3"/>
        </body>
      </body>
      <body name="right_leg" pos="0 -0.1 -0.05">
        <joint name="r_hip" type="hinge" axis="0.1 1 0"/>
        <joint name="r_extend" type="slide" axis="0 0 -1" ref="0.01" range="-0.05 0.05"/>
        <geom type="capsule" fromto="0 0 0 0 0 -0.5" size="0.03"/>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor joint="l_hip_x" gear="40" ctrlrange="-1 1"/>
    <motor joint="l_hip_y" gear="40" ctrlrange="-1 1"/>
    <motor joint="l_knee" gear="60" ctrlrange="-1 1"/>
    <motor joint="r_hip" gear="40" ctrlrange="-1 1"/>
    <motor joint="r_extend" gear="100" ctrlrange="-1 1"/>
  </actuator>
</mujoco>
