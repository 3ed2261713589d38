"""Figures and tables of the [GROM] methods on a static scene, with the paper's numbers
beside them on torn_spheroid (the paper's scene; :data:`PAPER`).

Reads only tidy metrics, per-snapshot errors and the POD basis (docs/design.md: plots read
only tidy metrics and stored fields). Figure and table numbers are the paper's.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
from matplotlib.colors import Normalize

from rombench import io
from rombench.config import config_hash
from rombench.errors import ResultFileError
from rombench.io.tables import read_metrics, write_metrics
from rombench.report import paper
from rombench.report.plots import plt, save_figure
from rombench.report.tables import markdown, write_table
from rombench.rom import pod

#: What the paper reports, by scene: Table 2 and the basis size at which RIC 0.9999 is reached.
PAPER = {
    "torn_spheroid": {"table2": paper.GROM_TABLE2, "ric_basis_size": paper.GROM_RIC_BASIS_SIZE}
}
#: Axis labels of the load parameter (the last snapshot parameter), by its name.
LOAD_LABEL = {"pressure_kpa": "luminal pressure (kPa)"}


def table1(scene_cfg: dict, param_names: list[str]) -> pd.DataFrame:
    """The parameter sets, one column per parameter (the snapshots' names, less the load)."""
    return pd.DataFrame(
        [
            {"parameter_set": k, **dict(zip(param_names, v, strict=True))}
            for k, v in scene_cfg["parameter_sets"].items()
        ]
    )


def _fold_summary(m: pd.DataFrame) -> pd.DataFrame:
    """Mean and spread over folds of every (method, variant, l, width, depth, split)."""
    keys = ["method", "variant", "basis_size", "width", "depth", "split", "error_kind"]
    g = m.groupby(keys, dropna=False)
    return g.agg(
        error=("error", "mean"),
        error_min=("error", "min"),
        error_max=("error", "max"),
        offline_s=("offline_s", "mean"),
        online_s=("online_s", "mean"),
        n_folds=("fold", "nunique"),
    ).reset_index()


#: The basis sizes of [GROM] Table 2: G-ROM and POD-ML.
PAPER_GROM_SIZES, PAPER_PODML_SIZES = (1, 11, 100), (11,)


def table2_configurations(scene_cfg: dict) -> tuple[list[int], list[tuple[int, int]], list[int]]:
    """The rows of Table 2 the config asks for: G-ROM basis sizes
    (``table2.grom_basis_sizes``), every network of ``ml.architectures``, and POD-ML basis
    sizes (``table2.podml_basis_sizes``); a null list takes the paper's sizes that fit
    below the configured maximum (and, for the G-ROM, that maximum)."""

    def sizes(configured, paper, limit, with_limit):
        if configured is not None:
            return sorted(int(l) for l in configured)
        fit = [l for l in paper if l <= limit]
        return sorted(set(fit) | {limit}) if with_limit or not fit else fit

    g, ml, t2 = scene_cfg["grom"], scene_cfg["ml"], scene_cfg["table2"]
    return (
        sizes(t2["grom_basis_sizes"], PAPER_GROM_SIZES, g["max_basis"], True),
        [(int(w), int(d)) for w, d in ml["architectures"]],
        sizes(t2["podml_basis_sizes"], PAPER_PODML_SIZES, ml["podml_max_basis"], False),
    )


def table2(
    m: pd.DataFrame,
    fom_cpu_s: float,
    n_snapshots: int,
    grom_load: str,
    configurations: tuple[list[int], list[tuple[int, int]], list[int]],
    paper_table2: dict | None = None,
) -> pd.DataFrame:
    """[GROM] Table 2: offline / online time and error per method, one row per configured
    G-ROM basis size, network and POD-ML basis size (:func:`table2_configurations`) that the
    metrics hold. With ``paper_table2``, the paper's numbers beside the rows whose
    configuration the paper reports (the paper's columns only if one does)."""
    s = _fold_summary(m[m["error_kind"] == "E_total"])
    published = paper_table2 or {}
    grom_sizes, architectures, podml_sizes = configurations
    rows = [
        {
            "method": "FEM",
            "configuration": "",
            "offline_s": fom_cpu_s,
            "online_s": fom_cpu_s / n_snapshots,
            "error_all": 0.0,
            "error_heldout": np.nan,
        }
    ]

    def add(method, config, sel):
        every, held = sel[sel.split == "all"], sel[sel.split == "heldout"]
        if not len(every):
            return  # not computed: fewer modes than the configured size
        r = every.iloc[0]
        rows.append(
            {
                "method": method,
                "configuration": config,
                "offline_s": r["offline_s"],
                "online_s": r["online_s"],
                "error_all": r["error"],
                "error_heldout": held["error"].iloc[0] if len(held) else np.nan,
            }
        )

    for l in grom_sizes:
        add(
            "G-ROM",
            f"l={l}",
            s[(s.method == "grom") & (s.variant == grom_load) & (s.basis_size == l)],
        )
    for w, d in architectures:
        add("ML", f"{w}x{d}", s[(s.method == "ml") & (s.width == w) & (s.depth == d)])
    for l in podml_sizes:
        add("POD-ML", f"l={l}", s[(s.method == "podml") & (s.basis_size == l)])
    t = pd.DataFrame(rows)
    matched = [published.get((r.method, r.configuration)) for r in t.itertuples()]
    if any(p is not None for p in matched[1:]):  # the paper reports one of our rows
        for k, column in enumerate(("paper_offline_s", "paper_online_s", "paper_error")):
            t[column] = [np.nan if p is None else p[k] for p in matched]
    return t


#: Legend of each reading of lambda_i in [GROM] eq. (5) (rom.pod.RIC_READINGS).
READING_LABEL = {"sigma2": r"$\lambda_i = \sigma_i^2$ (eq. 4)", "sigma": r"$\lambda_i = \sigma_i$"}


def fig6(
    energies: np.ndarray, ric_level: float, path, unit: str = "mm", paper_l: int | None = None
) -> None:
    """[GROM] Fig. 6: (a) ``1 - RIC(l)`` (eq. 5) under both readings of ``lambda_i``, each
    with the l that reaches ``ric_level`` and the paper's; (b) ``sigma_i^2`` and ``sigma_i``."""
    lam = energies[energies > 0]
    l = np.arange(1, lam.size + 1)
    fig, (a, b) = plt.subplots(1, 2, figsize=(10, 3.8), layout="constrained")
    a.axhline(1 - ric_level, color="k", ls=":", label=f"RIC = {ric_level}")
    for k, reading in enumerate(pod.RIC_READINGS):
        ric = pod.ric(lam, reading)
        a.semilogy(l, np.maximum(1 - ric, 1e-16), "o-", ms=3, color=f"C{k}")
        l_ric = pod.size_for_ric(lam, ric_level, reading)
        reached = f": l = {l_ric}" if l_ric is not None else ": not reached"
        a.plot([], [], "o-", ms=3, color=f"C{k}", label=READING_LABEL[reading] + reached)
        if l_ric is not None:
            a.axvline(l_ric, color=f"C{k}", ls="--")
    if paper_l:
        a.axvline(paper_l, color="gray", ls="-.", label=f"paper: l = {paper_l}")
    a.set_xlabel("basis size l")
    a.set_ylabel("1 - RIC (unexplained fraction)")
    a.legend(fontsize=8)
    b.semilogy(l, lam, "o-", ms=3, label=rf"$\sigma_i^2$ ({unit}$^2$)")
    b.semilogy(l, np.sqrt(lam), "s-", ms=3, label=rf"$\sigma_i$ ({unit})")
    b.set_xlabel("index i")
    b.set_ylabel(r"eigenvalue $\lambda_i$")
    b.legend(fontsize=8)
    for ax in (a, b):
        ax.grid(alpha=0.3)
    fig.suptitle("POD of the displacement snapshots ([GROM] Fig. 6), both readings of eq. (5)")
    save_figure(fig, path)


#: Labels of the solutions of grom/projections.csv (rombench.rom.grom.projection_errors).
SOLUTION_LABEL = {
    "galerkin": "G-ROM, Galerkin (eq. 8)",
    "petrov_galerkin": "Petrov-Galerkin, least residual",
    "orthogonal": "orthogonal projection (needs u)",
    "k_orthogonal": "K-orthogonal projection (needs u)",
}


def projections_table(p: pd.DataFrame, paper_table2: dict | None = None) -> pd.DataFrame:
    """grom/projections.csv (rombench.stages.grom.projection_totals) with the paper's G-ROM
    error (Table 2) beside the sizes it reports."""
    t = p.copy()
    if paper_table2:
        paper_grom = {int(c[2:]): v[2] for (m, c), v in paper_table2.items() if m == "G-ROM"}
        t["paper_grom_E"] = t["basis_size"].map(paper_grom)
    return t


def projections_figure(t: pd.DataFrame, path, paper_table2: dict | None = None) -> None:
    """E against l of every solution of :func:`projections_table`, in the Euclidean norm
    (left) and the energy norm (right); the paper's G-ROM errors (Table 2) on the left."""
    fig, axes = plt.subplots(1, 2, figsize=(11, 4), layout="constrained", sharex=True)
    styles = dict(zip(SOLUTION_LABEL, ("o-", "s-", "k--", "k:")))
    for (solution, variant), g in t.groupby(["solution", "variant"], sort=False):
        label = SOLUTION_LABEL[solution] + (f", {variant} load" if variant != "-" else "")
        for ax, column in zip(axes, ("E_euclidean", "E_energy")):
            ax.semilogy(g["basis_size"], g[column], styles[solution], ms=2, label=label)
    if paper_table2:
        for (method, conf), (_, _, err) in paper_table2.items():
            if method == "G-ROM":
                axes[0].plot(int(conf[2:]), err, "x", color="C3", ms=8)
        axes[0].plot([], [], "x", color="C3", ms=8, label="paper G-ROM (Table 2)")
    for ax, norm in zip(axes, ("Euclidean norm", "energy norm of (K + K^T) / 2")):
        ax.set_xlabel("basis size l")
        ax.set_ylabel(rf"$\mathcal{{E}}$, {norm}")
        ax.grid(alpha=0.3, which="both")
    axes[0].legend(fontsize=7)
    fig.suptitle("The G-ROM against the best its basis can do (all snapshots)")
    save_figure(fig, path)


def fig7(
    m: pd.DataFrame, grom_loads: list[str], path_a, path_b, paper_table2: dict | None = None
) -> None:
    s = _fold_summary(m[(m["error_kind"] == "E_total") & (m["split"] == "all")])
    fig, ax = plt.subplots(figsize=(6.5, 4.5))
    for load, mk in zip(grom_loads, ("o", "s")):
        g = s[(s.method == "grom") & (s.variant == load)].sort_values("basis_size")
        ax.loglog(g["online_s"], g["error"], mk + "-", ms=3, label=f"G-ROM ({load} load), l = 1..")
    g = s[s.method == "podml"].sort_values("basis_size")
    if len(g):
        ax.loglog(g["online_s"], g["error"], "^-", ms=3, label="POD-ML, l = 1..")
    g = s[s.method == "ml"]
    for _, r in g.iterrows():
        ax.errorbar(
            r["online_s"],
            r["error"],
            yerr=[[r["error"] - r["error_min"]], [r["error_max"] - r["error"]]],
            fmt="D",
            ms=5,
            capsize=2,
            label=f"ML {int(r['width'])}x{int(r['depth'])}",
        )
    if paper_table2:
        for (method, conf), (_, on, err) in paper_table2.items():
            if method != "FEM":
                ax.plot(on, err, "x", color="gray", ms=6)
        ax.plot([], [], "x", color="gray", label="paper Table 2")
    ax.set_xlabel("online CPU time per snapshot (s, 1 thread)")
    ax.set_ylabel(r"$\mathcal{E} = \sqrt{\sum_i e_i}$ (all snapshots)")
    ax.set_title("Error vs online cost ([GROM] Fig. 7a); ML: mean and fold range")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=7, ncol=2)
    save_figure(fig, path_a)
    fig, ax = plt.subplots(figsize=(5.5, 4))
    for load in grom_loads:
        g = s[(s.method == "grom") & (s.variant == load)].sort_values("basis_size")
        ax.semilogy(g["basis_size"], g["error"], "o-", ms=3, label=f"{load} load")
    ax.set_xlabel("basis size l")
    ax.set_ylabel(r"$\mathcal{E}_{G-ROM}$")
    ax.set_title("G-ROM error vs basis size ([GROM] Fig. 7b)")
    ax.grid(alpha=0.3, which="both")
    ax.legend()
    save_figure(fig, path_b)


