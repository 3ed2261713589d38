"""The stability study's verdict table and figures, from the families' stored tables
(results/{study}/stability/; the measurements are :mod:`rombench.stages.stability`'s)."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd

from rombench import io
from rombench.io.tables import VERDICT_COLUMNS
from rombench.report.plots import plt, save_figure
from rombench.report.tables import write_table
from rombench.rom.nirom import CONDITION_LIMIT


def rbf_figure(rows: pd.DataFrame, path) -> None:
    fig, (a, b) = plt.subplots(1, 2, figsize=(11, 4), layout="constrained")
    for ridge, g in rows.groupby("ridge"):
        g = g.sort_values("sigma_factor")
        a.loglog(g.sigma_factor, g.condition_number, "o-", label=f"ridge {ridge:g}")
        b.semilogx(g.sigma_factor, g.levels_reached, "o-", label=f"ridge {ridge:g}")
    a.axhline(CONDITION_LIMIT, color="k", ls=":", lw=0.8, label="limit (fit refused above)")
    a.set_ylabel("cond(A + ridge I)")
    b.set_ylabel("levels rolled out before leaving the training range")
    for ax in (a, b):
        ax.set_xlabel("shape parameter / mean distance of the training states")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle(
        "NIROM: RBF shape parameter against conditioning and roll-out error "
        "(immersed_wall; missing points: fit refused)"
    )
    save_figure(fig, path)


def positivity_figure(rows: pd.DataFrame, path) -> None:
    ok = rows[rows.verdict != "fails"]
    fig, (a, b) = plt.subplots(1, 2, figsize=(11, 4), layout="constrained")
    a.loglog(ok.pressure_ratio, ok.min_pressure_ratio, "o-")
    a.set_ylabel("min pressure / ambient pressure")
    b.loglog(ok.pressure_ratio, ok.dt_min / ok.dt_first, "o-", label="dt_min / dt_first")
    b.set_ylabel("smallest gas step / first gas step")
    for ax in (a, b):
        ax.set_xlabel("explosive pressure / ambient pressure")
        ax.grid(alpha=0.3)
    fig.suptitle("blasting geometry in a closed box: positivity margin and time step")
    save_figure(fig, path)


def newton_figure(rows: list[dict], path) -> None:
    fig, ax = plt.subplots(figsize=(7, 4), layout="constrained")
    for r in rows:
        if "newton_iterations" in r:
            ax.plot(
                np.arange(1, len(r["newton_iterations"]) + 1),
                r["newton_iterations"],
                "o-",
                ms=3,
                label=r["case"],
            )
    ax.set_xlabel("load step")
    ax.set_yscale("log")
    ax.set_ylabel("Newton iterations (all sub-increments)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    ax.set_title(
        "torn_spheroid: Newton iterations per load step, stiff variants "
        "(a variant that fails has no line)",
        fontsize=10,
    )
    save_figure(fig, path)


def stability_report(measured: list[str], outputs: dict) -> None:
    """The verdict table (csv, md), every measured column (table_full) and the figures from
    the families' tables ``measured``; ``outputs``: table, table_full, fig_rbf,
    fig_positivity and, with torn_spheroid rows, fig_newton."""
    table = pd.concat([pd.read_csv(f) for f in measured], ignore_index=True)
    write_table(table[VERDICT_COLUMNS], outputs["table"])
    io.atomic_write_text(outputs["table_full"], table.to_csv(index=False))
    if "fig_rbf" in outputs:
        rbf_figure(table[table.family == "nirom_sigma"], outputs["fig_rbf"])
    positivity_figure(table[table.family == "fluid"], outputs["fig_positivity"])
    if "fig_newton" in outputs:
        stiff = table[table.family == "torn_spheroid"]
        newton_figure(
            [
                {"case": r.case, "newton_iterations": json.loads(r.newton_iterations)}
                for r in stiff.itertuples()
                if isinstance(r.newton_iterations, str)
            ],
            outputs["fig_newton"],
        )
