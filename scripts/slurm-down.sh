#!/usr/bin/env bash
# Stops what scripts/slurm-up.sh started (listed in STATE_DIR/started): slurmd and slurmctld
# by their pid files, munged when it was started too, and removes STATE_DIR once its own
# daemons are stopped. Daemons that were already running when slurm-up.sh ran are left alone,
# and so is their state. Usage: scripts/slurm-down.sh [STATE_DIR]
set -uo pipefail
dir=${1:-/tmp/granclust-slurm}
[ -f "$dir/started" ] || exit 0
stop_pidfile() {
    local f=$1
    [ -f "$f" ] || return 0
    local pid
    pid=$(cat "$f")
    kill "$pid" 2>/dev/null || return 0
    for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || return 0; sleep 0.1; done
    kill -9 "$pid" 2>/dev/null || true
}
if grep -qx slurm "$dir/started"; then
    stop_pidfile "$dir/slurmd.pid"
    stop_pidfile "$dir/slurmctld.pid"
fi
if grep -qx munged "$dir/started"; then
    stop_pidfile /run/munge/munged.pid
    pkill -x munged 2>/dev/null || true
fi
if grep -qx slurm "$dir/started"; then
    rm -rf "$dir"
else
    : >"$dir/started"
fi