def fig8(
    grom_e: pd.DataFrame,
    ml_e: pd.DataFrame,
    podml_e: pd.DataFrame,
    names: list[str],
    grom_load: str,
    path,
    load_label: str = LOAD_LABEL["pressure_kpa"],
) -> None:
    """Per-snapshot relative L2 error by load, one line per parameter set; ML: 128x2 (the
    paper's) if the study ran it, else its first network."""
    l = min(11, int(grom_e["basis_size"].max()))
    archs = list(dict.fromkeys(zip(ml_e.width, ml_e.depth)))
    w, d = (128, 2) if (128, 2) in archs or not archs else archs[0]  # the paper's, if run
    panels = [
        (
            f"G-ROM l = {l} ({grom_load})",
            grom_e[(grom_e.basis_size == l) & (grom_e.variant == grom_load)],
        ),
        (f"ML {w}x{d} (mean over folds)", ml_e[(ml_e.width == w) & (ml_e.depth == d)]),
        (
            f"POD-ML l = {min(11, int(podml_e['basis_size'].max()))} (mean over folds)",
            podml_e[podml_e.basis_size == min(11, int(podml_e["basis_size"].max()))],
        ),
    ]
    fig, axes = plt.subplots(1, 3, figsize=(13, 4), sharey=True, layout="constrained")
    for ax, (title, d) in zip(axes, panels):
        if len(d):
            d = d.assign(rel=np.sqrt(d["e"])).groupby(["run", "pressure_kpa"])["rel"].mean()
            for run, g in d.groupby(level=0):
                ax.semilogy(
                    g.index.get_level_values(1), g.to_numpy(), "o-", ms=2, label=names[int(run)]
                )
        else:
            ax.text(0.5, 0.5, "not in this study's config", ha="center", transform=ax.transAxes)
        ax.set_title(title)
        ax.set_xlabel(load_label)
        ax.grid(alpha=0.3, which="both")
    axes[0].set_ylabel(r"$\|u - u_{FOM}\| / \|u_{FOM}\|$")
    axes[0].legend(fontsize=7, ncol=2)
    fig.suptitle("Per-snapshot error by load and parameter set ([GROM] Fig. 8)")
    save_figure(fig, path)


