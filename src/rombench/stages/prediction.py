"""Prediction on a fluid scene: the NIROM formulations on splits over runs and in time.

Every fold (:mod:`rombench.rom.splits`: ``leave_one_run_out``, ``time_extrapolation`` or
``nirom_case``, the [NIROM] case 2c's training runs and predicted run) fits each
formulation of ``prediction.formulations`` on its training runs only, for each transform
(``none``, ``log`` of pressure and density) and basis size, predicts the held-out run's
whole trajectory and scores it level by level against the FOM:

- ``map_paper``: [NIROM]'s ``x^n = f(x^{n-1})``, the nirom section's sigma rule, no tail,
  its range check (:mod:`rombench.rom.nirom`);
- ``map``: the same map, sigma by Rippa's leave-one-out error, a ridge, a degree-1 tail, no
  range check (a state away from the centres maps to the tail's affine fit, not to 0);
- ``map_rollout``: as ``map``, sigma and ridge chosen by how near the roll-outs of the
  training runs stay to them (a one-step criterion cannot see a map whose errors
  compound; this one is measured on the training runs);
- ``map_parametric``: ``x^n = f(x^{n-1}, mu)``, chosen as ``map_rollout``;
- ``pod_i_linear``, ``pod_i_gpr``: the coefficients of each level interpolated in ``mu``
  (:mod:`rombench.rom.pod_i`);
- ``pod_ml``: the coefficients as one network of ``(t, mu)`` ([GROM]'s POD-ML, trained as
  the converged recipe of the static comparison: ``prediction.podml``).

``time_extrapolation`` trains on one run, so neither POD-I, POD-ML nor the parametric map
applies.

The maps start from the held-out run's own initial state (projected), as [NIROM]; POD-I
and the baselines do not use it. Baselines on every fold: ``nearest_run`` (the training run
nearest in ``mu``, level by level), ``field_interpolation`` (the FOM fields interpolated
linearly in ``mu`` between the two bracketing runs, continued linearly from the two nearest
beyond the ends), ``persistence`` (time_extrapolation: the last training level held) and
``projection_floor`` (the held-out run projected onto the formulation's basis: the least
error any method on that basis can reach; it needs the answer, so it is a bound).

Errors per level ``n``: ``e_p(n) = ||p_rom - p_fom|| / ||p_fom||`` and the same for the
velocity (NaN where the FOM velocity is zero), over the levels the fold predicts (levels
``1..N`` on the run splits, ``train_levels..N`` for time_extrapolation).
"""

from __future__ import annotations

import logging
from pathlib import Path

import numpy as np
import pandas as pd

from rombench import io
from rombench.errors import ConfigError, RBFConditioningError, RolloutError, TooFewRunsError
from rombench.io.tables import PREDICTION_NAN_SERIES
from rombench.rom import nirom as nr
from rombench.rom import pod_i, splits
from rombench.stages.fluid import (  # noqa: F401 (fold_counts, snapshot_config: re-exported)
    fold_counts,
    nirom_cases,
    scene_runs,
    snapshot_config,
)
from rombench.stages.nirom import fom_cpu_per_level, level_rows
from rombench.util.progress import progress
from rombench.util.timing import Stopwatch, time_call

log = logging.getLogger(__name__)

MAPS = ("map_paper", "map", "map_rollout", "map_parametric")
#: The formulations that train on one run (the time split's).
SINGLE_RUN = ("map_paper", "map", "map_rollout")
#: Splits whose folds store the held-out run's pressure at the figure times.
FIELD_SPLITS = ("leave_one_run_out", "nirom_case")
POD_I = {"pod_i_linear": "linear", "pod_i_gpr": "gpr"}
BASELINES = ("nearest_run", "field_interpolation", "persistence", "projection_floor")
#: A relative error above this ends a roll-out's record: status ``diverges``.
DIVERGED = 1e3
#: Variables a ``log`` transform acts on (positive everywhere in a gas).
LOG_VARIABLES = ("pressure", "density")


# ----------------------------------------------------------------------------- data


