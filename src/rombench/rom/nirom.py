"""POD-RBF non-intrusive reduced-order model of [NIROM] (Algorithms 2-4, eqs. 13-17).

Offline ([NIROM] Algorithms 2-3):

1. One POD basis per variable (velocity, pressure, density, solid_fraction) from the
   row-wise snapshots of *all* training trajectories together (case 2c trains on several
   runs), with the centring of :mod:`rombench.rom.pod` (``nomean``, ``mean``, ``meanlast``).
2. The coefficients ``alpha_v^n = Psi_v^T (u_v^n - shift_v)`` of every variable are
   concatenated into one state ``x^n = (alpha_u, alpha_p, alpha_d, alpha_c)`` (eq. 14) and,
   optionally, scaled (``scaling``):

   - ``none``: as they are;
   - ``std``: each variable's coefficients divided by one scalar, the standard deviation of
     all its training coefficients (1 if they do not vary beyond rounding) (a blast's pressure coefficients are orders of magnitude
     above the velocity ones, and the RBF measures Euclidean distances on ``x``);
   - ``minmax``: each coefficient mapped affinely so its training values span [-1, 1]
     (a coefficient that is constant in training is only shifted to 0).

3. Training pairs ``(x^{n-1}, x^n)`` of consecutive levels *within* each trajectory (never
   from the last level of one run to the first of the next). One Gaussian RBF interpolant
   per output coefficient (eq. 16), ``f_j(x) = sum_i w_ij phi(||x - x_i||)`` with
   ``phi(r) = exp(-(r / sigma)^2)``; all share ``A_ij = phi(||x_i - x_j||)``, so
   ``(A + lambda I) W = Y`` (eq. 15, ridge ``lambda`` >= 0, 0 in the paper) is solved for
   all outputs at once by Cholesky (or LU on request).

The shape parameter ``sigma`` is given by an explicit rule (:func:`shape_parameter`):

- ``{"rule": "fixed", "value": s}``: ``sigma = s``;
- ``{"rule": "mean_distance", "factor": c}``: ``c`` times the mean pairwise distance of the
  training inputs;
- ``{"rule": "max_min_distance", "factor": c}``: ``c`` times the largest nearest-neighbour
  distance of the training inputs (the "fill distance" of the data set);
- ``{"rule": "loocv", "factors": [c1, c2, ...]}`` (:func:`fit_nirom` only): the candidate
  ``c_k`` times the mean pairwise distance with the least leave-one-out error of the
  interpolant, by Rippa's closed form (:func:`leave_one_out_error`);
- ``{"rule": "rollout", "factors": [...], "ridges": [...]}`` (:func:`fit_nirom` only):
  sigma and ridge whose roll-outs of the training trajectories stay nearest them
  (:func:`rollout_selection`).

Beyond the paper (the prediction study, :mod:`rombench.stages.prediction`): a degree-1
polynomial tail (``tail``: a state far from every centre maps to the tail's affine fit,
not to 0) and a parametric map ``x^n = f(x^{n-1}, mu)`` (``params``: one parameter vector
per training trajectory, appended to the input).

The 2-norm condition number of ``A + lambda I`` (from its eigenvalues: it is symmetric) is
kept with every model. Above ``CONDITION_LIMIT = 1 / (1e3 eps)`` (~4.5e12: fewer than
about 3 of the 16 digits left in the weights), or when Cholesky fails, fitting raises
:class:`RBFConditioningError`.

Online ([NIROM] Algorithm 4): project the initial condition (level 0 of the trajectory to
predict) onto each basis, march ``x^n = f(x^{n-1})`` for ``n = 1..N``, reconstruct
``u_v^n = shift_v + Psi_v alpha_v^n`` (eq. 13). :meth:`NIROM.project`,
:meth:`NIROM.interpolate_step` and :meth:`NIROM.reconstruct` are separate so a caller can
time each per level ([NIROM] Table 2) with :func:`rombench.util.timing.time_call`.

A roll-out stops with :class:`RolloutError` at the first level whose state is non-finite
or, when it is fed to ``f`` (levels ``0..N-1``), has a coordinate outside the training
inputs' range ``[min - tol w, max + tol w]`` (``w = max - min`` per coordinate,
``tol = range_tol``, default 0.5, ``None`` switches the check off), widened by a rounding
allowance of ``1e-8 max(w, max |x_train|)``; a Gaussian RBF far from its centres decays to 0,
so such a state's next level means nothing.

Errors: eq. (17), the relative initial error in percent,
``RE = 100 sqrt(sum_nodes (phi_0 - phi_0^P)^2 / sum_nodes phi_0^2)`` with ``phi_0`` the FOM
initial field and ``phi_0^P`` its projection and reconstruction (we read the scan's garbled
eq. 17 as this ratio of 2-norms); RMSE and Pearson correlation per time level
(Figs. 6, 7, 12, 24) from :mod:`rombench.rom.metrics`.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import scipy.linalg as sla
from scipy.spatial.distance import cdist, pdist, squareform

from rombench.errors import RBFConditioningError, RolloutError
from rombench.rom.metrics import pearson, relative_squared_errors, rmse
from rombench.rom.pod import CENTERINGS, PODBasis, pod

#: The fluid variables of the study, each with its own POD basis ([NIROM] sec. 3).
VARIABLES = ("velocity", "pressure", "density", "solid_fraction")
#: Per-level quantities that are NaN where undefined, not failed: the pressure correlation
#: of a constant field (the datasets of a case file that may hold NaN).
MAY_BE_NAN = ("corr_pressure",)
SCALINGS = ("none", "std", "minmax")
SIGMA_RULES = ("fixed", "mean_distance", "max_min_distance")
#: A rule of fit_nirom only (it needs the outputs): Rippa's leave-one-out choice.
LOOCV_RULE = "loocv"
#: Another: sigma and ridge with the least roll-out error over the training trajectories.
ROLLOUT_RULE = "rollout"
SOLVERS = ("cholesky", "lu")
#: Largest accepted 2-norm condition number of ``A + lambda I``: 1 / (1e3 eps) ~ 4.5e12.
CONDITION_LIMIT = 1.0 / (1e3 * np.finfo(float).eps)
DEFAULT_RANGE_TOL = 0.5
REMEDY = (
    "increase the ridge term, decrease the shape parameter sigma or its factor, "
    "or use fewer training levels"
)

Trajectory = Mapping[str, np.ndarray]


# ----------------------------------------------------------------------------- input checks


def _as_trajectories(trajectories: Trajectory | Sequence[Trajectory]) -> list[dict]:
    """Validated list of trajectories: same variables, 2-D finite arrays, equal level counts
    within a trajectory and equal value counts across trajectories."""
    if isinstance(trajectories, Mapping):
        trajectories = [trajectories]
    trajectories = list(trajectories)
    if not trajectories:
        raise ValueError("no training trajectories given")
    names = list(trajectories[0])
    if not names:
        raise ValueError("a trajectory must hold at least one variable")
    out = []
    for k, traj in enumerate(trajectories):
        if not isinstance(traj, Mapping):
            raise TypeError(
                f"trajectory {k}: expected a mapping variable -> array, got {type(traj).__name__}"
            )
        if set(traj) != set(names):
            raise ValueError(
                f"trajectory {k} has variables {sorted(traj)}, trajectory 0 has {sorted(names)}"
            )
        arrays = {v: _check_snapshots(traj[v], f"trajectory {k}, variable {v!r}") for v in names}
        levels = {a.shape[0] for a in arrays.values()}
        if len(levels) != 1:
            raise ValueError(
                f"trajectory {k}: variables have different level counts "
                f"{ {v: a.shape[0] for v, a in arrays.items()} }"
            )
        for v in names:
            if out and arrays[v].shape[1] != out[0][v].shape[1]:
                raise ValueError(
                    f"trajectory {k}, variable {v!r}: {arrays[v].shape[1]} values "
                    f"per snapshot, trajectory 0 has {out[0][v].shape[1]}"
                )
        out.append(arrays)
    return out


def _check_snapshots(a: Any, what: str) -> np.ndarray:
    a = np.asarray(a, dtype=float)
    if a.ndim != 2 or a.shape[0] < 1 or a.shape[1] < 1:
        raise ValueError(f"{what}: expected a 2-D array (n_levels, n_values), got shape {a.shape}")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{what}: snapshots contain NaN or inf")
    return a


def _check_2d_points(X: Any, what: str) -> np.ndarray:
    X = np.asarray(X, dtype=float)
    if X.ndim != 2 or X.shape[0] < 1 or X.shape[1] < 1:
        raise ValueError(f"{what}: expected a 2-D array (n_points, n_dims), got shape {X.shape}")
    if not np.all(np.isfinite(X)):
        raise ValueError(f"{what}: contains NaN or inf")
    return X


# ---------------------------------------------------------------------------------- POD


def per_variable_pod(
    trajectories: Trajectory | Sequence[Trajectory],
    centering: str,
    modes: int | Mapping[str, int] | None,
    method: str = "svd",
    cap: bool = False,
) -> dict[str, PODBasis]:
    """One POD basis per variable ([NIROM] Algorithm 2) from all snapshots of all runs.

    ``modes``: one count for every variable, a count per variable, or ``None`` for all
    non-zero modes. Asking for more modes than the snapshots have is an error, unless
    ``cap``: then a variable keeps the modes it has (none for a field that does not change,
    e.g. a solid fraction under ``mean``: its reconstruction is its mean).
    """
    if centering not in CENTERINGS:
        raise ValueError(f"centering must be one of {CENTERINGS}, got {centering!r}")
    trajs = _as_trajectories(trajectories)
    names = list(trajs[0])
    counts = _mode_counts(modes, names)
    bases = {}
    for v in names:
        basis = pod(np.vstack([t[v] for t in trajs]), centering, method)
        l = counts[v]
        if l is not None:
            if l > basis.size and not cap:
                raise ValueError(
                    f"variable {v!r}: {l} modes asked, the snapshots have only "
                    f"{basis.size} non-zero modes"
                )
            basis = truncate({v: basis}, l)[v]
        bases[v] = basis
    return bases


def truncate(bases: Mapping[str, PODBasis], modes: int) -> dict[str, PODBasis]:
    """The first ``modes`` modes of every basis (all of a basis that has fewer)."""
    return {
        v: PODBasis(b.modes[:, :modes], b.singular_values[:modes], b.shift, b.centering, b.energies)
        for v, b in bases.items()
    }


def _mode_counts(modes: int | Mapping[str, int] | None, names: list[str]) -> dict:
    if modes is None or isinstance(modes, (int, np.integer)) and not isinstance(modes, bool):
        counts = {v: modes for v in names}
    elif isinstance(modes, Mapping):
        missing = [v for v in names if v not in modes]
        if missing:
            raise ValueError(f"modes: no count for variables {missing}")
        counts = {v: modes[v] for v in names}
    else:
        raise ValueError(
            f"modes: expected an int, a mapping variable -> int, or None, got {modes!r}"
        )
    for v, l in counts.items():
        if l is not None and (isinstance(l, bool) or not isinstance(l, (int, np.integer)) or l < 1):
            raise ValueError(f"modes for {v!r}: expected an integer >= 1, got {l!r}")
    return counts


# ------------------------------------------------------------------------------ scaling


@dataclass(frozen=True)
class CoefficientScaling:
    """Affine map per coordinate of the concatenated state: ``x = (alpha - offset) / scale``."""

    kind: str
    offset: np.ndarray
    scale: np.ndarray

    def apply(self, coefficients: np.ndarray) -> np.ndarray:
        return (coefficients - self.offset) / self.scale

    def invert(self, x: np.ndarray) -> np.ndarray:
        return x * self.scale + self.offset


def fit_scaling(coefficients: Mapping[str, np.ndarray], kind: str) -> CoefficientScaling:
    """Scaling of the concatenated coefficients (``none``, ``std``, ``minmax``; module doc)
    fitted on the training coefficients ``{variable: (n_snapshots, r_v)}``."""
    if kind not in SCALINGS:
        raise ValueError(f"scaling must be one of {SCALINGS}, got {kind!r}")
    offsets, scales = [], []
    for v, c in coefficients.items():
        if np.shape(c)[-1] == 0:  # a variable without modes (per_variable_pod's cap)
            continue
        c = _check_2d_points(c, f"coefficients of {v!r}")
        if kind == "none":
            offsets.append(np.zeros(c.shape[1]))
            scales.append(np.ones(c.shape[1]))
        elif kind == "std":
            s = float(np.std(c))
            # a field that does not change (e.g. a still solid): its spread is rounding
            s = s if s > 1e-12 * float(np.abs(c).max()) else 1.0
            offsets.append(np.zeros(c.shape[1]))
            scales.append(np.full(c.shape[1], s))
        else:
            lo, hi = c.min(axis=0), c.max(axis=0)
            half = (hi - lo) / 2
            offsets.append((hi + lo) / 2)
            scales.append(np.where(half > 1e-12 * np.abs(c).max(axis=0), half, 1.0))
    return CoefficientScaling(
        kind, np.concatenate([np.zeros(0), *offsets]), np.concatenate([np.zeros(0), *scales])
    )


# -------------------------------------------------------------------------- RBF surfaces


def gaussian_kernel(X: np.ndarray, centres: np.ndarray, sigma: float) -> np.ndarray:
    """``phi(||x_i - c_j||)`` with ``phi(r) = exp(-(r / sigma)^2)`` (eq. 16): (n, N)."""
    return np.exp(-cdist(X, centres, "sqeuclidean") / sigma**2)


def shape_parameter(X: np.ndarray, rule: Mapping[str, Any]) -> float:
    """``sigma`` of the Gaussian from the training inputs ``X`` (N, d) and an explicit rule:
    ``{"rule": "fixed", "value": s}``, ``{"rule": "mean_distance", "factor": c}`` (c times
    the mean pairwise distance) or ``{"rule": "max_min_distance", "factor": c}`` (c times
    the largest nearest-neighbour distance)."""
    if not isinstance(rule, Mapping) or "rule" not in rule:
        raise ValueError(
            f"sigma: expected a mapping with a 'rule' key (one of {SIGMA_RULES}), got {rule!r}"
        )
    name = rule["rule"]
    if name not in SIGMA_RULES:
        raise ValueError(f"sigma rule must be one of {SIGMA_RULES}, got {name!r}")
    key = "value" if name == "fixed" else "factor"
    extra = set(rule) - {"rule", key}
    if key not in rule or extra:
        raise ValueError(f"sigma rule {name!r} takes exactly the key {key!r}, got {dict(rule)}")
    c = float(rule[key])
    if not (np.isfinite(c) and c > 0):
        raise ValueError(f"sigma rule {name!r}: {key} must be a finite number > 0, got {c}")
    if name == "fixed":
        return c
    X = _check_2d_points(X, "training inputs")
    if X.shape[0] < 2:
        raise ValueError(f"sigma rule {name!r} needs at least 2 training inputs, got {X.shape[0]}")
    d = pdist(X)
    if name == "mean_distance":
        base = float(d.mean())
    else:
        D = squareform(d)
        np.fill_diagonal(D, np.inf)
        base = float(D.min(axis=1).max())
    if not base > 0:
        raise ValueError(f"sigma rule {name!r}: the training inputs are all identical")
    return c * base


def condition_number(A: np.ndarray) -> float:
    """2-norm condition number of a symmetric matrix from its eigenvalues (inf if singular)."""
    lam = np.abs(np.linalg.eigvalsh(A))
    return float(lam.max() / lam.min()) if lam.min() > 0 else float("inf")


@dataclass(frozen=True)
class Hypersurfaces:
    """The Gaussian RBF interpolants ``f_j`` of all output coordinates (eq. 16), with an
    optional degree-1 polynomial tail: ``f(x) = sum_i w_i phi(||x - x_i||) + b_0 + B^T x``."""

    centres: np.ndarray  # (N, d) training inputs x_i
    weights: np.ndarray  # (N, d_out), column j = the weights of f_j
    sigma: float
    ridge: float
    solver: str
    condition_number: float  # of A + ridge I (2-norm), or of the saddle system (1-norm)
    tail: np.ndarray | None = None  # (d + 1, d_out): b_0 and B of the degree-1 tail

    def _check_input(self, x: np.ndarray) -> np.ndarray:
        x = np.asarray(x, dtype=float)
        if x.shape[-1:] != self.centres.shape[1:] or x.ndim > 2:
            raise ValueError(
                f"hypersurface input: expected shape ({self.centres.shape[1]},) "
                f"or (n, {self.centres.shape[1]}), got {x.shape}"
            )
        return x

    def __call__(self, x: np.ndarray) -> np.ndarray:
        """``f(x)`` for one point (d,) -> (d_out,) or several (n, d) -> (n, d_out)."""
        x = self._check_input(x)
        X = np.atleast_2d(x)
        y = gaussian_kernel(X, self.centres, self.sigma) @ self.weights
        if self.tail is not None:
            y = y + self.tail[0] + X @ self.tail[1:]
        return y.reshape(*x.shape[:-1], self.weights.shape[1])

    def nearest_centre(self, x: np.ndarray) -> np.ndarray:
        """Distance of each input to its nearest centre, in units of ``sigma``: the largest
        kernel weight of the input is ``exp(-d^2)`` (a lookup table shows as d >> 1)."""
        X = np.atleast_2d(self._check_input(x))
        return np.sqrt(cdist(X, self.centres, "sqeuclidean").min(axis=1)) / self.sigma


def fit_hypersurfaces(
    X: np.ndarray,
    Y: np.ndarray,
    sigma: float,
    ridge: float = 0.0,
    solver: str = "cholesky",
    condition_limit: float = CONDITION_LIMIT,
    tail: bool = False,
) -> Hypersurfaces:
    """Weights of eq. (15), ``(A + ridge I) W = Y``, for all outputs at once ([NIROM]
    Algorithm 3). Raises :class:`RBFConditioningError` when ``cond(A + ridge I)`` exceeds
    ``condition_limit`` or the Cholesky factorisation fails.

    ``tail``: add a degree-1 polynomial, solving the saddle system
    ``[[A + ridge I, P], [P^T, 0]] [W; B] = [Y; 0]`` with ``P = [1, X]`` by LU (Fasshauer,
    *Meshfree Approximation Methods with MATLAB*, 2007, ch. 6); a state far from every
    centre then maps to the tail's affine fit instead of to 0."""
    X = _check_2d_points(X, "training inputs")
    Y = _check_2d_points(Y, "training outputs")
    if Y.shape[0] != X.shape[0]:
        raise ValueError(f"{X.shape[0]} training inputs but {Y.shape[0]} outputs")
    if solver not in SOLVERS:
        raise ValueError(f"solver must be one of {SOLVERS}, got {solver!r}")
    if not (np.isfinite(sigma) and sigma > 0):
        raise ValueError(f"sigma must be a finite number > 0, got {sigma}")
    if not (np.isfinite(ridge) and ridge >= 0):
        raise ValueError(f"ridge must be a finite number >= 0, got {ridge}")
    if not condition_limit > 1:
        raise ValueError(f"condition_limit must be > 1, got {condition_limit}")
    if tail:
        inverse, cond = _saddle_inverse(X, sigma, ridge, condition_limit)
        C = inverse[:, : X.shape[0]] @ Y
        return Hypersurfaces(
            X, C[: X.shape[0]], float(sigma), float(ridge), "lu", cond, C[X.shape[0] :]
        )
    A = gaussian_kernel(X, X, sigma) + ridge * np.eye(X.shape[0])
    cond = condition_number(A)
    where = (
        f"cond(A + lambda I) = {cond:.3e}, sigma = {sigma:.6g}, ridge lambda = {ridge:g}, "
        f"N = {X.shape[0]} training levels"
    )
    if cond > condition_limit:
        raise RBFConditioningError(
            f"RBF kernel matrix too ill-conditioned ({where}; limit {condition_limit:.3e}): "
            f"{REMEDY}",
            cond,
            sigma,
        )
    if solver == "cholesky":
        try:
            W = sla.cho_solve(sla.cho_factor(A, lower=True), Y)
        except np.linalg.LinAlgError as err:
            raise RBFConditioningError(
                f"Cholesky factorisation of the RBF kernel matrix failed ({err}; {where}): "
                f"{REMEDY}",
                cond,
                sigma,
            ) from err
    else:
        W = sla.lu_solve(sla.lu_factor(A), Y)
    return Hypersurfaces(X, W, float(sigma), float(ridge), solver, cond)


