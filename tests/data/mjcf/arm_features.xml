<!-- A fixed-base arm exercising what Model.from_mjcf reads: joint anchors off the body origin, ref on a
     hinge and a slide, a tilted axis, three joints in one body, full inertias (fullinertia) and inertias
     from geoms, armature, damping, frictionloss, ranges in degrees, motors (gear x ctrlrange), a
     position actuator with a forcerange, an unactuated joint, a joint actuatorfrcrange, sites. -->
<mujoco model="arm_features">
  <compiler angle="degree" inertiafromgeom="auto"/>
  <option gravity="0.3 -0.2 -9.7"/>
  <default>
    <joint armature="0.02" damping="0.3" frictionloss="0.1"/>
    <geom density="800"/>
  </default>
  <worldbody>
    <geom name="floor" type="plane" size="2 2 0.1"/>
    <body name="base" pos="0 0 0.1">
      <geom type="cylinder" size="0.06 0.05"/>
      <body name="shoulder" pos="0.01 0.02 0.1" quat="0.9 0.1 0.2 0.3">
        <joint name="pan" type="hinge" axis="0 0 1" pos="0.02 0 -0.03" range="-170 170"/>
        <inertial pos="0.01 0 0.05" mass="1.3" fullinertia="0.011 0.012 0.009 0.001 -0.0005 0.0007"/>
        <body name="upper" pos="0 0 0.12" euler="10 -20 30">
          <joint name="lift" type="hinge" axis="0.3 1 0.1" pos="0 0 0.01" ref="25" range="-90 120"/>
          <geom type="capsule" fromto="0 0 0 0.3 0 0" size="0.04"/>
          <body name="wrist" pos="0.3 0 0">
            <joint name="w_slide" type="slide" axis="1 0 0" ref="0.02" range="-0.05 0.1" armature="0.1"/>
            <joint name="w_roll" type="hinge" axis="1 0 0" pos="0.01 0 0"/>
            <joint name="w_pitch" type="hinge" axis="0 1 0" pos="0.02 0.01 0" ref="-15" damping="0"
                   actuatorfrcrange="-4 4"/>
            <geom type="box" size="0.03 0.02 0.02"/>
            <site name="tool" pos="0.05 0 0" quat="0 1 0 0"/>
            <body name="passive_tip" pos="0.06 0 0">
              <joint name="tip" type="hinge" axis="0 0 1"/>
              <geom type="sphere" size="0.02"/>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor joint="pan" gear="50" ctrlrange="-1 1"/>
    <motor joint="lift" gear="-30" ctrlrange="-2 2"/>
    <position joint="w_slide" kp="100" forcerange="-20 20"/>
    <motor joint="w_roll" gear="2" ctrllimited="false"/>
    <motor joint="w_pitch" gear="10" ctrlrange="-1 1"/>
  </actuator>
</mujoco>
