"""Benchmark of the fluid-solid FOM kernels (run on demand, not by pytest; writes a CSV).

    python tests/benchmarks/bench_fluid.py

Per kernel, on one core, median of repeats after a warm-up (``rombench.util.timing``):
- the gas right-hand side (one Runge-Kutta stage: reconstruction, HLLC, viscous fluxes;
  and with ``flux: hllc_hlle``, the shock sensor and HLLE beside strong shocks)
  on the immersed_wall grid (172 x 43, inviscid) and the blasting grid (220 x 220,
  viscous), numpy reference vs compiled: cell updates per second = cells / time;
- one FEMDEM solid step (forces of 16200 triangles and their joints, the paper's rock
  mesh; compiled: with the contact's Verlet list reused) and one coverage of the fluid
  grid by it, numpy vs compiled; one build of the contact's Verlet list;
- what the energy budget adds: the forces with element damping (5 % of critical) and
  velocities, one budget row (every output: strain, joint and contact energies of the
  paper's rock), the gas right-hand side with the outflow per side recorded.
Whole runs are timed by the pipeline (results/{study}/benchmarks/fom_*.tsv).
"""

from __future__ import annotations

import platform
from pathlib import Path

import numpy as np
import pandas as pd

from rombench import io
from rombench.config import load_and_validate
from rombench.fom import fdem
from rombench.fom.coupling import immersed as im
from rombench.fom.fdem import kernels as fdem_kernels
from rombench.fom.gas import euler as eu
from rombench.fom.scenes import blasting as bl
from rombench.fom.scenes import immersed_wall as iw
from rombench.util.timing import time_call

OUT = Path("results/benchmarks")


def main() -> None:
    cfg = load_and_validate("config/config.yaml")["scenes"]
    from rombench.config import validate_config

    blast_cfg = validate_config({"study": "b", "scenes": {"blasting": {}}})["scenes"]["blasting"]
    machine = f"{platform.node()} {platform.processor() or platform.machine()}"
    rows = []

    def add(what, scene, size, t, per):
        rows.append(
            {
                "benchmark": what,
                "scene": scene,
                "size": size,
                "cpu_s": t.cpu_s,
                "wall_s": t.wall_s,
                "per_second": per / t.cpu_s,
                "threads": t.threads,
                "repeats": t.repeats,
                "machine": machine,
            }
        )
        print(rows[-1])

    def time_rhs(p, backend, flux, edge_flux=None):
        """One gas right-hand side of problem ``p``'s initial state."""
        args = (p.U0, p.gas, p.grid, p.boundaries, p.scheme.limiter, backend, None, flux)
        return time_call(eu.rhs, *args, edge_flux, repeats=7, threads=1)[1]

    problems = {
        "immersed_wall": iw.build_from_config(cfg["immersed_wall"]),
        "blasting": bl.build_from_config(blast_cfg, "base"),
    }
    for scene, p in problems.items():
        cells = p.grid.nx * p.grid.ny
        for backend in ("numpy", "numba"):
            for flux in eu.FLUXES:  # hllc_hlle: the shock sensor and HLLE faces too
                t = time_rhs(p, backend, flux)
                suffix = "" if flux == "hllc" else f"_{flux}"
                add(f"gas_rhs_{backend}{suffix}", scene, cells, t, cells)
    solid = problems["blasting"].solid
    grid = problems["blasting"].grid
    n_tri = solid.n_triangles
    rng = np.random.default_rng(0)
    x = solid.X + 1e-6 * rng.normal(size=solid.X.shape)
    for backend in ("numpy", "numba"):
        solid.backend = backend
        _, t = time_call(fdem.internal_forces, solid, x, repeats=7, threads=1)
        add(f"solid_forces_{backend}", "blasting", n_tri, t, n_tri)  # numba: list reused
        _, t = time_call(im.coverage, x, grid, 3, backend, repeats=5, threads=1)
        add(f"coverage_{backend}", "blasting", n_tri, t, n_tri)
    _, t = time_call(
        fdem_kernels.contact_candidates,
        x,
        solid.touching,
        fdem_kernels.CONTACT_SKIN,
        repeats=7,
        threads=1,
    )
    add("contact_list_build_numba", "blasting", n_tri, t, n_tri)
    v = 1e-3 * rng.normal(size=x.shape)
    for ratio in (0.0, 0.05):
        damped = fdem.build_solid(
            bl.rock_mesh(blast_cfg),
            fdem.SolidMaterial(2340.0, 2.65e10, 0.25, ratio),
            solid.law,
            backend="numba",
            contact=True,
        )
        _, t = time_call(fdem.internal_forces, damped, x, v, repeats=7, threads=1)
        add(f"solid_forces_numba_with_v_damping{ratio:g}", "blasting", n_tri, t, n_tri)
    from rombench.fom.coupling import budget as bu

    p = problems["blasting"]
    _, t = time_call(bu.budget_row, p.coupling, p.U0, np.zeros((4, 4)), repeats=5, threads=1)
    add("budget_row", "blasting", n_tri, t, 1)
    cells = p.grid.nx * p.grid.ny
    t = time_rhs(p, "numba", p.scheme.flux, np.zeros((4, 4)))
    add(f"gas_rhs_numba_{p.scheme.flux}_with_outflow", "blasting", cells, t, cells)
    io.atomic_write_text(OUT / "fluid_solid.csv", pd.DataFrame(rows).to_csv(index=False))


if __name__ == "__main__":
    main()
