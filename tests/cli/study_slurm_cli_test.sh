#!/usr/bin/env bash
# `whirl study` on a real single-node Slurm cluster (docs/cluster.md), started by
# scripts/slurm-start.sh and always stopped by scripts/slurm-stop.sh: a quick study of 2 seeds x
# 2 methods (WHIRL and BC, which shares WHIRL's iteration 0) submitted with --slurm returns at
# once; one cell is cancelled (scancel) and another SIGKILLed mid-run; while they are not done
# `whirl study --merge` refuses, naming them; the merge job submits them again, they resume from
# their records, and the merged results.json and learning_curves.png equal a single-machine
# `whirl study` with the same seeds byte for byte, summary.md too but for its time, and every
# record equals the single-machine one. Also: the refusals of bad --cell, --merge and --slurm
# arguments (a task that is not there, before anything is saved or submitted), and
# --slurm-script-only submitting nothing.
# Needs root (slurmd, munged): run as another user it starts itself again with `sudo -n` when it
# may, and otherwise exits 77 (skipped, saying why).
# Usage: study_slurm_cli_test.sh PATH/TO/whirl
whirl="$1"
if [ "$(id -u)" -ne 0 ]; then
  if command -v sudo >/dev/null && sudo -n true 2>/dev/null; then exec sudo -n -E bash "$0" "$@"; fi
  echo "study_slurm_cli_test: SKIPPED: needs root (or sudo without a password) to start slurmd and munged"
  exit 77
fi
. "$(dirname "$0")/common.sh"
scripts="$(cd "$(dirname "$0")/../../scripts" && pwd)"
tasks="$(cd "$(dirname "$0")/../../assets/tasks" && pwd)"
chmod 711 "$work"  # the munge user enters $work/cluster
trap '"$scripts/slurm-stop.sh" "$work/cluster" >/dev/null 2>&1; rm -rf "$work"' EXIT

cat > "$work/whirl.yaml" <<YAML
cvae: {epochs: 30}
YAML
study=(--quick --config "$work/whirl.yaml" --methods WHIRL,BC --tasks drawer_a,drawer_d --seeds)

# Waits (up to $3 s) until file $1 has at least $2 lines.
wait_lines() {
  for _ in $(seq 1 $(($3 * 10))); do
    [ -f "$1" ] && [ "$(wc -l < "$1")" -ge "$2" ] && return 0
    sleep 0.1
  done
  return 1
}

# The single-machine study: the reference.
expect_code 0 "single-machine study" -- "$whirl" study "${study[@]}" 2 --threads 2 --out "$work/single"

"$scripts/slurm-start.sh" "$work/cluster" >"$work/start.log" 2>&1 || { cat "$work/start.log"; fail "slurm-start.sh"; finish study_slurm_cli_test; }
export SLURM_CONF="$work/cluster/slurm.conf"
expect_text "$work/start.log" "idle" "the node is idle"

# Refusals, before anything is submitted.
expect_code 2 "merge of a folder without a study" -- "$whirl" study --merge "$work/nowhere"
expect_text "$work/err" "nowhere/study.json: not there" "missing study.json named"
expect_code 0 "--slurm-script-only" -- "$whirl" study --slurm-script-only "${study[@]}" 2 --out "$work/c"
for f in study.json study-whirl.yaml slurm/cells.sh slurm/merge.sh; do
  [ -f "$work/c/$f" ] || fail "--slurm-script-only did not write $f"
done
expect_text "$work/out" "sbatch --parsable --array=0-3" "the submit command printed"
[ -z "$(squeue -h)" ] || fail "--slurm-script-only submitted a job"
expect_code 2 "--slurm with other seeds into the same folder" -- "$whirl" study --slurm "${study[@]}" 3 --out "$work/c"
expect_text "$work/err" "study.json: the study there has another 'seeds' (2, not 3)" "the other study named"
expect_code 2 "--slurm with a task that is not there" -- "$whirl" study --slurm --quick --tasks drawer_zz --out "$work/bad"
expect_text "$work/err" "drawer_zz.yaml: file not found" "the missing task named"
[ ! -e "$work/bad/study.json" ] && [ -z "$(squeue -h)" ] || fail "a refused --slurm saved or submitted something"
expect_code 2 "--cell out of range" -- "$whirl" study --cell 4 --out "$work/c"
expect_text "$work/err" "--cell 4: the study in $work/c has 4 cells (0..3)" "the cells counted"

# Submitted: returns at once with the jobs' ids.
start=$(date +%s)
expect_code 0 "study --slurm" -- "$whirl" study --slurm "${study[@]}" 2 --out "$work/c"
[ $(($(date +%s) - start)) -le 10 ] || fail "study --slurm took more than 10 s to return"
expect_text "$work/out" "cells job" "the array job named"
job=$(sed -n 's/.*cells job \([0-9]*\) (array 0-3).*/\1/p' "$work/out")
[ -n "$job" ] || fail "no array job id in: $(cat "$work/out")"