def report(scene_cfg: dict, study: str, inputs: dict, outputs: dict) -> None:
    snaps = io.read_snapshots(inputs["snapshots"])
    basis, _ = io.read_arrays_h5(inputs["basis"])
    m = pd.concat([read_metrics(inputs["grom"]), read_metrics(inputs["ml"])], ignore_index=True)
    write_metrics(outputs["metrics"], m)
    loads = scene_cfg["grom"]["loads"]
    grom_load = "consistent" if "consistent" in loads else loads[0]
    fom_cpu = float(np.sum(snaps.extra["fom_cpu_s_per_run"]))
    published = PAPER.get(snaps.scene, {})
    load_name = snaps.param_names[-1]
    md1 = write_table(table1(scene_cfg, snaps.param_names[:-1]), outputs["table1"])
    t2 = table2(
        m,
        fom_cpu,
        snaps.n_snapshots,
        grom_load,
        table2_configurations(scene_cfg),
        published.get("table2"),
    )
    md2 = write_table(t2, outputs["table2"])
    fig6(
        basis["energies"],
        scene_cfg["pod"]["ric_level"],
        outputs["fig6"],
        snaps.units.get("displacement", ""),
        published.get("ric_basis_size"),
    )
    fig7(m, loads, outputs["fig7a"], outputs["fig7b"], published.get("table2"))
    tp = projections_table(pd.read_csv(inputs["grom_projections"]), published.get("table2"))
    io.atomic_write_text(outputs["projections"], tp.to_csv(index=False))
    projections_figure(tp, outputs["fig_projections"], published.get("table2"))
    grom_sizes = table2_configurations(scene_cfg)[0]
    md_p = markdown(
        tp[tp["basis_size"].isin(grom_sizes)].sort_values(["basis_size", "E_euclidean"])
    )
    io.atomic_write_text(Path(outputs["projections"]).with_suffix(".md"), md_p)
    names = list(scene_cfg["parameter_sets"])
    fig8(
        pd.read_csv(inputs["grom_errors"]),
        pd.read_csv(inputs["ml_errors"]),
        pd.read_csv(inputs["podml_errors"]),
        names,
        grom_load,
        outputs["fig8"],
        LOAD_LABEL.get(load_name, f"{load_name} ({snaps.units.get(load_name, '')})"),
    )
    l_ric = {
        r: pod.size_for_ric(basis["energies"], scene_cfg["pod"]["ric_level"], r)
        for r in pod.RIC_READINGS
    }
    paper_l = f" (paper: {published['ric_basis_size']})" if "ric_basis_size" in published else ""
    summary = (
        f"## {snaps.scene} ([GROM])\n\n"
        f"{snaps.n_snapshots} FOM snapshots, {snaps.fields['displacement'].shape[1]} dofs; "
        f"FOM CPU time {fom_cpu:.4g} s (1 thread per run). POD: RIC "
        f"{scene_cfg['pod']['ric_level']} reached at l = {l_ric['sigma2']} with "
        f"lambda_i = sigma_i^2 (eq. 4) and at l = {l_ric['sigma']} with lambda_i = sigma_i"
        f"{paper_l}.\n\n"
        f"### Table 1: parameter sets\n\n{md1}\n"
        f"### Table 2: offline / online CPU time and error (G-ROM with the {grom_load} load; "
        f"ML and POD-ML: mean over {scene_cfg['ml']['folds']} folds, error on all snapshots "
        f"as the paper, and on the held-out fold alone)\n\n{md2}\n"
        f"### The G-ROM beside the best its basis can do (`tables/grom_projections.csv`, "
        f"every l; figure `grom_projections.png`)\n\n{md_p}\n"
        f"Figures: `{snaps.scene}/figures/` (fig6, fig7a, fig7b, fig8, grom_projections"
        f"{', mesh_convergence' if snaps.scene == 'torn_spheroid' else ''}).\n"
    )
    io.atomic_write_text(outputs["summary"], summary)


