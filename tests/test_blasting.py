"""The blasting scene ([NIROM] case 2): per-run FOM files, their gather, config checks."""

from __future__ import annotations

import numpy as np
import pytest

from rombench import io
from rombench.config import ConfigError, validate_config
from rombench.stages_fluid import fom_blasting_run, gather_blasting, run_names


def tiny_config(**overrides):
    scene = {"methods": ["pod"], "grid": {"nx": 24, "ny": 24}, "rock": {"n_around": 12, "n_radial": 3},
             "runs": {"base": 1000.0, "train_400": 400.0}, "training_runs": ["train_400"],
             "test_runs": [], "time": {"t_end": 0.0016, "output_interval": 0.0008},
             "figure_times": [0.0008], **overrides}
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
