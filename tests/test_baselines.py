"""Tests of the interpolation baselines (POD + RBF, POD + GPR) and the splits."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.interpolate import RBFInterpolator

from rombench.errors import ConfigError
from rombench.rom import pod_gpr, pod_load, pod_rbf, splits
from rombench.rom.pod import pod


@pytest.mark.parametrize("kernel", pod_rbf.KERNELS)
def test_rbf_with_a_linear_tail_is_exact_on_a_linear_field(kernel):
    rng = np.random.default_rng(0)
    x = rng.uniform([0, 10, -5], [1, 30, 5], size=(40, 3))
    A, b = rng.normal(size=(3, 4)), rng.normal(size=4)
    fit = pod_rbf.PodRbf.fit(x, x @ A + b, [2, 4], kernel, [0.0, 1e-3], [1.0, 3.0])
    xq = rng.uniform([0, 10, -5], [1, 30, 5], size=(25, 3))
    np.testing.assert_allclose(fit.predict(xq, 4), xq @ A + b, atol=1e-8)
    np.testing.assert_allclose(fit.predict(xq, 2), (xq @ A + b)[:, :2], atol=1e-8)


@pytest.mark.parametrize(
    ("kernel", "eps", "s"), [("thin_plate_spline", 1.0, 0.0), ("gaussian", 2.0, 1e-3)]
)
def test_rippa_leave_one_out_equals_refitting_without_the_row(kernel, eps, s):
    """Rippa's closed form against scipy's RBFInterpolator fitted without each row."""
    rng = np.random.default_rng(1)
    x = rng.uniform(size=(30, 2))
    Z = np.stack([np.sin(3 * x[:, 0]) + x[:, 1] ** 2, np.cos(2 * x.sum(axis=1))], 1)
    fast = pod_rbf.loo_residuals(pod_rbf.saddle_matrix(x, kernel, eps, s), Z)
    slow = np.empty_like(Z)
    for i in range(x.shape[0]):
        keep = np.arange(x.shape[0]) != i
        f = RBFInterpolator(x[keep], Z[keep], kernel=kernel, epsilon=eps, smoothing=s, degree=1)
        slow[i] = Z[i] - f(x[i : i + 1])[0]
    np.testing.assert_allclose(fast, slow, rtol=1e-6, atol=1e-10)


def test_rbf_on_inputs_that_do_not_vary_independently_works_in_their_span():
    """Training rows with one input constant and two inputs equal (a parameter set held
    out can leave the others so): the degree-1 tail would be singular in the raw inputs.
    In their affine span the fit reproduces a field linear in the independent inputs
    exactly, and is constant across the direction the rows do not vary in."""
    rng = np.random.default_rng(4)
    t, p = rng.uniform(size=30), rng.uniform(1, 5, size=30)
    x = np.stack([t, t, np.full(30, 65.0), p], axis=1)
    z = np.stack([2 * t - p, 3 + t + 0.5 * p], axis=1)
    fit = pod_rbf.PodRbf.fit(x, z, [2], "thin_plate_spline", [0.0], [1.0])
    assert fit.span is not None and fit.span.shape == (4, 2)
    tq, pq = rng.uniform(size=5), rng.uniform(1, 5, size=5)
    xq = np.stack([tq, tq, np.full(5, 55.0), pq], axis=1)
    np.testing.assert_allclose(
        fit.predict(xq, 2), np.stack([2 * tq - pq, 3 + tq + 0.5 * pq], 1), atol=1e-9
    )
    moved = xq.copy()
    moved[:, 2] = 65.0
    np.testing.assert_allclose(fit.predict(xq, 2), fit.predict(moved, 2), atol=1e-12)
    full = pod_rbf.PodRbf.fit(rng.uniform(size=(30, 3)), z, [2], "gaussian", [1e-6], [1.0])
    assert full.span is None  # full rank: the raw scaled inputs, unchanged


def test_rbf_refuses_when_every_candidate_is_ill_conditioned():
    x = np.linspace(0, 1, 30)[:, None] * [1.0, 1.0]
    with pytest.raises(ValueError, match="fold 3.*ill-conditioned.*max_condition"):
        pod_rbf.PodRbf.fit(
            x, x[:, :1], [1], "gaussian", [0.0], [1e-3], max_condition=1e8, where="fold 3: "
        )


@pytest.mark.parametrize("sharing", pod_gpr.SHARING)
def test_gpr_recovers_a_smooth_function_of_one_input(sharing):
    x = np.linspace(0.0, 1.0, 15)[:, None]
    f = lambda t: np.stack([np.sin(2 * np.pi * t), 0.1 * t**2], axis=1)[:, :, 0]
    gp = pod_gpr.PodGpr.fit(x, f(x), [1, 2], sharing, normalize_y=True)
    xq = np.linspace(0.0, 1.0, 101)[:, None]
    np.testing.assert_allclose(gp.predict(xq, 2), f(xq), atol=2e-3)
    assert gp.predict(xq, 1).shape == (101, 1)


def grid(n_sets=4, loads=(1.0, 2.0, 3.0, 4.0, 5.0)):
    params = np.array([[s, 0.5 * s, p] for s in range(n_sets) for p in loads])
    groups = np.repeat(np.arange(n_sets), len(loads))
    return params, groups


def _linear_fom(seed=0, m=30, n=40):
    """u = A^-1 f(x) with f affine in two inputs: the snapshots span 3 directions."""
    rng = np.random.default_rng(seed)
    F = rng.standard_normal((3, m))
    A = np.eye(m) * 3 + 0.1 * rng.standard_normal((m, m))

    def solve(x):
        f = F[0] + x[:, :1] * F[1] + x[:, 1:] * F[2]
        return np.linalg.solve(A, f.T).T, f

    x = rng.uniform(0, 1, (n, 2))
    return x, *solve(x), solve


def test_pod_load_is_exact_on_a_linear_fom_with_an_affine_load():
    """Remark 2.2 on u = A^-1 f(x), f affine: with the 3 modes of the snapshots, zeta is
    affine in g = Psi^T f, which the cubic RBF's tail reproduces, and f~ is the linear
    RBF's affine reproduction: exact at unseen inputs, inside the hull and beyond it."""
    x, U, f, solve = _linear_fom()
    b = pod(U, "nomean")
    fit = pod_load.PodLoad.fit(x, b.project(U), f, b.modes, [1, 3])
    xq = np.vstack([np.random.default_rng(1).uniform(0.1, 0.9, (5, 2)), [[1.5, 0.5]]])
    uq, _ = solve(xq)
    pred = fit.predict(xq, 3) @ b.modes[:, :3].T
    assert np.linalg.norm(pred - uq) < 1e-10 * np.linalg.norm(uq)
    one = fit.predict(xq, 1) @ b.modes[:, :1].T
    assert np.linalg.norm(one - uq) > 1e-3 * np.linalg.norm(uq)  # one mode is not enough
    assert fit.outside(xq) == 1


