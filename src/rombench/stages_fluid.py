"""Pipeline stages of the fluid-solid scenes ([NIROM]): FOM runs to snapshots, figures.

Snapshot layout (DESIGN.md): fields on the fluid grid's cell centres (row-major, ``x``
fastest), ``velocity`` node-major ``(u0, v0, u1, v1, ...)``; ``/time``; the solid's
exploded node positions and broken joints per snapshot under ``/extra``.
"""

from __future__ import annotations

import logging
from pathlib import Path

import numpy as np

from rombench import io
from rombench.config import config_hash
from rombench.fom import fluid_solid as fs
from rombench.fom import immersed_wall as iw

log = logging.getLogger(__name__)

UNITS_NONDIMENSIONAL = {"time": "1", "velocity": "1", "pressure": "1", "density": "1",
                        "solid_fraction": "1", "length": "1"}


def fluid_fom_config(scene_cfg: dict) -> dict:
    """The part of a fluid scene's config that the FOM depends on (what its hash covers)."""
    return {k: v for k, v in scene_cfg.items() if k not in ("methods", "figure_times")}


def snapshot_fields(result: fs.FluidSolidResult) -> tuple[dict, dict]:
    """``/fields`` and their component counts from a coupled run."""
    n = result.times.size
    W = result.W
    velocity = np.stack([W[:, 1], W[:, 2]], axis=-1).reshape(n, -1)  # node-major (u, v)
    fields = {"velocity": velocity, "pressure": W[:, 3].reshape(n, -1),
              "density": W[:, 0].reshape(n, -1),
              "solid_fraction": result.solid_fraction.reshape(n, -1)}
    return fields, {"velocity": 2, "pressure": 1, "density": 1, "solid_fraction": 1}


def fom_immersed_wall_run(scene_cfg: dict, out: str | Path) -> Path:
    """Run [NIROM] case 1 and write its snapshots."""
    problem = iw.build_from_config(scene_cfg)
    result = fs.simulate(problem)
    fields, components = snapshot_fields(result)
    X, Y = problem.grid.centres()
    points = np.stack([X.ravel(), Y.ravel()], axis=1)
    n = result.times.size
    high = scene_cfg["initial"]["high"]["pressure"]
    return io.write_snapshots(
        out, fields, components, params=np.full((n, 1), high), param_names=["high_pressure"],
        run=np.zeros(n, int), mesh_points=points, mesh_cells=np.arange(points.shape[0])[:, None],
        cell_type="vertex", scene="immersed_wall", config=fluid_fom_config(scene_cfg),
        units=UNITS_NONDIMENSIONAL, time=result.times,
        extra={"solid_x": result.solid_x.reshape(n, -1),
               "solid_triangles": problem.solid.triangles,
               "joints_broken": result.broken.astype(np.int64),
               "step_dt": np.asarray(result.step_log.dt),
               "step_fallback": np.asarray(result.step_log.fallback),
               "solid_substeps": np.array([result.solid_substeps]),
               "cpu_s": np.array([result.cpu_s]), "wall_s": np.array([result.wall_s]),
               "grid_shape": np.array([problem.grid.ny, problem.grid.nx])})


def read_fluid_snapshots(path: str | Path, scene_cfg: dict) -> io.Snapshots:
    return io.read_snapshots(path, expect_config_hash=config_hash(fluid_fom_config(scene_cfg)))
