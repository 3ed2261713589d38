"""Error measures of the study ([GROM] eqs. 9-10, 14-15, 20-21; [NIROM] RMSE, correlation).

Per snapshot ``e_i = ||u_rom,i - u_fom,i||^2 / ||u_fom,i||^2`` (eqs. 10, 15, 21) and the
total ``E = sqrt(sum_i e_i)`` (eqs. 14, 20). Eq. (9) writes ``sqrt(sum_i e_i^2)`` for the
G-ROM; we read the extra square as a typo (the ML and POD-ML totals, and Fig. 7's
magnitudes, fit ``sqrt(sum e_i)``) and use one definition for every method.
"""

from __future__ import annotations

import numpy as np


def relative_squared_errors(approx: np.ndarray, reference: np.ndarray) -> np.ndarray:
    """``e_i`` of eqs. (10)/(15)/(21) for row-wise snapshots (n, m) -> (n,)."""
    approx, reference = np.atleast_2d(approx), np.atleast_2d(reference)
    if approx.shape != reference.shape:
        raise ValueError(f"shape mismatch: approx {approx.shape} vs reference {reference.shape}")
    norm = np.sum(reference**2, axis=1)
    if np.any(norm == 0):
        raise ValueError("a reference snapshot is zero: its relative error is undefined")
    e = np.sum((approx - reference) ** 2, axis=1) / norm
    if not np.all(np.isfinite(e)):
        raise ValueError("non-finite relative error (NaN or inf in the approximation)")
    return e


def total_error(e: np.ndarray) -> float:
    """``E = sqrt(sum_i e_i)`` (eqs. 14, 20)."""
    return float(np.sqrt(np.sum(e)))


def median_relative_l2(e: np.ndarray) -> float:
    """Median over snapshots of ``||u_rom - u_fom|| / ||u_fom||`` (= sqrt(e_i))."""
    return float(np.median(np.sqrt(e)))


def rmse(approx: np.ndarray, reference: np.ndarray) -> float:
    """Root-mean-square error over all values."""
    return float(np.sqrt(np.mean((np.asarray(approx) - np.asarray(reference)) ** 2)))


def pearson(approx: np.ndarray, reference: np.ndarray) -> float:
    """Pearson correlation coefficient of two value sets."""
    a = np.ravel(approx) - np.mean(approx)
    b = np.ravel(reference) - np.mean(reference)
    return float(a @ b / np.sqrt((a @ a) * (b @ b)))
