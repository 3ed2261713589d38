"""A linear spring chain: the closed-form toy scene (README "How to add a scene").

``n`` springs in series along x, node 0 held, a force ``P`` (the load) at the last node.
Spring ``j`` (nodes ``j-1``, ``j``) has stiffness ``k_j = k0 (1 + a s_j + b s_j^2)`` at its
midpoint ``s_j = (j - 1/2) / n``, with ``(a, b)`` a parameter set. Equilibrium
``K u = f`` has the closed form ``u_i = P sum_{j <= i} 1 / k_j`` (the springs carry the same
force ``P``), which the tests check the assembled solve against.

The module is the interface a static scene gives the [GROM] stages
(:data:`rombench.fom.STATIC_SCENES`): ``fom_config``, ``build_from_config`` and a
problem with ``free`` and ``tangent_and_load``; :func:`snapshots_stage` writes its
snapshots.h5 in the DESIGN.md schema.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from rombench import io
from rombench.timing import Stopwatch

FOM_KEYS = ("n_springs", "stiffness", "parameter_sets", "loads")
PARAM_NAMES = ["a", "b", "load"]


@dataclass(frozen=True)
class ChainMesh:
    points: np.ndarray  # (n + 1, 2) node positions on [0, 1] x {0}
    cells: np.ndarray  # (n, 2) springs
    cell_type: str = "line"


@dataclass
class SpringChain:
    mesh: ChainMesh
    stiffness: np.ndarray  # (n,) k_j
    free: np.ndarray  # dofs 1..n (node 0 is held)

    @property
    def n_dofs(self) -> int:
        return self.mesh.points.shape[0]

    def stiffness_matrix(self) -> sp.csr_matrix:
        """Assembled ``K`` (all dofs): spring ``j`` adds ``k_j [[1, -1], [-1, 1]]``."""
        i, j = self.mesh.cells.T
        k = self.stiffness
        rows = np.concatenate([i, j, i, j])
        cols = np.concatenate([i, j, j, i])
        return sp.csr_matrix((np.concatenate([k, k, -k, -k]), (rows, cols)),
                             shape=(self.n_dofs, self.n_dofs))

    def tangent_and_load(self, u: np.ndarray, load: float):
        """``K`` and ``f`` on the free dofs (linear: the tangent is ``K`` at every ``u``)."""
        f = np.zeros(self.n_dofs)
        f[-1] = load
        K = self.stiffness_matrix()[self.free][:, self.free]
        return K.tocsr(), f[self.free]


def fom_config(cfg: dict) -> dict:
    return {k: cfg[k] for k in FOM_KEYS}


def build_from_config(cfg: dict, parameter_set: str, mesh: ChainMesh | None = None) -> SpringChain:
    n = int(cfg["n_springs"])
    if n < 1 or cfg["stiffness"] <= 0:
        raise ValueError(f"spring_chain: n_springs {n} and stiffness {cfg['stiffness']} must be > 0")
    a, b = (float(v) for v in cfg["parameter_sets"][parameter_set])
    s = (np.arange(1, n + 1) - 0.5) / n
    k = cfg["stiffness"] * (1 + a * s + b * s**2)
    if np.any(k <= 0):
        raise ValueError(f"spring_chain: parameter set {parameter_set!r} gives a spring "
                         f"stiffness <= 0 ({k.min():g})")
    if mesh is None:
        x = np.linspace(0.0, 1.0, n + 1)
        mesh = ChainMesh(np.column_stack([x, np.zeros_like(x)]),
                         np.column_stack([np.arange(n), np.arange(1, n + 1)]))
    return SpringChain(mesh, k, np.arange(1, n + 1))


def solve(problem: SpringChain, loads) -> np.ndarray:
    """Displacements (n_loads, n_dofs) from the assembled system."""
    out = np.zeros((len(loads), problem.n_dofs))
    for r, p in enumerate(loads):
        K, f = problem.tangent_and_load(out[r], p)
        out[r, problem.free] = spla.spsolve(K.tocsc(), f)
    return out


def exact(problem: SpringChain, load: float) -> np.ndarray:
    """The closed form ``u_i = P sum_{j <= i} 1 / k_j``."""
    return load * np.r_[0.0, np.cumsum(1.0 / problem.stiffness)]


def snapshots_stage(cfg: dict, out: str | Path) -> Path:
    """Every load of every parameter set into one snapshots.h5 (run = parameter set), with
    the CPU time of each set's solves (``extra/fom_cpu_s_per_run``, as torn_spheroid's)."""
    U, params, run, cpu_s = [], [], [], []
    loads = np.asarray(cfg["loads"], dtype=float)
    for r, name in enumerate(cfg["parameter_sets"]):
        with Stopwatch(threads=1) as sw:
            problem = build_from_config(cfg, name)
            U.append(solve(problem, loads))
        cpu_s.append(sw.cpu_s)
        ab = np.asarray(cfg["parameter_sets"][name], dtype=float)
        params.append(np.column_stack([np.tile(ab, (loads.size, 1)), loads]))
        run.append(np.full(loads.size, r))
    return io.write_snapshots(
        out, fields={"displacement": np.concatenate(U)}, components={"displacement": 1},
        params=np.concatenate(params), param_names=PARAM_NAMES, run=np.concatenate(run),
        mesh_points=problem.mesh.points, mesh_cells=problem.mesh.cells,
        cell_type=problem.mesh.cell_type, scene="spring_chain", config=fom_config(cfg),
        units={"displacement": "m", "load": "N"},
        extra={"fom_cpu_s_per_run": np.asarray(cpu_s)})
