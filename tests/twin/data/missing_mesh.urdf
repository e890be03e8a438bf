<?xml version="1.0"?>
<robot name="missing_mesh">
  <link name="base">
    <collision>
      <geometry><mesh filename="meshes/no_such_mesh.stl"/></geometry>
    </collision>
  </link>
</robot>
