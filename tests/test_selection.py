"""Model selection inside the folds (rombench.rom.selection) and the report's use of it:
no test row reaches a choice, and the number reported is the test error of the choice."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from rombench.errors import ConfigError
from rombench.rom import pod_gpr, selection, splits


def paper_grid():
    """The torn spheroid's inputs: 8 parameter sets x 30 loads 2.5..75 (fibre angles vary)."""
    rng = np.random.default_rng(0)
    angles = rng.uniform(25, 65, size=(8, 3))
    loads = 2.5 * np.arange(1, 31)
    params = np.array([[*a, p] for a in angles for p in loads])
    return params, np.repeat(np.arange(8), 30)


@pytest.mark.parametrize("split", splits.SPLITS)
def test_no_inner_split_of_any_fold_holds_an_outer_test_row(split):
    params, groups = paper_grid()
    for outer in splits.folds(split, params, groups, n_folds=10, train_max=50.0):
        inner = selection.inner_folds(outer, params, groups, n_inner=5)
        for f in inner:
            assert np.intersect1d(f.train, outer.test).size == 0
            assert np.intersect1d(f.test, outer.test).size == 0
            assert np.intersect1d(f.train, f.test).size == 0
            assert np.isin(f.train, outer.train).all() and np.isin(f.test, outer.train).all()
        val = selection.validation_rows(outer, params, groups, fraction=0.1, seed=0)
        assert np.isin(val, outer.train).all() and 0 < val.size < outer.train.size
        if split == "leave_one_set_out":  # each training set validated once, a set at a time
            assert len(inner) == 7 and sorted(np.unique(groups[val])).__len__() == 1
            validated = np.sort(np.concatenate([f.test for f in inner]))
            assert np.array_equal(validated, outer.train)
        if split == "kfold":
            validated = np.sort(np.concatenate([f.test for f in inner]))
            assert len(inner) == 5 and np.array_equal(validated, outer.train)


def test_pressure_extrapolation_validates_the_top_band_of_the_trained_loads():
    """Trained on 2.5..50 kPa (20 loads), a third validated: 35..50 kPa (7 loads), the
    inner model trained on 2.5..32.5 kPa: an extrapolation of the same kind as the test."""
    params, groups = paper_grid()
    (outer,) = splits.folds("pressure_extrapolation", params, groups, train_max=50.0)
    (inner,) = selection.inner_folds(outer, params, groups)
    assert np.array_equal(np.unique(params[inner.test, -1]), 2.5 * np.arange(14, 21))
    assert params[inner.train, -1].max() == 32.5
    val = selection.validation_rows(outer, params, groups, fraction=0.1, seed=0)
    assert np.array_equal(val, inner.test)
    with pytest.raises(ConfigError, match="validation_band 0.99: 1 distinct"):
        selection.extrapolation_cut(np.array([5.0, 5.0]), 0.99)


def test_kfold_validation_rows_are_the_random_fraction_the_networks_always_held_back():
    """On kfold the network's validation rows are unchanged by the selection: the seeded
    permutation of its training rows that rombench.rom.ml.train draws itself."""
    params, groups = paper_grid()
    outer = splits.folds("kfold", params, groups, n_folds=10)[3]
    val = selection.validation_rows(outer, params, groups, fraction=0.1, seed=0)
    order = np.random.default_rng(0).permutation(outer.train.size)
    assert np.array_equal(val, outer.train[np.sort(order[: round(0.1 * outer.train.size)])])


def inner(e_inner):
    """Two folds, one unit with candidates l = 1 and l = 2: their inner scores."""
    return pd.DataFrame(
        [
            {"split": "kfold", "fold": k, "unit": "pod_rbf", "method": "pod_rbf"}
            | {"variant": "gaussian", "basis_size": l, "E_inner": e_inner[k][l]}
            | {"n_inner": 4, "how": "inner kfold"}
            for k in (0, 1)
            for l in (1, 2)
        ]
    )


