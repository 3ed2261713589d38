"""POD: orthonormality, exact reconstruction, SVD vs method of snapshots, centring."""

import numpy as np
import pytest

from rombench.rom.pod import centered_matrix, pod, ric, size_for_ric


def snapshot_set(n=30, m=200, decay=0.5, seed=0):
    rng = np.random.default_rng(seed)
    Q1, _ = np.linalg.qr(rng.standard_normal((m, n)))
    Q2, _ = np.linalg.qr(rng.standard_normal((n, n)))
    s = decay ** np.arange(n)
    return (Q1 * s) @ Q2.T  # (m, n) with known singular values s


@pytest.mark.parametrize("method", ["svd", "snapshots"])
@pytest.mark.parametrize("centering", ["nomean", "mean", "meanlast"])
def test_modes_orthonormal_and_full_rank_reconstruction_exact(method, centering):
    X = snapshot_set(decay=0.8).T + 0.3  # rows are snapshots, with a non-zero mean
    b = pod(X, centering, method)
    assert np.allclose(b.modes.T @ b.modes, np.eye(b.size), atol=1e-12)
    assert np.allclose(b.reconstruct(b.project(X)), X, atol=1e-10)


def test_svd_and_method_of_snapshots_agree_on_a_well_conditioned_matrix():
    X = snapshot_set(decay=0.9).T
    a, b = pod(X, "nomean", "svd"), pod(X, "nomean", "snapshots")
    assert a.size == b.size == 30
    assert np.allclose(a.singular_values, b.singular_values, rtol=1e-10)
    assert np.allclose(np.abs(a.modes.T @ b.modes), np.eye(30), atol=1e-8)  # same up to sign
    assert np.allclose(a.singular_values, 0.9 ** np.arange(30), rtol=1e-10)


def test_method_of_snapshots_drops_rounding_modes_on_a_decaying_spectrum():
    X = snapshot_set(decay=0.3).T  # spectrum 1 .. 0.3^29 ~ 7e-16: below rounding
    b = pod(X, "nomean", "snapshots")
    assert b.size < 30
    assert np.abs(b.modes.T @ b.modes - np.eye(b.size)).max() < 1e-12


def test_mean_is_subtracted_before_truncation():
    rng = np.random.default_rng(3)
    X = 100.0 + 0.01 * rng.standard_normal((20, 50))
    b = pod(X, "mean", "svd", max_modes=1)
    # the first mode of the centred data is not the mean direction
    mean_dir = np.ones(50) / np.sqrt(50)
    assert abs(b.modes[:, 0] @ mean_dir) < 0.5
    assert np.allclose(b.shift, X.mean(axis=0))
    A, _shift = centered_matrix(X, "mean")
    assert np.allclose(A.mean(axis=1), 0.0)


def test_ric_and_size_for_ric():
    X = snapshot_set(decay=0.5).T
    b = pod(X, "nomean", "svd")
    lam = 0.25 ** np.arange(30)
    assert np.allclose(b.ric(), np.cumsum(lam) / lam.sum())
    assert b.size_for_ric(0.9999) == int(np.argmax(np.cumsum(lam) / lam.sum() >= 0.9999)) + 1


def test_ric_both_readings_on_a_fixed_spectrum():
    """sigma = 8, 4, 2, 1: RIC = 8/15, 12/15, 14/15, 1 from sigma and 64/85, 80/85, 84/85, 1
    from sigma^2 (eq. 5 by hand)."""
    energies = np.array([64.0, 16.0, 4.0, 1.0])
    assert np.allclose(ric(energies, "sigma"), np.array([8, 12, 14, 15]) / 15)
    assert np.allclose(ric(energies, "sigma2"), np.array([64, 80, 84, 85]) / 85)
    assert np.allclose(ric(energies), ric(energies, "sigma2"))  # eq. 4 is the default
    assert size_for_ric(energies, 0.9, "sigma") == 3
    assert size_for_ric(energies, 0.9, "sigma2") == 2
    assert size_for_ric(energies, 0.95, "sigma") == 4
    assert size_for_ric(energies, 0.95, "sigma2") == 3
    b = pod(snapshot_set(decay=0.5).T, "nomean", "svd")
    assert b.size_for_ric(0.9999, "sigma") > b.size_for_ric(0.9999, "sigma2")
    for bad in (0.0, -0.1, 1.5):
        with pytest.raises(ValueError, match="tolerance must lie in"):
            size_for_ric(energies, bad)
    with pytest.raises(ValueError, match="reading"):
        ric(energies, "lambda")
    with pytest.raises(ValueError, match="finite"):
        ric(np.array([1.0, np.nan]))


def test_bad_input_is_refused():
    with pytest.raises(ValueError, match="NaN"):
        pod(np.array([[1.0, np.nan]]))
    with pytest.raises(ValueError, match="centering"):
        pod(np.ones((3, 3)), "median")
