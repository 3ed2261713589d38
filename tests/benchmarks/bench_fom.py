"""Benchmark of the torn_spheroid FOM (run on demand, not by pytest; writes a CSV).

    python tests/benchmarks/bench_fom.py                 # assembly and linear solves

Assembly = one call of ``residual_and_tangent`` (deformation gradients, HGO stress and
tangent at every Gauss point, element kernels, follower pressure, CSR scatter) with each
kernel (``numpy``, the einsum reference; ``compiled``, rombench.fom.solid.kernels), on one
core (BLAS limited by threadpoolctl), median of repeats after a warm-up. The linear solve
of one Newton step (the first iterate of the next load, 12.5 kPa from the solution at
10 kPa) with SuperLU as the FOM does, and, as the alternative a Newton solver could take,
GMRES preconditioned by the previous load's LU factors (its back-solve only, to a
relative residual of 1e-8 and 1e-11; ``iterations`` is its count). The cost of all
snapshots is measured by the pipeline itself (``snakemake --cores 2 .../fom/snapshots.h5``:
one job per parameter set, timings in results/{study}/benchmarks/ and in snapshots.h5's
/extra).
"""

from __future__ import annotations

import argparse
import os
import platform
from dataclasses import replace
from pathlib import Path

import pandas as pd
import scipy.sparse.linalg as spla

from rombench import io
from rombench.config import load_and_validate
from rombench.fom.scenes import torn_spheroid as ts
from rombench.fom.solid.newton import linear_solve, lu_factor
from rombench.util.timing import time_call

OUT = Path("results/benchmarks")


def _gmres(K, b, lu, rtol):
    """GMRES on K x = b preconditioned by the factors ``lu`` of another tangent; returns
    the number of iterations."""
    count = []
    M = spla.LinearOperator(K.shape, lu.solve)
    _, info = spla.gmres(
        K,
        b,
        M=M,
        rtol=rtol,
        atol=0.0,
        restart=50,
        maxiter=4,
        callback=count.append,
        callback_type="pr_norm",
    )
    if info != 0:
        raise RuntimeError(f"GMRES did not reach {rtol:g} (info {info})")
    return len(count)


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--config", default="config/config.yaml")
    parser.add_argument("--repeats", type=int, default=7)
    args = parser.parse_args()
    cfg = load_and_validate(args.config)["scenes"]["torn_spheroid"]
    machine = f"{platform.node()} {platform.processor() or platform.machine()}"
    rows = []

    def add(what, kernel, h, problem, t, iterations=None):
        rows.append(
            {"benchmark": what, "kernel": kernel, "h_mm": h}
            | {"n_cells": problem.mesh.cells.shape[0], "n_dofs": problem.n_dofs}
            | {"cpu_s": t.cpu_s, "wall_s": t.wall_s, "threads": t.threads}
            | {"repeats": t.repeats, "iterations": iterations}
            | {"load_1min": os.getloadavg()[0], "machine": machine}
        )
        print(rows[-1], flush=True)

    for h in sorted({cfg["mesh"]["h_mm"], 2.0}):
        problem = ts.build_from_config(cfg, "mu1", h=h)
        problem.compile_kernels()
        # a deformed state: the converged solution at 10 kPa, and the next load's first step
        u = ts.solve(problem, [10.0], ts.newton_from_config(cfg)).displacement[-1]
        for kernel in ts.KERNELS:
            p = replace(problem, kernel=kernel)
            _, t = time_call(p.residual_and_tangent, u, 10.0, repeats=args.repeats, threads=1)
            add("assemble_residual_and_tangent", kernel, h, problem, t)
        _, K_previous, _ = problem.residual_and_tangent(u, 10.0)
        R, K, _ = problem.residual_and_tangent(u, 12.5)
        _, t = time_call(linear_solve, K, -R, repeats=args.repeats, threads=1)
        add("sparse_lu_solve", "-", h, problem, t)
        lu = lu_factor(K_previous)
        for rtol in (1e-8, 1e-11):
            its, t = time_call(_gmres, K, -R, lu, rtol, repeats=args.repeats, threads=1)
            add(f"gmres_previous_lu_rtol_{rtol:g}", "-", h, problem, t, its)
    io.atomic_write_text(OUT / "fom_torn_spheroid.csv", pd.DataFrame(rows).to_csv(index=False))


if __name__ == "__main__":
    main()
