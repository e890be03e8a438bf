<?xml version="1.0" encoding="utf-8"?>
<!-- Written for robot_model_test in the style of Hello Robot's exported stretch_description (not a
     copy of it, and its numbers are made up): a SolidWorks-exporter layout with <inertial>,
     <visual> meshes that do not exist (only collisions are read), materials, <gazebo> and
     <transmission> elements, velocity="0" limits, a turned mast frame, the arm as four prismatic
     joints joint_arm_l3..l0, several <collision> elements per link and scaled package:// meshes
     found through this file's parent folder (the package 'pkg'). -->
<robot name="hello_style">
  <material name="aluminium"><color rgba="0.8 0.8 0.8 1"/></material>
  <link name="base_link">
    <inertial>
      <origin xyz="-0.1 0 0.1" rpy="0 0 0"/>
      <mass value="17"/>
      <inertia ixx="0.1" ixy="0" ixz="0" iyy="0.2" iyz="0" izz="0.3"/>
    </inertial>
    <visual>
      <geometry><mesh filename="package://pkg/meshes/base_link_visual_not_shipped.STL"/></geometry>
      <material name="aluminium"/>
    </visual>
    <collision>
      <origin xyz="-0.114 0 0.0855" rpy="0 0 0"/>
      <geometry><mesh filename="package://pkg/meshes/CUBE_UPPER.STL" scale="0.345 0.36 0.171"/></geometry>
    </collision>
    <collision>
      <origin xyz="-0.245 0 0.032" rpy="0 0 0"/>
      <geometry><sphere radius="0.032"/></geometry>
    </collision>
  </link>
  <joint name="joint_right_wheel" type="continuous">
    <origin xyz="0 -0.17 0.0508" rpy="-1.5708 0 0"/>
    <parent link="base_link"/>
    <child link="link_right_wheel"/>
    <axis xyz="0 0 1"/>
    <limit effort="0" velocity="0"/>
  </joint>
  <link name="link_right_wheel">
    <collision><geometry><cylinder radius="0.0508" length="0.02"/></geometry></collision>
  </link>
  <joint name="joint_left_wheel" type="continuous">
    <origin xyz="0 0.17 0.0508" rpy="-1.5708 0 0"/>
    <parent link="base_link"/>
    <child link="link_left_wheel"/>
    <axis xyz="0 0 1"/>
    <limit effort="0" velocity="0"/>
  </joint>
  <link name="link_left_wheel">
    <collision><geometry><cylinder radius="0.0508" length="0.02"/></geometry></collision>
  </link>
  <joint name="joint_mast" type="fixed">
    <origin xyz="-0.067 0.135 0.0284" rpy="1.5707963267948966 0 0"/>
    <parent link="base_link"/>
    <child link="link_mast"/>
  </joint>
  <link name="link_mast">
    <collision>
      <origin xyz="0 0.7075 0" rpy="0 0 0"/>
      <geometry><mesh filename="package://pkg/meshes/cube.stl" scale="0.038 1.285 0.1"/></geometry>
    </collision>
  </link>
  <joint name="joint_lift" type="prismatic">
    <origin xyz="-0.037 0.167 0" rpy="-1.5707963267948966 0 0"/>
    <parent link="link_mast"/>
    <child link="link_lift"/>
    <axis xyz="0 0 1"/>
    <limit lower="0" upper="1.1" effort="100" velocity="1"/>
  </joint>
  <link name="link_lift">
    <collision><geometry><box size="0.06 0.14 0.1"/></geometry></collision>
  </link>
  <joint name="joint_arm_l4" type="fixed">
    <origin xyz="-0.03 -0.27 0.025" rpy="0 0 0"/>
    <parent link="link_lift"/>
    <child link="link_arm_l4"/>
  </joint>
  <link name="link_arm_l4">
    <collision><geometry><box size="0.075 0.2225 0.075"/></geometry></collision>
  </link>
  <joint name="joint_arm_l3" type="prismatic">
    <parent link="link_arm_l4"/>
    <child link="link_arm_l3"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="0.13" effort="100" velocity="1"/>
  </joint>
  <link name="link_arm_l3">
    <collision><geometry><box size="0.07 0.2225 0.07"/></geometry></collision>
  </link>
  <joint name="joint_arm_l2" type="prismatic">
    <parent link="link_arm_l3"/>
    <child link="link_arm_l2"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="0.13" effort="100" velocity="1"/>
  </joint>
  <link name="link_arm_l2">
    <collision><geometry><box size="0.065 0.2225 0.065"/></geometry></collision>
  </link>
  <joint name="joint_arm_l1" type="prismatic">
    <parent link="link_arm_l2"/>
    <child link="link_arm_l1"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="0.13" effort="100" velocity="1"/>
  </joint>
  <link name="link_arm_l1">
    <collision><geometry><box size="0.06 0.2225 0.06"/></geometry></collision>
  </link>
  <joint name="joint_arm_l0" type="prismatic">
    <parent link="link_arm_l1"/>
    <child link="link_arm_l0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="0.13" effort="100" velocity="1"/>
  </joint>
  <link name="link_arm_l0">
    <collision><geometry><box size="0.055 0.2225 0.055"/></geometry></collision>
  </link>
  <joint name="joint_wrist_yaw" type="revolute">
    <origin xyz="0.083 -0.031 0" rpy="0 0 0"/>
    <parent link="link_arm_l0"/>
    <child link="link_wrist_yaw"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.75" upper="4" effort="100" velocity="1"/>
  </joint>
  <link name="link_wrist_yaw"/>
  <gazebo reference="link_wrist_yaw"><material>Gazebo/Grey</material></gazebo>
  <transmission name="wrist_yaw_transmission">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="joint_wrist_yaw"><hardwareInterface>EffortJointInterface</hardwareInterface></joint>
    <actuator name="wrist_yaw_motor"><mechanicalReduction>1</mechanicalReduction></actuator>
  </transmission>
</robot>
