# Kitchen C: pull the drawer open (train). docs/kitchens-and-tasks.md describes every field.
description: kitchen C drawer, 20 cm bar 1 cm below centre, low counter
type: drawer
split: train
kitchen: ../kitchen/kitchen_c.urdf
robot: ../stretch/stretch.urdf
object_joint: drawer_joint
handle_link: drawer_handle
goal: open
success:
  joint_displacement_min: 0.15   # m
# The robot base B in W: the handle (closed) at (-0.111, -0.78, 0.732) m in B, out along -y where the arm reaches.
X_WB:
  translation: [0.411, 0.815, 0.0]
  quaternion_xyzw: [0.0, 0.0, 0.0, 1.0]
# The D415 on its tripod, 1.25 m from the handle, looking at it (optical frame: z forward, x right, y down).
X_BC:
  translation: [-1.05, -0.4, 1.5]
  quaternion_xyzw: [-0.660316, 0.602418, -0.302221, 0.331267]
camera: cameras/d415.yaml
start_posture:                 # the grasp centre at the handle's height, arm retracted
  joint_lift: 0.594
  joint_arm: 0.09
  joint_wrist_yaw: 0.0
  joint_wrist_pitch: 0.0
  joint_wrist_roll: 0.0
demo:
  hand: L
  duration_s: 26
  seed: 2
