# The fluid-solid scenes of [NIROM]: one FOM job per simulation, then its figures.

IW = f"{RESULTS}/immersed_wall"


def immersed_wall_fom_params(wc=None):
    from rombench.stages_fluid import fluid_fom_config

    return fluid_fom_config(scene_cfg("immersed_wall"))


rule fom_immersed_wall:
    output:
        f"{IW}/fom/snapshots.h5",
    params:
        scene=immersed_wall_fom_params,
    threads: 1
    resources:
        mem_mb=2000,
        runtime=30,
    log:
        f"{RESULTS}/logs/fom_immersed_wall.log",
    benchmark:
        f"{RESULTS}/benchmarks/fom_immersed_wall.tsv"
    script:
        "../scripts/fom_immersed_wall.py"


rule figure_immersed_wall_fields:
    input:
        f"{IW}/fom/snapshots.h5",
    output:
        f"{IW}/figures/fom_fields.png",
    params:
        times=lambda wc: scene_cfg("immersed_wall")["figure_times"],
        title="immersed_wall ([NIROM] case 1): FOM fields",
    log:
        f"{RESULTS}/logs/figure_immersed_wall_fields.log",
    script:
        "../scripts/figure_fluid_fields.py"


BL = f"{RESULTS}/blasting"


def blasting_runs():
    from rombench.stages_fluid import run_names

    return run_names(scene_cfg("blasting")) if has_scene("blasting") else []


def blasting_run_params(wc):
    from rombench.stages_fluid import blasting_run_config

    return blasting_run_config(scene_cfg("blasting"), wc.run)


def blasting_fom_params(wc=None):
    from rombench.stages_fluid import fluid_fom_config

    return fluid_fom_config(scene_cfg("blasting"))


rule fom_blasting_run:
    # one explosive pressure per job: the runs of case 2c run side by side
    output:
        f"{BL}/fom/runs/{{run}}.h5",
    params:
        scene=blasting_run_params,
        run=lambda wc: wc.run,
    threads: 1
    resources:
        mem_mb=6000,
        runtime=600,
    log:
        f"{RESULTS}/logs/fom_blasting_run_{{run}}.log",
    benchmark:
        f"{RESULTS}/benchmarks/fom_blasting_run_{{run}}.tsv"
    script:
        "../scripts/fom_blasting_run.py"


rule gather_blasting:
    input:
        unpack(lambda wc: {r: f"{BL}/fom/runs/{r}.h5" for r in blasting_runs()}),
    output:
        f"{BL}/fom/snapshots.h5",
    params:
        scene=blasting_fom_params,
    resources:
        mem_mb=8000,
    log:
        f"{RESULTS}/logs/gather_blasting.log",
    script:
        "../scripts/gather_blasting.py"


rule figure_blasting_fields:
    input:
        f"{BL}/fom/snapshots.h5",
    output:
        f"{BL}/figures/fom_fields.png",
    params:
        times=lambda wc: scene_cfg("blasting")["figure_times"],
        run=lambda wc: blasting_runs().index(scene_cfg("blasting")["figure_run"]),
        title=lambda wc: (f"blasting ([NIROM] case 2), run {scene_cfg('blasting')['figure_run']}"
                          ": FOM fields (SI units)"),
    log:
        f"{RESULTS}/logs/figure_blasting_fields.log",
    script:
        "../scripts/figure_fluid_fields.py"
