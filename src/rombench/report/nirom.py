"""Figures, tables and the summary part of the [NIROM] study on one fluid scene.

Paper references (docs/study.md, from the scan): Table 1 (case 1, 30 modes, relative initial
error in %, mean subtracted / not), Table 2 (online CPU s per time level), Tables 3 and 4
(offline POD s against modes and against snapshots).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from rombench import io
from rombench.io.tables import read_metrics, write_metrics
from rombench.report.fluid import grid_extent, write_paraview_series
from rombench.report.paper import NIROM_FIGURES as PAPER_FIGURES
from rombench.report.paper import NIROM_ROLLOUT_CLAIMS
from rombench.report.paper import NIROM_TABLE1 as PAPER_TABLE1
from rombench.report.paper import NIROM_TABLE2 as PAPER_TABLE2
from rombench.report.paper import NIROM_TABLE3 as PAPER_TABLE3
from rombench.report.paper import NIROM_TABLE4 as PAPER_TABLE4
from rombench.report.plots import plt, save_figure
from rombench.report.tables import write_table
from rombench.rom.nirom import MAY_BE_NAN, VARIABLES
from rombench.rom.pod import CENTERINGS


def _read(path) -> tuple[dict, dict]:
    return io.read_arrays_h5(path, may_be_nan=MAY_BE_NAN)


def _basis_sizes(data: dict) -> list[int]:
    return sorted({int(k.split("/")[0][6:]) for k in data if k.startswith("modes_")})


def singular_values_figure(energies: dict, scene: str, path) -> None:
    fig, axes = plt.subplots(1, 4, figsize=(15, 3.6), layout="constrained")
    for ax, v in zip(axes, VARIABLES):
        for c, style in zip(CENTERINGS, ("-", "--", ":")):
            lam = energies[f"energies/{v}/{c}"]
            lam = lam[lam > lam[0] * 1e-30]
            ax.semilogy(np.arange(1, lam.size + 1), lam, style, label=c)
        ax.set_title(v)
        ax.set_xlabel("index i")
        ax.grid(alpha=0.3)
    axes[0].set_ylabel(r"eigenvalue $\sigma_i^2$")
    axes[0].legend(title="centering")
    fig.suptitle(f"{scene}: POD eigenvalues per variable ([NIROM] Figs. 3, 8, 15, 18)")
    save_figure(fig, path)


def fields_figure(
    case: str, data: dict, attrs: dict, path, extent, field: str = "pressure"
) -> None:
    """FOM, NIROM and their difference (``pressure`` or ``speed``) at the case's figure
    times, one row per basis size ([NIROM] Figs. 4-5, 9-11, 19-23)."""
    ny, nx = (int(n) for n in attrs["grid_shape"])
    levels = data["figure_levels"]
    sizes = _basis_sizes(data)
    times = data["time"][levels]
    aspect = ny / nx
    w = 3.4
    fig, axes = plt.subplots(
        len(sizes),
        3 * len(levels),
        squeeze=False,
        layout="constrained",
        figsize=(w * 3 * len(levels), 0.9 + len(sizes) * (w * aspect + 0.7)),
    )
    for r, m in enumerate(sizes):
        for k, t in enumerate(times):
            fom = data[f"fom/{field}/{k}"].reshape(ny, nx)
            key = f"modes_{m}/{field}/{k}"
            rom = data[key].reshape(ny, nx) if key in data else np.full_like(fom, np.nan)
            lo, hi = fom.min(), fom.max()
            diff = rom - fom
            a = np.nanmax(np.abs(diff)) if np.isfinite(diff).any() else 1.0
            for c, (img, title, kw) in enumerate(
                (
                    (fom, f"FOM, t = {t:.3g}", {"vmin": lo, "vmax": hi}),
                    (rom, f"NIROM {m} modes", {"vmin": lo, "vmax": hi}),
                    (diff, "NIROM - FOM", {"cmap": "RdBu_r", "vmin": -a, "vmax": a}),
                )
            ):
                ax = axes[r, 3 * k + c]
                im = ax.imshow(
                    img,
                    origin="lower",
                    extent=extent,
                    interpolation="nearest",
                    **({"cmap": "viridis"} | kw),
                )
                fig.colorbar(im, ax=ax, fraction=0.05, pad=0.02)
                ax.set_title(
                    title if key in data or c == 0 else f"{title}: not reached", fontsize=8
                )
                ax.set_xticks([])
                ax.set_yticks([])
    label = "|velocity|" if field == "speed" else field
    fig.suptitle(f"case {case} ({attrs['centering']}): {label}, FOM against NIROM")
    save_figure(fig, path)


def paraview_series(data: dict, centres: np.ndarray, path) -> None:
    """The fields of the case's figures as a ParaView series (.pvd + one VTU per figure
    time): FOM, NIROM and NIROM - FOM of pressure and speed for every basis size reached."""
    levels = data["figure_levels"]
    fields = []
    for k in range(len(levels)):
        f = {}
        for field in ("pressure", "speed"):
            fom = data[f"fom/{field}/{k}"]
            f[f"{field}_fom"] = fom
            for m in _basis_sizes(data):
                key = f"modes_{m}/{field}/{k}"
                if key in data:
                    f[f"{field}_nirom_{m}modes"] = data[key]
                    f[f"{field}_error_{m}modes"] = data[key] - fom
        fields.append(f)
    write_paraview_series(path, centres, data["time"][levels], fields)


def rmse_correlation_figure(cases: dict, scene: str, path) -> None:
    fig, (a, b) = plt.subplots(1, 2, figsize=(12, 4), layout="constrained")
    for case, (data, attrs) in cases.items():
        t = data["time"]
        for m in _basis_sizes(data):
            rm, co = data[f"modes_{m}/rmse_pressure"], data[f"modes_{m}/corr_pressure"]
            label = f"{case} ({attrs['centering']}), {m} modes"
            a.semilogy(t[: rm.size], np.maximum(rm, 1e-300), label=label)
            b.plot(t[: co.size], co, label=label)
    a.set_xlabel("t")
    a.set_ylabel("pressure RMSE")
    b.set_xlabel("t")
    b.set_ylabel("pressure correlation")
    claims = NIROM_ROLLOUT_CLAIMS[scene]
    if "rmse_below" in claims:
        a.axhline(
            claims["rmse_below"],
            color="k",
            ls=":",
            lw=0.8,
            label=f"paper case {claims['case']}: RMSE < {claims['rmse_below']:g} (12 modes)",
        )
    b.axhline(
        claims["correlation_above"],
        color="k",
        ls=":",
        lw=0.8,
        label=f"paper case {claims['case']}: > {claims['correlation_above']:g}",
    )
    for ax in (a, b):
        ax.grid(alpha=0.3)
    b.legend(fontsize=7)
    fig.suptitle(
        f"{scene}: pressure RMSE and Pearson correlation over time ([NIROM] Figs. 6, 7, 12, 24)"
    )
    save_figure(fig, path)


def probe_figure(cases: dict, scene: str, probe, path) -> None:
    fig, ax = plt.subplots(figsize=(7, 4), layout="constrained")
    drawn = False
    for case, (data, attrs) in cases.items():
        if "fom/probe_speed" not in data:
            continue
        t = data["time"]
        ax.plot(t, data["fom/probe_speed"], "k-", lw=1.5, label=f"FOM ({case})")
        for m in _basis_sizes(data):
            s = data[f"modes_{m}/probe_speed"]
            ax.plot(t[: s.size], s, "--", label=f"NIROM {case} ({attrs['centering']}), {m} modes")
        drawn = True
    ax.set_xlabel("t (s)")
    ax.set_ylabel("|velocity| (m/s)")
    ax.set_title(
        f"{scene}: speed at ({probe[0]}, {probe[1]}) ([NIROM] Fig. 13)"
        + ("" if drawn else ": no probe")
    )
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    save_figure(fig, path)


def metrics_rows(case_csvs: dict) -> pd.DataFrame:
    """The cases' metrics.csv rows together (a case whose every fit failed has none)."""
    return pd.concat([read_metrics(p) for p in case_csvs.values()], ignore_index=True)


