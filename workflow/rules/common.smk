# Helpers shared by the rules (the rule files hold rules only). Scenes and their outputs
# come from the config only.

from rombench.fom import STATIC_SCENES

IW = f"{RESULTS}/immersed_wall"
BL = f"{RESULTS}/blasting"
TS = f"{RESULTS}/torn_spheroid"
STAB = f"{RESULTS}/stability"
FLUID_SCENES = [s for s in ("immersed_wall", "blasting") if s in config["scenes"]]
STATIC = [s for s in config["scenes"] if s in STATIC_SCENES]  # the [GROM] methods' scenes


def scene_cfg(scene):
    return config["scenes"][scene]


def has_scene(scene):
    return scene in config["scenes"]


def static_params(*sections, scene=None):
    """A rule's params on a static scene (``scene``, else the {scene} wildcard): the FOM
    part of the scene config plus the named sections only, so that a setting of one stage
    (a figure, another method) does not rerun the others."""

    def params(wc=None):
        from rombench.fom import fom_module

        name = scene or wc.scene
        cfg = scene_cfg(name)
        return {**fom_module(name).fom_config(cfg), **{s: cfg[s] for s in sections}}

    return params


def fmt_h(h):
    """Mesh size as it appears in file names: 1.0 -> '1.0', 1.25 -> '1.25'."""
    return f"{float(h):g}" if float(h) != int(h) else f"{float(h):.1f}"


def all_outputs():
    out = []
    for scene in STATIC:
        base = f"{RESULTS}/{scene}"
        out.append(paths.snapshots(RESULTS, scene))
        if set(scene_cfg(scene)["methods"]) & {"grom", "ml", "podml"}:
            out += [paths.metrics(RESULTS, scene), paths.summary(RESULTS)]
        if "pod" in scene_cfg(scene)["methods"]:
            out.append(f"{base}/tables/comparison.csv")
    if has_scene("torn_spheroid"):
        out += [f"{TS}/fom/mesh_convergence.csv", f"{TS}/figures/mesh_convergence.png"]
        if set(scene_cfg("torn_spheroid")["methods"]) >= {"grom", "ml", "podml"}:
            out.append(f"{TS}/figures/fig9_nodal_error.png")
    for scene in FLUID_SCENES:
        base = f"{RESULTS}/{scene}"
        out += [paths.snapshots(RESULTS, scene), f"{base}/figures/fom_fields.png"]
        if "nirom" in scene_cfg(scene)["methods"]:
            out += [paths.summary_part(RESULTS, scene), paths.summary(RESULTS)]
        if "prediction" in scene_cfg(scene)["methods"]:
            out.append(prediction_outputs(scene)["table"])
    if config["stability"]["enabled"]:
        out.append(f"{RESULTS}/stability/table.csv")
    if headline_metrics():
        out += [paths.headline_table(RESULTS), paths.headline_figure(RESULTS)]
    if decision_inputs():
        out += [paths.decision_table(RESULTS), paths.decision_figure(RESULTS)]
    return out


def decision_inputs():
    """The selected tables the decision table reads (rombench.paths.decision_inputs)."""
    return paths.decision_inputs(RESULTS, config)


def headline_metrics():
    return paths.metrics_files(RESULTS, config)


def summary_parts():
    """The scenes' parts of summary.md, in the order of the config."""
    parts = []
    for scene in config["scenes"]:
        methods = set(scene_cfg(scene)["methods"])
        if methods & {"grom", "ml", "podml", "nirom"}:
            parts.append(paths.summary_part(RESULTS, scene))
        if scene in STATIC and "pod" in methods:
            parts.append(f"{RESULTS}/{scene}/comparison/summary_part.md")
        if scene in FLUID_SCENES and "prediction" in methods:
            parts.append(f"{RESULTS}/{scene}/tables/comparison.md")
    return parts


# ----------------------------------------------------------------------------- the fluid scenes


def immersed_wall_fom_params(wc=None):
    from rombench.stages.fluid import fluid_fom_config

    return fluid_fom_config(scene_cfg("immersed_wall"))


def immersed_wall_family_params(wc=None):
    """The FOM part of immersed_wall's config and its family (what a family run reads)."""
    from rombench.stages.fluid import family_config

    return family_config(scene_cfg("immersed_wall"))


