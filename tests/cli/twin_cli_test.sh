#!/usr/bin/env bash
# End-to-end test of the twin's commands: robot, lift, scene, dry-run, their pictures, and the
# exit codes and messages of bad input. Usage: twin_cli_test.sh PATH/TO/whirl
whirl="$1"
. "$(dirname "$0")/common.sh"

# robot
expect_code 0 "robot tree" -- "$whirl" robot
expect_text "$work/out" "joint_lift (prismatic, axis [0 0 1], 0.000 .. 1.100 m" "tree with limits"
printf 'joint_lift: 0.5\njoint_arm: 0.2\n' > "$work/joints.yaml"
expect_code 0 "robot link" -- "$whirl" robot --joints "$work/joints.yaml" --link link_grasp_center --picture "$work/robot.png"
expect_text "$work/out" '"link":"link_grasp_center","translation":[' "link pose JSON"
[ -f "$work/robot.png" ] || fail "robot picture not written"
printf 'joint_elbow: 0.5\n' > "$work/bad_joints.yaml"
expect_code 2 "unknown joint" -- "$whirl" robot --joints "$work/bad_joints.yaml"
expect_text "$work/err" "joint_elbow" "unknown joint named"
expect_code 2 "unknown link" -- "$whirl" robot --link link_nose
expect_text "$work/err" "link_nose" "unknown link named"

# lift: a synthetic kitchen frame and its calibration
expect_code 0 "synth" -- "$whirl" calibrate synth --out "$work/ds" --seed 4 --poses 8
expect_code 0 "solve" -- "$whirl" calibrate solve --dataset "$work/ds" --out "$work/cal.yaml" --no-pictures
expect_code 0 "lift" -- "$whirl" lift --depth "$work/ds/depth/000.png" --camera "$work/ds/camera.yaml" --calibration "$work/cal.yaml" --out "$work/cloud.pcd"
expect_text "$work/out" "(frame B)" "lift in B"
expect_code 0 "lift in C, voxels, PLY" -- "$whirl" lift --depth "$work/ds/depth/000.png" --camera "$work/ds/camera.yaml" --voxel 0.02 --out "$work/cloud_c.ply"
expect_text "$work/out" "(frame C)" "lift in C"
: > "$work/empty.png"
expect_code 2 "empty depth image" -- "$whirl" lift --depth "$work/empty.png" --camera "$work/ds/camera.yaml" --out "$work/x.pcd"
expect_text "$work/err" "empty.png" "empty depth named"

# scene, the robot's own points removed at the posture frame 000 was taken in (samples.jsonl's
# joints), and dry-runs from joints.yaml
python3 -c 'import json, sys; j = json.loads(open(sys.argv[1]).readline())["joints"]; print("\n".join("%s: %r" % kv for kv in j.items()))' "$work/ds/samples.jsonl" > "$work/frame0.yaml" || fail "no joints in samples.jsonl"
expect_code 0 "scene" -- "$whirl" scene --cloud "$work/cloud.pcd" --joints "$work/frame0.yaml" --out "$work/scene.pcd"
expect_text "$work/out" "obstacle voxels of 20 mm" "scene report"
printf 'ply\nformat ascii 1.0\nelement vertex 0\nproperty float x\nproperty float y\nproperty float z\nend_header\n' > "$work/none.ply"
expect_code 2 "scene without points" -- "$whirl" scene --cloud "$work/none.ply" --out "$work/x.pcd"
expect_text "$work/err" "none.ply" "empty cloud named"
printf '# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 3\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 3\nDATA ascii\n0 0 1\nnan 0 1\n0 1 1\n' > "$work/nan.pcd"
expect_code 2 "scene with NaN" -- "$whirl" dry-run --scene "$work/nan.pcd" --samples /dev/null --out "$work/v.jsonl"
expect_text "$work/err" "nan.pcd" "NaN cloud named"

