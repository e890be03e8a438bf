# Kitchen E: pull the drawer open (test). docs/kitchens-and-tasks.md describes every field.
description: kitchen E wide drawer, 45 cm bar, robot turned 0.05 rad
type: drawer
split: test
kitchen: ../kitchen/kitchen_e.urdf
robot: ../stretch/stretch.urdf
object_joint: drawer_joint
handle_link: drawer_handle
goal: open
success:
  joint_displacement_min: 0.15   # m
# The robot base B in W: the handle (closed) at (-0.091, -0.839, 0.757) m in B, out along -y where the arm reaches.
X_WB:
  translation: [0.099, 0.873, 0.0]
  quaternion_xyzw: [0.0, 0.0, 0.024997, 0.999688]
# The D415 on its tripod, 1.25 m from the handle: 1.00 m to the robot's back (x of B), 0.40 m
# towards the cabinets, 1.50 m up, looking along +x of B and 40 deg down, the image level (optical
# frame: z forward, x right, y down). Aimed so that the handle stays >= 80 px inside every edge from
# closed to 0.28 m open (a person's widest opening): closed at (551, 237) px, 89 px from the right
# edge; at the success position (470, 235), at 0.28 m (401, 233); the robot at its start posture
# stays >= 33 px inside.
X_BC:
  translation: [-1.0, -0.4, 1.5]
  quaternion_xyzw: [-0.640162, 0.639806, -0.300617, 0.300784]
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
  joint_lift: 0.624
  joint_arm: 0.09
  joint_wrist_yaw: 0.0
  joint_wrist_pitch: 0.0
  joint_wrist_roll: 0.0
demo:
  hand: R
  duration_s: 30
  seed: 4
