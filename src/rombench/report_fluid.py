"""Figures of the fluid-solid scenes ([NIROM]): FOM fields at the paper's times."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from rombench import io
from rombench.plots import plt, save_figure
from rombench.stages_fluid import speed


def _grid_fields(snaps: io.Snapshots, k: int) -> dict[str, np.ndarray]:
    ny, nx = (int(v) for v in snaps.extra["grid_shape"])
    return {"pressure": snaps.fields["pressure"][k].reshape(ny, nx),
            "density": snaps.fields["density"][k].reshape(ny, nx),
            "speed": speed(snaps.fields["velocity"][k]).reshape(ny, nx),
            "solid_fraction": snaps.fields["solid_fraction"][k].reshape(ny, nx)}


def fields_figure(snapshots_path: str | Path, times: list[float], path: str | Path,
                  title: str, run: int = 0) -> None:
    """Pressure, density, speed and solid fraction of run ``run`` at ``times`` (nearest
    snapshots), the solid's triangles drawn over the pressure; broken joints' cracks show
    as gaps."""
    snaps = io.read_snapshots(snapshots_path)
    rows = np.flatnonzero(snaps.run == run)
    if rows.size == 0:
        raise ValueError(f"{snapshots_path}: no snapshot of run {run}")
    x = snaps.mesh_points
    extent = [x[:, 0].min(), x[:, 0].max(), x[:, 1].min(), x[:, 1].max()]
    dx = np.diff(np.unique(x[:, 0]))[0] / 2
    dy = np.diff(np.unique(x[:, 1]))[0] / 2
    extent = [extent[0] - dx, extent[1] + dx, extent[2] - dy, extent[3] + dy]
    names = [("pressure", "pressure"), ("density", "density"), ("speed", "|velocity|"),
             ("solid_fraction", "solid volume fraction")]
    aspect = (extent[3] - extent[2]) / (extent[1] - extent[0])
    wide = aspect < 0.6  # a long box: one column per time; a square one: one row per time
    width = 6.5 if wide else 3.6
    shape = (len(names), len(times)) if wide else (len(times), len(names))
    height = 0.8 + shape[0] * (0.85 * width * aspect + 0.5)
    fig, axes = plt.subplots(*shape, figsize=(width * shape[1], height), squeeze=False,
                             layout="constrained")
    tri = snaps.extra["solid_triangles"]
    for r, t in enumerate(times):
        k = int(rows[np.argmin(np.abs(snaps.time[rows] - t))])
        f = _grid_fields(snaps, k)
        xs = snaps.extra["solid_x"][k].reshape(-1, 2)
        for c, (key, label) in enumerate(names):
            ax = axes[c, r] if wide else axes[r, c]
            im = ax.imshow(f[key], origin="lower", extent=extent, cmap="viridis",
                           interpolation="nearest")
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
