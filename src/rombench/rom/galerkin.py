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


def check_basis(full, basis: np.ndarray) -> None:
    """A basis of one row per free dof of ``full``, finite; else ValueError naming it."""
    if basis.ndim != 2 or basis.shape[0] != full.free.size:
        raise ValueError(
            f"basis of shape {basis.shape}: needs one row per free dof ({full.free.size})"
        )
    if not np.all(np.isfinite(basis)):
        raise ValueError("basis contains NaN or inf")


@dataclass
class ReducedSystem:
    """``r(q) = Psi^T R(u(q))`` and ``k(q) = Psi^T K(u(q)) Psi`` (module docstring);
    ``full`` has ``free``, ``n_dofs`` and ``residual_and_tangent(u, load) -> (R_free,
    K_free, ||f_ext,free||)``, as the FOM's NonlinearSystem."""

    full: object
    basis: np.ndarray  # (n_free, l), orthonormal columns

    def __post_init__(self) -> None:
        check_basis(self.full, self.basis)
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
class HyperReducedSystem:
    """The reduced system with ECSW (rombench.rom.ecsw): residual and tangent summed over
    the sampled cells (weights ``cell_weights``) and pressure faces (``face_weights``)
    only,

        r~(q) = sum_e xi_e Psi_e^T f_e(u) - sum_f eta_f Psi_f^T f_p,f(u) - p Psi^T f_dead,
        k~(q) = sum_e xi_e Psi_e^T K_e(u) Psi_e - sum_f eta_f Psi_f^T K_p,f(u) Psi_f,

    with ``u = Psi q`` evaluated at the sampled elements' dofs only, ``Psi_e`` the basis
    rows of element ``e``'s dofs (zero at fixed dofs), and the dead load (the end cap,
    linear in ``p``) projected once. ``full`` gives ``free``, ``n_dofs``, ``cell_dofs``,
    ``face_dofs``, ``dead_load_per_kpa`` and ``element_parts(u, load, cells, faces) ->
    (f_e, K_e, f_p, K_p)``. Unit weights on every element give ``Psi^T R`` and
    ``Psi^T K Psi`` (tested). The convergence reference is ``||Psi^T f_ext||`` of the same
    sample."""

    full: object
    basis: np.ndarray  # (n_free, l)
    cells: np.ndarray  # sampled cells
    cell_weights: np.ndarray
    faces: np.ndarray  # sampled pressure faces
    face_weights: np.ndarray

    def __post_init__(self) -> None:
        check_basis(self.full, self.basis)
        for name, sample, w in (
            ("cell_weights", self.cells, self.cell_weights),
            ("face_weights", self.faces, self.face_weights),
        ):
            if w.shape != sample.shape or np.any(w < 0):
                raise ValueError(f"{name}: one non-negative weight per sampled element")
        full = np.zeros((self.full.n_dofs, self.basis.shape[1]))
        full[self.full.free] = self.basis
        self.free = np.arange(self.basis.shape[1])
        self._cell_basis = full[self.full.cell_dofs[self.cells]]  # (n_c, n_edof, l)
        self._face_basis = full[self.full.face_dofs[self.faces]]
        self._dofs = np.unique(
            np.concatenate(
                [self.full.cell_dofs[self.cells].ravel(), self.full.face_dofs[self.faces].ravel()]
            )
        )
        self._basis_at_dofs = full[self._dofs]
        self._dead = full.T @ self.full.dead_load_per_kpa

    def residual_and_tangent(self, q: np.ndarray, load: float):
        u = np.zeros(self.full.n_dofs)
        u[self._dofs] = self._basis_at_dofs @ q
        fe, Ke, fp, Kp = self.full.element_parts(u, load, self.cells, self.faces)
        Pc, Pf = self._cell_basis, self._face_basis
        r_int = np.einsum("eal,ea,e->l", Pc, fe, self.cell_weights)
        r_ext = np.einsum("fal,fa,f->l", Pf, fp, self.face_weights) + load * self._dead
        k = np.einsum("eal,eab,ebm,e->lm", Pc, Ke, Pc, self.cell_weights, optimize=True)
        k -= np.einsum("fal,fab,fbm,f->lm", Pf, Kp, Pf, self.face_weights, optimize=True)
        return r_int - r_ext, sp.csr_matrix(k), float(np.linalg.norm(r_ext))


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
