"""The prediction study of a fluid scene: tables and figures from its fold results.

Reads every fold's rows (``prediction/{split}/fold{k}.csv``, :mod:`rombench.stages.
prediction`) and per-level errors (the ``.h5`` beside it), and writes:

- ``tables/comparison.{csv,md}``: per split, fold kind (interpolation, extrapolation),
  method, transform and basis size, the fold-averaged errors (final-time and time-mean
  pressure error, time-mean velocity error), how many folds completed, and the online and
  offline CPU; the Markdown keeps each method's best configuration;
- ``figures/prediction_error_time.png``: the pressure error against time of each method's
  best configuration, median over the folds of a kind;
- ``figures/prediction_error_modes.png``: final pressure error against basis size;
- ``figures/prediction_pareto.png``: final pressure error against online CPU per level,
  every configuration, with the FOM's CPU per level;
- ``figures/prediction_nearest_centre.png``: the maps' nearest-centre distance of each
  state fed to ``f``, in units of sigma (a lookup table shows as many sigma).
"""

from __future__ import annotations

import textwrap
from pathlib import Path

import numpy as np
import pandas as pd

from rombench import io
from rombench.io.tables import PREDICTION_NAN_SERIES
from rombench.report.plots import plt, save_figure

GROUP = ["split", "kind", "method", "transform", "basis_size"]
LABELS = {
    "map_paper": "[NIROM] map, paper sigma",
    "map": "map, Rippa sigma + linear tail",
    "map_rollout": "map, sigma and ridge by training roll-outs + linear tail",
    "map_parametric": "parametric map f(x, mu), as map_rollout",
    "pod_i_linear": "POD-I, linear in mu",
    "pod_i_gpr": "POD-I, GPR in mu",
    "pod_ml": "POD-ML in (t, mu)",
    "nearest_run": "nearest training run",
    "field_interpolation": "FOM fields, linear in mu",
    "persistence": "last training level held",
    "projection_floor": "projection floor (bound)",
}
#: One colour per method in every figure (the line style tells the transform).
COLOURS = {m: f"C{i}" for i, m in enumerate(LABELS)} | {"projection_floor": "black"}
#: Methods that are not predictors: never picked as the best of a split.
BOUNDS = ("projection_floor",)


def read_folds(paths: list[str | Path]) -> pd.DataFrame:
    tables = [pd.read_csv(p) for p in paths]
    if not tables:
        raise ValueError("prediction report: no fold results given")
    return pd.concat(tables, ignore_index=True)


def summarise(rows: pd.DataFrame) -> pd.DataFrame:
    """Fold-averaged measures per configuration; ``completed`` counts folds whose
    prediction reached the last level (status ok or extrapolates)."""
    rows = rows.copy()
    for column in ("nearest_median", "online_s", "offline_s"):  # absent without maps
        if column not in rows:
            rows[column] = np.nan
    rows["completed"] = rows["status"].isin(["ok", "extrapolates"])
    out = (
        rows.groupby(GROUP, dropna=False)
        .agg(
            folds=("fold", "size"),
            completed=("completed", "sum"),
            error_final_pressure=("error_final_pressure", "mean"),
            error_final_pressure_max=("error_final_pressure", "max"),
            error_mean_pressure=("error_mean_pressure", "mean"),
            error_mean_velocity=("error_mean_velocity", "mean"),
            online_s=("online_s", "median"),
            offline_s=("offline_s", "median"),
            fom_cpu_s_per_level=("fom_cpu_s_per_level", "median"),
            nearest_median=("nearest_median", "median"),
            statuses=("status", lambda s: ", ".join(sorted(set(s)))),
        )
        .reset_index()
    )
    # a configuration that did not complete every fold has no fold-averaged final error
    out.loc[
        out["completed"] < out["folds"], ["error_final_pressure", "error_final_pressure_max"]
    ] = np.nan
    return out


