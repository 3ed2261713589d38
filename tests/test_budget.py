"""The coupled fluid-solid run closes its energy and mass budget
(rombench.fom.coupling.budget): the smoke-size blasting scene, fracture and contact on."""

from __future__ import annotations

import copy
import logging

import numpy as np
import pytest

from rombench.config import load_and_validate
from rombench.errors import EnergyBudgetError
from rombench.fom import fdem
from rombench.fom.coupling import budget as bu
from rombench.fom.coupling import fluid_solid as fs
from rombench.fom.scenes import blasting as bl


def smoke_blasting(boundary: str, contact: bool, t_end: float) -> dict:
    cfg = copy.deepcopy(load_and_validate("config/smoke.yaml")["scenes"]["blasting"])
    cfg["boundaries"] = {side: boundary for side in ("left", "right", "bottom", "top")}
    cfg["time"] = {"t_end": t_end, "output_interval": 0.002}
    cfg["rock"]["contact"] = contact
    return cfg


@pytest.mark.slow
@pytest.mark.parametrize(
    "boundary, contact", [("wall", True), ("wall", False), ("open", True)], ids=str
)
def test_blasting_closes_its_energy_and_mass_budget(boundary, contact):
    """To 20 ms, every output within 2 % of the initial energy (measured, sealed: 1.000 to
    1.013 with contact, 0.9975 to 1.000 without; before the contact was a potential, 13
    times the initial energy), the gas mass plus what left through the sides to round-off; the joints
    break and dissipate, the dashpots dissipate."""
    result = fs.simulate(bl.build_from_config(smoke_blasting(boundary, contact, 0.02), "base"))
    energy, mass = bu.totals(result.budget)
    assert np.all(np.abs(energy / energy[0] - 1.0) < 0.02), energy / energy[0]
    if not contact:  # the broken joints hand over without a switch that makes energy
        assert energy.max() <= 1.01 * energy[0]
    np.testing.assert_allclose(mass, mass[0], rtol=1e-12)
    assert result.budget["energy_fracture"][-1] > 0 and result.broken[-1].any()
    assert np.all(np.diff(result.budget["energy_fracture"]) >= 0)
    assert (result.budget["energy_dashpot"][-1] > 0) == contact
    assert np.all(np.abs(result.budget["energy_positivity"]) < 1e-3 * energy[0])
    out = sum(result.budget[f"energy_out_{s}"] for s in ("left", "right", "bottom", "top"))
    assert (np.abs(out[-1]) > 1e-3 * energy[0]) == (boundary == "open")


def test_the_fractured_block_alone_keeps_its_energy():
    """The block fractured by 1.5 ms of blast, then without gas or external force for
    10 ms, contact on: kinetic + strain + joint + contact energy never rises by more than
    1 %, and with what the dashpots and the damage dissipate it stays within 2 %;
    momentum is conserved to round-off (the held edge aside: none here)."""
    cfg = smoke_blasting("wall", True, 0.0015)
    cfg["rock"]["held_outer_edge"] = False
    problem = bl.build_from_config(cfg, "base")
    fs.simulate(problem)
    solid = problem.solid
    assert solid.broken.mean() > 0.3

    def stored():
        return (
            0.5 * np.sum(solid.mass[:, None] * solid.v**2)
            + fdem.strain_energy(solid, solid.x)
            + fdem.joint_energy(solid, solid.x)
            + fdem.contact_energy(solid, solid.x)
        )

    dissipated = lambda: solid.fracture_dissipated + solid.contact_dissipated
    e0, d0 = stored(), dissipated()
    p0 = (solid.mass[:, None] * solid.v).sum(axis=0)
    dt = problem.coupling.dt_solid
    history = []
    for k in range(int(0.01 / dt)):
        fdem.step(solid, dt)
        if k % 50 == 0:
            history.append((stored(), dissipated() - d0))
    e, d = np.array(history).T
    assert e.max() < 1.01 * e0
    assert np.all(np.abs(e + d - e0) < 0.02 * e0)
    scale = np.sum(solid.mass * np.abs(solid.v).sum(axis=1))
    np.testing.assert_allclose((solid.mass[:, None] * solid.v).sum(axis=0), p0, atol=1e-9 * scale)


def test_a_run_whose_energy_grows_stops_naming_the_time_and_the_largest_term(caplog):
    """A budget beyond its tolerance warns in the log with the time and the terms; one
    past the stop ratio raises, naming the time and the terms, largest first."""
    problem = bl.build_from_config(smoke_blasting("wall", True, 0.002), "base")
    row = bu.budget_row(problem.coupling, problem.U0, np.zeros((4, 4)))
    state = fs._RunState(problem, 1, problem.U0, 0.0, None, [], [], [], [], [row], None)
    state.t = 0.002
    state.budget.append({**row, "energy_gas": 1.05 * row["energy_gas"]})
    with caplog.at_level(logging.WARNING, logger="rombench.fom.coupling.fluid_solid"):
        fs._check_budget(problem, state)
    assert any("t = 0.002: 1.05" in r.message and "gas 1.05" in r.message for r in caplog.records)
    state.budget.append({**row, "energy_gas": 1.6 * row["energy_gas"]})
    with pytest.raises(EnergyBudgetError, match=r"t = 0.002: 1.6 times the initial.*gas 1.6"):
        fs._check_budget(problem, state)


@pytest.mark.slow
@pytest.mark.parametrize("boundary, t_end", [("wall", 0.02), ("open", 0.04)])
def test_sealed_intact_rock_keeps_the_borehole_gas_in(boundary, t_end):
    """Fracture off, 1 GPa, the scene's seal: the gap between block and wall stays below
    0.2 MPa to 20 ms in a closed box (measured 0.101 MPa; unsealed 9 to 16 MPa), and less
    than 1 % of the gas leaves an open box by 40 ms (measured 0.00 %), energy within 2 %."""
    cfg = smoke_blasting(boundary, True, t_end)
    cfg["rock"]["fracture"] = False
    assert cfg["coupling"]["seal"]
    problem = bl.build_from_config(cfg, "base")
    X, Y = problem.grid.centres()
    gap = np.maximum(np.abs(X - 1.5), np.abs(Y - 1.5)) > 1.05  # outside the 2 m block
    result = fs.simulate(problem)
    energy, mass = bu.totals(result.budget)
    assert np.all(np.abs(energy / energy[0] - 1.0) < 0.02)
    out = sum(result.budget[f"mass_out_{s}"] for s in ("left", "right", "bottom", "top"))
    assert result.W[-1, 3][gap].max() < 0.2e6 and out[-1] < 0.01 * mass[0]
