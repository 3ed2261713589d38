"""The stability families: each measures what it says and gives the verdict it should."""

from __future__ import annotations

import numpy as np

from rombench import stability as st
from rombench.study_stability import blasting_closed_box


def test_method_of_snapshots_loses_the_tail_of_a_wide_spectrum():
    rows = {r["case"].split(",")[0]: r for r in st.pod_spectrum(300, 40, 14)}
    assert rows["svd"]["verdict"] == "stable" and rows["svd"]["orthonormality_error"] < 1e-12
    # squaring the condition number: eigenvalues below 1e-13 lambda_1 (sigma 3e-7) dropped
    snap = rows["snapshots"]
    assert snap["verdict"] == "degraded" and snap["smallest_sigma"] > 1e-7
    assert snap["modes_kept"] < rows["svd"]["modes_kept"]
    assert snap["orthonormality_error"] < 1e-12  # what it keeps is orthonormal


def rotating(n_levels=40, n_values=50):
    """Fields of a slowly decaying rotation: a trajectory the NIROM can learn."""
    t = np.arange(n_levels)[:, None] * 0.15
    basis = np.linalg.qr(np.random.default_rng(1).normal(size=(n_values, 4)))[0].T
    a = np.hstack([np.cos(t), np.sin(t), np.exp(-0.05 * t) * np.cos(2 * t), 0.5 + 0 * t])
    return {v: (1 + k) * a @ basis for k, v in enumerate(("velocity", "pressure", "density",
                                                          "solid_fraction"))}


def test_shape_parameter_sweep_separates_stable_from_singular():
    rows = st.rbf_shape_sweep(rotating(), "nomean", 4, [0.1, 100.0], [0.0], "std")
    small, huge = rows
    assert small["verdict"] == "stable" and small["relative_rmse"] < 1e-6
    assert huge["verdict"] == "fails" and "increase the ridge term" in huge["note"]
    assert huge["condition_number"] > 1e12


def test_closed_box_blast_conserves_mass_and_stays_positive():
    build = blasting_closed_box({"grid": 16, "n_around": 8, "n_radial": 2, "t_end": 2e-4})
    (row,) = st.pressure_ratios(build, [1e4], 2e-4)
    assert row["verdict"] == "stable", row["note"]
    assert row["mass_drift"] < 1e-13 and row["min_pressure_ratio"] > 0
    assert row["dt_min"] <= row["dt_first"]
