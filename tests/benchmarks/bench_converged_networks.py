"""Are the paper-recipe networks undertrained? (run on demand, not by pytest; writes a CSV)

    python tests/benchmarks/bench_converged_networks.py --split kfold --folds 0 1

On the paper-size torn_spheroid snapshots (results/paper/torn_spheroid/fom/snapshots.h5,
made by the study), for each fold asked for: ML 128 x 2 and POD-ML 128 x 2 (basis sizes
5, 11, 20, one batched model) trained twice on the fold's training rows,

- ``paper``: [GROM]'s recipe, as the study trains them (1024 epochs of Adam at 1e-3, one
  output scale);
- ``converged``: up to ``--max-epochs`` epochs, the learning rate decaying geometrically
  from 1e-3 to 1e-5 (over ``--decay-epochs``, then held; over all of them by default), 10 % of the training rows held back for early stopping (patience
  ``--patience`` epochs, the weights of the least validation loss kept), and for POD-ML
  each coefficient standardised on its own (rombench.rom.ml.TrainSettings);
- ``lbfgs``: as ``converged`` but full-batch L-BFGS in float64 (``--max-epochs`` / 10
  iterations at most, patience ``--patience`` / 10 iterations), POD-ML one network per
  basis size;
- ``per_coefficient``: POD-ML only, as ``converged`` but one network per POD coefficient
  (20 single-output networks trained as one batched model, each stopping on its own);
  basis size l uses the first l of them, so no coefficient shares a hidden layer with
  another (ML is not trained again);

and the projection floor of the fold's basis (``Psi Psi^T u`` on the held-out rows, the
best any model in that basis can do). Columns: held-out E (eqs. 14, 20 over the fold's test
rows), epochs run, the epoch kept, the final training and least validation loss (scaled
units), CPU seconds of the training, one thread.

Writes (merging by split, fold and recipe) results/benchmarks/converged_networks.csv.
"""

from __future__ import annotations

import argparse
import copy
import platform
import time
from dataclasses import replace
from pathlib import Path

import numpy as np
import pandas as pd

from rombench import io
from rombench.config import load_and_validate
from rombench.rom import metrics
from rombench.rom import ml as mlmod
from rombench.rom.pod import pod
from rombench.stages.grom import RECIPES, read_fom, scene_folds, train_settings
from rombench.util.timing import fixed_threads

OUT = Path("results/benchmarks/converged_networks.csv")
SNAPSHOTS = Path("results/paper/torn_spheroid/fom/snapshots.h5")
SIZES = (5, 11, 20)
ARCH = mlmod.Architecture(128, 2)


def recipes(
    scene: dict, max_epochs: int, patience: int, decay_epochs: int | None = None
) -> dict[str, dict[str, mlmod.TrainSettings]]:
    """recipe -> {"ml": settings, "podml": settings}: the pipeline's paper and converged
    recipes (rombench.stages.grom.train_settings, the converged one with ``max_epochs``,
    ``patience`` and ``decay_epochs``), and the two variants of this benchmark built on the converged one."""
    scene = copy.deepcopy(scene)
    scene["ml"]["converged"] |= {
        "epochs": max_epochs,
        "patience": patience,
        "decay_epochs": decay_epochs,
    }
    out = {r: {m: train_settings(scene, r, m) for m in ("ml", "podml")} for r in RECIPES}
    lbfgs = {
        "epochs": max_epochs // (10 * mlmod.LBFGS_ITERATIONS),
        "dtype": "float64",  # its line search needs the digits
        "patience": patience // (10 * mlmod.LBFGS_ITERATIONS),
        "optimizer": "lbfgs",
        "final_learning_rate": None,
        "decay_epochs": None,
    }
    out["lbfgs"] = {m: replace(s, **lbfgs) for m, s in out["converged"].items()}
    out["per_coefficient"] = {"podml": out["converged"]["podml"]}
    return out


def held_out_error(prediction: np.ndarray, truth: np.ndarray) -> float:
    return metrics.total_error(metrics.relative_squared_errors(prediction, truth))


def row(split, fold, method, recipe, l, E, model, cpu, member=0) -> dict:
    out = {"split": split, "fold": fold, "method": method, "recipe": recipe, "basis_size": l}
    out |= {"E_heldout": E, "cpu_s": cpu}
    if model is not None:
        out |= {
            "epochs_run": int(model.loss_history.size),
            "final_train_loss": float(model.loss_history[-1]),
        }
        if model.best_epoch is not None:
            out |= {
                "epoch_kept": int(model.best_epoch[member]),
                "least_validation_loss": float(model.validation_history[:, member].min()),
            }
    return out