def read_runs(scene: str, scene_cfg: dict, path: str | Path, grid: bool = False):
    """The runs' trajectories (every ``nirom.stride``-th snapshot), scalar parameters,
    level times and FOM CPU per level (and, if ``grid``, the gas grid's ``(ny, nx)``);
    refuses a file of another config."""
    from rombench.config import config_hash

    snaps = io.read_snapshots(
        path, expect_config_hash=config_hash(snapshot_config(scene, scene_cfg))
    )
    names = scene_runs(scene, scene_cfg)
    if snaps.params.shape[1] != 1:
        raise ConfigError(
            f"{path}: /params has {snaps.params.shape[1]} columns; the prediction splits "
            "need one scalar parameter per run"
        )
    stride = scene_cfg["nirom"]["stride"]
    runs, mu, fom_s = {}, {}, {}
    for k, name in enumerate(names):
        rows = level_rows(snaps, k, stride)
        if rows.size == 0:
            raise ConfigError(f"{path}: no snapshots of run {name!r} (run number {k})")
        runs[name] = {v: snaps.fields[v][rows] for v in nr.VARIABLES}
        mu[name] = float(snaps.params[rows[0], 0])
        fom_s[name] = fom_cpu_per_level(snaps, k, stride)
    times = snaps.time[level_rows(snaps, 0, stride)]
    levels = {t["pressure"].shape[0] for t in runs.values()}
    if len(levels) != 1:
        raise ConfigError(f"{path}: the runs have different level counts {sorted(levels)}")
    if grid:
        return runs, mu, times, fom_s, snaps.extra["grid_shape"]
    return runs, mu, times, fom_s


def folds(scene_cfg: dict, split: str, names: list[str], mu: dict, n_levels: int):
    c = scene_cfg["prediction"]
    if split == "leave_one_run_out":
        return splits.leave_one_run_out(names, np.array([mu[n] for n in names]))
    if split == "time_extrapolation":
        return splits.time_extrapolation(names, c["time_runs"], n_levels, c["time_fraction"])
    if split == "nirom_case":
        return splits.nirom_case(names, np.array([mu[n] for n in names]), nirom_cases(scene_cfg))
    raise ConfigError(f"prediction.splits: unknown split {split!r}; splits are {splits.RUN_SPLITS}")


def transform(fields: dict, kind: str) -> dict:
    """Fields with ``log`` applied to pressure and density (``kind`` ``log``), else as they
    are; a non-positive value is refused, naming the variable."""
    if kind == "none":
        return fields
    out = dict(fields)
    for v in LOG_VARIABLES:
        if np.any(fields[v] <= 0):
            raise ValueError(f"log transform: {v} has values <= 0 (min {fields[v].min():.3g})")
        out[v] = np.log(fields[v])
    return out


def untransform(fields: dict, kind: str) -> dict:
    if kind == "none":
        return fields
    with np.errstate(over="ignore"):  # a diverged roll-out: cut by the record
        return {v: np.exp(a) if v in LOG_VARIABLES else a for v, a in fields.items()}


# --------------------------------------------------------------------------- scoring


def level_errors(pred: dict, truth: dict) -> tuple[np.ndarray, np.ndarray]:
    """``e_p(n)`` and ``e_u(n)`` over the levels of ``pred`` (module doc); inf at a level
    whose prediction is not finite (a diverged roll-out)."""
    n = pred["pressure"].shape[0]
    out = []
    for v in ("pressure", "velocity"):
        a, b = pred[v], truth[v][:n]
        ref = np.linalg.norm(b, axis=1)
        with np.errstate(all="ignore"):
            e = np.where(ref > 0, np.linalg.norm(a - b, axis=1) / ref, np.nan)
        out.append(np.where(np.isfinite(a).all(axis=1), e, np.inf))
    return out[0], out[1]


def _summary(e_p, e_u, first: int, n_levels: int) -> dict:
    """Measures over the scored levels ``first..N`` (NaN final error if not reached)."""
    reached = e_p.size - 1
    ep, eu = e_p[first:], e_u[first:]
    mean = lambda a: float(np.nanmean(a)) if np.isfinite(a).any() else np.nan
    return {
        "level_reached": reached,
        "error_final_pressure": float(e_p[-1]) if reached == n_levels else np.nan,
        "error_final_velocity": float(e_u[-1]) if reached == n_levels else np.nan,
        "error_mean_pressure": mean(ep),
        "error_mean_velocity": mean(eu),
    }


