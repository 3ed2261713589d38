"""The fair comparison on a static scene: every method on splits that test prediction.

:func:`baselines_stage` fits, on every fold of one split (:mod:`rombench.rom.splits`),
the POD basis of the training rows and the interpolation baselines of its coefficients
(:mod:`rombench.rom.pod_rbf`, :mod:`rombench.rom.pod_gpr`), and scores each on the
fold's test rows, beside the projection floor ``Psi Psi^T u`` of that basis (the error
no method using the basis can beat; it needs the answer, so it is a bound, not a
predictor). :func:`networks_stage` gathers one split's network folds (ML, POD-ML, each
recipe: their own jobs) into the same CSV form; the report (rombench.report.comparison)
reads those, the Table 2 networks and the POD-Galerkin folds into
``tables/comparison.{csv,md}``, the error per held-out parameter set and per load, and a
Pareto figure per split.

Measures over a split's test rows (each row predicted by the fold model that held it out):
the cross-validated ``E = sqrt(sum_i e_i)`` (:mod:`rombench.rom.metrics`), the median and
95th percentile of the per-snapshot relative error ``sqrt(e_i)``, and per fold ``E`` (mean
and range over folds).
"""

from __future__ import annotations

import logging
from pathlib import Path

import numpy as np
import pandas as pd

from rombench import io
from rombench.errors import ConfigError
from rombench.io.tables import network_variant
from rombench.rom import metrics, pod_gpr, pod_load, pod_nearest, pod_rbf, selection, splits
from rombench.rom.pod import pod
from rombench.stages.grom import problems_per_set, read_fom, scene_folds
from rombench.util.timing import Stopwatch, time_call

log = logging.getLogger(__name__)


def check_sizes(scene_cfg: dict, folds: list[splits.Fold]) -> list[int]:
    """The configured basis sizes, refused before any fit if a fold has too few rows."""
    sizes = sorted(scene_cfg["comparison"]["basis_sizes"])
    for f in folds:
        if sizes[-1] > f.train.size:
            raise ConfigError(
                f"comparison.basis_sizes: {sizes[-1]} modes asked for, but split {f.split} "
                f"fold {f.index} ({f.label}) has only {f.train.size} training rows"
            )
    return sizes


def _fits(
    scene_cfg: dict,
    x,
    zeta,
    sizes,
    where: str,
    sets: np.ndarray | None,
    split: str,
    loads: np.ndarray | None = None,
    modes_free: np.ndarray | None = None,
    loads_cpu: float = 0.0,
):
    """(method, variant) -> fitted object with ``predict(x, size)`` and ``choice(x, size)``
    (what its row says it chose), and its fit CPU time;
    ``sets``: the parameter set of each training row (POD-RBF's choice by set, where
    ``comparison.rbf.selection`` says so for ``split``); ``loads`` (the training rows'
    external loads on the free dofs), ``modes_free`` (the basis there) and ``loads_cpu``
    (the CPU time of assembling those loads, charged to its fit): for POD-load."""
    c = scene_cfg["comparison"]
    out = {}
    if "pod_nearest" in c["methods"]:
        with Stopwatch(threads=1) as sw:
            fit = pod_nearest.PodNearest.fit(x, zeta)
        out[("pod_nearest", "")] = (fit, sw.cpu_s)
    if "pod_load" in c["methods"]:
        with Stopwatch(threads=1) as sw:
            fit = pod_load.PodLoad.fit(
                x, zeta, loads, modes_free, sizes, where, c["pod_load"]["smoothing"]
            )
        out[("pod_load", "cubic")] = (fit, sw.cpu_s + loads_cpu)
    if "pod_rbf" in c["methods"]:
        r = c["rbf"]
        groups = sets if r["selection"][split] == "leave_one_set_out" else None
        for kernel in r["kernels"]:
            with Stopwatch(threads=1) as sw:
                fit = pod_rbf.PodRbf.fit(
                    x,
                    zeta,
                    sizes,
                    kernel,
                    r["smoothing"],
                    r["epsilon"],
                    r["max_condition"],
                    where,
                    groups,
                )
            out[("pod_rbf", kernel)] = (fit, sw.cpu_s)
    if "pod_gpr" in c["methods"]:
        g = c["gpr"]
        for sharing in g["sharing"]:
            for normalize in g["normalize_y"]:
                with Stopwatch(threads=1) as sw:
                    fit = pod_gpr.PodGpr.fit(
                        x,
                        zeta,
                        sizes,
                        sharing,
                        g["restarts"],
                        c["seed"],
                        normalize,
                        g["noise_bounds"],
                    )
                out[("pod_gpr", pod_gpr.variant_name(sharing, normalize))] = (fit, sw.cpu_s)
    return out


