"""The study's headline: one table and one Pareto plot across every method of every scene,
from the scenes' metrics.csv files alone (the README shows both; a test checks the README's
table is this module's output for results/paper).

Each row is a method's error on a scene, with what it cost and, plainly,
whether the model saw the answer: *reconstructs* (the G-ROM forms its load from the FOM's
own solution and tangent; a NIROM case trained on the run it rolls out) or *predicts* (an
ML or POD-ML fold model on the snapshots it did not see; NIROM case 2c on an unseen
explosive pressure). Outside the comparison a row is the method's lowest error (the
papers' own figures: the Table 2 sweep, the NIROM cases). A static scene's fair comparison
adds a row per method and split, its ``selected`` rows: E over every test row, each
predicted by the fold model that held it out, of the configuration that fold chose on its
training rows (rombench.report.comparison); ranked by that E, the measure the comparison
ranks by, so the table says which surrogate wins where: on shuffled folds, an unseen
parameter set, loads beyond the trained ones. Of a method's several selected units the
headline shows the one the study tunes most carefully, fixed before any result: the
converged recipe's networks, the unreduced POD-Galerkin ROM (its ECSW variants, cost points
of the same ROM, are in the comparison's tables).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from rombench import io
from rombench.io.tables import read_metrics
from rombench.report.comparison import network_parts
from rombench.report.plots import plt, save_figure
from rombench.report.tables import markdown

#: The error measure of each method's headline row: the median over snapshots of the
#: relative L2 error on the static scene (comparable across splits of different size, which
#: E_total = sqrt(sum e_i) is not), E_total of the pressure over a run's levels for the NIROM.
MEASURE = {
    "grom": "rel_l2_median",
    "ml": "rel_l2_median",
    "podml": "rel_l2_median",
    "pod_rbf": "rel_l2_median",
    "pod_gpr": "rel_l2_median",
    "galerkin": "rel_l2_median",
    "pod_load": "rel_l2_median",
    "pod_nearest": "rel_l2_median",
    "nirom": "E_total_pressure",
}
LABEL = {
    "grom": "G-ROM",
    "ml": "ML",
    "podml": "POD-ML",
    "pod_rbf": "POD-RBF",
    "pod_gpr": "POD-GPR",
    "galerkin": "POD-Galerkin",
    "pod_load": "POD-load",
    "pod_nearest": "POD-nearest",
    "nirom": "NIROM",
}
#: What a comparison split asks of a model.
SPLIT_TASK = {
    "kfold": "predicts (kfold: shuffled folds, interpolation)",
    "leave_one_set_out": "predicts (leave_one_set_out: an unseen parameter set)",
    "pressure_extrapolation": "predicts (pressure_extrapolation: loads above the trained)",
}


def _task(method: str, split: str, cv_split: str = "") -> str:
    if method == "grom":
        return "reconstructs (load from the FOM solution)"
    if split == "selected":
        return SPLIT_TASK.get(cv_split, f"predicts ({cv_split})")
    if split == "heldout":
        return "predicts (unseen snapshots)" if method != "nirom" else "predicts (unseen run)"
    return "reconstructs (trained on the run)"


def _configuration(r) -> str:
    l = f"l={int(r.basis_size)}"
    if r.method == "nirom":
        return f"case {r.variant}, {l}"
    if r.method == "grom":
        return f"{l}, {r.variant} load"
    if r.method in ("ml", "podml") and r.variant:  # the comparison's: "{arch} {recipe}"
        width, depth, recipe = network_parts(r.variant)
        network = f"{width}x{depth}, {recipe} recipe"
        return network if r.method == "ml" else f"{l}, {network}"
    if r.method == "ml":
        return f"{int(r.width)}x{int(r.depth)}"
    return f"{l}, {r.variant}" if r.variant else l


#: The comparison's error measure, over a split's test rows: what it ranks by.
COMPARISON_MEASURE = "E_total"


def _headline_units(sel: pd.DataFrame) -> pd.DataFrame:
    """Of the comparison's selected rows, one per (scene, split, method): the converged
    recipe's networks where present, the unreduced POD-Galerkin ROM where present."""
    recipe = [
        v.split(" ")[-1] if m in ("ml", "podml") else "" for m, v in zip(sel.method, sel.variant)
    ]
    sel = sel.assign(recipe=recipe)
    keep = []
    for _, g in sel.groupby(["scene", "cv_split", "method"], sort=False):
        if g.method.iloc[0] in ("ml", "podml") and (g.recipe == "converged").any():
            g = g[g.recipe == "converged"]
        if g.method.iloc[0] == "galerkin" and (g.variant == "unreduced").any():
            g = g[g.variant == "unreduced"]
        if len(g) != 1:
            raise ValueError(
                f"headline: {len(g)} selected rows for {g.iloc[0][['method', 'cv_split']].to_dict()}"
            )
        keep.append(g)
    return pd.concat(keep).drop(columns="recipe") if keep else sel.drop(columns="recipe")


