#!/usr/bin/env bash
# Stops the cluster scripts/slurm-start.sh DIR started: cancels its jobs, then ends slurmd,
# slurmctld and munged by the PIDs in DIR (TERM, then KILL after 10 s). Leaves DIR's files.
# Usage: slurm-stop.sh DIR
set -uo pipefail
[ $# -eq 1 ] || { echo "usage: slurm-stop.sh DIR" >&2; exit 2; }
dir=$(cd "$1" && pwd) || exit 1

# The jobs first, so that no job's processes outlive the daemons.
if [ -f "$dir/slurmctld.pid" ] && kill -0 "$(cat "$dir/slurmctld.pid")" 2>/dev/null; then
  export SLURM_CONF="$dir/slurm.conf"
  jobs=$(squeue -h -o %A 2>/dev/null)
  if [ -n "$jobs" ]; then
    # shellcheck disable=SC2086
    scancel $jobs 2>/dev/null
    for _ in $(seq 1 100); do
      [ -z "$(squeue -h -t R,CG -o %A 2>/dev/null)" ] && break
      sleep 0.1
    done
  fi
fi

stop() {  # stop NAME: TERM, then KILL, the PID in DIR/NAME.pid
  local f="$dir/$1.pid" pid
  [ -f "$f" ] || return 0
  pid=$(cat "$f")
  if kill -0 "$pid" 2>/dev/null; then
    kill -TERM "$pid"
    for _ in $(seq 1 100); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
    kill -0 "$pid" 2>/dev/null && kill -KILL "$pid"
  fi
  rm -f "$f"
}
stop slurmd
stop slurmctld
stop munged
echo "slurm-stop: stopped the cluster in $dir"
