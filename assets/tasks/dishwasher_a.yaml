# Kitchen A: pull the dishwasher door down (train). docs/kitchens-and-tasks.md describes every field.
description: kitchen A dishwasher, 45 cm bar
type: dishwasher
split: train
kitchen: ../kitchen/kitchen_a.urdf
robot: ../stretch/stretch.urdf
object_joint: dishwasher_hinge
handle_link: dishwasher_handle
goal: open
success:
  joint_displacement_min: 0.6   # rad
# The robot base B in W: the handle (closed) at (-0.051, -0.95, 0.807) m in B, out along -y where the arm reaches.
X_WB:
  translation: [0.501, 0.985, 0.0]
  quaternion_xyzw: [0.0, 0.0, 0.0, 1.0]
# The D415 on its tripod, 1.34 m from the handle, looking at it (optical frame: z forward, x right, y down).
X_BC:
  translation: [0.95, -0.4, 1.5]
  quaternion_xyzw: [-0.630905, -0.618637, 0.327828, 0.334329]
camera: cameras/d415.yaml
start_posture:                 # the grasp centre at the handle's height, arm retracted
  joint_lift: 0.62
  joint_arm: 0.05
  joint_wrist_yaw: 0.0
  joint_wrist_pitch: 0.0
  joint_wrist_roll: 0.0
demo:
  hand: R
  duration_s: 30
  seed: 10
