"""Networks of [GROM] sec. 2.3-2.4: folds, scalers, overfitting, batched = single training."""

import numpy as np
import pytest

from rombench.rom import ml, splits


def test_folds_partition_the_snapshots_and_are_seeded():
    folds = splits.kfold_indices(240, 10, seed=0)
    allidx = np.concatenate(folds)
    assert sorted(allidx) == list(range(240)) and all(f.size == 24 for f in folds)
    assert all(np.array_equal(a, b) for a, b in zip(folds, splits.kfold_indices(240, 10, seed=0)))
    assert not np.array_equal(folds[0], splits.kfold_indices(240, 10, seed=1)[0])
    assert not np.array_equal(folds[0], np.arange(24))  # shuffled
    with pytest.raises(ValueError):
        splits.kfold_indices(5, 10, 0)


def test_scalers_see_only_the_training_rows():
    rng = np.random.default_rng(0)
    x = rng.random((50, 4))
    train = np.arange(40)
    x_bad = x.copy()
    x_bad[40:] = 1e6  # wild held-out rows must not move the fitted scaler
    s1, s2 = ml.Scaler.fit_inputs(x[train]), ml.Scaler.fit_inputs(x_bad[train])
    assert np.array_equal(s1.mean, s2.mean) and np.array_equal(s1.scale, s2.scale)
    y = rng.random((40, 7))
    so = ml.Scaler.fit_outputs(y)
    assert np.allclose(so.inverse(so.transform(y)), y) and np.ndim(so.scale) == 0


def test_tiny_network_overfits_tiny_data():
    rng = np.random.default_rng(1)
    x = rng.random((8, 4))
    y = np.column_stack([np.sin(3 * x[:, 0]), x[:, 1] * x[:, 2]])
    model = ml.train(
        x,
        [y],
        ml.Architecture(32, 2),
        ml.TrainSettings(epochs=3000, learning_rate=1e-2, dtype="float64"),
    )
    assert np.abs(model.predict(x) - y).max() < 1e-2
    assert model.loss_history[-1] < 1e-3 * model.loss_history[0]


@pytest.mark.parametrize("dtype", ["float64", "float32"])
def test_batched_members_train_exactly_like_single_networks(dtype):
    rng = np.random.default_rng(2)
    x = rng.random((20, 4))
    targets = [rng.random((20, l)) for l in (1, 4, 9)]
    s = ml.TrainSettings(epochs=60, dtype=dtype)
    batched = ml.train(x, targets, ml.Architecture(16, 2), s, seeds=[5, 6, 7])
    tol = 1e-12 if dtype == "float64" else 1e-5
    for k, (t, seed) in enumerate(zip(targets, [5, 6, 7])):
        single = ml.train(x, [t], ml.Architecture(16, 2), s, seeds=[seed])
        assert np.abs(batched.predict(x, k) - single.predict(x)).max() <= tol * np.abs(t).max()
        assert np.allclose(batched.predict(x, k), batched.predict_all(x)[k], rtol=tol, atol=tol)
        # the zero padding of the output layer stayed zero
        W = batched.net.weights[-1][k].detach().numpy()
        assert np.all(W[:, t.shape[1] :] == 0)


def test_non_finite_training_data_refused():
    with pytest.raises(ValueError, match="NaN"):
        ml.train(
            np.array([[np.nan, 0, 0, 0]]),
            [np.zeros((1, 2))],
            ml.Architecture(4, 1),
            ml.TrainSettings(epochs=1),
        )
