#!/usr/bin/env bash
# Stop the one-node SLURM cluster of .ci/slurm/start_cluster.sh: cancel what is still
# queued or running, stop slurmd, slurmctld and munged, and move slurm.conf aside (the next
# start writes it anew): with a config and no controller, `scontrol` waits 9 s for an
# answer, and snakemake's SLURM plugin calls it on every snakemake command, even a local
# one. Leaves the packages and the logs (/var/log/slurm) in place. Safe to run when
# nothing runs.
set -uo pipefail

RUN_DIR=/run/slurm

log() { echo "[stop_cluster] $*"; }

pid_alive() { [[ -s $1 ]] && kill -0 "$(cat "$1")" 2>/dev/null; }

# Stop one daemon by the pid file it wrote, waiting up to 10 s for it to exit.
stop_pidfile() {
    local name=$1 pidfile=$2
    if pid_alive "$pidfile"; then
        log "stopping $name (pid $(cat "$pidfile"))"
        kill "$(cat "$pidfile")" 2>/dev/null || true
        for _ in $(seq 40); do pid_alive "$pidfile" || return 0; sleep 0.25; done
        log "$name did not exit after SIGTERM; sending SIGKILL"
        kill -9 "$(cat "$pidfile")" 2>/dev/null || true
    else
        log "$name not running"
    fi
}

if pid_alive "$RUN_DIR/slurmctld.pid"; then
    # Jobs left behind would be requeued or reported as NODE_FAIL at the next start.
    scancel --full --quiet --state=PENDING,RUNNING,SUSPENDED --user=root 2>/dev/null || true
    scancel --full --quiet --state=PENDING,RUNNING,SUSPENDED 2>/dev/null || true
fi
stop_pidfile slurmd "$RUN_DIR/slurmd.pid"
stop_pidfile slurmctld "$RUN_DIR/slurmctld.pid"

# munged removes its own socket and pid file when asked to stop through the socket.
if [[ -S /run/munge/munge.socket.2 ]]; then
    log "stopping munged"
    munged --stop >/dev/null 2>&1 || stop_pidfile munged /run/munge/munged.pid
else
    log "munged not running"
fi
if [[ -f /etc/slurm/slurm.conf ]]; then
    mv -f /etc/slurm/slurm.conf /etc/slurm/slurm.conf.stopped
    log "moved /etc/slurm/slurm.conf to slurm.conf.stopped"
fi
log "stopped"