def test_pod_load_fails_by_size_where_zeta_is_no_function_of_the_projected_load():
    """Two snapshots with one load and different coefficients: a singular interpolation,
    recorded per size with the reason; NaN predictions there, finite ones with smoothing."""
    x, U, f, _ = _linear_fom()
    f[1] = f[0]
    b = pod(U, "nomean")
    fit = pod_load.PodLoad.fit(x, b.project(U), f, b.modes, [1, 3])
    assert set(fit.failed) == {1, 3} and "no function" in fit.failed[1]
    assert np.all(np.isnan(fit.predict(x[:2], 3)))
    smooth = pod_load.PodLoad.fit(x, b.project(U), f, b.modes, [1, 3], smoothing=1e-6)
    assert not smooth.failed and np.all(np.isfinite(smooth.predict(x[:2], 3)))


def test_pod_load_refuses_mismatched_shapes_and_nan():
    x, U, f, _ = _linear_fom()
    b = pod(U, "nomean")
    with pytest.raises(ValueError, match="shapes disagree"):
        pod_load.PodLoad.fit(x, b.project(U), f[:, :-1], b.modes, [1])
    f[3, 2] = np.nan
    with pytest.raises(ValueError, match="non-finite"):
        pod_load.PodLoad.fit(x, b.project(U), f, b.modes, [1])