def _check_tail_size(X: np.ndarray) -> None:
    """A degree-1 tail has ``d + 1`` coefficients per output: refuse fewer than ``d + 2``
    training inputs, naming that (an unsolvable fit, recorded by the stages as a failure)."""
    N, d = X.shape
    if N < d + 2:
        raise RBFConditioningError(
            f"a degree-1 tail on {d} input coordinates needs at least {d + 2} training "
            f"pairs, got {N}: use fewer modes or more levels",
            float("inf"),
            float("nan"),
        )


def _saddle_inverse(
    X: np.ndarray, sigma: float, ridge: float, condition_limit: float
) -> tuple[np.ndarray, float]:
    """Inverse of the saddle matrix ``M = [[A + ridge I, P], [P^T, 0]]``, ``P = [1, X]``,
    and its 1-norm condition number; :class:`RBFConditioningError` above the limit."""
    _check_tail_size(X)
    N, d = X.shape
    P = np.hstack([np.ones((N, 1)), X])
    M = np.block(
        [[gaussian_kernel(X, X, sigma) + ridge * np.eye(N), P], [P.T, np.zeros((d + 1, d + 1))]]
    )
    try:
        inverse = sla.lu_solve(sla.lu_factor(M, check_finite=False), np.eye(N + d + 1))
    except (np.linalg.LinAlgError, sla.LinAlgWarning) as err:  # pragma: no cover
        raise RBFConditioningError(f"saddle system singular ({err})", float("inf"), sigma)
    cond = float(np.abs(M).sum(axis=0).max() * np.abs(inverse).sum(axis=0).max())
    if not (np.isfinite(cond) and cond <= condition_limit):
        raise RBFConditioningError(
            f"RBF saddle system too ill-conditioned (1-norm condition {cond:.3e}, sigma = "
            f"{sigma:.6g}, ridge = {ridge:g}, N = {N}; limit {condition_limit:.3e}): {REMEDY}",
            cond,
            sigma,
        )
    return inverse, cond


