"""Combined finite-discrete element solid (FEMDEM, [NIROM] sec. 2.4 and Algorithm 1).

The solid is a mesh of linear triangles whose nodes are *not* shared: each triangle has its
own three nodes, and every interior edge of the original mesh carries a 4-noded joint
element that ties the two copies of the edge together (Munjiza's combined single and
smeared crack model). Before failure the joints are stiff penalty springs, so the body
behaves as a continuum; a joint whose damage reaches 1 breaks, and the edge becomes two free
surfaces that meet, like any fragments, through the fragment contact (:func:`contact`, the
exact gradient of one penalty potential, with a dashpot).

- Triangles: plane strain, compressible neo-Hookean (Lame constants of E and nu), so that
  rigid rotations of fragments carry no stress and a crushed triangle stiffens (St.
  Venant-Kirchhoff softens in compression and let boundary triangles of the blast
  invert); in the small-strain limit the
  nodal forces are ``-K u`` with K the linear-elastic stiffness (checked against
  scikit-fem's in the tests). Lumped mass ``rho A / 3`` per node.
- Joints: opening ``o`` and sliding ``s`` of the two edge copies at the edge's end points,
  normal stress (docs/study.md appendix; Munjiza, "The combined finite-discrete element
  method", 2004, ch. 7) ``sigma = 2 o f_t / o_p`` for ``o < 0`` (contact penalty),
  ``(2 o/o_p - (o/o_p)^2) z f_t`` for ``o <= o_p``, ``z f_t`` beyond, with
  ``o_p = 2 h f_t / p``; shear the same with ``s``, ``s_p = 2 h f_s / p`` and the
  Mohr-Coulomb shear strength ``f_s = c - sigma tan(phi)`` for ``sigma < 0`` and ``c``
  otherwise ([NIROM] eq. 12, with the tension cut-off ``sigma <= f_t`` built into the
  normal law); damage ``D = sqrt(<(o - o_p)/o_t>^2 + <(|s| - s_p)/s_t>^2)``, irreversible,
  softening factor ``z(D)`` with ``a = 0.63, b = 1.8, c = 6``.
- Softening lengths: ``published`` uses ``o_t = max(2 o_p, 3 G_f / f_t)`` (and ``s_t`` alike)
  as written, whose softening branch dissipates ``3 * 0.3863 = 1.159 G_f`` per unit crack
  length; ``calibrated`` (our default) uses ``G_f / (f_t int_0^1 z)`` so that it dissipates
  exactly ``G_f`` (both floored at ``2 o_p``).
- Time: explicit central differences (velocities at half steps).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rombench.errors import SolidStateError
from rombench.fom.fdem.laws import (
    CONTACT_DAMPING,
    JointLaw,
    joint_state,
)


@dataclass(frozen=True)
class SolidMaterial:
    """Linear-elastic constants of the triangles (plane strain), their density, and the
    element damping (:func:`damping_forces`): ``damping_ratio`` of the critical damping of
    an element of size ``damping_length`` (m; ``None``: of each element's own size)."""

    density: float
    youngs_modulus: float
    poisson_ratio: float = 0.25
    damping_ratio: float = 0.0
    damping_length: float | None = None

    def __post_init__(self) -> None:
        if not (self.density > 0 and self.youngs_modulus > 0 and -1 < self.poisson_ratio < 0.5):
            raise ValueError(f"invalid solid material {self}")
        if not 0.0 <= self.damping_ratio <= 1.0:
            raise ValueError(f"damping_ratio must be in [0, 1], got {self.damping_ratio}")
        if self.damping_length is not None and not self.damping_length > 0:
            raise ValueError(f"damping_length must be > 0 or None, got {self.damping_length}")

    @property
    def lame(self) -> tuple[float, float]:
        E, nu = self.youngs_modulus, self.poisson_ratio
        return E * nu / ((1 + nu) * (1 - 2 * nu)), E / (2 * (1 + nu))

    @property
    def p_wave_speed(self) -> float:
        lam, mu = self.lame
        return float(np.sqrt((lam + 2 * mu) / self.density))


# ----------------------------------------------------------------------------- meshes


@dataclass(frozen=True)
class TriMesh:
    """A conforming triangle mesh: points (n, 2) and counter-clockwise triangles (nt, 3)."""

    points: np.ndarray
    triangles: np.ndarray

    def __post_init__(self) -> None:
        area = triangle_areas(self.points, self.triangles)
        if np.any(area <= 0):
            raise ValueError(f"{int(np.sum(area <= 0))} triangles are degenerate or clockwise")


def triangle_areas(points: np.ndarray, triangles: np.ndarray) -> np.ndarray:
    p = points[triangles]
    d1, d2 = p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]
    return 0.5 * (d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0])


