"""POD-nearest: the nearest training snapshot, the baseline a user tries first.

The prediction at an input ``mu`` is the POD coefficient vector of the training snapshot
whose input is nearest ``mu`` (Euclidean distance, inputs mapped onto the training rows'
unit box so that a fibre angle in degrees and a pressure in kPa weigh alike), truncated
to ``l`` modes: ``u(mu) = Psi_l zeta_l(mu_k)``, ``k = argmin_j ||B(mu) - B(mu_j)||``. With
the largest basis it is the nearest training snapshot itself, up to its projection. No
hyperparameter is fitted; the inner split of the comparison still chooses ``l``.

It is the static analogue of the fluid study's ``nearest_run`` and the smallest real
example of a comparison method (docs/extending.md, "How to add a surrogate to the
comparison").
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree

from rombench.rom.pod_rbf import UnitBox


@dataclass
class PodNearest:
    """The training inputs in their unit box, a k-d tree over them and their coefficients."""

    box: UnitBox
    tree: cKDTree
    zeta: np.ndarray  # (n_train, n_modes)

    @classmethod
    def fit(cls, x: np.ndarray, zeta: np.ndarray) -> PodNearest:
        """Store the training inputs ``x`` (n, d) and coefficients ``zeta`` (n, l_max)."""
        x, zeta = np.asarray(x, float), np.asarray(zeta, float)
        if x.ndim != 2 or zeta.ndim != 2 or x.shape[0] != zeta.shape[0] or x.shape[0] == 0:
            raise ValueError(
                f"POD-nearest: inputs {x.shape} and coefficients {zeta.shape} must be (n, d) "
                "and (n, l) with the same n >= 1"
            )
        if not (np.isfinite(x).all() and np.isfinite(zeta).all()):
            raise ValueError("POD-nearest: training inputs or coefficients contain NaN or inf")
        box = UnitBox.fit(x)
        return cls(box, cKDTree(box(x)), zeta)

    def nearest(self, x: np.ndarray) -> np.ndarray:
        """The training row nearest each input (m,); ties go to the first row."""
        return self.tree.query(self.box(np.atleast_2d(x)))[1]

    def predict(self, x: np.ndarray, size: int) -> np.ndarray:
        """Coefficients (m, size) of the first ``size`` modes at inputs ``x``."""
        if not 1 <= size <= self.zeta.shape[1]:
            raise ValueError(f"POD-nearest: size {size} outside 1..{self.zeta.shape[1]}")
        return self.zeta[self.nearest(x), :size]

    def choice(self, x: np.ndarray, size: int) -> str:
        """What a comparison row says of this fit: nothing was fitted."""
        return "the nearest training snapshot (unit-box inputs)"