def synthetic(e_inner, e_test):
    """Inner scores, test errors and costs of :func:`inner`'s two folds and candidates."""
    scores = inner(e_inner)
    errors = pd.DataFrame(
        [
            {"split": "kfold", "method": "pod_rbf", "variant": "gaussian", "basis_size": l}
            | {"fold": k, "held_out": "", "snapshot": 10 * k + i, "load": 1.0, "e": e}
            for k in (0, 1)
            for l in (1, 2)
            for i, e in enumerate(e_test[k][l])
        ]
    )
    costs = errors[["split", "method", "variant", "basis_size", "fold"]].drop_duplicates()
    costs = costs.assign(offline_cpu_s=1.0, online_cpu_s=1e-3, selection_cpu_s=2.0)
    return scores, errors, costs


def test_the_reported_error_is_the_test_error_of_the_inner_choice():
    """Fold 0's inner split prefers l = 1, fold 1's l = 2; on the test rows l = 2 is best
    in both (the oracle). The reported E is sqrt of the chosen rows' sum, not the oracle's."""
    from rombench.report import comparison as rc

    e_inner = {0: {1: 0.1, 2: 0.2}, 1: {1: 0.3, 2: 0.1}}
    e_test = {0: {1: [0.04, 0.05], 2: [0.01, 0.0]}, 1: {1: [0.09, 0.09], 2: [0.02, 0.02]}}
    scores, errors, costs = synthetic(e_inner, e_test)
    chosen = selection.choose(scores)
    picked = chosen[chosen.chosen].set_index("fold").basis_size
    assert picked.to_dict() == {0: 1, 1: 2}
    table = rc.summarise(errors, costs.drop(columns="selection_cpu_s"))
    cfg = {"comparison": {"selection": {"paper_recipe": {}}}}
    choices = rc.fold_choices(cfg, errors, chosen)
    sel = rc.selected_table(errors, costs, choices, table).iloc[0]
    assert np.isclose(sel.E_cv, np.sqrt(0.04 + 0.05 + 0.02 + 0.02))
    assert np.isclose(sel.E_oracle, np.sqrt(0.01 + 0.0 + 0.02 + 0.02))
    assert sel.gap > 1 and sel.oracle_basis_size == 2
    assert sel.chosen == "l = 1, gaussian (1 of 2); l = 2, gaussian (1 of 2)"
    assert np.isclose(sel.offline_cpu_s, 1.0) and np.isclose(sel.selection_cpu_s, 2.0)
    rows = rc.selected_metric_rows("toy", pd.DataFrame([sel]))
    assert {r.split for r in rows} == {"selected"}
    assert np.isclose(next(r.error for r in rows if r.error_kind == "E_total"), sel.E_cv)


def test_an_unscored_fold_is_refused_and_a_failed_candidate_never_chosen():
    scores = inner({0: {1: np.inf, 2: 0.5}, 1: {1: 0.2, 2: np.inf}})
    chosen = selection.choose(scores)
    assert chosen[chosen.chosen].basis_size.tolist() == [2, 1]
    with pytest.raises(ValueError, match="no candidate could be scored"):
        selection.choose(scores.assign(E_inner=np.inf))


@pytest.fixture(scope="module")
def toy(tmp_path_factory):
    from rombench.config import load_and_validate
    from rombench.stages.spring_chain import snapshots_stage

    cfg = load_and_validate("config/toy.yaml")["scenes"]["spring_chain"]
    path = snapshots_stage(cfg, tmp_path_factory.mktemp("toy") / "snapshots.h5")
    return cfg, path


