"""The stability stage: each family of :mod:`rombench.stages.stiff_cases` measured into its
own table (one job each) under results/{study}/stability/; the verdict table and the
figures drawn from them are :mod:`rombench.report.stability`'s."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd

from rombench import io
from rombench.config import validate_config
from rombench.errors import ConfigError
from rombench.io.tables import VERDICT_COLUMNS
from rombench.stages.fluid import read_fluid_snapshots
from rombench.util.progress import progress


def blasting_closed_box(fluid_cfg: dict):
    """``ratio -> problem``: the blasting geometry, walls all round, on a small grid."""
    from rombench.fom.scenes import blasting as bl

    def build(ratio: float):
        scene = {
            "methods": ["pod"],
            "grid": {"nx": fluid_cfg["grid"], "ny": fluid_cfg["grid"]},
            "rock": {"n_around": fluid_cfg["n_around"], "n_radial": fluid_cfg["n_radial"]},
            "boundaries": {k: "wall" for k in ("left", "right", "bottom", "top")},
            "runs": {"base": ratio * 101325.0 / 1e6},
            "training_runs": [],
            "test_runs": [],
            "figure_times": [fluid_cfg["t_end"]],
            "time": {"t_end": fluid_cfg["t_end"], "output_interval": fluid_cfg["t_end"]},
        }
        cfg = validate_config({"study": "s", "scenes": {"blasting": scene}})["scenes"]["blasting"]
        return bl.build_from_config(cfg, "base")

    return build


#: The stiff variants of the torn_spheroid FOM, by config name (stability.torn_spheroid.variants).
VARIANTS = (
    "baseline",
    "k1x10",
    "k2x2",
    "kappa0",
    "D0005",
    "D0005_relaxed",
    "reduced_quadrature",
    "D0005_reduced_quadrature",
    "pressures_doubled",
    "fine_mesh",
)


def torn_spheroid_variants(ts: dict, s: dict) -> dict[str, tuple[dict, list, float]]:
    """Case label -> (scene config, pressures, h) of the variants named in ``s["variants"]``
    (all of :data:`VARIANTS` if null)."""

    def changed(cfg: dict, section: str, **values) -> dict:
        return {**cfg, section: {**cfg[section], **values}}

    p = list(ts["pressures_kpa"] if s["pressures_kpa"] is None else s["pressures_kpa"])
    h, m = s["h_mm"], ts["material"]
    incompressible = changed(ts, "material", D_per_mpa=0.0005)
    reduced = 3  # scikit-fem intorder 3: 2 x 2 x 2 Gauss points (Abaqus C3D20R)
    every = {
        "baseline": ("baseline", ts, p, h),
        "k1x10": ("k1 x 10", changed(ts, "material", k1_mpa=10 * m["k1_mpa"]), p, h),
        "k2x2": ("k2 x 2", changed(ts, "material", k2=2 * m["k2"]), p, h),
        "kappa0": ("aligned fibres (kappa = 0)", changed(ts, "material", kappa=0.0), p, h),
        "D0005": ("near-incompressible (D = 0.0005)", incompressible, p, h),
        "D0005_relaxed": (
            f"near-incompressible, rtol {s['relaxed_rtol']:g}",
            changed(incompressible, "newton", rtol=s["relaxed_rtol"]),
            p,
            h,
        ),
        "reduced_quadrature": (
            "reduced quadrature (2 x 2 x 2)",
            changed(ts, "mesh", intorder=reduced),
            p,
            h,
        ),
        "D0005_reduced_quadrature": (
            "near-incompressible, reduced quadrature",
            changed(incompressible, "mesh", intorder=reduced),
            p,
            h,
        ),
        "pressures_doubled": (
            f"pressures to {2 * p[-1]:g} kPa",
            ts,
            p + [p[-1] * (1 + j / 3) for j in (1, 2, 3)],
            h,
        ),
        "fine_mesh": (f"fine mesh (h = {s['h_fine_mm']:g} mm)", ts, p, s["h_fine_mm"]),
    }
    return {every[k][0]: every[k][1:] for k in (s["variants"] or VARIANTS)}


def memorisation_runs(scene: str, scene_cfg: dict, m: dict) -> tuple[dict, dict]:
    """The trajectories (every ``nirom.stride``-th output) of the memorisation family:
    the base run and, per change in ``m["perturbations"]``, the FOM started with the
    driver's pressure and density times ``1 + change`` (immersed_wall: the left state;
    blasting: the borehole's pressure at its temperature, on ``m["blasting"]``'s grid and
    window). Returns ``(base, {change: trajectory})``."""
    from rombench.fom.coupling import fluid_solid as fs
    from rombench.fom.scenes import blasting as bl
    from rombench.fom.scenes import immersed_wall as iw
    from rombench.stages.fluid import blasting_run_config, fluid_fom_config, snapshot_fields

    if scene == "immersed_wall":
        cfg = fluid_fom_config(scene_cfg)

        def build(factor):
            high = cfg["initial"]["high"]
            changed = {k: factor * high[k] for k in ("pressure", "density")}
            return iw.build_from_config(
                {**cfg, "initial": {**cfg["initial"], "high": {**high, **changed}}}
            )
    elif scene == "blasting":
        run, b = m["blasting_run"], m["blasting"]
        cfg = blasting_run_config(scene_cfg, run)
        cfg["grid"] = {**cfg["grid"], "nx": b["grid"], "ny": b["grid"]}
        cfg["rock"] = {**cfg["rock"], "n_around": b["n_around"], "n_radial": b["n_radial"]}
        cfg["time"] = {**cfg["time"], "t_end": b["t_end"]}

        def build(factor):
            return bl.build_from_config({**cfg, "runs": {run: factor * cfg["runs"][run]}}, run)
    else:
        raise ConfigError(f"stability.memorisation.scenes: no memorisation for {scene!r}")
    stride = scene_cfg["nirom"]["stride"]

    def solve(factor):
        fields = snapshot_fields(fs.simulate(build(factor)))[0]
        return {v: a[::stride] for v, a in fields.items()}

    changes = sorted(m["perturbations"])
    with progress(total=len(changes) + 1, desc=f"memorisation {scene}", unit="run") as bar:
        base = solve(1.0)
        bar.update()
        perturbed = {}
        for change in changes:
            perturbed[change] = solve(1.0 + change)
            bar.update()
    return base, perturbed


#: The families of the stage, each its own job.
FAMILIES = ("pod", "ml", "podml", "torn_spheroid", "nirom", "fluid", "memorisation")
#: The scene each family needs (its snapshots or its FOM); the others need none.
FAMILY_SCENE = {
    "ml": "torn_spheroid",
    "podml": "torn_spheroid",
    "torn_spheroid": "torn_spheroid",
    "nirom": "immersed_wall",
}
#: The families that read a scene's snapshots (torn_spheroid's family solves its own FOM).
READS_SNAPSHOTS = ("ml", "podml", "nirom")


def families(cfg: dict) -> list[str]:
    """The families the config can run: ml, podml and torn_spheroid need that scene, nirom
    the immersed_wall scene, memorisation one of its ``scenes``."""
    out = [f for f in FAMILIES if FAMILY_SCENE.get(f, None) in (None, *cfg["scenes"])]
    return [f for f in out if f != "memorisation" or memorisation_scenes(cfg)]


def memorisation_scenes(cfg: dict) -> list[str]:
    """The scenes of ``stability.memorisation.scenes`` that the config has."""
    return [s for s in cfg["stability"]["memorisation"]["scenes"] if s in cfg["scenes"]]


def family_config(family: str, cfg: dict) -> dict:
    """The part of the (validated) config that ``family`` reads: its stability section
    (podml shares ml's) and the FOM part of the scene it needs, with the scene settings it
    uses. A job's params, so that a change elsewhere does not rerun it."""
    section = "ml" if family == "podml" else family
    settings = dict(cfg["stability"][section])
    if family == "ml":
        settings.pop("podml_basis_size")  # read by podml only
    out = {"stability": {section: settings}, "scenes": {}}
    scene = FAMILY_SCENE.get(family)
    if scene == "torn_spheroid":
        from rombench.fom.scenes.torn_spheroid import fom_config

        ts = cfg["scenes"][scene]
        keep = {"ml": {k: ts["ml"][k] for k in ("folds", "seed")}} if section == "ml" else {}
        out["scenes"][scene] = {**fom_config(ts), **keep}
    elif family == "memorisation":
        from rombench.stages.fluid import fluid_fom_config

        for name in memorisation_scenes(cfg):
            sc = cfg["scenes"][name]
            keep = {k: sc[k] for k in ("nirom", "prediction")}
            out["scenes"][name] = {**fluid_fom_config(sc), **keep}
    elif scene == "immersed_wall":
        from rombench.stages.fluid import fluid_fom_config

        iw = cfg["scenes"][scene]
        out["scenes"][scene] = {**fluid_fom_config(iw), "nirom": iw["nirom"]}
    return out


def measure(family: str, cfg: dict, inputs: dict) -> list[dict]:
    """The rows of one family; ``inputs``: the snapshot files it reads
    (``torn_spheroid`` for ml and podml, ``immersed_wall`` for nirom). ml and podml share
    the config section ``stability.ml``."""
    from rombench.rom import splits
    from rombench.stages import stiff_cases as st
    from rombench.stages.nirom import trajectory

    s = cfg["stability"]
    if family == "pod":
        return st.pod_spectrum(s["pod"]["n_values"], s["pod"]["n_snapshots"], s["pod"]["decades"])
    if family in ("ml", "podml"):
        from rombench.stages.grom import read_fom

        ts = cfg["scenes"]["torn_spheroid"]
        snaps = read_fom(inputs["torn_spheroid"], ts)
        heldout = splits.kfold_indices(snaps.n_snapshots, ts["ml"]["folds"], ts["ml"]["seed"])[0]
        return st.ml_variants(
            snaps.params,
            snaps.fields["displacement"],
            heldout,
            s["ml"]["architectures"],
            s["ml"]["epochs"],
            s["ml"]["seeds"],
            s["ml"]["podml_basis_size"] if family == "podml" else None,
        )
    if family == "torn_spheroid":
        ts, t = cfg["scenes"]["torn_spheroid"], s["torn_spheroid"]
        names = list(ts["parameter_sets"])
        names = [t["parameter_set"]] + [n for n in names if n != t["parameter_set"]]
        sets = names[: t["snapshot_sets"]] if t["snapshot_sets"] else names
        variants = torn_spheroid_variants(ts, t)
        rows = []
        with progress(total=len(variants), desc="stiff variants", unit="case") as bar:
            for name, (c, p, h) in variants.items():
                rows += st.torn_spheroid_case(
                    c, name, sets, p, h, t["basis_sizes"], t["galerkin_tau"]
                )
                bar.update()
        return rows
    if family == "nirom":
        scene = cfg["scenes"]["immersed_wall"]
        case = scene["nirom"]["cases"][s["nirom"]["case"]]
        truth = trajectory(read_fluid_snapshots(inputs["immersed_wall"], scene), scene, "base")
        rows = st.rbf_shape_sweep(
            truth,
            case["centering"],
            s["nirom"]["modes"],
            s["nirom"]["factors"],
            s["nirom"]["ridges"],
            scene["nirom"]["scaling"],
        )
        return rows + [
            st.long_rollout(
                truth,
                case["centering"],
                s["nirom"]["modes"],
                scene["nirom"]["sigma"],
                scene["nirom"]["scaling"],
            )
        ]
    if family == "memorisation":
        from rombench.stages.prediction import memorisation_rows

        m, rows = s["memorisation"], []
        for name in memorisation_scenes(cfg):
            scene = cfg["scenes"][name]
            base, perturbed = memorisation_runs(name, scene, m)
            rows += memorisation_rows(name, scene, base, perturbed, m["formulations"], m["modes"])
        return rows
    if family == "fluid":
        return st.pressure_ratios(
            blasting_closed_box(s["fluid"]), s["fluid"]["ratios"], s["fluid"]["t_end"]
        )
    raise ConfigError(f"stability: unknown family {family!r} (one of {', '.join(FAMILIES)})")


def stability_stage(family: str, cfg: dict, inputs: dict, out_csv: str) -> None:
    """Measure one family; every measured column of every case into ``out_csv``."""
    table = pd.DataFrame(measure(family, cfg, inputs))
    if table.empty or not np.all(table.verdict.isin(["stable", "degraded", "fails"])):
        raise ValueError(f"stability {family}: no rows, or a row without a verdict")
    for column in ("newton_iterations", "substeps"):  # lists, stored as JSON
        if column in table:
            table[column] = [json.dumps(v) if isinstance(v, list) else v for v in table[column]]
    table = table[VERDICT_COLUMNS + [c for c in table.columns if c not in VERDICT_COLUMNS]]
    io.atomic_write_text(out_csv, table.to_csv(index=False))
