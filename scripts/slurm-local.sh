#!/usr/bin/env bash
# A throw-away single-node Slurm cluster on this machine, for tests and for trying the job-array
# recipe (scripts/slurm-job-array.sh) without a real cluster.
#
#   scripts/slurm-local.sh run DIR -- COMMAND [ARG...]
#       brings the cluster up in DIR, runs COMMAND with SLURM_CONF pointing at it (so sbatch,
#       squeue, scontrol... talk to this cluster and no other), and always brings it down again,
#       also when COMMAND fails, when bringing it up fails and on Ctrl-C / SIGTERM / SIGHUP.
#       Exits with COMMAND's status (130 on Ctrl-C).
#   scripts/slurm-local.sh up DIR      brings it up and leaves it running; then
#       source DIR/env                 (or: export SLURM_CONF=DIR/etc/slurm.conf)
#   scripts/slurm-local.sh down DIR    cancels its jobs and stops the daemons that `up` started.
#
# DIR is created if missing (an absolute or relative path; keep it short: the munge socket lives
# in it and a Unix socket path is limited to 107 bytes). Everything lives under DIR: etc/
# (slurm.conf, cgroup.conf, plugstack.conf), munge/ (key, seed, socket), state/ (slurmctld's
# StateSaveLocation), spool/ (slurmd's spool), log/ (munged.log, slurmctld.log, slurmd.log),
# run/ (pid files) and env. Nothing under /etc, /run or /var is read or written, so it does
# not collide with a system install of Slurm or munge (ports: the first free pair from 16817 up,
# or SLURM_LOCAL_PORT and SLURM_LOCAL_PORT+1).
#
# Runs as root (munged and the Slurm daemons all run as root here). Installs Debian's
# slurm-wlm and munge packages with apt-get when slurmctld, slurmd or munged is missing
# (without recommends; about 10 packages). Starts munged, slurmctld and slurmd as background
# daemons in the foreground mode of each (-F / -D) under setsid, records the pid of each in
# DIR/run/started.pids, waits until `sinfo` shows the node idle (SLURM_LOCAL_TIMEOUT seconds,
# default 60; on time-out or when a daemon dies it prints the daemons' logs and fails), and
# stops exactly those pids again: first it cancels the cluster's jobs and waits for them to
# end, then SIGTERM (SIGKILL after 15 s) to slurmd, slurmctld, munged in that order, and
# finally ends any job step left over from this cluster: a slurmstepd whose environment holds
# SLURM_CONF=DIR/etc/slurm.conf (inherited from our slurmd), and the processes below it.
# A failed `up` or `run` stops only what that invocation started.
#
# Configuration choices (Slurm 22.05 on Debian 12): ProctrackType=proctrack/linuxproc and
# TaskPlugin=task/none, so no job needs cgroups; cgroup.conf names CgroupPlugin=cgroup/v1
# with CgroupAutomount=no and no Constrain* option: slurmd loads a cgroup plugin at start
# whatever the other plugins are, and the default "autodetect" fails when /sys/fs/cgroup is
# not a cgroup mount, whereas cgroup/v1 only touches cgroups when a plugin asks it to, which
# none does here. (Slurm >= 23.02 has CgroupPlugin=disabled, used when slurmd -V reports it.)
# No accounting (accounting_storage/none, jobacct_gather/none, jobcomp/none); the node's CPU
# layout and memory come from `slurmd -C`; the node and the controller are on 127.0.0.1;
# SchedulerParameters=batch_sched_delay=0 so that jobs start within a second; MinJobAge=600
# keeps finished jobs' records (states, exit codes) for 10 minutes.
set -euo pipefail

usage() {
    sed -n '2,/^set -euo/p' "$0" | sed '$d; s/^# \{0,1\}//' >&2
    exit 2
}

as_root_check() {
    if [ "$(id -u)" -ne 0 ]; then
        echo "slurm-local.sh: must run as root (munged and the Slurm daemons run as root here)" >&2
        exit 1
    fi
}

install_packages() {
    if command -v slurmctld >/dev/null && command -v slurmd >/dev/null \
        && command -v munged >/dev/null && command -v sbatch >/dev/null; then
        return
    fi
    echo "slurm-local.sh: installing slurm-wlm and munge (apt-get)" >&2
    local start=$SECONDS
    apt-get update -qq
    # Where systemd runs, the packages also start the system's own munged/slurmd services;
    # this cluster uses other paths and ports and leaves them alone.
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends \
        slurm-wlm munge >/dev/null
    echo "slurm-local.sh: apt-get took $((SECONDS - start)) s" >&2
}