#: Corner-node quads of the six faces of a VTK hexahedron (any order: 8, 20 or 27 nodes).
# ----------------------------------------------------------------------------- Fig. 2


def mesh_convergence(
    scene_cfg: dict, run_files: list[str | Path], out_csv: str | Path, figure: str | Path | None
):
    """Table (and figure) of [GROM] Fig. 2: |E_h - E_finest| / E_finest per mesh size."""
    from rombench.fom.scenes.torn_spheroid import mesh_convergence_config

    expected = config_hash(mesh_convergence_config(scene_cfg))
    rows = []
    for f in run_files:
        arrays, attrs = io.read_arrays_h5(f)
        if attrs.get("config_hash") != expected:
            raise ResultFileError(
                f"{f}: written for another config (config_hash "
                f"{attrs.get('config_hash')}, this config {expected}); rerun it"
            )
        rows.append({k: np.asarray(v).item() for k, v in arrays.items()})
    df = pd.DataFrame(rows).sort_values("h_mm", ascending=False)
    finest = df.loc[df["h_mm"].idxmin(), "energy"]
    df["rel_diff_pct"] = 100 * (df["energy"] - finest).abs() / abs(finest)
    df["paper_rel_diff_pct"] = [
        paper.GROM_MESH_CONVERGENCE_PCT.get(round(h, 3), np.nan) for h in df["h_mm"]
    ]
    mc = scene_cfg["mesh_convergence"]
    df["parameter_set"], df["pressure_kpa"] = mc["parameter_set"], mc["pressure_kpa"]
    df["config_hash"] = expected
    for c in ("n_cells", "n_nodes", "n_dofs", "n_free_dofs", "newton_iterations"):
        df[c] = df[c].astype(int)
    if not np.all(np.isfinite(df["energy"])):
        raise ValueError("mesh convergence: non-finite mesh energy")
    io.atomic_write_text(out_csv, df.to_csv(index=False))
    if figure is not None:
        mesh_convergence_figure(df, figure)
    return df


