"""Which surrogate for which job: the README's decision table and its figure.

One row per question a user asks of a surrogate, i.e. per split (and fold kind) of a
scene's study: the static comparison's splits (``tables/comparison.csv`` of a static
scene, rombench.report.comparison) and the fluid prediction study's (``tables/
prediction_selected.csv``, rombench.report.prediction). Every number is a selected one:
each method's configuration chosen inside the folds, scored on the held-out rows or runs.
Per row: the winner (least error among the predictors), the best method of another kind
(an intrusive ROM, POD + interpolation, a network, a NIROM map, a baseline), and the
projection floor of the basis (a bound: it needs the answer). The figure draws, per
question, the best method of each kind against its online CPU, with the floor as a line.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from rombench import io
from rombench.report.plots import figure_legend, plt, save_figure
from rombench.report.prediction import LABELS as FLUID_LABELS

#: The question a split asks, per (split, fold kind); a static split has one kind.
QUESTIONS = {
    ("kfold", ""): "a snapshot between trained ones",
    ("leave_one_set_out", ""): "an unseen material (a fibre set, all its pressures)",
    ("pressure_extrapolation", ""): "pressures above the trained ones",
    ("leave_one_run_out", "interpolation"): "an unseen run inside the family's range",
    ("leave_one_run_out", "extrapolation"): "an unseen run at an end of the family's range",
    ("nirom_case", "interpolation"): "[NIROM] case 2c: an unseen run from its four",
    ("time_extrapolation", "extrapolation"): "beyond the training window in time",
}
MEASURES = {"static": "E over the test rows", "fluid": "final pressure error, fold mean"}
COLUMNS = [
    "scene",
    "split",
    "kind",
    "question",
    "measure",
    "winner",
    "winner_kind",
    "winner_error",
    "winner_online_ms",
    "other",
    "other_kind",
    "other_error",
    "other_online_ms",
    "floor",
]


def static_kind(label: str) -> str | None:
    """The kind of a static comparison row by its label (None: not a predictor)."""
    if label.startswith(("POD projection", "G-ROM (reconstructs")):
        return None
    if label.startswith("POD-Galerkin"):
        return "intrusive ROM"
    if label.startswith(("ML", "POD-ML")):
        return "network"
    return "POD + interpolation"


def fluid_kind(method: str) -> str | None:
    """The kind of a fluid prediction method (None: the projection floor)."""
    if method == "projection_floor":
        return None
    if method.startswith("map"):
        return "NIROM map"
    if method == "pod_ml":
        return "network"
    if method in ("nearest_run", "persistence"):
        return "baseline"
    return "interpolation in mu"


def _ms(value) -> float:
    try:
        return float(value)
    except (TypeError, ValueError):
        return np.nan


def static_candidates(scene: str, table: pd.DataFrame) -> pd.DataFrame:
    """A static scene's selected rows as (scene, split, kind, method, kind of method,
    error, online ms, floor)."""
    rows = []
    for r in table.itertuples(index=False):
        label, split = r[table.columns.get_loc("method")], r[table.columns.get_loc("split")]
        e = float(r[table.columns.get_loc("E")])
        online = _ms(r[table.columns.get_loc("online CPU ms per snapshot")])
        rows.append((scene, split, "", label, static_kind(label), e, online))
    return pd.DataFrame(
        rows, columns=["scene", "split", "kind", "method", "family", "error", "online_ms"]
    ).assign(floor=lambda t: t["method"].str.startswith("POD projection"))


def fluid_candidates(scene: str, table: pd.DataFrame) -> pd.DataFrame:
    """A fluid scene's selected rows in the same form (online per level)."""
    t = pd.DataFrame(
        {
            "scene": scene,
            "split": table["split"],
            "kind": table["kind"],
            "method": [FLUID_LABELS.get(m, m) for m in table["method"]],
            "family": [fluid_kind(m) for m in table["method"]],
            "error": table["error_final_pressure"].astype(float),
            "online_ms": 1e3 * table["online_s"].astype(float),
        }
    )
    return t.assign(floor=table["method"].eq("projection_floor").to_numpy())


def decision_table(candidates: pd.DataFrame) -> pd.DataFrame:
    """One row per (scene, split, kind): winner, best of another kind, floor."""
    rows = []
    for (scene, split, kind), g in candidates.groupby(["scene", "split", "kind"], sort=False):
        floor = g.loc[g["floor"], "error"]
        p = g[g["family"].notna() & np.isfinite(g["error"])].sort_values("error", kind="stable")
        if p.empty:
            continue
        win = p.iloc[0]
        rest = p[p["family"] != win["family"]]
        other = rest.iloc[0] if len(rest) else None
        fluid = kind != ""
        rows.append(
            {
                "scene": scene,
                "split": split,
                "kind": kind,
                "question": QUESTIONS.get((split, kind), f"{split}, {kind}".strip(", ")),
                "measure": MEASURES["fluid" if fluid else "static"],
                "winner": win["method"],
                "winner_kind": win["family"],
                "winner_error": win["error"],
                "winner_online_ms": win["online_ms"],
                "other": None if other is None else other["method"],
                "other_kind": None if other is None else other["family"],
                "other_error": np.nan if other is None else other["error"],
                "other_online_ms": np.nan if other is None else other["online_ms"],
                "floor": float(floor.min()) if len(floor) else np.nan,
            }
        )
    t = pd.DataFrame(rows, columns=COLUMNS)
    order = {q: i for i, q in enumerate(QUESTIONS)}
    t["_order"] = [order.get((r.split, r.kind), len(order)) for r in t.itertuples()]
    scenes = {s: i for i, s in enumerate(dict.fromkeys(t["scene"]))}
    t["_scene"] = t["scene"].map(scenes)
    return t.sort_values(["_scene", "_order"], kind="stable").drop(columns=["_scene", "_order"])


