#!/usr/bin/env bash
# Starts a private single-node Slurm cluster on this machine, for the tests and for trying
# `whirl study --slurm` (docs/cluster.md): munged as the munge user, then `slurmctld -D` and
# `slurmd -D` as plain processes, everything they write under DIR (slurm.conf, the munge key and
# socket, spool folders, logs, PID files). Waits until the node is idle, then prints the line to
# point Slurm's commands at this cluster. Stop it with scripts/slurm-stop.sh DIR.
# Needs root (slurmd runs each job as its user; munged runs as the munge user) and the Debian
# packages slurm-wlm and munge (scripts/install-deps.sh).
# Usage: slurm-start.sh DIR
set -euo pipefail
[ $# -eq 1 ] || { echo "usage: slurm-start.sh DIR" >&2; exit 2; }
die() { echo "slurm-start: $*" >&2; exit 1; }
[ "$(id -u)" -eq 0 ] || die "needs root: slurmd runs jobs as their user and munged as the munge user"
for c in /usr/sbin/munged /usr/sbin/mungekey /usr/sbin/slurmctld /usr/sbin/slurmd /usr/bin/sinfo; do
  [ -x "$c" ] || die "$c is missing: install slurm-wlm and munge (scripts/install-deps.sh)"
done
id munge >/dev/null 2>&1 || die "no munge user: install munge (scripts/install-deps.sh)"

mkdir -p "$1"
dir=$(cd "$1" && pwd)
[ ! -f "$dir/slurmctld.pid" ] || die "$dir holds a cluster already (scripts/slurm-stop.sh $dir first)"
# The munge user must reach DIR/munge (and every user's sbatch its socket).
chmod 755 "$dir"
runuser -u munge -- test -x "$dir" ||
  die "the munge user cannot enter $dir: let others enter its parent folders (chmod o+x)"
# The key private to munge; its socket in a folder everyone may enter (any user's sbatch).
mkdir -p "$dir/munge" "$dir/munge-socket" "$dir/ctld" "$dir/d"
chown munge:munge "$dir/munge" "$dir/munge-socket"
chmod 700 "$dir/munge"
chmod 755 "$dir/munge-socket"
host=$(hostname -s)

# Two free TCP ports from 6817 (slurmctld, slurmd), so a lab's own Slurm is not disturbed.
port_free() { [ -z "$(ss -Hltn "sport = :$1")" ]; }
ctld_port=6817
until port_free "$ctld_port" && port_free $((ctld_port + 1)); do
  ctld_port=$((ctld_port + 2))
  [ "$ctld_port" -lt 6917 ] || die "no two free ports in 6817..6917"
done

# munged, as the munge user, with its own key and socket.
runuser -u munge -- /usr/sbin/mungekey --create --keyfile="$dir/munge/munge.key"
runuser -u munge -- /usr/sbin/munged --socket="$dir/munge-socket/munge.socket" \
  --key-file="$dir/munge/munge.key" --pid-file="$dir/munge/munged.pid" \
  --log-file="$dir/munge/munged.log" --seed-file="$dir/munge/munged.seed" \
  || die "munged did not start; see $dir/munge/munged.log"
cp "$dir/munge/munged.pid" "$dir/munged.pid"

# The node as slurmd sees it (CPUs, sockets, cores, memory).
node=$(/usr/sbin/slurmd -C | head -n 1)
[[ "$node" == NodeName=* ]] || die "slurmd -C printed '$node'"
node="${node#NodeName=* }"
cat > "$dir/slurm.conf" <<CONF
# Written by scripts/slurm-start.sh: a single-node cluster for whirl's tests.
ClusterName=whirl
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=$ctld_port
SlurmdPort=$((ctld_port + 1))
SlurmUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$dir/munge-socket/munge.socket
StateSaveLocation=$dir/ctld
SlurmdSpoolDir=$dir/d
SlurmctldPidFile=$dir/ctld/slurmctld.pid
SlurmdPidFile=$dir/d/slurmd.pid
SlurmctldLogFile=$dir/slurmctld.log
SlurmdLogFile=$dir/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
JobCompType=jobcomp/none
MpiDefault=none
SwitchType=switch/none
ReturnToService=2
MinJobAge=600
KillWait=5
NodeName=$host NodeAddr=127.0.0.1 $node State=UNKNOWN
PartitionName=debug Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF="$dir/slurm.conf"

# The daemons in the foreground (-D), as plain background processes of this script.
setsid /usr/sbin/slurmctld -D -i -f "$SLURM_CONF" >"$dir/slurmctld.out" 2>&1 </dev/null &
echo $! > "$dir/slurmctld.pid"
setsid /usr/sbin/slurmd -D -N "$host" -f "$SLURM_CONF" >"$dir/slurmd.out" 2>&1 </dev/null &
echo $! > "$dir/slurmd.pid"

for _ in $(seq 1 300); do
  state=$(sinfo -h -n "$host" -o %T 2>/dev/null || true)
  if [ "$state" = idle ]; then
    echo "slurm-start: node $host idle (ports $ctld_port, $((ctld_port + 1))); export SLURM_CONF=$SLURM_CONF"
    exit 0
  fi
  for p in slurmctld slurmd; do
    kill -0 "$(cat "$dir/$p.pid")" 2>/dev/null || { tail -n 20 "$dir/$p.log" "$dir/$p.out" >&2 || true; \
      "$(dirname "$0")/slurm-stop.sh" "$dir" >&2; die "$p stopped; its log is above"; }
  done
  sleep 0.1
done
tail -n 20 "$dir/slurmctld.log" "$dir/slurmd.log" >&2 || true
"$(dirname "$0")/slurm-stop.sh" "$dir" >&2
die "node $host not idle after 30 s (state '$state'); the logs are above"