def _models(m: pd.DataFrame) -> pd.DataFrame:
    """One row per model (fold models averaged) of the headline measure: G-ROM with the
    consistent load, ML and POD-ML on their held-out folds, NIROM cases as they ran, and
    the comparison's selected models over their split (its ``selected`` rows)."""
    unknown = sorted(set(m.method) - set(MEASURE))
    if unknown:
        raise ValueError(f"headline: no error measure for the method(s) {unknown} (MEASURE)")
    m = m.assign(variant=m.variant.fillna(""), cv_split=m.cv_split.fillna(""))
    selected = m[(m.split == "selected") & (m.error_kind == COMPARISON_MEASURE)]
    m = m[m.error_kind == m.method.map(MEASURE)]
    m = m[~((m.method == "grom") & (m.variant != "consistent"))]
    # the comparison's rows (a variant naming kernel, sharing or recipe): only its
    # selected rows, the others are candidates
    comparison = m.method.isin(["pod_rbf", "pod_gpr", "galerkin", "pod_load", "pod_nearest"]) | (
        m.method.isin(["ml", "podml"]) & (m.variant != "")
    )
    m = pd.concat([m[~comparison & (m.split != "selected")], _headline_units(selected)])
    m = m[~(m.method.isin(["ml", "podml"]) & ~m.split.isin(["heldout", "selected"]))]
    keys = [
        "scene",
        "method",
        "variant",
        "basis_size",
        "width",
        "depth",
        "split",
        "cv_split",
        "error_kind",
        "online_kind",
    ]
    return m.groupby(keys, as_index=False, sort=False).agg(
        error=("error", "mean"),
        online_s=("online_s", "mean"),
        offline_s=("offline_s", "mean"),
        threads=("threads", "max"),
    )


def headline_table(metrics: list[pd.DataFrame]) -> pd.DataFrame:
    """The lowest-error model of every method on every scene (of every NIROM case)."""
    models = _models(pd.concat(metrics, ignore_index=True))
    # a row per NIROM case and per comparison split
    models["case"] = models.variant.where(models.method == "nirom", "")
    models["case"] = models.case.where(models.split != "selected", models.cv_split)
    rows = []
    for _, block in models.groupby(["scene", "split", "case"], sort=False):
        best = [g.loc[g.error.idxmin()] for _, g in block.groupby("method", sort=False)]
        if block.split.iloc[0] == "selected":  # a comparison split: its winner first
            best.sort(key=lambda r: r.error)
        rows += [
            {
                "scene": r.scene,
                "method": LABEL[r.method],
                "configuration": _configuration(r),
                "task": _task(r.method, r.split, r.cv_split),
                "error_measure": r.error_kind,
                "error": float(r.error),
                "online_cpu_s": float(r.online_s),
                "online_per": r.online_kind,
                "offline_cpu_s": float(r.offline_s),
            }
            for r in best
        ]
    return pd.DataFrame(rows)