def family_runs():
    from rombench.stages.fluid import family_names

    return family_names(scene_cfg("immersed_wall")) if has_scene("immersed_wall") else []


def blasting_runs():
    from rombench.stages.fluid import run_names

    return run_names(scene_cfg("blasting")) if has_scene("blasting") else []


def blasting_run_params(wc):
    from rombench.stages.fluid import blasting_run_config

    return blasting_run_config(scene_cfg("blasting"), wc.run)


def blasting_fom_params(wc=None):
    from rombench.stages.fluid import fluid_fom_config

    return fluid_fom_config(scene_cfg("blasting"))


# ----------------------------------------------------------------------------- [GROM] methods


def ml_fold_files(wc=None, scene=None):
    scene = scene or wc.scene
    ml = scene_cfg(scene)["ml"]
    return [f"{RESULTS}/{scene}/ml/{w}x{d}/fold{k}.h5"
            for w, d in ml["architectures"] for k in range(ml["folds"])]


def podml_fold_files(wc=None, scene=None):
    scene = scene or wc.scene
    return [f"{RESULTS}/{scene}/podml/fold{k}.h5" for k in range(scene_cfg(scene)["ml"]["folds"])]


def split_folds(cfg):
    """The number of folds of each comparison split (rombench.rom.splits)."""
    return {"kfold": cfg["ml"]["folds"], "leave_one_set_out": len(cfg["parameter_sets"]),
            "pressure_extrapolation": 1}


def split_network_folds(scene, split):
    """The network fold files of ``split`` that the comparison gathers (rule
    comparison_networks): every ``comparison.recipes`` recipe's ML (each
    ``comparison.ml_architectures`` network) and POD-ML folds, except the paper recipe on
    kfold, which is the Table 2 jobs (table2_files). ``comparison.networks: false`` turns
    them off."""
    cfg = scene_cfg(scene)
    c, methods = cfg["comparison"], cfg["methods"]
    if not c["networks"]:
        return []
    n = split_folds(cfg)[split]
    out = []
    for recipe in c["recipes"]:
        if split == "kfold" and recipe == "paper":
            continue
        base = f"{RESULTS}/{scene}/comparison/{split}/{recipe}"
        if "ml" in methods:
            out += [f"{base}/ml/{w}x{d}/fold{k}.h5" for w, d in c["ml_architectures"]
                    for k in range(n)]
        if "podml" in methods:
            out += [f"{base}/podml/fold{k}.h5" for k in range(n)]
    return out


def network_files(scene):
    """The networks' files the comparison report reads: the paper recipe's kfold networks
    as ml_gather wrote them (the Table 2 jobs: ml_errors, ml_metrics, podml_errors) and,
    per split with split networks, their gathered errors and costs (network_errors,
    network_costs)."""
    cfg = scene_cfg(scene)
    c, base = cfg["comparison"], f"{RESULTS}/{scene}"
    out = {}
    if "kfold" in c["splits"] and "paper" in c["recipes"] and {"ml", "podml"} <= set(cfg["methods"]):
        out |= {"ml_errors": f"{base}/ml/errors.csv", "ml_metrics": f"{base}/ml/metrics.csv",
                "podml_errors": f"{base}/podml/errors.csv"}
    splits = [s for s in c["splits"] if split_network_folds(scene, s)]
    if splits:
        out["network_errors"] = [f"{base}/comparison/{s}/networks_errors.csv" for s in splits]
        out["network_costs"] = [f"{base}/comparison/{s}/networks_costs.csv" for s in splits]
        out["network_selection"] = [
            f"{base}/comparison/{s}/networks_selection.csv" for s in splits
        ]
    return out


def galerkin_files(scene):
    """The nonlinear POD-Galerkin ROM's fold files the comparison reads: one errors and
    one costs CSV per fold of each ``comparison.galerkin.splits`` split, where the scene
    has that split."""
    cfg = scene_cfg(scene)
    c = cfg["comparison"]
    n = split_folds(cfg)
    base = f"{RESULTS}/{scene}/comparison"
    files = [f"{base}/{s}/galerkin/fold{k}" for s in c["splits"] if s in c["galerkin"]["splits"]
             for k in range(n[s])]
    return {"galerkin_errors": [f"{f}_errors.csv" for f in files],
            "galerkin_costs": [f"{f}_costs.csv" for f in files]} if files else {}


