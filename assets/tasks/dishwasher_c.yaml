# Kitchen C: pull the dishwasher door down (train). docs/kitchens-and-tasks.md describes every field.
description: kitchen C dishwasher, 40 cm bar, low counter
type: dishwasher
split: train
kitchen: ../kitchen/kitchen_c.urdf
robot: ../stretch/stretch.urdf
object_joint: dishwasher_hinge
handle_link: dishwasher_handle
goal: open
success:
  joint_displacement_min: 0.6   # rad
# The robot base B in W: the handle (closed) at (-0.101, -0.95, 0.777) m in B, out along -y where the arm reaches.
X_WB:
  translation: [-0.099, 0.985, 0.0]
  quaternion_xyzw: [0.0, 0.0, 0.0, 1.0]
# The D415 on its tripod, 1.35 m from the handle, looking at it (optical frame: z forward, x right, y down).
X_BC:
  translation: [0.9, -0.4, 1.5]
  quaternion_xyzw: [-0.635724, -0.62299, 0.31901, 0.325531]
camera: cameras/d415.yaml
start_posture:                 # the grasp centre at the handle's height, arm retracted
  joint_lift: 0.59
  joint_arm: 0.05
  joint_wrist_yaw: 0.0
  joint_wrist_pitch: 0.0
  joint_wrist_roll: 0.0
demo:
  hand: L
  duration_s: 29
  seed: 12
