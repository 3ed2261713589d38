"""The blasting scene's fracture, measured and taken apart (run on demand, not by pytest;
writes a CSV and a figure).

    python tests/benchmarks/bench_fracture.py [--only 0 3 ...]

Runs of config/config.yaml's reduced blasting scene to 10 ms, one core, and per run the
fraction of broken joints at 0.5, 2 and 10 ms: all joints, radial and circumferential
ones apart (edge direction within 45 degrees of the radius or not), and per radius band
(joint midpoints' distance from the borehole's centre); the energy budget at those times.

- ``coupled``: the coupled FOM at 30 MPa, 100 MPa and 1 GPa, with the coupling's sample
  points per cell (``coupling.samples``) and the element damping (ratio; one viscosity
  or each element's own size) varied; the rock mesh refined twice in each direction (4
  times the triangles), the gas grid refined twice (about the same sample spacing); 1 GPa
  with the outer edge free; at 30 MPa the solid's step halved and quartered
  (``coupling.solid_safety``), with the rock alone under each run's load.
- ``traction``: the FEMDEM rock alone, without gas, loaded by the borehole pressure of the
  coupled 30 MPa run (mean over the cells within 0.15 m of the centre, every 50 us) as a
  pressure on the borehole wall (a follower load on the wall's edges), damped and undamped:
  the fracture the rock's own model makes of the run's load, without the immersed coupling.

Writes results/benchmarks/blasting_fracture.csv and blasting_fracture.png (the crack
pattern: broken joints over the rock's triangles at the three times).
"""

from __future__ import annotations

import copy
import platform
import time
from io import StringIO
from itertools import pairwise
from pathlib import Path

import numpy as np
import pandas as pd

from rombench import io
from rombench.config import load_and_validate
from rombench.fom import fdem
from rombench.fom.coupling import budget as bu
from rombench.fom.coupling import fluid_solid as fs
from rombench.fom.scenes import blasting as bl
from rombench.report.plots import plt, save_figure

OUT = Path("results/benchmarks")
TIMES = (0.0005, 0.002, 0.01)
BANDS = np.array([0.2, 0.4, 0.6, 0.8, 1.0, 1.45])
HISTORY_INTERVAL = 5e-5  # outputs of the run whose borehole pressure drives ``traction``


def scene(base: dict, pressure_mpa: float, **change) -> dict:
    """``base`` with the explosive pressure and the changes ``samples``, ``damping``,
    ``damping_length``, ``refine`` (rock mesh), ``grid_refine``, ``held``, ``crack`` (the gas
    pressure on open cracks' faces), ``safety`` (the solid's step, of its explicit limit)
    applied."""
    cfg = copy.deepcopy(base)
    cfg["time"] = {"t_end": TIMES[-1], "output_interval": HISTORY_INTERVAL}
    cfg["runs"] = {"base": pressure_mpa}
    rock = cfg["rock"]
    rock["held_outer_edge"] = change.get("held", rock["held_outer_edge"])
    rock["damping_ratio"] = change.get("damping", rock["damping_ratio"])
    rock["damping_length"] = change.get("damping_length", rock["damping_length"])
    rock["n_around"] *= change.get("refine", 1)
    rock["n_radial"] *= change.get("refine", 1)
    cfg["coupling"]["samples"] = change.get("samples", cfg["coupling"]["samples"])
    cfg["coupling"]["crack_pressure"] = change.get("crack", cfg["coupling"]["crack_pressure"])
    cfg["coupling"]["solid_safety"] = change.get("safety", cfg["coupling"]["solid_safety"])
    cfg["grid"]["nx"] *= change.get("grid_refine", 1)
    cfg["grid"]["ny"] *= change.get("grid_refine", 1)
    return cfg


class JointGroups:
    """Radius and orientation of each joint of ``solid`` (borehole centre ``centre``)."""

    def __init__(self, solid: fdem.FDEMSolid, centre: np.ndarray) -> None:
        mid = solid.X[solid.joints].mean(axis=1) - centre
        self.radius = np.hypot(mid[:, 0], mid[:, 1])
        edge = solid.X[solid.joints[:, 1]] - solid.X[solid.joints[:, 0]]
        along = np.abs(np.sum(edge * mid, axis=1)) / (np.linalg.norm(edge, axis=1) * self.radius)
        self.radial = along > np.cos(np.pi / 4)

    def row(self, broken: np.ndarray) -> dict:
        out = {
            "broken": float(broken.mean()),
            "broken_radial": float(broken[self.radial].mean()),
            "broken_circumferential": float(broken[~self.radial].mean()),
        }
        for lo, hi in pairwise(BANDS):
            out[f"broken_r{lo:.1f}_{hi:.2f}"] = float(
                broken[(self.radius >= lo) & (self.radius < hi)].mean()
            )
        return out