def one_fold(
    scene: dict,
    snaps,
    split: str,
    fold: int,
    settings: dict,
    chosen: list[str],
    methods=("ml", "podml"),
) -> list[dict]:
    f = scene_folds(scene, snaps, split)[fold]
    x, U = snaps.params, snaps.fields["displacement"]
    basis = pod(U[f.train], "nomean", scene["pod"]["method"], max_modes=max(SIZES))
    zeta = basis.project(U[f.train])
    rows = []
    for l in SIZES:
        modes = basis.modes[:, :l]
        floor = held_out_error(U[f.test] @ modes @ modes.T, U[f.test])
        rows.append(row(split, fold, "projection", "-", l, floor, None, 0.0))
    for recipe, s in settings.items():
        if recipe not in chosen:
            continue
        if recipe == "per_coefficient":  # a single-output network per coefficient
            start = time.process_time()
            net = mlmod.train(
                x[f.train], [zeta[:, [k]] for k in range(max(SIZES))], ARCH, s["podml"]
            )
            cpu = time.process_time() - start
            coefficients = np.hstack([net.predict(x[f.test], k) for k in range(max(SIZES))])
            for l in SIZES:
                E = held_out_error(coefficients[:, :l] @ basis.modes[:, :l].T, U[f.test])
                rows.append(row(split, fold, "podml", recipe, l, E, net, cpu, member=l - 1))
            print(pd.DataFrame(rows).to_string(), flush=True)
            continue
        if "ml" in methods:
            start = time.process_time()
            net = mlmod.train(x[f.train], [U[f.train]], ARCH, s["ml"])
            cpu = time.process_time() - start
            E = held_out_error(net.predict(x[f.test]), U[f.test])
            rows.append(row(split, fold, "ml", recipe, None, E, net, cpu))
        if "podml" in methods and s["podml"].optimizer == "lbfgs":  # one network per basis size
            for l in SIZES:
                start = time.process_time()
                net = mlmod.train(x[f.train], [zeta[:, :l]], ARCH, s["podml"])
                cpu = time.process_time() - start
                E = held_out_error(net.predict(x[f.test]) @ basis.modes[:, :l].T, U[f.test])
                rows.append(row(split, fold, "podml", recipe, l, E, net, cpu, member=0))
        elif "podml" in methods:  # one batched model, every basis size a member
            start = time.process_time()
            net = mlmod.train(x[f.train], [zeta[:, :l] for l in SIZES], ARCH, s["podml"])
            cpu = time.process_time() - start
            for k, l in enumerate(SIZES):
                coefficients = net.predict(x[f.test], k)
                E = held_out_error(coefficients @ basis.modes[:, :l].T, U[f.test])
                rows.append(row(split, fold, "podml", recipe, l, E, net, cpu, member=k))
        print(pd.DataFrame(rows).to_string(), flush=True)
    return rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--split", default="kfold")
    parser.add_argument("--folds", type=int, nargs="+", default=[0])
    parser.add_argument("--max-epochs", type=int, default=8000)
    parser.add_argument("--patience", type=int, default=400)
    parser.add_argument("--decay-epochs", type=int, default=None)
    parser.add_argument("--methods", nargs="+", default=["ml", "podml"], choices=["ml", "podml"])
    parser.add_argument("--recipes", nargs="+", default=["paper", "converged", "lbfgs"])
    args = parser.parse_args()
    scene = load_and_validate("config/config.yaml")["scenes"]["torn_spheroid"]
    snaps = read_fom(SNAPSHOTS, scene)
    settings = recipes(scene, args.max_epochs, args.patience, args.decay_epochs)
    machine = f"{platform.node()} {platform.processor() or platform.machine()}"
    with fixed_threads(1):
        rows = [
            r
            for k in args.folds
            for r in one_fold(scene, snaps, args.split, k, settings, args.recipes, args.methods)
        ]
    frame = pd.DataFrame(rows).assign(
        max_epochs=args.max_epochs,
        decay_epochs=args.decay_epochs or args.max_epochs,
        threads=1,
        machine=machine,
        date=time.strftime("%Y-%m-%d"),
    )
    keys = ["split", "fold", "method", "recipe", "max_epochs", "decay_epochs"]
    if OUT.exists():
        old = pd.read_csv(OUT)
        for key in ("max_epochs", "decay_epochs"):  # rows from before the cap was a column
            old[key] = old[key].fillna(8000) if key in old else 8000
        done = set(map(tuple, frame[keys].to_numpy().tolist()))
        old = old[[key not in done for key in map(tuple, old[keys].to_numpy().tolist())]]
        frame = pd.concat([old, frame], ignore_index=True)
    io.atomic_write_text(OUT, frame.to_csv(index=False))


if __name__ == "__main__":
    main()
