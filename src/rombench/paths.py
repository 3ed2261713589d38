"""Where the study's files live: results/{study}/{scene}/... (docs/design.md, "Paths").

The contract files that one stage writes and others read are named here once, and the
workflow rules, ``all_outputs()``, ``.ci/run`` and the tests take them from here. A
path may hold Snakemake wildcards: ``snapshots(results, "{scene}")`` is the pattern of
every scene's snapshot file. Paths are strings, as Snakemake wants them.
"""

from __future__ import annotations


def study(study_name: str, root: str = "results") -> str:
    """The results folder of a study (the config's ``study`` key)."""
    return f"{root}/{study_name}"


def snapshots(results: str, scene_name: str) -> str:
    """The FOM's snapshots.h5 (:mod:`rombench.io.snapshots`): every method's input."""
    return f"{results}/{scene_name}/fom/snapshots.h5"


def family_snapshots(results: str) -> str:
    """The parametric immersed_wall family's runs gathered (the prediction study's input)."""
    return f"{results}/immersed_wall/family/snapshots.h5"


def prediction_snapshots(results: str, scene_name: str) -> str:
    """The runs a fluid scene's prediction study splits: immersed_wall's family, blasting's
    own runs."""
    return (
        family_snapshots(results)
        if scene_name == "immersed_wall"
        else snapshots(results, scene_name)
    )


def displacement_basis(results: str, scene_name: str) -> str:
    """The POD basis of a static scene's displacement snapshots (uncentred, as [GROM])."""
    return f"{results}/{scene_name}/pod/displacement_nomean.h5"


def fluid_pod(results: str, scene_name: str) -> str:
    """The singular values and POD costs of a fluid scene (its .csv beside it)."""
    return f"{results}/{scene_name}/pod/singular_values.h5"


def metrics(results: str, scene_name: str) -> str:
    """A scene's metrics.csv (:mod:`rombench.io.tables`): every method's rows."""
    return f"{results}/{scene_name}/metrics.csv"


def comparison_metrics(results: str, scene_name: str) -> str:
    """A static scene's fair-comparison metrics (the metrics.csv contract, ``cv_split``
    set), written by its comparison drawing job."""
    return f"{results}/{scene_name}/comparison/metrics.csv"


#: The methods that write metrics.csv rows (the last four in a static scene's comparison).
METHODS_WITH_METRICS = (
    "grom",
    "ml",
    "podml",
    "nirom",
    "pod_rbf",
    "pod_gpr",
    "pod_load",
    "pod_nearest",
    "galerkin",
)


def metrics_files(results: str, config: dict) -> list[str]:
    """The metrics.csv of every scene of ``config`` that runs a method, and the
    comparison's of every static scene with a POD, in the config's order: the headline's
    inputs."""
    out = []
    for name, scene_cfg in config["scenes"].items():
        if set(scene_cfg["methods"]) & set(METHODS_WITH_METRICS):
            out.append(metrics(results, name))
        if "comparison" in scene_cfg and "pod" in scene_cfg["methods"]:
            out.append(comparison_metrics(results, name))
    return out


def summary_part(results: str, scene_name: str) -> str:
    return f"{results}/{scene_name}/summary_part.md"


def summary(results: str) -> str:
    """The study's summary.md: the scenes' parts in the config's order."""
    return f"{results}/summary.md"


def headline_table(results: str) -> str:
    """The study's headline table (CSV; its Markdown twin beside it), in the README."""
    return f"{results}/tables/headline.csv"


def headline_figure(results: str) -> str:
    """The study's Pareto plot of every method (PNG; its PDF twin beside it)."""
    return f"{results}/figures/headline_pareto.png"


def comparison_table(results: str, scene_name: str) -> str:
    """A static scene's selected comparison table (its Markdown twin beside it)."""
    return f"{results}/{scene_name}/tables/comparison.csv"


def prediction_selected(results: str, scene_name: str) -> str:
    """A fluid scene's selected prediction table: each method's per-fold choices and errors."""
    return f"{results}/{scene_name}/tables/prediction_selected.csv"


def decision_inputs(results: str, config: dict) -> dict[str, str]:
    """The selected tables the decision table reads: ``static_{scene}`` (a static scene's
    comparison, as :func:`metrics_files` finds it) and ``fluid_{scene}`` (a fluid scene
    with a prediction study), in the config's order."""
    out = {}
    for name, scene_cfg in config["scenes"].items():
        if "comparison" in scene_cfg and "pod" in scene_cfg["methods"]:
            out[f"static_{name}"] = comparison_table(results, name)
        if "prediction" in scene_cfg["methods"]:
            out[f"fluid_{name}"] = prediction_selected(results, name)
    return out


def decision_table(results: str) -> str:
    """Which surrogate for which job (CSV; its Markdown twin beside it), in the README."""
    return f"{results}/tables/decision.csv"


def decision_figure(results: str) -> str:
    """The decision table's figure: per question the best of each kind against its cost."""
    return f"{results}/figures/decision.png"


def stage_times(results: str) -> str:
    return f"{results}/tables/stage_times.csv"


def provenance_table(results: str) -> str:
    """Per result file of the study, what made it (rombench.io.provenance.file_provenance)."""
    return f"{results}/provenance.csv"