def leave_one_out_error(
    X: np.ndarray,
    Y: np.ndarray,
    sigma: float,
    ridge: float = 0.0,
    tail: bool = False,
    condition_limit: float = CONDITION_LIMIT,
) -> float:
    """RMS leave-one-out error of the interpolant over all training pairs and outputs, by
    Rippa's closed form (Rippa, Adv. Comput. Math. 11, 1999, eq. 2.7):
    ``e_i = c_i / (M^-1)_ii`` with ``c = M^-1 [Y; 0]``, no refit; it holds with the ridge
    and the polynomial tail (Fasshauer and Zhang, Numer. Algorithms 45, 2007)."""
    X = _check_2d_points(X, "training inputs")
    Y = _check_2d_points(Y, "training outputs")
    N = X.shape[0]
    if tail:
        inverse, _ = _saddle_inverse(X, sigma, ridge, condition_limit)
        inverse = inverse[:N, :N]
    else:
        lam, V = np.linalg.eigh(gaussian_kernel(X, X, sigma) + ridge * np.eye(N))
        cond = float(np.abs(lam).max() / np.abs(lam).min()) if np.abs(lam).min() > 0 else np.inf
        if cond > condition_limit:
            raise RBFConditioningError(
                f"RBF kernel matrix too ill-conditioned (cond {cond:.3e}, sigma = {sigma:.6g})",
                cond,
                sigma,
            )
        inverse = (V / lam) @ V.T  # one decomposition gives the condition and the inverse
    E = (inverse @ Y) / np.diag(inverse)[:, None]
    return float(np.sqrt(np.mean(E**2)))


