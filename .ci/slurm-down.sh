#!/usr/bin/env bash
# Stop the cluster started by .ci/slurm-up.sh: only the daemons whose pid files it wrote
# (slurmctld, slurmd, then slurmdbd and the MariaDB under it, then munged if it started it).
set -uo pipefail
SCRATCH=${GRANCHAIN_SLURM_DIR:-/tmp/granchain-slurm}
export SLURM_CONF=$SCRATCH/slurm.conf

# TERM each pid, wait up to $1 tenths of a second for all to end, then KILL what is left.
stop() {
    local tenths=$1
    shift
    local p alive
    for p in "$@"; do kill "$p" 2>/dev/null; done
    for _ in $(seq "$tenths"); do
        alive=
        for p in "$@"; do kill -0 "$p" 2>/dev/null && alive=1; done
        [ -z "$alive" ] && return
        sleep 0.1
    done
    for p in "$@"; do kill -0 "$p" 2>/dev/null && kill -9 "$p" 2>/dev/null; done
}

pids=()
for f in "$SCRATCH/slurmctld.pid" "$SCRATCH/slurmd.pid"; do
    [ -s "$f" ] && pids+=("$(cat "$f")")
done
if [ ${#pids[@]} -gt 0 ]; then
    [ -f "$SLURM_CONF" ] && timeout 10 scontrol shutdown >/dev/null 2>&1
    for _ in $(seq 100); do
        alive=
        for p in "${pids[@]}"; do kill -0 "$p" 2>/dev/null && alive=1; done
        [ -z "$alive" ] && break
        sleep 0.1
    done
    for p in "${pids[@]}"; do
        if kill -0 "$p" 2>/dev/null; then kill "$p" 2>/dev/null; sleep 0.5; kill -9 "$p" 2>/dev/null; fi
    done
fi
# slurmdbd after slurmctld (which flushes its last job records to it), MariaDB after slurmdbd.
[ -s "$SCRATCH/slurmdbd.pid" ] && stop 100 "$(cat "$SCRATCH/slurmdbd.pid")"
[ -s "$SCRATCH/mariadbd.pid" ] && stop 200 "$(cat "$SCRATCH/mariadbd.pid")"
if [ -e /run/munge/.started-by-granchain ] && [ -s /run/munge/munged.pid ]; then
    mp=$(cat /run/munge/munged.pid)
    kill "$mp" 2>/dev/null
    for _ in $(seq 50); do kill -0 "$mp" 2>/dev/null || break; sleep 0.1; done
    rm -f /run/munge/.started-by-granchain
fi
rm -f "$SCRATCH/slurmctld.pid" "$SCRATCH/slurmd.pid" "$SCRATCH/slurmdbd.pid" "$SCRATCH/mariadbd.pid"
echo "slurm-down: stopped"
exit 0
