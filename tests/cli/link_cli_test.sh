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

finish cli.link
