# The calibration tag as shipped for `whirl calibrate capture --connect` (docs/calibrate-a-kitchen.md):
# a tag36h11 id 0 printed with a 50 mm black square on a card glued on top of the gripper's D405
# camera mount (link_gripper; the top of that mount is 5.8 x 4.9 cm), facing up out of it. The
# prior is where the card sits when glued centred (sim::NominalTagMount: 0.5 mm above the mount's
# top at x 0.003, y -0.0747, z 0.0932 of link_gripper; x_T = x_M, y_T = -y_M, z_T = -z_M), with a
# hand's 3 mm and 2 degrees of placement error. Measure your printed square and write its size_m.
family: tag36h11
size_m: 0.05
ids: [0]
mount_link: link_gripper
X_MT_prior:
  translation: [0.003, -0.0747, 0.0932]
  quaternion_xyzw: [1, 0, 0, 0]
  stddev_m: 0.003
  stddev_rad: 0.035
