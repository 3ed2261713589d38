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
iterations, CPU seconds of the path, and for ECSW the sampled cells and faces and the
milliseconds of one reduced residual-and-tangent evaluation (median of 20); for point
sampling the ``cells`` column counts sampled quadrature points (``n_cells`` of them).

Writes results/benchmarks/galerkin.csv (merged by held-out set, method, size and tau).
"""

from __future__ import annotations

import argparse
import platform
import time
from pathlib import Path

import numpy as np
import pandas as pd

from rombench import io
from rombench.config import load_and_validate
from rombench.fom.scenes import torn_spheroid as ts
from rombench.rom import metrics
from rombench.rom.pod import pod
from rombench.stages import galerkin as gal
from rombench.stages.grom import read_fom
from rombench.util.timing import fixed_threads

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

    def row(method, l, tau, path, cpu, extra=None):
        e = metrics.relative_squared_errors(path.displacement, U[test][: len(path.displacement)])
        out = {"held_out": held, "method": method, "basis_size": l, "tau": tau}
        out |= {"status": path.status, "loads_reached": len(path.displacement)}
        out |= {"E_heldout": metrics.total_error(e) if path.status == "converged" else np.nan}
        out |= {"iterations": int(np.sum(path.iterations)), "path_cpu_s": cpu}
        rows.append(out | (extra or {}))
        print(pd.DataFrame(rows).to_string(), flush=True)

    with fixed_threads(1):
        problem = ts.build_from_config(cfg, held)
        start = time.process_time()
        fom = ts.solve(problem, loads, settings)
        fom_cpu = time.process_time() - start
        e = metrics.relative_squared_errors(np.asarray(fom.displacement), U[test])
        rows.append(
            {"held_out": held, "method": "fom", "basis_size": 0, "tau": 0.0}
            | {"status": "converged", "loads_reached": loads.size}
            | {"E_heldout": metrics.total_error(e), "path_cpu_s": fom_cpu}
        )
        basis_all = pod(U[train], "nomean", cfg["pod"]["method"], max_modes=max(args.sizes))
        training = {
            int(k): ts.build_from_config(cfg, names[k], mesh=problem.mesh)
            for k in np.unique(snaps.run[train])
        }
        for l in args.sizes:
            basis = np.ascontiguousarray(basis_all.modes[problem.free, :l])
            start = time.process_time()
            path = gal.solve_reduced(problem, basis, loads, settings)
            row("galerkin", l, 0.0, path, time.process_time() - start)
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
                    times = []
                    for _ in range(21):
                        t0 = time.process_time()
                        hr.residual_and_tangent(q, loads[-1])
                        times.append(time.process_time() - t0)
                    start = time.process_time()
                    path = gal.solve_reduced(problem, basis, loads, settings, system=hr)
                    cells, faces = weights
                    extra = {"cells": cells.elements.size, "faces": faces.elements.size}
                    extra |= {"n_cells": cells.n_elements, "n_faces": faces.n_elements}
                    extra |= {"evaluation_ms": 1e3 * float(np.median(times[1:]))}
                    extra |= {"offline_contributions_cpu_s": offline}
                    extra |= {"offline_nnls_cpu_s": nnls_cpu}
                    method = "galerkin_ecsw_points" if points else "galerkin_ecsw"
                    row(method, l, tau, path, time.process_time() - start, extra)
    frame = pd.DataFrame(rows).assign(
        threads=1,
        machine=f"{platform.node()} {platform.processor() or platform.machine()}",
        date=time.strftime("%Y-%m-%d"),
    )
    if OUT.exists():
        old = pd.read_csv(OUT)
        done = set(zip(frame.held_out, frame.method, frame.basis_size, frame.tau))
        keep = [k not in done for k in zip(old.held_out, old.method, old.basis_size, old.tau)]
        frame = pd.concat([old[keep], frame], ignore_index=True)
    io.atomic_write_text(OUT, frame.to_csv(index=False))


if __name__ == "__main__":
    main()
