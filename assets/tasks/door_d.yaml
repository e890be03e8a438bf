# Kitchen D: swing the cabinet door open (test). docs/kitchens-and-tasks.md describes every field.
description: kitchen D wide door hinged on the left, 20 cm bar
type: door
split: test
kitchen: ../kitchen/kitchen_d.urdf
robot: ../stretch/stretch.urdf
object_joint: door_hinge
handle_link: door_handle
goal: open
success:
  joint_displacement_min: 0.5   # rad
# The robot base B in W: the handle (closed) at (-0.131, -0.8, 0.62) m in B, out along -y where the arm reaches.
X_WB:
  translation: [-0.808, 0.84, 0.0]
  quaternion_xyzw: [0.0, 0.0, 0.0, 1.0]
# The D415 on its tripod, 1.31 m from the handle, looking at it (optical frame: z forward, x right, y down).
X_BC:
  translation: [0.75, -0.3, 1.45]
  quaternion_xyzw: [-0.638999, -0.654207, 0.289433, 0.282704]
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
  joint_lift: 0.484
  joint_arm: 0.09
  joint_wrist_yaw: 0.0
  joint_wrist_pitch: 0.0
  joint_wrist_roll: 0.0
demo:
  hand: R
  duration_s: 34
  seed: 8
