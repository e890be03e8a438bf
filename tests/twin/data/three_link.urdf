<?xml version="1.0"?>
<!-- A prismatic, a revolute and a fixed joint with turned origins, for hand-computed FK. -->
<robot name="three_link">
  <link name="base"/>
  <joint name="slide" type="prismatic">
    <parent link="base"/>
    <child link="carriage"/>
    <origin xyz="0.1 0.2 0.3" rpy="0 0 1.5707963267948966"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1" upper="1" effort="10" velocity="0.5"/>
  </joint>
  <link name="carriage">
    <collision>
      <origin xyz="0 0 0.05" rpy="0 0 0"/>
      <geometry><box size="0.2 0.1 0.1"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 0 0.3" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.02" length="0.5"/></geometry>
    </collision>
  </link>
  <joint name="hinge" type="revolute">
    <parent link="carriage"/>
    <child link="arm"/>
    <origin xyz="0 0 0.5" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 2"/>
    <limit lower="0.2" upper="3" effort="10" velocity="1.5"/>
  </joint>
  <link name="arm">
    <collision>
      <origin xyz="0.2 0 0"/>
      <geometry><box size="0.4 0.03 0.03"/></geometry>
    </collision>
  </link>
  <joint name="tool_mount" type="fixed">
    <parent link="arm"/>
    <child link="tool"/>
    <origin xyz="0.4 0 0" rpy="0 0 0"/>
  </joint>
  <link name="tool">
    <collision>
      <geometry><sphere radius="0.03"/></geometry>
    </collision>
  </link>
  <joint name="spin" type="continuous">
    <parent link="base"/>
    <child link="turntable"/>
    <origin xyz="-0.5 0 0"/>
    <axis xyz="0 0 1"/>
  </joint>
  <link name="turntable"/>
</robot>