def test_leave_one_set_out_holds_each_set_out_with_all_its_loads():
    params, groups = grid()
    folds = splits.folds("leave_one_set_out", params, groups, group_names=list("abcd"))
    assert [f.label for f in folds] == list("abcd")
    for f in folds:
        assert np.unique(groups[f.test]).size == 1 and f.test.size == 5
        assert not np.isin(groups[f.train], groups[f.test]).any()
    assert np.array_equal(np.sort(np.concatenate([f.test for f in folds])), np.arange(20))
    from sklearn.model_selection import LeaveOneGroupOut

    shuffled = np.random.default_rng(0).permutation(groups)
    for f, (train, test) in zip(
        splits.folds("leave_one_set_out", params, shuffled),
        LeaveOneGroupOut().split(params, groups=shuffled),
    ):
        assert np.array_equal(f.train, train) and np.array_equal(f.test, test)


def test_pressure_extrapolation_trains_below_and_tests_above_the_limit():
    params, groups = grid()
    (f,) = splits.folds("pressure_extrapolation", params, groups, train_max=3.0)
    assert params[f.train, -1].max() <= 3.0 < params[f.test, -1].min()
    assert f.train.size + f.test.size == 20


def test_kfold_is_the_networks_folds():
    params, groups = grid()
    folds = splits.folds("kfold", params, groups, n_folds=4, seed=3)
    for f, test in zip(folds, splits.kfold_indices(20, 4, 3)):
        assert np.array_equal(f.test, test) and np.intersect1d(f.train, f.test).size == 0


def test_an_empty_side_of_a_split_is_an_error_naming_split_and_fold():
    params, groups = grid()
    with pytest.raises(ConfigError, match="pressure_extrapolation, fold 0.*test set is empty"):
        splits.folds("pressure_extrapolation", params, groups, train_max=10.0)
    with pytest.raises(ConfigError, match="needs comparison.train_max"):
        splits.folds("pressure_extrapolation", params, groups)
    with pytest.raises(ConfigError, match="unknown split"):
        splits.folds("random", params, groups)


# ----------------------------------------------------------------------------- the stage


@pytest.fixture(scope="module")
def toy(tmp_path_factory):
    from rombench.config import load_and_validate
    from rombench.stages.spring_chain import snapshots_stage

    cfg = load_and_validate("config/toy.yaml")["scenes"]["spring_chain"]
    path = snapshots_stage(cfg, tmp_path_factory.mktemp("toy") / "snapshots.h5")
    return cfg, path


@pytest.mark.parametrize("split", splits.SPLITS)
def test_no_fitted_baseline_sees_a_held_out_row(toy, split):
    """The held-out rows of every fold poisoned with NaN: the basis and every baseline
    still fit, and their predictions at the held-out inputs are finite."""
    from rombench import io
    from rombench.stages import comparison as cmp

    cfg, path = toy
    snaps = io.read_snapshots(path)
    x, U = snaps.params, snaps.fields["displacement"]
    folds = cmp.scene_folds(cfg, snaps, split)
    sizes = cmp.check_sizes(cfg, folds)
    free, loads = cmp.external_loads(cfg, snaps)
    for f in folds:
        poisoned, poisoned_loads = U.copy(), loads.copy()
        poisoned[f.test] = poisoned_loads[f.test] = np.nan
        basis, _, fits = cmp.fit_fold(
            cfg, x, poisoned, f, sizes, sets=snaps.run, loads=(free, poisoned_loads)
        )
        assert np.all(np.isfinite(basis.modes))
        assert {m for m, _ in fits} == {"pod_rbf", "pod_gpr", "pod_load", "pod_nearest"}
        # the hyperparameters by the split's own test: a row on kfold, a set elsewhere
        by = {"kfold": "leave_one_out"}.get(split, "leave_one_group_out")
        assert {fits["pod_rbf", k][0].selection for k in pod_rbf.KERNELS} == {by}
        for fit, _ in fits.values():
            for l in sizes:
                assert np.all(np.isfinite(fit.predict(x[f.test], l)))


