# The torn_spheroid FOM of [GROM]: one job per parameter set (or mesh size), gathered
# afterwards.


fom_params = static_params(scene="torn_spheroid")
mesh_convergence_params = static_params("mesh_convergence", scene="torn_spheroid")


wildcard_constraints:
    pset=r"mu[0-9]+",
    h=r"[0-9]+(\.[0-9]+)?",


rule fom_torn_spheroid_run:
    output:
        f"{TS}/fom/runs/{{pset}}.h5",
    params:
        scene=fom_params,
    threads: 1
    log:
        f"{RESULTS}/logs/fom_torn_spheroid_run/{{pset}}.log",
    benchmark:
        f"{RESULTS}/benchmarks/fom_torn_spheroid_run/{{pset}}.tsv"
    conda:
        "../envs/rombench.yaml"
    script:
        "../scripts/fom_torn_spheroid_run.py"


rule fom_torn_spheroid_gather:
    input:
        runs=lambda wc: expand(
            f"{TS}/fom/runs/{{pset}}.h5", pset=list(scene_cfg("torn_spheroid")["parameter_sets"])
        ),
    output:
        paths.snapshots(RESULTS, "torn_spheroid"),
    params:
        scene=fom_params,
        names=lambda wc: list(scene_cfg("torn_spheroid")["parameter_sets"]),
    threads: 1
    log:
        f"{RESULTS}/logs/fom_torn_spheroid_gather.log",
    conda:
        "../envs/rombench.yaml"
    script:
        "../scripts/fom_torn_spheroid_gather.py"


rule mesh_convergence_run:
    output:
        f"{TS}/fom/mesh_convergence/h{{h}}.h5",
    params:
        scene=mesh_convergence_params,
    threads: 1
    log:
        f"{RESULTS}/logs/mesh_convergence_run/h{{h}}.log",
    benchmark:
        f"{RESULTS}/benchmarks/mesh_convergence_run/h{{h}}.tsv"
    conda:
        "../envs/rombench.yaml"
    script:
        "../scripts/mesh_convergence_run.py"


figure_job(
    "mesh_convergence_gather", "mesh_convergence",
    input={"runs": [f"{TS}/fom/mesh_convergence/h{fmt_h(h)}.h5"
                    for h in scene_cfg("torn_spheroid")["mesh_convergence"]["h_mm"]]},
    output={"csv": f"{TS}/fom/mesh_convergence.csv",
            "png": f"{TS}/figures/mesh_convergence.png"},
    params={"scene": mesh_convergence_params()},
    report_files={"png": ("mesh_convergence.rst", "torn_spheroid", "FOM")})
