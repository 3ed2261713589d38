"""A linear spring chain: the closed-form toy scene (docs/extending.md).

``n`` springs in series along x, node 0 held, a force ``P`` (the load) at the last node.
Spring ``j`` (nodes ``j-1``, ``j``) has stiffness ``k_j = k0 (1 + a s_j + b s_j^2)`` at its
midpoint ``s_j = (j - 1/2) / n``, with ``(a, b)`` a parameter set. Equilibrium
``K u = f`` has the closed form ``u_i = P sum_{j <= i} 1 / k_j`` (the springs carry the same
force ``P``), which the tests check the assembled solve against.

The module is what a static scene gives the [GROM] stages, the
:class:`rombench.fom.StaticScene` protocol; :func:`rombench.stages.spring_chain.snapshots_stage`
writes its snapshots.h5.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from rombench.errors import ConfigError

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
        return sp.csr_matrix(
            (np.concatenate([k, k, -k, -k]), (rows, cols)), shape=(self.n_dofs, self.n_dofs)
        )

    def residual_and_tangent(self, u: np.ndarray, load: float):
        """``R = K u - f``, ``K`` and ``||f||`` on the free dofs (a NonlinearSystem, so
        the nonlinear POD-Galerkin and the FOM's Newton solve it too)."""
        K, f = self.tangent_and_load(u, load)
        return K @ u[self.free] - f, K, float(np.linalg.norm(f))

    # The element interface of the nonlinear POD-Galerkin ROM and its ECSW
    # (rombench.rom.galerkin): the springs are the cells, there are no load faces and the
    # load is dead, ``f = P e_n``.

    @property
    def cell_dofs(self) -> np.ndarray:
        return self.mesh.cells

    @property
    def face_dofs(self) -> np.ndarray:
        return np.zeros((0, 2), dtype=int)

    @property
    def dead_load_per_unit_load(self) -> np.ndarray:
        f = np.zeros(self.n_dofs)
        f[-1] = 1.0
        return f

    def element_parts(self, u, load, cells=None, faces=None, with_tangent=True):
        """Spring forces ``f_e = k_j (u_a - u_b, u_b - u_a)`` and tangents
        ``K_e = k_j [[1, -1], [-1, 1]]`` of ``cells`` (all springs when None); the load
        faces are none, so their parts are empty. ``R = sum_e f_e - P e_n``."""
        if faces is not None and len(faces):
            raise ValueError("spring_chain has no load faces")
        cells = np.arange(self.stiffness.size) if cells is None else np.asarray(cells)
        k = self.stiffness[cells]
        ua, ub = u[self.mesh.cells[cells]].T
        fe = np.column_stack([k * (ua - ub), k * (ub - ua)])
        Ke = k[:, None, None] * np.array([[1.0, -1.0], [-1.0, 1.0]]) if with_tangent else None
        empty = np.zeros((0, 2))
        return fe, Ke, empty, np.zeros((0, 2, 2)) if with_tangent else None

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
        raise ConfigError(
            f"spring_chain: n_springs {n} and stiffness {cfg['stiffness']} must be > 0"
        )
    a, b = (float(v) for v in cfg["parameter_sets"][parameter_set])
    s = (np.arange(1, n + 1) - 0.5) / n
    k = cfg["stiffness"] * (1 + a * s + b * s**2)
    if np.any(k <= 0):
        raise ConfigError(
            f"spring_chain: parameter set {parameter_set!r} gives a spring "
            f"stiffness <= 0 ({k.min():g})"
        )
    if mesh is None:
        x = np.linspace(0.0, 1.0, n + 1)
        mesh = ChainMesh(
            np.column_stack([x, np.zeros_like(x)]),
            np.column_stack([np.arange(n), np.arange(1, n + 1)]),
        )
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


def view_point(problem: SpringChain) -> np.ndarray:
    """The point a figure of the chain looks at: its middle."""
    return problem.mesh.points.mean(axis=0)
