"""The stability families: each measures what it says and gives the verdict it should."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from rombench.stages import stiff_cases as st
from rombench.stages.stability import blasting_closed_box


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
    return {
        v: (1 + k) * a @ basis
        for k, v in enumerate(("velocity", "pressure", "density", "solid_fraction"))
    }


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


def test_ml_variants_report_every_precision_scaling_and_seed():
    rng = np.random.default_rng(0)
    x = rng.uniform(0, 1, size=(30, 2))
    U = np.stack([np.sin(3 * x[:, 0]) + x[:, 1], np.cos(2 * x[:, 1])], 1) + 2.0
    rows = st.ml_variants(x, U, np.arange(3), [[8, 1]], epochs=50, n_seeds=3)
    cases = [r["case"] for r in rows]
    assert cases == [
        "8x1 float32 scaled",
        "8x1 float32 unscaled",
        "8x1 float64 scaled",
        "8x1 float32 scaled, 3 seeds",
    ]
    assert all(r["verdict"] in ("stable", "degraded") for r in rows)
    assert rows[0]["E_total"] == pytest.approx(rows[2]["E_total"], rel=1e-3)  # same seed
    seeds = rows[-1]
    assert seeds["E_seed_min"] <= seeds["E_total"] <= seeds["E_seed_max"]


def test_stage_writes_one_table_per_family_and_the_report_joins_them(tmp_path):
    from rombench.config import validate_config
    from rombench.report.stability import stability_report
    from rombench.stages.stability import families, stability_stage

    cfg = validate_config(
        {
            "study": "s",
            "scenes": {
                "blasting": {
                    "methods": ["pod"],
                    "grid": {"nx": 16, "ny": 16},
                    "rock": {"n_around": 8, "n_radial": 2},
                    "runs": {"base": 1000.0},
                    "training_runs": [],
                    "test_runs": [],
                    "time": {"t_end": 0.002, "output_interval": 0.001},
                    "figure_times": [0.002],
                }
            },
            "stability": {
                "memorisation": {"scenes": ["immersed_wall"]},  # not in this config
                "pod": {"n_values": 200, "n_snapshots": 20},
                "fluid": {
                    "ratios": [1e2, 1e4],
                    "grid": 16,
                    "n_around": 8,
                    "n_radial": 2,
                    "t_end": 2e-4,
                },
            },
        }
    )
    assert families(cfg) == ["pod", "fluid"]  # no torn_spheroid or immersed_wall scene
    measured = []
    for family in families(cfg):
        measured.append(str(tmp_path / f"{family}.csv"))
        stability_stage(family, cfg, {}, measured[-1])
    out = {
        "table": tmp_path / "table.csv",
        "table_full": tmp_path / "full.csv",
        "fig_positivity": tmp_path / "positivity.png",
    }
    stability_report(measured, out)
    table = pd.read_csv(out["table"])
    assert list(table.family) == ["pod", "pod", "fluid", "fluid"]
    assert set(table.verdict) <= {"stable", "degraded", "fails"}
    assert "mass_drift" in pd.read_csv(out["table_full"]).columns
    assert out["fig_positivity"].exists() and out["fig_positivity"].with_suffix(".pdf").exists()
    with pytest.raises(ValueError, match="unknown family 'gpu'"):
        stability_stage("gpu", cfg, {}, str(tmp_path / "gpu.csv"))
    assert not (tmp_path / "gpu.csv").exists()


def test_variant_names_of_the_schema_are_those_of_the_code():

    from rombench.config import load_schema
    from rombench.stages.stability import VARIANTS

    schema = load_schema()
    t = schema["properties"]["stability"]["properties"]["torn_spheroid"]["properties"]
    assert tuple(t["variants"]["items"]["enum"]) == VARIANTS


def test_a_network_no_better_than_the_training_mean_is_degraded():
    """Targets that are noise, independent of the inputs: a small network can only learn
    their mean, and the family must not call that stable; smooth targets it learns."""
    rng = np.random.default_rng(1)
    x = rng.uniform(0, 1, size=(40, 2))
    noise = rng.normal(size=(40, 2)) + 2.0
    rows = st.ml_variants(x, noise, np.arange(4), [[2, 1]], epochs=200, n_seeds=2)
    assert all(r["verdict"] == "degraded" and "training mean" in r["note"] for r in rows)
    smooth = np.stack([np.sin(3 * x[:, 0]) + x[:, 1], np.cos(2 * x[:, 1])], 1) + 2.0
    trained = st.ml_variants(x, smooth, np.arange(4), [[16, 2]], epochs=400, n_seeds=2)[0]
    assert trained["verdict"] == "stable" and trained["E_total"] < 0.8 * trained["E_mean"]


def test_podml_variants_cannot_beat_their_basis():
    """POD-ML predicts coefficients on the training rows' POD basis, so its error is at
    least the basis' own truncation error of the snapshots, and near it once trained."""
    from rombench.rom import metrics
    from rombench.rom.pod import pod

    rng = np.random.default_rng(0)
    x = rng.uniform(0, 1, size=(40, 2))
    U = (
        np.stack(
            [np.sin(3 * x[:, 0]) + x[:, 1], np.cos(2 * x[:, 1]), x[:, 0] * x[:, 1], x[:, 0] ** 2], 1
        )
        + 2.0
    )
    heldout = np.arange(4)
    rows = st.ml_variants(x, U, heldout, [[16, 2]], epochs=300, n_seeds=2, basis_size=1)
    assert [r["family"] for r in rows] == ["podml"] * 4
    assert rows[0]["case"] == "POD-ML l = 1, 16x2 float32 scaled"
    modes = pod(U[4:], "nomean", max_modes=1).modes
    floor = metrics.total_error(metrics.relative_squared_errors(U @ modes @ modes.T, U))
    assert all(r["E_total"] >= floor * (1 - 1e-6) for r in rows if "E_total" in r)
    # and, trained on scaled data, it gets close to that floor (the coefficient is learnt)
    assert rows[0]["E_total"] <= 1.1 * floor and rows[2]["E_total"] <= 1.1 * floor


