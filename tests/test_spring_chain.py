"""The toy scene of docs/extending.md: a linear spring chain with a closed-form
solution, run through the study's own POD, G-ROM, ML and POD-ML stages."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml

from rombench import io
from rombench.config import load_and_validate, validate_config
from rombench.errors import ConfigError
from rombench.fom.scenes import spring_chain as sc
from rombench.stages.grom import grom_stage, ml_fold_stage, pod_stage, podml_fold_stage, read_fom
from rombench.stages.spring_chain import snapshots_stage

ROOT = Path(__file__).resolve().parents[1]
TOY = (ROOT / "config/toy.yaml").read_text()  # the toy study (docs/extending.md)


@pytest.fixture(scope="module")
def scene():
    return validate_config(yaml.safe_load(TOY))["scenes"]["spring_chain"]


def test_assembled_chain_equals_the_closed_form(scene):
    for name in scene["parameter_sets"]:
        problem = sc.build_from_config(scene, name)
        for p, u in zip(scene["loads"], sc.solve(problem, scene["loads"])):
            assert np.allclose(u, sc.exact(problem, p), rtol=1e-12, atol=0)


def test_bad_parameters_are_named(scene):
    with pytest.raises(ValueError, match="'bad' gives a spring stiffness <= 0"):
        sc.build_from_config({**scene, "parameter_sets": {"bad": [-3.0, 0.0]}}, "bad")


def test_config_of_the_toy_scene_is_checked():
    bad = yaml.safe_load(TOY)
    bad["scenes"]["spring_chain"]["loads"] = [1.0, 3.0, 2.0]
    with pytest.raises(ValueError, match=r"scenes.spring_chain.loads\[2\]: loads must be strictly"):
        validate_config(bad)


def test_toy_scene_runs_through_pod_grom_ml_and_podml(scene, tmp_path):
    snaps_path = snapshots_stage(scene, tmp_path / "snapshots.h5")
    snaps = read_fom(snaps_path, scene)
    assert snaps.scene == "spring_chain" and snaps.n_snapshots == 6 * 8
    torn = load_and_validate("config/smoke.yaml")["scenes"]["torn_spheroid"]
    with pytest.raises(io.SnapshotError, match="scene 'spring_chain'"):
        read_fom(snaps_path, torn)
    pod_stage(scene, snaps_path, tmp_path / "pod.h5")
    grom = grom_stage(
        scene, snaps_path, tmp_path / "pod.h5", tmp_path / "grom_e.csv", tmp_path / "grom.csv"
    )
    E = grom[(grom.variant == "consistent") & (grom.error_kind == "E_total")].set_index(
        "basis_size"
    )["error"]
    # u is linear in the load, so each set's snapshots span one direction: six sets, rank 6,
    # and with the six modes the Galerkin solution is the exact one
    assert np.all(np.diff(E.to_numpy()) <= 1e-12) and E.loc[6] < 1e-10 < E.loc[1]
    ml_fold_stage(scene, snaps_path, 16, 2, 0, tmp_path / "ml.h5")
    podml_fold_stage(scene, snaps_path, 0, tmp_path / "podml.h5")
    ml, ml_attrs = io.read_arrays_h5(tmp_path / "ml.h5")
    podml, podml_attrs = io.read_arrays_h5(tmp_path / "podml.h5")
    assert ml_attrs["device"] == podml_attrs["device"] == "cpu"  # ml.device: the default
    # predicting zero gives e = 1 per snapshot; both learn far better than that, held out too
    for e in (ml["e"], podml["e"][-1]):
        assert np.median(np.sqrt(e[ml["heldout"]])) < 0.05
    assert set(pd.read_csv(tmp_path / "grom.csv").scene) == {"spring_chain"}
    # on a predictive split: fold 2 of leave_one_set_out holds set s3 out, all its loads
    ml_fold_stage(scene, snaps_path, 16, 2, 2, tmp_path / "ml_s3.h5", split="leave_one_set_out")
    podml_fold_stage(scene, snaps_path, 2, tmp_path / "podml_s3.h5", split="leave_one_set_out")
    for name in ("ml_s3", "podml_s3"):
        arrays, _ = io.read_arrays_h5(tmp_path / f"{name}.h5")
        assert np.array_equal(arrays["heldout"], np.flatnonzero(snaps.run == 2))


def test_converged_recipe_stops_early_and_the_comparison_reads_its_folds(scene, tmp_path):
    """The converged recipe (ml.converged) on a predictive split: each network keeps the
    weights of its least validation loss, the fold file says which epoch, and the
    comparison's gathering stage finds split, recipe, basis sizes and training record in it
    and writes them as the CSVs the report reads."""
    from rombench.stages.comparison import networks_stage

    snaps_path = snapshots_stage(scene, tmp_path / "snapshots.h5")
    snaps = read_fom(snaps_path, scene)
    run = {"split": "leave_one_set_out", "recipe": "converged"}
    ml_fold_stage(scene, snaps_path, 16, 2, 2, tmp_path / "ml.h5", **run)
    podml_fold_stage(scene, snaps_path, 2, tmp_path / "podml.h5", **run, basis_sizes=[1, 4])
    ml, attrs = io.read_arrays_h5(tmp_path / "ml.h5")
    podml, _ = io.read_arrays_h5(tmp_path / "podml.h5")
    assert (attrs["split"], attrs["recipe"]) == ("leave_one_set_out", "converged")
    c = scene["ml"]["converged"]
    assert podml["e"].shape == (2, snaps.n_snapshots) and list(podml["basis_sizes"]) == [1, 4]
    for a, members in ((ml, 1), (podml, 2)):
        epochs = a["loss"].size
        assert a["validation_loss"].shape == (epochs, members)
        assert np.all(a["best_epoch"] < epochs) and epochs <= c["epochs"]
        # stopped by patience, or ran to the end: never stopped before patience ran out
        assert epochs == c["epochs"] or np.all(epochs - 1 - a["best_epoch"] >= c["patience"])
        kept = a["validation_loss"][a["best_epoch"], np.arange(members)]
        assert np.allclose(kept, a["validation_loss"].min(axis=0))
    folds = [tmp_path / "ml.h5", tmp_path / "podml.h5"]
    scene_cmp = scene | {"comparison": scene["comparison"] | {"basis_sizes": [1, 2, 4]}}
    networks_stage(
        scene_cmp, snaps_path, folds, tmp_path / "e.csv", tmp_path / "c.csv", tmp_path / "s.csv"
    )
    errors, costs = pd.read_csv(tmp_path / "e.csv"), pd.read_csv(tmp_path / "c.csv")
    # the validation rows are one training set (leave_one_set_out's inner kind), never a
    # test row; each candidate is scored there, and the least chosen per method
    for a in (ml, podml):
        sets = np.unique(snaps.run[a["validation"]])
        assert sets.size == 1 and np.intersect1d(a["validation"], a["heldout"]).size == 0
        assert np.array_equal(a["validation"], np.flatnonzero(snaps.run == sets[0]))
    s = pd.read_csv(tmp_path / "s.csv")
    assert set(s.unit) == {"ml converged", "podml converged"}
    assert np.isclose(s[s.method == "ml"].E_inner.item(), np.sqrt(ml["e"][ml["validation"]].sum()))
    best = s[s.method == "podml"].sort_values("E_inner").iloc[0]
    assert bool(best.chosen) and s.chosen.sum() == 2
    assert set(errors.split) == {"leave_one_set_out"}
    assert np.allclose(errors[errors.method == "ml"].e, ml["e"][ml["heldout"]])
    assert set(errors.variant) == {"16x2 converged"} and set(errors.held_out) == {"s3"}
    assert sorted(costs.basis_size) == [0, 1, 4]  # size 2 was not trained: not read
    assert (costs.epoch_kept <= costs.epochs).all() and np.isfinite(costs.final_loss).all()
    with pytest.raises(ConfigError, match="leave_one_set_out, fold 2: basis size 5 asked"):
        podml_fold_stage(scene, snaps_path, 2, tmp_path / "no.h5", **run, basis_sizes=[1, 5])
    assert not (tmp_path / "no.h5").exists()
    # the held-out set (an extrapolation: s3's b = 2 is the largest) is predicted, better
    # than zero (e = 1) at most loads
    assert np.median(errors[errors.basis_size == 4].e) < 0.25


@pytest.mark.slow
def test_toy_scene_runs_through_the_workflow(tmp_path):
    """The scene's FOM rule and config section are all a new static scene needs: the
    workflow's method rules and report run on it unchanged."""
    toy = yaml.safe_load(TOY)  # the networks on kfold only: 14 jobs (70 s) fewer; the
    # smoke study and test_toy_scene_runs_through_pod_grom_ml_and_podml train them on splits
    toy["scenes"]["spring_chain"]["comparison"]["networks"] = False
    # and the Galerkin ROM on one split: 6 jobs fewer (leave_one_set_out: the smoke study)
    toy["scenes"]["spring_chain"]["comparison"]["galerkin"]["splits"] = ["pressure_extrapolation"]
    (tmp_path / "toy.yaml").write_text(yaml.safe_dump(toy))
    done = subprocess.run(
        [
            sys.executable,
            "-m",
            "snakemake",
            "-s",
            str(ROOT / "Snakefile"),
            "--directory",
            str(tmp_path),
            "--configfile",
            str(tmp_path / "toy.yaml"),
            "--cores",
            "2",
            "-q",
        ],
        cwd=tmp_path,
        env={**os.environ, "CI": "1"},
        capture_output=True,
        text=True,
        timeout=600,
        check=False,
    )
    assert done.returncode == 0, done.stdout[-3000:] + done.stderr[-3000:]
    out = tmp_path / "results/toy"
    m = pd.read_csv(out / "spring_chain/metrics.csv")
    assert set(m.method) == {"grom", "ml", "podml"} and set(m.scene) == {"spring_chain"}
    E = m[
        (m.method == "grom") & (m.variant == "consistent") & (m.error_kind == "E_total")
    ].set_index("basis_size")["error"]
    assert E.loc[6] < 1e-10 < E.loc[1]  # the rank of the snapshots: exact
    t2 = pd.read_csv(out / "spring_chain/tables/table2_cost_and_error.csv")
    assert not any(c.startswith("paper_") for c in t2)  # the paper's numbers: torn_spheroid only
    assert "## spring_chain ([GROM])" in (out / "summary.md").read_text()
    figures = ("fig6_pod_energy", "fig7a_pareto", "fig7b_grom_error", "fig8_per_snapshot_error")
    for fig in (*figures, "grom_projections"):
        assert (out / f"spring_chain/figures/{fig}.png").stat().st_size > 0
    # a linear chain: K is symmetric and f = K u, so eq. (8) is the K-orthogonal projection
    # (to the rounding floor of errors from l x l products: E ~ 1e-7 at the full rank, 6)
    p = pd.read_csv(out / "spring_chain/tables/grom_projections.csv")
    p = p.set_index(["solution", "variant", "basis_size"])
    galerkin, k_orth = p.loc[("galerkin", "consistent")], p.loc[("k_orthogonal", "-")]
    assert np.allclose(galerkin.E_energy, k_orth.E_energy, rtol=1e-6, atol=1e-6)
    assert np.all(p.loc[("orthogonal", "-")].E_euclidean <= galerkin.E_euclidean + 1e-6)
    assert galerkin.E_euclidean.iloc[0] > 0.1  # not trivially exact

    # the fair comparison: every baseline on every split, the networks on kfold, the
    # nonlinear Galerkin ROM on pressure_extrapolation
    c = pd.read_csv(out / "spring_chain/tables/comparison_full.csv")
    assert set(c.split) == {"kfold", "leave_one_set_out", "pressure_extrapolation"}
    for split in set(c.split):
        networks = {"kfold": {"ml", "podml"}, "pressure_extrapolation": {"galerkin"}}
        networks = networks.get(split, set())
        methods = {"projection", "pod_rbf", "pod_gpr", "pod_load", "pod_nearest", *networks}
        assert set(c[c.split == split].method) == methods
    assert "G-ROM" in (out / "spring_chain/tables/comparison.md").read_text()
    # the nonlinear POD-Galerkin on the predictive splits, unreduced and with ECSW, none
    # failed (kfold too: tests/test_galerkin.py)
    g = pd.read_csv(out / "spring_chain/tables/comparison_galerkin.csv")
    assert set(g.split) == {"pressure_extrapolation"}
    assert (g["failed paths"].str.startswith("0 of")).all()
    for split in set(c.split):
        assert (out / f"spring_chain/figures/comparison_{split}.png").stat().st_size > 0
