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


def check_basis(full, basis: np.ndarray) -> None:
    """A basis of one row per free dof of ``full``, finite; else ValueError naming it."""
    if basis.ndim != 2 or basis.shape[0] != full.free.size:
        raise ValueError(
            f"basis of shape {basis.shape}: needs one row per free dof ({full.free.size})"
        )
    if not np.all(np.isfinite(basis)):
        raise ValueError("basis contains NaN or inf")


#: What a scene's problem gives for ECSW (:class:`HyperReducedSystem`): the dofs of each
#: cell and load face, the dead part of the load per unit load and the element pieces of
#: the residual and tangent.
ELEMENT_INTERFACE = ("cell_dofs", "face_dofs", "dead_load_per_unit_load", "element_parts")


def _check_interface(full, attributes, what: str, where: str) -> None:
    missing = [a for a in attributes if not hasattr(full, a)]
    if missing:
        raise ValueError(
            f"{where}{type(full).__name__} cannot give {what} residuals for ECSW "
            f"(no {', '.join(missing)})"
        )


def check_element_interface(full, where: str = "") -> None:
    """ValueError naming what ``full`` lacks of :data:`ELEMENT_INTERFACE`."""
    _check_interface(full, ELEMENT_INTERFACE, "element", where)


def on_all_dofs(full, basis: np.ndarray) -> np.ndarray:
    """The basis (n_free, l) on all dofs, zero rows at the fixed ones."""
    out = np.zeros((full.n_dofs, basis.shape[1]))
    out[full.free] = basis
    return out


def element_contributions(full, basis: np.ndarray, u: np.ndarray, load: float):
    """ECSW's training columns at one state (rombench.rom.ecsw): ``Psi_e^T f_e(u)`` per
    cell and ``Psi_f^T f_p,f(u)`` per load face, (n_cells, l) and (n_faces, l). The
    dead load is not an element sum; it is projected whole (:class:`HyperReducedSystem`)."""
    check_element_interface(full)
    fe, _, fp, _ = full.element_parts(u, load, with_tangent=False)
    on_all = on_all_dofs(full, basis)
    return (
        np.einsum("eal,ea->el", on_all[full.cell_dofs], fe),
        np.einsum("fal,fa->fl", on_all[full.face_dofs], fp),
    )


def _check_weights(**samples) -> None:
    """One non-negative weight per sampled element: ValueError naming the weights."""
    for name, (sample, w) in samples.items():
        if w.shape != sample.shape or np.any(w < 0):
            raise ValueError(f"{name}: one non-negative weight per sampled element")


def _weighted_projection(P, f, K, weights):
    """``sum_e w_e P_e^T f_e`` and ``sum_e w_e P_e^T K_e P_e`` over sampled elements
    (``P`` (n, n_edof, l) the basis rows of their dofs)."""
    r = np.einsum("eal,ea,e->l", P, f, weights)
    return r, np.einsum("eal,eab,ebm,e->lm", P, K, P, weights, optimize=True)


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
        return self.basis.T @ R, self.basis.T @ KPsi, ref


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
    ``face_dofs``, ``dead_load_per_unit_load`` and ``element_parts(u, load, cells, faces) ->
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
        check_element_interface(self.full)
        _check_weights(cell_weights=(self.cells, self.cell_weights))
        _check_weights(face_weights=(self.faces, self.face_weights))
        full = on_all_dofs(self.full, self.basis)
        self.free = np.arange(self.basis.shape[1])
        self._cell_basis = full[self.full.cell_dofs[self.cells]]  # (n_c, n_edof, l)
        self._face_basis = full[self.full.face_dofs[self.faces]]
        self._dofs = np.unique(
            np.concatenate(
                [self.full.cell_dofs[self.cells].ravel(), self.full.face_dofs[self.faces].ravel()]
            )
        )
        self._basis_at_dofs = full[self._dofs]
        self._dead = full.T @ self.full.dead_load_per_unit_load

    def residual_and_tangent(self, q: np.ndarray, load: float):
        u = np.zeros(self.full.n_dofs)
        u[self._dofs] = self._basis_at_dofs @ q
        fe, Ke, fp, Kp = self.full.element_parts(u, load, self.cells, self.faces)
        r_int, k_int = _weighted_projection(self._cell_basis, fe, Ke, self.cell_weights)
        r_p, k_p = _weighted_projection(self._face_basis, fp, Kp, self.face_weights)
        r_ext = r_p + load * self._dead
        return r_int - r_ext, k_int - k_p, float(np.linalg.norm(r_ext))


#: What a scene's problem gives for ECSW on quadrature points (:class:`PointHyperReducedSystem`).
POINT_INTERFACE = (
    "point_volumes",
    "point_gradients",
    "point_stress",
    "point_fibres",
    "face_parts",
    "reduced_point_terms",
    "reduced_face_tensors",
    "reduced_face_terms",
)


