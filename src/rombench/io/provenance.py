"""What made a result: one record per job, beside its log and benchmark file.

A workflow job's log is ``results/{study}/logs/X.log`` and its Snakemake benchmark
``results/{study}/benchmarks/X.tsv``; its record is ``results/{study}/provenance/X.json``.
A compute job's record (:func:`start_job`) says when it started (UTC), the commit of the
code it ran and whether that tree had uncommitted changes, the machine, its threads, the
versions of the numerical libraries, a hash of its parameters and of each config section
they hold (:func:`config_sections`), its outputs and the code it can run (:func:`code_of`).
A drawing job's record (:func:`write_drawing_record`) holds no date and no commit: a figure
or table is a deterministic function of the stored results it reads, so its record names
its inputs and outputs, a hash of its parameters and of each code file it runs, and a
redraw of the same code leaves the tree clean; its provenance is that of its inputs.

:func:`file_provenance` traces every result file of a study to the job that wrote it and,
for a drawn file, to the compute jobs its inputs came from (``provenance.csv``);
:func:`staleness` says which jobs' code or config has changed since
(``python -m rombench provenance``).
"""

from __future__ import annotations

import ast
import hashlib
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

from rombench.config import canonical_json, config_hash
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


def _imported(nodes) -> set[str]:
    """Every rombench module named by an import anywhere under the AST ``nodes``."""
    out = set()
    for node in (m for n in nodes for m in ast.walk(n)):
        if isinstance(node, ast.Import):
            out |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            out |= {node.module} | {f"{node.module}.{a.name}" for a in node.names}
    return {m for m in out if m.split(".")[0] == "rombench"}


def _imports(path: Path) -> set[str]:
    """Every rombench module named by an import in ``path``, at the top or in a function."""
    return _imported([ast.parse(path.read_text(encoding="utf-8"))])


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


def code_of_function(module: str, function: str) -> list[str]:
    """The code a call of ``module.function`` can run: the module's file, and the closure
    (:func:`code_of`) of the rombench modules imported at its top and inside that function
    only (a drawing function imports its report module lazily; the others' do not count)."""
    path = _module_file(module)
    if path is None:
        raise ValueError(f"{module}: not a rombench module")
    tree = ast.parse(path.read_text(encoding="utf-8"))
    nodes = [n for n in tree.body if isinstance(n, ast.Import | ast.ImportFrom)]
    nodes += [n for n in tree.body if isinstance(n, ast.FunctionDef) and n.name == function]
    return sorted(set(code_of(_imported(nodes))) | {path.relative_to(ROOT).as_posix()})


def file_hashes(files, root: Path = ROOT) -> dict[str, str]:
    """``{file: sha256 prefix}`` of each file relative to ``root`` ("missing" if absent)."""
    out = {}
    for f in files:
        p = Path(root) / f
        out[f] = hashlib.sha256(p.read_bytes()).hexdigest()[:16] if p.is_file() else "missing"
    return out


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


def _jsonable(obj: Any) -> Any:
    return json.loads(canonical_json(obj))


def config_sections(params: Any, config: dict | None) -> dict:
    """Per dict-valued parameter of a job, per section it holds: the section's hash and the
    scene of ``config`` (the study config, validated) it is a copy of, or None when it is
    derived (a rule's params are its scene's FOM part plus named sections:
    workflow/rules/common.smk). What :func:`config_changes` compares to a later config."""
    out: dict[str, dict] = {}
    scenes = {} if config is None else _jsonable(config.get("scenes", {}))
    try:
        items = dict(params).items()
    except (TypeError, ValueError):
        return out
    for name, value in items:
        if not isinstance(value, dict):
            continue
        try:
            value = _jsonable(value)
        except TypeError:
            continue
        out[name] = {}
        for section, part in value.items():
            scene = next((s for s, c in scenes.items() if c.get(section) == part), None)
            out[name][section] = {"hash": config_hash(part)[:16], "scene": scene}
    return out


