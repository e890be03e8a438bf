<?xml version="1.0"?>
<!--
  whirl's simplified Hello Robot Stretch (SE3, dex wrist, standard gripper) with primitive
  collision shapes. Numbers are the published Stretch specifications; README.md next to this file gives the
  source of each and lists what is assumed. Metres and radians.

  Frames. The root link base_frame is B (docs/notation.md): REP-103 (x forward, y left, z up), origin on
  the floor under the base centre, where the base stood when the episode started. The base's
  odometry is two joints from B: translate_mobile_base (along x of B) then rotate_mobile_base
  (about z). Every link frame is parallel to B when all joints are 0.

  The arm reaches out along -y of B (the robot's right). At zero wrist angles the gripper points
  straight out along the arm (-y of B) with its fingers side by side horizontally (docs/notation.md,
  Psi 9-11). Wrist sign conventions, with all frames parallel to B at zero:
    joint_wrist_yaw   axis +z: positive turns the pointing axis from -y towards +x (yaw pi/2
                      points the gripper forward, along +x of B; the stowed gripper folds back
                      over the +x side of the arm, which is why the yaw axis sits 0.083 m to +x).
    joint_wrist_pitch axis -x (of the yaw link): positive raises the fingertips, negative lowers
                      them (-1.57: pointing straight down), as the Stretch's own pitch.
    joint_wrist_roll  axis -y (of the pitch link), the pointing axis: positive is a right-handed
                      turn about the direction the gripper points.
  So R_B,gripper = Rz(base yaw + wrist yaw) * Rx(-pitch) * Ry(-roll) when the base rotation is the
  only other rotation.

  Joints without a <limit velocity> from the published table have the URDF's required effort
  attribute set to 100: whirl does not use effort.
-->
<robot name="stretch">

  <link name="base_frame"/>

  <joint name="translate_mobile_base" type="prismatic">
    <!-- Unbounded on the robot; +-10 m stands for that (URDF prismatic joints need limits). -->
    <parent link="base_frame"/>
    <child link="base_translation"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-10" upper="10" effort="100" velocity="0.3"/>
  </joint>

  <link name="base_translation"/>

  <joint name="rotate_mobile_base" type="continuous">
    <parent link="base_translation"/>
    <child link="base_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit effort="100" velocity="1.0"/>
  </joint>

  <!-- base_link: origin on the floor between the drive wheels (the centre the base turns about). -->
  <link name="base_link">
    <collision>
      <!-- x -0.2865 .. 0.0585, y -0.18 .. 0.18, z 0 .. 0.171 -->
      <origin xyz="-0.114 0 0.0855" rpy="0 0 0"/>
      <geometry><box size="0.345 0.36 0.171"/></geometry>
    </collision>
  </link>

  <joint name="joint_left_wheel" type="fixed">
    <parent link="base_link"/>
    <child link="link_left_wheel"/>
    <origin xyz="0 0.170 0.0508" rpy="0 0 0"/>
  </joint>

  <link name="link_left_wheel">
    <collision>
      <!-- diameter 0.1016, axle along y (the cylinder's z turned onto y) -->
      <origin xyz="0 0 0" rpy="-1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.0508" length="0.02"/></geometry>
    </collision>
  </link>

  <joint name="joint_right_wheel" type="fixed">
    <parent link="base_link"/>
    <child link="link_right_wheel"/>
    <origin xyz="0 -0.170 0.0508" rpy="0 0 0"/>
  </joint>

  <link name="link_right_wheel">
    <collision>
      <origin xyz="0 0 0" rpy="-1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.0508" length="0.02"/></geometry>
    </collision>
  </link>

  <joint name="joint_caster" type="fixed">
    <parent link="base_link"/>
    <child link="link_caster"/>
    <origin xyz="-0.245 0 0.032" rpy="0 0 0"/>
  </joint>

  <link name="link_caster">
    <collision>
      <geometry><sphere radius="0.032"/></geometry>
    </collision>
  </link>

  <joint name="joint_mast" type="fixed">
    <parent link="base_link"/>
    <child link="link_mast"/>
    <origin xyz="-0.067 0.135 0.0284" rpy="0 0 0"/>
  </joint>

  <!-- The mast's long axis is z here (the Hello description turns the mast frame so it is y). -->
  <link name="link_mast">
    <collision>
      <!-- 0.065 .. 1.35 m above the floor: z 0.0366 .. 1.3216 in this frame -->
      <origin xyz="0 0 0.6791" rpy="0 0 0"/>
      <geometry><box size="0.038 0.10 1.285"/></geometry>
    </collision>
  </link>

  <joint name="joint_lift" type="prismatic">
    <!-- The published (-0.037, 0.167, 0) in the mast frame whose y is vertical. At 0 the carriage
         frame is 0.1954 m above the floor, at 1.10 m it is 1.2954 m. -->
    <parent link="link_mast"/>
    <child link="link_lift"/>
    <origin xyz="-0.037 0 0.167" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="0" upper="1.10" effort="100" velocity="0.15"/>
  </joint>

  <!-- The lift carriage around the mast, above the base's top (0.171 m) at joint_lift = 0. -->
  <link name="link_lift">
    <collision>
      <origin xyz="0.0395 0 0.035" rpy="0 0 0"/>
      <geometry><box size="0.06 0.14 0.10"/></geometry>
    </collision>
  </link>

  <joint name="joint_arm_l4" type="fixed">
    <!-- link_arm_l4's frame is at the centre of the outer tube's open (-y) end. The tube runs
         0.01 m behind the mast (x) and 0.012 m above the base at joint_lift = 0 (z). -->
    <parent link="link_lift"/>
    <child link="link_arm_l4"/>
    <origin xyz="-0.03 -0.27 0.025" rpy="0 0 0"/>
  </joint>

  <link name="link_arm_l4">
    <collision>
      <origin xyz="0 0.11125 0" rpy="0 0 0"/>
      <geometry><box size="0.075 0.2225 0.075"/></geometry>
    </collision>
  </link>

  <joint name="joint_arm" type="prismatic">
    <!-- The sum of the Stretch's joint_arm_l0..l3: the innermost tube's end moves out along -y. -->
    <parent link="link_arm_l4"/>
    <child link="link_arm_l0"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="0.52" effort="100" velocity="0.4"/>
  </joint>

  <!-- link_arm_l0's frame is at the centre of the innermost tube's end. -->
  <link name="link_arm_l0">
    <collision>
      <!-- The four inner tubes as one box, 0.52 m of travel plus 0.02 m inside the outer tube
           at full extension: it covers the tubes at every extension (at small extensions it
           also covers space behind the outer tube, a conservative simplification). -->
      <origin xyz="0 0.27 0" rpy="0 0 0"/>
      <geometry><box size="0.065 0.54 0.065"/></geometry>
    </collision>
    <collision>
      <!-- The wrist mount from the tube's end to the yaw axis, 0.083 m to +x: a plate on top
           (z 0 .. 0.02), clear of the pitch housing as it turns. -->
      <origin xyz="0.0415 -0.0075 0.01" rpy="0 0 0"/>
      <geometry><box size="0.123 0.015 0.02"/></geometry>
    </collision>
  </link>

  <joint name="joint_wrist_yaw" type="revolute">
    <parent link="link_arm_l0"/>
    <child link="link_wrist_yaw"/>
    <origin xyz="0.083 -0.031 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.75" upper="4.0" effort="100" velocity="6.0"/>
  </joint>

  <link name="link_wrist_yaw">
    <collision>
      <origin xyz="0 0 -0.015" rpy="0 0 0"/>
      <geometry><box size="0.04 0.04 0.05"/></geometry>
    </collision>
  </link>

  <joint name="joint_wrist_pitch" type="revolute">
    <!-- 0.031 m below and 0.019 m out (along the pointing axis, -y) from the yaw joint. -->
    <parent link="link_wrist_yaw"/>
    <child link="link_wrist_pitch"/>
    <origin xyz="0 -0.019 -0.031" rpy="0 0 0"/>
    <axis xyz="-1 0 0"/>
    <limit lower="-1.57" upper="0.56" effort="100" velocity="3.0"/>
  </joint>

  <link name="link_wrist_pitch">
    <collision>
      <origin xyz="0 -0.01 0" rpy="0 0 0"/>
      <geometry><box size="0.06 0.03 0.036"/></geometry>
    </collision>
  </link>

  <joint name="joint_wrist_roll" type="revolute">
    <!-- 0.03 m further out along the pointing axis. -->
    <parent link="link_wrist_pitch"/>
    <child link="link_gripper"/>
    <origin xyz="0 -0.03 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-3.14" upper="3.14" effort="100" velocity="4.5"/>
  </joint>

  <!-- The gripper body, from the roll joint outwards: 0.074 m along the pointing axis, 0.138 m
       across the fingers (x), 0.098 m high. -->
  <link name="link_gripper">
    <collision>
      <origin xyz="0 -0.037 0" rpy="0 0 0"/>
      <geometry><box size="0.138 0.074 0.098"/></geometry>
    </collision>
  </link>

  <!-- Fingers 0.19 m long from the body's front face, fixed open (0.08 m between them): the
       closed fingers lie inside this envelope. Left is +x: the gripper's left when it points
       along -y with z up. -->
  <joint name="joint_gripper_finger_left" type="fixed">
    <parent link="link_gripper"/>
    <child link="link_gripper_finger_left"/>
    <origin xyz="0.05 -0.074 0" rpy="0 0 0"/>
  </joint>

  <link name="link_gripper_finger_left">
    <collision>
      <origin xyz="0 -0.095 0" rpy="0 0 0"/>
      <geometry><box size="0.02 0.19 0.02"/></geometry>
    </collision>
  </link>

  <joint name="joint_gripper_finger_right" type="fixed">
    <parent link="link_gripper"/>
    <child link="link_gripper_finger_right"/>
    <origin xyz="-0.05 -0.074 0" rpy="0 0 0"/>
  </joint>

  <link name="link_gripper_finger_right">
    <collision>
      <origin xyz="0 -0.095 0" rpy="0 0 0"/>
      <geometry><box size="0.02 0.19 0.02"/></geometry>
    </collision>
  </link>

  <!-- G: 0.23 m from the roll joint along the pointing axis; parallel to link_gripper (the
       pointing axis is its -y, the fingers close along its x). -->
  <joint name="joint_grasp_center" type="fixed">
    <parent link="link_gripper"/>
    <child link="link_grasp_center"/>
    <origin xyz="0 -0.23 0" rpy="0 0 0"/>
  </joint>

  <link name="link_grasp_center"/>

</robot>