def loocv_shape_parameter(
    X: np.ndarray,
    Y: np.ndarray,
    factors: Sequence[float],
    ridge: float = 0.0,
    tail: bool = False,
    condition_limit: float = CONDITION_LIMIT,
) -> tuple[float, list[dict]]:
    """``sigma`` with the least leave-one-out error (:func:`leave_one_out_error`) among
    ``factors`` times the mean pairwise distance of ``X``, and the sweep (one row per
    candidate: factor, sigma, loo_error, NaN where the system is too ill-conditioned).
    Raises :class:`RBFConditioningError` when every candidate is."""
    if not factors or any(not (np.isfinite(f) and f > 0) for f in factors):
        raise ValueError(f"sigma factors must be finite numbers > 0, got {list(factors)}")
    base = shape_parameter(X, {"rule": "mean_distance", "factor": 1.0})
    sweep = []
    for f in sorted(factors):
        try:
            e = leave_one_out_error(X, Y, f * base, ridge, tail, condition_limit)
        except RBFConditioningError:
            e = float("nan")
        sweep.append({"factor": float(f), "sigma": f * base, "loo_error": e})
    ok = [r for r in sweep if np.isfinite(r["loo_error"])]
    if not ok:
        raise RBFConditioningError(
            f"every candidate sigma ({[r['sigma'] for r in sweep]}) gives a system above the "
            f"condition limit {condition_limit:.3e}: {REMEDY}",
            float("inf"),
            base,
        )
    return min(ok, key=lambda r: r["loo_error"])["sigma"], sweep