# --------------------------------------------------------------------- one fold's methods


def _baselines(fold, runs, mu, n_levels, repeats):
    """Nearest run, field interpolation (leave_one_run_out) or persistence (time split):
    (name, fields, online CPU per level)."""
    test = fold.test
    if fold.split == "time_extrapolation":
        k = fold.train_levels - 1
        held = {v: runs[test][v].copy() for v in nr.VARIABLES}
        for a in held.values():
            a[k + 1 :] = a[k]
        return [("persistence", held, 0.0)]
    train = sorted(fold.train, key=lambda r: mu[r])
    m = np.array([mu[r] for r in train])
    target = mu[test]
    near = train[int(np.argmin(np.abs(m - target)))]
    i, t = pod_i.bracket(m, target)
    a, b = runs[train[i]], runs[train[i + 1]]
    interp = {v: (1 - t) * a[v] + t * b[v] for v in nr.VARIABLES}
    one = lambda: {v: (1 - t) * a[v][1] + t * b[v][1] for v in nr.VARIABLES}
    _, cost = time_call(one, repeats=repeats, threads=1)
    copy = lambda: {v: runs[near][v][1].copy() for v in nr.VARIABLES}
    _, cost_near = time_call(copy, repeats=repeats, threads=1)
    return [
        ("nearest_run", {v: runs[near][v] for v in nr.VARIABLES}, cost_near.cpu_s),
        ("field_interpolation", interp, cost.cpu_s),
    ]


def _fit(name, scene_cfg, train, params, bases, times, validation_mu=None):
    """Formulation ``name`` fitted on the (transformed) training runs and their bases
    (``validation_mu``: pod_ml's early-stopping run, :func:`rombench.rom.pod_i.fit_pod_ml`)."""
    c, s = scene_cfg["prediction"], scene_cfg["nirom"]
    if name == "pod_ml":
        from rombench.rom.ml import TrainSettings

        n = c["podml"]
        settings = TrainSettings(
            epochs=n["epochs"],
            learning_rate=n["learning_rate"],
            final_learning_rate=n["final_learning_rate"],
            validation_fraction=n["validation_fraction"],
            patience=n["patience"],
            seed=n["seed"],
            output_scaling="per_output",
        )
        return pod_i.fit_pod_ml(
            train, params, times, bases, n["architecture"], settings, validation_mu
        )
    if name in POD_I:
        return pod_i.fit_pod_i(
            train, params, c["centering"], None, POD_I[name], c["gpr_restarts"], bases=bases
        )
    if name == "map_paper":
        kw = {
            "sigma": s["sigma"],
            "ridge": s["ridge"],
            "solver": s["solver"],
            "range_tol": s["range_tol"],
        }
    elif name == "map":
        kw = {
            "sigma": {"rule": "loocv", "factors": c["sigma_factors"]},
            "ridge": c["ridge"],
            "range_tol": None,
            "tail": True,
        }
    else:  # map_rollout, map_parametric: sigma and ridge by the training roll-outs
        rule = {"rule": "rollout", "factors": c["rollout_factors"], "ridges": c["ridges"]}
        kw = {"sigma": rule, "solver": "lu", "range_tol": None, "tail": True}
        if name == "map_parametric":
            kw.update(params=params, mu_weight=c["mu_weight"])
    return nr.fit_nirom(train, c["centering"], None, scaling=s["scaling"], bases=bases, **kw)


