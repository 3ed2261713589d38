"""What made a result: one record per compute job, beside its log and benchmark file.

A workflow job's log is ``results/{study}/logs/X.log`` and its Snakemake benchmark
``results/{study}/benchmarks/X.tsv``; its record is ``results/{study}/provenance/X.json``:
when it started (UTC), the commit of the code it ran and whether that tree had
uncommitted changes, the machine, its threads, the versions of the numerical libraries,
a hash of its parameters (its config section), its outputs and the code it can run
(:func:`code_of`). Drawing jobs write none: a figure or table is a deterministic function
of the stored results it reads, so a redraw leaves the tree clean (its provenance is that
of its inputs). :func:`staleness` says which recorded jobs' code has changed since
(``python -m rombench provenance``).
"""

from __future__ import annotations

import ast
import json
import os
import platform
import subprocess
import sys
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

#: The repository rombench is imported from (its src/ layout).
ROOT = Path(__file__).resolve().parents[3]
PACKAGE = Path(__file__).resolve().parents[1]


def _module_file(name: str) -> Path | None:
    """The source file of the rombench module ``name`` (None: not a module, e.g. a name
    imported from a module)."""
    parts = name.split(".")[1:]
    base = PACKAGE.joinpath(*parts)
    for candidate in (base.with_suffix(".py"), base / "__init__.py"):
        if candidate.is_file():
            return candidate
    return None


def _imports(path: Path) -> set[str]:
    """Every rombench module named by an import in ``path``, at the top or in a function."""
    out = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            out |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            out |= {node.module} | {f"{node.module}.{a.name}" for a in node.names}
    return {m for m in out if m.split(".")[0] == "rombench"}


def code_of(modules) -> list[str]:
    """The source files (relative to the repository) of ``modules`` and of every rombench
    module they import, transitively, lazy imports included: the code a job can run."""
    seen: dict[str, Path] = {}
    todo = list(modules)
    while todo:
        name = todo.pop()
        path = _module_file(name)
        if name in seen or path is None:
            continue
        seen[name] = path
        parent = name.rsplit(".", 1)[0]
        todo += [m for m in _imports(path) if m not in seen] + [parent]
    return sorted({p.relative_to(ROOT).as_posix() for p in seen.values()})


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
    try:
        out = subprocess.run(
            ["git", "-C", str(ROOT), "status", "--porcelain", "--", *CODE],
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
        "code": code_of(m for m in sys.modules if m.startswith("rombench.stages.")),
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


def _git(root: Path, *args: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        ["git", "-C", str(root), *args], capture_output=True, text=True, timeout=60, check=False
    )


def changed_since(commit: str, files: list[str], root: Path = ROOT) -> list[str] | None:
    """Which of ``files`` (relative to the repository ``root``) differ between ``commit``
    and the working tree, committed or not; None when ``commit`` is not in the repository."""
    root = Path(root)
    if _git(root, "cat-file", "-e", f"{commit}^{{commit}}").returncode != 0:
        return None
    out = _git(root, "diff", "--name-only", commit, "--", *files)
    if out.returncode != 0:
        return None
    # a file the job ran that no longer exists at all counts as changed
    return sorted(set(out.stdout.split()) | {f for f in files if not (root / f).is_file()})


def staleness(study_dir, root: Path = ROOT) -> list[dict]:
    """Per compute job of a study (a benchmark file under ``study_dir/benchmarks``), its
    record and whether the code it ran has changed since: ``current`` (none of its code
    files differs from the commit it ran at), ``stale`` (the files that do are named),
    ``not recorded`` (no record: run before records existed), ``uncertain`` (its tree had
    uncommitted changes, or its commit is unknown here). What it cannot see: a change of
    config (Snakemake's params trigger does, on the machine that ran it:
    ``snakemake --list-changes params``), of a rule file or of a library version (the
    record names the versions it ran with)."""
    study_dir = Path(study_dir)
    rows = []
    for bench in sorted((study_dir / "benchmarks").rglob("*.tsv")):
        job = bench.relative_to(study_dir / "benchmarks").with_suffix("")
        record = read_job_record(study_dir / "provenance" / job.with_suffix(".json"))
        row = {"job": job.as_posix(), "started": "", "commit": "", "status": "", "detail": ""}
        if record is None:
            rows.append(row | {"status": "not recorded"})
            continue
        row |= {"started": record["started"], "commit": (record.get("git_commit") or "")[:10]}
        code = record.get("code")
        if not record.get("git_commit") or code is None:
            rows.append(row | {"status": "uncertain", "detail": "no commit or code recorded"})
            continue
        changed = changed_since(record["git_commit"], code, root)
        if changed is None:
            rows.append(row | {"status": "uncertain", "detail": "commit not in this repository"})
        elif changed:
            rows.append(row | {"status": "stale", "detail": ", ".join(changed)})
        elif record.get("tree") != "clean":
            rows.append(row | {"status": "uncertain", "detail": f"tree {record.get('tree')}"})
        else:
            rows.append(row | {"status": "current"})
    return rows
