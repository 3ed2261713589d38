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


def _problem(m=60, seed=3, symmetric=False):
    rng = np.random.default_rng(seed)
    R = sp.random(m, m, density=0.15, random_state=seed).toarray()
    A = R @ R.T + m * np.eye(m) if symmetric else R + m * 0.2 * np.eye(m) + 0.3 * R.T
    free = np.arange(2, m)  # two fixed dofs, where every snapshot is 0
    U = rng.standard_normal((15, m)) * np.linspace(1, 0.05, m)
    U[:, :2] = 0.0
    K = sp.csr_matrix(A[np.ix_(free, free)])
    return U, free, K, pod(U, "nomean").modes


def test_projection_errors_against_direct_computation_and_optimality():
    """Each reduced solution's errors from l x l products equal the direct ones; the
    orthogonal projection has the least Euclidean error, the K-orthogonal one the least
    energy error of S = (K + K^T)/2, Petrov-Galerkin the least residual."""
    U, free, K, modes = _problem()
    u = U[0]
    f = {"consistent": K @ u[free], "external": K @ u[free] * 1.1}
    S = ((K + K.T) / 2).toarray()
    rows = grom.projection_errors(modes, free, u, K, f, range(1, 11))
    t = {(r[0], r[1], r[2]): r for r in rows}
    assert {r[0] for r in rows} == set(grom.SOLUTIONS)
    for l in range(1, 11):
        P = modes[:, :l]
        Pf = P[free]
        direct = {}
        for name, variant, q in [
            ("orthogonal", "-", P.T @ u),
            ("k_orthogonal", "-", np.linalg.solve(Pf.T @ S @ Pf, Pf.T @ S @ u[free])),
            *[("galerkin", v, grom.grom_online(Pf, K, fv)) for v, fv in f.items()],
            *[
                ("petrov_galerkin", v, np.linalg.lstsq(K @ Pf, fv, rcond=None)[0])
                for v, fv in f.items()
            ],
        ]:
            d = P @ q - u
            e_eu, e_en = d @ d / (u @ u), d[free] @ S @ d[free] / (u[free] @ S @ u[free])
            r = t[(name, variant, l)]
            assert r[3] == pytest.approx(e_eu, rel=1e-8, abs=1e-14)
            assert r[4] == pytest.approx(e_en, rel=1e-8, abs=1e-14)
            direct[(name, variant)] = (e_eu, e_en, np.linalg.norm(K @ (Pf @ q) - f.get(variant, 0)))
        assert t[("orthogonal", "-", l)][3] <= min(r[3] for k, r in t.items() if k[2] == l) + 1e-14
        assert (
            t[("k_orthogonal", "-", l)][4] <= min(r[4] for k, r in t.items() if k[2] == l) + 1e-14
        )
        for v in f:
            assert direct[("petrov_galerkin", v)][2] <= direct[("galerkin", v)][2] + 1e-12


def test_projection_errors_symmetric_consistent_galerkin_is_k_orthogonal():
    """With a symmetric K and f = K u, eq. (8) is the K-orthogonal projection; with the
    full basis every solution returns u."""
    U, free, K, modes = _problem(symmetric=True)
    u = U[4]
    rows = grom.projection_errors(modes, free, u, K, {"consistent": K @ u[free]}, [3, 15])
    t = {(r[0], r[2]): r for r in rows}
    assert t[("galerkin", 3)][3:5] == pytest.approx(t[("k_orthogonal", 3)][3:5], rel=1e-9)
    assert all(abs(t[(s, 15)][3]) < 1e-12 for s in grom.SOLUTIONS)


def test_projection_errors_condition_limit_is_a_status():
    U, free, K, modes = _problem()
    u = U[1]
    rows = grom.projection_errors(modes, free, u, K, {"consistent": K @ u[free]}, [5], 1.0001)
    pg = next(r for r in rows if r[0] == "petrov_galerkin")
    assert pg[6].startswith("condition") and np.isfinite(pg[3])
    assert next(r for r in rows if r[0] == "orthogonal")[6] == "ok"


def test_projection_totals_sum_squares_and_keep_indefinite_energy_out():
    """E = sqrt(sum_i e_i) ([GROM] eq. 9) per solution, variant and l; a snapshot whose
    energy norm is undefined makes that total NaN rather than a partial sum."""
    import pandas as pd

    from rombench.errors import ResultFileError
    from rombench.stages.grom import PROJECTION_COLUMNS, projection_totals

    rows = [
        ("orthogonal", "-", 2, 0, 9.0, 4.0, 1.0, "ok"),
        ("orthogonal", "-", 2, 1, 16.0, 5.0, 1.0, "ok"),
        ("galerkin", "consistent", 2, 0, 1.0, 2.0, 30.0, "ok"),
        ("galerkin", "consistent", 2, 1, 3.0, np.nan, 70.0, "indefinite"),
    ]
    t = projection_totals(pd.DataFrame(rows, columns=PROJECTION_COLUMNS)).set_index("solution")
    assert t.loc["orthogonal", "E_euclidean"] == pytest.approx(5.0)
    assert t.loc["orthogonal", "E_energy"] == pytest.approx(3.0)
    assert t.loc["galerkin", "E_euclidean"] == pytest.approx(2.0)
    assert np.isnan(t.loc["galerkin", "E_energy"])
    assert t.loc["galerkin", "max_condition"] == 70.0
    assert t.loc["galerkin", "statuses"] == "indefinite, ok"
    assert (t["snapshots"] == 2).all()
    rows[0] = ("orthogonal", "-", 2, 0, np.nan, 4.0, 1.0, "ok")
    with pytest.raises(ResultFileError, match="non-finite"):
        projection_totals(pd.DataFrame(rows, columns=PROJECTION_COLUMNS))
