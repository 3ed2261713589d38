"""Full-order models: the static scenes of [GROM] (torn_spheroid, and the spring chain of
README "How to add a scene") and the fluid-solid scenes of [NIROM].

:data:`STATIC_SCENES` names the FOM module of each static scene. A module provides
``fom_config(scene_cfg)`` (the part of the config its snapshots depend on),
``build_from_config(scene_cfg, parameter_set, mesh=None)`` (a problem with ``free``, the
unconstrained dofs, and ``tangent_and_load(u, load) -> (K_free, f_ext_free)``); a stage
(its own, e.g. ``spring_chain.snapshots_stage``, or in :mod:`rombench.stages` for
torn_spheroid) writes ``snapshots.h5`` with parameters ending with the load. This module
imports nothing heavy: the workflow reads the registry while it parses.
"""

from __future__ import annotations

import importlib

STATIC_SCENES = {"torn_spheroid": "rombench.fom.torn_spheroid",
                 "spring_chain": "rombench.fom.spring_chain"}


def fom_module(scene: str):
    """The FOM module of a static scene."""
    if scene not in STATIC_SCENES:
        raise ValueError(f"unknown static scene {scene!r} (known: {sorted(STATIC_SCENES)})")
    return importlib.import_module(STATIC_SCENES[scene])
