"""A job killed midway leaves nothing a rerun would trust; reruns are bitwise equal.

Runs the real workflow (Snakefile) on a tiny blasting config in a temporary directory:
one run is killed (SIGKILL to snakemake and its job) while its FOM job computes, then
``snakemake --unlock`` and ``snakemake --rerun-incomplete`` complete it; its snapshots must equal, bit for bit,
those of a run that was never interrupted.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from rombench import io, paths

ROOT = Path(__file__).resolve().parents[1]
TINY = """study: tiny
scenes:
  blasting:
    methods: [pod]
    grid: {nx: 32, ny: 32}
    rock: {n_around: 16, n_radial: 4}
    runs: {base: 1000.0}
    training_runs: []
    test_runs: []
    time: {t_end: 0.03, output_interval: 0.001}
    figure_times: [0.03]
stability: {enabled: false}
"""
RUN = "results/tiny/blasting/fom/runs/base.h5"
GATHERED = paths.snapshots(paths.study("tiny"), "blasting")


def snakemake(workdir: Path, *extra: str) -> subprocess.Popen:
    (workdir / "tiny.yaml").write_text(TINY)
    env = {**os.environ, "CI": "1"}
    return subprocess.Popen(
        [
            sys.executable,
            "-m",
            "snakemake",
            "-s",
            str(ROOT / "Snakefile"),
            "--directory",
            str(workdir),
            "--configfile",
            str(workdir / "tiny.yaml"),
            "--cores",
            "1",
            "-q",
            *extra,
        ],
        cwd=workdir,
        env=env,
        start_new_session=True,
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
    )


@pytest.mark.slow
def test_killed_fom_job_reruns_to_the_uninterrupted_result(tmp_path):
    clean, killed = tmp_path / "clean", tmp_path / "killed"
    clean.mkdir()
    killed.mkdir()
    job = snakemake(killed)
    log = killed / "results/tiny/logs/fom_blasting_run_base.log"
    deadline = time.time() + 120
    while not log.exists() and time.time() < deadline:  # the FOM job has started
        time.sleep(0.2)
    time.sleep(2.0)  # well inside its 8 s of computing
    assert job.poll() is None, "the job finished before it could be killed"
    os.killpg(job.pid, signal.SIGKILL)
    job.wait()
    assert not (killed / RUN).exists()  # atomic write: no half file under the real name
    assert not list((killed / "results/tiny/blasting/fom/runs").glob("*.h5"))
    unlock = snakemake(killed, "--unlock")  # a killed snakemake leaves its lock, as documented
    assert unlock.wait(timeout=120) == 0
    rerun = snakemake(killed, "--rerun-incomplete")
    whole = snakemake(clean)
    for p in (rerun, whole):
        out, _ = p.communicate(timeout=300)
        assert p.returncode == 0, out
    a = io.read_snapshots(killed / GATHERED)
    b = io.read_snapshots(clean / GATHERED)
    assert a.config_hash == b.config_hash
    for name in a.fields:
        assert np.array_equal(a.fields[name], b.fields[name]), name
    assert np.array_equal(a.extra["solid_x"], b.extra["solid_x"])
