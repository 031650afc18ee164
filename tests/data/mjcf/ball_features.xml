<!-- Ball joints: a free torso with ball hips off the body origin (pos), hinge knees, a ball shoulder
     with a range (a cone limit pyoptc leaves out, with a warning), armature and damping. -->
<mujoco model="ball_features">
  <default>
    <joint armature="0.02" damping="0.2"/>
    <geom density="600"/>
  </default>
  <worldbody>
    <body name="pelvis" pos="0 0 1" quat="0.98 0.1 0.1 -0.1">
      <freejoint/>
      <geom type="box" size="0.15 0.1 0.08"/>
      <body name="left_thigh" pos="0 0.1 -0.08" euler="10 5 -5">
        <joint name="left_hip" type="ball" pos="0 0 0.02"/>
        <geom type="capsule" fromto="0 0 0 0.02 0 -0.35" size="0.04"/>
        <body name="left_shin" pos="0.02 0 -0.35">
          <joint name="left_knee" type="hinge" axis="0 1 0" ref="-10"/>
          <geom type="capsule" fromto="0 0 0 0 0 -0.3" size="0.03"/>
        </body>
      </body>
      <body name="right_thigh" pos="0 -0.1 -0.08">
        <joint name="right_hip" type="ball"/>
        <joint name="right_hip_slide" type="slide" axis="0 0 1"/>
        <geom type="capsule" fromto="0 0 0 0 0 -0.35" size="0.04"/>
      </body>
      <body name="arm" pos="0 0.15 0.1">
        <joint name="shoulder" type="ball" range="0 60" pos="0.01 0 0"/>
        <geom type="capsule" fromto="0 0 0 0 0.3 0" size="0.03"/>
        <site name="hand" pos="0 0.3 0"/>
      </body>
    </body>
  </worldbody>
</mujoco>
