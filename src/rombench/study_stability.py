"""The stability stage: run the families of :mod:`rombench.stability`, write the table and
its figures (results/{study}/stability/)."""

from __future__ import annotations

import numpy as np
import pandas as pd

from rombench import io
from rombench import ml as mlmod
from rombench import stability as st
from rombench.config import validate_config
from rombench.fom import blasting as bl
from rombench.nirom import CONDITION_LIMIT
from rombench.plots import plt, save_figure
from rombench.stages_fluid import read_fluid_snapshots
from rombench.study_nirom import trajectory
from rombench.tables import write_table

COLUMNS = ["family", "case", "verdict", "note"]


def blasting_closed_box(fluid_cfg: dict):
    """``ratio -> problem``: the blasting geometry, walls all round, on a small grid."""
    def build(ratio: float):
        scene = {"methods": ["pod"], "grid": {"nx": fluid_cfg["grid"], "ny": fluid_cfg["grid"]},
                 "rock": {"n_around": fluid_cfg["n_around"], "n_radial": fluid_cfg["n_radial"]},
                 "boundaries": {k: "wall" for k in ("left", "right", "bottom", "top")},
                 "runs": {"base": ratio * 101325.0 / 1e6}, "training_runs": [], "test_runs": [],
                 "figure_times": [fluid_cfg["t_end"]],
                 "time": {"t_end": fluid_cfg["t_end"], "output_interval": fluid_cfg["t_end"]}}
        cfg = validate_config({"study": "s", "scenes": {"blasting": scene}})["scenes"]["blasting"]
        return bl.build_from_config(cfg, "base")
    return build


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
    fig.suptitle("NIROM: RBF shape parameter against conditioning and roll-out error "
                 "(immersed_wall; missing points: fit refused)")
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


def torn_spheroid_variants(ts: dict, s: dict) -> dict[str, tuple[dict, list, float]]:
    """Case name -> (scene config, pressures, h) of the stiff variants."""
    m = ts["material"]

    def material(**values):
        return {**ts, "material": {**m, **values}}

    p, h = list(s["pressures_kpa"]), s["h_mm"]
    return {"baseline": (ts, p, h),
            "k1 x 10": (material(k1_mpa=10 * m["k1_mpa"]), p, h),
            "k2 x 2": (material(k2=2 * m["k2"]), p, h),
            "aligned fibres (kappa = 0)": (material(kappa=0.0), p, h),
            "near-incompressible (D = 0.0005)": (material(D_per_mpa=0.0005), p, h),
            f"pressures to {2 * p[-1]:g} kPa": (ts, p + [p[-1] * (1 + j / 3) for j in (1, 2, 3)], h),
            f"fine mesh (h = {s['h_fine_mm']:g} mm)": (ts, p, s["h_fine_mm"])}


def newton_figure(rows: list[dict], path) -> None:
    fig, ax = plt.subplots(figsize=(7, 4), layout="constrained")
    for r in rows:
        if "newton_iterations" in r:
            ax.plot(np.arange(1, len(r["newton_iterations"]) + 1), r["newton_iterations"], "o-",
                    ms=3, label=r["case"])
    ax.set_xlabel("load step")
    ax.set_ylabel("Newton iterations (all sub-increments)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    ax.set_title("torn_spheroid: Newton iterations per load step, stiff variants")
    save_figure(fig, path)


def stability_stage(cfg: dict, immersed_wall_snapshots: str, outputs: dict,
                    torn_spheroid_snapshots: str | None = None) -> None:
    """All families; ``outputs``: table (csv), fig_rbf, fig_positivity."""
    s = cfg["stability"]
    rows = st.pod_spectrum(s["pod"]["n_values"], s["pod"]["n_snapshots"], s["pod"]["decades"])
    if torn_spheroid_snapshots is not None:
        from rombench.study_grom import read_fom

        ts = cfg["scenes"]["torn_spheroid"]
        snaps = read_fom(torn_spheroid_snapshots, ts)
        heldout = mlmod.kfold_indices(snaps.n_snapshots, ts["ml"]["folds"], ts["ml"]["seed"])[0]
        rows += st.ml_variants(snaps.params, snaps.fields["displacement"], heldout,
                               s["ml"]["architectures"], s["ml"]["epochs"], s["ml"]["seeds"])
        t = s["torn_spheroid"]
        stiff = [st.torn_spheroid_case(c, name, t["parameter_set"], p, h, t["basis_sizes"])
                 for name, (c, p, h) in torn_spheroid_variants(ts, t).items()]
        rows += stiff
        newton_figure(stiff, outputs["fig_newton"])
    scene = cfg["scenes"]["immersed_wall"]
    case = scene["nirom"]["cases"][s["nirom"]["case"]]
    truth = trajectory(read_fluid_snapshots(immersed_wall_snapshots, scene), scene, "base")
    sweep = st.rbf_shape_sweep(truth, case["centering"], s["nirom"]["modes"],
                               s["nirom"]["factors"], s["nirom"]["ridges"],
                               scene["nirom"]["scaling"])
    rows += sweep
    rows.append(st.long_rollout(truth, case["centering"], s["nirom"]["modes"],
                                scene["nirom"]["sigma"], scene["nirom"]["scaling"]))
    fluid = st.pressure_ratios(blasting_closed_box(s["fluid"]), s["fluid"]["ratios"],
                               s["fluid"]["t_end"])
    rows += fluid
    table = pd.DataFrame(rows)
    table = table[COLUMNS + [c for c in table.columns if c not in COLUMNS]]
    write_table(table[COLUMNS], outputs["table"])
    io.atomic_write_text(outputs["table_full"], table.to_csv(index=False))
    rbf_figure(pd.DataFrame(sweep), outputs["fig_rbf"])
    positivity_figure(pd.DataFrame(fluid), outputs["fig_positivity"])
    if not np.all(table.verdict.isin(["stable", "degraded", "fails"])):
        raise ValueError("stability: a row without a verdict")
