# Colour intrinsics of an Intel RealSense D415 at 640 x 480 (ROS camera_info YAML, docs/file-formats.md):
# nominal values of the kind a D415 reports (fx = fy ~ 615 px: 55 x 43 degrees at 640 x 480),
# not the calibration of a particular unit. The tasks of the train split use this file; replace
# it with your camera's camera.yaml (e.g. from `whirl calibrate solve`) for a real kitchen.
image_width: 640
image_height: 480
camera_name: d415_color
camera_matrix:
  rows: 3
  cols: 3
  data: [615.2, 0, 321.3, 0, 614.8, 238.7, 0, 0, 1]
distortion_model: plumb_bob
distortion_coefficients:
  rows: 1
  cols: 5
  data: [0.09, -0.2, 0.0005, -0.0003, 0.08]
