"""Stages of the [GROM] study on a static scene: POD, linearized G-ROM, ML and POD-ML.

A static scene (``torn_spheroid``, the paper's; ``spring_chain``, the worked example of
docs/extending.md) is a FOM module in :data:`rombench.fom.STATIC_SCENES`; the
stages find it from the ``scene`` stored in the snapshot file.

Each function reads earlier stages' files and writes its own (atomically, finite-checked).
Errors use one definition for every method (``rombench.rom.metrics``): per snapshot
``e_i = ||u - u_fom||^2 / ||u_fom||^2`` and ``E = sqrt(sum_i e_i)``. Splits: ``all`` (the
paper's evaluation on all snapshots), ``heldout`` (the validation fold only).
"""

from __future__ import annotations

import logging
from pathlib import Path

import numpy as np
import pandas as pd

from rombench import io
from rombench.config import config_hash
from rombench.errors import ConfigError, ResultFileError
from rombench.fom import fom_module
from rombench.io.tables import MetricRow, metric_rows, metrics_frame, write_metrics
from rombench.rom import grom, metrics, selection, splits
from rombench.rom.pod import RIC_READINGS, pod, size_for_ric
from rombench.util.timing import Stopwatch, fixed_threads, time_call

log = logging.getLogger(__name__)


def read_fom(path: str | Path, scene_cfg: dict) -> io.Snapshots:
    """The FOM snapshots, refused if written for another config or an unknown scene."""
    snaps = io.read_snapshots(path)
    try:
        expected = config_hash(fom_module(snaps.scene).fom_config(scene_cfg))
    except KeyError as exc:
        raise io.SnapshotError(
            f"{path}: snapshots of scene {snaps.scene!r}, but the config "
            f"has no {exc} (a config of another scene?)"
        ) from None
    if snaps.config_hash != expected:
        raise io.SnapshotError(
            f"{path}: written for another config (stored config_hash "
            f"{snaps.config_hash}, this config {expected}); rerun the FOM"
        )
    return snaps


# ----------------------------------------------------------------------------- POD


def pod_stage(scene_cfg: dict, snapshots_path: str | Path, out: str | Path) -> Path:
    """POD basis of all displacement snapshots (uncentred, as [GROM]), with its timing."""
    snaps = read_fom(snapshots_path, scene_cfg)
    U = snaps.fields["displacement"]
    pc = scene_cfg["pod"]
    with Stopwatch(threads=1) as sw:
        basis = pod(U, "nomean", pc["method"], max_modes=pc["max_modes"])
    reached = {r: size_for_ric(basis.energies, pc["ric_level"], r) for r in RIC_READINGS}
    log.info(
        "POD: %d modes kept; RIC %.4g reached at l = %s from sigma^2 (eq. 4), %s from sigma",
        basis.size,
        pc["ric_level"],
        reached["sigma2"],
        reached["sigma"],
    )
    return io.write_arrays_h5(
        out,
        {
            "modes": basis.modes,
            "singular_values": basis.singular_values,
            "shift": basis.shift,
            "energies": basis.energies,
            "ric": basis.ric("sigma2"),
            "ric_sigma": basis.ric("sigma"),
            "cpu_s": np.array(sw.cpu_s),
            "wall_s": np.array(sw.wall_s),
        },
        {
            "centering": "nomean",
            "method": pc["method"],
            "config_hash": config_hash(scene_cfg),
            "threads": 1,
        },
    )


# ----------------------------------------------------------------------------- G-ROM


def problems_per_set(scene_cfg: dict, snaps: io.Snapshots) -> dict:
    """One assembled problem per FOM run (parameter set), sharing one mesh."""
    fom = fom_module(snaps.scene)
    names = list(scene_cfg["parameter_sets"])
    first = fom.build_from_config(scene_cfg, names[0])
    out = {0: first}
    for k, name in enumerate(names[1:], start=1):
        out[k] = fom.build_from_config(scene_cfg, name, mesh=first.mesh)
    return out


#: Columns of ``grom/projections.csv`` (rombench.rom.grom.projection_errors, per snapshot).
PROJECTION_COLUMNS = [
    "solution",
    "variant",
    "basis_size",
    "snapshot",
    "e_euclidean",
    "e_energy",
    "condition",
    "status",
]


