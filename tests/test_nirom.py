"""POD-RBF NIROM ([NIROM] Algorithms 2-4): RBF interpolation, roll-out on known linear
dynamics, centring, scaling, sigma rules, conditioning, roll-out failures, eq. (17)."""

import dataclasses
import math

import numpy as np
import pytest

from rombench.rom import nirom as nr
from rombench.rom.pod import pod

# ------------------------------------------------------------------------ test problems


def rotation_decay(theta, r):
    c, s = math.cos(theta), math.sin(theta)
    return r * np.array([[c, -s], [s, c]])


#: Latent dynamics z^n = M z^{n-1}: two damped rotations.
M = np.zeros((4, 4))
M[:2, :2] = rotation_decay(0.3, 0.97)
M[2:, 2:] = rotation_decay(0.11, 0.99)
MAGNITUDES = {"velocity": 1.0, "pressure": 1e6, "density": 3.0}  # a blast's disparity


def latent_trajectory(z0, n_levels):
    z = [np.asarray(z0, dtype=float)]
    for _ in range(n_levels - 1):
        z.append(M @ z[-1])
    return np.array(z)


def lifts(n_values=50, seed=1):
    """A fixed orthonormal (n_values x 4) lift per variable."""
    rng = np.random.default_rng(seed)
    return {v: np.linalg.qr(rng.standard_normal((n_values, 4)))[0] for v in MAGNITUDES}


def fields_of(Z, Q, offset=0.0):
    return {v: m * (Z @ Q[v].T + offset) for v, m in MAGNITUDES.items()}


def initial(fields):
    return {v: f[0] for v, f in fields.items()}


def relative_error(a, b):
    return np.linalg.norm(a - b) / np.linalg.norm(b)


# ------------------------------------------------------------------------- RBF surfaces


def test_rbf_interpolant_reproduces_training_outputs_and_weights_solve_the_system():
    rng = np.random.default_rng(0)
    X, Y = rng.standard_normal((20, 3)), rng.standard_normal((20, 5))
    sigma = nr.shape_parameter(X, {"rule": "mean_distance", "factor": 0.5})
    hs = nr.fit_hypersurfaces(X, Y, sigma)
    assert np.linalg.norm(hs(X) - Y) / np.linalg.norm(Y) < 1e-8
    # kernel matrix built independently, entry by entry
    A = np.array([[math.exp(-((math.dist(a, b) / sigma) ** 2)) for b in X] for a in X])
    assert np.linalg.norm(A @ hs.weights - Y) / np.linalg.norm(Y) < 1e-10
    assert hs.condition_number == pytest.approx(np.linalg.cond(A), rel=1e-6)
    # one point in, one row out; LU gives the same weights
    assert np.allclose(hs(X[3]), Y[3], atol=1e-8)
    lu = nr.fit_hypersurfaces(X, Y, sigma, solver="lu")
    assert np.allclose(lu.weights, hs.weights, rtol=1e-8, atol=1e-10)


def test_shape_parameter_rules_on_hand_computed_distances():
    X = np.array([[0.0], [1.0], [3.0]])  # pairwise 1, 3, 2; nearest neighbours 1, 1, 2
    assert nr.shape_parameter(X, {"rule": "fixed", "value": 0.7}) == 0.7
    assert nr.shape_parameter(X, {"rule": "mean_distance", "factor": 0.5}) == pytest.approx(1.0)
    assert nr.shape_parameter(X, {"rule": "max_min_distance", "factor": 3.0}) == pytest.approx(6.0)
    for bad in (
        {"rule": "median"},
        {"value": 1.0},
        {"rule": "fixed"},
        {"rule": "fixed", "value": -1.0},
        {"rule": "mean_distance", "value": 1.0},
    ):
        with pytest.raises(ValueError, match="sigma"):
            nr.shape_parameter(X, bad)
    with pytest.raises(ValueError, match="at least 2"):
        nr.shape_parameter(X[:1], {"rule": "mean_distance", "factor": 1.0})


