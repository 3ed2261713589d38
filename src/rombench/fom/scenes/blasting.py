"""Scene ``blasting`` ([NIROM] case 2): explosive gas in a borehole fractures a rock block.

A ``2 w x 2 w`` rock block (FEMDEM, joints breakable, outer edge held by default) is
centred in a gas box with open boundaries; its central borehole of radius ``r`` holds gas at the explosive pressure
and 1000 K, everything else is ambient air at rest (docs/study.md). SI units.
"""

from __future__ import annotations

import numpy as np

from rombench.fom import fdem
from rombench.fom.coupling.fluid_solid import (
    FluidSolidProblem,
    assemble,
    gas_from_config,
    grid_from_config,
    solid_from_config,
)


def rock_mesh(cfg: dict) -> fdem.TriMesh:
    d, r = cfg["domain"], cfg["rock"]
    centre = (0.5 * d["width"], 0.5 * d["height"])
    return fdem.square_with_hole_mesh(
        r["half_width"], cfg["borehole"]["radius"], r["n_around"], r["n_radial"], centre=centre
    )


def build_from_config(cfg: dict, run: str) -> FluidSolidProblem:
    """The coupled problem of run ``run`` (its explosive pressure from ``cfg['runs']``)."""
    if run not in cfg["runs"]:
        raise ValueError(f"blasting: unknown run {run!r}; runs are {sorted(cfg['runs'])}")
    gas = gas_from_config(cfg)
    d = cfg["domain"]
    grid = grid_from_config(cfg)
    X, Y = grid.centres()
    inside = np.hypot(X - 0.5 * d["width"], Y - 0.5 * d["height"]) < cfg["borehole"]["radius"]
    p = np.where(inside, 1e6 * cfg["runs"][run], cfg["ambient"]["pressure"])
    T = np.where(inside, cfg["borehole"]["temperature"], cfg["ambient"]["temperature"])
    W = np.stack([p / (gas.gas_constant * T), np.zeros_like(X), np.zeros_like(X), p])
    r = cfg["rock"]
    mesh = rock_mesh(cfg)
    offset = np.abs(mesh.points - [0.5 * d["width"], 0.5 * d["height"]]).max(axis=1)
    held = np.isclose(offset, r["half_width"]) if r["held_outer_edge"] else None
    return assemble(cfg, grid, W, solid_from_config(cfg, r, mesh, fixed=held))
