"""Scene ``blasting`` ([NIROM] case 2): explosive gas in a borehole fractures a rock block.

A ``2 w x 2 w`` rock block (FEMDEM, joints breakable, outer edge held by default) is
centred in a gas box with open boundaries; its central borehole of radius ``r`` holds gas at the explosive pressure
and 1000 K, everything else is ambient air at rest (STUDY.md). SI units.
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


def rock_mesh(cfg: dict) -> fdem.TriMesh:
    d, r = cfg["domain"], cfg["rock"]
    centre = (0.5 * d["width"], 0.5 * d["height"])
    return fdem.square_with_hole_mesh(r["half_width"], cfg["borehole"]["radius"], r["n_around"],
                                      r["n_radial"], centre=centre)


def build_from_config(cfg: dict, run: str) -> FluidSolidProblem:
    """The coupled problem of run ``run`` (its explosive pressure from ``cfg['runs']``)."""
    if run not in cfg["runs"]:
        raise ValueError(f"blasting: unknown run {run!r}; runs are {sorted(cfg['runs'])}")
    gas = gas_from_config(cfg)
    d, g = cfg["domain"], cfg["grid"]
    grid = eu.Grid(g["nx"], g["ny"], 0.0, d["width"], 0.0, d["height"])
    X, Y = grid.centres()
    inside = np.hypot(X - 0.5 * d["width"], Y - 0.5 * d["height"]) < cfg["borehole"]["radius"]
    p = np.where(inside, 1e6 * cfg["runs"][run], cfg["ambient"]["pressure"])
    T = np.where(inside, cfg["borehole"]["temperature"], cfg["ambient"]["temperature"])
    W = np.stack([p / (gas.gas_constant * T), np.zeros_like(X), np.zeros_like(X), p])
    r = cfg["rock"]
    mesh = rock_mesh(cfg)
    offset = np.abs(mesh.points - [0.5 * d["width"], 0.5 * d["height"]]).max(axis=1)
    held = np.isclose(offset, r["half_width"]) if r["held_outer_edge"] else None
    solid = fdem.build_solid(
        mesh, fdem.SolidMaterial(r["density"], r["youngs_modulus"], r["poisson_ratio"]),
        joint_law_from_config(r["joints"]), breakable=r["fracture"], fixed=held,
        backend=cfg["scheme"]["backend"])
    c = cfg["coupling"]
    coupling = im.Coupling(solid, grid, c["relaxation_time"], c["samples"])
    return FluidSolidProblem(gas, grid, eu.check_boundaries(cfg["boundaries"]),
                             scheme_from_config(cfg), eu.conservative(W, gas), solid, coupling,
                             output_times(cfg["time"]))
