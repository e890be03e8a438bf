<?xml version="1.0"?>
<!-- One link per mesh format; a package:// mesh (found through this file's folder) with a scale. -->
<robot name="meshes">
  <link name="stl">
    <collision>
      <origin xyz="0 0 1" rpy="0 0 0"/>
      <geometry><mesh filename="package://pkg/meshes/cube.stl" scale="0.1 0.2 0.3"/></geometry>
    </collision>
  </link>
  <joint name="stl_obj" type="fixed"><parent link="stl"/><child link="obj"/></joint>
  <link name="obj">
    <collision>
      <geometry><mesh filename="meshes/cube_with_centre.obj"/></geometry>
    </collision>
  </link>
  <joint name="stl_dae" type="fixed"><parent link="stl"/><child link="dae"/></joint>
  <link name="dae">
    <collision>
      <geometry><mesh filename="meshes/tetra_cm_zup.dae"/></geometry>
    </collision>
  </link>
</robot>
