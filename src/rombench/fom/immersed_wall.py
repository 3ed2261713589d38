"""Scene ``immersed_wall`` ([NIROM] case 1): a shock tube whose gas hits a beam on its floor.

Non-dimensional box ``[0, W] x [0, H]``; gas at ``(rho, p)_high`` left of ``interface_x``
and ``(rho, p)_low`` elsewhere, at rest; slip walls left, bottom and top, open right
(STUDY.md). The beam ``[x_c - w/2, x_c + w/2] x [0, h]`` is a FEMDEM solid clamped at its
foot, coupled to the gas by :mod:`rombench.fom.immersed`.
"""

from __future__ import annotations

import numpy as np

from rombench.fom import euler as eu
from rombench.fom import fdem
from rombench.fom import immersed as im
from rombench.fom.fluid_solid import (
    FluidSolidProblem,
    gas_from_config,
    joint_law_from_config,
    output_times,
    scheme_from_config,
)


def build_from_config(cfg: dict) -> FluidSolidProblem:
    gas = gas_from_config(cfg)
    d, gcfg = cfg["domain"], cfg["grid"]
    grid = eu.Grid(gcfg["nx"], gcfg["ny"], 0.0, d["width"], 0.0, d["height"])
    X, _ = grid.centres()
    ini = cfg["initial"]
    high = X < ini["interface_x"]
    W = np.stack([np.where(high, ini["high"]["density"], ini["low"]["density"]),
                  np.zeros_like(X), np.zeros_like(X),
                  np.where(high, ini["high"]["pressure"], ini["low"]["pressure"])])
    s = cfg["solid"]
    mesh = fdem.rectangle_mesh(s["x_centre"] - s["width"] / 2, s["x_centre"] + s["width"] / 2,
                               0.0, s["height"], s["nx"], s["ny"])
    solid = fdem.build_solid(
        mesh, fdem.SolidMaterial(s["density"], s["youngs_modulus"], s["poisson_ratio"]),
        joint_law_from_config(s["joints"]), breakable=s["fracture"],
        fixed=mesh.points[:, 1] <= 1e-12 * s["height"], backend=cfg["scheme"]["backend"])
    c = cfg["coupling"]
    coupling = im.Coupling(solid, grid, c["relaxation_time"], c["samples"])
    return FluidSolidProblem(gas, grid, eu.check_boundaries(cfg["boundaries"]),
                             scheme_from_config(cfg), eu.conservative(W, gas), solid, coupling,
                             output_times(cfg["time"]))
