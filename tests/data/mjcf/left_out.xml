<!-- What pyoptc leaves out, each with a warning naming it: a tendon (and an actuator through it), an
     equality constraint, a flex body, joint springs, gravity compensation, fluid forces. -->
<mujoco model="left_out">
  <option density="1.2" viscosity="1e-5"/>
  <worldbody>
    <body name="a" pos="0 0 1" gravcomp="1">
      <joint name="j1" type="hinge" axis="0 1 0" stiffness="5"/>
      <geom type="capsule" fromto="0 0 0 0.3 0 0" size="0.03"/>
      <site name="s1" pos="0.3 0 0"/>
      <body name="b" pos="0.3 0 0">
        <joint name="j2" type="hinge" axis="0 1 0"/>
        <geom type="capsule" fromto="0 0 0 0.3 0 0" size="0.03"/>
        <site name="s2" pos="0.3 0 0"/>
      </body>
    </body>
    <flexcomp name="cloth" type="grid" count="3 3 1" spacing="0.05 0.05 0.05" dim="2" pos="1 0 1"
              radius="0.01"/>
  </worldbody>
  <tendon>
    <spatial name="cable"><site site="s1"/><site site="s2"/></spatial>
  </tendon>
  <equality>
    <joint name="couple" joint1="j1" joint2="j2" polycoef="0 1 0 0 0"/>
  </equality>
  <actuator>
    <motor name="pull" tendon="cable" gear="1"/>
    <motor joint="j1" gear="5"/>
  </actuator>
</mujoco>
