"""Where POD-load ([GROM] Remark 2.2) loses its accuracy: the interpolated load or the map
(run on demand, not by pytest; writes a CSV).

    python tests/benchmarks/bench_pod_load.py [--config config/config.yaml]

On every fold of the torn_spheroid comparison splits, POD-load is fitted as the
comparison stage fits it (``stages.comparison.fit_fold``) and each test snapshot is
predicted three ways at every basis size l:

- ``interp``: the method, ``zeta = F_l(Psi_l^T f~)`` with ``f~`` the load interpolated
  linearly in the fibre angles and the pressure;
- ``oracle``: the same ``F_l`` at the snapshot's true projected load ``Psi_l^T f``;
- ``floor``: the orthogonal projection ``Psi_l Psi_l^T u`` (the best of the basis).

It also stores the relative error of the interpolated load, ``|f~ - f| / |f|`` and of its
projection. Writes results/benchmarks/pod_load_oracle.csv (one row per split, fold, l and
test snapshot: the three squared relative errors) and prints ``E`` per split and l (eq. 9
of [GROM] over the split's test rows). Needs the paper study's torn_spheroid snapshots
(``snakemake results/paper/torn_spheroid/fom/snapshots.h5``).
"""

from __future__ import annotations

import argparse
import copy
import platform
from pathlib import Path

import numpy as np
import pandas as pd

from rombench import io, paths
from rombench.config import load_and_validate
from rombench.rom import metrics
from rombench.stages.comparison import check_sizes, external_loads, fit_fold
from rombench.stages.grom import read_fom, scene_folds

OUT = Path("results/benchmarks/pod_load_oracle.csv")


def fold_rows(cfg, snaps, free, loads, fold, sizes) -> list[dict]:
    x, U = snaps.params, snaps.fields["displacement"]
    basis, _, fits = fit_fold(cfg, x, U, fold, sizes, "", snaps.run, (free, loads))
    fit = fits[("pod_load", "cubic")][0]
    truth, f_true = U[fold.test], loads[fold.test]
    f_int = fit.interpolated_load(x[fold.test])
    load_err = np.linalg.norm(f_int - f_true, axis=1) / np.linalg.norm(f_true, axis=1)
    rows = []
    for l in sizes:
        if l in fit.failed:
            continue
        modes = basis.modes[:, :l]
        g_true, g_int = f_true @ fit.modes_free[:, :l], f_int @ fit.modes_free[:, :l]
        g_err = np.linalg.norm(g_int - g_true, axis=1) / np.linalg.norm(g_true, axis=1)
        e = {
            "interp": fit.predict(x[fold.test], l) @ modes.T,
            "oracle": fit.at_load(g_true, l) @ modes.T,
            "floor": truth @ modes @ modes.T,
        }
        e = {k: metrics.relative_squared_errors(v, truth) for k, v in e.items()}
        for i, s in enumerate(fold.test):
            rows.append(
                {"split": fold.split, "fold": fold.index, "basis_size": l, "snapshot": s}
                | {f"e_{k}": v[i] for k, v in e.items()}
                | {"load_rel_error": load_err[i], "projected_load_rel_error": g_err[i]}
            )
    return rows


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--config", default="config/config.yaml")
    args = ap.parse_args()
    config = load_and_validate(args.config)
    cfg = copy.deepcopy(config["scenes"]["torn_spheroid"])
    cfg["comparison"]["methods"] = ["pod_load"]  # fit_fold fits POD-load alone
    path = paths.snapshots(paths.study(config["study"]), "torn_spheroid")
    snaps = read_fom(path, cfg)
    free, loads = external_loads(cfg, snaps)
    rows = []
    for split in cfg["comparison"]["splits"]:
        folds = scene_folds(cfg, snaps, split)
        sizes = check_sizes(cfg, folds)
        for fold in folds:
            rows += fold_rows(cfg, snaps, free, loads, fold, sizes)
    table = pd.DataFrame(rows)
    errors = [c for c in table.columns if c.startswith("e_")]
    if not np.all(np.isfinite(table[errors + ["load_rel_error"]])):
        raise io.ResultFileError(f"{OUT}: a non-finite error")
    OUT.parent.mkdir(parents=True, exist_ok=True)
    io.atomic_write_text(OUT, table.to_csv(index=False))
    print(f"{platform.processor() or platform.machine()}, one thread; wrote {OUT}")
    E = table.groupby(["split", "basis_size"])[errors].agg(
        lambda e: metrics.total_error(e.to_numpy())
    )
    E["load_rel_error_median"] = table.groupby(["split", "basis_size"]).load_rel_error.median()
    print(E.to_string(float_format=lambda v: f"{v:.3g}"))


if __name__ == "__main__":
    main()