port_in_use() { (: <"/dev/tcp/127.0.0.1/$1") 2>/dev/null; }

pick_ports() {
    local p=${SLURM_LOCAL_PORT:-16817}
    if [ -n "${SLURM_LOCAL_PORT:-}" ]; then
        echo "$p"
        return
    fi
    while port_in_use "$p" || port_in_use $((p + 1)); do
        p=$((p + 2))
        if [ "$p" -gt 17817 ]; then
            echo "slurm-local.sh: no free port pair between 16817 and 17817" >&2
            return 1
        fi
    done
    echo "$p"
}

# The pid recorded for NAME, if that process is still the daemon we started.
live_pid() {
    local dir=$1 name=$2 pid
    pid=$(awk -v n="$name" '$1 == n { print $2 }' "$dir/run/started.pids" 2>/dev/null || true)
    [ -n "$pid" ] || return 1
    [ "$(cat "/proc/$pid/comm" 2>/dev/null || true)" = "$name" ] || return 1
    echo "$pid"
}

# Whether the process recorded for NAME is still running (it may not have exec'd yet).
started_alive() {
    local dir=$1 name=$2 pid
    pid=$(awk -v n="$name" '$1 == n { print $2 }' "$dir/run/started.pids" 2>/dev/null || true)
    [ -n "$pid" ] && [ -d "/proc/$pid" ] \
        && [ "$(awk '{ print $3 }' "/proc/$pid/stat" 2>/dev/null)" != Z ]
}

print_logs() {
    local dir=$1 name f
    for name in munged slurmctld slurmd; do
        # A daemon's own log file, or what it printed before it could open that.
        f=$dir/log/$name.log
        [ -s "$f" ] || f=$dir/log/$name.out
        [ -s "$f" ] || continue
        echo "----- $f (last 40 lines) -----" >&2
        tail -n 40 "$f" >&2
    done
}

write_config() {
    local dir=$1 port=$2 node=$3 hw=$4 version=$5 cgroup_plugin
    # CgroupPlugin=disabled exists from Slurm 23.02 on; 22.05 knows cgroup/v1, cgroup/v2 and
    # autodetect only.
    if [ "$(printf '%s\n' "$version" 23.02 | sort -V | head -n 1)" = 23.02 ]; then
        cgroup_plugin=disabled
    else
        cgroup_plugin=cgroup/v1
    fi
    cat >"$dir/etc/slurm.conf" <<EOF
# Written by scripts/slurm-local.sh: a single-node test cluster, everything under $dir.
ClusterName=kneesim-local
SlurmctldHost=$node(127.0.0.1)
SlurmctldPort=$port
SlurmdPort=$((port + 1))
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$dir/munge/munge.socket
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/run/slurmctld.pid
SlurmdPidFile=$dir/run/slurmd.pid
SlurmctldLogFile=$dir/log/slurmctld.log
SlurmdLogFile=$dir/log/slurmd.log
SlurmctldDebug=info
SlurmdDebug=info
PlugStackConfig=$dir/etc/plugstack.conf
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobContainerType=job_container/none
SwitchType=switch/none
MpiDefault=none
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
JobCompType=jobcomp/none
SchedulerType=sched/backfill
# Start a batch job as soon as it can run (default: up to 3 s later): a 4-task array and its
# dependent job then finish in about 6 s instead of 14 s, before sbatch --wait's 10 s poll.
SchedulerParameters=batch_sched_delay=0
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ReturnToService=2
MailProg=/bin/true
KillWait=5
MinJobAge=600
InactiveLimit=0
SlurmdTimeout=60
$hw NodeAddr=127.0.0.1 State=UNKNOWN
PartitionName=local Nodes=$node Default=YES MaxTime=INFINITE State=UP
EOF
    cat >"$dir/etc/cgroup.conf" <<EOF
# Written by scripts/slurm-local.sh. Nothing here uses cgroups (proctrack/linuxproc,
# task/none): the plugin is named only so that slurmd does not try to detect a cgroup mount.
CgroupPlugin=$cgroup_plugin
CgroupAutomount=no
ConstrainCores=no
ConstrainRAMSpace=no
ConstrainSwapSpace=no
ConstrainDevices=no
EOF
    : >"$dir/etc/plugstack.conf"
    printf 'export SLURM_CONF=%q\n' "$dir/etc/slurm.conf" >"$dir/env"
}

