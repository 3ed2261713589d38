"""The fair comparison's table and figures (rombench.stages.comparison): every method on
every split, each test row predicted by the fold model that held it out.

A method's number is that of the configuration each fold chose on its training rows
(rombench.rom.selection: the baselines by an inner split, the converged networks on their
validation rows); where no choice is made in the fold the configuration is fixed a priori
(the paper recipe's networks: the paper's; the POD-Galerkin ROMs and the projection floor:
their largest basis), never by the test rows. The best configuration on the test rows is
kept only as a labelled bound, the oracle, with the selection gap ``E_selected / E_oracle``
(``tables/comparison_selection``).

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
from rombench.rom import metrics, selection
from rombench.rom.selection import network_unit

KEY = ["split", "method", "variant", "basis_size"]
TAB20 = plt.get_cmap("tab20")

LABELS = {
    ("projection", ""): "POD projection (floor: needs the answer)",
    ("pod_rbf", "thin_plate_spline"): "POD-RBF, thin-plate spline",
    ("pod_rbf", "gaussian"): "POD-RBF, Gaussian",
    ("pod_gpr", "per_coefficient"): "POD-GPR, one GP per coefficient",
    ("pod_gpr", "shared"): "POD-GPR, one kernel",
    ("pod_gpr", "per_coefficient normalized"): "POD-GPR, one GP per standardised coefficient",
    ("pod_gpr", "shared normalized"): "POD-GPR, one kernel, standardised coefficients",
    ("grom", "consistent"): "G-ROM (reconstructs: needs the FOM solution)",
    ("pod_load", "cubic"): "G-ROM by POD interpolation in the load ([GROM] Remark 2.2)",
    ("pod_nearest", ""): "POD-nearest: the nearest training snapshot",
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


#: What a selection unit is called in the tables: the baselines by method (their variants
#: are candidates), the networks by method and recipe, POD-Galerkin per variant.
UNIT_LABELS = {
    "projection": "POD projection (floor: needs the answer)",
    "pod_rbf": "POD-RBF",
    "pod_gpr": "POD-GPR",
    "pod_load": "G-ROM by POD interpolation in the load ([GROM] Remark 2.2)",
    "pod_nearest": "POD-nearest: the nearest training snapshot",
    "grom": "G-ROM (reconstructs: needs the FOM solution)",
}


def unit_of(method: str, variant: str) -> str:
    """The selection unit of a configuration: what one reported number stands for."""
    if method in ("ml", "podml"):
        return network_unit(method, network_parts(variant)[2])
    if method == "galerkin":
        return f"galerkin {variant}"
    return method


def unit_label(unit: str) -> str:
    if unit in UNIT_LABELS:
        return UNIT_LABELS[unit]
    method, rest = unit.split(" ", 1)
    if method == "galerkin":
        return label(method, rest)
    return f"{'ML' if method == 'ml' else 'POD-ML'} ({rest} recipe)"


def gather(inputs: dict, splits: list[str], basis_sizes: list[int], paper_epochs: int):
    """Per-snapshot test errors, per-fold costs and the selection scores of every method,
    long format, from the stored CSVs: the baselines', the Table 2 networks' (gathered by
    ml_gather), the POD-Galerkin folds' and the split networks'
    (rombench.stages.comparison.networks_stage)."""
    errors, costs, scores = [], [], []
    for split, e_csv, c_csv in zip(splits, inputs["baseline_errors"], inputs["baseline_costs"]):
        e, c = pd.read_csv(e_csv), pd.read_csv(c_csv)
        errors.append(e.assign(split=split))
        costs.append(c.assign(split=split))
    for s_csv in [*inputs.get("baseline_selection", []), *inputs.get("network_selection", [])]:
        scores.append(pd.read_csv(s_csv, keep_default_na=False, na_values=[""]))
    if "ml_errors" in inputs:
        e, c = kfold_networks(inputs, basis_sizes, paper_epochs)
        errors += e
        costs.append(c)
    for part in ("galerkin", "network"):  # their CSVs name their split
        for e_csv, c_csv in zip(inputs.get(f"{part}_errors", []), inputs.get(f"{part}_costs", [])):
            errors.append(pd.read_csv(e_csv))
            costs.append(pd.read_csv(c_csv))
    cols_e = KEY + ["fold", "held_out", "snapshot", "load", "e"]
    cols_c = KEY + ["fold", "offline_cpu_s", "online_cpu_s", "selection_cpu_s", "choice"]
    cols_c += TRAINING + GALERKIN + ["device"]
    errors = pd.concat([f.reindex(columns=cols_e) for f in errors], ignore_index=True)
    costs = pd.concat([f.reindex(columns=cols_c) for f in costs], ignore_index=True)
    costs["device"] = costs.device.fillna("cpu")  # the baselines and G-ROM run on the CPU
    scores = [f.reindex(columns=selection.COLUMNS) for f in scores if len(f)]
    scores = (
        pd.concat(scores, ignore_index=True) if scores else pd.DataFrame(columns=selection.COLUMNS)
    )
    for frame in (errors, costs, scores):
        frame["variant"] = frame.variant.fillna("")
    scores["chosen"] = scores.chosen.astype(bool)
    return errors, costs, scores


#: What the cost table records of a network's training, per fold: the epochs run, the
#: epoch whose weights were kept (the last without early stopping) and the final training
#: loss (scaled units; POD-ML: summed over its batched basis sizes).
TRAINING = ["epochs", "epoch_kept", "epoch_cap", "final_loss"]

#: What the cost table records of a POD-Galerkin fold (rombench.stages.galerkin): its load
#: paths, those that failed, their Newton iterations, the largest condition number of the
#: reduced tangent at a path's last load, and ECSW's sampled cells and faces.
GALERKIN = ["paths", "failed_paths", "iterations", "condition", "cells", "faces"]


def with_epoch_caps(costs: pd.DataFrame, scene_cfg: dict) -> pd.DataFrame:
    """``costs`` with, per network fold, its epoch cap (as its fold file recorded it, else
    the configured cap of its recipe, the ``ml`` keys rombench.stages.grom.train_settings
    reads) and ``at_cap``: whether the cap, not the patience, ended the training of the
    configuration (it ran every epoch and its kept epoch is within the patience of the
    last, so its validation loss was still falling; the paper's recipe, with no early
    stopping, always ends there). Other methods get NaN."""
    ml = scene_cfg["ml"]
    limits = {  # recipe -> (configured cap, patience)
        "paper": (ml["epochs"], ml["epochs"]),
        "converged": (ml["converged"]["epochs"], ml["converged"]["patience"]),
    }
    costs = costs.copy()
    net = costs.method.isin(["ml", "podml"])
    recipe = costs.variant.where(net, "").map(lambda v: network_parts(v)[2] if v else "")
    configured = recipe.map(lambda r: limits.get(r, (np.nan, np.nan)))
    cap = costs.get("epoch_cap", pd.Series(np.nan, index=costs.index)).astype(float)
    cap = cap.fillna(configured.map(lambda t: t[0]).astype(float))
    patience = configured.map(lambda t: t[1]).astype(float)
    costs["epoch_cap"] = cap.where(net)
    ran_out = (costs.epochs >= cap) & (cap - costs.epoch_kept < patience)
    costs["at_cap"] = ran_out.where(net)
    return costs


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
        model |= {"threads": 1, "cv_split": split}
        per_fold = {}
        for fold, h in g.groupby("fold"):
            c = cost.loc[(*key, fold)]
            c = c.iloc[0] if isinstance(c, pd.DataFrame) else c
            model["device"] = c.get("device", "cpu")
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


def fixed_choices(scene_cfg: dict, errors: pd.DataFrame, scored: set) -> pd.DataFrame:
    """Per (split, fold, unit) that no fold scored (``scored``: its (split, unit) pairs),
    the configuration fixed a priori from the candidates that were run, never from their
    errors: a unit's only candidate; the paper recipe's networks the paper's
    (``comparison.selection.paper_recipe``; the largest trained basis size up to it, the
    first trained architecture where the paper's was not); POD-Galerkin and the projection
    floor their largest basis."""
    paper = scene_cfg["comparison"]["selection"]["paper_recipe"]
    rows = []
    configs = errors[KEY + ["fold"]].drop_duplicates()
    configs = configs.assign(unit=[unit_of(m, v) for m, v in zip(configs.method, configs.variant)])
    for (split, fold, unit), g in configs.groupby(["split", "fold", "unit"], sort=False):
        if (split, unit) in scored:
            continue
        method = g.method.iloc[0]
        if len(g) == 1 and method not in ("galerkin", "projection"):
            pick, how = g.iloc[0], "the only candidate"
        elif unit == network_unit("ml", "paper"):
            arch = [network_parts(v)[:2] for v in g.variant]
            pick = (
                g.iloc[arch.index(tuple(paper["ml_architecture"]))]
                if tuple(paper["ml_architecture"]) in arch
                else g.iloc[0]
            )
            how = "fixed a priori: the paper's network (no validation rows)"
        elif unit == network_unit("podml", "paper"):
            below = g[g.basis_size <= paper["podml_basis_size"]]
            pick = (
                below.loc[below.basis_size.idxmax()] if len(below) else g.loc[g.basis_size.idxmin()]
            )
            how = "fixed a priori: the paper's basis size (no validation rows)"
        elif method in ("galerkin", "projection"):
            pick = g.loc[g.basis_size.idxmax()]
            how = "fixed a priori: the largest basis" + (
                " (a bound)" if method == "projection" else ""
            )
        else:
            raise ValueError(f"comparison: {unit} on {split} fold {fold} has no selection scores")
        rows.append(
            {"split": split, "fold": fold, "unit": unit, "method": method}
            | {"variant": pick.variant, "basis_size": int(pick.basis_size)}
            | {"E_inner": np.nan, "n_inner": 0, "chosen": True, "how": how}
        )
    return pd.DataFrame(rows, columns=selection.COLUMNS)


def fold_choices(scene_cfg: dict, errors: pd.DataFrame, scores: pd.DataFrame) -> pd.DataFrame:
    """Every fold's chosen configuration per unit: the scored choices and the fixed ones."""
    scored = set(zip(scores.split, scores.unit))
    chosen = scores[scores.chosen]
    fixed = fixed_choices(scene_cfg, errors, scored)
    return pd.concat([f for f in (chosen, fixed) if len(f)], ignore_index=True)[selection.COLUMNS]


def selected_errors(errors: pd.DataFrame, choices: pd.DataFrame) -> pd.DataFrame:
    """The test rows of each fold's chosen configuration, tagged with their unit."""
    c = choices[["split", "fold", "unit", "method", "variant", "basis_size"]]
    return errors.merge(c, on=["split", "fold", "method", "variant", "basis_size"])


def _configuration(g: pd.DataFrame) -> str:
    """The folds' choices of one unit, most frequent first: 'l = 100, shared (7 of 8)'."""
    counts = (
        g.groupby(["variant", "basis_size"], sort=False)
        .size()
        .sort_values(ascending=False, kind="stable")
    )
    parts = []
    for (variant, l), n in counts.items():
        text = ", ".join(p for p in (f"l = {int(l)}" if l > 0 else "", variant) if p)
        parts.append(f"{text} ({n} of {len(g)})")
    return "; ".join(parts)


def oracle(table: pd.DataFrame) -> pd.DataFrame:
    """Per (split, unit) the configuration of smallest ``E_cv`` on the test rows: a bound
    that needs the answer (it chooses on the rows it is scored on), never a result."""
    t = table.assign(
        unit=[unit_of(m, v) for m, v in zip(table.method, table.variant)],
        E=table.E_cv.fillna(np.inf),  # failed: never the best
    )
    idx = t.groupby(["split", "unit"], sort=False).E.idxmin()
    return t.loc[idx.to_numpy()].drop(columns="E").reset_index(drop=True)


def selected_table(
    errors: pd.DataFrame, costs: pd.DataFrame, choices: pd.DataFrame, table: pd.DataFrame
) -> pd.DataFrame:
    """One row per (split, unit): the measures of the module over the test rows of each
    fold's chosen configuration, the choices, the oracle's E and the selection gap, and
    the costs of the chosen configurations (offline: the fit, mean over folds; online:
    median over folds; selection: the CPU of the fold's inner split, refitting every
    baseline together, mean over folds; the networks choose on rows they hold back
    anyway, at no extra cost)."""
    sel = selected_errors(errors, choices)
    costs = costs.reindex(
        columns=list(dict.fromkeys([*costs.columns, "selection_cpu_s", *TRAINING, "at_cap"]))
    )
    cost = costs.merge(
        choices[["split", "fold", "method", "variant", "basis_size"]],
        on=["split", "fold", "method", "variant", "basis_size"],
    )
    cost = cost.assign(unit=[unit_of(m, v) for m, v in zip(cost.method, cost.variant)])
    best = oracle(table).set_index(["split", "unit"])
    rows = []
    for (split, unit), g in sel.groupby(["split", "unit"], sort=False):
        m = _measures(g.e.to_numpy())
        per_fold = g.groupby("fold").e.apply(lambda e: metrics.total_error(e.to_numpy()))
        ch = choices[(choices.split == split) & (choices.unit == unit)]
        c = cost[(cost.split == split) & (cost.unit == unit)]
        o = best.loc[(split, unit)]
        mode = ch.groupby(["variant", "basis_size"], sort=False).size().idxmax()
        rows.append(
            {"split": split, "unit": unit, "method": ch.method.iloc[0]}
            | {"variant": mode[0], "basis_size": int(mode[1]), "chosen": _configuration(ch)}
            | {"how": ch.how.iloc[0], "failed_rows": int(g.e.isna().sum())}
            | {"E_cv": m["E_total"], "E_fold_mean": per_fold.mean()}
            | {"E_fold_min": per_fold.min(), "E_fold_max": per_fold.max()}
            | {"rel_median": m["rel_l2_median"], "rel_p95": m["rel_l2_p95"]}
            | {"n_test": len(g), "folds": per_fold.size}
            | {"E_oracle": o.E_cv, "oracle_variant": o.variant}
            | {"oracle_basis_size": int(o.basis_size), "gap": m["E_total"] / o.E_cv}
            | {"offline_cpu_s": c.offline_cpu_s.mean(), "online_cpu_s": c.online_cpu_s.median()}
            | {"selection_cpu_s": c.selection_cpu_s.mean() if unit != "projection" else np.nan}
            | {"epochs": c.epochs.mean(), "epoch_kept": c.epoch_kept.mean()}
            | {"epoch_cap": c.epoch_cap.max(), "folds_at_cap": c.at_cap.sum(min_count=1)}
            | {"final_loss": c.final_loss.median()}
            | {"device": ", ".join(sorted(set(c.get("device", pd.Series(["cpu"])))))}
        )
    return pd.DataFrame(rows).sort_values(["split", "E_cv"], kind="stable").reset_index(drop=True)


def selected_metric_rows(scene: str, selected: pd.DataFrame) -> list[MetricRow]:
    """The selected numbers in the metrics.csv contract: per (split, unit) a ``selected``
    row of E_total, rel_l2_median and rel_l2_p95 over the split's test rows (each fold's
    chosen configuration), named by the most frequent choice; the headline reads these."""
    rows = []
    for r in selected[selected.method != "projection"].itertuples():
        if not np.isfinite(r.E_cv):  # a failed POD-Galerkin path: no measure
            continue
        net = r.method in ("ml", "podml")
        width, depth, _ = network_parts(r.variant) if net else (0, 0, "")
        model = {"scene": scene, "method": r.method, "variant": r.variant}
        model |= {"basis_size": int(r.basis_size), "width": width, "depth": depth, "fold": -1}
        model |= {"offline_s": float(r.offline_cpu_s), "online_s": float(r.online_cpu_s)}
        model |= {"online_kind": "per_snapshot", "threads": 1}
        model |= {"device": getattr(r, "device", "cpu"), "cv_split": r.split}
        measures = {"E_total": r.E_cv, "rel_l2_median": r.rel_median, "rel_l2_p95": r.rel_p95}
        rows += tables.metric_rows(model, measures, "selected", r.n_test)
    return rows


def _g(value: float, scale: float = 1.0) -> str:
    return "-" if not np.isfinite(value) else f"{scale * value:.3g}"


def readable(table: pd.DataFrame) -> pd.DataFrame:
    """The selected table as the README and summary show it."""
    return pd.DataFrame(
        {
            "split": table.split,
            "method": table.unit.map(unit_label),
            "chosen in the folds (of the folds)": table.chosen,
            "E": table.E_cv.map(_g),
            "oracle E (chosen on the test rows: a bound)": table.E_oracle.map(_g),
            "gap": table.gap.map(lambda v: "-" if not np.isfinite(v) else f"{v:.2f}"),
            "fold E: mean (min-max)": [
                "-" if not np.isfinite(a) else f"{a:.3g} ({b:.3g}-{c:.3g})"
                for a, b, c in zip(table.E_fold_mean, table.E_fold_min, table.E_fold_max)
            ],
            "rel. error median / p95": [
                f"{a:.2%} / {b:.2%}" for a, b in zip(table.rel_median, table.rel_p95)
            ],
            "offline CPU s per fold": table.offline_cpu_s.map(_g),
            "selection CPU s per fold (every baseline together)": table.selection_cpu_s.map(_g),
            "online CPU ms per snapshot": [_g(t, 1e3) for t in table.online_cpu_s],
            "epochs run / kept (fold mean), cap": [
                "-" if not np.isfinite(a) else f"{a:.0f} / {b:.0f}, {c:.0f}"
                for a, b, c in zip(table.epochs, table.epoch_kept, table.epoch_cap)
            ],
            "folds ended by the cap": [
                "-" if not np.isfinite(n) else f"{n:.0f} of {k:.0f}"
                for n, k in zip(table.folds_at_cap, table.folds)
            ],
        }
    )


def gap_table(selected: pd.DataFrame) -> pd.DataFrame:
    """The selection gap per split and method: selected E, the oracle's, their ratio, and
    how each was chosen."""
    t = selected[selected.method != "projection"]
    return pd.DataFrame(
        {
            "split": t.split,
            "method": t.unit.map(unit_label),
            "E selected": t.E_cv,
            "chosen in the folds": t.chosen,
            "how": t.how,
            "E oracle": t.E_oracle,
            "oracle configuration": [
                ", ".join(p for p in (f"l = {l}" if l > 0 else "", v) if p)
                for l, v in zip(t.oracle_basis_size, t.oracle_variant)
            ],
            "E selected / E oracle": t.gap,
        }
    )


def choices_table(choices: pd.DataFrame, costs: pd.DataFrame) -> pd.DataFrame:
    """Every fold's choice per unit with its inner error and what the fit says of itself
    (the RBF's smoothing and shape, the GP's fitted kernel and warnings; a network's
    epochs run and kept, its cap and whether the cap ended it)."""
    said = costs.reindex(
        columns=["split", "fold", "method", "variant", "basis_size", "choice"]
        + ["epochs", "epoch_kept", "epoch_cap", "at_cap"]
    )
    t = choices.merge(said, on=["split", "fold", "method", "variant", "basis_size"], how="left")
    return t.assign(choice=t.choice.fillna("")).sort_values(["split", "unit", "fold"])


def by_group(selected_rows: pd.DataFrame, column: str) -> pd.DataFrame:
    """``E`` per value of ``column`` (held-out set, load) of each unit's selected rows."""
    rows = []
    for (split, unit), g in selected_rows.groupby(["split", "unit"], sort=False):
        for value, h in g.groupby(column):
            rows.append(
                {"split": split, "method": unit_label(unit), column: value}
                | {"E": metrics.total_error(h.e.to_numpy()), "n": len(h)}
            )
    return pd.DataFrame(rows)


def pareto(
    table: pd.DataFrame,
    selected: pd.DataFrame,
    split: str,
    path,
    grom: pd.DataFrame | None = None,
) -> None:
    """(a) the selected E of each method against its online CPU time per snapshot;
    (b) every candidate's E on the test rows against the basis size (the oracle's view),
    the projection floor dashed (and on kfold the G-ROM, which reconstructs)."""
    t = table[table.split == split]
    fig, (a, b) = plt.subplots(1, 2, figsize=(12, 6.4), layout="constrained")
    sel = selected[(selected.split == split) & (selected.method != "projection")]
    for i, r in enumerate(sel.itertuples()):
        a.plot(1e3 * r.online_cpu_s, r.E_cv, "o", c=TAB20(i % 20), label=unit_label(r.unit))
        a.plot(1e3 * r.online_cpu_s, r.E_oracle, "x", c=TAB20(i % 20))
    for i, ((method, variant), g) in enumerate(t.groupby(["method", "variant"], sort=False)):
        if method == "ml":
            continue
        g = g.sort_values("basis_size")
        style = "--" if method == "projection" else "o-"
        color = "k" if method == "projection" else TAB20(i % 20)
        b.plot(g.basis_size, g.E_cv, style, c=color, label=label(method, variant), ms=3)
    if grom is not None:
        b.plot(grom.basis_size, grom.E, "k:", label=label("grom", "consistent"))
    for ax in (a, b):
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.grid(True, which="both", alpha=0.3)
        ax.set_ylabel("E over the test rows (each by the model that held it out)")
    a.set_title("chosen in the folds (o); oracle, chosen on the test rows (x)", fontsize=9)
    b.set_title("every candidate on the test rows (the oracle's view)", fontsize=9)
    a.set_xlabel("online CPU time per snapshot (ms, one thread)")
    b.set_xlabel("POD basis size l")
    for ax in (a, b):  # below the axes: the points and curves stay visible
        ax.legend(fontsize=6, loc="upper left", bbox_to_anchor=(0.0, -0.14), ncol=2)
    fig.suptitle(f"split {split}")
    save_figure(fig, path)


def winners(selected: pd.DataFrame) -> list[str]:
    """One sentence per split: the predictor of smallest selected E, the next, the floor."""
    lines = []
    for split, g in selected.groupby("split", sort=False):
        pred = g[~g.method.isin(["projection", "grom"])].sort_values("E_cv")
        floor = g[g.method == "projection"]
        if pred.empty:
            continue
        w = pred.iloc[0]
        text = f"- `{split}`: {unit_label(w.unit)} ({w.chosen}), E = {w.E_cv:.3g}"
        if len(pred) > 1:
            r = pred.iloc[1]
            text += f"; next {unit_label(r.unit)}, E = {r.E_cv:.3g}"
        if not floor.empty:
            text += f"; projection floor E = {floor.E_cv.min():.3g} at l = {floor.basis_size.max()}"
        lines.append(text + ".")
    return lines


def summary_part(scene_cfg: dict, selected: pd.DataFrame, table_md: str) -> str:
    c = scene_cfg["comparison"]
    return "\n".join(
        [
            "### The fair comparison (ours)",
            "",
            (
                "Each method's configuration chosen in every fold on its training rows "
                "(an inner split of the same kind; the converged networks on their "
                "validation rows; fixed a priori where no fold chooses); E over the split's "
                "test rows, each predicted by the model that held it out; the oracle "
                "(chosen on the test rows) is a bound. Splits: "
                f"{', '.join(c['splits'])}; basis sizes {c['basis_sizes']}. Smallest E:"
            ),
            "",
            *winners(selected),
            "",
            table_md,
        ]
    )


def grom_reference(inputs: dict) -> tuple[pd.DataFrame, dict] | None:
    """The kfold G-ROM (consistent load: it reconstructs) per basis size, and its row for
    the table at its best size (a bound twice over: it needs the FOM solution and its l
    is chosen on the rows)."""
    if "grom_errors" not in inputs:
        return None
    g = pd.read_csv(inputs["grom_errors"])
    g = g[g.variant == "consistent"]
    per_l = g.groupby("basis_size").e.apply(lambda e: metrics.total_error(e.to_numpy()))
    per_l = per_l.rename("E").reset_index()
    l = int(per_l.loc[per_l.E.idxmin(), "basis_size"])
    rel = np.sqrt(g[g.basis_size == l].e.to_numpy())
    row = {"split": "kfold", "unit": "grom", "method": "grom", "variant": "consistent"}
    row |= {"basis_size": l, "chosen": f"l = {l}, on the rows (a bound)", "E_cv": per_l.E.min()}
    row |= {"rel_median": np.median(rel), "rel_p95": np.percentile(rel, 95)}
    row |= {"E_oracle": per_l.E.min(), "gap": 1.0}
    return per_l, row


def report(scene: str, scene_cfg: dict, inputs: dict, outputs: dict) -> None:
    c = scene_cfg["comparison"]
    errors, costs, scores = gather(inputs, c["splits"], c["basis_sizes"], scene_cfg["ml"]["epochs"])
    costs = with_epoch_caps(costs, scene_cfg)
    table = summarise(errors, costs)
    choices = fold_choices(scene_cfg, errors, scores)
    counts = choices.groupby(KEY).size().rename("chosen_folds")
    table = table.join(counts, on=KEY).assign(
        chosen_folds=lambda t: t.chosen_folds.fillna(0).astype(int)
    )
    selected = selected_table(errors, costs, choices, table)
    write_metrics(
        outputs["metrics"],
        metric_rows(scene, errors, costs) + selected_metric_rows(scene, selected),
    )
    write_table(table.round(6), outputs["full"])
    write_table(gap_table(selected).round(6), outputs["selection"])
    write_table(choices_table(choices, costs).round(6), outputs["choices"])
    if "galerkin" in outputs:
        write_table(galerkin_table(table), outputs["galerkin"])
    rows = selected_errors(errors, choices)
    rows = rows[rows.method != "projection"]
    write_table(by_group(rows, "load").round(6), outputs["by_load"])
    if "leave_one_set_out" in c["splits"]:
        sets = rows[rows.split == "leave_one_set_out"]
        write_table(by_group(sets, "held_out").round(6), outputs["by_set"])
    reference = grom_reference(inputs) if "kfold" in c["splits"] else None
    shown = selected
    if reference is not None:
        shown = pd.concat([selected, pd.DataFrame([reference[1]])], ignore_index=True)
    md = write_table(readable(shown), outputs["table"])
    io.atomic_write_text(outputs["summary"], summary_part(scene_cfg, selected, md))
    for split in c["splits"]:
        grom = reference[0] if reference is not None and split == "kfold" else None
        pareto(table, selected, split, outputs[f"fig_{split}"], grom)
