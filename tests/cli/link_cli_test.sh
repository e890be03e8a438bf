#!/usr/bin/env bash
# The link's commands refuse bad input by name, with exit 2 and nothing left running: keys are
# never overwritten, a keys folder without the robot's secret is named, a bad time scale is
# refused. (The protocol itself: tests/link/conformance.py.)
# Usage: link_cli_test.sh PATH/TO/whirl
whirl="$1"
. "$(dirname "$0")/common.sh"
task="$(cd "$(dirname "$0")/../../assets/tasks" && pwd)/drawer_a.yaml"

expect_code 0 "keygen" -- "$whirl" link keygen --out "$work/keys"
for f in robot.key robot.key_secret learner.key learner.key_secret authorized_clients/learner.key; do
  [ -f "$work/keys/$f" ] || fail "keygen did not write $f"
done
cp "$work/keys/robot.key_secret" "$work/robot.before"
expect_code 2 "keygen over keys" -- "$whirl" link keygen --out "$work/keys"
expect_text "$work/err" "robot.key: exists; keys are never overwritten" "overwrite refused"
cmp -s "$work/keys/robot.key_secret" "$work/robot.before" || fail "keygen changed an existing key"

mkdir -p "$work/nokeys"
expect_code 2 "serve with a keys folder without the robot's secret" -- timeout 60 "$whirl" sim serve --task "$task" --bind tcp://127.0.0.1:0 --state-port 0 --keys "$work/nokeys" </dev/null
expect_text "$work/err" "nokeys/robot.key_secret: cannot be read" "missing secret named"
expect_code 2 "serve at time scale 0" -- timeout 60 "$whirl" sim serve --task "$task" --time-scale 0 </dev/null
expect_text "$work/err" "--time-scale must be > 0" "time scale refused"
expect_code 2 "serve a missing task" -- timeout 60 "$whirl" sim serve --task "$work/none.yaml" </dev/null

# The live commands (docs/live-training.md): what they need, named before anything connects.
expect_code 2 "check with neither frames nor a robot" -- "$whirl" calibrate check --calibration "$task"
expect_text "$work/err" "calibrate check needs --dataset DIR or --connect tcp://HOST:PORT" "check's source named"
expect_code 2 "scene with neither a cloud nor a robot" -- "$whirl" scene --out "$work/s.pcd"
expect_text "$work/err" "scene needs --cloud FILE or --connect tcp://HOST:PORT" "scene's source named"
expect_code 2 "live scene without a calibration" -- "$whirl" scene --connect tcp://127.0.0.1:1 --out "$work/s.pcd"
expect_text "$work/err" "scene --connect needs --calibration calibration.yaml" "calibration asked for"
expect_code 2 "record from a non-tcp endpoint" -- "$whirl" record --connect ipc://robot --out "$work/rec"
expect_text "$work/err" "--connect ipc://robot: not tcp://HOST:PORT" "endpoint refused"
[ ! -e "$work/rec" ] || fail "record wrote a folder it could not fill"
mkdir -p "$work/live"
printf 'robot: {kind: stretch, connect: tcp://127.0.0.1:1}\nkitchen: {calibration: %s, gate_every: 0}\ntasks: []\n' "$task" > "$work/live/exp.yaml"
expect_code 2 "a live experiment with gate_every 0" -- "$whirl" train --config "$work/live/exp.yaml" --out "$work/live/run"
expect_text "$work/err" "exp.yaml: field 'kitchen' gate_every must be >= 1" "gate_every refused by name"
printf 'robot: {kind: stretch, connect: tcp://127.0.0.1:1}\nkitchen: {calibration: %s, gates: 3}\ntasks: []\n' "$task" > "$work/live/exp.yaml"
expect_code 2 "a live experiment with an unknown key" -- "$whirl" train --config "$work/live/exp.yaml" --out "$work/live/run"
expect_text "$work/err" "unknown field 'kitchen.gates'" "unknown key named"
[ ! -e "$work/live/run" ] || fail "train made a run folder for a refused experiment"
printf '[tasks]: 1\n' > "$work/live/exp.yaml"
expect_code 2 "an experiment with a list for a key" -- "$whirl" train --config "$work/live/exp.yaml" --out "$work/live/run"
expect_text "$work/err" "exp.yaml: a key that is not a name" "a non-scalar key named with the file"
printf 'robot: {[kind]: stretch}\ntasks: [%s]\n' "$task" > "$work/live/exp.yaml"
expect_code 2 "an experiment with a list for a robot key" -- "$whirl" train --config "$work/live/exp.yaml" --out "$work/live/run"
expect_text "$work/err" "field 'robot' has a key that is not a name" "the robot's non-scalar key named"

finish cli.link
