"""Tests of the torn-spheroid hexahedral mesh against independent geometry computations."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import quad
from scipy.spatial import cKDTree

from rombench.fom.solid.hexahedra import (
    HEX_REFERENCE_NODES,
    jacobians,
    shape_functions,
    volume_basis,
)
from rombench.fom.solid.spheroid_mesh import (
    SpheroidGeometry,
    SpheroidMesh,
    spheroid_mesh,
    surface_coordinates,
)

GEOM = SpheroidGeometry()
H_VALUES = [2.0, 1.8, 1.6, 1.4, 1.2, 1.0]
EDGES = np.array(
    [
        [0, 1, 8], [1, 2, 9], [2, 3, 10], [3, 0, 11], [4, 5, 12], [5, 6, 13],
        [6, 7, 14], [7, 4, 15], [0, 4, 16], [1, 5, 17], [2, 6, 18], [3, 7, 19],
    ]
)  # fmt: skip


def _mid_radius(z: np.ndarray | float) -> np.ndarray:
    a, b = GEOM.axial_semi_axis, GEOM.equatorial_semi_axis
    return b * np.sqrt(1.0 - (np.asarray(z) / a) ** 2)


def _exact_tube_volume(g: SpheroidGeometry) -> float:
    """int pi (r_o^2 - r_i^2) dz over the truncated length."""
    a, b, t = g.axial_semi_axis, g.equatorial_semi_axis, g.wall_thickness

    def ring(z: float) -> float:
        rm = b * np.sqrt(1 - (z / a) ** 2)
        return np.pi * ((rm + t / 2) ** 2 - (rm - t / 2) ** 2)

    ze = g.truncation * a
    return quad(ring, -ze, ze, epsabs=1e-13, epsrel=1e-13)[0]


def _exact_tear_volume(g: SpheroidGeometry) -> float:
    """int over the ellipse in (theta, z) of (r_o^2 - r_i^2) / 2 dtheta dz."""
    a, b, t = g.axial_semi_axis, g.equatorial_semi_axis, g.wall_thickness
    half_w, half_l = g.tear_width / 2, g.tear_length / 2

    def strip(z: float) -> float:
        rm = b * np.sqrt(1 - (z / a) ** 2)
        theta_max = (half_w / b) * np.sqrt(1 - (z / half_l) ** 2)
        return 2 * theta_max * ((rm + t / 2) ** 2 - (rm - t / 2) ** 2) / 2

    return quad(strip, -half_l, half_l, epsabs=1e-13, epsrel=1e-13)[0]


def _mesh_volume(mesh: SpheroidMesh, intorder: int = 4) -> float:
    basis = volume_basis(mesh.cell_type, intorder)
    det = np.linalg.det(jacobians(mesh.points, mesh.cells, basis))
    return float(np.sum(det * basis.weights))


def _scaled_jacobian(mesh: SpheroidMesh) -> np.ndarray:
    """det J / product of column norms at the nodes and the 8- and 27-point Gauss points."""
    ct = mesh.cell_type
    xi = np.vstack(
        [HEX_REFERENCE_NODES[ct], volume_basis(ct, 3).points, volume_basis(ct, 4).points]
    )
    _, grads = shape_functions(ct, xi)
    J = np.einsum("eai,qak->eqik", mesh.points[mesh.cells], grads)
    return np.linalg.det(J) / np.prod(np.linalg.norm(J, axis=2), axis=-1)


def _ellipse_residual(points: np.ndarray, g: SpheroidGeometry) -> np.ndarray:
    sc = surface_coordinates(points, g)
    b = g.equatorial_semi_axis
    return (b * sc[:, 0] / (g.tear_width / 2)) ** 2 + (sc[:, 1] / (g.tear_length / 2)) ** 2 - 1


@pytest.fixture(scope="module")
def mesh_h1() -> SpheroidMesh:
    return spheroid_mesh(1.0)


@pytest.mark.parametrize("h", H_VALUES)
def test_positive_jacobian(h: float) -> None:
    mesh = spheroid_mesh(h)
    for intorder in (3, 4):
        det = np.linalg.det(
            jacobians(mesh.points, mesh.cells, volume_basis(mesh.cell_type, intorder))
        )
        assert det.min() > 0
    # quality: no degenerate (nearly flat) quadratic cells, e.g. at the tear tips
    assert _scaled_jacobian(mesh).min() > 0.4


@pytest.mark.parametrize(
    ("cell_type", "n_layers"), [("hexahedron27", 1), ("hexahedron20", 2), ("hexahedron27", 2)]
)
def test_positive_jacobian_variants(cell_type: str, n_layers: int) -> None:
    mesh = spheroid_mesh(1.0, cell_type=cell_type, n_layers=n_layers)
    assert mesh.cells.shape[1] == len(HEX_REFERENCE_NODES[cell_type])
    for intorder in (3, 4):
        det = np.linalg.det(jacobians(mesh.points, mesh.cells, volume_basis(cell_type, intorder)))
        assert det.min() > 0
    assert _scaled_jacobian(mesh).min() > 0.4
    assert set(np.unique(mesh.layer)) == set(range(n_layers))


def test_counts_close_to_paper(mesh_h1: SpheroidMesh) -> None:
    n_cells, n_nodes = mesh_h1.cells.shape[0], mesh_h1.points.shape[0]
    assert abs(n_cells / 576 - 1) < 0.25
    assert abs(n_nodes / 3419 - 1) < 0.25
    assert abs(3 * n_nodes / 10257 - 1) < 0.25
    assert mesh_h1.cells.shape[1] == 20 and mesh_h1.cells.dtype == np.int64


@pytest.mark.parametrize(("cell_type", "n_layers"), [("hexahedron20", 1), ("hexahedron27", 2)])
def test_points_on_the_surface_map(cell_type: str, n_layers: int) -> None:
    """Every node sits on r = b sqrt(1 - z^2/a^2) + s t with s on one of the node levels."""
    mesh = spheroid_mesh(1.0, cell_type=cell_type, n_layers=n_layers)
    x, y, z = mesh.points.T
    s = (np.hypot(x, y) - _mid_radius(z)) / GEOM.wall_thickness
    levels = -0.5 + np.arange(2 * n_layers + 1) / (2 * n_layers)
    assert np.abs(s[:, None] - levels[None, :]).min(axis=1).max() < 1e-12
    assert np.all(np.abs(z) <= GEOM.truncation * GEOM.axial_semi_axis)


@pytest.mark.parametrize(("cell_type", "n_layers"), [("hexahedron20", 1), ("hexahedron27", 2)])
def test_thickness_orientation(cell_type: str, n_layers: int) -> None:
    """zeta is the thickness direction: bottom face inner, top face outer, layer 0 innermost."""
    mesh = spheroid_mesh(1.2, cell_type=cell_type, n_layers=n_layers)
    s = surface_coordinates(mesh.points, GEOM)[:, 2]
    sc = s[mesh.cells]
    ds = 1.0 / n_layers
    expected_bottom = -0.5 + mesh.layer * ds
    bottom, top = [0, 1, 2, 3, 8, 9, 10, 11], [4, 5, 6, 7, 12, 13, 14, 15]
    np.testing.assert_allclose(sc[:, bottom] - expected_bottom[:, None], 0, atol=1e-12)
    np.testing.assert_allclose(sc[:, top] - (expected_bottom + ds)[:, None], 0, atol=1e-12)
    np.testing.assert_allclose(sc[:, 16:20] - (expected_bottom + ds / 2)[:, None], 0, atol=1e-12)
    if cell_type == "hexahedron27":
        np.testing.assert_allclose(sc[:, 24] - expected_bottom, 0, atol=1e-12)
        np.testing.assert_allclose(sc[:, 25] - (expected_bottom + ds), 0, atol=1e-12)
        np.testing.assert_allclose(
            sc[:, [20, 21, 22, 23, 26]] - (expected_bottom + ds / 2)[:, None], 0, atol=1e-12
        )
    # the zeta column of J points radially outward
    J = jacobians(mesh.points, mesh.cells, volume_basis(cell_type, 4))
    xq = np.einsum("qa,eai->eqi", volume_basis(cell_type, 4).values, mesh.points[mesh.cells])
    e_r = xq[..., :2] / np.linalg.norm(xq[..., :2], axis=-1, keepdims=True)
    assert np.min(np.sum(J[..., :2, 2] * e_r, axis=-1)) > 0


def _wrap(angle: np.ndarray) -> np.ndarray:
    return (angle + np.pi) % (2 * np.pi) - np.pi


def test_mid_edge_nodes_at_mid_parameter(mesh_h1: SpheroidMesh) -> None:
    """Outside the tear patch every mid-edge node is at the (theta, z, s) mid-point of its edge,
    which differs from the 3-D straight-line mid-point on the curved wall."""
    sc = surface_coordinates(mesh_h1.points, GEOM)[mesh_h1.cells]  # (ne, 20, 3)
    far = np.all(np.abs(sc[:, :, 1]) > 5.0, axis=1) | np.all(np.abs(sc[:, :, 0]) > 1.0, axis=1)
    assert far.sum() > 0.7 * len(far)
    c = sc[far]
    p0, p1, pm = c[:, EDGES[:, 0]], c[:, EDGES[:, 1]], c[:, EDGES[:, 2]]
    dtheta = _wrap(p1[..., 0] - p0[..., 0])
    np.testing.assert_allclose(_wrap(pm[..., 0] - p0[..., 0] - dtheta / 2), 0, atol=1e-12)
    np.testing.assert_allclose(pm[..., 1:], 0.5 * (p0[..., 1:] + p1[..., 1:]), atol=1e-12)
    # thickness edges (16-19) everywhere: same (theta, z), mean s
    ends = sc[:, :8]
    np.testing.assert_allclose(_wrap(sc[:, 16:20, 0] - ends[:, :4, 0]), 0, atol=1e-12)
    np.testing.assert_allclose(sc[:, 16:20, 1], ends[:, :4, 1], atol=1e-12)
    np.testing.assert_allclose(sc[:, 16:20, 2], 0.5 * (ends[:, :4, 2] + ends[:, 4:, 2]), atol=1e-12)
    # and they are not at the straight 3-D mid-points of the hoop edges (curved geometry)
    x = mesh_h1.points[mesh_h1.cells[far]]
    chord_mid = 0.5 * (x[:, 0] + x[:, 1])
    assert np.linalg.norm(x[:, 8] - chord_mid, axis=1).min() > 1e-3


def test_hole_nodes_on_ellipse(mesh_h1: SpheroidMesh) -> None:
    res = _ellipse_residual(mesh_h1.points, GEOM)
    assert np.abs(res[mesh_h1.hole_nodes]).max() < 1e-12
    others = np.setdiff1d(np.arange(len(res)), mesh_h1.hole_nodes)
    assert res[others].min() > 1e-3  # every other node is outside the hole
    # mid-edge nodes of the hole edges sit at the mid ellipse angle of their end nodes
    sc = surface_coordinates(mesh_h1.points, GEOM)
    b = GEOM.equatorial_semi_axis
    phi = np.arctan2(sc[:, 1] / (GEOM.tear_length / 2), b * sc[:, 0] / (GEOM.tear_width / 2))
    on_hole = np.isin(mesh_h1.cells, mesh_h1.hole_nodes)
    n_checked = 0
    for i0, i1, im in EDGES[:8]:  # hoop/axial-like edges of the bottom and top faces
        sel = on_hole[:, i0] & on_hole[:, i1]
        p0, p1, pm = (phi[mesh_h1.cells[sel, k]] for k in (i0, i1, im))
        np.testing.assert_allclose(_wrap(pm - p0 - _wrap(p1 - p0) / 2), 0, atol=1e-12)
        n_checked += int(sel.sum())
    assert n_checked == 2 * _expected_ellipse_vertices(1.0, GEOM)
    # quadrature points too: no material inside the ellipse
    xq = np.einsum(
        "qa,eai->eqi", volume_basis("hexahedron20", 4).values, mesh_h1.points[mesh_h1.cells]
    )
    assert _ellipse_residual(xq.reshape(-1, 3), GEOM).min() > 0


def _meridian_length(g: SpheroidGeometry) -> float:
    a, b, ze = g.axial_semi_axis, g.equatorial_semi_axis, g.truncation * g.axial_semi_axis
    return quad(lambda z: np.sqrt(1 + (b * z / (a * a * np.sqrt(1 - (z / a) ** 2))) ** 2), -ze, ze)[
        0
    ]


def _expected_ellipse_vertices(h: float, g: SpheroidGeometry) -> int:
    """P = 2 (M_h + M_a) from the patch rule documented in spheroid_mesh."""
    b = g.equatorial_semi_axis
    n_hoop = 2 * round(np.pi * b / h)
    length = _meridian_length(g)
    n_axial = round(length / h)
    dx, ds = 2 * np.pi * b / n_hoop, length / n_axial
    m_h = next(2 * m for m in range(1, 100) if m * dx - g.tear_width / 2 >= 0.85 * dx)
    m_a = next(
        n
        for n in range(1, 100)
        if n % 2 == n_axial % 2 and n / 2 * ds - g.tear_length / 2 >= 0.85 * ds
    )
    return 2 * (m_h + m_a)


@pytest.mark.parametrize("h", [2.0, 1.4, 1.0])
@pytest.mark.parametrize(
    ("cell_type", "n_layers"), [("hexahedron20", 1), ("hexahedron20", 2), ("hexahedron27", 1)]
)
def test_hole_node_count(h: float, cell_type: str, n_layers: int) -> None:
    mesh = spheroid_mesh(h, cell_type=cell_type, n_layers=n_layers)
    p = _expected_ellipse_vertices(h, GEOM)
    s = surface_coordinates(mesh.points[mesh.hole_nodes], GEOM)[:, 2]
    levels = -0.5 + np.arange(2 * n_layers + 1) / (2 * n_layers)
    per_level = [int(np.sum(np.abs(s - lv) < 1e-12)) for lv in levels]
    if cell_type == "hexahedron20":
        expected = [2 * p if k % 2 == 0 else p for k in range(len(levels))]
    else:
        expected = [2 * p] * len(levels)
    assert per_level == expected
    # topology: the hole wall consists of P lateral cell faces per layer, made of hole nodes only
    lateral = [[0, 1, 5, 4], [1, 2, 6, 5], [2, 3, 7, 6], [3, 0, 4, 7]]
    on_hole = np.isin(mesh.cells[:, :8], mesh.hole_nodes)
    n_faces = sum(int(np.all(on_hole[:, f], axis=1).sum()) for f in lateral)
    assert n_faces == p * n_layers


def test_end_nodes(mesh_h1: SpheroidMesh) -> None:
    ze = GEOM.truncation * GEOM.axial_semi_axis
    z = mesh_h1.points[:, 2]
    assert np.all(z[mesh_h1.proximal_nodes] == -ze)
    assert np.all(z[mesh_h1.distal_nodes] == ze)
    np.testing.assert_array_equal(mesh_h1.proximal_nodes, np.nonzero(np.abs(z + ze) < 1e-9)[0])
    np.testing.assert_array_equal(mesh_h1.distal_nodes, np.nonzero(np.abs(z - ze) < 1e-9)[0])
    n_hoop = 2 * round(np.pi * GEOM.equatorial_semi_axis / 1.0)
    # end row: n_hoop vertices + n_hoop mid-edges on the two faces, n_hoop on mid-thickness
    assert len(mesh_h1.proximal_nodes) == len(mesh_h1.distal_nodes) == 5 * n_hoop


@pytest.mark.parametrize(("cell_type", "n_layers"), [("hexahedron20", 1), ("hexahedron27", 2)])
def test_no_duplicate_and_no_unused_points(cell_type: str, n_layers: int) -> None:
    mesh = spheroid_mesh(1.0, cell_type=cell_type, n_layers=n_layers)
    assert mesh.points.dtype == np.float64
    assert not cKDTree(mesh.points).query_pairs(1e-9)
    np.testing.assert_array_equal(np.unique(mesh.cells), np.arange(len(mesh.points)))
    # every cell has distinct nodes
    srt = np.sort(mesh.cells, axis=1)
    assert np.all(np.diff(srt, axis=1) > 0)


def test_regions(mesh_h1: SpheroidMesh) -> None:
    ze = GEOM.truncation * GEOM.axial_semi_axis
    zc = mesh_h1.points[mesh_h1.cells[:, :8], 2].mean(axis=1)
    expected = np.where(zc < -ze / 3, 0, np.where(zc < ze / 3, 1, 2))
    np.testing.assert_array_equal(mesh_h1.region, expected)
    counts = np.bincount(mesh_h1.region, minlength=3)
    assert np.all(counts > 0) and len(counts) == 3
    assert counts[0] == counts[2]  # the mesh is symmetric about z = 0


@pytest.mark.parametrize(("h", "cell_type", "n_layers", "rtol"), [
    (1.0, "hexahedron20", 1, 2e-5),
    (1.0, "hexahedron27", 1, 2e-5),
    (1.0, "hexahedron20", 2, 2e-5),
    (2.0, "hexahedron20", 1, 2e-4),
])  # fmt: skip
def test_volume_matches_exact_wall_volume(
    h: float, cell_type: str, n_layers: int, rtol: float
) -> None:
    mesh = spheroid_mesh(h, cell_type=cell_type, n_layers=n_layers)
    exact = _exact_tube_volume(GEOM) - _exact_tear_volume(GEOM)
    np.testing.assert_allclose(_mesh_volume(mesh), exact, rtol=rtol)


def test_tube_without_tear() -> None:
    g = SpheroidGeometry(tear_width=0.0)
    mesh = spheroid_mesh(1.0, g)
    assert mesh.hole_nodes.size == 0
    n_hoop = 2 * round(np.pi * g.equatorial_semi_axis)
    n_axial = round(_meridian_length(g))
    assert mesh.cells.shape[0] == n_hoop * n_axial
    # structured tube: 3 Nv + 2 Ne nodes with Nv = n_hoop (n_axial + 1), Ne = Nv + n_hoop n_axial
    nv = n_hoop * (n_axial + 1)
    assert mesh.points.shape[0] == 3 * nv + 2 * (nv + n_hoop * n_axial)
    assert not cKDTree(mesh.points).query_pairs(1e-9)
    np.testing.assert_allclose(_mesh_volume(mesh), _exact_tube_volume(g), rtol=3e-5)
    torn = spheroid_mesh(1.0)
    # the torn mesh is smaller by the tear volume, to the same accuracy
    np.testing.assert_allclose(
        _mesh_volume(mesh) - _mesh_volume(torn), _exact_tear_volume(GEOM), rtol=5e-3
    )


def test_surface_coordinates_inverts_the_map() -> None:
    rng = np.random.default_rng(0)
    theta = rng.uniform(-np.pi + 1e-9, np.pi, 50)
    z = rng.uniform(-8, 8, 50)
    s = rng.uniform(-0.5, 0.5, 50)
    r = _mid_radius(z) + s * GEOM.wall_thickness
    pts = np.column_stack([r * np.cos(theta), r * np.sin(theta), z])
    np.testing.assert_allclose(
        surface_coordinates(pts, GEOM), np.column_stack([theta, z, s]), atol=1e-12
    )
    # theta range (-pi, pi]: a point on the negative x axis gets +pi
    back = surface_coordinates(np.array([[-4.5, -0.0, 0.0]]), GEOM)
    assert back[0, 0] == np.pi