def _roll_map(model, initial, n_levels, mu, repeats):
    """Roll a map out: fields, status, the nearest-centre distances of the states fed to f
    (sigma units) and the online CPU per level (one step + reconstruction; NaN, untimed,
    when ``repeats`` is None)."""
    status = "ok"
    try:
        states = model.rollout(initial, n_levels, mu)
    except RolloutError as exc:
        states, status = exc.states, "leaves range"
    fed = model.map_input(states[:n_levels], mu)
    with np.errstate(over="ignore", invalid="ignore"):  # a diverged roll-out: cut by record
        nearest = model.hypersurfaces.nearest_centre(fed) if fed.size else np.zeros(0)
    if repeats is None:
        return model.reconstruct(states), status, nearest, np.nan
    x0 = states[0]
    step = time_call(model.interpolate_step, x0, mu, repeats=repeats, threads=1)[1].cpu_s
    rec = time_call(model.reconstruct, x0, repeats=repeats, threads=1)[1].cpu_s
    return model.reconstruct(states), status, nearest, step + rec


def _predictions(scene_cfg, fold, runs, mu, times, repeats, validation_mu=None, floor=True):
    """Every configuration of ``fold`` (transform x basis size x formulation of
    ``prediction``), fitted on its training runs and levels only and predicting its test
    run from its initial state: yields ``(method, transform, l, fields, status, extra,
    model)``, ``fields`` untransformed (None where the fit fails, with the reason in
    ``status``), ``extra`` the row's measured columns. ``floor``: also the projection floor
    of each basis; ``repeats`` None: nothing timed (the inner folds);
    ``validation_mu``: pod_ml's early-stopping run."""
    c = scene_cfg["prediction"]
    k = fold.train_levels or times.size
    train = [{v: runs[r][v][:k] for v in nr.VARIABLES} for r in fold.train]
    truth = runs[fold.test]
    n_levels = truth["pressure"].shape[0] - 1
    params = [mu[r] for r in fold.train]
    # one training run in time: no parameter to interpolate (POD-I, the parametric map)
    parametric = fold.split != "time_extrapolation"
    wanted = [m for m in c["formulations"] if parametric or m in SINGLE_RUN]
    sizes = sorted(c["basis_sizes"])
    for tf in c["transforms"]:
        tr = [transform(t, tf) for t in train]
        with Stopwatch(threads=1) as sw:
            full = nr.per_variable_pod(tr, c["centering"], sizes[-1], "snapshots", cap=True)
        pod_s = sw.cpu_s
        initial = transform({v: truth[v][0] for v in nr.VARIABLES}, tf)
        exact = transform(truth, tf) if floor else None
        for size in sizes:
            bases = nr.truncate(full, size)
            if floor:
                fields = {v: bases[v].reconstruct(bases[v].project(exact[v])) for v in exact}
                extra = {"online_s": np.nan, "offline_s": pod_s}
                yield "projection_floor", tf, size, untransform(fields, tf), "ok", extra, None
            for method in wanted:
                extra = {"offline_s": np.nan, "online_s": np.nan}
                try:
                    with Stopwatch(threads=1) as sw:
                        v_mu = validation_mu if method == "pod_ml" else None
                        model = _fit(method, scene_cfg, tr, params, bases, times[:k], v_mu)
                    extra["offline_s"] = sw.cpu_s + pod_s
                except (RBFConditioningError, TooFewRunsError) as exc:
                    log.warning("%s, %s, %s, l = %d: %s", fold.label, method, tf, size, exc)
                    yield method, tf, size, None, str(exc), extra, None
                    continue
                if method in MAPS:
                    m_arg = mu[fold.test] if method == "map_parametric" else None
                    pred, status, nearest, online = _roll_map(
                        model, initial, n_levels, m_arg, repeats
                    )
                    extra.update(
                        nearest=nearest,
                        online_s=online,
                        sigma=model.hypersurfaces.sigma,
                        ridge=model.hypersurfaces.ridge,
                        condition=model.condition_number,
                    )
                else:
                    pred = model.predict(mu[fold.test])
                    status = "extrapolates" if model.extrapolates(mu[fold.test]) else "ok"
                    if repeats is not None:
                        extra["online_s"] = time_call(
                            model.predict_level, mu[fold.test], 1, repeats=repeats, threads=1
                        )[1].cpu_s
                yield method, tf, size, untransform(pred, tf), status, extra, model