def best(table: pd.DataFrame) -> pd.DataFrame:
    """Each method's configuration with the least fold-averaged final pressure error per
    split and kind (an oracle: chosen on the held-out runs, a bound, labelled so in the
    Markdown) (a method none of whose configurations completed keeps its least
    time-mean error, flagged by its statuses)."""
    t = table.copy()
    t["_key"] = t["error_final_pressure"].fillna(np.inf)
    t["_key2"] = t["error_mean_pressure"].fillna(np.inf)
    t = t.sort_values(["_key", "_key2"])
    return (
        t.groupby(["split", "kind", "method"], sort=False)
        .head(1)
        .drop(columns=["_key", "_key2"])
        .sort_values(["split", "kind", "error_final_pressure"])
    )


def _g(x) -> str:
    return "-" if pd.isna(x) else f"{x:.3g}"


def markdown(chosen: pd.DataFrame, scene: str) -> str:
    lines = [f"## {scene}: prediction on held-out runs and times", ""]
    for (split, kind), part in chosen.groupby(["split", "kind"], sort=False):
        lines += [
            f"### {split}, {kind} folds",
            "",
            "| method | transform | l | folds completed | final e_p (mean, max) | mean e_p "
            + "| mean e_u | online CPU per level (s) | statuses |",
            "|---|---|---|---|---|---|---|---|---|",
        ]
        for r in part.itertuples():
            lines.append(
                f"| {LABELS.get(r.method, r.method)} | {r.transform} | {r.basis_size or '-'} | "
                f"{r.completed}/{r.folds} | {_g(r.error_final_pressure)}, "
                f"{_g(r.error_final_pressure_max)} | {_g(r.error_mean_pressure)} | "
                f"{_g(r.error_mean_velocity)} | {_g(r.online_s)} | {r.statuses} |"
            )
        fom = part["fom_cpu_s_per_level"].median()
        lines += ["", f"FOM: {_g(fom)} s CPU per level (median over the folds' runs).", ""]
    lines += [
        (
            "e_p, e_u: relative 2-norm error of pressure and velocity at a level; final: the "
            "last level (a configuration that did not reach it on every fold has none); mean: "
            "over the predicted levels. The projection floor needs the answer: a bound, not a "
            "predictor. Each method's configuration here (transform, basis size) is the one "
            "of least held-out error: an oracle, chosen on the runs it is scored on, so every "
            "row is a bound on what that method reaches when it must choose without them "
            "(the static comparison chooses inside the folds; this study does not yet)."
        ),
        "",
    ]
    return "\n".join(lines)


def _curves(h5s: dict, rows: pd.DataFrame, config, what: str) -> np.ndarray | None:
    """Median over the folds of ``config``'s split and kind of one per-level series."""
    key = f"{config.method}/{config.transform}/{int(config.basis_size)}/{what}"
    sel = rows[(rows.split == config.split) & (rows.kind == config.kind)]
    series = []
    for fold in sorted(set(sel.fold)):
        data = h5s.get((config.split, fold))
        if data is not None and key in data:
            series.append(data[key])
    if not series:
        return None
    n = max(s.size for s in series)
    padded = np.full((len(series), n), np.nan)
    for i, s in enumerate(series):
        padded[i, : s.size] = s
    with np.errstate(all="ignore"):
        return np.nanmedian(padded, axis=0)


