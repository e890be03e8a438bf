# whirl train --config assets/config/experiment.yaml --out out/train (docs/learner.md, "whirl train").
# Paths are relative to this file. Tasks of the `test` split (their task file says) are evaluated
# each iteration with the policy trained on the others, and never trained on.
robot: simulated            # the twin's Stretch in the simulated kitchen (the only one built so far)
tasks:
  - ../tasks/drawer_a.yaml
  - ../tasks/door_a.yaml
  - ../tasks/drawer_d.yaml  # test
whirl: whirl.yaml           # WHIRL's parameters; omit for the built-in defaults
seed: 0                     # the learner's draws and fits
demo_seed: 1                # the simulated human demonstrations (one per task)
calibration_seed: 0         # the rendered tag views
calibration_poses: 20