def counter_clockwise(points: np.ndarray, triangles: np.ndarray) -> np.ndarray:
    """``triangles`` with the clockwise ones reordered to run counter-clockwise."""
    out = triangles.copy()
    cw = triangle_areas(points, triangles) < 0
    out[cw] = out[cw][:, [0, 2, 1]]
    return out


def rectangle_mesh(x0: float, x1: float, y0: float, y1: float, nx: int, ny: int) -> TriMesh:
    """Structured triangulation of a rectangle, diagonals alternating (no bias)."""
    x, y = np.linspace(x0, x1, nx + 1), np.linspace(y0, y1, ny + 1)
    P = np.stack(np.meshgrid(x, y), -1).reshape(-1, 2)
    idx = np.arange((nx + 1) * (ny + 1)).reshape(ny + 1, nx + 1)
    tris = []
    for j in range(ny):
        for i in range(nx):
            a, b, c, d = idx[j, i], idx[j, i + 1], idx[j + 1, i + 1], idx[j + 1, i]
            tris += [[a, b, c], [a, c, d]] if (i + j) % 2 == 0 else [[a, b, d], [b, c, d]]
    return TriMesh(P, np.array(tris))


def square_with_hole_mesh(
    half_width: float,
    radius: float,
    n_around: int,
    n_radial: int,
    centre: tuple[float, float] = (0.0, 0.0),
) -> TriMesh:
    """O-grid triangulation of a square ``[-w, w]^2`` with a central circular hole.

    Rings blend linearly from the circle to the square at the same polar angle; the radial
    spacing grows geometrically so that cells stay near square.
    """
    if n_around % 4:
        raise ValueError("n_around must be a multiple of 4 (corners on grid lines)")
    theta = 2 * np.pi * np.arange(n_around) / n_around
    circle = radius * np.stack([np.cos(theta), np.sin(theta)], -1)
    c, s = np.cos(theta), np.sin(theta)
    square = half_width * np.stack([c, s], -1) / np.maximum(np.abs(c), np.abs(s))[:, None]
    ratio = (np.linalg.norm(square, axis=1).mean() / radius) ** (1.0 / n_radial)
    t = (ratio ** np.arange(n_radial + 1) - 1.0) / (ratio**n_radial - 1.0)
    P = (circle[None] * (1 - t)[:, None, None] + square[None] * t[:, None, None]).reshape(-1, 2)
    idx = np.arange((n_radial + 1) * n_around).reshape(n_radial + 1, n_around)
    tris = []
    for j in range(n_radial):
        for i in range(n_around):
            k = (i + 1) % n_around
            a, b, cc, d = idx[j, i], idx[j, k], idx[j + 1, k], idx[j + 1, i]
            tris += [[a, b, cc], [a, cc, d]] if (i + j) % 2 == 0 else [[a, b, d], [b, cc, d]]
    return TriMesh(P + np.asarray(centre), counter_clockwise(P, np.array(tris)))


def interior_edges(triangles: np.ndarray) -> np.ndarray:
    """Edges shared by two triangles: rows ``(t1, e1, t2, e2)``, ``e`` the local edge
    (edge ``e`` joins local nodes ``e`` and ``(e + 1) % 3``)."""
    nt = triangles.shape[0]
    a = triangles
    b = np.roll(triangles, -1, axis=1)
    key = np.sort(np.stack([a, b], -1), axis=-1).reshape(-1, 2)
    owner = np.repeat(np.arange(nt), 3)
    local = np.tile(np.arange(3), nt)
    order = np.lexsort((key[:, 1], key[:, 0]))
    k = key[order]
    same = np.all(k[1:] == k[:-1], axis=1)
    i = np.flatnonzero(same)
    first, second = order[i], order[i + 1]
    return np.stack([owner[first], local[first], owner[second], local[second]], 1)


# ----------------------------------------------------------------------------- the solid


