"""``python -m rombench``: run one stage of the study without Snakemake.

Each subcommand takes the study config file, validates it, and calls the same function
as the Snakemake rule of that stage, e.g.::

    python -m rombench fom-run config/smoke.yaml mu1 results/smoke/torn_spheroid/fom/runs/mu1.h5
"""

from __future__ import annotations

import argparse
import sys

from rombench import io, stages, study_grom
from rombench.config import ConfigError, load_and_validate
from rombench.fom import STATIC_SCENES
from rombench.logs import setup_logging


def _scene(path: str, scene: str = "torn_spheroid") -> dict:
    config = load_and_validate(path)
    if scene not in config["scenes"]:
        raise ConfigError(f"{path}: scenes.{scene} is not configured")
    return config["scenes"][scene]


#: Every stage: name, help, its arguments in order (a name, or (name, argparse keywords)).
#: Every stage takes the config file first.
FLUID_SCENE = ("scene", {"choices": ["immersed_wall", "blasting"]})
STATIC_SCENE = ("--scene", {"choices": sorted(STATIC_SCENES), "default": "torn_spheroid",
                            "help": "the static scene (default torn_spheroid)"})
STAGES = [
    ("validate", "validate a config file and print it with defaults", ["config"]),
    ("fom-run", "torn_spheroid FOM: solve one parameter set", ["config", "parameter_set", "out"]),
    ("fom-gather", "torn_spheroid FOM: gather runs into snapshots.h5",
     ["config", "out", ("runs", {"nargs": "+", "help": "NAME=FILE for every parameter set"})]),
    ("mesh-convergence-run", "torn_spheroid: mesh energy at one h",
     ["config", ("h", {"type": float}), "out"]),
    ("mesh-convergence-gather", "torn_spheroid: Fig. 2 table and figure",
     ["config", "csv", "figure", ("runs", {"nargs": "+"})]),
    ("fom-spring-chain", "spring_chain (the toy scene): FOM snapshots", ["config", "out"]),
    ("pod", "static scene: POD basis of the FOM snapshots",
     ["config", "snapshots", "out", STATIC_SCENE]),
    ("grom", "static scene: linearized G-ROM for l = 1..max_basis",
     ["config", "snapshots", "basis", "errors_csv", "metrics_csv", STATIC_SCENE]),
    ("ml-fold", "static scene: train one ML network on one fold",
     ["config", "snapshots", ("width", {"type": int}), ("depth", {"type": int}),
      ("fold", {"type": int}), "out", STATIC_SCENE]),
    ("podml-fold", "static scene: POD-ML, all basis sizes, one fold",
     ["config", "snapshots", ("fold", {"type": int}), "out", STATIC_SCENE]),
    ("nodal-error", "torn_spheroid: Fig. 9 fields, VTU files and figure",
     ["config", "snapshots", "basis", "fields_h5", "figure",
      ("--ml", {"nargs": "+", "required": True, "help": "ML fold files of the shown network"}),
      ("--podml", {"nargs": "+", "required": True, "help": "POD-ML fold files"}),
      ("--vtu", {"nargs": "+", "required": True, "help": "one VTU path per pressure"})]),
    ("fom-immersed-wall", "immersed_wall ([NIROM] case 1): FOM snapshots", ["config", "out"]),
    ("fom-blasting-run", "blasting ([NIROM] case 2): one run's snapshots",
     ["config", ("run", {"help": "a name of scenes.blasting.runs"}), "out"]),
    ("fom-blasting-gather", "blasting: gather the runs into snapshots.h5",
     ["config", "out", ("runs", {"nargs": "+", "help": "NAME=FILE for every run"})]),
    ("nirom-case", "[NIROM]: one case (all its basis sizes) on a fluid scene",
     ["config", FLUID_SCENE, ("case", {"help": "a name of scenes.SCENE.nirom.cases"}), "snapshots",
      ("out", {"help": "the case's HDF5; its .csv and _status.csv go beside it"})]),
    ("nirom-pod", "[NIROM]: POD energies and costs on a fluid scene",
     ["config", FLUID_SCENE, "snapshots",
      ("out", {"help": "singular_values.h5; its .csv goes beside it"})]),
    ("stability", "stability: measure one family of stiff cases",
     ["config", ("family", {"help": "pod, ml, podml, torn_spheroid, nirom or fluid"}),
      ("out", {"help": "the family's CSV of measurements"}),
      ("--snapshots", {"nargs": "*", "default": [], "metavar": "SCENE=FILE",
                       "help": "the snapshots a family reads: torn_spheroid=... (ml, podml), "
                               "immersed_wall=... (nirom)"})]),
]


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m rombench", description=__doc__.split("\n")[0])
    sub = parser.add_subparsers(dest="stage", required=True, metavar="STAGE")
    for name, help_, args in STAGES:
        p = sub.add_parser(name, help=help_)
        for arg in args:
            arg_name, kwargs = (arg, {}) if isinstance(arg, str) else arg
            p.add_argument(arg_name, **kwargs)

    args = parser.parse_args(argv)
    setup_logging()
    try:
        if args.stage == "validate":
            import yaml

            print(yaml.safe_dump(load_and_validate(args.config), sort_keys=False))
        elif args.stage == "fom-run":
            stages.fom_torn_spheroid_run(_scene(args.config), args.parameter_set, args.out)
        elif args.stage == "fom-gather":
            runs = dict(item.split("=", 1) for item in args.runs)
            stages.fom_torn_spheroid_gather(_scene(args.config), runs, args.out)
        elif args.stage == "mesh-convergence-run":
            stages.mesh_convergence_run(_scene(args.config), args.h, args.out)
        elif args.stage == "mesh-convergence-gather":
            stages.mesh_convergence_gather(_scene(args.config), args.runs, args.csv, args.figure)
        elif args.stage == "fom-spring-chain":
            from rombench.fom.spring_chain import snapshots_stage

            snapshots_stage(_scene(args.config, "spring_chain"), args.out)
        elif args.stage == "pod":
            study_grom.pod_stage(_scene(args.config, args.scene), args.snapshots, args.out)
        elif args.stage == "grom":
            study_grom.grom_stage(_scene(args.config, args.scene), args.snapshots, args.basis,
                                  args.errors_csv, args.metrics_csv)
        elif args.stage == "ml-fold":
            study_grom.ml_fold_stage(_scene(args.config, args.scene), args.snapshots, args.width,
                                     args.depth, args.fold, args.out)
        elif args.stage == "podml-fold":
            study_grom.podml_fold_stage(_scene(args.config, args.scene), args.snapshots,
                                        args.fold, args.out)
        elif args.stage == "nodal-error":
            from rombench.report_grom import fig9

            study_grom.nodal_error_stage(_scene(args.config), args.snapshots, args.basis,
                                         args.ml, args.podml, args.fields_h5, args.vtu)
            fig9(args.fields_h5, args.figure)
        elif args.stage == "fom-immersed-wall":
            from rombench.stages_fluid import fom_immersed_wall_run

            fom_immersed_wall_run(_scene(args.config, "immersed_wall"), args.out)
        elif args.stage == "fom-blasting-run":
            from rombench.stages_fluid import fom_blasting_run

            scene = _scene(args.config, "blasting")
            if args.run not in scene["runs"]:
                raise ConfigError(f"{args.config}: scenes.blasting.runs has no run {args.run!r} "
                                  f"({sorted(scene['runs'])})")
            fom_blasting_run(scene, args.run, args.out)
        elif args.stage == "fom-blasting-gather":
            from rombench.stages_fluid import gather_blasting

            runs = dict(item.split("=", 1) for item in args.runs)
            gather_blasting(_scene(args.config, "blasting"), runs, args.out)
        elif args.stage == "nirom-case":
            from rombench.study_nirom import case_stage

            scene = _scene(args.config, args.scene)
            if args.case not in scene["nirom"]["cases"]:
                raise ConfigError(f"{args.config}: scenes.{args.scene}.nirom.cases has no "
                                  f"case {args.case!r} ({sorted(scene['nirom']['cases'])})")
            case_stage(scene, args.snapshots, args.case, args.out)
        elif args.stage == "nirom-pod":
            from rombench.study_nirom import pod_stage

            pod_stage(_scene(args.config, args.scene), args.snapshots, args.out)
        elif args.stage == "stability":
            from rombench.study_stability import (
                FAMILY_SCENE,
                READS_SNAPSHOTS,
                families,
                stability_stage,
            )

            cfg = load_and_validate(args.config)
            if args.family not in families(cfg):
                raise ConfigError(f"{args.config}: stability family {args.family!r} cannot run "
                                  f"with this config (it can run {families(cfg)})")
            if any("=" not in item for item in args.snapshots):
                raise ConfigError(f"--snapshots {args.snapshots}: give SCENE=FILE items")
            inputs = dict(item.split("=", 1) for item in args.snapshots)
            need = FAMILY_SCENE[args.family] if args.family in READS_SNAPSHOTS else None
            if need is not None and need not in inputs:
                raise ConfigError(f"stability family {args.family!r} reads the {need} "
                                  f"snapshots: give --snapshots {need}=FILE")
            stability_stage(args.family, cfg, inputs, args.out)
    except (ConfigError, io.SnapshotError) as exc:  # bad config or input file: named, exit 2
        print(f"error: {exc}", file=sys.stderr)
        return 2
    return 0
