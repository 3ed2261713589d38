"""The ``torn_spheroid`` scene: inflation of a torn, fibre-reinforced hollow spheroid.

Full-order model of [GROM] sec. 2.1 (their FOM: Abaqus, C3D20, HGO), built here on our own
mesh (``spheroid_mesh``), compressible HGO material (``hgo``) and total-Lagrangian kernels
(``solid``). Boundary conditions (docs/study.md):

- proximal end (z = -0.8 a): all displacement components fixed;
- distal end (z = +0.8 a): hoop and radial components fixed (u_x = u_y = 0), axial free,
  loaded by the end-cap force of the luminal pressure, ``F = p pi r_i^2`` with ``r_i`` the
  inner radius of the distal end (constant, since that end cannot move radially), applied
  as a uniform axial traction over the end annulus (a dead load: the annulus cannot
  change its area);
- luminal pressure ``p`` on the current inner surface (follower load).

Fibres: two families ``a1,2 = cos(b) e_hoop +/- sin(b) e_axial`` in the local (radial,
hoop, axial) frame of the mid-surface at each quadrature point, with the angle ``b``
(from the hoop direction) set per region: beta_p in the proximal, beta_m in the mid and
beta_d in the distal third.

The discrete problem of one parameter set is ``R(u; p) = f_int(u) - f_p(u; p) - f_cap(p)``
restricted to the free dofs; ``tangent_and_load`` rebuilds the tangent ``K = dR/du`` and
the external load ``f = f_p + f_cap`` from (parameters, u, p) exactly as the solver
formed them at its final iterate, so the G-ROM (eq. 8 of [GROM]) needs no stored matrices.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
import scipy.sparse as sp

from rombench.fom.solid import assembly as solid
from rombench.fom.solid import kernels
from rombench.fom.solid.hexahedra import HEX_REFERENCE_NODES, shape_functions
from rombench.fom.solid.hgo import HGOParameters, first_elasticity, second_piola_kirchhoff
from rombench.fom.solid.newton import LevelRecord, NewtonSettings, solve_load_path
from rombench.fom.solid.spheroid_mesh import SpheroidGeometry, SpheroidMesh, spheroid_mesh

KPA_TO_MPA = 1e-3

#: How the element and point integrals are evaluated: ``compiled`` (rombench.fom.solid.kernels,
#: the default) or ``numpy`` (the einsum reference of rombench.fom.solid.hgo and assembly).
KERNELS = ("compiled", "numpy")

#: The part of the scene config that determines the FOM snapshots (and only that part is
#: hashed into them, so changing a ROM or ML setting does not invalidate the FOM).
FOM_KEYS = ("geometry", "mesh", "material", "parameter_sets", "pressures_kpa", "newton")


#: The parameters of a snapshot, the load last: the fibre angles (deg) and the pressure.
PARAM_NAMES = ["beta_d", "beta_m", "beta_p", "pressure_kpa"]


def fom_config(cfg: dict) -> dict:
    """The FOM-relevant subset of a (validated) ``scenes.torn_spheroid`` config."""
    return {k: cfg[k] for k in FOM_KEYS}


def mesh_convergence_config(cfg: dict) -> dict:
    """What a mesh-convergence run ([GROM] Fig. 2) depends on: the FOM config and its own
    section (hashed into every run, checked when the runs are gathered)."""
    return {**fom_config(cfg), "mesh_convergence": cfg["mesh_convergence"]}


def geometry_from_config(cfg: dict) -> SpheroidGeometry:
    g = cfg["geometry"]
    return SpheroidGeometry(
        axial_semi_axis=g["axial_semi_axis_mm"],
        equatorial_semi_axis=g["equatorial_semi_axis_mm"],
        wall_thickness=g["wall_thickness_mm"],
        truncation=g["truncation"],
        tear_length=g["tear_length_mm"],
        tear_width=g["tear_width_mm"],
    )


def material_from_config(cfg: dict) -> HGOParameters:
    m = cfg["material"]
    return HGOParameters(
        C10=m["C10_mpa"], k1=m["k1_mpa"], k2=m["k2"], D=m["D_per_mpa"], kappa=m["kappa"]
    )


def newton_from_config(cfg: dict) -> NewtonSettings:
    n = cfg["newton"]
    return NewtonSettings(
        rtol=n["rtol"],
        max_iterations=n["max_iterations"],
        max_bisections=n["max_bisections"],
        line_search=n["line_search"],
    )


def local_axes(X: np.ndarray, geometry: SpheroidGeometry) -> np.ndarray:
    """Unit (radial, hoop, axial) vectors at reference points X (..., 3) -> (..., 3, 3).

    ``axial`` is the meridian tangent of the mid-surface ``r(z) = b sqrt(1 - z^2/a^2)``,
    ``hoop`` the circumferential direction, ``radial = hoop x axial`` (outward normal).
    """
    a, b = geometry.axial_semi_axis, geometry.equatorial_semi_axis
    theta = np.arctan2(X[..., 1], X[..., 0])
    z = X[..., 2]
    drdz = -b * z / (a**2 * np.sqrt(1.0 - (z / a) ** 2))
    e_r = np.stack([np.cos(theta), np.sin(theta), np.zeros_like(theta)], -1)
    hoop = np.stack([-np.sin(theta), np.cos(theta), np.zeros_like(theta)], -1)
    axial = drdz[..., None] * e_r + np.array([0.0, 0.0, 1.0])
    axial /= np.linalg.norm(axial, axis=-1, keepdims=True)
    radial = np.cross(hoop, axial)
    return np.stack([radial, hoop, axial], -2)


def fibre_directions(
    X: np.ndarray, region: np.ndarray, beta_deg: tuple[float, float, float], geometry
) -> np.ndarray:
    """Reference fibre directions (n_cells, nq, 2, 3) for angles (beta_d, beta_m, beta_p).

    ``region`` is 0 proximal, 1 mid, 2 distal, so region r takes ``beta[2 - r]``.
    """
    beta = np.deg2rad(np.asarray(beta_deg, dtype=float))[2 - region]  # (n_cells,)
    axes = local_axes(X, geometry)
    hoop, axial = axes[..., 1, :], axes[..., 2, :]
    c, s = np.cos(beta)[:, None, None], np.sin(beta)[:, None, None]
    return np.stack([c * hoop + s * axial, c * hoop - s * axial], -2)


def _end_faces(cells: np.ndarray, cell_type: str, nodes: np.ndarray):
    """(cell, axis, side) of every cell face whose nodes all lie in ``nodes``."""
    ref = HEX_REFERENCE_NODES[cell_type]
    on = np.isin(cells, nodes)
    faces = []
    for axis in range(3):
        for side in (-1.0, 1.0):
            local = np.flatnonzero(np.isclose(ref[:, axis], side))
            for e in np.flatnonzero(on[:, local].all(axis=1)):
                faces.append((e, axis, side))
    return faces


def face_integrals_of_shape_functions(
    points: np.ndarray, cells: np.ndarray, cell_type: str, nodes: np.ndarray, n_gauss: int = 4
) -> tuple[np.ndarray, float]:
    """Nodal weights ``int N_a dA`` over the cell faces lying on ``nodes``, and their area."""
    g, w = np.polynomial.legendre.leggauss(n_gauss)
    G1, G2 = np.meshgrid(g, g, indexing="ij")
    W = np.outer(w, w).ravel()
    weights = np.zeros(points.shape[0])
    for e, axis, side in _end_faces(cells, cell_type, nodes):
        tang = [k for k in range(3) if k != axis]
        xi = np.empty((W.size, 3))
        xi[:, axis], xi[:, tang[0]], xi[:, tang[1]] = side, G1.ravel(), G2.ravel()
        N, dN = shape_functions(cell_type, xi)
        x = points[cells[e]]
        t1, t2 = dN[:, :, tang[0]] @ x, dN[:, :, tang[1]] @ x
        dA = np.linalg.norm(np.cross(t1, t2), axis=1) * W
        np.add.at(weights, cells[e], N.T @ dA)
    return weights, float(weights.sum())


@dataclass
class TornSpheroid:
    """One parameter set of the scene, ready for Newton: a ``NonlinearSystem``."""

    mesh: SpheroidMesh
    disc: solid.Discretisation
    material: HGOParameters
    fibres: np.ndarray
    free: np.ndarray
    fixed: np.ndarray
    endcap_per_mpa: np.ndarray  # nodal forces of the end cap per unit pressure (MPa)
    pattern: solid.SparsityPattern  # restricted to the free dofs
    kernel: str = "compiled"  # one of KERNELS

    def __post_init__(self) -> None:
        if self.kernel not in KERNELS:
            raise ValueError(f"torn_spheroid: kernel must be one of {KERNELS}, got {self.kernel!r}")
        self._material = kernels.material_vector(self.material)

    @property
    def n_dofs(self) -> int:
        return self.disc.n_dofs

    @property
    def dead_load_per_unit_load(self) -> np.ndarray:
        """The end cap's nodal forces per kPa (all dofs): the part of ``f_ext`` that is
        not a face integral over the current configuration."""
        return self.endcap_per_mpa * KPA_TO_MPA

    @property
    def cell_dofs(self) -> np.ndarray:
        return self.disc.edofs

    @property
    def face_dofs(self) -> np.ndarray:
        """Dofs of each pressure face's cell (the face forces live on all its nodes)."""
        return self.disc.edofs[self.disc.pressure_cells]

    def element_parts(
        self,
        u: np.ndarray,
        pressure_kpa: float,
        cells: np.ndarray | None = None,
        faces: np.ndarray | None = None,
        with_tangent: bool = True,
    ):
        """The element pieces of ``R``, on every element or on a subset (the ECSW
        sample): for ``cells`` (indices into the mesh's cells) the internal forces
        ``f_e`` (n, 60) and tangents ``K_e`` (n, 60, 60) at their dofs
        ``disc.edofs[cells]``; for ``faces`` (indices into ``disc.pressure_cells``) the
        follower-pressure forces and their stiffness (tangents None without
        ``with_tangent``). ``R = sum_e f_e - sum_f f_p,f - p f_endcap``."""
        d = self.disc
        if self.kernel == "compiled":
            fe, Ke = self._compiled_elements(u, cells, with_tangent)
            return (fe, Ke, *self.face_parts(u, pressure_kpa, faces, with_tangent))
        sub, fibres = d, self.fibres
        if cells is not None:
            sub = replace(
                d,
                cells=d.cells[cells],
                edofs=d.edofs[cells],
                dNdX=d.dNdX[cells],
                wdetJ=d.wdetJ[cells],
            )
            fibres = self.fibres[cells]
        F = solid.deformation_gradient(sub, u)
        if with_tangent:
            P, AA = first_elasticity(F, fibres, self.material)
            Ke = solid.material_stiffness_elements(sub, AA)
        else:
            P, Ke = F @ second_piola_kirchhoff(F, fibres, self.material), None
        fe = solid.internal_force_elements(sub, P)
        return (fe, Ke, *self.face_parts(u, pressure_kpa, faces, with_tangent))

    def _compiled_elements(self, u, cells, with_tangent: bool):
        """``f_e`` and ``K_e`` of :meth:`element_parts` by the compiled kernel."""
        d = self.disc
        parts = (d.cells, d.dNdX, d.wdetJ, self.fibres)
        if cells is not None:
            parts = tuple(np.ascontiguousarray(a[cells]) for a in parts)
        fe, Ke, status, J, E = kernels.element_forces_and_tangents(
            u, *parts, self._material, with_tangent
        )
        kernels.raise_on_status(status, J, E, self.material.k2)
        return fe, (Ke if with_tangent else None)

    def face_parts(self, u, pressure_kpa: float, faces=None, with_tangent: bool = True):
        """The follower-pressure forces (n, 60) and their stiffness (n, 60, 60) of the
        pressure faces ``faces`` (indices into ``disc.pressure_cells``; all when None)."""
        d = self.disc
        face_disc = d if faces is None else replace(d, pressure_cells=d.pressure_cells[faces])
        p = pressure_kpa * KPA_TO_MPA
        if self.kernel == "numpy":
            return solid.follower_pressure_elements(face_disc, u, p, with_tangent)
        cells = d.cells[face_disc.pressure_cells]
        x = d.points[cells] + u.reshape(-1, 3)[cells]
        force, K = kernels.follower_pressure(
            x, d.face_values, d.face_dxi, p * d.face_weights, with_tangent
        )
        return force, (K if with_tangent else None)

    # The quadrature-point interface (rombench.rom.galerkin.PointHyperReducedSystem): the
    # internal virtual work is a sum over the mesh's quadrature points g (cell e, point
    # q, flattened g = e nq + q), each with its volume weight w_g = wdetJ and its fibres.

    @property
    def point_volumes(self) -> np.ndarray:
        """``w_g`` of every quadrature point (n_cells nq,)."""
        return self.disc.wdetJ.ravel()

    def point_gradients(self, basis_all: np.ndarray, points=None) -> np.ndarray:
        """``dF/dq`` at quadrature points: ``G[g, l, i, J] = sum_a Psi[dof (a, i) of the
        cell of g, l] dN_a/dX_J(g)``, so ``F_g = I + G_g q`` for ``u = Psi q``;
        ``basis_all`` (n_dofs, l), ``points`` flat indices (all when None)."""
        d = self.disc
        ne, nq, nn, _ = d.dNdX.shape
        points = np.arange(ne * nq) if points is None else np.asarray(points)
        e, q = np.divmod(points, nq)
        Pe = basis_all[d.edofs[e]].reshape(points.size, nn, 3, basis_all.shape[1])
        return np.einsum("gaJ,gail->gliJ", d.dNdX[e, q], Pe, optimize=True)

    def point_stress(self, F: np.ndarray, points=None, with_tangent: bool = True):
        """First Piola stress ``P`` (n, 3, 3) and, with the tangent, ``AA = dP/dF``
        (n, 3, 3, 3, 3) at deformation gradients ``F`` (n, 3, 3) of ``points``."""
        fibres = self.point_fibres(points)
        if self.kernel == "compiled":
            P, AA, status, J, E = kernels.first_elasticity(
                np.ascontiguousarray(F), fibres, self._material, with_tangent
            )
            kernels.raise_on_status(status, J, E, self.material.k2)
            return P, (AA if with_tangent else None)
        if with_tangent:
            return first_elasticity(F, fibres, self.material)
        return F @ second_piola_kirchhoff(F, fibres, self.material), None

    def point_fibres(self, points=None) -> np.ndarray:
        """The fibre directions (n, n_families, 3) at quadrature ``points`` (flat
        indices; all when None), contiguous."""
        fibres = self.fibres.reshape(-1, *self.fibres.shape[2:])
        return np.ascontiguousarray(fibres if points is None else fibres[np.asarray(points)])

    def reduced_point_terms(self, q: np.ndarray, G: np.ndarray, wG: np.ndarray, fibres):
        """The sampled points' internal work in reduced coordinates, ``F_g = I + G_g q``:
        ``r = sum_g wG_g^T P(F_g)`` (l,) and ``k = sum_g wG_g^T AA(F_g) G_g`` (l, l), with
        ``G`` (n, 9, l) the :meth:`point_gradients` of the points with ``(i, J)`` as one
        row ``3 i + J`` before the mode index, contiguous, ``wG`` the same times the
        points' weights and volumes, and ``fibres`` their :meth:`point_fibres`."""
        if self.kernel == "compiled":
            r, k, status, J, E = kernels.reduced_point_terms(q, G, wG, fibres, self._material)
            kernels.raise_on_status(status, J, E, self.material.k2)
            return r, k
        F = np.eye(3) + (G @ q).reshape(-1, 3, 3)
        P, AA = first_elasticity(F, fibres, self.material)
        n = len(F)
        r = np.einsum("gIl,gI->l", wG, P.reshape(n, 9))
        return r, np.einsum("gIl,gIK,gKm->lm", wG, AA.reshape(n, 9, 9), G, optimize=True)

    def face_point_basis(self, basis_all: np.ndarray, faces, face_weights) -> tuple:
        """The pressure faces ``faces`` (weights ``face_weights``) at their quadrature
        points, in reduced coordinates: the reference tangents ``X_xi``, ``X_eta`` (n, 3),
        their derivatives ``B_xi``, ``B_eta`` and the basis ``B`` there (n, 3, l), and the
        face rule's weights times the faces' (n,); ``basis_all`` (n_dofs, l), the points
        of a face consecutive. With ``u = Psi q`` the current tangents are
        ``x_xi = X_xi + B_xi q`` and ``x_eta = X_eta + B_eta q``."""
        d = self.disc
        cells = d.pressure_cells[np.asarray(faces)]
        nf, nn = cells.size, d.cells.shape[1]
        X = d.points[d.cells[cells]]
        Pe = basis_all[d.edofs[cells]].reshape(nf, nn, 3, -1)
        l = Pe.shape[-1]
        dxi, deta = d.face_dxi[:, :, 0], d.face_dxi[:, :, 1]
        X_xi = np.einsum("qa,fai->fqi", dxi, X).reshape(-1, 3)
        X_eta = np.einsum("qa,fai->fqi", deta, X).reshape(-1, 3)
        B_xi, B_eta, B = (
            np.einsum("qa,fail->fqil", N, Pe).reshape(-1, 3, l) for N in (dxi, deta, d.face_values)
        )
        w = (np.asarray(face_weights)[:, None] * d.face_weights[None, :]).ravel()
        return X_xi, X_eta, B_xi, B_eta, B, w

    def reduced_face_tensors(self, basis_all: np.ndarray, faces, face_weights) -> tuple:
        """The follower pressure of ``faces`` (weights ``face_weights``) in reduced
        coordinates, exactly, as three tensors per unit pressure (MPa). The force
        ``f_a = int N_a (x_xi x x_eta)`` of ``assembly.follower_pressure_elements`` has
        tangents linear in ``q`` (:meth:`face_point_basis`), so its projection is
        quadratic in ``q``:

            Psi_f^T f_p = p (c0 + C1 q + Q(q, q)),   c0_c = sum_g w_g B_gc . (X_xi x X_eta),
            C1_cd = sum_g w_g B_gc . (B_xi,gd x X_eta + X_xi x B_eta,gd),
            Q_cde = sum_g w_g B_gc . (B_xi,gd x B_eta,ge),

        summed once over the faces' quadrature points ``g``; online an evaluation costs
        ``l^3`` products (:meth:`reduced_face_terms`) whatever the number of faces."""
        X_xi, X_eta, B_xi, B_eta, B, w = self.face_point_basis(basis_all, faces, face_weights)
        wB = B * w[:, None, None]
        c0 = np.einsum("gic,gi->c", wB, np.cross(X_xi, X_eta))
        dX = np.cross(B_xi, X_eta[:, :, None], axis=1) + np.cross(X_xi[:, :, None], B_eta, axis=1)
        C1 = np.einsum("gic,gid->cd", wB, dX)
        Q = np.stack(
            [
                np.einsum("gic,gie->ce", wB, np.cross(B_xi[:, :, d, None], B_eta, axis=1))
                for d in range(B.shape[2])
            ],
            axis=1,
        )
        return c0, C1, Q

    def reduced_face_terms(self, q: np.ndarray, tensors: tuple, pressure_kpa: float):
        """The follower pressure in reduced coordinates from :meth:`reduced_face_tensors`:
        ``r_p = p (c0 + C1 q + Q(q, q))`` and its derivative
        ``k_p = p (C1 + Q_cde q_e + Q_ced q_e)`` (``Psi_f^T K_p Psi_f``)."""
        c0, C1, Q = tensors
        p = pressure_kpa * KPA_TO_MPA
        Qq = Q @ q  # (c, d): sum_e Q_cde q_e
        return p * (c0 + (C1 + Qq) @ q), p * (C1 + Qq + q @ Q)

    def compile_kernels(self) -> None:
        """Compile (or load from numba's cache) every kernel the FOM and the ROMs call, on
        this problem's arrays at rest, so that a timed region measures the model and not
        the compiler."""
        if self.kernel != "compiled":
            return
        u, q, one = np.zeros(self.n_dofs), np.zeros(1), np.array([0])
        self.residual_and_tangent(u, 1.0)
        self.element_parts(u, 1.0, one, one)
        self.point_stress(np.eye(3)[None], one)
        G = np.zeros((1, 9, 1))
        self.reduced_point_terms(q, G, G, self.point_fibres(one))

    def _parts(self, u: np.ndarray, pressure_kpa: float, with_tangent: bool):
        """Assembled ``f_int``, ``f_ext`` (all dofs) and the free-dof tangent
        ``K = d(f_int - f_ext)/du`` (None without the tangent)."""
        fe, Ke, fp, Kp = self.element_parts(u, pressure_kpa, with_tangent=with_tangent)
        f_int = solid.scatter_vector(self.disc, fe)
        f_ext = solid.scatter_vector(self.disc, fp, self.disc.pressure_cells)
        f_ext += (pressure_kpa * KPA_TO_MPA) * self.endcap_per_mpa
        if not with_tangent:
            return f_int, f_ext, None
        Ke[self.disc.pressure_cells] -= Kp
        return f_int, f_ext, self.pattern.assemble(Ke)

    def residual_and_tangent(self, u: np.ndarray, load: float):
        """R_free, K_free, ||f_ext,free|| at displacement u and pressure ``load`` (kPa)."""
        f_int, f_ext, K = self._parts(u, load, True)
        R = (f_int - f_ext)[self.free]
        return R, K, float(np.linalg.norm(f_ext[self.free]))

    def forces(self, u: np.ndarray, pressure_kpa: float) -> tuple[np.ndarray, np.ndarray]:
        """Full internal and external force vectors (N) at (u, p)."""
        f_int, f_ext, _ = self._parts(u, pressure_kpa, False)
        return f_int, f_ext

    def tangent_and_load(self, u: np.ndarray, pressure_kpa: float):
        """Rebuild the free-dof tangent K and external load f at (u, p) (the G-ROM's K_i, f_i)."""
        _, f_ext, K = self._parts(u, pressure_kpa, True)
        return K, f_ext[self.free]


