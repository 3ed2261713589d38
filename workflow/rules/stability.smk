# Stiff and extreme cases, measured with a verdict each (`snakemake stability`): one job per
# family measures (stability/measured/{family}.csv), one draws the verdict table, the full
# table and the figures from them.


if config["stability"]["enabled"]:

    rule stability_measure:
        input:
            unpack(stability_inputs),
        output:
            f"{STAB}/measured/{{family}}.csv",
        params:
            cfg=stability_params,
        wildcard_constraints:
            family="|".join(stability_families()),
        threads: 1
        log:
            f"{RESULTS}/logs/stability_measure/{{family}}.log",
        benchmark:
            f"{RESULTS}/benchmarks/stability_measure/{{family}}.tsv"
        conda:
            "../envs/rombench.yaml"
        script:
            "../scripts/stability.py"

    _families = stability_families()
    figure_job(
        "stability", "stability",
        input={"measured": [f"{STAB}/measured/{f}.csv" for f in _families]},
        output={"table": f"{STAB}/table.csv",
                "table_full": f"{STAB}/table_full.csv",
                **({"fig_rbf": f"{STAB}/figures/rbf_shape_parameter.png"}
                   if "nirom" in _families else {}),
                "fig_positivity": f"{STAB}/figures/positivity_margin.png",
                **({"fig_newton": f"{STAB}/figures/newton_iterations.png"}
                   if "torn_spheroid" in _families else {})},
        report_files={"table": ("stability_table.rst", "Stability", "table"),
                      **({"fig_rbf": ("stability_rbf.rst", "Stability", "NIROM")}
                         if "nirom" in _families else {}),
                      "fig_positivity": ("stability_positivity.rst", "Stability", "fluid FOM"),
                      **({"fig_newton": ("stability_newton.rst", "Stability",
                                         "torn_spheroid FOM")}
                         if "torn_spheroid" in _families else {})})
