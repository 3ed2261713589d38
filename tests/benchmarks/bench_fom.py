"""Benchmark of the torn_spheroid FOM (run on demand, not by pytest; writes a CSV).

    python tests/benchmarks/bench_fom.py                 # tangent assembly at h = 1 mm
    python tests/benchmarks/bench_fom.py --snapshots     # + all parameter sets, 2 processes

Assembly = one call of ``residual_and_tangent`` (deformation gradients, HGO stress and
tangent at every Gauss point, element kernels, follower pressure, CSR scatter), on one
core (BLAS limited by threadpoolctl), median of repeats after a warm-up. The snapshot run
solves every parameter set of config/config.yaml over the 30 pressures, one process per
core, and reports the wall time of the whole set.
"""

from __future__ import annotations

import argparse
import csv
import platform
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

from rombench.config import load_and_validate
from rombench.fom import torn_spheroid as ts
from rombench.fom.newton import linear_solve
from rombench.timing import Stopwatch, time_call

OUT = Path("results/benchmarks")


def _solve_set(args):
    cfg, name = args
    with Stopwatch(threads=1) as sw:
        problem = ts.build_from_config(cfg, name)
        res = ts.solve(problem, cfg["pressures_kpa"], ts.newton_from_config(cfg))
    return name, sw.cpu_s, sw.wall_s, sum(r.iterations for r in res.records), len(res.records)


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--config", default="config/config.yaml")
    parser.add_argument("--snapshots", action="store_true")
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
    if args.snapshots:
        names = list(cfg["parameter_sets"])
        t0 = time.perf_counter()
        with ProcessPoolExecutor(max_workers=2) as pool:
            runs = list(pool.map(_solve_set, [(cfg, n) for n in names]))
        wall = time.perf_counter() - t0
        for name, cpu, w, iters, levels in runs:
            rows.append(
                {
                    "benchmark": f"fom_run_{name}",
                    "h_mm": cfg["mesh"]["h_mm"],
                    "n_cells": "",
                    "n_dofs": "",
                    "cpu_s": cpu,
                    "wall_s": w,
                    "threads": 1,
                    "repeats": 1,
                    "machine": f"{machine}; {iters} Newton iterations, {levels} levels",
                }
            )
        n_snap = sum(r[4] for r in runs)
        rows.append(
            {
                "benchmark": f"fom_all_{n_snap}_snapshots_2_processes",
                "h_mm": cfg["mesh"]["h_mm"],
                "n_cells": "",
                "n_dofs": "",
                "cpu_s": sum(r[1] for r in runs),
                "wall_s": wall,
                "threads": 2,
                "repeats": 1,
                "machine": machine,
            }
        )
        print(rows[-1])
    OUT.mkdir(parents=True, exist_ok=True)
    with open(OUT / "fom_torn_spheroid.csv", "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)


if __name__ == "__main__":
    main()
