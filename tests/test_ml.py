"""Networks of [GROM] sec. 2.3-2.4: folds, scalers, overfitting, batched = single training."""

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
import torch
import yaml

from rombench.config import validate_config
from rombench.errors import ConfigError
from rombench.rom import ml, splits

ROOT = Path(__file__).resolve().parents[1]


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


def test_batched_members_stop_early_exactly_like_single_networks():
    """Each member keeps the weights of its own least validation loss, with the decaying
    learning rate: batched, as alone (the converged recipe)."""
    rng = np.random.default_rng(4)
    x = rng.random((30, 2))
    targets = [np.sin(3 * x[:, :1]) + 0.2 * rng.normal(size=(30, 1)), rng.random((30, 3))]
    s = ml.TrainSettings(
        epochs=400,
        learning_rate=1e-2,
        dtype="float64",
        validation_fraction=0.2,
        patience=40,
        final_learning_rate=1e-4,
    )
    batched = ml.train(x, targets, ml.Architecture(16, 2), s, seeds=[5, 6])
    assert batched.validation_history.shape == (batched.loss_history.size, 2)
    for k, t in enumerate(targets):
        single = ml.train(x, [t], ml.Architecture(16, 2), s, seeds=[5 + k])
        assert single.best_epoch[0] == batched.best_epoch[k]
        np.testing.assert_allclose(batched.predict(x, k), single.predict(x), atol=1e-12)
        best = batched.validation_history[:, k].min()
        assert batched.validation_history[batched.best_epoch[k], k] == best


def test_a_cap_past_the_decay_trains_the_decay_epochs_alike_then_holds_the_final_rate():
    """decay_epochs decouples the schedule from the cap: the first decay_epochs epochs are
    bit for bit those of a run whose cap is decay_epochs (so a network that stops before
    them trains the same under any cap), and past them the rate stays at its final value
    (the loss keeps falling, where a rate decayed on would have frozen it)."""
    rng = np.random.default_rng(1)
    x = rng.random((30, 2))
    y = np.sin(3 * x[:, :1]) * np.cos(2 * x[:, 1:])
    s = ml.TrainSettings(epochs=200, learning_rate=1e-2, dtype="float64")
    s = replace(s, final_learning_rate=1e-3)
    short = ml.train(x, [y], ml.Architecture(8, 2), s)
    long = ml.train(x, [y], ml.Architecture(8, 2), replace(s, epochs=600, decay_epochs=200))
    np.testing.assert_array_equal(long.loss_history[:200], short.loss_history)
    assert long.loss_history.size == 600
    assert long.loss_history[-1] < 0.9 * long.loss_history[199]
    with pytest.raises(ValueError, match="decay_epochs"):
        replace(s, decay_epochs=201)
    with pytest.raises(ValueError, match="decay_epochs"):
        ml.TrainSettings(epochs=200, decay_epochs=100)  # no final_learning_rate


def test_config_refuses_a_decay_longer_than_its_cap(tmp_path):
    cfg = yaml.safe_load(Path("config/smoke.yaml").read_text())
    cfg["scenes"]["torn_spheroid"]["ml"]["converged"]["decay_epochs"] = 10_000
    with pytest.raises(ConfigError, match=r"ml\.converged\.decay_epochs: 10000 exceeds"):
        validate_config(cfg)


def test_per_output_scaling_learns_an_output_ten_thousand_times_smaller():
    """The paper's one output scale leaves a 1e-4 output at the level of the fit's error
    of the large one; standardising each output learns both (POD-ML's small coefficients)."""
    x = np.linspace(0, 3, 40)[:, None]
    y = np.hstack([np.sin(x), 1e-4 * np.cos(2 * x)])
    err = {}
    for scaling in ("global", "per_output"):
        s = ml.TrainSettings(
            epochs=600, learning_rate=1e-2, dtype="float64", output_scaling=scaling
        )
        model = ml.train(x, [y], ml.Architecture(16, 2), s)
        err[scaling] = np.linalg.norm(model.predict(x) - y, axis=0) / np.linalg.norm(y, axis=0)
    assert err["per_output"].max() < 0.05 and err["global"][0] < 0.05
    assert err["global"][1] > 0.5  # the small output is not learned with one scale


