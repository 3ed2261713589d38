# The toy static scene of docs/extending.md: its FOM rule. The [GROM] methods
# (grom.smk) run on it unchanged.


rule fom_spring_chain:
    output:
        paths.snapshots(RESULTS, "spring_chain"),
    params:
        scene=static_params(scene="spring_chain"),
    threads: 1
    log:
        f"{RESULTS}/logs/fom_spring_chain.log",
    benchmark:
        f"{RESULTS}/benchmarks/fom_spring_chain.tsv"
    conda:
        "../envs/rombench.yaml"
    script:
        "../scripts/fom_spring_chain.py"