# dry-run: two hand-written samples, then 30 drawn around a prior, with pictures
cat > "$work/samples.jsonl" <<'S'
{"psi": [0.0, -0.75, 0.75, 0.0, -0.7, 0.75, 0.0, -0.65, 0.75, 0, 0, 0, 1]}
{"psi": [0.0, -2.5, 0.75, 0.0, -2.4, 0.75, 0.0, -2.3, 0.75, 0, 0, 0, 1]}
S
expect_code 0 "dry-run samples" -- "$whirl" dry-run --scene "$work/scene.pcd" --start "$work/joints.yaml" --samples "$work/samples.jsonl" --out "$work/verdicts.jsonl"
[ "$(wc -l < "$work/verdicts.jsonl")" -eq 2 ] || fail "want 2 verdicts"
expect_text "$work/verdicts.jsonl" '"index":1,"ok":false' "the unreachable sample is rejected"
expect_text "$work/out" "summary: 2 samples:" "summary"
printf 'psi: [0.0, -0.75, 0.75, 0.0, -0.7, 0.75, 0.0, -0.65, 0.75, 0, 0, 0, 1]\n' > "$work/prior.yaml"
expect_code 0 "dry-run prior" -- "$whirl" dry-run --scene "$work/scene.pcd" --start "$work/joints.yaml" --prior "$work/prior.yaml" --count 30 --sigma 1 --out "$work/v30.jsonl" --picture "$work/pics" --image "$work/ds/frames/000.png" --calibration "$work/cal.yaml"
[ "$(wc -l < "$work/v30.jsonl")" -eq 30 ] || fail "want 30 verdicts"
[ -f "$work/pics/dry_run_top.png" ] || fail "no top-down picture"
[ -f "$work/pics/dry_run_camera.png" ] || fail "no camera picture"
# Issue 16: an obstacle 1 cm from the left finger is found at step 0, alone (A) and with
# another 2.5 cm away (B); before, B's second point hid the first and step 0 passed. Step 0 is
# the start posture, so the dry run is refused once, naming the obstacle (issue 18).
ply3() {  # ply3 FILE "x y z" ...
  local f="$1"; shift
  printf 'ply\nformat ascii 1.0\nelement vertex %d\nproperty float x\nproperty float y\nproperty float z\nend_header\n' "$#" > "$f"
  for p in "$@"; do echo "$p" >> "$f"; done
}
ply3 "$work/A.ply" "-0.283 -1.084 1.089" "0.02148 -0.39893 0.73515"
ply3 "$work/B.ply" "-0.283 -1.084 1.089" "0.02148 -0.39893 0.73515" "0.04602 -0.39416 0.73515"
printf 'joint_lift: 0.6\njoint_arm: 0.1\n' > "$work/start16.yaml"
echo '{"psi": [0.3, -0.75, 1.0, 0.3, -0.70, 1.0, 0.3, -0.65, 1.0, 0, 0, 0, 1]}' > "$work/s16.jsonl"
for s in A B; do
  expect_code 2 "dry-run issue 16 scene $s" -- "$whirl" dry-run --scene "$work/$s.ply" --start "$work/start16.yaml" --samples "$work/s16.jsonl" --out "$work/v16$s.jsonl"
  expect_text "$work/err" 'the start posture fails the screen: scene_collision at link_gripper_finger_left' "scene $s: the 1 cm obstacle at the start"
  expect_text "$work/err" 'link_gripper_finger_left is 10 mm from what the camera saw at [0.0215, -0.399, 0.735]' "scene $s: the distance and the point"