def config_changes(record: dict, config: dict) -> tuple[list[str], int]:
    """The config keys (``scenes.S.section``) whose section in ``config`` differs from the
    one the job of ``record`` ran with, and how many of its sections could not be checked
    (derived from the config, not a copy of a section)."""
    scenes = _jsonable(config.get("scenes", {}))
    changed, unchecked = [], 0
    for sections in record.get("config", {}).values():
        for section, entry in sections.items():
            scene = entry.get("scene")
            if scene is None:
                unchecked += 1
                continue
            now = scenes.get(scene, {}).get(section)
            if now is None or config_hash(now)[:16] != entry["hash"]:
                changed.append(f"scenes.{scene}.{section}")
    return sorted(set(changed)), unchecked


def job_record(
    outputs=(), threads: int = 1, params: Any = None, config: dict | None = None
) -> dict:
    """The record of a compute job starting now (see the module docstring)."""
    return {
        "started": datetime.now(UTC).isoformat(timespec="seconds"),
        "git_commit": git_commit(),
        "tree": tree_state(),
        "machine": machine(),
        "threads": int(threads),
        "python": platform.python_version(),
        "libraries": {name: _version(name) for name in LIBRARIES},
        "params_hash": None if params is None else _params_hash(params),
        "config": {} if params is None else config_sections(params, config),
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


def write_job_record(
    log_files, outputs=(), threads: int = 1, params: Any = None, config: dict | None = None
) -> Path | None:
    """Write the record of the job whose first log is ``log_files[0]``; its path."""
    if not log_files:
        return None
    path = record_path(log_files[0])
    if path is None:
        return None
    record = job_record(outputs, threads, params, config)
    atomic_write_text(path, json.dumps(record, indent=1, sort_keys=True) + "\n")
    return path


def _paths(files) -> list[str]:
    """The file paths of a job's inputs or outputs (a dict of paths or lists of paths)."""
    values = files.values() if isinstance(files, dict) else files
    return sorted(str(p) for v in values for p in ([v] if isinstance(v, str | Path) else v))


def drawing_record(job: dict) -> dict:
    """The record of a drawing job ``{"draw", "input", "output", "params"}``
    (rombench.report.draw.draw): deterministic, see the module docstring."""
    code = code_of_function("rombench.report.draw", job["draw"])
    return {
        "draw": job["draw"],
        "inputs": _paths(job["input"]),
        "outputs": _paths(job["output"]),
        "params_hash": _params_hash(job.get("params", {})),
        "code": file_hashes(code),
    }


def write_drawing_record(job: dict) -> Path | None:
    """Write :func:`drawing_record` to ``job["record"]`` (none without one); its path."""
    if not job.get("record"):
        return None
    path = Path(job["record"])
    text = json.dumps(drawing_record(job), indent=1, sort_keys=True) + "\n"
    if not (path.is_file() and path.read_text() == text):
        atomic_write_text(path, text)
    return path


def read_job_record(path) -> dict | None:
    """A record written by :func:`write_job_record`, or None where there is none."""
    path = Path(path)
    if not path.is_file():
        return None
    return json.loads(path.read_text())


def start_job(
    log_files=(), outputs=(), threads: int = 1, params: Any = None, config: dict | None = None
) -> None:
    """What a workflow script does first: log to its log file
    (rombench.util.logs.setup_logging) and write its provenance record (``config``: the
    study config, so the record can say which of its sections the params copy)."""
    setup_logging(log_files)
    write_job_record(log_files, outputs, threads, params, config)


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


def _norm(path) -> str:
    return os.path.normpath(str(path))


def _jobs(study_dir: Path) -> tuple[dict, dict, dict]:
    """The study's compute jobs (one per benchmark file, its record or None, and one per
    other compute record: the gathers), its drawing jobs (one per drawing record) and,
    per file they wrote, ``(kind, job)``."""
    compute, drawn, producer = {}, {}, {}
    for bench in sorted((study_dir / "benchmarks").rglob("*.tsv")):
        job = bench.relative_to(study_dir / "benchmarks").with_suffix("").as_posix()
        compute[job] = read_job_record(study_dir / "provenance" / f"{job}.json")
    for path in sorted((study_dir / "provenance").rglob("*.json")):
        job = path.relative_to(study_dir / "provenance").with_suffix("").as_posix()
        if job not in compute:  # a drawing job, or a compute job with no benchmark file
            record = read_job_record(path)
            if record is not None:
                (drawn if "draw" in record else compute)[job] = record
    for kind, jobs in (("compute", compute), ("drawn", drawn)):
        for job, record in jobs.items():
            for out in (record or {}).get("outputs", []):
                producer[_norm(out)] = (kind, job)
    return compute, drawn, producer


def _writer(path, producer: dict) -> tuple[str, str] | None:
    """The job that wrote ``path``: as an output it declared, or beside one (a table's
    Markdown beside its CSV, a figure's PDF beside its PNG)."""
    path = Path(_norm(path))
    if str(path) in producer:
        return producer[str(path)]
    beside = [producer[str(p)] for p in path.parent.glob(path.stem + ".*") if str(p) in producer]
    return beside[0] if beside else None


def _compute_status(record: dict | None, root: Path, config: dict | None) -> tuple[str, str]:
    if record is None:
        return "not recorded", ""
    code = record.get("code")
    if not record.get("git_commit") or code is None:
        return "uncertain", "no commit or code recorded"
    changed = changed_since(record["git_commit"], code, root)
    if changed is None:
        return "uncertain", "commit not in this repository"
    keys = config_changes(record, config)[0] if config is not None else []
    if changed or keys:
        return "stale", ", ".join(changed + [f"config {k}" for k in keys])
    if record.get("tree") != "clean":
        return "uncertain", f"tree {record.get('tree')}"
    return "current", ""


def _sources(job: str, drawn: dict, producer: dict, seen: set | None = None) -> set:
    """The compute jobs (and files with no recorded producer, as ``("file", path)``) that
    the drawing job ``job``'s inputs came from, through other drawing jobs."""
    seen = set() if seen is None else seen
    out = set()
    for path in drawn[job]["inputs"]:
        kind, source = producer.get(_norm(path), ("file", _norm(path)))
        if kind == "drawn":
            if source not in seen:
                seen.add(source)
                out |= _sources(source, drawn, producer, seen)
        else:
            out.add((kind, source))
    return out


def staleness(study_dir, root: Path = ROOT, config: dict | None = None) -> list[dict]:
    """Per job of a study, whether what it ran has changed since: ``current``, ``stale``
    (the files or config sections that changed are named), ``not recorded`` (a compute
    job run before records existed), ``uncertain`` (its tree had uncommitted changes, its
    commit is unknown here, or a drawn job's inputs came from a job that is not current).

    A compute job (a benchmark file under ``study_dir/benchmarks``, or a record without
    one) is stale when a code file it can run differs from its commit, or, given the study
    ``config``, when a config section its params copied differs now. A drawing job is stale
    when a code file it runs differs from the one it drew with, or when a compute job its
    inputs came from is stale. What it cannot see: a config section a rule derives rather
    than copies (counted as unchecked), a rule file, a library version (the record names
    those it ran with)."""
    study_dir = Path(study_dir)
    compute, drawn, producer = _jobs(study_dir)
    rows, status = [], {}
    for job, record in compute.items():
        state, detail = _compute_status(record, root, config)
        status[job] = state
        record = record or {}
        rows.append(
            {"job": job, "kind": "compute", "status": state, "detail": detail}
            | {
                "started": record.get("started", ""),
                "commit": (record.get("git_commit") or "")[:10],
            }
            | {"outputs": [_norm(o) for o in record.get("outputs", [])]}
        )
    for job, record in drawn.items():
        now = file_hashes(record["code"], root)
        changed = sorted(f for f, h in record["code"].items() if now[f] != h)
        sources = _sources(job, drawn, producer)
        stale = sorted(j for k, j in sources if k == "compute" and status[j] == "stale")
        unsure = sorted(j for k, j in sources if k != "compute" or status[j] != "current")
        detail = ", ".join(changed + ([f"inputs of {len(stale)} stale jobs"] if stale else []))
        if changed or stale:
            state = "stale"
        elif unsure:
            state, detail = "uncertain", f"inputs of {len(unsure)} jobs not current"
        else:
            state = "current"
        rows.append(
            {"job": job, "kind": "drawn", "status": state, "detail": detail}
            | {"started": "", "commit": "", "outputs": list(record["outputs"])}
        )
    return rows


def study_files(study_dir) -> list[str]:
    """The result files of a study: those git would commit (tracked, or untracked and not
    ignored: the paper study's), else, for a study git ignores whole (the smoke study),
    every file but its logs and HDF5 files."""
    study_dir = Path(study_dir)
    out = _git(
        Path.cwd(), "ls-files", "--cached", "--others", "--exclude-standard", "--", str(study_dir)
    )
    files = [f for f in out.stdout.split() if Path(f).is_file()] if out.returncode == 0 else []
    if not files:
        files = [
            p
            for p in study_dir.rglob("*")
            if p.is_file() and p.suffix != ".h5" and "logs" not in p.relative_to(study_dir).parts
        ]
    return sorted({_norm(f) for f in files})


def file_provenance(study_dir, files) -> list[dict]:
    """Per result file: the job that wrote it (``kind`` compute or drawn; a benchmark file
    or a record counts as its job's), and the commit, date, machine, threads and config
    hash of the compute it comes from. A computed file: its job's record. A drawn file (a
    table, a figure): the drawing job, the hash of its parameters, and the compute jobs
    its inputs came from, with their commits (``N not recorded``: inputs from jobs that
    wrote no record), latest start date, machines and threads."""
    study_dir = Path(study_dir)
    compute, drawn, producer = _jobs(study_dir)
    rows = []
    for f in files:
        kind, job = _writer(f, producer) or ("unknown", "")
        rel = Path(f).relative_to(study_dir) if Path(f).is_relative_to(study_dir) else Path(f)
        if kind == "unknown" and rel.parts[0] in ("benchmarks", "provenance"):
            job = rel.relative_to(rel.parts[0]).with_suffix("").as_posix()
            kind = "drawn" if job in drawn else "compute" if job in compute else "unknown"
        row = {"file": _norm(f), "kind": kind, "job": job}
        if kind == "drawn":
            sources = _sources(job, drawn, producer)
            records = [compute.get(j) for k, j in sources if k == "compute"]
            missing = sum(r is None for r in records) + sum(k != "compute" for k, _ in sources)
            row |= _summary([r for r in records if r is not None], missing)
            row["config_hash"] = (drawn[job].get("params_hash") or "")[:12]
        elif kind == "compute":
            record = compute[job]
            row |= _summary([record] if record else [], int(record is None))
            row["config_hash"] = ((record or {}).get("params_hash") or "")[:12]
        rows.append(row)
    return rows


def _summary(records: list[dict], missing: int) -> dict:
    """Commits, latest start date, machines and threads of some compute records."""
    commits = sorted({(r.get("git_commit") or "unknown")[:10] for r in records})
    commits += [f"{missing} not recorded"] if missing else []
    return {
        "started": max((r["started"][:10] for r in records), default=""),
        "commit": " ".join(commits),
        "tree": " ".join(sorted({r.get("tree", "unknown") for r in records})),
        "machine": "; ".join(sorted({r.get("machine", "") for r in records})),
        "threads": " ".join(str(t) for t in sorted({r.get("threads", 0) for r in records})),
    }
