"""Progress bars for long loops: tqdm on a terminal, silent under CI or in a log file."""

from __future__ import annotations

import os

from tqdm.auto import tqdm


def progress(total: int, desc: str, unit: str = "it", initial: int = 0):
    """A tqdm bar, disabled when ``CI`` is set or stderr is not a terminal."""
    disable = True if os.environ.get("CI") else None  # None: tqdm disables off a TTY
    return tqdm(total=total, desc=desc, unit=unit, disable=disable, leave=False, initial=initial)
