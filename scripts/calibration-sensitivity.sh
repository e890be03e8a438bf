#!/usr/bin/env bash
# The calibration's sensitivity study (docs/calibration.md, "Sensitivity"): for each variant, SEEDS
# seeds of `whirl calibrate synth` (each its own set-up) solved with `whirl calibrate solve --ground-truth`,
# and the median X_BC error. Usage: scripts/calibration-sensitivity.sh [build/apps/whirl] [SEEDS]
set -euo pipefail
whirl="${1:-build/apps/whirl}"
seeds="${2:-10}"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
run() {  # name, synth arguments...
  local name="$1"; shift
  local t=() r=()
  for ((s = 0; s < seeds; ++s)); do
    "$whirl" calibrate synth --out "$work/d$s" --seed "$s" "$@" >/dev/null 2>&1
    local line
    line="$("$whirl" calibrate solve --dataset "$work/d$s" --out "$work/c$s.yaml" --no-pictures \
             --ground-truth "$work/d$s/ground_truth.yaml" 2>&1 | grep '^error against')" || {
      echo "$name: seed $s did not solve" >&2; continue; }
    t+=("$(sed -E 's/.*\(\|([0-9.]+)\| mm\).*/\1/' <<<"$line")")
    r+=("$(sed -E 's/.*rotation ([0-9.]+) deg.*/\1/' <<<"$line")")
    rm -rf "$work/d$s"
  done
  median() { printf '%s\n' "$@" | sort -g | awk '{a[NR]=$1} END {if (NR % 2) print a[(NR+1)/2]; else printf "%.3f\n", (a[NR/2]+a[NR/2+1])/2}'; }
  printf '%-40s %2d seeds  median %s mm, %s deg\n' "$name" "${#t[@]}" "$(median "${t[@]}")" "$(median "${r[@]}")"
}
run "dex, no depth" --no-depth
run "dex, joints misreported 1 mm" --no-depth --joint-noise-mm 1
run "yaw + floor" --motion yaw
run "yaw + floor, depth scale error 0.5 %" --motion yaw --depth-scale-error 0.005
