"""Benchmark of ML training throughput against this machine's sgemm peak (writes a CSV).

    python tests/benchmarks/bench_ml.py [--epochs 5] [--threads 1 2]

Peak: torch matmul of two 2048 x 2048 float32 matrices (2 n^3 flops), median of repeats.
Training: the ML network of [GROM] sec. 2.3 (inputs 4 -> LS x ND sigmoid -> m outputs,
full batch of 216 snapshots, Adam) for a few epochs on the paper's output size m = 10908;
flops per epoch counted as 3 x 2 x (multiply-adds of the forward pass) (forward, and the
two products of the backward pass), so GFLOP/s = flops / median epoch time.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np
import pandas as pd
import torch

from rombench import io
from rombench.rom import ml
from rombench.util.timing import fixed_threads

OUT = Path("results/benchmarks")


def sgemm_gflops(n: int = 2048, repeats: int = 5) -> float:
    a, b = torch.rand(n, n), torch.rand(n, n)
    a @ b
    times = []
    for _ in range(repeats):
        t = time.perf_counter()
        a @ b
        times.append(time.perf_counter() - t)
    return 2 * n**3 / np.median(times) / 1e9


def training_gflops(width: int, depth: int, m: int, n: int, epochs: int) -> tuple[float, float]:
    """Per-epoch time as (t(1 + epochs) - t(1)) / epochs, so set-up and scaling drop out."""
    rng = np.random.default_rng(0)
    x, y = rng.random((n, 4)), rng.random((n, m))
    arch = ml.Architecture(width, depth)

    def run(k: int) -> float:
        t = time.perf_counter()
        ml.train(x, [y], arch, ml.TrainSettings(epochs=k))
        return time.perf_counter() - t

    run(1)  # warm-up
    epoch_s = (run(1 + epochs) - run(1)) / epochs
    macs = n * (4 * width + (depth - 1) * width * width + width * m)
    return 6 * macs / epoch_s / 1e9, epoch_s


def main() -> None:
    p = argparse.ArgumentParser()
    p.add_argument("--epochs", type=int, default=5)
    p.add_argument("--threads", type=int, nargs="+", default=[1, 2])
    args = p.parse_args()
    rows = []
    for threads in args.threads:
        with fixed_threads(threads):
            peak = sgemm_gflops()
            for width, depth in ((128, 2), (512, 2), (2048, 2)):
                gflops, epoch_s = training_gflops(width, depth, 10908, 216, args.epochs)
                rows.append(
                    {
                        "threads": threads,
                        "network": f"{width}x{depth}",
                        "m": 10908,
                        "epoch_s": epoch_s,
                        "gflops": gflops,
                        "sgemm_peak_gflops": peak,
                        "fraction_of_peak": gflops / peak,
                    }
                )
                print(rows[-1])
    io.atomic_write_text(OUT / "ml_training.csv", pd.DataFrame(rows).to_csv(index=False))


if __name__ == "__main__":
    main()
