"""Linearized Galerkin ROM of [GROM] sec. 2.2.

For snapshot i with final-Newton tangent ``K_i`` and load ``f_i`` (free dofs), and a POD
basis ``Psi_l`` of the displacement snapshots, eq. (8) of [GROM]::

    Psi_l^T K_i Psi_l zeta_i = Psi_l^T f_i,      u_i ~ Psi_l zeta_i      (eq. 6)

Two loads (docs/study.md): ``consistent`` uses ``f_i := K_i u_i``, the load for which the
paper's eq. (1) ``K_i u_i = f_i`` holds, so eq. (8) is the Galerkin projection of a
linear system that ``u_i`` solves exactly; ``external`` uses the assembled pressure and end-cap
load, for which eq. (1) does not hold for a nonlinear problem (``K(u) u != f_ext``).

The reduced matrix for basis size l is the leading l x l block of the one for the largest
size, so errors for every l come from one projection per snapshot; the online time of
each l is measured separately by forming and solving the system at that l.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from numba import njit

from rombench.rom.metrics import relative_squared_errors

LOADS = ("consistent", "external")


@dataclass(frozen=True)
class ReducedSystem:
    """``Psi^T K Psi`` (l x l) and ``Psi^T f`` (l,) of one snapshot."""

    matrix: np.ndarray
    rhs: np.ndarray

    def leading(self, l: int) -> ReducedSystem:
        return ReducedSystem(self.matrix[:l, :l], self.rhs[:l])

    def solve(self) -> np.ndarray:
        return np.linalg.solve(self.matrix, self.rhs)

    def condition_number(self) -> float:
        return float(np.linalg.cond(self.matrix))


@njit(cache=True)
def _csr_times_dense(indptr, indices, data, P, out):
    """``out = K P`` for CSR ``K`` and C-ordered ``P``: one pass over K, rows of P
    accumulated contiguously (faster than scipy's generic loop for ~100 columns)."""
    for i in range(out.shape[0]):
        out[i, :] = 0.0
        for jj in range(indptr[i], indptr[i + 1]):
            a = data[jj]
            j = indices[jj]
            for k in range(out.shape[1]):
                out[i, k] += a * P[j, k]
    return out


#: From this many columns on the compiled product beats scipy's (measured on the paper
#: mesh: l = 100 15.8 ms against 22 ms; at l = 1 and 11 scipy's matvec loop is faster).
COMPILED_MIN_COLUMNS = 32


def sparse_times_dense(K: sp.spmatrix, P: np.ndarray) -> np.ndarray:
    """``K @ P`` (CSR ``K``, C-contiguous float64 ``P``), compiled for wide ``P``."""
    K = K.tocsr()
    P = np.ascontiguousarray(P, dtype=float)
    if P.shape[1] < COMPILED_MIN_COLUMNS:
        return K @ P
    return _csr_times_dense(K.indptr, K.indices, K.data, P, np.empty((K.shape[0], P.shape[1])))


def reduced_system(modes: np.ndarray, K: sp.spmatrix, f: np.ndarray) -> ReducedSystem:
    """Galerkin projection of ``K u = f`` onto the columns of ``modes`` (eq. 8)."""
    KPsi = sparse_times_dense(K, modes)
    return ReducedSystem(modes.T @ KPsi, modes.T @ f)


def grom_online(modes: np.ndarray, K: sp.spmatrix, f: np.ndarray) -> np.ndarray:
    """What the G-ROM does online for one snapshot: project, solve; returns zeta."""
    return reduced_system(modes, K, f).solve()


#: The reduced solutions of :func:`projection_errors`: two reduced-order models, which
#: need only ``K`` and ``f``, and two projections, which need the answer ``u`` (bounds).
SOLUTIONS = ("galerkin", "petrov_galerkin", "orthogonal", "k_orthogonal")


def galerkin_blocks(K: sp.spmatrix, P: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``K Psi`` and ``Psi^T K Psi`` (the matrix of [GROM] eq. 8) for the basis ``P`` on the
    free dofs: the products every solution of one tangent shares."""
    KP = sparse_times_dense(K, P)
    return KP, P.T @ KP


def projection_errors(
    modes: np.ndarray,
    free: np.ndarray,
    u: np.ndarray,
    K: sp.spmatrix,
    loads: dict[str, np.ndarray],
    basis_sizes,
    max_condition: float = np.inf,
    blocks: tuple[np.ndarray, np.ndarray] | None = None,
) -> list[tuple]:
    """How far eq. (8) is from the best its basis can do, for one snapshot ``u`` (all dofs)
    with tangent ``K`` and the loads ``{variant: f}`` (free dofs). For each l:

    - ``galerkin``: ``Psi^T K Psi q = Psi^T f`` ([GROM] eq. 8);
    - ``petrov_galerkin``: ``(K Psi)^T K Psi q = (K Psi)^T f``, the q of least residual
      ``|K Psi q - f|`` (normal equations: their condition number is the square of
      ``K Psi``'s; above ``max_condition`` the row's status says so);
    - ``orthogonal``: ``q = Psi^T u``, the least Euclidean error of the basis;
    - ``k_orthogonal``: ``Psi^T S Psi q = Psi^T S u`` with ``S = (K + K^T) / 2``, the least
      error in the energy norm of ``S`` (eq. 8 itself when ``K`` is symmetric and f = K u).

    Errors, from l x l products (``Psi`` orthonormal): the squared relative Euclidean error
    ``|Psi q - u|^2 / |u|^2`` (all dofs, as :func:`snapshot_errors`) and the energy one
    ``(Psi q - u)^T S (Psi q - u) / u^T S u`` (free dofs; NaN, status ``indefinite``, where
    ``u^T S u <= 0``); as differences of O(1) terms, their rounding floor is about 1e-15
    (E about 3e-8 over a few snapshots). Returns rows ``(solution, variant, l, e_euclidean, e_energy,
    condition, status)``; the projections' variant is ``""``. ``blocks``: the
    :func:`galerkin_blocks` of ``K`` where the caller has them already."""
    P = np.ascontiguousarray(modes[free])
    uf = u[free]
    KP, A = galerkin_blocks(K, P) if blocks is None else blocks
    B = KP.T @ KP  # (K Psi)^T K Psi
    Ku = K @ uf
    PtKu, PtKtu = P.T @ Ku, KP.T @ uf  # Psi^T K u, Psi^T K^T u
    uKu, uu, Ptu = float(uf @ Ku), float(u @ u), modes.T @ u
    systems = {}
    for variant, f in loads.items():
        systems[("galerkin", variant)] = (A, P.T @ f)
        systems[("petrov_galerkin", variant)] = (B, KP.T @ f)
    systems[("k_orthogonal", "-")] = ((A + A.T) / 2, (PtKu + PtKtu) / 2)
    rows = []
    for l in basis_sizes:
        solutions = [("orthogonal", "-", Ptu[:l], 1.0)]
        for (name, variant), (M, b) in systems.items():
            Ml = M[:l, :l]
            solutions.append((name, variant, np.linalg.solve(Ml, b[:l]), np.linalg.cond(Ml)))
        for name, variant, q, cond in solutions:
            e_eu = (q @ q - 2 * q @ Ptu[:l] + uu) / uu
            e_en = (q @ A[:l, :l] @ q - q @ (PtKu[:l] + PtKtu[:l]) + uKu) / uKu
            status = "ok" if cond <= max_condition else f"condition {cond:.3g} > {max_condition:g}"
            if uKu <= 0:
                e_en, status = np.nan, "indefinite"
            rows.append((name, variant, l, max(e_eu, 0.0), e_en, float(cond), status))
    return rows


def snapshot_errors(
    modes: np.ndarray,
    free: np.ndarray,
    snapshots: np.ndarray,
    system,
    loads,
    basis_sizes,
    keep: int = 0,
    max_condition: float | None = None,
) -> tuple[list[tuple], list[tuple], list[tuple]]:
    """Eq. (8) on every snapshot ``u_i`` (rows of ``snapshots``, all dofs; ``system(i)``
    gives its tangent and external load on the ``free`` dofs): for each load variant and
    basis size ``l`` (at most ``modes.shape[1]``), the squared relative error ``e_i`` of
    ``Psi_l zeta_i`` against ``u_i`` and the condition number of the reduced matrix. One
    tangent and one product ``K Psi`` per snapshot, shared by the variants (and the
    projections); the leading blocks give every l.

    Returns rows ``(variant, l, i, e_i, cond)``, the first ``keep`` ``(variant, K, f)``
    (for timing the online stage) and, unless ``max_condition`` is None, the rows of
    :func:`projection_errors` with the snapshot ``i`` after ``l`` (from the same tangents)."""
    modes_free = np.ascontiguousarray(modes[free])
    rows, kept, projections = [], [], []
    for i, u in enumerate(snapshots):
        K, f_ext = system(i)
        blocks = galerkin_blocks(K, modes_free)
        f_by_load = {load: load_vector(load, K, f_ext, u[free]) for load in loads}
        if max_condition is not None:
            for r in projection_errors(
                modes, free, u, K, f_by_load, basis_sizes, max_condition, blocks
            ):
                projections.append(r[:3] + (i,) + r[3:])
        for load, f in f_by_load.items():
            big = ReducedSystem(blocks[1], modes_free.T @ f)
            for l in basis_sizes:
                red = big.leading(l)
                e = relative_squared_errors(modes[:, :l] @ red.solve(), u)[0]
                rows.append((load, l, i, e, red.condition_number()))
            if len(kept) < keep:
                kept.append((load, K, f))
    return rows, kept, projections


def load_vector(kind: str, K: sp.spmatrix, f_external: np.ndarray, u: np.ndarray) -> np.ndarray:
    """The right-hand side of eq. (1) for the chosen load variant."""
    if kind == "consistent":
        return K @ u
    if kind == "external":
        return f_external
    raise ValueError(f"G-ROM load must be one of {LOADS}, got {kind!r}")