def test_stiff_variant_grom_is_exact_once_the_basis_spans_its_snapshots():
    """With the consistent load, eq. (8) on a basis that spans the snapshots returns them
    (six snapshots: exact at l = 6, and l = 10 is capped to the six modes there are)."""
    from rombench.config import load_and_validate
    from rombench.stages.stiff_cases import torn_spheroid_case

    cfg = load_and_validate("config/smoke.yaml")["scenes"]["torn_spheroid"]
    [row] = torn_spheroid_case(cfg, "baseline", ["mu1", "mu2"], [2.5, 5.0, 7.5], 2.0, [1, 6, 10])
    assert row["verdict"] == "stable" and row["n_snapshots"] == 6
    assert row["grom_E_l1"] > 1e-2 and row["grom_E_l6"] < 1e-10
    assert row["grom_l10_used"] == 6 and row["grom_E_l10"] == row["grom_E_l6"]
    assert row["grom_cond_l6"] >= row["grom_cond_l1"] == 1.0


def test_a_variant_whose_newton_fails_is_a_fails_row_naming_the_load():
    """The near-incompressible variant fails on the paper's tolerance after its bisections
    (docs/results.md); here Newton is given one iteration and no bisection, so the first
    load step fails at once, and the row says so instead of raising."""
    from rombench.config import load_and_validate
    from rombench.stages.stiff_cases import torn_spheroid_case

    cfg = load_and_validate("config/smoke.yaml")["scenes"]["torn_spheroid"]
    cfg = {**cfg, "newton": {**cfg["newton"], "max_iterations": 1, "max_bisections": 0}}
    row, rom = torn_spheroid_case(
        cfg, "one iteration", ["mu1", "mu2"], [25.0, 50.0], 2.0, [1], 1e-3
    )
    assert row["verdict"] == "fails" and "25" in row["note"]
    assert "grom_E_l1" not in row
    assert rom["verdict"] == "fails" and "no snapshots" in rom["note"]


