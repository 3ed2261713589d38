"""The blasting scene ([NIROM] case 2): per-run FOM files, their gather, config checks."""

from __future__ import annotations

import numpy as np
import pytest

from rombench import io
from rombench.config import ConfigError, validate_config
from rombench.stages.fluid import fom_blasting_run, gather_blasting, run_names


def tiny_config(**overrides):
    scene = {
        "methods": ["pod"],
        "grid": {"nx": 24, "ny": 24},
        "rock": {"n_around": 12, "n_radial": 3},
        "runs": {"base": 1000.0, "train_400": 400.0},
        "training_runs": ["train_400"],
        "test_runs": [],
        "time": {"t_end": 0.0016, "output_interval": 0.0008},
        "figure_times": [0.0008],
        **overrides,
    }
    return validate_config({"study": "t", "scenes": {"blasting": scene}})["scenes"]["blasting"]


@pytest.fixture(scope="module")
def gathered(tmp_path_factory):
    cfg = tiny_config()
    d = tmp_path_factory.mktemp("blasting")
    files = {r: fom_blasting_run(cfg, r, d / f"{r}.h5") for r in cfg["runs"]}
    return cfg, files, io.read_snapshots(gather_blasting(cfg, files, d / "snapshots.h5"))


def test_runs_are_numbered_by_name_with_their_pressure(gathered):
    cfg, _, snaps = gathered
    assert run_names(cfg) == ["base", "train_400"]
    np.testing.assert_array_equal(snaps.run, [0, 0, 0, 1, 1, 1])
    np.testing.assert_array_equal(snaps.params[:, 0], [1000.0] * 3 + [400.0] * 3)
    assert snaps.param_names == ["explosive_pressure"] and snaps.units["pressure"] == "Pa"
    p = snaps.fields["pressure"]
    borehole = p[0].max()
    assert borehole == pytest.approx(1e9) and p[3].max() == pytest.approx(4e8)
    assert np.all(p[[1, 2, 4, 5]].max(axis=1) < [borehole, borehole, 4e8, 4e8])  # it expands
    assert snaps.extra["cpu_s"].shape == (2,)
    assert snaps.extra["joints_broken"][2].any()  # the rock cracks


def test_gather_refuses_a_run_of_another_config(gathered, tmp_path):
    cfg, files, _ = gathered
    other = tiny_config(runs={"base": 1000.0, "train_400": 401.0})
    with pytest.raises(io.SnapshotError, match="train_400.h5"):
        gather_blasting(other, files, tmp_path / "snapshots.h5")
    assert not (tmp_path / "snapshots.h5").exists()
    with pytest.raises(ValueError, match="run files"):
        gather_blasting(cfg, {"base": files["base"]}, tmp_path / "snapshots.h5")


def test_config_names_unknown_runs_and_a_block_outside_the_box():
    with pytest.raises(ConfigError, match="training_runs.*not in runs"):
        tiny_config(training_runs=["train_999"])
    with pytest.raises(ConfigError, match="figure_run"):
        tiny_config(figure_run="nope")
    with pytest.raises(ConfigError, match="rock.half_width"):
        tiny_config(rock={"half_width": 1.6})


def test_a_killed_run_continues_from_its_checkpoint_to_the_uninterrupted_result(
    tmp_path, monkeypatch
):
    """A run stopped midway (here: an error in its seventh output) leaves its checkpoint;
    the rerun continues from it and writes bitwise the snapshots of a run never stopped,
    then removes the checkpoint. A checkpoint of another config is not resumed."""
    from rombench.fom.gas import euler as eu

    cfg = tiny_config(time={"t_end": 0.008, "output_interval": 0.0008})
    clean = io.read_snapshots(fom_blasting_run(cfg, "base", tmp_path / "clean.h5"))
    advance, calls = eu.advance, []

    def dies_at_the_seventh_output(*args, **kwargs):
        calls.append(1)
        if len(calls) == 7:
            raise KeyboardInterrupt("killed")
        return advance(*args, **kwargs)

    monkeypatch.setattr(eu, "advance", dies_at_the_seventh_output)
    out = tmp_path / "killed.h5"
    with pytest.raises(KeyboardInterrupt):
        fom_blasting_run(cfg, "base", out, checkpoint_every_s=0.0)
    ckpt = tmp_path / "killed.h5.ckpt"
    assert ckpt.exists() and not out.exists()
    monkeypatch.setattr(eu, "advance", advance)
    resumed = io.read_snapshots(fom_blasting_run(cfg, "base", out, checkpoint_every_s=0.0))
    assert not ckpt.exists()
    for name, field in clean.fields.items():
        assert np.array_equal(resumed.fields[name], field), name
    for name in ("solid_x", "joints_broken", "step_dt", "solid_substeps"):
        assert np.array_equal(resumed.extra[name], clean.extra[name]), name
    # a checkpoint of another config is not resumed: the run starts afresh
    monkeypatch.setattr(eu, "advance", dies_at_the_seventh_output)
    calls.clear()
    with pytest.raises(KeyboardInterrupt):
        fom_blasting_run(cfg, "base", out, checkpoint_every_s=0.0)
    monkeypatch.setattr(eu, "advance", advance)
    weaker = tiny_config(
        time={"t_end": 0.008, "output_interval": 0.0008}, runs={"base": 900.0, "train_400": 400.0}
    )
    fresh = io.read_snapshots(fom_blasting_run(weaker, "base", out))
    assert fresh.params[0, 0] == 900.0 and not ckpt.exists()
    assert not np.array_equal(fresh.fields["pressure"][1], clean.fields["pressure"][1])
    # a checkpoint that cannot be read back (a truncated file): started afresh as well
    ckpt.write_bytes(b"\x80\x05truncated")
    again = io.read_snapshots(fom_blasting_run(cfg, "base", out))
    assert np.array_equal(again.fields["pressure"], clean.fields["pressure"])
    assert not ckpt.exists()