@dataclass
class FDEMSolid:
    """State and precomputed geometry of a FEMDEM solid (exploded triangles + joints)."""

    X: np.ndarray  # (3 nt, 2) reference positions of the exploded nodes
    x: np.ndarray  # current positions
    v: np.ndarray  # velocities (at x: :func:`step`)
    mass: np.ndarray  # (3 nt,) lumped nodal mass
    fixed: np.ndarray  # (3 nt,) bool: nodes held at zero velocity
    Dm_inv: np.ndarray  # (nt, 2, 2) inverse reference edge matrices
    area0: np.ndarray  # (nt,)
    joints: np.ndarray  # (nj, 4) nodes a1, b1, a2, b2 (a1, a2 copies of one point)
    joint_h: np.ndarray  # (nj,) element size of the joint's two triangles
    joint_sign: np.ndarray  # (nj,) +-1: normal n = sign * R90 t points from side 1 to 2
    damage: np.ndarray  # (nj, 2) irreversible damage at the two ends
    material: SolidMaterial
    law: JointLaw
    breakable: bool  # False: joints are linear penalty springs p/h that never break
    backend: str = "numpy"  # "numba": the compiled forces of rombench.fom.fdem.kernels
    contact: bool = False  # node-to-edge penalty between fragments (contact)
    touching: np.ndarray | None = None  # (nt, k) triangles sharing a mesh vertex, -1 padded
    contact_list: object | None = None  # numba backend: fdem_kernels.ContactList (Verlet list)
    contact_builds: int = 0  # how often it was built
    # energy (J per unit thickness) dissipated so far, by the joints' damage and by the
    # contact dashpots (accumulated by :func:`step`)
    fracture_dissipated: float = 0.0
    contact_dissipated: float = 0.0
    released: np.ndarray | None = None  # (nj,) joints whose triangles may now contact
    damping_dissipated: float = 0.0  # by the element damping (accumulated by :func:`step`)
    forces_cache: tuple | None = None  # (x, f, f_dash, f_damp) of the last evaluation (step)

    @property
    def element_viscosity(self) -> np.ndarray:
        """(nt,) ``eta_e = 2 xi h sqrt(E rho)`` (:func:`damping_forces`): ``h`` the
        material's ``damping_length`` (one viscosity, the same on any mesh) or each
        element's size ``h_e = sqrt(2 A_e)`` (Munjiza's form: ``xi`` of critical for every
        element's highest mode, so the damping of a given wavelength falls with ``h_e``)."""
        m = self.material
        h = np.sqrt(2.0 * self.area0)
        if m.damping_length is not None:
            h = np.full_like(h, m.damping_length)
        return 2.0 * m.damping_ratio * h * np.sqrt(m.youngs_modulus * m.density)

    @property
    def n_triangles(self) -> int:
        return self.area0.shape[0]

    @property
    def triangles(self) -> np.ndarray:
        return np.arange(3 * self.n_triangles).reshape(-1, 3)

    @property
    def broken(self) -> np.ndarray:
        """(nj,) joints broken at either end."""
        return np.any(self.damage >= 1.0, axis=1)


def touching_triangles(tri: np.ndarray) -> np.ndarray:
    """(nt, k) for each triangle the others that share a vertex with it, padded with -1."""
    nt = tri.shape[0]
    point = tri.ravel()
    owner = np.repeat(np.arange(nt), 3)
    order = np.argsort(point, kind="stable")
    point, owner = point[order], owner[order]
    starts = np.flatnonzero(np.r_[True, point[1:] != point[:-1]])
    groups = np.split(owner, starts[1:])
    sets = [set() for _ in range(nt)]
    for g in groups:
        for t in g:
            sets[t].update(g)
    k = max(len(q) for q in sets) - 1
    out = np.full((nt, max(k, 1)), -1, np.int64)
    for t, q in enumerate(sets):
        q.discard(t)
        out[t, : len(q)] = sorted(q)
    return out


def build_solid(
    mesh: TriMesh,
    material: SolidMaterial,
    law: JointLaw,
    breakable: bool = True,
    fixed: np.ndarray | None = None,
    backend: str = "numpy",
    contact: bool = False,
) -> FDEMSolid:
    """Explode ``mesh`` into independent triangles and join every interior edge.

    ``fixed``: mask over the *original* points (every copy is held at zero velocity).
    """
    tri = mesh.triangles
    nt = tri.shape[0]
    X = mesh.points[tri].reshape(-1, 2)
    Dm = np.stack([X[1::3] - X[0::3], X[2::3] - X[0::3]], axis=-1)  # columns are edges
    area0 = triangle_areas(mesh.points, tri)
    edges = interior_edges(tri)
    t1, e1, t2, e2 = edges.T
    a1, b1 = 3 * t1 + e1, 3 * t1 + (e1 + 1) % 3
    # the second triangle runs the shared edge the other way: its copy of a1's point is b2
    a2, b2 = 3 * t2 + (e2 + 1) % 3, 3 * t2 + e2
    if not (np.allclose(X[a1], X[a2]) and np.allclose(X[b1], X[b2])):
        raise ValueError("mesh triangles are not consistently oriented")
    t = X[b1] - X[a1]
    n = np.stack([-t[:, 1], t[:, 0]], -1)
    centroid = X.reshape(-1, 3, 2).mean(axis=1)
    sign = np.sign(np.sum((centroid[t2] - centroid[t1]) * n, axis=1))
    fixed_nodes = np.zeros(3 * nt, bool) if fixed is None else np.asarray(fixed)[tri.reshape(-1)]
    return FDEMSolid(
        X=X,
        x=X.copy(),
        v=np.zeros_like(X),
        mass=np.repeat(material.density * area0 / 3.0, 3),
        fixed=fixed_nodes,
        Dm_inv=np.linalg.inv(Dm),
        area0=area0,
        joints=np.stack([a1, b1, a2, b2], 1),
        joint_h=np.sqrt(area0[t1] + area0[t2]),  # sqrt(2 * mean area)
        joint_sign=sign,
        damage=np.zeros((edges.shape[0], 2)),
        material=material,
        law=law,
        breakable=breakable,
        backend=backend,
        contact=contact,
        touching=touching_triangles(tri),
    )


