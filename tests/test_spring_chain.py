"""The toy scene of README "How to add a scene": a linear spring chain with a closed-form
solution, run through the study's own POD, G-ROM, ML and POD-ML stages."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from rombench import io
from rombench.config import load_and_validate
from rombench.fom import spring_chain as sc
from rombench.study_grom import grom_stage, ml_fold_stage, pod_stage, podml_fold_stage, read_fom

SETS = {"s1": [0.0, 0.0], "s2": [1.0, 0.0], "s3": [0.0, 2.0], "s4": [-0.5, 1.0],
        "s5": [2.0, -1.0], "s6": [0.5, 0.5]}


@pytest.fixture(scope="module")
def scene():
    study = load_and_validate("config/smoke.yaml")["scenes"]["torn_spheroid"]
    cfg = {k: study[k] for k in ("pod", "grom", "ml")}  # the methods' settings, as validated
    cfg["ml"] = {**cfg["ml"], "epochs": 400, "learning_rate": 1e-2, "podml_max_basis": 4}
    cfg["grom"] = {**cfg["grom"], "max_basis": 6}
    return {**cfg, "n_springs": 40, "stiffness": 2.0, "parameter_sets": SETS,
            "pressures_kpa": [0.5 * k for k in range(1, 9)]}


def test_assembled_chain_equals_the_closed_form(scene):
    for name in SETS:
        problem = sc.build_from_config(scene, name)
        for p, u in zip(scene["pressures_kpa"], sc.solve(problem, scene["pressures_kpa"])):
            assert np.allclose(u, sc.exact(problem, p), rtol=1e-12, atol=0)


def test_bad_parameters_are_named(scene):
    with pytest.raises(ValueError, match="'bad' gives a spring stiffness <= 0"):
        sc.build_from_config({**scene, "parameter_sets": {"bad": [-3.0, 0.0]}}, "bad")


def test_toy_scene_runs_through_pod_grom_ml_and_podml(scene, tmp_path):
    snaps_path = sc.snapshots_stage(scene, tmp_path / "snapshots.h5")
    snaps = read_fom(snaps_path, scene)
    assert snaps.scene == "spring_chain" and snaps.n_snapshots == len(SETS) * 8
    torn = load_and_validate("config/smoke.yaml")["scenes"]["torn_spheroid"]
    with pytest.raises(io.SnapshotError, match="scene 'spring_chain'"):
        read_fom(snaps_path, torn)
    pod_stage(scene, snaps_path, tmp_path / "pod.h5")
    grom = grom_stage(scene, snaps_path, tmp_path / "pod.h5", tmp_path / "grom_e.csv",
                      tmp_path / "grom.csv")
    E = grom[(grom.variant == "consistent") & (grom.error_kind == "E_total")
             ].set_index("basis_size")["error"]
    # u is linear in the load, so each set's snapshots span one direction: six sets, rank 6,
    # and with the six modes the Galerkin solution is the exact one
    assert np.all(np.diff(E.to_numpy()) <= 1e-12) and E.loc[6] < 1e-10 < E.loc[1]
    ml_fold_stage(scene, snaps_path, 16, 2, 0, tmp_path / "ml.h5")
    podml_fold_stage(scene, snaps_path, 0, tmp_path / "podml.h5")
    ml, _ = io.read_arrays_h5(tmp_path / "ml.h5")
    podml, _ = io.read_arrays_h5(tmp_path / "podml.h5")
    # predicting zero gives e = 1 per snapshot; both learn far better than that, held out too
    for e in (ml["e"], podml["e"][-1]):
        assert np.median(np.sqrt(e[ml["heldout"]])) < 0.05
    assert set(pd.read_csv(tmp_path / "grom.csv").scene) == {"spring_chain"}
