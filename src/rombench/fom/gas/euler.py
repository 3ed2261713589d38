"""2-D compressible flow on a uniform Cartesian grid: finite volumes, HLLC, SSP Runge-Kutta.

Conservation laws ([NIROM] eqs. 1-3, the Fluidity FOM's equations, here in finite-volume
form): ``d_t U + d_x F(U) + d_y G(U) = d_x F_v + d_y G_v`` with ``U = (rho, rho u, rho v,
E)``, ideal gas ``p = (gamma - 1)(E - rho |u|^2 / 2)``, and the viscous fluxes of a
Newtonian gas with Stokes' hypothesis and Fourier conduction (``k = mu c_p / Pr``).

Discretisation (choices of rombench, documented in docs/study.md):
- primitive variables ``(rho, u, v, p)`` reconstructed piecewise linearly with a slope
  limiter (minmod, van Leer or monotonized central), two ghost layers;
- HLLC fluxes (Toro, "Riemann Solvers and Numerical Methods for Fluid Dynamics", ch. 10.4)
  with Einfeldt wave-speed bounds (Roe-averaged speeds), robust at large pressure ratios;
- viscous fluxes by central differences on the faces (tangential derivatives averaged from
  the two neighbouring cells);
- SSP-RK2 (Heun) or SSP-RK3 (Shu-Osher) in time, ``dt`` from the CFL number (and the
  viscous limit), shortened to land exactly on every output time;
- positivity: a face whose reconstructed density or pressure is not positive on either
  side falls back to first order there; a step that still produces an invalid cell is
  redone at first order, then with halved ``dt``; if none of that helps the run stops with
  :class:`FlowStateError` naming the time, the cell and its state.
- boundaries per side: ``wall`` (slip, adiabatic: mirrored ghosts and a flux with zero
  mass, tangential momentum and energy components, so a closed box conserves mass and
  energy to round-off), ``open`` (transmissive, zero-gradient ghosts), ``far_field``
  (characteristic: the incoming Riemann invariant, and on inflow the entropy, from a gas
  at rest at ambient pressure and density, :class:`FarField`; Blazek, "Computational Fluid
  Dynamics: Principles and Applications", sec. 8.4) and ``periodic``. :func:`rhs` can
  report the mass, momentum and energy leaving through each side, :func:`advance`
  integrates them over its steps.

Arrays are ``(4, ny, nx)``: index ``[k, j, i]`` is variable ``k`` in the cell of row ``j``
(``y``) and column ``i`` (``x``).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from rombench.errors import FlowStateError

SIDES = ("left", "right", "bottom", "top")
BOUNDARY_KINDS = ("wall", "open", "far_field", "periodic")
LIMITERS = ("minmod", "vanleer", "mc", "none")
N_GHOST = 2


def speed(velocity: np.ndarray) -> np.ndarray:
    """``|u|`` per cell of node-major velocity rows (..., 2 n_cells) -> (..., n_cells)."""
    v = velocity.reshape(*velocity.shape[:-1], -1, 2)
    return np.hypot(v[..., 0], v[..., 1])


@dataclass(frozen=True)
class Gas:
    """Ideal gas: ``gamma``, specific gas constant ``R``, viscosity ``mu``, Prandtl number."""

    gamma: float = 1.4
    gas_constant: float = 1.0
    viscosity: float = 0.0
    prandtl: float = 0.72

    def __post_init__(self) -> None:
        if not self.gamma > 1.0:
            raise ValueError(f"gamma must be > 1, got {self.gamma}")
        if not self.gas_constant > 0.0 or self.viscosity < 0.0 or not self.prandtl > 0.0:
            raise ValueError(f"invalid gas {self}")

    @property
    def cp(self) -> float:
        return self.gamma * self.gas_constant / (self.gamma - 1.0)

    @property
    def conductivity(self) -> float:
        return self.viscosity * self.cp / self.prandtl


@dataclass(frozen=True)
class Grid:
    """Uniform Cartesian grid of ``nx x ny`` cells on ``[x0, x1] x [y0, y1]``."""

    nx: int
    ny: int
    x0: float
    x1: float
    y0: float
    y1: float

    def __post_init__(self) -> None:
        if self.nx < 1 or self.ny < 1 or not (self.x1 > self.x0 and self.y1 > self.y0):
            raise ValueError(f"invalid grid {self}")

    @property
    def dx(self) -> float:
        return (self.x1 - self.x0) / self.nx

    @property
    def dy(self) -> float:
        return (self.y1 - self.y0) / self.ny

    @property
    def cell_area(self) -> float:
        return self.dx * self.dy

    def cell_of(self, points: np.ndarray) -> np.ndarray:
        """(k,) flat index ``j nx + i`` of the cell holding each of ``points`` (k, 2); -1
        outside the grid."""
        i = np.floor((points[:, 0] - self.x0) / self.dx).astype(int)
        j = np.floor((points[:, 1] - self.y0) / self.dy).astype(int)
        inside = (i >= 0) & (i < self.nx) & (j >= 0) & (j < self.ny)
        return np.where(inside, j * self.nx + i, -1)

    def centres(self) -> tuple[np.ndarray, np.ndarray]:
        """Cell-centre coordinates ``(X, Y)``, each ``(ny, nx)``."""
        x = self.x0 + (np.arange(self.nx) + 0.5) * self.dx
        y = self.y0 + (np.arange(self.ny) + 0.5) * self.dy
        return np.meshgrid(x, y)


BACKENDS = ("numpy", "numba")
#: ``hllc`` everywhere, or ``hllc_hlle``: HLLE on the faces beside a strong shock that runs
#: across them (the cure of HLLC's odd-even decoupling, the carbuncle; see
#: :func:`hlle_faces`).
FLUXES = ("hllc", "hllc_hlle")
#: A cell is in a strong shock along an axis when min(p) / max(p) of it and its two
#: neighbours along that axis is below this (a pressure jump of more than 2 across 3 cells).
SHOCK_PRESSURE_RATIO = 0.5


@dataclass(frozen=True)
class Scheme:
    """Numerical settings: limiter, Runge-Kutta order (1, 2 or 3), CFL number, and the
    backend of the right-hand side (``numpy``: the reference; ``numba``: the same fluxes
    compiled, :mod:`rombench.fom.gas.kernels`), and the flux (default ``hllc_hlle``, the
    config's: HLLC with HLLE on the faces beside a strong shock; plain ``hllc`` decouples
    odd and even rows there)."""

    limiter: str = "minmod"
    rk_order: int = 2
    cfl: float = 0.4
    backend: str = "numpy"
    flux: str = "hllc_hlle"

    def __post_init__(self) -> None:
        if self.limiter not in LIMITERS:
            raise ValueError(f"limiter must be one of {LIMITERS}, got {self.limiter!r}")
        if self.rk_order not in (1, 2, 3):
            raise ValueError(f"rk_order must be 1, 2 or 3, got {self.rk_order}")
        if not 0.0 < self.cfl <= 1.0:
            raise ValueError(f"cfl must be in (0, 1], got {self.cfl}")
        if self.backend not in BACKENDS:
            raise ValueError(f"backend must be one of {BACKENDS}, got {self.backend!r}")
        if self.flux not in FLUXES:
            raise ValueError(f"flux must be one of {FLUXES}, got {self.flux!r}")


@dataclass(frozen=True)
class FarField:
    """The ambient gas a ``far_field`` side sees: at rest, ``density`` and ``pressure``;
    ``relaxation`` (0 to 1) is how much of the incoming invariant it sets (1: all of it,
    the classic far-field condition; 0: none, the incoming wave is the cell's own, as
    ``open``; in between a partially non-reflecting condition in the spirit of Poinsot
    and Lele, J. Comput. Phys. 101, 1992, that pulls the boundary toward ambient slowly)."""

    density: float
    pressure: float
    relaxation: float = 1.0

    def __post_init__(self) -> None:
        if not (self.density > 0.0 and self.pressure > 0.0):
            raise ValueError(f"far field needs a positive density and pressure, got {self}")
        if not 0.0 <= self.relaxation <= 1.0:
            raise ValueError(f"far field relaxation must be in [0, 1], got {self.relaxation}")


#: A side's condition: a kind of :data:`BOUNDARY_KINDS`, or the :class:`FarField` state of a
#: ``far_field`` side.
Boundary = str | FarField


def boundary_kind(side: Boundary) -> str:
    return "far_field" if isinstance(side, FarField) else side


def check_boundaries(
    bc: dict[str, Boundary], far_field: FarField | None = None
) -> dict[str, Boundary]:
    """Validate a ``{side: kind}`` mapping (periodic sides must come in pairs); a side
    named ``far_field`` takes the state ``far_field`` (which it then needs)."""
    if set(bc) != set(SIDES):
        raise ValueError(f"boundaries must name exactly the sides {SIDES}, got {sorted(bc)}")
    bc = dict(bc)
    for side, kind in bc.items():
        if kind == "far_field":
            if far_field is None:
                raise ValueError(f"boundary {side!r}: far_field needs the ambient state")
            bc[side] = kind = far_field
        if boundary_kind(kind) not in BOUNDARY_KINDS:
            raise ValueError(
                f"boundary {side!r}: kind must be one of {BOUNDARY_KINDS}, got {kind!r}"
            )
    for a, b in (("left", "right"), ("bottom", "top")):
        if (bc[a] == "periodic") != (bc[b] == "periodic"):
            raise ValueError(f"boundaries {a!r} and {b!r}: periodic must be set on both")
    return bc


# ----------------------------------------------------------------------------- state


def primitive(U: np.ndarray, gas: Gas) -> np.ndarray:
    """``(rho, u, v, p)`` from ``(rho, rho u, rho v, E)``."""
    rho = U[0]
    u = U[1] / rho
    v = U[2] / rho
    p = (gas.gamma - 1.0) * (U[3] - 0.5 * rho * (u * u + v * v))
    return np.stack([rho, u, v, p])


def conservative(W: np.ndarray, gas: Gas) -> np.ndarray:
    """``(rho, rho u, rho v, E)`` from ``(rho, u, v, p)``."""
    rho, u, v, p = W
    E = p / (gas.gamma - 1.0) + 0.5 * rho * (u * u + v * v)
    return np.stack([rho, rho * u, rho * v, E])


def invalid_cells(U: np.ndarray, gas: Gas) -> np.ndarray:
    """Mask of cells with non-finite values or non-positive density or pressure."""
    with np.errstate(all="ignore"):
        W = primitive(U, gas)
        bad = ~np.all(np.isfinite(U), axis=0) | ~(W[0] > 0.0) | ~(W[3] > 0.0)
    return bad


def sound_speed(W: np.ndarray, gas: Gas) -> np.ndarray:
    return np.sqrt(gas.gamma * W[3] / W[0])


# ----------------------------------------------------------------------------- ghosts


def far_field_state(W: np.ndarray, normal: int, outward: float, far: FarField, gamma: float):
    """Boundary state of edge cells ``W`` (4, ...) against the ambient gas ``far``.

    With ``u_n`` the outward normal velocity (component ``normal`` times ``outward`` = +-1)
    and ``c`` the sound speed: supersonic outflow takes the cell's state, supersonic
    inflow the ambient one; otherwise the outgoing invariant ``R+ = u_n + 2 c/(gamma - 1)``
    comes from the cell and the incoming ``R- = -2 c_a/(gamma - 1)`` from the gas at rest
    (blended with the cell's own ``u_n - 2 c/(gamma - 1)`` by ``far.relaxation``),
    ``u_b = (R+ + R-)/2``, ``c_b = (gamma - 1)(R+ - R-)/4``, and the entropy ``p/rho^gamma``
    and the tangential velocity come from upstream (the cell on outflow, the ambient gas
    on inflow).
    """
    rho, p = W[0], W[3]
    un = outward * W[normal]
    c = np.sqrt(gamma * p / rho)
    ca = np.sqrt(gamma * far.pressure / far.density)
    r_plus = un + 2.0 * c / (gamma - 1.0)
    r_minus_cell = un - 2.0 * c / (gamma - 1.0)
    r_minus = r_minus_cell + far.relaxation * (-2.0 * ca / (gamma - 1.0) - r_minus_cell)
    ub = 0.5 * (r_plus + r_minus)
    cb = 0.25 * (gamma - 1.0) * (r_plus - r_minus)
    out_flow = ub > 0.0
    entropy = np.where(out_flow, p / rho**gamma, far.pressure / far.density**gamma)
    rho_b = (cb**2 / (gamma * entropy)) ** (1.0 / (gamma - 1.0))
    B = np.empty_like(W)
    B[0] = rho_b
    B[3] = rho_b * cb**2 / gamma
    B[normal] = outward * ub
    tangential = 3 - normal
    B[tangential] = np.where(out_flow, W[tangential], 0.0)
    ambient = np.zeros_like(W)
    ambient[0], ambient[3] = far.density, far.pressure
    B = np.where(un >= c, W, np.where(un <= -c, ambient, B))
    return B


def _pad_axis(
    W: np.ndarray, axis: int, lo: Boundary, hi: Boundary, normal: int, gamma: float
) -> np.ndarray:
    """Two ghost layers along ``axis`` (-1: x, -2: y) of primitive ``W``.

    ``wall``: mirror image with the normal velocity (component ``normal``) negated;
    ``open``: copies of the edge cell; ``far_field``: both layers hold
    :func:`far_field_state` of the edge cell; ``periodic``: the opposite edge.
    """
    g = N_GHOST
    n = W.shape[axis]
    take = lambda idx: np.take(W, idx, axis=axis)

    def ghosts(kind: Boundary, low: bool) -> np.ndarray:
        if isinstance(kind, FarField):
            edge = take(np.zeros(g, int) if low else np.full(g, n - 1))
            return far_field_state(edge, normal, -1.0 if low else 1.0, kind, gamma)
        if kind == "periodic":
            idx = np.arange(n - g, n) if low else np.arange(g)
            return take(idx)
        if kind == "open":
            idx = np.zeros(g, int) if low else np.full(g, n - 1)
            return take(idx)
        idx = np.arange(g - 1, -1, -1) if low else np.arange(n - 1, n - 1 - g, -1)
        out = take(idx).copy()
        out[normal] *= -1.0
        return out

    return np.concatenate([ghosts(lo, True), W, ghosts(hi, False)], axis=axis)


def pad(W: np.ndarray, bc: dict[str, Boundary], gamma: float = 1.4) -> np.ndarray:
    """``W`` (4, ny, nx) with two ghost layers on every side: (4, ny + 4, nx + 4);
    ``gamma`` is the gas's (far-field sides need it)."""
    Wx = _pad_axis(W, -1, bc["left"], bc["right"], 1, gamma)
    return _pad_axis(Wx, -2, bc["bottom"], bc["top"], 2, gamma)


# ----------------------------------------------------------------------------- reconstruction


def limited_slope(dl: np.ndarray, dr: np.ndarray, limiter: str) -> np.ndarray:
    """Limited slope of a cell from its left and right differences (TVD limiters)."""
    if limiter == "none":
        return np.zeros_like(dl)
    same = dl * dr > 0.0
    if limiter == "minmod":
        s = np.where(np.abs(dl) < np.abs(dr), dl, dr)
    elif limiter == "vanleer":
        with np.errstate(divide="ignore", invalid="ignore"):
            s = 2.0 * dl * dr / (dl + dr)
    else:  # monotonized central
        s = np.sign(dl) * np.minimum(
            np.minimum(2 * np.abs(dl), 2 * np.abs(dr)), 0.5 * np.abs(dl + dr)
        )
    return np.where(same, s, 0.0)


def face_states(Wp: np.ndarray, limiter: str) -> tuple[np.ndarray, np.ndarray]:
    """Left and right states on the ``n + 1`` faces along the last axis of padded ``Wp``.

    ``Wp`` has ``n + 4`` cells along its last axis (two ghosts each side). Faces whose
    reconstructed density or pressure is not positive on either side get the cell averages
    (first order) on both sides.
    """
    dl = Wp[..., 1:-1] - Wp[..., :-2]
    dr = Wp[..., 2:] - Wp[..., 1:-1]
    s = limited_slope(dl, dr, limiter)  # slopes of padded cells 1 .. n + 2
    c = Wp[..., 1:-1]
    WL = c[..., :-1] + 0.5 * s[..., :-1]  # faces between padded cells j, j + 1, j = 1..n+1
    WR = c[..., 1:] - 0.5 * s[..., 1:]
    bad = (WL[0] <= 0.0) | (WL[3] <= 0.0) | (WR[0] <= 0.0) | (WR[3] <= 0.0)
    if np.any(bad):
        WL = np.where(bad, c[..., :-1], WL)
        WR = np.where(bad, c[..., 1:], WR)
    return WL, WR


# ----------------------------------------------------------------------------- fluxes


def euler_flux(W: np.ndarray, gas: Gas) -> np.ndarray:
    """Physical flux normal to the face of state ``(rho, u_n, u_t, p)``."""
    rho, un, ut, p = W
    E = p / (gas.gamma - 1.0) + 0.5 * rho * (un * un + ut * ut)
    m = rho * un
    return np.stack([m, m * un + p, m * ut, un * (E + p)])


def einfeldt_speeds(WL: np.ndarray, WR: np.ndarray, gas: Gas) -> tuple[np.ndarray, np.ndarray]:
    """Einfeldt's wave-speed bounds ``S_L = min(u_L - c_L, u~ - c~)``, ``S_R = max(u_R + c_R,
    u~ + c~)`` with Roe averages ``~`` (Toro 2009, eq. 10.52)."""
    g = gas.gamma
    rl, ul, vl, pl = WL
    rr, ur, vr, pr = WR
    cl = np.sqrt(g * pl / rl)
    cr = np.sqrt(g * pr / rr)
    El = pl / (g - 1.0) + 0.5 * rl * (ul * ul + vl * vl)
    Er = pr / (g - 1.0) + 0.5 * rr * (ur * ur + vr * vr)
    sl_, sr_ = np.sqrt(rl), np.sqrt(rr)
    wsum = sl_ + sr_
    u_roe = (sl_ * ul + sr_ * ur) / wsum
    v_roe = (sl_ * vl + sr_ * vr) / wsum
    H_roe = (sl_ * (El + pl) / rl + sr_ * (Er + pr) / rr) / wsum
    c_roe = np.sqrt(np.maximum((g - 1.0) * (H_roe - 0.5 * (u_roe**2 + v_roe**2)), 0.0))
    return np.minimum(ul - cl, u_roe - c_roe), np.maximum(ur + cr, u_roe + c_roe)


def hllc_flux(WL: np.ndarray, WR: np.ndarray, gas: Gas) -> np.ndarray:
    """HLLC flux (Toro 2009, eqs. 10.37-10.39) with Einfeldt wave-speed bounds.

    States are ``(rho, u_n, u_t, p)`` with ``u_n`` the velocity normal to the face; the
    flux is ``(mass, normal momentum, tangential momentum, energy)``.
    """
    g = gas.gamma
    rl, ul, vl, pl = WL
    rr, ur, vr, pr = WR
    El = pl / (g - 1.0) + 0.5 * rl * (ul * ul + vl * vl)
    Er = pr / (g - 1.0) + 0.5 * rr * (ur * ur + vr * vr)
    SL, SR = einfeldt_speeds(WL, WR, gas)
    dl = rl * (SL - ul)
    dr = rr * (SR - ur)
    S_star = (pr - pl + ul * dl - ur * dr) / (dl - dr)

    def star_flux(rho, un, ut, p, E, S, d):
        F = euler_flux(np.stack([rho, un, ut, p]), gas)
        coef = d / (S - S_star)  # rho (S - u) / (S - S*)
        Us = np.stack(
            [coef, coef * S_star, coef * ut, coef * (E / rho + (S_star - un) * (S_star + p / d))]
        )
        U = np.stack([rho, rho * un, rho * ut, E])
        return F + S * (Us - U), F

    FsL, FL = star_flux(rl, ul, vl, pl, El, SL, dl)
    FsR, FR = star_flux(rr, ur, vr, pr, Er, SR, dr)
    return np.where(SL >= 0.0, FL, np.where(S_star >= 0.0, FsL, np.where(SR > 0.0, FsR, FR)))


def hlle_flux(WL: np.ndarray, WR: np.ndarray, gas: Gas) -> np.ndarray:
    """HLLE flux (Toro 2009, eq. 10.21) with the Einfeldt bounds of :func:`hllc_flux`:
    ``(S_R F_L - S_L F_R + S_L S_R (U_R - U_L)) / (S_R - S_L)`` for ``S_L < 0 < S_R``.
    It has no contact wave, hence the dissipation that damps odd-even decoupling."""
    g = gas.gamma
    SL, SR = einfeldt_speeds(WL, WR, gas)
    FL, FR = euler_flux(WL, gas), euler_flux(WR, gas)

    def conserved(W):
        rho, un, ut, p = W
        return np.stack([rho, rho * un, rho * ut, p / (g - 1.0) + 0.5 * rho * (un * un + ut * ut)])

    SLm, SRp = np.minimum(SL, 0.0), np.maximum(SR, 0.0)
    return (SRp * FL - SLm * FR + SLm * SRp * (conserved(WR) - conserved(WL))) / (SRp - SLm)


def hlle_faces(Wp: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The faces that take the HLLE flux under ``flux: hllc_hlle``: ``(x faces (ny, nx + 1),
    y faces (ny + 1, nx))`` of the padded primitive state ``Wp``.

    A face normal to y (x) is beside a strong shock running along x (y) when one of its two
    cells has ``min(p) / max(p) < SHOCK_PRESSURE_RATIO`` over itself and its neighbours
    along x (y): there HLLC's missing dissipation across the face lets a grid-aligned shock
    break up (Quirk 1994; the switch of Kim, Kim, Rho and Kim 2003 in its simplest form).
    Faces normal to the shock keep HLLC, and so its sharp contacts."""
    p = Wp[3]

    def strong(axis: int) -> np.ndarray:
        # over the interior cells and one ghost layer across the other axis
        lo, mid, hi = (np.roll(p, s, axis=axis) for s in (1, 0, -1))
        ratio = np.minimum(np.minimum(lo, mid), hi) / np.maximum(np.maximum(lo, mid), hi)
        return ratio < SHOCK_PRESSURE_RATIO

    g = N_GHOST
    along_x, along_y = strong(1), strong(0)
    sy = along_y[g:-g, g - 1 : -g + 1]  # (ny, nx + 2): cells left and right of x faces
    sx = along_x[g - 1 : -g + 1, g:-g]  # (ny + 2, nx): cells below and above y faces
    return sy[:, :-1] | sy[:, 1:], sx[:-1, :] | sx[1:, :]


def viscous_flux(Wp: np.ndarray, gas: Gas, dn: float, dt_: float) -> np.ndarray:
    """Viscous flux ``(0, tau_nn, tau_nt, u_n tau_nn + u_t tau_nt - q_n)`` on the faces
    along the last axis of padded ``Wp`` (components ``(rho, u_n, u_t, p)``).

    Normal derivatives: the two-cell difference across the face; tangential derivatives:
    the mean of the two cells' central differences (``dn``, ``dt_``: spacings normal and
    tangential to the face). Returns ``(4, m, n + 1)`` for the ``m`` interior rows.
    """
    mu, k = gas.viscosity, gas.conductivity
    rho, un, ut, p = Wp
    T = p / (rho * gas.gas_constant)
    inner = slice(N_GHOST, -N_GHOST)
    faces = slice(N_GHOST - 1, -N_GHOST)  # left cells of the n + 1 faces

    def normal_diff(q):
        return (q[inner, N_GHOST : -N_GHOST + 1 or None] - q[inner, faces]) / dn

    def tangential_diff(q):
        d = (q[N_GHOST + 1 : -N_GHOST + 1 or None] - q[N_GHOST - 1 : -N_GHOST - 1]) / (2 * dt_)
        return 0.5 * (d[:, faces] + d[:, N_GHOST : -N_GHOST + 1 or None])

    def face_mean(q):
        return 0.5 * (q[inner, faces] + q[inner, N_GHOST : -N_GHOST + 1 or None])

    dun_n, dut_n, dT_n = normal_diff(un), normal_diff(ut), normal_diff(T)
    dun_t, dut_t = tangential_diff(un), tangential_diff(ut)
    tau_nn = mu * (2.0 * dun_n - 2.0 / 3.0 * (dun_n + dut_t))
    tau_nt = mu * (dut_n + dun_t)
    energy = face_mean(un) * tau_nn + face_mean(ut) * tau_nt + k * dT_n
    return np.stack([np.zeros_like(tau_nn), tau_nn, tau_nt, energy])


# ----------------------------------------------------------------------------- right-hand side


#: Permutation that turns (rho, u, v, p) into (rho, u_n, u_t, p) for y faces (and back).
_SWAP = [0, 2, 1, 3]


def _direction_fluxes(
    Wp: np.ndarray,
    gas: Gas,
    limiter: str,
    dn: float,
    dt_: float,
    lo: str,
    hi: str,
    hlle: np.ndarray | None = None,
) -> np.ndarray:
    """Numerical (inviscid minus viscous) fluxes on the faces along the last axis; HLLE on
    the faces ``hlle`` marks (:func:`hlle_faces`), HLLC elsewhere."""
    WL, WR = face_states(Wp[:, N_GHOST:-N_GHOST, :], limiter)
    F = hllc_flux(WL, WR, gas)
    if hlle is not None and hlle.any():
        F = np.where(hlle, hlle_flux(WL, WR, gas), F)
    if gas.viscosity > 0.0:
        F = F - viscous_flux(Wp, gas, dn, dt_)
    for kind, face in ((lo, 0), (hi, -1)):
        if kind == "wall":  # slip, adiabatic: only the normal momentum (pressure) passes
            F[0, :, face] = 0.0
            F[2, :, face] = 0.0
            F[3, :, face] = 0.0
    return F


#: Faces through which nothing passes: ``(x faces (ny, nx + 1), y faces (ny + 1, nx))``.
SealedFaces = tuple[np.ndarray, np.ndarray]


def sealed_faces(closed: np.ndarray) -> SealedFaces:
    """The interior faces between two ``closed`` cells (bool (ny, nx)); see :func:`rhs`."""
    ny, nx = closed.shape
    sx = np.zeros((ny, nx + 1), bool)
    sy = np.zeros((ny + 1, nx), bool)
    sx[:, 1:-1] = closed[:, 1:] & closed[:, :-1]
    sy[1:-1, :] = closed[1:, :] & closed[:-1, :]
    return sx, sy


def fluxes(
    U: np.ndarray,
    gas: Gas,
    grid: Grid,
    bc: dict[str, str],
    limiter: str,
    sealed: SealedFaces | None = None,
    flux: str = "hllc",
):
    """Face fluxes ``(Fx (4, ny, nx + 1), Fy (4, ny + 1, nx))`` of state ``U``."""
    return _padded_fluxes(
        pad(primitive(U, gas), bc, gas.gamma), gas, grid, bc, limiter, sealed, flux
    )


def _padded_fluxes(Wp, gas, grid, bc, limiter, sealed, flux):
    """:func:`fluxes` from the padded primitive state ``Wp``."""
    hx, hy = hlle_faces(Wp) if flux == "hllc_hlle" else (None, None)
    Fx = _direction_fluxes(Wp, gas, limiter, grid.dx, grid.dy, bc["left"], bc["right"], hx)
    Wt = Wp[_SWAP].transpose(0, 2, 1)
    Fy = _direction_fluxes(
        Wt, gas, limiter, grid.dy, grid.dx, bc["bottom"], bc["top"], None if hy is None else hy.T
    )
    Fy = Fy[_SWAP].transpose(0, 2, 1)
    if sealed is not None:
        Fx[:, sealed[0]] = 0.0
        Fy[:, sealed[1]] = 0.0
    return Fx, Fy


def _sealed_wall_rates(Wp: np.ndarray, gas: Gas, limiter: str, dn: float, sealed: np.ndarray):
    """Normal-momentum rate per unit volume (m, n) that the sealed faces (m, n + 1) along
    the last axis give the cells beside them: each side sees a slip wall, the HLLC flux of
    its face state against its own mirror image (the normal velocity negated), of which
    only the pressure (normal-momentum) part passes."""
    WL, WR = face_states(Wp[:, N_GHOST:-N_GHOST, :], limiter)
    mirror = np.array([1.0, -1.0, 1.0, 1.0])[:, None, None]
    left = np.where(sealed, hllc_flux(WL, WL * mirror, gas)[1], 0.0)  # the wall to its right
    right = np.where(sealed, hllc_flux(WR * mirror, WR, gas)[1], 0.0)  # the wall to its left
    return (right[:, :-1] - left[:, 1:]) / dn


def rhs(
    U: np.ndarray,
    gas: Gas,
    grid: Grid,
    bc: dict[str, str],
    limiter: str,
    backend: str = "numpy",
    sealed: SealedFaces | None = None,
    flux: str = "hllc",
    edge_flux: np.ndarray | None = None,
    wall_rate: np.ndarray | None = None,
) -> np.ndarray:
    """``dU/dt = -(F_{i+1/2} - F_{i-1/2})/dx - (G_{j+1/2} - G_{j-1/2})/dy``, with the
    face fluxes of ``flux`` (:data:`FLUXES`).

    ``sealed`` faces (between cells the immersed solid covers completely,
    :class:`rombench.fom.coupling.immersed.Coupling`) carry no mass and no energy: each
    of their two cells sees a slip wall there and gets its own wall pressure as momentum
    (:func:`_sealed_wall_rates`). The two pressures differ, so the gas's momentum changes
    at the face by their difference: that is the force on the solid, and ``wall_rate``
    (2, ny, nx), if given, receives the momentum rate per unit volume the sealed faces
    give each cell (the caller passes its opposite to the solid).
    ``edge_flux`` (4 sides in the order of :data:`SIDES`, 4 conserved variables), if
    given, receives the rates at which each leaves the grid through each side (the face
    fluxes times the face lengths, positive outward); with no sealed face they sum to
    ``-sum(dU/dt) dx dy``.
    """
    if backend == "numba":
        from rombench.fom.gas import kernels as euler_kernels

        Wp = pad(primitive(U, gas), bc, gas.gamma)
        hlle = euler_kernels.hlle_faces(Wp, SHOCK_PRESSURE_RATIO) if flux == "hllc_hlle" else None
        return euler_kernels.rhs(Wp, gas, grid, bc, limiter, sealed, hlle, edge_flux, wall_rate)
    Wp = pad(primitive(U, gas), bc, gas.gamma)
    Fx, Fy = _padded_fluxes(Wp, gas, grid, bc, limiter, sealed, flux)
    if edge_flux is not None:
        edge_flux[0] = -Fx[:, :, 0].sum(axis=1) * grid.dy
        edge_flux[1] = Fx[:, :, -1].sum(axis=1) * grid.dy
        edge_flux[2] = -Fy[:, 0, :].sum(axis=1) * grid.dx
        edge_flux[3] = Fy[:, -1, :].sum(axis=1) * grid.dx
    dU = -(Fx[:, :, 1:] - Fx[:, :, :-1]) / grid.dx - (Fy[:, 1:, :] - Fy[:, :-1, :]) / grid.dy
    if sealed is not None:
        walls = np.stack(
            [
                _sealed_wall_rates(Wp, gas, limiter, grid.dx, sealed[0]),
                _sealed_wall_rates(
                    Wp[_SWAP].transpose(0, 2, 1), gas, limiter, grid.dy, sealed[1].T
                ).T,
            ]
        )
        dU[1:3] += walls
        if wall_rate is not None:
            wall_rate[...] = walls
    elif wall_rate is not None:
        wall_rate[...] = 0.0
    return dU


def stable_dt(U: np.ndarray, gas: Gas, grid: Grid, cfl: float) -> float:
    """CFL step ``cfl / max((|u| + c)/dx + (|v| + c)/dy)``, and the explicit viscous limit."""
    W = primitive(U, gas)
    c = sound_speed(W, gas)
    rate = np.max((np.abs(W[1]) + c) / grid.dx + (np.abs(W[2]) + c) / grid.dy)
    dt = cfl / rate
    if gas.viscosity > 0.0:
        nu = gas.viscosity * max(4.0 / 3.0, gas.gamma / gas.prandtl) / np.min(W[0])
        dt = min(dt, 0.25 * cfl / (nu * (1.0 / grid.dx**2 + 1.0 / grid.dy**2)))
    return float(dt)


#: The weights ``b_i`` of the stage right-hand sides in each SSP scheme, written as
#: ``U_new = U + dt sum_i b_i L(U_i)`` (what leaves through a side over a step).
RK_WEIGHTS = {1: (1.0,), 2: (0.5, 0.5), 3: (1.0 / 6.0, 1.0 / 6.0, 2.0 / 3.0)}


def ssp_rk_step(
    U: np.ndarray, dt: float, L: Callable[[np.ndarray], np.ndarray], order: int
) -> np.ndarray:
    """One strong-stability-preserving Runge-Kutta step (Shu and Osher 1988)."""
    U1 = U + dt * L(U)
    if order == 1:
        return U1
    if order == 2:
        return 0.5 * U + 0.5 * (U1 + dt * L(U1))
    U2 = 0.75 * U + 0.25 * (U1 + dt * L(U1))
    return U / 3.0 + 2.0 / 3.0 * (U2 + dt * L(U2))


# ----------------------------------------------------------------------------- driver


@dataclass
class StepLog:
    """Per-step record of a run: times, step sizes, fallbacks used."""

    t: list[float]
    dt: list[float]
    fallback: list[int]  # 0 none, 1 first order, 2+ first order with dt halved (2 = once)

    @classmethod
    def empty(cls) -> StepLog:
        return cls([], [], [])


def _describe_invalid(U: np.ndarray, gas: Gas, grid: Grid, t: float) -> str:
    bad = invalid_cells(U, gas)
    j, i = np.argwhere(bad)[0]
    with np.errstate(all="ignore"):
        W = primitive(U[:, j : j + 1, i : i + 1], gas)[:, 0, 0]
    X, Y = grid.centres()
    return (
        f"invalid flow state at t = {t:.6g} in cell (i={i}, j={j}) at "
        f"(x={X[j, i]:.4g}, y={Y[j, i]:.4g}): rho = {W[0]:.4g}, u = {W[1]:.4g}, "
        f"v = {W[2]:.4g}, p = {W[3]:.4g} ({int(bad.sum())} invalid cells)"
    )


def advance(
    U: np.ndarray,
    t: float,
    t_end: float,
    gas: Gas,
    grid: Grid,
    bc: dict[str, str],
    scheme: Scheme,
    source: Callable[[np.ndarray, float, float], np.ndarray] | None = None,
    log: StepLog | None = None,
    max_halvings: int = 4,
    outflow: np.ndarray | None = None,
) -> np.ndarray:
    """March ``U`` from ``t`` to exactly ``t_end``.

    ``outflow`` (4 sides, 4 conserved variables), if given, accumulates what left the grid
    through each side (per unit depth; :func:`rhs`), by the scheme's stage weights
    (:data:`RK_WEIGHTS`), so a box's totals plus its outflow are constant to round-off
    (the source aside).

    ``source(U, t, dt)`` (optional) is applied once after every accepted flow step (Lie
    splitting) and returns the new state; it is how the immersed solid acts on the gas
    (and it may advance the solid). A source with an attribute ``sealed_faces`` (a
    :data:`SealedFaces` pair or None) closes those faces for the step (:func:`rhs`), and
    before it is called its attribute ``wall_momentum`` is set to the momentum per unit
    volume (2, ny, nx) the sealed faces gave the gas over the step (by the stage
    weights), for it to take from the solid. Raises :class:`FlowStateError` when no
    fallback gives a valid flow step, or when the source makes a state invalid.
    """
    while t < t_end:
        sealed = getattr(source, "sealed_faces", None)
        dt_cfl = stable_dt(U, gas, grid, scheme.cfl)
        if not np.isfinite(dt_cfl) or dt_cfl <= 0.0:
            raise FlowStateError(_describe_invalid(U, gas, grid, t))
        remaining = t_end - t
        if dt_cfl >= remaining:
            dt = remaining  # land exactly on t_end
        elif dt_cfl > 0.5 * remaining:
            dt = 0.5 * remaining  # two equal steps rather than a full one and a sliver
        else:
            dt = dt_cfl
        attempts = [(scheme.limiter, scheme.rk_order, dt)]
        attempts.append(("none", scheme.rk_order, dt))
        attempts += [("none", scheme.rk_order, dt / 2**h) for h in range(1, max_halvings + 1)]
        for level, (limiter, order, h) in enumerate(attempts):
            stage_out: list[np.ndarray] = []
            stage_wall: list[np.ndarray] = []

            def L(
                V,
                lim=limiter,
                sf=sealed,
                stages=stage_out,
                walls=stage_wall,
                record=outflow is not None,
            ):
                edge = np.zeros((4, 4)) if record else None
                wall = None if sf is None else np.zeros((2, *V.shape[1:]))
                dU = rhs(V, gas, grid, bc, lim, scheme.backend, sf, scheme.flux, edge, wall)
                stages.append(edge)
                walls.append(wall)
                return dU

            with np.errstate(all="ignore"):
                new = ssp_rk_step(U, h, L, order)
            if not invalid_cells(new, gas).any():
                break
        else:
            raise FlowStateError(_describe_invalid(new, gas, grid, t + h))
        if source is not None:  # physics, not the scheme: applied once, never retried
            if sealed is not None:
                source.wall_momentum = h * sum(b * w for b, w in zip(RK_WEIGHTS[order], stage_wall))
            new = source(new, t, h)
            if invalid_cells(new, gas).any():
                raise FlowStateError(
                    "after the source term: " + _describe_invalid(new, gas, grid, t + h)
                )
        if outflow is not None:
            outflow += h * sum(b * e for b, e in zip(RK_WEIGHTS[order], stage_out))
        U, t = new, (t_end if h == remaining else t + h)
        if log is not None:
            log.t.append(t)
            log.dt.append(h)
            log.fallback.append(level)
    return U


def check_run(
    U0: np.ndarray, output_times: Sequence[float], gas: Gas, grid: Grid, bc: dict[str, str]
) -> np.ndarray:
    """What a run needs before its first step: output times strictly increasing from >= 0,
    an initial state of the grid's shape, valid in every cell, and known boundaries."""
    times = np.asarray(output_times, dtype=float)
    if times.ndim != 1 or times.size == 0 or np.any(np.diff(times) <= 0) or times[0] < 0:
        raise ValueError("output_times must be a non-empty, strictly increasing list >= 0")
    if U0.shape != (4, grid.ny, grid.nx):
        raise ValueError(
            f"initial state has shape {U0.shape}, grid needs (4, {grid.ny}, {grid.nx})"
        )
    if invalid_cells(U0, gas).any():
        raise FlowStateError(_describe_invalid(U0, gas, grid, 0.0))
    check_boundaries(bc)
    return times


def run(
    U0: np.ndarray,
    output_times: Sequence[float],
    gas: Gas,
    grid: Grid,
    bc: dict[str, str],
    scheme: Scheme,
    source: Callable[[np.ndarray, float, float], np.ndarray] | None = None,
) -> tuple[np.ndarray, StepLog]:
    """States at ``output_times`` (strictly increasing, the first may be 0 = the initial
    state): returns ``(n_out, 4, ny, nx)`` and the step log."""
    times = check_run(U0, output_times, gas, grid, bc)
    log = StepLog.empty()
    out = np.empty((times.size, *U0.shape))
    U, t = U0.copy(), 0.0
    for k, t_out in enumerate(times):
        U = advance(U, t, float(t_out), gas, grid, bc, scheme, source, log)
        t = float(t_out)
        out[k] = U
    return out, log