def fit_fold(
    scene_cfg: dict,
    x: np.ndarray,
    U: np.ndarray,
    fold: splits.Fold,
    sizes,
    where="",
    sets: np.ndarray | None = None,
    loads: tuple[np.ndarray, np.ndarray] | None = None,
    loads_cpu: float = 0.0,
):
    """The POD basis of the fold's training rows (uncentred, as [GROM]) and every
    baseline fitted to their coefficients; reads ``U[fold.train]`` (and ``sets``, each
    snapshot's parameter set, and ``loads``, the free dofs and every snapshot's external
    load there, at the training rows, assembled in ``loads_cpu`` per snapshot) only."""
    with Stopwatch(threads=1) as sw:
        basis = training_basis(
            scene_cfg, U[fold.train], sizes[-1], f"{where}comparison.basis_sizes"
        )
    zeta = basis.project(U[fold.train])
    groups = None if sets is None else sets[fold.train]
    free, f = loads if loads is not None else (None, None)
    fits = _fits(
        scene_cfg,
        x[fold.train],
        zeta,
        sizes,
        where,
        groups,
        fold.split,
        None if f is None else f[fold.train],
        None if free is None else basis.modes[free],
        loads_cpu * fold.train.size,
    )
    return basis, sw.cpu_s, fits


def external_loads(scene_cfg: dict, snaps) -> tuple[np.ndarray, np.ndarray]:
    """The free dofs and each snapshot's external load there (n_snapshots, n_free), at its
    FOM displacement and load (the last parameter): what POD-load interpolates."""
    problems = problems_per_set(scene_cfg, snaps)
    U, load = snaps.fields["displacement"], snaps.params[:, -1]
    f = [problems[int(r)].tangent_and_load(U[i], load[i])[1] for i, r in enumerate(snaps.run)]
    return problems[0].free, np.stack(f)


def training_basis(scene_cfg: dict, U_train: np.ndarray, n_modes: int, key: str):
    """The POD of a fold's training rows (uncentred, as [GROM]) to ``n_modes``; refused,
    naming ``key``, when the rows have fewer modes above rounding."""
    basis = pod(U_train, "nomean", scene_cfg["pod"]["method"], max_modes=n_modes)
    if basis.size < n_modes:
        raise ConfigError(
            f"{key} asks for {n_modes} modes, the training rows have {basis.size} above rounding"
        )
    return basis


def inner_scores(
    scene_cfg: dict, snaps, outer: splits.Fold, sizes: list[int], loads, loads_cpu: float
) -> pd.DataFrame:
    """Every baseline candidate (method, variant, basis size) of the outer fold ``outer``
    scored on its inner split (rombench.rom.selection.inner_folds: training rows only):
    basis and fit on each inner training part, ``E_inner`` over all inner validation rows,
    infinite where a fit failed. Sizes above an inner part's rows are no candidates."""
    c = scene_cfg["comparison"]
    s = c["selection"]
    x, U = snaps.params, snaps.fields["displacement"]
    inner = selection.inner_folds(
        outer,
        x,
        snaps.run,
        n_inner=s["inner_folds"],
        seed=c["seed"],
        validation_band=s["validation_band"],
        group_names=list(scene_cfg["parameter_sets"]),
    )
    usable = [l for l in sizes if l <= min(f.train.size for f in inner)]
    if not usable:
        raise ConfigError(
            f"comparison.basis_sizes: split {outer.split} fold {outer.index} ({outer.label}): "
            f"no size fits its inner folds' {min(f.train.size for f in inner)} training rows"
        )
    sums: dict[tuple[str, str, int], list[np.ndarray]] = {}
    for f in inner:
        where = f"split {outer.split} fold {outer.index} {f.label}: "
        basis, _, fits = fit_fold(scene_cfg, x, U, f, usable, where, snaps.run, loads, loads_cpu)
        truth = U[f.test]
        for (method, variant), (fit, _) in fits.items():
            for l in usable:
                modes = basis.modes[:, :l]
                failed = l in getattr(fit, "failed", {})
                e = (
                    np.full(f.test.size, np.nan)
                    if failed
                    else metrics.relative_squared_errors(fit.predict(x[f.test], l) @ modes.T, truth)
                )
                sums.setdefault((method, variant, l), []).append(e)
    how = f"inner {outer.split}: {len(inner)} fold(s) of the training rows"
    rows = [
        {"split": outer.split, "fold": outer.index, "unit": method, "method": method}
        | {"variant": variant, "basis_size": l, "E_inner": selection.inner_error(np.concatenate(e))}
        | {"n_inner": int(sum(v.size for v in e)), "how": how}
        for (method, variant, l), e in sums.items()
    ]
    return selection.choose(pd.DataFrame(rows))