start_daemon() {
    local dir=$1 name=$2
    shift 2
    # setsid: Ctrl-C in the terminal must not reach the daemons before `down` has cancelled the
    # jobs (that needs slurmctld). Job control is off in a script, so setsid does not fork and
    # $! is the daemon's own pid.
    SLURM_CONF="$dir/etc/slurm.conf" setsid "$@" </dev/null >>"$dir/log/$name.out" 2>&1 &
    echo "$name $!" >>"$dir/run/started.pids"
}

cmd_up() {
    local dir=$1
    as_root_check
    install_packages
    if live_pid "$dir" munged >/dev/null || live_pid "$dir" slurmctld >/dev/null \
        || live_pid "$dir" slurmd >/dev/null; then
        echo "slurm-local.sh: a cluster is already running in $dir (slurm-local.sh down $dir)" >&2
        return 1
    fi
    if [ ${#dir} -gt 90 ]; then
        echo "slurm-local.sh: $dir is too long for the munge socket path; use a shorter DIR" >&2
        return 1
    fi
    # munged refuses a socket in a directory that not everybody may search, up to /.
    local d=$dir
    while [ "$d" != / ]; do
        if [ "$(( 0$(stat -c %a "$d") & 01 ))" -eq 0 ]; then
            echo "slurm-local.sh: munged needs execute permission for all on every directory above its socket, and $d has mode $(stat -c %a "$d"): chmod o+x $d or choose another DIR" >&2
            return 1
        fi
        d=$(dirname "$d")
    done
    # From here on, a failure stops what this invocation started (and nothing else).
    UP_STARTED=1
    rm -rf "${dir:?}/etc" "$dir/munge" "$dir/state" "$dir/spool" "$dir/log" "$dir/run" "$dir/env"
    mkdir -p "$dir/etc" "$dir/munge" "$dir/state" "$dir/spool" "$dir/log" "$dir/run"
    # munged wants its socket's directory searchable by all, and its key readable by root only.
    chmod 0755 "$dir" "$dir/munge"
    : >"$dir/run/started.pids"

    local version hw node port
    version=$(slurmd -V | awk '{ print $2 }')
    hw=$(slurmd -C | head -n 1)
    node=$(sed -n 's/^NodeName=\([^ ]*\).*/\1/p' <<<"$hw")
    port=$(pick_ports)
    write_config "$dir" "$port" "$node" "$hw" "$version"

    mungekey --create --keyfile="$dir/munge/munge.key" 2>/dev/null \
        || dd if=/dev/urandom of="$dir/munge/munge.key" bs=1024 count=1 status=none
    chmod 0600 "$dir/munge/munge.key"

    echo "slurm-local.sh: Slurm $version, node $node ($hw), ports $port/$((port + 1)), in $dir" >&2
    start_daemon "$dir" munged munged -F --socket="$dir/munge/munge.socket" \
        --key-file="$dir/munge/munge.key" --pid-file="$dir/run/munged.pid" \
        --log-file="$dir/log/munged.log" --seed-file="$dir/munge/munged.seed"
    local i
    for i in $(seq 1 100); do
        [ -S "$dir/munge/munge.socket" ] && break
        started_alive "$dir" munged || break
        sleep 0.1
    done
    if ! munge -n --socket="$dir/munge/munge.socket" | unmunge --socket="$dir/munge/munge.socket" >/dev/null 2>&1; then
        echo "slurm-local.sh: munged does not answer on $dir/munge/munge.socket" >&2
        print_logs "$dir"
        return 1
    fi
    start_daemon "$dir" slurmctld slurmctld -D -c -f "$dir/etc/slurm.conf"
    start_daemon "$dir" slurmd slurmd -D -f "$dir/etc/slurm.conf" -N "$node"

    local timeout=${SLURM_LOCAL_TIMEOUT:-60} start=$SECONDS state="" name
    export SLURM_CONF="$dir/etc/slurm.conf"
    while true; do
        state=$(sinfo -h -N -n "$node" -o %T 2>/dev/null || true)
        [ "$state" = idle ] && break
        for name in munged slurmctld slurmd; do
            if ! started_alive "$dir" "$name"; then
                echo "slurm-local.sh: $name exited while starting; its logs:" >&2
                print_logs "$dir"
                return 1
            fi
        done
        if [ $((SECONDS - start)) -ge "$timeout" ]; then
            echo "slurm-local.sh: node $node not idle after ${timeout} s (sinfo says '${state:-nothing}'); the daemons' logs:" >&2
            print_logs "$dir"
            return 1
        fi
        sleep 0.5
    done
    echo "slurm-local.sh: up in $((SECONDS - start)) s: $(sinfo -h -o '%P %a %D %T %C')" \
        "(pids: $(tr '\n' ' ' <"$dir/run/started.pids"))" >&2
}

# Stops one recorded daemon: SIGTERM, then SIGKILL after 15 s; then waits (up to 10 s) until
# its parent has reaped it, so that pgrep no longer lists it. (With `up`/`down` the parent is
# init, which may take a moment; with `run` it is this script's shell.)
stop_daemon() {
    local dir=$1 name=$2 pid i
    pid=$(live_pid "$dir" "$name") || return 0
    kill -TERM "$pid" 2>/dev/null || true
    for i in $(seq 1 150); do
        started_alive "$dir" "$name" || break
        sleep 0.1
    done
    if started_alive "$dir" "$name"; then
        echo "slurm-local.sh: $name ($pid) ignored SIGTERM for 15 s; sending SIGKILL" >&2
        kill -KILL "$pid" 2>/dev/null || true
    fi
    for i in $(seq 1 100); do
        [ -d "/proc/$pid" ] || return 0
        sleep 0.1
    done
}

# Every process below PID (children first).
descendants() {
    local child
    for child in $(ps -o pid= --ppid "$1" 2>/dev/null || true); do
        descendants "$child"
        echo "$child"
    done
}

cmd_down() {
    local dir=$1
    [ -f "$dir/run/started.pids" ] || return 0
    local conf="$dir/etc/slurm.conf" i jobs pid
    if live_pid "$dir" slurmctld >/dev/null; then
        jobs=$(SLURM_CONF=$conf squeue -h -o %A 2>/dev/null | sort -u | tr '\n' ' ' || true)
        if [ -n "${jobs// /}" ]; then
            echo "slurm-local.sh: cancelling jobs $jobs" >&2
            # shellcheck disable=SC2086 # one word per job id
            SLURM_CONF=$conf scancel $jobs 2>/dev/null || true
            for i in $(seq 1 60); do
                [ -z "$(SLURM_CONF=$conf squeue -h -o %A 2>/dev/null || true)" ] && break
                sleep 0.5
            done
        fi
    fi
    stop_daemon "$dir" slurmd
    stop_daemon "$dir" slurmctld
    stop_daemon "$dir" munged
    # Job steps (slurmstepd and what it runs) outlive slurmd by design; after the scancel above
    # there are none, unless a step hung. Ours are the slurmstepd processes that carry
    # SLURM_CONF=$conf in their environment (slurmd was started with it): end them and every
    # process below them.
    for pid in $(pgrep -x slurmstepd || true); do
        grep -qsxF -z "SLURM_CONF=$conf" "/proc/$pid/environ" || continue
        for i in $(descendants "$pid") "$pid"; do
            echo "slurm-local.sh: ending left-over job process $i ($(tr '\0' ' ' <"/proc/$i/cmdline" 2>/dev/null || true))" >&2
            kill -KILL "$i" 2>/dev/null || true
        done
    done
    rm -f "$dir/run/started.pids"
    echo "slurm-local.sh: down ($dir)" >&2
}

# The cluster's directory, global so that the traps still see it after main has returned.
CLUSTER_DIR=""
UP_STARTED=0
DOWN_DONE=0

# Stops the cluster if this invocation brought it up (not one that was running before).
cleanup() {
    [ "$UP_STARTED" = 1 ] || return 0
    [ "$DOWN_DONE" = 1 ] && return
    DOWN_DONE=1
    cmd_down "$CLUSTER_DIR" || true
}

cmd_run() {
    [ "${1:-}" = -- ] && shift
    [ $# -gt 0 ] || usage
    trap cleanup EXIT
    trap 'cleanup; exit 130' INT
    trap 'cleanup; exit 143' TERM
    trap 'cleanup; exit 129' HUP
    cmd_up "$CLUSTER_DIR"
    local rc=0
    SLURM_CONF="$CLUSTER_DIR/etc/slurm.conf" "$@" || rc=$?
    cleanup
    return "$rc"
}

main() {
    [ $# -ge 2 ] || usage
    local cmd=$1
    if [ "$cmd" = down ] && [ ! -d "$2" ]; then
        return 0
    fi
    mkdir -p "$2"
    CLUSTER_DIR=$(cd "$2" && pwd -P)
    shift 2
    case $cmd in
        up)
            # Stops what it started if bringing the cluster up fails half-way.
            trap 'rc=$?; [ "$rc" -eq 0 ] || cleanup' EXIT
            trap 'exit 130' INT
            trap 'exit 143' TERM
            trap 'exit 129' HUP
            cmd_up "$CLUSTER_DIR"
            ;;
        down) cmd_down "$CLUSTER_DIR" ;;
        run) cmd_run "$@" ;;
        *) usage ;;
    esac
}

main "$@"
