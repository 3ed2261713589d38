"""Proper orthogonal decomposition of a snapshot set.

The snapshot matrix ``U`` (m values x n snapshots, [GROM] sec. 2.2) is first centred:

- ``nomean``: ``U`` as it is ([NIROM] case b, and [GROM] throughout);
- ``mean``: the snapshot mean subtracted from every column ([NIROM] case a);
- ``meanlast``: the mean-subtracted snapshots with the mean appended as the last column,
  ``[U - mean, mean]`` ([NIROM] sec. 4.1, its third variant), so the basis contains the
  mean's direction and reconstruction adds nothing.

Then the basis is computed either by a thin SVD, ``U = Psi Sigma V^T`` ([GROM] eq. 17),
or by the method of snapshots ([GROM] eqs. 4-5): ``U^T U phi_i = lambda_i phi_i``,
``psi_i = U phi_i / sqrt(lambda_i)``. The method of snapshots squares the condition number:
modes with ``lambda_i < eigenvalue_rtol * lambda_1`` carry only rounding and are dropped,
and the rest are re-orthogonalised (QR with signs kept), so it never returns
non-orthonormal modes on a decaying spectrum.

The relative information content (RIC, [GROM] eq. 5) of l modes is
``sum_{i<=l} lambda_i / sum_i lambda_i``. Eq. (4) makes ``lambda_i = sigma_i^2`` (reading
``sigma2``, the default); the paper's l = 42 at RIC 0.9999 and its eigenvalue range "O(1e3)
to O(1e-3)" fit ``lambda_i = sigma_i`` (reading ``sigma``) on our snapshots, and its own
Table 2 rules the squared reading out (docs/results.md, "Fig. 6: two readings"), so both
are computed.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

CENTERINGS = ("nomean", "mean", "meanlast")
#: What ``lambda_i`` of [GROM] eq. (5) is: the squared singular value (eq. 4) or the value.
RIC_READINGS = ("sigma2", "sigma")
METHODS = ("svd", "snapshots")


@dataclass(frozen=True)
class PODBasis:
    """Orthonormal modes (m x r), singular values (r,), and the centring that goes with them.

    ``energies`` are the squared singular values of *all* columns of the centred matrix
    (not only the kept modes), so the RIC of any truncation is known.
    """

    modes: np.ndarray
    singular_values: np.ndarray
    shift: np.ndarray  # subtracted before projection (the mean for ``mean``, else zeros)
    centering: str
    energies: np.ndarray

    @property
    def size(self) -> int:
        return self.modes.shape[1]

    def ric(self, reading: str = "sigma2") -> np.ndarray:
        """RIC of l = 1 .. size modes (cumulative fraction of all columns' eigenvalues)."""
        return ric(self.energies, reading)[: self.size]

    def size_for_ric(self, level: float, reading: str = "sigma2") -> int:
        """Smallest l <= size whose RIC reaches ``level`` (e.g. 0.9999)."""
        l = size_for_ric(self.energies, level, reading)
        if l is None or l > self.size:
            raise ValueError(
                f"RIC {level} ({reading}) not reached by the {self.size} modes "
                f"(max {self.ric(reading)[-1]:.6g})"
            )
        return l

    def project(self, snapshots: np.ndarray) -> np.ndarray:
        """Coefficients ``zeta = Psi^T (u - shift)`` of row-wise snapshots (n, m) -> (n, r)."""
        return (snapshots - self.shift) @ self.modes

    def reconstruct(self, coefficients: np.ndarray) -> np.ndarray:
        """Row-wise snapshots ``shift + Psi zeta`` from coefficients (n, r) -> (n, m)."""
        return coefficients @ self.modes.T + self.shift


def ric(energies: np.ndarray, reading: str = "sigma2") -> np.ndarray:
    """[GROM] eq. (5): ``RIC(l) = sum_{i<=l} lambda_i / sum_i lambda_i`` for every l, from
    the energies ``sigma_i^2`` of all columns, with ``lambda_i = sigma_i^2`` (``sigma2``,
    eq. 4) or ``lambda_i = sigma_i`` (``sigma``)."""
    if reading not in RIC_READINGS:
        raise ValueError(f"RIC reading must be one of {RIC_READINGS}, got {reading!r}")
    energies = np.asarray(energies, dtype=float)
    if energies.ndim != 1 or energies.size == 0 or np.any(~np.isfinite(energies)):
        raise ValueError(f"energies must be a non-empty finite 1-D array, got {energies!r}")
    if np.any(energies < 0) or energies.sum() <= 0:
        raise ValueError("energies (squared singular values) must be >= 0, not all 0")
    lam = energies if reading == "sigma2" else np.sqrt(energies)
    return np.cumsum(lam) / lam.sum()


def size_for_ric(energies: np.ndarray, level: float, reading: str = "sigma2") -> int | None:
    """The smallest l whose :func:`ric` reaches ``level`` in (0, 1], None if none does
    (only rounding can keep a full spectrum's RIC below 1)."""
    if not 0 < level <= 1:
        raise ValueError(f"RIC tolerance must lie in (0, 1], got {level!r}")
    hit = np.flatnonzero(ric(energies, reading) >= level)
    return int(hit[0]) + 1 if hit.size else None


def centered_matrix(snapshots: np.ndarray, centering: str) -> tuple[np.ndarray, np.ndarray]:
    """Column snapshot matrix (m x n or m x n+1) after centring, and the shift (m,)."""
    if centering not in CENTERINGS:
        raise ValueError(f"centering must be one of {CENTERINGS}, got {centering!r}")
    X = np.asarray(snapshots, dtype=float)
    if X.ndim != 2 or X.shape[0] < 1:
        raise ValueError(f"snapshots must be a 2-D array (n_snapshots, n_values), got {X.shape}")
    if not np.all(np.isfinite(X)):
        raise ValueError("snapshots contain NaN or inf")
    mean = X.mean(axis=0)
    if centering == "nomean":
        return X.T, np.zeros(X.shape[1])
    if centering == "mean":
        return (X - mean).T, mean
    return np.column_stack([(X - mean).T, mean]), np.zeros(X.shape[1])


def pod(
    snapshots: np.ndarray,
    centering: str = "nomean",
    method: str = "svd",
    max_modes: int | None = None,
    eigenvalue_rtol: float = 1e-13,
) -> PODBasis:
    """POD basis of row-wise ``snapshots`` (n_snapshots, n_values).

    ``svd`` keeps the non-zero singular values (sigma_i > n eps sigma_1); ``snapshots``
    keeps eigenvalues above ``eigenvalue_rtol * lambda_1`` (eqs. 4-5 of [GROM]).
    """
    if method not in METHODS:
        raise ValueError(f"method must be one of {METHODS}, got {method!r}")
    A, shift = centered_matrix(snapshots, centering)
    if method == "svd":
        U, s, _ = np.linalg.svd(A, full_matrices=False)
        energies = s**2
        keep = s > max(A.shape) * np.finfo(float).eps * (s[0] if s.size else 0.0)
        modes, sv = U[:, keep], s[keep]
    else:
        lam, phi = np.linalg.eigh(A.T @ A)
        order = np.argsort(lam)[::-1]
        lam, phi = np.clip(lam[order], 0.0, None), phi[:, order]
        energies = lam
        keep = lam > eigenvalue_rtol * lam[0]
        lam, phi = lam[keep], phi[:, keep]
        if max_modes is not None:  # only the kept modes are formed and re-orthogonalised
            lam, phi = lam[:max_modes], phi[:, :max_modes]
        sv = np.sqrt(lam)
        modes = (A @ phi) / sv
        Q, R = np.linalg.qr(modes)
        modes = Q * np.sign(np.diag(R))
    if max_modes is not None:
        modes, sv = modes[:, :max_modes], sv[:max_modes]
    return PODBasis(modes, sv, shift, centering, energies)