def test_ill_conditioned_kernel_raises_with_remedy_and_a_ridge_makes_it_solvable():
    rng = np.random.default_rng(2)
    X = rng.standard_normal((10, 2))
    X[1] = X[0] + 1e-9  # two nearly identical training inputs
    Y = rng.standard_normal((10, 3))
    with pytest.raises(nr.RBFConditioningError, match="increase the ridge term") as info:
        nr.fit_hypersurfaces(X, Y, sigma=5.0)
    assert isinstance(info.value, ValueError)
    assert info.value.condition_number > nr.CONDITION_LIMIT
    assert "sigma = 5" in str(info.value) and "cond(A + lambda I)" in str(info.value)
    hs = nr.fit_hypersurfaces(X, Y, sigma=5.0, ridge=1e-6)
    assert hs.condition_number < nr.CONDITION_LIMIT
    A = nr.gaussian_kernel(X, X, 5.0) + 1e-6 * np.eye(10)
    assert np.allclose(A @ hs.weights, Y, atol=1e-8)
    # the limit is checked before factorising: a matrix Cholesky handles is still refused
    with pytest.raises(nr.RBFConditioningError, match="limit 1.000e\\+01") as info:
        nr.fit_hypersurfaces(X, Y, sigma=5.0, ridge=1e-6, condition_limit=10.0)
    assert info.value.condition_number == pytest.approx(hs.condition_number)


def test_training_pairs_never_cross_trajectory_boundaries():
    a = np.arange(4.0)[:, None] * [1.0, 1.0]  # levels 0..3
    b = 10 + np.arange(3.0)[:, None] * [1.0, 1.0]  # levels 10..12
    X, Y = nr.training_pairs([a, b])
    assert X.shape == Y.shape == (5, 2)  # (4 - 1) + (3 - 1)
    assert X[:, 0].tolist() == [0, 1, 2, 10, 11]
    assert Y[:, 0].tolist() == [1, 2, 3, 11, 12]
    assert not np.any((X[:, 0] == 3) & (Y[:, 0] == 10))
    with pytest.raises(ValueError, match="at least 2"):
        nr.training_pairs([a, b[:1]])


# ------------------------------------------------------------------------- whole model


@pytest.mark.parametrize("scaling", ["none", "std", "minmax"])
@pytest.mark.parametrize("centering", ["nomean", "mean", "meanlast"])
def test_rollout_reproduces_training_trajectory_of_known_linear_dynamics(centering, scaling):
    Q = lifts()
    fields = fields_of(latent_trajectory([1.0, 0.5, -0.7, 0.2], 40), Q)
    model = nr.fit_nirom(
        fields, centering, 4, {"rule": "mean_distance", "factor": 0.5}, scaling=scaling
    )
    assert model.hypersurfaces.centres.shape == (39, 12)
    assert 1 < model.condition_number < nr.CONDITION_LIMIT
    pred = model.predict(initial(fields), 39)
    for v in MAGNITUDES:
        assert pred[v].shape == fields[v].shape
        assert relative_error(pred[v], fields[v]) < 1e-9
    far = dict(initial(fields), density=10 * fields["density"][0])
    with pytest.raises(nr.RolloutError, match="level 0: variable 'density'") as info:
        model.rollout(far, 3)
    assert info.value.level == 0 and info.value.variable == "density"


def test_several_runs_pod_uses_all_snapshots_and_each_run_is_reproduced():
    Q = lifts()
    runs = [
        fields_of(latent_trajectory(z0, 25), Q, offset=0.1)
        for z0 in ([1.0, 0.0, 0.5, 0.0], [0.0, 1.2, 0.0, -0.4])
    ]
    model = nr.fit_nirom(
        runs, "mean", None, {"rule": "max_min_distance", "factor": 2.0}, scaling="std"
    )
    assert model.hypersurfaces.centres.shape[0] == 2 * 24
    for v in MAGNITUDES:
        ref = pod(np.vstack([r[v] for r in runs]), "mean")
        assert np.allclose(model.bases[v].shift, ref.shift)
        assert np.allclose(model.bases[v].singular_values, ref.singular_values)
    for run in runs:
        pred = model.predict(initial(run), 24)
        assert all(relative_error(pred[v], run[v]) < 1e-8 for v in MAGNITUDES)