def nodal_error_cfg():
    return scene_cfg("torn_spheroid")["nodal_error"]


def nodal_error_vtus():
    return [f"{TS}/nodal_error/p{p:g}kPa.vtu" for p in nodal_error_cfg()["pressures_kpa"]]


def nodal_error_ml_files(wc=None):
    w, d = nodal_error_cfg()["ml_architecture"]
    folds = scene_cfg("torn_spheroid")["ml"]["folds"]
    return [f"{TS}/ml/{w}x{d}/fold{k}.h5" for k in range(folds)]


# ----------------------------------------------------------------------------- the NIROM


def nirom_params(scene, case=None):
    """The FOM part of the scene config, its nirom section (with only ``case``, if given)
    and what the figures need: a case's job does not rerun when another case changes."""

    def params(wc=None):
        from rombench.stages.fluid import fluid_fom_config

        cfg = scene_cfg(scene)
        nirom = dict(cfg["nirom"])
        if case is not None:
            nirom["cases"] = {case(wc): nirom["cases"][case(wc)]}
        keep = {k: cfg[k] for k in ("figure_times", "figure_run") if k in cfg}
        return {**fluid_fom_config(cfg), **keep, "nirom": nirom}

    return params


def prediction_params(scene):
    """What a prediction fold reads: the FOM config its snapshot file was made with (and
    immersed_wall's family), the nirom section (stride, the paper's sigma), prediction and
    the figure times (the fields a fold stores)."""
    from rombench.stages.fluid import snapshot_config

    cfg = scene_cfg(scene)
    return {**snapshot_config(scene, cfg), "nirom": cfg["nirom"], "prediction": cfg["prediction"],
            "figure_times": cfg["figure_times"]}


def prediction_files(scene):
    """(split, fold) -> the fold's CSV, every fold of prediction.splits."""
    from rombench.stages.fluid import fold_counts

    if "prediction" not in scene_cfg(scene)["methods"]:
        return {}
    counts = fold_counts(scene, scene_cfg(scene))
    return {(s, k): f"{RESULTS}/{scene}/prediction/{s}/fold{k}.csv"
            for s, n in counts.items() for k in range(n)}


def prediction_outputs(scene):
    base = f"{RESULTS}/{scene}"
    return {"table": f"{base}/tables/comparison.csv",
            "table_md": f"{base}/tables/comparison.md",
            "selected": paths.prediction_selected(RESULTS, scene),
            "selection": f"{base}/tables/prediction_selection.csv",
            "selection_md": f"{base}/tables/prediction_selection.md",
            "choices": f"{base}/tables/prediction_choices.csv",
            "fig_time": f"{base}/figures/prediction_error_time.png",
            "fig_modes": f"{base}/figures/prediction_error_modes.png",
            "fig_pareto": f"{base}/figures/prediction_pareto.png",
            "fig_nearest": f"{base}/figures/prediction_nearest_centre.png",
            "fig_fields": f"{base}/figures/prediction_fields.png"}


def nirom_cases(scene):
    return list(scene_cfg(scene)["nirom"]["cases"]) if "nirom" in scene_cfg(scene)["methods"] else []


def nirom_outputs(scene):
    base = f"{RESULTS}/{scene}"
    out = {
        "metrics": paths.metrics(RESULTS, scene),
        "fig_singular_values": f"{base}/figures/singular_values.png",
        "fig_rmse_correlation": f"{base}/figures/pressure_rmse_correlation.png",
        "table1": f"{base}/tables/table1_initial_error.csv",
        "table2": f"{base}/tables/table2_online_cost.csv",
        "table3": f"{base}/tables/table3_pod_cost_modes.csv",
        "table4": f"{base}/tables/table4_pod_cost_snapshots.csv",
        "status": f"{base}/tables/rollout_status.csv",
        "summary_part": paths.summary_part(RESULTS, scene),
    }
    for c in nirom_cases(scene):
        out[f"fig_fields_{c}"] = f"{base}/figures/nirom_fields_{c}.png"
        out[f"fig_speed_{c}"] = f"{base}/figures/nirom_speed_{c}.png"
        out[f"paraview_{c}"] = f"{base}/paraview/nirom_{c}.pvd"
    if scene_cfg(scene)["nirom"]["probe"] is not None:
        out["fig_probe"] = f"{base}/figures/probe_speed.png"
    return out


