"""The torn_spheroid FOM stages ([GROM] sec. 2.1): one parameter set's load path, the
runs gathered into snapshots.h5, and one mesh of the convergence study (Fig. 2).

Each stage reads only earlier stages' files, checks what it writes is finite (``io``
refuses NaN) and writes atomically.
"""

from __future__ import annotations

import logging
from pathlib import Path

import numpy as np

from rombench import io
from rombench.config import config_hash
from rombench.errors import ConfigError
from rombench.fom.scenes import torn_spheroid as ts
from rombench.util.timing import Stopwatch

log = logging.getLogger(__name__)

SCENE = "torn_spheroid"


def _flat_histories(records) -> tuple[np.ndarray, np.ndarray]:
    values = [np.asarray(r.residuals, dtype=float) for r in records]
    offsets = np.concatenate([[0], np.cumsum([v.size for v in values])])
    return np.concatenate(values), offsets


def fom_torn_spheroid_run(scene_cfg: dict, parameter_set: str, out: str | Path) -> Path:
    """Solve one parameter set over the load path; write displacements and Newton history."""
    with Stopwatch(threads=1) as build:
        problem = ts.build_from_config(scene_cfg, parameter_set)
    problem.compile_kernels()  # numba's compilation (or cache load) is not the FOM's cost
    with Stopwatch(threads=1) as sw:
        result = ts.solve(problem, scene_cfg["pressures_kpa"], ts.newton_from_config(scene_cfg))
    cpu_s, wall_s = build.cpu_s + sw.cpu_s, build.wall_s + sw.wall_s
    hist, offsets = _flat_histories(result.records)
    reactions = np.array(
        [
            _reaction_resultant(problem, u, p)
            for u, p in zip(result.displacement, result.pressures_kpa)
        ]
    )
    log.info(
        "%s: %d levels, %d Newton iterations, %.1f s CPU",
        parameter_set,
        len(result.records),
        sum(r.iterations for r in result.records),
        cpu_s,
    )
    return io.write_arrays_h5(
        out,
        {
            "displacement": result.displacement,
            "pressures_kpa": result.pressures_kpa,
            "beta_deg": np.asarray(scene_cfg["parameter_sets"][parameter_set], dtype=float),
            "newton/iterations": np.array([r.iterations for r in result.records]),
            "newton/substeps": np.array([r.substeps for r in result.records]),
            "newton/failed_attempts": np.array([r.failed_attempts for r in result.records]),
            "newton/residuals": hist,
            "newton/offsets": offsets,
            "reaction_resultant": reactions,
            "cpu_s": np.array(cpu_s),
            "wall_s": np.array(wall_s),
        },
        {
            "parameter_set": parameter_set,
            "config_hash": config_hash(ts.fom_config(scene_cfg)),
            "threads": 1,
        },
    )


def _reaction_resultant(problem: ts.TornSpheroid, u: np.ndarray, p: float) -> np.ndarray:
    """Sum of the support reactions (N) per direction: R = f_int - f_ext on fixed dofs."""
    f_int, f_ext = problem.forces(u, p)
    r = np.zeros(problem.n_dofs)
    r[problem.fixed] = (f_int - f_ext)[problem.fixed]
    return r.reshape(-1, 3).sum(axis=0)


def fom_torn_spheroid_gather(
    scene_cfg: dict, run_files: dict[str, str | Path], out: str | Path
) -> Path:
    """Gather the per-parameter-set runs into ``snapshots.h5`` (docs/design.md schema)."""
    names = list(scene_cfg["parameter_sets"])
    if sorted(run_files) != sorted(names):
        raise ConfigError(f"gather: runs {sorted(run_files)} do not match parameter sets {names}")
    expected_hash = config_hash(ts.fom_config(scene_cfg))
    disp, params, run, extra = [], [], [], {k: [] for k in ("iterations", "substeps", "cpu_s")}
    hists, offsets = [], [0]
    for k, name in enumerate(names):
        arrays, attrs = io.read_arrays_h5(run_files[name])
        if attrs.get("config_hash") != expected_hash:
            raise io.SnapshotError(
                f"{run_files[name]}: written for another config (config_hash differs); rerun it"
            )
        p = arrays["pressures_kpa"]
        disp.append(arrays["displacement"])
        params.append(np.column_stack([np.tile(arrays["beta_deg"], (p.size, 1)), p]))
        run.append(np.full(p.size, k))
        extra["iterations"].append(arrays["newton/iterations"])
        extra["substeps"].append(arrays["newton/substeps"])
        extra["cpu_s"].append(np.atleast_1d(arrays["cpu_s"]))
        hists.append(arrays["newton/residuals"])
        offsets.extend(offsets[-1] + arrays["newton/offsets"][1:])
    mesh_problem = ts.build_from_config(scene_cfg, names[0])
    mesh = mesh_problem.mesh
    return io.write_snapshots(
        out,
        io.Snapshots(
            fields={"displacement": np.concatenate(disp)},
            components={"displacement": 3},
            params=np.concatenate(params),
            param_names=ts.PARAM_NAMES,
            run=np.concatenate(run),
            mesh_points=mesh.points,
            mesh_cells=mesh.cells,
            cell_type=mesh.cell_type,
            scene=SCENE,
            config=ts.fom_config(scene_cfg),
            units={"displacement": "mm", "pressure_kpa": "kPa", "beta": "deg", "length": "mm"},
            extra={
                "newton_iterations": np.concatenate(extra["iterations"]),
                "newton_substeps": np.concatenate(extra["substeps"]),
                "newton_residuals": np.concatenate(hists),
                "newton_offsets": np.asarray(offsets),
                "fom_cpu_s_per_run": np.concatenate(extra["cpu_s"]),
                "region": mesh.region,
                "free_dofs": mesh_problem.free,
            },
        ),
    )


def _path_to(pressures: list[float], target: float) -> list[float]:
    below = [p for p in pressures if p < target]
    return below + [target]


def mesh_convergence_run(scene_cfg: dict, h: float, out: str | Path) -> Path:
    """One mesh of [GROM] Fig. 2: mesh energy 1/2 u^T K u at the target pressure."""
    mc = scene_cfg["mesh_convergence"]
    with Stopwatch(threads=1) as sw:
        problem = ts.build_from_config(scene_cfg, mc["parameter_set"], h=h)
        path = _path_to(scene_cfg["pressures_kpa"], mc["pressure_kpa"])
        result = ts.solve(problem, path, ts.newton_from_config(scene_cfg))
    u = result.displacement[-1]
    energy = ts.mesh_energy(problem, u, result.tangents[-1])
    return io.write_arrays_h5(
        out,
        {
            "energy": np.array(energy),
            "h_mm": np.array(h),
            "n_cells": np.array(problem.mesh.cells.shape[0]),
            "n_nodes": np.array(problem.mesh.points.shape[0]),
            "n_dofs": np.array(problem.n_dofs),
            "n_free_dofs": np.array(problem.free.size),
            "newton_iterations": np.array(sum(r.iterations for r in result.records)),
            "max_displacement_mm": np.array(np.abs(u.reshape(-1, 3)).max()),
            "cpu_s": np.array(sw.cpu_s),
        },
        {"config_hash": config_hash(ts.mesh_convergence_config(scene_cfg))},
    )
