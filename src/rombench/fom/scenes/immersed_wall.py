"""Scene ``immersed_wall`` ([NIROM] case 1): a shock tube whose gas hits a beam on its floor.

Non-dimensional box ``[0, W] x [0, H]``; gas at ``(rho, p)_high`` left of ``interface_x``
and ``(rho, p)_low`` elsewhere, at rest; slip walls left, bottom and top, open right
(docs/study.md). The beam ``[x_c - w/2, x_c + w/2] x [0, h]`` is a FEMDEM solid clamped at its
foot, coupled to the gas by :mod:`rombench.fom.coupling.immersed`.
"""

from __future__ import annotations

import numpy as np

from rombench.fom import fdem
from rombench.fom.coupling.fluid_solid import (
    FluidSolidProblem,
    assemble,
    grid_from_config,
    solid_from_config,
)


def build_from_config(cfg: dict) -> FluidSolidProblem:
    grid = grid_from_config(cfg)
    X, _ = grid.centres()
    ini = cfg["initial"]
    high = X < ini["interface_x"]
    W = np.stack(
        [
            np.where(high, ini["high"]["density"], ini["low"]["density"]),
            np.zeros_like(X),
            np.zeros_like(X),
            np.where(high, ini["high"]["pressure"], ini["low"]["pressure"]),
        ]
    )
    s = cfg["solid"]
    mesh = fdem.rectangle_mesh(
        s["x_centre"] - s["width"] / 2,
        s["x_centre"] + s["width"] / 2,
        0.0,
        s["height"],
        s["nx"],
        s["ny"],
    )
    solid = solid_from_config(cfg, s, mesh, fixed=mesh.points[:, 1] <= 1e-12 * s["height"])
    return assemble(cfg, grid, W, solid)
