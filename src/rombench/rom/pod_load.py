"""POD interpolation in the load: the predictive G-ROM of [GROM] Remark 2.2.

The remark takes the reduced coefficients ``zeta`` of a snapshot as a smooth function of
its projected load ``g = Psi^T f``, fitted (by a cubic spline, say) to the training
snapshots, and gets the load ``f~`` of an unseen fibre set and pressure by linear
interpolation from the known loads. Ours, for training snapshots ``u_j`` with external
loads ``f_j`` (free dofs) at inputs ``x_j`` (fibre angles, pressure), and each basis size l:

- offline: ``zeta_j = Psi_l^T u_j``, ``g_j = Psi_l^T f_j`` and the interpolant
  ``zeta = F_l(g)``, a cubic polyharmonic RBF ``sum_j c_j |g - g_j|^3`` with a degree-1 tail
  (in one dimension, l = 1, that is the natural cubic spline through the points; in
  more, its usual generalisation), the ``g_j`` reduced to their affine span;
- online: ``f~(x) = sum_j w_j(x) f_j``, the linear RBF ``|x - x_j|`` with a degree-1 tail in
  the training inputs scaled to the unit box (it reproduces affine functions of ``x``, and
  beyond the inputs' hull it extrapolates: the fit reports how many query inputs lie
  outside), then ``g~ = Psi_l^T f~`` and ``zeta = F_l(g~)``, ``u = Psi_l zeta``.

Its online cost is forming ``f~`` (n_train x n_dofs), projecting it and evaluating
``F_l``. It needs the training runs' loads, not their tangents, and no FOM solve.

The premise can fail: where two training snapshots have the same projected load but
different coefficients (two parameter sets under one load that does not follow the
deformation, say), ``zeta`` is no function of ``g``, the interpolation matrix is singular,
and the basis size is recorded as failed (:attr:`PodLoad.failed`, predictions NaN) unless
a ``smoothing`` > 0 turns the interpolant into a smoothing spline.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy.interpolate import RBFInterpolator
from scipy.spatial import Delaunay, QhullError
from scipy.spatial.distance import pdist

from rombench.rom.pod_rbf import UnitBox, affine_span


def _in_span(points: np.ndarray, span: np.ndarray | None) -> np.ndarray:
    return points if span is None else points @ span


@dataclass
class PodLoad:
    """The load interpolant in the inputs and one ``F_l`` per basis size."""

    box: UnitBox
    x_span: np.ndarray | None  # affine span of the scaled training inputs
    load: RBFInterpolator = field(repr=False)  # x -> f (free dofs), linear RBF
    modes_free: np.ndarray = field(repr=False)  # Psi on the free dofs (n_free, L)
    maps: dict[int, tuple[np.ndarray, np.ndarray | None, RBFInterpolator]] = field(repr=False)
    hull: Delaunay | None = field(default=None, repr=False)  # of the training inputs
    failed: dict[int, str] = field(default_factory=dict)  # basis size -> why

    @classmethod
    def fit(
        cls,
        x: np.ndarray,
        zeta: np.ndarray,
        loads: np.ndarray,
        modes_free: np.ndarray,
        sizes,
        where: str = "",
        smoothing: float = 0.0,
    ) -> PodLoad:
        """Fit on training inputs ``x`` (n, d), coefficients ``zeta`` (n, L), loads
        ``loads`` (n, n_free) and the basis on the free dofs ``modes_free`` (n_free, L);
        ``smoothing`` of ``F_l`` (0: the interpolant of the remark)."""
        x, zeta, loads = (np.asarray(a, float) for a in (x, zeta, loads))
        n = x.shape[0]
        if zeta.shape[0] != n or loads.shape[0] != n or loads.shape[1] != modes_free.shape[0]:
            raise ValueError(
                f"{where}POD-load: {n} inputs, {zeta.shape[0]} coefficient rows, loads "
                f"{loads.shape}, basis on the free dofs {modes_free.shape}: shapes disagree"
            )
        if not all(np.all(np.isfinite(a)) for a in (x, zeta, loads)):
            raise ValueError(f"{where}POD-load: non-finite inputs, coefficients or loads")
        box = UnitBox.fit(x)
        xs = box(x)
        x_span = affine_span(xs)
        xin = _in_span(xs, x_span)
        load = RBFInterpolator(xin, loads, kernel="linear", degree=1)
        g = loads @ modes_free  # Psi^T f_j, every mode
        maps, failed = {}, {}
        for l in sorted(sizes):
            shift = g[:, :l].mean(axis=0)
            span = affine_span(g[:, :l] - shift)
            gin = _in_span(g[:, :l] - shift, span)
            d = pdist(gin)
            if smoothing == 0 and d.min() <= 1e-12 * d.max():
                failed[l] = f"zeta is no function of Psi^T f at l = {l}: two loads coincide"
                continue
            try:
                F = RBFInterpolator(gin, zeta[:, :l], kernel="cubic", degree=1, smoothing=smoothing)
                maps[l] = (shift, span, F)
            except np.linalg.LinAlgError as err:
                failed[l] = f"zeta is no function of Psi^T f at l = {l} ({err})"
        try:
            hull = Delaunay(xin) if xin.shape[1] > 1 else None
        except QhullError:  # too few or degenerate points for a hull: 1-D check below
            hull = None
        return cls(box, x_span, load, np.ascontiguousarray(modes_free), maps, hull, failed)

    def inputs(self, x: np.ndarray) -> np.ndarray:
        return _in_span(self.box(np.atleast_2d(x)), self.x_span)

    def outside(self, x: np.ndarray) -> int:
        """How many query inputs lie outside the training inputs' hull (extrapolated)."""
        xq = self.inputs(x)
        if self.hull is not None:
            return int(np.sum(self.hull.find_simplex(xq) < 0))
        xt = self.load.y
        lo, hi = xt.min(axis=0) - 1e-12, xt.max(axis=0) + 1e-12
        return int(np.sum(np.any((xq < lo) | (xq > hi), axis=1)))

    def choice(self, x: np.ndarray, size: int) -> str:
        """What a comparison row says of this fit at ``size`` on queries ``x``: why the size
        failed, or how many of the queries it extrapolates."""
        return self.failed.get(size, "") or (
            f"{self.outside(x)} of {np.atleast_2d(x).shape[0]} test inputs extrapolated"
        )

    def predict(self, x: np.ndarray, size: int) -> np.ndarray:
        """Coefficients (n_q, size) at inputs ``x``: f~ by the linear RBF, g~ = Psi_l^T f~,
        zeta = F_l(g~); NaN where the size failed (:attr:`failed`)."""
        if size in self.failed:
            return np.full((np.atleast_2d(x).shape[0], size), np.nan)
        return self.at_load(self.interpolated_load(x) @ self.modes_free[:, :size], size)

    def interpolated_load(self, x: np.ndarray) -> np.ndarray:
        """``f~``: the external load on the free dofs interpolated linearly at inputs ``x``."""
        return self.load(self.inputs(x))

    def at_load(self, g: np.ndarray, size: int) -> np.ndarray:
        """``zeta = F_l(g)`` at projected loads ``g = Psi_l^T f`` (n_q, size)."""
        shift, span, F = self.maps[size]
        return F(_in_span(g - shift, span))
