"""Finite-element kernels on a few distorted quadratic hexahedra (no spheroid needed)."""

import numpy as np
import pytest

from rombench.fom.solid import assembly as solid
from rombench.fom.solid.hexahedra import HEX_REFERENCE_NODES
from rombench.fom.solid.hgo import HGOParameters, first_elasticity


def two_cells(cell_type: str, rng) -> tuple[np.ndarray, np.ndarray]:
    """Two cells sharing the face x = +1 / -1, with curved edges (smooth distortion)."""
    ref = HEX_REFERENCE_NODES[cell_type]
    left = ref.copy()
    right = ref.copy()
    right[:, 0] += 2.0
    pts = np.vstack([left, right])
    pts, inverse = np.unique(np.round(pts, 12), axis=0, return_inverse=True)
    cells = inverse.reshape(2, -1)
    x, y, z = pts.T
    warped = np.column_stack(
        [x + 0.1 * np.sin(y), 0.8 * y + 0.05 * x * z, 0.5 * z + 0.03 * x**2 + 0.02 * y]
    )
    return warped, cells


def fibre_field(shape) -> np.ndarray:
    b = np.deg2rad(40.0)
    a = np.array([[0.0, np.cos(b), np.sin(b)], [0.0, np.cos(b), -np.sin(b)]])
    return np.broadcast_to(a, shape + (2, 3)).copy()


def residual(disc, u, fib, mat, p):
    F = solid.deformation_gradient(disc, u)
    P, AA = first_elasticity(F, fib, mat)
    f = solid.scatter_vector(disc, solid.internal_force_elements(disc, P))
    fp, Kp = solid.follower_pressure_elements(disc, u, p)
    f -= solid.scatter_vector(disc, fp, disc.pressure_cells)
    Ke = solid.material_stiffness_elements(disc, AA)
    Ke[disc.pressure_cells] -= Kp
    pattern = solid.sparsity_pattern(disc.edofs, disc.n_dofs)
    return f, pattern.assemble(Ke)


@pytest.mark.parametrize("cell_type", ["hexahedron20", "hexahedron27"])
def test_tangent_matches_finite_difference_of_residual(cell_type):
    rng = np.random.default_rng(1)
    pts, cells = two_cells(cell_type, rng)
    disc = solid.discretise(pts, cells, cell_type, 4, pressure_cells=np.array([0, 1]))
    fib = fibre_field(disc.wdetJ.shape)
    mat = HGOParameters()
    u = 0.03 * rng.standard_normal(disc.n_dofs)
    _R, K = residual(disc, u, fib, mat, 0.05)
    for _ in range(3):
        d = rng.standard_normal(disc.n_dofs)
        eps = 1e-6
        dR = (
            residual(disc, u + eps * d, fib, mat, 0.05)[0]
            - residual(disc, u - eps * d, fib, mat, 0.05)[0]
        ) / (2 * eps)
        assert np.linalg.norm(K @ d - dR) <= 1e-7 * np.linalg.norm(dR)


def test_pressure_stiffness_is_not_symmetric_and_matches_fd():
    rng = np.random.default_rng(2)
    pts, cells = two_cells("hexahedron20", rng)
    disc = solid.discretise(pts, cells, "hexahedron20", 4, pressure_cells=np.array([0]))
    u = 0.05 * rng.standard_normal(disc.n_dofs)
    _f, K = solid.follower_pressure_elements(disc, u, 0.7)
    assert not np.allclose(K[0], K[0].T)
    d = rng.standard_normal(disc.n_dofs)
    eps = 1e-6
    fp = solid.follower_pressure_elements(disc, u + eps * d, 0.7, False)[0]
    fm = solid.follower_pressure_elements(disc, u - eps * d, 0.7, False)[0]
    dd = d.reshape(-1, 3)[cells[0]].ravel()
    assert np.allclose(K[0] @ dd, (fp - fm)[0] / (2 * eps), rtol=1e-7, atol=1e-10)


def test_rigid_translation_gives_no_internal_force_and_pressure_resultant_is_p_times_area():
    rng = np.random.default_rng(3)
    pts, cells = two_cells("hexahedron20", rng)
    disc = solid.discretise(pts, cells, "hexahedron20", 4, pressure_cells=np.array([0, 1]))
    u = np.tile([0.3, -0.2, 0.1], disc.n_dofs // 3)
    F = solid.deformation_gradient(disc, u)
    assert np.allclose(F, np.eye(3), atol=1e-13)
    P, _ = first_elasticity(F, fibre_field(disc.wdetJ.shape), HGOParameters())
    assert np.abs(solid.internal_force_elements(disc, P)).max() < 1e-13
    # a flat bottom face: undistorted reference cells scaled in z only
    ref = HEX_REFERENCE_NODES["hexahedron20"] * [1.5, 0.5, 2.0]
    flat = solid.discretise(ref, np.arange(20)[None], "hexahedron20", 4, np.array([0]))
    fp, _ = solid.follower_pressure_elements(flat, np.zeros(60), 2.0, False)
    total = fp.reshape(-1, 3).sum(axis=0)
    assert np.allclose(total, [0.0, 0.0, 2.0 * (2 * 1.5) * (2 * 0.5)])


def test_sparsity_pattern_drops_constrained_dofs():
    edofs = np.array([[0, 1, 2], [2, 3, -1]])
    pattern = solid.sparsity_pattern(edofs, 4)
    Ke = np.arange(18, dtype=float).reshape(2, 3, 3)
    dense = np.zeros((4, 4))
    for e in range(2):
        for i, gi in enumerate(edofs[e]):
            for j, gj in enumerate(edofs[e]):
                if gi >= 0 and gj >= 0:
                    dense[gi, gj] += Ke[e, i, j]
    assert np.array_equal(pattern.assemble(Ke).toarray(), dense)