@pytest.mark.parametrize("split", splits.SPLITS)
def test_toy_scene_runs_every_baseline_on_every_split(toy, split, tmp_path):
    """Every baseline on every fold; no prediction in the span of a basis beats the
    orthogonal projection onto it, snapshot by snapshot (the floor is a lower bound)."""
    import pandas as pd

    from rombench import io
    from rombench.stages import comparison as cmp

    cfg, path = toy
    cmp.baselines_stage(
        cfg, path, split, tmp_path / "e.csv", tmp_path / "c.csv", tmp_path / "s.csv"
    )
    e, c = pd.read_csv(tmp_path / "e.csv"), pd.read_csv(tmp_path / "c.csv")
    e["variant"] = e.variant.fillna("")
    methods = {("projection", ""), ("pod_rbf", "thin_plate_spline"), ("pod_rbf", "gaussian")}
    methods |= {("pod_gpr", "shared"), ("pod_gpr", "shared normalized"), ("pod_load", "cubic")}
    methods |= {("pod_nearest", "")}
    assert set(zip(c.method, c.variant.fillna(""))) == methods
    # one choice per fold and baseline, among the candidates the fold scored
    s = pd.read_csv(tmp_path / "s.csv")
    chosen = s[s.chosen]
    n_folds = len(cmp.scene_folds(cfg, io.read_snapshots(path), split))
    units = {"pod_rbf", "pod_gpr", "pod_load", "pod_nearest"}
    assert len(chosen) == len(units) * n_folds and set(chosen.unit) == units
    assert (chosen.E_inner == s.groupby(["fold", "unit"]).E_inner.transform("min")[s.chosen]).all()
    assert np.isfinite(e.e).all() and (c.offline_cpu_s > 0).all()
    n_test = sum(f.test.size for f in cmp.scene_folds(cfg, io.read_snapshots(path), split))
    assert len(e) == n_test * len(methods) * len(cfg["comparison"]["basis_sizes"])
    key = ["basis_size", "fold", "snapshot"]
    floor = e[e.method == "projection"].set_index(key).e
    for _, group in e[e.method != "projection"].groupby(["method", "variant"]):
        assert (group.set_index(key).e >= floor.loc[group.set_index(key).index] - 1e-14).all()


def test_a_basis_larger_than_a_fold_allows_is_refused_before_fitting(toy):
    import copy

    from rombench import io
    from rombench.errors import ConfigError
    from rombench.stages import comparison as cmp

    cfg, path = toy
    cfg = copy.deepcopy(cfg)
    cfg["comparison"]["basis_sizes"] = [1, 40]
    folds = cmp.scene_folds(cfg, io.read_snapshots(path), "pressure_extrapolation")
    with pytest.raises(ConfigError, match="40 modes.*pressure_extrapolation fold 0.*30 training"):
        cmp.check_sizes(cfg, folds)


