"""The blasting scene's fracture, measured (run on demand, not by pytest; writes a CSV
and a figure).

    python tests/benchmarks/bench_fracture.py

The `base` run (1 GPa) of config/config.yaml's reduced blasting scene to 10 ms, one core:
the broken fraction of the joints per radius band (joint midpoints' distance from the
borehole's centre) at 0.5, 2 and 10 ms, for the element damping ratios 0, 2, 5 and 10 %
of critical on the config's rock mesh, and with no damping on a mesh refined twice in
each direction (4 times the triangles); then, on the config's mesh, explosive pressures
of 30 and 100 MPa, and 1 GPa with the block's outer edge free; the energy budget of each
run at those times.
Writes results/benchmarks/blasting_fracture.csv and blasting_fracture.png (the crack
pattern: the rock's triangles at the three times, coarse and fine mesh).
"""

from __future__ import annotations

import copy
import platform
from itertools import pairwise
from pathlib import Path

import numpy as np
import pandas as pd

from rombench import io
from rombench.config import load_and_validate
from rombench.fom.coupling import budget as bu
from rombench.fom.coupling import fluid_solid as fs
from rombench.fom.scenes import blasting as bl
from rombench.report.plots import plt, save_figure

OUT = Path("results/benchmarks")
TIMES = (0.0005, 0.002, 0.01)
BANDS = np.array([0.2, 0.4, 0.6, 0.8, 1.0, 1.45])


def run(base: dict, damping: float, refine: int, pressure_mpa: float = 1000.0, held=True):
    cfg = copy.deepcopy(base)
    cfg["time"] = {"t_end": TIMES[-1], "output_interval": 0.0005}
    cfg["runs"] = {"base": pressure_mpa}
    cfg["rock"]["held_outer_edge"] = held
    cfg["rock"]["damping_ratio"] = damping
    cfg["rock"]["n_around"] *= refine
    cfg["rock"]["n_radial"] *= refine
    problem = bl.build_from_config(cfg, "base")
    solid = problem.solid
    centre = np.array([cfg["domain"]["width"], cfg["domain"]["height"]]) / 2
    mid = solid.X[solid.joints].mean(axis=1) - centre
    radius = np.hypot(mid[:, 0], mid[:, 1])
    result = fs.simulate(problem)
    energy, _ = bu.totals(result.budget)
    rows, shapes = [], []
    for t in TIMES:
        k = int(np.argmin(np.abs(result.times - t)))
        broken = result.broken[k]
        row = {
            "explosive_pressure_mpa": pressure_mpa,
            "held_outer_edge": held,
            "damping_ratio": damping,
            "triangles": solid.n_triangles,
            "joints": broken.size,
            "t_s": float(result.times[k]),
            "broken": float(broken.mean()),
        }
        for lo, hi in pairwise(BANDS):
            band = (radius >= lo) & (radius < hi)
            row[f"broken_r{lo:.1f}_{hi:.2f}"] = float(broken[band].mean())
        row["budget"] = float(energy[k] / energy[0])
        row["cpu_s_run"] = result.cpu_s
        rows.append(row)
        shapes.append(result.solid_x[k].reshape(-1, 2))
    return rows, shapes, solid.triangles


def main() -> None:
    base = load_and_validate("config/config.yaml")["scenes"]["blasting"]
    machine = f"{platform.node()} {platform.processor() or platform.machine()}"
    rows, drawn = [], {}
    cases = [(0.0, 1), (0.02, 1), (0.05, 1), (0.1, 1), (0.0, 2)]
    cases += [(0.0, 1, 30.0), (0.0, 1, 100.0), (0.0, 1, 1000.0, False)]
    for case in cases:
        r, shapes, tri = run(base, *case)
        rows += r
        if case in ((0.0, 1), (0.0, 2)):
            drawn[case[1]] = (shapes, tri)
        print(r)
    frame = pd.DataFrame(rows).assign(threads=1, machine=machine)
    io.atomic_write_text(OUT / "blasting_fracture.csv", frame.to_csv(index=False))
    fig, axes = plt.subplots(2, len(TIMES), figsize=(10, 6.8), layout="constrained")
    for i, (refine, (shapes, tri)) in enumerate(sorted(drawn.items())):
        for j, (t, x) in enumerate(zip(TIMES, shapes)):
            ax = axes[i, j]
            ax.triplot(x[:, 0], x[:, 1], tri, color="k", lw=0.15)
            ax.set_xlim(0.4, 2.6)
            ax.set_ylim(0.4, 2.6)
            ax.set_aspect("equal")
            ax.set_title(f"{tri.shape[0]} triangles, t = {t * 1e3:g} ms", fontsize=9)
    fig.suptitle("blasting base run (1 GPa): the rock's triangles (cracks show as gaps)")
    save_figure(fig, OUT / "blasting_fracture.png")


if __name__ == "__main__":
    main()
