# Default configuration of `whirl dry-run --config` (the built-in defaults, written out).
# Every key is optional. Frames and units: docs/notation.md (B, m, rad, s).
scene:
  resolution_m: 0.02          # obstacle voxel edge
  floor_height_m: 0.05        # points below are the floor (3σ of D415 noise at 2.5 m)
  self_filter_padding_m: 0.03 # robot shapes grown by this when removing the robot's own points
  min_points_per_voxel: 1
trajectory:
  approach_m: 0.10            # pre-contact pose this far back from w_interaction
  retract_m: 0.10
  max_step_m: 0.01            # sampling of every segment
  max_step_rad: 0.0349066     # 2 degrees
  gripper_s: 1.0              # closing or opening the gripper
  fallback_speed: 0.5
  base_speed_unstowed: 0.1    # the Stretch's base limit unless lift < 0.3 m, arm < 0.03 m
  speeds:                     # the Stretch's default joint speeds (docs/notation.md)
    translate_mobile_base: 0.12
    rotate_mobile_base: 0.5
    joint_lift: 0.11
    joint_arm: 0.14
    joint_wrist_yaw: 2.0
    joint_wrist_pitch: 2.0
    joint_wrist_roll: 2.0
screen:
  workspace_min: [-1.5, -1.6, 0.03]   # where waypoints may lie, in B
  workspace_max: [1.5, 0.6, 1.5]
  clearance_m: 0.02            # robot link to scene
  self_clearance_m: 0.005      # robot link to robot link
  contact_radius_m: 0.12       # gripper may touch the scene this close to w_interaction (open fingers reach 8 cm, + 4 cm)
  gripper_root_joint: joint_wrist_roll
  base_speed_unstowed: 0.1
  max_speeds:                  # the Stretch's maximum joint speeds (docs/notation.md)
    translate_mobile_base: 0.3
    rotate_mobile_base: 1.0
    joint_lift: 0.15
    joint_arm: 0.4
    joint_wrist_yaw: 6.0
    joint_wrist_pitch: 3.0
    joint_wrist_roll: 4.5
