# Kitchen D: pull the dishwasher door down (test). docs/kitchens-and-tasks.md describes every field.
description: kitchen D dishwasher, 55 cm bar
type: dishwasher
split: test
kitchen: ../kitchen/kitchen_d.urdf
robot: ../stretch/stretch.urdf
object_joint: dishwasher_hinge
handle_link: dishwasher_handle
goal: open
success:
  joint_displacement_min: 0.6   # rad
# The robot base B in W, turned -0.9 rad from facing along the counter so that its drive takes part
# of the pull (docs/kitchens-and-tasks.md, "Placing the robot"): the handle (closed) at
# (0.458, -0.752, 0.792) m in B, the gripper turned 0.90 rad to face it; the arm reads 0.45 m there
# and 0.10 m at 1.0 rad open.
# Placed for the model of the official SE3 description (2026-12-22): 3.7 cm nearer the handle
# than with the model before, whose grasp centre sat further out, the camera where it stood.
X_WB:
  translation: [0.6047, 0.8616, 0.0]
  quaternion_xyzw: [0.000000, 0.000000, -0.434966, 0.900447]
# The D415 on its tripod, 1.49 m from the handle and 1.20 m up, on the far side of the handle
# from the robot (the mirror image, about the handle's vertical plane, of where it stood when the
# robot faced along the counter): low and out to the side, to see the fist under the opened door
# until the release (docs/kitchens-and-tasks.md, "Placing the camera"), looking at the handle and
# the robot, the image level (optical frame: z forward, x right, y down). The handle stays
# >= 84 px inside every edge from closed to 1.3 rad open (a person's widest opening), the robot
# at its start posture (grasp centre, lift carriage, base) >= 72 px.
X_BC:
  translation: [-0.9422, -1.0603, 1.200]
  quaternion_xyzw: [0.748545, -0.399490, 0.249181, -0.466902]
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
  joint_lift: 0.654
  joint_arm: 0.05
  joint_wrist_yaw: 0.0
  joint_wrist_pitch: 0.0
  joint_wrist_roll: 0.0
demo:
  hand: R
  duration_s: 31
  seed: 13
