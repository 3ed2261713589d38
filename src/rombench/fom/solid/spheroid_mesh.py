"""Quadratic hexahedral mesh of a hollow truncated prolate spheroid with an elliptical tear.

Geometry (mm, :class:`SpheroidGeometry`): surface coordinates (theta, z, s), s in [-1/2, 1/2]
through the wall, map to

    r(z, s) = b sqrt(1 - z^2 / a^2) + s t,     x = (r cos theta, r sin theta, z),

with z in [-c a, c a] (c = ``truncation``; proximal end z = -c a, distal end z = +c a).  The
tear is a through-hole centred at (theta, z) = (0, 0) bounded by the ellipse

    (b theta / (w / 2))^2 + (z / (L / 2))^2 = 1

in the metric plane (X, Z) = (b theta, z), swept radially through the wall.

Construction
------------
1. A periodic, structured quadratic quad mesh of the parameter strip theta in [-pi, pi) x
   z in [-c a, c a]: ``n_hoop = 2 round(pi b / h)`` cells around (rounded to an even number,
   a deviation from ``round(2 pi b / h)`` that only matters when that is odd, so that theta = 0
   is a node line and the tear tips are vertices) and ``n_axial = round(S / h)`` cells along,
   S the meridian arc length of the mid-surface s = 0; the node rows sit at equal arc length
   of that meridian (made exactly symmetric about z = 0; the end rows are exactly at
   z = -/+ c a).  Mid-edge and cell-centre nodes sit at the parameter mid-point (theta, z) of
   their edge / cell.
2. Around the tear, a rectangular patch of grid cells, symmetric about (0, 0), is removed:
   the smallest patch leaving at least 0.85 grid spacing of material between the ellipse and
   the patch edge in the hoop and in the axial direction.  It is replaced by an O-grid of
   ``K`` rings of quads between the patch boundary (its existing nodes, vertices and mid-edge
   nodes) and the ellipse.  In the metric plane, the ellipse vertex matched to a rectangle
   vertex (X, Z) is (A cos phi, B sin phi) with the normalised angle
   phi = atan2(Z / H_z, X / H_x) (H the patch half-sizes, A = w/2, B = L/2), so the patch
   corners go to phi = 45 deg + k 90 deg and the tear tips (X = 0) are vertices; ellipse
   mid-edge nodes are ON the ellipse at the mid angle.  With the "spoke" parameter
   u (node index along the perimeter, half-integers for mid-edge nodes) and the ring
   parameter v in [0, 1] (0 rectangle, 1 ellipse), every O-grid node is at the transfinite
   blend (1 - v) R(u) + v E(u), with ring levels v_k = k / (2 K), so O-grid mid-edge and
   centre nodes are at mid-parameters (u, v) of their edge / cell.  ``K`` is the rounded mean
   spoke length over the grid spacing (at least 1).  A patch of M_h x M_a cells gives
   P = 2 (M_h + M_a) ellipse vertices and P ellipse mid-edge nodes per node level, i.e.
   (n_layers + 1) 2P + n_layers P hole nodes for hexahedron20 and (2 n_layers + 1) 2P for
   hexahedron27.  (Arc-length matching instead of the normalised angle, and other ring
   counts, gave equal or lower minimum scaled Jacobians.)
3. Extrusion through the thickness in ``n_layers`` layers with node levels
   s = -1/2 + l / (2 n_layers), every node placed by the exact surface map above.  In every
   hexahedron the local (xi, eta, zeta) directions are (hoop-like, axial-like, radial
   outward): the bottom face zeta = -1 is on the inner side of its layer, so the luminal
   surface is the bottom face of every cell with ``layer == 0``.  The 2-D quads are
   counter-clockwise in (theta, z) and e_theta x e_z = e_r, hence det J > 0.

Mesh sizes (``hexahedron20``, one layer; the paper's mesh at h = 1 has 576 elements, 3419
nodes, 10257 DOFs):

=====  ========  =====  =====  ==============
h      elements  nodes  DOFs   min scaled |J|
=====  ========  =====  =====  ==============
2.0    128       1013   3039   0.486
1.8    160       1242   3726   0.659
1.6    196       1509   4527   0.552
1.4    256       1939   5817   0.644
1.2    352       2631   7893   0.660
1.0    492       3636   10908  0.648
=====  ========  =====  =====  ==============

At h = 1 that is -15 % elements, +6 % nodes and DOFs relative to the paper.  The scaled
Jacobian det J / (|J e_1| |J e_2| |J e_3|) is the minimum over the nodes and the 8- and
27-point Gauss points of all cells; the worst cells sit at the corners of the O-grid patch.
The quadrature volume of the h = 1 mesh is within 1e-5 of the exact wall volume.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = [
    "SpheroidGeometry",
    "SpheroidMesh",
    "mid_radius",
    "spheroid_mesh",
    "surface_coordinates",
    "surface_map",
]

_VERTEX, _EDGE, _CENTRE = 0, 1, 2
# margin between the ellipse and the O-grid patch boundary, in grid spacings
_PATCH_MARGIN = 0.85


@dataclass(frozen=True)
class SpheroidGeometry:
    """Dimensions (mm) of the truncated hollow prolate spheroid with an elliptical tear."""

    axial_semi_axis: float = 10.0  # a (along z)
    equatorial_semi_axis: float = 4.5  # b
    wall_thickness: float = 0.6  # t, measured radially
    truncation: float = 0.8  # the tube spans z in [-0.8 a, +0.8 a]
    tear_length: float = 5.0  # axial length of the elliptical tear
    tear_width: float = 1.08  # hoop width of the tear at mid-span; 0 -> no tear

    @property
    def z_end(self) -> float:
        """z of the distal end plane (the proximal one is at -z_end)."""
        return self.truncation * self.axial_semi_axis


@dataclass(frozen=True)
class SpheroidMesh:
    """Hexahedral mesh of the torn spheroid wall (VTK node order, see ``hexahedra``)."""

    points: np.ndarray  # (n_points, 3) float64, each point used by some cell
    cells: np.ndarray  # (n_cells, 20 or 27) int64, VTK order, positive Jacobian
    cell_type: str  # "hexahedron20" | "hexahedron27"
    region: np.ndarray  # (n_cells,) 0 proximal, 1 mid, 2 distal third along z (cell centre z)
    layer: np.ndarray  # (n_cells,) 0 is the innermost layer through the thickness
    proximal_nodes: np.ndarray  # nodes on z = -truncation * a
    distal_nodes: np.ndarray  # nodes on z = +truncation * a
    hole_nodes: np.ndarray  # nodes on the tear boundary
    geometry: SpheroidGeometry
    h: float


# ----------------------------------------------------------------------------- surface map


def mid_radius(z: np.ndarray, geometry: SpheroidGeometry) -> np.ndarray:
    """Mid-surface radius b sqrt(1 - z^2 / a^2)."""
    a, b = geometry.axial_semi_axis, geometry.equatorial_semi_axis
    return b * np.sqrt(1.0 - (np.asarray(z, dtype=float) / a) ** 2)


def surface_map(params: np.ndarray, geometry: SpheroidGeometry) -> np.ndarray:
    """Map surface coordinates (theta, z, s) (n, 3) to points (r cos theta, r sin theta, z)."""
    theta, z, s = np.asarray(params, dtype=float).T
    r = mid_radius(z, geometry) + s * geometry.wall_thickness
    return np.column_stack([r * np.cos(theta), r * np.sin(theta), z])


def surface_coordinates(points: np.ndarray, geometry: SpheroidGeometry) -> np.ndarray:
    """Inverse of the surface map: (theta in (-pi, pi], z, s) of each point, shape (n, 3)."""
    x, y, z = np.asarray(points, dtype=float).T
    theta = np.arctan2(y, x)
    theta = np.where(theta <= -np.pi, theta + 2.0 * np.pi, theta)  # (-pi, pi]
    s = (np.hypot(x, y) - mid_radius(z, geometry)) / geometry.wall_thickness
    return np.column_stack([theta, z, s])


def _meridian_arc(geometry: SpheroidGeometry, n: int = 8001) -> tuple[np.ndarray, np.ndarray]:
    """Samples z and cumulative arc length of the mid-surface meridian r = mid_radius(z).

    ds/dz = sqrt(1 + r'(z)^2), r'(z) = -b z / (a^2 sqrt(1 - z^2/a^2)); trapezoidal rule.
    """
    a, b, ze = geometry.axial_semi_axis, geometry.equatorial_semi_axis, geometry.z_end
    z = np.linspace(-ze, ze, n)
    drdz = -b * z / (a * a * np.sqrt(1.0 - (z / a) ** 2))
    f = np.sqrt(1.0 + drdz**2)
    arc = np.concatenate([[0.0], np.cumsum(0.5 * (f[1:] + f[:-1]) * np.diff(z))])
    return z, arc


def _meridian_rows(n_axial: int, geometry: SpheroidGeometry) -> np.ndarray:
    """z of n_axial + 1 rows at equal arc length of the mid-surface meridian."""
    z, arc = _meridian_arc(geometry)
    rows = np.interp(np.linspace(0.0, arc[-1], n_axial + 1), arc, z)
    rows = 0.5 * (rows - rows[::-1])  # exactly antisymmetric about z = 0
    rows[0], rows[-1] = -geometry.z_end, geometry.z_end
    return rows


# ----------------------------------------------------------------------------- 2-D mesh


@dataclass
class _QuadMesh:
    """Quadratic quad mesh of the (theta, z) strip, 9 nodes per cell (centre last).

    cells[:, :4] corners counter-clockwise in (theta, z), then mid-edges (01, 12, 23, 30),
    then the centre; ``kind`` is _VERTEX / _EDGE / _CENTRE per node.
    """

    theta: np.ndarray
    z: np.ndarray
    kind: np.ndarray
    cells: np.ndarray
    hole: np.ndarray  # nodes on the ellipse


def _patch_half_count(spacing: float, half_size: float, centred_on_node: bool) -> int:
    """Half the number of cells of a symmetric patch leaving the required margin.

    Returns m such that the patch spans 2 m cells (centred on a node line) or 2 m + 1 cells
    (centred on a cell), with (patch half-width - half_size) >= margin * spacing.
    """
    m = 0
    while True:
        half_width = (m if centred_on_node else m + 0.5) * spacing
        if half_width - half_size >= _PATCH_MARGIN * spacing:
            return m
        m += 1


def _ellipse_angles(rect: np.ndarray, half_x: float, half_z: float) -> np.ndarray:
    """Normalised angles phi = atan2(Z / H_z, X / H_x) of perimeter vertices, increasing."""
    phi = np.unwrap(np.arctan2(rect[:, 1] / half_z, rect[:, 0] / half_x))
    if np.any(np.diff(phi) <= 0) or phi[-1] - phi[0] >= 2 * np.pi:
        raise RuntimeError("O-grid: perimeter angles are not strictly increasing")
    return phi


def _grid_params(n_hoop: int, rows: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(theta, z) on the doubled lattice I in [0, 2 n_hoop), J in [0, 2 n_axial]."""
    theta = -np.pi + np.arange(2 * n_hoop) * (np.pi / n_hoop)
    z = np.empty(2 * len(rows) - 1)
    z[0::2] = rows
    z[1::2] = 0.5 * (rows[1:] + rows[:-1])
    return theta, z


def _lattice_kind(big_i: np.ndarray, big_j: np.ndarray) -> np.ndarray:
    return (big_i % 2) + (big_j % 2)


def _quad_mesh(h: float, geometry: SpheroidGeometry) -> _QuadMesh:
    b = geometry.equatorial_semi_axis
    n_hoop = max(4, 2 * round(np.pi * b / h))
    length = float(_meridian_arc(geometry)[1][-1])
    n_axial = max(1, round(length / h))
    rows = _meridian_rows(n_axial, geometry)
    lat_theta, lat_z = _grid_params(n_hoop, rows)
    n_i, n_j = 2 * n_hoop, 2 * n_axial + 1

    keep = np.ones((n_hoop, n_axial), dtype=bool)
    torn = geometry.tear_width > 0
    if torn:
        half_a, half_b = 0.5 * geometry.tear_width, 0.5 * geometry.tear_length
        dx = 2 * np.pi * b / n_hoop
        ds = length / n_axial
        mh = _patch_half_count(dx, half_a, centred_on_node=True)
        i0, i1 = n_hoop // 2 - mh, n_hoop // 2 + mh
        if n_axial % 2 == 0:
            ma = _patch_half_count(ds, half_b, centred_on_node=True)
            j0, j1 = n_axial // 2 - ma, n_axial // 2 + ma
        else:
            ma = _patch_half_count(ds, half_b, centred_on_node=False)
            j0, j1 = n_axial // 2 - ma, n_axial // 2 + ma + 1
        if i1 - i0 >= n_hoop - 1 or j0 < 1 or j1 > n_axial - 1:
            raise ValueError("tear (plus margin) does not fit into the tube at this h")
        keep[i0:i1, j0:j1] = False

    # grid cells as doubled-lattice index blocks
    ci, cj = np.nonzero(keep)
    off_i = np.array([0, 2, 2, 0, 1, 2, 1, 0, 1])
    off_j = np.array([0, 0, 2, 2, 0, 1, 2, 1, 1])
    cell_i = (2 * ci[:, None] + off_i) % n_i
    cell_j = 2 * cj[:, None] + off_j
    used = np.zeros((n_i, n_j), dtype=bool)
    used[cell_i, cell_j] = True
    lat_id = np.full((n_i, n_j), -1, dtype=np.int64)
    lat_id[used] = np.arange(np.count_nonzero(used))
    big_i, big_j = np.nonzero(used)  # same (row-major) order as the ids
    theta = lat_theta[big_i]
    z = lat_z[big_j]
    kind = _lattice_kind(big_i, big_j)
    cells = lat_id[cell_i, cell_j]
    hole = np.zeros(0, dtype=np.int64)

    if torn:
        og_theta, og_z, og_kind, og_cells, hole = _o_grid(
            lat_id, lat_theta, lat_z, (i0, i1, j0, j1), len(theta), h, geometry
        )
        theta = np.concatenate([theta, og_theta])
        z = np.concatenate([z, og_z])
        kind = np.concatenate([kind, og_kind])
        cells = np.vstack([cells, og_cells])
    return _QuadMesh(theta=theta, z=z, kind=kind, cells=cells, hole=hole)


def _perimeter(i0: int, i1: int, j0: int, j1: int) -> tuple[np.ndarray, np.ndarray]:
    """Doubled-lattice indices of the patch boundary, counter-clockwise from (i0, j0)."""
    a0, a1, b0, b1 = 2 * i0, 2 * i1, 2 * j0, 2 * j1
    bottom = [(i, b0) for i in range(a0, a1)]
    right = [(a1, j) for j in range(b0, b1)]
    top = [(i, b1) for i in range(a1, a0, -1)]
    left = [(a0, j) for j in range(b1, b0, -1)]
    ij = np.array(bottom + right + top + left)
    return ij[:, 0], ij[:, 1]


def _o_grid(
    lat_id: np.ndarray,
    lat_theta: np.ndarray,
    lat_z: np.ndarray,
    patch: tuple[int, int, int, int],
    first_id: int,
    h: float,
    geometry: SpheroidGeometry,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Rings of quadratic quads between the patch boundary and the tear ellipse.

    Returns (theta, z, kind) of the new nodes (ids from ``first_id``), the 9-node cells and
    the ids of the ellipse nodes.
    """
    b = geometry.equatorial_semi_axis
    half_a, half_b = 0.5 * geometry.tear_width, 0.5 * geometry.tear_length
    pi_, pj = _perimeter(*patch)
    n_u = len(pi_)  # 2 P perimeter nodes (vertices at even u)
    boundary_ids = lat_id[pi_, pj]
    if np.any(boundary_ids < 0):
        raise RuntimeError("O-grid: patch boundary node missing from the grid")
    # rectangle in the metric plane (X, Z) = (b theta, z); theta unwrapped around 0
    rect = np.column_stack([b * lat_theta[pi_], lat_z[pj]])
    half_x = 0.5 * (rect[:, 0].max() - rect[:, 0].min())
    half_z = 0.5 * (rect[:, 1].max() - rect[:, 1].min())
    phi_v = _ellipse_angles(rect[0::2], half_x, half_z)
    phi = np.empty(n_u)
    phi[0::2] = phi_v
    phi[1::2] = 0.5 * (phi_v + np.append(phi_v[1:], phi_v[0] + 2 * np.pi))
    ellipse = np.column_stack([half_a * np.cos(phi), half_b * np.sin(phi)])

    spoke = np.linalg.norm(rect[0::2] - ellipse[0::2], axis=1).mean()
    n_rings = max(1, round(spoke / h))
    v = np.arange(1, 2 * n_rings + 1) / (2 * n_rings)  # ring levels, rectangle (v=0) excluded
    xz = (1 - v[:, None, None]) * rect[None] + v[:, None, None] * ellipse[None]  # (2K, n_u, 2)
    ids = np.empty((2 * n_rings + 1, n_u), dtype=np.int64)
    ids[0] = boundary_ids
    ids[1:] = first_id + np.arange(2 * n_rings * n_u).reshape(2 * n_rings, n_u)
    # exact ellipse for the last level (avoid blending round-off)
    xz[-1] = ellipse
    u_idx = np.broadcast_to(np.arange(n_u), (2 * n_rings, n_u))
    k_idx = np.broadcast_to(np.arange(1, 2 * n_rings + 1)[:, None], (2 * n_rings, n_u))
    kind = _lattice_kind(u_idx, k_idx).ravel()

    uu, kk = np.meshgrid(np.arange(0, n_u, 2), np.arange(0, 2 * n_rings, 2), indexing="ij")
    uu, kk = uu.ravel(), kk.ravel()
    off_u = np.array([0, 2, 2, 0, 1, 2, 1, 0, 1])
    off_k = np.array([0, 0, 2, 2, 0, 1, 2, 1, 1])
    cells = ids[kk[:, None] + off_k, (uu[:, None] + off_u) % n_u]
    return (
        xz[..., 0].ravel() / b,
        xz[..., 1].ravel(),
        kind,
        cells,
        ids[-1].copy(),
    )


# ----------------------------------------------------------------------------- extrusion


def _extrude(
    quad: _QuadMesh, cell_type: str, n_layers: int, geometry: SpheroidGeometry
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Hexahedra from the quad mesh: returns points, cells, layer, node-id map (n2d, levels)."""
    n2d = len(quad.theta)
    n_levels = 2 * n_layers + 1
    exists = np.ones((n2d, n_levels), dtype=bool)
    if cell_type == "hexahedron20":
        exists[quad.kind == _CENTRE, :] = False
        exists[quad.kind == _EDGE, 1::2] = False
    node_id = np.full((n2d, n_levels), -1, dtype=np.int64)
    node_id[exists] = np.arange(np.count_nonzero(exists))
    n2, lev = np.nonzero(exists)
    s = -0.5 + lev / (2 * n_layers)
    points = surface_map(np.column_stack([quad.theta[n2], quad.z[n2], s]), geometry)

    q = quad.cells
    blocks = []
    layers = []
    for m in range(n_layers):
        lb, lm, lt = 2 * m, 2 * m + 1, 2 * m + 2
        cols = [
            node_id[q[:, :4], lb],
            node_id[q[:, :4], lt],
            node_id[q[:, 4:8], lb],
            node_id[q[:, 4:8], lt],
            node_id[q[:, :4], lm],
        ]
        if cell_type == "hexahedron27":
            # face centres xi=-1 (edge 30), xi=+1 (edge 12), eta=-1 (edge 01), eta=+1 (edge 23),
            # zeta=-1, zeta=+1, then the cell centre
            cols.append(node_id[q[:, [7, 5, 4, 6]], lm])
            cols.append(node_id[q[:, [8, 8, 8]], [lb, lt, lm]])
        blocks.append(np.hstack(cols))
        layers.append(np.full(len(q), m))
    cells = np.vstack(blocks).astype(np.int64)
    if np.any(cells < 0):
        raise RuntimeError("extrusion: missing node")
    return points, cells, np.concatenate(layers), node_id


def spheroid_mesh(
    h: float,
    geometry: SpheroidGeometry = SpheroidGeometry(),
    cell_type: str = "hexahedron20",
    n_layers: int = 1,
) -> SpheroidMesh:
    """Mesh of the torn spheroid wall with element size ``h`` (mm); see the module docstring."""
    if cell_type not in ("hexahedron20", "hexahedron27"):
        raise ValueError(f"cell_type must be hexahedron20 or hexahedron27, got {cell_type!r}")
    if h <= 0 or n_layers < 1:
        raise ValueError("need h > 0 and n_layers >= 1")
    quad = _quad_mesh(h, geometry)
    points, cells, layer, node_id = _extrude(quad, cell_type, n_layers, geometry)

    ze = geometry.z_end
    z_centre = points[cells[:, :8], 2].mean(axis=1)
    region = np.digitize(z_centre, [-ze / 3, ze / 3])

    def on_levels(nodes2d: np.ndarray) -> np.ndarray:
        ids = node_id[nodes2d].ravel()
        return np.sort(ids[ids >= 0])

    return SpheroidMesh(
        points=points,
        cells=cells,
        cell_type=cell_type,
        region=region.astype(np.int64),
        layer=layer.astype(np.int64),
        proximal_nodes=on_levels(np.nonzero(quad.z == -ze)[0]),
        distal_nodes=on_levels(np.nonzero(quad.z == ze)[0]),
        hole_nodes=on_levels(quad.hole),
        geometry=geometry,
        h=float(h),
    )
