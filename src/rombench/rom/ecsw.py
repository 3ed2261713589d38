"""Energy-conserving sampling and weighting (ECSW) of a reduced residual.

Farhat, Avery, Chapman and Cortial, IJNME 98 (2014); Farhat, Chapman and Avery, IJNME 102
(2015). The reduced residual of the nonlinear POD-Galerkin ROM (rombench.rom.galerkin) is
a sum over elements, ``r(q) = sum_e Psi_e^T r_e(u(q))``; ECSW replaces it by a weighted sum
over a few sampled elements, ``r~(q) = sum_{e in E~} xi_e Psi_e^T r_e(u(q))`` with
``xi_e >= 0``. The weights are trained on snapshots ``u_1 .. u_s``: with the element
contributions ``c_{e,i} = Psi_e^T r_e(u_i)`` (l-vectors) stacked into

    G = [c_{e,i}]  (s l rows, one column per element),     b = G 1  (the full sums),

``xi`` is a sparse non-negative solution of ``||G xi - b|| <= tau ||b||``: the
Lawson-Hanson active-set NNLS, stopped as soon as the tolerance is met (each column that
enters is an element that is sampled). Weights of 1 on every element reproduce the full
residual exactly, so ``tau -> 0`` gives the unreduced ROM back; non-negative weights keep
the reduced energy a positive combination of element energies (the "energy-conserving"
of the name).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Weights:
    """Sparse non-negative element weights and how well they fit their training."""

    elements: np.ndarray  # (n_sampled,) indices of the sampled elements
    weights: np.ndarray  # (n_sampled,) > 0
    relative_residual: float  # ||G xi - b|| / ||b||
    n_elements: int

    def dense(self) -> np.ndarray:
        xi = np.zeros(self.n_elements)
        xi[self.elements] = self.weights
        return xi


def training_system(contributions: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``G`` (s l, n_e) and ``b = G 1`` from contributions (s, n_e, l): ``[i, e]`` is
    ``Psi_e^T r_e(u_i)``."""
    c = np.asarray(contributions, dtype=float)
    if c.ndim != 3:
        raise ValueError(f"contributions of shape {c.shape}: need (snapshots, elements, l)")
    if not np.all(np.isfinite(c)):
        raise ValueError("element contributions contain NaN or inf")
    G = c.transpose(0, 2, 1).reshape(-1, c.shape[1])
    return G, G.sum(axis=1)


def nnls_to_tolerance(
    G: np.ndarray, b: np.ndarray, tau: float, max_elements: int | None = None
) -> Weights:
    """Lawson-Hanson NNLS for ``min ||G xi - b||, xi >= 0``, stopped once
    ``||G xi - b|| <= tau ||b||`` (module docstring). ``tau`` in (0, 1)."""
    if not 0.0 < tau < 1.0:
        raise ValueError(f"ECSW tolerance tau must lie in (0, 1), got {tau}")
    G, b = np.asarray(G, float), np.asarray(b, float)
    m, n = G.shape
    if b.shape != (m,):
        raise ValueError(f"b of shape {b.shape} for G of shape {G.shape}")
    limit = min(n, m) if max_elements is None else max_elements
    target = tau * np.linalg.norm(b)
    x = np.zeros(n)
    passive = np.zeros(n, bool)
    r = b.copy()
    for _ in range(3 * n):  # the outer iterations; each adds one element
        if np.linalg.norm(r) <= target or passive.sum() >= limit:
            break
        w = G.T @ r
        w[passive] = -np.inf
        j = int(np.argmax(w))
        if w[j] <= 0:  # the NNLS optimum, above the tolerance
            break
        passive[j] = True
        while True:
            idx = np.flatnonzero(passive)
            z = np.zeros(n)
            z[idx] = np.linalg.lstsq(G[:, idx], b, rcond=None)[0]
            if np.all(z[idx] > 0):
                x = z
                break
            neg = idx[z[idx] <= 0]
            alpha = np.min(x[neg] / (x[neg] - z[neg]))
            x = x + alpha * (z - x)
            passive &= x > 1e-14 * max(x.max(initial=0.0), 1.0)
            x[~passive] = 0.0
        r_new = b - G @ x
        if np.linalg.norm(r_new) >= np.linalg.norm(r):  # no progress in round-off
            break
        r = r_new
    elements = np.flatnonzero(x > 0)
    rel = float(np.linalg.norm(G @ x - b) / max(np.linalg.norm(b), 1e-300))
    return Weights(elements, x[elements], rel, n)
