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