# ----------------------------------------------------------------------------- forces


def deformation_gradients(solid: FDEMSolid, x: np.ndarray) -> np.ndarray:
    """``F = Ds Dm^-1`` per triangle (nt, 2, 2)."""
    Ds = np.stack([x[1::3] - x[0::3], x[2::3] - x[0::3]], axis=-1)
    return Ds @ solid.Dm_inv


def element_forces(solid: FDEMSolid, x: np.ndarray) -> np.ndarray:
    """Internal nodal forces of the triangles, compressible neo-Hookean, plane strain.

    ``P = mu (F - F^-T) + lambda ln(J) F^-T`` (energy ``mu/2 (I1 - 3) - mu ln J +
    lambda/2 (ln J)^2``, which is linear elasticity for small strains and, unlike St.
    Venant-Kirchhoff, resists crushing); the forces on nodes 1 and 2 are the columns of
    ``-A0 P Dm^-T`` and node 0 balances them.
    """
    F = deformation_gradients(solid, x)
    J = F[:, 0, 0] * F[:, 1, 1] - F[:, 0, 1] * F[:, 1, 0]
    if np.any(~(J > 0.0)) or not np.all(np.isfinite(F)):
        bad = int(np.flatnonzero(~(J > 0.0))[0])
        raise SolidStateError(f"triangle {bad} inverted or non-finite (det F = {J[bad]:.3g})")
    lam, mu = solid.material.lame
    F_inv_T = (
        np.stack(
            [np.stack([F[:, 1, 1], -F[:, 1, 0]], -1), np.stack([-F[:, 0, 1], F[:, 0, 0]], -1)], -2
        )
        / J[:, None, None]
    )
    P = mu * (F - F_inv_T) + (lam * np.log(J))[:, None, None] * F_inv_T
    return _nodal_forces(solid, P)


def _nodal_forces(solid: FDEMSolid, P: np.ndarray) -> np.ndarray:
    """Nodal forces of first Piola-Kirchhoff stresses ``P`` (nt, 2, 2): the columns of
    ``-A0 P Dm^-T`` on nodes 1 and 2, node 0 balancing them."""
    H = -solid.area0[:, None, None] * P @ np.swapaxes(solid.Dm_inv, 1, 2)
    f = np.empty((3 * solid.n_triangles, 2))
    f[1::3] = H[:, :, 0]
    f[2::3] = H[:, :, 1]
    f[0::3] = -H[:, :, 0] - H[:, :, 1]
    return f


