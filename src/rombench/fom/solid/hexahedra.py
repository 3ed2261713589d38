"""Reference quadratic hexahedra (20-node serendipity, 27-node Lagrange) on [-1, 1]^3.

Node ordering (used throughout the project) is the VTK / meshio ordering, which
for ``hexahedron20`` is identical to Abaqus C3D20:

* corners 0-3 on the bottom face zeta = -1, counter-clockwise seen from +zeta,
  starting at (-1, -1, -1); corners 4-7 on the top face zeta = +1 above them;
* mid-edge nodes 8:(0,1) 9:(1,2) 10:(2,3) 11:(3,0) 12:(4,5) 13:(5,6) 14:(6,7)
  15:(7,4) 16:(0,4) 17:(1,5) 18:(2,6) 19:(3,7);
* ``hexahedron27`` only (VTK_TRIQUADRATIC_HEXAHEDRON): face centres
  20:(xi=-1) 21:(xi=+1) 22:(eta=-1) 23:(eta=+1) 24:(zeta=-1) 25:(zeta=+1) and
  26: the cell centre.  This is the order of ``vtkQHexCellPCoords`` and of the
  face table of ``vtkTriQuadraticHexahedron`` (faces 0-4-7-3, 1-2-6-5, 0-1-5-4,
  3-7-6-2, 0-3-2-1, 4-5-6-7 have centre nodes 20..25), which meshio follows.

The shape functions are scikit-fem's ``ElementHexS2`` (serendipity) and
``ElementHex2`` (triquadratic) local bases.  scikit-fem's reference cell is
[0, 1]^3, so with X = (xi + 1) / 2 we evaluate ``lbasis`` at X and use
dN/dxi = (1/2) dN/dX.  scikit-fem's local DOF order is permuted to the VTK order
by matching its ``doflocs`` with :data:`HEX_REFERENCE_NODES` (an error is
raised if some node does not match).

Quadrature is scikit-fem's tensor Gauss-Legendre rule
``get_quadrature(RefHex, intorder)`` mapped to [-1, 1]^3 (points x -> 2x - 1,
weights x 8, so the weights sum to the volume 8).  ``intorder`` is the
polynomial degree integrated exactly; the rule has ceil((intorder + 1) / 2)
points per direction:

=========  ==========  =========================
intorder   points      use
=========  ==========  =========================
1, 2, 3    8 (2^3)     reduced, like Abaqus C3D20R
4, 5       27 (3^3)    full, like Abaqus C3D20
6, 7       64 (4^3)
=========  ==========  =========================

The face rule is the 2-D tensor Gauss rule with the same number of points per
direction (scikit-fem's ``get_quadrature(RefQuad, intorder)``), placed on the
bottom face zeta = -1; its weights sum to the face area 4.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache

import numpy as np
import skfem
from skfem.quadrature import get_quadrature

__all__ = [
    "HEX_REFERENCE_NODES",
    "ReferenceBasis",
    "face_basis",
    "jacobians",
    "shape_functions",
    "volume_basis",
]

_CORNERS = np.array(
    [
        [-1, -1, -1],
        [1, -1, -1],
        [1, 1, -1],
        [-1, 1, -1],
        [-1, -1, 1],
        [1, -1, 1],
        [1, 1, 1],
        [-1, 1, 1],
    ],
    dtype=float,
)
_EDGES = np.array(
    [[0, 1], [1, 2], [2, 3], [3, 0], [4, 5], [5, 6], [6, 7], [7, 4], [0, 4], [1, 5], [2, 6], [3, 7]]
)
_FACE_CENTRES = np.array(
    [[-1, 0, 0], [1, 0, 0], [0, -1, 0], [0, 1, 0], [0, 0, -1], [0, 0, 1], [0, 0, 0]],
    dtype=float,
)


def _reference_nodes() -> dict[str, np.ndarray]:
    mid_edges = 0.5 * (_CORNERS[_EDGES[:, 0]] + _CORNERS[_EDGES[:, 1]])
    hex20 = np.vstack([_CORNERS, mid_edges])
    hex27 = np.vstack([hex20, _FACE_CENTRES])
    for arr in (hex20, hex27):
        arr.setflags(write=False)
    return {"hexahedron20": hex20, "hexahedron27": hex27}


HEX_REFERENCE_NODES: dict[str, np.ndarray] = _reference_nodes()

_SKFEM_ELEMENTS = {"hexahedron20": skfem.ElementHexS2, "hexahedron27": skfem.ElementHex2}


@dataclass(frozen=True)
class ReferenceBasis:
    """Shape functions of one cell type tabulated at a quadrature rule on [-1, 1]^3."""

    points: np.ndarray  # (nq, 3) quadrature points in [-1, 1]^3
    weights: np.ndarray  # (nq,) weights (volume rule sums to 8; face rule sums to 4)
    values: np.ndarray  # (nq, nn) shape functions
    grads: np.ndarray  # (nq, nn, 3) d/dxi, d/deta, d/dzeta


def _check_cell_type(cell_type: str) -> None:
    if cell_type not in _SKFEM_ELEMENTS:
        raise ValueError(f"unknown cell type {cell_type!r}; use one of {sorted(_SKFEM_ELEMENTS)}")


@cache
def _skfem_to_vtk(cell_type: str) -> np.ndarray:
    """perm[k] = scikit-fem local DOF index of VTK node k (matched by doflocs)."""
    doflocs = 2.0 * np.asarray(_SKFEM_ELEMENTS[cell_type].doflocs, dtype=float) - 1.0
    ref = HEX_REFERENCE_NODES[cell_type]
    if doflocs.shape != ref.shape:
        raise RuntimeError(
            f"scikit-fem element for {cell_type} has {len(doflocs)} DOFs, expected {len(ref)}"
        )
    dist = np.linalg.norm(ref[:, None, :] - doflocs[None, :, :], axis=2)
    perm = np.argmin(dist, axis=1)
    matched = np.all(dist[np.arange(len(ref)), perm] < 1e-12)
    if not matched or len(set(perm.tolist())) != len(ref):
        msg = f"scikit-fem doflocs of {cell_type} do not match the VTK reference nodes"
        raise RuntimeError(msg)
    return perm


def shape_functions(cell_type: str, xi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Shape functions N_a(xi) and gradients dN_a/dxi_k at points xi of [-1, 1]^3.

    Parameters
    ----------
    cell_type : "hexahedron20" or "hexahedron27"
    xi : (m, 3) reference coordinates (xi, eta, zeta)

    Returns
    -------
    values : (m, nn), VTK node order
    grads : (m, nn, 3), grads[p, a, k] = dN_a / dxi_k at point p
    """
    _check_cell_type(cell_type)
    xi = np.atleast_2d(np.asarray(xi, dtype=float))
    if xi.ndim != 2 or xi.shape[1] != 3:
        raise ValueError("xi must have shape (m, 3)")
    element = _SKFEM_ELEMENTS[cell_type]()
    perm = _skfem_to_vtk(cell_type)
    big_x = 0.5 * (xi.T + 1.0)  # scikit-fem coordinates in [0, 1]^3, shape (3, m)
    m, nn = xi.shape[0], len(perm)
    values = np.empty((m, nn))
    grads = np.empty((m, nn, 3))
    for k, i in enumerate(perm):
        phi, dphi = element.lbasis(big_x.copy(), int(i))
        values[:, k] = np.broadcast_to(phi, (m,))
        # chain rule: dX/dxi = 1/2
        grads[:, k, :] = 0.5 * np.broadcast_to(np.asarray(dphi), (3, m)).T
    return values, grads


