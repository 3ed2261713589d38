"""The spring_chain FOM stage (the toy scene, docs/extending.md): its snapshots.h5."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from rombench import io
from rombench.fom.scenes import spring_chain as sc
from rombench.util.timing import Stopwatch


def snapshots_stage(cfg: dict, out: str | Path) -> Path:
    """Every load of every parameter set into one snapshots.h5 (run = parameter set), with
    the CPU time of each set's solves (``extra/fom_cpu_s_per_run``, as torn_spheroid's)."""
    U, params, run, cpu_s = [], [], [], []
    loads = np.asarray(cfg["loads"], dtype=float)
    for r, name in enumerate(cfg["parameter_sets"]):
        with Stopwatch(threads=1) as sw:
            problem = sc.build_from_config(cfg, name)
            U.append(sc.solve(problem, loads))
        cpu_s.append(sw.cpu_s)
        ab = np.asarray(cfg["parameter_sets"][name], dtype=float)
        params.append(np.column_stack([np.tile(ab, (loads.size, 1)), loads]))
        run.append(np.full(loads.size, r))
    return io.write_snapshots(
        out,
        io.Snapshots(
            fields={"displacement": np.concatenate(U)},
            components={"displacement": 1},
            params=np.concatenate(params),
            param_names=sc.PARAM_NAMES,
            run=np.concatenate(run),
            mesh_points=problem.mesh.points,
            mesh_cells=problem.mesh.cells,
            cell_type=problem.mesh.cell_type,
            scene="spring_chain",
            config=sc.fom_config(cfg),
            units={"displacement": "m", "load": "N"},
            extra={"fom_cpu_s_per_run": np.asarray(cpu_s)},
        ),
    )