def build(
    geometry: SpheroidGeometry,
    material: HGOParameters,
    beta_deg: tuple[float, float, float],
    h: float,
    cell_type: str = "hexahedron20",
    layers: int = 1,
    intorder: int = 4,
    mesh: SpheroidMesh | None = None,
) -> TornSpheroid:
    """Assemble-ready torn spheroid for one fibre-angle set (beta_d, beta_m, beta_p)."""
    if mesh is None:
        mesh = spheroid_mesh(h, geometry, cell_type=cell_type, n_layers=layers)
    inner = np.flatnonzero(mesh.layer == 0)
    disc = solid.discretise(mesh.points, mesh.cells, mesh.cell_type, intorder, inner)
    n_dofs = disc.n_dofs
    fixed_mask = np.zeros(n_dofs, dtype=bool)
    for c in range(3):
        fixed_mask[3 * mesh.proximal_nodes + c] = True
    for c in range(2):
        fixed_mask[3 * mesh.distal_nodes + c] = True
    free = np.flatnonzero(~fixed_mask)
    free_index = np.full(n_dofs, -1, dtype=np.int64)
    free_index[free] = np.arange(free.size)
    pattern = solid.sparsity_pattern(free_index[disc.edofs], free.size)
    weights, area = face_integrals_of_shape_functions(
        mesh.points, mesh.cells, mesh.cell_type, mesh.distal_nodes
    )
    zt = geometry.truncation * geometry.axial_semi_axis
    r_inner = (
        geometry.equatorial_semi_axis * np.sqrt(1.0 - (zt / geometry.axial_semi_axis) ** 2)
        - geometry.wall_thickness / 2
    )
    endcap = np.zeros(n_dofs)
    endcap[3 * np.arange(mesh.points.shape[0]) + 2] = np.pi * r_inner**2 / area * weights
    fibres = fibre_directions(disc.x_quadrature, mesh.region, beta_deg, geometry)
    return TornSpheroid(
        mesh=mesh,
        disc=disc,
        material=material,
        fibres=fibres,
        free=free,
        fixed=np.flatnonzero(fixed_mask),
        endcap_per_mpa=endcap,
        pattern=pattern,
    )


