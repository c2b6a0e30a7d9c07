#!/usr/bin/env bash
# A single-node SLURM cluster on localhost for the cluster test (tests/test_cluster.py)
# and CI (.ci/run). Needs root and Debian's packages.
#
#   tests/cluster/slurm-local.sh start    install munge + slurm-wlm (apt-get), write
#                                         /etc/slurm/slurm.conf for this machine, start
#                                         munged, slurmctld, slurmd, wait for an idle node
#   tests/cluster/slurm-local.sh stop     stop the three daemons this script started
#   tests/cluster/slurm-local.sh status   exit 0 when the node answers `sinfo` as idle
#
# No accounting (AccountingStorageType=accounting_storage/none): `sacct` cannot see
# finished jobs, so the workflow's profile asks `squeue` (profiles/slurm). MinJobAge
# keeps a finished job visible to `squeue` for 10 minutes.
# The config is written only where none exists or where this script wrote it (marker
# line below); a site's own /etc/slurm/slurm.conf is never overwritten.
# Exit codes: 0 done, 2 not root / apt-get failed (the test skips on these), 1 a daemon
# did not come up (the log files named in the message say why).
set -euo pipefail

STATE=${STT_SLURM_STATE:-/var/lib/stt-slurm}
CONF=/etc/slurm/slurm.conf
MARKER="# written by stt tests/cluster/slurm-local.sh"
PACKAGES=(munge slurmctld slurmd slurm-client)

die() { echo "slurm-local: $2" >&2; exit "$1"; }

need_root() {
    [[ $(id -u) -eq 0 ]] || die 2 "needs root (apt-get and the SLURM daemons); running as $(id -un)"
}

install_packages() {
    if command -v slurmctld >/dev/null && command -v slurmd >/dev/null && command -v munged >/dev/null \
        && command -v sinfo >/dev/null; then
        return
    fi
    command -v apt-get >/dev/null || die 2 "apt-get not found: install ${PACKAGES[*]} by hand"
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -qq >/dev/null 2>&1 || die 2 "apt-get update failed (no package mirror reachable?)"
    apt-get install -y -qq --no-install-recommends "${PACKAGES[@]}" >"$STATE/apt.log" 2>&1 \
        || die 2 "apt-get install ${PACKAGES[*]} failed; see $STATE/apt.log"
}

write_conf() {
    if [[ -e $CONF ]] && ! grep -qF "$MARKER" "$CONF"; then
        die 2 "$CONF exists and was not written by this script; refusing to replace it"
    fi
    # `slurmd -C` prints this machine's NodeName=... CPUs=... RealMemory=... line.
    local node
    node=$(slurmd -C | grep '^NodeName=') || die 1 "slurmd -C printed no NodeName line"
    local name=${node%% *}
    name=${name#NodeName=}
    mkdir -p /etc/slurm "$STATE/ctld" "$STATE/d" "$STATE/log"
    cat >"$CONF.tmp" <<CONF
$MARKER
ClusterName=stt-local
SlurmctldHost=$name(127.0.0.1)
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
StateSaveLocation=$STATE/ctld
SlurmdSpoolDir=$STATE/d
SlurmctldPidFile=$STATE/slurmctld.pid
SlurmdPidFile=$STATE/slurmd.pid
SlurmctldLogFile=$STATE/log/slurmctld.log
SlurmdLogFile=$STATE/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU_Memory
SchedulerType=sched/backfill
MpiDefault=none
ReturnToService=2
MinJobAge=600
$node NodeAddr=127.0.0.1 State=UNKNOWN
PartitionName=local Nodes=ALL Default=YES MaxTime=INFINITE State=UP
CONF
    mv "$CONF.tmp" "$CONF"
}

start_munge() {
    if munge -n </dev/null 2>/dev/null | unmunge >/dev/null 2>&1; then
        return
    fi
    if [[ ! -s /etc/munge/munge.key ]]; then
        mungekey --create --keyfile=/etc/munge/munge.key 2>/dev/null \
            || dd if=/dev/urandom of=/etc/munge/munge.key bs=1024 count=1 status=none
        chown munge:munge /etc/munge/munge.key
        chmod 400 /etc/munge/munge.key
    fi
    mkdir -p /run/munge && chown munge:munge /run/munge
    runuser -u munge -- /usr/sbin/munged --pid-file=/run/munge/munged.pid \
        || die 1 "munged did not start (see /var/log/munge/munged.log)"
    echo /run/munge/munged.pid >"$STATE/munged.pidfile"
}

wait_idle() {
    local i
    for i in $(seq 1 60); do
        if [[ $(sinfo --noheader --format=%t 2>/dev/null | head -1) == idle ]]; then
            return 0
        fi
        sleep 1
    done
    die 1 "no idle node after 60 s; sinfo: $(sinfo 2>&1 | tr '\n' ' '); logs in $STATE/log"
}

start() {
    need_root
    mkdir -p "$STATE"
    if [[ $(sinfo --noheader --format=%t 2>/dev/null | head -1) == idle ]]; then
        echo "slurm-local: a node is already idle (sinfo); nothing started"
        return
    fi
    install_packages
    write_conf
    start_munge
    slurmctld || die 1 "slurmctld did not start; see $STATE/log/slurmctld.log"
    slurmd || die 1 "slurmd did not start; see $STATE/log/slurmd.log"
    wait_idle
    echo "slurm-local: $(sinfo --noheader --format='node %N idle, %c CPUs, %m MB, partition %P')"
}

stop_pidfile() {
    local pidfile=$1 pid i
    [[ -s $pidfile ]] || return 0
    pid=$(cat "$pidfile")
    kill "$pid" 2>/dev/null || return 0
    for i in $(seq 1 20); do
        kill -0 "$pid" 2>/dev/null || return 0
        sleep 0.5
    done
    echo "slurm-local: process $pid ($pidfile) still running after 10 s" >&2
}

stop() {
    need_root
    stop_pidfile "$STATE/slurmd.pid"
    stop_pidfile "$STATE/slurmctld.pid"
    if [[ -s $STATE/munged.pidfile ]]; then
        stop_pidfile "$(cat "$STATE/munged.pidfile")"
        rm -f "$STATE/munged.pidfile"
    fi
    echo "slurm-local: stopped"
}

case ${1:-} in
    start) start ;;
    stop) stop ;;
    status) [[ $(sinfo --noheader --format=%t 2>/dev/null | head -1) == idle ]] ;;
    *) die 2 "usage: $0 start|stop|status" ;;
esac
