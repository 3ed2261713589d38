"""Every figure and table of the study, drawn from stored results only.

Each function here takes the ``inputs``, ``outputs`` and ``params`` of one drawing job as
plain dicts (file paths, config sections) and reads nothing else, so the same call serves
the job's own rule and ``snakemake figures`` (which redraws them all without running a
FOM or a model). The functions themselves live with their scenes; these are the adapters.
"""

from __future__ import annotations

from pathlib import Path

from rombench.io import atomic_write_text


def fluid_fields(inputs: dict, outputs: dict, params: dict) -> None:
    """FOM fields of a fluid scene at the paper's times ([NIROM] Figs. 3, 9, 10), and its
    energy budget per run."""
    from rombench.report.fluid import budget_figure, fields_figure

    fields_figure(
        inputs["snapshots"],
        list(params["times"]),
        outputs["png"],
        params["title"],
        params.get("run", 0),
        outputs.get("paraview"),
    )
    budget_figure(inputs["snapshots"], outputs["budget"], params["budget_title"])


def nirom_report(inputs: dict, outputs: dict, params: dict) -> None:
    """[NIROM] figures, Tables 1-4, metrics and the scene's part of summary.md."""
    from rombench.report.nirom import report

    report(params["scene"], params["name"], inputs, outputs)


def grom_report(inputs: dict, outputs: dict, params: dict) -> None:
    """[GROM] Figs. 6-8, Tables 1-2, metrics and the scene's part of summary.md."""
    from rombench.report.grom import report

    report(params["scene"], params["study"], inputs, outputs)


def comparison_report(inputs: dict, outputs: dict, params: dict) -> None:
    """The fair comparison's tables and Pareto figures (rombench.report.comparison)."""
    from rombench.report.comparison import report

    report(params["name"], params["scene"], inputs, outputs)


def prediction_report(inputs: dict, outputs: dict, params: dict) -> None:
    """A fluid scene's prediction tables and figures (rombench.report.prediction)."""
    from rombench.report.prediction import report

    report(params["name"], inputs, outputs, params.get("figure_run"))


def mesh_convergence(inputs: dict, outputs: dict, params: dict) -> None:
    """[GROM] Fig. 2 and its table from the stored mesh-convergence runs."""
    from rombench.report.grom import mesh_convergence

    mesh_convergence(params["scene"], list(inputs["runs"]), outputs["csv"], outputs["png"])


def nodal_error(inputs: dict, outputs: dict, params: dict) -> None:
    """[GROM] Fig. 9 from the stored nodal-error fields."""
    from rombench.report.grom import fig9

    fig9(inputs["fields"], outputs["fig9"])


def stability(inputs: dict, outputs: dict, params: dict) -> None:
    """The stability verdict table and figures from the stored measurements."""
    from rombench.report.stability import stability_report

    stability_report(list(inputs["measured"]), outputs)


def summary(inputs: dict, outputs: dict, params: dict) -> None:
    """summary.md: the scenes' parts, in the config's order."""
    text = f"# rombench study `{params['study']}`: summary\n\n" + "\n".join(
        Path(p).read_text(encoding="utf-8") for p in inputs["parts"]
    )
    atomic_write_text(outputs["summary"], text)


def headline(inputs: dict, outputs: dict, params: dict) -> None:
    """The headline table and Pareto plot of every method from the scenes' metrics.csv."""
    from rombench.report.headline import write_headline

    write_headline(list(inputs["metrics"]), outputs["table"], outputs["png"])


def decision(inputs: dict, outputs: dict, params: dict) -> None:
    """Which surrogate for which job: the decision table and figure (rombench.report.
    decision) from the static comparisons' and fluid prediction studies' selected tables."""
    from rombench.report.decision import write_decision

    write_decision(inputs, outputs["table"], outputs["png"])


def _provenance_columns(record: dict | None) -> dict:
    """The stage-times columns of a job's provenance record."""
    if record is None:
        return {"date": "not recorded", "commit": "", "machine": "", "threads": ""}
    commit = (record.get("git_commit") or "unknown")[:10]
    if record.get("tree") == "modified":
        commit += "+modified"
    return {
        "date": record["started"][:10],
        "commit": commit,
        "machine": record.get("machine", ""),
        "threads": record.get("threads", ""),
    }


def stage_times(inputs: dict, outputs: dict, params: dict) -> None:
    """How long every job took: one row per benchmark file (Snakemake's ``benchmark:``
    directive) under ``params["benchmarks"]``, wall and CPU seconds and peak memory, with
    the job's provenance record beside it (rombench.io.provenance: the day it ran, the
    commit, ``+modified`` where its tree had uncommitted changes, the machine and its
    threads; ``not recorded`` for a job run before the records existed)."""
    import pandas as pd

    from rombench.io.files import read_benchmark
    from rombench.io.provenance import read_job_record
    from rombench.report.tables import write_table

    root = Path(params["benchmarks"])
    rows = []
    for f in sorted(root.rglob("*.tsv")):
        job = f.relative_to(root).with_suffix("")
        record = read_job_record(root.parent / "provenance" / job.with_suffix(".json"))
        rows.append({"job": job.as_posix()} | read_benchmark(f) | _provenance_columns(record))
    if not rows:
        raise FileNotFoundError(f"no benchmark files under {root}")
    table = pd.DataFrame(rows)
    total = {
        "job": "total (time: sum over jobs; memory: the largest)",
        "wall_s": table.wall_s.sum(),
        "cpu_s": table.cpu_s.sum(),
        "max_rss_mb": table.max_rss_mb.max(),
    } | {"date": "", "commit": "", "machine": "", "threads": ""}
    write_table(
        pd.concat([table, pd.DataFrame([total])], ignore_index=True).round(2), outputs["table"]
    )


def provenance(inputs: dict, outputs: dict, params: dict) -> None:
    """Per result file of the study (those git would commit), the job that wrote it and
    the commit, date, machine, threads and config hash of the compute it came from
    (rombench.io.provenance.file_provenance)."""
    import pandas as pd

    from rombench.io.provenance import file_provenance, study_files

    study = Path(outputs["table"]).parent  # provenance.csv lies at the study's root
    files = sorted(set(study_files(study)) | {str(Path(outputs["table"]))})
    table = pd.DataFrame(file_provenance(study, files)).fillna("")
    atomic_write_text(outputs["table"], table.to_csv(index=False))


def draw(job: dict) -> None:
    """Run one drawing job ``{"draw": name, "input": ..., "output": ..., "params": ...}``
    (``name`` a function of this module), after checking its stored inputs exist; with a
    ``"record"`` path, its provenance record is written there
    (rombench.io.provenance.write_drawing_record)."""
    missing = [
        str(p)
        for v in job["input"].values()
        for p in ([v] if isinstance(v, str) else v)
        if not Path(p).exists()
    ]
    if missing:
        raise FileNotFoundError(
            f"figure job {job['draw']!r}: stored result(s) missing, run the study first: "
            + ", ".join(missing)
        )
    from rombench.io.provenance import write_drawing_record  # here: not a drawing's code

    write_drawing_record(job)  # first: its content does not depend on the drawing
    DRAW[job["draw"]](dict(job["input"]), dict(job["output"]), dict(job["params"]))


#: The drawing jobs by name.
DRAW = {
    f.__name__: f
    for f in (
        fluid_fields,
        nirom_report,
        grom_report,
        comparison_report,
        prediction_report,
        mesh_convergence,
        nodal_error,
        stability,
        summary,
        headline,
        decision,
        stage_times,
        provenance,
    )
}
