<?xml version="1.0"?>
<robot name="bad_joint_type">
  <link name="base"/>
  <link name="ball"/>
  <joint name="shoulder" type="ball">
    <parent link="base"/>
    <child link="ball"/>
  </joint>
</robot>
