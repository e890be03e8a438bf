<?xml version="1.0"?>
<robot name="unreadable_mesh">
  <link name="base">
    <collision>
      <geometry><mesh filename="meshes/not_a_mesh.stl"/></geometry>
    </collision>
  </link>
</robot>
