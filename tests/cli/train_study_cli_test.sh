#!/usr/bin/env bash
# End-to-end tests of `whirl train` and `whirl study` on a drawer and its test instance, with a few
# samples (a check of the commands, not a measurement): train's files; a run killed (kill -9) at
# two moments and resumed with --resume ends with the record of an uninterrupted run; bad
# experiment files are refused naming the file and field; the study writes
# method -> task type -> split -> rates for the four methods, and the methods that share WHIRL's
# iteration 0 (no exploration, BC) hold exactly WHIRL's iteration-0 record; a study killed twice
# and re-run ends with the uninterrupted study's records and rates.
# Usage: train_study_cli_test.sh PATH/TO/whirl
whirl="$1"
. "$(dirname "$0")/common.sh"
tasks="$(cd "$(dirname "$0")/../../assets/tasks" && pwd)"

cat > "$work/whirl.yaml" <<YAML
iterations: 2
samples: 4
elites: 2
test_samples: 2
cvae: {epochs: 30}
YAML
cat > "$work/exp.yaml" <<YAML
robot: simulated
tasks: [$tasks/drawer_a.yaml, $tasks/drawer_d.yaml]
whirl: whirl.yaml
seed: 3
demo_seed: 1
calibration_poses: 8
YAML

# Runs a command in the background and kills it (kill -9) as soon as FILE has N lines, or lets
# it end if it ends first. Usage: kill_at_lines FILE N COMMAND...
kill_at_lines() {
  local file="$1" n="$2"
  shift 2
  "$@" >"$work/kout" 2>&1 &
  local pid=$!
  while kill -0 "$pid" 2>/dev/null; do
    [ "$( [ -f "$file" ] && wc -l < "$file" || echo 0)" -ge "$n" ] && break
    sleep 0.1
  done
  kill -9 "$pid" 2>/dev/null
  wait "$pid" 2>/dev/null
}

# An uninterrupted run.
expect_code 0 "train" -- "$whirl" train --config "$work/exp.yaml" --out "$work/a"
for f in exp.yaml results.json learning_curve.png experiment/record.jsonl experiment/checkpoints/iter_001/pi.bin; do
  [ -f "$work/a/$f" ] || fail "train did not write $f"
done
expect_text "$work/out" "drawer_d (test)" "the test instance is reported"
python3 - "$work/a/results.json" <<'PY' || fail "train's results.json is not as documented"
import json, sys
r = json.load(open(sys.argv[1]))
# The same about.instances as the demo's: task -> {type, split, rates, screened_out}.
inst = r["about"]["instances"]
assert set(inst) == {"drawer_a", "drawer_d"}, list(inst)
assert inst["drawer_a"]["split"] == "train" and inst["drawer_d"]["split"] == "test", inst
for name, i in inst.items():
    assert i["type"] == "drawer", (name, i)
    assert len(i["rates"]) == 2 and len(i["screened_out"]) == 2, (name, i)
# The type's training rate is drawer_a's (the one training instance).
assert r["WHIRL"]["drawer"]["train"] == inst["drawer_a"]["rates"], r
PY
lines=$(wc -l < "$work/a/experiment/record.jsonl")
[ "$lines" -ge 12 ] || fail "record.jsonl has $lines lines, want >= 12 (2 iterations x (4 + 2))"
# Resuming a finished run adds nothing.
expect_code 0 "train --resume (finished)" -- "$whirl" train --resume "$work/a"
cmp -s "$work/a/experiment/record.jsonl" <(head -n "$lines" "$work/a/experiment/record.jsonl") \
  && [ "$(wc -l < "$work/a/experiment/record.jsonl")" -eq "$lines" ] || fail "resuming a finished run changed its record"
# Refused: starting over an experiment.
expect_code 2 "train into an experiment" -- "$whirl" train --config "$work/exp.yaml" --out "$work/a"
expect_text "$work/err" "holds an experiment already" "refusal"

# Killed at two moments (after the first and the fifth sample), then resumed.
for k in 1 5; do
  d="$work/k$k"
  kill_at_lines "$d/experiment/record.jsonl" "$k" "$whirl" train --config "$work/exp.yaml" --out "$d"
  killed_at=$(wc -l < "$d/experiment/record.jsonl")
  [ "$killed_at" -lt "$lines" ] || fail "kill $k: the run had finished before the kill"
  expect_code 0 "train --resume after kill -9 ($killed_at lines)" -- "$whirl" train --resume "$d"
  cmp -s "$work/a/experiment/record.jsonl" "$d/experiment/record.jsonl" || fail "kill $k: resumed record differs from the uninterrupted one"
  cmp -s "$work/a/experiment/checkpoints/iter_001/pi.bin" "$d/experiment/checkpoints/iter_001/pi.bin" || fail "kill $k: pi.bin differs"
done

