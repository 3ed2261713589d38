"""Pipeline stages of the fluid-solid scenes ([NIROM]): FOM runs to snapshots, figures.

Snapshot layout (docs/design.md): fields on the fluid grid's cell centres (row-major, ``x``
fastest), ``velocity`` node-major ``(u0, v0, u1, v1, ...)``; ``/time``; the solid's
exploded node positions and broken joints per snapshot under ``/extra``.
"""

from __future__ import annotations

import copy
import logging
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from rombench import io
from rombench.config import config_hash
from rombench.errors import ConfigError

if TYPE_CHECKING:  # the FOM modules load when a run is made: the workflow imports this file
    from rombench.fom.coupling import fluid_solid as fs

log = logging.getLogger(__name__)

UNITS_NONDIMENSIONAL = {
    "time": "1",
    "velocity": "1",
    "pressure": "1",
    "density": "1",
    "solid_fraction": "1",
    "length": "1",
}


#: Keys of a fluid scene's config that no FOM run depends on.
NOT_FOM_KEYS = (
    "methods",
    "figure_times",
    "figure_run",
    "training_runs",
    "test_runs",
    "nirom",
    "family",
    "prediction",
)

UNITS_SI = {
    "time": "s",
    "velocity": "m/s",
    "pressure": "Pa",
    "density": "kg/m^3",
    "solid_fraction": "1",
    "length": "m",
    "explosive_pressure": "MPa",
}


def fluid_fom_config(scene_cfg: dict) -> dict:
    """The part of a fluid scene's config that the FOM depends on (what its hash covers)."""
    return {k: v for k, v in scene_cfg.items() if k not in NOT_FOM_KEYS}


def blasting_run_config(scene_cfg: dict, run: str) -> dict:
    """The FOM config of one blasting run: ``runs`` narrowed to it, so that adding or
    changing another run does not rerun this one."""
    if run not in scene_cfg["runs"]:
        raise ConfigError(f"blasting: unknown run {run!r}; runs are {sorted(scene_cfg['runs'])}")
    return {**fluid_fom_config(scene_cfg), "runs": {run: scene_cfg["runs"][run]}}


def snapshot_fields(result: fs.FluidSolidResult) -> tuple[dict, dict]:
    """``/fields`` and their component counts from a coupled run."""
    n = result.times.size
    W = result.W
    velocity = np.stack([W[:, 1], W[:, 2]], axis=-1).reshape(n, -1)  # node-major (u, v)
    fields = {
        "velocity": velocity,
        "pressure": W[:, 3].reshape(n, -1),
        "density": W[:, 0].reshape(n, -1),
        "solid_fraction": result.solid_fraction.reshape(n, -1),
    }
    return fields, {"velocity": 2, "pressure": 1, "density": 1, "solid_fraction": 1}


def _write_run(
    out: str | Path,
    problem: fs.FluidSolidProblem,
    result: fs.FluidSolidResult,
    param: float,
    param_name: str,
    scene: str,
    config: dict,
    units: dict,
) -> Path:
    """One coupled run's snapshots: gas fields on the cell centres, solid state in /extra."""
    fields, components = snapshot_fields(result)
    X, Y = problem.grid.centres()
    points = np.stack([X.ravel(), Y.ravel()], axis=1)
    n = result.times.size
    return io.write_snapshots(
        out,
        io.Snapshots(
            fields=fields,
            components=components,
            params=np.full((n, 1), param),
            param_names=[param_name],
            run=np.zeros(n, int),
            mesh_points=points,
            mesh_cells=np.arange(points.shape[0])[:, None],
            cell_type="vertex",
            scene=scene,
            config=config,
            units=units,
            time=result.times,
            extra={
                "solid_x": result.solid_x.reshape(n, -1),
                "solid_triangles": problem.solid.triangles,
                "joints_broken": result.broken.astype(np.int64),
                "step_dt": np.asarray(result.step_log.dt),
                "step_fallback": np.asarray(result.step_log.fallback),
                "solid_substeps": np.array([result.solid_substeps]),
                "cpu_s": np.array([result.cpu_s]),
                "wall_s": np.array([result.wall_s]),
                "grid_shape": np.array([problem.grid.ny, problem.grid.nx]),
                **{f"budget_{key}": values for key, values in result.budget.items()},
            },
        ),
    )