def _cut(e_p, e_u, nearest=None):
    """Errors up to the level before a roll-out diverged (a relative error above DIVERGED,
    a non-finite prediction or nearest-centre distance), and whether it did."""
    bad = ~np.isfinite(e_p) | (e_p > DIVERGED)
    if nearest is not None:  # a state fed to f so far off that its distance overflows
        bad[: nearest.size] |= ~np.isfinite(nearest)
    if bad.any():
        return e_p[: np.argmax(bad)], e_u[: np.argmax(bad)], True
    return e_p, e_u, False


def _inner_error(pred, truth, first: int) -> tuple[float, float]:
    """The inner criterion of a configuration: its final pressure error on the inner
    fold's held-out run (inf where the prediction did not reach the last level) and, to
    break ties, its mean over the scored levels ``first..N``."""
    e_p, e_u, _ = _cut(*level_errors(pred, truth))
    n = truth["pressure"].shape[0] - 1
    s = _summary(e_p, e_u, first, n)
    final = s["error_final_pressure"]
    return (np.inf if np.isnan(final) else final), s["error_mean_pressure"]


def inner_scores(scene_cfg, fold, inner, runs, mu, times) -> dict:
    """``(method, transform, l) -> (final, mean)``: every configuration's error on the
    inner fold ``inner`` (:func:`rombench.rom.splits.inner_fold`), refitted on its training
    runs (and levels) only, untimed; pod_ml is scored in the outer pass instead (its
    network holds the inner run back for early stopping, so needs no second training)."""
    if fold.split == "time_extrapolation":  # the outer fold's training window only
        k = fold.train_levels
        runs = {r: {v: a[:k] for v, a in runs[r].items()} for r in fold.train}
        times = times[:k]
    truth = runs[inner.test]
    cfg = {
        **scene_cfg,
        "prediction": {
            **scene_cfg["prediction"],
            "formulations": [m for m in scene_cfg["prediction"]["formulations"] if m != "pod_ml"],
        },
    }
    first = inner.train_levels or 1
    out = {}
    for method, tf, size, pred, _, _, _ in _predictions(
        cfg, inner, runs, mu, times, None, floor=False
    ):
        out[(method, tf, size)] = (
            (np.inf, np.inf) if pred is None else _inner_error(pred, truth, first)
        )
    return out


