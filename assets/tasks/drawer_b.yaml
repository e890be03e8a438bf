# Kitchen B: pull the drawer open (train). docs/kitchens-and-tasks.md describes every field.
description: kitchen B drawer, knob, tall counter
type: drawer
split: train
kitchen: ../kitchen/kitchen_b.urdf
robot: ../stretch/stretch.urdf
object_joint: drawer_joint
handle_link: drawer_handle
goal: open
success:
  joint_displacement_min: 0.15   # m
# The robot base B in W: the handle (closed) at (-0.001, -0.82, 0.807) m in B, out along -y where the arm reaches.
X_WB:
  translation: [-0.399, 0.855, 0.0]
  quaternion_xyzw: [0.0, 0.0, 0.0, 1.0]
# The D415 on its tripod, 1.29 m from the handle, looking at it (optical frame: z forward, x right, y down).
X_BC:
  translation: [1.0, -0.4, 1.5]
  quaternion_xyzw: [-0.643369, -0.6007, 0.323886, 0.346892]
camera: cameras/d415.yaml
start_posture:                 # the grasp centre at the handle's height, arm retracted
  joint_lift: 0.674
  joint_arm: 0.09
  joint_wrist_yaw: 0.0
  joint_wrist_pitch: 0.0
  joint_wrist_roll: 0.0
demo:
  hand: R
  duration_s: 30
  seed: 1
