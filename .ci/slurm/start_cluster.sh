#!/usr/bin/env bash
# Start a one-node SLURM cluster on this machine (localhost), for running the workflow
# through snakemake-executor-plugin-slurm (see .ci/slurm/run_smoke_on_slurm.sh and
# tests/test_slurm.py). Idempotent: a second call with the cluster up and the same
# configuration only checks that the node is idle. Exits 0 once `sinfo` shows it idle.
#
# Needs root (it writes /etc/slurm/slurm.conf and starts daemons) and Debian's packages
# slurm-wlm and munge (installed here with apt-get if slurmctld is missing).
# Stop it again with .ci/slurm/stop_cluster.sh.
#
# Environment:
#   SLURM_PARTITION   partition name (default: debug)
#   SLURM_WAIT_S      seconds to wait for the node to become idle (default: 60)
set -euo pipefail

PARTITION="${SLURM_PARTITION:-debug}"
WAIT_S="${SLURM_WAIT_S:-60}"
CONF=/etc/slurm/slurm.conf          # where Debian's SLURM binaries look without SLURM_CONF
RUN_DIR=/run/slurm                  # pid files
LOG_DIR=/var/log/slurm              # slurmctld.log, slurmd.log, jobcomp.log
STATE_DIR=/var/lib/slurm            # Debian creates slurmctld/ and slurmd/ here, owned by slurm

log() { echo "[start_cluster] $*"; }
die() { echo "[start_cluster] ERROR: $*" >&2; exit 1; }

[[ $(id -u) -eq 0 ]] || die "must run as root (writes $CONF, starts munged/slurmctld/slurmd)"

# --- packages --------------------------------------------------------------------------
if ! command -v slurmctld >/dev/null || ! command -v munged >/dev/null; then
    log "installing slurm-wlm and munge (apt-get)"
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -q
    apt-get install -y -q slurm-wlm munge
fi
id slurm >/dev/null 2>&1 || die "user 'slurm' missing (the slurm-wlm package creates it)"

# --- munge: SLURM's authentication between clients and daemons -------------------------
# One key shared by all nodes; with one node any random 1 KiB key will do. Debian's
# postinst usually creates it already; make it if not.
if [[ ! -s /etc/munge/munge.key ]]; then
    log "creating /etc/munge/munge.key"
    mungekey --create --keyfile=/etc/munge/munge.key
fi
chown munge:munge /etc/munge/munge.key
chmod 0400 /etc/munge/munge.key
# munged refuses to start with a socket directory it does not own, and is meant to run
# as its own user, not root.
install -d -o munge -g munge -m 0755 /run/munge
if munge -n 2>/dev/null | unmunge >/dev/null 2>&1; then
    log "munged already running"
else
    log "starting munged"
    runuser -u munge -- /usr/sbin/munged
    for _ in $(seq 20); do
        munge -n 2>/dev/null | unmunge >/dev/null 2>&1 && break
        sleep 0.5
    done
    munge -n | unmunge >/dev/null || die "munged does not answer (see /var/log/munge/munged.log)"
fi

# --- slurm.conf --------------------------------------------------------------------------
# The node is described as `slurmd -C` sees it: a node configured with more CPUs or
# memory than it has is set DRAIN ("Low RealMemory"/"Low socket*core*thread count").
HOST=$(hostname -s)
NODE_HW=$(slurmd -C | head -1 | sed 's/^NodeName=[^ ]* //')  # CPUs=.. Boards=.. RealMemory=..
install -d -o slurm -g slurm -m 0755 "$RUN_DIR" "$LOG_DIR" \
    "$STATE_DIR/slurmctld" "$STATE_DIR/slurmd"
install -d -m 0755 /etc/slurm

