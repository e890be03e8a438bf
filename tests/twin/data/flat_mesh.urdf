<?xml version="1.0"?>
<robot name="flat_mesh">
  <link name="base">
    <collision>
      <geometry><mesh filename="meshes/flat_square.obj"/></geometry>
    </collision>
  </link>
</robot>