def mesh_convergence_figure(df, path: str | Path) -> None:
    """[GROM] Fig. 2: relative mesh-energy difference to the finest mesh against h."""
    fig, ax = plt.subplots(figsize=(5, 3.6))
    coarse = df[df["h_mm"] > df["h_mm"].min()]
    ax.plot(coarse["h_mm"], coarse["rel_diff_pct"], "o-", label="rombench (scikit-fem)")
    paper = df.dropna(subset=["paper_rel_diff_pct"])
    if len(paper):
        ax.plot(paper["h_mm"], paper["paper_rel_diff_pct"], "s--", label="paper (Abaqus)")
    ax.set_xlabel("element size h (mm)")
    ax.set_ylabel(r"$|E_h - E_{h_{min}}| / E_{h_{min}}$ (%)")
    first = df.iloc[0]
    ax.set_title(
        f"Mesh convergence, {first['parameter_set']} at {first['pressure_kpa']:g} kPa "
        f"(finest h = {df['h_mm'].min():g} mm)"
    )
    ax.invert_xaxis()
    ax.grid(alpha=0.3)
    ax.legend()
    save_figure(fig, path)


# ----------------------------------------------------------------------------- Fig. 9


HEX_CORNER_FACES = np.array(
    [[0, 3, 2, 1], [4, 5, 6, 7], [0, 1, 5, 4], [1, 2, 6, 5], [2, 3, 7, 6], [3, 0, 4, 7]]
)


