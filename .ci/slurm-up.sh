#!/usr/bin/env bash
# Start a single-node SLURM cluster bound to 127.0.0.1 for the integration tests
# tests/workflow_slurm.rs and tests/workflow_locate_slurm.rs.
# Debian's slurm-wlm 22.05 + munge, no systemd, no cgroups (proctrack/linuxproc, task/none),
# batch_sched_delay=0, and accounting through slurmdbd into a MariaDB of its own (so that
# `sacct` knows ended jobs): mariadbd on a unix socket in the scratch dir, no TCP port.
# Needs root. Everything lives in $GRANCHAIN_SLURM_DIR (default /tmp/granchain-slurm); the
# clients find the cluster through SLURM_CONF=$GRANCHAIN_SLURM_DIR/slurm.conf.
# Stop it with .ci/slurm-down.sh (which only ends the daemons whose pid files are here).
set -euo pipefail
SCRATCH=${GRANCHAIN_SLURM_DIR:-/tmp/granchain-slurm}

if [ "$(id -u)" != 0 ]; then
    echo "slurm-up: needs root (installs packages, starts munged/slurmctld/slurmd)" >&2
    exit 1
fi

# Seconds since the epoch, to the millisecond, and since then: the accounting part reports what
# it costs.
now() { date +%s.%3N; }
since() { awk -v a="$1" -v b="$(now)" 'BEGIN { printf "%.1f", b - a }'; }
t_install=$(now)
if ! command -v slurmctld >/dev/null || ! command -v slurmd >/dev/null \
    || ! command -v sbatch >/dev/null || ! command -v munged >/dev/null \
    || ! command -v slurmdbd >/dev/null || ! command -v mariadbd >/dev/null \
    || ! command -v mariadb-install-db >/dev/null || ! command -v mariadb >/dev/null; then
    # Keep postinst scripts from starting daemons on images without a policy-rc.d.
    if [ ! -e /usr/sbin/policy-rc.d ]; then
        printf '#!/bin/sh\nexit 101\n' > /usr/sbin/policy-rc.d
        chmod 0755 /usr/sbin/policy-rc.d
        created_policy=1
    fi
    ok=
    for attempt in 1 2 3; do
        if apt-get update -q && DEBIAN_FRONTEND=noninteractive apt-get install -y -q \
            --no-install-recommends slurmctld slurmd slurm-client munge \
            slurmdbd mariadb-server-core mariadb-client-core; then
            ok=1
            break
        fi
        echo "slurm-up: apt-get failed (attempt $attempt), retrying in 5 s" >&2
        sleep 5
    done
    [ -n "${created_policy:-}" ] && rm -f /usr/sbin/policy-rc.d
    [ -n "$ok" ] || { echo "slurm-up: could not install slurm + munge + slurmdbd + mariadb" >&2; exit 1; }
fi
t_install=$(since "$t_install")

# A leftover daemon on 6817/6818/6819 would answer our clients.
if ss -ltn 2>/dev/null | grep -qE '(127\.0\.0\.1|\*|0\.0\.0\.0|\[::\]):681[789]\b'; then
    echo "slurm-up: ports 6817/6818/6819 are already in use (another slurmctld/slurmd/slurmdbd?)" >&2
    ss -ltnp | grep -E ':681[789]\b' >&2 || true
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

# A MariaDB left running on this dir (slurm-down.sh not run) would lose its files under it.
for f in "$SCRATCH/mariadbd.pid" "$SCRATCH/slurmdbd.pid"; do
    if [ -s "$f" ] && kill -0 "$(cat "$f")" 2>/dev/null; then
        echo "slurm-up: $f: pid $(cat "$f") still runs; stop it with .ci/slurm-down.sh first" >&2
        exit 1
    fi
done

# A fresh state dir each time (old job ids and jobs otherwise survive, pitfall 9), and a
# fresh accounting database with it (it would otherwise keep the old cluster's job ids).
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
AccountingStorageType=accounting_storage/slurmdbd
AccountingStorageHost=localhost
AccountingStoragePort=6819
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

# Accounting: a MariaDB of our own (datadir and socket in $SCRATCH, no TCP port, no systemd),
# slurmdbd on 127.0.0.1:6819 writing into it, and the cluster registered before slurmctld
# starts (slurmctld would otherwise hold its job records until someone adds it).
t_acct=$(now)
DB=$SCRATCH/mysql
SOCK=$SCRATCH/mysql.sock
mariadb-install-db --no-defaults --datadir="$DB" --user=root --skip-test-db \
    --skip-name-resolve --auth-root-authentication-method=socket \
    >"$SCRATCH/log/mariadb-install-db.log" 2>&1 \
    || { echo "slurm-up: mariadb-install-db failed:" >&2; tail -n 20 "$SCRATCH/log/mariadb-install-db.log" >&2; exit 1; }
