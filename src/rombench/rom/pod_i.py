"""POD-I: the POD coefficients of each time level interpolated in the parameter.

The parametric NIROM of Xiao, Fang, Pain et al. ("A parameterized non-intrusive reduced
order model and error analysis for general time-dependent nonlinear partial differential
equations and its applications", CMAME 317, 2017; their P-NIROM): one POD basis per
variable from the snapshots of all training runs, then, at every time level ``n``, the
coefficient vector ``alpha^n(mu)`` of an unseen parameter ``mu`` interpolated from the
training runs' ``alpha^n(mu_k)``:

- ``linear``: piecewise linear in a scalar ``mu`` (``numpy.interp`` per coefficient),
  continued linearly from the two nearest runs outside the training range (flagged by
  :meth:`PodI.extrapolates`);
- ``gpr``: a Gaussian process per time level (scikit-learn's GaussianProcessRegressor, one
  anisotropic-free RBF kernel with a white-noise term, shared by the level's coefficients,
  hyperparameters by maximum likelihood), whose mean is the prediction.

- ``ml`` (:func:`fit_pod_ml`): POD-ML in ``(t, mu)``, the [GROM] network (sec. 2.4, its
  POD-ML: a sigmoid network from the inputs to the POD coefficients) with the time as a
  second input, one network for every level and run (:class:`PodML`).

Unlike the map ``x^n = f(x^{n-1})`` of [NIROM] nothing is marched: a level's error does
not feed the next, but a level can only be predicted where every training run has it.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from rombench.errors import TooFewRunsError
from rombench.rom.nirom import VARIABLES, Trajectory, per_variable_pod
from rombench.rom.pod import PODBasis

KINDS = ("linear", "gpr")


@dataclass
class PodI:
    """Per-variable POD bases and the training runs' coefficients at every level."""

    bases: dict[str, PODBasis]
    params: np.ndarray  # (R,) training parameters, ascending
    coefficients: np.ndarray  # (R, L, d) concatenated coefficients per run and level
    kind: str
    models: list | None = None  # gpr: one fitted GaussianProcessRegressor per level

    @property
    def n_levels(self) -> int:
        return self.coefficients.shape[1]

    def extrapolates(self, mu: float) -> bool:
        return not self.params[0] <= mu <= self.params[-1]

    def coefficients_at(self, mu: float, level: int) -> np.ndarray:
        """``alpha^level(mu)``, concatenated over the variables: (d,)."""
        mu = float(mu)
        if not np.isfinite(mu):
            raise ValueError(f"mu must be finite, got {mu}")
        if not 0 <= level < self.n_levels:
            raise ValueError(f"level {level} outside the training runs' 0..{self.n_levels - 1}")
        if self.kind == "gpr":
            return self.models[level].predict(np.array([[mu]]))[0]
        return _linear(self.params, self.coefficients[:, level], mu)

    def reconstruct(self, a: np.ndarray) -> dict[str, np.ndarray]:
        """Fields ``shift_v + Psi_v alpha_v`` of concatenated coefficients (…, d)."""
        out, start = {}, 0
        for v, b in self.bases.items():
            out[v] = b.reconstruct(a[..., start : start + b.size])
            start += b.size
        return out

    def predict_level(self, mu: float, level: int) -> dict[str, np.ndarray]:
        """Fields ``{variable: (n_values,)}`` of one level at ``mu`` (the online step)."""
        return self.reconstruct(self.coefficients_at(mu, level))

    def predict(self, mu: float, n_levels: int | None = None) -> dict[str, np.ndarray]:
        """Fields ``{variable: (L, n_values)}`` of every level at ``mu``."""
        n = self.n_levels if n_levels is None else n_levels
        return self.reconstruct(np.stack([self.coefficients_at(mu, k) for k in range(n)]))


def bracket(x: np.ndarray, mu: float) -> tuple[int, float]:
    """``(i, t)`` with ``mu = (1 - t) x[i] + t x[i + 1]`` for ascending ``x``: the two
    bracketing values inside the range, the two nearest beyond it (``t`` < 0 or > 1)."""
    if mu <= x[0]:
        i = 0
    elif mu >= x[-1]:
        i = x.size - 2
    else:
        i = int(np.searchsorted(x, mu)) - 1
    return i, float((mu - x[i]) / (x[i + 1] - x[i]))


def _linear(x: np.ndarray, Y: np.ndarray, mu: float) -> np.ndarray:
    """Piecewise-linear interpolation of rows ``Y`` (R, d) at ``mu`` (:func:`bracket`)."""
    i, t = bracket(x, mu)
    return (1 - t) * Y[i] + t * Y[i + 1]


