"""POD + Gaussian-process regression of the POD coefficients in the inputs.

Each coefficient ``zeta_k`` of the training snapshots, standardised (``normalize_y``), is
a Gaussian process over the inputs scaled to the unit box, with the anisotropic squared-
exponential kernel plus white noise

    k(x, x') = sigma^2 exp(-1/2 sum_d (x_d - x'_d)^2 / ell_d^2) + sigma_n^2 delta(x, x'),

hyperparameters ``(sigma, ell_1..ell_d, sigma_n)`` by maximum marginal likelihood
(Rasmussen and Williams 2006, eqs. 2.25, 5.8; scikit-learn's
``GaussianProcessRegressor``); the prediction is the posterior mean (eq. 2.25),
``u = Psi_l zeta(x)``. ``sharing``: ``per_coefficient`` fits one process (its own
hyperparameters) per coefficient; ``shared`` one kernel for the first ``l``
coefficients together (their marginal likelihoods summed), fitted per basis size.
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


def _process(d: int, restarts: int, seed: int) -> GaussianProcessRegressor:
    kernel = ConstantKernel(1.0, (1e-3, 1e3)) * RBF(np.ones(d), (1e-2, 1e2)) + WhiteKernel(
        1e-6, (1e-12, 1e-1)
    )
    return GaussianProcessRegressor(
        kernel, normalize_y=True, n_restarts_optimizer=restarts, random_state=seed
    )


@dataclass
class PodGpr:
    box: UnitBox
    sharing: str
    processes: dict[int, GaussianProcessRegressor] = field(repr=False)
    # per_coefficient: coefficient index -> process; shared: basis size -> process

    @classmethod
    def fit(
        cls,
        x: np.ndarray,
        zeta: np.ndarray,
        sizes: list[int],
        sharing: str = "per_coefficient",
        restarts: int = 0,
        seed: int = 0,
    ) -> PodGpr:
        if sharing not in SHARING:
            raise ValueError(f"POD-GPR sharing must be one of {SHARING}, got {sharing!r}")
        box = UnitBox.fit(x)
        xs = box(x)
        processes = {}
        with warnings.catch_warnings():
            # a length scale at its bound (an input the coefficient does not depend on)
            warnings.simplefilter("ignore", ConvergenceWarning)
            if sharing == "per_coefficient":
                for k in range(max(sizes)):
                    processes[k] = _process(x.shape[1], restarts, seed).fit(xs, zeta[:, k])
            else:
                for l in sizes:
                    processes[l] = _process(x.shape[1], restarts, seed).fit(xs, zeta[:, :l])
        return cls(box, sharing, processes)

    def choice(self, x: np.ndarray, size: int) -> str:
        """What a comparison row says of this fit: nothing is chosen (the kernel's length
        scales are fitted, not selected)."""
        return ""

    def predict(self, x: np.ndarray, size: int) -> np.ndarray:
        xs = self.box(np.atleast_2d(x))
        if self.sharing == "shared":
            return self.processes[size].predict(xs).reshape(xs.shape[0], size)
        return np.stack([self.processes[k].predict(xs) for k in range(size)], axis=1)
