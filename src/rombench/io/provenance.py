"""What made a result: one record per compute job, beside its log and benchmark file.

A workflow job's log is ``results/{study}/logs/X.log`` and its Snakemake benchmark
``results/{study}/benchmarks/X.tsv``; its record is ``results/{study}/provenance/X.json``:
when it started (UTC), the commit of the code it ran and whether that tree had
uncommitted changes, the machine, its threads, the versions of the numerical libraries,
a hash of its parameters (its config section) and its outputs. Drawing jobs write none:
a figure or table is a deterministic function of the stored results it reads, so a redraw
leaves the tree clean (its provenance is that of its inputs).
"""

from __future__ import annotations

import json
import os
import platform
import subprocess
from datetime import UTC, datetime
from functools import lru_cache
from importlib import metadata
from pathlib import Path
from typing import Any

from rombench.config import config_hash
from rombench.io.files import atomic_write_text, git_commit
from rombench.util.logs import setup_logging

#: The libraries whose versions a record names (those that set the numbers).
LIBRARIES = ("numpy", "scipy", "scikit-fem", "scikit-learn", "torch", "numba")

#: The paths whose uncommitted changes make a run's tree "modified" (code and config).
CODE = ("src", "workflow", "config", "Snakefile")


@lru_cache(maxsize=1)
def machine() -> str:
    """The processor model, the cores this process may use and the memory, in words."""
    model = platform.processor() or platform.machine()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                model = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    cores = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()
    try:
        memory = os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES") / 2**30
        return f"{model}, {cores} cores, {memory:.0f} GiB"
    except (ValueError, OSError, AttributeError):
        return f"{model}, {cores} cores"


@lru_cache(maxsize=1)
def tree_state() -> str:
    """``clean``, ``modified`` (uncommitted changes under :data:`CODE`) or ``unknown``."""
    root = Path(__file__).resolve().parents[3]
    try:
        out = subprocess.run(
            ["git", "-C", str(root), "status", "--porcelain", "--", *CODE],
            capture_output=True,
            text=True,
            timeout=10,
            check=False,
        )
    except (OSError, subprocess.SubprocessError):
        return "unknown"
    if out.returncode != 0:
        return "unknown"
    return "modified" if out.stdout.strip() else "clean"


def _version(name: str) -> str | None:
    try:
        return metadata.version(name)
    except metadata.PackageNotFoundError:
        return None


def _params_hash(params: Any) -> str | None:
    try:
        return config_hash(dict(params))
    except (TypeError, ValueError):
        return None


def job_record(outputs=(), threads: int = 1, params: Any = None) -> dict:
    """The record of a job starting now (see the module docstring)."""
    return {
        "started": datetime.now(UTC).isoformat(timespec="seconds"),
        "git_commit": git_commit(),
        "tree": tree_state(),
        "machine": machine(),
        "threads": int(threads),
        "python": platform.python_version(),
        "libraries": {name: _version(name) for name in LIBRARIES},
        "params_hash": None if params is None else _params_hash(params),
        "outputs": [str(o) for o in outputs],
    }


def record_path(log_file) -> Path | None:
    """``results/{study}/provenance/X.json`` of the log ``results/{study}/logs/X.log``
    (None for a log outside a ``logs`` folder)."""
    parts = Path(log_file).parts
    if "logs" not in parts:
        return None
    i = len(parts) - 1 - parts[::-1].index("logs")
    return Path(*parts[:i], "provenance", *parts[i + 1 :]).with_suffix(".json")


def write_job_record(log_files, outputs=(), threads: int = 1, params: Any = None) -> Path | None:
    """Write the record of the job whose first log is ``log_files[0]``; its path."""
    if not log_files:
        return None
    path = record_path(log_files[0])
    if path is None:
        return None
    record = job_record(outputs, threads, params)
    atomic_write_text(path, json.dumps(record, indent=1, sort_keys=True) + "\n")
    return path


def read_job_record(path) -> dict | None:
    """A record written by :func:`write_job_record`, or None where there is none."""
    path = Path(path)
    if not path.is_file():
        return None
    return json.loads(path.read_text())


def start_job(log_files=(), outputs=(), threads: int = 1, params: Any = None) -> None:
    """What a workflow script does first: log to its log file
    (rombench.util.logs.setup_logging) and write its provenance record."""
    setup_logging(log_files)
    write_job_record(log_files, outputs, threads, params)
