<?xml version="1.0"?>
<!-- A box of 10 x 6 x 4 cm that moves freely in x, y, z and turns about z and x: the screen's
     narrow phase measured against distances computed by hand (screen_test.cc). -->
<robot name="probe">
  <link name="base_frame"/>
  <link name="px"/>
  <link name="py"/>
  <link name="pz"/>
  <link name="yaw"/>
  <link name="probe">
    <collision><geometry><box size="0.10 0.06 0.04"/></geometry></collision>
  </link>
  <joint name="x" type="prismatic">
    <parent link="base_frame"/><child link="px"/><axis xyz="1 0 0"/>
    <limit lower="-2" upper="2" effort="100" velocity="1"/>
  </joint>
  <joint name="y" type="prismatic">
    <parent link="px"/><child link="py"/><axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" effort="100" velocity="1"/>
  </joint>
  <joint name="z" type="prismatic">
    <parent link="py"/><child link="pz"/><axis xyz="0 0 1"/>
    <limit lower="-2" upper="2" effort="100" velocity="1"/>
  </joint>
  <joint name="turn_z" type="revolute">
    <parent link="pz"/><child link="yaw"/><axis xyz="0 0 1"/>
    <limit lower="-3.2" upper="3.2" effort="100" velocity="1"/>
  </joint>
  <joint name="turn_x" type="revolute">
    <parent link="yaw"/><child link="probe"/><axis xyz="1 0 0"/>
    <limit lower="-3.2" upper="3.2" effort="100" velocity="1"/>
  </joint>
</robot>
