"""The fair comparison's table and figures (rombench.stages.comparison): every method on
every split, each test row predicted by the fold model that held it out.

Per (split, method, variant, basis size): ``E_cv = sqrt(sum_i e_i)`` over the split's
test rows, per fold ``E`` (mean, min, max over folds), the median and 95th percentile of
the per-snapshot relative error ``sqrt(e_i)``, the offline CPU time per fold (mean) and
the online CPU time per snapshot (median over folds), and for the networks the epochs
run, the epoch kept and the final training loss. The networks (ML, POD-ML) come from
their fold jobs, one per split, fold and training recipe (``paper``: [GROM]'s; the paper
recipe's kfold networks are the Table 2 jobs; ``converged``: ours). The linearized
G-ROM, which needs the FOM's solution to form its load, appears on ``kfold`` as a
reference, never as a predictor.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from rombench import io
from rombench.io import tables
from rombench.io.tables import (
    MetricRow,
    network_parts,
    network_variant,
    read_metrics,
    write_metrics,
)
from rombench.report.plots import plt, save_figure
from rombench.report.tables import write_table
from rombench.rom import metrics

KEY = ["split", "method", "variant", "basis_size"]
TAB20 = plt.get_cmap("tab20")

LABELS = {
    ("projection", ""): "POD projection (floor: needs the answer)",
    ("pod_rbf", "thin_plate_spline"): "POD-RBF, thin-plate spline",
    ("pod_rbf", "gaussian"): "POD-RBF, Gaussian",
    ("pod_gpr", "per_coefficient"): "POD-GPR, one GP per coefficient",
    ("pod_gpr", "shared"): "POD-GPR, one kernel",
    ("grom", "consistent"): "G-ROM (reconstructs: needs the FOM solution)",
    ("pod_load", "cubic"): "G-ROM by POD interpolation in the load ([GROM] Remark 2.2)",
    ("galerkin", "unreduced"): "POD-Galerkin, nonlinear, unreduced",
}


def label(method: str, variant: str) -> str:
    if method in ("ml", "podml"):
        width, depth, recipe = network_parts(variant)
        kind = "ML" if method == "ml" else "POD-ML"
        return f"{kind} {width}x{depth} ({recipe} recipe)"
    if method == "galerkin" and variant.startswith("ecsw"):
        kind, tau = variant.split(" ")
        on = "quadrature points" if kind == "ecsw-points" else "cells"
        return f"POD-Galerkin + ECSW on {on}, {tau.replace('=', ' = ')}"
    return LABELS.get((method, variant), f"{method} {variant}".strip())


def gather(inputs: dict, splits: list[str], basis_sizes: list[int], paper_epochs: int):
    """Per-snapshot test errors and per-fold costs of every method, long format, from the
    stored CSVs: the baselines', the Table 2 networks' (gathered by ml_gather), the
    POD-Galerkin folds' and the split networks' (rombench.stages.comparison.networks_stage)."""
    errors, costs = [], []
    for split, e_csv, c_csv in zip(splits, inputs["baseline_errors"], inputs["baseline_costs"]):
        e, c = pd.read_csv(e_csv), pd.read_csv(c_csv)
        errors.append(e.assign(split=split))
        costs.append(c.assign(split=split))
    if "ml_errors" in inputs:
        e, c = kfold_networks(inputs, basis_sizes, paper_epochs)
        errors += e
        costs.append(c)
    for part in ("galerkin", "network"):  # their CSVs name their split
        for e_csv, c_csv in zip(inputs.get(f"{part}_errors", []), inputs.get(f"{part}_costs", [])):
            errors.append(pd.read_csv(e_csv))
            costs.append(pd.read_csv(c_csv))
    cols_e = KEY + ["fold", "held_out", "snapshot", "load", "e"]
    cols_c = KEY + ["fold", "offline_cpu_s", "online_cpu_s"] + TRAINING + GALERKIN
    errors = pd.concat([f.reindex(columns=cols_e) for f in errors], ignore_index=True)
    costs = pd.concat([f.reindex(columns=cols_c) for f in costs], ignore_index=True)
    errors["variant"] = errors.variant.fillna("")
    costs["variant"] = costs.variant.fillna("")
    return errors, costs


#: What the cost table records of a network's training, per fold: the epochs run, the
#: epoch whose weights were kept (the last without early stopping) and the final training
#: loss (scaled units; POD-ML: summed over its batched basis sizes).
TRAINING = ["epochs", "epoch_kept", "final_loss"]

#: What the cost table records of a POD-Galerkin fold (rombench.stages.galerkin): its load
#: paths, those that failed, their Newton iterations, the largest condition number of the
#: reduced tangent at a path's last load, and ECSW's sampled cells and faces.
GALERKIN = ["paths", "failed_paths", "iterations", "condition", "cells", "faces"]


def kfold_networks(inputs: dict, basis_sizes: list[int], epochs: int):
    """The paper recipe's kfold networks (the Table 2 jobs), as ml_gather wrote them:
    their held-out rows and costs. Every epoch is run (no early stopping); the gathered
    files keep no training loss."""
    m = read_metrics(inputs["ml_metrics"])
    m = m[(m.split == "heldout") & (m.error_kind == "E_total") & m.method.isin(["ml", "podml"])]
    variant = [network_variant(w, d, "paper") for w, d in zip(m.width, m.depth)]
    arch = m[m.method == "podml"].iloc[0]
    ml = pd.read_csv(inputs["ml_errors"])
    ml = ml[ml.heldout]
    ml = ml.assign(
        method="ml",
        variant=[network_variant(w, d, "paper") for w, d in zip(ml.width, ml.depth)],
        basis_size=0,
    )
    podml = pd.read_csv(inputs["podml_errors"])
    podml = podml[podml.heldout & podml.basis_size.isin(basis_sizes)]
    podml = podml.assign(method="podml", variant=network_variant(arch.width, arch.depth, "paper"))
    errors = [
        f.rename(columns={"pressure_kpa": "load"}).assign(split="kfold", held_out="")
        for f in (ml, podml)
    ]
    costs = m.assign(
        variant=variant, offline_cpu_s=m.offline_s, online_cpu_s=m.online_s, split="kfold"
    )
    costs = costs.assign(epochs=epochs, epoch_kept=epochs)
    return errors, costs


def _measures(e: np.ndarray) -> dict[str, float]:
    rel = np.sqrt(e)
    return {
        "E_total": metrics.total_error(e),
        "rel_l2_median": float(np.median(rel)),
        "rel_l2_p95": float(np.percentile(rel, 95)),
    }


def summarise(errors: pd.DataFrame, costs: pd.DataFrame) -> pd.DataFrame:
    """One row per (split, method, variant, basis size): the measures of the module."""
    rows = []
    for key, g in errors.groupby(KEY, sort=False):
        m = _measures(g.e.to_numpy())  # NaN where a row was not reached (failed)
        per_fold = g.groupby("fold").e.apply(lambda e: metrics.total_error(e.to_numpy()))
        rows.append(
            dict(zip(KEY, key))
            | {
                "failed_rows": int(g.e.isna().sum()),
                "E_cv": m["E_total"],
                "E_fold_mean": per_fold.mean(),
                "E_fold_min": per_fold.min(),
                "E_fold_max": per_fold.max(),
                "rel_median": m["rel_l2_median"],
                "rel_p95": m["rel_l2_p95"],
                "n_test": len(g),
                "folds": per_fold.size,
            }
        )
    table = pd.DataFrame(rows)
    costs = costs.reindex(columns=KEY + ["offline_cpu_s", "online_cpu_s"] + TRAINING + GALERKIN)
    cost = costs.groupby(KEY, sort=False).agg(
        offline_cpu_s=("offline_cpu_s", "mean"),
        online_cpu_s=("online_cpu_s", "median"),
        epochs=("epochs", "mean"),
        epoch_kept=("epoch_kept", "mean"),
        final_loss=("final_loss", "median"),
        paths=("paths", "sum"),
        failed_paths=("failed_paths", "sum"),
        iterations=("iterations", "sum"),
        condition=("condition", "max"),
        cells=("cells", "mean"),
        faces=("faces", "mean"),
    )
    return table.join(cost, on=KEY)


def galerkin_table(table: pd.DataFrame) -> pd.DataFrame:
    """The POD-Galerkin rows: per split, variant and basis size the error, the online and
    offline CPU, ECSW's sampled cells and faces (fold mean, of the mesh's), Newton
    iterations per load path, failed paths and the largest tangent condition number."""
    t = table[table.method == "galerkin"]
    return pd.DataFrame(
        {
            "split": t.split,
            "variant": t.variant,
            "basis size": t.basis_size.astype(int),
            "E_cv": [
                f"failed ({n} rows unreached)" if n else _g(e)
                for e, n in zip(t.E_cv, t.failed_rows)
            ],
            "online CPU ms per snapshot": [_g(v, 1e3) for v in t.online_cpu_s],
            "offline CPU s per fold": t.offline_cpu_s.map(_g),
            "cells or points / faces sampled (fold mean)": [
                "all" if not np.isfinite(c) else f"{c:.0f} / {f:.0f}"
                for c, f in zip(t.cells, t.faces)
            ],
            "Newton iterations per path": [_g(i / p) for i, p in zip(t.iterations, t.paths)],
            "failed paths": [f"{int(f)} of {int(p)}" for f, p in zip(t.failed_paths, t.paths)],
            "cond(k) at the last load (max)": t.condition.map(_g),
        }
    )


def metric_rows(scene: str, errors: pd.DataFrame, costs: pd.DataFrame) -> list[MetricRow]:
    """The comparison in the metrics.csv contract (rombench.io.tables), ``cv_split`` the
    split: per fold model its ``heldout`` rows (E_total, rel_l2_median, rel_l2_p95 over
    the fold's test rows); per configuration (``fold = -1``) the ``cv`` rows (the same
    measures over all the split's test rows, each by the model that held it out) and the
    ``heldout`` rows E_total_fold_mean / _min / _max over its folds, with the mean offline
    and median online time. The projection floor is left out: it is a bound that needs
    the answer, with no online time (it is in tables/comparison*)."""
    cost = costs.set_index(KEY + ["fold"]).sort_index()
    rows = []
    for key, g in errors[errors.method != "projection"].groupby(KEY, sort=False):
        split, method, variant, l = key
        if g.e.isna().any():  # a failed POD-Galerkin path: no measure (tables/comparison*)
            continue
        width, depth, _ = network_parts(variant) if method in ("ml", "podml") else (0, 0, "")
        model = {"scene": scene, "method": method, "variant": variant, "basis_size": int(l)}
        model |= {"width": width, "depth": depth, "online_kind": "per_snapshot"}
        model |= {"threads": 1, "device": "cpu", "cv_split": split}
        per_fold = {}
        for fold, h in g.groupby("fold"):
            c = cost.loc[(*key, fold)]
            c = c.iloc[0] if isinstance(c, pd.DataFrame) else c
            timing = {"offline_s": float(c.offline_cpu_s), "online_s": float(c.online_cpu_s)}
            measures = _measures(h.e.to_numpy())
            per_fold[fold] = (measures["E_total"], timing)
            rows += tables.metric_rows(
                model | {"fold": int(fold)} | timing, measures, "heldout", len(h)
            )
        E = np.array([v[0] for v in per_fold.values()])
        timing = {
            "offline_s": float(np.mean([v[1]["offline_s"] for v in per_fold.values()])),
            "online_s": float(np.median([v[1]["online_s"] for v in per_fold.values()])),
        }
        everything = model | {"fold": -1} | timing
        rows += tables.metric_rows(everything, _measures(g.e.to_numpy()), "cv", len(g))
        spread = {"E_total_fold_mean": E.mean(), "E_total_fold_min": E.min()}
        spread |= {"E_total_fold_max": E.max()}
        rows += tables.metric_rows(everything, spread, "heldout", len(g))
    return rows


def best(table: pd.DataFrame) -> pd.DataFrame:
    """Per (split, method, variant) the basis size of smallest ``E_cv``; per (split, ML,
    recipe) the architecture of smallest ``E_cv``."""
    recipe = [network_parts(v)[2] if m == "ml" else v for m, v in zip(table.method, table.variant)]
    t = table.assign(group=recipe, E=table.E_cv.fillna(np.inf))  # failed: never the best
    idx = t.groupby(["split", "method", "group"], sort=False).E.idxmin()
    return table.loc[idx.to_numpy()].sort_values(["split", "E_cv"]).reset_index(drop=True)


def _g(value: float, scale: float = 1.0) -> str:
    return "-" if not np.isfinite(value) else f"{scale * value:.3g}"


def readable(table: pd.DataFrame) -> pd.DataFrame:
    """The best-configuration table as the README and summary show it."""
    return pd.DataFrame(
        {
            "split": table.split,
            "method": [label(m, v) for m, v in zip(table.method, table.variant)],
            "basis size": [str(int(l)) if l > 0 else "-" for l in table.basis_size],
            "E_cv": table.E_cv.map(_g),
            "fold E: mean (min-max)": [
                "-" if not np.isfinite(a) else f"{a:.3g} ({b:.3g}-{c:.3g})"
                for a, b, c in zip(table.E_fold_mean, table.E_fold_min, table.E_fold_max)
            ],
            "rel. error median / p95": [
                f"{a:.2%} / {b:.2%}" for a, b in zip(table.rel_median, table.rel_p95)
            ],
            "offline CPU s per fold": table.offline_cpu_s.map(_g),
            "online CPU ms per snapshot": [_g(t, 1e3) for t in table.online_cpu_s],
            "epochs run / kept (fold mean)": [
                "-" if not np.isfinite(a) else f"{a:.0f} / {b:.0f}"
                for a, b in zip(table.epochs, table.epoch_kept)
            ],
            "final training loss (median)": table.final_loss.map(_g),
        }
    )


def by_group(errors: pd.DataFrame, chosen: pd.DataFrame, column: str) -> pd.DataFrame:
    """``E`` per value of ``column`` (held-out set, load) of each chosen configuration."""
    rows = []
    for _, c in chosen.iterrows():
        g = errors[
            (errors.split == c.split)
            & (errors.method == c.method)
            & (errors.variant == c.variant)
            & (errors.basis_size == c.basis_size)
        ]
        for value, h in g.groupby(column):
            rows.append(
                {
                    "split": c.split,
                    "method": label(c.method, c.variant),
                    "basis_size": int(c.basis_size),
                    column: value,
                    "E": metrics.total_error(h.e.to_numpy()),
                    "n": len(h),
                }
            )
    return pd.DataFrame(rows)


def pareto(table: pd.DataFrame, split: str, path, grom: pd.DataFrame | None = None) -> None:
    """(a) ``E_cv`` against online CPU time per snapshot; (b) ``E_cv`` against the basis
    size, the projection floor dashed (and on kfold the G-ROM, which reconstructs)."""
    t = table[table.split == split]
    fig, (a, b) = plt.subplots(1, 2, figsize=(12, 4.6), layout="constrained")
    for i, ((method, variant), g) in enumerate(t.groupby(["method", "variant"], sort=False)):
        g = g.sort_values("basis_size")
        name, color = label(method, variant), "k" if method == "projection" else TAB20(i % 20)
        if method != "projection":
            a.plot(
                1e3 * g.online_cpu_s, g.E_cv, "s" if method == "ml" else "o-", c=color, label=name
            )
        if method != "ml":
            b.plot(
                g.basis_size,
                g.E_cv,
                "--" if method == "projection" else "o-",
                c=color,
                label=name,
                ms=3,
            )
    if grom is not None:
        b.plot(grom.basis_size, grom.E, "k:", label=label("grom", "consistent"))
    for ax in (a, b):
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.grid(True, which="both", alpha=0.3)
        ax.set_ylabel("E over the test rows (each by the model that held it out)")
    a.set_xlabel("online CPU time per snapshot (ms, one thread)")
    b.set_xlabel("POD basis size l")
    a.legend(fontsize=7)
    b.legend(fontsize=7)
    fig.suptitle(f"split {split}")
    save_figure(fig, path)


def winners(chosen: pd.DataFrame) -> list[str]:
    """One sentence per split: the predictor of smallest ``E_cv`` and the floor."""
    lines = []
    for split, g in chosen.groupby("split", sort=False):
        pred = g[~g.method.isin(["projection", "grom"])].sort_values("E_cv")
        floor = g[g.method == "projection"]
        if pred.empty:
            continue
        w = pred.iloc[0]
        text = f"- `{split}`: {label(w.method, w.variant)}"
        text += f" (l = {int(w.basis_size)})" if w.basis_size > 0 else ""
        text += f", E = {w.E_cv:.3g}"
        if len(pred) > 1:
            r = pred.iloc[1]
            text += f"; next {label(r.method, r.variant)}, E = {r.E_cv:.3g}"
        if not floor.empty:
            text += f"; projection floor E = {floor.E_cv.min():.3g}"
        lines.append(text + ".")
    return lines


def summary_part(scene_cfg: dict, chosen: pd.DataFrame, table_md: str) -> str:
    c = scene_cfg["comparison"]
    return "\n".join(
        [
            "### The fair comparison (ours)",
            "",
            (
                "Each method's best configuration per split; E over the split's test rows, "
                "each predicted by the model that held it out (docs/study.md, the fair "
                f"comparison). Splits: {', '.join(c['splits'])}; basis sizes "
                f"{c['basis_sizes']}. Smallest E:"
            ),
            "",
            *winners(chosen),
            "",
            table_md,
        ]
    )


def report(scene: str, scene_cfg: dict, inputs: dict, outputs: dict) -> None:
    c = scene_cfg["comparison"]
    errors, costs = gather(inputs, c["splits"], c["basis_sizes"], scene_cfg["ml"]["epochs"])
    table = summarise(errors, costs)
    write_metrics(outputs["metrics"], metric_rows(scene, errors, costs))
    chosen = best(table)
    write_table(table.round(6), outputs["full"])
    if "galerkin" in outputs:
        write_table(galerkin_table(table), outputs["galerkin"])
    write_table(by_group(errors, chosen, "load").round(6), outputs["by_load"])
    if "leave_one_set_out" in c["splits"]:
        sets = chosen[chosen.split == "leave_one_set_out"]
        write_table(by_group(errors, sets, "held_out").round(6), outputs["by_set"])
    grom = None
    if "grom_errors" in inputs and "kfold" in c["splits"]:
        g = pd.read_csv(inputs["grom_errors"])
        g = g[g.variant == "consistent"]
        grom = g.groupby("basis_size").e.apply(lambda e: metrics.total_error(e.to_numpy()))
        grom = grom.rename("E").reset_index()
        l = int(grom.loc[grom.E.idxmin(), "basis_size"])
        rel = np.sqrt(g[g.basis_size == l].e.to_numpy())
        reference = {"split": "kfold", "method": "grom", "variant": "consistent", "basis_size": l}
        reference |= {"E_cv": grom.E.min(), "rel_median": np.median(rel)}
        reference |= {"rel_p95": np.percentile(rel, 95)}
        chosen = pd.concat([chosen, pd.DataFrame([reference])], ignore_index=True)
    md = write_table(readable(chosen), outputs["table"])
    io.atomic_write_text(outputs["summary"], summary_part(scene_cfg, chosen, md))
    for split in c["splits"]:
        pareto(table, split, outputs[f"fig_{split}"], grom if split == "kfold" else None)