def nirom_report_files(scene):
    """Captions and report categories of the scene's NIROM figures and tables."""
    files = {
        "fig_singular_values": ("nirom_singular_values.rst", scene, "NIROM"),
        "fig_rmse_correlation": ("nirom_rmse_correlation.rst", scene, "NIROM"),
        "table1": ("nirom_table1.rst", scene, "NIROM tables"),
        "table2": ("nirom_table2.rst", scene, "NIROM tables"),
        "table3": ("nirom_table3.rst", scene, "NIROM tables"),
        "table4": ("nirom_table4.rst", scene, "NIROM tables"),
        "status": ("nirom_status.rst", scene, "NIROM tables"),
    }
    for c in nirom_cases(scene):
        files[f"fig_fields_{c}"] = ("nirom_fields.rst", scene, f"NIROM case {c}")
        files[f"fig_speed_{c}"] = ("nirom_speed.rst", scene, f"NIROM case {c}")
    if "fig_probe" in nirom_outputs(scene):
        files["fig_probe"] = ("nirom_probe.rst", scene, "NIROM")
    return files


# ----------------------------------------------------------------------------- stability


def stability_families():
    from rombench.stages.stability import families

    return families(config)


def stability_inputs(wc):
    """The snapshots a family reads: torn_spheroid's for ml and podml, immersed_wall's for
    nirom (torn_spheroid's own family solves its FOM)."""
    from rombench.stages.stability import FAMILY_SCENE, READS_SNAPSHOTS

    scene = FAMILY_SCENE[wc.family] if wc.family in READS_SNAPSHOTS else None
    return {scene: paths.snapshots(RESULTS, scene)} if scene else {}


def stability_params(wc):
    from rombench.stages.stability import family_config

    return family_config(wc.family, config)


# ----------------------------------------------------------------------------- figures
# Jobs that draw figures and tables from stored results only register here: each becomes
# an ordinary rule of the study (report.smk), and `snakemake figures` redraws them all.
FIGURE_JOBS = {}


def figure_job(name, draw, input, output, params=None, report_files=None, when=True,
               after=()):
    """Register the drawing job ``name`` if ``when`` (the study makes its outputs): the
    rule of that name (workflow/rules/report.smk makes one per job) and `snakemake figures`
    call ``rombench.report.draw.DRAW[draw](input, output, params)``.

    ``report_files``: output key -> (caption file under workflow/report/, category,
    subcategory) for Snakemake's HTML report (see ``reported``). ``after``: files the rule
    waits for without reading them."""
    if when:
        FIGURE_JOBS[name] = {"draw": draw, "input": input, "output": output,
                             "params": params or {}, "report": report_files or {},
                             "after": list(after),
                             "record": f"{RESULTS}/provenance/{name}.json"}


def reported(job):
    """The job's outputs, those named in its ``report`` marked for the HTML report."""
    out = dict(job["output"])
    for key, (caption, category, subcategory) in job["report"].items():
        out[key] = report(out[key], caption=f"../report/{caption}", category=category,
                          subcategory=subcategory)
    return out


def draw_all(jobs, log=()):
    """Every drawing job, summary.md and then provenance.csv last; those whose stored results are missing are
    skipped and named in the error at the end."""
    from rombench.report.draw import draw
    from rombench.util.logs import setup_logging

    setup_logging(log)
    missing = []
    for name in sorted(jobs, key=lambda n: (n == "provenance", n == "summary")):
        try:
            draw(jobs[name])
        except FileNotFoundError as exc:  # draw the others, then say what was missing
            missing.append(str(exc))
    if missing:
        raise FileNotFoundError("\n".join(missing))


def draw_job(name, log=()):
    from rombench.report.draw import draw
    from rombench.util.logs import setup_logging

    setup_logging(log)
    draw(FIGURE_JOBS[name])