new_conf=$(mktemp)
trap 'rm -f "$new_conf"' EXIT
cat >"$new_conf" <<EOF
# Written by .ci/slurm/start_cluster.sh: a one-node cluster on localhost for tests.
ClusterName=rombench
# The controller is this machine; NodeAddr/SlurmctldHost addresses pin everything to
# the loopback interface, so nothing listens for or talks to other hosts.
SlurmctldHost=${HOST}(127.0.0.1)
# Munge (started above) authenticates every RPC between commands and daemons.
AuthType=auth/munge
CredType=cred/munge
# slurmctld drops to the unprivileged user Debian creates; slurmd must stay root to
# start jobs as their owner.
SlurmUser=slurm
SlurmdUser=root
SlurmctldPort=6817
SlurmdPort=6818
StateSaveLocation=${STATE_DIR}/slurmctld
SlurmdSpoolDir=${STATE_DIR}/slurmd
SlurmctldPidFile=${RUN_DIR}/slurmctld.pid
SlurmdPidFile=${RUN_DIR}/slurmd.pid
SlurmctldLogFile=${LOG_DIR}/slurmctld.log
SlurmdLogFile=${LOG_DIR}/slurmd.log
SlurmctldDebug=info
SlurmdDebug=info
# Process tracking without cgroups: containers and sandboxes (this machine runs in one)
# often do not delegate a writable cgroup hierarchy, and proctrack/cgroup or task/cgroup
# may then keep slurmd from starting. The cost: memory limits are scheduling
# bookkeeping only, not enforced.
ProctrackType=proctrack/linuxproc
# CPU binding with sched_setaffinity (no cgroup needed): a 1-CPU job is pinned to its own
# core, as on a production node; the plugin's "srun --cpu-bind=q" needs a task plugin
# that binds (with task/none srun warns "lacks support for cpu binding").
TaskPlugin=task/affinity
# The plugin runs every job step with srun (the jobstep executor); no MPI here.
MpiDefault=none
# Consumable trackable resources: jobs are packed by cores AND memory, so two 1-CPU
# jobs share the 2-core node and a job's mem_mb (sbatch --mem) counts against the node's
# RealMemory below, as on a production cluster.
SelectType=select/cons_tres
SelectTypeParameters=CR_Core_Memory
SchedulerType=sched/backfill
# A job that asks for no memory gets 1 GB per CPU instead of the whole node (the plugin
# always passes --mem when a rule or the profile gives mem_mb).
DefMemPerCPU=1000
# A node that was down (e.g. this script restarted slurmd) returns to service as soon
# as it registers with a valid configuration, instead of staying DOWN until an admin
# resumes it.
ReturnToService=2
# No slurmdbd: accounting is not needed to run jobs. Without it sacct cannot query
# jobs (it reports that accounting storage is disabled), so the Snakemake plugin must be
# told --slurm-status-command squeue. squeue only sees finished jobs while slurmctld
# keeps them, i.e. for MinJobAge seconds; the plugin polls at most every 180 s and
# itself falls back to sacct when MinJobAge < 3 x its first poll delay (40 s), so
# MinJobAge must be well above both.
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
MinJobAge=900
# A plain-text record of every finished job (id, name, state, exit code, times): the
# evidence that a job went through SLURM after squeue has forgotten it.
JobCompType=jobcomp/filetxt
JobCompLoc=${LOG_DIR}/jobcomp.log
# Short timeouts: a one-node test cluster should notice a dead slurmd quickly.
SlurmdTimeout=60
InactiveLimit=0
KillWait=10
# The node itself, with the hardware slurmd -C reports.
NodeName=${HOST} NodeAddr=127.0.0.1 ${NODE_HW} State=UNKNOWN
# One default partition (marked * by sinfo, which is how the plugin picks a partition
# when a rule names none) without a time limit, so a rule's runtime is the only limit.
PartitionName=${PARTITION} Nodes=${HOST} Default=YES MaxTime=INFINITE State=UP
EOF

conf_changed=0
if ! cmp -s "$new_conf" "$CONF"; then
    conf_changed=1
    install -m 0644 "$new_conf" "$CONF"
    log "wrote $CONF"
fi

pid_alive() { [[ -s $1 ]] && kill -0 "$(cat "$1")" 2>/dev/null; }

# A changed configuration is picked up by restarting both daemons (scontrol reconfigure
# does not apply node or port changes). Stop by pid file, the ones this script started.
if (( conf_changed )); then
    for d in slurmd slurmctld; do
        if pid_alive "$RUN_DIR/$d.pid"; then
            log "configuration changed: stopping $d"
            kill "$(cat "$RUN_DIR/$d.pid")"
            for _ in $(seq 40); do pid_alive "$RUN_DIR/$d.pid" || break; sleep 0.25; done
        fi
    done
fi

# --- daemons -----------------------------------------------------------------------------
if pid_alive "$RUN_DIR/slurmctld.pid" && scontrol ping >/dev/null 2>&1; then
    log "slurmctld already running"
else
    log "starting slurmctld"
    slurmctld
    for _ in $(seq 40); do scontrol ping 2>/dev/null | grep -q UP && break; sleep 0.5; done
    scontrol ping | grep -q UP || die "slurmctld not up (see $LOG_DIR/slurmctld.log)"
fi
if pid_alive "$RUN_DIR/slurmd.pid"; then
    log "slurmd already running"
else
    log "starting slurmd"
    slurmd
fi

# --- wait for the node -------------------------------------------------------------------
state=""
for _ in $(seq "$((WAIT_S * 2))"); do
    state=$(sinfo -h -N -n "$HOST" -o %t 2>/dev/null | head -1 || true)
    case "$state" in
        idle|mix|alloc) break ;;        # up: idle, or already running someone's jobs
        down*|drain*|drng*|fail*)
            # e.g. left DOWN by a previous run: resume it (it re-registered above).
            scontrol update NodeName="$HOST" State=RESUME >/dev/null 2>&1 || true ;;
    esac
    sleep 0.5
done
case "$state" in
    idle|mix|alloc) ;;
    *)  sinfo -N -l >&2 || true
        scontrol show node "$HOST" >&2 || true
        die "node $HOST is '$state', not idle, after ${WAIT_S} s (see $LOG_DIR/slurmd.log)" ;;
esac
log "cluster up: partition $PARTITION, node $HOST ($NODE_HW) is $state"
sinfo
