"""Prediction on the fluid scenes: the map's shape parameter from the data (Rippa's
leave-one-out against refits), the polynomial tail, the parametric map, POD-I, the run
splits, and one fold of the stage on a tiny immersed_wall family (the projection floor
bounds every method on its basis)."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from rombench.config import validate_config
from rombench.errors import ConfigError
from rombench.rom import nirom as nr
from rombench.rom import pod_i, splits
from rombench.stages import fluid
from rombench.stages import prediction as pr

rng = np.random.default_rng(3)


# ------------------------------------------------------------------- RBF leave-one-out


@pytest.mark.parametrize("tail", [False, True])
@pytest.mark.parametrize("ridge", [0.0, 1e-3])
def test_rippa_leave_one_out_equals_refitting_without_each_point(tail, ridge):
    X = rng.uniform(-1, 1, (25, 2))
    Y = np.stack([np.sin(3 * X[:, 0]) + X[:, 1] ** 2, np.cos(2 * X.sum(axis=1))], axis=1)
    sigma = 0.7
    errors = []
    for i in range(X.shape[0]):
        keep = np.arange(X.shape[0]) != i
        hs = nr.fit_hypersurfaces(X[keep], Y[keep], sigma, ridge, "lu", tail=tail)
        errors.append(Y[i] - hs(X[i]))
    brute = float(np.sqrt(np.mean(np.square(errors))))
    closed = nr.leave_one_out_error(X, Y, sigma, ridge, tail)
    assert closed == pytest.approx(brute, rel=1e-6)


def test_tail_reproduces_an_affine_map_and_does_not_collapse_far_away():
    X = rng.uniform(-1, 1, (30, 3))
    B = rng.normal(size=(3, 2))
    Y = 0.5 + X @ B
    hs = nr.fit_hypersurfaces(X, Y, 0.5, tail=True)
    far = np.array([10.0, -7.0, 4.0])
    np.testing.assert_allclose(hs(far), 0.5 + far @ B, rtol=1e-8)
    plain = nr.fit_hypersurfaces(X, Y, 0.5)
    assert np.abs(plain(far)).max() < 1e-12  # the paper's Gaussian: 0 far from the centres
    assert hs.nearest_centre(far)[0] > 10


def test_loocv_sigma_picks_the_least_error_of_its_sweep():
    X = rng.uniform(-1, 1, (40, 2))
    Y = np.sin(2 * X[:, :1]) * X[:, 1:]
    sigma, sweep = nr.loocv_shape_parameter(X, Y, [0.01, 0.3, 1.0, 3.0], 1e-10, True)
    finite = [r for r in sweep if np.isfinite(r["loo_error"])]
    assert sigma == min(finite, key=lambda r: r["loo_error"])["sigma"]
    with pytest.raises(ValueError, match="factors"):
        nr.loocv_shape_parameter(X, Y, [0.0])


def test_rollout_selection_keeps_the_candidate_whose_rollouts_stay_nearest():
    # a damped rotation: x^n = A x^{n-1}; every training trajectory from its own start
    c, s_ = 0.98 * np.cos(0.3), 0.98 * np.sin(0.3)
    A = np.array([[c, -s_], [s_, c]])
    states = []
    for x0 in ([1.0, 0.0], [0.0, 2.0], [-1.5, 0.5]):
        x = [np.array(x0)]
        for _ in range(30):
            x.append(A @ x[-1])
        states.append(np.array(x))
    X = np.vstack([s[:-1] for s in states])
    Y = np.vstack([s[1:] for s in states])
    mus = [np.zeros(0)] * 3
    hs, sweep = nr.rollout_selection(X, Y, states, mus, [0.5, 2.0], [1e-8, 1e-2], tail=True)
    scores = [r["score"] for r in sweep if np.isfinite(r["score"])]
    assert min(scores) == pytest.approx(nr._rollout_score(hs, states, mus))
    # the linear tail alone carries this map: far outside the data it is still A x
    far = np.array([30.0, -40.0])
    np.testing.assert_allclose(hs(far), A @ far, rtol=1e-3)
    with pytest.raises(ValueError, match="ridges"):
        nr.rollout_selection(X, Y, states, mus, [1.0], [-1.0])


def _trajectories(mus, n=12, m=30):
    """Runs whose fields are affine in mu at every level (POD-I linear is then exact)."""
    x = np.linspace(0, 1, m)
    t = np.linspace(0, 1, n)[:, None]
    runs = []
    for mu in mus:
        p = 1.0 + mu * (1 + np.sin(2 * np.pi * (x - 0.3 * t))) + t
        runs.append(
            {
                "velocity": np.repeat(mu * np.cos(np.pi * (x + t)), 2, axis=1),
                "pressure": p,
                "density": 2.0 + 0.1 * mu * np.exp(-x * (1 + t)),
                "solid_fraction": np.zeros((n, m)),
            }
        )
    return runs


def test_parametric_map_needs_its_parameter():
    runs = _trajectories([1.0, 2.0, 3.0])
    model = nr.fit_nirom(
        runs,
        "mean",
        2,
        {"rule": "mean_distance", "factor": 1.0},
        "std",
        1e-8,
        params=[1, 2, 3],
        cap_modes=True,
    )
    x0 = model.project({v: runs[1][v][0] for v in nr.VARIABLES})
    assert model.hypersurfaces.centres.shape[1] == x0.size + 1
    with pytest.raises(ValueError, match="parametric"):
        model.interpolate_step(x0)
    states = model.rollout({v: runs[1][v][0] for v in nr.VARIABLES}, 11, mu=2.0)
    assert states.shape == (12, x0.size)
    with pytest.raises(ValueError, match="one finite parameter vector"):
        nr.fit_nirom(
            runs, "mean", 2, {"rule": "fixed", "value": 1.0}, params=[1, 2], cap_modes=True
        )


# ------------------------------------------------------------------------------ POD-I


def test_pod_i_linear_is_exact_for_fields_affine_in_mu():
    runs = _trajectories([4.0, 1.0, 2.0])  # in any order
    truth = _trajectories([3.0])[0]
    model = pod_i.fit_pod_i(runs, [4.0, 1.0, 2.0], "mean", 6, "linear")
    pred = model.predict(3.0)
    for v in ("pressure", "density", "velocity"):
        np.testing.assert_allclose(pred[v], truth[v], atol=1e-9)
    assert not model.extrapolates(3.0) and model.extrapolates(5.0)
    gp = pod_i.fit_pod_i(runs, [4.0, 1.0, 2.0], "mean", 6, "gpr", restarts=1)
    err = np.linalg.norm(gp.predict(3.0)["pressure"] - truth["pressure"])
    assert err / np.linalg.norm(truth["pressure"]) < 2e-2


def test_pod_i_refuses_too_few_runs_and_unequal_levels():
    runs = _trajectories([1.0, 2.0])
    with pytest.raises(ValueError, match="at least 3 runs"):
        pod_i.fit_pod_i(runs, [1.0, 2.0], "mean", 2, "gpr")
    short = [runs[0], {v: a[:5] for v, a in runs[1].items()}]
    with pytest.raises(ValueError, match="same time levels"):
        pod_i.fit_pod_i(short, [1.0, 2.0], "mean", 2, "linear")


# ----------------------------------------------------------------------------- splits


def test_leave_one_run_out_marks_the_ends_as_extrapolation():
    folds = splits.leave_one_run_out(["a", "b", "c", "d"], np.array([3.0, 1.0, 2.0, 4.0]))
    assert [f.kind for f in folds] == [
        "interpolation",
        "extrapolation",
        "interpolation",
        "extrapolation",
    ]
    assert folds[0].train == ("b", "c", "d") and folds[0].test == "a"
    with pytest.raises(ConfigError, match="fewer than two training runs"):
        splits.leave_one_run_out(["a", "b"], np.array([1.0, 2.0]))


def test_nirom_case_folds_train_on_the_cases_runs_and_refuse_a_bad_case():
    names, mu = ["base", "lo", "mid", "hi"], np.array([1000.0, 328.0, 465.0, 723.0])
    case = {"train": ["lo", "hi"], "predict": "mid"}
    (f,) = splits.nirom_case(names, mu, {"2c": case})
    assert (f.train, f.test, f.kind, f.split) == (
        ("lo", "hi"),
        "mid",
        "interpolation",
        "nirom_case",
    )
    (g,) = splits.nirom_case(names, mu, {"x": {"train": ["lo", "mid"], "predict": "base"}})
    assert g.kind == "extrapolation"
    with pytest.raises(ConfigError, match=r"nirom.cases.2c: no run\(s\) \['zz'\]"):
        splits.nirom_case(names, mu, {"2c": {**case, "predict": "zz"}})
    with pytest.raises(ConfigError, match="at least two training runs"):
        splits.nirom_case(names, mu, {"2c": {"train": ["lo"], "predict": "mid"}})
    iw = {"nirom": {"cases": {"1a": {"train": ["base"], "predict": "base"}}}}
    with pytest.raises(ConfigError, match="nirom_case needs a nirom.cases entry"):
        fluid.nirom_cases(iw)


def test_time_extrapolation_refuses_a_split_without_two_levels():
    (f,) = splits.time_extrapolation(["a", "b"], ["b"], 10, 0.5)
    assert f.train_levels == 5 and f.train == ("b",)
    with pytest.raises(ConfigError, match="at least 2"):
        splits.time_extrapolation(["a"], ["a"], 3, 0.5)
    with pytest.raises(ConfigError, match="no run"):
        splits.time_extrapolation(["a"], ["z"], 10, 0.5)


def test_log_transform_refuses_non_positive_values():
    f = {"pressure": np.array([[1.0, -1.0]]), "density": np.ones((1, 2))}
    with pytest.raises(ValueError, match="pressure has values <= 0"):
        pr.transform(f, "log")


# ---------------------------------------------------------------- the stage on a family


@pytest.fixture(scope="module")
def family(tmp_path_factory):
    cfg = {
        "methods": ["pod", "prediction"],
        "grid": {"nx": 40, "ny": 10},
        "solid": {"nx": 2, "ny": 6},
        "time": {"t_end": 0.1, "output_interval": 0.005},
        "figure_times": [0.1],
        "nirom": {"cases": {"a": {"centering": "mean", "modes": [2]}}},
        "family": {"p080": 80.0, "p100": 100.0, "p116": 116.5, "p150": 150.0},
        "prediction": {
            "basis_sizes": [2, 4],
            "time_runs": ["p116"],
            "gpr_restarts": 0,
            "timing_repeats": 1,
            "sigma_factors": [0.3, 1.0],
            "podml": {"architecture": [16, 2], "epochs": 300, "patience": 50},
        },
    }
    scene = validate_config({"study": "t", "scenes": {"immersed_wall": cfg}})["scenes"][
        "immersed_wall"
    ]
    d = tmp_path_factory.mktemp("family")
    files = {
        r: fluid.fom_immersed_wall_family_run(scene, r, d / f"{r}.h5")
        for r in fluid.family_names(scene)
    }
    path = fluid.gather_immersed_wall_family(scene, files, d / "snapshots.h5")
    return scene, path, d


def test_family_runs_differ_only_in_their_left_pressure(family):
    scene, path, _ = family
    runs, mu, _, _ = pr.read_runs("immersed_wall", scene, path)
    assert mu == {"p080": 80.0, "p100": 100.0, "p116": 116.5, "p150": 150.0}
    p0 = {r: runs[r]["pressure"][0] for r in runs}
    assert p0["p150"].max() == pytest.approx(150.0) and p0["p080"].min() == pytest.approx(1.0)
    np.testing.assert_array_equal(runs["p080"]["density"][0], runs["p150"]["density"][0])


def test_a_fold_scores_every_method_above_its_projection_floor(family):
    scene, path, d = family
    out = pr.fold_stage("immersed_wall", scene, path, "leave_one_run_out", 1, d / "f1.h5")
    rows = pd.read_csv(out.with_suffix(".csv"))
    methods = set(rows.method)
    assert {
        "nearest_run",
        "field_interpolation",
        "projection_floor",
        *pr.MAPS,
        *pr.POD_I,
        "pod_ml",
    } <= methods
    assert (rows.kind == "interpolation").all() and (rows.test_run == "p100").all()
    floor = rows[rows.method == "projection_floor"].set_index(["transform", "basis_size"])
    for r in rows[
        rows.method.isin([*pr.MAPS, *pr.POD_I]) & (rows.transform == "none")
    ].itertuples():
        if r.status in ("ok", "extrapolates"):
            # a prediction in the span of the basis is no closer than the projection
            assert (
                r.error_mean_pressure
                >= floor.loc[("none", r.basis_size), "error_mean_pressure"] - 1e-12
            )
    # field interpolation between the bracketing runs, by hand
    runs = pr.read_runs("immersed_wall", scene, path)[0]
    t = (100.0 - 80.0) / (116.5 - 80.0)
    p = (1 - t) * runs["p080"]["pressure"] + t * runs["p116"]["pressure"]
    e = np.linalg.norm(p - runs["p100"]["pressure"], axis=1) / np.linalg.norm(
        runs["p100"]["pressure"], axis=1
    )
    got = rows[rows.method == "field_interpolation"].iloc[0]
    assert got.error_final_pressure == pytest.approx(e[-1])
    # the fields at the figure times: the FOM's and each variant's, drawn by the report
    from rombench import io
    from rombench.io.tables import PREDICTION_NAN_SERIES
    from rombench.report.prediction import report

    data, attrs = io.read_arrays_h5(out, PREDICTION_NAN_SERIES)
    lev = data["figure_levels"]
    assert list(attrs["grid_shape"]) == [10, 40]
    np.testing.assert_array_equal(data["fom/pressure_figures"], runs["p100"]["pressure"][lev])
    np.testing.assert_allclose(data["field_interpolation/none/0/pressure_figures"], p[lev])
    names = ("fig_time", "fig_modes", "fig_pareto", "fig_nearest", "fig_fields")
    tables = ("table", "table_md", "selected", "selection", "selection_md", "choices")
    outputs = {k: d / f"{k}.png" for k in names} | {k: d / f"{k}.txt" for k in tables}
    report("immersed_wall", {"fold_0": str(out.with_suffix(".csv"))}, outputs, "p100")
    assert all(outputs[k].stat().st_size > 0 for k in names + tables)
    # every configured method chose inside the fold, on p116 from p080 and p150, but
    # the GPR, which needs 3 runs: a priori (transform none, the largest basis)
    chosen = pd.read_csv(outputs["choices"]).set_index("method")
    assert set(chosen.loc[[*pr.MAPS, "pod_i_linear", "pod_ml"], "chosen_by"]) == {"inner fold"}
    gpr = chosen.loc["pod_i_gpr"]
    assert (gpr["chosen_by"], gpr["transform"], gpr["basis_size"]) == ("a priori", "none", 4)
    assert (chosen["inner_fold"] == "p116 (mu = 116.5) from p080, p150").all()


def test_the_time_split_scores_only_the_extrapolated_levels(family):
    scene, path, d = family
    out = pr.fold_stage("immersed_wall", scene, path, "time_extrapolation", 0, d / "t0.h5")
    rows = pd.read_csv(out.with_suffix(".csv"))
    # one run in training: neither POD-I nor the parametric map apply
    assert not set(rows.method) & {*pr.POD_I, "map_parametric"}
    assert {"map_paper", "map"} <= set(rows.method)
    held = rows[rows.method == "persistence"].iloc[0]
    assert held.error_mean_pressure > 0 and held.kind == "extrapolation"
    with pytest.raises(ConfigError, match="folds 0..0"):
        pr.fold_stage("immersed_wall", scene, path, "time_extrapolation", 3, d / "t3.h5")


def test_the_nirom_case_split_scores_the_cases_run_from_its_training_runs(family, monkeypatch):
    """Case 2c's setting on the family: trained on the two ends, the middle run predicted by
    the parametric formulations too; its fields are the ones the figure draws."""
    scene, path, d = family
    case = {"centering": "nomean", "modes": [2], "train": ["p080", "p150"], "predict": "p116"}
    prediction = {**scene["prediction"], "formulations": ["map", "pod_i_linear", "pod_i_gpr"]}
    cfg = {**scene, "nirom": {**scene["nirom"], "cases": {"2c": case}}, "prediction": prediction}
    out = pr.fold_stage("immersed_wall", cfg, path, "nirom_case", 0, d / "c0.h5")
    rows = pd.read_csv(out.with_suffix(".csv"))
    assert set(rows.test_run) == {"p116"} and set(rows.kind) == {"interpolation"}
    assert {"map", "pod_i_linear", "field_interpolation", "nearest_run"} <= set(rows.method)
    # a Gaussian process in mu needs three runs: a row that says it fails, the rest go on
    assert set(rows[rows.method == "pod_i_gpr"].status) == {"fails"}
    # field interpolation between the case's two runs, not the family's nearer p100
    runs = pr.read_runs("immersed_wall", scene, path)[0]
    t = (116.5 - 80.0) / (150.0 - 80.0)
    p = (1 - t) * runs["p080"]["pressure"][-1] + t * runs["p150"]["pressure"][-1]
    got = rows[rows.method == "field_interpolation"].iloc[0].error_final_pressure
    truth = runs["p116"]["pressure"][-1]
    assert got == pytest.approx(np.linalg.norm(p - truth) / np.linalg.norm(truth))
    from rombench import io
    from rombench.io.tables import PREDICTION_NAN_SERIES
    from rombench.report import prediction as rp

    data, attrs = io.read_arrays_h5(out, PREDICTION_NAN_SERIES)
    assert "map/none/4/pressure_figures" in data
    folds = rp.read_folds([out.with_suffix(".csv")])
    key = ("nirom_case", 0)
    monkeypatch.setattr(rp, "_no_fields", lambda path, why: pytest.fail(why))
    chosen = rp.select(folds)
    # two training runs: no interior one to hold out, so the choice is a priori
    assert set(chosen[chosen.method == "map"].chosen_by) == {"a priori"}
    rp.fields_figure(
        folds,
        rp.selected_summary(chosen),
        chosen,
        {key: data},
        {key: attrs["grid_shape"]},
        d / "fields_case.png",
    )
    assert (d / "fields_case.png").stat().st_size > 0


def test_a_family_needs_two_runs_and_the_file_of_its_config(family):
    scene, path, d = family
    one = {**scene, "family": {"p100": 100.0}}
    with pytest.raises(ConfigError, match="at least 2 runs"):
        fluid.gather_immersed_wall_family(one, {"p100": d / "p100.h5"}, d / "x.h5")
    other = {**scene, "family": {**scene["family"], "p200": 200.0}}
    with pytest.raises(Exception, match="config"):
        pr.read_runs("immersed_wall", other, path)


def test_a_tail_with_fewer_pairs_than_its_coefficients_is_refused_naming_why():
    runs = [{v: a[:4] for v, a in t.items()} for t in _trajectories([1.0, 2.0])]
    with pytest.raises(nr.RBFConditioningError, match="needs at least .* training pairs"):
        nr.fit_nirom(
            runs,
            "mean",
            6,
            {"rule": "loocv", "factors": [1.0]},
            "std",
            tail=True,
            cap_modes=True,
        )


# ------------------------------------------------------------------------ memorisation


def _linear_system(x0, n=30, m=25):
    """Fields driven by ``x^n = A x^{n-1}`` (A block diagonal, one 3-block per variable,
    rotations shrunk by 0.97): the exact one-step map of their POD coefficients is affine."""
    blocks = []
    for k, theta in enumerate((0.2, 0.35, 0.5)):
        c, s = np.cos(theta), np.sin(theta)
        blocks.append(0.97 * np.array([[c, -s, 0], [s, c, 0], [0, 0, 0.9 - 0.1 * k]]))
    A = np.zeros((9, 9))
    for k, b in enumerate(blocks):
        A[3 * k : 3 * k + 3, 3 * k : 3 * k + 3] = b
    x = [np.asarray(x0, float)]
    for _ in range(n - 1):
        x.append(A @ x[-1])
    x = np.array(x)
    modes = np.random.default_rng(7)
    phi = {
        v: np.linalg.qr(modes.normal(size=(size, 3)))[0]
        for v, size in (("velocity", 2 * m), ("pressure", m), ("density", m))
    }
    return {
        "velocity": x[:, 0:3] @ phi["velocity"].T,
        "pressure": 5.0 + x[:, 3:6] @ phi["pressure"].T,
        "density": 2.0 + x[:, 6:9] @ phi["density"].T,
        "solid_fraction": np.zeros((n, m)),
    }


def test_memorisation_separates_a_map_that_follows_its_start_from_a_lookup_table(family):
    """On a linear system the tailed map is the exact (affine) dynamics: it follows a
    changed start (error ~0, response 1); the paper's map with sigma at 0.01 x the mean
    distance is a lookup table and does not."""
    scene = family[0]
    lookup = {**scene["nirom"], "sigma": {"rule": "mean_distance", "factor": 0.01}}
    scene = {**scene, "nirom": lookup}
    x0 = np.array([1.0, 0.5, 0.2, -0.8, 0.3, 0.6, 0.4, -0.7, 0.5])
    base = _linear_system(x0)
    perturbed = {c: _linear_system((1 + c) * x0) for c in (-0.05, 0.01)}
    rows = pr.memorisation_rows(
        "immersed_wall", scene, base, perturbed, ["map_paper", "map_rollout"], 9
    )
    table = pd.DataFrame(rows).set_index(["formulation", "perturbation"])
    for c, traj in perturbed.items():
        p, q = base["pressure"][1:], traj["pressure"][1:]
        ignoring = np.mean(np.linalg.norm(p - q, axis=1) / np.linalg.norm(q, axis=1))
        assert table.loc[("map_rollout", c), "error_ignoring"] == pytest.approx(ignoring)
        follows = table.loc[("map_rollout", c)]
        assert follows.verdict == "stable" and follows.error_perturbed < 1e-6
        assert follows.response == pytest.approx(1.0, abs=1e-4)
        assert table.loc[("map_paper", c), "verdict"] == "degraded"
    with pytest.raises(ConfigError, match="map_parametric"):
        pr.memorisation_rows("immersed_wall", scene, base, perturbed, ["map_parametric"], 3)


def test_pod_ml_in_time_and_parameter_learns_fields_smooth_in_both():
    """POD-ML in (t, mu) on runs affine in mu and smooth in t: the unseen mu = 2.5 is
    predicted within 5 % at every level, where the nearest run is 12 to 16 % off; one
    level alone equals that level of the whole prediction."""
    from rombench.rom.ml import TrainSettings

    runs, truth = _trajectories([1.0, 2.0, 3.0, 4.0]), _trajectories([2.5])[0]
    bases = nr.per_variable_pod(runs, "mean", 4, "snapshots", cap=True)
    settings = TrainSettings(
        epochs=1000,
        learning_rate=1e-2,
        final_learning_rate=1e-4,
        validation_fraction=0.1,
        patience=300,
        output_scaling="per_output",
    )
    times = np.linspace(0, 1, 12)
    model = pod_i.fit_pod_ml(runs, [1, 2, 3, 4], times, bases, [32, 2], settings)
    pred = model.predict(2.5)
    rel = lambda a: (
        np.linalg.norm(a - truth["pressure"], axis=1) / np.linalg.norm(truth["pressure"], axis=1)
    )
    assert rel(pred["pressure"]).max() < 0.05 and rel(runs[1]["pressure"]).min() > 0.1
    one = model.predict_level(2.5, 5)["pressure"]
    np.testing.assert_allclose(one, pred["pressure"][5], rtol=1e-5)
    assert model.extrapolates(4.5) and not model.extrapolates(2.5)
    with pytest.raises(ValueError, match="12 finite level times"):
        pod_i.fit_pod_ml(runs, [1, 2, 3, 4], times[:5], bases, [32, 2], settings)


# ------------------------------------------------- selection inside a fold (issue 31)


def _fold(split="leave_one_run_out", kind="interpolation", train=("a", "b", "c", "d"), **kw):
    return splits.RunFold(split, 0, tuple(train), "t", "label", kind, **kw)


def test_an_inner_fold_holds_no_test_run_and_asks_the_test_s_question():
    mu = {"a": 1.0, "b": 2.0, "c": 4.0, "d": 5.0, "t": 3.2}
    inner = splits.inner_fold(_fold(), mu, 0.5)
    # interpolation: the interior training run nearest the test's parameter, inside
    assert inner.test == "c" and set(inner.train) == {"a", "b", "d"}
    assert inner.kind == "interpolation"
    assert min(mu[r] for r in inner.train) < mu[inner.test] < max(mu[r] for r in inner.train)
    # extrapolation beyond the top: the top training run, from the others
    mu["t"] = 9.0
    inner = splits.inner_fold(_fold(kind="extrapolation"), mu, 0.5)
    assert inner.test == "d" and mu["d"] > max(mu[r] for r in inner.train)
    mu["t"] = 0.0
    assert splits.inner_fold(_fold(kind="extrapolation"), mu, 0.5).test == "a"
    # no interior training run: no inner fold
    assert splits.inner_fold(_fold(train=("a", "d")), mu, 0.5) is None
    # in time: the first half of the training window, predicted to its end
    f = _fold("time_extrapolation", "extrapolation", ("t",), train_levels=40)
    inner = splits.inner_fold(f, mu, 0.5)
    assert inner.train_levels == 20 and inner.test == "t"
    for fold in (_fold(), _fold(kind="extrapolation")):
        for m in (0.0, 3.2, 9.0):
            i = splits.inner_fold(fold, {**mu, "t": m}, 0.5)
            assert i is None or "t" not in (*i.train, i.test)


def test_the_inner_scores_never_see_the_test_run(family):
    """Multiplying the held-out run by 10 changes no inner error (so no choice)."""
    scene, path, _ = family
    runs, mu, times, _ = pr.read_runs("immersed_wall", scene, path)
    cfg = {**scene, "prediction": {**scene["prediction"], "formulations": ["map", "pod_i_linear"]}}
    fold = pr.folds(cfg, "leave_one_run_out", list(runs), mu, times.size)[1]
    inner = splits.inner_fold(fold, mu, 0.5)
    a = pr.inner_scores(cfg, fold, inner, runs, mu, times)
    scaled = {**runs, fold.test: {v: 10 * x for v, x in runs[fold.test].items()}}
    assert pr.inner_scores(cfg, fold, inner, scaled, mu, times) == a
    # POD-I linear at l = 4, by hand: its basis and interpolant on p080 and p150 only
    train = [runs[r] for r in inner.train]
    model = pod_i.fit_pod_i(train, [mu[r] for r in inner.train], "mean", 4, "linear")
    e = pr.level_errors(model.predict(mu[inner.test]), runs[inner.test])[0]
    assert a[("pod_i_linear", "none", 4)][0] == pytest.approx(e[-1], rel=1e-10)


def test_the_report_gives_the_inner_choice_s_test_error_not_the_oracle_s():
    """Synthetic folds whose inner criterion prefers l = 2 while the test rows prefer
    l = 4: the reported E is l = 2's test error; scaling the test errors changes nothing
    chosen; the oracle column keeps l = 4 as a bound."""
    from rombench.report import prediction as rp

    rows = []
    for fold in range(3):
        for size, inner, test in ((2, 0.1, 0.5 + fold), (4, 0.3, 0.2)):
            rows.append(
                {
                    "split": "leave_one_run_out",
                    "fold": fold,
                    "kind": "interpolation",
                    "method": "map",
                    "transform": "none",
                    "basis_size": size,
                    "status": "ok",
                    "inner_error": inner,
                    "inner_error_mean": inner,
                    "error_final_pressure": test,
                    "error_mean_pressure": test,
                    "error_mean_velocity": test,
                    "fom_cpu_s_per_level": 1.0,
                }
            )
    rows = pd.DataFrame(rows)
    chosen = rp.select(rows)
    assert (chosen.basis_size == 2).all() and (chosen.chosen_by == "inner fold").all()
    summary = rp.selected_summary(chosen)
    assert summary.error_final_pressure.iloc[0] == pytest.approx(np.mean([0.5, 1.5, 2.5]))
    oracle = rp.best(rp.summarise(rows.assign(fold=rows.fold)))
    gap = rp.gap_table(summary, oracle)
    assert gap.oracle_basis_size.iloc[0] == 4 and gap.gap.iloc[0] == pytest.approx(1.5 / 0.2)
    ten = rows.assign(error_final_pressure=10 * rows.error_final_pressure)
    pd.testing.assert_frame_equal(
        rp.select(ten)[["fold", "basis_size"]], chosen[["fold", "basis_size"]]
    )
