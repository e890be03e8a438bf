# whirl train --config assets/config/experiment.yaml --out out/train (docs/learner.md, "whirl train").
# Paths are relative to this file. Tasks of the `test` split (their task file says) are evaluated
# each iteration with the policy trained on the others, and never trained on.
robot: simulated            # the twin's Stretch in the simulated kitchen, in this process
# or one robot over the Stretch link (a real Stretch's bridge or `whirl sim serve`):
#   robot: {kind: stretch, connect: "tcp://stretch-1:4710", keys: ../keys}
# or several at once, each serving its tasks (docs/learner.md, "Several robots for one experiment"):
#   robots:
#     - {connect: "tcp://127.0.0.1:4710", tasks: [drawer_a]}    # e.g. whirl sim serve --task ../tasks/drawer_a.yaml
#     - {connect: "tcp://127.0.0.1:4730", tasks: [drawer_d]}
#     - {connect: "tcp://127.0.0.1:4720", tasks: [door_a]}
#   robot_wait_s: 600       # how long a lost robot's tasks wait for one of their robots
tasks:
  - ../tasks/drawer_a.yaml
  - ../tasks/door_a.yaml
  - ../tasks/drawer_d.yaml  # test
whirl: whirl.yaml           # WHIRL's parameters; omit for the built-in defaults
seed: 0                     # the learner's draws and fits
demo_seed: 1                # the simulated human demonstrations (one per task)
calibration_seed: 0         # the rendered tag views
calibration_poses: 20