@pytest.mark.parametrize(
    ("kernel", "eps", "s"), [("thin_plate_spline", 1.0, 0.0), ("gaussian", 2.0, 1e-3)]
)
def test_leave_one_group_out_block_form_equals_refitting_without_the_group(kernel, eps, s):
    """The block form of Rippa's identity against scipy's RBFInterpolator fitted without
    each group (five 'parameter sets' of six rows each)."""
    rng = np.random.default_rng(2)
    x = rng.uniform(size=(30, 2))
    groups = np.repeat(np.arange(5), 6)
    Z = np.stack([np.sin(3 * x[:, 0]) + x[:, 1] ** 2, np.cos(2 * x.sum(axis=1))], 1)
    fast = pod_rbf.loo_residuals(pod_rbf.saddle_matrix(x, kernel, eps, s), Z, groups)
    slow = np.empty_like(Z)
    for g in range(5):
        out = groups == g
        f = RBFInterpolator(x[~out], Z[~out], kernel=kernel, epsilon=eps, smoothing=s, degree=1)
        slow[out] = Z[out] - f(x[out])
    np.testing.assert_allclose(fast, slow, rtol=1e-6, atol=1e-10)


def test_choice_by_group_falls_back_to_leave_one_out_when_a_group_carries_the_tail():
    """Two groups along a line in 2-D: without either, the other's rows cannot fix the
    tail's slope across the line, so the choice is by row; three spanning groups: by
    group."""
    rng = np.random.default_rng(3)
    t = rng.uniform(size=20)
    x = np.stack([t, np.repeat([0.0, 1.0], 10)], axis=1)
    z = np.stack([np.sin(3 * t) + x[:, 1], t**2], axis=1)
    two = pod_rbf.PodRbf.fit(x, z, [2], "gaussian", [1e-6], [1.0, 2.0], groups=x[:, 1])
    assert two.selection == "leave_one_out"
    x3 = np.vstack([x, np.stack([t[:10], np.full(10, 0.5) + t[:10]], axis=1)])
    z3 = np.vstack([z, z[:10]])
    three = pod_rbf.PodRbf.fit(
        x3, z3, [2], "gaussian", [1e-6], [1.0, 2.0], groups=np.repeat([0, 1, 2], 10)
    )
    assert three.selection == "leave_one_group_out"


def test_comparison_metrics_rows_follow_the_metrics_contract(tmp_path):
    """Per fold the held-out E; per configuration the cross-validated E over every test
    row (not the mean of the folds' E) and the folds' spread; the split in cv_split;
    the projection floor, a bound without online time, left out."""
    import pandas as pd

    from rombench.io.tables import read_metrics, write_metrics
    from rombench.report.comparison import metric_rows

    e = {0: [0.04, 0.09], 1: [0.01, 0.0, 0.16]}
    rows = [
        {"split": "leave_one_set_out", "method": m, "variant": v, "basis_size": l}
        | {"fold": k, "e": x}
        for m, v, l in (("ml", "32x2 converged", 0), ("projection", "", 5))
        for k, xs in e.items()
        for x in xs
    ]
    errors = pd.DataFrame(rows)
    costs = errors.drop(columns="e").drop_duplicates().assign(offline_cpu_s=2.0, online_cpu_s=1e-3)
    path = write_metrics(tmp_path / "metrics.csv", metric_rows("toy", errors, costs))
    m = read_metrics(path)
    assert set(m.method) == {"ml"} and set(m.cv_split) == {"leave_one_set_out"}
    assert set(zip(m.width, m.depth)) == {(32, 2)}
    E = m[m.error_kind == "E_total"].set_index(["split", "fold"]).error
    assert np.isclose(E["heldout", 0], np.sqrt(0.13)) and np.isclose(E["heldout", 1], np.sqrt(0.17))
    assert np.isclose(E["cv", -1], np.sqrt(0.30))
    spread = m[m.error_kind.str.startswith("E_total_fold")].set_index("error_kind").error
    assert np.isclose(spread["E_total_fold_mean"], (np.sqrt(0.13) + np.sqrt(0.17)) / 2)
    assert np.isclose(spread["E_total_fold_max"], np.sqrt(0.17))
    # a metrics.csv written before cv_split existed: its fold models were kfold's
    old = m.drop(columns="cv_split").assign(fold=[0] * (len(m) - 1) + [-1])
    old.to_csv(tmp_path / "old.csv", index=False)
    assert list(read_metrics(tmp_path / "old.csv").cv_split) == ["kfold"] * (len(m) - 1) + [""]


