# The Stretch's stowed posture (SE3, dex wrist, standard gripper): stretch_body 0.7.31's
# end-of-arm stow for this tool (robot_params_SE3.py), a joints.yaml for `--start`, and the start
# `whirl dry-run` uses without one. The model passes it 6.1 mm clear (assets/stretch/README.md,
# "Simplifications").
joint_lift: 0.3
joint_arm: 0.0
joint_wrist_yaw: 3.0
joint_wrist_pitch: -0.62
joint_wrist_roll: 0.0
