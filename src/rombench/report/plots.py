"""matplotlib for the report (the Agg backend, no screen) and the one way figures are saved."""

from __future__ import annotations

from pathlib import Path

import matplotlib

from rombench.io.files import atomic_target

matplotlib.use("Agg")
import matplotlib.pyplot as plt

#: Fixed metadata, so that redrawing unchanged results writes the same bytes (no
#: creation date in the PDF, no version string in either).
METADATA = {"png": {"Software": None}, "pdf": {"CreationDate": None, "Producer": None}}


def save_figure(fig, path: str | Path) -> None:
    """Write ``path`` (PNG) and a PDF beside it, each atomically (io.files.atomic_target),
    with fixed metadata (:data:`METADATA`)."""
    path = Path(path)
    try:
        for target in (path, path.with_suffix(".pdf")):
            fmt = target.suffix[1:]
            with atomic_target(target) as tmp:
                fig.savefig(tmp, dpi=150, bbox_inches="tight", format=fmt, metadata=METADATA[fmt])
    finally:
        plt.close(fig)


def figure_legend(fig, axes, ncol: int | None = None) -> None:
    """One legend below the panels of ``fig`` with each label of ``axes`` once (``ncol``:
    columns, default every label on one row), pushed down by its number of rows."""
    legend = {}
    for ax in axes:
        for handle, label in zip(*ax.get_legend_handles_labels()):
            legend.setdefault(label, handle)
    ncol = ncol or max(len(legend), 1)
    rows = -(-len(legend) // ncol)
    fig.legend(
        legend.values(),
        legend.keys(),
        loc="lower center",
        ncol=ncol,
        fontsize=7,
        bbox_to_anchor=(0.5, -0.035 * rows),
    )
