# The [NIROM] study on the fluid scenes: POD energies and costs, one job per case, report.

FLUID_SCENES = [s for s in ("immersed_wall", "blasting") if has_scene(s)]


def nirom_params(scene, case=None):
    """The FOM part of the scene config, its nirom section (with only ``case``, if given)
    and what the figures need: a case's job does not rerun when another case changes."""

    def params(wc=None):
        from rombench.stages_fluid import fluid_fom_config

        cfg = scene_cfg(scene)
        nirom = dict(cfg["nirom"])
        if case is not None:
            nirom["cases"] = {case(wc): nirom["cases"][case(wc)]}
        keep = {k: cfg[k] for k in ("figure_times", "figure_run") if k in cfg}
        return {**fluid_fom_config(cfg), **keep, "nirom": nirom}

    return params


def nirom_cases(scene):
    return list(scene_cfg(scene)["nirom"]["cases"]) if "nirom" in scene_cfg(scene)["methods"] else []


def nirom_outputs(scene):
    base = f"{RESULTS}/{scene}"
    out = {
        "metrics": f"{base}/metrics.csv",
        "fig_singular_values": f"{base}/figures/singular_values.png",
        "fig_rmse_correlation": f"{base}/figures/pressure_rmse_correlation.png",
        "table1": f"{base}/tables/table1_initial_error.csv",
        "table2": f"{base}/tables/table2_online_cost.csv",
        "table3": f"{base}/tables/table3_pod_cost_modes.csv",
        "table4": f"{base}/tables/table4_pod_cost_snapshots.csv",
        "status": f"{base}/tables/rollout_status.csv",
        "summary_part": f"{base}/summary_part.md",
    }
    for c in nirom_cases(scene):
        out[f"fig_fields_{c}"] = f"{base}/figures/nirom_fields_{c}.png"
        out[f"fig_speed_{c}"] = f"{base}/figures/nirom_speed_{c}.png"
    if scene_cfg(scene)["nirom"]["probe"] is not None:
        out["fig_probe"] = f"{base}/figures/probe_speed.png"
    return out


for _scene in FLUID_SCENES:

    rule:
        name:
            f"nirom_pod_{_scene}"
        input:
            f"{RESULTS}/{_scene}/fom/snapshots.h5",
        output:
            h5=f"{RESULTS}/{_scene}/pod/singular_values.h5",
            csv=f"{RESULTS}/{_scene}/pod/singular_values.csv",
        params:
            scene=nirom_params(_scene),
        threads: 1
        resources:
            mem_mb=8000,
        log:
            f"{RESULTS}/logs/nirom_pod_{_scene}.log",
        benchmark:
            f"{RESULTS}/benchmarks/nirom_pod_{_scene}.tsv"
        script:
            "../scripts/nirom_pod.py"

    rule:
        name:
            f"nirom_case_{_scene}"
        input:
            f"{RESULTS}/{_scene}/fom/snapshots.h5",
        output:
            h5=f"{RESULTS}/{_scene}/nirom/{{case}}.h5",
            csv=f"{RESULTS}/{_scene}/nirom/{{case}}.csv",
            status=f"{RESULTS}/{_scene}/nirom/{{case}}_status.csv",
        params:
            scene=nirom_params(_scene, case=lambda wc: wc.case),
            case=lambda wc: wc.case,
        threads: 1
        resources:
            mem_mb=12000,
        log:
            f"{RESULTS}/logs/nirom_case_{_scene}_{{case}}.log",
        benchmark:
            f"{RESULTS}/benchmarks/nirom_case_{_scene}_{{case}}.tsv"
        script:
            "../scripts/nirom_case.py"

    rule:
        name:
            f"report_nirom_{_scene}"
        input:
            snapshots=f"{RESULTS}/{_scene}/fom/snapshots.h5",
            pod=f"{RESULTS}/{_scene}/pod/singular_values.h5",
            **{f"case_{c}": f"{RESULTS}/{_scene}/nirom/{c}.h5" for c in nirom_cases(_scene)},
        output:
            **nirom_outputs(_scene),
        params:
            scene=nirom_params(_scene),
            name=_scene,
        log:
            f"{RESULTS}/logs/report_nirom_{_scene}.log",
        script:
            "../scripts/report_nirom.py"