def build_from_config(
    cfg: dict, parameter_set: str, h: float | None = None, mesh: SpheroidMesh | None = None
) -> TornSpheroid:
    """The scene of config ``cfg`` (``scenes.torn_spheroid``) for one named parameter set."""
    m = cfg["mesh"]
    return build(
        geometry_from_config(cfg),
        material_from_config(cfg),
        tuple(cfg["parameter_sets"][parameter_set]),
        h=m["h_mm"] if h is None else h,
        cell_type=m["cell_type"],
        layers=m["layers"],
        intorder=m["intorder"],
        mesh=mesh,
    )


@dataclass
class LoadPathResult:
    pressures_kpa: np.ndarray
    displacement: np.ndarray  # (n_pressures, n_dofs)
    records: list[LevelRecord]
    tangents: list[sp.csr_matrix]


def solve(problem: TornSpheroid, pressures_kpa, settings: NewtonSettings) -> LoadPathResult:
    """Newton with load continuation over the pressures (kPa), from the unloaded state."""
    p = np.asarray(pressures_kpa, dtype=float)
    us, Ks, records = solve_load_path(problem, p, settings, n_dofs=problem.n_dofs)
    return LoadPathResult(p, np.array(us), records, Ks)


def mesh_energy(problem: TornSpheroid, u: np.ndarray, K_free: sp.csr_matrix) -> float:
    """``E_h = 1/2 u^T K u`` on the free-dof system (the measure of [GROM] Fig. 2)."""
    uf = u[problem.free]
    return 0.5 * float(uf @ (K_free @ uf))


def view_point(problem: TornSpheroid) -> np.ndarray:
    """The point Fig. 9 looks at: the centre of the tear."""
    return problem.mesh.points[problem.mesh.hole_nodes].mean(axis=0)