def baselines_stage(
    scene_cfg: dict, snapshots_path, split: str, errors_csv, costs_csv, selection_csv
) -> tuple[Path, Path, Path]:
    """Per fold of ``split``: every baseline candidate scored on the fold's inner split and
    the least chosen (:func:`inner_scores`), then the POD of all training rows, every
    baseline fitted on them and each scored on the fold's test rows. Writes the
    per-snapshot errors (test rows only, every candidate: the oracle's bound needs them),
    per (method, variant, size, fold) the offline and online CPU times, and the inner
    scores with each fold's choice."""
    snaps = read_fom(snapshots_path, scene_cfg)
    x, U = snaps.params, snaps.fields["displacement"]
    folds = scene_folds(scene_cfg, snaps, split)
    sizes = check_sizes(scene_cfg, folds)
    repeats = scene_cfg["comparison"]["timing_repeats"]
    loads, loads_cpu = None, 0.0
    if "pod_load" in scene_cfg["comparison"]["methods"]:
        with Stopwatch(threads=1) as sw:
            loads = external_loads(scene_cfg, snaps)
        loads_cpu = sw.cpu_s / snaps.n_snapshots  # per snapshot, charged to POD-load offline
    errors, costs, chosen = [], [], []
    for f in folds:
        where = f"split {split} fold {f.index} ({f.label}): "
        with Stopwatch(threads=1) as sw:
            chosen.append(inner_scores(scene_cfg, snaps, f, sizes, loads, loads_cpu))
        log.info("%sinner selection in %.1f s of CPU", where, sw.cpu_s)
        selection_cpu = sw.cpu_s
        basis, pod_cpu, fits = fit_fold(
            scene_cfg, x, U, f, sizes, where, snaps.run, loads, loads_cpu
        )
        truth = U[f.test]

        def score(
            method,
            variant,
            l,
            pred,
            offline,
            online,
            choice="",
            failed=False,
            f=f,
            truth=truth,
            selection_cpu=selection_cpu,
        ):
            # a size the fit failed at (POD-load: fit.failed, named in its choice) scores
            # NaN: no error
            e = (
                np.full(len(truth), np.nan)
                if failed
                else metrics.relative_squared_errors(pred, truth)
            )
            key = {"method": method, "variant": variant, "basis_size": l, "fold": f.index}
            key["held_out"] = f.label
            errors.append(
                pd.DataFrame(
                    key
                    | {"snapshot": f.test, "run": snaps.run[f.test], "load": x[f.test, -1], "e": e}
                )
            )
            costs.append(
                key
                | {"offline_cpu_s": offline, "online_cpu_s": online, "choice": choice}
                | {"selection_cpu_s": selection_cpu}
            )

        for l in sizes:
            modes = np.ascontiguousarray(basis.modes[:, :l])
            score("projection", "", l, (truth @ modes) @ modes.T, pod_cpu, np.nan)
        for (method, variant), (fit, fit_cpu) in fits.items():
            for l in sizes:
                modes = np.ascontiguousarray(basis.modes[:, :l])

                def online(xq, fit=fit, l=l, modes=modes):  # coefficients, then u = Psi_l zeta
                    return fit.predict(xq, l) @ modes.T

                _, t = time_call(online, x[f.test[:1]], repeats=repeats, threads=1)
                failed = l in getattr(fit, "failed", {})  # only POD-load can fail at a size
                pred, choice = online(x[f.test]), fit.choice(x[f.test], l)
                score(method, variant, l, pred, pod_cpu + fit_cpu, t.cpu_s, choice, failed)
        log.info("%sdone (%d training rows, %d test rows)", where, f.train.size, f.test.size)
    errors_frame = pd.concat(errors, ignore_index=True)
    costs_frame = pd.DataFrame(costs)
    chosen_frame = pd.concat(chosen, ignore_index=True)
    io.atomic_write_text(errors_csv, errors_frame.to_csv(index=False))
    io.atomic_write_text(costs_csv, costs_frame.to_csv(index=False))
    io.atomic_write_text(selection_csv, chosen_frame.to_csv(index=False))
    return Path(errors_csv), Path(costs_csv), Path(selection_csv)


