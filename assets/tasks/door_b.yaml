# Kitchen B: swing the cabinet door open (train). docs/kitchens-and-tasks.md describes every field.
description: kitchen B door hinged on the left, knob high
type: door
split: train
kitchen: ../kitchen/kitchen_b.urdf
robot: ../stretch/stretch.urdf
object_joint: door_hinge
handle_link: door_handle
goal: open
success:
  joint_displacement_min: 0.5   # rad
# The robot base B in W: the handle (closed) at (-0.101, -0.78, 0.78) m in B, out along -y where the arm reaches.
X_WB:
  translation: [-1.057, 0.815, 0.0]
  quaternion_xyzw: [0.0, 0.0, 0.0, 1.0]
# The D415 on its tripod, 1.18 m from the handle, looking at it (optical frame: z forward, x right, y down).
X_BC:
  translation: [-0.95, -0.4, 1.5]
  quaternion_xyzw: [-0.670955, 0.605903, -0.286472, 0.317228]
camera: cameras/d415.yaml
start_posture:                 # the grasp centre at the handle's height, arm retracted
  joint_lift: 0.59
  joint_arm: 0.05
  joint_wrist_yaw: 0.0
  joint_wrist_pitch: 0.0
  joint_wrist_roll: 0.0
demo:
  hand: R
  duration_s: 32
  seed: 6