def describe(cfg: dict, loading: str) -> dict:
    return {
        "loading": loading,
        "explosive_pressure_mpa": cfg["runs"]["base"],
        "samples": cfg["coupling"]["samples"],
        "crack_pressure": cfg["coupling"]["crack_pressure"],
        "damping_ratio": cfg["rock"]["damping_ratio"],
        "damping_length_m": cfg["rock"]["damping_length"],
        "held_outer_edge": cfg["rock"]["held_outer_edge"],
        "gas_cells": cfg["grid"]["nx"] * cfg["grid"]["ny"],
        "solid_safety": cfg["coupling"]["solid_safety"],
    }


def coupled(base: dict, pressure_mpa: float, **change):
    """One coupled run: its rows, the rock at the three times, its borehole pressure."""
    cfg = scene(base, pressure_mpa, **change)
    problem = bl.build_from_config(cfg, "base")
    solid = problem.solid
    centre = np.array([cfg["domain"]["width"], cfg["domain"]["height"]]) / 2
    groups = JointGroups(solid, centre)
    result = fs.simulate(problem)
    energy, _ = bu.totals(result.budget)
    X, Y = problem.grid.centres()
    hole = np.hypot(X - centre[0], Y - centre[1]) < 0.75 * cfg["borehole"]["radius"]
    history = (result.times, result.W[:, 3, hole].mean(axis=1))
    rows, frames = [], []
    for t in TIMES:
        k = int(np.argmin(np.abs(result.times - t)))
        row = describe(cfg, "coupled")
        row |= {"triangles": solid.n_triangles, "joints": groups.radius.size}
        row |= {"t_s": float(result.times[k])} | groups.row(result.broken[k])
        row |= {"budget": float(energy[k] / energy[0]), "cpu_s_run": result.cpu_s}
        row |= {"crack_work": float(result.budget["exchange_crack_work"][k] / energy[0])}
        rows.append(row)
        frames.append((result.solid_x[k].reshape(-1, 2), result.broken[k]))
    return rows, (frames, solid), history


def wall_edges(solid: fdem.FDEMSolid, centre: np.ndarray, radius: float) -> np.ndarray:
    """(n, 2) node pairs of the triangle edges on the borehole wall."""
    on_wall = np.isclose(np.hypot(*(solid.X - centre).T), radius)
    tri = solid.triangles
    pairs = np.concatenate([tri[:, [e, (e + 1) % 3]] for e in range(3)])
    return pairs[on_wall[pairs].all(axis=1)]


def wall_pressure_forces(
    x: np.ndarray, edges: np.ndarray, centre: np.ndarray, pressure: float
) -> np.ndarray:
    """Nodal forces of ``pressure`` on the wall edges in their current position: ``p L n``
    per edge (``n`` away from the centre), half to each end."""
    d = x[edges[:, 1]] - x[edges[:, 0]]
    normal = np.stack([d[:, 1], -d[:, 0]], axis=1)  # length times unit normal
    mid = 0.5 * (x[edges[:, 0]] + x[edges[:, 1]]) - centre
    normal *= np.sign(np.sum(normal * mid, axis=1))[:, None]
    f = np.zeros_like(x)
    np.add.at(f, edges[:, 0], 0.5 * pressure * normal)
    np.add.at(f, edges[:, 1], 0.5 * pressure * normal)
    return f


def traction(base: dict, pressure_mpa: float, history, damping: float, **change):
    """The rock alone under the borehole pressure ``history`` (times, Pa) on its wall."""
    cfg = scene(base, pressure_mpa, damping=damping, **change)
    mesh = bl.rock_mesh(cfg)
    centre = np.array([cfg["domain"]["width"], cfg["domain"]["height"]]) / 2
    held = np.isclose(np.abs(mesh.points - centre).max(axis=1), cfg["rock"]["half_width"])
    solid = fs.solid_from_config(cfg, cfg["rock"], mesh, held)
    groups = JointGroups(solid, centre)
    edges = wall_edges(solid, centre, cfg["borehole"]["radius"])
    dt = fdem.stable_time_step(solid, cfg["coupling"]["solid_safety"])
    t, rows, frames = 0.0, [], []
    start = time.process_time()
    for t_out in TIMES:
        while t < t_out - 1e-12:
            p = float(np.interp(t, *history))
            fdem.step(solid, dt, wall_pressure_forces(solid.x, edges, centre, p))
            t += dt
        row = describe(cfg, "traction") | {"samples": None, "crack_pressure": None, "gas_cells": 0}
        row |= {"triangles": solid.n_triangles, "joints": groups.radius.size, "t_s": t}
        row |= groups.row(solid.broken)
        rows.append(row)
        frames.append((solid.x.copy(), solid.broken.copy()))
    for row in rows:
        row["cpu_s_run"] = time.process_time() - start
    return rows, (frames, solid)


