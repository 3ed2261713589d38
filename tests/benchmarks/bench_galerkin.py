"""Nonlinear POD-Galerkin with and without ECSW against the FOM on an unseen fibre set
(run on demand, not by pytest; writes a CSV)

    python tests/benchmarks/bench_galerkin.py --held-out 0 --sizes 5 11 20 --tau 1e-2 1e-3

On the paper-size torn_spheroid snapshots (results/paper/torn_spheroid/fom/snapshots.h5,
made by the study): the fibre set ``--held-out`` (0 = mu1) is left out; the POD basis
(uncentred, as [GROM]) comes from the other sets' 210 snapshots, and so do the ECSW
weights (cells and pressure faces apart, rombench.rom.ecsw). Then, in one run on one
thread, the held-out set's whole load path (its 30 pressures, from zero) is solved by

- the FOM (Newton with continuation, as the study's FOM runs),
- the unreduced POD-Galerkin ROM for each basis size (every iteration assembles the
  full residual and tangent),
- the ECSW ROM for each basis size and tolerance, sampling cells (the study's) and, with
  ``--sampling cells points``, quadrature points (rombench.rom.galerkin.PointHyperReducedSystem),

and each is scored against the stored FOM snapshots of that set: E over its 30
snapshots (eq. 9, **predictive**: the set was in no basis and no weight), Newton
iterations, CPU seconds of the path (the median of ``--repeats`` solves) and per Newton
iteration, and for ECSW the sampled cells and faces and the milliseconds of one reduced
residual-and-tangent evaluation (median of 20) and its microseconds per sampled
quadrature point; for point sampling the ``cells`` column counts sampled quadrature
points (``n_cells`` of them). The FOM is solved with each of ``--kernels``: ``numpy``
(the einsum reference) and ``compiled`` (rombench.fom.solid.kernels, which every ROM
uses), so a speed-up can be read against either.

Writes results/benchmarks/galerkin.csv (merged by held-out set, method, kernel, size and
tau).
"""

from __future__ import annotations

import argparse
import os
import platform
import time
from dataclasses import replace
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pandas as pd

from rombench import io
from rombench.config import load_and_validate
from rombench.fom.scenes import torn_spheroid as ts
from rombench.rom import metrics
from rombench.rom.pod import pod
from rombench.stages import galerkin as gal
from rombench.stages.grom import read_fom
from rombench.util.timing import fixed_threads, time_call

