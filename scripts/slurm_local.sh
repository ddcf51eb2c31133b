#!/usr/bin/env bash
# A one-node SLURM on this machine, for checking the workflow against a real scheduler.
#
#   scripts/slurm_local.sh start    install Debian's slurm-wlm and munge (root, apt), write a
#                                   slurm.conf for this host, start munged, slurmctld, slurmd
#   scripts/slurm_local.sh stop     stop the daemons (the packages stay installed)
#   scripts/slurm_local.sh status   sinfo
#
# No accounting database (AccountingStorageType=accounting_storage/none): sacct then never
# sees a job finish, so the workflow asks squeue (--slurm-status-command squeue); MinJobAge
# keeps a finished job in squeue's view long enough (300 s) for the executor to read its end.
# Clusters with slurmdbd need none of this: profiles/slurm works there as it is.
set -euo pipefail

CONF_DIR=/etc/slurm
LOG_DIR=/var/log/slurm

need_root() {
    if [ "$(id -u)" != 0 ]; then
        echo "slurm_local.sh: needs root (it installs packages and starts daemons)" >&2
        exit 1
    fi
}

install() {
    if ! command -v slurmctld >/dev/null || ! command -v munged >/dev/null; then
        DEBIAN_FRONTEND=noninteractive apt-get install -y -q slurm-wlm munge >/dev/null
    fi
}

write_conf() {
    local host cpus mem
    host=$(hostname)
    cpus=$(nproc)
    # what slurmd finds, less 1 GiB for the system
    mem=$(slurmd -C | sed -n 's/.*RealMemory=\([0-9]*\).*/\1/p')
    mem=$(( mem > 2048 ? mem - 1024 : mem ))
    mkdir -p "$CONF_DIR" "$LOG_DIR" /var/spool/slurmctld /var/spool/slurmd
    cat > "$CONF_DIR/slurm.conf" <<EOF
# written by rtvcore scripts/slurm_local.sh: one node, no accounting database
ClusterName=rtvlocal
SlurmctldHost=$host
SlurmUser=root
SlurmdUser=root
StateSaveLocation=/var/spool/slurmctld
SlurmdSpoolDir=/var/spool/slurmd
SlurmctldPidFile=/run/slurmctld.pid
SlurmdPidFile=/run/slurmd.pid
SlurmctldLogFile=$LOG_DIR/slurmctld.log
SlurmdLogFile=$LOG_DIR/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
MpiDefault=none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core_Memory
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
JobCompType=jobcomp/none
MinJobAge=300
ReturnToService=2
SlurmdTimeout=120
NodeName=$host CPUs=$cpus RealMemory=$mem State=UNKNOWN
PartitionName=debug Nodes=ALL Default=YES MaxTime=INFINITE State=UP
EOF
}

start() {
    need_root
    install
    write_conf
    mkdir -p /run/munge /var/log/munge /var/lib/munge /etc/munge
    chown munge:munge /run/munge /var/log/munge /var/lib/munge /etc/munge
    if [ ! -s /etc/munge/munge.key ]; then
        dd if=/dev/urandom bs=1 count=1024 of=/etc/munge/munge.key 2>/dev/null
        chown munge:munge /etc/munge/munge.key
        chmod 400 /etc/munge/munge.key
    fi
    pgrep -x munged >/dev/null || runuser -u munge -- munged
    pgrep -x slurmctld >/dev/null || slurmctld
    pgrep -x slurmd >/dev/null || slurmd
    # wait for the node to be idle
    for _ in $(seq 60); do
        if sinfo -h -o %T 2>/dev/null | grep -q idle; then
            sinfo
            return 0
        fi
        scontrol update nodename="$(hostname)" state=resume >/dev/null 2>&1 || true
        sleep 1
    done
    echo "slurm_local.sh: the node did not come up; see $LOG_DIR" >&2
    sinfo >&2 || true
    exit 1
}

stop() {
    need_root
    pkill -x slurmd || true
    pkill -x slurmctld || true
    pkill -x munged || true
    for _ in $(seq 20); do
        if ! pgrep -x slurmd >/dev/null && ! pgrep -x slurmctld >/dev/null \
                && ! pgrep -x munged >/dev/null; then
            return 0
        fi
        sleep 0.5
    done
}

case "${1:-}" in
    start) start ;;
    stop) stop ;;
    status) sinfo ;;
    *) echo "usage: $0 start|stop|status" >&2; exit 2 ;;
esac
