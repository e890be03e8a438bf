# Kitchen A: pull the drawer open (train). docs/kitchens-and-tasks.md describes every field.
description: kitchen A drawer, 30 cm bar, centred
type: drawer
split: train
kitchen: ../kitchen/kitchen_a.urdf
robot: ../stretch/stretch.urdf
object_joint: drawer_joint
handle_link: drawer_handle
goal: open
success:
  joint_displacement_min: 0.15   # m
# The robot base B in W: the handle (closed) at (-0.051, -0.8, 0.777) m in B, out along -y where the arm reaches.
X_WB:
  translation: [-0.499, 0.835, 0.0]
  quaternion_xyzw: [0.0, 0.0, 0.0, 1.0]
# The D415 on its tripod, 1.30 m from the handle, looking at it (optical frame: z forward, x right, y down).
X_BC:
  translation: [0.95, -0.4, 1.5]
  quaternion_xyzw: [-0.650963, -0.601833, 0.314072, 0.339711]
camera: cameras/d415.yaml
start_posture:                 # the grasp centre at the handle's height, arm retracted
  joint_lift: 0.644
  joint_arm: 0.09
  joint_wrist_yaw: 0.0
  joint_wrist_pitch: 0.0
  joint_wrist_roll: 0.0
demo:
  hand: R
  duration_s: 28
  seed: 0
