"""The decision table: per question the winner, the best of another kind and the floor,
from the selected tables only."""

from __future__ import annotations

import numpy as np
import pandas as pd

from rombench.report import decision as dc


def static_table():
    methods = [
        ("POD projection (floor: needs the answer)", 0.001, "-"),
        ("POD-Galerkin, nonlinear, unreduced", 0.005, "1200"),
        ("POD-Galerkin + ECSW on cells, tau = 0.0001", 0.006, "600"),
        ("POD-GPR", 0.012, "0.5"),
        ("ML (converged recipe)", 0.9, "0.3"),
        ("G-ROM (reconstructs: needs the FOM solution)", 1e-5, "0.02"),
    ]
    return pd.DataFrame(
        {
            "split": "leave_one_set_out",
            "method": [m for m, _, _ in methods],
            "E": [e for _, e, _ in methods],
            "online CPU ms per snapshot": [t for _, _, t in methods],
        }
    )


def fluid_table():
    rows = [
        ("projection_floor", 0.04, np.nan),
        ("map_rollout", 0.07, 2.3e-3),
        ("map_paper", 0.6, 2.0e-3),
        ("pod_i_linear", 0.11, 1.9e-3),
        ("nearest_run", 0.2, 2e-5),
        ("pod_ml", np.nan, 2.2e-3),  # a choice that did not complete every fold
    ]
    return pd.DataFrame(
        {
            "split": "leave_one_run_out",
            "kind": "interpolation",
            "method": [m for m, _, _ in rows],
            "error_final_pressure": [e for _, e, _ in rows],
            "online_s": [t for _, _, t in rows],
        }
    )


def test_the_winner_the_best_of_another_kind_and_the_floor():
    c = pd.concat(
        [dc.static_candidates("s", static_table()), dc.fluid_candidates("f", fluid_table())]
    )
    t = dc.decision_table(c).set_index("scene")
    s = t.loc["s"]
    # the reconstructing G-ROM is no predictor; ECSW is the winner's kind, not "another"
    assert s.winner == "POD-Galerkin, nonlinear, unreduced" and s.winner_error == 0.005
    assert (s.other, s.other_kind, s.other_error) == ("POD-GPR", "POD + interpolation", 0.012)
    assert s.floor == 0.001 and s.winner_online_ms == 1200
    f = t.loc["f"]
    assert f.winner.startswith("map, sigma and ridge") and f.winner_kind == "NIROM map"
    assert (f.other_kind, f.other_error) == ("interpolation in mu", 0.11)
    assert f.winner_online_ms == 2.3 and f.floor == 0.04


def test_the_table_and_figure_are_written(tmp_path):
    static, fluid = tmp_path / "s.csv", tmp_path / "f.csv"
    static_table().to_csv(static, index=False)
    fluid_table().to_csv(fluid, index=False)
    inputs = {"static_s": static, "fluid_f": fluid}
    md = dc.write_decision(inputs, tmp_path / "d.csv", tmp_path / "d.png")
    assert md == (tmp_path / "d.md").read_text()
    assert "| an unseen material" in md and "per level" in md and "0.0055" not in md
    assert (tmp_path / "d.png").stat().st_size > 0 and (tmp_path / "d.pdf").exists()