def network_folds(paths: list, snaps: io.Snapshots, basis_sizes: list[int]):
    """The test rows, costs and selection scores of network fold files
    (``rombench.stages.grom.ml_fold_stage``, ``podml_fold_stage``: ML or POD-ML, any split
    and recipe, both read from the file), for the basis sizes of ``basis_sizes`` a POD-ML
    file trained (ML: size 0). A file with validation rows (the converged recipe) scores
    each candidate there (``E_inner``, rombench.rom.selection): the rows it stopped on."""
    names = list(snaps.config["parameter_sets"])
    errors, costs, scores = [], [], []
    for path in paths:
        a, attrs = io.read_arrays_h5(path)
        split, method = attrs.get("split", "kfold"), "podml" if a["e"].ndim == 2 else "ml"
        test, validation = a["heldout"], a.get("validation", np.array([], int))
        held = names[int(snaps.run[test[0]])] if split == "leave_one_set_out" else ""
        variant = network_variant(attrs["width"], attrs["depth"], attrs.get("recipe", "paper"))
        e = a["e"] if method == "podml" else a["e"][None]
        trained = a.get("basis_sizes", np.arange(1, e.shape[0] + 1)).tolist()
        sizes = [l for l in basis_sizes if l in trained] if method == "podml" else [0]
        for l in sizes:
            member = trained.index(l) if method == "podml" else 0
            row = {"method": method, "variant": variant, "basis_size": l}
            row |= {"fold": attrs["fold"], "split": split}
            errors.append(
                pd.DataFrame(
                    row
                    | {"held_out": held, "snapshot": test}
                    | {"load": snaps.params[test, -1], "e": e[member, test]}
                )
            )
            kept = a["best_epoch"][member] if "best_epoch" in a else a["loss"].size - 1
            costs.append(
                row
                | {"offline_cpu_s": a["offline_cpu_s"].item()}
                | {"online_cpu_s": float(a["online_cpu_s"].ravel()[member])}
                | {"epochs": a["loss"].size, "epoch_kept": int(kept) + 1}
                | {"epoch_cap": attrs.get("epoch_cap", np.nan)}
                | {"final_loss": float(a["loss"][-1]), "device": attrs.get("device", "cpu")}
            )
            if validation.size:
                recipe = attrs.get("recipe", "paper")
                scores.append(
                    row
                    | {"unit": selection.network_unit(method, recipe)}
                    | {"E_inner": selection.inner_error(e[member, validation])}
                    | {"n_inner": int(validation.size), "how": f"validation rows of {split}"}
                )
    if scores:
        chosen = selection.choose(pd.DataFrame(scores))
    else:
        chosen = pd.DataFrame(columns=selection.COLUMNS)
    return pd.concat(errors, ignore_index=True), pd.DataFrame(costs), chosen


def networks_stage(
    scene_cfg: dict, snapshots_path, fold_files: list, errors_csv, costs_csv, selection_csv
):
    """The split networks' part of the comparison: :func:`network_folds` of one split's
    fold files, written as the baselines' are (per-snapshot test errors, per-fold costs
    with the training record, the selection scores on the validation rows and each fold's
    choice), so that the comparison report reads CSVs only and its table can be redrawn
    from the stored results without the fold files."""
    if not fold_files:
        raise ConfigError("comparison networks: no fold files given (comparison.networks)")
    snaps = read_fom(snapshots_path, scene_cfg)
    errors, costs, chosen = network_folds(fold_files, snaps, scene_cfg["comparison"]["basis_sizes"])
    io.atomic_write_text(errors_csv, errors.to_csv(index=False))
    io.atomic_write_text(costs_csv, costs.to_csv(index=False))
    io.atomic_write_text(selection_csv, chosen.to_csv(index=False))
    return Path(errors_csv), Path(costs_csv), Path(selection_csv)
