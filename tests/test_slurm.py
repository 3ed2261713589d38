"""One job of the smoke study through a real SLURM cluster (snakemake-executor-plugin-slurm).

Skipped unless `sinfo` is on PATH and reports an idle node, and the executor plugin is
importable (pip install -r requirements-slurm.txt). A one-node cluster on this machine:
``sudo .ci/slurm/start_cluster.sh`` (stop it with .ci/slurm/stop_cluster.sh); the whole
smoke study on it: .ci/slurm/run_smoke_on_slurm.sh.

The test copies the workflow into a temporary directory, builds one FOM target of the
smoke config with ``--workflow-profile workflow/profiles/slurm`` and checks that the
output exists and that the job was submitted with sbatch and finished COMPLETED in SLURM.
About half a minute.
"""

import importlib.util
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from rombench import paths

REPO = Path(__file__).resolve().parents[1]
TARGET = paths.snapshots(paths.study("smoke"), "immersed_wall")  # rule fom_immersed_wall, ~5 s
RULE = "fom_immersed_wall"
# What the workflow needs; results/ (large, generated) and tests/ stay behind.
COPY = ["Snakefile", "config", "workflow", "src", "pyproject.toml"]


def _copy_workflow(work):
    """The files the workflow needs, copied to ``work`` (a fresh directory)."""
    work.mkdir()
    for name in COPY:
        src = REPO / name
        if src.is_dir():
            shutil.copytree(
                src, work / name, ignore=shutil.ignore_patterns("__pycache__", ".snakemake")
            )
        else:
            shutil.copy2(src, work / name)
    return work


def _slurm_unavailable():
    """Why the test cannot run here, or None."""
    if shutil.which("sinfo") is None:
        return "no SLURM: `sinfo` is not on PATH"
    try:
        # sinfo retries an absent controller for a while; do not wait for that.
        res = subprocess.run(
            ["sinfo", "--noheader", "--Node", "--format=%t"],
            check=False,
            capture_output=True,
            text=True,
            timeout=20,
        )
    except subprocess.TimeoutExpired:
        return "no SLURM controller: `sinfo` did not answer within 20 s"
    if res.returncode != 0:
        return f"no SLURM controller: `sinfo` failed: {res.stderr.strip()[:200]}"
    states = res.stdout.split()
    if "idle" not in states:
        return (
            f"no idle SLURM node (sinfo node states: {states or 'none'}); "
            "a local one-node cluster: .ci/slurm/start_cluster.sh"
        )
    if importlib.util.find_spec("snakemake_executor_plugin_slurm") is None:
        return (
            "snakemake-executor-plugin-slurm is not installed "
            "(pip install -r requirements-slurm.txt)"
        )
    return None


def _slurm_state(jobid):
    """The job's state as SLURM reports it: squeue (while slurmctld keeps the finished
    job, MinJobAge), else sacct (needs slurmdbd), else ''."""
    for cmd in (
        ["squeue", "--noheader", "--states=all", f"--jobs={jobid}", "--format=%T"],
        ["sacct", "--noheader", "-X", f"--jobs={jobid}", "--format=State", "--parsable2"],
    ):
        try:
            res = subprocess.run(cmd, check=False, capture_output=True, text=True, timeout=30)
        except (OSError, subprocess.TimeoutExpired):
            continue
        if res.returncode == 0 and res.stdout.strip():
            return res.stdout.split()[0]
    return ""