def fom_immersed_wall_run(scene_cfg: dict, out: str | Path) -> Path:
    """Run [NIROM] case 1 and write its snapshots."""
    from rombench.fom.coupling import fluid_solid as fs
    from rombench.fom.scenes import immersed_wall as iw

    problem = iw.build_from_config(scene_cfg)
    return _write_run(
        out,
        problem,
        fs.simulate(problem),
        scene_cfg["initial"]["high"]["pressure"],
        "high_pressure",
        "immersed_wall",
        fluid_fom_config(scene_cfg),
        UNITS_NONDIMENSIONAL,
    )


def fom_blasting_run(
    scene_cfg: dict, run: str, out: str | Path, checkpoint_every_s: float = 600.0
) -> Path:
    """Run one explosive pressure of [NIROM] case 2 and write its snapshots.

    The run saves its state to ``<out>.ckpt`` every ``checkpoint_every_s`` of wall time
    and a rerun (after a kill, a cluster's time limit) continues from there; the file
    goes once the snapshots are written."""
    from rombench.fom.coupling import fluid_solid as fs
    from rombench.fom.scenes import blasting as bl

    config = blasting_run_config(scene_cfg, run)
    checkpoint = fs.Checkpoint(Path(f"{out}.ckpt"), fs.checkpoint_key(config), checkpoint_every_s)
    problem = bl.build_from_config(scene_cfg, run)
    written = _write_run(
        out,
        problem,
        fs.simulate(problem, checkpoint),
        scene_cfg["runs"][run],
        "explosive_pressure",
        "blasting",
        config,
        UNITS_SI,
    )
    checkpoint.remove()
    return written


#: Per-run records of /extra that the gather stacks (one entry per run).
_PER_RUN = ("solid_substeps", "cpu_s", "wall_s")


def run_names(scene_cfg: dict) -> list[str]:
    """The blasting runs in the order of their ``/run`` numbers: sorted by name."""
    return sorted(scene_cfg["runs"])


def gather_runs(
    scene: str, config: dict, run_files: dict[str, str | Path], run_configs: dict, out: str | Path
) -> Path:
    """Runs of one scene in one snapshots.h5 (stored with ``config``, its hash): ``/run``
    numbers them in sorted name order, ``/params`` holds each run's parameter. Each run
    file must come from its config in ``run_configs`` (its stored hash)."""
    names = sorted(run_configs)
    if sorted(run_files) != names:
        raise ConfigError(f"{scene} gather: run files for {sorted(run_files)}, config has {names}")
    parts = [
        io.read_snapshots(run_files[r], expect_config_hash=config_hash(run_configs[r]))
        for r in names
    ]
    first = parts[0]
    for r, p in zip(names, parts):
        if not np.array_equal(p.mesh_points, first.mesh_points):
            raise io.SnapshotError(f"{run_files[r]}: grid differs from {run_files[names[0]]}")
    cat = lambda key: np.concatenate([p.extra[key] for p in parts])
    extra = {
        "solid_x": cat("solid_x"),
        "joints_broken": cat("joints_broken"),
        "solid_triangles": first.extra["solid_triangles"],
        "grid_shape": first.extra["grid_shape"],
        "step_dt": cat("step_dt"),
        "step_fallback": cat("step_fallback"),
        "step_run": np.concatenate(
            [np.full(p.extra["step_dt"].size, i) for i, p in enumerate(parts)]
        ),
    }
    extra.update({key: cat(key) for key in _PER_RUN})
    extra.update({key: cat(key) for key in first.extra if key.startswith("budget_")})
    return io.write_snapshots(
        out,
        io.Snapshots(
            fields={k: np.concatenate([p.fields[k] for p in parts]) for k in first.fields},
            components=first.components,
            params=np.concatenate([p.params for p in parts]),
            param_names=first.param_names,
            run=np.concatenate([np.full(p.n_snapshots, i) for i, p in enumerate(parts)]),
            mesh_points=first.mesh_points,
            mesh_cells=first.mesh_cells,
            cell_type=first.cell_type,
            scene=scene,
            config=config,
            units=first.units,
            time=np.concatenate([p.time for p in parts]),
            extra=extra,
        ),
    )


