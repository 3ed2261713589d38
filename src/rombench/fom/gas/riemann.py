"""Exact solution of the 1-D Riemann problem of the Euler equations (ideal gas).

Toro, "Riemann Solvers and Numerical Methods for Fluid Dynamics", ch. 4: the star pressure
is the root of ``f_L(p) + f_R(p) + u_R - u_L = 0`` (eqs. 4.5-4.7, found by Newton's method
from the two-rarefaction guess), the star velocity follows from eq. 4.9, and the solution
at ``x / t`` is sampled from the wave pattern (sec. 4.5). Used to verify the finite-volume
solver (Sod's problem, the blast as a planar Riemann problem).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class State:
    """A 1-D gas state: density, velocity, pressure."""

    rho: float
    u: float
    p: float


def _f(p: float, s: State, g: float) -> tuple[float, float]:
    """Toro eq. 4.6/4.7: f_K(p) and its derivative."""
    a = np.sqrt(g * s.p / s.rho)
    if p > s.p:  # shock
        A, B = 2.0 / ((g + 1.0) * s.rho), (g - 1.0) / (g + 1.0) * s.p
        q = np.sqrt(A / (p + B))
        return (p - s.p) * q, q * (1.0 - 0.5 * (p - s.p) / (p + B))
    r = p / s.p  # rarefaction
    return (
        2.0 * a / (g - 1.0) * (r ** ((g - 1.0) / (2.0 * g)) - 1.0),
        r ** (-(g + 1.0) / (2.0 * g)) / (s.rho * a),
    )


def star_state(
    left: State, right: State, gamma: float = 1.4, tol: float = 1e-12
) -> tuple[float, float]:
    """``(p*, u*)`` of the Riemann problem (Toro sec. 4.3)."""
    g = gamma
    aL, aR = np.sqrt(g * left.p / left.rho), np.sqrt(g * right.p / right.rho)
    if 2.0 * (aL + aR) / (g - 1.0) <= right.u - left.u:
        raise ValueError("the data generate a vacuum")
    z = (g - 1.0) / (2.0 * g)  # two-rarefaction guess (Toro eq. 4.46)
    p = ((aL + aR - 0.5 * (g - 1.0) * (right.u - left.u)) / (aL / left.p**z + aR / right.p**z)) ** (
        1.0 / z
    )
    for _ in range(100):
        fl, dfl = _f(p, left, g)
        fr, dfr = _f(p, right, g)
        p_new = max(p - (fl + fr + right.u - left.u) / (dfl + dfr), tol * p)
        if abs(p_new - p) <= tol * 0.5 * (p_new + p):
            p = p_new
            break
        p = p_new
    else:
        raise RuntimeError("star pressure iteration did not converge")
    fl, _ = _f(p, left, g)
    fr, _ = _f(p, right, g)
    return float(p), float(0.5 * (left.u + right.u) + 0.5 * (fr - fl))


def sample(left: State, right: State, xi: np.ndarray, gamma: float = 1.4) -> np.ndarray:
    """``(rho, u, p)`` at similarity coordinates ``xi = (x - x0) / t``: (3, len(xi))."""
    g = gamma
    ps, us = star_state(left, right, g)
    xi = np.atleast_1d(np.asarray(xi, dtype=float))
    out = np.empty((3, xi.size))
    for k, s in enumerate(xi):
        if s <= us:
            out[:, k] = _side(left, ps, us, s, g, sign=-1.0)
        else:
            out[:, k] = _side(right, ps, us, s, g, sign=1.0)
    return out


def _side(K: State, ps: float, us: float, s: float, g: float, sign: float) -> tuple:
    """Solution left (sign -1) or right (+1) of the contact (Toro sec. 4.5)."""
    a = np.sqrt(g * K.p / K.rho)
    if ps > K.p:  # shock
        S = K.u + sign * a * np.sqrt((g + 1) / (2 * g) * ps / K.p + (g - 1) / (2 * g))
        if sign * (s - S) >= 0:
            return K.rho, K.u, K.p
        r = ps / K.p
        rho = K.rho * (r + (g - 1) / (g + 1)) / ((g - 1) / (g + 1) * r + 1)
        return rho, us, ps
    rho_s = K.rho * (ps / K.p) ** (1 / g)  # rarefaction
    a_s = a * (ps / K.p) ** ((g - 1) / (2 * g))
    head, tail = K.u + sign * a, us + sign * a_s
    if sign * (s - head) >= 0:
        return K.rho, K.u, K.p
    if sign * (s - tail) <= 0:
        return rho_s, us, ps
    c = 2 / (g + 1) * (a - sign * (g - 1) / 2 * (K.u - s))  # inside the fan
    u = 2 / (g + 1) * (-sign * a + (g - 1) / 2 * K.u + s)
    rho = K.rho * (c / a) ** (2 / (g - 1))
    return rho, u, K.p * (c / a) ** (2 * g / (g - 1))
