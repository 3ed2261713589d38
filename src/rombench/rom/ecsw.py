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
    G = c.transpose(0, 2, 1).reshape(c.shape[0] * c.shape[2], c.shape[1])
    return G, G.sum(axis=1)


def nnls_to_tolerance(
    G: np.ndarray, b: np.ndarray, tau: float, max_elements: int | None = None
) -> Weights:
    """Lawson-Hanson NNLS for ``min ||G xi - b||, xi >= 0``, stopped once
    ``||G xi - b|| <= tau ||b||`` (module docstring). ``tau`` in (0, 1).

    The least-squares problem on the passive set is solved from a QR factorisation of its
    columns that is updated, not recomputed: a column entering is orthogonalised against
    it (classical Gram-Schmidt, twice), a column leaving is deleted by Givens rotations
    (``scipy.linalg.qr_delete``), each ``O(m k)`` instead of a fresh ``O(m k^2)`` solve.
    With ``m`` = snapshots x l rows and thousands of columns (ECSW on quadrature points)
    this is what keeps the fit affordable."""
    if not 0.0 < tau < 1.0:
        raise ValueError(f"ECSW tolerance tau must lie in (0, 1), got {tau}")
    G, b = np.asarray(G, float), np.asarray(b, float)
    m, n = G.shape
    if b.shape != (m,):
        raise ValueError(f"b of shape {b.shape} for G of shape {G.shape}")
    limit = min(n, m) if max_elements is None else max_elements
    target = tau * np.linalg.norm(b)
    x = np.zeros(n)
    qr = _PassiveQR(m)
    r = b.copy()
    for _ in range(3 * n):  # the outer iterations; each adds one element
        if np.linalg.norm(r) <= target or len(qr.order) >= limit:
            break
        w = G.T @ r
        w[qr.order] = -np.inf
        j = int(np.argmax(w))
        if w[j] <= 0 or not qr.add(j, G[:, j]):  # the NNLS optimum (to round-off)
            break
        while True:
            z = np.zeros(n)
            z[qr.order] = qr.solve(b)
            if np.all(z[qr.order] > 0):
                x = z
                break
            idx = np.array(qr.order)
            neg = idx[z[idx] <= 0]
            alpha = np.min(x[neg] / (x[neg] - z[neg]))
            x = x + alpha * (z - x)
            leaving = idx[x[idx] <= 1e-14 * max(x.max(initial=0.0), 1.0)]
            x[leaving] = 0.0
            for i in leaving:
                qr.remove(int(i))
        r_new = b - qr.project(b)  # x is the least-squares solution on the passive set
        if np.linalg.norm(r_new) >= np.linalg.norm(r):  # no progress in round-off
            break
        r = r_new
    elements = np.flatnonzero(x > 0)
    rel = float(np.linalg.norm(G @ x - b) / max(np.linalg.norm(b), 1e-300))
    return Weights(elements, x[elements], rel, n)


class _PassiveQR:
    """``G[:, order] = Q R`` (economic), updated as columns enter and leave."""

    def __init__(self, m: int) -> None:
        self.order: list[int] = []
        self._Q = np.zeros((m, 64))  # columns beyond len(order) unused
        self.R = np.zeros((0, 0))

    @property
    def Q(self) -> np.ndarray:
        return self._Q[:, : len(self.order)]

    def add(self, j: int, v: np.ndarray) -> bool:
        """Append column ``j`` (values ``v``); False if it lies in the span to round-off."""
        Q = self.Q
        h = Q.T @ v
        v = v - Q @ h
        h2 = Q.T @ v
        v = v - Q @ h2
        rho = float(np.linalg.norm(v))
        if rho <= 1e-13 * max(float(np.linalg.norm(h + h2)), rho, 1e-300):
            return False
        k = len(self.order)
        if k == self._Q.shape[1]:
            self._Q = np.concatenate([self._Q, np.zeros_like(self._Q)], axis=1)
        self._Q[:, k] = v / rho
        R = np.zeros((k + 1, k + 1))
        R[:k, :k], R[:k, k], R[k, k] = self.R, h + h2, rho
        self.R = R
        self.order.append(j)
        return True

    def remove(self, j: int) -> None:
        from scipy.linalg import qr_delete

        k = self.order.index(j)
        Q, R = qr_delete(self.Q, self.R, k, 1, which="col")
        self.order.pop(k)
        kk = len(self.order)  # a square Q comes back in full mode: keep its economic part
        self._Q[:, :kk], self.R = Q[:, :kk], R[:kk, :kk]

    def solve(self, b: np.ndarray) -> np.ndarray:
        """The least-squares solution ``R^-1 Q^T b`` on the passive set."""
        from scipy.linalg import solve_triangular

        return solve_triangular(self.R, self.Q.T @ b) if self.order else np.zeros(0)

    def project(self, b: np.ndarray) -> np.ndarray:
        """``Q Q^T b``: the part of ``b`` in the span of the passive columns."""
        Q = self.Q
        return Q @ (Q.T @ b)
