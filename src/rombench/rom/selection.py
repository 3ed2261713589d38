"""Model selection inside a fold: a configuration is chosen on the fold's training rows only.

Every reported number of the fair comparison is the outer test error of a configuration
(a basis size, a kernel, an architecture) that was chosen without the outer test rows. The
choice is made by an *inner split* of the outer fold's training rows, of the same kind as
the outer split, so that it faces the question the test asks:

- ``kfold``: an inner k-fold (shuffled, seeded) of the training rows;
- ``leave_one_set_out``: each training parameter set left out in turn;
- ``pressure_extrapolation``: trained on the training loads up to an inner cut, validated
  on the band of the highest trained loads above it (``validation_band`` of the distinct
  training loads).

Each candidate is refitted on every inner training part and scored on its validation part;
its inner error is ``E_inner = sqrt(sum_i e_i)`` over all validation rows of all inner folds
([GROM] eq. 9 on those rows), and the candidate of least ``E_inner`` is chosen
(:func:`choose`). A candidate that cannot be fitted on an inner part (a basis size above its
rows, a failed fit) is not a candidate of that fold.

The same function scores every method: the baselines refit on the inner parts; the
networks, which already hold back validation rows for early stopping, are scored on those
(their validation rows are one inner fold of the same kind: :func:`validation_rows`).
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from rombench.errors import ConfigError
from rombench.rom.splits import Fold, kfold_indices

#: Columns of a selection table: one row per (fold, method unit, candidate).
COLUMNS = [
    "split",
    "fold",
    "unit",
    "method",
    "variant",
    "basis_size",
    "E_inner",
    "n_inner",
    "chosen",
    "how",
]


def network_unit(method: str, recipe: str) -> str:
    """The selection unit of a network: its method and training recipe (the architecture
    and basis size are its candidates)."""
    return f"{method} {recipe}"


def extrapolation_cut(loads: np.ndarray, band: float) -> float:
    """The inner cut of ``pressure_extrapolation``: the largest training load kept for
    inner training, so that the top ``band`` fraction (at least one) of the distinct
    training loads is validated. Refused when fewer than two distinct loads remain."""
    distinct = np.unique(loads)
    n_val = max(1, round(band * distinct.size))
    if distinct.size - n_val < 1:
        raise ConfigError(
            f"comparison.selection.validation_band {band:g}: {distinct.size} distinct training "
            "load(s) leave none to train the inner fold on"
        )
    return float(distinct[-n_val - 1])


def inner_folds(
    outer: Fold,
    params: np.ndarray,
    groups: np.ndarray,
    *,
    n_inner: int = 5,
    seed: int = 0,
    validation_band: float = 1 / 3,
    group_names: list[str] | None = None,
) -> list[Fold]:
    """The inner folds of ``outer`` (indices into the snapshots, like the outer fold's):
    every inner fold's rows are outer training rows, never an outer test row."""
    train = outer.train
    where = f"split {outer.split} fold {outer.index}"
    if outer.split == "kfold":
        k = min(n_inner, train.size)
        parts = kfold_indices(train.size, k, seed + 1000 * (outer.index + 1))
        out = [
            Fold(outer.split, i, np.setdiff1d(train, train[p]), train[p], f"inner {i}")
            for i, p in enumerate(parts)
        ]
    elif outer.split == "leave_one_set_out":
        g = groups[train]
        if np.unique(g).size < 2:
            raise ConfigError(f"{where}: one training set; leaving it out leaves no rows")
        out = [
            Fold(
                outer.split,
                i,
                train[g != s],
                train[g == s],
                f"inner: {group_names[int(s)] if group_names else s} out",
            )
            for i, s in enumerate(np.unique(g))
        ]
    elif outer.split == "pressure_extrapolation":
        load = params[train, -1]
        cut = extrapolation_cut(load, validation_band)
        out = [
            Fold(outer.split, 0, train[load <= cut], train[load > cut], f"inner: load > {cut:g}")
        ]
    else:
        raise ConfigError(f"{where}: no inner split for split {outer.split!r}")
    return out


def random_rows(n: int, fraction: float, seed: int) -> np.ndarray:
    """A seeded random ``fraction`` of the positions ``range(n)``, sorted: the validation
    rows a network holds back by default (rombench.rom.ml.train) and on ``kfold``."""
    n_val = round(fraction * n)
    if not 1 <= n_val < n:
        raise ValueError(
            f"validation_fraction {fraction} of {n} training rows leaves {n_val} for validation"
        )
    return np.sort(np.random.default_rng(seed).permutation(n)[:n_val])


def validation_rows(
    outer: Fold,
    params: np.ndarray,
    groups: np.ndarray,
    *,
    fraction: float,
    seed: int,
    validation_band: float = 1 / 3,
) -> np.ndarray:
    """The rows (snapshot indices, a subset of ``outer.train``) a network holds back for
    early stopping and selection: on ``kfold`` a seeded random ``fraction``; on the grouped
    splits one inner fold of the same kind (one training parameter set, chosen by the seed;
    the band of the highest trained loads), so that the epoch and the configuration are
    chosen for the question the test asks."""
    train = outer.train
    if outer.split == "kfold":
        return train[random_rows(train.size, fraction, seed)]
    folds = inner_folds(outer, params, groups, validation_band=validation_band)
    if outer.split == "leave_one_set_out":
        return folds[int(np.random.default_rng(seed + outer.index).integers(len(folds)))].test
    return folds[0].test


def inner_error(e: np.ndarray) -> float:
    """``sqrt(sum e_i)`` over the validation rows; inf where a row is NaN (a failed fit)."""
    e = np.asarray(e, float)
    return float(np.sqrt(e.sum())) if e.size and np.all(np.isfinite(e)) else np.inf


def choose(scores: pd.DataFrame) -> pd.DataFrame:
    """Mark, per (split, fold, unit), the candidate of least ``E_inner`` (``chosen``).

    ``scores``: the :data:`COLUMNS` but ``chosen``. Ties go to the smaller basis size, then
    to the first listed. A fold whose every candidate is infinite is refused."""
    s = scores.reset_index(drop=True).copy()
    s["chosen"] = False
    for key, g in s.groupby(["split", "fold", "unit"], sort=False):
        finite = g[np.isfinite(g.E_inner)]
        if finite.empty:
            raise ValueError(f"selection {key}: no candidate could be scored on the inner folds")
        best = finite.sort_values(["E_inner", "basis_size"], kind="stable").index[0]
        s.loc[best, "chosen"] = True
    return s[COLUMNS]


def on_edge(value: float, grid: list[float]) -> bool:
    """Whether a chosen value is the smallest or largest of its grid (more than one value)."""
    g = sorted(float(v) for v in grid)
    return len(g) > 1 and float(value) in (g[0], g[-1])