def test_early_stopping_keeps_the_weights_of_its_least_validation_loss():
    """The stopped network equals one trained plainly for its best epoch + 1 epochs on
    the same training rows (its validation rows left out: a seeded permutation), and it
    stopped ``patience`` epochs after that epoch."""
    rng = np.random.default_rng(0)
    x = rng.uniform(0, 3, (60, 1))
    y = np.sin(x) + 0.3 * rng.normal(size=x.shape)  # noisy: the validation loss turns up
    arch = ml.Architecture(32, 2)
    s = ml.TrainSettings(
        epochs=1000, learning_rate=3e-2, dtype="float64", validation_fraction=0.25, patience=100
    )
    early = ml.train(x, [y], arch, s)
    best = int(early.best_epoch[0])
    assert early.loss_history.size == best + 101 < 1000
    validation = np.sort(np.random.default_rng(s.seed).permutation(60)[:15])
    keep = np.setdiff1d(np.arange(60), validation)
    plain = ml.train(
        x[keep],
        [y[keep]],
        arch,
        ml.TrainSettings(epochs=best + 1, learning_rate=3e-2, dtype="float64"),
    )
    grid = np.linspace(0, 3, 50)[:, None]
    np.testing.assert_allclose(early.predict(grid), plain.predict(grid), rtol=0, atol=1e-12)


def test_early_stopping_needs_validation_rows():
    with pytest.raises(ValueError, match="validation_fraction"):
        ml.TrainSettings(patience=10)
    with pytest.raises(ValueError, match="leaves 0 for validation"):
        ml.train(
            np.zeros((3, 1)),
            [np.zeros((3, 1))],
            ml.Architecture(2, 1),
            ml.TrainSettings(validation_fraction=0.1, patience=5),
        )


def test_non_finite_training_data_refused():
    with pytest.raises(ValueError, match="NaN"):
        ml.train(
            np.array([[np.nan, 0, 0, 0]]),
            [np.zeros((1, 2))],
            ml.Architecture(4, 1),
            ml.TrainSettings(epochs=1),
        )


def test_lbfgs_fits_a_smooth_map_a_hundred_times_below_adam_in_as_many_iterations():
    """Full-batch L-BFGS (the converged recipe's other optimizer) on 40 points of a smooth
    map: 15 epochs of 20 iterations against 300 Adam steps (measured: a training loss of
    1.1e-5 against 1.3e-3)."""
    x = np.linspace(0, 3, 40)[:, None]
    y = np.hstack([np.sin(x), np.cos(2 * x)])
    loss = {}
    for optimizer, epochs in (("adam", 300), ("lbfgs", 15)):
        s = ml.TrainSettings(
            epochs=epochs, learning_rate=1e-2, dtype="float64", optimizer=optimizer
        )
        loss[optimizer] = ml.train(x, [y], ml.Architecture(16, 2), s).loss_history[-1]
    assert loss["lbfgs"] < 1e-2 * loss["adam"]
    with pytest.raises(ValueError, match="one network at a time"):
        ml.train(x, [y, y], ml.Architecture(4, 1), ml.TrainSettings(epochs=2, optimizer="lbfgs"))


def _device_runs(device: str) -> list[np.ndarray]:
    """Two batched members with early stopping and a decaying rate: every weight, the
    loss and validation histories and the kept epochs, as bytes to compare."""
    rng = np.random.default_rng(3)
    x = rng.normal(size=(60, 4))
    ys = [np.sin(x @ rng.normal(size=(4, k))) for k in (3, 5)]
    s = ml.TrainSettings(
        epochs=80,
        validation_fraction=0.2,
        patience=10,
        final_learning_rate=1e-4,
        output_scaling="per_output",
        device=device,
    )
    m = ml.train(x, ys, ml.Architecture(16, 2), s, seeds=[0, 1])
    assert m.trained_on == "cpu"
    weights = [p.detach().numpy() for p in m.net.parameters()]
    return weights + [m.loss_history, m.validation_history, m.best_epoch, m.predict(x, 1)]