# Bad experiment files.
printf 'robot: stretch\ntasks: [%s/drawer_a.yaml]\n' "$tasks" > "$work/real.yaml"
expect_code 2 "train on a stretch without an endpoint" -- "$whirl" train --config "$work/real.yaml" --out "$work/r"
expect_text "$work/err" "real.yaml: field 'robot.connect' kind stretch needs connect: tcp://HOST:PORT" "endpoint asked for"
printf 'robot: {kind: spot}\ntasks: [%s/drawer_a.yaml]\n' "$tasks" > "$work/spot.yaml"
expect_code 2 "train on an unknown robot" -- "$whirl" train --config "$work/spot.yaml" --out "$work/r"
expect_text "$work/err" "spot.yaml: field 'robot' kind 'spot' is not one of simulated, stretch" "kind refused"
# Nobody at the endpoint: after trying for 10 s, a clear error, no experiment record.
printf 'robot: {kind: stretch, connect: "tcp://127.0.0.1:9"}\ntasks: [%s/drawer_a.yaml]\ncalibration_poses: 6\n' "$tasks" > "$work/gone.yaml"
expect_code 2 "train on a robot nobody serves" -- "$whirl" train --config "$work/gone.yaml" --out "$work/g"
expect_text "$work/err" "cannot reach the robot at tcp://127.0.0.1:9" "unreachable robot named"
[ ! -f "$work/g/experiment/record.jsonl" ] || fail "an unreachable robot left a record"
# robots: (several robots at once) refused by field: beside robot:, a name that is not a task, a
# task no robot serves, an endpoint that is not tcp://, an entry without tasks.
t2="$tasks/drawer_a.yaml, $tasks/door_a.yaml"
printf 'robot: simulated\nrobots: [{connect: "tcp://127.0.0.1:9", tasks: [drawer_a, door_a]}]\ntasks: [%s]\n' "$t2" > "$work/both.yaml"
expect_code 2 "robot and robots" -- "$whirl" train --config "$work/both.yaml" --out "$work/r"
expect_text "$work/err" "both.yaml: field 'robots' takes the place of 'robot'" "robot with robots refused"
printf 'robots: [{connect: "tcp://127.0.0.1:9", tasks: [drawer_a, door_z]}]\ntasks: [%s]\n' "$t2" > "$work/name.yaml"
expect_code 2 "robots with an unknown task" -- "$whirl" train --config "$work/name.yaml" --out "$work/r"
expect_text "$work/err" "name.yaml: field 'robots[0].tasks[1]' 'door_z' is not one of the experiment's tasks (drawer_a, door_a)" "unknown task named"
printf 'robots: [{connect: "tcp://127.0.0.1:9", tasks: [drawer_a]}]\ntasks: [%s]\n' "$t2" > "$work/unserved.yaml"
expect_code 2 "robots leaving a task unserved" -- "$whirl" train --config "$work/unserved.yaml" --out "$work/r"
expect_text "$work/err" "unserved.yaml: field 'robots' no robot serves task 'door_a'" "unserved task named"
printf 'robots: [{connect: "stretch-1:4710", tasks: [drawer_a]}]\ntasks: [%s/drawer_a.yaml]\n' "$tasks" > "$work/tcp.yaml"
expect_code 2 "robots with a bad endpoint" -- "$whirl" train --config "$work/tcp.yaml" --out "$work/r"
expect_text "$work/err" "tcp.yaml: field 'robots[0].connect' 'stretch-1:4710' is not tcp://HOST:PORT" "endpoint named"
printf 'robots: [{connect: "tcp://127.0.0.1:9"}]\ntasks: [%s/drawer_a.yaml]\n' "$tasks" > "$work/notasks.yaml"
expect_code 2 "robots entry without tasks" -- "$whirl" train --config "$work/notasks.yaml" --out "$work/r"
expect_text "$work/err" "notasks.yaml: field 'robots[0].tasks' is missing" "missing tasks named"
printf 'tasks: [nowhere.yaml]\n' > "$work/missing.yaml"
expect_code 2 "train with a missing task file" -- "$whirl" train --config "$work/missing.yaml" --out "$work/m"
expect_text "$work/err" "missing.yaml: field 'tasks[0]'" "missing task named"
printf 'tasks: [%s/drawer_a.yaml]\nsamples: 3\n' "$tasks" > "$work/unknown.yaml"
expect_code 2 "train with an unknown field" -- "$whirl" train --config "$work/unknown.yaml" --out "$work/u"
expect_text "$work/err" "unknown.yaml: unknown field 'samples'" "unknown field named"
# Two tasks naming two robot files: refused, naming the second task's file and robot.
mkdir -p "$work/tr/tasks"
ln -s "$tasks/../kitchen" "$work/tr/kitchen"
ln -s "$tasks/cameras" "$work/tr/tasks/cameras"
cp "$tasks/../stretch/stretch.urdf" "$work/other_stretch.urdf"
sed "s|^robot: .*|robot: $work/other_stretch.urdf|" "$tasks/drawer_a.yaml" > "$work/tr/tasks/drawer_a.yaml"
printf 'tasks: [%s/door_a.yaml, %s/tr/tasks/drawer_a.yaml]\n' "$tasks" "$work" > "$work/two.yaml"
expect_code 2 "train with two robots" -- "$whirl" train --config "$work/two.yaml" --out "$work/t2"
expect_text "$work/err" "drawer_a.yaml: robot '$work/other_stretch.urdf' is not" "the second robot named"
[ ! -e "$work/r" ] && [ ! -e "$work/m" ] && [ ! -e "$work/u" ] || fail "a refused run created its folder"