t_db=$(since "$t_acct")
# Durability is worth nothing for a throw-away CI database (no flush per commit, no doublewrite).
# The log size and lock timeout are the values slurmdbd checks for at start-up; the buffer
# pool stays small (slurmdbd logs that it would like more, which a CI run does not need).
setsid mariadbd --no-defaults --datadir="$DB" --socket="$SOCK" --pid-file="$SCRATCH/mariadbd.pid" \
    --skip-networking --user=root --log-error="$SCRATCH/log/mariadbd.log" --skip-log-bin \
    --innodb-buffer-pool-size=64M --innodb-log-file-size=64M --innodb-lock-wait-timeout=900 \
    --innodb-flush-log-at-trx-commit=0 --innodb-doublewrite=0 \
    </dev/null >/dev/null 2>&1 &
sql() { mariadb --no-defaults --socket="$SOCK" -u root "$@"; }
for _ in $(seq 150); do
    sql -e 'SELECT 1' >/dev/null 2>&1 && break
    sleep 0.2
done
if ! sql -e 'SELECT 1' >/dev/null 2>&1; then
    echo "slurm-up: mariadbd did not answer on $SOCK within 30 s; log:" >&2
    tail -n 30 "$SCRATCH/log/mariadbd.log" >&2 || true
    exit 1
fi
t_mariadbd=$(since "$t_acct")
PASS=$(head -c 18 /dev/urandom | od -An -tx1 | tr -d ' \n')
sql -e "CREATE DATABASE slurm_acct_db;
        CREATE USER 'slurm'@'localhost' IDENTIFIED BY '$PASS';
        GRANT ALL ON slurm_acct_db.* TO 'slurm'@'localhost';"
# slurmdbd refuses a slurmdbd.conf that others can read or that SlurmUser does not own.
(
    umask 077
    cat > "$SCRATCH/slurmdbd.conf" <<CONF
AuthType=auth/munge
DbdHost=localhost
DbdAddr=127.0.0.1
DbdPort=6819
SlurmUser=root
PidFile=$SCRATCH/slurmdbd.pid
LogFile=$SCRATCH/log/slurmdbd.log
StorageType=accounting_storage/mysql
StorageHost=localhost
StorageUser=slurm
StoragePass=$PASS
StorageLoc=slurm_acct_db
CONF
)
chown root:root "$SCRATCH/slurmdbd.conf"
chmod 0600 "$SCRATCH/slurmdbd.conf"
# slurmdbd reads slurmdbd.conf from the directory of $SLURM_CONF. Host `localhost` makes the
# MySQL client library take a unix socket, and MYSQL_UNIX_PORT says which one (ours, not
# /run/mysqld's).
MYSQL_UNIX_PORT=$SOCK slurmdbd
for _ in $(seq 150); do
    timeout 5 sacctmgr -n -P show cluster >/dev/null 2>&1 && break
    sleep 0.2
done
if ! timeout 5 sacctmgr -n -P show cluster >/dev/null 2>&1; then
    echo "slurm-up: slurmdbd did not answer within 30 s; logs:" >&2
    tail -n 30 "$SCRATCH/log/slurmdbd.log" "$SCRATCH/log/mariadbd.log" >&2 || true
    exit 1
fi
t_slurmdbd=$(since "$t_acct")
timeout 20 sacctmgr -i add cluster ci >/dev/null
t_acct=$(since "$t_acct")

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
# The step just run must reach the database through slurmctld and slurmdbd: then `sacct`
# answers for ended jobs.
t_sacct=$(now)
for _ in $(seq 150); do
    [ -n "$(sacct -n -X -P -o JobID,State -S now-1hour 2>/dev/null | grep COMPLETED)" ] && break
    sleep 0.2
done
if [ -z "$(sacct -n -X -P -o JobID,State -S now-1hour 2>/dev/null | grep COMPLETED)" ]; then
    echo "slurm-up: sacct does not show the test job within 30 s; logs:" >&2
    sacct -n -X -P -o JobID,State -S now-1hour >&2 || true
    tail -n 30 "$SCRATCH/log/slurmdbd.log" "$SCRATCH/log/slurmctld.log" >&2 || true
    exit 1
fi
t_sacct=$(since "$t_sacct")
echo "slurm-up: accounting: packages ${t_install} s (0 when installed before); database and cluster ${t_acct} s (mariadb-install-db done at ${t_db} s, mariadbd answering at ${t_mariadbd} s, slurmdbd answering at ${t_slurmdbd} s); the first job in sacct ${t_sacct} s after it ended"
echo "slurm-up: cluster up ($CPUS CPUs, accounting through slurmdbd); export SLURM_CONF=$SLURM_CONF"
