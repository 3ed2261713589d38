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