# The study, quick, one seed.
expect_code 0 "study --quick" -- "$whirl" study --quick --seeds 1 --tasks drawer_a,drawer_d --out "$work/s"
for f in results.json summary.md learning_curves.png seed_0/whirl/drawer/record.jsonl seed_0/bc/drawer/record.jsonl; do
  [ -f "$work/s/$f" ] || fail "study did not write $f"
done
python3 - "$work/s" <<'PY' || fail "study results are not as documented"
import json, sys
d = sys.argv[1]
r = json.load(open(d + "/results.json"))
assert set(r) == {"about", "WHIRL", "no exploration", "no agent-agnostic", "BC"}, list(r)
for m in ("WHIRL", "no exploration", "no agent-agnostic", "BC"):
    for split in ("train", "test"):
        rates = r[m]["drawer"][split]
        assert len(rates) == 2, (m, split, rates)
        assert all(x is None or 0 <= x <= 1 for x in rates), rates
def it0(path):
    return [l for l in open(path) if json.loads(l)["iteration"] == 0]
w = it0(d + "/seed_0/whirl/drawer/record.jsonl")
assert w, "no iteration 0"
for m in ("no_exploration", "bc"):
    assert it0(d + "/seed_0/" + m + "/drawer/record.jsonl") == w, m
bc = [json.loads(l) for l in open(d + "/seed_0/bc/drawer/record.jsonl")]
assert all(x["policy"] == "bc" for x in bc if x["iteration"] == 1), "BC's iteration 1 is not drawn from its fit"
# The intervals: each method's estimate is its last iteration's rate, inside its interval; the
# paired differences are WHIRL's estimate minus the method's.
iv = r["about"]["intervals"]
for m in ("WHIRL", "no exploration", "no agent-agnostic", "BC"):
    for split in ("train", "test"):
        c = iv[m]["drawer"][split]
        assert abs(c["estimate"] - r[m]["drawer"][split][-1]) < 1e-12, (m, split, c)
        assert c["lower"] <= c["estimate"] <= c["upper"], (m, split, c)
        assert c["instance_runs"] == 1, c
for m in ("no exploration", "no agent-agnostic", "BC"):
    c = r["about"]["differences"]["WHIRL - " + m]["drawer"]["train"]
    assert abs(c["estimate"] - (iv["WHIRL"]["drawer"]["train"]["estimate"] - iv[m]["drawer"]["train"]["estimate"])) < 1e-12, c
assert "paired on the same instance-runs" in open(d + "/summary.md").read(), "summary.md lacks the differences"
PY
expect_text "$work/out" "BC" "the table lists BC"

# The study killed (kill -9) at two moments, each time re-run with the same command: in WHIRL's
# record (its 5th line), then in no agent-agnostic's (its 3rd, after two methods are done). The
# re-run resumes every store, so every record and every rate equals the uninterrupted study's.
study_args=(study --quick --seeds 1 --tasks drawer_a,drawer_d --out "$work/sk")
for watch in "whirl:5" "no_agent_agnostic:3"; do
  m=${watch%%:*}; k=${watch##*:}
  kill_at_lines "$work/sk/seed_0/$m/drawer/record.jsonl" "$k" "$whirl" "${study_args[@]}"
  [ ! -f "$work/sk/results.json" ] || fail "study kill in $m: the study had finished before the kill"
done
expect_code 0 "study re-run after two kills" -- "$whirl" "${study_args[@]}"
for m in whirl no_exploration no_agent_agnostic bc; do
  cmp -s "$work/s/seed_0/$m/drawer/record.jsonl" "$work/sk/seed_0/$m/drawer/record.jsonl" \
    || fail "study kill: $m's resumed record differs from the uninterrupted one"
done
python3 - "$work/s/results.json" "$work/sk/results.json" <<'PY' || fail "study kill: the resumed rates differ"
import json, sys
a, b = (json.load(open(f)) for f in sys.argv[1:])
for m in ("WHIRL", "no exploration", "no agent-agnostic", "BC"):
    assert a[m] == b[m], (m, a[m], b[m])
assert a["about"]["per_seed"] == b["about"]["per_seed"]
PY

finish train_study_cli_test