def fold_stage(
    scene: str, scene_cfg: dict, snapshots_path, split: str, fold: int, out: str | Path
) -> Path:
    """Every formulation and baseline on fold ``fold`` of ``split``. Writes ``out`` (HDF5:
    per variant the errors per level and the map's nearest-centre distances) and the
    summary rows beside it (``.csv``, one per variant). On the run splits (FIELD_SPLITS)
    it also stores the pressure at the levels nearest the scene's ``figure_times`` (the FOM's and
    every variant's that reaches them), for the figure of the held-out run's fields.

    Each row carries its inner criterion (``inner_error``, ``inner_error_mean``: the
    configuration's error on the fold's inner fold, :func:`inner_scores`), from which the
    report chooses each method's configuration without the test run; ``selection_cpu_s``
    is the inner fold's CPU, shared by the fold's methods."""
    c = scene_cfg["prediction"]
    runs, mu, times, fom_s, grid = read_runs(scene, scene_cfg, snapshots_path, grid=True)
    names = scene_runs(scene, scene_cfg)
    n_levels = times.size - 1
    all_folds = folds(scene_cfg, split, names, mu, times.size)
    if not 0 <= fold < len(all_folds):
        raise ConfigError(
            f"prediction: split {split} has folds 0..{len(all_folds) - 1}, got {fold}"
        )
    f = all_folds[fold]
    inner = splits.inner_fold(f, mu, c["time_fraction"])
    truth = runs[f.test]
    first = f.train_levels or 1
    reps = c["timing_repeats"]
    base = {
        "scene": scene,
        "split": split,
        "fold": fold,
        "label": f.label,
        "kind": f.kind,
        "test_run": f.test,
        "mu": mu[f.test],
        "fom_cpu_s_per_level": fom_s[f.test],
        "inner_fold": inner.label if inner is not None else "none",
    }
    rows, data = [], {"time": times}
    fig_levels = np.zeros(0, int)
    if split in FIELD_SPLITS:
        fig_levels = np.array(
            [int(np.argmin(np.abs(times - t))) for t in scene_cfg["figure_times"]]
        )
        data["figure_levels"] = fig_levels
        data["fom/pressure_figures"] = truth["pressure"][fig_levels]

    def record(method, tf, size, pred, status="ok", nearest=None, **extra):
        """One configuration's row and series; a diverged roll-out is kept up to the level
        before it diverged (errors, and the nearest-centre distances of the states fed)."""
        e_p, e_u, diverged = _cut(*level_errors(pred, truth), nearest)
        if diverged:
            status = "diverges"
        key = f"{method}/{tf}/{size}"
        data[f"{key}/error_pressure"], data[f"{key}/error_velocity"] = e_p, e_u
        if fig_levels.size and e_p.size > fig_levels.max():
            data[f"{key}/pressure_figures"] = pred["pressure"][fig_levels]
        if nearest is not None:
            nearest = nearest[: e_p.size]
            data[f"{key}/nearest_centre"] = nearest
            extra["nearest_median"] = float(np.median(nearest)) if nearest.size else np.nan
            extra["nearest_max"] = float(nearest.max()) if nearest.size else np.nan
        rows.append(
            {
                **base,
                "method": method,
                "transform": tf,
                "basis_size": size,
                "status": status,
                **_summary(e_p, e_u, first, n_levels),
                **extra,
            }
        )

    for name, fields, cost in _baselines(f, runs, mu, n_levels, reps):
        record(name, "none", 0, fields, online_s=cost, offline_s=0.0)
    scores, selection_s = {}, 0.0
    if inner is not None:
        with Stopwatch(threads=1) as sw:
            scores = inner_scores(scene_cfg, f, inner, runs, mu, times)
        selection_s = sw.cpu_s
    v_mu = mu[inner.test] if inner is not None and split != "time_extrapolation" else None
    n_configs = len(c["transforms"]) * len(c["basis_sizes"])
    bar = progress(total=n_configs, desc=f"{scene} {split} fold {fold}")
    for method, tf, size, pred, status, extra, model in _predictions(
        scene_cfg, f, runs, mu, times, reps, v_mu
    ):
        if method == "projection_floor":
            bar.update(1)
        if pred is None:
            rows.append(
                {
                    **base,
                    "method": method,
                    "transform": tf,
                    "basis_size": size,
                    "status": "fails",
                    "level_reached": -1,
                    **extra,
                }
            )
            continue
        if method == "pod_ml" and v_mu is not None:  # its held-back run: the inner criterion
            held = untransform(model.predict(v_mu), tf)
            scores[(method, tf, size)] = _inner_error(held, runs[inner.test], 1)
        record(method, tf, size, pred, status, **extra)
    bar.close()
    table = pd.DataFrame(rows)
    key = zip(table["method"], table["transform"], table["basis_size"])
    inner_cols = [scores.get(k, (np.nan, np.nan)) for k in key]
    table["inner_error"] = [a for a, _ in inner_cols]
    table["inner_error_mean"] = [b for _, b in inner_cols]
    table["selection_cpu_s"] = selection_s
    finite = table.drop(columns=["inner_error", "inner_error_mean"]).select_dtypes("number")
    if not np.isfinite(finite.fillna(0.0).to_numpy()).all():
        raise ValueError(f"prediction fold {split}/{fold}: a summary value is infinite")
    out = Path(out)
    io.write_arrays_h5(
        out,
        data,
        {"scene": scene, "split": split, "fold": fold, "grid_shape": grid},
        may_be_nan=PREDICTION_NAN_SERIES,
    )
    io.atomic_write_text(out.with_suffix(".csv"), table.to_csv(index=False))
    return out


# ------------------------------------------------------------------ memorisation (issue 18)


