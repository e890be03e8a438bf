# Kitchen E: pull the dishwasher door down (test). docs/kitchens-and-tasks.md describes every field.
description: kitchen E slim dishwasher (45 cm), 32 cm bar, robot turned 0.05 rad
type: dishwasher
split: test
kitchen: ../kitchen/kitchen_e.urdf
robot: ../stretch/stretch.urdf
object_joint: dishwasher_hinge
handle_link: dishwasher_handle
goal: open
success:
  joint_displacement_min: 0.6   # rad
# The robot base B in W: the handle (closed) at (-0.081, -0.95, 0.787) m in B, out along -y where the arm reaches.
X_WB:
  translation: [0.658, 0.988, 0.0]
  quaternion_xyzw: [0.0, 0.0, 0.024997, 0.999688]
# The D415 on its tripod, 1.37 m from the handle, looking at it (optical frame: z forward, x right, y down).
X_BC:
  translation: [0.95, -0.4, 1.5]
  quaternion_xyzw: [-0.631477, -0.619375, 0.326651, 0.333033]
camera:                       # a second D415, its intrinsics written inline
  width: 640
  height: 480
  fx: 612.3
  fy: 612.0
  cx: 318.4
  cy: 241.6
  distortion_model: plumb_bob
  distortion: [0.11, -0.24, -0.0004, 0.0006, 0.1]
start_posture:                 # the grasp centre at the handle's height, arm retracted
  joint_lift: 0.6
  joint_arm: 0.05
  joint_wrist_yaw: 0.0
  joint_wrist_pitch: 0.0
  joint_wrist_roll: 0.0
demo:
  hand: R
  duration_s: 30
  seed: 14
