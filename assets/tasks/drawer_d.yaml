# Kitchen D: pull the drawer open (test). docs/kitchens-and-tasks.md describes every field.
description: kitchen D drawer, knob 10 cm off-centre
type: drawer
split: test
kitchen: ../kitchen/kitchen_d.urdf
robot: ../stretch/stretch.urdf
object_joint: drawer_joint
handle_link: drawer_handle
goal: open
success:
  joint_displacement_min: 0.15   # m
# The robot base B in W: the handle (closed) at (0.029, -0.8, 0.792) m in B, out along -y where the arm reaches.
X_WB:
  translation: [-0.154, 0.84, 0.0]
  quaternion_xyzw: [0.0, 0.0, 0.0, 1.0]
# The D415 on its tripod, 1.31 m from the handle, looking at it (optical frame: z forward, x right, y down).
X_BC:
  translation: [1.05, -0.4, 1.5]
  quaternion_xyzw: [-0.643353, -0.59772, 0.325594, 0.350452]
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
  joint_lift: 0.654
  joint_arm: 0.09
  joint_wrist_yaw: 0.0
  joint_wrist_pitch: 0.0
  joint_wrist_roll: 0.0
demo:
  hand: R
  duration_s: 32
  seed: 3