def gather_blasting(scene_cfg: dict, run_files: dict[str, str | Path], out: str | Path) -> Path:
    """All blasting runs in one snapshots.h5, ``/params`` their explosive pressure (MPa)."""
    configs = {r: blasting_run_config(scene_cfg, r) for r in run_names(scene_cfg)}
    return gather_runs("blasting", fluid_fom_config(scene_cfg), run_files, configs, out)


# ------------------------------------------------------ the parametric immersed_wall family


def family_names(scene_cfg: dict) -> list[str]:
    """The immersed_wall family's runs in the order of their ``/run`` numbers (by name)."""
    return sorted(scene_cfg.get("family") or {})


def family_run_config(scene_cfg: dict, run: str) -> dict:
    """The FOM config of one run of the immersed_wall family: the scene's, with the left
    state's pressure ``initial.high.pressure`` set to the run's value (issue 18)."""
    family = scene_cfg.get("family") or {}
    if run not in family:
        raise ConfigError(f"immersed_wall.family: no run {run!r}; runs are {sorted(family)}")
    cfg = copy.deepcopy(fluid_fom_config(scene_cfg))
    cfg["initial"]["high"]["pressure"] = float(family[run])
    return cfg


def family_config(scene_cfg: dict) -> dict:
    """What the gathered family file depends on: the scene's FOM config and the family."""
    return {**fluid_fom_config(scene_cfg), "family": dict(scene_cfg["family"])}


def fom_immersed_wall_family_run(scene_cfg: dict, run: str, out: str | Path) -> Path:
    """One run of the immersed_wall family (a [NIROM] case-1 run at its own left pressure)."""
    return fom_immersed_wall_run(family_run_config(scene_cfg, run), out)


def gather_immersed_wall_family(
    scene_cfg: dict, run_files: dict[str, str | Path], out: str | Path
) -> Path:
    """The family's runs in one snapshots.h5, ``/params`` their left pressure."""
    names = family_names(scene_cfg)
    if len(names) < 2:
        raise ConfigError(
            f"immersed_wall.family: at least 2 runs are needed for a family, got {names}"
        )
    configs = {r: family_run_config(scene_cfg, r) for r in names}
    return gather_runs("immersed_wall", family_config(scene_cfg), run_files, configs, out)


def read_fluid_snapshots(path: str | Path, scene_cfg: dict) -> io.Snapshots:
    return io.read_snapshots(path, expect_config_hash=config_hash(fluid_fom_config(scene_cfg)))


# ------------------------------------------- the prediction study's runs (issue 18)


def scene_runs(scene: str, scene_cfg: dict) -> list[str]:
    """The runs the prediction splits, in the order of the snapshot file's ``/run``."""
    if scene == "immersed_wall":
        return family_names(scene_cfg)
    if scene == "blasting":
        return run_names(scene_cfg)
    raise ConfigError(f"prediction: no runs for scene {scene!r} (immersed_wall, blasting)")


def snapshot_config(scene: str, scene_cfg: dict) -> dict:
    """The config whose hash the prediction's snapshot file carries."""
    return family_config(scene_cfg) if scene == "immersed_wall" else fluid_fom_config(scene_cfg)


def nirom_cases(scene_cfg: dict) -> dict[str, dict]:
    """The [NIROM] cases that train on runs of their own and predict another (case 2c): the
    folds of the prediction split ``nirom_case``; none is an error naming the key."""
    cases = {
        k: c
        for k, c in scene_cfg["nirom"]["cases"].items()
        if c.get("train") and c.get("predict") not in (None, *c["train"])
    }
    if not cases:
        raise ConfigError(
            "prediction.splits: nirom_case needs a nirom.cases entry whose train runs do not "
            "include its predict run (as blasting's 2c); this scene has none"
        )
    return cases


def fold_counts(scene: str, scene_cfg: dict) -> dict[str, int]:
    """Folds per split, from the config alone (the workflow's job list)."""
    c = scene_cfg["prediction"]
    n = {
        "leave_one_run_out": lambda: len(scene_runs(scene, scene_cfg)),
        "time_extrapolation": lambda: len(c["time_runs"]),
        "nirom_case": lambda: len(nirom_cases(scene_cfg)),
    }
    return {s: n[s]() for s in c["splits"]}