def rollout_selection(
    X: np.ndarray,
    Y: np.ndarray,
    states: Sequence[np.ndarray],
    mus: Sequence[np.ndarray],
    factors: Sequence[float],
    ridges: Sequence[float],
    solver: str = "lu",
    tail: bool = False,
    condition_limit: float = CONDITION_LIMIT,
) -> tuple[Hypersurfaces, list[dict]]:
    """The hypersurfaces, over ``factors`` (times the mean pairwise distance of ``X``) and
    ``ridges``, whose roll-out from each training trajectory's first state stays nearest
    that trajectory: the score is the mean over trajectories and levels of
    ``||x^n - s^n|| / ||s^n||`` (scaled states), inf for a roll-out that diverges. Unlike
    the one-step leave-one-out error it sees an unstable map (an error that compounds),
    but it is measured on the training trajectories: a reconstructive choice. ``mus``:
    each trajectory's scaled parameter coordinates (empty arrays for the paper's map)."""
    if not factors or not ridges:
        raise ValueError("rollout selection needs at least one sigma factor and one ridge")
    if any(not (np.isfinite(r) and r >= 0) for r in ridges):
        raise ValueError(f"ridges must be finite numbers >= 0, got {list(ridges)}")
    base = shape_parameter(X, {"rule": "mean_distance", "factor": 1.0})
    best, rows = None, []
    for f in sorted(factors):
        for r in sorted(ridges):
            try:
                hs = fit_hypersurfaces(X, Y, f * base, r, solver, condition_limit, tail)
            except RBFConditioningError:
                rows.append({"factor": float(f), "sigma": f * base, "ridge": r, "score": np.nan})
                continue
            score = _rollout_score(hs, states, mus)
            rows.append({"factor": float(f), "sigma": f * base, "ridge": r, "score": score})
            if best is None or score < best[0]:
                best = (score, hs)
    if best is None:
        raise RBFConditioningError(
            f"every candidate (sigma factors {list(factors)}, ridges {list(ridges)}) is above "
            f"the condition limit {condition_limit:.3e}: {REMEDY}",
            float("inf"),
            base,
        )
    return best[1], rows


def _rollout_score(hs: Hypersurfaces, states: Sequence[np.ndarray], mus) -> float:
    errors = []
    for s, m in zip(states, mus):
        x = s[0]
        with np.errstate(all="ignore"):
            for n in range(1, s.shape[0]):
                x = hs(np.concatenate([x, m]))
                e = np.linalg.norm(x - s[n]) / max(np.linalg.norm(s[n]), np.finfo(float).tiny)
                if not np.isfinite(e) or e > 1e3:
                    return float("inf")
                errors.append(e)
    return float(np.mean(errors))


