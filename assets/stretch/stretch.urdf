<?xml version="1.0"?>
<!--
  whirl's simplified Hello Robot Stretch (SE3, dex wrist, standard gripper) with primitive
  collision shapes. Numbers are the published Stretch specifications and, for the wrist and gripper,
  Hello Robot's official SE3 dex-wrist + SG3 description (its joint origins, and boxes around its
  meshes + 1 mm); README.md next to this file gives the source of each and lists what is assumed.
  Metres and radians.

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
      <!-- 0.065 .. 1.35 m above the floor: z 0.0366 .. 1.3216 in this frame; 0.038 x 0.038 m in section
           (official link_mast_collision.STL, +1 mm) -->
      <origin xyz="0 0 0.6791" rpy="0 0 0"/>
      <geometry><box size="0.04 0.04 1.285"/></geometry>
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
      <!-- Outer tube, the 0.0673 m next to its open end, which ends 0.02525 m behind link_arm_l0's origin at arm 0 (official link_arm_l4_collision.STL). Its bottom is raised to -0.0275 so that it stays 5 mm above the pitch bracket that passes under it (on the robot 1-2 mm); the real tube below that is inside link_arm_l0's box for arm <= 0.4475 m. -->
      <origin xyz="0 0.05887 0.005" rpy="0 0 0"/>
      <geometry><box size="0.075 0.06725 0.065"/></geometry>
    </collision>
    <collision>
      <!-- The rest of the outer tube: official link_arm_l4_collision.STL up to its far end (section 0.075 as published, official 0.0754). -->
      <origin xyz="0 0.17013 0" rpy="0 0 0"/>
      <geometry><box size="0.075 0.15525 0.075"/></geometry>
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
      <!-- The four inner tubes as one box, 0.52 m of travel plus 0.02 m inside the outer tube at full extension: it covers the tubes at every extension (at small extensions it also covers space behind the outer tube, a conservative simplification). It starts 0.0148 m beyond this frame, at the end of the official link_arm_l1 at arm 0; its 0.065 m section contains the real (visual) tubes, up to 0.0594 m. -->
      <origin xyz="0 0.26262 0" rpy="0 0 0"/>
      <geometry><box size="0.065 0.55475 0.065"/></geometry>
    </collision>
    <collision>
      <!-- The tube end and wrist mount: official link_arm_l0_collision.STL and its two ArUco plates, +1 mm: x -0.0201 .. 0.106, y -0.0263 .. 0.0333, z -0.031 .. 0.0303. -->
      <origin xyz="0.04295 0.0035 -0.00036" rpy="0 0 0"/>
      <geometry><box size="0.1261 0.0595 0.06129"/></geometry>
    </collision>
  </link>

  <joint name="joint_wrist_yaw" type="revolute">
    <!-- Official joint_wrist_yaw origin (0.083, -0.03075, 0) in link_arm_l0, whose y is up and z along the arm: 0.083 m to +x and 0.03075 m below the tube centre, in the plane of this frame. -->
    <parent link="link_arm_l0"/>
    <child link="link_wrist_yaw"/>
    <origin xyz="0.083 0 -0.03075" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.75" upper="4.0" effort="100" velocity="6.0"/>
  </joint>

  <link name="link_wrist_yaw">
    <collision>
      <!-- Yaw motor: official link_wrist_yaw_collision.STL (= its visual mesh) +1 mm: x -0.016 .. 0.016, y -0.016 .. 0.016, z -0.001 .. 0.039. -->
      <origin xyz="0 0 0.019" rpy="0 0 0"/>
      <geometry><box size="0.032 0.032 0.04"/></geometry>
    </collision>
    <collision>
      <!-- pitch servo and bracket under the tube: official link_DW3_wrist_yaw_bottom_collision.STL and the visual mesh (x <= -0.02; the inner face is the official box's, x = -0.021, without margin), +1 mm, top at the official collision box's (0.003 m below the joint plane): x -0.077 .. -0.021, y -0.023 .. 0.0575, z -0.0568 .. -0.002. -->
      <origin xyz="-0.04895 0.01725 -0.02938" rpy="0 0 0"/>
      <geometry><box size="0.056 0.0805 0.05475"/></geometry>
    </collision>
    <collision>
      <!-- bracket side plate beside the pitch housing: visual mesh (-0.02 <= x <= -0.012), +1 mm, top at the official collision box's (0.003 m below the joint plane): x -0.021 .. -0.011, y -0.0152 .. 0.0334, z -0.006 .. -0.002. -->
      <origin xyz="-0.016 0.00911 -0.004" rpy="0 0 0"/>
      <geometry><box size="0.01 0.04858 0.004"/></geometry>
    </collision>
    <collision>
      <!-- bracket top plate over the pitch axis: visual mesh (x >= -0.012), +1 mm, top at the official collision box's (0.003 m below the joint plane): x -0.013 .. 0.0152, y -0.0152 .. 0.0275, z -0.006 .. -0.002. -->
      <origin xyz="0.00109 0.00615 -0.004" rpy="0 0 0"/>
      <geometry><box size="0.02818 0.04267 0.004"/></geometry>
    </collision>
  </link>

  <joint name="joint_wrist_pitch" type="revolute">
    <!-- Official joint_wrist_pitch origin (0, -0.019455, -0.0305): 0.0305 m below the yaw joint; the 0.019455 m lies along the pitch axis (-x) and is dropped: this frame is where the pitch axis meets the yaw axis. -->
    <parent link="link_wrist_yaw"/>
    <child link="link_wrist_pitch"/>
    <origin xyz="0 0 -0.0305" rpy="0 0 0"/>
    <axis xyz="-1 0 0"/>
    <limit lower="-1.57" upper="0.56" effort="100" velocity="3.0"/>
  </joint>

  <link name="link_wrist_pitch">
    <collision>
      <!-- Upper half of the pitch housing, a cylinder about the pitch axis on the real part (visual mesh, radius 0.0230): radius 0.0241, x -0.0214 .. 0.0188. -->
      <origin xyz="-0.00128 0 0" rpy="0 1.570796 0"/>
      <geometry><cylinder radius="0.02406" length="0.04025"/></geometry>
    </collision>
    <collision>
      <!-- Lower part of the pitch housing, below the pitch axis: the visual mesh +1 mm, down to the official collision box's bottom: x -0.0237 .. 0.0239, y -0.0339 .. 0.0237, z -0.058 .. 0. -->
      <origin xyz="0.0001 -0.00508 -0.029" rpy="0 0 0"/>
      <geometry><box size="0.04754 0.05756 0.05799"/></geometry>
    </collision>
    <collision>
      <!-- Roll stage (on this link because it is symmetric about the roll axis), a disc about the roll axis: official link_DW3_wrist_roll.STL (radius 0.02), +0.5 mm in radius and +1 mm in length; the official collision box (x -0.02 .. 0.02, y -0.0255 .. -0.016, z -0.02 .. 0.02) is the square around it. -->
      <origin xyz="0 -0.03961 -0.024" rpy="1.570796 0 0"/>
      <geometry><cylinder radius="0.0205" length="0.0115"/></geometry>
    </collision>
  </link>

  <joint name="joint_wrist_roll" type="revolute">
    <!-- Official joint_wrist_roll origin (-0.018859, -0.024, 0.01955) in the pitch frame: 0.018859 m out along the pointing axis and 0.024 m below the pitch axis (0.1 mm along x dropped). -->
    <parent link="link_wrist_pitch"/>
    <child link="link_gripper"/>
    <origin xyz="0 -0.018858 -0.024" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-3.14" upper="3.14" effort="100" velocity="4.5"/>
  </joint>

  <!-- The gripper body with the D405 camera mount on top, from the roll joint outwards (the
       pointing axis is -y of this frame, the fingers close along x). -->
  <link name="link_gripper">
    <collision>
      <!-- Gripper body, below the core: official link_SG3_gripper_body_collision.STL, visual mesh, D405 box and visual, ArUco, +1 mm: x -0.0227 .. 0.0228, y -0.0809 .. -0.0244, z -0.0476 .. -0.0215. -->
      <origin xyz="0 -0.05265 -0.03456" rpy="0 0 0"/>
      <geometry><box size="0.0455 0.0565 0.02612"/></geometry>
    </collision>
    <collision>
      <!-- Gripper body, core: official link_SG3_gripper_body_collision.STL, visual mesh, D405 box and visual, ArUco, +1 mm: x -0.0379 .. 0.0379, y -0.124 .. -0.0244, z -0.0235 .. 0.0235. -->
      <origin xyz="0 -0.0742 0" rpy="0 0 0"/>
      <geometry><box size="0.07578 0.0996 0.047"/></geometry>
    </collision>
    <collision>
      <!-- Gripper body, flange next to the roll stage (visual mesh): official link_SG3_gripper_body_collision.STL, visual mesh, D405 box and visual, ArUco, +1 mm: x -0.0145 .. 0.0145, y -0.0264 .. -0.02, z -0.0209 .. 0.021. -->
      <origin xyz="0 -0.0232 0.00004" rpy="0 0 0"/>
      <geometry><box size="0.02906 0.0064 0.04192"/></geometry>
    </collision>
    <collision>
      <!-- Gripper body, camera mount and D405 on top, front part: official link_SG3_gripper_body_collision.STL, visual mesh, D405 box and visual, ArUco, +1 mm: x -0.026 .. 0.032, y -0.0991 .. -0.0503, z 0.0215 .. 0.0927. -->
      <origin xyz="0.003 -0.07468 0.05709" rpy="0 0 0"/>
      <geometry><box size="0.058 0.04876 0.07117"/></geometry>
    </collision>
    <collision>
      <!-- Gripper body, camera mount, sloping back, y -0.0513 .. -0.0475: official link_SG3_gripper_body_collision.STL, visual mesh, D405 box and visual, ArUco, +1 mm: x -0.026 .. 0.032, y -0.0523 .. -0.0465, z 0.0215 .. 0.0927. -->
      <origin xyz="0.003 -0.0494 0.05709" rpy="0 0 0"/>
      <geometry><box size="0.058 0.0058 0.07117"/></geometry>
    </collision>
    <collision>
      <!-- Gripper body, camera mount, sloping back, y -0.0475 .. -0.044: official link_SG3_gripper_body_collision.STL, visual mesh, D405 box and visual, ArUco, +1 mm: x -0.026 .. 0.032, y -0.0485 .. -0.043, z 0.0215 .. 0.0781. -->
      <origin xyz="0.003 -0.04575 0.0498" rpy="0 0 0"/>
      <geometry><box size="0.058 0.0055 0.05659"/></geometry>
    </collision>
    <collision>
      <!-- Gripper body, camera mount, sloping back, y -0.044 .. -0.04: official link_SG3_gripper_body_collision.STL, visual mesh, D405 box and visual, ArUco, +1 mm: x -0.026 .. 0.032, y -0.045 .. -0.039, z 0.0215 .. 0.0646. -->
      <origin xyz="0.003 -0.042 0.04307" rpy="0 0 0"/>
      <geometry><box size="0.058 0.006 0.04314"/></geometry>
    </collision>
    <collision>
      <!-- Gripper body, camera mount, sloping back, y -0.04 .. -0.0365: official link_SG3_gripper_body_collision.STL, visual mesh, D405 box and visual, ArUco, +1 mm: x -0.026 .. 0.032, y -0.041 .. -0.0355, z 0.0215 .. 0.0493. -->
      <origin xyz="0.003 -0.03825 0.03538" rpy="0 0 0"/>
      <geometry><box size="0.058 0.0055 0.02776"/></geometry>
    </collision>
    <collision>
      <!-- Gripper body, camera mount, sloping back, y -0.0365 .. -0.0333: official link_SG3_gripper_body_collision.STL, visual mesh, D405 box and visual, ArUco, +1 mm: x -0.026 .. 0.032, y -0.0375 .. -0.0323, z 0.0215 .. 0.0358. -->
      <origin xyz="0.003 -0.0349 0.02865" rpy="0 0 0"/>
      <geometry><box size="0.058 0.0052 0.01431"/></geometry>
    </collision>
    <collision>
      <!-- Gripper body, camera mount, sloping back, y -0.0333 .. 0: official link_SG3_gripper_body_collision.STL, visual mesh, D405 box and visual, ArUco, +1 mm: x -0.026 .. 0.032, y -0.0343 .. -0.0244, z 0.0215 .. 0.0255. -->
      <origin xyz="0.003 -0.02935 0.02348" rpy="0 0 0"/>
      <geometry><box size="0.058 0.0099 0.00395"/></geometry>
    </collision>
  </link>

  <!-- Fingers fixed: each finger's shapes are the space it sweeps from closed to open, so both
       states lie inside them. Left is +x: the gripper's left when it points along -y with z up. -->
  <joint name="joint_gripper_finger_left" type="fixed">
    <parent link="link_gripper"/>
    <child link="link_gripper_finger_left"/>
    <origin xyz="0.05 -0.074 0" rpy="0 0 0"/>
  </joint>

  <link name="link_gripper_finger_left">
    <collision>
      <!-- Official link_SG3_gripper_finger_left, visual mesh (the real part) + 1 mm, in its own frame, open (finger joints 0.275 rad: 0.09 m between the fingertips). -->
      <origin xyz="-0.00427 -0.07628 0" rpy="-3.141593 0 -1.378688"/>
      <geometry><box size="0.19089 0.03451 0.025"/></geometry>
    </collision>
    <collision>
      <!-- Official link_SG3_gripper_fingertip_left, visual mesh (the real part) + 1 mm, in its own frame, open (finger joints 0.275 rad: 0.09 m between the fingertips). -->
      <origin xyz="0.0114 -0.16034 0" rpy="-1.570796 0 2.024704"/>
      <geometry><box size="0.042 0.042 0.01874"/></geometry>
    </collision>
  </link>

  <joint name="joint_gripper_finger_right" type="fixed">
    <parent link="link_gripper"/>
    <child link="link_gripper_finger_right"/>
    <origin xyz="-0.05 -0.074 0" rpy="0 0 0"/>
  </joint>

  <link name="link_gripper_finger_right">
    <collision>
      <!-- Official link_SG3_gripper_finger_right, visual mesh (the real part) + 1 mm, in its own frame, open (finger joints 0.275 rad: 0.09 m between the fingertips). -->
      <origin xyz="0.00408 -0.07628 0" rpy="3.141593 0 1.37871"/>
      <geometry><box size="0.19089 0.03451 0.025"/></geometry>
    </collision>
    <collision>
      <!-- Official link_SG3_gripper_fingertip_right, visual mesh (the real part) + 1 mm, in its own frame, open (finger joints 0.275 rad: 0.09 m between the fingertips). -->
      <origin xyz="-0.01159 -0.16034 0" rpy="1.570796 0 1.116911"/>
      <geometry><box size="0.04199 0.04199 0.01874"/></geometry>
    </collision>
  </link>

  <!-- G: 0.251 m from the roll joint along the pointing axis (official: 0.23 m from the gripper
       body's frame, 0.021 m beyond the roll joint); parallel to link_gripper (the
       pointing axis is its -y, the fingers close along its x). -->
  <joint name="joint_grasp_center" type="fixed">
    <parent link="link_gripper"/>
    <child link="link_grasp_center"/>
    <origin xyz="0 -0.251 0" rpy="0 0 0"/>
  </joint>

  <link name="link_grasp_center"/>

</robot>
