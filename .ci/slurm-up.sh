#!/usr/bin/env bash
# Start a single-node SLURM cluster bound to 127.0.0.1 for the integration test tests/workflow_slurm.rs.
# Debian's slurm-wlm 22.05 + munge, no systemd, no
# cgroups (proctrack/linuxproc, task/none), accounting off, batch_sched_delay=0.
# Needs root. Everything lives in $GRANCHAIN_SLURM_DIR (default /tmp/granchain-slurm); the
# clients find the cluster through SLURM_CONF=$GRANCHAIN_SLURM_DIR/slurm.conf.
# Stop it with .ci/slurm-down.sh (which only ends the daemons whose pid files are here).
set -euo pipefail
SCRATCH=${GRANCHAIN_SLURM_DIR:-/tmp/granchain-slurm}

if [ "$(id -u)" != 0 ]; then
    echo "slurm-up: needs root (installs packages, starts munged/slurmctld/slurmd)" >&2
    exit 1
fi

if ! command -v slurmctld >/dev/null || ! command -v slurmd >/dev/null \
    || ! command -v sbatch >/dev/null || ! command -v munged >/dev/null; then
    # Keep postinst scripts from starting daemons on images without a policy-rc.d.
    if [ ! -e /usr/sbin/policy-rc.d ]; then
        printf '#!/bin/sh\nexit 101\n' > /usr/sbin/policy-rc.d
        chmod 0755 /usr/sbin/policy-rc.d
        created_policy=1
    fi
    ok=
    for attempt in 1 2 3; do
        if apt-get update -q && DEBIAN_FRONTEND=noninteractive apt-get install -y -q \
            --no-install-recommends slurmctld slurmd slurm-client munge; then
            ok=1
            break
        fi
        echo "slurm-up: apt-get failed (attempt $attempt), retrying in 5 s" >&2
        sleep 5
    done
    [ -n "${created_policy:-}" ] && rm -f /usr/sbin/policy-rc.d
    [ -n "$ok" ] || { echo "slurm-up: could not install slurm + munge" >&2; exit 1; }
fi

# A leftover daemon on 6817/6818 would answer our clients.
if ss -ltn 2>/dev/null | grep -qE '127\.0\.0\.1:681[78]|\*:681[78]|0\.0\.0\.0:681[78]'; then
    echo "slurm-up: ports 6817/6818 are already in use (another slurmctld/slurmd?)" >&2
    ss -ltnp | grep -E ':681[78]' >&2 || true
    exit 1
fi

# munge: /run/munge does not exist without systemd; the key must belong to munge.
[ -s /etc/munge/munge.key ] || mungekey --create
chown munge:munge /etc/munge/munge.key
chmod 0400 /etc/munge/munge.key
install -d -o munge -g munge -m 0755 /run/munge
if ! munge -n >/dev/null 2>&1; then
    runuser -u munge -- /usr/sbin/munged
    touch "/run/munge/.started-by-granchain"
fi
munge -n | unmunge >/dev/null

# A fresh state dir each time (old job ids and jobs otherwise survive, pitfall 9).
rm -rf "$SCRATCH"
mkdir -p "$SCRATCH"/{state,spool,log}
MEM=$(slurmd -C | grep -oE 'RealMemory=[0-9]+' | cut -d= -f2)
CPUS=$(nproc)
cat > "$SCRATCH/slurm.conf" <<CONF
ClusterName=ci
SlurmctldHost=localhost
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
CommunicationParameters=NoCtldInAddrAny,NoInAddrAny
StateSaveLocation=$SCRATCH/state
SlurmdSpoolDir=$SCRATCH/spool
SlurmctldPidFile=$SCRATCH/slurmctld.pid
SlurmdPidFile=$SCRATCH/slurmd.pid
SlurmctldLogFile=$SCRATCH/log/slurmctld.log
SlurmdLogFile=$SCRATCH/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SchedulerParameters=batch_sched_delay=0
MpiDefault=none
MailProg=/bin/true
ReturnToService=2
NodeName=localhost NodeAddr=127.0.0.1 CPUs=$CPUS RealMemory=$MEM State=UNKNOWN
PartitionName=debug Nodes=localhost Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF=$SCRATCH/slurm.conf

slurmctld
slurmd -N localhost
# Both exit 0 even when the forked daemon dies: wait for the node to be idle, with a bound.
for _ in $(seq 150); do
    [ "$(sinfo -h -N -o %t 2>/dev/null)" = idle ] && break
    sleep 0.2
done
if [ "$(sinfo -h -N -o %t 2>/dev/null)" != idle ]; then
    echo "slurm-up: the node did not become idle within 30 s; logs:" >&2
    tail -n 30 "$SCRATCH"/log/*.log >&2 || true
    exit 1
fi
timeout 60 srun -t 1 true
echo "slurm-up: cluster up ($CPUS CPUs); export SLURM_CONF=$SLURM_CONF"
