"""G-ROM (eq. 8) and the error measures."""

import numpy as np
import pytest
import scipy.sparse as sp

from rombench.rom import grom, metrics
from rombench.rom.pod import pod


def test_consistent_load_with_full_rank_basis_reproduces_snapshots():
    """With f = K u and l = rank of the snapshot set, eq. (8) returns u exactly."""
    rng = np.random.default_rng(0)
    m, n = 80, 12
    U = rng.standard_normal((n, m))
    basis = pod(U, "nomean", "svd")
    assert basis.size == n
    for i in range(n):
        A = sp.random(m, m, density=0.1, random_state=i) + sp.eye(m) * 5  # non-symmetric
        K = sp.csr_matrix(A)
        f = grom.load_vector("consistent", K, None, U[i])
        zeta = grom.grom_online(basis.modes, K, f)
        assert np.linalg.norm(basis.modes @ zeta - U[i]) <= 1e-8 * np.linalg.norm(U[i])


def test_leading_block_equals_projection_on_fewer_modes():
    rng = np.random.default_rng(1)
    K = sp.csr_matrix(sp.random(40, 40, density=0.2, random_state=1) + sp.eye(40))
    Psi, _ = np.linalg.qr(rng.standard_normal((40, 10)))
    f = rng.standard_normal(40)
    big = grom.reduced_system(Psi, K, f)
    small = grom.reduced_system(Psi[:, :4], K, f)
    assert np.allclose(big.leading(4).matrix, small.matrix)
    assert np.allclose(big.leading(4).rhs, small.rhs)


def test_unknown_load_refused():
    with pytest.raises(ValueError, match="load"):
        grom.load_vector("internal", None, None, None)


def test_error_measures_against_hand_computed_values():
    ref = np.array([[3.0, 4.0], [1.0, 0.0]])
    approx = np.array([[3.0, 5.0], [0.0, 0.0]])
    e = metrics.relative_squared_errors(approx, ref)
    assert np.allclose(e, [1 / 25, 1.0])
    assert np.isclose(metrics.total_error(e), np.sqrt(1.04))
    assert np.isclose(metrics.median_relative_l2(e), (0.2 + 1.0) / 2)
    assert np.isclose(metrics.rmse(approx, ref), np.sqrt(2 / 4))
    assert np.isclose(
        metrics.pearson([1, 2, 3], [2, 4, 6.5]), np.corrcoef([1, 2, 3], [2, 4, 6.5])[0, 1]
    )
    with pytest.raises(ValueError, match="non-finite"):
        metrics.relative_squared_errors(np.array([[np.nan, 1.0]]), ref[:1])
    with pytest.raises(ValueError, match="zero"):
        metrics.relative_squared_errors(ref[:1], np.zeros((1, 2)))


def test_compiled_sparse_times_dense_equals_scipy():
    import scipy.sparse as sp

    from rombench.rom.grom import sparse_times_dense

    rng = np.random.default_rng(2)
    K = sp.random(50, 50, density=0.1, random_state=3, format="csr")
    for columns in (7, 40):  # scipy's product below the threshold, the compiled one above
        P = rng.normal(size=(50, columns))
        np.testing.assert_allclose(sparse_times_dense(K, P), K @ P, rtol=1e-13, atol=1e-13)
