"""``python -m rombench``: run one stage of the study without Snakemake.

Each subcommand takes the study config file, validates it, and calls the same function
as the Snakemake rule of that stage, e.g.::

    python -m rombench fom-run config/smoke.yaml mu1 results/smoke/torn_spheroid/fom/runs/mu1.h5

Any :class:`rombench.errors.RombenchError` (a bad config key, a bad or missing input file,
a solver that failed) is printed, naming the problem, and the exit status is 2.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from rombench.config import load_and_validate
from rombench.errors import ConfigError, RombenchError
from rombench.fom import STATIC_SCENES
from rombench.util.logs import setup_logging


def _config_scene(path: str, scene: str = "torn_spheroid") -> dict:
    config = load_and_validate(path)
    if scene not in config["scenes"]:
        raise ConfigError(f"{path}: scenes.{scene} is not configured")
    return config["scenes"][scene]


def _pairs(items: list[str], what: str) -> dict[str, str]:
    """``NAME=FILE`` arguments as a dict."""
    if any("=" not in item for item in items):
        raise ConfigError(f"{what} {items}: give NAME=FILE items")
    return dict(item.split("=", 1) for item in items)


def _named(name: str, options: dict, where: str, what: str) -> str:
    """``name`` if it is a key of ``options`` (the config section ``where``), else a
    ConfigError naming it and the options."""
    if name not in options:
        raise ConfigError(f"{where} has no {what} {name!r} ({sorted(options)})")
    return name


# ----------------------------------------------------------------------------- handlers
# Each takes the parsed arguments; the heavy modules are imported where they are used, so
# that `--help` and `validate` stay quick.


def _validate(a) -> None:
    import yaml

    print(yaml.safe_dump(load_and_validate(a.config), sort_keys=False))


def _fom_run(a) -> None:
    from rombench.stages import torn_spheroid

    torn_spheroid.fom_torn_spheroid_run(_config_scene(a.config), a.parameter_set, a.out)


def _fom_gather(a) -> None:
    from rombench.stages import torn_spheroid

    torn_spheroid.fom_torn_spheroid_gather(_config_scene(a.config), _pairs(a.runs, "runs"), a.out)


def _mesh_convergence_run(a) -> None:
    from rombench.stages import torn_spheroid

    torn_spheroid.mesh_convergence_run(_config_scene(a.config), a.h, a.out)


def _mesh_convergence_gather(a) -> None:
    from rombench.report.grom import mesh_convergence

    mesh_convergence(_config_scene(a.config), a.runs, a.csv, a.figure)


def _fom_spring_chain(a) -> None:
    from rombench.stages.spring_chain import snapshots_stage

    snapshots_stage(_config_scene(a.config, "spring_chain"), a.out)


def _pod(a) -> None:
    from rombench.stages import grom

    grom.pod_stage(_config_scene(a.config, a.scene), a.snapshots, a.out)


def _grom(a) -> None:
    from rombench.stages import grom

    grom.grom_stage(
        _config_scene(a.config, a.scene),
        a.snapshots,
        a.basis,
        a.errors_csv,
        a.metrics_csv,
        a.projections,
    )


def _ml_fold(a) -> None:
    from rombench.stages import grom

    grom.ml_fold_stage(
        _config_scene(a.config, a.scene),
        a.snapshots,
        a.width,
        a.depth,
        a.fold,
        a.out,
        split=a.split,
        recipe=a.recipe,
    )


def _podml_fold(a) -> None:
    from rombench.stages import grom

    scene = _config_scene(a.config, a.scene)
    # a comparison fold trains the basis sizes it compares; a Table 2 fold every size
    sizes = (
        scene["comparison"]["basis_sizes"] if a.split != "kfold" or a.recipe != "paper" else None
    )
    grom.podml_fold_stage(
        scene, a.snapshots, a.fold, a.out, split=a.split, recipe=a.recipe, basis_sizes=sizes
    )


def _ml_gather(a) -> None:
    from rombench.stages import grom

    grom.ml_gather(
        _config_scene(a.config, a.scene),
        a.snapshots,
        a.ml,
        a.podml,
        a.errors_ml,
        a.errors_podml,
        a.metrics,
    )


def _comparison_baselines(a) -> None:
    from rombench.stages.comparison import baselines_stage

    scene = _config_scene(a.config, a.scene)
    baselines_stage(scene, a.snapshots, a.split, a.errors, a.costs, a.selection)


def _comparison_networks(a) -> None:
    from rombench.stages.comparison import networks_stage

    scene = _config_scene(a.config, a.scene)
    networks_stage(scene, a.snapshots, a.folds, a.errors, a.costs, a.selection)


def _comparison_galerkin(a) -> None:
    from rombench.stages.galerkin import galerkin_fold_stage

    scene = _config_scene(a.config, a.scene)
    galerkin_fold_stage(scene, a.snapshots, a.split, a.fold, a.errors, a.costs)


def _nodal_error(a) -> None:
    from rombench.report.grom import fig9
    from rombench.stages import grom

    grom.nodal_error_stage(
        _config_scene(a.config), a.snapshots, a.basis, a.ml, a.podml, a.fields_h5, a.vtu
    )
    fig9(a.fields_h5, a.figure)


def _fom_immersed_wall(a) -> None:
    from rombench.stages.fluid import fom_immersed_wall_run

    fom_immersed_wall_run(_config_scene(a.config, "immersed_wall"), a.out)


def _fom_family_run(a) -> None:
    from rombench.stages.fluid import fom_immersed_wall_family_run

    scene = _config_scene(a.config, "immersed_wall")
    run = _named(a.run, scene["family"] or {}, f"{a.config}: scenes.immersed_wall.family", "run")
    fom_immersed_wall_family_run(scene, run, a.out)


def _fom_family_gather(a) -> None:
    from rombench.stages.fluid import gather_immersed_wall_family

    scene = _config_scene(a.config, "immersed_wall")
    gather_immersed_wall_family(scene, _pairs(a.runs, "runs"), a.out)


def _prediction_fold(a) -> None:
    from rombench.stages.prediction import fold_stage

    fold_stage(a.scene, _config_scene(a.config, a.scene), a.snapshots, a.split, a.fold, a.out)


def _fom_blasting_run(a) -> None:
    from rombench.stages.fluid import fom_blasting_run

    scene = _config_scene(a.config, "blasting")
    run = _named(a.run, scene["runs"], f"{a.config}: scenes.blasting.runs", "run")
    fom_blasting_run(scene, run, a.out)


def _fom_blasting_gather(a) -> None:
    from rombench.stages.fluid import gather_blasting

    gather_blasting(_config_scene(a.config, "blasting"), _pairs(a.runs, "runs"), a.out)


def _nirom_case(a) -> None:
    from rombench.stages.nirom import case_stage

    scene = _config_scene(a.config, a.scene)
    case = _named(
        a.case, scene["nirom"]["cases"], f"{a.config}: scenes.{a.scene}.nirom.cases", "case"
    )
    case_stage(scene, a.snapshots, case, a.out)


def _nirom_pod(a) -> None:
    from rombench.stages.nirom import pod_stage

    pod_stage(_config_scene(a.config, a.scene), a.snapshots, a.out)


def _stability(a) -> None:
    from rombench.stages.stability import FAMILY_SCENE, READS_SNAPSHOTS, families, stability_stage

    cfg = load_and_validate(a.config)
    if a.family not in families(cfg):
        raise ConfigError(
            f"{a.config}: stability family {a.family!r} cannot run with this "
            f"config (it can run {families(cfg)})"
        )
    inputs = _pairs(a.snapshots, "--snapshots")
    need = FAMILY_SCENE[a.family] if a.family in READS_SNAPSHOTS else None
    if need is not None and need not in inputs:
        raise ConfigError(
            f"stability family {a.family!r} reads the {need} snapshots: give "
            f"--snapshots {need}=FILE"
        )
    stability_stage(a.family, cfg, inputs, a.out)


def _headline(a) -> None:
    from rombench import paths
    from rombench.report.headline import write_headline

    cfg = load_and_validate(a.config)
    results = paths.study(cfg["study"], a.results_root)
    md = write_headline(
        paths.metrics_files(results, cfg),
        paths.headline_table(results),
        paths.headline_figure(results),
    )
    print(md, end="")


def _decision(a) -> None:
    from rombench import paths
    from rombench.report.draw import decision

    cfg = load_and_validate(a.config)
    results = paths.study(cfg["study"], a.results_root)
    outputs = {"table": paths.decision_table(results), "png": paths.decision_figure(results)}
    decision(paths.decision_inputs(results, cfg), outputs, {})
    print(Path(outputs["table"]).with_suffix(".md").read_text(), end="")


def _provenance(a) -> None:
    from rombench import paths
    from rombench.io.provenance import staleness

    cfg = load_and_validate(a.config)
    rows = staleness(paths.study(cfg["study"], a.results_root), config=cfg)
    counts: dict[str, int] = {}
    for r in rows:
        counts[r["status"]] = counts.get(r["status"], 0) + 1
        if r["status"] != "current" or a.all:
            detail = f" ({r['detail']})" if r["detail"] else ""
            when = f"{r['started'][:10]} {r['commit']}" if r["kind"] == "compute" else "drawn"
            print(f"{r['status']:>12}  {r['job']}  {when}{detail}")
            if a.files and r["status"] != "current":
                print("".join(f"{'':>14}{f}\n" for f in r["outputs"]), end="")
    print(", ".join(f"{n} {k}" for k, n in sorted(counts.items())) or "no jobs")
    if a.strict and any(r["status"] != "current" for r in rows):
        raise SystemExit(1)


# ----------------------------------------------------------------------------- the stages


@dataclass(frozen=True)
class Stage:
    """A subcommand: its name, help, arguments in order (a name, or (name, argparse
    keywords)) after the config file, and the handler that runs it."""

    name: str
    help: str
    args: tuple
    run: Callable


FLUID_SCENE = ("scene", {"choices": ["immersed_wall", "blasting"]})
STATIC_SCENE = (
    "--scene",
    {
        "choices": sorted(STATIC_SCENES),
        "default": "torn_spheroid",
        "help": "the static scene (default torn_spheroid)",
    },
)
SPLIT = ("split", {"choices": ["kfold", "leave_one_set_out", "pressure_extrapolation"]})
NETWORK_SPLIT = (
    "--split",
    {
        "choices": ["kfold", "leave_one_set_out", "pressure_extrapolation"],
        "default": "kfold",
        "help": "the comparison split (default kfold, Table 2's folds)",
    },
)
RECIPE = (
    "--recipe",
    {
        "choices": ["paper", "converged"],
        "default": "paper",
        "help": "the training recipe (default paper, Table 2's)",
    },
)
STAGES = [
    Stage("validate", "validate a config file and print it with defaults", (), _validate),
    Stage(
        "fom-run", "torn_spheroid FOM: solve one parameter set", ("parameter_set", "out"), _fom_run
    ),
    Stage(
        "fom-gather",
        "torn_spheroid FOM: gather runs into snapshots.h5",
        ("out", ("runs", {"nargs": "+", "help": "NAME=FILE for every parameter set"})),
        _fom_gather,
    ),
    Stage(
        "mesh-convergence-run",
        "torn_spheroid: mesh energy at one h",
        (("h", {"type": float}), "out"),
        _mesh_convergence_run,
    ),
    Stage(
        "mesh-convergence-gather",
        "torn_spheroid: Fig. 2 table and figure",
        ("csv", "figure", ("runs", {"nargs": "+"})),
        _mesh_convergence_gather,
    ),
    Stage(
        "fom-spring-chain",
        "spring_chain (the toy scene): FOM snapshots",
        ("out",),
        _fom_spring_chain,
    ),
    Stage(
        "pod",
        "static scene: POD basis of the FOM snapshots",
        ("snapshots", "out", STATIC_SCENE),
        _pod,
    ),
    Stage(
        "grom",
        "static scene: linearized G-ROM for l = 1..max_basis",
        (
            "snapshots",
            "basis",
            "errors_csv",
            "metrics_csv",
            ("--projections", {"help": "also the Petrov-Galerkin and projection errors, here"}),
            STATIC_SCENE,
        ),
        _grom,
    ),
    Stage(
        "ml-fold",
        "static scene: train one ML network on one fold",
        (
            "snapshots",
            ("width", {"type": int}),
            ("depth", {"type": int}),
            ("fold", {"type": int}),
            "out",
            NETWORK_SPLIT,
            RECIPE,
            STATIC_SCENE,
        ),
        _ml_fold,
    ),
    Stage(
        "podml-fold",
        "static scene: POD-ML on one fold (Table 2: every basis size)",
        ("snapshots", ("fold", {"type": int}), "out", NETWORK_SPLIT, RECIPE, STATIC_SCENE),
        _podml_fold,
    ),
    Stage(
        "ml-gather",
        "static scene: Table 2's ML and POD-ML metrics and errors from their fold files",
        (
            "snapshots",
            "errors_ml",
            "errors_podml",
            "metrics",
            ("--ml", {"nargs": "+", "required": True, "help": "every ml-fold file"}),
            ("--podml", {"nargs": "+", "required": True, "help": "every podml-fold file"}),
            STATIC_SCENE,
        ),
        _ml_gather,
    ),
    Stage(
        "comparison-baselines",
        "static scene: every baseline of the comparison on one split, chosen in its folds",
        (SPLIT, "snapshots", "errors", "costs", "selection", STATIC_SCENE),
        _comparison_baselines,
    ),
    Stage(
        "comparison-networks",
        "static scene: the comparison's networks of one split from their fold files",
        (
            "snapshots",
            "errors",
            "costs",
            "selection",
            ("folds", {"nargs": "+", "help": "the split's ml-fold and podml-fold files"}),
            STATIC_SCENE,
        ),
        _comparison_networks,
    ),
    Stage(
        "comparison-galerkin",
        "static scene: the nonlinear POD-Galerkin ROM (and ECSW) on one fold of a split",
        (SPLIT, ("fold", {"type": int}), "snapshots", "errors", "costs", STATIC_SCENE),
        _comparison_galerkin,
    ),
    Stage(
        "nodal-error",
        "torn_spheroid: Fig. 9 fields, VTU files and figure",
        (
            "snapshots",
            "basis",
            "fields_h5",
            "figure",
            (
                "--ml",
                {"nargs": "+", "required": True, "help": "ML fold files of the shown network"},
            ),
            ("--podml", {"nargs": "+", "required": True, "help": "POD-ML fold files"}),
            ("--vtu", {"nargs": "+", "required": True, "help": "one VTU path per pressure"}),
        ),
        _nodal_error,
    ),
    Stage(
        "fom-immersed-wall",
        "immersed_wall ([NIROM] case 1): FOM snapshots",
        ("out",),
        _fom_immersed_wall,
    ),
    Stage(
        "fom-family-run",
        "immersed_wall: one run of the parametric family of the prediction study",
        (("run", {"help": "a name of scenes.immersed_wall.family"}), "out"),
        _fom_family_run,
    ),
    Stage(
        "fom-family-gather",
        "immersed_wall: gather the family's runs into family/snapshots.h5",
        ("out", ("runs", {"nargs": "+", "help": "NAME=FILE for every run"})),
        _fom_family_gather,
    ),
    Stage(
        "prediction-fold",
        "fluid scene: every prediction formulation on one fold, chosen in the fold",
        (
            FLUID_SCENE,
            ("split", {"choices": ["leave_one_run_out", "time_extrapolation", "nirom_case"]}),
            ("fold", {"type": int}),
            "snapshots",
            ("out", {"help": "the fold's HDF5; its .csv goes beside it"}),
        ),
        _prediction_fold,
    ),
    Stage(
        "fom-blasting-run",
        "blasting ([NIROM] case 2): one run's snapshots",
        (("run", {"help": "a name of scenes.blasting.runs"}), "out"),
        _fom_blasting_run,
    ),
    Stage(
        "fom-blasting-gather",
        "blasting: gather the runs into snapshots.h5",
        ("out", ("runs", {"nargs": "+", "help": "NAME=FILE for every run"})),
        _fom_blasting_gather,
    ),
    Stage(
        "nirom-case",
        "[NIROM]: one case (all its basis sizes) on a fluid scene",
        (
            FLUID_SCENE,
            ("case", {"help": "a name of scenes.SCENE.nirom.cases"}),
            "snapshots",
            ("out", {"help": "the case's HDF5; its .csv and _status.csv go beside it"}),
        ),
        _nirom_case,
    ),
    Stage(
        "nirom-pod",
        "[NIROM]: POD energies and costs on a fluid scene",
        (FLUID_SCENE, "snapshots", ("out", {"help": "singular_values.h5; its .csv beside it"})),
        _nirom_pod,
    ),
    Stage(
        "headline",
        "the headline table and Pareto plot from the scenes' stored metrics.csv",
        (("--results-root", {"default": "results", "help": "folder of the studies"}),),
        _headline,
    ),
    Stage(
        "decision",
        "which surrogate for which job: the decision table and figure from the selected tables",
        (("--results-root", {"default": "results", "help": "folder of the studies"}),),
        _decision,
    ),
    Stage(
        "provenance",
        "which jobs' results are stale: the code or config section they ran changed since",
        (
            ("--results-root", {"default": "results", "help": "folder of the studies"}),
            ("--strict", {"action": "store_true", "help": "exit 1 unless every job is current"}),
            ("--all", {"action": "store_true", "help": "list the current jobs too"}),
            ("--files", {"action": "store_true", "help": "name each job's result files"}),
        ),
        _provenance,
    ),
    Stage(
        "stability",
        "stability: measure one family of stiff cases",
        (
            ("family", {"help": "pod, ml, podml, torn_spheroid, nirom or fluid"}),
            ("out", {"help": "the family's CSV of measurements"}),
            (
                "--snapshots",
                {
                    "nargs": "*",
                    "default": [],
                    "metavar": "SCENE=FILE",
                    "help": "the snapshots a family reads: torn_spheroid=... (ml, "
                    "podml), immersed_wall=... (nirom)",
                },
            ),
        ),
        _stability,
    ),
]


EPILOG = (
    "Snakemake-only: the report jobs (every table and figure, summary.md, stage_times; "
    "`snakemake figures` redraws them), because each reads files the workflow names from "
    "the config (every fold of every split); their functions are in rombench.report.draw."
)


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="python -m rombench", description=__doc__.split("\n")[0], epilog=EPILOG
    )
    sub = p.add_subparsers(dest="stage", required=True, metavar="STAGE")
    for stage in STAGES:
        s = sub.add_parser(stage.name, help=stage.help)
        s.add_argument("config", help="the study config file (YAML)")
        for arg in stage.args:
            name, kwargs = (arg, {}) if isinstance(arg, str) else arg
            s.add_argument(name, **kwargs)
        s.set_defaults(handler=stage.run)
    return p


def main(argv: list[str] | None = None) -> int:
    args = parser().parse_args(argv)
    setup_logging()
    try:
        args.handler(args)
    except RombenchError as exc:  # bad config, input file or solve: named, exit 2
        print(f"error: {exc}", file=sys.stderr)
        return 2
    return 0
