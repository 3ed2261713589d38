"""The [NIROM] stages end to end on a tiny immersed_wall run: POD, cases, report."""

from __future__ import annotations

import h5py
import numpy as np
import pandas as pd
import pytest

from rombench.config import validate_config
from rombench.report.nirom import report
from rombench.stages.fluid import fom_immersed_wall_run
from rombench.stages.nirom import case_stage, pod_stage, trajectory

CASES = {
    "a": {"centering": "mean", "modes": [4, 25]},
    "b": {"centering": "nomean", "modes": [25]},
    # a shape parameter far above the data's spacing: a numerically singular kernel
    "wide": {"centering": "nomean", "modes": [25]},
}


def config(cases, **nirom):
    scene = {
        "grid": {"nx": 40, "ny": 10},
        "solid": {"nx": 2, "ny": 6},
        "time": {"t_end": 0.1, "output_interval": 0.004},
        "figure_times": [0.05, 0.1],
        "nirom": {
            "cases": cases,
            "timing_repeats": 1,
            "pod_cost": {
                "modes": [4],
                "snapshots": [10, 26],
                "base_modes": 4,
                "base_snapshots": 26,
            },
            **nirom,
        },
    }
    return validate_config({"study": "t", "scenes": {"immersed_wall": scene}})["scenes"][
        "immersed_wall"
    ]


@pytest.fixture(scope="module")
def study(tmp_path_factory):
    d = tmp_path_factory.mktemp("nirom")
    cfg = config({k: v for k, v in CASES.items() if k != "wide"})
    snapshots = fom_immersed_wall_run(cfg, d / "fom" / "snapshots.h5")
    pod = pod_stage(cfg, snapshots, d / "pod" / "singular_values.h5")
    cases = {
        c: case_stage(cfg, snapshots, c, d / "nirom" / f"{c}.h5") for c in cfg["nirom"]["cases"]
    }
    wide = config({"wide": CASES["wide"]}, sigma={"rule": "fixed", "value": 1e6})
    case_stage(wide, snapshots, "wide", d / "nirom" / "wide.h5")
    return cfg, d, snapshots, pod, cases


def test_a_full_basis_rolls_out_the_training_run(study):
    cfg, _, snapshots, _, cases = study
    with h5py.File(cases["b"]) as h5:
        rmse = h5["modes_25/rmse_pressure"][()]
        assert rmse.size == 26
        from rombench.io import read_snapshots

        p = trajectory(read_snapshots(snapshots), cfg, "base")["pressure"]
        assert rmse.max() < 1e-6 * np.abs(p).max()  # 25 modes of 26 levels: exact
        timing = h5["modes_25/timing"][()]
        assert np.all(timing > 0)
    rows = pd.read_csv(cases["a"].with_suffix(".csv"))
    assert set(rows.basis_size) == {4, 25} and set(rows.online_kind) == {"per_step"}
    few = rows[(rows.basis_size == 4) & (rows.error_kind == "rmse_pressure_mean")].error.iloc[0]
    many = rows[(rows.basis_size == 25) & (rows.error_kind == "rmse_pressure_mean")].error.iloc[0]
    assert few > many


def test_trajectory_takes_every_stride_th_level_of_the_run(study):
    cfg, _, snapshots, _, _ = study
    from rombench.io import read_snapshots

    snaps = read_snapshots(snapshots)
    strided = {**cfg, "nirom": {**cfg["nirom"], "stride": 5}}
    traj = trajectory(snaps, strided, "base")
    np.testing.assert_array_equal(traj["pressure"], snaps.fields["pressure"][::5])
    with pytest.raises(ValueError, match="no run 'other'"):
        trajectory(snaps, cfg, "other")


def test_a_singular_kernel_is_recorded_with_its_remedy(study):
    _, d, *_ = study
    status = pd.read_csv(d / "nirom" / "wide_status.csv", keep_default_na=False)
    assert list(status.status) == ["fails"]
    assert "increase the ridge term" in status.message.iloc[0]


@pytest.mark.slow
def test_report_writes_tables_figures_and_summary(study, tmp_path):
    cfg, _, snapshots, pod, cases = study
    inputs = {"snapshots": snapshots, "pod": pod, **{f"case_{c}": p for c, p in cases.items()}}
    names = [
        "metrics",
        "fig_singular_values",
        "fig_rmse_correlation",
        "table1",
        "table2",
        "table3",
        "table4",
        "status",
        "summary_part",
        "fig_fields_a",
        "fig_fields_b",
        "fig_speed_a",
        "fig_speed_b",
    ]
    ext = {"metrics": ".csv", "summary_part": ".md"}
    outputs = {
        n: tmp_path / f"{n}{ext.get(n, '.csv' if n.startswith(('table', 'status')) else '.png')}"
        for n in names
    }
    report(cfg, "immersed_wall", inputs, outputs)
    assert all(p.exists() for p in outputs.values())
    t4 = pd.read_csv(outputs["table4"])
    assert list(t4.snapshots) == [10, 26] and np.all(t4.cpu_s > 0)
    assert "Table 1" in outputs["summary_part"].read_text()