# Cell 0 (seed 0, WHIRL) cancelled after its third sample.
record0="$work/c/seed_0/whirl/drawer/record.jsonl"
wait_lines "$record0" 3 300 || fail "cell 0 wrote no 3 samples in 300 s"
scancel "${job}_0"
for _ in $(seq 1 100); do squeue -h -j "${job}_0" -t R,CG 2>/dev/null | grep -q . || break; sleep 0.1; done
[ ! -f "$work/c/seed_0/whirl/cell.json" ] || fail "cell 0 had finished before scancel"
cp "$record0" "$work/record0.killed"

# Cell 3 (seed 1, BC): its process SIGKILLed after its second sample.
record3="$work/c/seed_1/bc/drawer/record.jsonl"
wait_lines "$record3" 2 300 || fail "cell 3 wrote no 2 samples in 300 s"
pid=$(pgrep -f -- "study --cell 3 --out $work/c\$")
[ -n "$pid" ] && kill -KILL "$pid" || fail "cell 3's process not found"
for _ in $(seq 1 100); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
[ ! -f "$work/c/seed_1/bc/cell.json" ] || fail "cell 3 had finished before its kill"
cp "$record3" "$work/record3.killed"

# Not done: the merge refuses, naming both cells.
expect_code 2 "merge with two cells killed" -- "$whirl" study --merge "$work/c"
expect_text "$work/err" "cell 0 (seed 0, WHIRL)" "the cancelled cell named"
expect_text "$work/err" "cell 3 (seed 1, BC)" "the killed cell named"
[ ! -f "$work/c/results.json" ] || fail "a refused merge wrote results.json"

# The merge job submits the two cells again; they resume; the second merge job merges.
for _ in $(seq 1 600); do
  [ -f "$work/c/results.json" ] && [ -z "$(squeue -h)" ] && break
  sleep 1
done
[ -f "$work/c/results.json" ] || { fail "no results.json after 600 s"; squeue; tail -n 5 "$work/c/slurm/"*.out; }
[ "$(wc -l < "$work/c/slurm/submissions.log")" -eq 2 ] || fail "want 2 submissions: $(cat "$work/c/slurm/submissions.log")"
expect_text "$work/c/slurm/submissions.log" "(array 0,3)" "the two cells submitted again"
expect_text "$work/c/slurm/merge.out" "submitting them again (resubmission 1 of 3)" "the merge job resubmits"
expect_text "$work/c/slurm/merge.out" "4 cells merged" "the second merge job merges"
for c in 0 3; do
  expect_text "$work/c/slurm/cell_$c.out" "from its record" "cell $c resumes"
done
for k in "0:$record0" "3:$record3"; do
  c=${k%%:*}; f=${k#*:}; n=$(wc -l < "$work/record$c.killed")
  cmp -s <(head -n "$n" "$work/record$c.killed") <(head -n "$n" "$f") || fail "cell $c: its record was not kept"
done

# Equal to the single-machine study.
(cd "$work/single" && find . -name record.jsonl | sort) > "$work/records"
[ "$(wc -l < "$work/records")" -eq 4 ] || fail "the single-machine study has $(wc -l < "$work/records") records, want 4"
while read -r f; do
  cmp -s "$work/single/$f" "$work/c/$f" || fail "record $f differs from the single-machine one"
done < "$work/records"
cmp -s "$work/single/results.json" "$work/c/results.json" || fail "results.json differs: $(diff "$work/single/results.json" "$work/c/results.json" | head)"
cmp -s "$work/single/learning_curves.png" "$work/c/learning_curves.png" || fail "learning_curves.png differs"
# summary.md: the same but for the time on its third line.
mask() { sed '3s/^\(`[^`]*`\), [0-9]* s[^.]*\. /\1, TIME. /' "$1"; }
cmp -s <(mask "$work/single/summary.md") <(mask "$work/c/summary.md") || fail "summary.md differs: $(diff "$work/single/summary.md" "$work/c/summary.md")"
[ "$(diff "$work/single/summary.md" "$work/c/summary.md" | grep -c '^[<>]')" -eq 2 ] || fail "summary.md: more than its time line differs"
expect_text "$work/c/summary.md" "of the cells' own wall times, summed (whirl study --merge of 4 cells)" "the merged time says what it is"
# By hand, the merge gives the same files again.
expect_code 0 "merge by hand" -- "$whirl" study --merge "$work/c"
cmp -s "$work/single/results.json" "$work/c/results.json" || fail "results.json of the merge by hand differs"

# Stopped by PID: no daemon left.
pids="$(cat "$work/cluster/"{slurmctld,slurmd,munged}.pid)"
"$scripts/slurm-stop.sh" "$work/cluster" >/dev/null || fail "slurm-stop.sh"
for p in $pids; do ! kill -0 "$p" 2>/dev/null || fail "process $p still runs after slurm-stop.sh"; done

finish study_slurm_cli_test
