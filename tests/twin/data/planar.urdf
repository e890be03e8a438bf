<?xml version="1.0"?>
<!-- Two planar joints: normal z (moves in x, y of J) and normal x (J's z turned onto x). -->
<robot name="planar">
  <link name="world"/>
  <joint name="table" type="planar">
    <parent link="world"/>
    <child link="puck"/>
    <origin xyz="1 2 0" rpy="0 0 1.5707963267948966"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2" upper="2" effort="1" velocity="0.7"/>
  </joint>
  <link name="puck"/>
  <joint name="wall" type="planar">
    <parent link="world"/>
    <child link="magnet"/>
    <axis xyz="1 0 0"/>
  </joint>
  <link name="magnet"/>
</robot>
