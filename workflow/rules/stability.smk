# Stiff and extreme cases, measured with a verdict each (`snakemake stability`).

STAB = f"{RESULTS}/stability"


rule stability:
    input:
        immersed_wall=f"{RESULTS}/immersed_wall/fom/snapshots.h5",
        **({"torn_spheroid": f"{RESULTS}/torn_spheroid/fom/snapshots.h5"}
           if has_scene("torn_spheroid") else {}),
    output:
        table=f"{STAB}/table.csv",
        table_full=f"{STAB}/table_full.csv",
        fig_rbf=f"{STAB}/figures/rbf_shape_parameter.png",
        fig_positivity=f"{STAB}/figures/positivity_margin.png",
        **({"fig_newton": f"{STAB}/figures/newton_iterations.png"}
           if has_scene("torn_spheroid") else {}),
    params:
        cfg=lambda wc: {"stability": config["stability"],
                        "scenes": {s: scene_cfg(s) for s in ("immersed_wall", "torn_spheroid")
                                   if has_scene(s)}},
    threads: 1
    resources:
        mem_mb=4000,
    log:
        f"{RESULTS}/logs/stability.log",
    benchmark:
        f"{RESULTS}/benchmarks/stability.tsv"
    script:
        "../scripts/stability.py"
