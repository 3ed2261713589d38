"""The immersed_wall scene end to end on a tiny grid: config -> coupled run -> snapshots."""

from __future__ import annotations

import numpy as np
import pytest

from rombench import io
from rombench.config import validate_config
from rombench.fom.coupling import fluid_solid as fs
from rombench.stages.fluid import fom_immersed_wall_run, read_fluid_snapshots


@pytest.fixture(scope="module")
def tiny():
    cfg = {
        "methods": ["pod"],
        "grid": {"nx": 40, "ny": 10},
        "solid": {"nx": 2, "ny": 6},
        "time": {"t_end": 0.06, "output_interval": 0.02},
        "figure_times": [0.06],
    }
    return validate_config({"study": "t", "scenes": {"immersed_wall": cfg}})["scenes"][
        "immersed_wall"
    ]


def test_snapshots_hold_the_fields_on_cell_centres(tiny, tmp_path):
    path = fom_immersed_wall_run(tiny, tmp_path / "snapshots.h5")
    snaps = read_fluid_snapshots(path, tiny)
    np.testing.assert_allclose(snaps.time, [0, 0.02, 0.04, 0.06])
    assert snaps.n_points == 400 and snaps.components["velocity"] == 2
    rho0 = snaps.fields["density"][0].reshape(10, 40)
    x = snaps.mesh_points[:, 0].reshape(10, 40)
    np.testing.assert_array_equal(rho0, np.where(x < 1.5, 8.0, 1.5))
    assert np.all(snaps.nodal("velocity")[0] == 0)
    # the beam is there from the start and stays clamped at its foot
    frac = snaps.fields["solid_fraction"]
    assert frac[0].sum() * 0.1 * 0.1 == pytest.approx(0.2 * 0.6, rel=0.02)
    solid_x = snaps.extra["solid_x"].reshape(4, -1, 2)
    foot = np.isclose(solid_x[0, :, 1], 0.0)
    np.testing.assert_array_equal(solid_x[-1][foot], solid_x[0][foot])
    assert np.abs(solid_x[-1] - solid_x[0]).max() > 0  # and the rest of it moves


def test_snapshots_of_another_config_are_refused(tiny, tmp_path):
    path = fom_immersed_wall_run(tiny, tmp_path / "snapshots.h5")
    other = {**tiny, "grid": {"nx": 40, "ny": 11}}
    with pytest.raises(io.SnapshotError, match="config"):
        read_fluid_snapshots(path, other)


def test_output_times_land_on_the_interval():
    np.testing.assert_allclose(
        fs.output_times({"t_end": 0.8, "output_interval": 0.001})[[0, 300, -1]], [0.0, 0.3, 0.8]
    )


def test_a_failing_run_writes_no_snapshot_file(tiny, tmp_path, monkeypatch):
    from rombench.fom.gas import euler as eu

    real_advance = eu.advance
    calls = []

    def failing(U, t, t_end, *args, **kwargs):
        calls.append(t)
        if len(calls) == 3:  # fail on the way to the third output
            raise eu.FlowStateError("invalid flow state at t = 0.04 in cell (i=3, j=2)")
        return real_advance(U, t, t_end, *args, **kwargs)

    monkeypatch.setattr(eu, "advance", failing)
    out = tmp_path / "snapshots.h5"
    with pytest.raises(eu.FlowStateError, match="cell"):
        fom_immersed_wall_run(tiny, out)
    assert not out.exists() and not list(tmp_path.iterdir())


def test_solid_steps_of_one_size_keep_the_budget_at_larger_steps():
    """The paper-size scene at the left pressure 200 with solid steps of 0.8 of the
    explicit limit (fdem.stable_time_step): sub-steps ``dt / ceil(dt / dt_solid)`` that
    changed with the gas step pumped the beam's modes and made 3 times the initial energy
    by t = 0.44 (docs/results.md); the solid's own clock of fixed steps keeps the budget to
    1e-4, and every solid step is ``dt_solid`` (the solid's clock within half a step of the
    gas's)."""
    from rombench.config import load_and_validate
    from rombench.fom.coupling import budget as bu
    from rombench.fom.scenes import immersed_wall as iw

    cfg = load_and_validate("config/config.yaml")["scenes"]["immersed_wall"]
    cfg["initial"]["high"]["pressure"] = 200.0
    cfg["coupling"]["solid_safety"] = 0.8
    cfg["time"]["t_end"] = 0.45
    problem = iw.build_from_config(cfg)
    result = fs.simulate(problem)
    energy = bu.totals(result.budget)[0]
    assert np.abs(energy / energy[0] - 1).max() < 1e-4
    coupling = problem.coupling
    assert abs(coupling.solid_time - 0.45) <= 0.5 * coupling.dt_solid
    assert coupling.substeps * coupling.dt_solid == pytest.approx(coupling.solid_time, rel=1e-12)