@pytest.mark.parametrize("scaling", ["none", "std", "minmax"])
@pytest.mark.parametrize("centering", ["nomean", "mean", "meanlast"])
def test_centering_and_scaling_are_inverted_exactly_with_all_modes(centering, scaling):
    rng = np.random.default_rng(3)
    fields = {
        "velocity": rng.standard_normal((12, 30)) + 2.0,
        "pressure": 1e6 * (rng.standard_normal((12, 20)) + 5.0),
    }
    bases = nr.per_variable_pod(fields, centering, None)
    for v, b in bases.items():
        assert np.allclose(
            b.reconstruct(b.project(fields[v])),
            fields[v],
            rtol=1e-12,
            atol=1e-10 * np.abs(fields[v]).max(),
        )
    model = nr.fit_nirom(
        fields, centering, None, {"rule": "fixed", "value": 1e7}, scaling=scaling, ridge=1e-3
    )  # ridge: a big sigma is fine here
    back = model.reconstruct(model.project(fields))
    for v, u in fields.items():
        assert np.allclose(back[v], u, rtol=1e-12, atol=1e-10 * np.abs(u).max())


def test_scalings_follow_their_definitions():
    rng = np.random.default_rng(4)
    coeffs = {"velocity": rng.standard_normal((15, 3)), "pressure": 1e6 * rng.random((15, 2))}
    s = nr.fit_scaling(coeffs, "std")
    x = s.apply(np.hstack([coeffs["velocity"], coeffs["pressure"]]))
    assert np.std(x[:, :3]) == pytest.approx(1.0) and np.std(x[:, 3:]) == pytest.approx(1.0)
    assert np.allclose(x[:, :3] * np.std(coeffs["velocity"]), coeffs["velocity"])
    m = nr.fit_scaling(coeffs, "minmax")
    y = m.apply(np.hstack([coeffs["velocity"], coeffs["pressure"]]))
    assert np.allclose(y.min(axis=0), -1.0) and np.allclose(y.max(axis=0), 1.0)
    n = nr.fit_scaling(coeffs, "none")
    assert np.array_equal(n.apply(x), x)
    with pytest.raises(ValueError, match="scaling must be one of"):
        nr.fit_scaling(coeffs, "zscore")


# ---------------------------------------------------------------------- roll-out failures


def counting_model():
    """One variable, one value: x^n = x^{n-1} + 1 from 1 to 10 (training inputs 1..9)."""
    fields = {"pressure": np.arange(1.0, 11.0)[:, None]}
    return fields, nr.fit_nirom(fields, "nomean", 1, {"rule": "fixed", "value": 1.0}, range_tol=0.0)


def test_rollout_leaving_the_training_range_raises_at_that_level():
    fields, model = counting_model()
    pred = model.predict(initial(fields), 9)  # ends at 10: not fed to f, accepted
    assert np.allclose(pred["pressure"][:, 0], np.arange(1.0, 11.0), atol=1e-8)
    with pytest.raises(nr.RolloutError, match="leaves the training range at level 9") as info:
        model.predict(initial(fields), 12)  # level 9 (value 10) is fed to f: above 9
    assert info.value.level == 9 and info.value.variable == "pressure"
    with pytest.raises(nr.RolloutError, match="level 0"):
        model.predict({"pressure": np.array([20.0])}, 3)
    relaxed = dataclasses.replace(
        model, range_tol=None, lower=np.array([-np.inf]), upper=np.array([np.inf])
    )
    assert relaxed.rollout(initial(fields), 12).shape == (13, 1)


def test_non_finite_rollout_raises_with_the_level():
    fields, model = counting_model()
    hs = dataclasses.replace(
        model.hypersurfaces, weights=np.full_like(model.hypersurfaces.weights, np.nan)
    )
    with pytest.raises(nr.RolloutError, match="non-finite at level 1") as info:
        dataclasses.replace(model, hypersurfaces=hs).predict(initial(fields), 5)
    assert info.value.level == 1 and info.value.variable == "pressure"

    class TurnsNaNAtLevel4(nr.NIROM):
        def interpolate_step(self, x, mu=None):
            self.calls.append(1)
            y = super().interpolate_step(x)
            return y * np.nan if len(self.calls) == 4 else y

    faulty = TurnsNaNAtLevel4(*(getattr(model, f.name) for f in dataclasses.fields(model)))
    object.__setattr__(faulty, "calls", [])
    with pytest.raises(nr.RolloutError, match="non-finite at level 4") as info:
        faulty.rollout(initial(fields), 8)
    assert info.value.level == 4 and isinstance(info.value, RuntimeError)


# ------------------------------------------------------------------------ error measures


