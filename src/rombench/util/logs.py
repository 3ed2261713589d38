"""Logging set-up for a stage: to stderr and to the stage's own log file."""

from __future__ import annotations

import logging
from pathlib import Path


def setup_logging(log_files=()) -> None:
    """Log at INFO to stderr and to each file in ``log_files`` (one file per rule)."""
    handlers: list[logging.Handler] = [logging.StreamHandler()]
    for f in log_files:
        Path(f).parent.mkdir(parents=True, exist_ok=True)
        handlers.append(logging.FileHandler(str(f), mode="w"))
    logging.basicConfig(
        level=logging.INFO,
        format="%(asctime)s %(name)s %(levelname)s %(message)s",
        handlers=handlers,
        force=True,
    )
    logging.getLogger("matplotlib").setLevel(logging.WARNING)  # font substitution notes
