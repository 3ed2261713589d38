"""Full-order models: the solid (:mod:`~rombench.fom.solid`), the gas
(:mod:`~rombench.fom.gas`), the fracturing rock (:mod:`~rombench.fom.fdem`), gas and solid
coupled (:mod:`~rombench.fom.coupling`), and the study's scenes built from them
(:mod:`~rombench.fom.scenes`).

:data:`STATIC_SCENES` names the module of each static scene of [GROM]; each module is a
:class:`StaticScene`, which is all the G-ROM, ML and POD-ML stages and the figures need
(docs/extending.md adds one). This module imports nothing heavy: the workflow reads the
registry while it parses.
"""

from __future__ import annotations

import importlib
from typing import Any, Protocol, runtime_checkable

from rombench.errors import ConfigError

STATIC_SCENES = {
    "torn_spheroid": "rombench.fom.scenes.torn_spheroid",
    "spring_chain": "rombench.fom.scenes.spring_chain",
}


@runtime_checkable
class StaticProblem(Protocol):
    """One parameter set of a static scene, as the G-ROM sees it."""

    free: Any  # the unconstrained dofs (int array); K and f live on them
    mesh: Any  # points, cells, cell_type (the snapshots' mesh; shared by the parameter sets)

    def tangent_and_load(self, u: Any, load: float) -> tuple[Any, Any]:
        """``(K_free, f_ext_free)`` at displacement ``u`` (all dofs) and ``load``: the
        tangent stiffness and external load of [GROM] eq. (8) (sparse matrix, array)."""


@runtime_checkable
class StaticScene(Protocol):
    """What a static scene module provides (torn_spheroid, spring_chain)."""

    #: the names of a snapshot's parameters, the load last (snapshots.h5 /params)
    PARAM_NAMES: list[str]

    def fom_config(self, cfg: dict) -> dict:
        """The part of the scene config its snapshots depend on (hashed into them)."""

    def build_from_config(self, cfg: dict, parameter_set: str, mesh: Any = None) -> StaticProblem:
        """The problem of one parameter set of ``cfg["parameter_sets"]``."""

    def view_point(self, problem: StaticProblem) -> Any:
        """The point the nodal-error figure ([GROM] Fig. 9) looks at."""


def fom_module(scene: str) -> StaticScene:
    """The module of a static scene."""
    if scene not in STATIC_SCENES:
        raise ConfigError(f"unknown static scene {scene!r} (known: {sorted(STATIC_SCENES)})")
    return importlib.import_module(STATIC_SCENES[scene])
