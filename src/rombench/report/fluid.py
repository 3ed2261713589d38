"""Figures of the fluid-solid scenes ([NIROM]): FOM fields at the paper's times, energy budgets."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from rombench import io
from rombench.fom.gas.euler import speed
from rombench.report.plots import plt, save_figure


def _grid_fields(snaps: io.Snapshots, k: int) -> dict[str, np.ndarray]:
    ny, nx = (int(v) for v in snaps.extra["grid_shape"])
    return {
        "pressure": snaps.fields["pressure"][k].reshape(ny, nx),
        "density": snaps.fields["density"][k].reshape(ny, nx),
        "speed": speed(snaps.fields["velocity"][k]).reshape(ny, nx),
        "solid_fraction": snaps.fields["solid_fraction"][k].reshape(ny, nx),
    }


def grid_quads(centres: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Corner points and quads (VTK order) of the uniform grid whose cell centres are
    ``centres`` (n, 2): quad ``k`` is the cell of centre ``k``, so cell fields keep their
    snapshot order."""
    xs, ys = np.unique(centres[:, 0]), np.unique(centres[:, 1])
    if xs.size * ys.size != centres.shape[0]:
        raise ValueError(
            f"{centres.shape[0]} cell centres do not form a {xs.size} x {ys.size} grid"
        )
    hx, hy = (
        (xs[1] - xs[0]) / 2 if xs.size > 1 else 0.5,
        (ys[1] - ys[0]) / 2 if ys.size > 1 else 0.5,
    )
    cx, cy = np.r_[xs - hx, xs[-1] + hx], np.r_[ys - hy, ys[-1] + hy]
    corners = np.stack(np.meshgrid(cx, cy), -1).reshape(-1, 2)  # x fastest
    i, j = np.searchsorted(xs, centres[:, 0]), np.searchsorted(ys, centres[:, 1])
    n = cx.size
    quads = np.stack([j * n + i, j * n + i + 1, (j + 1) * n + i + 1, (j + 1) * n + i], 1)
    return corners, quads


def _vector3(velocity: np.ndarray) -> np.ndarray:
    """Node-major (2 n,) velocity rows as (n, 3) vectors, as ParaView's glyphs want them."""
    v = velocity.reshape(-1, 2)
    return np.column_stack([v, np.zeros(v.shape[0])])


def grid_extent(centres: np.ndarray) -> list[float]:
    """``[x0, x1, y0, y1]`` of the grid's outer cell faces (for ``imshow``)."""
    corners, _ = grid_quads(centres)
    return [corners[:, 0].min(), corners[:, 0].max(), corners[:, 1].min(), corners[:, 1].max()]


def write_paraview_series(
    out_pvd: str | Path, centres: np.ndarray, times, fields: list[dict[str, np.ndarray]]
) -> Path:
    """Cell fields on the fluid grid at ``times`` (one dict per time) as a ParaView time
    series: ``out_pvd`` and one VTU per time beside it (``<stem>_<k>.vtu``)."""
    out_pvd = Path(out_pvd)
    corners, quads = grid_quads(centres)
    files = [
        io.write_vtu(
            out_pvd.with_name(f"{out_pvd.stem}_{k}.vtu"), corners, quads, "quad", cell_data=f
        )
        for k, f in enumerate(fields)
    ]
    return io.write_pvd(out_pvd, times, files)