OUT = Path("results/benchmarks/galerkin.csv")
SNAPSHOTS = Path("results/paper/torn_spheroid/fom/snapshots.h5")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--held-out", type=int, default=0)
    parser.add_argument("--sizes", type=int, nargs="+", default=[5, 11, 20])
    parser.add_argument("--tau", type=float, nargs="+", default=[1e-2, 1e-3])
    parser.add_argument(
        "--sampling",
        nargs="+",
        choices=["cells", "points"],
        default=["cells"],
        help="ECSW on cells (the study's) and/or on quadrature points",
    )
    parser.add_argument("--repeats", type=int, default=5, help="solves of each path (median)")
    parser.add_argument("--kernels", nargs="+", choices=ts.KERNELS, default=list(ts.KERNELS))
    args = parser.parse_args()
    cfg = load_and_validate("config/config.yaml")["scenes"]["torn_spheroid"]
    snaps = read_fom(SNAPSHOTS, cfg)
    names = list(cfg["parameter_sets"])
    held = names[args.held_out]
    U = snaps.fields["displacement"]
    test = np.flatnonzero(snaps.run == args.held_out)
    train = np.flatnonzero(snaps.run != args.held_out)
    loads = snaps.params[test, -1]
    settings = ts.newton_from_config(cfg)
    rows = []

    def timed(solve, *solve_args, **solve_kwargs):
        """The path of ``solve(...)`` and the median CPU seconds of ``--repeats`` solves
        (no warm-up: the kernels are compiled before)."""
        path, t = time_call(solve, *solve_args, repeats=args.repeats, warmup=0, **solve_kwargs)
        return path, t.cpu_s

    def row(method, l, tau, path, cpu, extra=None, kernel="compiled"):
        e = metrics.relative_squared_errors(path.displacement, U[test][: len(path.displacement)])
        iterations = int(np.sum(path.iterations))
        out = {"held_out": held, "method": method, "kernel": kernel, "basis_size": l, "tau": tau}
        out |= {"status": path.status, "loads_reached": len(path.displacement)}
        out |= {"E_heldout": metrics.total_error(e) if path.status == "converged" else np.nan}
        out |= {"iterations": iterations, "path_cpu_s": cpu, "repeats": args.repeats}
        out |= {"iteration_ms": 1e3 * cpu / iterations}
        rows.append(out | (extra or {}))
        print(pd.DataFrame(rows).to_string(), flush=True)

    with fixed_threads(1):
        problem = ts.build_from_config(cfg, held)
        problem.compile_kernels()
        for kernel in args.kernels:
            fom, cpu = timed(ts.solve, replace(problem, kernel=kernel), loads, settings)
            path = SimpleNamespace(
                displacement=fom.displacement,
                status="converged",  # ts.solve raises where a load is not reached
                iterations=[r.iterations for r in fom.records],
            )
            row("fom", 0, 0.0, path, cpu, None, kernel)
        basis_all = pod(U[train], "nomean", cfg["pod"]["method"], max_modes=max(args.sizes))
        nq = problem.disc.wdetJ.shape[1]
        training = {
            int(k): ts.build_from_config(cfg, names[k], mesh=problem.mesh)
            for k in np.unique(snaps.run[train])
        }
        for l in args.sizes:
            basis = np.ascontiguousarray(basis_all.modes[problem.free, :l])
            path, cpu = timed(gal.solve_reduced, problem, basis, loads, settings)
            row("galerkin", l, 0.0, path, cpu)
            for sampling in args.sampling:
                points = sampling == "points"
                # ECSW: each training snapshot's contributions under its own fibres
                start = time.process_time()
                cc, fc = gal.training_contributions(
                    training, basis, U[train], snaps.run[train], snaps.params[train, -1], points
                )
                offline = time.process_time() - start
                for tau in args.tau:
                    start = time.process_time()
                    weights = gal.ecsw_weights(cc, fc, l, tau)
                    nnls_cpu = time.process_time() - start
                    hr = gal.hyper_reduced(problem, basis, weights, points)
                    q = basis.T @ U[test[-1]][problem.free]
                    _, evaluation = time_call(hr.residual_and_tangent, q, loads[-1], repeats=20)
                    path, cpu = timed(gal.solve_reduced, problem, basis, loads, settings, system=hr)
                    cells, faces = weights
                    extra = {"cells": cells.elements.size, "faces": faces.elements.size}
                    extra |= {"n_cells": cells.n_elements, "n_faces": faces.n_elements}
                    n_points = cells.elements.size * (1 if points else nq)
                    extra |= {"evaluation_ms": 1e3 * evaluation.cpu_s}
                    extra |= {"point_us": 1e6 * evaluation.cpu_s / n_points}
                    extra |= {"offline_contributions_cpu_s": offline}
                    extra |= {"offline_nnls_cpu_s": nnls_cpu}
                    method = "galerkin_ecsw_points" if points else "galerkin_ecsw"
                    row(method, l, tau, path, cpu, extra)
    frame = pd.DataFrame(rows).assign(
        threads=1,
        load_1min=os.getloadavg()[0],  # the machine's load at the end of the run
        machine=f"{platform.node()} {platform.processor() or platform.machine()}",
        date=time.strftime("%Y-%m-%d"),
    )
    if OUT.exists():
        old = pd.read_csv(OUT)
        old["kernel"] = old["kernel"].fillna("numpy") if "kernel" in old else "numpy"
        keys = ["held_out", "method", "kernel", "basis_size", "tau"]
        done = set(map(tuple, frame[keys].to_numpy().tolist()))
        keep = [k not in done for k in map(tuple, old[keys].to_numpy().tolist())]
        frame = pd.concat([old[keep], frame], ignore_index=True)
    io.atomic_write_text(OUT, frame.to_csv(index=False))


if __name__ == "__main__":
    main()
