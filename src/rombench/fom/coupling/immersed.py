"""Immersed-body coupling of the FEMDEM solid and the finite-volume gas ([NIROM] sec. 2.3).

The solid lives on its own triangle mesh; the gas sees it through three fields on the
fluid grid, taken from the solid's current geometry (the velocity after every step, the
coverage whenever the solid has moved by a fraction of a sample spacing or a joint broke):

- solid volume fraction ``b`` of each cell, from ``S x S`` sample points per cell tested
  against the (exploded, possibly cracked) triangles; a point on an opened crack is gas;
- solid velocity ``u_s``, the mean over a cell's covered samples of the triangles'
  linearly interpolated nodal velocities;
- a Brinkman momentum source ([NIROM] eqs. 6, 7 and 11 are of this kind; docs/study.md
  appendix) ``s = b rho (u_s - u) / eta``, integrated exactly over a step for the pair of
  the cell's gas and the solid in it (:func:`brinkman`; stable for any relaxation time
  ``eta`` and any ratio of gas to solid mass). The momentum given to the gas,
  ``dM = rho (u_new - u)`` per unit volume, is taken from the solid: ``-dM`` times the
  cell area is split equally over the cell's covered samples and passed to the nodes
  with the samples' barycentric weights, so gas + solid momentum is conserved to
  round-off. The gas energy changes by minus the work that reaction does on the solid
  over the step (the solid's nodes move under it in explicit substeps; the work is
  ``dM`` times the cell's mean solid displacement per ``dt``, exact for a force held over
  the substeps), so gas + solid energy is conserved by the exchange and the kinetic
  energy it dissipates stays in the gas as heat. (The pair model's own estimate, the
  solid's kinetic-energy gain if the solid in the cell were a free lump, lost 3.4 % of
  the smoke blasting scene's energy by 20 ms with the block held and made 1.5 times it
  with the seal on and a relaxation time under one gas step.) Where the work would
  leave a cell with less than half the internal energy the pair model leaves, that half
  is kept and the energy added is counted (:attr:`Coupling.positivity_energy`).

Relaxation alone leaves the body porous: a pressure difference ``dp`` across it drives a
Darcy-like seepage of speed about ``eta dp / (rho dx)`` (a 1 GPa borehole empties through
0.8 m of rock in milliseconds). With ``seal=True`` the faces between two cells the solid
covers completely (every sample covered) pass no mass and no energy, and each of their
two cells sees a slip wall there (:func:`rombench.fom.gas.euler.rhs`): the body is
impermeable at the grid's resolution and gas reaches its inside only through
part-covered cells, i.e. where it is within a cell of a surface or of an opened crack.
The two wall pressures of a face differ; the gas's momentum change by their difference
(:attr:`wall_momentum`, set by :func:`rombench.fom.gas.euler.advance`) is taken from
the solid like the relaxation's. This is the zero-porosity limit of the porous-continuity
cure of Liu and Vasilyev (2007), taken on faces so that it costs no time-step reduction
(their finite porosity raises the wave speed inside the body by ``1 / sqrt(phi)``). It
needs a relaxation time of several gas steps: at 1 GPa with ``eta`` under one gas step,
the gas trapped against the sealed faces threw the held block into an oscillation
(docs/results.md).

Gas that enters a crack pushes its faces apart. The relaxation cannot say so: it acts on
a cell's solid as one force spread over its covered samples, so the two faces of a crack
in a cell are pushed the same way. With ``gas`` given, every broken joint whose midpoint
lies on an uncovered sample (the crack open beyond a sample spacing) and whose two faces
lie in one cell (a crack the grid does not resolve; along a wider one the relaxation of
the cells at each face pushes that face) carries the cell's gauge pressure
``p - reference_pressure`` on both faces, ``-p L n / 2`` on each face node
(:func:`crack_load`). The pair cancels while the faces are parallel; what does not, and
the work of all four forces over the step, are taken from the cell's gas (momentum and
energy), so the exchange still conserves both, and :attr:`Coupling.crack_work` counts it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from rombench.fom import fdem
from rombench.fom.gas import euler as eu
from rombench.fom.gas.euler import Grid


@dataclass(frozen=True)
class Coverage:
    """Which sample points of the fluid grid lie in which solid triangle."""

    fraction: np.ndarray  # (ny, nx) solid volume fraction b
    cell: np.ndarray  # (k,) flat cell index of each covered sample
    triangle: np.ndarray  # (k,) triangle that covers it
    weights: np.ndarray  # (k, 3) barycentric weights of the triangle's nodes
    count: np.ndarray  # (ny * nx,) covered samples per cell
    covered: np.ndarray  # (ny S, nx S) bool: the fine lattice's covered samples

    def in_gas(self, points: np.ndarray, grid: Grid) -> np.ndarray:
        """(k,) bool: ``points`` (k, 2) in the box whose lattice sample is not covered."""
        nsy, nsx = self.covered.shape
        sample = Grid(nsx, nsy, grid.x0, grid.x1, grid.y0, grid.y1).cell_of(points)
        return (sample >= 0) & ~self.covered.ravel()[np.maximum(sample, 0)]


def coverage(
    x: np.ndarray, grid: Grid, samples: int = 4, backend: str = "numpy", margin: float = 0.0
) -> Coverage:
    """Rasterize triangles ``x[3 t : 3 t + 3]`` (exploded node positions) on the grid.

    Sample ``(p, q)`` of the fine lattice sits at ``x0 + (p + 1/2) dx / S``; a sample inside
    two triangles (a shared edge, contact overlap) counts once, for the lower triangle index.
    A sample within distance ``margin`` of a triangle counts as inside it (weights clipped
    to the triangle): joints opened by less than ``2 margin`` stay closed to the gas.
    """
    S = samples
    ds_x, ds_y = grid.dx / S, grid.dy / S
    nsx, nsy = grid.nx * S, grid.ny * S
    if backend == "numba":
        from rombench.fom.fdem import kernels as fdem_kernels

        sample, tri, w = fdem_kernels.coverage_samples(
            x, grid.x0, grid.y0, ds_x, ds_y, nsx, nsy, margin
        )
        return _coverage_from_samples(sample, tri, w, grid, S)
    P = x.reshape(-1, 3, 2)
    lo, hi = P.min(axis=1) - margin, P.max(axis=1) + margin
    p0 = np.ceil((lo[:, 0] - grid.x0) / ds_x - 0.5).astype(int)
    q0 = np.ceil((lo[:, 1] - grid.y0) / ds_y - 0.5).astype(int)
    p1 = np.floor((hi[:, 0] - grid.x0) / ds_x - 0.5).astype(int)
    q1 = np.floor((hi[:, 1] - grid.y0) / ds_y - 0.5).astype(int)
    wx, wy = int(max(0, (p1 - p0).max()) + 1), int(max(0, (q1 - q0).max()) + 1)
    e1, e2 = P[:, 1] - P[:, 0], P[:, 2] - P[:, 0]
    det = e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0]
    # barycentric l_i >= -tol_i puts a point up to ``margin`` beyond the edge opposite node i
    tol = (
        margin
        * np.stack([np.hypot(*(e2 - e1).T), np.hypot(*e2.T), np.hypot(*e1.T)], 1)
        / np.abs(det)[:, None]
    )
    tri_all = np.arange(P.shape[0])
    found_sample, found_tri, found_w = [], [], []
    for a in range(wx):
        for b in range(wy):
            p, q = p0 + a, q0 + b
            ok = (p <= p1) & (q <= q1) & (p >= 0) & (q >= 0) & (p < nsx) & (q < nsy)
            if not ok.any():
                continue
            t = tri_all[ok]
            px = grid.x0 + (p[ok] + 0.5) * ds_x - P[t, 0, 0]
            py = grid.y0 + (q[ok] + 0.5) * ds_y - P[t, 0, 1]
            l1 = (px * e2[t, 1] - py * e2[t, 0]) / det[t]
            l2 = (e1[t, 0] * py - e1[t, 1] * px) / det[t]
            lam = np.stack([1 - l1 - l2, l1, l2], 1)
            inside = np.all(lam >= -tol[t], axis=1)
            lam = np.maximum(lam[inside], 0.0)
            found_sample.append(q[ok][inside] * nsx + p[ok][inside])
            found_tri.append(t[inside])
            found_w.append(lam / lam.sum(axis=1, keepdims=True))
    if found_sample:
        sample = np.concatenate(found_sample)
        tri = np.concatenate(found_tri)
        w = np.concatenate(found_w)
        order = np.lexsort((tri, sample))  # by sample, then triangle: the lowest index first
        sample, tri, w = sample[order], tri[order], w[order]
        sample, first = np.unique(sample, return_index=True)
        tri, w = tri[first], w[first]
    else:
        sample, tri, w = np.zeros(0, int), np.zeros(0, int), np.zeros((0, 3))
    return _coverage_from_samples(sample, tri, w, grid, S)


def _coverage_from_samples(sample, tri, w, grid: Grid, S: int) -> Coverage:
    sq, sp = np.divmod(sample, grid.nx * S)
    cell = (sq // S) * grid.nx + sp // S
    count = np.bincount(cell, minlength=grid.nx * grid.ny)
    covered = np.zeros(grid.ny * S * grid.nx * S, bool)
    covered[sample] = True
    return Coverage(
        fraction=(count / S**2).reshape(grid.ny, grid.nx),
        cell=cell,
        triangle=tri,
        weights=w,
        count=count,
        covered=covered.reshape(grid.ny * S, grid.nx * S),
    )


def solid_velocity(cov: Coverage, v: np.ndarray, grid: Grid, backend: str = "numpy") -> np.ndarray:
    """Mean solid velocity over each cell's covered samples: (2, ny, nx), 0 where none."""
    if backend == "numba":
        from rombench.fom.fdem import kernels as fdem_kernels

        out = fdem_kernels.sample_velocity_sum(
            cov.cell, cov.triangle, cov.weights, v, grid.nx * grid.ny
        ).T
    else:
        nodes = 3 * cov.triangle[:, None] + np.arange(3)
        vs = np.einsum("ka,kad->kd", cov.weights, v[nodes])
        out = np.zeros((2, grid.nx * grid.ny))
        for d in range(2):
            out[d] = np.bincount(cov.cell, weights=vs[:, d], minlength=grid.nx * grid.ny)
    with np.errstate(invalid="ignore", divide="ignore"):
        out = np.where(cov.count > 0, out / cov.count, 0.0)
    return out.reshape(2, grid.ny, grid.nx)


