"""Benchmark of the NIROM at the paper's sizes (run on demand, not by pytest; writes a CSV).

    python tests/benchmarks/bench_nirom.py

The cost of the POD and of a roll-out depends on the sizes only (values per variable,
snapshots, modes), not on the data, so this times them on smooth synthetic trajectories
of the paper's sizes: 7500 values per variable (case 1) and 48600 (case 2), velocity with
two components, 200 snapshots, one thread, median of repeats (``rombench.util.timing``):
- offline POD of all four variables (method of snapshots and thin SVD) against the number
  of modes ([NIROM] Table 3) and of snapshots (Table 4);
- online per time level ([NIROM] Table 2): projection of the initial condition, one
  hypersurface step, the reconstruction of all four fields.
The pipeline times the same calls on the FOM's own snapshots (results/{study}/{scene}/).
"""

from __future__ import annotations

import platform
from pathlib import Path

import numpy as np
import pandas as pd

from rombench import io
from rombench.rom import nirom as nr
from rombench.stages.nirom import VARIABLES, pod_all_variables
from rombench.util.timing import time_call

OUT = Path("results/benchmarks")
SIZES = {"immersed_wall": (7500, (12, 18, 30)), "blasting": (48600, (6, 12, 50))}


def trajectory(n_values: int, n_levels: int, seed: int = 0) -> dict[str, np.ndarray]:
    """Per variable, 60 smooth spatial modes with random-walk amplitudes decaying like
    0.9^j: rank 60 in time, a decaying spectrum."""
    rng = np.random.default_rng(seed)
    x = np.linspace(0.0, 1.0, n_values)
    out = {}
    for v in VARIABLES:
        shapes = np.sin(np.pi * np.arange(1, 61)[:, None] * x + rng.uniform(0, 1, (60, 1)))
        walk = np.cumsum(rng.normal(size=(n_levels, 60)), axis=0) * 0.9 ** np.arange(60)
        field = walk @ shapes
        out[v] = np.repeat(field, 2, axis=1) if v == "velocity" else field
    return out


def main() -> None:
    machine = f"{platform.node()} {platform.processor() or platform.machine()}"
    rows = []

    def add(what, scene, n_values, modes, snapshots, t):
        rows.append(
            {
                "benchmark": what,
                "scene": scene,
                "values_per_variable": n_values,
                "modes": modes,
                "snapshots": snapshots,
                "cpu_s": t.cpu_s,
                "wall_s": t.wall_s,
                "threads": t.threads,
                "repeats": t.repeats,
                "machine": machine,
            }
        )
        print(rows[-1])

    for scene, (n_values, mode_list) in SIZES.items():
        traj = trajectory(n_values, 201)

        for method in ("snapshots", "svd"):
            for m in mode_list:
                _, t = time_call(pod_all_variables, traj, method, m, 200, repeats=3, threads=1)
                add(f"pod_{method}_vs_modes", scene, n_values, m, 200, t)
            for k in (50, 100, 200):
                _, t = time_call(pod_all_variables, traj, method, 12, k, repeats=3, threads=1)
                add(f"pod_{method}_vs_snapshots", scene, n_values, 12, k, t)
        for m in mode_list:
            # the ridge only keeps the kernel of these smooth synthetic states solvable; a
            # time level costs the same with or without it
            model = nr.fit_nirom(
                traj,
                "nomean",
                m,
                {"rule": "mean_distance", "factor": 0.1},
                "std",
                ridge=1e-3,
                pod_method="snapshots",
                range_tol=None,
            )
            initial = {v: traj[v][0] for v in VARIABLES}
            x0 = model.project(initial)
            for what, fn, arg in (
                ("online_projection", model.project, initial),
                ("online_interpolation", model.interpolate_step, x0),
                ("online_reconstruction", model.reconstruct, x0),
            ):
                _, t = time_call(fn, arg, repeats=21, threads=1)
                add(what, scene, n_values, m, 201, t)
    io.atomic_write_text(OUT / "nirom.csv", pd.DataFrame(rows).to_csv(index=False))


if __name__ == "__main__":
    main()