def pareto_figure(metrics: list[pd.DataFrame], path) -> None:
    """Error against online CPU time of every model: open markers reconstruct, filled ones
    predict; the static scene left, the fluid scenes right."""
    models = _models(pd.concat(metrics, ignore_index=True))
    cv = models.split == "selected"
    static = models[(models.method != "nirom") & ~cv]
    fluid = models[models.method == "nirom"]
    panels = [
        (static, "static scenes: median relative L2 error per snapshot"),
        (models[cv], "the fair comparison: each method as chosen in the folds"),
        (fluid, "fluid scenes: E_total of the pressure over the run"),
    ]
    panels = [(d, t) for d, t in panels if len(d)]
    fig, axes = plt.subplots(
        1, len(panels), figsize=(6.2 * len(panels), 4.4), layout="constrained", squeeze=False
    )
    for ax, (data, title) in zip(axes[0], panels, strict=True):
        if (data.split == "selected").all():
            _comparison_panel(ax, data)
            ax.set_title(title, fontsize=10)
            continue
        for (scene, method, variant), g in data.groupby(["scene", "method", "variant"]):
            g = g.sort_values("online_s")
            predicts = bool((g.split == "heldout").all()) and method != "grom"
            case = f" {variant}" if method == "nirom" else ""
            task = "predicts" if predicts else "reconstructs"
            label = f"{scene}: {LABEL[method]}{case} ({task})"
            style = "-" if method in ("grom", "podml", "nirom") else "none"
            ax.loglog(
                g.online_s,
                g.error,
                marker="o",
                ls=style,
                ms=5,
                label=label,
                mfc=None if predicts else "none",
            )
        ax.set_xlabel("online CPU time (s, one thread; per snapshot or per time level)")
        ax.set_ylabel("error")
        ax.set_title(title, fontsize=10)
        ax.grid(alpha=0.3, which="both")
        ax.legend(fontsize=7)
    fig.suptitle(
        "rombench: error against online cost (filled: predicts unseen inputs; "
        "open: reconstructs what the model saw)",
        fontsize=10,
    )
    save_figure(fig, path)


def _comparison_panel(ax, data: pd.DataFrame) -> None:
    """Each method's selected configuration per comparison split: colour the method,
    marker the split (every point predicts)."""
    markers = dict(zip(SPLIT_TASK, "o^s"))
    colors = {m: plt.get_cmap("tab10")(i) for i, m in enumerate(LABEL)}
    for (scene, split, method), g in data.groupby(["scene", "cv_split", "method"], sort=False):
        r = g.loc[g.error.idxmin()]
        ax.loglog(r.online_s, r.error, markers.get(split, "D"), c=colors[method], ms=7)
    for method in data.method.unique():
        ax.plot([], [], "o", c=colors[method], label=LABEL[method])
    for split in data.cv_split.unique():
        ax.plot([], [], markers.get(split, "D"), c="grey", mfc="none", label=split)
    ax.set_xlabel("online CPU time per snapshot (s, one thread)")
    ax.set_ylabel("E over the split's test rows (selected in the folds)")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=7)


def write_headline(
    metrics_files: list[str | Path], table_csv: str | Path, figure: str | Path
) -> str:
    """The headline table (CSV and its Markdown twin) and the Pareto figure from the scenes'
    metrics.csv files; returns the Markdown."""
    metrics = [read_metrics(f) for f in metrics_files]
    table = headline_table(metrics)
    if not np.all(np.isfinite(table[["error", "online_cpu_s", "offline_cpu_s"]].to_numpy())):
        raise ValueError(f"{metrics_files}: a headline row has a non-finite error or time")
    md = markdown(table)
    io.atomic_write_text(table_csv, table.to_csv(index=False))
    io.atomic_write_text(Path(table_csv).with_suffix(".md"), md)
    pareto_figure(metrics, figure)
    return md