def damping_forces(solid: FDEMSolid, x: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Viscous element forces: Cauchy stress ``sigma = eta_e (L + L^T) / 2`` of the rate of
    deformation, ``L = dF/dt F^-1``, ``dF/dt = Vs Dm^-1`` (Munjiza, "The combined
    finite-discrete element method", 2004, sec. 4.4: ``eta_e = 2 xi h_e sqrt(E rho)``,
    ``xi = 1`` the critical damping of the element's highest mode; Y2D damps its
    elements so), nodal forces as the elastic ones with ``P = J sigma F^-T``. They vanish
    for rigid motions and dissipate ``A J eta |D|^2 >= 0``."""
    F = deformation_gradients(solid, x)
    F_inv = np.linalg.inv(F)
    L = deformation_gradients(solid, v) @ F_inv  # dF/dt = Vs Dm^-1 is F of the velocities
    eta = solid.element_viscosity
    sigma = 0.5 * eta[:, None, None] * (L + np.swapaxes(L, 1, 2))
    J = np.linalg.det(F)
    return _nodal_forces(solid, J[:, None, None] * sigma @ np.swapaxes(F_inv, 1, 2))


def strain_energy(solid: FDEMSolid, x: np.ndarray) -> float:
    """``sum_e A0 (mu/2 (|F|^2 - 2) - mu ln J + lambda/2 (ln J)^2)`` of the triangles."""
    F = deformation_gradients(solid, x)
    lam, mu = solid.material.lame
    lnJ = np.log(F[:, 0, 0] * F[:, 1, 1] - F[:, 0, 1] * F[:, 1, 0])
    W = 0.5 * mu * (np.sum(F * F, axis=(1, 2)) - 2.0) - mu * lnJ + 0.5 * lam * lnJ**2
    return float(np.sum(solid.area0 * W))


def joint_kinematics(solid: FDEMSolid, x: np.ndarray):
    """Edge length, tangent, normal and the (opening, sliding) at both ends (nj, 2)."""
    a1, b1, a2, b2 = solid.joints.T
    xa, xb = 0.5 * (x[a1] + x[a2]), 0.5 * (x[b1] + x[b2])
    d = xb - xa
    L = np.linalg.norm(d, axis=1)
    t = d / L[:, None]
    n = solid.joint_sign[:, None] * np.stack([-t[:, 1], t[:, 0]], -1)
    delta = np.stack([x[a2] - x[a1], x[b2] - x[b1]], 1)  # (nj, 2 ends, 2)
    o = np.einsum("jkd,jd->jk", delta, n)
    s = np.einsum("jkd,jd->jk", delta, t)
    return L, t, n, o, s


def joint_forces(solid: FDEMSolid, x: np.ndarray, update_damage: bool = True) -> np.ndarray:
    """Nodal forces of the joints (traction times half the edge length at each end); with
    ``update_damage`` the damage moves on and what it dissipates is added to
    ``solid.fracture_dissipated``."""
    L, t, n, o, s = joint_kinematics(solid, x)
    h = solid.joint_h[:, None]
    if solid.breakable:
        state = joint_state(o, s, np.broadcast_to(h, o.shape), solid.law, solid.damage)
        sigma, tau = state.sigma, state.tau
        if update_damage:
            solid.damage = state.damage
            solid.fracture_dissipated += float(np.sum(0.5 * L[:, None] * state.dissipated))
    else:
        k = solid.law.penalty / h
        sigma, tau = k * o, k * s
    T = sigma[:, :, None] * n[:, None, :] + tau[:, :, None] * t[:, None, :]  # (nj, 2, 2)
    T *= 0.5 * L[:, None, None]
    f = np.zeros_like(x)
    a1, b1, a2, b2 = solid.joints.T
    np.add.at(f, a1, T[:, 0])
    np.add.at(f, b1, T[:, 1])
    np.add.at(f, a2, -T[:, 0])
    np.add.at(f, b2, -T[:, 1])
    return f


def joint_energy(solid: FDEMSolid, x: np.ndarray) -> float:
    """Energy stored in the joints: ``sum (L/2) phi(o, s)`` over both ends, ``phi`` the
    joint law's potential at the damage reached (:func:`rombench.fom.fdem.laws.joint_state`;
    ``(p / 2h)(o^2 + s^2)`` for unbreakable, linear joints)."""
    L, _, _, o, s = joint_kinematics(solid, x)
    if not solid.breakable:
        k = solid.law.penalty / solid.joint_h
        return float(np.sum(0.25 * L * k * np.sum(o * o + s * s, axis=1)))
    h = np.broadcast_to(solid.joint_h[:, None], o.shape)
    phi = joint_state(o, s, h, solid.law, solid.damage).energy
    return float(np.sum(0.5 * L[:, None] * phi))


def _contact_pairs(solid: FDEMSolid, x: np.ndarray):
    """Every (node, triangle) of :func:`contact` with the node inside the triangle:
    node, triangle and the barycentric coordinates (numpy reference: candidate pairs by
    bounding box, node chunk by chunk)."""
    nt = solid.n_triangles
    P = x.reshape(nt, 3, 2)
    lo, hi = P.min(axis=1), P.max(axis=1)
    own = np.arange(3 * nt) // 3
    found = []
    for start in range(0, 3 * nt, 1024):
        nodes = np.arange(start, min(start + 1024, 3 * nt))
        xn = x[nodes]
        box = (
            (xn[:, None, 0] > lo[None, :, 0])
            & (xn[:, None, 0] < hi[None, :, 0])
            & (xn[:, None, 1] > lo[None, :, 1])
            & (xn[:, None, 1] < hi[None, :, 1])
        )
        ni, t = np.nonzero(box)
        node = nodes[ni]
        keep = (t != own[node]) & ~np.any(solid.touching[own[node]] == t[:, None], axis=1)
        node, t = node[keep], t[keep]
        e1, e2 = P[t, 1] - P[t, 0], P[t, 2] - P[t, 0]
        det = e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0]
        d = x[node] - P[t, 0]
        l1 = (d[:, 0] * e2[:, 1] - d[:, 1] * e2[:, 0]) / det
        l2 = (e1[:, 0] * d[:, 1] - e1[:, 1] * d[:, 0]) / det
        lam = np.stack([1.0 - l1 - l2, l1, l2], 1)
        inside = np.all(lam > 0.0, axis=1)
        found.append((node[inside], t[inside], lam[inside]))
    return tuple(np.concatenate(a) for a in zip(*found))


def contact(
    solid: FDEMSolid, x: np.ndarray, v: np.ndarray | None = None
) -> tuple[np.ndarray, float, np.ndarray]:
    """Frictionless node-to-edge penalty contact between triangles: forces (dashpots
    included), the contact's potential energy and the dashpots' part of the forces.

    A node inside another triangle at depth ``d`` below the triangle's nearest edge ``a b``
    (``d`` the distance to the edge's line, ``n`` its inward normal) stores
    ``E = p d^2 / 2`` (``p`` the joint penalty, per unit thickness). Since
    ``d = min_i d_i`` over the three edges, ``E`` is one continuous potential of the node
    and the triangle's nodes, and the forces are its exact gradient: with ``s`` the
    position of the node's projection along ``a b`` (0 at ``a``, 1 at ``b``),
    ``dd/dx = n``, ``dd/db = -s n``, ``dd/da = -(1 - s) n``, so the node takes
    ``-f n`` and ``a``, ``b`` take ``(1 - s) f n`` and ``s f n`` (momentum and angular
    momentum conserved; the third node takes nothing). With velocities ``v`` a dashpot
    adds ``c dd/dt`` to ``f = p d + c dd/dt`` (never pulling: ``f >= 0``), ``c = 2 xi
    sqrt(p m)`` with the node's mass and ``xi =`` :data:`CONTACT_DAMPING`; what it
    dissipates is the work of its part of the forces, summed by :func:`step` (without it a node that crosses the middle of a triangle in a fast
    impact leaves by the far edge: the potential allows that, a real impact loses energy).
    Triangles that share a vertex of the mesh never contact (the joints around the vertex
    hold them); pairs joined by a joint keep the joint's contact once it is broken
    (:func:`rombench.fom.fdem.laws.joint_state`). Held (``fixed``) triangles push but do
    not move. The numba backend finds the same pairs from a Verlet list
    (:func:`rombench.fom.fdem.kernels.contact_list`).
    """
    f = np.zeros_like(x)
    f_dash = np.zeros_like(x)
    node, t, lam = _contact_pairs(solid, x)
    if node.size == 0:
        return f, 0.0, f_dash
    P = x.reshape(-1, 3, 2)[t]
    edges = np.roll(P, -1, axis=1) - P  # edge i runs from node i to node i + 1
    length = np.linalg.norm(edges, axis=2)
    e1, e2 = P[:, 1] - P[:, 0], P[:, 2] - P[:, 0]
    area2 = np.abs(e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0])
    depths = lam[:, [2, 0, 1]] * area2[:, None] / length  # edge i is opposite node i + 2
    k = np.arange(node.size)
    i = np.argmin(depths, axis=1)
    d = depths[k, i]
    tangent = edges[k, i] / length[k, i, None]
    n_in = np.stack([-tangent[:, 1], tangent[:, 0]], 1)  # counter-clockwise: inward
    a, b = 3 * t + i, 3 * t + (i + 1) % 3
    s = np.sum((x[node] - x[a]) * tangent, axis=1) / length[k, i]
    pen = solid.law.penalty
    fn = pen * d
    if v is not None:
        rate = np.sum(n_in * (v[node] - (1.0 - s)[:, None] * v[a] - s[:, None] * v[b]), axis=1)
        c = 2.0 * CONTACT_DAMPING * np.sqrt(pen * solid.mass[node])
        fn = np.maximum(fn + c * rate, 0.0)
    for out, magnitude in ((f, fn), (f_dash, fn - pen * d)):
        force = magnitude[:, None] * n_in
        np.add.at(out, node, -force)
        np.add.at(out, a, (1.0 - s)[:, None] * force)
        np.add.at(out, b, s[:, None] * force)
    return f, float(np.sum(0.5 * pen * d * d)), f_dash


def contact_forces(solid: FDEMSolid, x: np.ndarray, v: np.ndarray | None = None) -> np.ndarray:
    """The forces of :func:`contact`."""
    return contact(solid, x, v)[0]


def contact_energy(solid: FDEMSolid, x: np.ndarray) -> float:
    """The potential energy of :func:`contact` (by the solid's backend)."""
    if not solid.contact:
        return 0.0
    if solid.backend == "numba":
        from rombench.fom.fdem import kernels as fdem_kernels

        return fdem_kernels.contact_terms(solid, x, None, np.zeros_like(x), np.zeros_like(x))
    return contact(solid, x)[1]


def internal_forces(
    solid: FDEMSolid, x: np.ndarray, v: np.ndarray | None = None
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Element plus joint (plus contact, and with velocities ``v`` the contact dashpots and
    the element damping) forces, by the solid's backend, then the dashpots' and the
    damping's parts of them; updates the joints' damage and ``solid.fracture_dissipated``."""
    if solid.backend == "numba":
        from rombench.fom.fdem import kernels as fdem_kernels

        f, bad, f_dash, f_damp = fdem_kernels.forces(solid, x, v)
        if bad >= 0:
            raise SolidStateError(f"triangle {bad} inverted or non-finite")
        return f, f_dash, f_damp
    f = element_forces(solid, x) + joint_forces(solid, x)
    f_dash = np.zeros_like(x)
    f_damp = np.zeros_like(x)
    if solid.contact:
        fc, _, f_dash = contact(solid, x, v)
        f = f + fc
    if v is not None and solid.material.damping_ratio > 0:
        f_damp = damping_forces(solid, x, v)
        f = f + f_damp
    return f, f_dash, f_damp


def release_broken_pairs(solid: FDEMSolid) -> None:
    """Let the two triangles of every newly broken joint contact each other: they share
    mesh vertices, so :func:`contact` skips them (``touching``) while the joint holds, and
    once it has broken they meet through the contact alone. (Triangles that share only a
    vertex stay apart from each other's contact: a limitation, documented in
    docs/study.md.)"""
    if solid.released is None:
        solid.released = np.zeros(solid.joints.shape[0], bool)
    new = solid.broken & ~solid.released
    if not new.any():
        return
    solid.released |= new
    for a, b in zip(solid.joints[new, 0] // 3, solid.joints[new, 2] // 3):
        solid.touching[a][solid.touching[a] == b] = -1
        solid.touching[b][solid.touching[b] == a] = -1
    solid.contact_list = None  # the Verlet list is rebuilt without them


def stable_time_step(solid: FDEMSolid, safety: float = 0.8) -> float:
    """``safety`` times the explicit limit of :func:`step` for the intact solid at rest.

    With the damping force evaluated at the velocity of the half step that reached the
    position, one mode of frequency ``omega`` and damping rate ``gamma = 2 xi omega``
    steps stably while ``omega^2 dt^2 + 2 gamma dt <= 4``, i.e. ``dt <= 4 / (gamma +
    sqrt(gamma^2 + 4 omega^2))`` (``2 (sqrt(1 + xi^2) - xi) / omega``, the damped
    central-difference limit). Here ``omega^2`` and ``gamma`` are the largest eigenvalues
    of ``M^-1 K`` and ``M^-1 C`` (Lanczos, :func:`scipy.sparse.linalg.eigsh`, on the free
    nodes), ``K`` the tangent of the element and joint forces (the joints' penalty
    ``p / h``; central differences of :func:`element_forces` and :func:`joint_forces`),
    ``C`` that of :func:`damping_forces`: the limit of a mode that had both. It is exact
    without damping and where ``K`` and ``C`` share their modes, and held where they do
    not (tests/test_fdem.py: the spectral radius of the linearised step on a damped mesh;
    docs/results.md: the refined blasting rock inverts at 1.2 times it and closes at 0.9).
    The contact between fragments, which arises later with the same penalty, is not in
    it. (The estimate ``h_min / c`` it replaces was 1.9 to 3.1 times this limit on the
    scenes' meshes, depending on the mesh and its damping.)"""
    free = np.flatnonzero(np.repeat(~solid.fixed, 2))
    if free.size == 0:
        raise ValueError("stable_time_step: every node of the solid is held")
    x0 = solid.X
    scale = 1.0 / np.sqrt(np.repeat(solid.mass, 2)[free])
    eps = 1e-7 * float(np.max(np.abs(x0 - x0.mean(axis=0))))

    def spread(u: np.ndarray) -> np.ndarray:
        w = np.zeros(x0.size)
        w[free] = scale * u
        return w.reshape(x0.shape)

    def stiffness(u: np.ndarray) -> np.ndarray:
        def f(x):
            return element_forces(solid, x) + joint_forces(solid, x, update_damage=False)

        du = eps * spread(u)
        return -scale * ((f(x0 + du) - f(x0 - du)).ravel()[free] / (2 * eps))

    def damping(u: np.ndarray) -> np.ndarray:
        return -scale * damping_forces(solid, x0, spread(u)).ravel()[free]

    omega2 = _largest_eigenvalue(stiffness, free.size)
    damped = solid.material.damping_ratio > 0
    gamma = max(_largest_eigenvalue(damping, free.size), 0.0) if damped else 0.0
    return float(safety * 4.0 / (gamma + np.sqrt(gamma * gamma + 4.0 * omega2)))


def _largest_eigenvalue(apply, n: int) -> float:
    """Largest eigenvalue of the symmetric operator ``apply`` on R^n: dense for a few
    unknowns, else Lanczos from a fixed start (the same value on every run)."""
    if n <= 64:
        A = np.stack([apply(e) for e in np.eye(n)], axis=1)
        return float(np.linalg.eigvalsh(0.5 * (A + A.T))[-1])
    from scipy.sparse.linalg import LinearOperator, eigsh

    op = LinearOperator((n, n), matvec=apply, dtype=float)
    v0 = np.cos(np.arange(n) * 0.7)
    return float(eigsh(op, k=1, which="LA", v0=v0, tol=1e-8, return_eigenvectors=False)[0])


def _forces_at_x(solid: FDEMSolid) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """:func:`internal_forces` at ``solid.x`` with ``solid.v``, kept on the solid until
    ``solid.x`` is replaced (each evaluation updates the joints' damage, so the forces at
    one position are evaluated once: the closing half kick of a step and the opening one
    of the next share them)."""
    cached = solid.forces_cache
    if cached is None or cached[0] is not solid.x:
        cached = (solid.x, *internal_forces(solid, solid.x, solid.v))
        if solid.contact and solid.breakable:
            release_broken_pairs(solid)
        solid.forces_cache = cached
    return cached[1:]


def _kick(solid: FDEMSolid, h: float, f_external: np.ndarray | None) -> None:
    """``v += h M^-1 (f(x) + f_external)`` (held nodes stay at rest), and the work the
    contact dashpots and the element damping do over it, ``h f_dash . (v_old + v_new) / 2``,
    taken from the solid into ``contact_dissipated`` and ``damping_dissipated``."""
    f, f_dash, f_damp = _forces_at_x(solid)
    if f_external is not None:
        f = f + f_external
    a = f / solid.mass[:, None]
    a[solid.fixed] = 0.0
    v_old = solid.v
    solid.v = v_old + h * a
    solid.v[solid.fixed] = 0.0
    v_mid = 0.5 * (v_old + solid.v)
    solid.contact_dissipated -= h * float(np.sum(f_dash * v_mid))
    solid.damping_dissipated -= h * float(np.sum(f_damp * v_mid))


def step(solid: FDEMSolid, dt: float, f_external: np.ndarray | None = None) -> None:
    """One velocity-Verlet (kick-drift-kick) step, in place:
    ``v += dt/2 M^-1 (f(x) + f_ext)``, ``x += dt v``, ``v += dt/2 M^-1 (f(x) + f_ext)``,
    the velocity-dependent forces (contact dashpots, element damping) at each position
    evaluated with the velocity of the half step that reached it; ``f_external`` is held
    over the step, so the impulse it gives is ``dt f_ext`` exactly.

    Over steps of changing size the kicks at a position add up to
    ``(dt_before + dt_after) / 2`` times its force, the variable-step central difference.
    (The symplectic Euler step ``v += dt M^-1 f``, ``x += dt v`` it replaces kicked with
    the coming step alone: where the gas steps changed the solid sub-step in a pattern
    repeating every output interval, that pumped the solid's modes near
    ``omega dt_out = pi`` and broke the energy budget at sub-steps above 0.1 of the
    explicit limit; docs/results.md.) ``solid.v`` is the velocity at ``solid.x``."""
    _kick(solid, 0.5 * dt, f_external)
    solid.x = solid.x + dt * solid.v
    if not np.all(np.isfinite(solid.x)):
        raise SolidStateError("solid positions became non-finite")
    _kick(solid, 0.5 * dt, f_external)
