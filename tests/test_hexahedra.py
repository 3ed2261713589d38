"""Tests of the reference quadratic hexahedra against independent textbook formulas."""

from __future__ import annotations

import numpy as np
import pytest

from rombench.fom.solid.hexahedra import (
    HEX_REFERENCE_NODES,
    face_basis,
    jacobians,
    shape_functions,
    volume_basis,
)

CELL_TYPES = ["hexahedron20", "hexahedron27"]

# VTK/Abaqus node coordinates written out by hand (independent of the module's table).
_HEX20_NODES = np.array(
    [
        [-1, -1, -1], [1, -1, -1], [1, 1, -1], [-1, 1, -1],
        [-1, -1, 1], [1, -1, 1], [1, 1, 1], [-1, 1, 1],
        [0, -1, -1], [1, 0, -1], [0, 1, -1], [-1, 0, -1],
        [0, -1, 1], [1, 0, 1], [0, 1, 1], [-1, 0, 1],
        [-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0],
    ],
    dtype=float,
)  # fmt: skip
_HEX27_EXTRA = np.array(
    [[-1, 0, 0], [1, 0, 0], [0, -1, 0], [0, 1, 0], [0, 0, -1], [0, 0, 1], [0, 0, 0]], dtype=float
)


def _random_points(m: int, seed: int = 0) -> np.ndarray:
    return np.random.default_rng(seed).uniform(-1.0, 1.0, size=(m, 3))


