# Kitchen C: swing the cabinet door open (train). docs/kitchens-and-tasks.md describes every field.
description: kitchen C narrow door hinged on the right, 30 cm bar low
type: door
split: train
kitchen: ../kitchen/kitchen_c.urdf
robot: ../stretch/stretch.urdf
object_joint: door_hinge
handle_link: door_handle
goal: open
success:
  joint_displacement_min: 0.5   # rad
# The robot base B in W: the handle (closed) at (-0.051, -0.82, 0.5) m in B, out along -y where the arm reaches.
X_WB:
  translation: [0.9, 0.855, 0.0]
  quaternion_xyzw: [0.0, 0.0, 0.0, 1.0]
# The D415 on its tripod, 1.32 m from the handle, looking at it (optical frame: z forward, x right, y down).
X_BC:
  translation: [0.75, -0.15, 1.3]
  quaternion_xyzw: [-0.569087, -0.70613, 0.328055, 0.264387]
camera: cameras/d415.yaml
start_posture:                 # the grasp centre at the handle's height, arm retracted
  joint_lift: 0.364
  joint_arm: 0.09
  joint_wrist_yaw: 0.0
  joint_wrist_pitch: 0.0
  joint_wrist_roll: 0.0
demo:
  hand: L
  duration_s: 28
  seed: 7
