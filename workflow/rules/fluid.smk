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
