"""Full-order models: the static scenes of [GROM] (torn_spheroid, and the spring chain of
README "How to add a scene") and the fluid-solid scenes of [NIROM].

:data:`STATIC_SCENES` names the FOM module of each static scene. A module provides
``fom_config(scene_cfg)`` (the part of the config its snapshots depend on),
``build_from_config(scene_cfg, parameter_set, mesh=None)`` (a problem with ``free``, the
unconstrained dofs, and ``tangent_and_load(u, load) -> (K_free, f_ext_free)``),
``PARAM_NAMES`` (the snapshot parameters, ending with the load) and
``snapshots_stage(scene_cfg, out)`` or per-run stages writing ``snapshots.h5``. This module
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
