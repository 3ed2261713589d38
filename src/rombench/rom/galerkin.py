"""Nonlinear POD-Galerkin: the projection of the FOM's equilibrium onto a POD basis.

[GROM] Remark 2.1's predictive alternative to the linearized G-ROM (eq. 8). With a basis
``Psi`` (n_free, l) of the free dofs and the Dirichlet part ``u_D`` (zero here), the
reduced equilibrium at load ``p`` is

    r(q; p) = Psi^T R(u_D + Psi q; p) = 0,     R = f_int(u) - f_ext(u; p),

(internal forces minus the follower pressure and end-cap loads on torn_spheroid), solved
by Newton with the reduced tangent

    k(q; p) = dr/dq = Psi^T K(u) Psi,           K = dR/du (with the load stiffness).

:class:`ReducedSystem` is a :class:`rombench.fom.solid.newton.NonlinearSystem` in ``q``,
so the FOM's own load continuation, line search and bisection
(``rombench.fom.solid.newton.solve_load_path``, called by ``rombench.stages.galerkin``)
solve it, warm-started from the previous pressure; convergence is
``||r|| <= rtol ||f_ext,free||`` (the FOM's reference norm). Without hyper-reduction every
evaluation assembles the full ``R`` and ``K``, so the online cost still scales with the
mesh.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp


@dataclass
class ReducedSystem:
    """``r(q) = Psi^T R(u(q))`` and ``k(q) = Psi^T K(u(q)) Psi`` (module docstring);
    ``full`` has ``free``, ``n_dofs`` and ``residual_and_tangent(u, load) -> (R_free,
    K_free, ||f_ext,free||)``, as the FOM's NonlinearSystem."""

    full: object
    basis: np.ndarray  # (n_free, l), orthonormal columns

    def __post_init__(self) -> None:
        if self.basis.ndim != 2 or self.basis.shape[0] != self.full.free.size:
            raise ValueError(
                f"basis of shape {self.basis.shape}: needs one row per free dof "
                f"({self.full.free.size})"
            )
        if not np.all(np.isfinite(self.basis)):
            raise ValueError("basis contains NaN or inf")
        self.free = np.arange(self.basis.shape[1])

    def displacement(self, q: np.ndarray) -> np.ndarray:
        """``u = u_D + Psi q`` on all dofs (``u_D = 0``)."""
        u = np.zeros(self.full.n_dofs)
        u[self.full.free] = self.basis @ q
        return u

    def residual_and_tangent(self, q: np.ndarray, load: float):
        R, K, ref = self.full.residual_and_tangent(self.displacement(q), load)
        KPsi = K @ self.basis
        return self.basis.T @ R, sp.csr_matrix(self.basis.T @ KPsi), ref


@dataclass
class LoadPath:
    """The ROM's solution along a load path: one entry per load reached."""

    loads: np.ndarray
    displacement: np.ndarray  # (n_reached, n_dofs)
    coefficients: np.ndarray  # (n_reached, l)
    iterations: np.ndarray  # Newton iterations per load (all sub-increments)
    residual: np.ndarray  # final relative reduced residual per load
    status: str  # "converged" or "failed"
    message: str = ""