def _panels(groups: list, draw, path, xlabel: str, ylabel: str) -> None:
    """One panel per (split, kind) group, ``draw(ax, split, kind, part)`` filling each."""
    fig, axes = plt.subplots(1, len(groups), figsize=(5 * len(groups), 3.8), squeeze=False)
    for ax, ((split, kind), part) in zip(axes[0], groups):
        draw(ax, split, kind, part)
        ax.set(title=f"{split}, {kind}", xlabel=xlabel, ylabel=ylabel)
        ax.grid(alpha=0.3)
    legend = {}
    for ax in axes[0]:
        for h, lab in zip(*ax.get_legend_handles_labels()):
            legend.setdefault(lab, h)
    fig.legend(
        legend.values(),
        legend.keys(),
        loc="lower center",
        ncol=3,
        fontsize=7,
        bbox_to_anchor=(0.5, -0.02 - 0.035 * ((len(legend) + 2) // 3)),
    )
    fig.tight_layout()
    save_figure(fig, path)


def figures(rows, table, chosen, h5s, outputs) -> None:
    groups = list(chosen.groupby(["split", "kind"], sort=False))
    time = next(iter(h5s.values()))["time"]
    name = lambda m: LABELS.get(m, m)
    of = lambda t, split, kind: t[(t.split == split) & (t.kind == kind)]

    def error_time(ax, split, kind, part):
        for r in part.itertuples():
            c = _curves(h5s, rows, r, "error_pressure")
            if c is not None:
                ax.semilogy(
                    time[: c.size],
                    c,
                    ls="--" if r.method in BOUNDS else "-",
                    color=COLOURS.get(r.method),
                    label=name(r.method),
                )

    def error_modes(ax, split, kind, part):
        sub = of(table, split, kind)
        for (method, tf), g in sub[sub.basis_size > 0].groupby(["method", "transform"]):
            g = g.sort_values("basis_size")
            ax.semilogy(
                g.basis_size,
                g["error_final_pressure"],
                marker="o",
                ls="-" if tf == "none" else ":",
                color=COLOURS.get(method),
                label=f"{name(method)} ({tf})",
            )
        for method, g in sub[sub.basis_size == 0].groupby("method"):
            ax.axhline(
                g["error_final_pressure"].iloc[0],
                color="k",
                lw=0.8,
                ls="--" if method == "nearest_run" else "-.",
                label=name(method),
            )

    def pareto(ax, split, kind, part):
        sub = of(table, split, kind)
        for method, g in sub[~sub.method.isin(BOUNDS)].groupby("method"):
            ax.loglog(
                g.online_s,
                g.error_final_pressure,
                "o",
                ms=4,
                color=COLOURS.get(method),
                label=name(method),
            )
        ax.axvline(sub.fom_cpu_s_per_level.median(), color="k", lw=0.8, ls="--", label="FOM")

    def nearest(ax, split, kind, part):
        for r in part.itertuples():  # the maps: the methods that store the series
            c = _curves(h5s, rows, r, "nearest_centre")
            if c is not None:
                ax.semilogy(
                    time[: c.size],
                    np.clip(c, 1e-3, 1e3),
                    color=COLOURS.get(r.method),
                    label=name(r.method),
                )
        ax.axhline(3.0, color="k", lw=0.8, ls="--", label="3 sigma: weight 1e-4")

    _panels(
        groups,
        error_time,
        outputs["fig_time"],
        "t",
        "pressure error e_p (median over folds; best l, table)",
    )
    _panels(
        groups,
        error_modes,
        outputs["fig_modes"],
        "modes per variable l",
        "final pressure error (mean over folds)",
    )
    _panels(
        groups,
        pareto,
        outputs["fig_pareto"],
        "online CPU per level (s)",
        "final pressure error (mean over folds)",
    )
    _panels(
        groups,
        nearest,
        outputs["fig_nearest"],
        "t (state fed to f)",
        "nearest-centre distance / sigma (median over folds)",
    )


#: The baselines a user tries first (never "the formulation that predicts best").
BASELINES = ("nearest_run", "field_interpolation", "persistence")


def fields_figure(rows, chosen, h5s, grid, path, figure_run=None) -> None:
    """The case 2c figure of [NIROM] (Figs. 19-23) with a formulation that predicts: the
    fold of split nirom_case (case 2c's own training runs) where there is one, else the
    held-out run ``figure_run`` (default: the interpolating fold's median parameter) of
    leave_one_run_out, at the scene's figure times: its FOM pressure, the paper's map and
    the formulation with the least final error on that split and kind (each at its chosen
    transform and basis size), and that formulation's error."""
    split = "nirom_case" if (rows.split == "nirom_case").any() else "leave_one_run_out"
    part = rows[rows.split == split]
    if part.empty:
        return _no_fields(path, f"no {split} fold")
    runs = part.drop_duplicates("fold").sort_values("mu")
    if figure_run is not None and figure_run in set(runs.test_run):
        pick = runs[runs.test_run == figure_run].iloc[0]
    else:
        inner = runs[runs.kind == "interpolation"]
        inner = inner if len(inner) else runs
        pick = inner.iloc[len(inner) // 2]
    data = h5s.get((split, int(pick.fold)), {})
    if "fom/pressure_figures" not in data:
        return _no_fields(path, f"fold {pick.fold}: no fields stored (rerun its fold job)")
    options = chosen[(chosen.split == split) & (chosen.kind == pick.kind)]
    best_row = options[~options.method.isin(BOUNDS + BASELINES + ("map_paper",))]
    shown = [options[options.method == "map_paper"].head(1), best_row.head(1)]
    shown = [r.iloc[0] for r in shown if len(r)]
    ny, nx = (int(v) for v in grid[(split, int(pick.fold))])
    levels, fom = data["figure_levels"], data["fom/pressure_figures"]
    panels = [("FOM", fom)]
    for r in shown:
        tf, size = r["transform"], int(r["basis_size"])  # r.transform: Series.transform
        key = f"{r['method']}/{tf}/{size}/pressure_figures"
        label = f"{LABELS.get(r['method'], r['method'])}, {tf}, l = {size}"
        panels.append((label, data.get(key, np.full_like(fom, np.nan))))
    if len(panels) > 2:
        panels.append(
            (f"error of {LABELS.get(shown[-1].method, shown[-1].method)}", panels[-1][1] - fom)
        )
    fig, axes = plt.subplots(
        len(panels),
        levels.size,
        squeeze=False,
        layout="constrained",
        figsize=(3.6 * levels.size, 0.8 + 3.2 * len(panels) * ny / nx + 0.4 * len(panels)),
    )
    for k, lev in enumerate(levels):
        lo, hi = fom[k].min(), fom[k].max()
        for j, (label, values) in enumerate(panels):
            ax = axes[j, k]
            error = label.startswith("error")
            a = float(np.nanmax(np.abs(values[k]))) if error and np.isfinite(values[k]).any() else 1
            im = ax.imshow(
                values[k].reshape(ny, nx),
                origin="lower",
                cmap="RdBu_r" if error else "viridis",
                vmin=-a if error else lo,
                vmax=a if error else hi,
            )
            ax.set(xticks=[], yticks=[])  # each panel named in its title: a y-label
            title = f"{label}, t = {data['time'][lev]:.3g}"  # outgrows a flat panel
            ax.set_title(textwrap.fill(title, 60), fontsize=7)
            fig.colorbar(im, ax=ax, shrink=0.8)
    fig.suptitle(f"{split}, held-out run {pick.test_run} (mu = {pick.mu:g}, {pick.kind}): pressure")
    save_figure(fig, path)


def _no_fields(path, why: str) -> None:
    fig, ax = plt.subplots(figsize=(5, 2))
    ax.text(0.5, 0.5, why, ha="center", va="center")
    ax.axis("off")
    save_figure(fig, path)


def report(scene: str, inputs: dict, outputs: dict, figure_run: str | None = None) -> None:
    """Tables and figures of a scene's prediction study (module doc) from ``inputs``
    (``fold_*``: the fold CSVs; their HDF5 files beside them)."""
    paths = [Path(p) for k, p in sorted(inputs.items()) if k.startswith("fold_")]
    rows = read_folds(paths)
    h5s, grid = {}, {}
    for p in paths:
        data, attrs = io.read_arrays_h5(p.with_suffix(".h5"), PREDICTION_NAN_SERIES)
        h5s[(attrs["split"], int(attrs["fold"]))] = data
        grid[(attrs["split"], int(attrs["fold"]))] = attrs.get("grid_shape")
    table = summarise(rows)
    chosen = best(table)
    io.atomic_write_text(outputs["table"], table.to_csv(index=False))
    io.atomic_write_text(outputs["table_md"], markdown(chosen, scene))
    figures(rows, table, chosen, h5s, outputs)
    fields_figure(rows, chosen, h5s, grid, outputs["fig_fields"], figure_run)