def fields_figure(
    snapshots_path: str | Path,
    times: list[float],
    path: str | Path,
    title: str,
    run: int = 0,
    paraview: str | Path | None = None,
) -> None:
    """Pressure, density, speed and solid fraction of run ``run`` at ``times`` (nearest
    snapshots), the solid's triangles drawn over the pressure; broken joints' cracks show
    as gaps. ``paraview``: the same fields (and the velocity) as a ParaView series (.pvd),
    and the solid's triangles at the same times beside it (``<stem>_solid.pvd``)."""
    snaps = io.read_snapshots(snapshots_path)
    rows = np.flatnonzero(snaps.run == run)
    if rows.size == 0:
        raise ValueError(f"{snapshots_path}: no snapshot of run {run}")
    x = snaps.mesh_points
    extent = grid_extent(x)
    picked = [int(rows[np.argmin(np.abs(snaps.time[rows] - t))]) for t in times]  # nearest
    names = [
        ("pressure", "pressure"),
        ("density", "density"),
        ("speed", "|velocity|"),
        ("solid_fraction", "solid volume fraction"),
    ]
    aspect = (extent[3] - extent[2]) / (extent[1] - extent[0])
    wide = aspect < 0.6  # a long box: one column per time; a square one: one row per time
    width = 6.5 if wide else 3.6
    shape = (len(names), len(times)) if wide else (len(times), len(names))
    height = 0.8 + shape[0] * (0.85 * width * aspect + 0.5)
    fig, axes = plt.subplots(
        *shape, figsize=(width * shape[1], height), squeeze=False, layout="constrained"
    )
    tri = snaps.extra["solid_triangles"]
    for r, k in enumerate(picked):
        f = _grid_fields(snaps, k)
        xs = snaps.extra["solid_x"][k].reshape(-1, 2)
        for c, (key, label) in enumerate(names):
            ax = axes[c, r] if wide else axes[r, c]
            im = ax.imshow(
                f[key], origin="lower", extent=extent, cmap="viridis", interpolation="nearest"
            )
            fig.colorbar(im, ax=ax, fraction=0.05, pad=0.02)
            if key == "pressure":
                ax.triplot(xs[:, 0], xs[:, 1], tri, color="w", lw=0.2)
                ax.set_xlim(extent[:2])  # fragments that left the box are not drawn
                ax.set_ylim(extent[2:])
            unit = snaps.units.get("velocity" if key == "speed" else key, "1")
            unit = "" if unit == "1" else f" ({unit})"
            ax.set_title(f"{label}{unit}, t = {snaps.time[k]:.4g}", fontsize=9)
            ax.set_xlabel("x")
            ax.set_ylabel("y")
    fig.suptitle(title)
    save_figure(fig, path)
    if paraview is not None:
        fields = [
            {
                **{key: v.ravel() for key, v in _grid_fields(snaps, k).items()},
                "velocity": _vector3(snaps.fields["velocity"][k]),
            }
            for k in picked
        ]
        write_paraview_series(paraview, x, snaps.time[picked], fields)
        solid = Path(paraview).with_name(f"{Path(paraview).stem}_solid.pvd")
        files = [
            io.write_vtu(
                solid.with_name(f"{solid.stem}_{j}.vtu"),
                snaps.extra["solid_x"][k].reshape(-1, 2),
                tri,
                "triangle",
            )
            for j, k in enumerate(picked)
        ]
        io.write_pvd(solid, snaps.time[picked], files)


def budget_figure(snapshots_path: str | Path, path: str | Path, title: str) -> None:
    """The energy budget of every run (rombench.fom.coupling.budget): each term over the
    run's initial energy against time (a fixed colour per term; the outflow terms are
    negative where gas came in), and their sum (1 when the run conserves energy); one
    panel per run."""
    from rombench.fom.coupling.budget import ENERGY_TERMS

    snaps = io.read_snapshots(snapshots_path)
    runs = np.unique(snaps.run)
    fig, axes = plt.subplots(
        1, runs.size, figsize=(3.6 * runs.size + 1.2, 3.4), squeeze=False, layout="constrained"
    )
    colours = dict(zip(ENERGY_TERMS, plt.get_cmap("tab20").colors))
    for ax, r in zip(axes[0], runs):
        rows = np.flatnonzero(snaps.run == r)
        terms = {t: snaps.extra[f"budget_energy_{t}"][rows] for t in ENERGY_TERMS}
        initial = sum(v[0] for v in terms.values())
        t = snaps.time[rows]
        for name, values in terms.items():
            if np.abs(values).max() > 1e-3 * abs(initial):
                ax.plot(t, values / initial, color=colours[name], lw=1.0, label=name)
        ax.plot(t, sum(terms.values()) / initial, "k-", lw=1.6, label="sum")
        ax.set_title(f"{snaps.param_names[0]} = {snaps.params[rows[0], 0]:.4g}", fontsize=9)
        ax.set_xlabel(f"time ({snaps.units.get('time', '1')})")
        ax.set_ylabel("energy / initial energy")
        ax.grid(alpha=0.3)
    handles = {h.get_label(): h for ax in axes[0] for h in ax.get_lines()}
    fig.legend(handles.values(), handles.keys(), fontsize=7, loc="outside right center")
    fig.suptitle(title)
    save_figure(fig, path)