def projection_totals(p: pd.DataFrame) -> pd.DataFrame:
    """Per solution, load variant and l, over the snapshots of ``p`` (PROJECTION_COLUMNS):
    ``E = sqrt(sum_i e_i)`` ([GROM] eq. 9) in the Euclidean norm and in the energy norm
    (NaN where a snapshot's ``u^T S u <= 0``, its status ``indefinite``), the largest
    condition number and the statuses."""
    ok = p["status"] != "indefinite"
    if not np.all(np.isfinite(p.loc[ok, ["e_euclidean", "e_energy", "condition"]])):
        raise ResultFileError("grom projections: a non-finite error or condition number")
    rows = []
    for (solution, variant, l), g in p.groupby(["solution", "variant", "basis_size"]):
        rows.append(
            {
                "solution": solution,
                "variant": variant,
                "basis_size": l,
                "snapshots": len(g),
                "E_euclidean": np.sqrt(g["e_euclidean"].sum()),
                "E_energy": np.sqrt(g["e_energy"].sum(min_count=len(g))),
                "max_condition": g["condition"].max(),
                "statuses": ", ".join(sorted(set(g["status"]))),
            }
        )
    return pd.DataFrame(rows)


def grom_stage(
    scene_cfg: dict, snapshots_path, basis_path, errors_csv, metrics_csv, projections_csv=None
) -> pd.DataFrame:
    """Eq. (8) for every snapshot, basis size and load variant; errors, conditioning, time.
    With ``projections_csv``, also what :func:`rombench.rom.grom.projection_errors` compares
    eq. (8) with (Petrov-Galerkin, the orthogonal and the K-orthogonal projections), from
    the same tangents, totalled over the snapshots (:func:`projection_totals`)."""
    snaps = read_fom(snapshots_path, scene_cfg)
    arrays, _ = io.read_arrays_h5(basis_path)
    U = snaps.fields["displacement"]
    problems = problems_per_set(scene_cfg, snaps)
    free = problems[0].free
    gc = scene_cfg["grom"]
    L = min(gc["max_basis"], arrays["modes"].shape[1])
    Psi = arrays["modes"][:, :L]
    pressures = snaps.params[:, -1]  # the load is the last parameter
    rows, timing_inputs, projections = grom.snapshot_errors(
        Psi,
        free,
        U,
        lambda i: problems[int(snaps.run[i])].tangent_and_load(U[i], pressures[i]),
        gc["loads"],
        range(1, L + 1),
        keep=gc["timing_snapshots"] * len(gc["loads"]),
        max_condition=None if projections_csv is None else gc["petrov_galerkin_max_condition"],
    )
    errors = pd.DataFrame(
        rows, columns=["variant", "basis_size", "snapshot", "e", "condition_number"]
    )
    errors.insert(3, "run", snaps.run[errors["snapshot"]].astype(int))
    errors.insert(4, "pressure_kpa", pressures[errors["snapshot"]])
    # online time of every l: form Psi_l^T K Psi_l, Psi_l^T f and solve (eq. 8)
    online = {}
    for l in range(1, L + 1):
        P = np.ascontiguousarray(Psi[free, :l])
        times = [
            time_call(grom.grom_online, P, K, f, repeats=gc["timing_repeats"], threads=1)[1]
            for _, K, f in timing_inputs
        ]
        online[l] = float(np.median([t.cpu_s for t in times]))
    offline = float(np.asarray(arrays["cpu_s"]).item())
    mrows = []
    for (load, l), g in errors.groupby(["variant", "basis_size"]):
        model = {
            "scene": snaps.scene,
            "method": "grom",
            "variant": load,
            "basis_size": l,
            "width": 0,
            "depth": 0,
            "fold": -1,
            "offline_s": offline,
            "online_s": online[l],
            "online_kind": "per_snapshot",
            "threads": 1,
            "device": "cpu",
        }
        mrows += metric_rows(model, _error_measures(g["e"].to_numpy()), "all", len(g))
    io.atomic_write_text(errors_csv, errors.to_csv(index=False))
    if projections_csv is not None:
        p = projection_totals(pd.DataFrame(projections, columns=PROJECTION_COLUMNS))
        io.atomic_write_text(projections_csv, p.to_csv(index=False))
    write_metrics(metrics_csv, mrows)
    return metrics_frame(mrows)


# ----------------------------------------------------------------------------- ML / POD-ML


def _inputs(snaps: io.Snapshots) -> np.ndarray:
    return snaps.params  # (beta_d, beta_m, beta_p, pressure_kpa), eq. (11)


