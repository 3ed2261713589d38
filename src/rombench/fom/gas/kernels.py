"""Compiled (numba) right-hand side of :mod:`rombench.fom.gas.euler`: the same scheme, one pass.

:func:`rombench.fom.gas.euler.rhs` is the reference, written with numpy arrays; this module
computes the identical fluxes face by face in loops that numba compiles, for the
paper-size runs (the numpy version allocates dozens of temporaries per stage). The tests
check the two agree to round-off on every boundary kind, limiter and with viscosity.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

LIMITER_ID = {"none": 0, "minmod": 1, "vanleer": 2, "mc": 3}


@njit(cache=True, inline="always")
def _slope(dl, dr, limiter):
    if limiter == 0 or dl * dr <= 0.0:
        return 0.0
    if limiter == 1:
        return dl if abs(dl) < abs(dr) else dr
    if limiter == 2:
        return 2.0 * dl * dr / (dl + dr)
    s = min(2.0 * abs(dl), 2.0 * abs(dr), 0.5 * abs(dl + dr))
    return s if dl > 0 else -s


@njit(cache=True, inline="always")
def _einfeldt(rl, ul, vl, pl, rr, ur, vr, pr, g):
    """Einfeldt's bounds ``(S_L, S_R)`` with Roe averages, and the two total energies (as
    euler.einfeldt_speeds)."""
    cl = math.sqrt(g * pl / rl)
    cr = math.sqrt(g * pr / rr)
    El = pl / (g - 1.0) + 0.5 * rl * (ul * ul + vl * vl)
    Er = pr / (g - 1.0) + 0.5 * rr * (ur * ur + vr * vr)
    sl_ = math.sqrt(rl)
    sr_ = math.sqrt(rr)
    wsum = sl_ + sr_
    u_roe = (sl_ * ul + sr_ * ur) / wsum
    v_roe = (sl_ * vl + sr_ * vr) / wsum
    H_roe = (sl_ * (El + pl) / rl + sr_ * (Er + pr) / rr) / wsum
    c_roe = math.sqrt(max((g - 1.0) * (H_roe - 0.5 * (u_roe * u_roe + v_roe * v_roe)), 0.0))
    return min(ul - cl, u_roe - c_roe), max(ur + cr, u_roe + c_roe), El, Er


@njit(cache=True)
def _hllc(rl, ul, vl, pl, rr, ur, vr, pr, g, F):
    """HLLC with Einfeldt bounds, written into F[0:4] (same formulas as euler.hllc_flux)."""
    SL, SR, El, Er = _einfeldt(rl, ul, vl, pl, rr, ur, vr, pr, g)
    dl = rl * (SL - ul)
    dr = rr * (SR - ur)
    S_star = (pr - pl + ul * dl - ur * dr) / (dl - dr)
    if SL >= 0.0 or SR <= 0.0:
        if SL >= 0.0:
            rho, un, ut, p, E = rl, ul, vl, pl, El
        else:
            rho, un, ut, p, E = rr, ur, vr, pr, Er
        m = rho * un
        F[0] = m
        F[1] = m * un + p
        F[2] = m * ut
        F[3] = un * (E + p)
        return
    if S_star >= 0.0:
        rho, un, ut, p, E, S, d = rl, ul, vl, pl, El, SL, dl
    else:
        rho, un, ut, p, E, S, d = rr, ur, vr, pr, Er, SR, dr
    m = rho * un
    coef = d / (S - S_star)
    F[0] = m + S * (coef - rho)
    F[1] = m * un + p + S * (coef * S_star - m)
    F[2] = m * ut + S * (coef * ut - rho * ut)
    F[3] = un * (E + p) + S * (coef * (E / rho + (S_star - un) * (S_star + p / d)) - E)


@njit(cache=True)
def _hlle(rl, ul, vl, pl, rr, ur, vr, pr, g, F):
    """HLLE with the Einfeldt bounds of :func:`_hllc`, into F[0:4] (as euler.hlle_flux)."""
    SL, SR, El, Er = _einfeldt(rl, ul, vl, pl, rr, ur, vr, pr, g)
    SL, SR = min(SL, 0.0), max(SR, 0.0)
    ml, mr = rl * ul, rr * ur
    FL = (ml, ml * ul + pl, ml * vl, ul * (El + pl))
    FR = (mr, mr * ur + pr, mr * vr, ur * (Er + pr))
    UL = (rl, ml, rl * vl, El)
    UR = (rr, mr, rr * vr, Er)
    for k in range(4):
        F[k] = (SR * FL[k] - SL * FR[k] + SL * SR * (UR[k] - UL[k])) / (SR - SL)


@njit(cache=True)
def _sweep(
    Wp,
    g,
    R,
    mu,
    kcond,
    dn,
    dt_,
    limiter,
    wall_lo,
    wall_hi,
    sealed,
    hlle,
    transpose,
    out,
    edge,
    wall,
):
    """Add ``-(F_{i+1/2} - F_{i-1/2}) / dn`` of one direction to ``out``, and the rates
    out of the grid through its two sides (face flux times face length, positive outward)
    to ``edge`` (2 sides, 4 conserved variables of the untransposed grid). A sealed face
    gives each of its cells the pressure of a slip wall, added to ``out`` and to ``wall``
    (the normal momentum component, untransposed; as rombench.fom.gas.euler.rhs).

    ``Wp`` is the padded primitive state (4, m + 4, n + 4) with the face-normal direction
    last; ``sealed`` (m, n + 1) marks faces that carry no flux (empty: none), ``hlle``
    (m, n + 1) the faces that take the HLLE flux instead of HLLC (empty: none);
    ``transpose`` says that the caller swapped axes (y sweep): ``out`` is indexed
    ``[k, j, i]`` of the untransposed grid and velocity components 1, 2 are swapped.
    """
    use_seal = sealed.shape[0] > 0
    use_hlle = hlle.shape[0] > 0
    m = Wp.shape[1] - 4
    n = Wp.shape[2] - 4
    F = np.empty(4)
    WL = np.empty(4)
    WR = np.empty(4)
    normal = 2 if transpose else 1  # the face-normal momentum in ``out``
    for j in range(m):
        jj = j + 2
        for f in range(n + 1):
            i = f + 1  # padded index of the face's left cell
            bad = False
            for k in range(4):
                c0 = Wp[k, jj, i]
                c1 = Wp[k, jj, i + 1]
                sL = _slope(c0 - Wp[k, jj, i - 1], Wp[k, jj, i + 1] - c0, limiter)
                sR = _slope(c1 - c0, Wp[k, jj, i + 2] - c1, limiter)
                WL[k] = c0 + 0.5 * sL
                WR[k] = c1 - 0.5 * sR
            if WL[0] <= 0.0 or WL[3] <= 0.0 or WR[0] <= 0.0 or WR[3] <= 0.0:
                bad = True
            if bad:
                for k in range(4):
                    WL[k] = Wp[k, jj, i]
                    WR[k] = Wp[k, jj, i + 1]
            if use_seal and sealed[j, f]:  # interior: both cells exist
                _hllc(WL[0], WL[1], WL[2], WL[3], WL[0], -WL[1], WL[2], WL[3], g, F)
                left = -F[1] / dn
                _hllc(WR[0], -WR[1], WR[2], WR[3], WR[0], WR[1], WR[2], WR[3], g, F)
                right = F[1] / dn
                if transpose:
                    out[normal, f - 1, j] += left
                    out[normal, f, j] += right
                    wall[normal - 1, f - 1, j] += left
                    wall[normal - 1, f, j] += right
                else:
                    out[normal, j, f - 1] += left
                    out[normal, j, f] += right
                    wall[normal - 1, j, f - 1] += left
                    wall[normal - 1, j, f] += right
                continue
            if use_hlle and hlle[j, f]:
                _hlle(WL[0], WL[1], WL[2], WL[3], WR[0], WR[1], WR[2], WR[3], g, F)
            else:
                _hllc(WL[0], WL[1], WL[2], WL[3], WR[0], WR[1], WR[2], WR[3], g, F)
            if mu > 0.0:
                un0, un1 = Wp[1, jj, i], Wp[1, jj, i + 1]
                ut0, ut1 = Wp[2, jj, i], Wp[2, jj, i + 1]
                T0 = Wp[3, jj, i] / (Wp[0, jj, i] * R)
                T1 = Wp[3, jj, i + 1] / (Wp[0, jj, i + 1] * R)
                dun_n = (un1 - un0) / dn
                dut_n = (ut1 - ut0) / dn
                dT_n = (T1 - T0) / dn
                dun_t = (
                    0.5
                    * (
                        (Wp[1, jj + 1, i] - Wp[1, jj - 1, i])
                        + (Wp[1, jj + 1, i + 1] - Wp[1, jj - 1, i + 1])
                    )
                    / (2.0 * dt_)
                )
                dut_t = (
                    0.5
                    * (
                        (Wp[2, jj + 1, i] - Wp[2, jj - 1, i])
                        + (Wp[2, jj + 1, i + 1] - Wp[2, jj - 1, i + 1])
                    )
                    / (2.0 * dt_)
                )
                tau_nn = mu * (2.0 * dun_n - 2.0 / 3.0 * (dun_n + dut_t))
                tau_nt = mu * (dut_n + dun_t)
                F[1] -= tau_nn
                F[2] -= tau_nt
                F[3] -= 0.5 * (un0 + un1) * tau_nn + 0.5 * (ut0 + ut1) * tau_nt + kcond * dT_n
            if (f == 0 and wall_lo) or (f == n and wall_hi):
                F[0] = 0.0
                F[2] = 0.0
                F[3] = 0.0
            for k in range(4):
                kk = k
                if transpose and (k == 1 or k == 2):
                    kk = 3 - k
                v = F[k] / dn
                if f == 0:
                    edge[0, kk] -= F[k] * dt_
                elif f == n:
                    edge[1, kk] += F[k] * dt_
                if transpose:
                    if f >= 1:
                        out[kk, f - 1, j] -= v
                    if f < n:
                        out[kk, f, j] += v
                else:
                    if f >= 1:
                        out[kk, j, f - 1] -= v
                    if f < n:
                        out[kk, j, f] += v


@njit(cache=True)
def hlle_faces(Wp, threshold):
    """The faces of :func:`rombench.fom.gas.euler.hlle_faces` (same test, one pass):
    ``(x faces (ny, nx + 1), y faces (ny + 1, nx))``."""
    p = Wp[3]
    ny, nx = p.shape[0] - 4, p.shape[1] - 4
    along_x = np.zeros((ny + 2, nx + 2), dtype=np.bool_)  # cells with one ghost layer
    along_y = np.zeros((ny + 2, nx + 2), dtype=np.bool_)
    for j in range(1, ny + 3):
        for i in range(1, nx + 3):
            a, b, c = p[j, i - 1], p[j, i], p[j, i + 1]
            along_x[j - 1, i - 1] = min(a, b, c) / max(a, b, c) < threshold
            a, c = p[j - 1, i], p[j + 1, i]
            along_y[j - 1, i - 1] = min(a, b, c) / max(a, b, c) < threshold
    hx = np.empty((ny, nx + 1), dtype=np.bool_)
    hy = np.empty((ny + 1, nx), dtype=np.bool_)
    for j in range(ny):
        for f in range(nx + 1):
            hx[j, f] = along_y[j + 1, f] or along_y[j + 1, f + 1]
    for f in range(ny + 1):
        for i in range(nx):
            hy[f, i] = along_x[f, i + 1] or along_x[f + 1, i + 1]
    return hx, hy


def rhs(
    Wp: np.ndarray,
    gas,
    grid,
    bc: dict,
    limiter: str,
    sealed=None,
    hlle=None,
    edge_flux: np.ndarray | None = None,
    wall_rate: np.ndarray | None = None,
) -> np.ndarray:
    """``dU/dt`` from the padded primitive state ``Wp`` (4, ny + 4, nx + 4); ``sealed``:
    the faces without flux, ``hlle``: the faces with the HLLE flux (x faces, y faces; as
    :func:`rombench.fom.gas.euler.rhs` and :func:`rombench.fom.gas.euler.hlle_faces`);
    ``edge_flux`` (4 sides, 4 variables), if given, receives the rates out of each side,
    ``wall_rate`` (2, ny, nx) the sealed faces' momentum rates."""
    lim = LIMITER_ID[limiter]
    none = np.zeros((0, 0), dtype=np.bool_)
    sx, sy = (none, none) if sealed is None else (sealed[0], np.ascontiguousarray(sealed[1].T))
    hx, hy = (none, none) if hlle is None else (hlle[0], np.ascontiguousarray(hlle[1].T))
    out = np.zeros((4, grid.ny, grid.nx))
    edge = np.zeros((4, 4))
    wall = np.zeros((2, grid.ny, grid.nx))
    mu, kc = gas.viscosity, gas.conductivity
    _sweep(
        Wp,
        gas.gamma,
        gas.gas_constant,
        mu,
        kc,
        grid.dx,
        grid.dy,
        lim,
        bc["left"] == "wall",
        bc["right"] == "wall",
        sx,
        hx,
        False,
        out,
        edge[0:2],
        wall,
    )
    Wt = np.ascontiguousarray(Wp[[0, 2, 1, 3]].transpose(0, 2, 1))
    _sweep(
        Wt,
        gas.gamma,
        gas.gas_constant,
        mu,
        kc,
        grid.dy,
        grid.dx,
        lim,
        bc["bottom"] == "wall",
        bc["top"] == "wall",
        sy,
        hy,
        True,
        out,
        edge[2:4],
        wall,
    )
    if edge_flux is not None:
        edge_flux[...] = edge
    if wall_rate is not None:
        wall_rate[...] = wall
    return out
