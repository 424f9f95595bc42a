#!/usr/bin/env bash
# Starts a single-node Slurm on localhost for the sweep tests (Debian's slurmctld, slurmd,
# munge; installed first when missing). Idempotent: when the cluster answers already it only
# prints the configuration path. Prints `SLURM_CONF=...` on its last line; callers export it.
# What it starts (munged, slurmctld, slurmd) is listed in STATE_DIR/started, so that
# scripts/slurm-down.sh stops exactly those and leaves daemons that were already running.
# Usage: scripts/slurm-up.sh [STATE_DIR]   (default /tmp/granclust-slurm)
set -euo pipefail
dir=${1:-/tmp/granclust-slurm}
conf="$dir/slurm.conf"
mkdir -p "$dir"
: >"$dir/started"

if ! command -v slurmctld >/dev/null || ! command -v slurmd >/dev/null || ! command -v munged >/dev/null \
    || ! command -v sbatch >/dev/null; then
    pkgs=(slurmctld slurmd slurm-client munge)
    if [ "$(id -u)" = 0 ]; then
        apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "${pkgs[@]}" >/dev/null
    else
        sudo apt-get update -qq && sudo DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "${pkgs[@]}" >/dev/null
    fi
fi

if [ -f "$conf" ] && SLURM_CONF="$conf" timeout 10 scontrol ping 2>/dev/null | grep -q UP \
    && SLURM_CONF="$conf" timeout 10 sinfo -h -o %T 2>/dev/null | grep -qE '^(idle|mixed|allocated)'; then
    echo "SLURM_CONF=$conf"
    exit 0
fi

if [ "$(id -u)" != 0 ]; then
    echo "scripts/slurm-up.sh: starting slurmd needs root (SlurmUser=root, SlurmdUser=root)" >&2
    exit 2
fi

mkdir -p "$dir/state" "$dir/spool" /run/munge /var/log/munge /var/lib/munge
# munge: a generated key when the package left none; munged refuses root without --force.
if [ ! -s /etc/munge/munge.key ]; then
    dd if=/dev/urandom bs=1 count=1024 of=/etc/munge/munge.key 2>/dev/null
fi
chmod 0400 /etc/munge/munge.key
if ! munge -n 2>/dev/null | unmunge >/dev/null 2>&1; then
    munged --force
    echo munged >>"$dir/started"
    for _ in $(seq 50); do munge -n 2>/dev/null | unmunge >/dev/null 2>&1 && break; sleep 0.1; done
fi

host=$(hostname -s)
# At least 8 CPUs (slurmd takes the configured count, `config_overrides`): the tests run eight
# tiny array tasks at once to check that their table updates serialise.
cpus=$(( $(nproc) > 8 ? $(nproc) : 8 ))
mem=$(awk '/MemTotal/ {print int($2 / 1024 * 0.9)}' /proc/meminfo)
cat >"$conf" <<EOF
# Written by scripts/slurm-up.sh: one node, this machine, for tests.
ClusterName=granclust
SlurmctldHost=$host
SlurmUser=root
SlurmdUser=root
SlurmdParameters=config_overrides
AuthType=auth/munge
CredType=cred/munge
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
SlurmctldLogFile=$dir/slurmctld.log
SlurmdLogFile=$dir/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
MpiDefault=none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SchedulerType=sched/backfill
ReturnToService=2
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SlurmctldTimeout=30
SlurmdTimeout=30
NodeName=$host CPUs=$cpus RealMemory=$mem State=UNKNOWN
PartitionName=debug Nodes=ALL Default=YES MaxTime=INFINITE State=UP
EOF
export SLURM_CONF="$conf"
pkill -x slurmctld 2>/dev/null || true
pkill -x slurmd 2>/dev/null || true
sleep 0.5
slurmctld -f "$conf"
slurmd -f "$conf"
echo slurm >>"$dir/started"
for _ in $(seq 100); do
    if sinfo -h -o %T 2>/dev/null | grep -qE '^(idle|mixed|allocated)'; then
        echo "SLURM_CONF=$conf"
        exit 0
    fi
    sleep 0.2
done
echo "scripts/slurm-up.sh: the node did not come up; see $dir/slurmctld.log and $dir/slurmd.log" >&2
sinfo >&2 || true
exit 1
