"""matplotlib for the report (the Agg backend, no screen) and the one way figures are saved."""

from __future__ import annotations

from pathlib import Path

import matplotlib

from rombench.io.files import atomic_target

matplotlib.use("Agg")
import matplotlib.pyplot as plt


def save_figure(fig, path: str | Path) -> None:
    """Write ``path`` (PNG) and a PDF beside it, each atomically (io.files.atomic_target)."""
    path = Path(path)
    try:
        for target in (path, path.with_suffix(".pdf")):
            with atomic_target(target) as tmp:
                fig.savefig(tmp, dpi=150, bbox_inches="tight", format=target.suffix[1:])
    finally:
        plt.close(fig)
