"""Tables of the study: a CSV for machines and a Markdown twin for the README and summary."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from rombench import io


def markdown(df: pd.DataFrame) -> str:
    """A pipe table; floats to 4 significant digits, NaN as an en dash."""
    cols = list(df.columns)
    lines = ["| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
    for _, row in df.iterrows():
        cells = []
        for v in row:
            if isinstance(v, float):
                cells.append("–" if np.isnan(v) else f"{v:.4g}")
            else:
                cells.append(str(v))
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def write_table(df: pd.DataFrame, csv_path: str | Path) -> str:
    """Write ``csv_path`` and the ``.md`` beside it (atomically); return the Markdown."""
    csv_path = Path(csv_path)
    io.atomic_write_text(csv_path, df.to_csv(index=False))
    md = markdown(df)
    io.atomic_write_text(csv_path.with_suffix(".md"), md)
    return md