def memorisation_rows(
    scene: str,
    scene_cfg: dict,
    base: dict,
    perturbed: dict[float, dict],
    formulations: list[str],
    modes: int,
) -> list[dict]:
    """Does a map trained on one run follow a change of its initial state, or does it
    return (or collapse from) the run it memorised? Each formulation (one of
    :data:`SINGLE_RUN`) is fitted on ``base`` with ``modes`` modes and rolled out from the
    initial state of each run of ``perturbed`` (``{relative change: trajectory}``: the FOM
    started with the driver's pressure and density times ``1 + change``).

    Measured, as the mean over levels 1..N of ``e_p(n)`` (:func:`level_errors`):
    ``error_reconstruction`` (the roll-out from the base run's own start, against it),
    ``error_perturbed`` (from the changed start, against the changed FOM) and
    ``error_ignoring`` (the base FOM against the changed FOM: what a model that ignores the
    change scores). By the triangle inequality a map that returns its training roll-out
    whatever its start scores at most ``error_reconstruction + error_ignoring``; verdict
    ``stable`` if the roll-out reaches every level within that bound, ``degraded`` if it
    does worse (it memorised and collapsed, or diverged), ``fails`` if it cannot be
    fitted. ``response``: ``||rom' - rom|| / ||fom' - fom||`` of the pressure over all
    levels, 1 when the map moves with the change as the FOM does, 0 when it ignores it."""
    bad = [f for f in formulations if f not in SINGLE_RUN]
    if bad:
        raise ConfigError(
            f"stability.memorisation.formulations: {bad} need more than one run; "
            f"one of {list(SINGLE_RUN)}"
        )
    c = scene_cfg["prediction"]
    n_levels = base["pressure"].shape[0] - 1
    bases = nr.per_variable_pod([base], c["centering"], modes, "snapshots", cap=True)
    start = lambda traj: {v: traj[v][0] for v in nr.VARIABLES}

    def roll(model, traj):
        pred, status = _roll_map(model, start(traj), n_levels, None, 1)[:2]
        e_p = level_errors(pred, traj)[0]  # shorter than n_levels + 1 if it left the range
        off = ~np.isfinite(e_p) | (e_p > DIVERGED)
        reached = int(np.argmax(off)) - 1 if off.any() else e_p.size - 1
        stop = "leaves its training range" if status == "leaves range" else "diverges"
        return pred, e_p, reached, f"{stop} after level {reached} of {n_levels}"

    rows = []
    for name in formulations:
        # the fit and the roll-out from the run's own start do not depend on the change
        try:
            model, failed = _fit(name, scene_cfg, [base], [0.0], bases, None), None
            own, e_own, own_reached, own_stop = roll(model, base)
        except RBFConditioningError as exc:
            failed = str(exc)
        for change, traj in sorted(perturbed.items()):
            row = {
                "family": "memorisation",
                "case": f"{scene}, {name}, initial state x {1 + change:g}",
                "scene": scene,
                "formulation": name,
                "perturbation": change,
                "modes": modes,
                "error_ignoring": float(np.mean(level_errors(base, traj)[0][1:])),
            }
            if failed is not None:
                rows.append({**row, "verdict": "fails", "note": failed})
                continue
            if own_reached < n_levels:
                note = f"its own roll-out {own_stop}"
                rows.append(
                    {**row, "levels_reached": own_reached, "verdict": "degraded", "note": note}
                )
                continue
            pred, e_p, reached, stop = roll(model, traj)
            row["error_reconstruction"] = float(np.mean(e_own[1:]))
            row["levels_reached"] = reached
            row["error_perturbed"] = float(np.mean(e_p[1 : reached + 1])) if reached else np.nan
            bound = row["error_reconstruction"] + row["error_ignoring"]
            if reached == n_levels:
                moved = np.linalg.norm(pred["pressure"] - own["pressure"])
                row["response"] = float(moved / np.linalg.norm(traj["pressure"] - base["pressure"]))
            ok = reached == n_levels and row["error_perturbed"] <= bound
            row["verdict"] = "stable" if ok else "degraded"
            row["note"] = (
                f"{'follows' if ok else 'does not follow'} the change: error "
                f"{row['error_perturbed']:.3g} against {bound:.3g} for a map that returns its "
                f"training run"
                if reached == n_levels
                else stop
            )
            rows.append(row)
    return rows
