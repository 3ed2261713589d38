"""The tables that stages write and the report reads: metrics.csv (:class:`MetricRow`) and
the stability verdicts (:data:`VERDICT_COLUMNS`), and the comparison's name of a network
variant (:func:`network_variant`).

metrics.csv holds one :class:`MetricRow` per (model, error measure, split).
Every method of every scene reports into the same long table (docs/design.md, "metrics.csv"),
so that one Pareto plot and one comparison table read them all. A row says what was
measured (``error`` of kind ``error_kind`` over ``n_eval`` evaluations of ``split``) of
which model (``method``, ``variant``, ``basis_size``, network ``width`` x ``depth``, CV
``fold`` of the cross-validation split ``cv_split``), and what it cost (``offline_s`` to
build, ``online_s`` per ``online_kind``, CPU seconds on ``threads`` threads of ``device``).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from dataclasses import asdict, dataclass, fields
from pathlib import Path

import pandas as pd

from rombench.errors import ResultFileError
from rombench.io.files import atomic_write_text

#: Per-level series of a prediction fold file (stages.prediction) that may hold NaN: the
#: velocity error where the FOM gas is at rest, and the pressure error beside it.
PREDICTION_NAN_SERIES = ("error_pressure", "error_velocity")


@dataclass(frozen=True)
class MetricRow:
    """One row of metrics.csv; the field order is the column order."""

    scene: str
    method: str  # grom, ml, podml, nirom
    variant: str  # G-ROM load, NIROM case-centering; "" where a method has none
    basis_size: int  # POD modes l; 0 for a method without a basis (ML)
    width: int  # network width; 0 for a method without a network
    depth: int  # hidden layers; 0 for a method without a network
    fold: int  # CV fold of the model; -1 for a model fitted on all rows
    split: str  # the rows the error is over: all, heldout
    error: float  # NaN only where the measure is undefined (a constant field's correlation)
    error_kind: str  # E_total, rel_l2_median, rmse_pressure_mean, ...
    offline_s: float
    online_s: float
    online_kind: str  # per_snapshot, per_step
    threads: int
    device: str
    n_eval: int
    cv_split: str = ""  # the folds' split: kfold, leave_one_set_out, ...; "" without folds


#: The columns of metrics.csv, in order.
COLUMNS = [f.name for f in fields(MetricRow)]

#: The first columns of a stability family's table, and the verdict table's only ones.
VERDICT_COLUMNS = ["family", "case", "verdict", "note"]

#: Error kinds (by prefix) that may be NaN, undefined rather than failed: the pressure
#: correlation of a constant field, the relative initial error of a field that is zero.
MAY_BE_NAN = ("corr_pressure_min", "re_initial_")


def metric_rows(
    model: Mapping, errors: Mapping[str, float], split: str, n_eval: int
) -> list[MetricRow]:
    """The rows of one model on one split: ``model`` holds every column but the error ones
    (``split``, ``error``, ``error_kind``, ``n_eval``), ``errors`` maps kind -> value."""
    return [
        MetricRow(**model, split=split, error=float(value), error_kind=kind, n_eval=int(n_eval))
        for kind, value in errors.items()
    ]


def metrics_frame(rows: Iterable[MetricRow]) -> pd.DataFrame:
    """The rows as a metrics.csv table (the columns of :data:`COLUMNS`, even if empty)."""
    return pd.DataFrame([asdict(r) for r in rows], columns=COLUMNS)


def check_metrics(table: pd.DataFrame, where: str | Path) -> pd.DataFrame:
    """``table`` if it has the metrics.csv columns and finite values (NaN allowed only for
    the kinds of :data:`MAY_BE_NAN`); else ResultFileError naming ``where`` and the row."""
    missing = [c for c in COLUMNS if c not in table.columns]
    if missing:
        raise ResultFileError(f"{where}: metrics without the column(s) {missing}")
    for column in ("error", "offline_s", "online_s"):
        values = pd.to_numeric(table[column], errors="coerce")
        bad = ~values.map(math.isfinite)
        if column == "error":
            bad &= ~(values.isna() & table["error_kind"].astype(str).str.startswith(MAY_BE_NAN))
        if bad.any():
            row = table[bad].iloc[0]
            raise ResultFileError(
                f"{where}: non-finite {column} {row[column]!r} in the row "
                f"{row['method']} {row['variant']} l={row['basis_size']} "
                f"{row['error_kind']}"
            )
    return table


def write_metrics(path: str | Path, rows: Iterable[MetricRow] | pd.DataFrame) -> Path:
    """Check and atomically write metrics.csv rows (nothing written if a value is bad)."""
    table = rows if isinstance(rows, pd.DataFrame) else metrics_frame(rows)
    check_metrics(table, path)
    return atomic_write_text(path, table[COLUMNS].to_csv(index=False))


def read_metrics(path: str | Path) -> pd.DataFrame:
    """A metrics.csv (or a stage's part of one), checked as :func:`write_metrics` writes it."""
    path = Path(path)
    if not path.is_file():
        raise ResultFileError(f"{path}: file does not exist")
    table = pd.read_csv(path)
    if "cv_split" in table:
        table["cv_split"] = table["cv_split"].fillna("")
    else:  # written before the column existed, when kfold was the only split
        table["cv_split"] = ["kfold" if fold >= 0 else "" for fold in table["fold"]]
    return check_metrics(table, path)


def network_variant(width: int, depth: int, recipe: str) -> str:
    """The ``variant`` of a network row: its architecture and training recipe."""
    return f"{width}x{depth} {recipe}"


def network_parts(variant: str) -> tuple[int, int, str]:
    """``(width, depth, recipe)`` of a :func:`network_variant`."""
    arch, recipe = variant.split(" ")
    width, depth = arch.split("x")
    return int(width), int(depth), recipe
