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


def _record(
    study: Path, job: str, commit: str, code: list[str], tree: str = "clean", **more
) -> None:
    (study / "benchmarks" / job).with_suffix(".tsv").parent.mkdir(parents=True, exist_ok=True)
    (study / "benchmarks" / job).with_suffix(".tsv").write_text(BENCHMARK)
    path = (study / "provenance" / job).with_suffix(".json")
    path.parent.mkdir(parents=True, exist_ok=True)
    record = {"started": "2026-01-01T00:00:00+00:00", "git_commit": commit, "tree": tree}
    path.write_text(json.dumps(record | {"code": code} | more))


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


def test_a_record_says_which_config_sections_its_params_copy_and_a_change_names_them():
    """The params of a rule are its scene's sections (workflow/rules/common.smk): each is
    located in the study config when recorded; a later change of that section is named,
    a change of a section the job does not read is not, and a derived section (not a
    copy) is counted as unchecked."""
    config = {"scenes": {"ts": {"ml": {"epochs": 8}, "pod": {"l": 5}, "other": 1}}}
    params = {"scene": {"ml": {"epochs": 8}, "pod": {"l": 5}, "nirom": {"cases": 1}}}
    record = {"config": provenance.config_sections(params, config)}
    assert record["config"]["scene"]["ml"]["scene"] == "ts"
    assert record["config"]["scene"]["nirom"]["scene"] is None
    assert provenance.config_changes(record, config) == ([], 1)
    config["scenes"]["ts"]["other"] = 2
    assert provenance.config_changes(record, config) == ([], 1)
    config["scenes"]["ts"]["ml"] = {"epochs": 8, "decay_epochs": None}  # a new key counts
    assert provenance.config_changes(record, config) == (["scenes.ts.ml"], 1)


def _toy_study(tmp_path):
    """A toy repository (two stage modules, a drawing module) and a study: two compute
    jobs, one drawing job reading one of their outputs, one job run before records."""
    repo = tmp_path / "repo"
    (repo / "src").mkdir(parents=True)
    for name in ("a", "b", "draw"):
        (repo / "src" / f"{name}.py").write_text(f"{name.upper()} = 1\n")
    _git(repo, "init", "-q")
    _git(repo, "-c", "user.name=t", "-c", "user.email=t@t", "add", ".")
    _git(repo, "-c", "user.name=t", "-c", "user.email=t@t", "commit", "-qm", "one")
    commit = _git(repo, "rev-parse", "HEAD")
    study = tmp_path / "study"
    config = {"scenes": {"ts": {"ml": {"epochs": 8}, "pod": {"l": 5}}}}
    sections = provenance.config_sections({"scene": {"pod": {"l": 5}}}, config)
    _record(study, "pod", commit, ["src/a.py"], outputs=[f"{study}/pod.h5"], config=sections)
    sections = provenance.config_sections({"scene": config["scenes"]["ts"]}, config)
    fold_out = [f"{study}/fold/x.csv"]
    _record(study, "fold/x", commit, ["src/b.py"], outputs=fold_out, config=sections)
    (study / "benchmarks" / "old.tsv").write_text(BENCHMARK)
    drawn = {
        "draw": "table",
        "inputs": fold_out + [f"{study}/old.csv"],
        "outputs": [f"{study}/tables/t.csv"],
        "params_hash": "abc",
        "code": provenance.file_hashes(["src/draw.py"], repo),
    }
    (study / "provenance" / "table.json").write_text(json.dumps(drawn))
    return repo, study, config, commit


def test_the_check_names_exactly_the_results_that_depend_on_a_changed_stage(tmp_path):
    """Change nothing: no job is stale. Change a config section: the jobs that copied it
    and the table drawn from one of them. Change a stage's code: its job and what is drawn
    from it. Change the drawing code: the table alone."""
    repo, study, config, _ = _toy_study(tmp_path)

    def stale():
        rows = provenance.staleness(study, repo, config)
        return {r["job"]: r["detail"] for r in rows if r["status"] == "stale"}

    assert stale() == {}
    config["scenes"]["ts"]["ml"]["epochs"] = 9
    assert stale() == {"fold/x": "config scenes.ts.ml", "table": "inputs of 1 stale jobs"}
    config["scenes"]["ts"]["ml"]["epochs"] = 8
    (repo / "src" / "a.py").write_text("A = 2\n")
    assert stale() == {"pod": "src/a.py"}  # nothing is drawn from it
    (repo / "src" / "a.py").write_text("A = 1\n")
    (repo / "src" / "b.py").write_text("B = 2\n")
    assert stale() == {"fold/x": "src/b.py", "table": "inputs of 1 stale jobs"}
    (repo / "src" / "b.py").write_text("B = 1\n")
    (repo / "src" / "draw.py").write_text("DRAW = 2\n")
    assert stale() == {"table": "src/draw.py"}
    rows = {r["job"]: r for r in provenance.staleness(study, repo, config)}
    assert rows["table"]["outputs"] == [f"{study}/tables/t.csv"]


def test_every_result_file_is_traced_to_the_compute_it_came_from(tmp_path):
    """A computed file: its job's commit and config hash; a drawn file: the drawing job,
    its parameters' hash and the commits of its sources, one of which wrote no record; a
    benchmark or record file: the job it times; anything else: unknown."""
    _, study, _, commit = _toy_study(tmp_path)
    files = [f"{study}/{f}" for f in ("fold/x.csv", "tables/t.csv", "benchmarks/pod.tsv")]
    files += [f"{study}/notes.txt"]
    rows = {Path(r["file"]).name: r for r in provenance.file_provenance(study, files)}
    assert rows["x.csv"]["kind"] == "compute" and rows["x.csv"]["job"] == "fold/x"
    assert rows["x.csv"]["commit"] == commit[:10]
    assert rows["t.csv"]["kind"] == "drawn" and rows["t.csv"]["job"] == "table"
    assert rows["t.csv"]["commit"] == f"{commit[:10]} 1 not recorded"
    assert rows["t.csv"]["config_hash"] == "abc"
    assert rows["pod.tsv"]["kind"] == "compute" and rows["pod.tsv"]["job"] == "pod"
    assert rows["notes.txt"]["kind"] == "unknown"