def training_pairs(states: Sequence[np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    """Inputs ``x^{n-1}`` and outputs ``x^n`` (eq. 14) from consecutive levels of each
    trajectory's states (n_levels, d); no pair spans two trajectories."""
    states = [_check_2d_points(s, f"states of trajectory {k}") for k, s in enumerate(states)]
    if not states:
        raise ValueError("no trajectories to take training pairs from")
    for k, s in enumerate(states):
        if s.shape[0] < 2:
            raise ValueError(
                f"trajectory {k} has {s.shape[0]} level(s): at least 2 are needed "
                f"to train the hypersurfaces"
            )
        if s.shape[1] != states[0].shape[1]:
            raise ValueError(
                f"trajectory {k} has states of size {s.shape[1]}, "
                f"trajectory 0 of {states[0].shape[1]}"
            )
    return np.vstack([s[:-1] for s in states]), np.vstack([s[1:] for s in states])


# ------------------------------------------------------------------------------- NIROM


@dataclass(frozen=True)
class NIROM:
    """POD bases, coefficient scaling, hypersurfaces, and the training range of the inputs."""

    bases: dict[str, PODBasis]
    scaling: CoefficientScaling
    hypersurfaces: Hypersurfaces
    sigma_rule: dict
    lower: np.ndarray  # (d,) accepted range of a state fed to f (scaled coordinates)
    upper: np.ndarray
    range_tol: float | None
    #: The parametric map ``x^n = f(x^{n-1}, mu)``: mu's input coordinates are
    #: ``(mu - param_offset) / param_scale``; None for the paper's ``f(x^{n-1})``.
    param_offset: np.ndarray | None = None
    param_scale: np.ndarray | None = None
    #: The leave-one-out sweep that chose sigma (rule ``loocv``), else empty.
    sigma_sweep: tuple = ()

    @property
    def variables(self) -> tuple[str, ...]:
        return tuple(self.bases)

    @property
    def slices(self) -> dict[str, slice]:
        """Where each variable's coefficients sit in the concatenated state."""
        out, start = {}, 0
        for v, b in self.bases.items():
            out[v] = slice(start, start + b.size)
            start += b.size
        return out

    @property
    def condition_number(self) -> float:
        return self.hypersurfaces.condition_number

    def project(self, fields: Mapping[str, np.ndarray]) -> np.ndarray:
        """Scaled state ``x`` of fields ``{variable: (n_values,) or (k, n_values)}``:
        ``alpha_v = Psi_v^T (u_v - shift_v)`` for each variable, concatenated (eq. 14)."""
        if set(fields) != set(self.bases):
            raise ValueError(
                f"fields have variables {sorted(fields)}, the model {sorted(self.bases)}"
            )
        parts = []
        for v, b in self.bases.items():
            u = np.asarray(fields[v], dtype=float)
            if u.ndim not in (1, 2) or u.shape[-1] != b.modes.shape[0]:
                raise ValueError(
                    f"variable {v!r}: expected (n_values,) or (k, n_values) with "
                    f"n_values = {b.modes.shape[0]}, got {u.shape}"
                )
            if not np.all(np.isfinite(u)):
                raise ValueError(f"variable {v!r}: fields contain NaN or inf")
            parts.append(b.project(u))
        return self.scaling.apply(np.concatenate(parts, axis=-1))

    def map_input(self, x: np.ndarray, mu=None) -> np.ndarray:
        """The input of ``f``: the state, and the scaled parameter of a parametric map."""
        if self.param_offset is None:
            if mu is not None:
                raise ValueError("this NIROM's map takes no parameter (trained without params)")
            return x
        if mu is None:
            raise ValueError("this NIROM's map is parametric: give the run's parameter mu")
        m = (np.atleast_1d(np.asarray(mu, dtype=float)) - self.param_offset) / self.param_scale
        if m.shape != self.param_offset.shape or not np.all(np.isfinite(m)):
            raise ValueError(f"mu: expected {self.param_offset.size} finite value(s), got {mu!r}")
        x = np.asarray(x, dtype=float)
        return np.concatenate([x, np.broadcast_to(m, (*x.shape[:-1], m.size))], axis=-1)

    def interpolate_step(self, x: np.ndarray, mu=None) -> np.ndarray:
        """One time level: ``x^n = f(x^{n-1})`` ([NIROM] Algorithm 4, step 2), or
        ``f(x^{n-1}, mu)`` for a parametric map."""
        return self.hypersurfaces(self.map_input(x, mu))

    def coefficients(self, x: np.ndarray) -> dict[str, np.ndarray]:
        """Unscaled POD coefficients per variable of state(s) ``x``."""
        a = self.scaling.invert(np.asarray(x, dtype=float))
        return {v: a[..., s] for v, s in self.slices.items()}

    def reconstruct(self, x: np.ndarray) -> dict[str, np.ndarray]:
        """Fields ``u_v = shift_v + Psi_v alpha_v`` (eq. 13) of state(s) ``x``."""
        return {v: self.bases[v].reconstruct(a) for v, a in self.coefficients(x).items()}

    def check_state(self, x: np.ndarray, level: int, fed_to_f: bool = True) -> None:
        """Raise :class:`RolloutError` if state ``x`` at ``level`` is non-finite or (when it
        is an input of ``f`` and ``range_tol`` is not None) outside the training range."""
        bad = ~np.isfinite(x)
        if bad.any():
            v = self._variable_of(int(np.flatnonzero(bad)[0]))
            raise RolloutError(
                f"NIROM roll-out non-finite at level {level}: variable {v!r} "
                f"has NaN or inf coefficients",
                level,
                v,
            )
        if not fed_to_f or self.range_tol is None:
            return
        out = (x < self.lower) | (x > self.upper)
        if out.any():
            j = int(np.flatnonzero(out)[0])
            v = self._variable_of(j)
            k = j - self.slices[v].start
            a = self.scaling.invert(np.stack([x, self.lower, self.upper]))[:, j]
            raise RolloutError(
                f"NIROM roll-out leaves the training range at level {level}: variable {v!r}, "
                f"coefficient {k} = {a[0]:.6g} outside [{a[1]:.6g}, {a[2]:.6g}] (training "
                f"inputs' range widened by range_tol = {self.range_tol:g} of its width)",
                level,
                v,
            )

    def _variable_of(self, j: int) -> str:
        return next(v for v, s in self.slices.items() if s.start <= j < s.stop)

    def rollout(
        self, initial_fields: Mapping[str, np.ndarray], n_levels: int, mu=None
    ) -> np.ndarray:
        """Scaled states ``x^0 .. x^N`` (N + 1, d): project the initial condition, march
        ([NIROM] Algorithm 4; ``mu``: the run's parameter, for a parametric map). Raises
        :class:`RolloutError` at the first bad level."""
        if (
            isinstance(n_levels, bool)
            or not isinstance(n_levels, (int, np.integer))
            or n_levels < 0
        ):
            raise ValueError(f"n_levels: expected an integer >= 0, got {n_levels!r}")
        x = self.project(initial_fields)
        if x.ndim != 1:
            raise ValueError(
                "initial_fields: expected one field per variable (n_values,), "
                f"got a state of shape {x.shape}"
            )
        states = np.empty((n_levels + 1, x.size))
        n = 0
        try:
            self.check_state(x, 0, fed_to_f=n_levels > 0)
            states[0] = x
            for n in range(1, n_levels + 1):
                x = self.interpolate_step(x, mu)
                self.check_state(x, n, fed_to_f=n < n_levels)
                states[n] = x
        except RolloutError as exc:
            finite = bool(np.isfinite(x).all())
            if finite:
                states[n] = x  # the level that left the range, kept for the record
            exc.states = states[: n + 1] if finite else states[:n]
            raise
        return states

    def predict(
        self, initial_fields: Mapping[str, np.ndarray], n_levels: int, mu=None
    ) -> dict[str, np.ndarray]:
        """Fields ``{variable: (N + 1, n_values)}`` of the roll-out (level 0 included: the
        projected and reconstructed initial condition)."""
        return self.reconstruct(self.rollout(initial_fields, n_levels, mu))


def _training_range(X: np.ndarray, tol: float | None) -> tuple[np.ndarray, np.ndarray]:
    lo, hi = X.min(axis=0), X.max(axis=0)
    if tol is None:
        return np.full_like(lo, -np.inf), np.full_like(hi, np.inf)
    w = hi - lo
    slack = tol * w + 1e-8 * np.maximum(w, np.abs(X).max(axis=0)) + np.finfo(float).tiny
    return lo - slack, hi + slack


def fit_nirom(
    trajectories: Trajectory | Sequence[Trajectory],
    centering: str,
    modes: int | Mapping[str, int] | None,
    sigma: Mapping[str, Any],
    scaling: str = "none",
    ridge: float = 0.0,
    solver: str = "cholesky",
    range_tol: float | None = DEFAULT_RANGE_TOL,
    condition_limit: float = CONDITION_LIMIT,
    pod_method: str = "svd",
    cap_modes: bool = False,
    tail: bool = False,
    params: Sequence | None = None,
    mu_weight: float = 1.0,
    bases: Mapping[str, PODBasis] | None = None,
) -> NIROM:
    """Offline stage ([NIROM] Algorithms 2-3) on one trajectory ``{variable: (n_levels,
    n_values)}`` or several (case 2c). ``sigma`` is a rule of :func:`shape_parameter`, or
    ``{"rule": "loocv", "factors": [...]}`` (:func:`loocv_shape_parameter`).

    ``tail``: a degree-1 polynomial tail (:func:`fit_hypersurfaces`). ``params``: one
    parameter vector per trajectory makes the map parametric, ``x^n = f(x^{n-1}, mu)``;
    mu's input coordinates are standardised over the trajectories and multiplied by
    ``mu_weight`` times the standard deviation of all state coordinates, so that the
    parameter weighs in the distances like ``mu_weight`` state coordinates. ``bases``:
    POD bases computed before (e.g. once for several basis sizes, :func:`truncate`); then
    ``centering``, ``modes`` and ``pod_method`` are not used."""
    if scaling not in SCALINGS:
        raise ValueError(f"scaling must be one of {SCALINGS}, got {scaling!r}")
    if range_tol is not None and not (np.isfinite(range_tol) and range_tol >= 0):
        raise ValueError(f"range_tol must be a finite number >= 0 or None, got {range_tol}")
    trajs = _as_trajectories(trajectories)
    for k, t in enumerate(trajs):
        n = next(iter(t.values())).shape[0]
        if n < 2:
            raise ValueError(
                f"trajectory {k} has {n} level(s): at least 2 are needed to train the hypersurfaces"
            )
    if bases is None:
        bases = per_variable_pod(trajs, centering, modes, pod_method, cap_modes)
    elif set(bases) != set(trajs[0]):
        raise ValueError(f"bases for {sorted(bases)}, trajectories hold {sorted(trajs[0])}")
    bases = dict(bases)
    coeffs = [{v: b.project(t[v]) for v, b in bases.items()} for t in trajs]
    scaler = fit_scaling({v: np.vstack([c[v] for c in coeffs]) for v in bases}, scaling)
    states = [scaler.apply(np.hstack([c[v] for v in bases])) for c in coeffs]
    X, Y = training_pairs(states)
    lower, upper = _training_range(X, range_tol)
    offset = scale = None
    if params is not None:
        offset, scale = _param_scaling(params, len(trajs), X, mu_weight)
        mus = np.atleast_2d(np.asarray(params, dtype=float)).reshape(len(trajs), -1) - offset
        X = np.hstack(
            [X, np.vstack([np.tile(m / scale, (s.shape[0] - 1, 1)) for m, s in zip(mus, states)])]
        )
    if tail:
        _check_tail_size(X)  # before a selection that would count it as ill-conditioning
    sweep: tuple = ()
    rule = sigma.get("rule") if isinstance(sigma, Mapping) else None
    if rule == LOOCV_RULE:
        if set(sigma) != {"rule", "factors"}:
            raise ValueError(
                f"sigma rule 'loocv' takes exactly the key 'factors', got {dict(sigma)}"
            )
        s, rows = loocv_shape_parameter(X, Y, sigma["factors"], ridge, tail, condition_limit)
        sweep = tuple(rows)
        surfaces = fit_hypersurfaces(X, Y, s, ridge, solver, condition_limit, tail)
    elif rule == ROLLOUT_RULE:
        if set(sigma) != {"rule", "factors", "ridges"}:
            raise ValueError(
                f"sigma rule 'rollout' takes exactly the keys 'factors' and 'ridges', "
                f"got {dict(sigma)}"
            )
        m = X[:, states[0].shape[1] :]  # the scaled parameter of each pair (none: empty)
        starts = np.cumsum([0] + [st.shape[0] - 1 for st in states])
        mus = [m[i] for i in starts[:-1]]
        surfaces, rows = rollout_selection(
            X, Y, states, mus, sigma["factors"], sigma["ridges"], solver, tail, condition_limit
        )
        sweep = tuple(rows)
    else:
        s = shape_parameter(X, sigma)
        surfaces = fit_hypersurfaces(X, Y, s, ridge, solver, condition_limit, tail)
    return NIROM(
        bases, scaler, surfaces, dict(sigma), lower, upper, range_tol, offset, scale, sweep
    )


def _param_scaling(params, n_runs: int, X: np.ndarray, weight: float):
    """Offset and scale of a parametric map's mu coordinates (:func:`fit_nirom`)."""
    mus = np.asarray(params, dtype=float)
    mus = mus.reshape(n_runs, -1) if mus.size % max(n_runs, 1) == 0 else mus
    if mus.ndim != 2 or mus.shape[0] != n_runs or not np.all(np.isfinite(mus)):
        raise ValueError(
            f"params: expected one finite parameter vector per trajectory ({n_runs}), "
            f"got {np.shape(params)}"
        )
    if n_runs < 2:
        raise ValueError("a parametric map needs at least 2 trajectories with their params")
    if not (np.isfinite(weight) and weight > 0):
        raise ValueError(f"mu_weight must be a finite number > 0, got {weight}")
    spread = mus.std(axis=0)
    if np.any(spread == 0):
        raise ValueError("params: a parameter is the same in every trajectory")
    offset = mus.mean(axis=0)
    return offset, spread / (weight * float(X.std()))


# ------------------------------------------------------------------------------- errors


def relative_initial_error(approx: np.ndarray, reference: np.ndarray) -> float:
    """Eq. (17): ``100 sqrt(sum (phi_0 - phi_0^P)^2 / sum phi_0^2)``, in percent."""
    approx, reference = np.asarray(approx, dtype=float), np.asarray(reference, dtype=float)
    if approx.ndim != 1 or approx.shape != reference.shape:
        raise ValueError(
            f"eq. (17) compares two fields of one level (n_values,): got "
            f"{approx.shape} and {reference.shape}"
        )
    return float(100.0 * np.sqrt(relative_squared_errors(approx, reference)[0]))


def initial_errors(model: NIROM, initial_fields: Mapping[str, np.ndarray]) -> dict[str, float]:
    """Eq. (17) per variable: the FOM initial condition against its projection and
    reconstruction onto the model's bases ([NIROM] Table 1). NaN for a variable whose
    initial field is zero (eq. 17 is undefined there, e.g. the velocity of a gas at rest)."""
    rom = model.reconstruct(model.project(initial_fields))
    out = {}
    for v in model.variables:
        ref = np.asarray(initial_fields[v], dtype=float)
        out[v] = float("nan") if not np.any(ref) else relative_initial_error(rom[v], ref)
    return out


def _check_pair(rom: np.ndarray, fom: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    rom, fom = np.asarray(rom, dtype=float), np.asarray(fom, dtype=float)
    if rom.ndim != 2 or rom.shape != fom.shape:
        raise ValueError(
            f"expected two arrays (n_levels, n_values) of one shape, got "
            f"{rom.shape} and {fom.shape}"
        )
    if not (np.all(np.isfinite(rom)) and np.all(np.isfinite(fom))):
        raise ValueError("fields contain NaN or inf")
    return rom, fom


def rmse_over_time(rom: np.ndarray, fom: np.ndarray) -> np.ndarray:
    """``rmse(rom_n, fom_n)`` per time level n ([NIROM] Figs. 6, 12): (n_levels,)."""
    rom, fom = _check_pair(rom, fom)
    return np.array([rmse(a, b) for a, b in zip(rom, fom, strict=True)])


def correlation_over_time(rom: np.ndarray, fom: np.ndarray) -> np.ndarray:
    """Pearson ``r(rom_n, fom_n)`` per time level n ([NIROM] Figs. 6, 12): (n_levels,);
    NaN at a level where either field is constant (correlation undefined there)."""
    rom, fom = _check_pair(rom, fom)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.array([pearson(a, b) for a, b in zip(rom, fom, strict=True)])
