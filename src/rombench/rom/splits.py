"""Train/test splits of a static scene's snapshots: what a surrogate is asked to predict.

Each split is a list of folds ``(train, test)`` of snapshot indices; every fitted object
(POD basis, scalers, networks, interpolants, kernel hyperparameters) sees ``train`` only.

- ``kfold``: [GROM]'s 10-fold cross validation, shuffled and seeded
  (:func:`kfold_indices`, the folds of the paper-recipe networks). A
  held-out snapshot usually has trained neighbours in load and parameter set:
  interpolation within the sampled grid.
- ``leave_one_set_out``: one fold per parameter set (``snaps.run``), the set held out with
  all its loads (as scikit-learn's ``LeaveOneGroupOut``): an unseen material.
- ``pressure_extrapolation``: one fold, trained on the loads ``<= train_max`` (the last
  parameter, torn_spheroid's pressure), tested on the loads above it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rombench.errors import ConfigError

SPLITS = ("kfold", "leave_one_set_out", "pressure_extrapolation")


def kfold_indices(n: int, k: int, seed: int) -> list[np.ndarray]:
    """Shuffled, seeded partition of range(n) into k folds (sizes differ by at most one)."""
    if not 2 <= k <= n:
        raise ValueError(f"need 2 <= folds <= n_snapshots, got folds={k}, n={n}")
    perm = np.random.default_rng(seed).permutation(n)
    return [np.sort(f) for f in np.array_split(perm, k)]


@dataclass(frozen=True)
class Fold:
    split: str
    index: int
    train: np.ndarray
    test: np.ndarray
    label: str  # what is held out, e.g. "mu3" or "load > 50"


def folds(
    split: str,
    params: np.ndarray,
    groups: np.ndarray,
    *,
    n_folds: int = 10,
    seed: int = 0,
    train_max: float | None = None,
    group_names: list[str] | None = None,
) -> list[Fold]:
    """The folds of ``split`` over snapshots with parameters ``params`` (n, d; the load
    last) and parameter-set labels ``groups`` (n,). Refuses a fold with an empty training
    or test set, naming the split and fold."""
    n = params.shape[0]
    if split == "kfold":
        out = [
            Fold(split, k, np.setdiff1d(np.arange(n), test), test, f"fold {k}")
            for k, test in enumerate(kfold_indices(n, n_folds, seed))
        ]
    elif split == "leave_one_set_out":
        # scikit-learn's LeaveOneGroupOut, in numpy: importing it costs a job 1.7 s
        names = group_names or [str(g) for g in np.unique(groups)]
        out = [
            Fold(split, k, np.flatnonzero(groups != g), np.flatnonzero(groups == g), names[int(g)])
            for k, g in enumerate(np.unique(groups))
        ]
    elif split == "pressure_extrapolation":
        if train_max is None:
            raise ConfigError("split pressure_extrapolation needs comparison.train_max (a load)")
        load = params[:, -1]
        out = [
            Fold(
                split,
                0,
                np.flatnonzero(load <= train_max),
                np.flatnonzero(load > train_max),
                f"load > {train_max:g}",
            )
        ]
    else:
        raise ConfigError(f"unknown split {split!r}; splits are {SPLITS}")
    for f in out:
        if f.train.size == 0 or f.test.size == 0:
            raise ConfigError(
                f"split {split}, fold {f.index} ({f.label}): "
                f"{'training' if f.train.size == 0 else 'test'} set is empty"
            )
    return out


# ------------------------------------------------------------------ runs of a fluid scene

RUN_SPLITS = ("leave_one_run_out", "time_extrapolation", "nirom_case")


@dataclass(frozen=True)
class RunFold:
    """A fold over the runs of a time-dependent scene: train on ``train`` (runs, each up to
    level ``train_levels``; None: every level), predict run ``test`` to its last level."""

    split: str
    index: int
    train: tuple[str, ...]
    test: str
    label: str
    kind: str  # "interpolation" (inside the training parameters, or time) or "extrapolation"
    train_levels: int | None = None


def leave_one_run_out(names: list[str], params: np.ndarray) -> list[RunFold]:
    """One fold per run, trained on all others; the runs at the two ends of the (scalar)
    parameter range are extrapolation folds, the others interpolation."""
    params = np.asarray(params, dtype=float).reshape(len(names), -1)
    if params.shape[1] != 1:
        raise ConfigError(
            f"leave_one_run_out needs one scalar parameter per run, got {params.shape}"
        )
    if len(names) < 3:
        raise ConfigError(
            f"leave_one_run_out: {len(names)} runs ({names}) leave fewer than two training "
            "runs per fold; give at least 3"
        )
    mu = params[:, 0]
    lo, hi = mu.min(), mu.max()
    return [
        RunFold(
            "leave_one_run_out",
            k,
            tuple(n for n in names if n != name),
            name,
            f"{name} (mu = {m:g})",
            "extrapolation" if m in (lo, hi) else "interpolation",
        )
        for k, (name, m) in enumerate(zip(names, mu))
    ]


def time_extrapolation(
    names: list[str], runs: list[str], n_levels: int, fraction: float
) -> list[RunFold]:
    """One fold per run of ``runs``: trained on its first ``fraction`` of the levels."""
    missing = [r for r in runs if r not in names]
    if missing:
        raise ConfigError(f"prediction.time_runs: no run(s) {missing}; runs are {names}")
    k = int(np.floor(fraction * n_levels))
    if k < 2 or k >= n_levels:
        raise ConfigError(
            f"time_extrapolation: time_fraction {fraction:g} of {n_levels} levels trains on "
            f"{k}; at least 2 and fewer than all are needed"
        )
    return [
        RunFold(
            "time_extrapolation", i, (r,), r, f"{r}, t beyond level {k - 1}", "extrapolation", k
        )
        for i, r in enumerate(runs)
    ]


def nirom_case(names: list[str], params: np.ndarray, cases: dict[str, dict]) -> list[RunFold]:
    """One fold per [NIROM] case with its own training runs and a run to predict (case 2c:
    trained on four explosive pressures, 464.95 MPa predicted): the paper's predictive
    setting, for every formulation. Inside the training runs' parameter range an
    interpolation fold, else extrapolation."""
    mu = dict(zip(names, np.asarray(params, dtype=float).reshape(len(names), -1)[:, 0]))
    out = []
    for k, (case, c) in enumerate(cases.items()):
        train, test = tuple(c["train"]), c["predict"]
        missing = [r for r in (*train, test) if r not in mu]
        if missing:
            raise ConfigError(f"nirom.cases.{case}: no run(s) {missing}; runs are {names}")
        if test in train or len(train) < 2:
            raise ConfigError(
                f"nirom.cases.{case}: nirom_case needs at least two training runs other than "
                f"the predicted {test!r}, got {list(train)}"
            )
        inside = min(mu[r] for r in train) < mu[test] < max(mu[r] for r in train)
        label = f"case {case}: {test} (mu = {mu[test]:g}) from {', '.join(train)}"
        out.append(
            RunFold(
                "nirom_case", k, train, test, label, "interpolation" if inside else "extrapolation"
            )
        )
    return out


def inner_fold(fold: RunFold, mu: dict[str, float], fraction: float) -> RunFold | None:
    """The inner fold that chooses a configuration inside ``fold``: of the same kind,
    on ``fold``'s training runs and levels only (its test run is never in it).

    - run splits, interpolation: the interior training run (neither end of the trained
      parameters) nearest the test's parameter, predicted from the other training runs;
    - run splits, extrapolation: the training run at the test's end of the range,
      predicted from the others (extrapolating as the test does);
    - ``time_extrapolation``: the run trained on the first ``fraction`` of its training
      levels and predicted to the last of them.

    None where no such fold exists (an interpolating fold with no interior training run,
    a training window too short to cut)."""
    if fold.split == "time_extrapolation":
        k = int(np.floor(fraction * fold.train_levels))
        if k < 2 or k >= fold.train_levels:
            return None
        label = f"{fold.test}, levels {k}..{fold.train_levels - 1} of its training window"
        return RunFold(fold.split, fold.index, fold.train, fold.test, label, fold.kind, k)
    train = sorted(fold.train, key=lambda r: mu[r])
    if fold.kind == "interpolation":
        interior = train[1:-1]
        if not interior:
            return None
        held = min(interior, key=lambda r: abs(mu[r] - mu[fold.test]))
    else:
        held = train[-1] if mu[fold.test] > mu[train[-1]] else train[0]
    rest = tuple(r for r in fold.train if r != held)
    label = f"{held} (mu = {mu[held]:g}) from {', '.join(rest)}"
    return RunFold(fold.split, fold.index, rest, held, label, fold.kind)
