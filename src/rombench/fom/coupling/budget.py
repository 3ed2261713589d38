"""Energy and mass budget of a coupled gas + FEMDEM run.

Per unit depth (J/m, kg/m), at an output time, the energy of the model sits in

- the gas: ``sum_cells E dA`` (total energy, internal plus kinetic);
- the solid: kinetic ``sum m |v|^2 / 2`` (velocities of the last half step), strain
  (:func:`rombench.fom.fdem.strain_energy`), the joints' stored potential
  (:func:`rombench.fom.fdem.joint_energy`) and the fragment contact's potential
  (:func:`rombench.fom.fdem.contact_energy`);

and the energy that left it is

- dissipated by the joints' damage (fracture), by the contact dashpots and by the element
  damping (:attr:`rombench.fom.fdem.FDEMSolid.fracture_dissipated`,
  ``contact_dissipated``, ``damping_dissipated``);
- carried off by fragments retired from the gas box
  (:attr:`rombench.fom.coupling.immersed.Coupling.retired_energy`);
- (with a minus sign) added by the gas-solid exchange where the work its reaction did on
  the solid would have left a cell with less than half its internal energy
  (``positivity``: :attr:`rombench.fom.coupling.immersed.Coupling.positivity_energy`);
- carried out through each side of the gas box
  (:func:`rombench.fom.gas.euler.advance`'s ``outflow``).

Not a term but a part of the exchange, ``exchange_crack_work`` is the work the gas in open
cracks has done on their faces so far (:func:`rombench.fom.coupling.immersed.crack_load`).

Their sum over the initial one is the budget ratio: 1 when the discrete model conserves
energy. The gas gives up exactly the work its reaction does on the solid
(:class:`rombench.fom.coupling.immersed.Coupling`), so what the ratio does not count is
the model's error: the explicit time steps of the solid and the joints' Mohr-Coulomb
friction (a sliding strength that depends on the normal stress has no potential). The mass budget is the gas's mass
plus what left through each side.
"""

from __future__ import annotations

import numpy as np

from rombench.fom import fdem
from rombench.fom.gas.euler import SIDES

#: Energy terms of a budget row (J per unit depth); ``out_<side>`` is through that side.
ENERGY_TERMS = (
    "gas",
    "kinetic",
    "strain",
    "joints",
    "contact",
    "fracture",
    "dashpot",
    "damping",
    "retired",
    "positivity",
    *(f"out_{side}" for side in SIDES),
)
#: Mass terms (kg per unit depth).
MASS_TERMS = ("gas", *(f"out_{side}" for side in SIDES))


def budget_row(coupling, U: np.ndarray, outflow: np.ndarray) -> dict[str, float]:
    """The terms of :data:`ENERGY_TERMS` (as ``energy_<term>``) and :data:`MASS_TERMS`
    (as ``mass_<term>``) for gas state ``U`` and the solid of ``coupling`` now;
    ``outflow`` (4 sides, 4 conserved variables) is what left through each side so far."""
    solid = coupling.solid
    dA = coupling.grid.cell_area
    v = solid.v
    row = {
        "energy_gas": float(U[3].sum() * dA),
        "energy_kinetic": float(0.5 * np.sum(solid.mass[:, None] * v * v)),
        "energy_strain": fdem.strain_energy(solid, solid.x),
        "energy_joints": fdem.joint_energy(solid, solid.x),
        "energy_contact": fdem.contact_energy(solid, solid.x),
        "energy_fracture": float(solid.fracture_dissipated),
        "energy_dashpot": float(solid.contact_dissipated),
        "energy_damping": float(solid.damping_dissipated),
        "energy_retired": float(coupling.retired_energy),
        "energy_positivity": -float(coupling.positivity_energy),
        "mass_gas": float(U[0].sum() * dA),
        # not a term: the part of the exchange that the gas in open cracks did on their faces
        "exchange_crack_work": float(coupling.crack_work),
    }
    for k, side in enumerate(SIDES):
        row[f"energy_out_{side}"] = float(outflow[k, 3])
        row[f"mass_out_{side}"] = float(outflow[k, 0])
    return row


def totals(rows: dict[str, np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    """Total energy and total mass (each term summed) per output of stacked rows."""
    energy = sum(rows[f"energy_{t}"] for t in ENERGY_TERMS)
    mass = sum(rows[f"mass_{t}"] for t in MASS_TERMS)
    return np.asarray(energy), np.asarray(mass)


def describe(row: dict[str, float], initial: float) -> str:
    """The terms of one row as fractions of the initial energy, largest first."""
    terms = sorted(
        ((t, row[f"energy_{t}"] / initial) for t in ENERGY_TERMS), key=lambda kv: -abs(kv[1])
    )
    return ", ".join(f"{t} {f:.4g}" for t, f in terms if f != 0.0)
