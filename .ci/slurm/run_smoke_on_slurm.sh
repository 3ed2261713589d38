#!/usr/bin/env bash
# Run the smoke study (config/smoke.yaml) on a one-node SLURM cluster on this machine,
# through snakemake-executor-plugin-slurm and workflow/profiles/slurm, end to end:
#   1. start the cluster (.ci/slurm/start_cluster.sh; root, Debian's slurm-wlm + munge),
#   2. copy the repository into a fresh directory (never runs in the checkout itself),
#   3. run snakemake there with the SLURM executor,
#   4. check the study's outputs and that every job went through sbatch,
#   5. stop the cluster again (unless KEEP_CLUSTER=1).
# Takes about 6-8 minutes on 2 cores (about 4 of them the study itself).
#
# Environment:
#   RUN_DIR       where the copy is made (default /tmp/slurm_run; emptied first)
#   SOURCE        worktree: the files of the checkout as they are on disk, tracked and
#                 untracked-but-not-ignored (default); HEAD: the last commit, with this
#                 checkout's SLURM files on top (workflow/profiles/slurm, .ci/slurm,
#                 requirements-slurm.txt), e.g. while other files are being edited
#   KEEP_CLUSTER  1: leave the cluster running afterwards
#   JOBS          jobs in the SLURM queue at once (default 2, the node's cores)
set -euo pipefail

REPO=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
RUN_DIR="${RUN_DIR:-/tmp/slurm_run}"
SOURCE="${SOURCE:-worktree}"
JOBS="${JOBS:-2}"

step() { echo; echo "=== $(date '+%H:%M:%S') $* (t = ${SECONDS} s)"; }
die() { echo "ERROR: $*" >&2; exit 1; }

python -c "import snakemake_executor_plugin_slurm" 2>/dev/null \
    || die "snakemake-executor-plugin-slurm missing: pip install -r $REPO/requirements-slurm.txt"

step "start the cluster"
bash "$REPO/.ci/slurm/start_cluster.sh"
if [[ "${KEEP_CLUSTER:-0}" != 1 ]]; then
    trap 'step "stop the cluster"; bash "$REPO/.ci/slurm/stop_cluster.sh"' EXIT
fi

step "copy $REPO ($SOURCE) to $RUN_DIR"
[[ "$RUN_DIR" != "$REPO" && "$RUN_DIR" != / ]] || die "RUN_DIR must not be the checkout"
rm -rf "$RUN_DIR"
mkdir -p "$RUN_DIR"
case "$SOURCE" in
    HEAD)
        git -C "$REPO" archive HEAD | tar -x -C "$RUN_DIR"
        (cd "$REPO" && tar -cf - workflow/profiles/slurm .ci/slurm requirements-slurm.txt) \
            | tar -x -C "$RUN_DIR" ;;
    worktree)
        # Files git knows or would add, as on disk; results/ and .snakemake/ stay behind
        # (ignored), so the run starts from nothing. Tracked files deleted on disk are
        # skipped.
        (cd "$REPO" && git ls-files -z --cached --others --exclude-standard \
            | while IFS= read -r -d '' f; do [[ -f $f ]] && printf '%s\0' "$f"; done \
            | tar --null -T - -cf -) | tar -x -C "$RUN_DIR" ;;
    *)  die "SOURCE must be worktree or HEAD, not '$SOURCE'" ;;
esac
cd "$RUN_DIR"
rm -rf results/smoke .snakemake
# rombench is installed editable from the checkout (pip install -e .): without this the
# jobs would import the checkout's src/, not the copy's.
export PYTHONPATH="$RUN_DIR/src${PYTHONPATH:+:$PYTHONPATH}"
python -c 'import rombench, sys; sys.exit(not rombench.__file__.startswith("'"$RUN_DIR"'/"))' \
    || die "rombench is not imported from $RUN_DIR/src"

step "smoke study on SLURM"
# --slurm-status-command squeue: this cluster has no slurmdbd, so sacct cannot answer
#   (the plugin's default is sacct whenever the command exists); squeue sees finished
#   jobs for MinJobAge (900 s in start_cluster.sh).
# --slurm-init-seconds-before-status-checks 5: first poll 5 s after a submission (and
#   5 s again after a job finished) instead of 40 s: the smoke jobs take seconds.
# --slurm-keep-successful-logs: keep .snakemake/slurm_logs/ as evidence.
t0=$SECONDS
set +e
CI=1 snakemake --configfile config/smoke.yaml \
    --workflow-profile workflow/profiles/slurm \
    --jobs "$JOBS" \
    --slurm-status-command squeue \
    --slurm-init-seconds-before-status-checks 5 \
    --slurm-keep-successful-logs \
    2>&1 | tee smoke_on_slurm.log
rc=${PIPESTATUS[0]}
set -e
wall=$((SECONDS - t0))
echo "snakemake exit code $rc after ${wall} s"
(( rc == 0 )) || die "snakemake failed on SLURM (log: $RUN_DIR/smoke_on_slurm.log, SLURM logs: $RUN_DIR/.snakemake/slurm_logs)"

step "check outputs"
missing=0
for f in results/smoke/summary.md \
         results/smoke/stability/table.csv \
         results/smoke/torn_spheroid/metrics.csv \
         results/smoke/torn_spheroid/fom/snapshots.h5 \
         results/smoke/immersed_wall/fom/snapshots.h5 \
         results/smoke/blasting/fom/snapshots.h5; do
    if [[ -s "$f" ]]; then echo "ok: $f"; else echo "ERROR: $f missing or empty" >&2; missing=1; fi
done
(( missing == 0 )) || exit 1

step "check that the jobs went through SLURM"
# The plugin names every job of a run after the run's id; slurmctld's job completion
# log (JobCompType=jobcomp/filetxt in start_cluster.sh) has one line per finished job.
run_id=$(sed -n 's/^SLURM run ID: //p' smoke_on_slurm.log | head -1)
[[ -n "$run_id" ]] || die "no 'SLURM run ID' in the log: did the slurm executor run?"
ids=$(sed -n 's/.*has been submitted with SLURM jobid \([0-9]*\).*/\1/p' smoke_on_slurm.log)
submitted=$(echo "$ids" | grep -c . || true)
(( submitted > 0 )) || die "no job was submitted with sbatch"
not_logged=0
for id in $ids; do
    grep -q "^JobId=$id .*Name=$run_id " /var/log/slurm/jobcomp.log \
        || { echo "ERROR: SLURM job $id not in /var/log/slurm/jobcomp.log" >&2; not_logged=1; }
done
completed=$(grep -F "Name=$run_id " /var/log/slurm/jobcomp.log | grep -c 'JobState=COMPLETED' || true)
logs=$(find .snakemake/slurm_logs -name '*.log' | wc -l)
echo "SLURM run ID $run_id: $submitted jobs submitted with sbatch, all in" \
     "/var/log/slurm/jobcomp.log ($completed COMPLETED), $logs SLURM job logs under" \
     ".snakemake/slurm_logs"
(( not_logged == 0 )) || die "some submitted jobs are missing from the SLURM job completion log"
echo "smoke study on SLURM: ok (${wall} s)"
