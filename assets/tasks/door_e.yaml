# Kitchen E: swing the cabinet door open (test). docs/kitchens-and-tasks.md describes every field.
description: kitchen E narrow door hinged on the left, knob, robot turned -0.04 rad
type: door
split: test
kitchen: ../kitchen/kitchen_e.urdf
robot: ../stretch/stretch.urdf
object_joint: door_hinge
handle_link: door_handle
goal: open
success:
  joint_displacement_min: 0.5   # rad
# The robot base B in W: the handle (closed) at (-0.021, -0.78, 0.72) m in B, out along -y where the arm reaches.
X_WB:
  translation: [0.939, 0.814, 0.0]
  quaternion_xyzw: [0.0, 0.0, -0.019999, 0.9998]
# The D415 on its tripod, 1.20 m from the handle: 0.85 m to the robot's back (x of B), 0.40 m
# towards the cabinets, 1.50 m up, looking along +x of B, 3 deg away from the cabinets and 44 deg
# down, the image level (optical frame: z forward, x right, y down). Aimed so that the handle stays
# >= 80 px inside every edge from closed to 1.3 rad open (a person's widest opening): closed at
# (549, 242) px, 90 px from the right edge; at the success position (464, 221), at 1.3 rad
# (387, 156); the robot at its start posture stays >= 36 px inside.
X_BC:
  translation: [-0.85, -0.4, 1.5]
  quaternion_xyzw: [-0.665955, 0.635012, -0.270164, 0.283329]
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
  joint_lift: 0.584
  joint_arm: 0.09
  joint_wrist_yaw: 0.0
  joint_wrist_pitch: 0.0
  joint_wrist_roll: 0.0
demo:
  hand: R
  duration_s: 30
  seed: 9