def distribute(
    cov: Coverage, impulse: np.ndarray, n_nodes: int, backend: str = "numpy"
) -> np.ndarray:
    """Nodal impulses (n_nodes, 2) from per-cell impulses (2, ny, nx): each cell's share
    is split equally over its covered samples, then by barycentric weights."""
    flat = impulse.reshape(2, -1)
    if backend == "numba":
        from rombench.fom.fdem import kernels as fdem_kernels

        return fdem_kernels.distribute_samples(
            cov.cell, cov.triangle, cov.weights, cov.count, np.ascontiguousarray(flat), n_nodes
        )
    with np.errstate(invalid="ignore", divide="ignore"):
        per_sample = (flat[:, cov.cell] / cov.count[cov.cell]).T  # (k, 2)
    out = np.zeros((n_nodes, 2))
    nodes = 3 * cov.triangle[:, None] + np.arange(3)
    np.add.at(out, nodes.ravel(), (cov.weights[:, :, None] * per_sample[:, None, :]).reshape(-1, 2))
    return out


def brinkman(
    U: np.ndarray,
    fraction: np.ndarray,
    us: np.ndarray,
    dt: float,
    eta: float,
    solid_density: float | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Exact relaxation of the gas velocity toward the solid's where ``fraction > 0``.

    Per cell, the gas (density ``rho``, velocity ``u``) and the solid in it (density
    ``rho_s b``, velocity ``u_s``) exchange momentum at the rate ``b rho (u - u_s) / eta``,
    solved exactly for the pair: the relative velocity decays by
    ``a = exp(-b dt (1 + r) / eta)``, ``r = rho / (rho_s b)``, about the pair's common
    velocity ``(r u + u_s) / (1 + r)``. Taking the solid's inertia into the exchange keeps
    it stable when a cell's gas outweighs the solid in it (a light fragment in a dense
    jet: the explicit one-sided form, ``r = 0``, overshoots by ``1 + r`` per step).
    ``solid_density=None`` is the infinitely heavy solid, ``u <- u_s + (u - u_s) exp(-b dt / eta)``.

    The gas energy changes by minus the solid's kinetic energy gain, ``dM . u_s - r rho |du|^2 / 2``
    per unit volume, so the pair's loss of kinetic energy stays in the gas as heat.
    Returns the new state and the momentum per unit volume given to the gas (2, ny, nx).
    """
    rho = U[0]
    u = U[1:3] / rho
    covered = fraction > 0
    if solid_density is None:
        r = np.zeros_like(rho)
    else:
        r = np.where(covered, rho / (solid_density * np.where(covered, fraction, 1.0)), 0.0)
    a = np.exp(-fraction * (1.0 + r) * dt / eta)
    u_new = (r * u + us) / (1.0 + r) + a / (1.0 + r) * (u - us)
    du = u_new - u
    dM = rho * du
    out = U.copy()
    out[1:3] = rho * u_new
    out[3] = U[3] + np.sum(dM * us, axis=0) - 0.5 * r * rho * np.sum(du**2, axis=0)
    return out, dM


@dataclass(frozen=True)
class CrackLoad:
    """The gas pressure on the faces of the open cracks it reaches, over one gas step."""

    cell: np.ndarray  # (k,) flat gas cell of each loaded joint (where its pressure is read)
    nodes: np.ndarray  # (k, 4) the joint's nodes a1, b1, a2, b2
    force: np.ndarray  # (k, 4, 2) force on each of them


def crack_load(solid: fdem.FDEMSolid, cov: Coverage, grid: Grid, pressure: np.ndarray) -> CrackLoad:
    """Pressure ``pressure`` (ny, nx; gauge) on both faces of every broken joint whose
    midpoint (the mean of its four nodes) lies in gas, i.e. on a lattice sample no
    triangle covers (the crack has opened beyond a sample spacing and twice the coverage
    margin, and the gas of that cell fills it), and whose two faces' midpoints lie in
    that same cell (a crack the grid does not resolve).

    A face of length ``L`` with outward normal ``n`` (out of its own triangle, into the
    crack) carries ``-p L n / 2`` on each of its two nodes (a uniform pressure on a linear
    edge). The two faces' forces cancel while they are parallel and of equal length; what
    is left, ``-p (L1 n1 + L2 n2)``, is the pressure's net force on the crack's walls, and
    :class:`Coupling` takes it from the gas of the cell, with the work of all four forces.
    """
    j = np.flatnonzero(solid.broken)
    nodes = solid.joints[j]
    x = solid.x
    mid = x[nodes].mean(axis=1)
    cell = grid.cell_of(mid)
    # a crack within one cell: wider, the gas resolves it and the relaxation of the cells
    # along each face gives that face its force
    same = (grid.cell_of(x[nodes[:, :2]].mean(axis=1)) == cell) & (
        grid.cell_of(x[nodes[:, 2:]].mean(axis=1)) == cell
    )
    reached = same & (cell >= 0) & cov.in_gas(mid, grid)
    j, nodes, cell = j[reached], nodes[reached], cell[reached]
    a1, b1, a2, b2 = nodes.T
    sign = solid.joint_sign[j][:, None]

    def normal_times_length(a, b):  # R90 (x_b - x_a): the joint's normal convention
        d = x[b] - x[a]
        return np.stack([-d[:, 1], d[:, 0]], -1)

    face1 = sign * normal_times_length(a1, b1)  # out of side 1, toward side 2
    face2 = -sign * normal_times_length(a2, b2)  # out of side 2, toward side 1
    P = 0.5 * pressure.ravel()[cell][:, None]
    force = np.stack([-P * face1, -P * face1, -P * face2, -P * face2], axis=1)
    return CrackLoad(cell=cell, nodes=nodes, force=force)


@dataclass(frozen=True)
class _Waiting:
    """What gas steps have given the solid and it has yet to receive (:class:`Coupling`):
    nodal impulses, the cells' momentum changes ``dM`` (per unit volume) whose work the gas
    pays when the solid moves, and the crack loads' impulses on their nodes."""

    impulse: np.ndarray  # (n_nodes, 2)
    dM: np.ndarray  # (2, ny, nx)
    crack_cell: np.ndarray  # (k,)
    crack_nodes: np.ndarray  # (k, 4)
    crack_impulse: np.ndarray  # (k, 4, 2)

    @classmethod
    def of(cls, impulse, dM, crack: CrackLoad | None, dt: float) -> _Waiting:
        impulse = impulse.copy()
        if crack is None:
            return cls(impulse, dM, np.zeros(0, int), np.zeros((0, 4), int), np.zeros((0, 4, 2)))
        np.add.at(impulse, crack.nodes.ravel(), dt * crack.force.reshape(-1, 2))
        return cls(impulse, dM, crack.cell, crack.nodes, dt * crack.force)

    def plus(self, earlier: _Waiting | None) -> _Waiting:
        if earlier is None:
            return self
        return _Waiting(
            self.impulse + earlier.impulse,
            self.dM + earlier.dM,
            np.concatenate([earlier.crack_cell, self.crack_cell]),
            np.concatenate([earlier.crack_nodes, self.crack_nodes]),
            np.concatenate([earlier.crack_impulse, self.crack_impulse]),
        )


