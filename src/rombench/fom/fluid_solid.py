"""What the fluid-solid scenes share: config readers, the coupled run and its record.

A scene module (``immersed_wall``, ``blasting``) builds a :class:`FluidSolidProblem` from
its config; :func:`simulate` marches gas and solid together (:mod:`rombench.fom.euler`
with :class:`rombench.fom.immersed.Coupling` as its source) and records every output.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass

import numpy as np

from rombench.fom import euler as eu
from rombench.fom import fdem
from rombench.fom import immersed as im
from rombench.progress import progress
from rombench.timing import Stopwatch

log = logging.getLogger(__name__)


@dataclass
class FluidSolidProblem:
    """Everything a coupled run needs, built from a scene config."""

    gas: eu.Gas
    grid: eu.Grid
    boundaries: dict[str, str]
    scheme: eu.Scheme
    U0: np.ndarray
    solid: fdem.FDEMSolid
    coupling: im.Coupling
    output_times: np.ndarray


def output_times(time_cfg: dict) -> np.ndarray:
    """``0, dt_out, 2 dt_out, ..., t_end`` (t_end rounded to a whole number of intervals)."""
    n = round(time_cfg["t_end"] / time_cfg["output_interval"])
    return time_cfg["output_interval"] * np.arange(n + 1)


def gas_from_config(cfg: dict) -> eu.Gas:
    g = cfg["gas"]
    return eu.Gas(g["gamma"], g["gas_constant"], g["viscosity"], g["prandtl"])


def scheme_from_config(cfg: dict) -> eu.Scheme:
    s = cfg["scheme"]
    return eu.Scheme(s["limiter"], s["rk_order"], s["cfl"], s["backend"])


def joint_law_from_config(j: dict) -> fdem.JointLaw:
    return fdem.JointLaw(j["penalty"], j["tensile_strength"], j["cohesion"],
                         j["friction_angle_deg"], j["fracture_energy"], j["softening"])


def grid_from_config(cfg: dict) -> eu.Grid:
    d, g = cfg["domain"], cfg["grid"]
    return eu.Grid(g["nx"], g["ny"], 0.0, d["width"], 0.0, d["height"])


def solid_from_config(cfg: dict, solid_cfg: dict, mesh: fdem.TriMesh,
                      fixed: np.ndarray | None) -> fdem.FDEMSolid:
    """The FEMDEM solid of ``solid_cfg`` (material, joints, fracture) on ``mesh``."""
    s = solid_cfg
    return fdem.build_solid(
        mesh, fdem.SolidMaterial(s["density"], s["youngs_modulus"], s["poisson_ratio"]),
        joint_law_from_config(s["joints"]), breakable=s["fracture"], fixed=fixed,
        backend=cfg["scheme"]["backend"], contact=s["contact"])


def assemble(cfg: dict, grid: eu.Grid, W0: np.ndarray, solid: fdem.FDEMSolid
             ) -> FluidSolidProblem:
    """The problem of a scene from its grid, initial primitive state and solid."""
    gas = gas_from_config(cfg)
    c = cfg["coupling"]
    return FluidSolidProblem(gas, grid, eu.check_boundaries(cfg["boundaries"]),
                             scheme_from_config(cfg), eu.conservative(W0, gas), solid,
                             im.Coupling(solid, grid, c["relaxation_time"], c["samples"],
                                         c["seal"], c["margin"], c["solid_safety"]),
                             output_times(cfg["time"]))


@dataclass
class FluidSolidResult:
    """Snapshots of a coupled run: gas states, solid fraction and solid nodes per output."""

    times: np.ndarray
    U: np.ndarray  # (n_out, 4, ny, nx) conservative
    W: np.ndarray  # (n_out, 4, ny, nx) primitive (rho, u, v, p)
    solid_fraction: np.ndarray  # (n_out, ny, nx)
    solid_x: np.ndarray  # (n_out, 3 nt, 2) exploded node positions
    broken: np.ndarray  # (n_out, nj) bool
    step_log: eu.StepLog
    solid_substeps: int
    cpu_s: float
    wall_s: float


def simulate(problem: FluidSolidProblem) -> FluidSolidResult:
    """March the coupled problem through its output times, recording every output."""
    n = problem.output_times.size
    fraction = np.empty((n, problem.grid.ny, problem.grid.nx))
    solid_x = np.empty((n, *problem.solid.x.shape))
    broken = np.empty((n, problem.solid.joints.shape[0]), bool)
    bar = progress(total=n, desc="gas + solid", unit="output")

    def record(k: int, t: float, U: np.ndarray) -> None:
        fraction[k] = problem.coupling.fraction
        solid_x[k] = problem.solid.x
        broken[k] = problem.solid.broken
        bar.update(1)

    with Stopwatch(threads=1) as sw:
        U, step_log = eu.run(problem.U0, problem.output_times, problem.gas, problem.grid,
                             problem.boundaries, problem.scheme, source=problem.coupling,
                             on_output=record)
    bar.close()
    W = np.stack([eu.primitive(u, problem.gas) for u in U])
    builds = (f", {problem.solid.contact_builds} contact list builds"
              if problem.solid.contact_list is not None else "")
    log.info("%d gas steps (%d fallbacks), %d solid substeps%s, %.1f s CPU",
             len(step_log.t), int(np.count_nonzero(step_log.fallback)),
             problem.coupling.substeps, builds, sw.cpu_s)
    return FluidSolidResult(problem.output_times, U, W, fraction, solid_x, broken, step_log,
                            problem.coupling.substeps, sw.cpu_s, sw.wall_s)
