"""Figures of the study (matplotlib, Agg). Each reads tidy tables or stored fields only."""

from __future__ import annotations

import os
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt


def save_figure(fig, path: str | Path) -> None:
    """Write ``path`` (PNG) and a PDF beside it, atomically."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    for target in (path, path.with_suffix(".pdf")):
        tmp = target.with_name(f".{target.name}.tmp{target.suffix}")
        fig.savefig(tmp, dpi=150, bbox_inches="tight")
        os.replace(tmp, target)
    plt.close(fig)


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