def fit_pod_i(
    trajectories: Sequence[Trajectory],
    params: Sequence[float],
    centering: str,
    modes: int | None,
    kind: str,
    restarts: int = 2,
    seed: int = 0,
    pod_method: str = "snapshots",
    bases: dict[str, PODBasis] | None = None,
) -> PodI:
    """POD-I on training runs ``trajectories`` with scalar parameters ``params``: the same
    number of levels in every run; at least 2 runs (linear) or 3 (gpr). ``bases``: POD
    bases computed before (then ``centering``, ``modes`` and ``pod_method`` are unused)."""
    if kind not in KINDS:
        raise ValueError(f"POD-I kind must be one of {KINDS}, got {kind!r}")
    mu = np.asarray(params, dtype=float)
    if mu.ndim != 1 or mu.size != len(trajectories) or not np.all(np.isfinite(mu)):
        raise ValueError(
            f"params: expected one finite scalar per run ({len(trajectories)}), got {params!r}"
        )
    if mu.size < (3 if kind == "gpr" else 2) or np.unique(mu).size != mu.size:
        raise TooFewRunsError(
            f"POD-I {kind} needs at least {3 if kind == 'gpr' else 2} runs with distinct "
            f"parameters, got {mu.tolist()}"
        )
    levels = {next(iter(t.values())).shape[0] for t in trajectories}
    if len(levels) != 1:
        raise ValueError(f"POD-I needs the same time levels in every run, got {sorted(levels)}")
    order = np.argsort(mu)
    trajs = [trajectories[k] for k in order]
    if bases is None:
        bases = per_variable_pod(trajs, centering, modes, pod_method, cap=True)
    names = [v for v in VARIABLES if v in bases] + [v for v in bases if v not in VARIABLES]
    bases = {v: bases[v] for v in names}
    C = np.stack([np.hstack([bases[v].project(t[v]) for v in names]) for t in trajs])
    model = PodI(bases, mu[order], C, kind)
    if kind == "gpr":
        model.models = [_gp(mu[order], C[:, n], restarts, seed) for n in range(C.shape[1])]
    return model


def _gp(mu: np.ndarray, Y: np.ndarray, restarts: int, seed: int):
    """One level's Gaussian process in mu: ``c RBF(l) + white``, outputs normalised."""
    from sklearn.gaussian_process import GaussianProcessRegressor
    from sklearn.gaussian_process.kernels import RBF, ConstantKernel, WhiteKernel

    span = float(mu[-1] - mu[0])
    kernel = ConstantKernel(1.0, (1e-3, 1e3)) * RBF(span, (span / 20, span * 20)) + WhiteKernel(
        1e-6, (1e-10, 1e-1)
    )
    gp = GaussianProcessRegressor(
        kernel, normalize_y=True, n_restarts_optimizer=restarts, random_state=seed
    )
    with np.errstate(all="ignore"):
        import warnings

        from sklearn.exceptions import ConvergenceWarning

        with warnings.catch_warnings():
            warnings.simplefilter("ignore", ConvergenceWarning)
            return gp.fit(mu[:, None], Y)


@dataclass
class PodML(PodI):
    """POD-ML in ``(t, mu)``: ``alpha^n(mu) = N(t_n, mu)``, one network for all levels."""

    times: np.ndarray | None = None  # (L,) the levels' times
    network: object = None  # rombench.rom.ml.TrainedModel

    def coefficients_at(self, mu: float, level: int) -> np.ndarray:
        return self.coefficients_all(mu, level + 1)[level]

    def coefficients_all(self, mu: float, n_levels: int) -> np.ndarray:
        """``alpha^n(mu)`` of levels ``0..n_levels - 1`` in one forward pass: (n, d)."""
        mu = float(mu)
        if not np.isfinite(mu):
            raise ValueError(f"mu must be finite, got {mu}")
        if not 1 <= n_levels <= self.n_levels:
            raise ValueError(f"{n_levels} levels asked, the training runs have {self.n_levels}")
        x = np.column_stack([self.times[:n_levels], np.full(n_levels, mu)])
        return self.network.predict(x)

    def predict_level(self, mu: float, level: int) -> dict[str, np.ndarray]:
        x = np.array([[self.times[level], float(mu)]])
        return self.reconstruct(self.network.predict(x)[0])

    def predict(self, mu: float, n_levels: int | None = None) -> dict[str, np.ndarray]:
        n = self.n_levels if n_levels is None else n_levels
        return self.reconstruct(self.coefficients_all(mu, n))


def fit_pod_ml(
    trajectories: Sequence[Trajectory],
    params: Sequence[float],
    times: np.ndarray,
    bases: dict[str, PODBasis],
    architecture: Sequence[int],
    settings,
    validation_mu: float | None = None,
) -> PodML:
    """POD-ML in ``(t, mu)`` on the training runs: the inputs ``(t_n, mu_k)`` of every
    level of every run, the targets their coefficients on ``bases`` (concatenated over
    the variables); ``settings``: a :class:`rombench.rom.ml.TrainSettings`.
    ``validation_mu``: the parameter of the training run whose levels are held back for
    early stopping (a grouped validation: a whole run, as the prediction asks of a whole
    run), in place of a random share of the levels."""
    from rombench.rom import ml

    pod_i = fit_pod_i(trajectories, params, "mean", None, "linear", bases=bases)
    R, L, _ = pod_i.coefficients.shape
    times = np.asarray(times, dtype=float)
    if times.shape != (L,) or not np.all(np.isfinite(times)):
        raise ValueError(f"times: expected {L} finite level times, got shape {times.shape}")
    x = np.column_stack([np.tile(times, R), np.repeat(pod_i.params, L)])
    y = pod_i.coefficients.reshape(R * L, -1)
    validation = None
    if validation_mu is not None:
        validation = np.flatnonzero(x[:, 1] == float(validation_mu))
        if validation.size != L:
            raise ValueError(
                f"validation_mu {validation_mu:g} is not one of the training runs' parameters "
                f"{pod_i.params.tolist()}"
            )
    network = ml.train(x, [y], ml.Architecture(*architecture), settings, validation=validation)
    return PodML(pod_i.bases, pod_i.params, pod_i.coefficients, "ml", times=times, network=network)
