# The fluid-solid scenes of [NIROM]: one FOM job per simulation, then its figures.


rule fom_immersed_wall:
    output:
        paths.snapshots(RESULTS, "immersed_wall"),
    params:
        scene=immersed_wall_fom_params,
    threads: 1
    log:
        f"{RESULTS}/logs/fom_immersed_wall.log",
    benchmark:
        f"{RESULTS}/benchmarks/fom_immersed_wall.tsv"
    conda:
        "../envs/rombench.yaml"
    script:
        "../scripts/fom_immersed_wall.py"


if has_scene("immersed_wall"):

    figure_job(
        "figure_immersed_wall_fields", "fluid_fields",
        input={"snapshots": rules.fom_immersed_wall.output[0]},
        output={"png": f"{IW}/figures/fom_fields.png",
                "paraview": f"{IW}/paraview/fom_fields.pvd",
                "budget": f"{IW}/figures/energy_budget.png"},
        params={"times": scene_cfg("immersed_wall")["figure_times"],
                "title": "immersed_wall ([NIROM] case 1): FOM fields",
                "budget_title": "immersed_wall ([NIROM] case 1): FOM energy budget"},
        report_files={"png": ("fom_fields.rst", "immersed_wall", "FOM")})


rule fom_blasting_run:
    # one explosive pressure per job: the runs of case 2c run side by side
    output:
        f"{BL}/fom/runs/{{run}}.h5",
    params:
        scene=blasting_run_params,
        run=lambda wc: wc.run,
    threads: 1
    log:
        f"{RESULTS}/logs/fom_blasting_run_{{run}}.log",
    benchmark:
        f"{RESULTS}/benchmarks/fom_blasting_run_{{run}}.tsv"
    conda:
        "../envs/rombench.yaml"
    script:
        "../scripts/fom_blasting_run.py"


rule gather_blasting:
    input:
        unpack(lambda wc: {r: f"{BL}/fom/runs/{r}.h5" for r in blasting_runs()}),
    output:
        paths.snapshots(RESULTS, "blasting"),
    params:
        scene=blasting_fom_params,
    log:
        f"{RESULTS}/logs/gather_blasting.log",
    conda:
        "../envs/rombench.yaml"
    script:
        "../scripts/gather_blasting.py"


if has_scene("blasting"):

    figure_job(
        "figure_blasting_fields", "fluid_fields",
        input={"snapshots": rules.gather_blasting.output[0]},
        output={"png": f"{BL}/figures/fom_fields.png",
                "paraview": f"{BL}/paraview/fom_fields.pvd",
                "budget": f"{BL}/figures/energy_budget.png"},
        params={"times": scene_cfg("blasting")["figure_times"],
                "run": blasting_runs().index(scene_cfg("blasting")["figure_run"]),
                "title": (f"blasting ([NIROM] case 2), run {scene_cfg('blasting')['figure_run']}"
                          ": FOM fields (SI units)"),
                "budget_title": "blasting ([NIROM] case 2): FOM energy budget per run"},
        report_files={"png": ("fom_fields.rst", "blasting", "FOM")})


# The parametric immersed_wall family of the prediction study: one FOM job per run.
rule fom_immersed_wall_family_run:
    output:
        f"{IW}/family/runs/{{run}}.h5",
    params:
        scene=immersed_wall_family_params,
        run=lambda wc: wc.run,
    threads: 1
    log:
        f"{RESULTS}/logs/fom_immersed_wall_family_run_{{run}}.log",
    benchmark:
        f"{RESULTS}/benchmarks/fom_immersed_wall_family_run_{{run}}.tsv"
    conda:
        "../envs/rombench.yaml"
    script:
        "../scripts/fom_immersed_wall_family_run.py"


rule gather_immersed_wall_family:
    input:
        unpack(lambda wc: {r: f"{IW}/family/runs/{r}.h5" for r in family_runs()}),
    output:
        paths.family_snapshots(RESULTS),
    params:
        scene=immersed_wall_family_params,
    log:
        f"{RESULTS}/logs/gather_immersed_wall_family.log",
    conda:
        "../envs/rombench.yaml"
    script:
        "../scripts/gather_immersed_wall_family.py"
