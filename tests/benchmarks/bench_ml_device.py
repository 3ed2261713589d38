"""Benchmark of the [GROM] networks on the CPU and on a GPU, one fold each (writes a CSV).

    python tests/benchmarks/bench_ml_device.py SNAPSHOTS [--devices cpu cuda] [--epochs N]

SNAPSHOTS: the paper study's torn_spheroid snapshots
(``snakemake --cores N results/paper/torn_spheroid/fom/snapshots.h5``, about 7 min on 2
cores). For each device (config ``ml.device``; cuda is refused where torch has no GPU) it
trains fold 0 of ``kfold`` for every Table 2 architecture by the paper recipe, and the
converged 128 x 2 on fold 0 of ``leave_one_set_out``, each through the study's own stage
(rombench.stages.grom.ml_fold_stage, one thread), and records the wall seconds of the
training, its throughput against the device's float32 matrix-product peak (flops per
epoch counted as in bench_ml.py: 6 x the forward pass's multiply-adds, over the training
rows) and the fold's held-out E. ``--epochs`` shortens the paper recipe (E is then not
Table 2's; the throughput is). Writes ``results/benchmarks/ml_device.csv``.
"""

from __future__ import annotations

import argparse
import copy
import tempfile
import time
from pathlib import Path

import numpy as np
import pandas as pd
import torch

from rombench import io
from rombench.config import load_config, validate_config
from rombench.rom import metrics, ml
from rombench.stages.grom import ml_fold_stage, read_fom

OUT = Path("results/benchmarks")


def matmul_peak_gflops(device: torch.device, n: int = 4096, repeats: int = 5) -> float:
    """float32 ``a @ b`` of two n x n matrices on ``device`` (2 n^3 flops), median."""
    a, b = torch.rand(n, n, device=device), torch.rand(n, n, device=device)
    times = []
    for _ in range(repeats + 1):  # the first is a warm-up
        if device.type == "cuda":
            torch.cuda.synchronize()
        t = time.perf_counter()
        a @ b
        if device.type == "cuda":
            torch.cuda.synchronize()
        times.append(time.perf_counter() - t)
    return 2 * n**3 / np.median(times[1:]) / 1e9


def main() -> None:
    p = argparse.ArgumentParser()
    p.add_argument("snapshots")
    p.add_argument("--config", default="config/config.yaml")
    p.add_argument("--devices", nargs="+", default=["cpu", "cuda"], choices=["cpu", "cuda"])
    p.add_argument("--epochs", type=int, default=None)
    args = p.parse_args()
    base = validate_config(load_config(args.config))["scenes"]["torn_spheroid"]
    snaps = read_fom(args.snapshots, base)
    n_in, n_out = snaps.params.shape[1], snaps.fields["displacement"].shape[1]
    jobs = [("kfold", "paper", w, d) for w, d in base["ml"]["architectures"]]
    jobs.append(("leave_one_set_out", "converged", 128, 2))
    rows = []
    for name in args.devices:
        device = ml.resolve_device(name)
        torch.set_num_threads(1)
        peak = matmul_peak_gflops(device)
        warm = np.zeros((8, n_in))  # first use of the device (CUDA context, kernels)
        ml.train(warm, [np.zeros((8, 3))], ml.Architecture(8, 2), ml.TrainSettings(2, device=name))
        scene = copy.deepcopy(base)
        scene["ml"]["device"] = name
        if args.epochs is not None:
            scene["ml"]["epochs"] = args.epochs
        for split, recipe, width, depth in jobs:
            with tempfile.TemporaryDirectory() as tmp:
                out = Path(tmp) / "fold.h5"
                ml_fold_stage(
                    scene, args.snapshots, width, depth, 0, out, split=split, recipe=recipe
                )
                a, attrs = io.read_arrays_h5(out)
            n_train = snaps.n_snapshots - a["heldout"].size - a["validation"].size
            macs = n_train * (n_in * width + (depth - 1) * width * width + width * n_out)
            epochs, seconds = a["loss"].size, float(a["offline_wall_s"].item())
            rows.append(
                {"architecture": f"{width}x{depth}", "split": split, "recipe": recipe}
                | {"device": attrs["device"], "threads": 1, "epochs": epochs}
                | {"seconds": seconds, "gflops": 6 * macs * epochs / seconds / 1e9}
                | {"peak_gflops": peak}
                | {"E": metrics.total_error(a["e"][a["heldout"]])}
            )
            rows[-1]["fraction_of_peak"] = rows[-1]["gflops"] / peak
            print(rows[-1], flush=True)
    io.atomic_write_text(OUT / "ml_device.csv", pd.DataFrame(rows).to_csv(index=False))


if __name__ == "__main__":
    main()
