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
# The D415 on its tripod, 1.18 m from the handle: 0.95 m to the robot's back (x of B), 0.40 m
# towards the cabinets, 1.50 m up, looking along +x of B, 2 deg away from the cabinets and 41 deg
# down, the image level (optical frame: z forward, x right, y down). Aimed so that the handle stays
# >= 80 px inside every edge from closed to 1.3 rad open (a person's widest opening): closed at
# (548, 235) px, 92 px from the right edge; at the success position (422, 208), at 1.3 rad
# (321, 126); the robot at its start posture stays >= 37 px inside.
X_BC:
  translation: [-0.95, -0.4, 1.5]
  quaternion_xyzw: [-0.652309, 0.634419, -0.289157, 0.297311]
camera: cameras/d415.yaml
start_posture:                 # the grasp centre at the handle's height, arm retracted
  joint_lift: 0.644
  joint_arm: 0.09
  joint_wrist_yaw: 0.0
  joint_wrist_pitch: 0.0
  joint_wrist_roll: 0.0
demo:
  hand: R
  duration_s: 32
  seed: 6