def _g(x) -> str:
    """Two significant digits, without an exponent from 0.001 up."""
    if x is None or (isinstance(x, float) and np.isnan(x)):
        return "-"
    return f"{x:.0f}" if abs(x) >= 10 else f"{x:.2g}"


def markdown(table: pd.DataFrame) -> str:
    lines = [
        "| question (scene, split) | use | error | online ms | best of another kind: error, online ms | projection floor |",
        "|---|---|---|---|---|---|",
    ]
    for r in table.itertuples():
        per = "level" if r.kind else "snapshot"
        other = (
            "-"
            if r.other is None
            else (f"{r.other} ({r.other_kind}): {_g(r.other_error)}, {_g(r.other_online_ms)}")
        )
        split = f"{r.split}, {r.kind}" if r.kind else r.split
        lines.append(
            f"| {r.question} ({r.scene}, `{split}`) | {r.winner} ({r.winner_kind}) "
            f"| {_g(r.winner_error)} | {_g(r.winner_online_ms)} per {per} | {other} "
            f"| {_g(r.floor)} |"
        )
    lines += [
        "",
        (
            "Error: E = sqrt(sum_i e_i) over a static split's test rows; the final pressure "
            "error on a fluid split, mean over its folds. Every configuration chosen inside "
            "the folds. The projection floor of the POD basis needs the answer: a bound for "
            "every method in that basis (the FOM fields interpolated in mu are not in it)."
        ),
        "",
    ]
    return "\n".join(lines)


def figure(candidates: pd.DataFrame, path) -> None:
    """Per question, the best method of each kind: error against online CPU (a method of
    no measurable online cost, holding the last level, is left out of the log axis), the
    projection floor as a dashed line."""
    groups = list(candidates.groupby(["scene", "split", "kind"], sort=False))
    n = len(groups)
    cols = min(3, n)
    fig, axes = plt.subplots(
        -(-n // cols), cols, figsize=(4.6 * cols, 3.6 * -(-n // cols)), squeeze=False
    )
    colours = {
        "intrusive ROM": "C3",
        "POD + interpolation": "C0",
        "network": "C2",
        "NIROM map": "C1",
        "interpolation in mu": "C0",
        "baseline": "C7",
    }
    for ax, ((scene, split, kind), g) in zip(axes.flat, groups):
        p = g[g["family"].notna() & np.isfinite(g["error"]) & (g["online_ms"] > 0)]
        best = p.sort_values("error").groupby("family", sort=False).head(1)
        for r in best.itertuples():
            ax.loglog(r.online_ms, r.error, "o", color=colours.get(r.family, "k"), label=r.family)
            ax.annotate(
                r.method,
                (r.online_ms, r.error),
                fontsize=6,
                xytext=(3, 3),
                textcoords="offset points",
            )
        floor = g.loc[g["floor"], "error"]
        if len(floor):
            ax.axhline(floor.min(), color="k", ls="--", lw=0.8, label="projection floor")
        if len(best):  # room for the labels to the right of the points
            ax.set_xlim(best["online_ms"].min() / 3, best["online_ms"].max() * 30)
        title = QUESTIONS.get((split, kind), split)
        ax.set_title(f"{scene}: {title}", fontsize=8)
        ax.set(xlabel=f"online CPU ms per {'level' if kind else 'snapshot'}", ylabel="error")
        ax.grid(alpha=0.3)
    for ax in list(axes.flat)[n:]:
        ax.axis("off")
    figure_legend(fig, axes.flat)
    fig.tight_layout()
    save_figure(fig, path)


def read_candidates(inputs: dict) -> pd.DataFrame:
    """Every selected row of ``inputs`` (rombench.paths.decision_inputs: ``static_{scene}``
    -> its comparison.csv, ``fluid_{scene}`` -> its prediction_selected.csv)."""
    parts = []
    for key, path in inputs.items():
        kind, scene = key.split("_", 1)
        read = {"static": static_candidates, "fluid": fluid_candidates}.get(kind)
        if read is None:
            raise ValueError(f"decision table: input {key!r} is neither static_* nor fluid_*")
        parts.append(read(scene, pd.read_csv(path)))
    if not parts:
        raise ValueError("decision table: no comparison or prediction table given")
    return pd.concat(parts, ignore_index=True)


def write_decision(inputs: dict, table_csv, figure_path) -> str:
    """The decision table (CSV and Markdown twin) and figure from ``inputs``
    (:func:`read_candidates`); returns the Markdown."""
    candidates = read_candidates(inputs)
    table = decision_table(candidates)
    if not np.isfinite(table["winner_error"].to_numpy(float)).all():
        raise ValueError("decision table: a winner without a finite error")
    md = markdown(table)
    io.atomic_write_text(table_csv, table.to_csv(index=False))
    io.atomic_write_text(Path(table_csv).with_suffix(".md"), md)
    figure(candidates, figure_path)
    return md