def test_eq17_rmse_and_correlation_on_hand_computed_values():
    assert nr.relative_initial_error(np.array([3.0, 4.5]), np.array([3.0, 4.0])) == pytest.approx(
        10.0
    )  # 100 sqrt(0.25 / 25)
    rom = np.array([[1.0, 2.0], [3.0, 4.0]])
    fom = np.array([[1.0, 1.0], [3.0, 6.0]])
    assert np.allclose(nr.rmse_over_time(rom, fom), [math.sqrt(0.5), math.sqrt(2.0)])
    rom = np.array([[1.0, 2.0, 3.0], [1.0, 2.0, 3.0], [1.0, 2.0, 3.0]])
    fom = np.array([[2.0, 4.0, 6.0], [3.0, 2.0, 1.0], [1.0, 3.0, 2.0]])
    assert np.allclose(nr.correlation_over_time(rom, fom), [1.0, -1.0, 0.5])
    assert np.isnan(nr.correlation_over_time(rom[:1], np.zeros((1, 3)))[0])
    with pytest.raises(ValueError, match="shape"):
        nr.rmse_over_time(rom, fom[:, :2])


def test_initial_errors_match_an_independent_projection_residual():
    rng = np.random.default_rng(5)
    fields = {
        "velocity": rng.standard_normal((8, 40)) + 1.0,
        "density": rng.standard_normal((8, 25)) + 3.0,
    }
    model = nr.fit_nirom(
        fields, "nomean", 2, {"rule": "mean_distance", "factor": 0.5}, scaling="std"
    )
    re = nr.initial_errors(model, initial(fields))
    for v, U in fields.items():
        Psi = np.linalg.svd(U.T, full_matrices=False)[0][:, :2]
        residual = U[0] - Psi @ (Psi.T @ U[0])
        assert re[v] == pytest.approx(
            100 * np.linalg.norm(residual) / np.linalg.norm(U[0]), rel=1e-8
        )
    full = nr.fit_nirom(fields, "nomean", None, {"rule": "fixed", "value": 10.0})
    assert max(nr.initial_errors(full, initial(fields)).values()) < 1e-10


# ------------------------------------------------------------------------ input checks


def test_inputs_are_validated_with_messages_naming_the_problem():
    good = {"velocity": np.ones((5, 4)) + np.eye(5, 4), "pressure": np.arange(10.0).reshape(5, 2)}
    rule = {"rule": "mean_distance", "factor": 1.0}
    nan = dict(good, pressure=np.where(np.eye(5, 2) > 0, np.nan, good["pressure"]))
    with pytest.raises(ValueError, match="'pressure'.*NaN"):
        nr.fit_nirom(nan, "nomean", 1, rule)
    with pytest.raises(ValueError, match="centering must be one of"):
        nr.fit_nirom(good, "median", 1, rule)
    with pytest.raises(ValueError, match="scaling must be one of"):
        nr.fit_nirom(good, "nomean", 1, rule, scaling="log")
    with pytest.raises(ValueError, match="sigma rule must be one of"):
        nr.fit_nirom(good, "nomean", 1, {"rule": "silverman", "factor": 1.0})
    with pytest.raises(ValueError, match="solver must be one of"):
        nr.fit_nirom(good, "nomean", 1, rule, solver="qr")
    with pytest.raises(ValueError, match="at least 2 are needed"):
        nr.fit_nirom({v: a[:1] for v, a in good.items()}, "nomean", 1, rule)
    with pytest.raises(ValueError, match="different level counts"):
        nr.fit_nirom(dict(good, pressure=good["pressure"][:4]), "nomean", 1, rule)
    with pytest.raises(ValueError, match="2-D array"):
        nr.fit_nirom(dict(good, pressure=good["pressure"].ravel()), "nomean", 1, rule)
    with pytest.raises(ValueError, match="only 1 non-zero modes"):
        nr.fit_nirom(dict(good, pressure=np.ones((5, 2))), "nomean", 2, rule)
    with pytest.raises(ValueError, match="no count for variables"):
        nr.fit_nirom(good, "nomean", {"velocity": 1}, rule)
    with pytest.raises(ValueError, match="values per snapshot"):
        nr.fit_nirom([good, dict(good, pressure=np.ones((5, 3)))], "nomean", 1, rule)
    model = nr.fit_nirom(good, "nomean", 1, rule)
    with pytest.raises(ValueError, match="n_values = 2"):
        model.project({"velocity": good["velocity"][0], "pressure": np.ones(3)})
    with pytest.raises(ValueError, match="variables"):
        model.project({"velocity": good["velocity"][0]})
    with pytest.raises(ValueError, match="n_levels"):
        model.rollout(initial(good), -1)
