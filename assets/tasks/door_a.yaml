# Kitchen A: swing the cabinet door open (train). docs/kitchens-and-tasks.md describes every field.
description: kitchen A door hinged on the right, 15 cm vertical bar high
type: door
split: train
kitchen: ../kitchen/kitchen_a.urdf
robot: ../stretch/stretch.urdf
object_joint: door_hinge
handle_link: door_handle
goal: open
success:
  joint_displacement_min: 0.5   # rad
# The robot base B in W: the handle (closed) at (-0.001, -0.8, 0.7) m in B, out along -y where the arm reaches.
X_WB:
  translation: [0.099, 0.835, 0.0]
  quaternion_xyzw: [0.0, 0.0, 0.0, 1.0]
# The D415 on its tripod, 1.28 m from the handle, looking at it (optical frame: z forward, x right, y down).
X_BC:
  translation: [0.8, -0.2, 1.5]
  quaternion_xyzw: [-0.59865, -0.689306, 0.308055, 0.26754]
camera: cameras/d415.yaml
start_posture:                 # the grasp centre at the handle's height, arm retracted
  joint_lift: 0.564
  joint_arm: 0.09
  joint_wrist_yaw: 0.0
  joint_wrist_pitch: 0.0
  joint_wrist_roll: 0.0
demo:
  hand: L
  duration_s: 30
  seed: 5