class Coupling:
    """The solid as a source of the gas: called by :func:`rombench.fom.gas.euler.advance`
    after every accepted gas step of size ``dt`` (Lie splitting).

    Each call relaxes the gas toward the solid velocity (with the coverage of the solid at
    the start of the step), advances the solid under the reaction force, and updates the
    solid velocity on the grid. The solid keeps its own clock of fixed velocity-Verlet
    steps ``dt_solid`` (:func:`rombench.fom.fdem.step`): a gas step to ``t + dt`` takes the
    ``n`` of them that bring that clock nearest to ``t + dt`` (so it stays within
    ``dt_solid / 2`` of the gas's), under the force that gives the solid the impulse the
    gas gave up, ``impulse / (n dt_solid)``; where ``n`` is 0 (a gas step shorter than
    half a solid step) the impulse waits for the next step that moves the solid
    (:attr:`in_transit`). Steps of one size matter: sub-steps of ``dt / ceil(dt / dt_solid)``
    change with the gas step, and where the gas steps, shortened to land on the output
    times, repeated a pattern every output interval, that pumped the solid's modes near
    ``omega dt_out = pi`` (a parametric resonance) and broke the energy budget at
    sub-steps above 0.1 of the explicit limit (docs/results.md). With ``seal``, :attr:`sealed_faces` closes the faces between fully
    covered cells (module docstring); ``margin`` (in sample spacings) is the coverage's
    tolerance (:func:`coverage`), so that joints opened elastically by a fraction of a
    millimetre do not open a row of samples that happens to lie on them. The coverage itself is recomputed when a node has moved by more than
    ``refresh_tolerance`` times the sample spacing since it was last computed, or a joint broke (a
    finer update could not change which samples are covered by more than that).
    """

    def __init__(
        self,
        solid: fdem.FDEMSolid,
        grid: Grid,
        relaxation_time: float,
        samples: int = 4,
        seal: bool = False,
        margin: float = 0.0,
        solid_safety: float = 0.8,
        refresh_tolerance: float = 0.25,
        *,
        gas: eu.Gas | None = None,
        reference_pressure: float = 0.0,
    ) -> None:
        if not relaxation_time > 0:
            raise ValueError(f"relaxation_time must be > 0, got {relaxation_time}")
        self.solid, self.grid, self.eta, self.samples = solid, grid, relaxation_time, samples
        self.seal = seal
        self.margin = margin * min(grid.dx, grid.dy) / samples
        self.dt_solid = fdem.stable_time_step(solid, solid_safety)
        self.tolerance = refresh_tolerance * min(grid.dx, grid.dy) / samples
        self.substeps = 0
        self.solid_time: float | None = None  # the solid's clock (set by the first step)
        self._waiting: _Waiting | None = None  # impulses of gas steps that moved no solid
        self.coverage_updates = 0
        self.escaped = np.zeros(solid.n_triangles, bool)
        self.retired_energy = 0.0  # kinetic energy of the retired triangles (J per unit depth)
        self.positivity_energy = 0.0  # energy the exchange added to keep pressures positive
        self.wall_momentum = None  # set by euler.advance: what the sealed faces gave the gas
        self.crack_gas, self.reference_pressure = gas, reference_pressure
        self.crack_work = 0.0  # work the gas did on the faces of open cracks (J per unit depth)
        self._update_coverage()
        self.us = solid_velocity(self.cov, self.solid.v, self.grid, self.solid.backend)

    def _update_coverage(self) -> None:
        self.cov = coverage(self.solid.x, self.grid, self.samples, self.solid.backend, self.margin)
        self.sealed_faces = eu.sealed_faces(self.cov.fraction >= 1.0) if self.seal else None
        self._x_cov = self.solid.x.copy()
        self._n_broken = int(np.count_nonzero(self.solid.broken))
        self.coverage_updates += 1

    def refresh(self) -> None:
        moved = np.abs(self.solid.x - self._x_cov).max()
        if moved > self.tolerance or np.count_nonzero(self.solid.broken) != self._n_broken:
            self._update_coverage()
        self.us = solid_velocity(self.cov, self.solid.v, self.grid, self.solid.backend)

    @property
    def fraction(self) -> np.ndarray:
        return self.cov.fraction

    @property
    def in_transit(self) -> np.ndarray:
        """(2,) momentum the gas has given up that the solid has not yet received (the
        impulses of gas steps too short to move it; zero after any step that did)."""
        w = self._waiting
        if w is None:
            return np.zeros(2)
        return w.impulse.sum(axis=0)

    def __call__(self, U: np.ndarray, t: float, dt: float) -> np.ndarray:
        U_new, dM = brinkman(
            U, self.cov.fraction, self.us, dt, self.eta, self.solid.material.density
        )
        if self.seal and self.wall_momentum is not None:
            dM = dM + self.wall_momentum  # the sealed faces' pressure difference acts on it
            self.wall_momentum = None
        impulse = -distribute(
            self.cov, dM * self.grid.cell_area, self.solid.x.shape[0], self.solid.backend
        )
        crack = None
        if self.crack_gas is not None and self.solid.breakable:
            gauge = eu.primitive(U, self.crack_gas)[3] - self.reference_pressure
            crack = crack_load(self.solid, self.cov, self.grid, gauge)
            # the net force of the pair comes out of the cell that gave it, now
            n_cells, A = self.grid.nx * self.grid.ny, self.grid.cell_area
            net = crack.force.sum(axis=1)
            for d in range(2):
                given = np.bincount(crack.cell, weights=net[:, d], minlength=n_cells)
                U_new[1 + d] -= (given * dt / A).reshape(U_new[0].shape)
        waiting = _Waiting.of(impulse, dM, crack, dt).plus(self._waiting)
        if self.solid_time is None:
            self.solid_time = t
        n = math.floor((t + dt - self.solid_time) / self.dt_solid + 0.5)
        if n <= 0:  # the solid stays: a later step gives it what this one took from the gas
            self._waiting = waiting
            exact = U[3].copy()  # no work done: the kinetic energy the pair lost is heat
        else:
            self._waiting = None
            exact = U[3] + self._advance_solid(waiting, n)
        internal = U_new[3] - 0.5 * np.sum(U_new[1:3] ** 2, axis=0) / U_new[0]  # pair model's
        # where that would leave less than half the internal energy the pair model leaves
        # (a solid surface that turned within the step under dense gas), keep the half:
        # the energy this adds is counted (:attr:`positivity_energy`, in the budget)
        kinetic = 0.5 * np.sum(U_new[1:3] ** 2, axis=0) / U_new[0]
        floor = kinetic + 0.5 * internal
        U_new[3] = np.maximum(exact, floor)
        self.positivity_energy += float(np.sum(U_new[3] - exact) * self.grid.cell_area)
        self._retire_escaped()
        self.refresh()
        return U_new

    def _advance_solid(self, waiting: _Waiting, n: int) -> np.ndarray:
        """``n`` solid steps under the waiting impulses held as forces over them; returns
        the energy per unit area each cell's gas gives up: the work its reaction did on the
        solid, ``force . (x_end - x_start)`` (exact for a force held over the steps)
        through the same samples, i.e. ``dM`` times the cell's mean solid displacement over
        the steps' duration (in place of the pair model's estimate in ``brinkman``; the
        rest of the gas's kinetic energy change stays in it as heat), and the crack
        loads' work on the faces of its open cracks."""
        duration = n * self.dt_solid
        force = waiting.impulse / duration
        x_start = self.solid.x.copy()
        for _ in range(n):
            fdem.step(self.solid, self.dt_solid, force)
        self.substeps += n
        self.solid_time += duration
        moved = self.solid.x - x_start
        us = solid_velocity(self.cov, moved / duration, self.grid, self.solid.backend)
        given = np.sum(waiting.dM * us, axis=0)
        if waiting.crack_cell.size:
            work = np.sum(waiting.crack_impulse * moved[waiting.crack_nodes], axis=(1, 2))
            work /= duration
            n_cells, A = self.grid.nx * self.grid.ny, self.grid.cell_area
            cells = np.bincount(waiting.crack_cell, weights=work, minlength=n_cells) / A
            given = given - cells.reshape(given.shape)
            self.crack_work += float(work.sum())
        return given

    def _retire_escaped(self) -> None:
        """Hold still the triangles whose centroid has left the gas box by a cell: no gas
        acts on them any more, and a free spinning fragment would otherwise outrun the
        explicit solid step (their kinetic energy leaves the model, into
        :attr:`retired_energy`; :attr:`escaped`)."""
        g = self.grid
        c = self.solid.x.reshape(-1, 3, 2).mean(axis=1)
        out = (
            (c[:, 0] < g.x0 - g.dx)
            | (c[:, 0] > g.x1 + g.dx)
            | (c[:, 1] < g.y0 - g.dy)
            | (c[:, 1] > g.y1 + g.dy)
        )
        new = out & ~self.escaped
        if new.any():
            nodes = (3 * np.flatnonzero(new)[:, None] + np.arange(3)).ravel()
            self.escaped |= new
            v = self.solid.v[nodes]
            self.retired_energy += float(0.5 * np.sum(self.solid.mass[nodes, None] * v * v))
            self.solid.fixed[nodes] = True
            self.solid.v[nodes] = 0.0