def _serendipity(xi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Textbook 20-node serendipity functions and their analytic gradients."""
    x, y, z = xi[:, 0], xi[:, 1], xi[:, 2]
    m = xi.shape[0]
    val = np.empty((m, 20))
    grad = np.empty((m, 20, 3))
    for a, (xa, ya, za) in enumerate(_HEX20_NODES):
        if a < 8:
            fx, fy, fz = 1 + x * xa, 1 + y * ya, 1 + z * za
            s = x * xa + y * ya + z * za - 2
            val[:, a] = fx * fy * fz * s / 8
            grad[:, a, 0] = (xa * fy * fz * s + fx * fy * fz * xa) / 8
            grad[:, a, 1] = (fx * ya * fz * s + fx * fy * fz * ya) / 8
            grad[:, a, 2] = (fx * fy * za * s + fx * fy * fz * za) / 8
        elif xa == 0:
            val[:, a] = (1 - x**2) * (1 + y * ya) * (1 + z * za) / 4
            grad[:, a, 0] = -2 * x * (1 + y * ya) * (1 + z * za) / 4
            grad[:, a, 1] = (1 - x**2) * ya * (1 + z * za) / 4
            grad[:, a, 2] = (1 - x**2) * (1 + y * ya) * za / 4
        elif ya == 0:
            val[:, a] = (1 + x * xa) * (1 - y**2) * (1 + z * za) / 4
            grad[:, a, 0] = xa * (1 - y**2) * (1 + z * za) / 4
            grad[:, a, 1] = (1 + x * xa) * (-2 * y) * (1 + z * za) / 4
            grad[:, a, 2] = (1 + x * xa) * (1 - y**2) * za / 4
        else:
            assert za == 0
            val[:, a] = (1 + x * xa) * (1 + y * ya) * (1 - z**2) / 4
            grad[:, a, 0] = xa * (1 + y * ya) * (1 - z**2) / 4
            grad[:, a, 1] = (1 + x * xa) * ya * (1 - z**2) / 4
            grad[:, a, 2] = (1 + x * xa) * (1 + y * ya) * (-2 * z) / 4
    return val, grad


def _lagrange27(xi: np.ndarray) -> np.ndarray:
    """Triquadratic Lagrange functions: products of 1-D quadratics on nodes -1, 0, 1."""
    nodes = np.vstack([_HEX20_NODES, _HEX27_EXTRA])

    def l1(t: np.ndarray, ta: float) -> np.ndarray:
        if ta == -1:
            return 0.5 * t * (t - 1)
        if ta == 1:
            return 0.5 * t * (t + 1)
        return 1 - t**2

    return np.column_stack(
        [l1(xi[:, 0], a[0]) * l1(xi[:, 1], a[1]) * l1(xi[:, 2], a[2]) for a in nodes]
    )


def test_reference_nodes_match_vtk_table() -> None:
    np.testing.assert_array_equal(HEX_REFERENCE_NODES["hexahedron20"], _HEX20_NODES)
    np.testing.assert_array_equal(
        HEX_REFERENCE_NODES["hexahedron27"], np.vstack([_HEX20_NODES, _HEX27_EXTRA])
    )


def test_hex20_matches_serendipity_formulas() -> None:
    xi = np.vstack([_random_points(50), _HEX20_NODES])
    val, grad = shape_functions("hexahedron20", xi)
    ref_val, ref_grad = _serendipity(xi)
    np.testing.assert_allclose(val, ref_val, atol=1e-13)
    np.testing.assert_allclose(grad, ref_grad, atol=1e-13)


def test_hex27_matches_lagrange_formulas() -> None:
    xi = _random_points(50, seed=1)
    val, _ = shape_functions("hexahedron27", xi)
    np.testing.assert_allclose(val, _lagrange27(xi), atol=1e-13)


@pytest.mark.parametrize("cell_type", CELL_TYPES)
def test_gradients_match_finite_differences(cell_type: str) -> None:
    xi = _random_points(20, seed=2)
    _, grad = shape_functions(cell_type, xi)
    eps = 1e-6
    for k in range(3):
        d = np.zeros(3)
        d[k] = eps
        vp, _ = shape_functions(cell_type, xi + d)
        vm, _ = shape_functions(cell_type, xi - d)
        np.testing.assert_allclose(grad[:, :, k], (vp - vm) / (2 * eps), atol=1e-8)


@pytest.mark.parametrize("cell_type", CELL_TYPES)
def test_kronecker_delta_at_nodes(cell_type: str) -> None:
    nodes = HEX_REFERENCE_NODES[cell_type]
    val, _ = shape_functions(cell_type, nodes)
    np.testing.assert_allclose(val, np.eye(len(nodes)), atol=1e-14)


@pytest.mark.parametrize("cell_type", CELL_TYPES)
def test_partition_of_unity(cell_type: str) -> None:
    val, grad = shape_functions(cell_type, _random_points(40, seed=3))
    np.testing.assert_allclose(val.sum(axis=1), 1.0, atol=1e-13)
    np.testing.assert_allclose(grad.sum(axis=1), 0.0, atol=1e-12)


@pytest.mark.parametrize("cell_type", CELL_TYPES)
def test_linear_field_reproduced(cell_type: str) -> None:
    """sum_a x_a N_a(xi) = xi and sum_a x_a grad N_a = I (isoparametric completeness)."""
    xi = _random_points(30, seed=4)
    nodes = HEX_REFERENCE_NODES[cell_type]
    val, grad = shape_functions(cell_type, xi)
    np.testing.assert_allclose(val @ nodes, xi, atol=1e-13)
    np.testing.assert_allclose(
        np.einsum("ai,mak->mik", nodes, grad), np.broadcast_to(np.eye(3), (30, 3, 3)), atol=1e-12
    )


def test_quadrature_point_counts() -> None:
    assert volume_basis("hexahedron20", 4).points.shape == (27, 3)
    assert volume_basis("hexahedron20", 3).points.shape == (8, 3)
    assert face_basis("hexahedron20", 4).points.shape == (9, 3)
    assert face_basis("hexahedron20", 3).points.shape == (4, 3)


def _poly_integral(exponents: list[tuple[float, int, int, int]]) -> float:
    def one(n: int) -> float:
        return 0.0 if n % 2 else 2.0 / (n + 1)

    return sum(c * one(i) * one(j) * one(k) for c, i, j, k in exponents)


def _poly_eval(exponents: list[tuple[float, int, int, int]], p: np.ndarray) -> np.ndarray:
    return sum(c * p[:, 0] ** i * p[:, 1] ** j * p[:, 2] ** k for c, i, j, k in exponents)


# A degree-5 polynomial whose exact integral over [-1, 1]^3 is nonzero.
_POLY5 = [
    (1.0, 0, 0, 0), (2.0, 4, 0, 0), (-1.5, 2, 2, 0), (0.7, 0, 4, 0), (3.0, 2, 0, 2),
    (1.1, 0, 0, 4), (0.3, 5, 0, 0), (0.9, 1, 2, 2), (-0.4, 0, 3, 2),
]  # fmt: skip


@pytest.mark.parametrize("cell_type", CELL_TYPES)
def test_volume_quadrature_exact_degree5(cell_type: str) -> None:
    b = volume_basis(cell_type, 4)
    assert np.all(np.abs(b.points) < 1)
    np.testing.assert_allclose(b.weights.sum(), 8.0, rtol=1e-14)
    exact = _poly_integral(_POLY5)
    np.testing.assert_allclose(b.weights @ _poly_eval(_POLY5, b.points), exact, rtol=1e-13)
    # the reduced (2x2x2) rule is exact for degree 3 only, so it misses the quartic terms
    r = volume_basis(cell_type, 3)
    assert abs(r.weights @ _poly_eval(_POLY5, r.points) - exact) > 1e-3


def test_face_quadrature() -> None:
    f = face_basis("hexahedron20", 4)
    np.testing.assert_array_equal(f.points[:, 2], -1.0)
    np.testing.assert_allclose(f.weights.sum(), 4.0, rtol=1e-14)
    # degree-5 polynomial in (xi, eta) on the face: int x^4 + x^2 y^2 + y^5 = 4/5 + 4/9 + 0
    g = f.points[:, 0] ** 4 + f.points[:, 0] ** 2 * f.points[:, 1] ** 2 + f.points[:, 1] ** 5
    np.testing.assert_allclose(f.weights @ g, 2 * 2 / 5 + 4 / 9, rtol=1e-13)
    # shape functions there are those of the volume element at (xi, eta, -1)
    val, grad = shape_functions("hexahedron20", f.points)
    np.testing.assert_array_equal(f.values, val)
    np.testing.assert_array_equal(f.grads, grad)
    # only the bottom-face nodes (0-3, 8-11) are nonzero on zeta = -1
    bottom = [0, 1, 2, 3, 8, 9, 10, 11]
    others = np.setdiff1d(np.arange(20), bottom)
    np.testing.assert_allclose(f.values[:, others], 0.0, atol=1e-14)
    np.testing.assert_allclose(f.values[:, bottom].sum(axis=1), 1.0, atol=1e-14)


@pytest.mark.parametrize("cell_type", CELL_TYPES)
@pytest.mark.parametrize("intorder", [3, 4])
def test_affine_element_volume(cell_type: str, intorder: int) -> None:
    rng = np.random.default_rng(5)
    A = np.eye(3) + 0.3 * rng.standard_normal((3, 3))
    if np.linalg.det(A) < 0:
        A[:, 0] *= -1
    c = rng.standard_normal(3)
    nodes = HEX_REFERENCE_NODES[cell_type] @ A.T + c
    # two cells with shuffled global numbering to exercise the connectivity indexing
    perm = rng.permutation(2 * len(nodes))
    points = np.empty((2 * len(nodes), 3))
    points[perm[: len(nodes)]] = nodes
    points[perm[len(nodes) :]] = 2.0 * nodes
    cells = np.vstack([perm[: len(nodes)], perm[len(nodes) :]])
    b = volume_basis(cell_type, intorder)
    J = jacobians(points, cells, b)
    assert J.shape == (2, len(b.weights), 3, 3)
    np.testing.assert_allclose(J[0], np.broadcast_to(A, J[0].shape), atol=1e-12)
    vol = np.linalg.det(J) @ b.weights
    np.testing.assert_allclose(vol, [8 * np.linalg.det(A), 64 * np.linalg.det(A)], rtol=1e-12)


def test_unknown_cell_type() -> None:
    with pytest.raises(ValueError):
        shape_functions("hexahedron8", np.zeros((1, 3)))
