"""The prediction study of a fluid scene: tables and figures from its fold results.

Reads every fold's rows (``prediction/{split}/fold{k}.csv``, :mod:`rombench.stages.
prediction`) and per-level errors (the ``.h5`` beside it). Each fold chooses each method's
configuration (transform, basis size) by its inner criterion, on the fold's training runs
only (:func:`select`); the oracle (the configuration of least error on the held-out runs)
is kept only as a labelled bound. It writes:

- ``tables/comparison.csv``: per split, fold kind (interpolation, extrapolation), method,
  transform and basis size, the fold-averaged errors (final-time and time-mean pressure
  error, time-mean velocity error), how many folds completed, and the online and offline
  CPU: every configuration;
- ``tables/comparison.md`` (and ``prediction_selected.csv``): each method's selected
  configurations and errors, ranked by the final pressure error, beside its oracle;
- ``tables/prediction_selection.{csv,md}``: the selection gap ``E_selected / E_oracle``
  per split, kind and method, and (``prediction_choices.csv``) every fold's choice;
- ``figures/prediction_error_time.png``: the pressure error against time of each method's
  selected configurations, median over the folds of a kind;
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
from rombench.report.plots import figure_legend, plt, save_figure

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
    """The oracle: each method's configuration with the least fold-averaged final
    pressure error per split and kind, chosen on the held-out runs (a bound, never the
    method's number) (a method none of whose configurations completed keeps its least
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


def select(rows: pd.DataFrame) -> pd.DataFrame:
    """Each fold's chosen configuration of each method, without its test run: the least
    inner error (:func:`rombench.stages.prediction.inner_scores`; ties by its time mean,
    then the smaller basis). ``chosen_by`` says how: ``inner fold``; ``a priori`` where
    the fold has no inner fold (no interior training run) or no configuration reached the
    end of it, which keeps transform ``none`` (or the first) at the largest basis; ``only candidate`` for the baselines;
    ``bound`` for the projection floor, kept at its least over the configurations (it
    needs the answer in any case)."""
    out = []
    for _, g in rows.groupby(["split", "fold", "method"], sort=False):
        method = g["method"].iloc[0]
        if len(g) == 1:
            pick, how = g.iloc[0], "only candidate"
        elif method in BOUNDS:
            key = g["error_final_pressure"].fillna(np.inf)
            pick, how = g.loc[key.idxmin()], "bound"
        elif np.isfinite(g["inner_error"].fillna(np.inf)).any():
            order = g.assign(
                _a=g["inner_error"].fillna(np.inf),
                _b=g["inner_error_mean"].fillna(np.inf),
            ).sort_values(["_a", "_b", "basis_size"])
            pick, how = order.iloc[0].drop(["_a", "_b"]), "inner fold"
        else:
            tf = "none" if (g["transform"] == "none").any() else g["transform"].iloc[0]
            h = g[g["transform"] == tf]
            pick, how = h.loc[h["basis_size"].idxmax()], "a priori"
        out.append({**pick.to_dict(), "chosen_by": how})
    return pd.DataFrame(out)


def _choices(g: pd.DataFrame) -> str:
    """The folds' choices of one method, e.g. ``log 6 (x3), none 12``."""
    if (g["basis_size"] == 0).all():
        return "-"
    counts = (g["transform"] + " " + g["basis_size"].astype(int).astype(str)).value_counts()
    return ", ".join(f"{c} (x{n})" if n > 1 else c for c, n in counts.items())


def selected_summary(chosen: pd.DataFrame) -> pd.DataFrame:
    """Fold-averaged measures of the folds' chosen configurations per split, kind and
    method (the final error only where every fold's choice reached the last level)."""
    c = chosen.copy()
    for column in ("online_s", "selection_cpu_s"):
        if column not in c:
            c[column] = np.nan
    c["completed"] = c["status"].isin(["ok", "extrapolates"])
    rows = []
    for (split, kind, method), g in c.groupby(["split", "kind", "method"], sort=False):
        done = bool(g["completed"].all())
        rows.append(
            {
                "split": split,
                "kind": kind,
                "method": method,
                "choices": _choices(g),
                "chosen_by": ", ".join(sorted(set(g["chosen_by"]))),
                "folds": len(g),
                "completed": int(g["completed"].sum()),
                "error_final_pressure": g["error_final_pressure"].mean() if done else np.nan,
                "error_final_pressure_max": g["error_final_pressure"].max() if done else np.nan,
                "error_mean_pressure": g["error_mean_pressure"].mean(),
                "error_mean_velocity": g["error_mean_velocity"].mean(),
                "online_s": g["online_s"].median(),
                "fom_cpu_s_per_level": g["fom_cpu_s_per_level"].median(),
                "statuses": ", ".join(sorted(set(g["status"]))),
            }
        )
    t = pd.DataFrame(rows)
    t["_key"] = t["error_final_pressure"].fillna(np.inf)
    return t.sort_values(["split", "kind", "_key"], kind="stable").drop(columns="_key")


def gap_table(summary: pd.DataFrame, oracle: pd.DataFrame) -> pd.DataFrame:
    """Selected against oracle final pressure error per split, kind and method: the
    selection gap ``E_selected / E_oracle`` (1: the inner choice is the best on test)."""
    o = oracle[["split", "kind", "method", "transform", "basis_size", "error_final_pressure"]]
    o = o.rename(
        columns={
            "transform": "oracle_transform",
            "basis_size": "oracle_basis_size",
            "error_final_pressure": "error_oracle",
        }
    )
    t = summary[["split", "kind", "method", "choices", "chosen_by", "error_final_pressure"]]
    t = t.rename(columns={"error_final_pressure": "error_selected"}).merge(
        o, on=["split", "kind", "method"], how="left"
    )
    t = t[~t["method"].isin(BOUNDS) & (t["chosen_by"] != "only candidate")]
    with np.errstate(all="ignore"):
        t["gap"] = t["error_selected"] / t["error_oracle"]
    return t.reset_index(drop=True)


def _g(x) -> str:
    return "-" if pd.isna(x) else f"{x:.3g}"


def markdown(summary: pd.DataFrame, oracle: pd.DataFrame, scene: str) -> str:
    ora = oracle.set_index(["split", "kind", "method"])["error_final_pressure"]
    lines = [f"## {scene}: prediction on held-out runs and times", ""]
    for (split, kind), part in summary.groupby(["split", "kind"], sort=False):
        lines += [
            f"### {split}, {kind} folds",
            "",
            "| method | chosen (transform l per fold) | folds completed "
            + "| final e_p (mean, max) | mean e_p | mean e_u | online CPU per level (s) "
            + "| oracle final e_p (bound) | statuses |",
            "|---|---|---|---|---|---|---|---|---|",
        ]
        for r in part.itertuples():
            lines.append(
                f"| {LABELS.get(r.method, r.method)} | {r.choices} | {r.completed}/{r.folds} "
                f"| {_g(r.error_final_pressure)}, {_g(r.error_final_pressure_max)} "
                f"| {_g(r.error_mean_pressure)} | {_g(r.error_mean_velocity)} "
                f"| {_g(r.online_s)} | {_g(ora.get((split, kind, r.method)))} "
                f"| {r.statuses} |"
            )
        fom = part["fom_cpu_s_per_level"].median()
        lines += ["", f"FOM: {_g(fom)} s CPU per level (median over the folds' runs).", ""]
    lines += [
        (
            "e_p, e_u: relative 2-norm error of pressure and velocity at a level; final: the "
            "last level (a configuration that did not reach it on every fold has none); mean: "
            "over the predicted levels. Each fold chooses each method's transform and basis "
            "size on its training runs only, by its inner fold (one training run predicted "
            "from the others, of the test's kind; the end of the training window on the "
            "time split); the rows are those choices' errors on the held-out runs. The "
            "oracle column is the one configuration of least mean held-out error: chosen on "
            "the runs it is scored on, a bound. The projection floor needs the answer: a "
            "bound, not a predictor."
        ),
        "",
    ]
    return "\n".join(lines)


def selection_markdown(gap: pd.DataFrame, chosen: pd.DataFrame, scene: str) -> str:
    lines = [
        f"## {scene}: the selection gap of the prediction study",
        "",
        "| split | kind | method | chosen (per fold) | E selected | oracle (transform l) "
        + "| E oracle | gap |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for r in gap.itertuples():
        lines.append(
            f"| {r.split} | {r.kind} | {LABELS.get(r.method, r.method)} | {r.choices} "
            f"| {_g(r.error_selected)} | {r.oracle_transform} {int(r.oracle_basis_size)} "
            f"| {_g(r.error_oracle)} | {_g(r.gap)} |"
        )
    cpu = chosen.drop_duplicates(["split", "fold"])["selection_cpu_s"].sum()
    inner = chosen.drop_duplicates(["split", "fold"])[["split", "fold", "inner_fold"]]
    lines += [
        "",
        (
            "E: fold-averaged final pressure error on the held-out runs. Selected: each "
            "fold's "
            "configuration of least error on its inner fold, refitted on its training runs "
            "(POD-ML: its network's held-back training run, the same run, no second training); "
            "oracle: the one configuration of least held-out E over the folds of a kind (a "
            "bound on any one configuration; choices that differ between folds can fall "
            "below it, a gap under 1); gap = selected / oracle. '-': a choice that did not "
            "reach the last level on every fold. CPU of the "
            f"inner folds: {cpu:.3g} s over the scene's folds."
        ),
        "",
        "| split | fold | inner fold |",
        "|---|---|---|",
        *[f"| {r.split} | {r.fold} | {r.inner_fold} |" for r in inner.itertuples()],
        "",
    ]
    return "\n".join(lines)


def _curves(h5s: dict, picks: pd.DataFrame, what: str) -> np.ndarray | None:
    """Median over folds of one per-level series, each fold's at its own configuration
    (``picks``: one row per fold, :func:`select`)."""
    series = []
    for r in picks.itertuples():
        key = f"{r.method}/{r.transform}/{int(r.basis_size)}/{what}"
        data = h5s.get((r.split, int(r.fold)))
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
    figure_legend(fig, axes[0], ncol=3)
    fig.tight_layout()
    save_figure(fig, path)


def figures(table, summary, chosen, h5s, outputs) -> None:
    """The study's figures (module doc): the curves at each fold's chosen configuration,
    the basis-size and Pareto panels over every configuration."""
    groups = list(summary.groupby(["split", "kind"], sort=False))
    time = next(iter(h5s.values()))["time"]
    name = lambda m: LABELS.get(m, m)
    of = lambda t, split, kind: t[(t.split == split) & (t.kind == kind)]

    def picks(split, kind, method):
        return chosen[(chosen.split == split) & (chosen.kind == kind) & (chosen.method == method)]

    def error_time(ax, split, kind, part):
        for r in part.itertuples():
            c = _curves(h5s, picks(split, kind, r.method), "error_pressure")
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
            c = _curves(h5s, picks(split, kind, r.method), "nearest_centre")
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
        "pressure error e_p (median over folds; chosen l, table)",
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


def fields_figure(rows, summary, chosen, h5s, grid, path, figure_run=None) -> None:
    """The case 2c figure of [NIROM] (Figs. 19-23) with a formulation that predicts: the
    fold of split nirom_case (case 2c's own training runs) where there is one, else the
    held-out run ``figure_run`` (default: the interpolating fold's median parameter) of
    leave_one_run_out, at the scene's figure times: its FOM pressure, the paper's map and
    the formulation whose selected configurations have the least final error on that split
    and kind (each at the transform and basis size that fold chose), and its error."""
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
    ranked = summary[(summary.split == split) & (summary.kind == pick.kind)]
    ranked = ranked[~ranked.method.isin(BOUNDS + BASELINES + ("map_paper",))]
    options = chosen[(chosen.split == split) & (chosen.fold == pick.fold)]
    methods = ["map_paper", *ranked.method.head(1)]
    shown = [options[options.method == m].iloc[0] for m in methods if (options.method == m).any()]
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
    oracle = best(table)
    chosen = select(rows)
    summary = selected_summary(chosen)
    gap = gap_table(summary, oracle)
    io.atomic_write_text(outputs["table"], table.to_csv(index=False))
    io.atomic_write_text(outputs["table_md"], markdown(summary, oracle, scene))
    io.atomic_write_text(outputs["selected"], summary.to_csv(index=False))
    io.atomic_write_text(outputs["selection"], gap.to_csv(index=False))
    io.atomic_write_text(outputs["selection_md"], selection_markdown(gap, chosen, scene))
    columns = [
        *GROUP[:2],
        "fold",
        "test_run",
        "inner_fold",
        "method",
        "transform",
        "basis_size",
        "chosen_by",
        "inner_error",
        "error_final_pressure",
        "status",
    ]
    io.atomic_write_text(outputs["choices"], chosen[columns].to_csv(index=False))
    figures(table, summary, chosen, h5s, outputs)
    fields_figure(rows, summary, chosen, h5s, grid, outputs["fig_fields"], figure_run)
