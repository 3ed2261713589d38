"""Every compute job's provenance record (rombench.io.provenance) and the stage-times table
that joins it to the job's benchmark file."""

from __future__ import annotations

import json
import os
import subprocess
from pathlib import Path

import pandas as pd

from rombench.config import config_hash
from rombench.io import provenance
from rombench.report.draw import stage_times

ROOT = Path(__file__).resolve().parents[1]
BENCHMARK = "s\th:m:s\tmax_rss\tmax_vms\tmax_uss\tmax_pss\tio_in\tio_out\tmean_load\tcpu_time\n"


def test_the_record_lies_beside_the_log_under_provenance():
    log = Path("results/paper/logs/prediction_fold_blasting/time_fold0.log")
    assert provenance.record_path(log) == Path(
        "results/paper/provenance/prediction_fold_blasting/time_fold0.json"
    )
    assert provenance.record_path("somewhere/else.log") is None


def test_a_job_records_the_commit_it_ran_the_machine_threads_and_its_parameters(tmp_path):
    log = tmp_path / "results" / "toy" / "logs" / "fom_x.log"
    params = {"scene": {"a": 1.5, "b": [1, 2]}}
    provenance.start_job([str(log)], [str(tmp_path / "out.h5")], threads=3, params=params)
    record = json.loads((tmp_path / "results/toy/provenance/fom_x.json").read_text())
    head = subprocess.run(
        ["git", "-C", str(ROOT), "rev-parse", "HEAD"], capture_output=True, text=True, check=True
    ).stdout.strip()
    assert record["git_commit"] == head
    assert record["tree"] in ("clean", "modified")
    assert record["threads"] == 3 and record["outputs"] == [str(tmp_path / "out.h5")]
    assert record["params_hash"] == config_hash(params)
    assert f"{len(os.sched_getaffinity(0))} cores" in record["machine"]
    assert record["libraries"]["numpy"] == __import__("numpy").__version__
    assert log.is_file()  # and the job logs to its log file


def test_stage_times_name_the_date_commit_machine_and_threads_of_each_job(tmp_path):
    study = tmp_path / "results" / "toy"
    (study / "benchmarks" / "fold").mkdir(parents=True)
    row = "{}\t0:00:0{}\t{}\t0\t0\t0\t0\t0\t0\t{}\n"
    (study / "benchmarks" / "fold" / "a.tsv").write_text(BENCHMARK + row.format(2.5, 2, 100, 1.5))
    (study / "benchmarks" / "b.tsv").write_text(BENCHMARK + row.format(4.0, 4, "-", 3.0))
    provenance.write_job_record([str(study / "logs" / "fold" / "a.log")], threads=1)
    out = tmp_path / "stage_times.csv"
    stage_times({}, {"table": str(out)}, {"benchmarks": str(study / "benchmarks")})
    table = pd.read_csv(out, keep_default_na=False).set_index("job")
    record = provenance.read_job_record(study / "provenance" / "fold" / "a.json")
    assert table.loc["fold/a", "date"] == record["started"][:10]
    assert record["git_commit"].startswith(table.loc["fold/a", "commit"].split("+")[0])
    assert table.loc["fold/a", "machine"] == provenance.machine()
    assert table.loc["b", "date"] == "not recorded"
    assert float(table.loc["fold/a", "cpu_s"]) + float(table.loc["b", "cpu_s"]) == 4.5


def _git(repo: Path, *args: str) -> str:
    return subprocess.run(
        ["git", "-C", str(repo), *args], capture_output=True, text=True, check=True
    ).stdout.strip()


def _record(study: Path, job: str, commit: str, code: list[str], tree: str = "clean") -> None:
    (study / "benchmarks" / job).with_suffix(".tsv").parent.mkdir(parents=True, exist_ok=True)
    (study / "benchmarks" / job).with_suffix(".tsv").write_text(BENCHMARK)
    path = (study / "provenance" / job).with_suffix(".json")
    path.parent.mkdir(parents=True, exist_ok=True)
    record = {"started": "2026-01-01T00:00:00+00:00", "git_commit": commit, "tree": tree}
    path.write_text(json.dumps(record | {"code": code}))


def test_the_staleness_check_names_exactly_the_jobs_whose_code_changed(tmp_path):
    """A toy repository with two stage modules and a study of three jobs: change nothing
    and every recorded job is current; change one module and exactly the jobs that ran it
    are stale, naming it; a job without a record is 'not recorded'."""
    repo = tmp_path / "repo"
    (repo / "src").mkdir(parents=True)
    (repo / "src" / "a.py").write_text("A = 1\n")
    (repo / "src" / "b.py").write_text("B = 1\n")
    _git(repo, "init", "-q")
    _git(repo, "-c", "user.name=t", "-c", "user.email=t@t", "add", ".")
    _git(repo, "-c", "user.name=t", "-c", "user.email=t@t", "commit", "-qm", "one")
    commit = _git(repo, "rev-parse", "HEAD")
    study = tmp_path / "study"
    _record(study, "fom/run0", commit, ["src/a.py"])
    _record(study, "fold/x", commit, ["src/a.py", "src/b.py"])
    _record(study, "other", commit, ["src/b.py"])
    (study / "benchmarks" / "old.tsv").write_text(BENCHMARK)

    def status():
        return {r["job"]: (r["status"], r["detail"]) for r in provenance.staleness(study, repo)}

    assert status() == {
        "fom/run0": ("current", ""),
        "fold/x": ("current", ""),
        "other": ("current", ""),
        "old": ("not recorded", ""),
    }
    (repo / "src" / "a.py").write_text("A = 2\n")  # uncommitted: counts too
    assert status() == {
        "fom/run0": ("stale", "src/a.py"),
        "fold/x": ("stale", "src/a.py"),
        "other": ("current", ""),
        "old": ("not recorded", ""),
    }
    _record(study, "other", "0" * 40, ["src/b.py"])
    assert status()["other"] == ("uncertain", "commit not in this repository")


def test_a_job_records_the_code_it_can_run_lazy_imports_included():
    """The prediction stage imports the networks inside a function (torch is slow to
    import): its code still includes rombench/rom/ml.py."""
    code = provenance.code_of(["rombench.stages.prediction"])
    assert "src/rombench/rom/ml.py" in code and "src/rombench/stages/prediction.py" in code
    assert "src/rombench/report/draw.py" not in code