@pytest.mark.parametrize("split", ["kfold", "leave_one_set_out"])
def test_scaling_the_test_rows_by_ten_changes_no_choice(toy, split):
    """Every fold's inner scores and choices, with the outer test rows' displacements
    multiplied by 10 (and their loads NaN): identical, bit for bit."""
    from dataclasses import replace

    from rombench import io
    from rombench.stages import comparison as cmp

    cfg, path = toy
    snaps = io.read_snapshots(path)
    loads = cmp.external_loads(cfg, snaps)
    folds = cmp.scene_folds(cfg, snaps, split)
    sizes = cmp.check_sizes(cfg, folds)
    for f in folds:
        U = snaps.fields["displacement"].copy()
        U[f.test] *= 10.0
        poisoned = replace(snaps, fields={"displacement": U})
        f_loads = loads[1].copy()
        f_loads[f.test] = np.nan
        a = cmp.inner_scores(cfg, snaps, f, sizes, loads, 0.0)
        b = cmp.inner_scores(cfg, poisoned, f, sizes, (loads[0], f_loads), 0.0)
        pd.testing.assert_frame_equal(a, b)
        assert (a.groupby("unit").chosen.sum() == 1).all()  # one choice per method
        assert a.unit.nunique() >= 3


def test_gpr_recovers_a_smooth_noise_free_function_of_four_inputs():
    """The default noise bound (at most 1e-4 of the scaled variance) leaves the signal to
    the kernel: a smooth function of 4 inputs on 500 random points, recovered to 1e-6
    relative at 300 others (measured 9.1e-7; 6.2e-6 on 100 points, 1.2e-6 on 400: the
    error keeps falling with the data, where a nugget that absorbed signal would hold it
    near the square root of its variance, 1e-2), inputs of very different scales (the unit
    box makes them alike). Its floor is the conditioning of the Gaussian kernel near its
    flat limit, with the nugget at its lower bound, 1e-12."""
    rng = np.random.default_rng(0)
    scale = np.array([1.0, 10.0, 100.0, 1000.0])
    f = lambda x: (1 + x[:, 0] + 0.5 * x[:, 1] * x[:, 2] - 0.3 * x[:, 3] ** 2)[:, None]
    x, xq = rng.uniform(size=(500, 4)), rng.uniform(0.05, 0.95, size=(300, 4))
    gp = pod_gpr.PodGpr.fit(x * scale, f(x), [1], "shared", restarts=0)
    err = np.linalg.norm(gp.predict(xq * scale, 1) - f(xq)) / np.linalg.norm(f(xq))
    assert err < 1e-6
    assert gp.processes[0].kernel_.k2.noise_level <= 1e-4
    assert "convergence warning" in gp.choice(xq, 1)


def test_a_network_fold_is_ended_by_its_cap_only_when_its_patience_had_not_run_out():
    """at_cap: the training ran every epoch of its cap and kept an epoch within the
    patience of the last (its validation loss still falling); a cap recorded in the fold
    file wins over the configured one; the paper recipe (no early stopping) always ends at
    its cap; a baseline has none."""
    from rombench.config import load_and_validate
    from rombench.report import comparison as rc

    scene = load_and_validate("config/smoke.yaml")["scenes"]["torn_spheroid"]
    conv = scene["ml"]["converged"]  # the smoke recipe: cap 400, patience 50
    cap, patience = conv["epochs"], conv["patience"]
    rows = [  # method, variant, epochs, kept, recorded cap
        ("ml", "32x2 converged", cap, cap, np.nan),  # still falling at the cap
        ("ml", "32x2 converged", cap, cap - patience, np.nan),  # had just waited out
        ("ml", "32x2 converged", 120, 70, np.nan),  # stopped by its patience
        ("podml", "128x2 converged", cap, cap, 4 * cap),  # recorded cap: not reached
        ("ml", "32x2 paper", scene["ml"]["epochs"], scene["ml"]["epochs"], np.nan),
        ("pod_gpr", "shared", np.nan, np.nan, np.nan),
    ]
    costs = pd.DataFrame(rows, columns=["method", "variant", "epochs", "epoch_kept", "epoch_cap"])
    out = rc.with_epoch_caps(costs, scene)
    assert out.at_cap.tolist()[:5] == [True, False, False, False, True]
    assert np.isnan(out.at_cap.iloc[5]) and np.isnan(out.epoch_cap.iloc[5])
    assert out.epoch_cap.tolist()[:5] == [cap, cap, cap, 4 * cap, scene["ml"]["epochs"]]