def boundary_quads(cells: np.ndarray) -> np.ndarray:
    """Corner quads of the hexahedron faces that belong to one cell only (the surface)."""
    quads = cells[:, HEX_CORNER_FACES].reshape(-1, 4)
    _, inverse, counts = np.unique(
        np.sort(quads, axis=1), axis=0, return_inverse=True, return_counts=True
    )
    return quads[counts[inverse.ravel()] == 1]


def fig9(fields_h5, path) -> None:
    """[GROM] Fig. 9: nodal error on the deformed surface, one row per pressure."""
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    a, attrs = io.read_arrays_h5(fields_h5)
    quads = boundary_quads(a["cells"])
    methods = [
        ("grom", f"G-ROM l = {attrs['basis_size']}"),
        ("ml", f"ML {attrs['ml_architecture']}"),
        ("podml", f"POD-ML l = {attrs['basis_size']}"),
    ]
    azim = np.degrees(np.arctan2(a["view_point"][1], a["view_point"][0]))
    n_p = a["pressures_kpa"].size
    fig = plt.figure(figsize=(12, 4.2 * n_p), layout="constrained")
    for j, p in enumerate(a["pressures_kpa"]):
        x = a["points"] + a["displacement_fom"][j]
        vmax = max(float(a[f"nodal_error_{m}"][j].max()) for m, _ in methods)
        norm = Normalize(0.0, vmax)
        for c, (m, label) in enumerate(methods):
            ax = fig.add_subplot(n_p, 3, 3 * j + c + 1, projection="3d")
            face_err = a[f"nodal_error_{m}"][j][quads].mean(axis=1)
            poly = Poly3DCollection(
                x[quads], facecolors=plt.cm.viridis(norm(face_err)), edgecolors="k", linewidths=0.1
            )
            ax.add_collection3d(poly)
            lo, hi = x.min(axis=0), x.max(axis=0)
            ax.set(xlim=(lo[0], hi[0]), ylim=(lo[1], hi[1]), zlim=(lo[2], hi[2]))
            ax.set_box_aspect(hi - lo)
            ax.view_init(elev=15, azim=azim)
            ax.set_axis_off()
            fold = f", fold {int(a[f'{m}_fold'][j])} model" if m != "grom" else ""
            ax.set_title(f"({chr(ord('a') + 3 * j + c)}) {label}, {p:g} kPa{fold}", fontsize=9)
        fig.colorbar(
            plt.cm.ScalarMappable(norm=norm, cmap="viridis"),
            ax=fig.axes[-3:],
            shrink=0.7,
            label=r"$|u_n - u_{FOM,n}| \,/\, \|u_{FOM}\|$",
        )
    fig.suptitle(
        f"Nodal error on the deformed surface, {attrs['parameter_set']} ([GROM] Fig. 9); "
        "ML and POD-ML: the fold model that did not see the snapshot"
    )
    save_figure(fig, path)