#: The network training recipes (config ``comparison.recipes``).
RECIPES = ("paper", "converged")


def train_settings(scene_cfg: dict, recipe: str = "paper", method: str = "ml"):
    """The TrainSettings of ``recipe`` for ``method`` (ml or podml): ``paper`` is [GROM]'s
    (the ml section: a fixed number of Adam epochs, one output scale); ``converged`` is
    ours (ml.converged: a decaying learning rate, early stopping on validation rows and,
    for POD-ML by default, each coefficient standardised on its own)."""
    from rombench.rom import ml as mlmod

    mc = scene_cfg["ml"]
    common = {"learning_rate": mc["learning_rate"], "seed": mc["seed"], "dtype": mc["dtype"]}
    common["device"] = mc["device"]
    if recipe == "paper":
        return mlmod.TrainSettings(epochs=mc["epochs"], **common)
    if recipe != "converged":
        raise ConfigError(f"network recipe {recipe!r}: not one of {list(RECIPES)}")
    c = mc["converged"]
    return mlmod.TrainSettings(
        epochs=c["epochs"],
        final_learning_rate=c["final_learning_rate"],
        decay_epochs=c["decay_epochs"],
        validation_fraction=c["validation_fraction"],
        patience=c["patience"],
        output_scaling=c[f"{method}_output_scaling"],
        **common,
    )


def _training_record(model) -> dict[str, np.ndarray]:
    """What a fold file keeps of the training: the loss per epoch and, with early
    stopping, each member's validation loss per epoch and the epoch whose weights it kept."""
    out = {"loss": model.loss_history}
    if model.best_epoch is not None:
        out |= {"validation_loss": model.validation_history, "best_epoch": model.best_epoch}
    return out


def validation_rows(scene_cfg: dict, snaps: io.Snapshots, fold: splits.Fold, settings):
    """The snapshots a network of ``settings`` holds back from ``fold``'s training rows for
    early stopping and for choosing its configuration (rombench.rom.selection): None for a
    recipe without validation rows (the paper's)."""
    if settings.validation_fraction == 0:
        return None
    return selection.validation_rows(
        fold,
        snaps.params,
        snaps.run,
        fraction=settings.validation_fraction,
        seed=settings.seed,
        validation_band=scene_cfg["comparison"]["selection"]["validation_band"],
    )


def _positions(rows: np.ndarray, subset: np.ndarray | None) -> np.ndarray | None:
    """The positions of ``subset`` in the sorted ``rows`` (None stays None)."""
    return None if subset is None else np.searchsorted(rows, subset)


def scene_folds(scene_cfg: dict, snaps: io.Snapshots, split: str = "kfold") -> list[splits.Fold]:
    """The folds of ``split`` (rombench.rom.splits) for this scene's snapshots and config:
    ``kfold`` is the networks' [GROM] 10-fold cross validation."""
    ml = scene_cfg["ml"]
    return splits.folds(
        split,
        snaps.params,
        snaps.run,
        n_folds=ml["folds"],
        seed=ml["seed"],
        train_max=scene_cfg["comparison"]["train_max"] if split != "kfold" else None,
        group_names=list(scene_cfg["parameter_sets"]),
    )


def _error_measures(e: np.ndarray) -> dict[str, float]:
    """The metrics.csv error kinds of per-snapshot errors ``e``: eq. (9) and the median."""
    return {"E_total": metrics.total_error(e), "rel_l2_median": metrics.median_relative_l2(e)}


def _split_rows(e: np.ndarray, heldout: np.ndarray, model: dict) -> list[MetricRow]:
    """A fold model's rows on all snapshots and on its held-out fold."""
    return [
        row
        for split, sel in (("all", np.arange(e.size)), ("heldout", heldout))
        for row in metric_rows(model, _error_measures(e[sel]), split, sel.size)
    ]


