<?xml version="1.0"?>
<robot name="unknown_package">
  <link name="base">
    <collision>
      <geometry><mesh filename="package://no_such_package/meshes/cube.stl"/></geometry>
    </collision>
  </link>
</robot>
