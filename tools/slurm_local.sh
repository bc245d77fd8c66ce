#!/usr/bin/env bash
# A real single-node SLURM on this machine (Debian's slurm-wlm and munge),
# for testing the workflow's cluster path: `tools/slurm_local.sh start DIR`
# writes DIR/slurm.conf, starts munged, slurmctld and slurmd (as root, state
# and logs under DIR) and waits until the node takes jobs; `stop DIR` stops
# them. Clients find the cluster through SLURM_CONF=DIR/slurm.conf.
#   sudo bash tools/slurm_local.sh start /tmp/qs-slurm
#   SLURM_CONF=/tmp/qs-slurm/slurm.conf snakemake --profile workflow/profiles/slurm ...
#   sudo bash tools/slurm_local.sh stop /tmp/qs-slurm
set -euo pipefail
cmd="${1:?usage: tools/slurm_local.sh start|stop DIR}"
DIR="$(mkdir -p "${2:?usage: tools/slurm_local.sh start|stop DIR}" && cd "$2" && pwd)"
CONF="$DIR/slurm.conf"

stop() {
  for d in slurmd slurmctld munged; do
    [ -f "$DIR/$d.pid" ] && kill "$(cat "$DIR/$d.pid")" 2>/dev/null || true
  done
  sleep 1
  rm -f "$DIR"/*.pid
}

if [ "$cmd" = stop ]; then
  stop
  exit 0
fi
[ "$cmd" = start ] || { echo "slurm_local: unknown command '$cmd' (start, stop)" >&2; exit 2; }
for tool in munged slurmctld slurmd sinfo; do
  command -v "$tool" > /dev/null || { echo "slurm_local: $tool missing (apt-get install slurm-wlm munge)" >&2; exit 2; }
done
stop
mkdir -p "$DIR/spool" "$DIR/state" "$DIR/munge" "$DIR/log"
node="$(hostname -s)"
cpus="$(nproc)"
mem_mb=$(( $(awk '/MemTotal/ {print $2}' /proc/meminfo) / 1024 - 1024 ))
cat > "$CONF" <<CONF
ClusterName=quicksand-local
SlurmctldHost=$node
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
MpiDefault=none
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
ReturnToService=2
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core_Memory
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
JobAcctGatherType=jobacct_gather/none
SlurmctldPidFile=$DIR/slurmctld.pid
SlurmdPidFile=$DIR/slurmd.pid
SlurmdSpoolDir=$DIR/spool
StateSaveLocation=$DIR/state
SlurmctldLogFile=$DIR/log/slurmctld.log
SlurmdLogFile=$DIR/log/slurmd.log
SlurmctldPort=16817
SlurmdPort=16818
MinJobAge=600
NodeName=$node CPUs=$cpus RealMemory=$mem_mb State=UNKNOWN
PartitionName=local Nodes=$node Default=YES MaxTime=INFINITE State=UP
CONF
# munge: its own socket and key copy, so that a system munged is left alone.
cp /etc/munge/munge.key "$DIR/munge/munge.key"
chmod 400 "$DIR/munge/munge.key"
munged --key-file="$DIR/munge/munge.key" --socket="$DIR/munge/munge.socket" \
  --pid-file="$DIR/munged.pid" --log-file="$DIR/log/munged.log" --seed-file="$DIR/munge/seed" --force
export SLURM_CONF="$CONF"
# The slurm daemons talk to munge through its default socket path unless told.
mkdir -p /run/munge
ln -sf "$DIR/munge/munge.socket" /run/munge/munge.socket.2
slurmctld -f "$CONF"
slurmd -f "$CONF"
for _ in $(seq 60); do
  if sinfo -h -o %t 2>/dev/null | grep -qE '^(idle|mix|alloc)'; then
    echo "slurm_local: node $node up ($cpus CPUs); export SLURM_CONF=$CONF"
    exit 0
  fi
  sleep 1
done
echo "slurm_local: the node did not come up; logs in $DIR/log" >&2
exit 1