def point_contributions(
    full, basis: np.ndarray, u: np.ndarray, load: float, gradients: np.ndarray | None = None
):
    """ECSW's training columns on quadrature points: ``w_g G_g : P_g(u)`` per point
    (n_points, l), ``G_g = dF_g/dq`` (:class:`PointHyperReducedSystem`), and the faces'
    ``Psi_f^T f_p,f(u)`` (n_faces, l) as :func:`element_contributions`. ``gradients``:
    ``full.point_gradients`` of the basis at every point, if the caller has them (they
    depend on the basis only, not on ``u``)."""
    check_element_interface(full)
    check_point_interface(full)
    on_all = on_all_dofs(full, basis)
    F = np.eye(3) + full.point_gradients(u[:, None])[:, 0]  # grad u: u as a one-mode basis
    P, _ = full.point_stress(F, with_tangent=False)
    G = full.point_gradients(on_all) if gradients is None else gradients
    fp, _ = full.face_parts(u, load, with_tangent=False)
    return (
        np.einsum("g,gliJ,giJ->gl", full.point_volumes, G, P, optimize=True),
        np.einsum("fal,fa->fl", on_all[full.face_dofs], fp),
    )


def check_point_interface(full, where: str = "") -> None:
    """ValueError naming what ``full`` lacks of :data:`POINT_INTERFACE`."""
    _check_interface(full, POINT_INTERFACE, "quadrature-point", where)


@dataclass
class PointHyperReducedSystem:
    """ECSW on quadrature points instead of cells (the same NNLS, rombench.rom.ecsw, with
    one column per quadrature point; the empirical cubature of Hernandez, Caicedo and
    Ferrer, CMAME 313 (2017), in ECSW's training form). With ``G_g = dF_g/dq`` (l, 3, 3)
    precomputed at the sampled points ``g`` (weights ``xi_g``, volumes ``w_g``):

        F_g = I + G_g q,
        r~(q) = sum_g xi_g w_g G_g : P(F_g) - sum_f eta_f Psi_f^T f_p,f(u) - p Psi^T f_dead,
        k~(q) = sum_g xi_g w_g G_g : AA(F_g) : G_g - sum_f eta_f Psi_f^T K_p,f(u) Psi_f,

    so an evaluation costs the material law at the sampled points and no element matrix;
    unit weights on every point are the unreduced ROM (tested). The pressure faces are
    sampled as in :class:`HyperReducedSystem`, their follower pressure, quadratic in
    ``q``, summed once into three reduced tensors (``full.reduced_face_tensors``,
    evaluated by ``full.reduced_face_terms`` in ``l^3`` products): online, nothing
    of the full size is formed (the displacement ``Psi q`` only when it is asked for,
    :meth:`ReducedSystem.displacement`)."""

    full: object
    basis: np.ndarray  # (n_free, l)
    points: np.ndarray  # sampled quadrature points (flat indices)
    point_weights: np.ndarray
    faces: np.ndarray
    face_weights: np.ndarray

    def __post_init__(self) -> None:
        check_basis(self.full, self.basis)
        check_element_interface(self.full)
        check_point_interface(self.full)
        _check_weights(point_weights=(self.points, self.point_weights))
        _check_weights(face_weights=(self.faces, self.face_weights))
        on_all = on_all_dofs(self.full, self.basis)
        self.free = np.arange(self.basis.shape[1])
        G = self.full.point_gradients(on_all, self.points)  # (n_p, l, 3, 3)
        # (n_p, 9, l): the mode index innermost, as full.reduced_point_terms reads it
        self._G = np.ascontiguousarray(G.reshape(len(G), -1, 9).transpose(0, 2, 1))
        scale = self.point_weights * self.full.point_volumes[self.points]
        self._wG = self._G * scale[:, None, None]
        self._fibres = self.full.point_fibres(self.points)
        self._faces = self.full.reduced_face_tensors(on_all, self.faces, self.face_weights)
        self._dead = on_all.T @ self.full.dead_load_per_unit_load

    def residual_and_tangent(self, q: np.ndarray, load: float):
        r_int, k = self.full.reduced_point_terms(q, self._G, self._wG, self._fibres)
        r_p, k_p = self.full.reduced_face_terms(q, self._faces, load)
        r_ext = r_p + load * self._dead
        return r_int - r_ext, k - k_p, float(np.linalg.norm(r_ext))


@dataclass
class LoadPath:
    """The ROM's solution along a load path: one entry per load reached."""

    loads: np.ndarray
    displacement: np.ndarray  # (n_reached, n_dofs)
    coefficients: np.ndarray  # (n_reached, l)
    iterations: np.ndarray  # Newton iterations per load (all sub-increments)
    substeps: np.ndarray  # sub-increments per load (1: no bisection)
    residual: np.ndarray  # final relative reduced residual per load
    status: str  # "converged" or "failed"
    message: str = ""