def ml_fold_stage(
    scene_cfg: dict,
    snapshots_path,
    width: int,
    depth: int,
    fold: int,
    out: str | Path,
    threads: int = 1,
    split: str = "kfold",
    recipe: str = "paper",
) -> Path:
    """Train the ML network (inputs -> full displacement) by ``recipe`` on the training
    rows of fold ``fold`` of ``split``."""
    snaps = read_fom(snapshots_path, scene_cfg)
    x, U = _inputs(snaps), snaps.fields["displacement"]
    f = scene_folds(scene_cfg, snaps, split)[fold]
    heldout, train_idx = f.test, f.train
    from rombench.rom import ml as mlmod  # torch: 2.6 s to import, so only in the ML stages

    arch = mlmod.Architecture(width, depth)
    settings = train_settings(scene_cfg, recipe)
    validation = validation_rows(scene_cfg, snaps, f, settings)
    with Stopwatch(threads=threads) as sw:
        model = mlmod.train(
            x[train_idx],
            [U[train_idx]],
            arch,
            settings,
            validation=_positions(train_idx, validation),
        )
    with fixed_threads(threads):
        pred = model.predict(x)
        _, t = time_call(
            model.predict, x[:1], repeats=scene_cfg["ml"]["timing_repeats"], threads=threads
        )
    e = metrics.relative_squared_errors(pred, U)
    return io.write_arrays_h5(
        out,
        {
            "e": e,
            "heldout": heldout,
            "validation": np.array([], int) if validation is None else validation,
            **_training_record(model),
            "offline_cpu_s": np.array(sw.cpu_s),
            "offline_wall_s": np.array(sw.wall_s),
            "online_cpu_s": np.array(t.cpu_s),
            "online_wall_s": np.array(t.wall_s),
            "prediction_run0": pred[snaps.run == 0],
        },
        {
            "width": width,
            "depth": depth,
            "fold": fold,
            "split": split,
            "recipe": recipe,
            "epoch_cap": settings.epochs,
            "threads": threads,
            "device": model.trained_on,
            "config_hash": config_hash(scene_cfg),
        },
    )


def podml_fold_stage(
    scene_cfg: dict,
    snapshots_path,
    fold: int,
    out: str | Path,
    threads: int = 1,
    split: str = "kfold",
    recipe: str = "paper",
    basis_sizes: list[int] | None = None,
) -> Path:
    """POD-ML for the basis sizes ``basis_sizes`` (default: every size 1..L) of one fold of
    ``split``, trained by ``recipe`` as one batched model (a network per size).

    The POD basis is computed from the training rows only (so the held-out snapshots never
    shape it), targets ``zeta = Psi_l^T u`` (eq. 18). Row k of the stored ``e``,
    ``online_cpu_s`` and ``coefficients_run0`` is basis size ``basis_sizes[k]``."""
    snaps = read_fom(snapshots_path, scene_cfg)
    x, U = _inputs(snaps), snaps.fields["displacement"]
    f = scene_folds(scene_cfg, snaps, split)[fold]
    heldout, train_idx = f.test, f.train
    mc = scene_cfg["ml"]
    from rombench.rom import ml as mlmod

    arch = mlmod.Architecture(*mc["podml_architecture"])
    settings = train_settings(scene_cfg, recipe, "podml")
    validation = validation_rows(scene_cfg, snaps, f, settings)
    with Stopwatch(threads=threads) as sw:
        basis = pod(
            U[train_idx], "nomean", scene_cfg["pod"]["method"], max_modes=mc["podml_max_basis"]
        )
        sizes = list(range(1, basis.size + 1)) if basis_sizes is None else list(basis_sizes)
        if max(sizes) > basis.size:
            raise ConfigError(
                f"POD-ML on split {split}, fold {fold}: basis size {max(sizes)} asked, but "
                f"the training rows give {basis.size} modes (ml.podml_max_basis "
                f"{mc['podml_max_basis']}, {train_idx.size} training rows)"
            )
        zeta = basis.project(U[train_idx])
        model = mlmod.train(
            x[train_idx],
            [zeta[:, :l] for l in sizes],
            arch,
            settings,
            validation=_positions(train_idx, validation),
        )
    e = np.empty((len(sizes), snaps.n_snapshots))
    online_cpu = np.empty(len(sizes))
    run0 = snaps.run == 0
    # row k: zeta of size sizes[k], zero-padded
    coefficients_run0 = np.zeros((len(sizes), int(run0.sum()), max(sizes)))
    with fixed_threads(threads):
        for k, (l, zeta_ml) in enumerate(zip(sizes, model.predict_all(x))):
            e[k] = metrics.relative_squared_errors(zeta_ml @ basis.modes[:, :l].T, U)
            coefficients_run0[k, :, :l] = zeta_ml[run0]

        def online(xq, member, modes):  # one network alone, then u = Psi_l zeta (eq. 6)
            return model.predict(xq, member) @ modes.T

        for k, l in enumerate(sizes):
            modes = np.ascontiguousarray(basis.modes[:, :l])
            online_cpu[k] = time_call(
                online, x[:1], k, modes, repeats=mc["timing_repeats"], threads=threads
            )[1].cpu_s
    return io.write_arrays_h5(
        out,
        {
            "e": e,
            "heldout": heldout,
            "validation": np.array([], int) if validation is None else validation,
            **_training_record(model),
            "offline_cpu_s": np.array(sw.cpu_s),
            "offline_wall_s": np.array(sw.wall_s),
            "online_cpu_s": online_cpu,
            "basis_sizes": np.array(sizes),
            "modes": basis.modes,
            "coefficients_run0": coefficients_run0,
        },
        {
            "width": arch.width,
            "depth": arch.depth,
            "fold": fold,
            "split": split,
            "recipe": recipe,
            "epoch_cap": settings.epochs,
            "threads": threads,
            "device": model.trained_on,
            "config_hash": config_hash(scene_cfg),
        },
    )