done
# A scene file keeps its voxel edge: made at 5 cm, dry-run screens 5 cm cubes, and a config that
# asks for another edge is refused by name.
expect_code 0 "scene at 5 cm" -- "$whirl" scene --cloud "$work/cloud.pcd" --joints "$work/frame0.yaml" --resolution 0.05 --out "$work/scene5.pcd"
expect_code 0 "dry-run a 5 cm scene" -- "$whirl" dry-run --scene "$work/scene5.pcd" --start "$work/joints.yaml" --prior "$work/prior.yaml" --count 30 --sigma 1 --out "$work/v5.jsonl"
expect_text "$work/v5.jsonl" "in a 50 mm voxel" "the file's 5 cm voxels are screened"
printf 'scene:\n  resolution_m: 0.02\n' > "$work/res2.yaml"
expect_code 2 "dry-run with another voxel edge" -- "$whirl" dry-run --scene "$work/scene5.pcd" --config "$work/res2.yaml" --samples "$work/s16.jsonl" --out "$work/x.jsonl"
expect_text "$work/err" "scene5.pcd was made with 0.050000 m voxels but" "resolution conflict named"

# A start posture that fails the screen is refused once, saying so: lift 0, where the wrist,
# which hangs under the arm, meets the base.
printf 'joint_lift: 0.0\njoint_arm: 0.0\n' > "$work/low.yaml"
expect_code 2 "dry-run from a colliding start" -- "$whirl" dry-run --scene "$work/scene.pcd" --start "$work/low.yaml" --samples "$work/s16.jsonl" --out "$work/x.jsonl"
expect_text "$work/err" "the start posture fails the screen: self_collision" "start posture named as the problem"
expect_text "$work/err" "(--start $work/low.yaml)" "the --start file named"
[ ! -f "$work/x.jsonl" ] || fail "a refused start posture wrote verdicts"
# Without --start the Stretch starts from its stow, which passes; with another model, from every
# joint at 0, here the same Stretch at lift 0, refused.
expect_code 0 "dry-run from the stow" -- "$whirl" dry-run --scene "$work/scene.pcd" --samples "$work/samples.jsonl" --out "$work/vstow.jsonl"
expect_text "$work/out" "start posture: " "the start named"
expect_text "$work/out" "assets/stretch/stow.yaml" "the stow file named"
expect_text "$work/vstow.jsonl" '"index":0,"ok":true' "a reachable sample passes from the stow"
expect_code 2 "dry-run, another model, no --start" -- "$whirl" dry-run --scene "$work/scene.pcd" --urdf "$(dirname "$0")/../../assets/stretch/stretch.urdf" --samples "$work/s16.jsonl" --out "$work/x.jsonl"
expect_text "$work/err" "without --start every joint is at 0" "the missing --start named"
[ ! -f "$work/x.jsonl" ] || fail "a refused start posture wrote verdicts"
printf '{"psi": [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12]}\n' > "$work/short.jsonl"
expect_code 2 "12 numbers" -- "$whirl" dry-run --scene "$work/scene.pcd" --samples "$work/short.jsonl" --out "$work/x.jsonl"
expect_text "$work/err" "short.jsonl:1: field 'psi': psi must have 13 numbers, got 12" "short psi named"
printf '{"psi": [0.0, -0.75, 0.75, 0.0, -0.7, 0.75, 0.0, -0.65, 0.75, 0, 0, 0, 1]}\n{"psi": [1e400, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13]}\n' > "$work/huge.jsonl"
expect_code 2 "a number out of range" -- "$whirl" dry-run --scene "$work/scene.pcd" --samples "$work/huge.jsonl" --out "$work/x.jsonl"
expect_text "$work/err" "huge.jsonl:2: a number out of range" "1e400 named with its line"

# sim calibration: rendered tag views in a task's kitchen, solved against the truth
expect_code 0 "sim calibration" -- "$whirl" sim calibration --task "$(dirname "$0")/../../assets/tasks/drawer_a.yaml" --out "$work/simcal" --poses 8
expect_text "$work/out" "wrote 8 frames" "sim calibration report"
expect_code 0 "solve sim calibration" -- "$whirl" calibrate solve --dataset "$work/simcal" --out "$work/simcal/calibration.yaml" --no-pictures --ground-truth "$work/simcal/ground_truth.yaml"
expect_text "$work/out" "error against" "error printed"
expect_code 2 "sim calibration, missing task" -- "$whirl" sim calibration --task "$work/none.yaml" --out "$work/x"

finish cli.twin