def _tabulate(cell_type: str, points: np.ndarray, weights: np.ndarray) -> ReferenceBasis:
    values, grads = shape_functions(cell_type, points)
    for arr in (points, weights, values, grads):
        arr.setflags(write=False)
    return ReferenceBasis(points=points, weights=weights, values=values, grads=grads)


def _points_per_direction(intorder: int) -> int:
    x, _ = get_quadrature(skfem.refdom.RefHex, intorder)
    n = round(x.shape[1] ** (1.0 / 3.0))
    if n**3 != x.shape[1]:
        raise RuntimeError("scikit-fem hexahedron rule is not a tensor rule")
    return n


@cache
def volume_basis(cell_type: str, intorder: int) -> ReferenceBasis:
    """Tensor Gauss rule on [-1, 1]^3 exact for degree ``intorder`` (8 pts for 3, 27 for 4).

    Weights sum to 8.  Cached; the returned arrays are read-only.
    """
    _check_cell_type(cell_type)
    x, w = get_quadrature(skfem.refdom.RefHex, intorder)
    points = np.ascontiguousarray(2.0 * x.T - 1.0)
    weights = 8.0 * np.asarray(w, dtype=float)
    return _tabulate(cell_type, points, weights)


@cache
def face_basis(cell_type: str, intorder: int) -> ReferenceBasis:
    """2-D tensor Gauss rule on the bottom face zeta = -1 with full 3-D gradients there.

    Same number of points per direction as :func:`volume_basis` for ``intorder``
    (4 points for intorder 3, 9 for intorder 4).  Weights are the reference face
    area element, summing to 4; ``points[:, 2] == -1``.
    """
    _check_cell_type(cell_type)
    n = _points_per_direction(intorder)
    x, w = get_quadrature(skfem.refdom.RefQuad, intorder)
    if x.shape[1] != n * n:
        raise RuntimeError("scikit-fem quad and hexahedron rules differ in points per direction")
    points = np.column_stack([2.0 * x.T - 1.0, -np.ones(x.shape[1])])
    weights = 4.0 * np.asarray(w, dtype=float)
    return _tabulate(cell_type, points, weights)


def jacobians(points: np.ndarray, cells: np.ndarray, basis: ReferenceBasis) -> np.ndarray:
    """Isoparametric Jacobians J[e, q, i, k] = dx_i / dxi_k = sum_a x_{a,i} dN_a/dxi_k.

    points : (n_points, 3) nodal coordinates; cells : (n_cells, nn) VTK-ordered
    connectivity; returns (n_cells, nq, 3, 3).
    """
    cells = np.asarray(cells)
    if cells.shape[1] != basis.grads.shape[1]:
        raise ValueError("cells and basis have different numbers of nodes")
    x = np.asarray(points, dtype=float)[cells]  # (n_cells, nn, 3)
    return np.einsum("eai,qak->eqik", x, basis.grads)