def test_device_auto_without_a_gpu_trains_on_the_cpu_with_the_same_bytes(monkeypatch):
    """ml.device auto on a machine without CUDA is the CPU path, byte for byte (the device
    path also gave the same bytes as the code before it existed: docs/results.md)."""
    monkeypatch.setattr(torch.cuda, "is_available", lambda: False)
    for a, b in zip(_device_runs("cpu"), _device_runs("auto"), strict=True):
        assert a.dtype == b.dtype and a.tobytes() == b.tobytes()


def test_device_cuda_without_a_gpu_is_refused_naming_the_key(monkeypatch):
    monkeypatch.setattr(torch.cuda, "is_available", lambda: False)
    with pytest.raises(ConfigError, match="ml.device: cuda"):
        ml.train(
            np.zeros((4, 1)),
            [np.zeros((4, 1))],
            ml.Architecture(2, 1),
            ml.TrainSettings(epochs=1, device="cuda"),
        )
    monkeypatch.setattr(torch.cuda, "is_available", lambda: True)
    assert ml.resolve_device("auto").type == "cuda"  # auto takes a GPU where torch has one
    assert ml.resolve_device("cpu").type == "cpu"


def test_device_outside_the_schema_is_refused_naming_the_key():
    cfg = yaml.safe_load((ROOT / "config/smoke.yaml").read_text())
    cfg["scenes"]["torn_spheroid"]["ml"]["device"] = "gpu"
    with pytest.raises(ConfigError, match="device"):
        validate_config(cfg)


def test_the_gpu_overlay_changes_the_device_and_nothing_else():
    """config/gpu.yaml given after config/config.yaml (Snakemake merges configfiles in
    order, recursively) sets ml.device and leaves the study as it was."""
    from snakemake.utils import update_config

    paper = yaml.safe_load((ROOT / "config/config.yaml").read_text())
    merged = yaml.safe_load((ROOT / "config/config.yaml").read_text())
    update_config(merged, yaml.safe_load((ROOT / "config/gpu.yaml").read_text()))
    merged, paper = validate_config(merged), validate_config(paper)
    assert merged["scenes"]["torn_spheroid"]["ml"].pop("device") == "cuda"
    assert paper["scenes"]["torn_spheroid"]["ml"].pop("device") == "cpu"
    assert merged == paper


def test_the_validation_minimum_overlay_changes_the_cap_and_the_decay_and_nothing_else():
    """config/validation_minimum.yaml after config/config.yaml: a cap past the decay, which
    the config accepts, and the rest of the study as it was."""
    from snakemake.utils import update_config

    paper = validate_config(yaml.safe_load((ROOT / "config/config.yaml").read_text()))
    merged = yaml.safe_load((ROOT / "config/config.yaml").read_text())
    update_config(merged, yaml.safe_load((ROOT / "config/validation_minimum.yaml").read_text()))
    merged = validate_config(merged)
    long, short = (c["scenes"]["torn_spheroid"]["ml"]["converged"] for c in (merged, paper))
    assert (long.pop("epochs"), long.pop("decay_epochs")) == (200_000, short.pop("epochs"))
    assert short.pop("decay_epochs") is None
    assert merged == paper


@pytest.mark.skipif(not torch.cuda.is_available(), reason="needs a CUDA GPU")
def test_float32_on_the_gpu_within_1e_4_of_the_cpu():
    """The same fold on either device: float32 kernels differ in summation order, so
    the predictions agree to a tolerance (issue 36: 1e-4 relative), not bytewise."""
    rng = np.random.default_rng(3)
    x = rng.normal(size=(200, 4))
    y = np.sin(x @ rng.normal(size=(4, 6)))
    preds = {}
    for device in ("cpu", "cuda"):
        s = ml.TrainSettings(epochs=200, device=device)
        m = ml.train(x, [y], ml.Architecture(128, 2), s)
        preds[device] = m.predict(x)
    scale = np.linalg.norm(preds["cpu"])
    assert np.linalg.norm(preds["cuda"] - preds["cpu"]) <= 1e-4 * scale
