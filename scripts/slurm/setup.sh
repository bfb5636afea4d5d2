#!/usr/bin/env bash
# Install and start a single-node Slurm cluster on this machine (localhost), for the
# Slurm executor's integration test (tests/slurm_executor.rs) and for trying
# `repro all --executor slurm` without a cluster. Debian's packages: slurm-wlm, munge.
#
# Idempotent: re-running reinstalls nothing, rewrites the same slurm.conf, restarts the
# daemons it started before (by their pid files) and waits until the node is idle.
# Must run as root. Exits non-zero with a one-line reason when the node does not come up.
#
# Environment: SLURM_SETUP_TIMEOUT (s, default 90) bounds the wait for an idle node.
set -euo pipefail

die() { echo "slurm/setup.sh: $*" >&2; exit 1; }
log() { echo "slurm/setup.sh: $*" >&2; }

[ "$(id -u)" = 0 ] || die "must run as root (installs packages, starts daemons)"
TIMEOUT="${SLURM_SETUP_TIMEOUT:-90}"

# 1. Packages.
need=()
for p in slurm-wlm munge; do
    dpkg -s "$p" >/dev/null 2>&1 || need+=("$p")
done
if [ ${#need[@]} -gt 0 ]; then
    log "installing ${need[*]}"
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -qq >/dev/null || die "apt-get update failed"
    apt-get install -y -qq --no-install-recommends "${need[@]}" >/dev/null \
        || die "apt-get install ${need[*]} failed"
fi
for b in munged slurmctld slurmd sinfo sbatch squeue; do
    command -v "$b" >/dev/null || die "$b not found after installing slurm-wlm and munge"
done

# 2. Stop what an earlier run of this script started (by pid file only).
stop_pidfile() {
    local f="$1"
    if [ -s "$f" ]; then
        local pid
        pid="$(cat "$f")"
        if kill -0 "$pid" 2>/dev/null; then
            kill "$pid" 2>/dev/null || true
            for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
        fi
        rm -f "$f"
    fi
}
stop_pidfile /run/slurmd.pid
stop_pidfile /run/slurmctld.pid

# 3. munge: a key, its directories, the daemon.
mkdir -p /etc/munge /run/munge /var/lib/munge /var/log/munge
if [ ! -s /etc/munge/munge.key ]; then
    if command -v mungekey >/dev/null; then
        mungekey --create --keyfile=/etc/munge/munge.key >/dev/null
    else
        dd if=/dev/urandom bs=1 count=1024 of=/etc/munge/munge.key 2>/dev/null
    fi
fi
chown -R munge:munge /etc/munge /run/munge /var/lib/munge /var/log/munge
chmod 0700 /etc/munge /var/lib/munge /var/log/munge
chmod 0755 /run/munge
chmod 0400 /etc/munge/munge.key
if ! munge -n 2>/dev/null | unmunge >/dev/null 2>&1; then
    stop_pidfile /run/munge/munged.pid
    runuser -u munge -- /usr/sbin/munged || die "munged did not start (see /var/log/munge/munged.log)"
    for _ in $(seq 50); do munge -n 2>/dev/null | unmunge >/dev/null 2>&1 && break; sleep 0.1; done
    munge -n | unmunge >/dev/null 2>&1 || die "munge does not work (see /var/log/munge/munged.log)"
fi

# 4. slurm.conf for this one node.
host="$(hostname -s)"
mem_kb="$(awk '/^MemTotal:/ {print $2}' /proc/meminfo)"
real_mb=$(( mem_kb / 1024 * 9 / 10 ))   # 90 %: slurmd drains a node claiming more than it has
cpus=2
[ "$(nproc --all)" -ge 2 ] || cpus="$(nproc --all)"
mkdir -p /etc/slurm /var/spool/slurmctld /var/spool/slurmd /var/log/slurm
cat > /etc/slurm/slurm.conf <<CONF
# Written by repro's scripts/slurm/setup.sh: a single-node cluster on localhost.
ClusterName=repro
SlurmctldHost=${host}(127.0.0.1)
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
MpiDefault=none
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
ReturnToService=2
StateSaveLocation=/var/spool/slurmctld
SlurmdSpoolDir=/var/spool/slurmd
SlurmctldPidFile=/run/slurmctld.pid
SlurmdPidFile=/run/slurmd.pid
SlurmctldLogFile=/var/log/slurm/slurmctld.log
SlurmdLogFile=/var/log/slurm/slurmd.log
SlurmctldTimeout=30
SlurmdTimeout=60
InactiveLimit=0
MinJobAge=300
KillWait=5
Waittime=0
NodeName=${host} NodeAddr=127.0.0.1 CPUs=${cpus} RealMemory=${real_mb} State=UNKNOWN
PartitionName=debug Nodes=ALL Default=YES MaxTime=INFINITE State=UP
CONF
# Debian's slurmd also looks for cgroup.conf only when a cgroup plugin is configured (none is).

# 5. Daemons.
slurmctld -c >>/var/log/slurm/slurmctld.start.log 2>&1 || die "slurmctld did not start (see /var/log/slurm/slurmctld.log)"
slurmd >>/var/log/slurm/slurmd.start.log 2>&1 || die "slurmd did not start (see /var/log/slurm/slurmd.log)"

# 6. Wait for the node to be idle.
t0=$(date +%s)
while :; do
    state="$(sinfo -h -n "$host" -o '%T' 2>/dev/null | head -n1 || true)"
    case "$state" in
        idle|idle\*|mixed|allocated) break ;;
        down*|drain*|unknown*|"" ) ;;
    esac
    if [ $(( $(date +%s) - t0 )) -ge "$TIMEOUT" ]; then
        die "node ${host} not idle after ${TIMEOUT} s (state: '${state:-none}'); see /var/log/slurm/slurmctld.log and slurmd.log"
    fi
    if [ "${state%\*}" = down ] || [ "${state%\*}" = unknown ]; then
        scontrol update nodename="$host" state=resume >/dev/null 2>&1 || true
    fi
    sleep 1
done
log "node ${host} is ${state}: ${cpus} CPUs, ${real_mb} MB (sinfo below)"
sinfo >&2
