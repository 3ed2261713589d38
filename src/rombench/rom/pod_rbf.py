"""POD + RBF: radial-basis-function interpolation of the POD coefficients in the inputs.

With training inputs ``x_j`` scaled to the unit box (:class:`UnitBox`) and POD
coefficients ``zeta_j = Psi^T u_j`` of the training snapshots, the interpolant of each
coefficient is

    s(x) = sum_j c_j phi(eps ||x - x_j||) + a_0 + a^T x,

``phi`` the thin-plate spline ``r^2 log r`` or the Gaussian ``exp(-r^2)`` (the kernel of
[NIROM]'s map), with the coefficients from the saddle-point system

    [ Phi + s I   P ] [c]   [zeta]
    [ P^T         0 ] [a] = [ 0  ],      P = [1, x_j^T]  (degree-1 tail),

``s`` the smoothing (0: interpolation). scipy's ``RBFInterpolator`` builds and solves it;
this module chooses ``s`` and ``eps`` per basis size by the leave-one-out error of the
training rows, in Rippa's closed form (Rippa, Adv. Comput. Math. 11, 1999): with
``M`` the matrix above and ``C = M^-1 [Z; 0]``, the residual of row ``i`` left out is
``C_i / (M^-1)_ii`` (tested against refitting without the row). With ``groups`` (the
training rows' parameter set, say) the choice is by leave-one-group-out instead, the
block form of the same identity: the residuals of group ``g`` left out are
``[(M^-1)_gg]^-1 C_g`` (tested against refitting without the group). It chooses for
predicting an unseen group rather than a row whose neighbours in its own group were
seen; where leaving a group out would leave a tail the remaining rows cannot determine
(too few groups to span the inputs), the fit falls back to leave-one-out and says so
(``PodRbf.selection``). Inputs that do not vary
independently over the training rows are reduced to their affine span first
(:func:`affine_span`). A candidate whose ``M``
has a condition number past ``max_condition`` is skipped; if none is left, the fit fails
with the setting named. The prediction of basis size ``l`` is ``u = Psi_l s_l(x)``.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass, field

import numpy as np
from scipy.interpolate import RBFInterpolator
from scipy.spatial.distance import cdist

from rombench.rom.selection import on_edge

log = logging.getLogger(__name__)

KERNELS = ("thin_plate_spline", "gaussian")


@dataclass(frozen=True)
class UnitBox:
    """Affine map of the training inputs onto ``[0, 1]^d`` (a constant input maps to 0)."""

    low: np.ndarray
    span: np.ndarray

    @classmethod
    def fit(cls, x: np.ndarray) -> UnitBox:
        low, high = x.min(axis=0), x.max(axis=0)
        span = np.where(high > low, high - low, 1.0)
        return cls(low, span)

    def __call__(self, x: np.ndarray) -> np.ndarray:
        return (np.asarray(x, float) - self.low) / self.span


def kernel_matrix(kernel: str, r: np.ndarray) -> np.ndarray:
    """``phi(r)`` of RBFInterpolator's kernels ``thin_plate_spline`` and ``gaussian``."""
    if kernel == "thin_plate_spline":
        with np.errstate(divide="ignore", invalid="ignore"):
            return np.where(r > 0, r * r * np.log(np.where(r > 0, r, 1.0)), 0.0)
    if kernel == "gaussian":
        return np.exp(-(r * r))
    raise ValueError(f"kernel must be one of {KERNELS}, got {kernel!r}")


def saddle_matrix(x: np.ndarray, kernel: str, epsilon: float, smoothing: float) -> np.ndarray:
    """``M`` of the module docstring for scaled inputs ``x`` (n, d), degree-1 tail."""
    n = x.shape[0]
    P = np.hstack([np.ones((n, 1)), x])
    K = kernel_matrix(kernel, epsilon * cdist(x, x)) + smoothing * np.eye(n)
    return np.block([[K, P], [P.T, np.zeros((P.shape[1], P.shape[1]))]])


def loo_residuals(M: np.ndarray, Z: np.ndarray, groups: np.ndarray | None = None) -> np.ndarray:
    """Rippa's leave-one-out residuals (n, L) of the system ``M`` for values ``Z``; with
    ``groups`` (n,), the leave-one-group-out residuals (the block form)."""
    n = Z.shape[0]
    Minv = np.linalg.inv(M)
    C = Minv[:n, :n] @ Z  # the tail block of the right-hand side is 0
    if groups is None:
        return C / np.diag(Minv)[:n, None]
    out = np.empty_like(C)
    for g in np.unique(groups):
        idx = np.flatnonzero(groups == g)
        out[idx] = np.linalg.solve(Minv[np.ix_(idx, idx)], C[idx])
    return out


def groups_leave_a_tail(xs: np.ndarray, groups: np.ndarray) -> bool:
    """Whether the degree-1 tail stays determined with any one group left out: the rows
    of the other groups span the affine hull of all rows."""
    rank = np.linalg.matrix_rank
    full = rank(np.hstack([np.ones((xs.shape[0], 1)), xs]))
    return np.unique(groups).size > 1 and all(
        rank(np.hstack([np.ones((int(np.sum(groups != g)), 1)), xs[groups != g]])) == full
        for g in np.unique(groups)
    )