def ml_gather(
    scene_cfg: dict,
    snapshots_path,
    ml_files: list,
    podml_files: list,
    errors_ml_csv,
    errors_podml_csv,
    metrics_csv,
) -> pd.DataFrame:
    """metrics.csv rows and per-snapshot errors of every ML and POD-ML fold model."""
    snaps = read_fom(snapshots_path, scene_cfg)
    mrows, err_ml, err_podml = [], [], []
    for f in ml_files:
        a, attrs = io.read_arrays_h5(f)
        base = {
            "scene": snaps.scene,
            "method": "ml",
            "variant": "",
            "basis_size": 0,
            "width": attrs["width"],
            "depth": attrs["depth"],
            "fold": attrs["fold"],
            "offline_s": float(a["offline_cpu_s"].item()),
            "online_s": float(a["online_cpu_s"].item()),
            "online_kind": "per_snapshot",
            "threads": attrs["threads"],
            "device": attrs.get("device", "cpu"),
            "cv_split": attrs.get("split", "kfold"),
        }
        mrows += _split_rows(a["e"], a["heldout"], base)
        err_ml.append(
            pd.DataFrame(
                {
                    "width": attrs["width"],
                    "depth": attrs["depth"],
                    "fold": attrs["fold"],
                    "snapshot": np.arange(a["e"].size),
                    "run": snaps.run,
                    "pressure_kpa": snaps.params[:, -1],
                    "heldout": np.isin(np.arange(a["e"].size), a["heldout"]),
                    "e": a["e"],
                }
            )
        )
    for f in podml_files:
        a, attrs = io.read_arrays_h5(f)
        sizes = a.get("basis_sizes", np.arange(1, a["e"].shape[0] + 1))
        for k, l in enumerate(sizes.tolist()):
            base = {
                "scene": snaps.scene,
                "method": "podml",
                "variant": "",
                "basis_size": l,
                "width": attrs["width"],
                "depth": attrs["depth"],
                "fold": attrs["fold"],
                "offline_s": float(a["offline_cpu_s"].item()),
                "online_s": float(a["online_cpu_s"][k]),
                "online_kind": "per_snapshot",
                "threads": attrs["threads"],
                "device": attrs.get("device", "cpu"),
                "cv_split": attrs.get("split", "kfold"),
            }
            mrows += _split_rows(a["e"][k], a["heldout"], base)
            err_podml.append(
                pd.DataFrame(
                    {
                        "basis_size": l,
                        "fold": attrs["fold"],
                        "snapshot": np.arange(a["e"].shape[1]),
                        "run": snaps.run,
                        "pressure_kpa": snaps.params[:, -1],
                        "e": a["e"][k],
                        "heldout": np.isin(np.arange(a["e"].shape[1]), a["heldout"]),
                    }
                )
            )
    io.atomic_write_text(errors_ml_csv, pd.concat(err_ml).to_csv(index=False))
    io.atomic_write_text(errors_podml_csv, pd.concat(err_podml).to_csv(index=False))
    write_metrics(metrics_csv, mrows)
    return metrics_frame(mrows)


# ----------------------------------------------------------------------------- Fig. 9


