"""Total-Lagrangian finite-element kernels for hyperelastic solids on quadratic hexahedra.

Weak form (principle of virtual work, reference configuration Omega_0, [GROM] eq. 1 is its
linearisation at the converged state)::

    R(u) . v = int_Omega0 P(F) : grad_X v dV  -  p int_Gamma_p (x_xi x x_eta) . v dxi deta
               -  f_dead . v = 0,

with ``F = I + grad_X u`` and ``P = F S``. The pressure acts on the current inner surface
(a follower load): on a face parametrised by the reference coordinates (xi, eta) of its
cell, ``n da = x_xi x x_eta dxi deta`` in the current configuration, which is exactly
Nanson's ``J F^-T N dA`` and linearises to ``d(x_xi x x_eta) = du_xi x x_eta + x_xi x du_eta``
(not symmetric). Its load stiffness enters the tangent ``K = dR/du``.

The element integrals are dense einsum/matmul kernels over precomputed basis gradients
(``dN/dX`` at every quadrature point of every cell), scattered into a CSR matrix through a
sparsity pattern computed once. Vector fields are node-major: dof ``3 * node + component``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from rombench.fom.solid.hexahedra import face_basis, jacobians, volume_basis


@dataclass(frozen=True)
class SparsityPattern:
    """CSR structure of the element-by-element matrix and where each element entry lands."""

    shape: tuple[int, int]
    indptr: np.ndarray
    indices: np.ndarray
    slot: np.ndarray  # (n_cells * n_edof**2,) position in the CSR data array

    def assemble(self, element_matrices: np.ndarray) -> sp.csr_matrix:
        """Sum element matrices (n_cells, n_edof, n_edof) into a CSR matrix."""
        n = self.indices.size
        data = np.bincount(self.slot, weights=element_matrices.ravel(), minlength=n + 1)[:n]
        return sp.csr_matrix((data, self.indices, self.indptr), shape=self.shape)


def element_dofs(cells: np.ndarray, dim: int = 3) -> np.ndarray:
    """Global dofs of each cell, node-major: (n_cells, n_nodes_per_cell * dim)."""
    return (dim * cells[:, :, None] + np.arange(dim)).reshape(cells.shape[0], -1)


def sparsity_pattern(edofs: np.ndarray, n_dofs: int) -> SparsityPattern:
    """CSR pattern of the matrix with one dense block per cell over ``edofs``.

    Entries of ``edofs`` equal to -1 (constrained dofs) are dropped: element entries in
    their rows or columns go to a dump slot past the end of the data array.
    """
    n_edof = edofs.shape[1]
    rows = np.repeat(edofs, n_edof, axis=1).ravel().astype(np.int64)
    cols = np.tile(edofs, (1, n_edof)).ravel().astype(np.int64)
    keep = (rows >= 0) & (cols >= 0)
    keys = rows[keep] * n_dofs + cols[keep]
    unique, inverse = np.unique(keys, return_inverse=True)
    slot = np.full(rows.size, unique.size, dtype=np.int64)
    slot[keep] = inverse
    indptr = np.searchsorted(unique // n_dofs, np.arange(n_dofs + 1)).astype(np.int64)
    return SparsityPattern((n_dofs, n_dofs), indptr, (unique % n_dofs).astype(np.int64), slot)


@dataclass(frozen=True)
class Discretisation:
    """Geometry of a hexahedral mesh precomputed for the kernels below.

    ``dNdX[e, q, a, J]`` are reference-configuration shape-function gradients,
    ``wdetJ[e, q]`` quadrature weight times det(dX/dxi); ``pressure_cells`` lists the cells
    whose bottom face (zeta = -1) carries the follower pressure, with the face rule's shape
    functions ``face_values[q, a]`` and tangential derivatives ``face_dxi[q, a, 0:2]``.
    """

    points: np.ndarray
    cells: np.ndarray
    edofs: np.ndarray
    dNdX: np.ndarray
    wdetJ: np.ndarray
    x_quadrature: np.ndarray
    pressure_cells: np.ndarray
    face_values: np.ndarray
    face_dxi: np.ndarray
    face_weights: np.ndarray

    @property
    def n_dofs(self) -> int:
        return 3 * self.points.shape[0]


def discretise(
    points: np.ndarray,
    cells: np.ndarray,
    cell_type: str,
    intorder: int,
    pressure_cells: np.ndarray,
) -> Discretisation:
    """Precompute basis gradients and weights of a hexahedral mesh."""
    basis = volume_basis(cell_type, intorder)
    Jac = jacobians(points, cells, basis)  # (ne, nq, 3, 3) dX_i/dxi_k
    det = np.linalg.det(Jac)
    if np.any(det <= 0):
        e, q = np.argwhere(det <= 0)[0]
        raise ValueError(f"mesh: non-positive Jacobian {det[e, q]:.3e} in cell {e} at point {q}")
    # dN/dX = dN/dxi . (dX/dxi)^-1
    dNdX = np.einsum("qak,eqki->eqai", basis.grads, np.linalg.inv(Jac))
    fb = face_basis(cell_type, intorder)
    edofs = element_dofs(cells)
    return Discretisation(
        points=points,
        cells=cells,
        edofs=edofs,
        dNdX=dNdX,
        wdetJ=det * basis.weights,
        x_quadrature=np.einsum("qa,eai->eqi", basis.values, points[cells]),
        pressure_cells=np.asarray(pressure_cells, dtype=np.int64),
        face_values=fb.values,
        face_dxi=fb.grads[:, :, :2],
        face_weights=fb.weights,
    )


def deformation_gradient(disc: Discretisation, u: np.ndarray) -> np.ndarray:
    """F = I + grad_X u at every quadrature point, shape (n_cells, nq, 3, 3)."""
    ue = u.reshape(-1, 3)[disc.cells]  # (ne, nn, 3)
    return np.eye(3) + np.einsum("eai,eqaJ->eqiJ", ue, disc.dNdX)


def internal_force_elements(disc: Discretisation, P: np.ndarray) -> np.ndarray:
    """Element vectors of ``int P : grad_X N_a dV``, shape (n_cells, nn*3)."""
    fe = np.einsum("eqiJ,eqaJ,eq->eai", P, disc.dNdX, disc.wdetJ, optimize=True)
    return fe.reshape(fe.shape[0], -1)


def material_stiffness_elements(disc: Discretisation, AA: np.ndarray) -> np.ndarray:
    """Element matrices ``int dN_a/dX_J AA_iJkL dN_b/dX_L dV``, shape (ne, nn*3, nn*3).

    Evaluated as two batched matrix products (no Python loop over cells or basis pairs).
    """
    ne, nq, nn, _ = disc.dNdX.shape
    Aw = AA * disc.wdetJ[:, :, None, None, None, None]
    # T[e,q,a,i,k,L] = sum_J dNdX[e,q,a,J] Aw[e,q,i,J,k,L]
    T = disc.dNdX.reshape(ne * nq, nn, 3) @ Aw.transpose(0, 1, 3, 2, 4, 5).reshape(ne * nq, 3, 27)
    T = T.reshape(ne, nq, nn, 3, 3, 3).transpose(0, 2, 3, 4, 1, 5).reshape(ne, nn * 9, nq * 3)
    B = disc.dNdX.transpose(0, 1, 3, 2).reshape(ne, nq * 3, nn)  # [e, (q, L), b]
    K = (T @ B).reshape(ne, nn, 3, 3, nn)  # [e, a, i, k, b]
    return K.transpose(0, 1, 2, 4, 3).reshape(ne, nn * 3, nn * 3)


def _skew(v: np.ndarray) -> np.ndarray:
    """[v]_x with [v]_x w = v x w, vectorised over leading axes."""
    z = np.zeros(v.shape[:-1])
    return np.stack(
        [
            np.stack([z, -v[..., 2], v[..., 1]], -1),
            np.stack([v[..., 2], z, -v[..., 0]], -1),
            np.stack([-v[..., 1], v[..., 0], z], -1),
        ],
        -2,
    )


def follower_pressure_elements(
    disc: Discretisation, u: np.ndarray, pressure: float, with_stiffness: bool = True
) -> tuple[np.ndarray, np.ndarray | None]:
    """Nodal forces of a pressure on the current bottom faces of ``disc.pressure_cells``.

    ``f_a = p int N_a (x_xi x x_eta) dxi deta`` (positive ``p`` pushes along the face's
    right-hand normal, i.e. towards the cell's top face). Returns element force vectors
    (n_faces, nn*3) and, if asked, ``df/du`` as element matrices (n_faces, nn*3, nn*3)::

        df_a/du_b = p int N_a (N_b,eta [x_xi]_x - N_b,xi [x_eta]_x) dxi deta.
    """
    cells = disc.cells[disc.pressure_cells]
    x = disc.points[cells] + u.reshape(-1, 3)[cells]  # (nf, nn, 3)
    x_xi = np.einsum("qa,fai->fqi", disc.face_dxi[:, :, 0], x)
    x_eta = np.einsum("qa,fai->fqi", disc.face_dxi[:, :, 1], x)
    nda = np.cross(x_xi, x_eta) * (pressure * disc.face_weights)[None, :, None]
    nf, nn = cells.shape
    force = np.einsum("qa,fqi->fai", disc.face_values, nda).reshape(nf, nn * 3)
    if not with_stiffness:
        return force, None
    pw = pressure * disc.face_weights
    Sxi, Seta = _skew(x_xi), _skew(x_eta)  # (nf, nq, 3, 3)
    K = np.einsum(
        "q,qa,qb,fqik->faibk", pw, disc.face_values, disc.face_dxi[:, :, 1], Sxi, optimize=True
    ) - np.einsum(
        "q,qa,qb,fqik->faibk", pw, disc.face_values, disc.face_dxi[:, :, 0], Seta, optimize=True
    )
    return force, K.reshape(nf, nn * 3, nn * 3)


def scatter_vector(disc: Discretisation, element_vectors: np.ndarray, cells=None) -> np.ndarray:
    """Sum element vectors into a global vector (optionally for a subset of cells)."""
    edofs = disc.edofs if cells is None else disc.edofs[cells]
    return np.bincount(edofs.ravel(), weights=element_vectors.ravel(), minlength=disc.n_dofs)