@dataclass(frozen=True)
class Candidate:
    kernel: str
    smoothing: float
    epsilon: float

    @property
    def name(self) -> str:
        shape = "" if self.kernel == "thin_plate_spline" else f", eps {self.epsilon:g}"
        return f"{self.kernel}, s {self.smoothing:g}{shape}"


def affine_span(xs: np.ndarray, rtol: float = 1e-10) -> np.ndarray | None:
    """Orthonormal directions (d, r) of the affine span of the rows ``xs``, or ``None``
    when they span all ``d`` dimensions. A degree-1 tail needs them: an input that is
    constant over the training rows, or that moves with another (a held-out parameter set
    can leave the others so), makes ``P`` rank-deficient; the interpolant is then built in
    the span, and is constant across the directions the training rows do not vary in."""
    _, sv, vt = np.linalg.svd(xs - xs.mean(axis=0), full_matrices=False)
    keep = sv > rtol * max(sv.max(initial=0.0), 1.0)
    return None if keep.all() and keep.size == xs.shape[1] else vt[keep].T


@dataclass
class PodRbf:
    """RBF interpolants of the POD coefficients, one candidate chosen per basis size."""

    box: UnitBox
    span: np.ndarray | None  # affine_span of the scaled training inputs
    chosen: dict[int, Candidate]  # basis size -> candidate
    loo_error: dict[int, float]  # basis size -> sum of squared LOO (or LOGO) residuals
    interpolants: dict[Candidate, RBFInterpolator] = field(repr=False)
    selection: str = "leave_one_out"  # or leave_one_group_out
    grid: tuple[tuple[float, ...], tuple[float, ...]] = ((), ())  # smoothing, epsilon candidates

    @staticmethod
    def _in_span(xs: np.ndarray, span: np.ndarray | None) -> np.ndarray:
        return xs if span is None else xs @ span

    def inputs(self, x: np.ndarray) -> np.ndarray:
        return self._in_span(self.box(np.atleast_2d(x)), self.span)

    def choice(self, x: np.ndarray, size: int) -> str:
        """What a comparison row says of this fit at ``size``: the candidate kept and how."""
        c = self.chosen[size]
        smoothing, shapes = self.grid
        edges = []
        # the smoothing's low end is interpolation (0) where the grid has it: no edge there
        if len(smoothing) > 1 and c.smoothing in (max(smoothing), min(smoothing) or None):
            edges.append("smoothing")
        if c.kernel == "gaussian" and on_edge(c.epsilon, list(shapes)):
            edges.append("shape")
        edge = f" ({' and '.join(edges)} at an end of the grid)" if edges else ""
        return f"{c.name}, by {self.selection}{edge}"

    @classmethod
    def fit(
        cls,
        x: np.ndarray,
        zeta: np.ndarray,
        sizes: list[int],
        kernel: str,
        smoothing: list[float],
        epsilon: list[float],
        max_condition: float = 1e12,
        where: str = "",
        groups: np.ndarray | None = None,
    ) -> PodRbf:
        """Choose, per basis size in ``sizes``, the (smoothing, epsilon) of ``kernel``
        with the smallest leave-one-out error of the first ``l`` coefficients (with
        ``groups``: leave-one-group-out, where the groups allow it)."""
        box = UnitBox.fit(x)
        span = affine_span(box(x))
        xs = cls._in_span(box(x), span)
        if groups is not None and not groups_leave_a_tail(xs, np.asarray(groups)):
            log.info(
                "%sPOD-RBF: %d group(s) do not determine the tail with one left out; "
                "choosing by leave-one-out",
                where,
                np.unique(groups).size,
            )
            groups = None
        selection = "leave_one_out" if groups is None else "leave_one_group_out"
        shapes = [1.0] if kernel == "thin_plate_spline" else list(epsilon)
        best: dict[int, tuple[float, Candidate]] = {}
        skipped = []
        for s in smoothing:
            for eps in shapes:
                cand = Candidate(kernel, float(s), float(eps))
                M = saddle_matrix(xs, kernel, eps, s)
                cond = np.linalg.cond(M)
                if not cond <= max_condition:
                    skipped.append(f"{cand.name} (condition {cond:.1e})")
                    continue
                cum = np.cumsum(np.sum(loo_residuals(M, zeta, groups) ** 2, axis=0))
                for l in sizes:
                    if l not in best or cum[l - 1] < best[l][0]:
                        best[l] = (float(cum[l - 1]), cand)
        if not best:
            raise ValueError(
                f"{where}POD-RBF ({kernel}): every candidate is ill-conditioned past "
                f"max_condition {max_condition:g}: {'; '.join(skipped)}"
            )
        if skipped:
            log.info("%sPOD-RBF skipped ill-conditioned candidates: %s", where, skipped)
        chosen = {l: c for l, (_, c) in best.items()}
        L = max(sizes)
        interpolants = {
            c: RBFInterpolator(
                xs,
                zeta[:, :L],
                kernel=c.kernel,
                epsilon=c.epsilon,
                smoothing=c.smoothing,
                degree=1,
            )
            for c in set(chosen.values())
        }
        loo = {l: e for l, (e, _) in best.items()}
        grid = (tuple(map(float, smoothing)), tuple(map(float, epsilon)))
        return cls(box, span, chosen, loo, interpolants, selection, grid)

    def predict(self, x: np.ndarray, size: int) -> np.ndarray:
        """Coefficients (m, size) of the first ``size`` modes at inputs ``x``."""
        return self.interpolants[self.chosen[size]](self.inputs(x))[:, :size]
