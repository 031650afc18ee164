<robot name=" ">
  <link name="base" />
  <joint name="" type="revolute">
    <parent link="base" />
    <child link="upper_arm" />
    <limit upper="1e-12" effort="60" velocity="6" />
    </joint>
  <link name="upper_arm">
    </link>
  <joint name="NaN" type="fixed">
    <parent link="upper_arm" />
    <child link="forearm" />
    <origin xyz="-1e308 0 0" />
    </joint>
  <link name="forearm">
    </link>
  <joint name="+" type="fixed">
    <parent link="forearm" />
    <child link="tool" />
    </joint>
  <link name="tool" />
</robot>