"""The errors rombench raises on purpose, under one base class.

Each names what went wrong (a config key, a file, a shape, a NaN, a level); the CLI catches
:class:`RombenchError` and exits 2 with the message. Each also derives from the built-in
exception a caller would expect (``ValueError`` for bad input, ``RuntimeError`` for a solver
that did not finish, ``FloatingPointError`` for a state that left the physics).
"""

from __future__ import annotations

import numpy as np


class RombenchError(Exception):
    """Base of every error rombench raises on purpose."""


# ----------------------------------------------------------------------------- input


class ConfigError(RombenchError, ValueError):
    """A study configuration is invalid; the message names the key path(s)."""


class ResultFileError(RombenchError, ValueError):
    """A stored result (HDF5, CSV, VTU, checkpoint), or the arrays for one, is not valid."""


class SnapshotError(ResultFileError):
    """A snapshot file (the FOM -> methods contract, docs/design.md), or its arrays, is not
    valid."""


# ----------------------------------------------------------------------------- full-order models


class NonPhysicalStateError(RombenchError, ValueError):
    """A deformation gradient with det F <= 0 (or non-finite) reached the material."""


class ConvergenceError(RombenchError, RuntimeError):
    """Newton did not reach a load level even after all bisections; ``states`` and
    ``records`` are those of the levels reached before it."""

    def __init__(self, message: str, states=(), records=()) -> None:
        super().__init__(message)
        self.states, self.records = list(states), list(records)


class FlowStateError(RombenchError, FloatingPointError):
    """The flow reached a state with non-positive density or pressure, or a non-finite value."""


class SolidStateError(RombenchError, FloatingPointError):
    """The solid reached an inverted triangle or a non-finite value."""


class EnergyBudgetError(RombenchError, FloatingPointError):
    """A coupled run's energy grew past its configured multiple of the initial energy."""


# ----------------------------------------------------------------------------- reduced models


class RBFConditioningError(RombenchError, ValueError):
    """The RBF kernel matrix is too ill-conditioned to give trustworthy weights."""

    def __init__(self, message: str, condition_number: float, sigma: float) -> None:
        super().__init__(message)
        self.condition_number = condition_number
        self.sigma = sigma


class TooFewRunsError(RombenchError, ValueError):
    """A parametric model needs more training runs (distinct parameters) than it was given."""


class RolloutError(RombenchError, RuntimeError):
    """The online roll-out became non-finite or left the training range at ``level``."""

    #: the states up to the failing level (set by :meth:`rombench.rom.nirom.NIROM.rollout`)
    states: np.ndarray | None = None

    def __init__(self, message: str, level: int, variable: str | None = None) -> None:
        super().__init__(message)
        self.level = level
        self.variable = variable