def _fold_holding_out(files: list, snapshot: int) -> tuple[dict, int]:
    """The arrays of the fold model for which ``snapshot`` was held out, and its fold."""
    for f in files:
        a, attrs = io.read_arrays_h5(f)
        if snapshot in a["heldout"]:
            return a, int(attrs["fold"])
    raise ResultFileError(
        f"snapshot {snapshot} is in no held-out fold of {[str(f) for f in files]}"
    )


def nodal_error_stage(
    scene_cfg: dict,
    snapshots_path,
    basis_path,
    ml_files: list,
    podml_files: list,
    out_h5,
    vtu_paths: list,
) -> Path:
    """[GROM] Fig. 9 fields: G-ROM, ML and POD-ML displacements and nodal errors of the
    first parameter set (the paper's mu1) at ``nodal_error.pressures_kpa``.

    The nodal error is ``|u(x_n) - u_fom(x_n)| / ||u_fom||`` (Euclidean norms; ``||u_fom||``
    over all dofs), so its squares sum over the nodes to the snapshot's ``e_i``. G-ROM uses
    the POD basis of all snapshots and the consistent load (as Table 2); ML and POD-ML use the
    fold model for which the snapshot was held out, i.e. a prediction of an unseen snapshot.
    """
    ne = scene_cfg["nodal_error"]
    l = ne["basis_size"]
    snaps = read_fom(snapshots_path, scene_cfg)
    U = snaps.fields["displacement"]
    first = next(iter(scene_cfg["parameter_sets"]))
    problem = fom_module(snaps.scene).build_from_config(scene_cfg, first)
    run0 = np.flatnonzero(snaps.run == 0)
    modes = io.read_arrays_h5(basis_path)[0]["modes"][:, :l]
    if len(vtu_paths) != len(ne["pressures_kpa"]):
        raise ConfigError(f"{len(vtu_paths)} VTU paths for {len(ne['pressures_kpa'])} pressures")
    fields = {m: [] for m in ("fom", "grom", "ml", "podml")}
    chosen = []
    for p in ne["pressures_kpa"]:
        hit = np.flatnonzero(np.isclose(snaps.params[run0, -1], p))
        if hit.size != 1:
            raise ConfigError(f"nodal_error.pressures_kpa: no snapshot of {first} at {p} kPa")
        k, i = int(hit[0]), int(run0[hit[0]])
        K, f_ext = problem.tangent_and_load(U[i], p)
        f = grom.load_vector("consistent", K, f_ext, U[i][problem.free])
        zeta = grom.reduced_system(np.ascontiguousarray(modes[problem.free]), K, f).solve()
        ml, ml_fold = _fold_holding_out(ml_files, i)
        pm, pm_fold = _fold_holding_out(podml_files, i)
        fields["fom"].append(U[i])
        fields["grom"].append(modes @ zeta)
        fields["ml"].append(ml["prediction_run0"][k])
        fields["podml"].append(pm["modes"][:, :l] @ pm["coefficients_run0"][l - 1, k, :l])
        chosen.append((i, ml_fold, pm_fold))
    u = {m: np.stack(v).reshape(len(chosen), snaps.n_points, 3) for m, v in fields.items()}
    norm = np.linalg.norm(u["fom"].reshape(len(chosen), -1), axis=1)[:, None]
    err = {m: np.linalg.norm(u[m] - u["fom"], axis=2) / norm for m in ("grom", "ml", "podml")}
    for j, path in enumerate(vtu_paths):
        data = {"displacement_fom": u["fom"][j]}
        for m in err:
            data[f"displacement_{m}"] = u[m][j]
            data[f"nodal_error_{m}"] = err[m][j]
        io.write_vtu(path, snaps.mesh_points, snaps.mesh_cells, snaps.cell_type, data)
    arrays = {
        "pressures_kpa": np.asarray(ne["pressures_kpa"], float),
        "snapshot": np.array([c[0] for c in chosen]),
        "ml_fold": np.array([c[1] for c in chosen]),
        "podml_fold": np.array([c[2] for c in chosen]),
        "points": snaps.mesh_points,
        "cells": snaps.mesh_cells,
        "view_point": fom_module(snaps.scene).view_point(problem),
    }
    arrays |= {f"displacement_{m}": v for m, v in u.items()}
    arrays |= {f"nodal_error_{m}": v for m, v in err.items()}
    return io.write_arrays_h5(
        out_h5,
        arrays,
        {
            "basis_size": l,
            "parameter_set": first,
            "ml_architecture": "x".join(map(str, ne["ml_architecture"])),
        },
    )
