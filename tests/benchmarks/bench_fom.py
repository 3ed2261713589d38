"""Benchmark of the torn_spheroid FOM (run on demand, not by pytest; writes a CSV).

    python tests/benchmarks/bench_fom.py                 # tangent assembly and LU solve

Assembly = one call of ``residual_and_tangent`` (deformation gradients, HGO stress and
tangent at every Gauss point, element kernels, follower pressure, CSR scatter), on one
core (BLAS limited by threadpoolctl), median of repeats after a warm-up. The cost of all snapshots is
measured by the pipeline itself (``snakemake --cores 2 .../fom/snapshots.h5``: one job per
parameter set, timings in results/{study}/benchmarks/ and in snapshots.h5's /extra).
"""

from __future__ import annotations

import argparse
import platform
from pathlib import Path

import pandas as pd

from rombench import io
from rombench.config import load_and_validate
from rombench.fom.scenes import torn_spheroid as ts
from rombench.fom.solid.newton import linear_solve
from rombench.util.timing import time_call

OUT = Path("results/benchmarks")


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--config", default="config/config.yaml")
    parser.add_argument("--repeats", type=int, default=7)
    args = parser.parse_args()
    cfg = load_and_validate(args.config)["scenes"]["torn_spheroid"]
    machine = f"{platform.node()} {platform.processor() or platform.machine()}"
    rows = []
    for h in sorted({cfg["mesh"]["h_mm"], 2.0}):
        problem = ts.build_from_config(cfg, "mu1", h=h)
        # a deformed state: the converged solution at 10 kPa
        u = ts.solve(problem, [10.0], ts.newton_from_config(cfg)).displacement[-1]
        R, K, _ = problem.residual_and_tangent(u, 10.0)
        _, t_asm = time_call(problem.residual_and_tangent, u, 10.0, repeats=args.repeats, threads=1)
        _, t_sol = time_call(linear_solve, K, -R, repeats=args.repeats, threads=1)
        for what, t in (("assemble_residual_and_tangent", t_asm), ("sparse_lu_solve", t_sol)):
            rows.append(
                {
                    "benchmark": what,
                    "h_mm": h,
                    "n_cells": problem.mesh.cells.shape[0],
                    "n_dofs": problem.n_dofs,
                    "cpu_s": t.cpu_s,
                    "wall_s": t.wall_s,
                    "threads": t.threads,
                    "repeats": t.repeats,
                    "machine": machine,
                }
            )
            print(rows[-1])
    io.atomic_write_text(OUT / "fom_torn_spheroid.csv", pd.DataFrame(rows).to_csv(index=False))


if __name__ == "__main__":
    main()