def draw(panels: dict, path: Path) -> None:
    fig, axes = plt.subplots(
        len(panels), len(TIMES), figsize=(10, 3.4 * len(panels)), layout="constrained"
    )
    for i, (title, (frames, solid)) in enumerate(panels.items()):
        for j, (t, (x, broken)) in enumerate(zip(TIMES, frames)):
            ax = axes[i, j]
            ax.triplot(x[:, 0], x[:, 1], solid.triangles, color="0.6", lw=0.15)
            for seg in solid.X[solid.joints[broken][:, :2]]:
                ax.plot(seg[:, 0], seg[:, 1], color="tab:red", lw=0.6)
            ax.set_xlim(0.4, 2.6)
            ax.set_ylim(0.4, 2.6)
            ax.set_aspect("equal")
            ax.set_xticks([])
            ax.set_yticks([])
            ax.set_title(f"{title}\nt = {t * 1e3:g} ms, {broken.mean():.0%} broken", fontsize=8)
    fig.suptitle("blasting rock: broken joints (red, at their reference place) over the triangles")
    save_figure(fig, path)


#: The columns that name a run: a rerun of some cases (``--only``) replaces their rows.
CASE_KEY = [
    "loading",
    "explosive_pressure_mpa",
    "samples",
    "crack_pressure",
    "damping_ratio",
    "damping_length_m",
    "held_outer_edge",
    "gas_cells",
    "triangles",
    "solid_safety",
]


def main(only: list[int] | None = None) -> None:
    """Every case, or those numbered ``only`` (0-based, in the order below: their rows
    replace the same cases' rows in the CSV, and the figure is left as it is)."""
    base = load_and_validate("config/config.yaml")["scenes"]["blasting"]
    machine = f"{platform.node()} {platform.processor() or platform.machine()}"
    before = {"samples": 3, "damping": 0.0, "crack": False}  # the scene until 2026-12-17
    cases = [  # (explosive pressure in MPa, changes to the config, title if drawn)
        (30.0, {}, "30 MPa, coupled"),
        (30.0, {"crack": False}, "30 MPa, coupled, no pressure on the crack faces"),
        (30.0, before, "30 MPa, coupled, 3 x 3 samples, no damping, no crack pressure"),
        (30.0, {"samples": 3}, None),
        (30.0, {"damping": 0.0}, None),
        (30.0, {"damping_length": None}, None),  # xi of each element's own size
        (30.0, {"samples": 16}, None),
        (30.0, {"samples": 16, "crack": False}, None),
        (30.0, {"refine": 2}, None),
        (30.0, {"refine": 2, "damping_length": None}, None),
        (30.0, {"grid_refine": 2, "samples": 5}, None),  # about the same sample spacing
        (30.0, {"grid_refine": 2, "samples": 5, "crack": False}, None),
        (30.0, {"grid_refine": 3, "samples": 3}, None),
        (100.0, {}, None),
        (100.0, {"crack": False}, None),
        (100.0, {"refine": 2}, None),
        (1000.0, {}, "1 GPa, coupled"),
        (1000.0, {"crack": False}, None),
        (1000.0, before, None),
        (1000.0, {"refine": 2}, None),
        (1000.0, {"held": False}, None),
        (30.0, {"safety": 0.4}, None),  # the solid's step halved, then quartered
        (30.0, {"safety": 0.2}, None),
        (30.0, {"crack": False, "safety": 0.4}, None),
        (30.0, {"crack": False, "safety": 0.2}, None),
    ]
    rows, panels = [], {}
    for i, (pressure, change, title) in enumerate(cases):
        if only is not None and i not in only:
            continue
        new, drawn, history = coupled(base, pressure, **change)
        if pressure == 30.0 and set(change) <= {"safety"}:  # the rock alone under its load
            for damping in (0.1, 0.0) if not change else (0.1,):
                alone, shown = traction(base, pressure, history, damping, **change)
                new += alone
                if not change:
                    panels[f"30 MPa run's wall pressure, rock alone, damping {damping}"] = shown
        if title is not None:
            panels[title] = drawn
        rows += new
        print(pd.DataFrame(new).to_string())
    frame = pd.DataFrame(rows).assign(threads=1, machine=machine)
    csv = OUT / "blasting_fracture.csv"
    if only is not None:  # compared as read back, so that 9 and 9.0 are one case
        old, frame = pd.read_csv(csv), pd.read_csv(StringIO(frame.to_csv(index=False)))
        key = lambda f: f[CASE_KEY].apply(lambda r: "|".join(map(str, r)), axis=1)
        frame = pd.concat([old[~key(old).isin(set(key(frame)))], frame], ignore_index=True)
    io.atomic_write_text(csv, frame.to_csv(index=False))
    if only is None:
        draw(panels, OUT / "blasting_fracture.png")


if __name__ == "__main__":
    import argparse

    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--only", type=int, nargs="+", help="case numbers (0-based) to rerun")
    main(parser.parse_args().only)