def table1(m: pd.DataFrame, scene: str) -> pd.DataFrame:
    """Eq. (17) per variable for the largest basis of the mean and the nomean case."""
    rows = []
    for v in VARIABLES:
        row = {"variable": v}
        for centering in ("mean", "nomean"):
            sel = m[
                (m.error_kind == f"re_initial_{v}")
                & m.variant.str.endswith(f"-{centering}")
                & (m.split == "all")
            ]
            if len(sel):
                best = sel.loc[sel.basis_size.idxmax()]
                row[f"{centering}_modes"] = int(best.basis_size)
                row[f"{centering}_%"] = float(best.error)
        if scene == "immersed_wall":
            row["paper_mean_% (30 modes)"], row["paper_nomean_%"] = PAPER_TABLE1[v]
        rows.append(row)
    return pd.DataFrame(rows)


def table2(cases: dict, scene: str) -> pd.DataFrame:
    paper = PAPER_TABLE2[scene]
    rows = []
    for case, (data, attrs) in cases.items():
        for m in _basis_sizes(data):
            offline, proj, step, rec = data[f"modes_{m}/timing"]
            rows.append(
                {
                    "case": case,
                    "modes": m,
                    "projection_s": proj,
                    "interpolation_s": step,
                    "reconstruction_s": rec,
                    "nirom_per_level_s": step + rec,
                    "fom_per_level_s": float(attrs["fom_cpu_s_per_level"]),
                    "speed_up": float(attrs["fom_cpu_s_per_level"]) / (step + rec),
                    "offline_s": offline,
                    "condition_number": float(data[f"modes_{m}/condition_number"][0]),
                    "paper_nirom_s": paper["nirom"],
                    "paper_fom_s": paper["fom"],
                }
            )
    return pd.DataFrame(rows)


