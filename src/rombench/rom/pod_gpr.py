"""POD + Gaussian-process regression of the POD coefficients in the inputs.

Each coefficient ``zeta_k`` of the training snapshots, scaled (below), is a Gaussian
process over the inputs scaled to the unit box, with the anisotropic squared-exponential
kernel plus white noise

    k(x, x') = sigma^2 exp(-1/2 sum_d (x_d - x'_d)^2 / ell_d^2) + sigma_n^2 delta(x, x'),

hyperparameters ``(sigma, ell_1..ell_d, sigma_n)``, each ``ell_d`` at least the resolution
of its input (:func:`length_bounds`), by maximum marginal likelihood
(Rasmussen and Williams 2006, eqs. 2.30, 5.8; scikit-learn's ``GaussianProcessRegressor``,
its optimiser restarted from ``restarts`` seeded random points); the prediction is the
posterior mean (eq. 2.25), ``u = Psi_l zeta(x)``.

- ``sharing``: ``per_coefficient`` fits one process (its own hyperparameters) per
  coefficient; ``shared`` one kernel for all ``L`` coefficients together (their marginal
  likelihoods summed), whose first ``l`` outputs are the prediction of basis size ``l``.
- ``normalize_y``: ``False`` divides every coefficient by one overall scale (the RMS of
  the training coefficients; nothing is centred), so that the kernel's bounds are
  scale-free and, in a shared kernel, the large leading coefficients weigh most; ``True``
  centres and standardises each coefficient (scikit-learn's ``normalize_y``).
- ``noise_bounds``: the white-noise variance's bounds in those scaled units. The snapshots
  are noise-free: the upper bound keeps the noise from absorbing a coefficient's signal.

An optimiser that stops at its iteration limit or a hyperparameter on a bound raises
scikit-learn's ``ConvergenceWarning``; they are counted per fit (:attr:`PodGpr.warnings`)
and reported in :meth:`PodGpr.choice` with the fitted kernel, never silenced.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field

import numpy as np
from sklearn.exceptions import ConvergenceWarning
from sklearn.gaussian_process import GaussianProcessRegressor
from sklearn.gaussian_process.kernels import RBF, ConstantKernel, WhiteKernel

from rombench.rom.pod_rbf import UnitBox

SHARING = ("per_coefficient", "shared")


def variant_name(sharing: str, normalize_y: bool) -> str:
    """The comparison's ``variant`` of a POD-GPR fit."""
    return f"{sharing} normalized" if normalize_y else sharing


#: The length scales' upper bound, on the unit box (far past any input's range).
LENGTH_MAX = 1e3


def length_bounds(xs: np.ndarray) -> np.ndarray:
    """Per input (d, 2): the length scale's bounds on the unit-box inputs ``xs``, from below
    the input's resolution, the least gap between its distinct training values (1e-2 for
    an input with one value). A shorter length scale decorrelates every pair of distinct
    training inputs, a kernel that memorises the rows and predicts the mean between them;
    on noise-free snapshots its marginal likelihood can still be the largest (measured:
    a restart landed there on the fibre angles, which take two values each)."""
    low = []
    for column in xs.T:
        gaps = np.diff(np.unique(column))
        low.append(float(gaps.min()) if gaps.size else 1e-2)
    return np.array([[lo, LENGTH_MAX] for lo in low])


def _process(
    xs: np.ndarray, restarts: int, seed: int, normalize_y: bool, noise_bounds: tuple[float, float]
) -> GaussianProcessRegressor:
    lo, hi = noise_bounds
    bounds = length_bounds(xs)
    start = np.maximum(1.0, bounds[:, 0])
    kernel = ConstantKernel(1.0, (1e-6, 1e6)) * RBF(start, bounds) + WhiteKernel(
        np.sqrt(lo * hi), (lo, hi)
    )
    return GaussianProcessRegressor(
        kernel, normalize_y=normalize_y, n_restarts_optimizer=restarts, random_state=seed
    )


@dataclass
class PodGpr:
    box: UnitBox
    sharing: str
    normalize_y: bool
    scale: float  # the coefficients are divided by it before the fit (1 with normalize_y)
    processes: dict[int, GaussianProcessRegressor] = field(repr=False)
    # per_coefficient: coefficient index -> process; shared: 0 -> the one process
    warnings: int = 0  # ConvergenceWarnings raised by the fit

    @classmethod
    def fit(
        cls,
        x: np.ndarray,
        zeta: np.ndarray,
        sizes: list[int],
        sharing: str = "shared",
        restarts: int = 5,
        seed: int = 0,
        normalize_y: bool = False,
        noise_bounds: tuple[float, float] = (1e-12, 1e-4),
    ) -> PodGpr:
        if sharing not in SHARING:
            raise ValueError(f"POD-GPR sharing must be one of {SHARING}, got {sharing!r}")
        if not 0 < noise_bounds[0] < noise_bounds[1]:
            raise ValueError(f"POD-GPR noise_bounds must be 0 < low < high, got {noise_bounds}")
        L = max(sizes)
        box = UnitBox.fit(x)
        xs = box(x)
        y = zeta[:, :L]
        scale = 1.0 if normalize_y else float(np.sqrt(np.mean(y**2))) or 1.0
        y = y / scale

        def process():
            return _process(xs, restarts, seed, normalize_y, tuple(noise_bounds))

        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always", ConvergenceWarning)
            if sharing == "per_coefficient":
                processes = {k: process().fit(xs, y[:, k]) for k in range(L)}
            else:
                processes = {0: process().fit(xs, y)}
        n_warn = sum(issubclass(w.category, ConvergenceWarning) for w in caught)
        return cls(box, sharing, normalize_y, scale, processes, n_warn)

    def choice(self, x: np.ndarray, size: int) -> str:
        """What a comparison row records of this fit: the fitted kernel (shared: the one;
        per coefficient: the first coefficient's and how many of the ``size`` processes
        have their noise at its upper bound) and the convergence warnings of the fit."""
        if self.sharing == "shared":
            kernel = str(self.processes[0].kernel_)
        else:
            at_bound = sum(
                np.isclose(
                    self.processes[k].kernel_.k2.noise_level,
                    self.processes[k].kernel.k2.noise_level_bounds[1],
                    rtol=1e-3,
                    atol=0.0,
                )
                for k in range(size)
            )
            kernel = f"coefficient 1: {self.processes[0].kernel_}; noise at its upper bound in "
            kernel += f"{at_bound} of {size}"
        return f"{kernel}; {self.warnings} convergence warning(s)"

    def predict(self, x: np.ndarray, size: int) -> np.ndarray:
        xs = self.box(np.atleast_2d(x))
        if self.sharing == "shared":
            z = self.processes[0].predict(xs).reshape(xs.shape[0], -1)[:, :size]
        else:
            z = np.stack([self.processes[k].predict(xs) for k in range(size)], axis=1)
        return z * self.scale