@pytest.mark.slow
def test_stiff_variant_galerkin_rom_reproduces_its_own_path_and_predicts_another_set():
    """The nonlinear POD-Galerkin row of a variant. On one set (reconstructive) a basis of
    its three snapshots spans them, so the ROM, unreduced and with ECSW, returns them to
    the Newton tolerance; with a second set it predicts the first from the second's
    snapshots, every path converged, and the reduced tangent's condition is >= 1."""
    from rombench.config import load_and_validate
    from rombench.stages.stiff_cases import torn_spheroid_case

    cfg = load_and_validate("config/smoke.yaml")["scenes"]["torn_spheroid"]
    p = [2.5, 5.0, 7.5]
    _, own = torn_spheroid_case(cfg, "baseline", ["mu1"], p, 2.0, [3], 1e-6)
    assert own["verdict"] == "stable" and "reconstructs" in own["note"]
    assert own["galerkin_unreduced_l3_E"] < 1e-7 and own["galerkin_ecsw_l3_E"] < 1e-5
    _, other = torn_spheroid_case(cfg, "baseline", ["mu1", "mu2"], p, 2.0, [1, 3], 1e-3)
    assert "predicts" in other["note"] and other["verdict"] in ("stable", "degraded")
    for key in ("unreduced_l1", "ecsw_l1", "unreduced_l3", "ecsw_l3"):
        assert other[f"galerkin_{key}_status"] == "converged"
        assert np.isfinite(other[f"galerkin_{key}_E"]) and other[f"galerkin_{key}_condition"] >= 1


def test_memorisation_family_reruns_the_fom_from_the_changed_driver_state(tmp_path):
    """The family's FOM runs start with the left state's pressure and density times
    1 + change and nothing else changed; every row has a verdict and its measures."""
    from rombench.config import validate_config
    from rombench.stages.stability import (
        families,
        family_config,
        memorisation_runs,
        stability_stage,
    )

    iw = {
        "methods": ["pod"],
        "grid": {"nx": 40, "ny": 10},
        "solid": {"nx": 2, "ny": 6},
        "time": {"t_end": 0.06, "output_interval": 0.003},
        "figure_times": [0.06],
        "nirom": {"cases": {"1b": {"centering": "nomean", "modes": [2]}}},
    }
    m = {"scenes": ["immersed_wall", "blasting"], "perturbations": [0.05], "modes": 4}
    cfg = validate_config(
        {"study": "s", "scenes": {"immersed_wall": iw}, "stability": {"memorisation": m}}
    )
    assert "memorisation" in families(cfg)
    assert set(family_config("memorisation", cfg)["scenes"]) == {"immersed_wall"}
    scene, m = cfg["scenes"]["immersed_wall"], cfg["stability"]["memorisation"]
    base, perturbed = memorisation_runs("immersed_wall", scene, m)
    left = slice(0, 1)  # the first cell centre: inside the left state
    for v in ("pressure", "density"):
        np.testing.assert_allclose(perturbed[0.05][v][0, left], 1.05 * base[v][0, left])
        np.testing.assert_array_equal(perturbed[0.05][v][0, -1], base[v][0, -1])
    out = tmp_path / "memorisation.csv"
    stability_stage("memorisation", cfg, {}, str(out))
    table = pd.read_csv(out)
    assert list(table.formulation) == ["map_paper", "map_rollout"]
    assert set(table.verdict) <= {"stable", "degraded", "fails"}
    ok = table[table.verdict != "fails"]
    assert (ok.error_ignoring > 0).all() and np.isfinite(ok.error_reconstruction).all()