def pod_cost_tables(cost: pd.DataFrame, scene: str) -> tuple[pd.DataFrame, pd.DataFrame]:
    t3 = cost[cost.table == "modes"][["modes", "snapshots", "cpu_s", "values_per_variable"]]
    t3 = t3.assign(paper_s=[PAPER_TABLE3[scene].get(int(k), np.nan) for k in t3.modes])
    t4 = cost[cost.table == "snapshots"][["modes", "snapshots", "cpu_s", "values_per_variable"]]
    t4 = t4.assign(paper_s=[PAPER_TABLE4[scene].get(int(k), np.nan) for k in t4.snapshots])
    for t in (t3, t4):
        t["paper_over_ours"] = t["paper_s"] / t["cpu_s"]
    return t3.reset_index(drop=True), t4.reset_index(drop=True)


def status_table(status_csvs: dict) -> pd.DataFrame:
    frames = [pd.read_csv(p, keep_default_na=False).assign(case=c) for c, p in status_csvs.items()]
    t = pd.concat(frames, ignore_index=True)
    return t[["case", "modes", "status", "level", "message"]]


def report(scene_cfg: dict, scene: str, inputs: dict, outputs: dict) -> None:
    """Everything of the scene's [NIROM] part from the stage outputs."""
    cases = {c: _read(inputs[f"case_{c}"]) for c in scene_cfg["nirom"]["cases"]}
    energies, _ = _read(inputs["pod"])
    snaps = io.read_snapshots(inputs["snapshots"])
    x = snaps.mesh_points
    extent = grid_extent(x)
    singular_values_figure(energies, scene, outputs["fig_singular_values"])
    for c, (data, attrs) in cases.items():
        fields_figure(c, data, attrs, outputs[f"fig_fields_{c}"], extent)
        fields_figure(c, data, attrs, outputs[f"fig_speed_{c}"], extent, "speed")
        if f"paraview_{c}" in outputs:
            paraview_series(data, x, outputs[f"paraview_{c}"])
    rmse_correlation_figure(cases, scene, outputs["fig_rmse_correlation"])
    probe = scene_cfg["nirom"]["probe"]
    if probe is not None:
        probe_figure(cases, scene, probe, outputs["fig_probe"])
    m = metrics_rows({c: Path(inputs[f"case_{c}"]).with_suffix(".csv") for c in cases})
    write_metrics(outputs["metrics"], m)
    md1 = write_table(table1(m, scene), outputs["table1"])
    md2 = write_table(table2(cases, scene), outputs["table2"])
    t3, t4 = pod_cost_tables(pd.read_csv(Path(inputs["pod"]).with_suffix(".csv")), scene)
    md3 = write_table(t3, outputs["table3"])
    md4 = write_table(t4, outputs["table4"])
    mds = write_table(
        status_table({c: Path(inputs[f"case_{c}"]).with_name(f"{c}_status.csv") for c in cases}),
        outputs["status"],
    )
    n_levels = {c: d["time"].size for c, (d, _) in cases.items()}
    part = (
        f"## {scene} ([NIROM])\n\n"
        f"{snaps.n_snapshots} FOM snapshots of {snaps.fields['pressure'].shape[1]} cells; "
        f"NIROM time levels per case: {n_levels} (one in "
        f"{scene_cfg['nirom']['stride']} FOM snapshots). POD: "
        f"{scene_cfg['nirom']['pod_method']}. RBF: sigma rule {scene_cfg['nirom']['sigma']}, "
        f"scaling "
        f"{scene_cfg['nirom']['scaling']}, ridge {scene_cfg['nirom']['ridge']}. "
        f"CPU times on 1 thread.\n\n"
        f"### Roll-outs\n\n{mds}\n"
        f"### Table 1: relative initial error, eq. (17), in %\n\n{md1}\n"
        f"### Table 2: online CPU time per time level (s)\n\n"
        f"interpolation: one step of the march in coefficient space; reconstruction: the "
        f"four fields of one level; nirom_per_level_s: both; projection: once per roll-out "
        f"(the initial condition). FOM: CPU time of the FOM run per NIROM level.\n\n{md2}\n"
        f"### Table 3: offline POD CPU time against modes (s, all four variables)\n\n{md3}\n"
        f"### Table 4: offline POD CPU time against snapshots (s)\n\n{md4}\n"
        f"Figures ({PAPER_FIGURES[scene]}): `{scene}/figures/` (singular_values, "
        f"nirom_fields_* (pressure), nirom_speed_*, pressure_rmse_correlation"
        f"{', probe_speed' if probe is not None else ''}).\n"
    )
    io.atomic_write_text(outputs["summary_part"], part)