@pytest.mark.slow
def test_fom_job_runs_through_slurm(tmp_path):
    reason = _slurm_unavailable()
    if reason:
        pytest.skip(reason)

    work = _copy_workflow(tmp_path / "rombench")

    cmd = [
        sys.executable,
        "-m",
        "snakemake",
        TARGET,
        "--configfile",
        "config/smoke.yaml",
        "--workflow-profile",
        "workflow/profiles/slurm",
        "--jobs",
        "1",
        # squeue, not the plugin's default sacct: on a cluster without slurmdbd (like
        # .ci/slurm/start_cluster.sh's) sacct cannot answer. Where MinJobAge is too short
        # for squeue (< 3 x 5 s) the plugin switches back to sacct by itself.
        "--slurm-status-command",
        "squeue",
        "--slurm-init-seconds-before-status-checks",
        "5",
        "--slurm-keep-successful-logs",
        "--retries",
        "0",  # the profile's retry would hide a first failure
        "--latency-wait",
        "10",
    ]
    # rombench is installed editable (pip install -e .): the copy's src/ goes first, so
    # that the jobs run the code that was copied.
    pythonpath = os.pathsep.join(p for p in (str(work / "src"), os.environ.get("PYTHONPATH")) if p)
    env = {**os.environ, "CI": "1", "PYTHONPATH": pythonpath}
    try:
        res = subprocess.run(
            cmd, check=False, cwd=work, env=env, capture_output=True, text=True, timeout=170
        )
    except subprocess.TimeoutExpired as e:
        out = (e.stdout or b"").decode() if isinstance(e.stdout, bytes) else (e.stdout or "")
        subprocess.run(
            ["scancel", "--name", _run_id(out) or "none"], check=False, capture_output=True
        )
        pytest.fail(f"snakemake on SLURM did not finish in 170 s:\n{out[-4000:]}")
    log = res.stdout + res.stderr
    assert res.returncode == 0, f"snakemake on SLURM failed:\n{log[-6000:]}"

    out = work / TARGET
    assert out.is_file() and out.stat().st_size > 0, f"{TARGET} missing:\n{log[-4000:]}"

    # The plugin submitted the job with sbatch (and said so) ...
    assert _run_id(log), f"the slurm executor did not run:\n{log[-4000:]}"
    jobids = re.findall(r"has been submitted with SLURM jobid (\d+)", log)
    assert len(jobids) == 1, f"expected one sbatch submission, got {jobids}:\n{log[-4000:]}"
    # ... SLURM ran it to completion ...
    state = _slurm_state(jobids[0])
    assert state == "COMPLETED", (
        f"SLURM job {jobids[0]}: state {state or 'unknown'} (squeue, sacct)"
    )
    # ... and wrote its batch log where the plugin puts it.
    slurm_log = work / ".snakemake" / "slurm_logs" / f"rule_{RULE}" / f"{jobids[0]}.log"
    assert slurm_log.is_file(), f"no SLURM job log {slurm_log}"
    assert f"rule {RULE}:" in slurm_log.read_text(errors="replace")


def _run_id(log):
    m = re.search(r"SLURM run ID: (\S+)", log)
    return m.group(1) if m else None


def test_slurm_profile_covers_every_rule_with_cpus_equal_threads(tmp_path):
    """workflow/profiles/slurm names every rule that submits a job, and gives each job as
    many CPUs (cpus_per_task -> sbatch --cpus-per-task) as the rule has threads. A dry
    run of the paper study (every rule), with the local executor so that neither SLURM
    nor the plugin is needed."""
    profile = yaml.safe_load((REPO / "workflow/profiles/slurm/config.yaml").read_text())
    set_resources = profile["set-resources"]
    work = _copy_workflow(tmp_path / "rombench")
    res = subprocess.run(
        [
            sys.executable,
            "-m",
            "snakemake",
            "--dry-run",
            "--forceall",
            "--workflow-profile",
            "workflow/profiles/slurm",
            "--executor",
            "local",
            "--cores",
            "2",
        ],
        check=False,
        cwd=work,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert res.returncode == 0, res.stdout[-3000:] + res.stderr[-3000:]
    # Job blocks: "rule NAME:" ("localrule NAME:" under a non-local executor for a job
    # that runs on the host), "threads: N" only when N > 1, "resources: ...,
    # cpus_per_task=N, ...". A job without output (the target rule `all`) runs nothing.
    jobs = re.findall(
        r"^(rule|localrule) (\w+):\n(.*?)(?=^\S|\Z)", res.stdout, flags=re.MULTILINE | re.DOTALL
    )
    submitted = [
        (name, body)
        for kind, name, body in jobs
        if kind == "rule" and re.search(r"^\s+output: ", body, flags=re.MULTILINE)
    ]
    assert submitted, res.stdout[-3000:]
    problems = set()
    for name, body in submitted:
        threads = re.search(r"^\s+threads: (\d+)$", body, flags=re.MULTILINE)
        threads = int(threads.group(1)) if threads else 1
        cpus = re.search(r"\bcpus_per_task=(\d+)", body)
        if name not in set_resources:
            problems.add(f"rule {name}: not under set-resources")
        for key in ("runtime", "mem_mb", "cpus_per_task"):
            if name in set_resources and key not in set_resources[name]:
                problems.add(f"rule {name}: no {key} under set-resources")
        if cpus is None or int(cpus.group(1)) != threads:
            problems.add(
                f"rule {name}: cpus_per_task {cpus and cpus.group(1)} != threads {threads}"
            )
    assert not problems, "\n".join(sorted(problems))