def test_a_choice_at_an_end_of_the_rbf_grid_is_reported_as_such():
    """A smooth field wants the widest Gaussian of a grid that stops short of it: the
    choice names the shape as at an end of the grid; an interior choice says nothing."""
    rng = np.random.default_rng(5)
    x = rng.uniform(size=(40, 2))
    z = np.stack([x[:, 0] + 0.1 * x[:, 1] ** 2, np.sin(x.sum(axis=1))], axis=1)
    narrow = pod_rbf.PodRbf.fit(x, z, [2], "gaussian", [0.0], [8.0, 16.0, 32.0])
    assert narrow.chosen[2].epsilon == 8.0
    assert narrow.choice(x, 2).endswith("(shape at an end of the grid)")
    tps = pod_rbf.PodRbf.fit(x, z, [2], "thin_plate_spline", [0.0, 1e-8], [1.0])
    # 0 (interpolation) is no edge; the largest smoothing is
    at_end = "smoothing at an end of the grid" in tps.choice(x, 2)
    assert at_end == (tps.chosen[2].smoothing == 1e-8)


def test_gpr_length_scales_stay_above_each_inputs_resolution():
    """An input with two training values (a fibre angle) cannot take a length scale below
    their gap: one so short decorrelates every pair of distinct rows (a kernel that
    memorises); the pressure's bound is its load step."""
    x = np.array([[a, p] for a in (25.0, 35.0) for p in 2.5 * np.arange(1, 11)])
    gp = pod_gpr.PodGpr.fit(x, np.stack([np.sin(x[:, 1] / 10) * x[:, 0]], axis=1), [1])
    xs = gp.box(x)
    np.testing.assert_allclose(pod_gpr.length_bounds(xs)[:, 0], [1.0, 1 / 9])
    ell = gp.processes[0].kernel_.k1.k2.length_scale
    assert ell[0] >= 1.0 - 1e-12 and ell[1] >= 1 / 9 - 1e-12


def test_pod_nearest_returns_the_nearest_training_snapshot_in_the_unit_box():
    """Against a brute-force search: inputs of very different scales (degrees, kPa) weigh
    alike once mapped onto the training rows' box; at a training input it returns that
    row's coefficients, truncated to the size asked."""
    from rombench.rom.pod_nearest import PodNearest

    rng = np.random.default_rng(7)
    x = np.column_stack([rng.uniform(25, 35, 40), rng.uniform(2.5, 75, 40)])
    zeta = rng.normal(size=(40, 6))
    fit = PodNearest.fit(x, zeta)
    q = np.column_stack([rng.uniform(20, 40, 25), rng.uniform(0, 80, 25)])
    scaled = lambda a: (a - x.min(0)) / (x.max(0) - x.min(0))
    brute = np.argmin(((scaled(q)[:, None] - scaled(x)[None]) ** 2).sum(-1), axis=1)
    np.testing.assert_array_equal(fit.predict(q, 6), zeta[brute])
    np.testing.assert_array_equal(fit.predict(x[[3, 17]], 2), zeta[[3, 17], :2])
    # in raw units the pressure would decide alone: the unit box changes the answer here
    raw = np.argmin(((q[:, None] - x[None]) ** 2).sum(-1), axis=1)
    assert (raw != brute).any()
    with pytest.raises(ValueError, match="size 7 outside"):
        fit.predict(q, 7)
    with pytest.raises(ValueError, match="NaN"):
        PodNearest.fit(np.where(x == x[0, 0], np.nan, x), zeta)
